"""Static decoupling (static state feedback linearisation) of a point P' ahead of O_m.

docs/math.md, the report's two robots, with w = ḣ^d + K_p (h^d − h) the desired velocity of P' = h:

(2,0)  P' = O_m + d e_θ,  ḣ = V e_θ + d ω e_⊥, so
       V = w·e_θ,  ω = (w·e_⊥) / d.
(1,1)  P' = O_m + L e_θ + d n,  n = (cos(θ+β), sin(θ+β)),
       ḣ = (V / cos β) n + d (V tan β / L + β̇) n_⊥, so
       V = cos β (w·n),  β̇ = (w·n_⊥) / d − sin β (w·n) / L
       (report (2.23) has cos for sin, (2.27) two sign errors).

In the robot frame the observation gives everything: e = R(θ)ᵀ (h^d − O_m), so
R(θ)ᵀ (h^d − P') = e − (d, 0) for (2,0) and e − (L + d cos β, d sin β) for (1,1);
R(θ)ᵀ ḣ^d is ``reference_velocity``; e_θ = (1, 0), e_⊥ = (0, 1), n = (cos β, sin β).

Continuous time: ė = −K_p e, so P' converges; O_m does not (its heading error tends to a
constant on a circle, docs/math.md "Facts"). Sampled with a zero-order hold at period dt the error
recursion is, to first order in dt, e_{k+1} = (1 − K_p dt) e_k: stable only for K_p dt < 2.

``table_static_law`` below is the one definition, for every robot (the two above are its
(2,0) and Table 2.1 cases), elementwise over ``xp`` (``agents.base``); the hybrid start of
``agents.dynamic_decoupling`` calls it with its own K_p and d. The law has no state.

Every type of wheeled robot (``table_static_law``)
--------------------------------------------------
The report's construction, generalised. With p = P − O_m in the robot frame, P's velocity in
the robot frame is M(p) ᵐξ̇ (+ ∂p/∂β β̇ when P rides on a wheel), M(p) = [1, 0, −p_y; 0, 1, p_x],
and ᵐξ̇ = Σ(β_s) u_m (``mobile_envs.wheels.kernel_columns``, nominal scale, measured angles).
w = R(θ)ᵀ ḣ^d + K_p (e − p) is P's desired velocity in the robot frame (e the observation's
position error of O_m), and the inputs solve K(z) u = w by Cramer's rule (elementwise; u = 0
where det K is exactly 0). Three plans, chosen from the table's type (δ_m, δ_s):

- ``"heading"`` (δ_m = 3, e.g. (3,0)): P = O_m + d e_θ on the body, and the heading as a third
  output: θ̇ = ω^d + K_p e_θ, ᵐẋ = w_x + θ̇ p_y, ᵐẏ = w_y − θ̇ p_x (K is 3×3 unit-triangular,
  never singular). P's error and e_θ both decay as e_{k+1} = (1 − K_p dt) e_k to first order.
- ``"body"`` (δ_m = 2: (2,0), (2,1)): P = O_m + d e_θ, K = M(p) Σ(β_s) (2×2, inputs u_m).
  (2,0) table: u_m = (V, ω) and K = diag(1, d): the report's law; singular only for d = 0 (P on
  the wheels' axle). (2,1): Σ = [(cos β, sin β, 0), e_θ], det K = d cos β, singular when the
  steerable wheel is across O_m P (β = ±π/2, beyond the stops). Its steerable wheel is steered
  to ``steering_target`` (0 rad) by the loop of ``agents.steering``: at β = 0 |det K| = d is
  largest, the robot is the (2,0) unicycle (Σ = [e_x, e_θ]) and the law is the report's.
- ``"wheel"`` (δ_m = 1: (1,1), (1,2)): P on the plane of the first steerable wheel (the
  carrying wheel, at ℓ e(α), plane direction n = e(ψ), ψ = α + β + γ), d ahead of its centre:
  p = ℓ e(α) + d n. K = [M(p) Σ(β_s), d n_⊥] (2×2, inputs (u_m, β̇ of the carrying wheel)).
  det K = d (n · M(p) Σ) = d r (E_s Σ): singular where the carrying wheel would not roll, i.e.
  the instantaneous centre of rotation on its centre. Table 2.1: det K = d L (Σ₃), never
  singular; the report's |K| = d / cos β is in its (V, β̇) parametrisation, V = L cos β u_m.
  The other steerable wheels are steered to ``steering_target`` (0 rad): (1,2) with its rear
  wheel at 0 is a car-like robot whose rear axle never passes through the front wheel's centre,
  so det K ≠ 0 within the stops.

The law outputs the twist ᵐξ̇ = Σ u_m and the steering rates; ``agents.table.drive_commands`` is
the IKM. Known answers (tests/agents/test_static_decoupling.py, test_table_laws.py): on the (2,0)
table and on Table 2.1 the actions are the equations above (docs/math.md) through the IKM
φ̇1,2 = (V ± L ω) / r, φ̇3 = V / (r cos β̄), to 1e-9 rad/s.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from agents.base import DEFAULT_OFFSET, Controller, Value, default_gain
from agents.gains import GainRange, search_space
from agents.steering import check_steering_gain, steering_rate
from agents.table import NominalTable
from mobile_envs.validation import check_finite, check_positive
from mobile_envs.wheeled import least_squares, twist_from_inputs
from mobile_envs.wheels import kernel_columns

# |det K| (or the (2,0)-type table's) below which a plan is refused as singular at the table's angles.
SINGULAR_TOLERANCE = 1e-9

# The default K_p [1/s] per plan: the report's (2,0) gain, 10, when P is on the body (δ_m ≥ 2), its (1,1) gain,
# 5, when P rides on a steerable wheel (δ_m = 1) (docs/math.md).
STATIC_GAINS = {"heading": 10.0, "body": 10.0, "wheel": 5.0}

# What ``mobile-envs tune`` searches (``agents.gains``). K_p: sampled, e_{k+1} = (1 − K_p dt) e_k
# is stable for K_p < 2/dt = 200 s⁻¹ at dt = 0.01 s; the range stops at half that. d: the
# sampled heading loop needs d > V^d dt / 2 (7.5 mm at the random references' 1.5 m/s); O_m's
# error is about d by design, so the range starts a little above that bound.
STATIC_GAIN_RANGE = GainRange("kp", 0.5, 100.0, "1/s")
OFFSET_RANGE = GainRange("d", 0.01, 0.5, "m")
STATIC_SEARCH_SPACE = search_space(STATIC_GAIN_RANGE, OFFSET_RANGE)


class StaticDecoupling(Controller):
    """Static decoupling of a point P (module docstring), every type of robot.

    Args:
        robot, nominal_params, dt, action_low, action_high: see ``Controller``.
        kp: K_p > 0 [1/s], default the report's: 10 when P is on the body (δ_m ≥ 2: (2,0)),
            5 when P rides on a steerable wheel (δ_m = 1: (1,1)) (``STATIC_GAINS``).
        d: offset of P > 0 [m]: ahead of O_m (δ_m ≥ 2), or from the carrying wheel's centre
            along its plane (δ_m = 1).
        steering_target: the angle [rad] for the steerable wheels that do not carry P (0: see
            the module docstring), within the stops.
        steering_gain: k_β of their steering loop [1/s] (default 1/dt).

    >>> import gymnasium as gym, mobile_envs
    >>> controller = StaticDecoupling.from_env(gym.make("mobile_envs/DiffDrive-v0"), kp=10.0)
    """

    name = "static"

    def configure(
        self,
        *,
        kp: float | None = None,
        d: float = DEFAULT_OFFSET,
        steering_target: float = 0.0,
        steering_gain: float | None = None,
    ) -> None:
        """The law's gains (see the class docstring), validated; called by ``Controller.__init__``."""
        self.d = check_positive("d (offset of the controlled point P')", d, "m")
        self.steering_target = check_finite("steering_target", steering_target, "rad")
        self.steering_gain = check_steering_gain(steering_gain, self.dt)
        table = self.table
        self.plan = static_plan(table)
        self.kp = default_gain(STATIC_GAINS, self.plan, kp, "kp", "1/s")
        others = table.steerable[1:] if self.plan == "wheel" else table.steerable
        if not others and (steering_target != 0.0 or steering_gain is not None):
            raise ValueError(
                f"steering_target and steering_gain steer the wheels that do not carry P, but the {self.robot} robot "
                f"({table.title}) has none; remove them"
            )
        if table.steerable:
            limit = float(np.min(self.nominal_params.max_steering_angle))
            if abs(self.steering_target) > limit:
                raise ValueError(f"steering_target must be within the stops ±{limit} rad, got {steering_target!r}")
        check_static_plan(table, self.plan, self.d, self.steering_target)

    def law(
        self, xp: Any, nominal: NominalTable, fields: Mapping[str, Value], angles: list[Value], state: tuple
    ) -> tuple[tuple[Value, Value, Value], tuple[Value, ...], tuple]:
        twist, carried = table_static_law(xp, nominal, self.plan, fields, angles, self.kp, self.d)
        steering = []
        for k, i in enumerate(nominal.table.steerable):
            if k == 0 and self.plan == "wheel":
                steering.append(carried)
            else:
                steering.append(steering_rate(xp, self.steering_target, angles[i], self.steering_gain, nominal.params))
        return twist, tuple(steering), state

    def controlled_point(self, pose: np.ndarray, steering_angle: np.ndarray | None = None) -> np.ndarray:
        """P in the world frame [m], (N, 2), from poses (x, y, θ) (N, 3): O_m + d e_θ on the body, O_m + ℓ e(α) +
        d e(ψ) on the carrying wheel (the (1,1) robot: O_m + L e_θ + d n; needs that wheel's β [rad], one per pose,
        the state's first steering angle). Nominal lengths."""
        pose = np.asarray(pose, dtype=np.float64).reshape(-1, 3)
        if self.plan == "wheel" and steering_angle is None:
            raise ValueError(
                f"the {self.robot} robot's controlled point needs the carrying wheel's steering angle β "
                "(the state's first steering angle)"
            )
        beta = 0.0 if steering_angle is None else np.asarray(steering_angle, dtype=np.float64).reshape(-1)
        table, scale, _ = self.geometry.nominal(self.nominal_params)
        wheel = table.wheels[table.steerable[0]] if self.plan == "wheel" else None
        offset_x, offset_y = table_point_offset(np, wheel, beta, scale, self.d)
        cos, sin = np.cos(pose[:, 2]), np.sin(pose[:, 2])
        return np.stack([pose[:, 0] + cos * offset_x - sin * offset_y, pose[:, 1] + sin * offset_x + cos * offset_y],
                        axis=-1)


