"""The true plant's departures from the nominal robot: size, motor lag, command delay, wheel slip.

The controllers keep the nominal parameters (those of the robot the env was made with, ×
(1 + model_error)); the plant that ``TrackingTask`` integrates can differ in four ways, each
an env keyword, fixed or drawn per reset (``randomize_plant``):

- ``plant_scale`` δ: every length of the true robot is the nominal one × (1 + δ): the wheel
  radius and the track (2,0); the wheel radius, the rear axle and the wheelbase (1,1); the
  table's ``scale`` for a robot built from a wheel table (every ℓ, d and r) (a robot built
  larger or smaller; the actuator limits, in rad/s, are unchanged; ``robot.true_params``).
- ``motor_time_constant`` τ [s]: each actuator (the two wheel speeds; the tricycle's drive
  speed and steering rate) follows its command u through a first-order lag, integrated
  exactly over the period: v⁺ = u + (v − u) e^{−dt/τ}. The posture integrator is fed the
  period's mean, v̄ = u + (v − u) τ (1 − e^{−dt/τ}) / dt (so the distance driven and the
  angle turned are exact; the path within the period is the arc of the mean speeds), and the
  measured V, ω are those of the actuators at the end of the period. τ = 0 is the ideal motor.
- ``action_delay`` k (an integer ≥ 0): the command takes effect k periods after it is sent;
  during an episode's first k periods the motors are commanded zero.
- ``wheel_slip`` s ∈ [0, 1): the driven wheels deliver (1 − s) of the commanded rim speed
  (both wheels (2,0); the drive wheel (1,1), not its steering; every driven wheel of a table).

Order within a period: delay, then the actuator limits and the steering stops (the command
the motors are asked for: ``saturated`` when the limits or a stop changed the command in
effect, and the effort ‖u/u_max‖²/m is of this command), then the lag, then the slip, then
the stops again on the lagged steering rates (so β still lands on a stop rather than pass it).
The nominal robot is this plant with every effect at zero: each effect is decided statically
(a zero effect costs nothing and changes no bit), so ``saturated`` and the effort are the same
functions of the command with and without a plant effect, and a robustness curve is
continuous at δ = 0. The values in force are in
``info`` (``plant_scale``, ``motor_time_constant``, ``action_delay``, ``wheel_slip``), never
in the observation.

``randomize_plant`` draws them per reset: a half-width m (δ ~ U(−m, m)) or a (low, high)
range for the size alone, or a dict with any of the four keywords as keys and ranges as
values: δ as above; τ and s a half-width m for U(0, m) or (low, high); the delay a whole
number m for {0, …, m} or (low, high) inclusive. Draws come after the reset's other draws,
in the order size, lag, delay, slip: U[0, 1) variates u, mapped to low + (high − low) u (the
numbers of ``Generator.uniform(low, high)``), the delay an integer draw. The ranges are
``EnvParams`` fields (``plant_low``, ``plant_high``), so a JAX batch can vary them; which
keywords are randomized, whether there is a lag and the longest delay are fixed at construction.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, NamedTuple

import numpy as np

from mobile_envs.backend import Draw
from mobile_envs.robots import any_changed
from mobile_envs.validation import check_known_keys, check_range

Value = Any

PLANT_KEYWORDS = ("plant_scale", "motor_time_constant", "action_delay", "wheel_slip")
SCALE_RANGE = (-0.5, 1.0)  # δ, open interval: the true robot half to twice the nominal size
MAX_DELAY = 100  # periods
MAX_TIME_CONSTANT = 10.0  # [s]


class PlantDraws(NamedTuple):
    """The plant of one episode."""

    scale: Value  # δ
    time_constant: Value  # τ [s]
    delay: Value  # k [periods], as a float (an exact integer)
    slip: Value  # s


class Plant:
    """The validated plant keywords of an env (see the module docstring), and the plant's pure functions."""

    def __init__(
        self,
        plant_scale: float = 0.0,
        motor_time_constant: float = 0.0,
        action_delay: int = 0,
        wheel_slip: float = 0.0,
        randomize_plant: Any = None,
    ) -> None:
        self.fixed = PlantDraws(
            check_range("plant_scale", plant_scale, *SCALE_RANGE, low_inclusive=False, high_inclusive=False),
            check_range("motor_time_constant", motor_time_constant, 0.0, MAX_TIME_CONSTANT, "s"),
            float(_check_delay("action_delay", action_delay)),
            check_range("wheel_slip", wheel_slip, 0.0, 1.0, high_inclusive=False),
        )
        self.ranges = _ranges(randomize_plant)
        for keyword, value, default in zip(PLANT_KEYWORDS, self.fixed, (0.0, 0.0, 0.0, 0.0), strict=True):
            if keyword in self.ranges and value != default:
                raise ValueError(f"give {keyword} or randomize_plant[{keyword!r}], not both")
        self.active = bool(self.ranges) or self.fixed != PlantDraws(0.0, 0.0, 0.0, 0.0)
        on = [keyword in self.ranges or value != 0.0 for keyword, value in zip(PLANT_KEYWORDS, self.fixed, strict=True)]
        self.scaled, self.lag, delayed, self.slips = on
        delays = self.ranges.get("action_delay", (self.fixed.delay, self.fixed.delay))
        self.max_delay = int(delays[1]) if delayed else 0
        ranges = [self.ranges.get(keyword, (v, v)) for keyword, v in zip(PLANT_KEYWORDS, self.fixed, strict=True)]
        self.low = PlantDraws(*(low for low, _ in ranges))  # the fixed values where nothing is drawn
        self.high = PlantDraws(*(high for _, high in ranges))

    def draw_specs(self, low: PlantDraws, high: PlantDraws) -> tuple[Draw, ...]:
        """The variates of one episode's plant (module docstring), for the randomized keywords in order."""
        return tuple(
            Draw("integers", 0, low.delay, high.delay) if keyword == "action_delay" else Draw("uniform")
            for keyword in PLANT_KEYWORDS
            if keyword in self.ranges
        )

    def episode(self, fixed: PlantDraws, low: PlantDraws, high: PlantDraws, draws: tuple[Any, ...]) -> PlantDraws:
        """This episode's plant: ``fixed``, with the randomized keywords from ``draws`` (``draw_specs``)."""
        values = list(fixed)
        draws = iter(draws)
        for index, keyword in enumerate(PLANT_KEYWORDS):
            if keyword in self.ranges:
                value = next(draws)
                spread = high[index] - low[index]
                values[index] = 1.0 * value if keyword == "action_delay" else low[index] + spread * value
        return PlantDraws(*values)

    def draw(self, rng: Any) -> PlantDraws:
        """This episode's plant from a numpy generator (the env's own parameters)."""
        from mobile_envs.backend import draw_numpy

        return self.episode(self.fixed, self.low, self.high, draw_numpy(rng, self.draw_specs(self.low, self.high)))

    @staticmethod
    def command(xp: Any, robot: Any, pose: Any, effective: tuple, params: Any, dt: float) -> tuple[tuple, Value]:
        """The command the motors are asked for and whether it was changed: the limits, then the stops
        (``robot.saturate``), of the command in effect. The one definition of ``saturated`` and of the
        command whose effort the reward counts; with every effect off, it is the whole delivery."""
        commanded = robot.saturate(xp, pose, effective, params, dt)
        return commanded, any_changed(effective, commanded)

    def deliver(
        self, xp: Any, robot: Any, pose: Any, action: Any, queue: tuple, motor: tuple, plant: Any, params: Any,
        dt: float,
    ) -> tuple[tuple, tuple, tuple, tuple, tuple, Value]:  # fmt: skip
        """What the actuators deliver over one period for the policy's ``action`` (module docstring).

        Returns (commanded, applied, measured, queue, motor, saturated): the command after the
        delay, the limits and the stops (the one the motors are asked for, whose effort the
        reward counts), the mean rates the posture integrator holds over the period (lag, slip
        and the stops applied), the actuators' rates at the end of the period (what V and ω are
        measured from), the new queue of pending commands (sent 1, 2, … periods ago), the new
        lag state, and whether the limits or the stops changed the command in effect. Every
        effect that is off (``scaled``, ``lag``, ``max_delay``, ``slips``) is skipped here, so
        with none the delivery is ``command`` alone (which ``TrackingTask.transition`` then calls
        directly).
        """
        effective = tuple(action)
        for periods, sent in enumerate(queue, start=1):  # the command sent k periods ago takes effect now
            effective = tuple(
                xp.where(plant.delay == periods, old, new) for old, new in zip(sent, effective, strict=True)
            )
        commanded, saturated = self.command(xp, robot, pose, effective, params, dt)
        if queue:
            queue = (tuple(action), *queue[:-1])
        if not (self.lag or self.slips):
            return commanded, commanded, commanded, queue, motor, saturated
        mean = end = commanded
        if self.lag:
            limited = robot.limit(xp, effective, params)
            tau = plant.time_constant
            lagging = tau > 0.0
            safe = xp.where(lagging, tau, 1.0)
            decay = xp.where(lagging, xp.exp(-dt / safe), 0.0)
            average = xp.where(lagging, safe * (1.0 - decay) / dt, 0.0)
            end = tuple(u + (v - u) * decay for u, v in zip(limited, motor, strict=True))
            mean = tuple(u + (v - u) * average for u, v in zip(limited, motor, strict=True))
            motor = end
        if self.slips:
            grip = 1.0 - plant.slip
            mean, end = (tuple(v * grip if slips else v for v, slips in zip(rates, robot.slipping, strict=True))
                         for rates in (mean, end))  # fmt: skip
        applied = robot.stop(xp, pose, mean, params, dt) if self.lag else mean  # the stops commute with the slip
        return commanded, applied, end, queue, motor, saturated


