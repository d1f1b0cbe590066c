"""Static decoupling (static state feedback linearisation) of a point P' ahead of O_m.

MATH.md, both robots, with w = ḣ^d + K_p (h^d − h) the desired velocity of P' = h:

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
constant on a circle, MATH.md "Facts"). Sampled with a zero-order hold at period dt the error
recursion is, to first order in dt, e_{k+1} = (1 − K_p dt) e_k: stable only for K_p dt < 2.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from agents.base import DEFAULT_OFFSET, Controller, robot_default
from mobile_envs.validation import check_positive

Array = np.ndarray

# The report's static gains K_p [1/s] (MATH.md).
STATIC_GAINS = {"diff_drive": 10.0, "tricycle": 5.0}


class StaticDecoupling(Controller):
    """Static decoupling of P' (MATH.md); the report's K_p = 10 (2,0) / 5 (1,1), d = 0.15 m.

    Args:
        robot, nominal_params, dt, action_low, action_high: see ``Controller``.
        kp: K_p > 0 [1/s], default the report's gain for the robot.
        d: offset of P' > 0 [m]: ahead of O_m (2,0), or from the steering wheel's centre
            along the wheel's plane (1,1).

    >>> import gymnasium as gym, mobile_envs
    >>> controller = StaticDecoupling.from_env(gym.make("mobile_envs/DiffDrive-v0"), kp=10.0)
    """

    name = "static"

    def configure(
        self,
        *,
        kp: float | None = None,
        d: float = DEFAULT_OFFSET,
    ) -> None:
        """The law's gains (see the class docstring), validated; called by ``Controller.__init__``."""
        robot = self.robot
        self.kp = robot_default(robot, STATIC_GAINS, kp, "kp", "1/s")
        self.d = check_positive("d (offset of the controlled point P')", d, "m")

    def law(self, fields: dict[str, Array], params: Any) -> tuple[Array, Array]:
        return static_law(self.robot, fields, params, self.kp, self.d)

    def controlled_point(self, pose: Array, steering_angle: Array | None = None) -> Array:
        """P' in the world frame, (N, 2): O_m + d e_θ (2,0), O_m + L e_θ + d n (1,1), nominal L."""
        pose = np.asarray(pose, dtype=np.float64).reshape(-1, 3)
        offset = self.point_offset(steering_angle, self.nominal_params, pose.shape[0])
        cos, sin = np.cos(pose[:, 2]), np.sin(pose[:, 2])
        world = np.stack([cos * offset[:, 0] - sin * offset[:, 1], sin * offset[:, 0] + cos * offset[:, 1]], axis=-1)
        return pose[:, :2] + world

    def point_offset(self, steering_angle: Array | None, params: Any, rows: int) -> Array:
        """P' − O_m in the robot frame, (N, 2): (d, 0) or (L + d cos β, d sin β)."""
        return static_point_offset(self.robot, steering_angle, params, self.d, rows)


def static_point_offset(robot: str, steering_angle: Array | None, params: Any, d: float, rows: int) -> Array:
    """P' − O_m in the robot frame [m], (N, 2): (d, 0) for (2,0), (L + d cos β, d sin β) for (1,1)."""
    if robot == "diff_drive":
        return np.tile([d, 0.0], (rows, 1))
    if steering_angle is None:
        raise ValueError("the tricycle's controlled point needs the steering angle β (info['steering_angle'])")
    beta = np.broadcast_to(np.asarray(steering_angle, dtype=np.float64).reshape(-1), (rows,))
    wheelbase = np.broadcast_to(params.wheelbase, (rows,))
    return np.stack([wheelbase + d * np.cos(beta), d * np.sin(beta)], axis=-1)


def static_law(robot: str, fields: dict[str, Array], params: Any, kp: float, d: float) -> tuple[Array, Array]:
    """(V, ω) for (2,0) or (V, β̇) for (1,1) of static decoupling, from the observation's fields, each (N,)."""
    rows = fields["position_error_x"].shape[0]
    beta = Controller.measured_steering(fields, params) if robot == "tricycle" else None
    offset = static_point_offset(robot, beta, params, d, rows)
    # w in the robot frame: R(θ)ᵀ ḣ^d + K_p R(θ)ᵀ (h^d − P').
    wx = fields["reference_velocity_x"] + kp * (fields["position_error_x"] - offset[:, 0])
    wy = fields["reference_velocity_y"] + kp * (fields["position_error_y"] - offset[:, 1])
    if robot == "diff_drive":
        return wx, wy / d
    cos, sin = np.cos(beta), np.sin(beta)
    along = cos * wx + sin * wy  # w·n
    across = -sin * wx + cos * wy  # w·n_⊥
    return cos * along, across / d - sin * along / params.wheelbase
