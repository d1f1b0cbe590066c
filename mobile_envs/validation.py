"""Checks for user-supplied values that raise errors naming the parameter, value and valid range."""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np


def check_finite(name: str, value: float, unit: str = "") -> float:
    """Return ``value`` as a float, or raise ``ValueError`` if it is not a finite real number.

    Booleans, strings and arrays are refused (``dt=True`` is not 1 s, ``dt="0.01"`` is not a number).
    """
    if isinstance(value, (bool, np.bool_, str, bytes)) or np.ndim(value) != 0:
        raise ValueError(f"{name} must be a finite number{_unit(unit)}, got {value!r}")
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a finite number{_unit(unit)}, got {value!r}") from None
    if not math.isfinite(number):
        raise ValueError(f"{name} must be a finite number{_unit(unit)}, got {value!r}")
    return number


def check_positive(name: str, value: float, unit: str = "") -> float:
    """Return ``value`` as a float, or raise ``ValueError`` unless ``0 < value < inf``."""
    number = check_finite(name, value, unit)
    if number <= 0.0:
        raise ValueError(f"{name} must be > 0{_unit(unit)}, got {value!r}")
    return number


def check_range(
    name: str,
    value: float,
    low: float,
    high: float,
    unit: str = "",
    *,
    low_inclusive: bool = True,
    high_inclusive: bool = True,
) -> float:
    """Return ``value`` as a float, or raise ``ValueError`` unless it lies in the given interval."""
    number = check_finite(name, value, unit)
    above = number >= low if low_inclusive else number > low
    below = number <= high if high_inclusive else number < high
    if not (above and below):
        left = "[" if low_inclusive else "("
        right = "]" if high_inclusive else ")"
        raise ValueError(f"{name} must be in {left}{low:g}, {high:g}{right}{_unit(unit)}, got {value!r}")
    return number


def is_numeric(value: Any) -> bool:
    """Whether numpy reads ``value`` as numbers (a scalar, a sequence or an array of them)."""
    try:
        np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        return False
    return True


def check_choice(name: str, value: Any, choices: Iterable[Any]) -> Any:
    """Return ``value``, or raise ``ValueError`` listing the valid choices."""
    options = list(choices)
    if value not in options:
        raise ValueError(f"{name} must be one of {options}, got {value!r}")
    return value


def check_known_keys(what: str, given: Mapping[str, Any], known: Iterable[str]) -> None:
    """Refuse unknown configuration keys instead of silently ignoring them."""
    valid = sorted(known)
    unknown = sorted(set(given) - set(valid))
    if unknown:
        raise ValueError(f"unknown {what} {unknown}; valid keys are {valid}")


def _unit(unit: str) -> str:
    return f" {unit}" if unit else ""
