"""Lyapunov posture tracking (Kanayama-type), docs/math.md.

With e = (e_x, e_y) = R(θ)ᵀ (h^d − h) (the observation's position error of O_m) and
e_θ = θ^d − θ = atan2(sin e_θ, cos e_θ) (from the observation):

    V = V^d cos e_θ + K_x e_x
    ω = ω^d + K_y V^d sinc(e_θ) e_y + K_θ e_θ,      sinc(a) = sin(a)/a (1 at 0)

(report (1.54) has the wrong sign on V^d cos e_θ). The (1,1) robot reaches ω through its
steering angle, β = atan(L ω / V) (2.36), via the steering-rate loop of ``agents.steering``.

V → 0 in atan(L ω / V): the form used is β_des = atan(L ω V / max(V², v_min²))
(``agents.steering.guarded_inverse``), which
  - equals atan(L ω / V) for |V| ≥ v_min, including V < 0 (reversing, where the geometry
    flips: to turn left backwards the wheel steers right; atan2(L ω, V) would instead give
    an angle beyond ±π/2, outside the steering stops);
  - is continuous through V = 0 and gives β = 0 at standstill, where no steering angle
    produces any ω (ω = V tan β / L): the wheel is not slammed from one stop to the other
    as V changes sign. Below v_min the achieved yaw rate is ω V² / v_min²;
  - is then clipped to the nominal steering stops by the steering loop.
At the seed start (V^d cos e_θ = 0, e = 0) V grows from zero as the reference moves ahead,
and the steering follows as soon as |V| is a fraction of v_min.

The law has no state; it is written once, elementwise over ``xp`` (``agents.base``).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from agents.base import Controller, Value
from agents.gains import GainRange, search_space
from agents.steering import check_steering_gain, guarded_inverse, measured_steering, steering_rate
from mobile_envs.kinematics import sinc
from mobile_envs.validation import check_positive

# The report's gains (docs/math.md): K_x [1/s], K_y [1/m²], K_θ [1/s].
LYAPUNOV_GAINS = {"kx": 5.4, "ky": 11.3, "ktheta": 44.8}

# What ``mobile-envs tune`` searches (``agents.gains``), each over two to three decades around
# the report's gain. K_θ: the sampled heading loop e_{k+1} ≈ (1 − K_θ dt) e_k needs K_θ < 2/dt.
LYAPUNOV_SEARCH_SPACE = search_space(
    GainRange("kx", 0.3, 30.0, "1/s"),
    GainRange("ky", 0.3, 300.0, "1/m^2"),
    GainRange("ktheta", 0.5, 150.0, "1/s"),
)


class Lyapunov(Controller):
    """Lyapunov tracking law of O_m's posture (docs/math.md), both robots.

    Args:
        robot, nominal_params, dt, action_low, action_high: see ``Controller``.
        kx, ky, ktheta: K_x [1/s], K_y [1/m²], K_θ [1/s] > 0 (defaults 5.4, 11.3, 44.8).
        min_speed: v_min > 0 [m/s] of the tricycle's low-speed steering form (0.05 m/s).
        steering_gain: k_β of the tricycle's steering loop [1/s] (default 1/dt).
    """

    name = "lyapunov"

    def configure(
        self,
        *,
        kx: float = LYAPUNOV_GAINS["kx"],
        ky: float = LYAPUNOV_GAINS["ky"],
        ktheta: float = LYAPUNOV_GAINS["ktheta"],
        min_speed: float = 0.05,
        steering_gain: float | None = None,
    ) -> None:
        """The law's gains (see the class docstring), validated; called by ``Controller.__init__``."""
        self.kx = check_positive("kx", kx, "1/s")
        self.ky = check_positive("ky", ky, "1/m^2")
        self.ktheta = check_positive("ktheta", ktheta, "1/s")
        self.min_speed = check_positive("min_speed", min_speed, "m/s")
        self.steering_gain = check_steering_gain(steering_gain, self.dt)

    def law(self, xp: Any, params: Any, fields: Mapping[str, Value], state: tuple) -> tuple[Value, Value, tuple]:
        """(V, ω) (2,0) or (V, β̇) (1,1) of the module docstring; no state."""
        heading_error = xp.arctan2(fields["heading_error_sin"], fields["heading_error_cos"])
        reference_speed = fields["reference_speed"]
        speed = reference_speed * xp.cos(heading_error) + self.kx * fields["position_error_x"]
        yaw_rate = (
            fields["reference_yaw_rate"]
            + self.ky * reference_speed * sinc(xp, heading_error) * fields["position_error_y"]
            + self.ktheta * heading_error
        )
        if self.robot == "diff_drive":
            return speed, yaw_rate, state
        beta_des = xp.arctan(params.wheelbase * guarded_inverse(xp, yaw_rate, speed, self.min_speed))
        measured = measured_steering(xp, fields, params)
        return speed, steering_rate(xp, beta_des, measured, self.steering_gain, params), state