def _check_delay(name: str, value: Any) -> int:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)) or not 0 <= value <= MAX_DELAY:
        raise ValueError(f"{name} must be an integer number of control periods in [0, {MAX_DELAY}], got {value!r}")
    return int(value)


def _ranges(value: Any) -> dict[str, tuple[float, float]]:
    """``randomize_plant`` as {keyword: (low, high)} (module docstring), validated."""
    if value is None:
        return {}
    if not isinstance(value, Mapping):
        value = {"plant_scale": value}
    check_known_keys("randomize_plant key(s)", value, PLANT_KEYWORDS)
    ranges = {}
    for keyword, spec in value.items():
        name = f"randomize_plant[{keyword!r}]"
        if np.ndim(spec) == 0:
            if keyword == "plant_scale":
                half = check_range(name, spec, 0.0, min(-SCALE_RANGE[0], SCALE_RANGE[1]), high_inclusive=False)
                spec = (-half, half)
            else:
                spec = (0, spec) if keyword == "action_delay" else (0.0, spec)
        try:
            low, high = spec
        except (TypeError, ValueError):
            raise ValueError(f"{name} must be a half-width or a (low, high) range, got {spec!r}") from None
        if keyword == "plant_scale":
            low, high = (check_range(name, v, *SCALE_RANGE, low_inclusive=False, high_inclusive=False) for v in spec)
        elif keyword == "motor_time_constant":
            low, high = (check_range(name, v, 0.0, MAX_TIME_CONSTANT, "s") for v in spec)
        elif keyword == "action_delay":
            low, high = (_check_delay(name, v) for v in spec)
        else:
            low, high = (check_range(name, v, 0.0, 1.0, high_inclusive=False) for v in spec)
        if not low <= high or not math.isfinite(high):
            raise ValueError(f"{name} must be (low, high) with low <= high, got {spec!r}")
        ranges[keyword] = (float(low), float(high))
    return ranges
