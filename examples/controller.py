"""gym.make and an analytic controller: the Lyapunov law tracks the seed circle with a 10 % model error.

Run: python examples/controller.py
"""

import gymnasium as gym
import numpy as np

import mobile_envs  # noqa: F401  (registers the ids)
from agents import make_controller

env = gym.make("mobile_envs/DiffDrive-v0", trajectory="seed-circle", model_error=0.1)
controller = make_controller("lyapunov", env)  # reads only env.unwrapped.nominal_params and the observation
obs, info = env.reset(seed=0)
state, start, total = None, True, 0.0
while True:
    action, state = controller.predict(obs, state=state, episode_start=start, deterministic=True)
    obs, reward, terminated, truncated, info = env.step(action)
    start, total = False, total + float(reward)
    if terminated or truncated:
        break
error = float(np.hypot(*info["position_error"]))  # h^d − O_m [m], world frame
print(f"return {total:.1f} over {info['time']:.1f} s; final position error {error:.4f} m")
