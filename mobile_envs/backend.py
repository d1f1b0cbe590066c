"""Array namespaces the kernel is written against, and small helpers over trees of fields.

Every model function in ``mobile_envs`` (robots, integrators, references, task) and every
analytic law in ``agents`` takes an array namespace ``xp`` as its first argument and is
written elementwise against it: each state field is its own value, branches are
``xp.where``, limits ``xp.clip`` / ``xp.minimum`` / ``xp.maximum``, and nothing is written
in place. The same body then runs

- on plain Python floats with ``xp = scalar`` (the single env: a step is a few dozen float
  operations, no numpy call);
- on numpy arrays of shape (N,) with ``xp = numpy`` (the native vector env);
- on JAX arrays with ``xp = jax.numpy``, under ``jit``, ``vmap`` and ``lax.scan``
  (``mobile_envs.jax_env``).

``scalar`` implements the part of the Array API that the kernel uses, over ``math``. Its
``where`` is ``a if condition else b``: both branches are evaluated by the caller first, as
they are for arrays, so a branch must be finite even where it is not selected (guard
divisions with ``xp.where`` on the divisor, never on the quotient).

A *tree* here is a (named) tuple whose leaves are values or further tuples: the robot's
state, the reference's per-episode draws, the task state. ``tree_map``, ``stack_rows``
and ``take_rows`` are the few tree operations the numpy shells need; JAX has its own
(``jax.tree_util``), which treat the same named tuples as pytrees.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np


class ScalarNamespace:
    """The array functions the kernel uses, on Python floats (and bools), over ``math``."""

    pi = math.pi

    sin = staticmethod(math.sin)
    cos = staticmethod(math.cos)
    arctan = staticmethod(math.atan)
    arctan2 = staticmethod(math.atan2)
    sqrt = staticmethod(math.sqrt)
    exp = staticmethod(math.exp)
    floor = staticmethod(math.floor)

    @staticmethod
    def abs(x: float) -> float:
        return x if x >= 0.0 else -x

    @staticmethod
    def sign(x: float) -> float:
        return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0)

    @staticmethod
    def where(condition: bool, a: Any, b: Any) -> Any:
        return a if condition else b

    @staticmethod
    def minimum(a: float, b: float) -> float:
        return a if a <= b else b

    @staticmethod
    def maximum(a: float, b: float) -> float:
        return a if a >= b else b

    @staticmethod
    def clip(x: float, low: float, high: float) -> float:
        return low if x < low else (high if x > high else x)

    @staticmethod
    def logical_not(x: bool) -> bool:
        return not x

    @staticmethod
    def logical_and(a: bool, b: bool) -> bool:
        return bool(a and b)


scalar = ScalarNamespace()


def is_tree(value: Any) -> bool:
    """Whether ``value`` is an inner node (a tuple, named or not) of a tree of fields."""
    return isinstance(value, tuple)


def tree_map(function: Callable[..., Any], tree: Any, *others: Any) -> Any:
    """``function`` applied to every leaf of ``tree`` (and the matching leaves of ``others``)."""
    if is_tree(tree):
        children = [tree_map(function, *parts) for parts in zip(tree, *others, strict=True)]
        return type(tree)(*children) if hasattr(tree, "_fields") else type(tree)(children)
    return function(tree, *others)


def stack_rows(rows: Sequence[Any], dtype: Any = np.float64) -> Any:
    """One tree of arrays of shape (len(rows),) from trees of Python values, one per row."""
    first = rows[0]
    if is_tree(first):
        children = [stack_rows(parts, dtype) for parts in zip(*rows, strict=True)]
        return type(first)(*children) if hasattr(first, "_fields") else type(first)(children)
    if isinstance(first, (bool, np.bool_)):
        return np.array(rows, dtype=bool)
    return np.array(rows, dtype=dtype)


def take_rows(tree: Any, rows: Any) -> Any:
    """The leaves of ``tree`` (arrays of shape (N,)) restricted to ``rows`` (indices or a mask)."""
    return tree_map(lambda leaf: leaf[rows], tree)


def put_rows(tree: Any, rows: Any, values: Any) -> Any:
    """A copy of ``tree`` whose leaves hold ``values`` (a tree of arrays) at ``rows``."""

    def put(leaf: Any, value: Any) -> Any:
        out = np.array(leaf, copy=True)
        out[rows] = value
        return out

    return tree_map(put, tree, values)


def row_of(tree: Any, row: int) -> Any:
    """Row ``row`` of a tree of arrays as a tree of Python scalars."""
    return tree_map(lambda leaf: leaf[row].item(), tree)
