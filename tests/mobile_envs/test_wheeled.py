"""Robots built from wheel tables (mobile_envs/wheeled.py) against the hand-written models and known motions."""

from __future__ import annotations

import dataclasses
import math

import gymnasium as gym
import numpy as np
import pytest

import mobile_envs
from mobile_envs.backend import scalar
from mobile_envs.wheeled import WheeledParams, least_squares, make_wheeled_robot
from mobile_envs.wheels import Wheel, WheelTable, actuation_matrix, kernel_basis, wheel_rate_row

FAR = {"max_position_error": 1e6}


def run(env_id: str, actions: np.ndarray, seed: int = 0, **kwargs) -> tuple[np.ndarray, np.ndarray]:
    env = gym.make(env_id, **kwargs)
    obs, info = env.reset(seed=seed)
    observations, poses = [obs], [info["pose"]]
    for action in actions:
        obs, *_, info = env.step(action)
        observations.append(obs)
        poses.append(info["pose"])
    return np.array(observations), np.array(poses)


def test_wheeled_v0_with_table_2_1_moves_as_the_tricycle_over_an_episode():
    """The report's Table 2.1 as Wheeled-v0 (its ``scale`` parameters) equals Tricycle-v0 (its named
    parameters; the same table) to 1e-9 m over a 20 s episode of commands that also run the steering
    into its stops, by both integrators its structure allows (Simpson, the default, and RK4)."""
    rng = np.random.default_rng(7)
    actions = (rng.uniform(-1.0, 1.0, (2000, 2)) * [40.0, 6.0] + [20.0, 0.0]).astype(np.float32)
    actions[300:400, 1] = 5.0  # into the stop at +1.4 rad, and held there
    for kwargs in (
        {},
        {"integrator": "rk4"},
        {"plant_scale": 0.2, "motor_time_constant": 0.05, "trajectory": "random"},
        {"plant_scale": 0.2, "motor_time_constant": 0.05, "trajectory": "random", "integrator": "rk4"},
    ):
        obs_t, poses_t = run("mobile_envs/Tricycle-v0", actions, **FAR, **kwargs)
        obs_w, poses_w = run("mobile_envs/Wheeled-v0", actions, **FAR, **kwargs)
        assert np.abs(poses_t[:, :2] - poses_t[0, :2]).max() > 1.0  # it went somewhere
        np.testing.assert_allclose(poses_w, poses_t, rtol=0, atol=1e-9)
        np.testing.assert_allclose(obs_w, obs_t, rtol=0, atol=1e-5)  # float32 observations, same layout
        assert np.abs(obs_t[:, 12]).max() == pytest.approx(1.4, abs=1e-6)  # the stops were reached


def test_wheeled_v0_with_the_2_0_table_moves_as_the_differential_drive():
    """The (2,0) table (its passive castor not simulated) equals DiffDrive-v0, both with their exact arcs."""
    rng = np.random.default_rng(8)
    actions = (rng.uniform(-0.2, 1.0, (1000, 2)) * 25.0).astype(np.float32)
    obs_d, poses_d = run("mobile_envs/DiffDrive-v0", actions, **FAR)
    obs_w, poses_w = run("mobile_envs/Wheeled-v0", actions, wheel_table=WheelTable.type_2_0(), **FAR)
    np.testing.assert_allclose(poses_w, poses_d, rtol=0, atol=1e-9)
    np.testing.assert_allclose(obs_w, obs_d, rtol=0, atol=1e-5)


def omni_rates(forward: float, lateral: float, yaw_rate: float) -> np.ndarray:
    """The (3,0) wheels' rates for a body twist: φ̇_i = (−sin α_i ᵐẋ + cos α_i ᵐẏ + ℓ θ̇) / r (r = 0.05, ℓ = 0.2)."""
    alphas = (0.0, 2.0 * math.pi / 3.0, 4.0 * math.pi / 3.0)
    return np.array([(-math.sin(a) * forward + math.cos(a) * lateral + 0.2 * yaw_rate) / 0.05 for a in alphas])


def test_the_omni_robot_moves_sideways_and_turns_on_the_spot():
    env = gym.make("mobile_envs/Omni-v0", **FAR)
    env.reset(seed=0, options={"pose": (0.0, 0.0, 0.0)})
    for _ in range(100):  # 1 s of ᵐẏ = 0.5 m/s
        obs, *_, info = env.step(omni_rates(0.0, 0.5, 0.0).astype(np.float32))
    np.testing.assert_allclose(info["pose"], [0.0, 0.5, 0.0], atol=1e-6)  # float32 commands
    names = env.unwrapped.observation_names
    assert obs[names.index("lateral_speed")] == pytest.approx(0.5, abs=1e-6)
    assert obs[names.index("speed")] == pytest.approx(0.0, abs=1e-6)
    env.reset(seed=0, options={"pose": (1.0, 2.0, 0.0)})
    for _ in range(50):  # equal wheel speeds w: a pure rotation at ω = r w / ℓ = 0.05 × 4 / 0.2 = 1 rad/s
        *_, info = env.step(np.full(3, 4.0, dtype=np.float32))
    np.testing.assert_allclose(info["pose"], [1.0, 2.0, 0.5], atol=1e-9)


