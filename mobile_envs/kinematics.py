"""Kinematic models of the two robots, batch-first, written once (MATH.md).

Every function takes arrays whose first axis is the batch (N robots) and broadcasts a
parameter field that is a float or an array of shape (N,). Units are SI: m, s, rad.

Type (2,0), differential drive (φ̇1 right wheel, φ̇2 left wheel, r radius, L half track):
    DKM   V = r (φ̇1 + φ̇2) / 2,     ω = r (φ̇1 − φ̇2) / (2L)
    IKM   φ̇1 = (V + L ω) / r,      φ̇2 = (V − L ω) / r
(the report's (1.6) and the second row of (1.7) are wrong; these are MATH.md's).

Type (1,1), tricycle (front wheel of radius r at L ahead of O_m, driven φ̇3 and steered β):
    DKM   V = r φ̇3 cos β,          ω = r φ̇3 sin β / L = V tan β / L
    IKM   φ̇3 = V / (r cos β)      (singular at β = ±π/2; the report's (2.21) has r/L)
    rear wheels (passive, radius r): φ̇1f = (V − a ω) / r, φ̇2f = (V + a ω) / r

Posture model of both: ẋ = V cos θ, ẏ = V sin θ, θ̇ = ω (and β̇ = u_s for the tricycle).
"""

from __future__ import annotations

import numpy as np

from mobile_envs.params import DiffDriveParams, TricycleParams

Array = np.ndarray


def columns(*values: Array) -> Array:
    """Stack arrays of shape (N,) as the columns of an (N, k) array (cheaper than np.stack)."""
    out = np.empty((len(values[0]), len(values)), dtype=np.result_type(*values))
    for i, value in enumerate(values):
        out[:, i] = value
    return out


def diff_drive_dkm(wheel_speeds: Array, params: DiffDriveParams) -> tuple[Array, Array]:
    """(φ̇1, φ̇2) [rad/s], shape (N, 2) -> (V [m/s], ω [rad/s]), each shape (N,)."""
    right, left = wheel_speeds[:, 0], wheel_speeds[:, 1]
    speed = params.wheel_radius * (right + left) / 2.0
    yaw_rate = params.wheel_radius * (right - left) / (2.0 * params.half_track)
    return speed, yaw_rate


def diff_drive_ikm(speed: Array, yaw_rate: Array, params: DiffDriveParams) -> Array:
    """(V [m/s], ω [rad/s]), each shape (N,) -> (φ̇1, φ̇2) [rad/s], shape (N, 2)."""
    right = (speed + params.half_track * yaw_rate) / params.wheel_radius
    left = (speed - params.half_track * yaw_rate) / params.wheel_radius
    return columns(right, left)


def tricycle_dkm(drive_speed: Array, steering_angle: Array, params: TricycleParams) -> tuple[Array, Array]:
    """(φ̇3 [rad/s], β [rad]), each shape (N,) -> (V [m/s], ω [rad/s])."""
    rim_speed = params.wheel_radius * drive_speed
    return rim_speed * np.cos(steering_angle), rim_speed * np.sin(steering_angle) / params.wheelbase


def tricycle_ikm(speed: Array, steering_angle: Array, params: TricycleParams) -> Array:
    """(V [m/s], β [rad]) -> φ̇3 = V / (r cos β) [rad/s]; singular at β = ±π/2."""
    return speed / (params.wheel_radius * np.cos(steering_angle))


def tricycle_rear_wheel_speeds(speed: Array, yaw_rate: Array, params: TricycleParams) -> Array:
    """Passive rear wheels (1f, 2f) of the report's table 2.1: (V ∓ a ω) / r [rad/s], shape (N, 2)."""
    offset = params.rear_half_axle * yaw_rate
    return columns(speed - offset, speed + offset) / params.wheel_radius


def posture_rates(heading: Array, speed: Array, yaw_rate: Array) -> Array:
    """Posture model: (ẋ, ẏ, θ̇) = (V cos θ, V sin θ, ω), shape (N, 3)."""
    return columns(speed * np.cos(heading), speed * np.sin(heading), yaw_rate)


def wrap_angle(angle: Array) -> Array:
    """Wrap to (−π, π]: θ + 2π ⌊(π − θ) / 2π⌋ (floor is much cheaper than np.mod)."""
    return angle + (2.0 * np.pi) * np.floor((np.pi - angle) / (2.0 * np.pi))
