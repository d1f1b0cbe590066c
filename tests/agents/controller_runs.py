"""Shared episode runner for the controller tests (each configuration is simulated once per session).

A plain module (not conftest.py, whose name other test folders may share), imported by name.
"""

from __future__ import annotations

import functools
from types import SimpleNamespace

import gymnasium as gym
import numpy as np

import mobile_envs  # noqa: F401  (registers the envs)
from agents import make_controller

ENV_IDS = {"diff_drive": "mobile_envs/DiffDrive-v0", "tricycle": "mobile_envs/Tricycle-v0"}

# The seed scenario (docs/math.md) and the suggested robot sizes.
RADIUS = 2.0  # R [m]
ANGULAR_SPEED = 0.5  # ω^d [rad/s]
OFFSET = 0.15  # d [m]
WHEELBASE = 0.4  # L of the tricycle [m]
DT = 0.01  # [s]
# Actuators fast enough that the seed start does not saturate them (the rim speeds 25 m/s and 30 m/s of the
# limits before issue 18's 3 m/s): the tests of a law's sampled error recursion need the law unsaturated.
FAST = {"diff_drive": {"max_wheel_speed": 500.0}, "tricycle": {"max_drive_speed": 300.0}}


@functools.cache
def _run(robot: str, law: str, model_error: float, trajectory: str, steps: int, gains: tuple,
         fast: bool = False) -> SimpleNamespace:  # fmt: skip
    env = gym.make(ENV_IDS[robot], model_error=model_error, trajectory=trajectory, **(FAST[robot] if fast else {}))
    controller = make_controller(law, env, **dict(gains))
    observation, info = env.reset(seed=0)
    keys = ("t", "e", "e_point", "eth", "speed", "steering", "action", "terminated")
    log: dict[str, list] = {key: [] for key in keys}
    state = None
    for _ in range(steps):
        action, state = controller.predict(observation, state)
        observation, _, terminated, truncated, info = env.step(action)
        pose = np.atleast_2d(info["pose"])
        point = controller.controlled_point(pose, info.get("steering_angle"))[0] if law == "static" else pose[0, :2]
        log["t"].append(info["time"])
        log["e"].append(info["position_error"])
        log["e_point"].append(info["reference_pose"][:2] - point)
        log["eth"].append(info["heading_error"])
        log["speed"].append(observation[10])
        log["steering"].append(info.get("steering_angle", 0.0))
        log["action"].append(action)
        log["terminated"].append(terminated)
        if terminated or truncated:
            break
    env.close()
    return SimpleNamespace(**{key: np.asarray(value) for key, value in log.items()}, controller=controller)


def run_episode(robot: str, law: str, model_error: float = 0.0, trajectory: str = "seed-circle", steps: int = 2000,
                fast: bool = False, **gains: float) -> SimpleNamespace:
    """One episode (seed 0, default start) of ``law`` on ``robot``; arrays per step (after the step).

    ``fast``: actuator limits that the start does not reach (``FAST``)."""
    return _run(robot, law, model_error, trajectory, steps, tuple(sorted(gains.items())), fast)


def dominant_frequency(t: np.ndarray, signal: np.ndarray) -> tuple[float, float]:
    """(dominant frequency [Hz], bin width [Hz]) of ``signal`` over the last 4π s (one period of ω^d = 0.5)."""
    window = round(4.0 * np.pi / DT)
    tail = signal[-window:] - signal[-window:].mean()
    spectrum = np.abs(np.fft.rfft(tail))
    frequencies = np.fft.rfftfreq(window, d=DT)
    return float(frequencies[1 + np.argmax(spectrum[1:])]), float(frequencies[1])


def closed_loop_observations(env_id: str, law: str, poses: np.ndarray, steps: int, observation_noise: float):
    """(controller, observations (T, N, k)) of a closed-loop rollout driven by ``predict`` on a vector env of one
    sub-env per start pose (model error +10 %, the reference preview on), to replay open loop."""
    env = gym.make_vec(env_id, num_envs=len(poses), vectorization_mode="vector_entry_point", model_error=0.1,
                       observation_noise=observation_noise, reference_preview=True)  # fmt: skip
    controller = make_controller(law, env)
    observation, _ = env.reset(seed=0, options={"pose": poses})
    observations, state = [], None
    for _ in range(steps):
        observations.append(observation)
        action, state = controller.predict(observation, state)
        observation, *_ = env.step(action)
    env.close()
    return controller, np.array(observations)
