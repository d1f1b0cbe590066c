"""The hand-written dynamic decoupling of the (2,0) and (1,1) forms, as it was before issue 20.

Kept unchanged (but for its name) as the known answer of tests/agents/test_dynamic_decoupling.py:
the generic law of ``agents.dynamic_decoupling`` on the (2,0) table and on Table 2.1 must give
these actions to 1e-9 rad/s. Its equations (docs/math.md): (2,0) V̇ = w·e_θ, ω = (w·e_⊥) / V;
(1,1) V̇ = w·e_θ, tan β = L (w·e_⊥) / V², guarded below v_min, kick and hybrid starts.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from typing import Any, NamedTuple

import numpy as np

from agents.base import DEFAULT_OFFSET, Controller, Value, default_gain
from agents.gains import GainRange, search_space
from agents.static_decoupling import OFFSET_RANGE, STATIC_GAIN_RANGE, STATIC_GAINS, static_plan, table_static_law
from agents.steering import check_steering_gain, guarded_inverse, steering_rate
from agents.table import STRUCTURE_TOLERANCE, NominalTable, allows_unicycle_twist, top_speed
from mobile_envs.validation import check_choice, check_positive, check_range
from mobile_envs.wheels import WheelTable

# The report's dynamic gains (K_p [1/s²], K_d [1/s]) by Campion type (docs/math.md).
DYNAMIC_GAINS = {(2, 0): (20.0, 10.0), (1, 1): (25.0, 10.0)}
# The tables the law is written for (agents.table.drive_form): the (2,0) and (1,1) forms of docs/math.md.
FORMS = ("unicycle", "bicycle")
STARTS = ("hybrid", "kick")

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


# The two table forms the old hand-written law was written for (moved here from agents.table: no law needs them now).
def drive_form(table: WheelTable) -> str | None:
    """``"unicycle"``, ``"bicycle"`` (module docstring) or None, from the table's structure."""
    if not table.fixed or not allows_unicycle_twist(table):
        return None
    robot_type = table.characteristics.robot_type
    if robot_type == (2, 0):
        return "unicycle"
    if robot_type == (1, 1) and len(table.steerable) == 1:
        wheel = table.wheels[table.steerable[0]]
        on_axis = abs(wheel.alpha) <= STRUCTURE_TOLERANCE and abs(wheel.gamma) <= STRUCTURE_TOLERANCE
        if on_axis and wheel.ell > 0.0 and table.steerable[0] in table.driven:
            return "bicycle"
    return None


FORMS = {
    "unicycle": "a (2,0)-type table whose fixed wheels' axle passes through O_m (u_m = (V, ω))",
    "bicycle": "a (1,1)-type table with a fixed axle through O_m and one steerable, driven wheel on x_m ahead of O_m",
}


def check_form(law: str, table: WheelTable, forms: Sequence[str]) -> str:
    """The table's ``drive_form`` if it is one of ``forms``, else a ValueError naming what the law needs."""
    form = drive_form(table)
    if form not in forms:
        needs = " or ".join(FORMS[name] for name in forms)
        raise ValueError(
            f"the {law} law is written for {needs}; {table.title} (type {table.characteristics.robot_type}) is not "
            "one; agents.controllers_for(robot) lists the laws that drive it"
        )
    return form


class DynamicState(NamedTuple):
    """The dynamic law's state, one value per batch row (a pytree for JAX)."""

    speed: Value  # the integrator V [m/s] (nominal model): the V commanded over the last period
    dynamic: Value  # bool: past the start phase (dynamic decoupling in charge)
    steps: Value  # control periods since the episode began (an exact integer, as a float)


