"""What every analytic controller shares: construction from an env, ``predict``, the IKM, ``act``.

A controller is a scripted policy with SB3's interface,
``predict(observation, state=None, episode_start=None, deterministic=False) -> (action, state)``,
so PPO and the analytic laws are scored by the same evaluation code
(``stable_baselines3.common.evaluation.evaluate_policy`` works with it).

What a controller may read (docs/math.md, "Model error"): the observation (robot frame, see
``mobile_envs.observation``), the env's NOMINAL parameters, the control period ``dt`` and the
action bounds; never the true ``task.params``.

Every robot is a wheel table (``robot.table``; m actuators, its ``action_names``: the driven
wheels' φ̇, then the steered wheels' β̇). A law reads the table's structure (its Campion type,
which wheels are fixed, steerable, driven) and decides from that,
never from the robot's name. It gives a desired body twist ᵐξ̇ = (ᵐẋ, ᵐẏ, θ̇) and one steering
rate per steerable wheel; the one IKM of ``agents.table`` (``drive_commands``: the rolling
constraints at the mid-period angles, nominal lengths) turns them into the m commands. On the
(2,0) table that is φ̇1,2 = (V ± L ω) / r; on Table 2.1 (ᵐẋ = V held over the period)
φ̇3 = V / (r cos β̄), β̄ = β + ½ dt β̇_delivered (docs/math.md). The actions are clipped to the
action space. A law that needs a structure the table lacks refuses it with a ValueError
naming what it needs (``agents.controllers_for`` lists the laws that drive a robot).

The functional interface (one definition of each law, three backends)
--------------------------------------------------------------------
Every law is written once, elementwise over an array namespace ``xp``
(``mobile_envs.backend``: ``scalar`` for Python floats, ``numpy``, or ``jax.numpy``), with the
kernel's conventions: each value its own float or array, branches as ``xp.where`` (both sides
are evaluated, so divisors are guarded, never quotients), limits as ``xp.clip`` /
``xp.minimum`` / ``xp.maximum``, no in-place writes, and internal state as an explicit named
tuple (a JAX pytree). A controller object holds only its configuration (robot, gains, dt,
bounds), like ``mobile_envs.task.TrackingTask``:

    state = controller.initial_state(xp, zero)
    *actions, state = controller.act(xp, params, fields, state)   # m actions, then the state

- ``zero``: 0 of the backend's type and shape (``0.0``, ``np.zeros(N)``, ``jnp.zeros(N)``): it
  sets both for the state's fields. Stateless laws (static, Lyapunov) have the state ``()``;
  the dynamic law's is a ``DynamicState`` (integrator V, phase flag, step count).
- ``params``: the nominal parameters (a ``DiffDriveParams`` / ``TricycleParams`` /
  ``WheeledParams``, or anything with the same attributes, e.g. a named tuple of arrays to vmap over).
- ``fields``: the observation's entries, a mapping by name (``mobile_envs.observation``) or a
  sequence in layout order (``TrackingTask.observation``'s tuple), each a float or an array.
  They are saturated at ±``OBSERVATION_LIMIT`` (±1 for sin/cos e_θ) inside ``act``, so every
  finite observation gives a finite action on every backend.
- returns the robot's m actuator commands [rad/s] ((φ̇1, φ̇2), (φ̇3, β̇), ...), clipped to the action bounds,
  and the state after this control period. ``act`` is pure: under ``jax.jit`` the gains are
  constants, and ``lax.scan`` carries the state. It never enables JAX's x64 mode: float32
  inputs give float32 actions.

``predict`` is a shell around ``act``: one observation of shape (k,) runs on Python floats
(``backend.scalar``; a few microseconds), a batch (N, k) on numpy. As SB3's recurrent
policies do, it takes the law's state in and gives it out (``state=None``: new episodes;
``episode_start`` resets rows; None for a stateless law), and the object keeps none of it:

    state = None
    action, state = controller.predict(observation, state, episode_start)

so one controller drives any number of independent rollouts (two envs stepped alternately
with one controller get the actions of two controllers). The two paths agree to the last
bits of libm's and numpy's sin, cos and atan (1e-15 relative).
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any, ClassVar

import numpy as np
from gymnasium import spaces

from agents.law_kernel import LawKernel
from agents.table import NominalTable, TableGeometry, drive_commands, measured_angles
from mobile_envs import registry
from mobile_envs.backend import is_tree, row_of, scalar, stack_rows, tree_map
from mobile_envs.observation import ObservationLayout
from mobile_envs.task import TrackingTask
from mobile_envs.validation import check_positive
from mobile_envs.wheels import WheelTable

Array = np.ndarray
Value = Any  # a float, or an array of any of the kernel's namespaces
Fields = Mapping[str, Value] | Sequence[Value]

# The report's offset of the controlled point (docs/math.md, seed scenario) [m].
DEFAULT_OFFSET = 0.15

# Observation entries are saturated at ±OBSERVATION_LIMIT (m, m/s, m/s², rad/s) before the
# law is evaluated: far outside any physical value, and small enough that no product of
# gains and entries can overflow float64 or float32, so no finite observation gives a NaN or
# inf action.
OBSERVATION_LIMIT = 1e6

# A batch of at most this many rows runs row by row on Python floats (the same bits as numpy's, ``predict``):
# numpy's cost per call, paid once per operation of the law, is that of ~20 rows on floats.
FLOAT_BATCH = 16


class Controller:
    """Base class of the analytic controllers (one subclass per law, written against the robot's table).

    Args:
        robot: a robot of ``mobile_envs`` (``env.unwrapped.task.robot``) or a registered name
            (``mobile_envs.registry``); ``self.robot`` is its name, ``self.robot_model`` the robot,
            ``self.table`` its wheel table.
        nominal_params: the controller's model, a ``DiffDriveParams``, ``TricycleParams`` or ``WheeledParams``
            (fields may be arrays of shape (N,), one value per batch row), or a callable
            returning one (read at every ``predict``, as ``from_env`` does, so that a model
            error drawn anew at every reset is followed).
        dt: control period [s] (the action is held over it).
        action_low, action_high: actuator bounds, shape (m,) [rad/s] (m: the robot's
            ``n_actions``); default: the nominal
            parameters' limits.
        layout: the observation's layout (``mobile_envs.observation.ObservationLayout``);
            default the robot's plain one. ``from_env`` passes the env's, so the laws read
            their entries by name whatever options (preview, previous action) add.

    A subclass sets its gains in ``configure`` and implements ``law`` (and ``initial_state``
    if it has state); see the module docstring for the functional interface.
    """

    name: ClassVar[str] = ""

    def __init__(
        self,
        robot: Any,
        nominal_params: Any,
        dt: float,
        action_low: Array | None = None,
        action_high: Array | None = None,
        layout: ObservationLayout | None = None,
        **gains: Any,
    ) -> None:
        self.robot_model = resolve_robot(robot)
        robot = self.robot = self.robot_model.name
        self.geometry = TableGeometry(self.robot_model)
        self.table = self.robot_model.table
        self._params_source: Callable[[], Any] = nominal_params if callable(nominal_params) else lambda: nominal_params
        params = self.nominal_params
        expected = self.robot_model.params_class
        if not isinstance(params, expected):
            raise ValueError(
                f"nominal_params must be a {expected.__name__} for the {robot} robot, got {type(params).__name__}"
            )
        if getattr(params, "table", self.table) != self.table:  # the table robots' params hold their table
            raise ValueError(f"nominal_params.table is {params.table.title}, not the robot's {self.table.title}")
        self.dt = check_positive("dt", dt, "s")
        self.layout = ObservationLayout(self.robot_model) if layout is None else layout
        if self.layout.robot != robot:
            raise ValueError(f"layout is the {self.layout.robot} robot's observation, not the {robot} robot's")
        self.n_actions = self.robot_model.n_actions
        if action_high is None:
            action_high = [np.max(limit) for limit in self.robot_model.action_high(params)]
        self.action_high = np.asarray(action_high, dtype=np.float64).reshape(-1)
        low = -self.action_high if action_low is None else action_low
        self.action_low = np.asarray(low, dtype=np.float64).reshape(-1)
        high, low = self.action_high, self.action_low
        m = self.n_actions
        if high.shape != (m,) or low.shape != (m,) or not np.all(low < high):
            raise ValueError(
                f"action bounds must be {m} (low, high) pairs with low < high [rad/s] for the {robot} robot, got "
                f"low={low.tolist()}, high={high.tolist()}"
            )
        # Per observation entry, the bound |entry| <= limit: 1 for sin/cos e_θ, OBSERVATION_LIMIT else.
        unit_entries = ("heading_error_sin", "heading_error_cos")
        self._bounds = tuple(1.0 if name in unit_entries else OBSERVATION_LIMIT for name in self.layout.names)
        self._action_bounds = tuple(zip(self.action_low.tolist(), self.action_high.tolist(), strict=True))
        self._param_kinds: tuple[Any, Any] = (None, (False, set()))  # (params, _field_kinds(params))
        # The observation entries the law read at its last predict (BoundedFields), their indices and bounds.
        self._read: list[str] = []
        self._read_plan: tuple[int, list[int], Array, Array, list[float]] | None = None
        self._index = {name: i for i, name in enumerate(self.layout.names)}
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
            task.robot,
            (lambda: unwrapped.nominal_params) if live else unwrapped.nominal_params,
            task.dt,
            action_low=expected.low.astype(np.float64),
            action_high=expected.high.astype(np.float64),
            layout=task.layout,
            **gains,
        )

    @property
    def nominal_params(self) -> Any:
        """The controller's model of the robot (never the true parameters)."""
        return self._params_source()

    def follow(self, source: Callable[[], Any]) -> None:
        """Read the nominal parameters from ``source()`` at every ``predict`` from now on.

        For an evaluation that runs several scenarios in one vector env (``baselines.benchmark``): ``source``
        returns the nominal parameters of the rows this controller drives (fields floats or arrays of one value
        per row of its batch), e.g. the env's own, restricted to those rows. Still only nominal parameters:
        the controller never reads the true plant.
        """
        if not callable(source):
            raise ValueError(f"source must be a callable returning the nominal parameters, got {source!r}")
        self._params_source = source

    # -- the functional interface (module docstring) --------------------------------------------
    def initial_state(self, xp: Any, zero: Value) -> Any:
        """The law's state at the start of an episode, of ``zero``'s type and shape (stateless: ``()``)."""
        return ()

    def law(
        self, xp: Any, nominal: NominalTable, fields: Mapping[str, Value], angles: list[Value], state: Any
    ) -> tuple[tuple[Value, Value, Value], tuple[Value, ...], Any]:
        """The desired body twist (ᵐẋ [m/s], ᵐẏ [m/s], θ̇ [rad/s]) at the measured ``angles`` (every wheel's β,
        table order, ``agents.table.measured_angles``), one rate β̇ [rad/s] per steerable wheel (table order),
        and the new state; ``agents.table.drive_commands`` is the IKM.

        ``nominal``: the table at the nominal lengths, its scale and the nominal parameters
        (``agents.table.NominalTable``); ``fields``: the bounded observation entries by name.
        """
        raise NotImplementedError

    def act(self, xp: Any, params: Any, fields: Fields, state: Any) -> tuple[Any, ...]:
        """(*actions, state): the m actuator commands [rad/s], within the bounds, and the next state.

        The robot's ``action_names`` (driven wheels' φ̇, then steered wheels' β̇, table order): (φ̇1, φ̇2, state)
        on the (2,0) robot, (φ̇3, β̇, state) on the (1,1) robot.

        ``fields``: the observation's entries by name or in layout order (each a float or an
        array), saturated here at ±OBSERVATION_LIMIT (±1 for sin/cos e_θ); ``params``: the
        nominal parameters; ``state``: from ``initial_state`` or the previous ``act``.
        """
        values = [fields[name] for name in self.layout.names] if isinstance(fields, Mapping) else fields
        if len(values) != len(self.layout):
            raise ValueError(f"fields must hold the {len(self.layout)} entries {self.layout.names}, got {len(values)}")
        bounded = {
            name: xp.clip(value, -bound, bound)
            for name, value, bound in zip(self.layout.names, values, self._bounds, strict=True)
        }
        return self._act_bounded(xp, params, bounded, state)

    def _act_bounded(self, xp: Any, params: Any, bounded: Mapping[str, Value], state: Any) -> tuple[Any, ...]:
        """``act`` on entries already saturated at their bounds (``predict``'s numpy path clips them in one call)."""
        nominal = self.geometry.nominal(params)
        angles = measured_angles(xp, self.geometry, bounded, params)
        twist, steering, state = self.law(xp, nominal, bounded, angles, state)
        actions = drive_commands(xp, self.geometry, nominal, twist, steering, angles, self.dt)
        clipped = (xp.clip(a, low, high) for a, (low, high) in zip(actions, self._action_bounds, strict=True))
        return (*clipped, state)

    # -- the policy interface -----------------------------------------------------------------
    def predict(
        self,
        observation: Array,
        state: Any = None,
        episode_start: Array | None = None,
        deterministic: bool = False,
    ) -> tuple[Array, Any]:
        """(actions, state): float32 (m,) or (N, m) within the bounds for an observation (k,) or a batch (N, k).

        SB3's contract, state in and state out: ``state`` is the law's state returned by the
        previous call for the same rollout (None: every row starts a new episode), and the
        returned state is the one to pass with the next observation of that rollout. The
        controller object keeps none of it, so one object drives any number of independent
        rollouts. ``episode_start`` (bool, shape (N,)) resets the rows whose episode has just
        begun. A stateless law (static, Lyapunov, pure pursuit, Stanley) returns None. The
        state is a tree of floats after a single observation, of (N,) arrays after a batch;
        a single row may pass between the two. ``deterministic`` is accepted for SB3's
        interface (the laws are deterministic). One observation runs the law on Python floats,
        a batch on numpy (module docstring).
        """
        obs = self.check_observation(observation)
        params = self.nominal_params
        if obs.ndim == 1 and self._has_float_fields(params):
            values = obs.tolist()
            if not all(map(math.isfinite, values)):
                raise ValueError(f"observation must be finite, got {values}")
            law_state = self.begin_state(scalar, 1, state, episode_start)
            kernel = self._law_kernel(params)
            if kernel is not None:
                actions, law_state = kernel(scalar, values, params, law_state)
            else:  # the entries the law reads, saturated as act does (the same numbers), made on demand
                *actions, law_state = self._act_bounded(scalar, params, BoundedFields(self, scalar, values), law_state)
            return np.array(actions, dtype=np.float32), (None if law_state == () else law_state)
        if not np.all(np.isfinite(obs)):
            raise ValueError(f"observation must be finite, got {obs.tolist()}")
        columns = np.ascontiguousarray(np.atleast_2d(obs).T, dtype=np.float64)
        law_state = self.begin_state(np, columns.shape[1], state, episode_start)
        kernel = self._law_kernel(params)
        if kernel is not None and columns.shape[1] <= FLOAT_BATCH and self._has_row_fields(params, columns.shape[1]):
            action, law_state = kernel.over_rows(np.atleast_2d(obs).tolist(), params, law_state)
            action = action.astype(np.float32)
            return (action[0] if obs.ndim == 1 else action), (None if law_state == () else law_state)
        if kernel is not None:
            actions, law_state = kernel(np, columns, params, law_state, rows=columns.shape[1])
        else:  # saturated as act does (the same numbers) in one call: numpy's per-call cost, once per entry, was
            # half of the law's time on a batch
            *actions, law_state = self._act_bounded(np, params, BoundedFields(self, np, columns), law_state)
        action = np.stack(np.broadcast_arrays(*actions), axis=-1).astype(np.float32)
        return (action[0] if obs.ndim == 1 else action), (None if law_state == () else law_state)

    def check_observation(self, observation: Array) -> Array:
        """``observation`` as an array of shape (k,) or (N, k), or a ValueError naming the layout's entries."""
        obs = np.asarray(observation)
        size = len(self.layout)
        if obs.ndim not in (1, 2) or obs.shape[-1] != size:
            raise ValueError(
                f"observation must have shape ({size},) or (N, {size}) for the {self.robot} "
                f"robot (entries {self.layout.names}), got {obs.shape}; pass the env's observation unchanged"
            )
        return obs

    @staticmethod
    def start_flags(rows: int, episode_start: Array | None) -> Array | None:
        """``episode_start`` as a bool array of shape (rows,) (None stays None), or a ValueError."""
        if episode_start is None:
            return None
        start = np.asarray(episode_start, dtype=bool).reshape(-1)
        if start.shape != (rows,):
            raise ValueError(f"episode_start must have shape ({rows},), got {np.shape(episode_start)}")
        return start

    # -- helpers ----------------------------------------------------------------------------------
    def _law_kernel(self, params: Any) -> LawKernel | None:
        """``act`` compiled for parameters of this structure (``agents.law_kernel``; the state's is the law's own),
        built at the first call and kept per structure; None for a law the tracer cannot follow."""
        key = (type(params), getattr(params, "table", None))
        kernels = self.__dict__.setdefault("_kernels", {})
        if key not in kernels:
            kernels[key] = LawKernel.build(self, params, self.initial_state(scalar, 0.0))
        return kernels[key]

    def _has_float_fields(self, params: Any) -> bool:
        """Whether every field of ``params`` is a Python float (the float path needs it); cached per object."""
        return self._field_kinds(params)[0]

    def _has_row_fields(self, params: Any, rows: int) -> bool:
        """Whether every field of ``params`` is a Python float or a float64 array of shape (``rows``,) (the float
        loop over a batch, ``LawKernel.over_rows``, takes each row's values); cached per object."""
        floats, shapes = self._field_kinds(params)
        return floats or shapes <= {(rows,)}

    def _field_kinds(self, params: Any) -> tuple[bool, set]:
        """(every field a Python float, the shapes of the 1-D float64 array fields; {("other",)}, which matches no
        row count, if a field of another kind is among them)."""
        if self._param_kinds[0] is not params:
            fields = [value for name, value in vars(params).items() if name != "table"]
            floats = all(type(value) is float for value in fields)
            arrays = [value for value in fields if type(value) is not float]
            ok = all(isinstance(v, np.ndarray) and v.dtype == np.float64 and v.ndim == 1 for v in arrays)
            shapes = {value.shape for value in arrays} if ok else {("other",)}
            self._param_kinds = (params, (floats, shapes))
        return self._param_kinds[1]

    def begin_state(self, xp: Any, rows: int, state: Any, episode_start: Array | None) -> Any:
        """The law's state for ``rows`` rows on ``xp`` (``scalar`` or numpy): ``state`` (None: new episodes) with
        the rows whose episode starts reset; a ValueError if ``state`` holds another number of rows."""
        start = self.start_flags(rows, episode_start)
        zero = 0.0 if xp is scalar else np.zeros(rows)
        fresh = self.initial_state(xp, zero)
        if state is None or fresh == ():
            return fresh
        leaves = tree_leaves(state)
        if all(type(leaf) in (float, bool) for leaf in leaves):
            held = {None}  # a row of Python values (the float path's)
        else:
            held = {np.shape(leaf)[0] if np.ndim(leaf) else None for leaf in leaves}
        if len(held) != 1 or not ({None, rows} >= held if rows == 1 else held == {rows}):
            raise ValueError(
                f"state must be the state predict returned for the same {rows} row(s), got leaves of shapes "
                f"{[np.shape(leaf) for leaf in leaves]}; pass state=None to start new episodes"
            )
        if xp is scalar and held != {None}:  # one row, from the numpy path to the float one
            state = row_of(state, 0)
        elif xp is not scalar and held == {None}:  # one row, from the float path to the numpy one
            state = stack_rows([state])
        if start is not None and start.any():
            mask = bool(start[0]) if xp is scalar else start
            state = tree_map(lambda new, old: xp.where(mask, new, old), fresh, state)
        return state


class BoundedFields(dict):
    """The observation entries by name, saturated at their bounds (``act``'s clip, the same numbers), for
    ``predict``: those the law read at the previous call are made at once (floats: Python's comparisons; a batch:
    one numpy clip of their rows), any other when the law first reads it (then remembered for the next call).

    A dict, so a law reads ``fields[name]`` at dict speed; membership, ``get`` and iteration see the whole layout.
    Building all k entries per call (k = 53 with the preview) cost more than many laws themselves.
    """

    def __init__(self, controller: Controller, xp: Any, values: Any) -> None:
        super().__init__()
        self._controller, self._xp, self._values = controller, xp, values
        read = controller._read
        plan = controller._read_plan
        if not read:
            return
        if plan is None or plan[0] != len(read):
            index = [controller._index[name] for name in read]
            bounds = [controller._bounds[i] for i in index]
            column = np.array(bounds, dtype=np.float64)[:, None]
            plan = controller._read_plan = (len(read), index, -column, column, bounds)
        _, index, low, high, bounds = plan
        if xp is scalar:
            for name, i, bound in zip(read, index, bounds, strict=True):
                value = values[i]
                dict.__setitem__(self, name, -bound if value < -bound else (bound if value > bound else value))
        else:
            for name, row in zip(read, np.clip(values[index], low, high), strict=True):
                dict.__setitem__(self, name, row)

    def __missing__(self, name: str) -> Any:
        controller = self._controller
        i = controller._index[name]  # KeyError for a name the layout lacks, as a dict would
        bound = controller._bounds[i]
        value = self._xp.clip(self._values[i], -bound, bound)
        dict.__setitem__(self, name, value)
        controller._read.append(name)
        return value

    def _complete(self) -> None:
        for name in self._controller.layout.names:
            if not dict.__contains__(self, name):
                self[name]  # made by __missing__

    def __contains__(self, name: object) -> bool:
        return name in self._controller._index

    def get(self, name: str, default: Any = None) -> Any:
        return self[name] if name in self._controller._index else default

    def __iter__(self) -> Any:
        self._complete()
        return iter(self._controller.layout.names)

    def __len__(self) -> int:
        return len(self._controller.layout.names)

    def keys(self) -> Any:
        self._complete()
        return dict.keys(self)

    def values(self) -> Any:
        self._complete()
        return dict.values(self)

    def items(self) -> Any:
        self._complete()
        return dict.items(self)


def tree_leaves(tree: Any) -> list[Any]:
    """The leaves of a state tree (named or plain tuples of floats or arrays), in order."""
    if is_tree(tree):
        return [leaf for child in tree for leaf in tree_leaves(child)]
    return [tree]


def resolve_robot(robot: Any) -> Any:
    """``robot`` itself (any robot of ``mobile_envs``: it has a ``table``), or the robot a registered name makes
    (``mobile_envs.registry.make_robot``; ``"wheeled"`` is Table 2.1's)."""
    if isinstance(robot, str):
        return registry.make_robot(robot)
    if not isinstance(getattr(robot, "table", None), WheelTable):
        raise ValueError(
            f"robot must be a registered name {list(registry.ROBOT_NAMES)} or a mobile_envs robot (with a wheel "
            f"table), got {robot!r}"
        )
    return robot


def default_gain(defaults: Mapping[Any, float], key: Any, value: float | None, name: str, unit: str = "") -> float:
    """``value`` checked > 0, or ``defaults[key]`` (the report's gain for that kind of robot) when None."""
    return check_positive(name, defaults[key] if value is None else value, unit)