def test_the_omni_robots_exact_arc_is_rk4s_limit():
    """A constant body twist: the exact arc and RK4 agree to RK4's error, a circle of radius V / ω."""
    command = omni_rates(0.6, 0.8, 0.5).astype(np.float32)
    _, exact = run("mobile_envs/Omni-v0", np.tile(command, (400, 1)), **FAR)
    _, rk4 = run("mobile_envs/Omni-v0", np.tile(command, (400, 1)), integrator="rk4", **FAR)
    np.testing.assert_allclose(exact, rk4, atol=1e-9)
    centre = exact[0, :2] + 2.0 * np.array([-math.sin(exact[0, 2] + math.atan2(0.8, 0.6)),
                                             math.cos(exact[0, 2] + math.atan2(0.8, 0.6))])  # fmt: skip
    np.testing.assert_allclose(np.hypot(*(exact[:, :2] - centre).T), 2.0, atol=1e-5)  # |v| / ω = 1 / 0.5


def test_the_double_steer_robot_turns_about_the_centre_of_its_opposite_steering():
    """(1,2), wheels at (±L/2, 0), front at β and rear at −β: the ICR is on the y_m axis at (L/2) / tan β,
    so ω = V tan β / (L/2) with V = r φ̇ cos β (both wheels rolling at r φ̇)."""
    robot = make_wheeled_robot("double_steer")
    params = WheeledParams(robot.table)
    beta, rate = 0.3, 10.0
    state = robot.State(0.0, 0.0, 0.0, beta, -beta)
    forward, lateral, yaw_rate = robot.twist_of(scalar, state, (rate, rate, 0.0, 0.0), params)
    speed = 0.1 * rate * math.cos(beta)
    assert forward == pytest.approx(speed, rel=1e-12)
    assert lateral == pytest.approx(0.0, abs=1e-12)
    assert yaw_rate == pytest.approx(speed * math.tan(beta) / 0.2, rel=1e-12)


def test_an_over_actuated_robot_takes_the_least_squares_twist():
    """(2,1): rates of a rigid motion give that motion; rates that fight give the least-squares fit."""
    robot = make_wheeled_robot("steer_castor")
    params = WheeledParams(robot.table)
    state = robot.State(0.0, 0.0, 0.0, 0.4, 0.3, -0.2)
    angles = robot.wheel_angles(state)
    twist = (0.7, 0.7 * math.tan(0.4), 0.3)  # along the steerable wheel at O_m: ᵐẏ / ᵐẋ = tan β
    rates = [float(np.dot(wheel_rate_row(math, robot.table.wheels[i], angles[i]), twist)) for i in (0, 1, 2)]
    np.testing.assert_allclose(robot.twist_of(scalar, state, (*rates, 0.0), params), twist, atol=1e-12)
    # Rates that fight: the fit is numpy's least squares on the array model (QR there, Cramer here).
    fighting = np.array(rates) + np.array([5.0, 0.0, -1.0])
    matrix = actuation_matrix(np, robot.table, (0.4,), (0.3, -0.2))
    u_m = np.linalg.lstsq(matrix, fighting, rcond=None)[0]
    expected = kernel_basis(np, robot.table, (0.4,)) @ u_m
    np.testing.assert_allclose(robot.twist_of(scalar, state, (*fighting, 0.0), params), expected, atol=1e-12)
    assert np.linalg.norm(matrix @ u_m - fighting) > 1.0  # they do fight


@pytest.mark.parametrize("size", [(1, 1), (2, 1), (2, 2), (3, 2), (3, 3), (4, 3), (5, 1)])
def test_least_squares_equals_numpy_lstsq(size):
    rng = np.random.default_rng(size[0] * 10 + size[1])
    matrix, targets = rng.normal(size=size), rng.normal(size=size[0])
    expected = np.linalg.lstsq(matrix, targets, rcond=None)[0]
    np.testing.assert_allclose(least_squares(math, matrix.tolist(), targets.tolist()), expected, atol=1e-10)
    batch = rng.normal(size=(*size, 6))  # elementwise over numpy arrays: one system per column
    rhs = rng.normal(size=(size[0], 6))
    got = least_squares(np, [list(row) for row in batch], list(rhs))
    for k in range(6):
        np.testing.assert_allclose([u[k] for u in got], np.linalg.lstsq(batch[..., k], rhs[:, k], rcond=None)[0],
                                   atol=1e-9)  # fmt: skip


