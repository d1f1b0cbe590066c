"""Dynamic decoupling (dynamic state feedback linearisation) of O_m, on every type of wheeled robot.

The output is h = O_m (world frame); its second derivative is made w (docs/math.md,
"Dynamic decoupling on every type"):

    w = ḧ^d + K_d (ḣ^d − ḣ) + K_p (h^d − h),   so that  ë + K_d ė + K_p e = 0,  e = h^d − h.

In the robot frame R(θ)ᵀ (h^d − h) = e (the observation's position error), R(θ)ᵀ ḣ^d and R(θ)ᵀ ḧ^d
are observed, and R(θ)ᵀ ḣ = (ᵐẋ, ᵐẏ) is the measured velocity of O_m (``speed``, and
``lateral_speed`` where the robot has it, else 0). With the table's kernel ᵐξ̇ = Σ(β_s) u_m
(``mobile_envs.wheels.kernel_columns``), one plan per δ_m, read from the table (``dynamic_plan``):

``"velocity"`` (δ_m = 3, (3,0)): Σ = I, O_m's velocity v = (ᵐẋ, ᵐẏ) is an input, and the static law
    already decouples O_m (ḣ = R(θ) v: the decoupling matrix is the rotation R(θ), never singular).
    The dynamic law extends both components, v a controller state with v̇ = R(θ)ᵀ w − θ̇ J v
    (J the rotation by π/2), so ḧ = R(θ) (v̇ + θ̇ J v) = w: decoupling matrix R(θ), det 1, no
    singularity, at V = 0 either. The heading, a third output of relative degree 1, is the
    static law's: θ̇ = ω^d + K_d e_θ.
``"turn"`` (δ_m = 2, (2,0), (2,1)): the robot is asked O_m's unicycle twist (V, 0, ω), which Σ(β_s)
    contains with the steerable wheels at their ICR angles (``agents.table.icr_steering_angle``;
    (2,1): the wheel at O_m, β = 0, Σ = [e_x, e_θ]). ḣ = V e_θ, ḧ = V̇ e_θ + V ω e_⊥: inputs (V̇, ω)
    after extending V, decoupling matrix diag(1, V) in the robot frame, det V:
    V̇ = w_x,  ω = w_y / V.
``"steer"`` (δ_m = 1, (1,1), (1,2)): Σ's one column has no steering-free rotation; with ᵐẋ = V held
    (the IKM's choice), ᵐξ̇ = V (1, λ(β_s), κ(β_s)), λ = Σ_y / Σ_x, κ = Σ_θ / Σ_x [1/m] the path's
    curvature. The steerable wheels at the ICR angles of the unicycle twist per unit speed
    (1, 0, κ) give λ = 0 and that κ (``curvature_steering_angle``; δ_s = 2 uses the second
    steering DOF to hold λ = 0). ḧ = V̇ e_θ + V² κ e_⊥: inputs (V̇, κ), decoupling matrix
    diag(1, V²), det V²: V̇ = w_x,  κ = w_y / V². Table 2.1: κ = tan β / L, the report's
    tan β = L w_y / V²; (1,2) canonical: tan β_front = κ L/2, β_rear = −β_front.

The report's two robots ((2,0): V̇ = w·e_θ, ω = (w·e_⊥)/V; (1,1): tan β = L (w·e_⊥)/V²; report
(1.29), (1.31), (1.33)–(1.34) and (2.31) are wrong; these are docs/math.md's) are the "turn"
plan on the (2,0) table and the "steer" plan on Table 2.1: the same actions, to round-off, as
the hand-written law this module had before (tests/agents/reference_dynamic_decoupling.py).

The V of the decoupling matrix is the robot's speed, so both the damping and the divisions use
the measured V_meas, while the integrator holds the commanded, nominal V. With a model error
the plant gives V_meas = V_c / (1 + ε) (r 1 + ε too large), but the lateral acceleration is
still exactly w·e_⊥: (2,0) V_meas ω = w·e_⊥ (ω is exact when r and L scale alike); (1,1)
V_meas² tan β / L = w·e_⊥. Only the longitudinal channel sees the error, V̇ = w·e_θ / (1 + ε),
and the integrator absorbs it, so on a circle the errors go to zero (ḧ = diag(1/(1+ε), 1) w
in the robot frame); dividing by the integrator's V instead would leave ḧ_⊥ = w_⊥ / (1+ε)
((1+ε)² for the tricycle) and a steady error at ω^d in the world frame.
The integrator is advanced by one explicit Euler step per control period,
V ← V + dt V̇, and the new V is the one commanded over the period. It is held within
±V_max (``agents.table.top_speed``: r φ̇_max on the two robots; both components on δ_m = 3)
against wind-up. Steering angles are reached through the steering-rate loop of ``agents.steering``.

The "turn" and "steer" plans are singular at V = 0 (the "velocity" plan is not, but runs the same
starts so that every type has both laws). Choices (``start``):

``"kick"`` (the report's): for the first ``kick_duration`` = 0.1 s of an episode an open-loop
    command, V = V^d straight ahead (ω = 0; the steerable wheels to their straight-ahead ICR
    angle, κ = 0), then dynamic decoupling with the integrator at that V (ᵐẏ = 0).
``"hybrid"`` (default, the report's proposal): static decoupling (``agents.static_decoupling``,
    its K_p and d; the wheels that do not carry P steered to 0) until the measured speed is large
    enough, V_along ≥ κ_s |V^d| with κ_s = ``switch_fraction`` = 0.5 and V_along the measured
    speed along the reference (V_meas sign V^d; on δ_m = 3 the measured velocity's component
    along ḣ^d): moving along the reference, not backing away from it (the static law backs up at
    the seed start); then dynamic decoupling with the integrator initialised at the last
    commanded velocity, so V has no jump. Back to static decoupling if, with the reference moving
    (|V^d| ≥ v_min), V_along drops below κ_s |V^d| / 2 (hysteresis): the dynamic law is
    singular as V passes through zero and, past it, ends up tracking h^d backwards (heading
    error π, as the report notes "the platform might move in reverse"); the static law turns
    the robot round and hands over again (that hand-back does jump in V). A reference with
    V^d = 0 from the start is tracked by the static law throughout; one that stops
    (V^d → 0) stays with the dynamic law.

Away from the start, V may still pass near zero (the seed-stop reference: after the abrupt
stop the robot brakes, overshoots the final point along its heading, and backs onto it, V
changing sign on the way). There the divisions by V_meas are guarded below v_min = ``min_speed``
(0.05 m/s): ω = (w·e_⊥) V / max(V², v_min²) and κ = (w·e_⊥) / max(V², v_min²), which are
the exact law for |V| ≥ v_min and fade the lateral acceleration V ω = (w·e_⊥) V²/v_min² to zero
as the robot stops. A stopped robot cannot move O_m sideways, so the guard gives up the
lateral correction at standstill (the longitudinal loop V̇ = w·e_θ still brings O_m onto the
final point along its heading) instead of spinning without bound.

The law's state is explicit, a ``DynamicState`` per batch row (or one of floats): the
integrator V (and ᵐẏ on δ_m = 3), the phase flag (past the start phase) and the step count
since the episode began. ``DynamicDecoupling.law(xp, params, fields, state)`` returns the new
state with the command; ``initial_state`` gives the one of a new episode (``agents.base``).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any, NamedTuple

import numpy as np

from agents.base import DEFAULT_OFFSET, Controller, Value, default_gain
from agents.gains import GainRange, search_space
from agents.lyapunov import lyapunov_applies
from agents.static_decoupling import (
    OFFSET_RANGE,
    STATIC_GAIN_RANGE,
    STATIC_GAINS,
    check_static_plan,
    static_plan,
    table_static_law,
)
from agents.steering import check_steering_gain, guarded_inverse, steering_rate
from agents.table import NominalTable, curvature_steering_angle, icr_steering_angle, top_speed, unicycle_obstacle
from mobile_envs.backend import scalar
from mobile_envs.validation import check_choice, check_positive, check_range

# The report's dynamic gains (K_p [1/s²], K_d [1/s]): its (2,0) pair where ω (or v) is an input (δ_m ≥ 2), its
# (1,1) pair where the curvature comes through the steering (δ_m = 1) (docs/math.md).
DYNAMIC_GAINS = {"velocity": (20.0, 10.0), "turn": (20.0, 10.0), "steer": (25.0, 10.0)}
# The plans by δ_m (module docstring).
PLANS = {3: "velocity", 2: "turn", 1: "steer"}
STARTS = ("hybrid", "kick")
NOT_DEFINED = (
    "not defined: O_m cannot move with the unicycle twist (V, 0, ω) on this table (a fixed wheel's axle misses "
    "O_m, or a steerable wheel has cos α = 0), the output the dynamic extension is written for"
)
"""Why ``dynamic_applies`` is False (``agents.NOT_DRIVEN``); none of the five canonical tables."""

# What ``mobile-envs tune`` searches (``agents.gains``): the kick start (``dynamic``) tunes
# (K_p, K_d); the hybrid also its static phase (K_p, d, as ``StaticDecoupling``) and the switch
# fraction κ (linear: it is a fraction, not a rate).
KICK_SEARCH_SPACE = search_space(GainRange("kp", 1.0, 400.0, "1/s^2"), GainRange("kd", 0.5, 60.0, "1/s"))
HYBRID_SEARCH_SPACE = {
    **KICK_SEARCH_SPACE,
    "static_kp": dataclasses.replace(STATIC_GAIN_RANGE, name="static_kp"),
    "d": OFFSET_RANGE,
    "switch_fraction": GainRange("switch_fraction", 0.1, 1.0, log=False),
}


class DynamicState(NamedTuple):
    """The dynamic law's state, one value per batch row (a pytree for JAX)."""

    speed: Value  # the integrator V = ᵐẋ [m/s] (nominal model): the V commanded over the last period
    lateral: Value  # the integrator ᵐẏ [m/s] of the "velocity" plan (δ_m = 3); 0 on the other plans
    dynamic: Value  # bool: past the start phase (dynamic decoupling in charge)
    steps: Value  # control periods since the episode began (an exact integer, as a float)


