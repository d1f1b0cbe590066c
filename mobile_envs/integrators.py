"""Fixed-step integrators with a zero-order hold on the action over one control period.

``step(derivative, state, action, dt, params)`` advances the batch ``state`` (N, k) by ``dt``
seconds with ``action`` (N, m) held constant, where ``derivative(state, action, params)``
returns ż of shape (N, k).

- ``rk4``: classical fourth-order Runge–Kutta, local error O(dt⁵) (the default).
- ``euler``: explicit Euler, local error O(dt²), the report's fixed-step simplest case.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from mobile_envs.validation import check_choice

Array = np.ndarray
Derivative = Callable[[Array, Array, Any], Array]


def euler_step(derivative: Derivative, state: Array, action: Array, dt: float, params: Any) -> Array:
    """z(t + dt) ≈ z + dt f(z, u)."""
    return state + dt * derivative(state, action, params)


def rk4_step(derivative: Derivative, state: Array, action: Array, dt: float, params: Any) -> Array:
    """z(t + dt) ≈ z + dt (k1 + 2 k2 + 2 k3 + k4) / 6 with u held over the step."""
    half = 0.5 * dt
    k1 = derivative(state, action, params)
    k2 = derivative(state + half * k1, action, params)
    k3 = derivative(state + half * k2, action, params)
    k4 = derivative(state + dt * k3, action, params)
    return state + (dt / 6.0) * (k1 + 2.0 * (k2 + k3) + k4)


INTEGRATORS: dict[str, Callable[..., Array]] = {"rk4": rk4_step, "euler": euler_step}


def get_integrator(name: str) -> Callable[..., Array]:
    """The step function called ``name`` (``"rk4"`` or ``"euler"``)."""
    return INTEGRATORS[check_choice("integrator", name, INTEGRATORS)]
