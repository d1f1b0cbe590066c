"""The reference-tracking task: configuration validated once, and pure functions of explicit state.

``TrackingTask`` holds what does not change during a run (the robot, its true parameters,
the reference, dt, the limits) and no episode state. Its methods follow Gymnasium's
functional env (``initial``, ``transition``, ``observation``, ``reward``, ``terminal``):
each is written once, elementwise against an array namespace ``xp``
(``mobile_envs.backend``), and takes the state explicitly; randomness is passed in. The
single env calls them on Python floats, the native vector env on numpy arrays of shape (N,),
the JAX env under ``jax.jit``.

The functions take the env's parameters explicitly, as Gymnasium's ``FuncEnv`` and gymnax
do: ``EnvParams`` (a named tuple, so a JAX pytree) holds every number a batch may vary (the
robot's parameters, the reference's, ε and its range, the start offset, the limits inside the
robot's parameters, the noise, the plant's values and ranges, the episode length); what sets
shapes or code paths (the robot, the reference's kind, dt, the integrator, which
randomizations and plant effects are on) is fixed at construction. ``default_params`` are the
ones the env was made with.

One step:  ``state = transition(xp, params, state, action)``; ``tracking = track(xp, params,
state)`` (the reference and the errors, computed once); then ``observation``, ``reward``,
``terminal``, ``truncated`` and ``info_fields`` read ``tracking``.

Reward (per step, bounded in [−0.05, 1]):

    r = 0.6 exp(−‖h^d − O_m‖ / 0.1 m) + 0.4 (1 + cos e_θ) / 2 − 0.05 ‖u / u_max‖² / m

with u the command after the actuator limits and the steering stops (``Plant.command``: the
same with and without a plant effect), u_max the actuator limits and m the action's size.
The reference moves, so standing still lets ‖h^d − O_m‖ grow until the episode terminates,
and spinning in place keeps (1 + cos e_θ)/2 at 1/2 on average with a growing position error.

Episode end: terminated when ‖h^d − O_m‖ > ``max_position_error`` (tracking lost);
truncated after ``episode_seconds``.

Random draws are standard variates (``mobile_envs.backend.Draw``), declared by
``reset_specs`` and ``noise_specs`` and made by the shell: from each sub-env's numpy generator
(``backend.draw_numpy``, one call per variate in order) or from a JAX key (one subkey per
variate, ``mobile_envs.jax_env``). ``initial`` maps them to the episode with ``params``. The
order at a reset: the reference's (``Reference.draw_specs``), the model error ε (with
``randomize_model_error``: one U[0, 1) u, ε = low + (high − low) u), the start offset (with
``initial_error``: radius ρ √u, direction −π + 2π u, heading −h + 2h u, three u's), then the
plant's (``mobile_envs.plant``). This is the order, and these are the numbers, of the numpy
generator's ``random`` / ``uniform`` calls of earlier versions, so seeded numpy runs keep
their episodes. Observation noise is drawn at every observation, after the reset's draws:
one N(0, 1) sample per measured entry (e_x, e_y, e_θ, V, ω, then the robot's own: β for the
tricycle, a wheel table's lateral speed and angles), in that order, times σ.
"""

from __future__ import annotations

import itertools
import math
from typing import Any, NamedTuple

import numpy as np
from gymnasium import spaces

from mobile_envs import registry
from mobile_envs.backend import Draw, draw_numpy
from mobile_envs.kinematics import rotate_to_robot, wrap_angle
from mobile_envs.observation import ObservationLayout
from mobile_envs.plant import PLANT_KEYWORDS, Plant, PlantDraws
from mobile_envs.references import Reference, ReferenceState, make_reference
from mobile_envs.registry import ROBOT_NAMES
from mobile_envs.validation import check_choice, check_known_keys, check_positive, check_range, is_numeric

Value = Any

