"""The laws' side of a robot built from a wheel table: measured angles, the generic IKM, steering targets.

Every function is elementwise over an array namespace ``xp`` (floats, numpy, ``jax.numpy``)
and pure (``agents.base``). ``robot`` is a ``mobile_envs.wheeled.WheeledRobot``, ``params`` its
NOMINAL ``WheeledParams`` (``scale`` may be an array of shape (N,)).

**What a law outputs.** A desired body twist ᵐξ̇ = (ᵐẋ [m/s], ᵐẏ [m/s], θ̇ [rad/s]) evaluated at
the measured steering angles β, and one rate β̇ [rad/s] per steerable wheel (table order).

**The generic IKM** (``drive_commands``). The steering rates are limited to ±β̇_max and
reduced by the plant's stop rule (``mobile_envs.robots.steering_rate_to_stop``); the
steerable wheels' angles at the middle of the period are β̄ = β + ½ dt β̇_delivered. The
twist is carried to β̄ through the mobility inputs u_m (ᵐξ̇ = Σ(β) u_m):

- δ_m = 3, or no steerable wheel (Σ constant): ᵐξ̇ as given;
- δ_m = 2 with steerable wheels: u_m = the least-squares fit of Σ(β) u_m = ᵐξ̇ (exact when
  ᵐξ̇ is a motion the robot can make), held over the period: ᵐξ̇ = Σ(β̄) u_m. Σ's columns are a
  unit translation and a unit rotation, physical quantities worth holding;
- δ_m = 1: Σ's one column has an arbitrary scale (a cross product), so the forward speed of
  O_m is held instead, as the tricycle's IKM does: u_m = ᵐẋ / Σ_x(β̄), ᵐξ̇ = Σ(β̄) u_m
  (guarded, ᵐẋ Σ_x / max(Σ_x², ε²), ε = ``FORWARD_GUARD``; the canonical (1,1) and (1,2)
  tables have Σ_x ≠ 0 everywhere within the steering stops).

Each driven wheel then turns at φ̇_i = E_i(β̄_i) · ᵐξ̇ (``mobile_envs.wheels.wheel_rate_row``),
nominal scale; a driven castor at its mid-period angle β̄_c = β_c + ½ dt D(β_c) · ᵐξ̇; a steered
castor's rate command is D(β_c) · ᵐξ̇ (its no-slip constraint). On the (2,0) table this is
φ̇ = (V ± L ω) / r; on Table 2.1, with ᵐẋ = V held, φ̇3 = L u_m / r = V / (r cos β̄): the
tricycle's ``Controller.ikm`` (tests/agents/test_table_laws.py checks both to 1e-9 rad/s).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from agents.steering import guarded_inverse
from mobile_envs.robots import steering_rate_to_stop
from mobile_envs.wheeled import dot, least_squares, twist_from_inputs
from mobile_envs.wheels import castor_rate_row, kernel_columns, wheel_rate_row

Value = Any

FORWARD_GUARD = 1e-6
"""ε [m] of the δ_m = 1 IKM's guarded division by Σ_x(β̄) (Σ's column is a cross product of no-slip rows, in m)."""


def steering_fields(robot: Any) -> tuple[str, ...]:
    """The observation's name of each steerable wheel's angle, in table order."""
    return robot.angle_names[: len(robot.table.steerable)]


def castor_fields(robot: Any) -> tuple[str, ...]:
    """The observation's name of each simulated (driven or steered) castor's angle, in ``robot.state_castors`` order."""
    return robot.angle_names[len(robot.table.steerable) :]


def measured_angles(xp: Any, robot: Any, fields: Mapping[str, Value], params: Any) -> list[Value]:
    """β of every wheel in table order [rad]: the steerable wheels' measured angles clipped to the
    nominal stops, the simulated castors' measured angles, the table's β for the others."""
    angles: list[Value] = [wheel.beta for wheel in robot.table.wheels]
    limit = params.max_steering_angle
    for i, name in zip(robot.table.steerable, steering_fields(robot), strict=True):
        angles[i] = xp.clip(fields[name], -limit, limit)
    for i, name in zip(robot.state_castors, castor_fields(robot), strict=True):
        angles[i] = fields[name]
    return angles


def drive_commands(
    xp: Any,
    robot: Any,
    params: Any,
    twist: Sequence[Value],
    steering: Sequence[Value],
    angles: Sequence[Value],
    dt: float,
) -> list[Value]:
    """The actuator commands [rad/s] in the action's order (driven φ̇, then steered β̇) from the law's
    ``twist`` (at the measured ``angles``, every wheel's, table order) and ``steering`` (one rate per
    steerable wheel, table order): the generic IKM of the module docstring. Steering rates are
    returned as given (the caller clips to the action bounds; the plant applies its stop rule)."""
    table, scale = robot.table, params.scale
    mid = list(angles)
    for i, rate in zip(table.steerable, steering, strict=True):
        limited = xp.clip(rate, -params.max_steering_rate, params.max_steering_rate)
        delivered = steering_rate_to_stop(xp, limited, angles[i], params.max_steering_angle, dt)
        mid[i] = angles[i] + (0.5 * dt) * delivered
    delta_m = table.characteristics.delta_m
    if table.steerable and delta_m < 3:
        now = kernel_columns(xp, table, angles, scale)
        later = kernel_columns(xp, table, mid, scale)
        if delta_m == 2:
            inputs = least_squares(xp, [[column[j] for column in now] for j in range(3)], list(twist))
        else:
            forward = later[0][0]
            guard = FORWARD_GUARD * scale
            inputs = [twist[0] * forward / xp.maximum(forward * forward, guard * guard)]
        twist = twist_from_inputs(later, inputs)
    castor_rates = {}
    for i in robot.state_castors:
        castor_rates[i] = dot(castor_rate_row(xp, table.wheels[i], angles[i], scale), twist)
        mid[i] = angles[i] + (0.5 * dt) * castor_rates[i]
    drives = [dot(wheel_rate_row(xp, table.wheels[i], mid[i], scale), twist) for i in table.driven]
    steering_by_wheel = dict(zip(table.steerable, steering, strict=True))
    rates = [steering_by_wheel[i] if i in steering_by_wheel else castor_rates[i] for i in table.steered]
    return [*drives, *rates]


def icr_steering_angle(xp: Any, wheel: Any, speed: Value, yaw_rate: Value, scale: Value, min_speed: float) -> Value:
    """β [rad] that points a steerable wheel's axle through the instantaneous centre of rotation of the
    unicycle twist (V, 0, ω): with φ = β + γ, tan φ = (ω ℓ − V sin α) / (V cos α), wrapped modulo π
    into (−π/2, π/2]. The division is ``agents.steering.guarded_inverse``'s (0 at V = 0), so the
    angle is continuous through V = 0 and 0 − γ (mod π) at standstill; it needs cos α ≠ 0
    (``agents.lyapunov.lyapunov_applies``). Table 2.1: β = atan(L ω / V) (2.36)."""
    cos_alpha = math.cos(wheel.alpha)
    across = yaw_rate * (scale * wheel.ell) - speed * math.sin(wheel.alpha)
    along = speed * cos_alpha
    phi = xp.arctan(guarded_inverse(xp, across, along, min_speed * abs(cos_alpha)))
    gamma = wheel.gamma - math.pi * round(wheel.gamma / math.pi)  # γ mod π, in [−π/2, π/2]
    if gamma == 0.0:
        return phi
    beta = phi - gamma  # in (−π, π): fold into (−π/2, π/2]
    return xp.where(beta > 0.5 * math.pi, beta - math.pi, xp.where(beta <= -0.5 * math.pi, beta + math.pi, beta))

