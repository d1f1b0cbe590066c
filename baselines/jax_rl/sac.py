"""SAC in JAX: soft actor-critic (Haarnoja et al. 2018, with the entropy temperature learned), one jitted update.

stable-baselines3's SAC with its defaults, over ``baselines.jax_rl.common.TrainingEnv``:

* actor: o ↦ [μ, log σ] (log σ clipped to [−20, 2]), a = tanh(u), u ~ N(μ, σ²), so
  log π(a|o) = log N(u; μ, σ) − Σ log(1 − tanh²u + 1e-6); two critics Q_1, Q_2 on [o, a] and
  their Polyak-averaged targets (τ);
* critic loss ½ Σ_i mean((Q_i(o, a) − y)²) with y = r + γ (1 − terminated)
  (min_i Q̄_i(o', a') − α log π(a'|o')), a' ~ π(·|o'); o' is the finished step's last
  observation, so a time-limit truncation is bootstrapped and only tracking lost is terminal;
* actor loss mean(α log π(a|o) − min_i Q_i(o, a)); temperature loss
  −mean(log α (log π(a|o) + H̄)), H̄ = −m (the target entropy), α = exp(log α) from ``ent_coef_init``;
* one update = one step of the n_envs sub-envs into a replay buffer of ``buffer_size``
  transitions, then ``gradient_steps`` minibatches of ``batch_size`` once ``learning_starts``
  steps are stored (before that the actions are uniform in [−1, 1]). The buffer holds raw
  observations; they are normalised at sampling with the current statistics (``normalize`` of
  the config), so old transitions do not keep stale statistics.

The config file's PPO keys are not SAC's: SAC takes the config's env, action scale, reward
shaping, normalisation and evaluation keys, and ``SACSettings``'s defaults for the rest.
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

LOG_STD_MIN, LOG_STD_MAX = -20.0, 2.0


@dataclasses.dataclass(frozen=True)
class SACSettings:
    """SAC's hyper-parameters (SB3's names; defaults SB3's except n_envs and buffer_size)."""

    n_envs: int = 8
    buffer_size: int = 100_000
    batch_size: int = 256
    learning_starts: int = 1000
    gradient_steps: int = 1
    learning_rate: float = 3e-4
    gamma: float = 0.99
    tau: float = 0.005
    ent_coef_init: float = 1.0
    net_arch: tuple[int, ...] = (256, 256)
    activation: str = "relu"
    normalize_obs: bool = False
    clip_obs: float = 10.0

    def __post_init__(self) -> None:
        check_settings(self, ("n_envs", "buffer_size", "batch_size", "gradient_steps"),
                       ("learning_rate", "ent_coef_init", "clip_obs", "tau"), ("gamma",))  # fmt: skip
        if self.buffer_size < self.n_envs:
            raise ValueError(f"buffer_size must be >= n_envs = {self.n_envs}, got {self.buffer_size}")
        if self.tau > 1.0:
            raise ValueError(f"tau must be in (0, 1], got {self.tau!r}")

    @classmethod
    def from_config(cls, config: Any, n_envs: int | None = None, **overrides: Any) -> SACSettings:
        """The settings for a ``TrainConfig``: its normalisation; ``n_envs`` if given; SAC's defaults else."""
        if config.normalize and config.normalize.get("norm_reward", False):
            raise ValueError("normalize: norm_reward is not implemented by the JAX backend; set norm_reward: false")
        values: dict[str, Any] = {
            "normalize_obs": bool(config.normalize and config.normalize.get("norm_obs", True)),
            "clip_obs": float((config.normalize or {}).get("clip_obs", 10.0)),
            **overrides,
        }
        if n_envs is not None:
            values["n_envs"] = int(n_envs)
        return cls(**values)


class Buffer(NamedTuple):
    obs: Any  # (B, k) raw
    action: Any  # (B, m) in [−1, 1]
    reward: Any  # (B,)
    next_obs: Any  # (B, k) raw, the step's last observation (before autoreset)
    terminated: Any  # (B,) float
    position: Any  # () int32, the next slot
    size: Any  # () int32, stored transitions


class SACState(NamedTuple):
    params: dict[str, Any]  # actor, q1, q2, q1_target, q2_target, log_alpha
    opt_state: dict[str, Any]
    buffer: Buffer
    env_state: Any
    obs: Any  # (N, k) raw
    stats: RunningStats
    episodes: EpisodeStats
    key: Any
    update: Any