POSITION_REWARD_WEIGHT = 0.6
HEADING_REWARD_WEIGHT = 0.4
POSITION_REWARD_SCALE = 0.1  # [m]
EFFORT_PENALTY_WEIGHT = 0.05
REWARD_EXPONENT_FLOOR = -80.0
"""The least argument of the position reward's exp (‖e‖ ≥ 8 m): exp(−80) ≈ 2e-35, a normal number in float32 too.
Below, exp's result is subnormal or zero, where numpy's exp takes a slow path (15 to 200 times its usual
time); the reward changes by less than 0.6 exp(−80)."""
RESET_OPTIONS = ("pose", "steering_angle")
DTYPES = ("float64", "float32")

TASK_KEYWORDS = (
    "trajectory",
    "dt",
    "episode_seconds",
    "model_error",
    "randomize_model_error",
    "observation_noise",
    "initial_error",
    "max_position_error",
    "integrator",
    "previous_action",
    "reference_preview",
    "randomize_plant",
    *PLANT_KEYWORDS,
)
DEFAULT_PREVIEW = tuple(round(0.1 * k, 1) for k in range(1, 11))  # 0.1, 0.2, ..., 1.0 s


class TaskState(NamedTuple):
    """Everything that changes during an episode; every field a value of the backend's namespace."""

    robot: Any  # DiffDriveState, TricycleState or a WheeledRobot's State
    step: Value  # control periods since the reset, as a float (an exact integer)
    speed: Value  # V of O_m over the last period [m/s] (0 after a reset)
    yaw_rate: Value  # ω [rad/s]
    lateral_speed: Value  # ᵐẏ of O_m [m/s] (0 for a robot that cannot move sideways)
    effort: Value  # ‖u / u_max‖² / m of the last delivered action
    saturated: Value  # bool: the last command was clipped
    model_error: Value  # ε of the controllers' nominal model
    episode: Any  # the reference's per-episode draws
    command: tuple  # the policy's last command [rad/s] (zeros after a reset)
    queue: tuple  # commands sent 1, 2, … periods ago, pending under an action delay (else empty)
    motor: tuple  # the actuators' rates under a motor lag [rad/s] (else empty)
    plant: Any  # this episode's PlantDraws when the plant differs from the nominal robot (else empty)


class ResetDraws(NamedTuple):
    """The standard variates of one reset, in ``TrackingTask.reset_specs`` order (module docstring)."""

    episode: tuple  # the reference's (Reference.draw_specs), or its drawn episode (a reference overriding draw)
    model_error: tuple  # (u,) with randomize_model_error, else ()
    offset: tuple  # (u_radius, u_direction, u_heading) with initial_error, else ()
    plant: tuple  # one per randomized plant keyword (Plant.draw_specs)


class EnvParams(NamedTuple):
    """Every number of the task that a batch may vary (module docstring); a JAX pytree."""

    robot: Any  # the robot's parameters (DiffDriveParams, ...): the true plant before plant_scale, and the limits
    reference: Any  # the reference's parameters (a named tuple)
    model_error: Value  # ε of the controllers' nominal model (unused with randomize_model_error)
    model_error_range: tuple  # (low, high) of ε with randomize_model_error, else (0, 0)
    initial_error: tuple  # (position [m], heading [rad]) half-widths of the start offset (with initial_error)
    max_position_error: Value  # [m]
    observation_noise: Value  # σ (noise is drawn only if the env was made with σ > 0)
    plant: Any  # PlantDraws: the plant's fixed values
    plant_low: Any  # PlantDraws: the randomized ranges' low ends (the fixed values elsewhere)
    plant_high: Any  # PlantDraws: the high ends
    max_steps_in_episode: Value  # control periods before truncation

    def replace(self, **changes: Any) -> EnvParams:
        """These parameters with ``changes`` (gymnax's ``params.replace``)."""
        return self._replace(**changes)


