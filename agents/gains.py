"""The gains a law may be tuned over, and the tuned gains shipped with the package.

Search spaces
-------------
Each law module declares, next to its defaults, the ranges ``mobile-envs tune`` searches:
a mapping ``{keyword of the law's configure: GainRange}``. A ``GainRange`` is typed (low,
high, unit) and says whether it is searched on a log scale (gains that span decades: K_p
from 0.5 to 100 s⁻¹ is searched as uniformly in log K_p). The ranges are the same for both
robots; each contains the report's gains of both robots, so the report's gains can always be
the first trial.

Tuned gains
-----------
``agents/tuned_gains.yml`` (package data) holds one entry per robot and law, written by
``mobile-envs tune ... --gains-file agents/tuned_gains.yml``::

    diff_drive:
      lyapunov:
        gains: {kx: 3.1, ky: 52.0, ktheta: 9.8}
        training: {...}     # the study: trials, episodes, steps, seeds, objective, wall time
        held_out: {...}     # RMS of the tuned and of the report's gains on held-out seeds
        command: mobile-envs tune --controller lyapunov --env mobile_envs/DiffDrive-v0 ...

``tuned_gains(robot, law)`` returns the ``gains`` mapping; ``agents.make_controller(name,
env, gains="tuned")`` builds the law with them. Reading the file needs PyYAML (the ``rl``
extra); without it the call raises ``DependencyNotInstalled`` with the pip command.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from gymnasium.error import DependencyNotInstalled

TUNED_GAINS_PATH = Path(__file__).with_name("tuned_gains.yml")
GAIN_SETS = ("report", "tuned")


@dataclass(frozen=True)
class GainRange:
    """The interval one gain is searched over: ``low`` to ``high`` [``unit``], on a log scale if ``log``.

    Raises ``ValueError`` naming the gain for an empty interval (low ≥ high), a bound that is
    not finite, or a log scale that does not start above 0.
    """

    name: str
    low: float
    high: float
    unit: str = ""
    log: bool = True

    def __post_init__(self) -> None:
        unit = f" {self.unit}" if self.unit else ""
        scale = "log" if self.log else "linear"
        where = f"the {scale} range of {self.name} [{self.low!r}, {self.high!r}]{unit}"
        if not (isinstance(self.low, (int, float)) and isinstance(self.high, (int, float))):
            raise ValueError(f"{where} must have numeric bounds")
        if not (math.isfinite(self.low) and math.isfinite(self.high)):
            raise ValueError(f"{where} must have finite bounds")
        if not self.low < self.high:
            raise ValueError(f"{where} is empty: it needs low < high")
        if self.log and not self.low > 0.0:
            raise ValueError(f"{where} must be > 0 on a log scale: give low > 0, or ':linear' for a linear range")

    def contains(self, value: float) -> bool:
        """Whether ``value`` lies in [low, high]."""
        return self.low <= value <= self.high

    def describe(self) -> str:
        """``kp in [0.5, 100] 1/s (log)``."""
        unit = f" {self.unit}" if self.unit else ""
        return f"{self.name} in [{self.low:g}, {self.high:g}]{unit} ({'log' if self.log else 'linear'})"


def search_space(*ranges: GainRange) -> dict[str, GainRange]:
    """``{range.name: range}`` of the given ranges, in order."""
    return {item.name: item for item in ranges}


_PARSED: dict[Path, tuple[tuple[int, int], Any]] = {}
"""The last parse of each tuned-gains file, keyed by (mtime_ns, size): a rewrite (``mobile-envs tune``) is reread."""


def _load_yaml(path: Path) -> Any:
    """The file's mapping (a copy: callers may change it), parsed once per version of the file."""
    if path.is_file():
        stat = path.stat()
        held = _PARSED.get(path.resolve())
        if held is not None and held[0] == (stat.st_mtime_ns, stat.st_size):
            return copy.deepcopy(held[1])
    document = _parse_yaml(path)
    stat = path.stat()
    _PARSED[path.resolve()] = ((stat.st_mtime_ns, stat.st_size), document)
    return copy.deepcopy(document)


def _parse_yaml(path: Path) -> Any:
    try:
        import yaml
    except ImportError:
        raise DependencyNotInstalled(
            'reading the tuned gains needs PyYAML: pip install pyyaml (or pip install "mobile-envs[rl]")'
        ) from None
    if not path.is_file():
        raise FileNotFoundError(f"tuned-gains file {path} does not exist; make it with mobile-envs tune --gains-file")
    document = yaml.safe_load(path.read_text()) or {}
    if not isinstance(document, dict):
        kind = type(document).__name__
        raise ValueError(f"tuned-gains file {path} must be a mapping robot -> law -> entry, got {kind}")
    return document


def load_tuned_entries(path: str | Path | None = None) -> dict[str, dict[str, dict[str, Any]]]:
    """Every entry of the tuned-gains file (default: the shipped ``agents/tuned_gains.yml``)."""
    return _load_yaml(TUNED_GAINS_PATH if path is None else Path(path))


def tuned_gains(robot: str, law: str, path: str | Path | None = None) -> dict[str, float]:
    """The tuned gains of ``law`` on ``robot`` (keywords of the law's ``configure``).

    Raises ``ValueError`` saying which command makes them when the file has no such entry.
    """
    file = TUNED_GAINS_PATH if path is None else Path(path)
    entry = load_tuned_entries(file).get(robot, {}).get(law)
    if not isinstance(entry, Mapping) or not isinstance(entry.get("gains"), Mapping):
        raise ValueError(
            f"no tuned gains for {law!r} on the {robot} robot in {file}; make them with "
            f"mobile-envs tune --controller {law} --env <the {robot} env id> --gains-file {file}"
        )
    return {str(name): float(value) for name, value in entry["gains"].items()}
