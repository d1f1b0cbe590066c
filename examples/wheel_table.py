"""A robot from its wheel table: two driven fixed wheels on one axle and a castor is a (2,0) robot.

Run: python examples/wheel_table.py
"""

import gymnasium as gym
import numpy as np

import mobile_envs  # noqa: F401  (registers the ids)
from mobile_envs import Wheel, WheelTable

table = WheelTable((
    Wheel("fixed", 0.2, -np.pi / 2, 0.05, gamma=np.pi / 2, driven=True),  # right wheel: ℓ, α, r [m, rad, m]
    Wheel("fixed", 0.2, np.pi / 2, 0.05, gamma=-np.pi / 2, driven=True),  # left wheel
))  # fmt: skip
print("Campion type (δ_m, δ_s):", table.characteristics.robot_type)

env = gym.make("mobile_envs/Wheeled-v0", wheel_table=table)  # the action: the driven wheels' speeds [rad/s]
obs, info = env.reset(seed=0)
for _ in range(100):
    obs, reward, terminated, truncated, info = env.step(np.array([20.0, 20.0]))
print("pose after 1 s at 20 rad/s on both wheels:", np.round(info["pose"], 3))
