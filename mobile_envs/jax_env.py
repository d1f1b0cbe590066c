"""The tracking task as a jit-able JAX env with gymnax's API (optional extra ``jax``).

The same kernel as the numpy envs (``mobile_envs.task``: robots, integrators, references,
observation, reward, termination), run with ``xp = jax.numpy``. Nothing here restates the
physics: it binds the kernel to JAX's arrays, keys and pytrees.

>>> import jax, jax.numpy as jnp
>>> from mobile_envs.jax_env import make_jax
>>> env = make_jax("mobile_envs/DiffDrive-v0", trajectory="random", initial_error=(0.3, 0.5))
>>> params = env.default_params
>>> obs, state = env.reset(jax.random.key(0), params)
>>> obs, state, reward, done, info = env.step(jax.random.key(1), state, jnp.array([20.0, 20.0]), params)

API (gymnax's ``Environment``): ``reset(key, params) -> (obs, state)``, ``step(key, state,
action, params) -> (obs, state, reward, done, info)`` with autoreset (a finished episode
returns the first observation of the next one; ``info`` holds the finished step's
diagnostics, ``terminated``, ``truncated`` and ``discount``), ``reset_env`` / ``step_env``
without autoreset. One env is one episode; ``jax.vmap`` makes a batch (one key per
sub-env), ``jax.lax.scan`` a rollout.

``EnvParams`` is a pytree: the true robot parameters, the reference's parameters, the model
error ε, the termination distance and the observation noise's standard deviation can be
vmapped over (``params._replace(robot=...)``). What sets shapes or code paths is static, fixed
at construction: the robot, the reference's kind, dt, the episode length, the integrator,
which randomisations are on and their ranges.

Precision: float32 by default; float64 where the user has enabled JAX's x64 mode
(``jax.config.update("jax_enable_x64", True)``; this library never flips that flag). The
keywords are validated once, at construction, by the same checks and messages as the numpy
envs; inside ``jit`` nothing can raise, so a non-finite action is applied as zero (the motors
stop) and flagged in ``info["invalid_action"]``, never propagated as NaN.

Random draws use JAX's keys: the same seed gives the same episode within this backend, but
not the numpy envs' episodes (their generators differ); the kernel is the same (tested by
running the numpy envs' episode states through this env, ``tests/mobile_envs/test_jax_env.py``).
"""

from __future__ import annotations

import copy
import dataclasses
from typing import Any, NamedTuple

from gymnasium.error import DependencyNotInstalled

try:
    import jax
    import jax.numpy as jnp
except ImportError as error:  # pragma: no cover - exercised by the test that hides jax
    raise DependencyNotInstalled('JAX is not installed, run `pip install "mobile-envs[jax]"`') from error

from mobile_envs import ROBOT_ENV_IDS
from mobile_envs.params import DiffDriveParams, TricycleParams
from mobile_envs.task import TaskState, TrackingTask
from mobile_envs.validation import check_choice
from mobile_envs.wheeled import WheeledParams


def _register_params_pytrees() -> None:
    """Make the robot parameter dataclasses pytrees (leaves: their numeric fields; no re-validation on
    unflatten). A ``WheeledParams``' table is static (the pytree's auxiliary data): it sets the code."""
    for cls in (DiffDriveParams, TricycleParams, WheeledParams):
        names = tuple(field.name for field in dataclasses.fields(cls) if field.name != "table")

        def flatten(params: Any, names: tuple[str, ...] = names) -> tuple[list[Any], Any]:
            return [getattr(params, name) for name in names], getattr(params, "table", None)

        def unflatten(table: Any, children: Any, cls: type = cls, names: tuple[str, ...] = names) -> Any:
            out = object.__new__(cls)
            if table is not None:
                object.__setattr__(out, "table", table)
            for name, value in zip(names, children, strict=True):
                object.__setattr__(out, name, value)
            return out

        try:
            jax.tree_util.register_pytree_node(cls, flatten, unflatten)
        except ValueError:  # already registered (module reloaded)
            pass


_register_params_pytrees()


class EnvParams(NamedTuple):
    """What a rollout may vmap over (see the module docstring)."""

    robot: Any  # DiffDriveParams or TricycleParams: the true plant
    reference: Any  # the reference's parameters (a named tuple)
    model_error: Any  # ε of the controllers' nominal model (ignored with randomize_model_error)
    max_position_error: Any  # [m]
    observation_noise: Any  # standard deviation (0 when the env was made without noise)


class Sampler:
    """The part of ``numpy.random.Generator`` that the kernel's draws use, over a JAX key.

    Each call consumes a fresh subkey, so a sequence of draws from one ``Sampler`` is
    deterministic in its key.
    """

    def __init__(self, key: Any) -> None:
        self.key = key

    def _next(self) -> Any:
        self.key, key = jax.random.split(self.key)
        return key

    def random(self) -> Any:
        return jax.random.uniform(self._next(), dtype=_float())

    def uniform(self, low: Any = 0.0, high: Any = 1.0, size: Any = None) -> Any:
        shape = () if size is None else tuple(size) if isinstance(size, tuple) else (size,)
        return jax.random.uniform(self._next(), shape, dtype=_float(), minval=low, maxval=high)

    def normal(self, loc: Any = 0.0, scale: Any = 1.0, size: Any = None) -> Any:
        shape = () if size is None else tuple(size) if isinstance(size, tuple) else (size,)
        return loc + scale * jax.random.normal(self._next(), shape, dtype=_float())

    def dirichlet(self, alpha: Any) -> Any:
        return jax.random.dirichlet(self._next(), jnp.asarray(alpha, dtype=_float()))