class HandWrittenDynamicDecoupling(Controller):
    """Dynamic decoupling of O_m (docs/math.md) with a kick or a static-to-dynamic hybrid start.

    Args:
        robot, nominal_params, dt, action_low, action_high: see ``Controller``.
        kp, kd: K_p [1/s²], K_d [1/s] > 0; default the report's (20, 10) (2,0) / (25, 10) (1,1).
        start: ``"hybrid"`` (default) or ``"kick"`` (see the module docstring).
        static_kp, d: the hybrid's static phase, K_p [1/s] and offset [m] (defaults as
            ``StaticDecoupling``).
        switch_fraction: κ in (0, 1]: the hybrid switches once |V_meas| ≥ κ |V^d|.
        kick_duration: the kick's open-loop time [s] (0.1 s, the report's): the first
            ⌈kick_duration / dt⌉ control periods of an episode.
        min_speed: v_min > 0 [m/s] of the low-speed guard.
        steering_gain: k_β of the tricycle's steering loop [1/s] (default 1/dt).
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
        self.form = check_form("dynamic decoupling", self.table, FORMS)
        default_kp, default_kd = DYNAMIC_GAINS[self.table.characteristics.robot_type]
        self.kp = check_positive("kp", default_kp if kp is None else kp, "1/s^2")
        self.kd = check_positive("kd", default_kd if kd is None else kd, "1/s")
        self.start = check_choice("start", start, STARTS)
        self.static_plan = static_plan(self.table)
        self.static_kp = default_gain(STATIC_GAINS, self.static_plan, static_kp, "static_kp", "1/s")
        self.d = check_positive("d (offset of the hybrid's static point P')", d, "m")
        self.switch_fraction = check_range("switch_fraction", switch_fraction, 0.0, 1.0, low_inclusive=False)
        self.kick_duration = check_range("kick_duration", kick_duration, 0.0, np.inf, "s", high_inclusive=False)
        # The kick lasts while k dt < kick_duration (to 1e-9 s): an integer count, exact in float32 too.
        self.kick_steps = max(0, math.ceil((self.kick_duration - 1e-9) / self.dt))
        self.min_speed = check_positive("min_speed", min_speed, "m/s")
        self.steering_gain = check_steering_gain(steering_gain, self.dt)
        self.name = "hybrid" if self.start == "hybrid" else "dynamic"

    def initial_state(self, xp: Any, zero: Value) -> DynamicState:
        """A new episode: V = 0, start phase, step count 0 (``zero`` sets the type and shape)."""
        return DynamicState(speed=zero, dynamic=zero != zero, steps=zero)

    def law(
        self, xp: Any, nominal: NominalTable, fields: Mapping[str, Value], angles: list[Value], state: DynamicState
    ) -> tuple[tuple[Value, Value, Value], tuple[Value, ...], DynamicState]:
        """The twist (V, 0, ω) (``"unicycle"``) or (V, 0, 0) and β̇ (``"bicycle"``: the IKM holds ᵐẋ = V) of the
        module docstring, and the state after this period."""
        table, _, params = nominal
        bicycle = self.form == "bicycle"
        reference_speed = fields["reference_speed"]
        measured_speed = fields["speed"]
        limit = top_speed(xp, self.geometry, nominal)  # V_max = r φ̇_max
        if bicycle:
            steer = table.steerable[0]
            measured = angles[steer]  # β, within the nominal stops
            wheelbase = nominal.scale * table.wheels[steer].ell  # L [m]

        if self.start == "kick":
            dynamic = state.steps >= self.kick_steps
            # The first dynamic step starts the integrator at the kick's V, V^d.
            integrator = xp.where(state.dynamic, state.speed, reference_speed)
            start_speed = reference_speed  # straight ahead: ω = 0, the tricycle steers to β = 0
            start_command = steering_rate(xp, 0.0, measured, self.steering_gain, params) if bicycle else 0.0
        else:
            along = measured_speed * xp.sign(reference_speed)  # speed along the reference's direction
            fraction = self.switch_fraction * xp.abs(reference_speed)
            switching = xp.logical_and(reference_speed != 0.0, along >= fraction)
            falling_back = xp.logical_and(xp.abs(reference_speed) >= self.min_speed, along < 0.5 * fraction)
            dynamic = xp.where(state.dynamic, xp.logical_not(falling_back), switching)
            integrator = state.speed
            twist, carried = table_static_law(xp, nominal, self.static_plan, fields, angles, self.static_kp, self.d)
            # The static law's (V, ω) (2,0) or (V, β̇) (1,1): ᵐẋ = V in both, ω or β̇ as the second.
            start_speed, start_command = twist[0], (carried if bicycle else twist[2])

        # w = ḧ^d + K_d (ḣ^d − ḣ) + K_p (h^d − h), robot frame, ḣ = (V_meas, 0).
        wx = (
            fields["reference_acceleration_x"]
            + self.kd * (fields["reference_velocity_x"] - measured_speed)
            + self.kp * fields["position_error_x"]
        )
        wy = (
            fields["reference_acceleration_y"]
            + self.kd * fields["reference_velocity_y"]
            + self.kp * fields["position_error_y"]
        )
        dynamic_speed = xp.clip(integrator + self.dt * wx, -limit, limit)
        if bicycle:
            squared = xp.maximum(measured_speed * measured_speed, self.min_speed * self.min_speed)
            beta_des = xp.arctan(wheelbase * wy / squared)
            dynamic_command = steering_rate(xp, beta_des, measured, self.steering_gain, params)
        else:
            dynamic_command = guarded_inverse(xp, wy, measured_speed, self.min_speed)

        speed = xp.where(dynamic, dynamic_speed, start_speed)
        command = xp.where(dynamic, dynamic_command, start_command)
        # The integrator holds the commanded V in every phase, so the switch has no jump in V.
        new_state = DynamicState(xp.clip(speed, -limit, limit), dynamic, state.steps + 1.0)
        zero = 0.0 * speed
        if bicycle:
            return (speed, zero, zero), (command,), new_state
        return (speed, zero, command), (), new_state
