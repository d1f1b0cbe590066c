"""Pure pursuit from the reference preview: the (2,0) and (1,1) forms (``agents.table.drive_form``).

Geometry (Coulter, "Implementation of the pure pursuit path tracking algorithm",
CMU-RI-TR-92-01, 1992; Snider, CMU-RI-TR-09-08, 2009, section 2.2; as in PythonRobotics'
``pure_pursuit.py``): the goal point G = (x_g, y_g) is the reference a lookahead time τ_ℓ
ahead, in the robot frame (``agents.preview``: the preview sample at τ_ℓ, or the linear
blend of the two around it). The arc that leaves O_m along the heading and passes through
G has the curvature

    κ = 2 y_g / ℓ²,      ℓ² = x_g² + y_g²      [1/m]        (= 2 sin α / ℓ, α the bearing of G)

The speed keeps the reference's timing (``agents.preview.timing_speed``),

    V = V^d + k_v e_x      [m/s],

and the robot follows the arc:

- (2,0): ω = V κ, through the IKM φ̇1,2 = (V ± L ω)/r (``agents.base``);
- (1,1): the steering angle of a bicycle whose rear axle is O_m, β = atan(L κ)
  (= atan(2 L sin α / ℓ), Snider eq. 2.5), through the steering-rate loop of
  ``agents.steering``.

ℓ² → 0 (the goal on the robot, e.g. after a stop) is guarded: κ = 2 y_g / max(ℓ², ℓ_min²),
which is continuous and tends to 0 with ℓ.

What it gives on a circle (the tests check both): with the goal on the reference (τ_ℓ a
preview time) a robot on the reference, at its pace, is a fixed point: the arc through O_m
and G *is* the circle, so the steady cross-track error is 0 for every lookahead. A model
error ε of the (2,0) robot's wheel radius and track makes the executed curvature (1 + ε) κ
and the speed V_c/(1 + ε); the robot then settles on a concentric circle of radius ρ with
a lag angle δ behind h^d solving

    (1 + ε) ρ ω^d = V^d + k_v R sin δ                          (speed)
    2 (1 + ε) ρ (ρ − R cos Δ) = R² + ρ² − 2 R ρ cos Δ,  Δ = δ + ω^d τ_ℓ   (curvature)

so its cross-track error R − ρ grows with the lookahead: 2.8 mm at τ_ℓ = 0.3 s (the default),
6.8 mm at 0.5 s and 24 mm at 1 s on the seed circle with ε = +10 % and k_v = 2 (the lag is
e_x = R sin δ ≈ ε V^d / k_v, 4.9 cm). The tricycle's IKM holds only r, so its curvature stays
exact and only the lag remains.

The law has no state; it is written once, elementwise over ``xp`` (``agents.base``).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from agents.base import Controller, Value
from agents.preview import bracket, check_lookahead, reference_at, timing_speed
from agents.steering import check_steering_gain, steering_rate
from agents.table import NominalTable, check_form
from mobile_envs.validation import check_positive

DEFAULT_LOOKAHEAD = 0.3  # τ_ℓ [s]: ℓ ≈ V^d τ_ℓ = 0.3 m on the seed circle
DEFAULT_SPEED_GAIN = 2.0  # k_v [1/s]
# The tables the law is written for (agents.table.drive_form): the (2,0) and (1,1) forms above.
FORMS = ("unicycle", "bicycle")


class PurePursuit(Controller):
    """Pure pursuit of the preview's point τ_ℓ ahead (module docstring), the (2,0) and (1,1) forms.

    Args:
        robot, nominal_params, dt, action_low, action_high, layout: see ``Controller``; the
            layout must hold the reference preview (env keyword ``reference_preview``).
        lookahead_time: τ_ℓ [s] in (0, last preview time] (default 0.3 s).
        speed_gain: k_v > 0 [1/s] of the timing law V = V^d + k_v e_x (default 2).
        min_chord: ℓ_min > 0 [m] of the curvature's guard (default 0.01 m).
        steering_gain: k_β of the tricycle's steering loop [1/s] (default 1/dt).

    >>> import gymnasium as gym, mobile_envs
    >>> env = gym.make("mobile_envs/Tricycle-v0", reference_preview=True)
    >>> controller = PurePursuit.from_env(env, lookahead_time=0.3)
    """

    name = "pure_pursuit"

    def configure(
        self,
        *,
        lookahead_time: float = DEFAULT_LOOKAHEAD,
        speed_gain: float = DEFAULT_SPEED_GAIN,
        min_chord: float = 0.01,
        steering_gain: float | None = None,
    ) -> None:
        """The law's parameters (see the class docstring), validated; called by ``Controller.__init__``."""
        self.lookahead_time = check_lookahead("lookahead_time", lookahead_time, self.layout, self.name)
        self._goal = bracket(self.layout, self.lookahead_time)
        self.speed_gain = check_positive("speed_gain", speed_gain, "1/s")
        self.min_chord = check_positive("min_chord", min_chord, "m")
        self.steering_gain = check_steering_gain(steering_gain, self.dt)
        self.form = check_form("pure pursuit", self.table, FORMS)

    def curvature(self, xp: Any, fields: Mapping[str, Value]) -> Value:
        """κ = 2 y_g / max(ℓ², ℓ_min²) [1/m] of the arc from O_m through the goal point."""
        x, y, _, _ = reference_at(xp, fields, self._goal)
        chord = xp.maximum(x * x + y * y, self.min_chord * self.min_chord)
        return 2.0 * y / chord

    def law(
        self, xp: Any, nominal: NominalTable, fields: Mapping[str, Value], angles: list[Value], state: tuple
    ) -> tuple[tuple[Value, Value, Value], tuple[Value, ...], tuple]:
        """The twist (V, 0, ω = V κ) (``"unicycle"``) or (V, 0, 0) and β̇ toward β = atan(L κ) (``"bicycle"``: the
        IKM holds ᵐẋ = V); no state."""
        speed = timing_speed(xp, fields, self.speed_gain)
        curvature = self.curvature(xp, fields)
        zero = 0.0 * speed
        if self.form == "unicycle":
            return (speed, zero, speed * curvature), (), state
        table = nominal.table
        steer = table.steerable[0]
        beta_des = xp.arctan(nominal.scale * table.wheels[steer].ell * curvature)
        rate = steering_rate(xp, beta_des, angles[steer], self.steering_gain, nominal.params)
        return (speed, zero, zero), (rate,), state
