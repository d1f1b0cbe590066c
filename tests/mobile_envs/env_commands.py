"""Commands for any registered robot, shared by the env tests (not a test module)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np

import mobile_envs  # noqa: F401  (registers the ids)
from mobile_envs.backend import scalar
from mobile_envs.wheels import wheel_rate_row


def robot_of(env_id: str):
    return gym.make(env_id).unwrapped.task.robot


def command_scale(env_id: str) -> np.ndarray:
    """Per actuator: 25 rad/s for a wheel's speed, 3 rad/s for a steering rate."""
    return np.array([25.0 if drives else 3.0 for drives in robot_of(env_id).slipping])


def straight_command(env_id: str, speed: float) -> np.ndarray:
    """The actuator rates that drive O_m straight ahead at ``speed`` [m/s] with the wheels at their
    start angles: each driven wheel's rolling constraint φ̇ = E ᵐξ̇ with ᵐξ̇ = (speed, 0, 0), steering 0.

    The hand-written robots: (V/r, V/r) for (2,0), (V/r, 0) for (1,1) at β = 0 (r of their params).
    """
    env = gym.make(env_id)
    robot, params = env.unwrapped.task.robot, env.unwrapped.task.params
    if not hasattr(robot, "wheel_angles"):  # a hand-written robot (before every robot is a table robot)
        rate = speed / params.wheel_radius
        return np.array([rate, rate] if robot.name == "diff_drive" else [rate, 0.0], dtype=np.float32)
    angles = robot.wheel_angles(robot.State(0.0, 0.0, 0.0, *robot.initial_angles(0.0)))
    rates = [speed * wheel_rate_row(scalar, robot.table.wheels[i], angles[i])[0] for i in robot.table.driven]
    return np.array(rates + [0.0] * len(robot.table.steered), dtype=np.float32)


def commanded_speed(env_id: str) -> float:
    """ᵐẋ [m/s] that ``straight_command(env_id, 1.0)`` (float32) gives at the start angles: 1 up to float32 rounding."""
    env = gym.make(env_id)
    robot, params = env.unwrapped.task.robot, env.unwrapped.task.params
    command = tuple(float(rate) for rate in straight_command(env_id, 1.0))
    if not hasattr(robot, "wheel_angles"):  # a hand-written robot (before every robot is a table robot)
        return command[0] * params.wheel_radius
    return robot.twist_of(scalar, robot.State(0.0, 0.0, 0.0, *robot.initial_angles(0.0)), command, params)[0]
