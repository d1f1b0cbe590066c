"""Static decoupling (static state feedback linearisation) of a point P' ahead of O_m.

docs/math.md, both robots, with w = ḣ^d + K_p (h^d − h) the desired velocity of P' = h:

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

``static_law`` is the one definition, elementwise over ``xp`` (``agents.base``); the hybrid
start of ``agents.dynamic_decoupling`` calls it with its own K_p and d. The law has no state.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from agents.base import DEFAULT_OFFSET, Controller, Value, robot_default
from agents.gains import GainRange, search_space
from agents.steering import measured_steering
from mobile_envs.validation import check_positive

# The report's static gains K_p [1/s] (docs/math.md).
STATIC_GAINS = {"diff_drive": 10.0, "tricycle": 5.0}

# What ``mobile-envs tune`` searches (``agents.gains``). K_p: sampled, e_{k+1} = (1 − K_p dt) e_k
# is stable for K_p < 2/dt = 200 s⁻¹ at dt = 0.01 s; the range stops at half that. d: the
# sampled heading loop needs d > V^d dt / 2 (7.5 mm at the random references' 1.5 m/s); O_m's
# error is about d by design, so the range starts a little above that bound.
STATIC_GAIN_RANGE = GainRange("kp", 0.5, 100.0, "1/s")
OFFSET_RANGE = GainRange("d", 0.01, 0.5, "m")
STATIC_SEARCH_SPACE = search_space(STATIC_GAIN_RANGE, OFFSET_RANGE)


class StaticDecoupling(Controller):
    """Static decoupling of P' (docs/math.md); the report's K_p = 10 (2,0) / 5 (1,1), d = 0.15 m.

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
        self.kp = robot_default(self.robot, STATIC_GAINS, kp, "kp", "1/s")
        self.d = check_positive("d (offset of the controlled point P')", d, "m")

    def law(self, xp: Any, params: Any, fields: Mapping[str, Value], state: tuple) -> tuple[Value, Value, tuple]:
        return (*static_law(xp, self.robot, fields, params, self.kp, self.d), state)

    def controlled_point(self, pose: np.ndarray, steering_angle: np.ndarray | None = None) -> np.ndarray:
        """P' in the world frame [m], (N, 2), from poses (x, y, θ) (N, 3): O_m + d e_θ (2,0), O_m + L e_θ + d n
        (1,1, nominal L; needs β [rad], one per pose)."""
        pose = np.asarray(pose, dtype=np.float64).reshape(-1, 3)
        if self.robot == "tricycle" and steering_angle is None:
            raise ValueError("the tricycle's controlled point needs the steering angle β (info['steering_angle'])")
        beta = 0.0 if steering_angle is None else np.asarray(steering_angle, dtype=np.float64).reshape(-1)
        offset_x, offset_y = static_point_offset(self.robot, self.nominal_params, self.d, np.cos(beta), np.sin(beta))
        cos, sin = np.cos(pose[:, 2]), np.sin(pose[:, 2])
        return np.stack([pose[:, 0] + cos * offset_x - sin * offset_y, pose[:, 1] + sin * offset_x + cos * offset_y],
                        axis=-1)


def static_point_offset(robot: str, params: Any, d: float, cos_beta: Value, sin_beta: Value) -> tuple[Value, Value]:
    """P' − O_m in the robot frame [m]: (d, 0) for (2,0), (L + d cos β, d sin β) for (1,1)."""
    if robot == "diff_drive":
        return d, 0.0
    return params.wheelbase + d * cos_beta, d * sin_beta


def static_law(
    xp: Any, robot: str, fields: Mapping[str, Value], params: Any, kp: float, d: float
) -> tuple[Value, Value]:
    """(V [m/s], ω [rad/s]) for (2,0) or (V [m/s], β̇ [rad/s]) for (1,1) of static decoupling.

    ``fields``: the observation's entries by name; ``kp`` K_p [1/s], ``d`` the offset of P' [m].
    """
    if robot == "diff_drive":
        cos = sin = 0.0  # unused: P' − O_m = (d, 0)
    else:
        beta = measured_steering(xp, fields, params)
        cos, sin = xp.cos(beta), xp.sin(beta)
    offset_x, offset_y = static_point_offset(robot, params, d, cos, sin)
    # w in the robot frame: R(θ)ᵀ ḣ^d + K_p R(θ)ᵀ (h^d − P').
    wx = fields["reference_velocity_x"] + kp * (fields["position_error_x"] - offset_x)
    wy = fields["reference_velocity_y"] + kp * (fields["position_error_y"] - offset_y)
    if robot == "diff_drive":
        return wx, wy / d
    along = cos * wx + sin * wy  # w·n
    across = cos * wy - sin * wx  # w·n_⊥
    return cos * along, across / d - sin * along / params.wheelbase