def static_plan(table: Any) -> str:
    """``"heading"`` (δ_m = 3), ``"body"`` (δ_m = 2), ``"wheel"`` (δ_m = 1, a steerable wheel), or a ValueError."""
    delta_m = table.characteristics.delta_m
    if delta_m == 3:
        return "heading"
    if delta_m == 2:
        return "body"
    if table.steerable:
        return "wheel"
    raise ValueError(
        f"static decoupling needs two outputs, but {table.title} (type {table.characteristics.robot_type}) has "
        "one mobility input and no steerable wheel to carry the controlled point"
    )


def table_point_offset(xp: Any, wheel: Any, beta: Value, scale: Value, d: float) -> tuple[Value, Value]:
    """P − O_m in the robot frame [m]: (d, 0) on the body (``wheel`` None), else ℓ e(α) + d e(α + β + γ)."""
    if wheel is None:
        return d + 0.0 * beta, 0.0 * beta
    psi = wheel.alpha + beta + wheel.gamma
    arm = scale * wheel.ell
    return arm * math.cos(wheel.alpha) + d * xp.cos(psi), arm * math.sin(wheel.alpha) + d * xp.sin(psi)


def table_static_law(
    xp: Any,
    nominal: NominalTable,
    plan: str,
    fields: Mapping[str, Value],
    angles: list[Value],
    kp: float,
    d: float,
) -> tuple[tuple[Value, Value, Value], Value]:
    """(ᵐξ̇ (ᵐẋ [m/s], ᵐẏ [m/s], θ̇ [rad/s]), β̇ of the carrying wheel [rad/s] (0 unless ``plan`` is ``"wheel"``)).

    ``nominal``: the table at the nominal lengths (``agents.table.NominalTable``); ``angles``: every wheel's
    measured β in table order [rad]; ``kp`` K_p [1/s]; ``d`` [m]. See the module docstring for the three plans.
    """
    table, scale = nominal.table, nominal.scale
    wheel = table.wheels[table.steerable[0]] if plan == "wheel" else None
    beta = angles[table.steerable[0]] if plan == "wheel" else 0.0
    px, py = table_point_offset(xp, wheel, beta, scale, d)
    wx = fields["reference_velocity_x"] + kp * (fields["position_error_x"] - px)
    wy = fields["reference_velocity_y"] + kp * (fields["position_error_y"] - py)
    if plan == "heading":
        heading_error = xp.arctan2(fields["heading_error_sin"], fields["heading_error_cos"])
        yaw_rate = fields["reference_yaw_rate"] + kp * heading_error
        return (wx + yaw_rate * py, wy - yaw_rate * px, yaw_rate), 0.0
    columns = kernel_columns(xp, table, angles, scale)
    # M(p) c: P's velocity (robot frame) per unit of each mobility input.
    moved = [[column[0] - column[2] * py, column[1] + column[2] * px] for column in columns]
    if plan == "wheel":
        psi = wheel.alpha + beta + wheel.gamma
        moved.append([-d * xp.sin(psi), d * xp.cos(psi)])
    inputs = least_squares(xp, [[column[0] for column in moved], [column[1] for column in moved]], [wx, wy])
    twist = twist_from_inputs(columns, inputs[: len(columns)])
    return twist, (inputs[1] if plan == "wheel" else 0.0)


