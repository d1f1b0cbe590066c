"""The tricycle's steering-rate loop and the laws' guarded division by the speed.

Every function here is elementwise over an array namespace ``xp`` (``mobile_envs.backend``:
Python floats, numpy or ``jax.numpy``) and pure; see ``agents.base`` for the conventions.

The (1,1) robot's steering motor takes a rate β̇; the dynamic law (tan β = L (w·e_⊥)/V²)
and the Lyapunov law (β = atan(L ω / V)) give an angle. The loop closes on the measured β:

    β̇ = clip(k_β (clip(β_des, ±β_max) − β), ±β̇_max)

with β_max the nominal steering stops and β̇_max the rate limit. Over one control period
the rate is held, so the steering angle follows β_{k+1} = β_k + dt β̇ exactly (the plant
integrates β̇ without error), and the loop's error recursion is
e_{k+1} = (1 − k_β dt) e_k: stable for 0 < k_β dt < 2, monotone for k_β dt ≤ 1.

Default k_β = 1/dt (deadbeat): the commanded angle is reached at the end of the period
whenever the rate limit allows (|Δβ| ≤ β̇_max dt = 0.4 rad at the defaults). It is the
fastest monotone loop a zero-order-hold rate command can give, so the steering adds only
one control period of lag to the outer law (whose fastest pole, K_θ = 44.8 rad/s for the
Lyapunov law, is well below 1/dt = 100 rad/s).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from mobile_envs.validation import check_range

Value = Any  # a float, or an array of any of the kernel's namespaces


def check_steering_gain(steering_gain: float | None, dt: float) -> float:
    """k_β [1/s], default 1/dt; must satisfy 0 < k_β dt ≤ 1 (stable and monotone, see module)."""
    if steering_gain is None:
        return 1.0 / dt
    check_range("steering_gain * dt", float(steering_gain) * dt, 0.0, 1.0, low_inclusive=False)
    return float(steering_gain)


def measured_steering(xp: Any, fields: Mapping[str, Value], params: Any) -> Value:
    """β from the observation, clipped to the nominal stops ±max_steering_angle [rad]."""
    limit = params.max_steering_angle
    return xp.clip(fields["steering_angle"], -limit, limit)


def steering_rate(xp: Any, desired: Value, measured: Value, gain: float, params: Any) -> Value:
    """β̇ = clip(k_β (clip(β_des, ±β_max) − β), ±β̇_max) [rad/s], nominal stops and rate limit.

    ``desired`` β_des and ``measured`` β [rad], ``gain`` k_β [1/s].
    """
    limit, rate_limit = params.max_steering_angle, params.max_steering_rate
    target = xp.clip(desired, -limit, limit)
    return xp.clip(gain * (target - measured), -rate_limit, rate_limit)


def guarded_inverse(xp: Any, value: Value, speed: Value, min_speed: float) -> Value:
    """value / V for |V| ≥ v_min, and value · V / v_min² below (continuous, 0 at V = 0).

    The laws' divisions by the speed V [m/s] (ω = (w·e_⊥)/V, tan β = L ω / V) become singular
    as the robot stops, where turning no longer moves O_m. Below v_min the command fades
    linearly to zero with V instead: the lateral acceleration V ω (or V² tan β / L) the law
    asks for is scaled by V² / v_min² < 1, and no command is ever infinite. One expression,
    value · V / max(V², v_min²), so there is no branch and the divisor is never below v_min².
    """
    return value * speed / xp.maximum(speed * speed, min_speed * min_speed)
