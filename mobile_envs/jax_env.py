"""The tracking task as a gymnax ``Environment`` (optional extra ``jax``: JAX and gymnax ≥ 1.0).

The same kernel as the numpy envs (``mobile_envs.task``: robots, integrators, references,
plant, observation, reward, termination), run with ``xp = jax.numpy``. Nothing here restates
the physics or copies the task: ``reset_env`` and ``step_env`` call its pure functions with
the ``EnvParams`` they are given and with variates drawn from their key.

>>> import jax, jax.numpy as jnp
>>> from mobile_envs.jax_env import make_jax
>>> env = make_jax("mobile_envs/DiffDrive-v0", trajectory="random", initial_error=(0.3, 0.5))
>>> params = env.default_params
>>> obs, state = env.reset(jax.random.key(0), params)
>>> action = jnp.array([20.0, 20.0])
>>> obs, state, reward, terminated, truncated, info = env.step(jax.random.key(1), state, action, params)

API (gymnax ≥ 1.0's ``Environment``, which this class subclasses): ``reset(key, params) ->
(obs, state)``; ``step(key, state, action, params) -> (obs, state, reward, terminated,
truncated, info)`` with gymnax's autoreset (a finished episode returns the first observation
of the next one, and ``info["final_observation"]`` the last of the finished one); truncation
at ``params.max_steps_in_episode`` (``is_truncated``); ``info["discount"]`` is 0 only on
termination. ``reset_env`` / ``step_env`` are the kernel without autoreset;
``action_space(params)`` and ``observation_space(params)`` are gymnax spaces (the action
bounds follow a vmapped limit). One env is one episode; ``jax.vmap`` makes a batch (one key
per sub-env), ``jax.lax.scan`` a rollout. ``FiveTupleStep`` adapts the env to libraries that
still unpack gymnax's old ``(obs, state, reward, done, info)``.

``EnvParams`` (``mobile_envs.task.EnvParams``) is a pytree: the robot's parameters and limits,
the reference's parameters, ε and its range, the start offset, the termination distance, the
noise, the plant's values and ranges and the episode length can be vmapped over
(``params.replace(robot=...)``). What sets shapes or code paths is static, fixed at
construction: the robot, the reference's kind, dt, the integrator, which randomisations and
plant effects are on, and the longest action delay.

Random draws: one subkey per variate of ``TrackingTask.reset_specs`` (in its documented
order) and of the noise; no key is stored anywhere. The same seed gives the same episode within
this backend, not the numpy envs' episodes (their generators differ); the kernel is the same
(tested by running the numpy envs' episode states through this env).

Precision: float32 by default; float64 where the user has enabled JAX's x64 mode
(``jax.config.update("jax_enable_x64", True)``; this library never flips that flag). The
keywords are validated once, at construction, by the same checks and messages as the numpy
envs; inside ``jit`` nothing can raise, so a non-finite action is applied as zero (the motors
stop) and flagged in ``info["invalid_action"]``, never propagated as NaN.
"""

from __future__ import annotations

from typing import Any

from gymnasium.error import DependencyNotInstalled

try:
    import jax
    import jax.numpy as jnp
except ImportError as error:  # pragma: no cover - exercised by the test that hides jax
    raise DependencyNotInstalled('JAX is not installed, run `pip install "mobile-envs[jax]"`') from error
try:
    from gymnax.environments import spaces
    from gymnax.environments.environment import Environment
except ImportError as error:  # pragma: no cover - exercised by the test that hides gymnax
    raise DependencyNotInstalled('gymnax >= 1.0 is not installed, run `pip install "mobile-envs[jax]"`') from error

from mobile_envs.backend import Draw
from mobile_envs.params import register_jax_pytrees
from mobile_envs.registry import ROBOT_NAMES, spec, spec_for_id
from mobile_envs.task import EnvParams, ResetDraws, TaskState, TrackingTask
from mobile_envs.validation import check_choice