class SAC:
    """The JAX SAC over a ``TrainingEnv`` (module docstring)."""

    algo = "sac"

    def __init__(self, env: TrainingEnv, settings: SACSettings) -> None:
        if env.num_envs != settings.n_envs:
            raise ValueError(f"the env has {env.num_envs} sub-envs, the settings n_envs={settings.n_envs}")
        self.env, self.settings = env, settings
        _, _, optax = require_jax()
        self.optimizer = optax.adam(settings.learning_rate)
        self.activation = activation_function(settings.activation)

    @property
    def steps_per_update(self) -> int:
        return self.settings.n_envs

    def init(self, key: Any) -> SACState:
        jax, jnp, _ = require_jax()
        s, k, m = self.settings, self.env.observation_size, self.env.action_size
        key, k_actor, k_q1, k_q2, k_env = jax.random.split(key, 5)
        gains = [1.0] * (len(s.net_arch) + 1)
        q1 = init_mlp(k_q1, (k + m, *s.net_arch, 1), gains, orthogonal=False)
        q2 = init_mlp(k_q2, (k + m, *s.net_arch, 1), gains, orthogonal=False)
        params = {
            "actor": init_mlp(k_actor, (k, *s.net_arch, 2 * m), gains, orthogonal=False),
            "q1": q1,
            "q2": q2,
            "q1_target": jax.tree.map(jnp.copy, q1),
            "q2_target": jax.tree.map(jnp.copy, q2),
            "log_alpha": jnp.asarray(math.log(s.ent_coef_init), jnp.float32),
        }
        opt_state = {
            "actor": self.optimizer.init(params["actor"]),
            "critic": self.optimizer.init((params["q1"], params["q2"])),
            "alpha": self.optimizer.init(params["log_alpha"]),
        }
        b = s.buffer_size
        buffer = Buffer(
            obs=jnp.zeros((b, k), jnp.float32), action=jnp.zeros((b, m), jnp.float32),
            reward=jnp.zeros((b,), jnp.float32),
            next_obs=jnp.zeros((b, k), jnp.float32), terminated=jnp.zeros((b,), jnp.float32),
            position=jnp.zeros((), jnp.int32), size=jnp.zeros((), jnp.int32),
        )  # fmt: skip
        obs, env_state = self.env.reset(k_env)
        stats = RunningStats.create(k).update(obs) if s.normalize_obs else RunningStats.create(k)
        return SACState(params, opt_state, buffer, env_state, obs, stats, EpisodeStats.create(self.env.num_envs), key,
                        jnp.zeros((), jnp.int32))  # fmt: skip

    def _normalize(self, stats: RunningStats, obs: Any) -> Any:
        return stats.normalize(obs, self.settings.clip_obs) if self.settings.normalize_obs else obs

    def sample_action(self, actor: Any, obs: Any, key: Any) -> tuple[Any, Any]:
        """(a = tanh u, log π(a|o)) for normalised observations ``obs`` (B, k)."""
        jax, jnp, _ = require_jax()
        m = self.env.action_size
        out = mlp(actor, obs, self.activation)
        mean, log_std = out[..., :m], jnp.clip(out[..., m:], LOG_STD_MIN, LOG_STD_MAX)
        noise = jax.random.normal(key, mean.shape)
        u = mean + jnp.exp(log_std) * noise
        log_prob = jnp.sum(-0.5 * noise**2 - log_std - 0.5 * math.log(2.0 * math.pi), axis=-1)
        action = jnp.tanh(u)
        log_prob = log_prob - jnp.sum(jnp.log(1.0 - action**2 + 1e-6), axis=-1)
        return action, log_prob

    def q(self, layers: Any, obs: Any, action: Any) -> Any:
        _, jnp, _ = require_jax()
        return mlp(layers, jnp.concatenate([obs, action], axis=-1), self.activation)[..., 0]

    def update(self, state: SACState, total_updates: Any) -> tuple[SACState, dict[str, Any]]:
        """One env step of the sub-envs into the buffer, then ``gradient_steps`` SAC steps once it has
        ``learning_starts`` transitions. ``total_updates`` is unused (a constant learning rate)."""
        jax, jnp, optax = require_jax()
        s, n = self.settings, self.env.num_envs
        key, k_action, k_env, k_learn = jax.random.split(state.key, 4)
        obs_n = self._normalize(state.stats, state.obs)
        policy_action, _ = self.sample_action(state.params["actor"], obs_n, k_action)
        random_action = jax.random.uniform(k_action, policy_action.shape, minval=-1.0, maxval=1.0)
        learning = state.buffer.size >= s.learning_starts
        action = jnp.where(learning, policy_action, random_action)
        env_state, t = self.env.step(k_env, state.env_state, action)
        stats = state.stats.update(t.obs) if s.normalize_obs else state.stats
        b = state.buffer
        index = (b.position + jnp.arange(n)) % s.buffer_size
        buffer = Buffer(
            obs=b.obs.at[index].set(state.obs), action=b.action.at[index].set(action),
            reward=b.reward.at[index].set(t.reward), next_obs=b.next_obs.at[index].set(t.final_obs),
            terminated=b.terminated.at[index].set(t.terminated.astype(jnp.float32)),
            position=(b.position + n) % s.buffer_size, size=jnp.minimum(b.size + n, s.buffer_size),
        )  # fmt: skip
        learning = buffer.size >= s.learning_starts
        target_entropy = -float(self.env.action_size)

        def gradient_step(carry: tuple, key_step: Any) -> tuple:
            params, opt_state = carry
            k_batch, k_next, k_pi = jax.random.split(key_step, 3)
            rows = jax.random.randint(k_batch, (s.batch_size,), 0, jnp.maximum(buffer.size, 1))
            o = self._normalize(stats, buffer.obs[rows])
            o2 = self._normalize(stats, buffer.next_obs[rows])
            a, r, done = buffer.action[rows], buffer.reward[rows], buffer.terminated[rows]
            alpha = jnp.exp(params["log_alpha"])
            a2, logp2 = self.sample_action(params["actor"], o2, k_next)
            q_next = jnp.minimum(self.q(params["q1_target"], o2, a2), self.q(params["q2_target"], o2, a2))
            target = jax.lax.stop_gradient(r + s.gamma * (1.0 - done) * (q_next - alpha * logp2))

            def critic_loss(qs: tuple) -> Any:
                return 0.5 * sum(jnp.mean((self.q(layers, o, a) - target) ** 2) for layers in qs)

            value, grads = jax.value_and_grad(critic_loss)((params["q1"], params["q2"]))
            updates, critic_opt = self.optimizer.update(grads, opt_state["critic"])
            q1, q2 = optax.apply_updates((params["q1"], params["q2"]), updates)

            def actor_loss(actor: Any) -> tuple:
                a_pi, logp = self.sample_action(actor, o, k_pi)
                q_pi = jnp.minimum(self.q(q1, o, a_pi), self.q(q2, o, a_pi))
                return jnp.mean(alpha * logp - q_pi), logp

            (a_value, logp), grads = jax.value_and_grad(actor_loss, has_aux=True)(params["actor"])
            updates, actor_opt = self.optimizer.update(grads, opt_state["actor"])
            actor = optax.apply_updates(params["actor"], updates)

            def alpha_loss(log_alpha: Any) -> Any:
                return -jnp.mean(log_alpha * jax.lax.stop_gradient(logp + target_entropy))

            grads = jax.grad(alpha_loss)(params["log_alpha"])
            updates, alpha_opt = self.optimizer.update(grads, opt_state["alpha"])
            log_alpha = optax.apply_updates(params["log_alpha"], updates)

            def polyak(target_layers: Any, online: Any) -> Any:
                return jax.tree.map(lambda x, y: (1.0 - s.tau) * x + s.tau * y, target_layers, online)

            new_params = {
                "actor": actor, "q1": q1, "q2": q2, "log_alpha": log_alpha,
                "q1_target": polyak(params["q1_target"], q1), "q2_target": polyak(params["q2_target"], q2),
            }  # fmt: skip
            new_opt = {"actor": actor_opt, "critic": critic_opt, "alpha": alpha_opt}
            keep = jnp.logical_not(learning)
            new_params = jax.tree.map(lambda old, new: jnp.where(keep, old, new), params, new_params)
            new_opt = jax.tree.map(lambda old, new: jnp.where(keep, old, new), opt_state, new_opt)
            return (new_params, new_opt), (value, a_value, alpha)

        (params, opt_state), (critic_value, actor_value, alpha) = jax.lax.scan(
            gradient_step, (state.params, state.opt_state), jax.random.split(k_learn, s.gradient_steps)
        )
        episodes = state.episodes.reset_totals().record(t)
        new_state = SACState(params, opt_state, buffer, env_state, t.obs, stats, episodes, key, state.update + 1)
        metrics = {
            "episodes": episodes.finished,
            "episode_return": episodes.finished_return / jnp.maximum(episodes.finished, 1.0),
            "episode_length": episodes.finished_length / jnp.maximum(episodes.finished, 1.0),
            "terminated": episodes.terminated,
            "mean_distance": episodes.distance / n,
            "reward_per_step": t.reward.mean(),
            "critic_loss": critic_value.mean(),
            "actor_loss": actor_value.mean(),
            "ent_coef": alpha.mean(),
        }
        return new_state, metrics

    def policy_arrays(self, state: SACState) -> dict[str, Any]:
        import numpy as np

        arrays: dict[str, Any] = {}
        for i, layer in enumerate(state.params["actor"]):
            arrays[f"w{i}"], arrays[f"b{i}"] = np.asarray(layer["w"]), np.asarray(layer["b"])
        if self.settings.normalize_obs:
            arrays["obs_mean"], arrays["obs_var"] = np.asarray(state.stats.mean), np.asarray(state.stats.var)
        return arrays

    def policy_meta(self) -> dict[str, Any]:
        s = self.settings
        normalize = {"clip_obs": s.clip_obs, "epsilon": 1e-8} if s.normalize_obs else None
        return {"activation": s.activation, "squash": True, "normalize": normalize}