class Tracking(NamedTuple):
    """The reference and the tracking errors at a state, computed once per step."""

    reference: ReferenceState
    error_x: Value  # world-frame h^d − O_m [m]
    error_y: Value
    heading_cos: Value  # cos θ
    heading_sin: Value  # sin θ
    heading_error: Value  # e_θ = θ^d − θ in (−π, π] [rad]
    heading_error_cos: Value  # cos e_θ, from the product of the two headings' unit vectors
    heading_error_sin: Value  # sin e_θ
    distance: Value  # ‖h^d − O_m‖ [m]


class TrackingTask:
    """Configuration of the tracking task for one robot, and its pure functions.

    Args:
        robot: ``"diff_drive"``, ``"tricycle"``, a robot built from a canonical wheel table
            (``"omni"`` (3,0), ``"steer_castor"`` (2,1), ``"double_steer"`` (1,2)), or
            ``"wheeled"``, the robot of ``wheel_table`` (``mobile_envs.wheeled``).
        wheel_table: ``"wheeled"`` only: a ``mobile_envs.wheels.WheelTable`` or a list of
            ``Wheel``s or of dicts of their fields (default: the report's Table 2.1).
        trajectory: a name from ``mobile_envs.references.REFERENCES`` or a ``Reference``.
        dt: control period [s], in (0, 1]; the action is held over it (zero-order hold).
        episode_seconds: episode length before truncation [s].
        model_error: ε in (−0.5, 0.5): controllers read nominal parameters equal to the
            true ones × (1 + ε) for the wheel radius and the track (docs/math.md).
        randomize_model_error: (low, high) or a half-width m for (−m, m): ε drawn per reset,
            uniformly, instead of ``model_error`` (for training).
        observation_noise: standard deviation of Gaussian noise added to the measured
            entries (position error [m], heading error [rad], V [m/s], ω [rad/s], β [rad]).
        initial_error: (position [m], heading [rad]) half-widths of a uniform random offset
            of the start pose at every reset (for training), added to the reference's start
            pose or to the reset option ``pose``; None starts exactly there.
        max_position_error: ‖h^d − O_m‖ beyond which the episode terminates [m].
        integrator: one of ``robot.integrators`` (the first is the default), chosen from the table's
            structure: ``"exact"`` (the (2,0) and (3,0) robots: the arc in closed form), ``"simpson"``
            (the (1,1) robot: exact β and θ), ``"gauss"`` (steerable wheels and no simulated castor,
            the (1,2) robot: 4-node Gauss–Legendre), ``"dopri5"`` (simulated driven castors, the (2,1)
            robot: error-controlled Dormand–Prince 5(4)), ``"rk4"`` or ``"euler"``.
        previous_action: add the policy's last command to the observation (for policies that
            must adapt to a lagging or delayed plant).
        reference_preview: add the reference at future times to the observation: False
            (default), True (0.1, 0.2, …, 1.0 s) or a tuple of increasing times [s] in (0, 10].
        plant_scale, motor_time_constant, action_delay, wheel_slip, randomize_plant: the true
            plant's departures from the nominal robot (``mobile_envs.plant``).
        **robot_params: overrides of the robot's parameters (``DiffDriveParams`` or
            ``TricycleParams`` fields), real numbers: the nominal robot, and the true one
            unless ``plant_scale`` says otherwise.
    """

    def __init__(
        self,
        robot: str,
        trajectory: str | Reference = "seed-circle",
        dt: float = 0.01,
        episode_seconds: float = 20.0,
        model_error: float = 0.0,
        randomize_model_error: float | tuple[float, float] | None = None,
        observation_noise: float = 0.0,
        initial_error: tuple[float, float] | None = None,
        max_position_error: float = 2.0,
        integrator: str | None = None,
        previous_action: bool = False,
        reference_preview: bool | tuple[float, ...] = False,
        plant_scale: float = 0.0,
        motor_time_constant: float = 0.0,
        action_delay: int = 0,
        wheel_slip: float = 0.0,
        randomize_plant: Any = None,
        wheel_table: Any = None,
        **robot_params: Any,
    ) -> None:
        self.robot = make_robot(robot, wheel_table)
        field_names = list(self.robot.param_names())
        check_known_keys("keyword(s)", robot_params, field_names + list(TASK_KEYWORDS) + ["render_mode"])
        self.params = self.robot.make_params(robot_params)
        self.reference, self.trajectory_name = make_reference(trajectory)
        self.reference_params = self.reference.params()
        self.dt = check_range("dt", dt, 0.0, 1.0, "s", low_inclusive=False)
        self.episode_seconds = check_positive("episode_seconds", episode_seconds, "s")
        self.max_steps = max(1, round(self.episode_seconds / self.dt))
        self.model_error = check_range("model_error", model_error, -0.5, 0.5, low_inclusive=False, high_inclusive=False)
        self.randomize_model_error = _error_range(randomize_model_error)
        if self.randomize_model_error is not None and self.model_error != 0.0:
            raise ValueError("give model_error or randomize_model_error, not both")
        self.observation_noise = check_range(
            "observation_noise", observation_noise, 0.0, math.inf, high_inclusive=False
        )
        self.initial_error = _initial_error(initial_error)
        self.max_position_error = check_positive("max_position_error", max_position_error, "m")
        self.integrator_name = self.robot.check_integrator(integrator or self.robot.integrators[0])

        self.plant = Plant(plant_scale, motor_time_constant, action_delay, wheel_slip, randomize_plant)
        if not isinstance(previous_action, (bool, np.bool_)):
            raise ValueError(f"previous_action must be True or False, got {previous_action!r}")
        self.preview_times = _preview_times(reference_preview)
        self.layout = ObservationLayout(self.robot, bool(previous_action), self.preview_times)
        self.action_high = self.robot.action_high(self.params)
        high_action = np.array(self.action_high, dtype=np.float32)
        self.action_space = spaces.Box(-high_action, high_action, dtype=np.float32)
        high = np.full(len(self.layout), np.inf, dtype=np.float32)
        high[list(self.layout.unit_entries)] = 1.0
        self.observation_space = spaces.Box(-high, high, dtype=np.float32)
        # Whether the robot measures more than V and ω: the tricycle's β, a table's lateral speed and angles.
        self.extra_measured = bool(self.robot.measured_fields())
        # e_x, e_y, e_θ and the measured V, ω (and the robot's own entries)
        self.noise_size = 5 + len(self.robot.measured_fields())
        # A user reference that overrides draw (and declares no draw_specs) draws its episode itself (numpy only).
        self.legacy_draw = type(self.reference).draw is not Reference.draw
        model_error_range = self.randomize_model_error or (0.0, 0.0)
        self.default_params = EnvParams(
            self.params, self.reference_params, self.model_error, model_error_range, self.initial_error or (0.0, 0.0),
            self.max_position_error, self.observation_noise, self.plant.fixed, self.plant.low, self.plant.high,
            self.max_steps,
        )  # fmt: skip

    # -- what controllers may read ---------------------------------------------------------
    def nominal_params(self, model_error: Value) -> Any:
        """The controller's parameters: true wheel radius and track × (1 + ε) (docs/math.md)."""
        return self.robot.nominal_params(self.params, model_error)

    # -- randomness -------------------------------------------------------------------------
    def reset_specs(self, params: EnvParams) -> ResetDraws:
        """The variates of one reset (module docstring), grouped as ``ResetDraws`` (empty groups when off)."""
        episode = () if self.legacy_draw else self.reference.draw_specs(params.reference)
        model_error = (Draw("uniform"),) if self.randomize_model_error is not None else ()
        offset = (Draw("uniform"),) * 3 if self.initial_error is not None else ()
        plant = self.plant.draw_specs(params.plant_low, params.plant_high)
        return ResetDraws(episode, model_error, offset, plant)

    def noise_specs(self) -> tuple[Draw, ...]:
        """The variates of one observation's noise (none without noise)."""
        return (Draw("normal", self.noise_size),) if self.observation_noise > 0.0 else ()

    def draw_reset(self, params: EnvParams, rng: np.random.Generator, specs: ResetDraws | None = None) -> ResetDraws:
        """One reset's variates from a numpy generator, in order (Python floats); ``specs``: ``reset_specs(params)``."""
        specs = self.reset_specs(params) if specs is None else specs
        episode = self.reference.draw(np, rng, params.reference) if self.legacy_draw else draw_numpy(rng, specs.episode)
        return ResetDraws(episode, *(draw_numpy(rng, group) for group in specs[1:]))

    def draw_noise(self, rng: np.random.Generator) -> Any:
        """One observation's N(0, 1) variates, shape (noise_size,), from ``rng``; None without noise."""
        return rng.standard_normal(self.noise_size) if self.observation_noise > 0.0 else None

    def noise(self, params: EnvParams, variates: Any) -> Any:
        """The observation noise σ z of the variates z (None stays None)."""
        return None if variates is None else params.observation_noise * variates

    # -- the functional env -------------------------------------------------------------------
    def initial(
        self, xp: Any, params: EnvParams, draws: ResetDraws, zero: Value, options: dict[str, Any] | None = None
    ) -> TaskState:
        """The state after a reset, from the reset's variates; ``zero`` is 0 of the backend's type and shape.

        ``options`` may hold ``pose``, three values (x, y, θ) (or columns, one value per row), and
        the tricycle's ``steering_angle``; both are checked by ``check_options``.
        """
        options = options or {}
        episode = draws.episode if self.legacy_draw else self.reference.episode(xp, params.reference, draws.episode)
        model_error = params.model_error
        if draws.model_error:
            low, high = params.model_error_range
            model_error = low + (high - low) * draws.model_error[0]
        x, y, theta = self.reference.start_pose(xp, params.reference, episode, zero)
        if "pose" in options:
            x, y, theta = (zero + value for value in options["pose"])
        if draws.offset:
            position, heading = params.initial_error
            u_radius, u_direction, u_heading = draws.offset
            radius = position * xp.sqrt(u_radius)
            angle = -math.pi + (math.pi - -math.pi) * u_direction  # U(−π, π), as Generator.uniform
            x, y = x + radius * xp.cos(angle), y + radius * xp.sin(angle)
            theta = theta + (-heading + (heading + heading) * u_heading)
        pose = (x, y, wrap_angle(xp, theta))
        robot = self.robot.State(*pose, *self.robot.initial_angles(zero, options.get("steering_angle")))
        rest = (zero,) * self.robot.n_actions
        plant = ()
        if self.plant.active:
            drawn = self.plant.episode(params.plant, params.plant_low, params.plant_high, draws.plant)
            plant = PlantDraws(*(zero + value for value in drawn))
        return TaskState(
            robot, zero, zero, zero, zero, zero, zero != zero, zero + model_error, episode, rest,
            (rest,) * self.plant.max_delay, rest if self.plant.lag else (), plant,
        )  # fmt: skip

    def true_params(self, state: TaskState, params: EnvParams | None = None) -> Any:
        """The parameters of the plant the state's episode runs: the robot's, scaled by ``plant_scale``."""
        robot = (params or self.default_params).robot
        return self.robot.true_params(robot, state.plant.scale) if self.plant.scaled else robot

    def transition(self, xp: Any, params: EnvParams, state: TaskState, action: tuple[Value, ...]) -> TaskState:
        """Advance by dt with ``action`` (the actuators' rates, ``robot.action_names``) [rad/s] held.

        One delivery path (``Plant.deliver``): delay, limits and stops (``Plant.command``), lag, slip;
        the effects that are off are skipped statically, so the nominal robot is the plant with every
        effect at zero, and ``saturated`` and the effort are defined once.
        """
        robot, dt, plant = self.robot, self.dt, self.plant
        true = robot.true_params(params.robot, state.plant.scale) if plant.scaled else params.robot
        if plant.active:
            commanded, applied, measured, queue, motor, saturated = plant.deliver(
                xp, robot, state.robot, action, state.queue, state.motor, state.plant, true, dt
            )
        else:  # every effect at zero: the delivery is its first stage alone (Plant.command)
            commanded, saturated = plant.command(xp, robot, state.robot, action, true, dt)
            applied = measured = commanded
            queue, motor = state.queue, state.motor
        moved = robot.advance(xp, state.robot, applied, true, dt, self.integrator_name)
        speed, yaw_rate, *lateral = robot.velocities(xp, moved, measured, true)
        lateral_speed = lateral[0] if lateral else state.lateral_speed
        effort = _effort(commanded, robot.action_high(params.robot))
        return TaskState(
            moved, state.step + 1.0, speed, yaw_rate, lateral_speed, effort, saturated, state.model_error,
            state.episode, tuple(action), queue, motor, state.plant,
        )  # fmt: skip

    def track(self, xp: Any, params: EnvParams, state: TaskState) -> Tracking:
        """The reference at the state's time and the errors of O_m, world frame."""
        reference = self.reference.evaluate(xp, params.reference, state.episode, state.step * self.dt)
        pose = state.robot
        error_x, error_y = reference.x - pose.x, reference.y - pose.y
        cos, sin = xp.cos(pose.theta), xp.sin(pose.theta)
        error_cos = reference.heading_cos * cos + reference.heading_sin * sin
        error_sin = reference.heading_sin * cos - reference.heading_cos * sin
        heading_error = xp.arctan2(error_sin, error_cos)  # in (−π, π], one call where a wrap takes five
        distance = xp.sqrt(error_x * error_x + error_y * error_y)
        return Tracking(reference, error_x, error_y, cos, sin, heading_error, error_cos, error_sin, distance)

    def observation(
        self, xp: Any, params: EnvParams, state: TaskState, tracking: Tracking, noise: Any = None
    ) -> tuple[Value, ...]:
        """The observation's entries, in ``layout`` order (robot frame; see ``mobile_envs.observation``).

        ``noise`` is None or the entries' noise σ z (``noise``: e_x, e_y, e_θ, V, ω[, β]), indexable by entry.
        """
        t, ref = tracking, tracking.reference
        cos, sin = t.heading_cos, t.heading_sin
        error_x, error_y = rotate_to_robot(t.error_x, t.error_y, cos, sin)
        error_sin, error_cos = t.heading_error_sin, t.heading_error_cos
        measured = [state.speed, state.yaw_rate]
        if self.extra_measured:
            measured += self.robot.measured(state.robot, state.lateral_speed)
        if noise is not None:
            error_x, error_y = error_x + noise[0], error_y + noise[1]
            heading_error = t.heading_error + noise[2]
            error_sin, error_cos = xp.sin(heading_error), xp.cos(heading_error)
            measured = [value + noise[3 + i] for i, value in enumerate(measured)]
        velocity = rotate_to_robot(ref.velocity_x, ref.velocity_y, cos, sin)
        acceleration = rotate_to_robot(ref.acceleration_x, ref.acceleration_y, cos, sin)
        entries = (error_x, error_y, error_sin, error_cos, *velocity, *acceleration, ref.speed, ref.yaw_rate, *measured)
        if self.layout.previous_action:
            entries += tuple(state.command)
        if self.preview_times:
            entries += self.preview(xp, params, state, tracking)
        return entries

    def preview(self, xp: Any, params: EnvParams, state: TaskState, tracking: Tracking) -> tuple[Value, ...]:
        """The reference at t + τ for each preview time τ, seen from the robot now (``mobile_envs.observation``)."""
        pose, cos, sin = state.robot, tracking.heading_cos, tracking.heading_sin
        time = state.step * self.dt
        entries: tuple[Value, ...] = ()
        for ahead in self.preview_times:
            future = self.reference.evaluate(xp, params.reference, state.episode, time + ahead)
            x, y = rotate_to_robot(future.x - pose.x, future.y - pose.y, cos, sin)
            heading_sin = future.heading_sin * cos - future.heading_cos * sin
            heading_cos = future.heading_cos * cos + future.heading_sin * sin
            entries += (x, y, heading_sin, heading_cos)
        return entries

    def reward(self, xp: Any, params: EnvParams, state: TaskState, tracking: Tracking) -> Value:
        """r = 0.6 exp(−‖e‖/0.1) + 0.4 (1 + cos e_θ)/2 − 0.05 effort (module docstring); the exp's argument
        is floored at ``REWARD_EXPONENT_FLOOR`` (‖e‖ = 8 m; beyond, the term is below 1e-35)."""
        return (
            POSITION_REWARD_WEIGHT
            * xp.exp(xp.maximum(tracking.distance * (-1.0 / POSITION_REWARD_SCALE), REWARD_EXPONENT_FLOOR))
            + (0.5 * HEADING_REWARD_WEIGHT) * (1.0 + tracking.heading_error_cos)
            - EFFORT_PENALTY_WEIGHT * state.effort
        )

    def terminal(self, xp: Any, params: EnvParams, state: TaskState, tracking: Tracking) -> Value:
        """Tracking lost: ‖h^d − O_m‖ > max_position_error."""
        return tracking.distance > params.max_position_error

    def truncated(self, xp: Any, params: EnvParams, state: TaskState) -> Value:
        """The episode's time is up: step ≥ max_steps_in_episode (episode_seconds / dt)."""
        return state.step >= params.max_steps_in_episode

    def info_fields(self, xp: Any, params: EnvParams, state: TaskState, tracking: Tracking) -> dict[str, Any]:
        """Per-episode diagnostics in the world frame (true values, never noisy), as fields.

        pose (x, y, θ), reference_pose (x^d, y^d, θ^d wrapped), position_error h^d − O_m,
        heading_error e_θ, time t [s], saturated (the limits or a stop changed the command), the
        robot's angles (the tricycle's steering_angle β; a wheel table's steering and castor
        angles, by their observation names), and the plant's values when the plant has an effect.
        """
        ref, pose = tracking.reference, state.robot
        info = {
            "pose": (pose.x, pose.y, pose.theta),
            "reference_pose": (ref.x, ref.y, xp.arctan2(ref.heading_sin, ref.heading_cos)),
            "position_error": (tracking.error_x, tracking.error_y),
            "heading_error": tracking.heading_error,
            "time": state.step * self.dt,
            "saturated": state.saturated,
        }
        if self.robot.angle_names:
            info.update(zip(self.robot.angle_names, pose[3:], strict=True))
        if self.plant.active:
            info.update(zip(PLANT_KEYWORDS, state.plant, strict=True))
        return info

    # -- checks ---------------------------------------------------------------------------------
    def check_options(self, options: dict[str, Any] | None, num_envs: int = 1) -> dict[str, Any]:
        """Validated reset options: ``pose`` (x [m], y [m], θ [rad]), shape (3,) or, for a vector env,
        (num_envs, 3) (one pose per sub-env), as a float64 array; ``steering_angle`` [rad] of a robot
        with steerable wheels (one angle, or for a wheel table one per steerable wheel)."""
        options = dict(options or {})
        check_known_keys("reset option(s)", options, RESET_OPTIONS)
        if "pose" in options:
            pose = np.asarray(options["pose"], dtype=np.float64) if is_numeric(options["pose"]) else None
            shapes = [(3,)] + ([(num_envs, 3)] if num_envs > 1 else [])
            if pose is None or pose.shape not in shapes or not np.all(np.isfinite(pose)):
                raise ValueError(
                    f"reset option pose must be finite (x [m], y [m], theta [rad]) of shape "
                    f"{' or '.join(map(str, shapes))}, got {options['pose']!r}"
                )
            options["pose"] = pose
        if "steering_angle" in options:
            if not any(name.startswith("steering_angle") for name in self.robot.angle_names):
                raise ValueError(
                    f"the reset option steering_angle is for robots with steerable wheels, not {self.robot.name}"
                )
            limit = self.params.max_steering_angle
            options["steering_angle"] = self.robot.check_steering_angle(options["steering_angle"], limit)
        return options

    def action_error(self, action: Any) -> str:
        """The message for a non-finite action."""
        bounds = ", ".join(
            f"{name} in [-{high:g}, {high:g}]"
            for name, high in zip(self.robot.action_names, self.action_high, strict=True)
        )
        return f"action must be finite ({bounds} rad/s), got {np.asarray(action).tolist()}"

    def observation_error(self, rows: list[int], times: list[float], entries: dict[str, float]) -> str:
        """The message for a non-finite observation (a user reference's NaN, an overflow)."""
        bad = {name: value for name, value in entries.items() if not math.isfinite(value)}
        return (
            f"the observation of sub-env(s) {rows} is not finite at t = {times} s: the reference "
            f"{self.trajectory_name!r} or the state gave {bad} (first such sub-env); check the reference's evaluate"
        )


