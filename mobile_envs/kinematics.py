"""Kinematic models of the two robots, written once, elementwise over an array namespace.

Every function takes the namespace ``xp`` (``mobile_envs.backend``) first when it needs a
transcendental function, and values that are Python floats, numpy arrays of shape (N,) or
JAX arrays; parameter fields broadcast the same way. Units are SI: m, s, rad.

Type (2,0), differential drive (φ̇1 right wheel, φ̇2 left wheel, r radius, L half track):
    DKM   V = r (φ̇1 + φ̇2) / 2,     ω = r (φ̇1 − φ̇2) / (2L)
    IKM   φ̇1 = (V + L ω) / r,      φ̇2 = (V − L ω) / r
(the report's (1.6) and the second row of (1.7) are wrong; see docs/math.md).

Type (1,1), tricycle (front wheel of radius r at L ahead of O_m, driven φ̇3 and steered β):
    DKM   V = r φ̇3 cos β,          ω = r φ̇3 sin β / L = V tan β / L
    IKM   φ̇3 = V / (r cos β)      (singular at β = ±π/2; the report's (2.21) has r/L)
    rear wheels (passive, radius r): φ̇1f = (V − a ω) / r, φ̇2f = (V + a ω) / r

Posture model of both: ẋ = V cos θ, ẏ = V sin θ, θ̇ = ω (and β̇ = u_s for the tricycle).

The plant does not use these: every robot's model is compiled from its wheel table
(``mobile_envs.robots``). They are the laws' closed forms (the IKM a controller inverts), and
``tests/mobile_envs/test_model.py`` checks that the DKMs equal the compiled model.
"""

from __future__ import annotations

from typing import Any

Value = Any  # a float, or an array of any of the kernel's namespaces


def diff_drive_dkm(right: Value, left: Value, params: Any) -> tuple[Value, Value]:
    """(φ̇1, φ̇2) [rad/s] -> (V [m/s], ω [rad/s])."""
    rim = 0.5 * params.wheel_radius
    return rim * (right + left), rim * (right - left) / params.half_track


def diff_drive_ikm(speed: Value, yaw_rate: Value, params: Any) -> tuple[Value, Value]:
    """(V [m/s], ω [rad/s]) -> (φ̇1, φ̇2) [rad/s]."""
    turn = params.half_track * yaw_rate
    return (speed + turn) / params.wheel_radius, (speed - turn) / params.wheel_radius


def tricycle_dkm(xp: Any, drive_speed: Value, steering_angle: Value, params: Any) -> tuple[Value, Value]:
    """(φ̇3 [rad/s], β [rad]) -> (V [m/s], ω [rad/s])."""
    rim = params.wheel_radius * drive_speed
    return rim * xp.cos(steering_angle), rim * xp.sin(steering_angle) / params.wheelbase


def tricycle_ikm(xp: Any, speed: Value, steering_angle: Value, params: Any) -> Value:
    """(V [m/s], β [rad]) -> φ̇3 = V / (r cos β) [rad/s]; singular at β = ±π/2."""
    return speed / (params.wheel_radius * xp.cos(steering_angle))


def tricycle_rear_wheel_speeds(speed: Value, yaw_rate: Value, params: Any) -> tuple[Value, Value]:
    """Passive rear wheels (1f, 2f) of the report's table 2.1: (V ∓ a ω) / r [rad/s]."""
    offset = params.rear_half_axle * yaw_rate
    return (speed - offset) / params.wheel_radius, (speed + offset) / params.wheel_radius


def wrap_angle(xp: Any, angle: Value) -> Value:
    """Wrap to (−π, π]: θ + 2π ⌊(π − θ) / 2π⌋ (a floor, cheaper than a modulo)."""
    return angle + (2.0 * xp.pi) * xp.floor((xp.pi - angle) / (2.0 * xp.pi))


def sinc(xp: Any, u: Value) -> Value:
    """sin(u) / u, 1 at u = 0 (unnormalised; numpy's ``sinc`` is sin(πu)/(πu)).

    (sin u + [u = 0]) / (u + [u = 0]): the indicator replaces 0/0 by 1/1 and changes nothing
    elsewhere; sin(u)/u is accurate for every u ≠ 0, the smallest included.
    """
    zero = u == 0.0
    return (xp.sin(u) + zero) / (u + zero)


def rotate_to_robot(x: Value, y: Value, cos: Value, sin: Value) -> tuple[Value, Value]:
    """The components of R(θ)ᵀ (x, y) for a world-frame vector, given cos θ and sin θ."""
    return cos * x + sin * y, cos * y - sin * x
