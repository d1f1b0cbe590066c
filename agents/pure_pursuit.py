"""Pure pursuit from the reference preview, on every table that can make O_m's unicycle twist.

Geometry (Coulter, "Implementation of the pure pursuit path tracking algorithm",
CMU-RI-TR-92-01, 1992; Snider, CMU-RI-TR-09-08, 2009, section 2.2; as in PythonRobotics'
``pure_pursuit.py``): the goal point G = (x_g, y_g) is the reference a lookahead time τ_ℓ
ahead, in the robot frame (``agents.preview``: the preview sample at τ_ℓ, or the linear
blend of the two around it). The arc that leaves O_m along the heading and passes through
G has the curvature

    κ = 2 y_g / ℓ²,      ℓ² = x_g² + y_g²      [1/m]        (= 2 sin α / ℓ, α the bearing of G)

for a goal ahead (x_g ≥ 0, |α| ≤ π/2). For a goal behind the robot (x_g < 0, e.g. a start
facing away from the path) that arc loops round through G, nearly straight away from it when G
is right behind (y_g → 0), and as the robot drives off, ℓ grows and the arc widens: the robot
never turns round. The law turns toward the goal's side on the tighter of the chord's
tightest arc and a turn of radius r_t (``turn_radius``, 0.15 m) scaled by how far behind G is,

    κ = sgn(y_g) max(2 / ℓ, −cos α / r_t),   cos α = x_g / ℓ      (x_g < 0; sgn(0) = +1: left),

which joins the first form continuously at x_g = 0 (|y_g| = ℓ there, κ = ±2/ℓ) and is ±1/r_t
for a goal right behind: the "rotate toward the path first" of practical pure pursuit
(Macenski et al., "Regulated pure pursuit for robot path tracking", Autonomous Robots 47, 2023),
on an arc every type can make (the (1,1) and (1,2) robots' tightest arcs, tan β_max / ℓ = 14.5
and 29 1/m at the 1.4 rad stops, are tighter than 1/r_t = 6.7 1/m).

The speed keeps the reference's timing (``agents.preview.timing_speed``),

    V = max(0, V^d + k_v s max(0, cos e_θ)),   s = e_x cos e_θ + e_y sin e_θ      [m/s],

s the along-track error measured along the reference's heading, so that a robot facing away
from the path drives forward at V^d and turns round instead of backing along it.

The robot follows the arc (``follow_curvature``, shared with ``agents.stanley``): the
body twist ᵐξ̇ = (V, 0, ω = V κ) of O_m, through the generic IKM
(``agents.table.drive_commands``), with every steerable wheel steered toward the angle that
puts its axle through the arc's centre, the instantaneous centre of rotation (0, 1/κ)
(``curvature_steering_angle``): with the wheel's centre at ℓ_i e(α_i) and φ = β + γ,

    tan φ = (κ ℓ_i − sin α_i) / cos α_i                                  [rad]

(the ICR angle of ``agents.table.icr_steering_angle`` with ω/V = κ, which needs no division
by V), at a bounded rate (the loop of ``agents.steering``: |β̇| ≤ β̇_max, the stops). Per type:

- (2,0) (DiffDrive-v0): ω = V κ, φ̇1,2 = (V ± L ω)/r;
- (3,0) (Omni-v0): tracked as a unicycle, ᵐẏ = 0. Pure pursuit's arc is defined by the
  heading (it leaves O_m along e_θ), so the heading is held on the direction of travel and
  converges with it to the path's tangent; on the project's references θ^d is that tangent
  (h^d's direction of motion), so e_θ → 0 with the position error. The omnidirectional
  freedom is left unused: the heading is not held on θ^d by a separate P term, which would
  turn the body away from the arc that the law's geometry assumes;
- (2,1) (SteerCastor-v0): the steerable wheel sits at O_m (ℓ = 0), so its ICR angle is 0:
  the wheel is held straight and the robot is the (2,0) unicycle, Σ = [e_x, e_θ];
- (1,1) (Tricycle-v0, Table 2.1): tan β = L κ (= 2 L sin α / ℓ, Snider eq. 2.5); the IKM
  holds ᵐẋ = V (δ_m = 1) and the executed yaw rate is the measured angle's, V tan β̄ / L;
- (1,2) (DoubleSteer-v0): front and rear wheels at ±L/2 steer to tan β = ±κ L/2.

ℓ² → 0 (the goal on the robot, e.g. after a stop) is guarded: κ = 2 y_g / max(ℓ², ℓ_min²)
ahead (continuous, tends to 0 with ℓ), ℓ → max(ℓ, ℓ_min) behind.

What it gives on a circle (the tests check both): with the goal on the reference (τ_ℓ a
preview time) a robot on the reference, at its pace, is a fixed point: the arc through O_m
and G *is* the circle, so the steady cross-track error is 0 for every lookahead and every
type. A model error ε that scales every length of the nominal model (the (2,0) robot's r and
L; every length of a table robot, ``WheeledParams.scale``) makes the executed curvature
(1 + ε) κ (twist types: ω = ω_c, V = V_c/(1 + ε); steered types: tan β = (1 + ε) ℓ κ on a
wheel of true arm ℓ) and the speed V_c/(1 + ε); the robot then settles on a concentric
circle of radius ρ with a lag angle δ behind h^d solving

    (1 + ε) ρ ω^d = V^d + k_v ρ sin δ cos δ                    (speed: s = ρ sin δ, e_θ = δ)
    2 (1 + ε) ρ (ρ − R cos Δ) = R² + ρ² − 2 R ρ cos Δ,  Δ = δ + ω^d τ_ℓ   (curvature)

so its cross-track error R − ρ grows with the lookahead: 2.8 mm at τ_ℓ = 0.3 s (the default),
6.8 mm at 0.5 s and 24 mm at 1 s on the seed circle with ε = +10 % and k_v = 2 (the lag is
e_x = R sin δ ≈ ε V^d / k_v, 4.9 cm). The tricycle's nominal model errs in r and a only, so
its curvature stays exact and only the lag remains.

The law has no state; it is written once, elementwise over ``xp`` (``agents.base``).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from agents.base import Controller, Value
from agents.gains import GainRange, search_space
from agents.preview import bracket, check_lookahead, reference_at, timing_speed
from agents.steering import check_steering_gain, steering_rate
from agents.table import NominalTable, curvature_steering_angle, unicycle_problem
from mobile_envs.validation import check_positive

DEFAULT_LOOKAHEAD = 0.3  # τ_ℓ [s]: ℓ ≈ V^d τ_ℓ = 0.3 m on the seed circle
DEFAULT_SPEED_GAIN = 2.0  # k_v [1/s]
DEFAULT_TURN_RADIUS = 0.15  # r_t [m] of the turn toward a goal behind (module docstring)

# What ``mobile-envs tune`` searches (``agents.gains``). τ_ℓ: from 5 samples of dt = 0.01 s (a
# goal that close makes κ = 2 y_g/ℓ² a high-gain lateral loop) to the default preview's last
# time, 1 s (``check_lookahead`` refuses more). k_v: the timing loop ṡ = −k_v s, sampled,
# needs k_v < 2/dt = 200 1/s; the range stops at half that (a 20-trial study on the tricycle
# chose 19.6 1/s, at the edge of a first range to 20 1/s: the lag ε V^d / k_v of a model
# error ε dominates the random references' error).
LOOKAHEAD_RANGE = GainRange("lookahead_time", 0.05, 1.0, "s")
SPEED_GAIN_RANGE = GainRange("speed_gain", 0.2, 100.0, "1/s")
PURE_PURSUIT_SEARCH_SPACE = search_space(LOOKAHEAD_RANGE, SPEED_GAIN_RANGE)


class PurePursuit(Controller):
    """Pure pursuit of the preview's point τ_ℓ ahead (module docstring), every table that makes the unicycle twist.

    Args:
        robot, nominal_params, dt, action_low, action_high, layout: see ``Controller``; the
            layout must hold the reference preview (env keyword ``reference_preview``).
        lookahead_time: τ_ℓ [s] in (0, last preview time] (default 0.3 s).
        speed_gain: k_v > 0 [1/s] of the timing law (``agents.preview.timing_speed``, default 2).
        min_chord: ℓ_min > 0 [m] of the curvature's guard (default 0.01 m).
        turn_radius: r_t > 0 [m] of the turn toward a goal behind the robot (default 0.15 m).
        steering_gain: k_β of the steerable wheels' loop [1/s] (default 1/dt).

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
        turn_radius: float = DEFAULT_TURN_RADIUS,
        steering_gain: float | None = None,
    ) -> None:
        """The law's parameters (see the class docstring), validated; called by ``Controller.__init__``."""
        geometric_applies(self.table, "pure pursuit", raise_error=True)
        self.lookahead_time = check_lookahead("lookahead_time", lookahead_time, self.layout, self.name)
        self._goal = bracket(self.layout, self.lookahead_time)
        self.speed_gain = check_positive("speed_gain", speed_gain, "1/s")
        self.min_chord = check_positive("min_chord", min_chord, "m")
        self.turn_radius = check_positive("turn_radius", turn_radius, "m")
        self.steering_gain = check_steering_gain(steering_gain, self.dt)

    def curvature(self, xp: Any, fields: Mapping[str, Value]) -> Value:
        """κ [1/m]: 2 y_g / max(ℓ², ℓ_min²), the arc from O_m through the goal point, for a goal ahead (x_g ≥ 0);
        sgn(y_g) max(2 / ℓ, −x_g / (ℓ r_t)) (ℓ at least ℓ_min) toward the goal's side for one behind (module
        docstring)."""
        x, y, _, _ = reference_at(xp, fields, self._goal)
        chord = xp.maximum(x * x + y * y, self.min_chord * self.min_chord)
        length = xp.sqrt(chord)
        behind = xp.maximum(2.0, -x / self.turn_radius) / length
        return xp.where(x >= 0.0, 2.0 * y / chord, xp.where(y >= 0.0, behind, -behind))

    def law(
        self, xp: Any, nominal: NominalTable, fields: Mapping[str, Value], angles: list[Value], state: tuple
    ) -> tuple[tuple[Value, Value, Value], tuple[Value, ...], tuple]:
        """The twist (V, 0, V κ) and the steering rates toward the ICR angles of κ (``follow_curvature``); no state."""
        speed = timing_speed(xp, fields, self.speed_gain)
        twist, steering = follow_curvature(xp, nominal, speed, self.curvature(xp, fields), angles, self.steering_gain)
        return twist, steering, state


