"""Fixed-step integrators with a zero-order hold on the action over one control period.

``step(xp, derivative, state, action, params, dt)`` advances ``state`` (a named tuple of
fields, each a float or an array) by ``dt`` seconds with ``action`` held constant, where
``derivative(xp, state, action, params)`` returns ż as a named tuple of the same type.

- ``rk4``: classical fourth-order Runge–Kutta, local error O(dt⁵).
- ``euler``: explicit Euler, local error O(dt²), the report's fixed-step simplest case.

The (2,0) robot also has an exact step, its arc in closed form (``mobile_envs.robots``).
"""

from __future__ import annotations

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
    return kind(
        *[z + sixth * (a + 2.0 * (b + c) + d) for z, a, b, c, d in zip(state, k1, k2, k3, k4, strict=True)]
    )