def test_a_singular_system_gives_zero_not_nan():
    assert least_squares(math, [[1.0, 2.0], [2.0, 4.0]], [1.0, 1.0]) == [0.0, 0.0]
    rows = [[np.array([1.0, 1.0]), np.array([2.0, 0.0])], [np.array([2.0, 0.0]), np.array([4.0, 1.0])]]
    got = least_squares(np, rows, [np.ones(2), np.ones(2)])  # column 0 singular, column 1 regular
    assert np.all(np.isfinite(got)) and got[0][0] == 0.0


def test_wheeled_v0_takes_a_table_as_wheels_or_dicts_and_refuses_bad_ones():
    wheels = [Wheel("swedish", 0.2, a, 0.05, gamma=math.pi / 2, driven=True) for a in (0.0, 2.1, 4.2)]
    env = gym.make("mobile_envs/Wheeled-v0", wheel_table=[w.__dict__ for w in wheels])
    assert env.action_space.shape == (3,) and env.unwrapped.task.robot.table.characteristics.robot_type == (3, 0)
    with pytest.raises(ValueError, match=r"wheel_table\[0\] has unknown field\(s\) \['size'\]"):
        bad = {"kind": "fixed", "ell": 0.1, "alpha": 0.0, "radius": 0.1, "size": 1}
        gym.make("mobile_envs/Wheeled-v0", wheel_table=[bad])
    with pytest.raises(ValueError, match=r"wheel_table must be a mobile_envs.wheels.WheelTable"):
        gym.make("mobile_envs/Wheeled-v0", wheel_table="tricycle")
    with pytest.raises(ValueError, match=r"cannot move"):  # three fixed wheels whose axles do not meet in a point
        fixed = [Wheel("fixed", 0.2, a, 0.05, driven=True) for a in (0.0, 2.1, 4.2)]
        gym.make("mobile_envs/Wheeled-v0", wheel_table=fixed)
    with pytest.raises(ValueError, match=r"wheel_table is a keyword of mobile_envs/Wheeled-v0, not of the omni robot"):
        gym.make("mobile_envs/Omni-v0", wheel_table=wheels)
    with pytest.raises(ValueError, match=r"wheel_table is a keyword of mobile_envs/Wheeled-v0"):
        gym.make("mobile_envs/DiffDrive-v0", wheel_table=wheels)
    table_2_1 = WheelTable.type_1_1().wheels
    beyond = WheelTable((*table_2_1[:2], dataclasses.replace(table_2_1[2], beta=1.5)))
    with pytest.raises(ValueError, match=r"wheel 2 \('3s'\) beta must be within the steering stops"):
        gym.make("mobile_envs/Wheeled-v0", wheel_table=beyond)
    with pytest.raises(ValueError, match=r"scale must be > 0"):
        gym.make("mobile_envs/Omni-v0", scale=-1.0)
    with pytest.raises(ValueError, match=r"unknown keyword\(s\) \['wheel_radius'\]"):
        gym.make("mobile_envs/Omni-v0", wheel_radius=0.1)


def test_steering_angle_option_sets_each_steerable_wheel():
    env = gym.make("mobile_envs/DoubleSteer-v0")
    _, info = env.reset(seed=0, options={"steering_angle": (0.3, -0.2)})
    assert (info["steering_angle_0"], info["steering_angle_1"]) == (0.3, -0.2)
    _, info = env.reset(seed=0, options={"steering_angle": 0.5})
    assert (info["steering_angle_0"], info["steering_angle_1"]) == (0.5, 0.5)
    with pytest.raises(ValueError, match=r"steering_angle must be one angle or 2"):
        env.reset(seed=0, options={"steering_angle": (0.1, 0.2, 0.3)})
    with pytest.raises(ValueError, match=r"steering_angle must be in \[-1.4, 1.4\] rad, got 2.0"):
        env.reset(seed=0, options={"steering_angle": (0.1, 2.0)})
    with pytest.raises(ValueError, match=r"steering_angle is for robots with steerable wheels, not omni"):
        gym.make("mobile_envs/Omni-v0").reset(options={"steering_angle": 0.1})


def test_each_new_env_states_its_table_model_and_action():
    for name in ("OmniEnv", "SteerCastorEnv", "DoubleSteerEnv", "WheeledEnv"):
        doc = getattr(mobile_envs.envs, name).__doc__
        for section in ("## Wheel table", "## Posture model", "## Action Space", "## Observation Space"):
            assert section in doc, (name, section)