__all__ = ["EnvParams", "FiveTupleStep", "JaxTrackingEnv", "draw_jax", "make_jax"]


register_jax_pytrees()  # the robot parameter dataclasses as pytrees (mobile_envs.params)


def _float() -> Any:
    """The default float: float32, or float64 when the user enabled x64."""
    return jnp.zeros(()).dtype


def draw_jax(key: Any, specs: tuple[Draw, ...]) -> tuple[Any, ...]:
    """The values of ``specs`` (``mobile_envs.backend.Draw``), one subkey of ``key`` each, in order."""
    if not specs:
        return ()
    values = []
    for subkey, item in zip(jax.random.split(key, len(specs)), specs, strict=True):
        shape = (item.size,) if item.size else ()
        if item.kind == "uniform":
            value = jax.random.uniform(subkey, shape, dtype=_float())
        elif item.kind == "normal":
            value = jax.random.normal(subkey, shape, dtype=_float())
        elif item.kind == "dirichlet":
            value = jax.random.dirichlet(subkey, jnp.ones(item.size, dtype=_float()))
        else:  # integers on {low, …, high}
            low, high = jnp.asarray(item.low).astype(int), jnp.asarray(item.high).astype(int)
            value = jax.random.randint(subkey, (), low, high + 1).astype(_float())
        values.append(tuple(value[i] for i in range(item.size)) if item.size and item.kind != "normal" else value)
    return tuple(values)