def _effort(limited: tuple, high: tuple) -> Value:
    """‖u / u_max‖² / m of the limited command (unrolled for m = 2, the hand-written robots)."""
    if len(limited) == 2:
        u0, u1 = limited[0] / high[0], limited[1] / high[1]
        return 0.5 * (u0 * u0 + u1 * u1)
    return sum((u / bound) * (u / bound) for u, bound in zip(limited, high, strict=True)) * (1.0 / len(limited))


def make_robot(name: str, wheel_table: Any = None) -> Any:
    """The robot called ``name`` (``ROBOT_NAMES``), from the registry (``mobile_envs.registry.make_robot``)."""
    check_choice("robot", name, ROBOT_NAMES)
    return registry.make_robot(name, wheel_table)


def _preview_times(value: Any) -> tuple[float, ...]:
    """``reference_preview`` as a tuple of look-ahead times [s] (empty when off)."""
    if value is False or value is None:
        return ()
    if value is True:
        return DEFAULT_PREVIEW
    try:
        times = tuple(check_range("reference_preview time", t, 0.0, 10.0, "s", low_inclusive=False) for t in value)
    except TypeError:
        raise ValueError(
            f"reference_preview must be True, False or a tuple of times in (0, 10] s, got {value!r}"
        ) from None
    if not times or any(b <= a for a, b in itertools.pairwise(times)):
        raise ValueError(f"reference_preview times must be increasing and at least one, got {value!r}")
    return times


def _error_range(value: float | tuple[float, float] | None) -> tuple[float, float] | None:
    if value is None:
        return None
    if np.isscalar(value):
        half = check_range("randomize_model_error", value, 0.0, 0.5, high_inclusive=False)
        return (-half, half)
    low, high = (
        check_range("randomize_model_error", v, -0.5, 0.5, low_inclusive=False, high_inclusive=False) for v in value
    )
    if low > high:
        raise ValueError(f"randomize_model_error must be (low, high) with low <= high in (-0.5, 0.5), got {value!r}")
    return (low, high)


def _initial_error(value: tuple[float, float] | None) -> tuple[float, float] | None:
    if value is None:
        return None
    try:
        position, heading = value
    except (TypeError, ValueError):
        raise ValueError(f"initial_error must be (position [m], heading [rad]) half-widths, got {value!r}") from None
    return (
        check_range("initial_error[0] (position)", position, 0.0, math.inf, "m", high_inclusive=False),
        check_range("initial_error[1] (heading)", heading, 0.0, math.pi, "rad"),
    )
