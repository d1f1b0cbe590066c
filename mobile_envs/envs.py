"""Gymnasium shells around ``TrackingTask``: a single env and a native vector env per robot.

Both shells hold a ``TrackingTask`` (configuration and pure functions) and the episode
state, and add only what Gymnasium asks of them: seeding, spaces, autoreset, info and
rendering. The single env runs the task's functions on Python floats (``backend.scalar``),
the vector env on numpy arrays of shape (N,). The physics, observation, reward and episode
end live once, in ``mobile_envs.task`` and the modules it calls.

The native vector env returns what ``gym.make_vec(id, N, vectorization_mode="sync")``
returns for the same seeds and actions: sub-env i seeded ``seed + i`` makes the draws of a
single env seeded ``seed + i``, under both autoreset modes and with observation noise; the
info dict has the same keys, dtypes and masks, ``final_obs`` / ``final_info`` included;
``np_random_seed`` is the tuple of the sub-envs' seeds; ``render`` returns one frame per
sub-env. In float64 (the default) the two agree to the last bits of libm's sin and cos
(the single env calls ``math``, the vector env numpy): poses within 1e-12 m over the 2 s that
``tests/mobile_envs/test_envs.py`` compares, observations to one float32 rounding.
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from mobile_envs.backend import put_rows, row_of, scalar, stack_rows, take_rows, tree_map
from mobile_envs.observation import pack_rows
from mobile_envs.task import DTYPES, TaskState, TrackingTask
from mobile_envs.validation import check_choice, is_numeric

RENDER_MODES = ["human", "rgb_array"]
FLOAT32_MAX = float(np.finfo(np.float32).max)


def _check_render_mode(render_mode: str | None, modes: list[str]) -> str | None:
    if render_mode is not None:
        check_choice("render_mode", render_mode, modes)
    return render_mode


def _check_seed(seed: Any) -> int | None:
    """A seed as Gymnasium wants it: None or a Python int >= 0 (numpy integers are seeds too)."""
    if seed is None:
        return None
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be None or an integer >= 0, got {seed!r}")
    return int(seed)


def _python(tree: Any) -> Any:
    """A tree of numpy scalars (one reset's draws) as Python scalars."""
    return tree_map(lambda value: np.asarray(value).item(), tree)


class _TaskView:
    """What a policy may read from either shell: the nominal parameters and the observation's names."""

    task: TrackingTask
    state: TaskState | None

    @property
    def nominal_params(self) -> Any:
        """The controller's parameters: true wheel radius and track × (1 + model_error); with
        ``randomize_model_error`` in a vector env, fields are arrays of shape (N,)."""
        error = self._model_error()
        if self._nominal is None or self._nominal[0] is not error:
            self._nominal = (error, self.task.nominal_params(error))
        return self._nominal[1]

    @property
    def observation_names(self) -> tuple[str, ...]:
        """Names of the observation entries, in order (see ``mobile_envs.observation``)."""
        return self.task.layout.names

    def _model_error(self) -> Any:
        raise NotImplementedError


class TrackingEnv(_TaskView, gym.Env):
    """Shared single-env shell; ``DiffDriveEnv`` and ``TricycleEnv`` choose the robot."""

    robot: str = ""
    metadata: ClassVar[dict[str, Any]] = {"render_modes": RENDER_MODES, "render_fps": 100}

    def __init__(self, render_mode: str | None = None, **kwargs: Any) -> None:
        self.render_mode = _check_render_mode(render_mode, RENDER_MODES)
        self.task = TrackingTask(self.robot, **kwargs)
        self.action_space = self.task.action_space
        self.observation_space = self.task.observation_space
        # Real time: one frame per control period.
        self.metadata = {**self.metadata, "render_fps": 1.0 / self.task.dt}
        self.state = None
        self._tracking: Any = None
        self._nominal: Any = None
        self._renderer: Any = None

    def _model_error(self) -> Any:
        return self.task.model_error if self.state is None else self.state.model_error

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=_check_seed(seed))
        task = self.task
        options = task.check_options(options)
        if "pose" in options:
            options["pose"] = tuple(options["pose"].tolist())
        draws = _python(task.draw_reset(np, self.np_random))
        self.state = task.initial(scalar, draws, 0.0, options)
        if self._renderer is not None:
            self._renderer.reset()
        observation = self._observe()
        self._render_human()
        return observation, self._info()

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if self.state is None:
            raise gym.error.ResetNeeded("call reset() before step()")
        task = self.task
        state = self.state = task.transition(scalar, self.state, self._check_action(action))
        observation = self._observe()
        tracking = self._tracking
        reward = task.reward(scalar, state, tracking)
        terminated = bool(task.terminal(scalar, state, tracking))
        truncated = bool(task.truncated(scalar, state))
        self._render_human()
        return observation, reward, terminated, truncated, self._info()

    def _check_action(self, action: Any) -> tuple[float, ...]:
        size = (self.task.robot.n_actions,)
        if type(action) is np.ndarray and action.shape == (2,) == size:  # the hand-written robots' fast path
            first, second = action.tolist()
            if not math.isfinite(first + second):
                raise ValueError(self.task.action_error(action))
            return first, second
        if type(action) is np.ndarray and action.shape == size:
            values = action.tolist()
        else:
            array = np.asarray(action, dtype=np.float64) if is_numeric(action) else None
            if array is None or array.shape != size:
                shape = "not numeric" if array is None else array.shape
                raise ValueError(f"action must have shape {size}, got {shape}: {action!r}")
            values = array.tolist()
        if not math.isfinite(sum(values)):
            raise ValueError(self.task.action_error(action))
        return tuple(values)

    def _observe(self) -> np.ndarray:
        task, state = self.task, self.state
        self._tracking = task.track(scalar, state)
        entries = task.observation(scalar, state, self._tracking, task.draw_noise(self.np_random))
        if not sum(map(abs, entries)) < FLOAT32_MAX:
            times = [state.step * task.dt]
            raise ValueError(task.observation_error([0], times, dict(zip(task.layout.names, entries, strict=True))))
        return np.array(entries, dtype=np.float32)

    def _info(self) -> dict[str, Any]:
        fields = self.task.info_fields(scalar, self.state, self._tracking)
        values = np.array((*fields["pose"], *fields["reference_pose"], *fields["position_error"]))
        fields["pose"], fields["reference_pose"], fields["position_error"] = values[:3], values[3:6], values[6:]
        fields["saturated"] = bool(fields["saturated"])
        if "action_delay" in fields:
            fields["action_delay"] = int(fields["action_delay"])
        return fields

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gym.logger.warn("render() was called without a render_mode; pass render_mode='rgb_array' or 'human'")
            return None
        return self._get_renderer().draw()

    def render_view(self, row: int = 0) -> tuple[Any, Any, Any]:
        """What the renderer draws: the task, this episode's state and its tracking (row 0)."""
        return self.task, self.state, self._tracking

    def _get_renderer(self) -> Any:
        if self._renderer is None:
            from mobile_envs.rendering import Renderer

            self._renderer = Renderer(self, row=0, render_mode=self.render_mode, fps=self.metadata["render_fps"])
            self._renderer.record()
        return self._renderer

    def _render_human(self) -> None:
        if self.render_mode is not None:
            self._get_renderer().record()
        if self.render_mode == "human":
            self._get_renderer().draw()

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


