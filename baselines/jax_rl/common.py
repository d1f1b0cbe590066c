"""What the JAX PPO and SAC share: the training env, observation statistics, plain-jnp MLPs.

The training env (``TrainingEnv``) is the gymnax env of ``mobile_envs.jax_env`` with the SB3
trainer's training distribution (``baselines.sb3_vec_env``), restated over ``jax.numpy`` so the
whole step stays inside ``jit``:

* the policy acts in a ∈ [−1, 1]^m and the env receives u = action_scale ⊙ clip(a, −1, 1) [rad/s];
* the training reward is r_train = r − k_p ‖h^d − O_m‖ − k_θ |e_θ| − P [terminated], from the
  finished step's ``info`` (the true errors, before gymnax's autoreset); ``r`` is kept for
  the progress line;
* ``terminated`` (tracking lost) and ``truncated`` (time limit) stay apart, so the learners
  bootstrap the value of ``info["final_observation"]`` on a truncation only.

Observation normalisation (``RunningStats``) is VecNormalize's: running mean and variance
over every observation seen (Chan et al.'s parallel update, the count starting at ε = 1e-4),
o_n = clip((o − μ) / sqrt(σ² + 1e-8), −c, c) with c = ``clip_obs`` (10).

Networks are lists of ``{"w": (n_in, n_out), "b": (n_out,)}`` layers applied by ``mlp``; the
exported policy (``baselines.jax_policy``) runs the same layers in numpy.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from typing import Any, NamedTuple

from gymnasium.error import DependencyNotInstalled

JAXRL_PIP = 'pip install "mobile-envs[jaxrl]"'
ACTIVATIONS = ("tanh", "relu", "elu")
NORM_EPSILON = 1e-8  # VecNormalize's epsilon in sqrt(var + eps)
COUNT_EPSILON = 1e-4  # VecNormalize's RunningMeanStd initial count


def check_settings(
    settings: Any, integers: Sequence[str] = (), positives: Sequence[str] = (), fractions: Sequence[str] = ()
) -> None:
    """A ValueError naming the first bad field of a settings dataclass: ``integers`` must be ints ≥ 1,
    ``positives`` finite numbers > 0, ``fractions`` in [0, 1], and ``activation`` one of ``ACTIVATIONS`` (the
    config's ``activation_fn``)."""
    for name in integers:
        value = getattr(settings, name)
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise ValueError(f"{name} must be an integer >= 1, got {value!r}")
    for name in positives:
        value = getattr(settings, name)
        if not (math.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
    for name in fractions:
        value = getattr(settings, name)
        if not 0.0 <= value <= 1.0:
            raise ValueError(f"{name} must be in [0, 1], got {value!r}")
    if settings.activation not in ACTIVATIONS:
        raise ValueError(f"activation_fn must be one of {ACTIVATIONS}, got {settings.activation!r}")


def require_jax() -> tuple[Any, Any, Any]:
    """``(jax, jax.numpy, optax)``, or DependencyNotInstalled with the pip command."""
    try:
        import jax
        import jax.numpy as jnp
        import optax
    except ImportError as error:
        raise DependencyNotInstalled(
            f"the JAX training backend needs jax, gymnax and optax ({error}); run `{JAXRL_PIP}`"
        ) from None
    return jax, jnp, optax


def activation_function(name: str) -> Any:
    """The jnp function of an activation name (``ACTIVATIONS``)."""
    jax, jnp, _ = require_jax()
    functions = {"tanh": jnp.tanh, "relu": jax.nn.relu, "elu": jax.nn.elu}
    if name not in functions:
        raise ValueError(f"activation must be one of {ACTIVATIONS}, got {name!r}")
    return functions[name]


# -- networks ----------------------------------------------------------------------------------
def init_mlp(key: Any, sizes: Sequence[int], gains: Sequence[float], orthogonal: bool = True) -> list[dict[str, Any]]:
    """Layers of sizes[0] → … → sizes[-1]: orthogonal weights with ``gains`` (one per layer; SB3's
    ortho_init: √2 hidden, 0.01 policy head, 1 value head) or, without ``orthogonal``, LeCun-uniform
    (torch's ``nn.Linear`` default); zero biases."""
    jax, jnp, _ = require_jax()
    if len(gains) != len(sizes) - 1:
        raise ValueError(f"gains must have one entry per layer ({len(sizes) - 1}), got {len(gains)}")
    layers = []
    for key_layer, n_in, n_out, gain in zip(
        jax.random.split(key, len(gains)), sizes[:-1], sizes[1:], gains, strict=True
    ):
        if orthogonal:
            w = jax.nn.initializers.orthogonal(gain)(key_layer, (n_in, n_out), jnp.float32)
        else:
            bound = 1.0 / float(n_in) ** 0.5
            w = jax.random.uniform(key_layer, (n_in, n_out), jnp.float32, -bound, bound)
        layers.append({"w": w, "b": jnp.zeros((n_out,), jnp.float32)})
    return layers


def mlp(layers: Sequence[dict[str, Any]], x: Any, activation: Any) -> Any:
    """x → activation(x W_0 + b_0) → … → x W_L + b_L (no activation after the last layer)."""
    for layer in layers[:-1]:
        x = activation(x @ layer["w"] + layer["b"])
    return x @ layers[-1]["w"] + layers[-1]["b"]


# -- observation statistics --------------------------------------------------------------------
class RunningStats(NamedTuple):
    """Running mean and variance of the observations (VecNormalize's RunningMeanStd)."""

    mean: Any
    var: Any
    count: Any

    @classmethod
    def create(cls, size: int) -> RunningStats:
        _, jnp, _ = require_jax()
        return cls(jnp.zeros(size, jnp.float32), jnp.ones(size, jnp.float32), jnp.asarray(COUNT_EPSILON, jnp.float32))

    def update(self, batch: Any) -> RunningStats:
        """The statistics after also seeing ``batch`` (B, k) (parallel-variance combination)."""
        batch_mean, batch_var, batch_count = batch.mean(0), batch.var(0), batch.shape[0]
        delta = batch_mean - self.mean
        total = self.count + batch_count
        mean = self.mean + delta * batch_count / total
        m2 = self.var * self.count + batch_var * batch_count + delta**2 * self.count * batch_count / total
        return RunningStats(mean, m2 / total, total)

    def normalize(self, obs: Any, clip: float) -> Any:
        """clip((o − μ) / sqrt(σ² + 1e-8), −clip, clip)."""
        _, jnp, _ = require_jax()
        return jnp.clip((obs - self.mean) / jnp.sqrt(self.var + NORM_EPSILON), -clip, clip)


# -- the training env --------------------------------------------------------------------------
class ResetPool(NamedTuple):
    """K fresh episode starts per sub-env, drawn at once (``TrainingEnv.reset_pool``), and how many each has used."""

    obs: Any  # (K, N, k)
    state: Any  # leaves (K, N, ...)
    used: Any  # (N,) int32


class Transition(NamedTuple):
    """One batched env step as the learners see it."""

    obs: Any  # (N, k) raw next observation (after autoreset)
    final_obs: Any  # (N, k) raw last observation of the finished step (== obs unless done)
    reward: Any  # (N,) training reward r_train
    env_reward: Any  # (N,) the env's reward r
    terminated: Any  # (N,) bool, tracking lost
    truncated: Any  # (N,) bool, time limit (and not terminated)
    distance: Any  # (N,) ‖h^d − O_m‖ [m] after the step
    reused: Any = None  # (N,) bool, the reset reused a pool's last start (``step_pooled`` only)


@dataclasses.dataclass(frozen=True)
class TrainingEnv:
    """N copies of the JAX env with the trainer's action scaling and reward shaping (module docstring).

    Args:
        env_id: a registered id (``"mobile_envs/DiffDrive-v0"``).
        num_envs: N, the sub-envs of one learner (one seed).
        action_scale: m physical half-ranges [rad/s], each in (0, the env's limit].
        env_kwargs: the env's keywords (the config's ``env_kwargs``).
        position_penalty: k_p [1/m] (≥ 0).
        heading_penalty: k_θ [1/rad] (≥ 0).
        termination_penalty: P (≥ 0), once per lost track.
    """

    env_id: str
    num_envs: int
    action_scale: tuple[float, ...]
    env_kwargs: dict[str, Any] = dataclasses.field(default_factory=dict)
    position_penalty: float = 0.0
    heading_penalty: float = 0.0
    termination_penalty: float = 0.0

    def __post_init__(self) -> None:
        import numpy as np

        from baselines.sb3_vec_env import check_action_scale
        from mobile_envs.jax_env import make_jax

        require_jax()
        if isinstance(self.num_envs, bool) or not isinstance(self.num_envs, int) or self.num_envs < 1:
            raise ValueError(f"num_envs must be an integer >= 1, got {self.num_envs!r}")
        for name, unit in (("position_penalty", "1/m"), ("heading_penalty", "1/rad"), ("termination_penalty", "")):
            value = getattr(self, name)
            if not np.isfinite(value) or value < 0:
                raise ValueError(f"{name} must be a finite number >= 0 {unit}, got {value!r}")
        env = make_jax(self.env_id, **self.env_kwargs)
        high = np.asarray(env.action_space(env.default_params).high, dtype=np.float64)
        import gymnasium

        check_action_scale(self.action_scale, gymnasium.spaces.Box(-high, high, dtype=np.float64))
        object.__setattr__(self, "env", env)
        object.__setattr__(self, "params", env.default_params)

    def __hash__(self) -> int:  # a static argument of jit: identity
        return id(self)

    def __eq__(self, other: object) -> bool:
        return self is other

    @property
    def observation_size(self) -> int:
        return int(self.env.observation_space(self.params).shape[0])

    @property
    def action_size(self) -> int:
        return int(self.env.num_actions)

    def reset(self, key: Any) -> tuple[Any, Any]:
        """(obs (N, k), state) of N new episodes."""
        jax, _, _ = require_jax()
        keys = jax.random.split(key, self.num_envs)
        return jax.vmap(self.env.reset, in_axes=(0, None))(keys, self.params)

    def step(self, key: Any, state: Any, action: Any) -> tuple[Any, Transition]:
        """One step of the N sub-envs for policy actions ``action`` (N, m) in [−1, 1] (clipped here)."""
        jax, jnp, _ = require_jax()
        scale = jnp.asarray(self.action_scale, jnp.float32)
        physical = scale * jnp.clip(action, -1.0, 1.0)
        keys = jax.random.split(key, self.num_envs)
        obs, state, reward, terminated, truncated, info = jax.vmap(self.env.step, in_axes=(0, 0, 0, None))(
            keys, state, physical, self.params
        )
        distance = jnp.linalg.norm(info["position_error"], axis=-1)
        shaped = reward - self.position_penalty * distance - self.heading_penalty * jnp.abs(info["heading_error"])
        shaped = shaped - self.termination_penalty * terminated
        transition = Transition(
            obs=obs,
            final_obs=info["final_observation"],
            reward=shaped.astype(jnp.float32),
            env_reward=reward.astype(jnp.float32),
            terminated=terminated,
            truncated=jnp.logical_and(truncated, jnp.logical_not(terminated)),
            distance=distance,
        )
        return state, transition

    def reset_pool(self, key: Any, size: int) -> ResetPool:
        """``size`` new episode starts for each of the N sub-envs (one vmapped reset of size × N episodes)."""
        jax, jnp, _ = require_jax()
        keys = jax.random.split(key, size * self.num_envs)
        obs, state = jax.vmap(self.env.reset, in_axes=(0, None))(keys, self.params)
        shape = (size, self.num_envs)
        obs, state = jax.tree.map(lambda x: x.reshape(shape + x.shape[1:]), (obs, state))
        return ResetPool(obs, state, jnp.zeros((self.num_envs,), jnp.int32))

    def step_pooled(self, keys: Any, state: Any, action: Any, pool: ResetPool) -> tuple[Any, Transition, ResetPool]:
        """``step`` with the resets taken from ``pool`` instead of gymnax's autoreset.

        gymnax's ``step`` computes a whole reset (every variate of the episode's draw) at every step of
        every sub-env and keeps it only where an episode ended; with this task's random references and
        plant that reset costs about as much as 300 steps (measured: 8.5 M steps/s without it, 22-68 k
        with it, N = 128), and dominates compilation too. Here sub-env i's j-th episode end in a rollout
        starts pool entry j (K entries, drawn once per rollout); past K ends it restarts the K-th entry
        again (flagged in ``Transition.reused``). ``keys`` are the N sub-envs' keys of the step (drawn
        for a whole rollout at once by the caller). Otherwise the same as ``step``: the finished step's last
        observation in ``final_obs``, truncation at the time limit, terminated and truncated apart."""
        jax, jnp, _ = require_jax()
        scale = jnp.asarray(self.action_scale, jnp.float32)
        physical = scale * jnp.clip(action, -1.0, 1.0)
        step_env = jax.vmap(self.env.step_env, in_axes=(0, 0, 0, None))
        final_obs, stepped, reward, terminated, info = step_env(keys, state, physical, self.params)
        truncated = jax.vmap(self.env.is_truncated, in_axes=(0, None))(stepped, self.params)
        done = jnp.logical_or(terminated, truncated)
        size = pool.obs.shape[0]
        slot = jnp.minimum(pool.used, size - 1)
        envs = jnp.arange(self.num_envs)

        def pick(fresh: Any, current: Any) -> Any:
            chosen = fresh[slot, envs]
            mask = done.reshape(done.shape + (1,) * (current.ndim - 1))
            return jnp.where(mask, chosen, current)

        state = jax.tree.map(pick, pool.state, stepped)
        obs = pick(pool.obs, final_obs)
        reused = jnp.logical_and(done, pool.used >= size)
        pool = pool._replace(used=pool.used + done.astype(jnp.int32))
        distance = jnp.linalg.norm(info["position_error"], axis=-1)
        shaped = reward - self.position_penalty * distance - self.heading_penalty * jnp.abs(info["heading_error"])
        shaped = shaped - self.termination_penalty * terminated
        transition = Transition(
            obs=obs,
            final_obs=final_obs,
            reward=shaped.astype(jnp.float32),
            env_reward=reward.astype(jnp.float32),
            terminated=terminated,
            truncated=jnp.logical_and(truncated, jnp.logical_not(terminated)),
            distance=distance,
            reused=reused,
        )
        return state, transition, pool


def training_env(config: Any, num_envs: int) -> TrainingEnv:
    """The ``TrainingEnv`` of a ``baselines.ppo_config.TrainConfig``."""
    return TrainingEnv(
        env_id=config.env_id,
        num_envs=num_envs,
        action_scale=tuple(config.action_scale),
        env_kwargs=dict(config.env_kwargs),
        position_penalty=config.position_penalty,
        heading_penalty=config.heading_penalty,
        termination_penalty=config.termination_penalty,
    )


class EpisodeStats(NamedTuple):
    """Per-sub-env running sums and the totals of the episodes that finished in an update."""

    running_return: Any  # (N,) env reward so far in the current episode
    running_length: Any  # (N,)
    finished: Any  # () episodes finished
    finished_return: Any  # () sum of their env returns
    finished_length: Any  # () sum of their lengths
    terminated: Any  # () how many of them lost tracking
    distance: Any  # () sum over steps of ‖e‖, for the mean distance

    @classmethod
    def create(cls, num_envs: int) -> EpisodeStats:
        _, jnp, _ = require_jax()
        zeros = jnp.zeros((num_envs,), jnp.float32)
        scalar = jnp.zeros((), jnp.float32)
        return cls(zeros, zeros, scalar, scalar, scalar, scalar, scalar)

    def reset_totals(self) -> EpisodeStats:
        _, jnp, _ = require_jax()
        scalar = jnp.zeros((), jnp.float32)
        return self._replace(finished=scalar, finished_return=scalar, finished_length=scalar, terminated=scalar,
                             distance=scalar)  # fmt: skip

    def record(self, transition: Transition) -> EpisodeStats:
        _, jnp, _ = require_jax()
        done = jnp.logical_or(transition.terminated, transition.truncated)
        running_return = self.running_return + transition.env_reward
        running_length = self.running_length + 1.0
        return EpisodeStats(
            running_return=jnp.where(done, 0.0, running_return),
            running_length=jnp.where(done, 0.0, running_length),
            finished=self.finished + done.sum(),
            finished_return=self.finished_return + jnp.where(done, running_return, 0.0).sum(),
            finished_length=self.finished_length + jnp.where(done, running_length, 0.0).sum(),
            terminated=self.terminated + transition.terminated.sum(),
            distance=self.distance + transition.distance.sum(),
        )