class JaxTrackingEnv(Environment):
    """The tracking task for one robot, a gymnax ``Environment`` (see the module docstring).

    Args:
        robot: a robot name (``mobile_envs.task.ROBOT_NAMES``; ``"wheeled"`` takes ``wheel_table``).
        **kwargs: the task's keywords (``mobile_envs.task.TrackingTask``), every one the numpy
            envs take: trajectory, dt, episode_seconds, model_error, randomize_model_error,
            observation_noise, initial_error, max_position_error, integrator, previous_action,
            reference_preview, the plant's (plant_scale, motor_time_constant, action_delay,
            wheel_slip, randomize_plant) and the robot's parameters.
    """

    def __init__(self, robot: str, **kwargs: Any) -> None:
        self.task = TrackingTask(check_choice("robot", robot, ROBOT_NAMES), **kwargs)
        if self.task.legacy_draw:
            raise ValueError(
                f"the reference {self.task.trajectory_name!r} overrides draw(); the JAX env needs its "
                "draw_specs() and episode() (mobile_envs.references.Reference)"
            )

    # -- gymnax's Environment -------------------------------------------------------------------
    @property
    def name(self) -> str:
        return spec(self.task.robot.name).env_id

    @property
    def num_actions(self) -> int:
        return self.task.robot.n_actions

    @property
    def default_params(self) -> EnvParams:
        """The parameters the env was made with."""
        return self.task.default_params

    def action_space(self, params: EnvParams | None = None) -> spaces.Box:
        """Box(−u_max, u_max, (m,), float32): the actuators' limits of ``params.robot``."""
        params = self.default_params if params is None else params
        high = jnp.asarray(self.task.robot.action_high(params.robot), dtype=jnp.float32)
        return spaces.Box(-high, high, (self.num_actions,), jnp.float32)

    def observation_space(self, params: EnvParams | None = None) -> spaces.Box:
        """Box((k,), float32): ±1 for the sines and cosines, unbounded otherwise (``mobile_envs.observation``)."""
        high = jnp.asarray(self.task.observation_space.high)
        return spaces.Box(-high, high, (len(self.task.layout),), jnp.float32)

    def reset_env(self, key: Any, params: EnvParams) -> tuple[Any, TaskState]:
        """A new episode: (observation, state), without autoreset logic."""
        task = self.task
        key_reset, key_noise = jax.random.split(key)
        specs = task.reset_specs(params)
        keys = jax.random.split(key_reset, len(specs))
        draws = ResetDraws(*(draw_jax(k, group) for k, group in zip(keys, specs, strict=True)))
        state = task.initial(jnp, params, draws, jnp.zeros((), dtype=_float()))
        state = jax.tree_util.tree_map(jnp.asarray, state)
        return self._observe(params, state, key_noise), state

    def step_env(self, key: Any, state: TaskState, action: Any, params: EnvParams) -> tuple:
        """One control period without autoreset: (observation, state, reward, terminated, info)."""
        task = self.task
        action = jnp.asarray(action, dtype=_float())
        if action.shape != (self.num_actions,):
            shape = (self.num_actions,)
            raise ValueError(f"action must have shape {shape} (use jax.vmap for a batch), got {action.shape}")
        valid = jnp.all(jnp.isfinite(action))
        action = jnp.where(valid, action, 0.0)
        state = task.transition(jnp, params, state, tuple(action[k] for k in range(self.num_actions)))
        tracking = task.track(jnp, params, state)
        observation = self._observe(params, state, key, tracking)
        reward = task.reward(jnp, params, state, tracking)
        terminated = task.terminal(jnp, params, state, tracking)
        info = {name: _as_array(value) for name, value in task.info_fields(jnp, params, state, tracking).items()}
        info.update(invalid_action=~valid, discount=jnp.where(terminated, 0.0, 1.0))
        return observation, state, reward, terminated, info

    def is_truncated(self, state: TaskState, params: EnvParams) -> Any:
        """The time limit: step ≥ ``params.max_steps_in_episode``."""
        return self.task.truncated(jnp, params, state)

    def is_terminated(self, state: TaskState, params: EnvParams) -> Any:
        """Tracking lost: ‖h^d − O_m‖ > ``params.max_position_error``."""
        return self.task.terminal(jnp, params, state, self.task.track(jnp, params, state))

    def observe(self, key: Any, state: TaskState, action: Any, params: EnvParams) -> Any:
        """gymnax's observation hook: the observation of ``state`` (noise from ``key``; ``action`` unused)."""
        return self._observe(params, state, key)

    def _observe(self, params: EnvParams, state: TaskState, key: Any, tracking: Any = None) -> Any:
        task = self.task
        tracking = task.track(jnp, params, state) if tracking is None else tracking
        (variates,) = draw_jax(key, task.noise_specs()) or (None,)
        entries = task.observation(jnp, params, state, tracking, task.noise(params, variates))
        return jnp.stack(jnp.broadcast_arrays(*entries)).astype(jnp.float32)


def _as_array(value: Any) -> Any:
    return jnp.stack(jnp.broadcast_arrays(*value)) if isinstance(value, tuple) else jnp.asarray(value)


class FiveTupleStep:
    """The env with gymnax's pre-1.0 ``step``: ``(obs, state, reward, done, info)``, done = terminated | truncated
    (``info`` keeps ``terminated``, ``truncated`` and ``final_observation``), for libraries written for it.
    Everything else is the wrapped env's."""

    def __init__(self, env: JaxTrackingEnv) -> None:
        self.env = env

    def __getattr__(self, name: str) -> Any:
        return getattr(self.env, name)

    def step(self, key: Any, state: TaskState, action: Any, params: EnvParams | None = None) -> tuple:
        obs, state, reward, terminated, truncated, info = self.env.step(key, state, action, params)
        return obs, state, reward, jnp.logical_or(terminated, truncated), info


def make_jax(env_id: str, **kwargs: Any) -> JaxTrackingEnv:
    """The JAX env of a registered id (``"mobile_envs/DiffDrive-v0"``, ``"mobile_envs/Omni-v0"``, ...)
    with the keywords ``gym.make`` takes for it."""
    from mobile_envs.registry import ENV_IDS

    return JaxTrackingEnv(spec_for_id(check_choice("env_id", env_id, sorted(ENV_IDS))).name, **kwargs)
