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

Every type of wheeled robot whose posture model reduces to the unicycle's
------------------------------------------------------------------------
A robot (every robot is a wheel table, ``robot.table``) can move with O_m's
unicycle twist ᵐξ̇ = (V, 0, ω) for every (V, ω) if every fixed wheel allows both e_x and e_θ:
its no-slip row c = (−sin ψ, cos ψ, ℓ cos(β + γ)) has c_x = c_θ = 0, i.e. the wheel sits on
the y_m axis with its plane along x_m (``lyapunov_applies`` checks this numerically,
``agents.table.unicycle_problem``). Swedish wheels and castors add no condition (castors follow). Every
steerable wheel (centre ℓ e(α)) is steered so that its axle passes through the instantaneous
centre of rotation (0, V/ω) of that twist: with φ = β + γ,

    tan φ = (ω ℓ − V sin α) / (V cos α)

(``agents.table.icr_steering_angle``; the division guarded as above, so it needs cos α ≠ 0;
Table 2.1: tan β = L ω / V, (2.36)), through the steering-rate loop of ``agents.steering``.
The Kanayama (V, ω) is the law's twist; the drive rates come from the generic IKM
(``agents.table.drive_commands``). The canonical (3,0), (2,0), (2,1), (1,1) and (1,2) tables all
qualify; a table that does not is refused with a ValueError naming it.

Known answer: on Table 2.1 the generic IKM holds the forward speed V over the period (δ_m = 1),
φ̇3 = V / (r cos β̄) whatever the steering angle, and the ICR angle is β = atan(L ω / V):
the (1,1) law of docs/math.md (tests: 1e-9 rad/s), also before the steering has reached its target.
With δ_m = 2 ((2,0), (2,1)) the twist is fitted to Σ(β) by least squares, so ᵐẏ is dropped
when the (2,1)'s wheel is not yet at its target β = 0.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from agents.base import Controller, Value
from agents.gains import GainRange, search_space
from agents.steering import check_steering_gain, steering_rate
from agents.table import NominalTable, icr_steering_angle, unicycle_problem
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
    """Lyapunov tracking law of O_m's posture (docs/math.md), every table that admits the unicycle twist.

    Args:
        robot, nominal_params, dt, action_low, action_high: see ``Controller``.
        kx, ky, ktheta: K_x [1/s], K_y [1/m²], K_θ [1/s] > 0 (defaults 5.4, 11.3, 44.8).
        min_speed: v_min > 0 [m/s] of the tricycle's low-speed steering form (0.05 m/s).
        steering_gain: k_β of the tricycle's steering loop [1/s] (default 1/dt).
    """

    name = "lyapunov"
    table_robots = True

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
        lyapunov_applies(self.table, raise_error=True)

    def unicycle(self, xp: Any, fields: Mapping[str, Value]) -> tuple[Value, Value]:
        """The Kanayama (V [m/s], ω [rad/s]) of O_m (module docstring)."""
        heading_error = xp.arctan2(fields["heading_error_sin"], fields["heading_error_cos"])
        reference_speed = fields["reference_speed"]
        speed = reference_speed * xp.cos(heading_error) + self.kx * fields["position_error_x"]
        yaw_rate = (
            fields["reference_yaw_rate"]
            + self.ky * reference_speed * sinc(xp, heading_error) * fields["position_error_y"]
            + self.ktheta * heading_error
        )
        return speed, yaw_rate

    def law(
        self, xp: Any, nominal: NominalTable, fields: Mapping[str, Value], angles: list[Value], state: tuple
    ) -> tuple[tuple[Value, Value, Value], tuple[Value, ...], tuple]:
        """The twist (V, 0, ω) and the steering rates toward the ICR angles (module docstring); no state."""
        speed, yaw_rate = self.unicycle(xp, fields)
        table, scale, params = nominal
        steering = tuple(
            steering_rate(
                xp,
                icr_steering_angle(xp, table.wheels[i], speed, yaw_rate, scale, self.min_speed),
                angles[i],
                self.steering_gain,
                params,
            )
            for i in table.steerable
        )
        return (speed, 0.0 * speed, yaw_rate), steering, state


def lyapunov_applies(table: Any, raise_error: bool = False) -> bool:
    """Whether the robot of ``table`` realises the unicycle twist (V, 0, ω) (module docstring).

    ``raise_error``: raise a ValueError naming the table and the wheel instead of returning False.
    """
    problem = unicycle_problem(table)
    if problem is not None and raise_error:
        raise ValueError(f"the Lyapunov law needs the unicycle twist (V, 0, ω) of O_m, but {problem}; use the "
                         "static law")
    return problem is None
