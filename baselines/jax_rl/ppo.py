"""PPO in JAX (PureJaxRL-style): rollout, GAE and the clipped-surrogate epochs in one jitted program.

The algorithm is stable-baselines3's PPO with its defaults, so that one YAML config means the
same run on either backend (``baselines/configs/<Name>-v0.yml``):

* policy: a Gaussian N(μ_φ(o), diag(exp 2 log σ)) with a state-independent log σ (initial
  ``log_std_init``), separate actor and critic MLPs (``net_arch``, ``activation_fn``), SB3's
  orthogonal initialisation (gains √2, 0.01 for μ, 1 for V); the env gets clip(a, −1, 1)
  scaled by ``action_scale`` (``baselines.jax_rl.common.TrainingEnv``);
* rollout: n_steps × n_envs steps, the episode starts drawn once per rollout (``resets_per_rollout``
  per sub-env, ``TrainingEnv.step_pooled``; their reuse is counted in ``reused_starts``); a
  truncated episode (time limit) has its reward increased by γ V(o_final), as SB3 does, a
  terminated one (tracking lost) is not bootstrapped;
* GAE: δ_t = r_t + γ V(o_{t+1}) (1 − d_t) − V(o_t), Â_t = δ_t + γ λ (1 − d_t) Â_{t+1};
  returns R_t = Â_t + V(o_t);
* loss per minibatch: −mean(min(ρ Â, clip(ρ, 1 ± ε) Â)) + c_v mean((R − V)²) − c_e H, with
  ρ = π(a|o)/π_old(a|o), Â normalised per minibatch (``normalize_advantage``), optional value
  clipping (``clip_range_vf``); Adam (ε = 1e-5) after clipping the global gradient norm to
  ``max_grad_norm``; ``target_kl`` stops an update's epochs once approx-KL > 1.5 target;
* learning rate: a number, or ``lin_<x>``: x × (1 − u/U) at update u of U (SB3's
  progress_remaining at the update, 1 − (u + 1)/U).

One learner is one seed; ``baselines.jax_rl.train`` vmaps ``update`` over the seeds and jits
``chunk`` (several updates under ``lax.scan``). The state is a pytree of arrays only (PRNG keys
as raw uint32), so a checkpoint is its leaves.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, NamedTuple

from baselines.jax_rl.common import (
    EpisodeStats,
    RunningStats,
    TrainingEnv,
    activation_function,
    check_settings,
    init_mlp,
    mlp,
    require_jax,
)

LOG_2PI_E = math.log(2.0 * math.pi * math.e)


@dataclasses.dataclass(frozen=True)
class PPOSettings:
    """PPO's hyper-parameters (SB3's names and defaults)."""

    n_envs: int = 16
    n_steps: int = 2048
    batch_size: int = 64
    n_epochs: int = 10
    gamma: float = 0.99
    gae_lambda: float = 0.95
    learning_rate: float = 3e-4
    linear_lr: bool = False
    clip_range: float = 0.2
    clip_range_vf: float | None = None
    normalize_advantage: bool = True
    ent_coef: float = 0.0
    vf_coef: float = 0.5
    max_grad_norm: float = 0.5
    target_kl: float | None = None
    net_arch: tuple[int, ...] = (64, 64)
    activation: str = "tanh"
    log_std_init: float = 0.0
    ortho_init: bool = True
    normalize_obs: bool = False
    clip_obs: float = 10.0
    resets_per_rollout: int = 4

    def __post_init__(self) -> None:
        integers = ("n_envs", "n_steps", "batch_size", "n_epochs", "resets_per_rollout")
        positives = ("learning_rate", "clip_range", "max_grad_norm", "clip_obs")
        check_settings(self, integers, positives, ("gamma", "gae_lambda"))
        if (self.n_steps * self.n_envs) % self.batch_size:
            raise ValueError(
                f"batch_size must divide n_steps × n_envs = {self.n_steps * self.n_envs}, got {self.batch_size}"
            )

    @property
    def rollout_steps(self) -> int:
        """Env steps per update of one learner: n_steps × n_envs."""
        return self.n_steps * self.n_envs

    @classmethod
    def from_config(cls, config: Any, n_envs: int | None = None) -> PPOSettings:
        """The settings of a ``baselines.ppo_config.TrainConfig`` (its PPO keys; SB3's defaults for the rest).

        ``use_sde`` and ``sde_sample_freq`` (gSDE) are not implemented here: a ValueError if set."""
        kwargs = dict(config.ppo_kwargs)
        if kwargs.pop("use_sde", False):
            raise ValueError("use_sde (gSDE) is not implemented by the JAX PPO; use --backend sb3 for it")
        kwargs.pop("sde_sample_freq", None)
        policy = dict(kwargs.pop("policy_kwargs", {}) or {})
        values: dict[str, Any] = {}
        if "learning_rate" in kwargs:
            rate = kwargs.pop("learning_rate")
            linear = isinstance(rate, str) and rate.startswith("lin_")
            values.update(learning_rate=float(rate[4:]) if linear else float(rate), linear_lr=linear)
        for key in ("clip_range", "clip_range_vf"):
            if isinstance(kwargs.get(key), str):
                raise ValueError(f"{key} schedules ({kwargs[key]!r}) are not implemented by the JAX PPO; give a number")
        values.update(kwargs)
        values.update(
            n_envs=int(n_envs or config.n_envs),
            net_arch=tuple(int(n) for n in policy.get("net_arch", (64, 64))),
            activation=policy.get("activation_fn", "tanh"),
            log_std_init=float(policy.get("log_std_init", 0.0)),
            ortho_init=bool(policy.get("ortho_init", True)),
            normalize_obs=bool(config.normalize and config.normalize.get("norm_obs", True)),
            clip_obs=float((config.normalize or {}).get("clip_obs", 10.0)),
        )
        if config.normalize and config.normalize.get("norm_reward", False):
            raise ValueError("normalize: norm_reward is not implemented by the JAX backend; set norm_reward: false")
        return cls(**values)


def gae(rewards: Any, values: Any, dones: Any, last_value: Any, gamma: float, lam: float) -> Any:
    """Generalised advantage estimates of a rollout (T, N): δ_t = r_t + γ V_{t+1} (1 − d_t) − V_t,
    Â_t = δ_t + γ λ (1 − d_t) Â_{t+1}, with V_T = ``last_value`` and d_t the episode ending at step t."""
    jax, jnp, _ = require_jax()

    def step(carry: tuple, item: tuple) -> tuple:
        advantage, next_value = carry
        reward, value, done = item
        not_done = 1.0 - done.astype(jnp.float32)
        delta = reward + gamma * next_value * not_done - value
        advantage = delta + gamma * lam * not_done * advantage
        return (advantage, value), advantage

    init = (jnp.zeros_like(last_value), last_value)
    return jax.lax.scan(step, init, (rewards, values, dones), reverse=True)[1]


class PPOState(NamedTuple):
    """One learner (one seed)."""

    params: dict[str, Any]  # actor (μ), critic (V), log_std (m,)
    opt_state: Any
    env_state: Any
    obs: Any  # (N, k) the policy's (normalised) observation
    stats: RunningStats
    episodes: EpisodeStats
    key: Any  # raw uint32 PRNG key
    update: Any  # () int32, updates done


class PPO:
    """The JAX PPO over a ``TrainingEnv`` (module docstring)."""

    algo = "ppo"

    def __init__(self, env: TrainingEnv, settings: PPOSettings) -> None:
        if env.num_envs != settings.n_envs:
            raise ValueError(f"the env has {env.num_envs} sub-envs, the settings n_envs={settings.n_envs}")
        self.env, self.settings = env, settings
        _, _, optax = require_jax()
        self.optimizer = optax.chain(optax.clip_by_global_norm(settings.max_grad_norm), optax.scale_by_adam(eps=1e-5))
        self.activation = activation_function(settings.activation)

    @property
    def steps_per_update(self) -> int:
        return self.settings.rollout_steps

    # -- state -------------------------------------------------------------------------------
    def init(self, key: Any) -> PPOState:
        """A new learner from the raw key ``key``."""
        jax, jnp, _ = require_jax()
        s, k, m = self.settings, self.env.observation_size, self.env.action_size
        key, k_actor, k_critic, k_env = jax.random.split(key, 4)
        hidden = [math.sqrt(2.0)] * len(s.net_arch)
        params = {
            "actor": init_mlp(k_actor, (k, *s.net_arch, m), [*hidden, 0.01], s.ortho_init),
            "critic": init_mlp(k_critic, (k, *s.net_arch, 1), [*hidden, 1.0], s.ortho_init),
            "log_std": jnp.full((m,), s.log_std_init, jnp.float32),
        }
        obs, env_state = self.env.reset(k_env)
        stats = RunningStats.create(k)
        if s.normalize_obs:
            stats = stats.update(obs)
        return PPOState(
            params=params,
            opt_state=self.optimizer.init(params),
            env_state=env_state,
            obs=self._normalize(stats, obs),
            stats=stats,
            episodes=EpisodeStats.create(self.env.num_envs),
            key=key,
            update=jnp.zeros((), jnp.int32),
        )

    def _normalize(self, stats: RunningStats, obs: Any) -> Any:
        return stats.normalize(obs, self.settings.clip_obs) if self.settings.normalize_obs else obs

    def value(self, params: dict[str, Any], obs: Any) -> Any:
        return mlp(params["critic"], obs, self.activation)[..., 0]

    def log_prob(self, params: dict[str, Any], obs: Any, action: Any) -> Any:
        _, jnp, _ = require_jax()
        mean, log_std = mlp(params["actor"], obs, self.activation), params["log_std"]
        z = (action - mean) * jnp.exp(-log_std)
        return jnp.sum(-0.5 * z**2 - log_std - 0.5 * math.log(2.0 * math.pi), axis=-1)

    # -- one update --------------------------------------------------------------------------
    def update(self, state: PPOState, total_updates: Any) -> tuple[PPOState, dict[str, Any]]:
        """Collect one rollout and learn from it; metrics of the update (losses, finished episodes)."""
        state, batch = self.collect(state)
        return self.learn(state, batch, total_updates)

    def collect(self, state: PPOState) -> tuple[PPOState, tuple]:
        """One rollout of the current policy: the state after it (env, observation, statistics, episodes,
        key) and the batch to learn from (flat samples, the rollout's mean reward, the reused starts)."""
        jax, jnp, _ = require_jax()
        s = self.settings
        params = state.params

        def env_step(carry: tuple, draws: tuple) -> tuple:
            env_state, obs, stats, episodes, key, pool = carry
            noise, env_keys = draws
            mean = mlp(params["actor"], obs, self.activation)
            action = mean + jnp.exp(params["log_std"]) * noise
            log_prob = self.log_prob(params, obs, action)
            value = self.value(params, obs)
            env_state, t, pool = self.env.step_pooled(env_keys, env_state, action, pool)
            if s.normalize_obs:
                stats = stats.update(t.obs)
            next_obs = self._normalize(stats, t.obs)
            bootstrap = jnp.where(t.truncated, s.gamma * self.value(params, self._normalize(stats, t.final_obs)), 0.0)
            done = jnp.logical_or(t.terminated, t.truncated)
            record = (obs, action, log_prob, value, t.reward + bootstrap, done)
            return (env_state, next_obs, stats, episodes.record(t), key, pool), (record, t.reused.sum())

        # The rollout's random numbers in three calls, not three per step (threefry is slow on the CPU).
        key, key_pool, key_noise, key_env = jax.random.split(state.key, 4)
        pool = self.env.reset_pool(key_pool, s.resets_per_rollout)
        n, m = self.env.num_envs, self.env.action_size
        noise = jax.random.normal(key_noise, (s.n_steps, n, m))
        env_keys = jax.random.split(key_env, s.n_steps * n)
        env_keys = env_keys.reshape((s.n_steps, n, *env_keys.shape[1:]))
        carry = (state.env_state, state.obs, state.stats, state.episodes.reset_totals(), key, pool)
        (env_state, obs, stats, episodes, key, _), (rollout, reused) = jax.lax.scan(env_step, carry, (noise, env_keys))
        obs_b, action_b, log_prob_b, value_b, reward_b, done_b = rollout
        last_value = self.value(params, obs)

        advantages = gae(reward_b, value_b, done_b, last_value, s.gamma, s.gae_lambda)
        returns = advantages + value_b

        flat = jax.tree.map(
            lambda x: x.reshape((-1, *x.shape[2:])), (obs_b, action_b, log_prob_b, value_b, advantages, returns)
        )
        state = state._replace(env_state=env_state, obs=obs, stats=stats, episodes=episodes, key=key)
        return state, (flat, reward_b.mean(), reused.sum())

    def learn(self, state: PPOState, batch: tuple, total_updates: Any) -> tuple[PPOState, dict[str, Any]]:
        """The epochs of minibatch steps on ``batch`` (``collect``); the update's metrics."""
        jax, jnp, _ = require_jax()
        s = self.settings
        params, key, episodes = state.params, state.key, state.episodes
        flat, reward_mean, reused = batch
        n_minibatches = s.rollout_steps // s.batch_size
        progress = 1.0 - (state.update + 1).astype(jnp.float32) / jnp.maximum(total_updates, 1).astype(jnp.float32)
        lr = s.learning_rate * (jnp.maximum(progress, 0.0) if s.linear_lr else 1.0)

        def loss_fn(p: dict[str, Any], batch: tuple) -> tuple:
            obs, action, old_log_prob, old_value, advantage, ret = batch
            log_prob = self.log_prob(p, obs, action)
            ratio = jnp.exp(log_prob - old_log_prob)
            if s.normalize_advantage:
                advantage = (advantage - advantage.mean()) / (advantage.std() + 1e-8)
            surrogate = jnp.minimum(
                ratio * advantage, jnp.clip(ratio, 1.0 - s.clip_range, 1.0 + s.clip_range) * advantage
            )
            policy_loss = -surrogate.mean()
            value = self.value(p, obs)
            if s.clip_range_vf is not None:
                value = old_value + jnp.clip(value - old_value, -s.clip_range_vf, s.clip_range_vf)
            value_loss = jnp.mean((ret - value) ** 2)
            entropy = jnp.sum(p["log_std"] + 0.5 * LOG_2PI_E)
            loss = policy_loss + s.vf_coef * value_loss - s.ent_coef * entropy
            log_ratio = log_prob - old_log_prob
            approx_kl = jnp.mean(jnp.exp(log_ratio) - 1.0 - log_ratio)
            clip_fraction = jnp.mean(jnp.abs(ratio - 1.0) > s.clip_range)
            return loss, (policy_loss, value_loss, entropy, approx_kl, clip_fraction)

        grad_fn = jax.grad(loss_fn, has_aux=True)

        def minibatch_step(carry: tuple, batch: tuple) -> tuple:
            p, opt_state, stopped = carry
            grads, aux = grad_fn(p, batch)
            updates, new_opt_state = self.optimizer.update(grads, opt_state, p)
            new_p = jax.tree.map(lambda w, u: w - lr * u, p, updates)
            if s.target_kl is None:
                return (new_p, new_opt_state, stopped), aux
            p = jax.tree.map(lambda old, new: jnp.where(stopped, old, new), p, new_p)
            opt_state = jax.tree.map(lambda old, new: jnp.where(stopped, old, new), opt_state, new_opt_state)
            stopped = jnp.logical_or(stopped, aux[3] > 1.5 * s.target_kl)
            return (p, opt_state, stopped), aux

        def epoch(carry: tuple, key_epoch: Any) -> tuple:
            order = jax.random.permutation(key_epoch, s.rollout_steps)
            batches = jax.tree.map(lambda x: x[order].reshape((n_minibatches, s.batch_size, *x.shape[1:])), flat)
            return jax.lax.scan(minibatch_step, carry, batches)

        key, key_epochs = jax.random.split(key)
        carry = (params, state.opt_state, jnp.zeros((), bool))
        (params, opt_state, _), aux = jax.lax.scan(epoch, carry, jax.random.split(key_epochs, s.n_epochs))
        policy_loss, value_loss, entropy, approx_kl, clip_fraction = (x.mean() for x in aux)
        new_state = state._replace(params=params, opt_state=opt_state, key=key, update=state.update + 1)
        metrics = {
            "episodes": episodes.finished,
            "episode_return": episodes.finished_return / jnp.maximum(episodes.finished, 1.0),
            "episode_length": episodes.finished_length / jnp.maximum(episodes.finished, 1.0),
            "terminated": episodes.terminated,
            "reused_starts": reused,
            "mean_distance": episodes.distance / s.rollout_steps,
            "reward_per_step": reward_mean,
            "policy_loss": policy_loss,
            "value_loss": value_loss,
            "entropy": entropy,
            "approx_kl": approx_kl,
            "clip_fraction": clip_fraction,
            "learning_rate": lr,
        }
        return new_state, metrics

    # -- export ------------------------------------------------------------------------------
    def policy_arrays(self, state: PPOState) -> dict[str, Any]:
        """The deterministic policy of one learner as numpy arrays (``baselines.jax_policy`` format)."""
        import numpy as np

        arrays: dict[str, Any] = {}
        for i, layer in enumerate(state.params["actor"]):
            arrays[f"w{i}"], arrays[f"b{i}"] = np.asarray(layer["w"]), np.asarray(layer["b"])
        arrays["log_std"] = np.asarray(state.params["log_std"])
        if self.settings.normalize_obs:
            arrays["obs_mean"], arrays["obs_var"] = np.asarray(state.stats.mean), np.asarray(state.stats.var)
        return arrays

    def policy_meta(self) -> dict[str, Any]:
        s = self.settings
        normalize = {"clip_obs": s.clip_obs, "epsilon": 1e-8} if s.normalize_obs else None
        return {"activation": s.activation, "squash": False, "normalize": normalize}
