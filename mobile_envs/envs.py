"""Gymnasium shells around ``TrackingTask``: a single env and a native vector env per robot.

Both shells hold a ``TrackingTask`` (N = 1 or N = num_envs) and add only what Gymnasium
asks of them: seeding, spaces, autoreset and rendering. The physics, observation, reward
and episode end live once, in ``mobile_envs.task``.
"""

from __future__ import annotations

from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from mobile_envs.task import TrackingTask
from mobile_envs.validation import check_choice

RENDER_MODES = ["human", "rgb_array"]
RENDER_FPS = 50


def _check_render_mode(render_mode: str | None, modes: list[str]) -> str | None:
    if render_mode is not None:
        check_choice("render_mode", render_mode, modes)
    return render_mode


class _TaskView:
    """What a policy may read from either shell: the nominal parameters and the observation's names."""

    task: TrackingTask

    @property
    def nominal_params(self) -> Any:
        """The controller's parameters: true wheel radius and track × (1 + model_error); with
        ``randomize_model_error`` in a vector env, fields are arrays of shape (N,)."""
        return self.task.nominal_params

    @property
    def observation_names(self) -> tuple[str, ...]:
        """Names of the observation entries, in order (see ``mobile_envs.observation``)."""
        return self.task.layout.names


class TrackingEnv(_TaskView, gym.Env):
    """Shared single-env shell; ``DiffDriveEnv`` and ``TricycleEnv`` choose the robot."""

    robot: str = ""
    metadata: ClassVar[dict[str, Any]] = {"render_modes": RENDER_MODES, "render_fps": RENDER_FPS}

    def __init__(self, render_mode: str | None = None, **kwargs: Any) -> None:
        self.render_mode = _check_render_mode(render_mode, RENDER_MODES)
        self.task = TrackingTask(self.robot, num_envs=1, **kwargs)
        self.action_space = self.task.action_space
        self.observation_space = self.task.observation_space
        self.metadata = {**self.metadata, "render_fps": min(RENDER_FPS, round(1.0 / self.task.dt))}
        self._renderer: Any = None

    def _info(self) -> dict[str, Any]:
        return {key: value[0] for key, value in self.task.info().items()}

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        self.task.reset([self.np_random], np.arange(1), options)
        if self._renderer is not None:
            self._renderer.reset()
        self._render_human()
        return self.task.observe([self.np_random])[0], self._info()

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        reward, terminated, truncated = self.task.step(action)
        observation = self.task.observe([self.np_random])[0]
        self._render_human()
        return observation, float(reward[0]), bool(terminated[0]), bool(truncated[0]), self._info()

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gym.logger.warn("render() was called without a render_mode; pass render_mode='rgb_array' or 'human'")
            return None
        return self._get_renderer().draw()

    def _get_renderer(self) -> Any:
        if self._renderer is None:
            from mobile_envs.rendering import Renderer

            self._renderer = Renderer(self.task, row=0, render_mode=self.render_mode, fps=self.metadata["render_fps"])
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
    """Shared native vector-env shell: N episodes in one ``TrackingTask``, no copies of the physics.

    Sub-env i is seeded with ``seed + i`` (as ``SyncVectorEnv`` does), so it makes the same
    random draws as a single env reset with ``seed + i``. Autoreset follows Gymnasium's
    ``autoreset_mode``: ``"NextStep"`` (default) resets a finished sub-env on the next call to
    ``step`` (which returns its first observation, reward 0 and no termination);
    ``"SameStep"`` resets it at once and returns the last observation in
    ``info["final_obs"]`` and its info in ``info["final_info"]``. ``info`` holds arrays of
    shape (N, ...) with a boolean mask ``info["_key"]`` per key, as Gymnasium's vector envs do.
    Rendering draws sub-env 0.
    """

    robot: str = ""
    metadata: ClassVar[dict[str, Any]] = {
        "render_modes": ["rgb_array"],
        "render_fps": RENDER_FPS,
        "autoreset_mode": AutoresetMode.NEXT_STEP,
    }

    def __init__(
        self,
        num_envs: int = 1,
        render_mode: str | None = None,
        autoreset_mode: str | AutoresetMode = AutoresetMode.NEXT_STEP,
        **kwargs: Any,
    ) -> None:
        self.render_mode = _check_render_mode(render_mode, ["rgb_array"])
        modes = {mode.value: mode for mode in (AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP)}
        mode = autoreset_mode.value if isinstance(autoreset_mode, AutoresetMode) else autoreset_mode
        self.autoreset_mode = modes[check_choice("autoreset_mode", mode, list(modes))]
        self.task = TrackingTask(self.robot, num_envs=num_envs, **kwargs)
        self.num_envs = self.task.num_envs
        self.metadata = {**self.metadata, "autoreset_mode": self.autoreset_mode}
        self.single_action_space = self.task.action_space
        self.single_observation_space = self.task.observation_space
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self._rngs = [seeding.np_random(None)[0] for _ in range(self.num_envs)]
        self._needs_reset = np.zeros(self.num_envs, dtype=bool)
        self._renderer: Any = None

    def _info(self) -> dict[str, Any]:
        info: dict[str, Any] = {}
        mask = np.ones(self.num_envs, dtype=bool)
        for key, value in self.task.info().items():
            info[key] = value
            info[f"_{key}"] = mask
        return info

    def reset(
        self, *, seed: int | list[int] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        if seed is not None:
            seeds = [seed + i for i in range(self.num_envs)] if isinstance(seed, int) else list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"seed must be an int or a list of {self.num_envs} ints, got {len(seeds)} seeds")
            self._rngs = [seeding.np_random(s)[0] for s in seeds]
        self.task.reset(self._rngs, np.arange(self.num_envs), options)
        self._needs_reset[:] = False
        if self._renderer is not None:
            self._renderer.reset()
        return self.task.observe(self._rngs), self._info()

    def step(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        restart = np.flatnonzero(self._needs_reset)
        reward, terminated, truncated = self.task.step(actions)
        if restart.size:  # NextStep: the action for a finished sub-env is ignored
            self.task.reset(self._rngs, restart)
            reward[restart] = 0.0
            terminated[restart] = False
            truncated[restart] = False
        done = terminated | truncated
        observation = self.task.observe(self._rngs)
        info = self._info()
        if self.autoreset_mode == AutoresetMode.SAME_STEP and done.any():
            rows = np.flatnonzero(done)
            info["final_obs"] = np.array(
                [observation[i] if done[i] else None for i in range(self.num_envs)], dtype=object
            )
            info["final_info"] = {key: value.copy() for key, value in info.items()}
            info["_final_obs"] = info["_final_info"] = done.copy()
            self.task.reset(self._rngs, rows)
            observation = self.task.observe(self._rngs)
            info.update(self._info())
        else:
            self._needs_reset = done
        if self._renderer is not None:
            self._renderer.record()
        return observation, reward.astype(np.float64), terminated, truncated, info

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gym.logger.warn("render() was called without a render_mode; pass render_mode='rgb_array'")
            return None
        if self._renderer is None:
            from mobile_envs.rendering import Renderer

            self._renderer = Renderer(self.task, row=0, render_mode="rgb_array", fps=self.metadata["render_fps"])
            self._renderer.record()
        return self._renderer.draw()

    def close_extras(self, **kwargs: Any) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


_DOC = """Reference tracking with the {title} robot, kinematic model (MATH.md).

    ## Description
    The robot must follow a reference trajectory h^d(t) (default: MATH.md's seed circle,
    R = 2 m at ω^d = 0.5 rad/s, started at O_m = (2, 0) with θ = π). The plant integrates
    the kinematic model with the true parameters; ``nominal_params`` (true × (1 +
    model_error)) is what controllers may read.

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
    offset at every reset.

    ## Episode End
    Terminated when ‖h^d − O_m‖ > ``max_position_error`` (2 m); truncated after
    ``episode_seconds`` (20 s).

    ## Arguments
    >>> import gymnasium as gym, mobile_envs
    >>> env = gym.make("mobile_envs/{id}", trajectory="seed-circle", dt=0.01, model_error=0.1)
    >>> envs = gym.make_vec("mobile_envs/{id}", num_envs=8, vectorization_mode="vector_entry_point")

    Keywords: see ``mobile_envs.task.TrackingTask`` and ``{params}`` (robot overrides).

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
    "diff_drive": {"title": "type (2,0) differential-drive", "action_table": _DIFF_DRIVE_ACTIONS, "size": 12,
                   "steer_option": "", "id": "DiffDrive-v0", "params": "DiffDriveParams"},
    "tricycle": {"title": "type (1,1) tricycle", "action_table": _TRICYCLE_ACTIONS, "size": 13,
                 "steer_option": ', "steering_angle": β', "id": "Tricycle-v0", "params": "TricycleParams"},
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