def dynamic_plan(table: Any) -> str:
    """``"velocity"`` (δ_m = 3), ``"turn"`` (δ_m = 2) or ``"steer"`` (δ_m = 1) (module docstring), or a ValueError
    naming why the table has none: δ_m ≤ 2 needs O_m's unicycle twist (``agents.lyapunov.lyapunov_applies``)."""
    delta_m = table.characteristics.delta_m
    if delta_m == 3:
        return "velocity"
    if delta_m in PLANS and lyapunov_applies(table) and (delta_m == 2 or table.steerable):
        return PLANS[delta_m]
    obstacle = unicycle_obstacle(table)
    where = f"{table.label(obstacle[0])} is not on the y_m axis with its plane along x_m" if obstacle else (
        "a steerable wheel has cos α = 0")  # fmt: skip
    raise ValueError(
        f"dynamic decoupling is not defined on {table.title} (type {table.characteristics.robot_type}): O_m cannot "
        f"move with the unicycle twist (V, 0, ω), the output the dynamic extension is written for ({where}); "
        "agents.controllers_for(robot) lists the laws that drive it"
    )


def dynamic_applies(table: Any) -> bool:
    """Whether ``dynamic_plan`` has a plan for ``table`` (the kick start drives it)."""
    try:
        dynamic_plan(table)
    except ValueError:
        return False
    return True


