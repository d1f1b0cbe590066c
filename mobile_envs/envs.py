"""Gymnasium shells around ``TrackingTask``: one single env and one native vector env for every robot.

``TrackingEnv`` and ``TrackingVectorEnv`` take the robot as a keyword (``robot="tricycle"``);
``mobile_envs`` registers them once per id with ``kwargs={"robot": name}``. Both hold a
``TrackingTask`` (configuration and pure functions), its ``EnvParams`` (``params``) and the
episode state, and add only what Gymnasium asks of them: seeding, spaces, autoreset, info and
rendering. The single env runs the task's functions on Python floats (``backend.scalar``),
the vector env on numpy arrays of shape (N,). The physics, observation, reward and episode
end live once, in ``mobile_envs.task`` and the modules it calls. What each id is (its
actions, observation, reward, start and end, in Gymnasium's order) is
``mobile_envs.describe.describe(robot)``, also the ``__doc__`` of the per-robot aliases
(``mobile_envs.envs.DiffDriveEnv``, ...), kept for code that names them.

The native vector env returns what ``gym.make_vec(id, N, vectorization_mode="sync")``
returns for the same seeds and actions: sub-env i seeded ``seed + i`` makes the draws of a
single env seeded ``seed + i``, under both autoreset modes and with observation noise; the
info dict has the same keys, dtypes and masks, ``final_obs`` / ``final_info`` included;
``np_random_seed`` is the tuple of the sub-envs' seeds; ``render`` returns one frame per
sub-env. In float64 (the default) the task's float and numpy paths do the same operations in
the same order, so sub-env i and the single env agree bit for bit
(``tests/mobile_envs/test_single_equals_vector.py``).

A step is one call of the task's fused step (``mobile_envs.step_kernel``: transition, tracking,
observation, reward, episode end and info traced once into one function), on Python floats in
the single env and on arrays of shape (N,) in the vector env; resets, and a task whose functions
cannot be traced, call ``TrackingTask``'s functions one by one. The vector env's observation
(and its info's (N, k) fields) after a step is the transpose of one (k, N) array: Fortran
order, each entry's column contiguous (no transposing copy; numpy and torch read either order).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from mobile_envs.backend import put_rows, row_of, scalar, stack_rows, take_rows, tree_map
from mobile_envs.observation import pack_rows
from mobile_envs.params import replace_unchecked
from mobile_envs.registry import ROBOT_NAMES
from mobile_envs.step_kernel import StepKernel, flatten
from mobile_envs.task import DTYPES, EnvParams, TaskState, TrackingTask
from mobile_envs.validation import check_choice, is_numeric

RENDER_MODES = ["human", "rgb_array"]
FLOAT32_MAX = float(np.finfo(np.float32).max)


def _leaves(tree: Any) -> list[Any]:
    """The numeric leaves of an ``EnvParams`` (its named tuples and the robot's parameter dataclass)."""
    if isinstance(tree, tuple):
        return [leaf for child in tree for leaf in _leaves(child)]
    if dataclasses.is_dataclass(tree):
        return [getattr(tree, field.name) for field in dataclasses.fields(tree) if field.name != "table"]
    return [tree]


def _param_rows(params: EnvParams, rows: Any) -> EnvParams:
    """``params`` restricted to ``rows`` where a value is one per sub-env (shape (N,)); the others as they are."""

    def take(tree: Any) -> Any:
        if isinstance(tree, tuple):
            children = [take(child) for child in tree]
            return type(tree)(*children) if hasattr(tree, "_fields") else type(tree)(children)
        if dataclasses.is_dataclass(tree):
            names = [field.name for field in dataclasses.fields(tree) if field.name != "table"]
            return replace_unchecked(tree, {name: take(getattr(tree, name)) for name in names})
        return tree[rows] if np.ndim(tree) else tree

    return take(params)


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
            self._nominal = (error, self.task.robot.nominal_params(self._params.robot, error))
        return self._nominal[1]

    @property
    def params(self) -> EnvParams:
        """The task's parameters this env runs (``mobile_envs.task.EnvParams``; ``task.default_params`` at first).

        Settable, for a study that varies them: the single env takes numbers; the vector env numbers or
        arrays of shape (N,), one value per sub-env (the robot's fields too), e.g.
        ``env.params = env.params.replace(max_position_error=np.linspace(0.5, 2.0, N))``. Values take
        effect at once; those drawn or set at a reset (ε, the plant, the start) at the next reset.
        """
        return self._params

    @params.setter
    def params(self, value: EnvParams) -> None:
        if not isinstance(value, EnvParams):
            raise ValueError(f"params must be a mobile_envs.task.EnvParams (env.params.replace(...)), got {value!r}")
        sizes = {np.shape(leaf) for leaf in _leaves(value)}
        allowed = {()} | ({(self.num_envs,)} if isinstance(self, VectorEnv) else set())
        if not sizes <= allowed:
            raise ValueError(f"params values must have a shape in {sorted(allowed)}, got {sorted(sizes - allowed)}")
        self._params, self._nominal = value, None
        self._varied = (self.num_envs,) in sizes if isinstance(self, VectorEnv) else False
        self._param_leaves, self._kernel = flatten(value), None

    def _step_kernel(self) -> StepKernel | None:
        """The fused step (``mobile_envs.step_kernel``) for this env's parameters, built at the first step
        after they were set; None where the task cannot be traced (the functions are then called one by one)."""
        if self._kernel is None:
            self._kernel = StepKernel.build(self.task, self.state, self._params) or False
        return self._kernel or None

    @property
    def _tracking(self) -> Any:
        """The tracking at the current state (made on demand after a fused step, which does not keep it)."""
        if self._tracking_now is None and self.state is not None:
            xp = np if isinstance(self, VectorEnv) else scalar
            self._tracking_now = self.task.track(xp, self._params, self.state)
        return self._tracking_now

    @_tracking.setter
    def _tracking(self, value: Any) -> None:
        self._tracking_now = value

    @property
    def observation_names(self) -> tuple[str, ...]:
        """Names of the observation entries, in order (see ``mobile_envs.observation``)."""
        return self.task.layout.names

    def _model_error(self) -> Any:
        raise NotImplementedError


class TrackingEnv(_TaskView, gym.Env):
    """The tracking task for one robot as a Gymnasium env (``mobile_envs.describe.describe(robot)``).

    Args:
        robot: a robot name (``mobile_envs.task.ROBOT_NAMES``); the registered ids set it.
        render_mode: ``"human"`` or ``"rgb_array"``.
        **kwargs: the task's keywords (``mobile_envs.task.TrackingTask``).
    """

    robot: str = ROBOT_NAMES[0]  # the default robot (the per-robot aliases set theirs)
    metadata: ClassVar[dict[str, Any]] = {"render_modes": RENDER_MODES, "render_fps": 100}

    def __init__(self, robot: str | None = None, render_mode: str | None = None, **kwargs: Any) -> None:
        self.render_mode = _check_render_mode(render_mode, RENDER_MODES)
        self.task = TrackingTask(robot or self.robot, **kwargs)
        self.robot = self.task.robot.name
        self._params = self.task.default_params
        self.action_space = self.task.action_space
        self.observation_space = self.task.observation_space
        # Real time: one frame per control period.
        self.metadata = {**self.metadata, "render_fps": 1.0 / self.task.dt}
        self._param_leaves, self._kernel = flatten(self._params), None
        self._state: TaskState | None = None
        self._leaves: list[Any] | None = None  # the state's leaves after a fused step (``state`` is made on demand)
        self._leaves_of: Any = None  # the kernel that returned them
        self._trig: list[Any] | None = None  # cos, sin of the state's angles the kernel reads (StepKernel.trig)
        self._tracking_now: Any = None
        self._info_layout: Any = None
        self._nominal: Any = None
        self._renderer: Any = None

    @property
    def state(self) -> TaskState | None:
        """The episode's state (``mobile_envs.task.TaskState``), None before the first reset."""
        if self._state is None and self._leaves is not None:
            self._state = self._leaves_of.tree.unflatten(self._leaves)
        return self._state

    @state.setter
    def state(self, value: TaskState | None) -> None:
        self._state, self._leaves, self._tracking_now, self._trig = value, None, None, None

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
        self.state = task.initial(scalar, self._params, task.draw_reset(self._params, self.np_random), 0.0, options)
        if self._renderer is not None:
            self._renderer.reset()
        observation = self._observe()
        self._render_human()
        return observation, self._info()

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if self._state is None and self._leaves is None:
            raise gym.error.ResetNeeded("call reset() before step()")
        kernel = self._kernel if self._kernel is not None else self._step_kernel()
        if not kernel:
            return self._step_functions(action)
        task = self.task
        action = self._check_action(action)
        noise = task.noise(self._params, task.draw_noise(self.np_random)).tolist() if task.observation_noise else ()
        leaves = self._leaves if self._leaves is not None else kernel.tree.flatten(self._state)
        trig = self._trig if self._trig is not None and self._leaves_of is kernel else kernel.trig(scalar, leaves)
        leaves, entries, ends, info, self._trig = kernel.function(
            scalar, leaves, action, self._param_leaves, noise, trig
        )
        self._leaves, self._leaves_of, self._state, self._tracking_now = leaves, kernel, None, None
        if not sum(map(abs, entries)) < FLOAT32_MAX:
            self._raise_not_finite(entries)
        observation = np.array(entries, dtype=np.float32)
        self._render_human()
        return observation, ends[0], bool(ends[1]), bool(ends[2]), self._info_of(kernel, info)

    def _info_of(self, kernel: StepKernel, leaves: list[Any]) -> dict[str, Any]:
        """The info dict (``_info``'s) from the fused step's info leaves."""
        if self._info_layout is None or self._info_layout[0] is not kernel:
            self._info_layout = (kernel, _info_layout(kernel.info_keys))
        vectors, singles, total = self._info_layout[1]
        values = np.array(leaves[:total])
        fields = {key: values[start:stop] for key, start, stop in vectors}
        for key, index in singles:
            fields[key] = leaves[index]
        fields["saturated"] = bool(fields["saturated"])
        if "action_delay" in fields:
            fields["action_delay"] = int(fields["action_delay"])
        return fields

    def _raise_not_finite(self, entries: Any) -> None:
        task = self.task
        times = [self.state.step * task.dt]
        raise ValueError(task.observation_error([0], times, dict(zip(task.layout.names, entries, strict=True))))

    def _step_functions(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """``step`` by the task's functions one by one (a task without a fused kernel)."""
        task, params = self.task, self._params
        state = self.state = task.transition(scalar, params, self.state, self._check_action(action))
        observation = self._observe()
        tracking = self._tracking
        reward = task.reward(scalar, params, state, tracking)
        terminated = bool(task.terminal(scalar, params, state, tracking))
        truncated = bool(task.truncated(scalar, params, state))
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
        task, state, params = self.task, self.state, self._params
        self._tracking_now = task.track(scalar, params, state)
        noise = task.noise(params, task.draw_noise(self.np_random)) if task.observation_noise > 0.0 else None
        entries = task.observation(scalar, params, state, self._tracking_now, noise)
        if not sum(map(abs, entries)) < FLOAT32_MAX:
            self._raise_not_finite(entries)
        return np.array(entries, dtype=np.float32)

    def _info(self) -> dict[str, Any]:
        fields = self.task.info_fields(scalar, self._params, self.state, self._tracking)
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
        robot: a robot name (``mobile_envs.task.ROBOT_NAMES``); the registered ids set it.
        render_mode: ``"rgb_array"``: ``render()`` returns a tuple of N frames.
        autoreset_mode: ``"NextStep"`` or ``"SameStep"``.
        dtype: ``"float64"`` (default) or ``"float32"``: the precision of the state and the
            physics (float32 is about twice as fast; the reproduction table's 1e-9-level
            claims need float64). Observations are float32 either way.
        **kwargs: the task's keywords (``mobile_envs.task.TrackingTask``).
    """

    robot: str = ROBOT_NAMES[0]
    metadata: ClassVar[dict[str, Any]] = {
        "render_modes": ["rgb_array"],
        "render_fps": 100,
        "autoreset_mode": AutoresetMode.NEXT_STEP,
    }

    def __init__(
        self,
        num_envs: int = 1,
        robot: str | None = None,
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
        self.task = TrackingTask(robot or self.robot, **kwargs)
        self.robot = self.task.robot.name
        self._params = self.task.default_params
        self._varied = False  # whether some parameter is an array of one value per sub-env
        self._param_leaves, self._kernel = flatten(self._params), None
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
        self._trig_of: Any = None  # the kernel whose angles self._trig holds
        self._tracking: Any = None
        self._needs_reset = np.zeros(self.num_envs, dtype=bool)
        self._nominal: Any = None
        self._renderers: dict[int, Any] = {}

    @property
    def state(self) -> TaskState | None:
        """The N episodes' state (``mobile_envs.task.TaskState`` of arrays of shape (N,)), None before a reset."""
        return self._state

    @state.setter
    def state(self, value: TaskState | None) -> None:
        self._state, self._trig = value, None

    @property
    def np_random_seed(self) -> tuple[int, ...]:
        """The sub-envs' seeds, as ``SyncVectorEnv.np_random_seed`` reports them."""
        return tuple(self._seeds)

    @property
    def np_random(self) -> tuple[np.random.Generator, ...]:
        """The sub-envs' generators."""
        return tuple(self._rngs)

    def _model_error(self) -> Any:
        """Each row's ε: the one the state holds since its reset (drawn, or ``params.model_error`` per row); one
        float while every row has the same one and none is drawn (the laws' float path)."""
        if self.task.randomize_model_error is None and np.ndim(self._params.model_error) == 0:
            return self._params.model_error
        if self.state is None:
            return np.broadcast_to(np.asarray(self._params.model_error, dtype=np.float64), (self.num_envs,)).copy()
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
            self._tracking = self.task.track(np, self._params, self.state)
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
        params = self._rows_of(rows)
        if self._varied:  # each row's own ranges
            rows_params = [_param_rows(self._params, row) for row in rows]
            draws = [task.draw_reset(p, self._rngs[row]) for p, row in zip(rows_params, rows, strict=True)]
        else:
            specs = task.reset_specs(params)
            draws = [task.draw_reset(params, self._rngs[row], specs) for row in rows]
        draws = stack_rows(draws)
        fresh = task.initial(np, params, draws, np.zeros(len(rows)), options)
        if self.dtype != np.float64:  # drawn and mapped in float64, as the single env, then stored in dtype
            fresh = tree_map(lambda leaf: leaf.astype(self.dtype) if leaf.dtype.kind == "f" else leaf, fresh)
        if self.state is None or self._trig is None or len(rows) == self.num_envs:
            self.state = fresh if self.state is None else put_rows(self.state, rows, fresh)
            return
        # the other rows keep the sines the last step computed; the new rows' are of their start
        self._state = put_rows(self.state, rows, fresh)
        self._trig = put_rows(tuple(self._trig), rows, tuple(self._trig_of.trig(np, flatten(fresh))))

    def _rows_of(self, rows: Any) -> EnvParams:
        """The parameters of ``rows`` (all of them as they are unless some vary per sub-env)."""
        return _param_rows(self._params, rows) if self._varied else self._params

    def _draw_noise(self, rows: Any, params: EnvParams) -> Any:
        """Noise for the observations of ``rows`` only, from each row's generator, shape (noise_size, len(rows))."""
        if self.task.observation_noise == 0.0:
            return None
        variates = np.array([self.task.draw_noise(self._rngs[row]) for row in rows]).T
        return self.task.noise(params, variates).astype(self.dtype, copy=False)

    def step(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        if self.state is None:
            raise gym.error.ResetNeeded("call reset() before step()")
        kernel = self._kernel if self._kernel is not None else self._step_kernel()
        if not kernel:
            return self._step_functions(actions)
        task, n = self.task, self.num_envs
        action = self._check_action(actions)
        restart = np.flatnonzero(self._needs_reset)
        noise: Any = ()
        if task.observation_noise > 0.0:  # drawn now for the rows that go on, after their reset for the others
            rows = np.setdiff1d(np.arange(n), restart) if restart.size else range(n)
            noise = np.zeros((task.noise_size, n), dtype=self.dtype)
            noise[:, rows] = self._draw_noise(rows, self._rows_of(rows))
        before = kernel.tree.flatten(self._state)
        trig = self._trig if self._trig is not None and self._trig_of is kernel else kernel.trig(np, before)
        leaves, entries, ends, info_leaves, trig = kernel.function(
            np, before, tuple(action.T), self._param_leaves, noise, trig
        )
        for i, static in enumerate(kernel.state_static):
            if static:  # a number where the state has an array: one value per sub-env
                leaves[i] = np.full(n, leaves[i], dtype=np.asarray(before[i]).dtype)
        self._state, self._trig, self._trig_of = kernel.tree.unflatten(leaves), trig, kernel
        self._tracking = None
        observation = self._checked(_pack(entries, kernel, n), self._state, range(n))
        reward, terminated, truncated = (
            _rows(value, n, dtype) for value, dtype in zip(ends, (np.float64, bool, bool), strict=True)
        )
        info = self._info_of(kernel, info_leaves)
        if restart.size:  # NextStep: the action of a finished sub-env is ignored, it starts anew
            self._reset_rows(restart)
            self._refresh_rows(restart, observation, info)
            reward[restart] = 0.0
            terminated[restart] = truncated[restart] = False

        def refresh(rows: np.ndarray) -> dict[str, Any]:
            self._refresh_rows(rows, observation, info)
            return info

        return self._end_step(observation, reward, terminated, truncated, info, refresh)

    def _refresh_rows(self, rows: np.ndarray, observation: np.ndarray, info: dict[str, Any]) -> None:
        """The observation and info of ``rows`` just reset, written into ``observation`` and ``info``
        (their noise drawn now, after the reset's draws, as a single env draws them)."""
        task = self.task
        state, params = take_rows(self.state, rows), self._rows_of(rows)
        tracking = task.track(np, params, state)
        observation[rows] = self._observation_of(state, tracking, rows, params)
        for key, value in task.info_fields(np, params, state, tracking).items():
            info[key][rows] = _columns(value, len(rows)) if isinstance(value, tuple) else value

    def _info_of(self, kernel: StepKernel, leaves: list[Any]) -> dict[str, Any]:
        """The info dict (``_info``'s) from the fused step's info leaves."""
        info: dict[str, Any] = {}
        mask = np.ones(self.num_envs, dtype=bool)
        index = 0
        if kernel.info_static:  # a number where a field does not depend on the state: one per sub-env
            leaves = [
                _rows(v, self.num_envs) if static else v for v, static in zip(leaves, kernel.info_static, strict=True)
            ]
        for key, size in kernel.info_keys:
            if size is None:
                info[key] = _rows(leaves[index], self.num_envs, None, copy=True)
                index += 1
            else:  # (N, size), the transpose of one (size, N) array, as the observation
                info[key] = _rows(np.array(leaves[index : index + size]).T, self.num_envs)
                index += size
            info[f"_{key}"] = mask.copy()
        if "action_delay" in info:  # an integer, as the single env reports it
            info["action_delay"] = info["action_delay"].astype(np.int64)
        return info

    def _step_functions(
        self, actions: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """``step`` by the task's functions one by one (a task without a fused kernel)."""
        task, params = self.task, self._params
        action = self._check_action(actions)
        self.state = task.transition(np, params, self.state, tuple(action.T))
        restart = np.flatnonzero(self._needs_reset)
        if restart.size:  # NextStep: the action of a finished sub-env is ignored, it starts anew
            self._reset_rows(restart)
        observation = self._observe_all()
        tracking = self._tracking
        reward = np.asarray(task.reward(np, params, self.state, tracking), dtype=np.float64)
        terminated = np.asarray(task.terminal(np, params, self.state, tracking))
        truncated = np.asarray(task.truncated(np, params, self.state))
        if restart.size:
            reward[restart] = 0.0
            terminated[restart] = truncated[restart] = False
        info = self._info()

        def refresh(rows: np.ndarray) -> dict[str, Any]:
            observation[rows] = self._observe_rows(rows)
            self._tracking = task.track(np, params, self.state)
            return self._info()

        return self._end_step(observation, reward, terminated, truncated, info, refresh)

    def _end_step(self, observation: np.ndarray, reward: np.ndarray, terminated: np.ndarray, truncated: np.ndarray,
                  info: dict[str, Any], refresh: Any) -> tuple:  # fmt: skip
        """What both step paths end with: under SameStep the finished rows reset now (``refresh(rows)`` writes their
        new observation and returns the info), their last observation and info kept as ``final_obs`` /
        ``final_info``; under NextStep they are marked to reset at the next step; the renderers record."""
        done = terminated | truncated
        if self.autoreset_mode == AutoresetMode.SAME_STEP and done.any():
            rows = np.flatnonzero(done)
            final_obs = np.full(self.num_envs, None, dtype=object)
            for row in rows:
                final_obs[row] = observation[row].copy()
            final_info = _masked(info, done)
            self._reset_rows(rows)
            info = refresh(rows)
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
        tracking = self._tracking = self.task.track(np, self._params, self.state)
        return self._observation_of(self.state, tracking, range(self.num_envs))

    def _observe_rows(self, rows: np.ndarray) -> np.ndarray:
        """The observations of ``rows`` only (noise drawn for those rows only)."""
        state = take_rows(self.state, rows)
        params = self._rows_of(rows)
        return self._observation_of(state, self.task.track(np, params, state), rows, params)

    def _observation_of(
        self, state: TaskState, tracking: Any, rows: Any, params: EnvParams | None = None
    ) -> np.ndarray:
        task, params = self.task, self._params if params is None else params
        observation = pack_rows(task.observation(np, params, state, tracking, self._draw_noise(rows, params)))
        return self._checked(observation, state, rows)

    def _checked(self, observation: np.ndarray, state: TaskState, rows: Any) -> np.ndarray:
        """``observation`` (of ``rows``, at ``state``), or a ValueError naming the sub-envs where it is not finite."""
        task = self.task
        if not abs(np.add.reduce(observation, axis=None)) < math.inf:  # one sum: cheap when all is well
            bad = np.flatnonzero(~np.isfinite(observation).all(axis=1))
            if bad.size:
                entries = dict(zip(task.layout.names, observation[bad[0]].tolist(), strict=True))
                times = (state.step[bad] * task.dt).tolist()
                raise ValueError(task.observation_error(np.asarray(rows)[bad].tolist(), times, entries))
        return observation

    def _info(self) -> dict[str, Any]:
        fields = self.task.info_fields(np, self._params, self.state, self._tracking)
        info: dict[str, Any] = {}
        mask = np.ones(self.num_envs, dtype=bool)
        for key, value in fields.items():
            info[key] = _columns(value, self.num_envs) if isinstance(value, tuple) else np.array(value)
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


def _info_layout(keys: tuple) -> tuple[list[tuple[str, int, int]], list[tuple[str, int]], int]:
    """Where each info field is among a fused step's info leaves: the tuple-valued fields first (one
    array of them all, sliced), then the single values; (vectors, singles, number of vector leaves)."""
    vectors, singles, index = [], [], 0
    for key, size in keys:
        if size is None:
            singles.append((key, index))
            index += 1
        else:
            vectors.append((key, index, index + size))
            index += size
    if vectors and singles and vectors[-1][2] > singles[0][1]:
        raise ValueError("the info fields with several values must come before the single ones")
    return vectors, singles, vectors[-1][2] if vectors else 0


def _pack(entries: list[Any], kernel: StepKernel, num_envs: int) -> np.ndarray:
    """The (N, k) float32 observation from a fused step's entries, in one conversion: the transpose of a
    (k, N) array (Fortran order: row i of the batch is strided, each entry's column contiguous, as the
    analytic laws read it; ``agents.base``), without the transposing copy (the entries that do not depend
    on the state are numbers: broadcast first)."""
    if kernel.entries_static:
        entries = [
            np.full(num_envs, e) if static else e for e, static in zip(entries, kernel.entries_static, strict=True)
        ]
    return np.array(entries, dtype=np.float32).T


def _rows(value: Any, num_envs: int, dtype: Any = None, copy: bool = False) -> np.ndarray:
    """``value`` as an array of shape (N,) (a number, which a fused step returns where a result does not
    depend on the state, broadcast), in ``dtype`` if given, copied if ``copy``."""
    array = np.array(value, dtype=dtype, copy=copy or None)
    return np.full(num_envs, array, dtype=array.dtype) if array.ndim == 0 else array


def _columns(values: tuple, num_envs: int) -> np.ndarray:
    """The (N, k) array whose column j is ``values[j]`` (``np.stack(values, axis=-1)``, filled column by column)."""
    out = np.empty((num_envs, len(values)), dtype=np.result_type(*values))
    for j, value in enumerate(values):
        out[:, j] = value
    return out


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


def __getattr__(name: str) -> Any:
    """The per-robot aliases of earlier versions (``DiffDriveEnv``, ``OmniVectorEnv``, ...), made on first use:
    ``TrackingEnv`` / ``TrackingVectorEnv`` with the robot set, documented by ``describe(robot)``."""
    from mobile_envs.describe import ALIASES, describe

    if name not in ALIASES:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    robot, vector = ALIASES[name]
    base = TrackingVectorEnv if vector else TrackingEnv
    doc = f"Native vector env of ``{name[: -len('VectorEnv')]}Env`` (see ``TrackingVectorEnv``)." if vector else None
    alias = type(name, (base,), {"robot": robot, "__doc__": doc or describe(robot), "__module__": __name__})
    globals()[name] = alias
    return alias