class TrackingVectorEnv(_TaskView, VectorEnv):
    """Shared native vector-env shell: N episodes as numpy arrays, no copies of the physics.

    Sub-env i is seeded with ``seed + i`` (as ``SyncVectorEnv`` does), so it makes the same
    random draws as a single env reset with ``seed + i``. Autoreset follows Gymnasium's
    ``autoreset_mode``: ``"NextStep"`` (default) resets a finished sub-env on the next call to
    ``step`` (which returns its first observation, reward 0 and no termination);
    ``"SameStep"`` resets it at once and returns the last observation in
    ``info["final_obs"]`` and its info in ``info["final_info"]``, marked for the finished
    sub-envs only. ``info`` holds arrays of shape (N, ...) with a boolean mask ``info["_key"]``
    per key, as Gymnasium's vector envs do. ``reset(options={"reset_mask": mask})`` resets
    only the sub-envs where ``mask`` is True.

    Args:
        num_envs: N.
        render_mode: ``"rgb_array"``: ``render()`` returns a tuple of N frames.
        autoreset_mode: ``"NextStep"`` or ``"SameStep"``.
        dtype: ``"float64"`` (default) or ``"float32"``: the precision of the state and the
            physics (float32 is about twice as fast; the reproduction table's 1e-9-level
            claims need float64). Observations are float32 either way.
        **kwargs: the task's keywords (``mobile_envs.task.TrackingTask``).
    """

    robot: str = ""
    metadata: ClassVar[dict[str, Any]] = {
        "render_modes": ["rgb_array"],
        "render_fps": 100,
        "autoreset_mode": AutoresetMode.NEXT_STEP,
    }

    def __init__(
        self,
        num_envs: int = 1,
        render_mode: str | None = None,
        autoreset_mode: str | AutoresetMode = AutoresetMode.NEXT_STEP,
        dtype: str = "float64",
        **kwargs: Any,
    ) -> None:
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ValueError(f"num_envs must be an integer >= 1, got {num_envs!r}")
        self.render_mode = _check_render_mode(render_mode, ["rgb_array"])
        modes = {mode.value: mode for mode in (AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP)}
        mode = autoreset_mode.value if isinstance(autoreset_mode, AutoresetMode) else autoreset_mode
        self.autoreset_mode = modes[check_choice("autoreset_mode", mode, list(modes))]
        self.dtype = np.dtype(check_choice("dtype", dtype, DTYPES))
        self.task = TrackingTask(self.robot, **kwargs)
        self.num_envs = int(num_envs)
        self.metadata = {**self.metadata, "autoreset_mode": self.autoreset_mode, "render_fps": 1.0 / self.task.dt}
        self.single_action_space = self.task.action_space
        self.single_observation_space = self.task.observation_space
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self._rngs: list[np.random.Generator] = []
        self._seeds: list[int] = []
        for _ in range(self.num_envs):
            rng, seed = seeding.np_random(None)
            self._rngs.append(rng)
            self._seeds.append(seed)
        self.state: TaskState | None = None
        self._tracking: Any = None
        self._needs_reset = np.zeros(self.num_envs, dtype=bool)
        self._nominal: Any = None
        self._renderers: dict[int, Any] = {}

    @property
    def np_random_seed(self) -> tuple[int, ...]:
        """The sub-envs' seeds, as ``SyncVectorEnv.np_random_seed`` reports them."""
        return tuple(self._seeds)

    @property
    def np_random(self) -> tuple[np.random.Generator, ...]:
        """The sub-envs' generators."""
        return tuple(self._rngs)

    def _model_error(self) -> Any:
        if self.task.randomize_model_error is None:
            return self.task.model_error
        if self.state is None:
            return np.full(self.num_envs, self.task.model_error)
        return self.state.model_error

    # -- episode life ---------------------------------------------------------------------------
    def reset(
        self, *, seed: int | list[int | None] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        options = dict(options or {})
        mask = options.pop("reset_mask", None)
        options = self.task.check_options(options, self.num_envs)
        if mask is None or self.state is None:
            rows = np.arange(self.num_envs)
        else:
            mask = np.asarray(mask)
            if mask.shape != (self.num_envs,) or mask.dtype != np.bool_ or not mask.any():
                raise ValueError(
                    f"reset option reset_mask must be a bool array of shape ({self.num_envs},) with a True value, "
                    f"got {mask!r}"
                )
            rows = np.flatnonzero(mask)
        if seed is not None:
            seeds = [seed + i for i in range(self.num_envs)] if not isinstance(seed, (list, tuple)) else list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"seed must be an int or a list of {self.num_envs} ints, got {len(seeds)} seeds")
            for row in rows:
                if seeds[row] is not None:
                    self._rngs[row], self._seeds[row] = seeding.np_random(_check_seed(seeds[row]))
        self._reset_rows(rows, options)
        if rows.size == self.num_envs:
            observation = self._observe_all()
        else:  # the other sub-envs keep their last observation, as in SyncVectorEnv
            observation = self._observation.copy()
            observation[rows] = self._observe_rows(rows)
            self._tracking = self.task.track(np, self.state)
        self._observation = observation
        self._needs_reset[rows] = False
        for renderer in self._renderers.values():
            renderer.record()
        info = self._info()
        if rows.size < self.num_envs:  # only the reset sub-envs report
            info = _masked(info, np.isin(np.arange(self.num_envs), rows))
        return observation, info

    def _reset_rows(self, rows: np.ndarray, options: dict[str, Any] | None = None) -> None:
        """New episodes in ``rows``, each drawn from its own generator (their observations come next)."""
        task = self.task
        if options and "pose" in options:
            pose = options["pose"]
            options = {**options, "pose": tuple(pose[rows].T if pose.ndim == 2 else pose.tolist())}
        draws = [_python(task.draw_reset(np, self._rngs[row])) for row in rows]
        batch = stack_rows(draws, self.dtype)
        fresh = task.initial(np, batch, np.zeros(len(rows), dtype=self.dtype), options)
        self.state = fresh if self.state is None else put_rows(self.state, rows, fresh)

    def _draw_noise(self, rows: Any) -> Any:
        """Noise for the observations of ``rows`` only, from each row's generator, shape (noise_size, len(rows))."""
        if self.task.observation_noise == 0.0:
            return None
        return np.array([self.task.draw_noise(self._rngs[row]) for row in rows], dtype=self.dtype).T

    def step(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        if self.state is None:
            raise gym.error.ResetNeeded("call reset() before step()")
        task = self.task
        action = self._check_action(actions)
        self.state = task.transition(np, self.state, tuple(action.T))
        restart = np.flatnonzero(self._needs_reset)
        if restart.size:  # NextStep: the action of a finished sub-env is ignored, it starts anew
            self._reset_rows(restart)
        observation = self._observe_all()
        tracking = self._tracking
        reward = np.asarray(task.reward(np, self.state, tracking), dtype=np.float64)
        terminated = np.asarray(task.terminal(np, self.state, tracking))
        truncated = np.asarray(task.truncated(np, self.state))
        if restart.size:
            reward[restart] = 0.0
            terminated[restart] = truncated[restart] = False
        info = self._info()
        done = terminated | truncated
        if self.autoreset_mode == AutoresetMode.SAME_STEP and done.any():
            rows = np.flatnonzero(done)
            final_obs = np.full(self.num_envs, None, dtype=object)
            for row in rows:
                final_obs[row] = observation[row].copy()
            final_info = _masked(info, done)
            self._reset_rows(rows)
            observation[rows] = self._observe_rows(rows)
            self._tracking = task.track(np, self.state)
            info = self._info()
            info["final_obs"], info["_final_obs"] = final_obs, done.copy()
            info["final_info"], info["_final_info"] = final_info, done.copy()
        else:
            self._needs_reset = done
        self._observation = observation
        for renderer in self._renderers.values():
            renderer.record()
        return observation, reward, terminated, truncated, info

    def _check_action(self, actions: Any) -> np.ndarray:
        array = np.asarray(actions, dtype=self.dtype) if is_numeric(actions) else None
        shape = (self.num_envs, self.task.robot.n_actions)
        if array is None or array.shape != shape:
            raise ValueError(f"action must have shape {shape}, got {'not numeric' if array is None else array.shape}")
        if not math.isfinite(np.add.reduce(array, axis=None)) and not np.all(np.isfinite(array)):
            raise ValueError(self.task.action_error(actions))
        return array

    def _observe_all(self) -> np.ndarray:
        """Every row's observation (noise drawn for every row); keeps the tracking for the reward and info."""
        tracking = self._tracking = self.task.track(np, self.state)
        return self._observation_of(self.state, tracking, range(self.num_envs))

    def _observe_rows(self, rows: np.ndarray) -> np.ndarray:
        """The observations of ``rows`` only (noise drawn for those rows only)."""
        state = take_rows(self.state, rows)
        return self._observation_of(state, self.task.track(np, state), rows)

    def _observation_of(self, state: TaskState, tracking: Any, rows: Any) -> np.ndarray:
        task = self.task
        observation = pack_rows(task.observation(np, state, tracking, self._draw_noise(rows)))
        if not abs(np.add.reduce(observation, axis=None)) < math.inf:  # one sum: cheap when all is well
            bad = np.flatnonzero(~np.isfinite(observation).all(axis=1))
            if bad.size:
                entries = dict(zip(task.layout.names, observation[bad[0]].tolist(), strict=True))
                times = (state.step[bad] * task.dt).tolist()
                raise ValueError(task.observation_error(np.asarray(rows)[bad].tolist(), times, entries))
        return observation

    def _info(self) -> dict[str, Any]:
        fields = self.task.info_fields(np, self.state, self._tracking)
        info: dict[str, Any] = {}
        mask = np.ones(self.num_envs, dtype=bool)
        for key, value in fields.items():
            info[key] = np.stack(value, axis=-1) if isinstance(value, tuple) else np.array(value)
            info[f"_{key}"] = mask.copy()
        if "action_delay" in info:  # an integer, as the single env reports it
            info["action_delay"] = info["action_delay"].astype(np.int64)
        return info

    # -- rendering -----------------------------------------------------------------------------
    def render(self) -> tuple[np.ndarray, ...] | None:
        """One (H, W, 3) frame per sub-env, as ``VectorEnv.render`` returns (``"rgb_array"`` only)."""
        if self.render_mode is None:
            gym.logger.warn("render() was called without a render_mode; pass render_mode='rgb_array'")
            return None
        return tuple(self._get_renderer(row).draw() for row in range(self.num_envs))

    def render_view(self, row: int) -> tuple[Any, Any, Any]:
        """What the renderer draws of sub-env ``row``: the task, the row's state and tracking (Python floats)."""
        return self.task, row_of(self.state, row), row_of(self._tracking, row)

    def _get_renderer(self, row: int) -> Any:
        if row not in self._renderers:
            from mobile_envs.rendering import Renderer

            renderer = Renderer(self, row=row, render_mode="rgb_array", fps=self.metadata["render_fps"])
            renderer.record()
            self._renderers[row] = renderer
        return self._renderers[row]

    def close_extras(self, **kwargs: Any) -> None:
        for renderer in self._renderers.values():
            renderer.close()
        self._renderers = {}


def _masked(info: dict[str, Any], rows: np.ndarray) -> dict[str, Any]:
    """``info`` as ``SyncVectorEnv`` builds it from the sub-envs where ``rows`` (bool (N,)) is True:
    their values, zeros elsewhere, masks True only there."""
    out: dict[str, Any] = {}
    for key, value in info.items():
        if key.startswith("_") or key in ("final_obs", "final_info"):
            continue
        array = np.zeros_like(value)
        array[rows] = value[rows]
        out[key], out[f"_{key}"] = array, rows.copy()
    return out


_DOC = """Reference tracking with the {title} robot, kinematic model (docs/math.md).

    ## Description
    The robot must follow a reference trajectory h^d(t) (default: the report's seed circle,
    R = 2 m at ω^d = 0.5 rad/s, started at O_m = (2, 0) with θ = π). The plant integrates
    the kinematic model with the true parameters ({integrator} by default); ``nominal_params``
    (true × (1 + model_error)) is what controllers may read.

    ## Action Space
    ``Box(-u_max, u_max, (2,), float32)``; out-of-range commands saturate as a motor would
    (clipped, and flagged in ``info["saturated"]``); NaN or inf raises ``ValueError``.
{action_table}
    ## Observation Space
    ``Box(({size},), float32)`` in the robot frame; table in ``mobile_envs.observation``;
    names in ``env.unwrapped.observation_names``.

    ## Rewards
    r = 0.6 exp(−‖h^d − O_m‖ / 0.1 m) + 0.4 (1 + cos e_θ)/2 − 0.05 mean((u/u_max)²),
    in [−0.05, 1] (``mobile_envs.task``).

    ## Starting State
    The reference's start pose (the seed pose for seed scenarios), or ``options={{"pose":
    (x, y, θ){steer_option}}}`` in ``reset``; ``initial_error=(m, rad)`` adds a uniform random
    offset at every reset, to either.

    ## Episode End
    Terminated when ‖h^d − O_m‖ > ``max_position_error`` (2 m); truncated after
    ``episode_seconds`` (20 s) by the env itself. The spec sets no ``max_episode_steps``;
    wrappers that read it (``TimeAwareObservation``) need ``gym.make(id,
    max_episode_steps=round(episode_seconds / dt))``, which adds a ``TimeLimit`` at the same step.

    ## Arguments
    >>> import gymnasium as gym, mobile_envs
    >>> env = gym.make("mobile_envs/{id}", trajectory="seed-circle", dt=0.01, model_error=0.1)
    >>> envs = gym.make_vec("mobile_envs/{id}", num_envs=8, vectorization_mode="vector_entry_point")

    Keywords: see ``mobile_envs.task.TrackingTask`` and ``{params}`` (robot overrides);
    the vector env also takes ``autoreset_mode`` and ``dtype``.

    ## Version History
    * v0: initial release.
"""

_DIFF_DRIVE_ACTIONS = """
    | Num | Action                   | Min               | Max              | Unit  |
    |-----|--------------------------|-------------------|------------------|-------|
    | 0   | right wheel speed φ̇1     | -max_wheel_speed  | max_wheel_speed  | rad/s |
    | 1   | left wheel speed φ̇2      | -max_wheel_speed  | max_wheel_speed  | rad/s |
"""
_TRICYCLE_ACTIONS = """
    | Num | Action                   | Min                | Max               | Unit  |
    |-----|--------------------------|--------------------|-------------------|-------|
    | 0   | front wheel speed φ̇3     | -max_drive_speed   | max_drive_speed   | rad/s |
    | 1   | steering rate β̇          | -max_steering_rate | max_steering_rate | rad/s |

    The steering angle β stops at ±max_steering_angle (1.4 rad).
"""


_ROBOT_DOCS = {
    "diff_drive": {
        "title": "type (2,0) differential-drive",
        "action_table": _DIFF_DRIVE_ACTIONS,
        "size": 12,
        "steer_option": "",
        "id": "DiffDrive-v0",
        "params": "DiffDriveParams",
        "integrator": "its exact arc under the zero-order hold",
    },
    "tricycle": {
        "title": "type (1,1) tricycle",
        "action_table": _TRICYCLE_ACTIONS,
        "size": 13,
        "steer_option": ', "steering_angle": β',
        "id": "Tricycle-v0",
        "params": "TricycleParams",
        "integrator": "Simpson's rule with β and θ exact",
    },
}


class DiffDriveEnv(TrackingEnv):
    robot = "diff_drive"
    __doc__ = _DOC.format(**_ROBOT_DOCS["diff_drive"])


class TricycleEnv(TrackingEnv):
    robot = "tricycle"
    __doc__ = _DOC.format(**_ROBOT_DOCS["tricycle"])


class DiffDriveVectorEnv(TrackingVectorEnv):
    """Native vector env of ``DiffDriveEnv`` (see ``TrackingVectorEnv``)."""

    robot = "diff_drive"


class TricycleVectorEnv(TrackingVectorEnv):
    """Native vector env of ``TricycleEnv`` (see ``TrackingVectorEnv``)."""

    robot = "tricycle"


# -- robots built from wheel tables (mobile_envs.wheeled) -------------------------------------------

_TABLE_DOC = """Reference tracking with {title}, a robot built from its wheel table (``mobile_envs.wheeled``).

    The task, the references, the keywords, ``info`` and the reward are those of ``DiffDriveEnv`` and
    ``TricycleEnv`` (``mobile_envs.task``); the robot is the posture model of its wheel table.

    ## Wheel table
    Per wheel (index: kind, ℓ [m], α [rad], β [rad], γ [rad], d [m], r [m], driven / steered):
{table}
    Type (δ_m, δ_s) = {robot_type}; kernel basis Σ(β_s) in ``mobile_envs.wheels.kernel_basis``.

    ## Posture model
    {posture}
    ż = (R(θ) Σ(β_s) u_m, β̇_s{castors}); u_m from the actuators' rates by A(β) u_m = b
    (least squares when over-actuated: ``mobile_envs.wheeled``); integrator: {integrator}.

    ## Action Space
    ``Box(-u_max, u_max, ({n_actions},), float32)``: {actions} [rad/s]; |φ̇| ≤ max_wheel_speed
    (300), |β̇| ≤ max_steering_rate (40); steerable wheels stop at ±max_steering_angle (1.4 rad).

    ## Observation Space
    ``Box(({size},), float32)``: the 12 common entries (``mobile_envs.observation``), then {measured}.

    ## Arguments
    >>> import gymnasium as gym, mobile_envs
    >>> env = gym.make("mobile_envs/{id}", trajectory="seed-circle", model_error=0.1)

    Keywords: ``mobile_envs.task.TrackingTask``'s and ``WheeledParams``' (``scale``,
    ``max_wheel_speed``, ``max_steering_rate``, ``max_steering_angle``){wheel_table}.

    ## Version History
    * v0: initial release.
"""

_POSTURE = {
    "omni": "Σ = I: u_m = ᵐξ̇ = (ᵐẋ, ᵐẏ, θ̇); each wheel φ̇_i = (−sin α_i ᵐẋ + cos α_i ᵐẏ + ℓ θ̇) / r.",
    "steer_castor": "Σ = [(cos β, sin β, 0), (0, 0, 1)]: u_m = (the speed of O_m along the wheel, ω).",
    "double_steer": "Σ = ±(c_front × c_rear): the rotation about the instantaneous centre the two axles meet at.",
    "wheeled": "Σ from the table (``mobile_envs.wheels``); the default table is the report's Table 2.1.",
}


def _table_doc(robot: Any, env_id: str) -> str:
    from mobile_envs.wheeled import make_wheeled_robot

    robot = make_wheeled_robot(robot)
    table = robot.table
    rows = []
    for i, w in enumerate(table.wheels):
        role = "/".join(flag for flag, on in (("driven", w.driven), ("steered", w.steered)) if on) or "passive"
        rows.append(
            f"    {i}: {w.kind:9s} ℓ={w.ell:.3g} α={w.alpha:+.4f} β={w.beta:+.4f} γ={w.gamma:+.4f} d={w.d:.3g} "
            f"r={w.radius:.3g} {role}"
        )
    measured = [name for name, _ in robot.measured_fields()]
    return _TABLE_DOC.format(
        title=table.name,
        table="\n".join(rows),
        robot_type=table.characteristics.robot_type,
        posture=_POSTURE[robot.name],
        castors=", β̇_c = D(β_c) R(θ)ᵀ ξ̇" if robot.state_castors else "",
        integrator="its exact arc (constant twist)" if robot.constant_twist else "RK4",
        n_actions=robot.n_actions,
        actions=", ".join(robot.action_names),
        size=12 + len(measured),
        measured=", ".join(measured) or "nothing else",
        id=env_id,
        wheel_table=", and ``wheel_table``" if robot.name == "wheeled" else "",
    )


class OmniEnv(TrackingEnv):
    robot = "omni"
    __doc__ = _table_doc("omni", "Omni-v0")


class SteerCastorEnv(TrackingEnv):
    robot = "steer_castor"
    __doc__ = _table_doc("steer_castor", "SteerCastor-v0")


class DoubleSteerEnv(TrackingEnv):
    robot = "double_steer"
    __doc__ = _table_doc("double_steer", "DoubleSteer-v0")


class WheeledEnv(TrackingEnv):
    robot = "wheeled"
    __doc__ = _table_doc("wheeled", "Wheeled-v0")


class OmniVectorEnv(TrackingVectorEnv):
    """Native vector env of ``OmniEnv`` (see ``TrackingVectorEnv``)."""

    robot = "omni"


class SteerCastorVectorEnv(TrackingVectorEnv):
    """Native vector env of ``SteerCastorEnv`` (see ``TrackingVectorEnv``)."""

    robot = "steer_castor"


class DoubleSteerVectorEnv(TrackingVectorEnv):
    """Native vector env of ``DoubleSteerEnv`` (see ``TrackingVectorEnv``)."""

    robot = "double_steer"


class WheeledVectorEnv(TrackingVectorEnv):
    """Native vector env of ``WheeledEnv`` (see ``TrackingVectorEnv``)."""

    robot = "wheeled"