def static_determinant(table: Any, plan: str, d: float, angles: list[float]) -> float:
    """det K at the given wheel angles (floats, table order) and unit scale: 1 for ``"heading"``."""
    if plan == "heading":
        return 1.0
    wheel = table.wheels[table.steerable[0]] if plan == "wheel" else None
    beta = angles[table.steerable[0]] if plan == "wheel" else 0.0
    px, py = table_point_offset(math, wheel, beta, 1.0, d)
    columns = kernel_columns(math, table, angles, 1.0)
    moved = [[column[0] - column[2] * py, column[1] + column[2] * px] for column in columns]
    if plan == "wheel":
        psi = wheel.alpha + beta + wheel.gamma
        moved.append([-d * math.sin(psi), d * math.cos(psi)])
    (a, b), (c, e) = moved
    return a * e - b * c


def check_static_plan(table: Any, plan: str, d: float, target: float) -> None:
    """ValueError if K is singular with the steerable wheels at ``target`` [rad] (P on a wheel's axle, say)."""
    angles = [wheel.beta for wheel in table.wheels]
    for i in table.steerable:
        angles[i] = target
    det = static_determinant(table, plan, d, angles)
    if abs(det) < SINGULAR_TOLERANCE:
        raise ValueError(
            f"static decoupling of {table.title} is singular with the steerable wheels at {target} rad and d = {d} m "
            f"(det K = {det:.3g}): the controlled point lies where the robot cannot move it in two directions; "
            "change d or steering_target"
        )
