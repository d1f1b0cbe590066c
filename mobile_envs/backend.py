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

Randomness is explicit: a function that needs random values declares them as ``Draw``
specifications (standard variates: U[0, 1), N(0, 1), Dirichlet(1, …, 1), or integers in a
range) in a documented order, and receives their values. ``draw_numpy`` makes them from a
``numpy.random.Generator``, one call per specification in order (so a seeded numpy run gives
the numbers ``rng.uniform(low, high)`` would: low + (high − low) u, bit for bit);
``mobile_envs.jax_env`` makes them from a JAX key, one subkey per specification.

A *tree* here is a (named) tuple whose leaves are values or further tuples: the robot's
state, the reference's per-episode draws, the task state. ``tree_map``, ``stack_rows``
and ``take_rows`` are the few tree operations the numpy shells need; JAX has its own
(``jax.tree_util``), which treat the same named tuples as pytrees.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any, NamedTuple

import numpy as np


def _numpy_on_floats(ufunc: Any) -> Callable[..., float]:
    """``ufunc`` (of one or two arguments) on Python floats, returning a Python float (numpy's result, bit for bit)."""

    def unary(x: float) -> float:
        return float(ufunc(x))

    def binary(y: float, x: float) -> float:
        return float(ufunc(y, x))

    function = unary if ufunc.nin == 1 else binary
    function.__name__ = ufunc.__name__
    return function


class ScalarNamespace:
    """The array functions the kernel uses, on Python floats (and bools), over ``math``.

    ``math`` and numpy give the same correctly rounded results for sqrt and floor, and here for
    sin and cos; numpy's exp, arctan and arctan2 are its own (SIMD) implementations, which differ
    from the C library's in the last bit for a few percent of arguments, so those three call
    numpy on the float (a fraction of a microsecond): a single env and a vector env stay
    bit-identical (tests/mobile_envs/test_single_equals_vector.py).
    """

    pi = math.pi

    sin = staticmethod(math.sin)
    cos = staticmethod(math.cos)
    arctan = staticmethod(_numpy_on_floats(np.arctan))
    arctan2 = staticmethod(_numpy_on_floats(np.arctan2))
    sqrt = staticmethod(math.sqrt)
    exp = staticmethod(_numpy_on_floats(np.exp))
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


class Draw(NamedTuple):
    """One random value (or ``size`` of them) that a kernel function needs.

    ``kind``: ``"uniform"`` (U[0, 1)), ``"normal"`` (N(0, 1)), ``"dirichlet"`` (Dirichlet(1, …, 1)
    over ``size`` entries) or ``"integers"`` (uniform on {low, …, high}, returned as a float).
    ``size`` 0 gives one value, else a tuple of ``size`` values.
    """

    kind: str
    size: int = 0
    low: Any = 0
    high: Any = 0


def draw_numpy(rng: np.random.Generator, specs: Sequence[Draw]) -> tuple[Any, ...]:
    """The values of ``specs`` from ``rng``, in order, as Python floats (tuples for sized draws)."""
    values: list[Any] = []
    for spec in specs:
        if spec.kind == "integers":
            values.append(float(rng.integers(int(spec.low), int(spec.high) + 1)))
            continue
        if spec.kind == "dirichlet":
            values.append(tuple(rng.dirichlet(np.ones(spec.size)).tolist()))
            continue
        draw = rng.random if spec.kind == "uniform" else rng.standard_normal
        values.append(draw() if spec.size == 0 else tuple(draw(spec.size).tolist()))
    return tuple(values)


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