def hybrid_applies(table: Any) -> bool:
    """Whether the hybrid start drives ``table``: a dynamic plan, and the static law of its start phase
    (``agents.static_decoupling``, d = 0.15 m, the other wheels at 0 rad) is regular."""
    if not dynamic_applies(table):
        return False
    try:
        check_static_plan(table, static_plan(table), DEFAULT_OFFSET, 0.0)
    except ValueError:
        return False
    return True


def decoupling_matrix(plan: str, theta: float, speed: float) -> np.ndarray:
    """The 2×2 map from the extended inputs to ḧ (world frame) at heading θ [rad] and speed V [m/s]:
    R(θ) ("velocity", inputs v̇), R(θ) diag(1, V) ("turn", (V̇, ω)), R(θ) diag(1, V²) ("steer", (V̇, κ));
    det 1, V, V² (module docstring)."""
    check_choice("plan", plan, tuple(DYNAMIC_GAINS))
    rotation = np.array([[math.cos(theta), -math.sin(theta)], [math.sin(theta), math.cos(theta)]])
    second = {"velocity": 1.0, "turn": speed, "steer": speed * speed}[plan]
    return rotation @ np.diag([1.0, second])


class DynamicDecoupling(Controller):
    """Dynamic decoupling of O_m (docs/math.md) with a kick or a static-to-dynamic hybrid start, every type.

    Args:
        robot, nominal_params, dt, action_low, action_high: see ``Controller``.
        kp, kd: K_p [1/s²], K_d [1/s] > 0; default the report's (20, 10) where ω or v is an input
            (δ_m ≥ 2: (3,0), (2,0), (2,1)) and (25, 10) where the curvature comes through the
            steering (δ_m = 1: (1,1), (1,2)). On δ_m = 3 K_d is also the heading loop's rate.
        start: ``"hybrid"`` (default) or ``"kick"`` (see the module docstring).
        static_kp, d: the hybrid's static phase, K_p [1/s] and offset [m] (defaults as
            ``StaticDecoupling``).
        switch_fraction: κ_s in (0, 1]: the hybrid switches once V_along ≥ κ_s |V^d|.
        kick_duration: the kick's open-loop time [s] (0.1 s, the report's): the first
            ⌈kick_duration / dt⌉ control periods of an episode.
        min_speed: v_min > 0 [m/s] of the low-speed guard.
        steering_gain: k_β of the steering loop [1/s] (default 1/dt).
    """

    name = "hybrid"

    def configure(
        self,
        *,
        kp: float | None = None,
        kd: float | None = None,
        start: str = "hybrid",
        static_kp: float | None = None,
        d: float = DEFAULT_OFFSET,
        switch_fraction: float = 0.5,
        kick_duration: float = 0.1,
        min_speed: float = 0.05,
        steering_gain: float | None = None,
    ) -> None:
        """The law's gains (see the class docstring), validated; called by ``Controller.__init__``."""
        self.plan = dynamic_plan(self.table)
        default_kp, default_kd = DYNAMIC_GAINS[self.plan]
        self.kp = check_positive("kp", default_kp if kp is None else kp, "1/s^2")
        self.kd = check_positive("kd", default_kd if kd is None else kd, "1/s")
        self.start = check_choice("start", start, STARTS)
        self.static_plan = static_plan(self.table)
        self.static_kp = default_gain(STATIC_GAINS, self.static_plan, static_kp, "static_kp", "1/s")
        self.d = check_positive("d (offset of the hybrid's static point P')", d, "m")
        if self.start == "hybrid":
            check_static_plan(self.table, self.static_plan, self.d, 0.0)
        self.switch_fraction = check_range("switch_fraction", switch_fraction, 0.0, 1.0, low_inclusive=False)
        self.kick_duration = check_range("kick_duration", kick_duration, 0.0, np.inf, "s", high_inclusive=False)
        # The kick lasts while k dt < kick_duration (to 1e-9 s): an integer count, exact in float32 too.
        self.kick_steps = max(0, math.ceil((self.kick_duration - 1e-9) / self.dt))
        self.min_speed = check_positive("min_speed", min_speed, "m/s")
        self.steering_gain = check_steering_gain(steering_gain, self.dt)
        # O_m's measured lateral speed ᵐẏ, where the robot can move sideways (else 0).
        self.lateral_field = "lateral_speed" if "lateral_speed" in self.layout.names else None
        # The kick's angles: the steerable wheels straight ahead (κ = 0: tan φ = −tan α, whatever the lengths).
        wheels = [self.table.wheels[i] for i in self.table.steerable]
        self.straight_angles = tuple(curvature_steering_angle(scalar, wheel, 0.0, 1.0) for wheel in wheels)
        self.name = "hybrid" if self.start == "hybrid" else "dynamic"

    def initial_state(self, xp: Any, zero: Value) -> DynamicState:
        """A new episode: V = ᵐẏ = 0, start phase, step count 0 (``zero`` sets the type and shape)."""
        return DynamicState(speed=zero, lateral=zero, dynamic=zero != zero, steps=zero)

    def law(
        self, xp: Any, nominal: NominalTable, fields: Mapping[str, Value], angles: list[Value], state: DynamicState
    ) -> tuple[tuple[Value, Value, Value], tuple[Value, ...], DynamicState]:
        """The twist ᵐξ̇ and the steering rates (table order) of the module docstring, and the state after this
        period: (v, θ̇) ("velocity"), (V, 0, ω) ("turn"), (V, 0, V κ) with the wheels to their ICR angles
        ("steer": the IKM holds ᵐẋ = V)."""
        table, scale, params = nominal
        plan = self.plan
        velocity = plan == "velocity"
        reference_speed = fields["reference_speed"]
        measured_speed = fields["speed"]
        measured_lateral = fields[self.lateral_field] if self.lateral_field else 0.0
        limit = top_speed(xp, self.geometry, nominal)  # V_max = r φ̇_max on the two robots
        wheels = [table.wheels[i] for i in table.steerable]
        measured = [angles[i] for i in table.steerable]

        def steer_to(targets: list[Value]) -> list[Value]:
            return [steering_rate(xp, target, beta, self.steering_gain, params)
                    for target, beta in zip(targets, measured, strict=True)]  # fmt: skip

        # The start phase: its twist, its steering rates, whether dynamic decoupling is in charge, the integrator.
        if self.start == "kick":
            dynamic = state.steps >= self.kick_steps
            # The first dynamic step starts the integrator at the kick's velocity, (V^d, 0).
            speed_in = xp.where(state.dynamic, state.speed, reference_speed)
            lateral_in = xp.where(state.dynamic, state.lateral, 0.0 * reference_speed) if velocity else 0.0
            start_twist = (reference_speed, 0.0, 0.0)  # straight ahead: ω = 0, the wheels at κ = 0
            start_steering = steer_to(list(self.straight_angles))
        else:
            if velocity:  # the measured velocity's component along ḣ^d (|ḣ^d| = |V^d|)
                size = xp.abs(reference_speed)
                projected = measured_speed * fields["reference_velocity_x"] + measured_lateral * fields[
                    "reference_velocity_y"]  # fmt: skip
                along = xp.where(size > 0.0, projected / xp.where(size > 0.0, size, 1.0), 0.0 * size)
            else:
                along = measured_speed * xp.sign(reference_speed)  # speed along the reference's direction
            fraction = self.switch_fraction * xp.abs(reference_speed)
            switching = xp.logical_and(reference_speed != 0.0, along >= fraction)
            falling_back = xp.logical_and(xp.abs(reference_speed) >= self.min_speed, along < 0.5 * fraction)
            dynamic = xp.where(state.dynamic, xp.logical_not(falling_back), switching)
            speed_in, lateral_in = state.speed, state.lateral
            start_twist, carried = table_static_law(
                xp, nominal, self.static_plan, fields, angles, self.static_kp, self.d
            )
            if self.static_plan == "wheel":  # the first wheel carries P; the others to 0
                start_steering = [carried, *steer_to([0.0] * len(wheels))[1:]] if len(wheels) > 1 else [carried]
            else:
                start_steering = steer_to([0.0] * len(wheels))

        # w = ḧ^d + K_d (ḣ^d − ḣ) + K_p (h^d − h), robot frame, ḣ = (ᵐẋ, ᵐẏ) measured.
        wx = (
            fields["reference_acceleration_x"]
            + self.kd * (fields["reference_velocity_x"] - measured_speed)
            + self.kp * fields["position_error_x"]
        )
        lateral_rate_error = fields["reference_velocity_y"]  # ė_y = R(θ)ᵀ ḣ^d − ᵐẏ
        if self.lateral_field:
            lateral_rate_error = lateral_rate_error - measured_lateral
        wy = fields["reference_acceleration_y"] + self.kd * lateral_rate_error + self.kp * fields["position_error_y"]
        if velocity:
            # θ̇ = ω^d + K_d e_θ; v̇ = w − θ̇ J v (robot frame, v measured), one Euler step.
            heading_error = xp.arctan2(fields["heading_error_sin"], fields["heading_error_cos"])
            yaw_rate = fields["reference_yaw_rate"] + self.kd * heading_error
            dynamic_speed = xp.clip(speed_in + self.dt * (wx + yaw_rate * measured_lateral), -limit, limit)
            dynamic_lateral = xp.clip(lateral_in + self.dt * (wy - yaw_rate * measured_speed), -limit, limit)
            dynamic_steering: list[Value] = []
        else:
            dynamic_speed = xp.clip(speed_in + self.dt * wx, -limit, limit)
            if plan == "turn":
                yaw_rate = guarded_inverse(xp, wy, measured_speed, self.min_speed)  # ω = w_y / V
                targets = [icr_steering_angle(xp, wheel, dynamic_speed, yaw_rate, scale, self.min_speed)
                           for wheel in wheels]  # fmt: skip
            else:
                squared = xp.maximum(measured_speed * measured_speed, self.min_speed * self.min_speed)
                curvature = wy / squared  # κ = w_y / V²
                yaw_rate = dynamic_speed * curvature
                targets = [curvature_steering_angle(xp, wheel, curvature, scale) for wheel in wheels]
            dynamic_steering = steer_to(targets)

        speed = xp.where(dynamic, dynamic_speed, start_twist[0])
        if velocity:
            lateral = xp.where(dynamic, dynamic_lateral, start_twist[1])
            held_lateral = xp.clip(lateral, -limit, limit)
        else:  # O_m's unicycle twist, ᵐẏ = 0, in the dynamic phase; the start phase's own ᵐẏ ((2,1) at β ≠ 0)
            static_lateral = start_twist[1]
            plain_zero = isinstance(static_lateral, float) and static_lateral == 0.0
            lateral = 0.0 if plain_zero else xp.where(dynamic, 0.0, static_lateral)
            held_lateral = state.lateral  # 0 throughout
        twist = (speed, lateral, xp.where(dynamic, yaw_rate, start_twist[2]))
        steering = tuple(xp.where(dynamic, rate, start_rate)
                         for rate, start_rate in zip(dynamic_steering, start_steering, strict=True))  # fmt: skip
        # The integrator holds the commanded velocity in every phase, so the switch has no jump in V.
        new_state = DynamicState(xp.clip(speed, -limit, limit), held_lateral, dynamic, state.steps + 1.0)
        return twist, steering, new_state
