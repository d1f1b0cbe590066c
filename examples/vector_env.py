"""The native vector env: 1024 tricycles stepped at once with numpy, same numbers as 1024 single envs.

Run: python examples/vector_env.py
"""

import gymnasium as gym
import numpy as np

import mobile_envs  # noqa: F401  (registers the ids)

envs = gym.make_vec("mobile_envs/Tricycle-v0", num_envs=1024, vectorization_mode="vector_entry_point",
                    trajectory="random")  # fmt: skip
obs, info = envs.reset(seed=0)
rewards = np.zeros(envs.num_envs)
for _ in range(200):
    action = np.tile(np.array([10.0, 0.0]), (envs.num_envs, 1))  # drive wheel 10 rad/s, no steering
    obs, reward, terminated, truncated, info = envs.step(action)
    rewards += reward
envs.close()
print(f"observations {obs.shape}, mean return over 2 s {rewards.mean():.2f}")
