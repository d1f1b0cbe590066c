"""The PPO configs as RL Zoo reads them: ``python -m rl_zoo3.train ... -conf baselines.rl_zoo``.

RL Baselines3 Zoo (``pip install rl_zoo3``) loads a Python config module's ``hyperparams``
dict, one section per env id. This one is built from the committed
``baselines/configs/<Name>-v0.yml`` (``baselines.ppo_config.load_config``), so the Zoo and
``mobile-envs train`` read one source:

- ``policy``, ``n_envs``, ``n_timesteps``, ``normalize``, ``env_kwargs`` (the training
  distribution) and PPO's keywords as there (``policy_kwargs`` with the activation as the
  torch class, ``learning_rate`` as written, e.g. ``lin_3e-4``, which the Zoo reads too);
- ``env_wrapper``: ``gymnasium.wrappers.RescaleAction`` from ±``high / action_scale`` onto the
  env's ±``high`` [rad/s], so the agent's [−1, 1] means ±``action_scale`` as in
  ``baselines.sb3_vec_env``.

Not carried over: the training-only reward shaping (``position_penalty``, ``heading_penalty``;
the Zoo trains on the env's own reward) and the evaluation and checkpoint periods (the Zoo's
own ``--eval-freq``, ``--n-evaluations``, ``--save-freq``). In the Zoo's Optuna mode
(``-optimize``) its sampler replaces PPO's keywords trial by trial (``rl_zoo3/hyperparams_opt.py``).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from baselines.ppo_config import default_config_path, load_config, ppo_kwargs
from mobile_envs import ENV_IDS


def zoo_section(env_id: str) -> dict[str, Any]:
    """RL Zoo's hyper-parameter section for ``env_id`` (module docstring)."""
    import gymnasium as gym

    import mobile_envs  # noqa: F401

    config = load_config(default_config_path(env_id), env_id)
    env = gym.make(env_id, **config.env_kwargs)
    high = np.asarray(env.action_space.high, dtype=np.float64)
    env.close()
    bound = high / np.asarray(config.action_scale, dtype=np.float64)
    wrapper = {"gymnasium.wrappers.RescaleAction": {"min_action": -bound, "max_action": bound}}
    return {
        "policy": config.policy,
        "n_envs": config.n_envs,
        "n_timesteps": config.n_timesteps,
        "normalize": dict(config.normalize) if config.normalize else False,
        "env_kwargs": dict(config.env_kwargs),
        "env_wrapper": [wrapper],
        **ppo_kwargs(config),
        **{key: config.ppo_kwargs[key] for key in ("learning_rate",) if key in config.ppo_kwargs},  # "lin_3e-4"
    }


# Every id with a committed config: the five benchmarked types (Wheeled-v0, any wheel table, has none).
hyperparams: dict[str, dict[str, Any]] = {
    env_id: zoo_section(env_id) for env_id in ENV_IDS if default_config_path(env_id).is_file()
}
