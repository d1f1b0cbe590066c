"""The tricycle's steering-rate loop, for laws that produce a steering ANGLE β_des.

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

import numpy as np

from mobile_envs.params import TricycleParams
from mobile_envs.validation import check_range

Array = np.ndarray


def check_steering_gain(steering_gain: float | None, dt: float) -> float:
    """k_β [1/s], default 1/dt; must satisfy 0 < k_β dt ≤ 1 (stable and monotone, see module)."""
    if steering_gain is None:
        return 1.0 / dt
    check_range("steering_gain * dt", float(steering_gain) * dt, 0.0, 1.0, low_inclusive=False)
    return float(steering_gain)


def steering_rate(desired: Array, measured: Array, gain: float, params: TricycleParams) -> Array:
    """β̇ = clip(k_β (clip(β_des, ±β_max) − β), ±β̇_max) [rad/s], shape (N,), nominal stops and rate limit."""
    target = np.clip(desired, -params.max_steering_angle, params.max_steering_angle)
    return np.clip(gain * (target - measured), -params.max_steering_rate, params.max_steering_rate)


def guarded_inverse(value: Array, speed: Array, min_speed: float) -> Array:
    """value / V for |V| ≥ v_min, and value · V / v_min² below (continuous, 0 at V = 0).

    The laws' divisions by the speed (ω = (w·e_⊥)/V, tan β = L ω / V) become singular as the
    robot stops, where turning no longer moves O_m. Below v_min the command fades linearly to
    zero with V instead: the lateral acceleration V ω (or V² tan β / L) the law asks for is
    scaled by V² / v_min² < 1, and no command is ever infinite.
    """
    return value * speed / np.maximum(speed * speed, min_speed * min_speed)