# -- what pure pursuit and Stanley share: following an arc of O_m on any table ------------------------


def geometric_applies(table: Any, law: str = "pure pursuit", raise_error: bool = False) -> bool:
    """Whether ``table``'s robot can follow an arc of O_m along its heading: every fixed wheel allows the unicycle
    twist (V, 0, V κ) (``agents.table.unicycle_obstacle``) and every steerable wheel's ICR angle
    tan φ = (κ ℓ − sin α)/cos α exists (cos α ≠ 0). All five canonical tables qualify.

    ``raise_error``: a ValueError naming ``law``, the table and the wheel instead of False.
    """
    problem = unicycle_problem(table)
    if problem is not None and raise_error:
        raise ValueError(
            f"the {law} law follows an arc of O_m along its heading (the unicycle twist (V, 0, V κ)), but {problem}; "
            "agents.controllers_for(robot) lists the laws that drive it"
        )
    return problem is None


def follow_curvature(
    xp: Any, nominal: NominalTable, speed: Value, curvature: Value, angles: list[Value], steering_gain: float
) -> tuple[tuple[Value, Value, Value], tuple[Value, ...]]:
    """(ᵐξ̇, β̇ per steerable wheel) that follow O_m's arc of curvature κ [1/m] at the speed V [m/s].

    ᵐξ̇ = (V, 0, V κ) [m/s, m/s, rad/s]: the twist types realise it as given (the (2,1)'s wheel, at O_m, is held at
    its ICR angle 0); on the δ_m = 1 types the IKM keeps only ᵐẋ = V and the yaw rate is the steering's. Each
    steerable wheel i is steered toward ``curvature_steering_angle`` by β̇_i = clip(k_β (β_i^des − β_i), ±β̇_max)
    (``agents.steering.steering_rate``; the target clipped to the nominal stops)."""
    table, scale, params = nominal
    steering = tuple(
        steering_rate(xp, curvature_steering_angle(xp, table.wheels[i], curvature, scale), angles[i], steering_gain,
                      params)
        for i in table.steerable
    )  # fmt: skip
    return (speed, 0.0 * speed, speed * curvature), steering
