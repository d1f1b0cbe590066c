"""Integrators with a zero-order hold on the action over one control period.

``*_step(xp, derivative, state, action, params, dt)`` advances ``state`` (a named tuple of
fields, each a float or an array) by ``dt`` seconds with ``action`` held constant, where
``derivative(xp, state, action, params)`` returns ż as a named tuple of the same type.

- ``rk4``: classical fourth-order Runge–Kutta, local error O(dt⁵).
- ``euler``: explicit Euler, local error O(dt²), the report's fixed-step simplest case.
- ``dopri5_step`` / ``dopri5_attempt``: Dormand–Prince 5(4) with its embedded error estimate, and
  one attempt of an error-controlled period, elementwise (each row its own step size), so that
  a batch can repeat attempts until its slowest row is done.

The robots' closed-form steps (the arc, Simpson's rule, Gauss–Legendre collocation of a twist
known in time) are in ``mobile_envs.robots``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

Derivative = Callable[[Any, Any, Any, Any], Any]


def euler_step(xp: Any, derivative: Derivative, state: Any, action: Any, params: Any, dt: float) -> Any:
    """z(t + dt) ≈ z + dt f(z, u)."""
    rate = derivative(xp, state, action, params)
    return type(state)(*[z + dt * k for z, k in zip(state, rate, strict=True)])


def rk4_step(xp: Any, derivative: Derivative, state: Any, action: Any, params: Any, dt: float) -> Any:
    """z(t + dt) ≈ z + dt (k1 + 2 k2 + 2 k3 + k4) / 6 with u held over the step."""
    kind, half = type(state), 0.5 * dt
    k1 = derivative(xp, state, action, params)
    k2 = derivative(xp, kind(*[z + half * k for z, k in zip(state, k1, strict=True)]), action, params)
    k3 = derivative(xp, kind(*[z + half * k for z, k in zip(state, k2, strict=True)]), action, params)
    k4 = derivative(xp, kind(*[z + dt * k for z, k in zip(state, k3, strict=True)]), action, params)
    sixth = dt / 6.0
    return kind(*[z + sixth * (a + 2.0 * (b + c) + d) for z, a, b, c, d in zip(state, k1, k2, k3, k4, strict=True)])


# Dormand & Prince (1980), RK5(4)7M: the nodes c, the stage matrix a, the fifth-order weights b and
# the fourth-order weights b̂ of the embedded estimate (FSAL: the seventh stage is f at the new point).
DOPRI_C = (0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0)
DOPRI_A = (
    (),
    (1.0 / 5.0,),
    (3.0 / 40.0, 9.0 / 40.0),
    (44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0),
    (19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0),
    (9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0),
    (35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0),
)
DOPRI_B = (35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0, 0.0)
DOPRI_E = tuple(
    b - b_hat
    for b, b_hat in zip(
        DOPRI_B,
        (5179.0 / 57600.0, 0.0, 7571.0 / 16695.0, 393.0 / 640.0, -92097.0 / 339200.0, 187.0 / 2100.0, 1.0 / 40.0),
        strict=True,
    )
)
"""b − b̂: the local error estimate is h Σ (b_i − b̂_i) k_i (the fifth- minus the fourth-order step)."""


def dopri5_step(
    xp: Any, derivative: Derivative, state: Any, action: Any, params: Any, h: Any, first: Any = None
) -> tuple[Any, Any, Any]:
    """One Dormand–Prince 5(4) step of ``h`` seconds (a value, per row): (z⁺ of order 5, the error estimate,
    f(z⁺): the seventh stage, which is the next step's first, FSAL).

    z⁺ = z + h Σ b_i k_i, k_i = f(z + h Σ_j a_ij k_j); the estimate is max over the fields of
    |h Σ (b_i − b̂_i) k_i|, the difference to the embedded fourth-order step (local error O(h⁵)).
    ``first``: k₁ = f(z) if already evaluated.
    """
    kind = type(state)
    stages: list[Any] = [first if first is not None else derivative(xp, state, action, params)]
    point = state
    for row in DOPRI_A[1:]:  # the last row is b: its point is the fifth-order result (FSAL)
        point = kind(*[z + h * _combination(row, [k[j] for k in stages]) for j, z in enumerate(state)])
        stages.append(derivative(xp, point, action, params))
    new = point
    error = None
    for j in range(len(state)):
        e = xp.abs(h * _combination(DOPRI_E, [k[j] for k in stages]))
        error = e if error is None else xp.maximum(error, e)
    return new, error, stages[-1]


def _combination(weights: Any, values: list[Any]) -> Any:
    """Σ w_i v_i over the nonzero weights (in order)."""
    total = None
    for w, v in zip(weights, values, strict=False):
        if w != 0.0:
            total = w * v if total is None else total + w * v
    return 0.0 if total is None else total


def dopri5_attempt(
    xp: Any, derivative: Derivative, state: Any, action: Any, params: Any,
    elapsed: Any, h: Any, dt: Any, tolerance: float, force: Any, turn: float = math.inf, angles: int = 0,
    first: Any = None,
) -> tuple[Any, Any, Any, Any]:  # fmt: skip
    """One attempt of the error-controlled period (``elapsed`` of ``dt`` done, trial step ``h``): (z, elapsed, h).

    The step is h' = min(h, turn / max|ż_j|, dt − elapsed), the middle term over the fields j ≥
    ``angles`` (the angles: no step turns one by more than about ``turn`` [rad] at the rate
    it starts with, which saves the rejections of a step that the error test would refuse
    anyway). It is accepted when its error estimate is at most
    ``tolerance`` (or ``force`` is 1, which also makes h' the whole remainder); elapsed then
    becomes elapsed + h' (exactly ``dt`` on the last step). Either way the next trial step is
    h' · clip(0.9 (tolerance / error)^(1/4), 0.2, 5) (the square root twice: exact IEEE
    operations, so floats, numpy rows and JAX agree bit for bit). A row that is done (elapsed
    = dt) is returned unchanged: the attempts are elementwise and can be repeated for the
    slowest row of a batch. ``first``: f(z) if known (the previous attempt's last value, which
    it returns: f at the new z if accepted, else ``first`` again; evaluated here if None).
    """
    remaining = dt - elapsed
    done = remaining <= 0.0
    if first is None:
        first = derivative(xp, state, action, params)
    if angles < len(state) and turn < math.inf:
        fastest = xp.abs(first[angles])
        for rate in first[angles + 1 :]:
            fastest = xp.maximum(fastest, xp.abs(rate))
        h = xp.minimum(h, turn / xp.maximum(fastest, 1e-300))
    last = (h >= remaining) | (force > 0.0)
    step = xp.where(last, remaining, h)
    new, error, rate = dopri5_step(xp, derivative, state, action, params, step, first)
    accept = xp.where(done, False, (error <= tolerance) | (force > 0.0))
    kind = type(state)
    out = kind(*[xp.where(accept, a, b) for a, b in zip(new, state, strict=True)])
    ratio = tolerance / xp.maximum(error, 1e-300)
    factor = xp.clip(0.9 * xp.sqrt(xp.sqrt(ratio)), 0.2, 5.0)
    elapsed = xp.where(accept, xp.where(last, dt, elapsed + step), elapsed)
    rates = type(first)(*[xp.where(accept, a, b) for a, b in zip(rate, first, strict=True)])
    return out, elapsed, xp.where(done, h, step * factor), rates