def _float() -> Any:
    """The default float: float32, or float64 when the user enabled x64."""
    return jnp.zeros(()).dtype


class JaxTrackingEnv:
    """The tracking task for one robot, functional and jit-able (see the module docstring).

    Args:
        robot: a robot name of ``mobile_envs.ROBOT_ENV_IDS`` (the hand-written ones and those built
            from wheel tables; ``"wheeled"`` takes ``wheel_table``).
        **kwargs: the task's keywords (``mobile_envs.task.TrackingTask``): trajectory, dt,
            episode_seconds, model_error, randomize_model_error, observation_noise,
            initial_error, max_position_error, integrator and the robot's parameters.
    """

    def __init__(self, robot: str, **kwargs: Any) -> None:
        self.task = TrackingTask(check_choice("robot", robot, sorted(ROBOT_ENV_IDS)), **kwargs)
        self.num_actions = self.task.robot.n_actions  # gymnax's attribute
        self.action_space = self.task.action_space
        self.observation_space = self.task.observation_space

    @property
    def name(self) -> str:
        return ROBOT_ENV_IDS[self.task.robot.name]

    @property
    def default_params(self) -> EnvParams:
        """The parameters the env was made with."""
        task = self.task
        return EnvParams(
            task.params, task.reference_params, task.model_error, task.max_position_error, task.observation_noise
        )

    def _bound(self, params: EnvParams | None) -> TrackingTask:
        """The kernel with ``params``' (possibly traced) values in place of the constructed ones."""
        if params is None:
            return self.task
        task = copy.copy(self.task)
        task.params = params.robot
        task.reference_params = params.reference
        task.model_error = params.model_error
        task.max_position_error = params.max_position_error
        task.observation_noise = params.observation_noise
        task.action_high = task.robot.action_high(params.robot)
        return task

    # -- gymnax's API ---------------------------------------------------------------------------
    def reset_env(self, key: Any, params: EnvParams | None = None) -> tuple[Any, TaskState]:
        """A new episode: (observation, state), without autoreset logic."""
        task = self._bound(params)
        key_reset, key_noise = jax.random.split(key)
        draws = task.draw_reset(jnp, Sampler(key_reset))
        state = task.initial(jnp, draws, jnp.zeros((), dtype=_float()))
        state = jax.tree_util.tree_map(lambda leaf: jnp.asarray(leaf), state)
        return self._observe(task, state, key_noise), state

    def step_env(self, key: Any, state: TaskState, action: Any, params: EnvParams | None = None) -> tuple:
        """One control period without autoreset: (observation, state, reward, done, info)."""
        task = self._bound(params)
        action = jnp.asarray(action)
        if action.shape != (self.num_actions,):
            shape = (self.num_actions,)
            raise ValueError(f"action must have shape {shape} (use jax.vmap for a batch), got {action.shape}")
        valid = jnp.all(jnp.isfinite(action))
        action = jnp.where(valid, action, 0.0)
        state = task.transition(jnp, state, tuple(action[k] for k in range(self.num_actions)))
        tracking = task.track(jnp, state)
        observation = self._observe(task, state, key, tracking)
        reward = task.reward(jnp, state, tracking)
        terminated = task.terminal(jnp, state, tracking)
        truncated = task.truncated(jnp, state)
        info = {key: _as_array(value) for key, value in task.info_fields(jnp, state, tracking).items()}
        info.update(terminated=terminated, truncated=truncated, invalid_action=~valid)
        info["discount"] = jnp.where(terminated, 0.0, 1.0)
        return observation, state, reward, terminated | truncated, info

    def reset(self, key: Any, params: EnvParams | None = None) -> tuple[Any, TaskState]:
        """gymnax's ``reset``: ``reset_env`` with the default parameters when ``params`` is None."""
        return self.reset_env(key, self.default_params if params is None else params)

    def step(self, key: Any, state: TaskState, action: Any, params: EnvParams | None = None) -> tuple:
        """gymnax's ``step``: ``step_env``, then a reset where the episode ended (same-step autoreset)."""
        params = self.default_params if params is None else params
        key_step, key_reset = jax.random.split(key)
        obs_step, state_step, reward, done, info = self.step_env(key_step, state, action, params)
        obs_reset, state_reset = self.reset_env(key_reset, params)
        state = jax.tree_util.tree_map(lambda new, old: jnp.where(done, new, old), state_reset, state_step)
        return jnp.where(done, obs_reset, obs_step), state, reward, done, info

    def _observe(self, task: TrackingTask, state: TaskState, key: Any, tracking: Any = None) -> Any:
        tracking = task.track(jnp, state) if tracking is None else tracking
        noise = None
        if self.task.observation_noise > 0.0:  # static: the env was made with noise
            noise = task.observation_noise * jax.random.normal(key, (task.noise_size,), dtype=_float())
        entries = task.observation(jnp, state, tracking, noise)
        return jnp.stack(jnp.broadcast_arrays(*entries)).astype(jnp.float32)


def _as_array(value: Any) -> Any:
    return jnp.stack(jnp.broadcast_arrays(*value)) if isinstance(value, tuple) else jnp.asarray(value)


def make_jax(env_id: str, **kwargs: Any) -> JaxTrackingEnv:
    """The JAX env of a registered id (``"mobile_envs/DiffDrive-v0"``, ``"mobile_envs/Omni-v0"``, ...)."""
    robots = {env: robot for robot, env in ROBOT_ENV_IDS.items()}
    return JaxTrackingEnv(robots[check_choice("env_id", env_id, sorted(robots))], **kwargs)
