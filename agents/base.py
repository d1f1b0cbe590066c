"""What every analytic controller shares: construction from an env, ``predict``, the IKM.

A controller is a scripted policy with SB3's interface,
``predict(observation, state=None, episode_start=None, deterministic=True) -> (action, state)``,
so PPO and the analytic laws are scored by the same evaluation code
(``stable_baselines3.common.evaluation.evaluate_policy`` works with it).

What a controller may read (MATH.md, "Model error"): the observation (robot frame, see
``mobile_envs.observation``), the env's NOMINAL parameters, the control period ``dt`` and the
action bounds; never the true ``task.params``. A law turns the observation into the
velocities of its model, (V [m/s], ω [rad/s]) for the (2,0) robot or (V [m/s], β̇ [rad/s])
for the (1,1) robot, and the controller's IKM with the nominal parameters turns them into
actuator commands (``mobile_envs.kinematics.diff_drive_ikm`` / ``tricycle_ikm``):

    (2,0):  φ̇1 = (V + L ω) / r,  φ̇2 = (V − L ω) / r
    (1,1):  φ̇3 = V / (r cos β),  β̇ as computed (β the measured steering angle)

The actions are clipped to the action space. Internal state (the dynamic law's V integrator)
is kept per batch row inside the controller and reset on the rows where ``episode_start``
is true, or by ``reset()``; ``predict`` returns ``None`` as SB3's recurrent ``state``.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable
from typing import Any, ClassVar

import numpy as np
from gymnasium import spaces

from mobile_envs.kinematics import diff_drive_ikm, tricycle_ikm
from mobile_envs.observation import ObservationLayout
from mobile_envs.params import DiffDriveParams, TricycleParams
from mobile_envs.task import TrackingTask
from mobile_envs.validation import check_positive

Array = np.ndarray

ROBOT_NAMES = ("diff_drive", "tricycle")
PARAMS_CLASSES = {"diff_drive": DiffDriveParams, "tricycle": TricycleParams}

# The report's offset of the controlled point (MATH.md, seed scenario) [m].
DEFAULT_OFFSET = 0.15

# Observation entries are saturated at ±OBSERVATION_LIMIT (m, m/s, m/s², rad/s) before the
# law is evaluated: far outside any physical value, and small enough that no product of
# gains and entries can overflow float64, so no finite observation gives a NaN or inf action.
OBSERVATION_LIMIT = 1e6


class Controller:
    """Base class of the analytic controllers (one subclass per law, both robots).

    Args:
        robot: ``"diff_drive"`` or ``"tricycle"``.
        nominal_params: the controller's model, a ``DiffDriveParams`` or ``TricycleParams``
            (fields may be arrays of shape (N,), one value per batch row), or a callable
            returning one (read at every ``predict``, as ``from_env`` does, so that a model
            error drawn anew at every reset is followed).
        dt: control period [s] (the action is held over it).
        action_low, action_high: actuator bounds, shape (2,) [rad/s]; default: the nominal
            parameters' limits.
    """

    name: ClassVar[str] = ""

    def __init__(
        self,
        robot: str,
        nominal_params: Any,
        dt: float,
        action_low: Array | None = None,
        action_high: Array | None = None,
        **gains: Any,
    ) -> None:
        if robot not in ROBOT_NAMES:
            raise ValueError(f"robot must be one of {list(ROBOT_NAMES)}, got {robot!r}")
        self.robot = robot
        self._params_source: Callable[[], Any] = nominal_params if callable(nominal_params) else lambda: nominal_params
        params = self.nominal_params
        if not isinstance(params, PARAMS_CLASSES[robot]):
            raise ValueError(
                f"nominal_params must be a {PARAMS_CLASSES[robot].__name__} for the {robot} robot, "
                f"got {type(params).__name__}"
            )
        self.dt = check_positive("dt", dt, "s")
        self.layout = ObservationLayout(robot)
        if action_high is None:
            if robot == "diff_drive":
                limits = (params.max_wheel_speed, params.max_wheel_speed)
            else:
                limits = (params.max_drive_speed, params.max_steering_rate)
            action_high = [np.max(limit) for limit in limits]
        self.action_high = np.asarray(action_high, dtype=np.float64).reshape(-1)
        low = -self.action_high if action_low is None else action_low
        self.action_low = np.asarray(low, dtype=np.float64).reshape(-1)
        high, low = self.action_high, self.action_low
        if high.shape != (2,) or low.shape != (2,) or not np.all(low < high):
            raise ValueError(
                f"action bounds must be two (low, high) pairs with low < high [rad/s], got low={low.tolist()}, "
                f"high={high.tolist()}"
            )
        self._rows = 0
        # Per observation entry, the bound |entry| <= limit: 1 for sin/cos e_θ, OBSERVATION_LIMIT else.
        self._observation_bound = np.full(len(self.layout), OBSERVATION_LIMIT)
        for name in ("heading_error_sin", "heading_error_cos"):
            self._observation_bound[self.layout.index(name)] = 1.0
        valid = [name for name in inspect.signature(self.configure).parameters]
        unknown = sorted(set(gains) - set(valid))
        if unknown:
            raise ValueError(f"{type(self).__name__} has no gain(s) {unknown}; its gains are {valid}")
        self.configure(**gains)

    def configure(self) -> None:
        """Set and validate the law's gains (keyword-only arguments of the subclass's ``configure``)."""

    # -- construction from an env ------------------------------------------------------------
    @classmethod
    def from_env(cls, env: Any, **gains: Any) -> Controller:
        """The controller for ``env`` (``gym.make`` or ``gym.make_vec(..., "vector_entry_point")``).

        Reads only ``env.unwrapped.nominal_params`` (once; at every ``predict`` when the env
        draws its model error at every reset, ``randomize_model_error``), the control period,
        the robot's name and the action space; ``gains`` are the law's keywords (defaults:
        the report's gains for the env's robot).
        """
        unwrapped = getattr(env, "unwrapped", env)
        task = getattr(unwrapped, "task", None)
        if not isinstance(task, TrackingTask):
            raise ValueError(
                f"{cls.__name__}.from_env needs a mobile_envs env, made with gym.make('mobile_envs/DiffDrive-v0') or "
                f"gym.make_vec('mobile_envs/Tricycle-v0', num_envs=N, vectorization_mode='vector_entry_point'); "
                f"got {type(unwrapped).__name__}"
            )
        vector = hasattr(env, "single_action_space")
        action_space = env.single_action_space if vector else env.action_space
        observation_space = env.single_observation_space if vector else env.observation_space
        expected = task.action_space
        if not (
            isinstance(action_space, spaces.Box)
            and action_space.shape == expected.shape
            and np.array_equal(action_space.low, expected.low)
            and np.array_equal(action_space.high, expected.high)
        ):
            raise ValueError(
                f"{cls.__name__} commands the robot's actuators in rad/s, {expected}, but the env's action space is "
                f"{action_space}; remove the action wrapper (e.g. RescaleAction) or use the unwrapped env"
            )
        if getattr(observation_space, "shape", None) != task.observation_space.shape:
            raise ValueError(
                f"{cls.__name__} reads the observation {task.layout.names} of shape {task.observation_space.shape}, "
                f"but the env's observation space is {observation_space}; remove the observation wrapper"
            )
        # A model error drawn anew at every reset changes the nominal parameters: follow them.
        live = task.randomize_model_error is not None
        return cls(
            task.robot.name,
            (lambda: unwrapped.nominal_params) if live else unwrapped.nominal_params,
            task.dt,
            action_low=expected.low.astype(np.float64),
            action_high=expected.high.astype(np.float64),
            **gains,
        )

    @property
    def nominal_params(self) -> Any:
        """The controller's model of the robot (never the true parameters)."""
        return self._params_source()

    # -- the policy interface -----------------------------------------------------------------
    def predict(
        self,
        observation: Array,
        state: Any = None,
        episode_start: Array | None = None,
        deterministic: bool = True,
    ) -> tuple[Array, None]:
        """Actions for an observation (k,) or a batch (N, k): float32 (m,) or (N, m), within the bounds.

        ``episode_start`` (bool, shape (N,)) marks rows whose episode has just begun; their
        internal state is reset. A batch of another size than the previous call resets all
        rows. ``state`` and ``deterministic`` are accepted for SB3's interface (the laws are
        deterministic and keep their state inside the controller).
        """
        obs = np.asarray(observation)
        fields = self._fields(obs)
        rows = next(iter(fields.values())).shape[0]
        self._begin(rows, episode_start)
        params = self.nominal_params
        speed, command = self.law(fields, params)
        action = self.ikm(speed, command, fields, params)
        action = np.clip(action, self.action_low, self.action_high).astype(np.float32)
        return (action[0] if obs.ndim == 1 else action), None

    def reset(self) -> None:
        """Forget the internal state of every row (the next ``predict`` starts new episodes)."""
        self._rows = 0

    def law(self, fields: dict[str, Array], params: Any) -> tuple[Array, Array]:
        """(V [m/s], ω [rad/s]) for the (2,0) robot or (V [m/s], β̇ [rad/s]) for the (1,1) robot, each (N,)."""
        raise NotImplementedError

    # -- helpers for the subclasses -------------------------------------------------------------
    def ikm(self, speed: Array, command: Array, fields: dict[str, Array], params: Any) -> Array:
        """Actuator commands from the law's (V, ω) or (V, β̇) through the nominal IKM, shape (N, 2).

        The tricycle's φ̇3 = V / (r cos β̄) uses β̄, the steering angle at the middle of the
        control period, β̄ = β + β̇ dt / 2 with the measured β and the commanded rate (both
        limited to the nominal stops and rate limit): the plant's V = r φ̇3 cos β(t) then
        averages V over the period to second order even while the wheel turns fast
        (β̇ dt is up to 0.4 rad at the defaults). The stops are below π/2, so cos β̄ > 0.
        """
        if self.robot == "diff_drive":
            return np.stack(diff_drive_ikm(speed, command, params), axis=-1)
        rate = np.clip(command, -params.max_steering_rate, params.max_steering_rate)
        limit = params.max_steering_angle
        middle = np.clip(self.measured_steering(fields, params) + 0.5 * self.dt * rate, -limit, limit)
        return np.stack([tricycle_ikm(np, speed, middle, params), command], axis=-1)

    @staticmethod
    def measured_steering(fields: dict[str, Array], params: TricycleParams) -> Array:
        """β from the observation, clipped to the nominal stops ±max_steering_angle [rad]."""
        limit = params.max_steering_angle
        return np.clip(fields["steering_angle"], -limit, limit)

    def _fields(self, obs: Array) -> dict[str, Array]:
        if obs.ndim not in (1, 2) or obs.shape[-1] != len(self.layout):
            raise ValueError(
                f"observation must have shape ({len(self.layout)},) or (N, {len(self.layout)}) for the {self.robot} "
                f"robot (entries {self.layout.names}), got {obs.shape}; pass the env's observation unchanged"
            )
        if not np.all(np.isfinite(obs)):
            raise ValueError(f"observation must be finite, got {obs.tolist()}")
        bounded = np.clip(np.atleast_2d(obs).astype(np.float64), -self._observation_bound, self._observation_bound)
        return self.layout.unpack(bounded)

    def _begin(self, rows: int, episode_start: Array | None) -> None:
        """Size the internal state for ``rows`` rows and reset the rows whose episode starts."""
        if rows != self._rows:
            self._rows = rows
            self.reset_rows(np.ones(rows, dtype=bool))
        elif episode_start is not None:
            start = np.asarray(episode_start, dtype=bool).reshape(-1)
            if start.shape != (rows,):
                raise ValueError(f"episode_start must have shape ({rows},), got {np.shape(episode_start)}")
            if start.any():
                self.reset_rows(start)

    def reset_rows(self, rows: Array) -> None:
        """Reset the internal state of the rows where ``rows`` (bool, (N,)) is true (stateless laws: nothing)."""


def robot_default(robot: str, defaults: dict[str, float], value: float | None, name: str, unit: str = "") -> float:
    """``value`` checked > 0, or the report's default for ``robot`` when None."""
    return check_positive(name, defaults[robot] if value is None else value, unit)

