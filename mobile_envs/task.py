"""The reference-tracking task: one batched kernel behind the single env and the vector env.

``TrackingTask`` holds the configuration (validated once) and the state of N episodes as
arrays of shape (N, ...). The single env drives it with N = 1, the vector env with N; both
pass in the random generators (one per sub-env), so a sub-env of the vector env seeded with
s + i makes the same draws as a single env seeded with s + i.

Reward (per step, bounded in [−0.05, 1]):

    r = 0.6 exp(−‖h^d − O_m‖ / 0.1 m) + 0.4 (1 + cos e_θ) / 2 − 0.05 ‖u / u_max‖² / m

with u the (saturated) action, u_max the actuator limits and m the action's size. The
reference moves, so standing still lets ‖h^d − O_m‖ grow until the episode terminates, and
spinning in place keeps (1 + cos e_θ)/2 at 1/2 on average with a growing position error.

Episode end: terminated when ‖h^d − O_m‖ > ``max_position_error`` (tracking lost);
truncated after ``episode_seconds``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium import spaces

from mobile_envs.integrators import get_integrator
from mobile_envs.kinematics import columns, wrap_angle
from mobile_envs.observation import ObservationLayout
from mobile_envs.params import make_params, with_model_error
from mobile_envs.references import Reference, ReferenceState, make_reference
from mobile_envs.robots import ROBOTS
from mobile_envs.validation import check_known_keys, check_positive, check_range

Array = np.ndarray

POSITION_REWARD_WEIGHT = 0.6
HEADING_REWARD_WEIGHT = 0.4
POSITION_REWARD_SCALE = 0.1  # [m]
EFFORT_PENALTY_WEIGHT = 0.05
RESET_OPTIONS = ("pose", "steering_angle")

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
)


def tracking_reward(position_error: Array, heading_error: Array, normalized_action: Array) -> Array:
    """r = 0.6 exp(−‖e‖/0.1) + 0.4 (1 + cos e_θ)/2 − 0.05 mean(u/u_max)², shape (N,)."""
    distance = np.hypot(position_error[:, 0], position_error[:, 1])
    effort = np.add.reduce(normalized_action * normalized_action, axis=-1) / normalized_action.shape[-1]
    return (
        POSITION_REWARD_WEIGHT * np.exp(-distance / POSITION_REWARD_SCALE)
        + HEADING_REWARD_WEIGHT * 0.5 * (1.0 + np.cos(heading_error))
        - EFFORT_PENALTY_WEIGHT * effort
    )


def rotate_to_robot(vectors: Array, cos: Array, sin: Array) -> tuple[Array, Array]:
    """The two components of R(θ)ᵀ v for world-frame vectors v (N, 2), given cos θ and sin θ."""
    x, y = vectors[:, 0], vectors[:, 1]
    return cos * x + sin * y, cos * y - sin * x


class TrackingTask:
    """Configuration and batched episode state of the tracking task for one robot.

    Args:
        robot: ``"diff_drive"`` or ``"tricycle"``.
        num_envs: N, the number of episodes run side by side.
        trajectory: a name from ``mobile_envs.references.REFERENCES`` or a ``Reference``.
        dt: control period [s], in (0, 1]; the action is held over it (zero-order hold).
        episode_seconds: episode length before truncation [s].
        model_error: ε in (−0.5, 0.5): controllers read nominal parameters equal to the
            true ones × (1 + ε) for the wheel radius and the track (MATH.md).
        randomize_model_error: (low, high) or a half-width m for (−m, m): ε drawn per reset,
            uniformly, instead of ``model_error`` (for training).
        observation_noise: standard deviation of Gaussian noise added to the measured
            entries (position error [m], heading error [rad], V [m/s], ω [rad/s], β [rad]).
        initial_error: (position [m], heading [rad]) half-widths of a uniform random offset
            of the start pose at every reset (for training); None starts exactly.
        max_position_error: ‖h^d − O_m‖ beyond which the episode terminates [m].
        integrator: ``"rk4"`` (default) or ``"euler"``.
        **robot_params: overrides of the robot's true parameters (``DiffDriveParams`` or
            ``TricycleParams`` fields).
    """

    def __init__(
        self,
        robot: str,
        num_envs: int = 1,
        trajectory: str | Reference = "seed-circle",
        dt: float = 0.01,
        episode_seconds: float = 20.0,
        model_error: float = 0.0,
        randomize_model_error: float | tuple[float, float] | None = None,
        observation_noise: float = 0.0,
        initial_error: tuple[float, float] | None = None,
        max_position_error: float = 2.0,
        integrator: str = "rk4",
        **robot_params: Any,
    ) -> None:
        if robot not in ROBOTS:
            raise ValueError(f"robot must be one of {sorted(ROBOTS)}, got {robot!r}")
        self.robot = ROBOTS[robot]
        field_names = [f for f in self.robot.params_class.__dataclass_fields__]
        check_known_keys("keyword(s)", robot_params, field_names + list(TASK_KEYWORDS) + ["render_mode"])
        self.params = make_params(self.robot.params_class, robot_params)
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ValueError(f"num_envs must be an integer >= 1, got {num_envs!r}")
        self.num_envs = int(num_envs)
        self.reference = make_reference(trajectory).batch(self.num_envs)
        self.trajectory_name = trajectory if isinstance(trajectory, str) else type(trajectory).__name__
        self.dt = check_range("dt", dt, 0.0, 1.0, "s", low_inclusive=False)
        self.episode_seconds = check_positive("episode_seconds", episode_seconds, "s")
        self.max_steps = max(1, round(self.episode_seconds / self.dt))
        self.model_error = check_range("model_error", model_error, -0.5, 0.5, low_inclusive=False, high_inclusive=False)
        self.randomize_model_error = _error_range(randomize_model_error)
        if self.randomize_model_error is not None and self.model_error != 0.0:
            raise ValueError("give model_error or randomize_model_error, not both")
        self.observation_noise = check_range("observation_noise", observation_noise, 0.0, np.inf, high_inclusive=False)
        self.initial_error = _initial_error(initial_error)
        self.max_position_error = check_positive("max_position_error", max_position_error, "m")
        self.integrator_name = integrator
        self._integrate = get_integrator(integrator)

        self.layout = ObservationLayout(self.robot.name)
        self._action_high = self.robot.action_high(self.params)
        high_action = self._action_high.astype(np.float32)
        self.action_space = spaces.Box(-high_action, high_action, dtype=np.float32)
        high = np.full(len(self.layout), np.inf, dtype=np.float32)
        high[[self.layout.index("heading_error_sin"), self.layout.index("heading_error_cos")]] = 1.0
        self.observation_space = spaces.Box(-high, high, dtype=np.float32)

        n, k = self.num_envs, len(self.robot.state_names)
        self.state = np.zeros((n, k))
        self.steps = np.zeros(n, dtype=np.int64)
        self.errors = np.full(n, self.model_error)
        self.speed = np.zeros(n)
        self.yaw_rate = np.zeros(n)
        self.saturated = np.zeros(n, dtype=bool)
        self._reference: ReferenceState | None = None
        self._errors: tuple[Array, Array] | None = None
        self._nominal: Any = None

    # -- what controllers may read ---------------------------------------------------------
    @property
    def nominal_params(self) -> Any:
        """The controller's parameters: true wheel radius and track × (1 + ε) (MATH.md).

        Built once per draw of ε (at construction, and at every reset when it is randomized).
        """
        if self._nominal is None:
            errors = self.errors.copy() if self.num_envs > 1 else float(self.errors[0])
            drawn = self.randomize_model_error is not None
            self._nominal = with_model_error(self.params, errors if drawn else self.model_error)
        return self._nominal

    # -- episode life ---------------------------------------------------------------------
    def reset(self, rngs: Sequence[np.random.Generator], rows: Array, options: dict[str, Any] | None = None) -> None:
        """Start new episodes in ``rows``; random draws come from ``rngs[row]`` in a fixed order."""
        options = dict(options or {})
        check_known_keys("reset option(s)", options, RESET_OPTIONS)
        rows = np.asarray(rows, dtype=np.int64)
        if rows.size == 0:
            return
        self.reference.resample(rngs, rows)
        pose = self.reference.start_pose(self.num_envs)[rows]
        if "pose" in options:
            pose = _pose_option(options["pose"], rows.size)
        for i, row in enumerate(rows):
            rng = rngs[row]
            if self.randomize_model_error is not None:
                self.errors[row] = rng.uniform(*self.randomize_model_error)
                self._nominal = None
            if self.initial_error is not None:
                position, heading = self.initial_error
                radius = position * np.sqrt(rng.random())
                angle = rng.uniform(-np.pi, np.pi)
                pose[i] += (radius * np.cos(angle), radius * np.sin(angle), rng.uniform(-heading, heading))
        self.state[rows, :3] = pose
        self.state[rows, 2] = wrap_angle(pose[:, 2])
        if self.robot.name == "tricycle":
            limit = self.params.max_steering_angle
            steering = options.get("steering_angle", 0.0)
            self.state[rows, 3] = check_range("steering_angle", steering, -limit, limit, "rad")
        elif "steering_angle" in options:
            raise ValueError("the reset option steering_angle is for the tricycle only")
        self.steps[rows] = 0
        self._reference = self._errors = None
        self.speed[rows] = 0.0
        self.yaw_rate[rows] = 0.0
        self.saturated[rows] = False

    def step(self, action: Array) -> tuple[Array, Array, Array]:
        """Advance every episode by dt with ``action`` (N, m); returns (reward, terminated, truncated)."""
        action = self.check_action(action)
        applied = self.robot.saturate(self.state, action, self.params, self.dt)
        self.saturated = np.any(applied != action, axis=-1)
        self.state = self._integrate(self.robot.derivative, self.state, applied, self.dt, self.params)
        self.state[:, 2] = wrap_angle(self.state[:, 2])
        self.speed, self.yaw_rate = self.robot.velocities(self.state, applied, self.params)
        self.steps += 1
        self._reference = self._errors = None
        error, heading_error = self.tracking_errors()
        reward = tracking_reward(error, heading_error, applied / self._action_high)
        terminated = np.hypot(error[:, 0], error[:, 1]) > self.max_position_error
        truncated = self.steps >= self.max_steps
        return reward, terminated, truncated

    def check_action(self, action: Array) -> Array:
        """The action as float64 (N, m); raise ValueError on a wrong shape, NaN or inf."""
        array = np.asarray(action, dtype=np.float64)
        shape = (self.num_envs, self._action_high.size)
        if array.shape != shape:
            if array.size == self._action_high.size and self.num_envs == 1:
                array = array.reshape(shape)
            else:
                raise ValueError(
                    f"action must have shape {shape[1:] if self.num_envs == 1 else shape}, got {array.shape}"
                )
        if not math.isfinite(np.add.reduce(array, axis=None)) and not np.all(np.isfinite(array)):
            raise ValueError(
                f"action must be finite ({', '.join(self.robot.action_names)} in "
                f"[-{self._action_high[0]:g}, {self._action_high[0]:g}] and [-{self._action_high[1]:g}, "
                f"{self._action_high[1]:g}] rad/s), got {np.asarray(action).tolist()}"
            )
        return array

    # -- what the policy sees ---------------------------------------------------------------
    def reference_state(self) -> ReferenceState:
        """The reference at every episode's current time (evaluated once per step or reset)."""
        if self._reference is None:
            self._reference = self.reference.evaluate(self.steps * self.dt)
        return self._reference

    def tracking_errors(self) -> tuple[Array, Array]:
        """World-frame h^d − O_m (N, 2) and wrapped e_θ = θ^d − θ (N,), once per step or reset."""
        if self._errors is None:
            reference = self.reference_state()
            heading_error = wrap_angle(reference.heading - self.state[:, 2])
            self._errors = (reference.position - self.state[:, :2], heading_error)
        return self._errors

    def observe(self, rngs: Sequence[np.random.Generator]) -> Array:
        """The (N, k) float32 observation (see ``mobile_envs.observation``)."""
        reference = self.reference_state()
        heading = self.state[:, 2]
        cos, sin = np.cos(heading), np.sin(heading)
        world_error, heading_error = self.tracking_errors()
        error_x, error_y = rotate_to_robot(world_error, cos, sin)
        measured = {"speed": self.speed, "yaw_rate": self.yaw_rate}
        if self.robot.name == "tricycle":
            measured["steering_angle"] = self.state[:, 3]
        if self.observation_noise > 0.0:
            noise = np.stack([rng.normal(0.0, self.observation_noise, 3 + len(measured)) for rng in rngs])
            error_x, error_y = error_x + noise[:, 0], error_y + noise[:, 1]
            heading_error = heading_error + noise[:, 2]
            measured = {name: value + noise[:, 3 + i] for i, (name, value) in enumerate(measured.items())}
        velocity_x, velocity_y = rotate_to_robot(reference.velocity, cos, sin)
        acceleration_x, acceleration_y = rotate_to_robot(reference.acceleration, cos, sin)
        observation = self.layout.pack(
            position_error_x=error_x,
            position_error_y=error_y,
            heading_error_sin=np.sin(heading_error),
            heading_error_cos=np.cos(heading_error),
            reference_velocity_x=velocity_x,
            reference_velocity_y=velocity_y,
            reference_acceleration_x=acceleration_x,
            reference_acceleration_y=acceleration_y,
            reference_speed=reference.speed,
            reference_yaw_rate=reference.yaw_rate,
            **measured,
        )
        rows = np.zeros(0, dtype=np.int64)
        if not math.isfinite(np.add.reduce(observation, axis=None)):  # one sum: cheap when all is well
            rows = np.flatnonzero(~np.isfinite(observation).all(axis=1))  # (a finite sum can still overflow)
        if rows.size:
            entries = dict(zip(self.layout.names, observation[rows[0]].tolist(), strict=True))
            raise ValueError(
                f"the observation of sub-env(s) {rows.tolist()} is not finite at t = {self.steps[rows] * self.dt} s: "
                f"the reference {self.trajectory_name!r} (or the pose given at reset) must give finite h^d, ḣ^d, "
                f"ḧ^d, θ^d, V^d, ω^d; entries {entries}"
            )
        return observation

    def info(self) -> dict[str, Array]:
        """Per-episode diagnostics in the world frame (true values, never noisy)."""
        reference = self.reference_state()
        error, heading_error = self.tracking_errors()
        info = {
            "pose": self.state[:, :3].copy(),
            "reference_pose": columns(*reference.position.T, wrap_angle(reference.heading)),
            "position_error": error.copy(),
            "heading_error": heading_error.copy(),
            "time": self.steps * self.dt,
            "saturated": self.saturated.copy(),
        }
        if self.robot.name == "tricycle":
            info["steering_angle"] = self.state[:, 3].copy()
        return info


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
        check_range("initial_error[0] (position)", position, 0.0, np.inf, "m", high_inclusive=False),
        check_range("initial_error[1] (heading)", heading, 0.0, np.pi, "rad"),
    )


def _pose_option(value: Any, count: int) -> Array:
    pose = np.asarray(value, dtype=np.float64)
    if pose.shape == (3,):
        pose = np.tile(pose, (count, 1))
    if pose.shape != (count, 3) or not np.all(np.isfinite(pose)):
        raise ValueError(
            f"reset option pose must be finite (x [m], y [m], theta [rad]) of shape (3,) or ({count}, 3), got {value!r}"
        )
    return pose.copy()
