"""The true plant's departures from the nominal robot (mobile_envs.plant), against known answers."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from env_commands import command_scale, commanded_speed, straight_command

import mobile_envs

FAR = {"max_position_error": 1e6, "episode_seconds": 1e4}
DRIVE = {env_id: straight_command(env_id, 1.0) for env_id in mobile_envs.ENV_IDS}  # V = 1 m/s straight ahead


def speeds(env_id: str, steps: int, action=None, **kwargs) -> tuple[list[float], list[np.ndarray]]:
    env = gym.make(env_id, **FAR, **kwargs)
    obs, info = env.reset(seed=0, options={"pose": (0.0, 0.0, 0.0)})
    measured, poses = [float(obs[10])], [info["pose"]]
    for _ in range(steps):
        obs, *_, info = env.step(DRIVE[env_id] if action is None else action)
        measured.append(float(obs[10]))
        poses.append(info["pose"])
    return measured, poses


@pytest.mark.parametrize("env_id", mobile_envs.ENV_IDS)
def test_a_lagging_motor_reaches_63_percent_of_its_speed_after_tau(env_id):
    """v(t) = u (1 − e^{−t/τ}) from rest: at t = τ = 0.1 s (10 periods) V = (1 − 1/e) × 1 m/s."""
    measured, poses = speeds(env_id, 30, motor_time_constant=0.1)
    assert measured[10] == pytest.approx(1.0 - math.exp(-1.0), abs=1e-6)  # (a float32 observation)
    assert measured[30] == pytest.approx(1.0 - math.exp(-3.0), abs=1e-6)
    # The distance is the integral of the lagging speed: t − τ (1 − e^{−t/τ}) at t = 0.3 s.
    # (V is 1 m/s up to the float32 rounding of the command: an omniwheel's rate is 17.32... rad/s.)
    assert poses[30][0] == pytest.approx(commanded_speed(env_id) * (0.3 - 0.1 * (1.0 - math.exp(-3.0))), abs=1e-12)
    ideal, _ = speeds(env_id, 1)
    assert ideal[1] == pytest.approx(1.0, abs=1e-6)  # τ = 0 is the ideal motor


@pytest.mark.parametrize("env_id", mobile_envs.ENV_IDS)
def test_a_delay_of_k_periods_shifts_the_response_by_exactly_k_periods(env_id):
    rng = np.random.default_rng(4)
    scale = np.where(command_scale(env_id) > 5.0, DRIVE[env_id], 2.0)  # the wheels as DRIVE, steering ±2 rad/s
    actions = (rng.uniform(-0.2, 1.0, (60, len(scale))) * scale).astype(np.float32)

    def run(delay):
        env = gym.make(env_id, action_delay=delay, **FAR)
        _, info = env.reset(seed=0, options={"pose": (0.0, 0.0, 0.0)})
        poses = [info["pose"]]
        for action in actions:
            poses.append(env.step(action)[-1]["pose"])
        return np.array(poses), info

    prompt, _ = run(0)
    late, info = run(3)
    assert info["action_delay"] == 3
    np.testing.assert_array_equal(late[:4], 0.0)  # the first 3 periods command zero
    np.testing.assert_array_equal(late[3:], prompt[: len(prompt) - 3])


@pytest.mark.parametrize(("env_id", "slip"), [("mobile_envs/DiffDrive-v0", 0.1), ("mobile_envs/Tricycle-v0", 0.25)])
def test_wheel_slip_scales_the_distance_driven_by_one_minus_s(env_id, slip):
    measured, poses = speeds(env_id, 200, wheel_slip=slip)
    np.testing.assert_allclose(poses[-1], [(1.0 - slip) * 2.0, 0.0, 0.0], atol=1e-12)
    assert measured[-1] == pytest.approx(1.0 - slip, abs=1e-6)


@pytest.mark.parametrize("scale", [-0.2, 0.0, 0.3])
def test_a_scaled_diff_drive_turns_on_the_radius_of_its_true_size(scale):
    """Wheels (24, 16) rad/s: V = (1 + δ) r φ̄ = (1 + δ) m/s, ω = r Δφ / 2L = 1 rad/s whatever δ: R = (1 + δ) m."""
    env = gym.make("mobile_envs/DiffDrive-v0", plant_scale=scale, **FAR)
    env.reset(seed=0, options={"pose": (0.0, 0.0, 0.0)})
    points = np.array([env.step(np.array([24.0, 16.0], np.float32))[-1]["pose"][:2] for _ in range(300)])
    centre = np.array([0.0, 1.0 + scale])  # left of the start, at the radius
    np.testing.assert_allclose(np.hypot(*(points - centre).T), 1.0 + scale, atol=1e-9)
    assert env.unwrapped.nominal_params.wheel_radius == 0.05  # the controllers' model is unchanged


def test_a_scaled_tricycle_turns_on_the_radius_of_its_true_wheelbase():
    """β held at 0.3 rad: R = (1 + δ) L / tan β."""
    scale, beta = 0.2, 0.3
    env = gym.make("mobile_envs/Tricycle-v0", plant_scale=scale, **FAR)
    env.reset(seed=0, options={"pose": (0.0, 0.0, 0.0), "steering_angle": beta})
    points = np.array([env.step(np.array([10.0, 0.0], np.float32))[-1]["pose"][:2] for _ in range(300)])
    radius = (1.0 + scale) * 0.4 / math.tan(beta)
    np.testing.assert_allclose(np.hypot(points[:, 0], points[:, 1] - radius), radius, atol=1e-7)


def test_the_true_plant_is_in_info_never_in_the_observation():
    kwargs = {"randomize_plant": {"plant_scale": 0.15, "motor_time_constant": 0.1, "action_delay": 2,
                                  "wheel_slip": 0.05}}  # fmt: skip
    plain, varied = gym.make("mobile_envs/DiffDrive-v0"), gym.make("mobile_envs/DiffDrive-v0", **kwargs)
    assert plain.observation_space == varied.observation_space
    draws = []
    for seed in range(40):
        _, info = varied.reset(seed=seed)
        draws.append([info[key] for key in ("plant_scale", "motor_time_constant", "action_delay", "wheel_slip")])
        assert type(info["action_delay"]) is int
    draws = np.array(draws)
    assert -0.15 <= draws[:, 0].min() < -0.05 and 0.05 < draws[:, 0].max() <= 0.15
    assert 0.0 <= draws[:, 1].min() and draws[:, 1].max() <= 0.1
    assert set(draws[:, 2]) == {0.0, 1.0, 2.0}
    assert 0.0 <= draws[:, 3].min() and draws[:, 3].max() <= 0.05
    assert "plant_scale" not in plain.reset(seed=0)[1]


def test_vector_sub_envs_draw_the_plant_of_the_single_env_with_their_seed():
    kwargs = {"randomize_plant": {"plant_scale": 0.2, "motor_time_constant": (0.0, 0.1), "action_delay": (0, 2),
                                  "wheel_slip": 0.05}, "trajectory": "random", "initial_error": (0.2, 0.2)}  # fmt: skip
    native = gym.make_vec("mobile_envs/Tricycle-v0", 3, vectorization_mode="vector_entry_point", **kwargs)
    sync = gym.make_vec("mobile_envs/Tricycle-v0", 3, vectorization_mode="sync", **kwargs)
    (obs_n, info_n), (obs_s, info_s) = native.reset(seed=9), sync.reset(seed=9)
    action = np.tile([10.0, 1.0], (3, 1)).astype(np.float32)
    for _ in range(50):
        obs_n, _, _, _, info_n = native.step(action)
        obs_s, _, _, _, info_s = sync.step(action)
    np.testing.assert_allclose(obs_n, obs_s, rtol=1e-5, atol=1e-5)
    for key in ("plant_scale", "motor_time_constant", "wheel_slip", "pose"):
        np.testing.assert_allclose(info_n[key], info_s[key], rtol=0, atol=1e-9)
    np.testing.assert_array_equal(info_n["action_delay"], info_s["action_delay"])
    assert info_n["action_delay"].dtype == info_s["action_delay"].dtype


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"motor_time_constant": -0.1}, r"motor_time_constant must be in \[0, 10\] s, got -0.1"),
        ({"action_delay": 1.5}, r"action_delay must be an integer number of control periods in \[0, 100\], got 1.5"),
        ({"action_delay": -1}, r"action_delay must be an integer .* got -1"),
        ({"wheel_slip": 1.0}, r"wheel_slip must be in \[0, 1\), got 1.0"),
        ({"plant_scale": -0.6}, r"plant_scale must be in \(-0.5, 1\), got -0.6"),
        ({"randomize_plant": {"friction": 0.1}}, r"unknown randomize_plant key\(s\) \['friction'\]"),
        ({"randomize_plant": {"wheel_slip": (0.2, 0.1)}}, r"randomize_plant\['wheel_slip'\] must be \(low, high\)"),
        ({"plant_scale": 0.1, "randomize_plant": 0.1}, r"give plant_scale or randomize_plant\['plant_scale'\]"),
        ({"reference_preview": (0.5, 0.2)}, r"reference_preview times must be increasing"),
        ({"reference_preview": (0.0,)}, r"reference_preview time must be in \(0, 10\] s, got 0.0"),
        ({"previous_action": "yes"}, r"previous_action must be True or False, got 'yes'"),
    ],
)
def test_bad_plant_and_observation_keywords_name_the_keyword_value_and_range(kwargs, message):
    with pytest.raises(ValueError, match=message):
        gym.make("mobile_envs/DiffDrive-v0", **kwargs)


def test_previous_action_entries_hold_the_last_command():
    env = gym.make("mobile_envs/Tricycle-v0", previous_action=True)
    obs, _ = env.reset(seed=0)
    names = env.unwrapped.observation_names
    assert names[-2:] == ("previous_drive_wheel_speed", "previous_steering_rate") and obs.shape == (15,)
    np.testing.assert_array_equal(obs[-2:], 0.0)
    obs, *_ = env.step(np.array([500.0, -3.0], np.float32))  # beyond the drive limit: the command, not its clip
    np.testing.assert_array_equal(obs[-2:], [500.0, -3.0])


def test_reference_preview_on_the_seed_circle_is_the_circle_ahead_in_the_robot_frame():
    """At t = 0 the robot is at (2, 0) facing −x (θ = π); the circle point at τ is 2 (cos τ/2, sin τ/2)."""
    env = gym.make("mobile_envs/DiffDrive-v0", reference_preview=(0.5, 1.0))
    obs, _ = env.reset(seed=0)
    layout = env.unwrapped.task.layout
    fields = dict(zip(layout.names, obs.tolist(), strict=True))
    for tau in (0.5, 1.0):
        world = 2.0 * np.array([math.cos(0.5 * tau), math.sin(0.5 * tau)]) - [2.0, 0.0]
        expected = -world  # R(π)ᵀ v = −v
        assert fields[f"preview_x_{tau:g}s"] == pytest.approx(expected[0], abs=1e-6)
        assert fields[f"preview_y_{tau:g}s"] == pytest.approx(expected[1], abs=1e-6)
        # θ^d(τ) − θ = (τ/2 + π/2) − π
        assert fields[f"preview_heading_sin_{tau:g}s"] == pytest.approx(math.sin(0.5 * tau - 0.5 * math.pi), abs=1e-6)
        assert fields[f"preview_heading_cos_{tau:g}s"] == pytest.approx(math.cos(0.5 * tau - 0.5 * math.pi), abs=1e-6)
    assert env.observation_space.shape == (20,) and env.observation_space.high[-1] == 1.0


def test_default_preview_is_ten_times_up_to_a_second_and_the_controllers_still_run():
    from agents import make_controller
    from mobile_envs.metrics import episode_metrics
    from mobile_envs.rollout import rollout

    env = gym.make("mobile_envs/Tricycle-v0", reference_preview=True, previous_action=True)
    assert env.observation_space.shape == (13 + 2 + 40,)
    plain = gym.make("mobile_envs/Tricycle-v0")
    for name in ("static", "hybrid", "lyapunov"):
        (with_extras,) = rollout(env, make_controller(name, env), seed=0)
        (without,) = rollout(plain, make_controller(name, plain), seed=0)
        np.testing.assert_allclose(with_extras.pose, without.pose, atol=1e-12)  # the laws read entries by name
        assert episode_metrics(with_extras)["rms_position_error"] == episode_metrics(without)["rms_position_error"]


def test_the_jax_env_runs_the_same_plant():
    jax = pytest.importorskip("jax", reason="the jax extra is not installed")
    from mobile_envs.jax_env import make_jax

    kwargs = {"motor_time_constant": 0.05, "action_delay": 2, "wheel_slip": 0.1, "plant_scale": 0.1, **FAR}
    single = gym.make("mobile_envs/DiffDrive-v0", **kwargs)
    _, info = single.reset(seed=0, options={"pose": (0.0, 0.0, 0.0)})
    env = make_jax("mobile_envs/DiffDrive-v0", **kwargs)
    _, state = env.reset(jax.random.key(0))
    zero = state.robot.x * 0
    state = state._replace(robot=state.robot._replace(x=zero, y=zero, theta=zero))
    step = jax.jit(env.step_env)
    for t in range(40):
        action = np.array([24.0, 16.0], np.float32)
        *_, info = single.step(action)
        _, state, _, _, info_jax = step(jax.random.key(t), state, action, env.default_params)
    np.testing.assert_allclose(np.asarray(info_jax["pose"]), info["pose"], atol=1e-4)


@pytest.mark.parametrize(
    "effect", [{}, {"wheel_slip": 1e-12}, {"motor_time_constant": 1e-9}, {"plant_scale": 1e-9}, {"action_delay": 0}]
)
def test_saturation_and_effort_are_one_definition_with_and_without_a_plant_effect(effect):
    """Issue 18's case: the tricycle at β = 1.39 rad commanded (10, 5) rad/s. The steering stop (1.4 rad)
    lets β̇ = 0.01 rad / 0.01 s = 1 rad/s through: the command is changed, so ``saturated``, and the
    effort is of the delivered (10, 1): ((10/u_max)² + (1/β̇_max)²) / 2 (8.68e-4 with the limits 300 and
    40 rad/s of issue 18's measurement), with any plant effect or none (no jump of a robustness curve at δ = 0)."""
    env = gym.make("mobile_envs/Tricycle-v0", **FAR, **effect)
    env.reset(seed=0, options={"pose": (0.0, 0.0, 0.0), "steering_angle": 1.39})
    _, reward, *_, info = env.step(np.array([10.0, 5.0], np.float32))
    state = env.unwrapped.state
    assert bool(info["saturated"]) is True
    drive_limit, steering_limit = env.unwrapped.task.action_high
    assert 10.0 < drive_limit and 5.0 < steering_limit  # the stop, not the limits, changes this command
    assert state.effort == pytest.approx(0.5 * ((10.0 / drive_limit) ** 2 + (1.0 / steering_limit) ** 2), rel=1e-6)
    assert info["steering_angle"] == pytest.approx(1.4, abs=1e-9)
    nominal = gym.make("mobile_envs/Tricycle-v0", **FAR)
    nominal.reset(seed=0, options={"pose": (0.0, 0.0, 0.0), "steering_angle": 1.39})
    _, nominal_reward, *_ = nominal.step(np.array([10.0, 5.0], np.float32))
    assert reward == pytest.approx(nominal_reward, abs=1e-7)
    # Within the limits and away from the stops nothing is flagged.
    _, _, *_, info = env.step(np.array([10.0, -5.0], np.float32))
    assert bool(info["saturated"]) is False


def test_a_static_law_episode_scores_the_same_with_a_vanishing_plant_effect():
    """The robustness sweep's δ → 0 limit: the nominal env and plant_scale = 1e-9 give the same saturated
    steps and the same reward sum to 1e-6 (issue 18 measured 24 against 0 steps and 194.7906 against 194.7765)."""
    from agents import make_controller
    from mobile_envs.rollout import rollout

    results = []
    for effect in ({}, {"plant_scale": 1e-9}):
        env = gym.make("mobile_envs/Tricycle-v0", episode_seconds=5.0, model_error=0.1, **effect)
        (episode,) = rollout(env, make_controller("static", env), seed=0)
        results.append((int(np.sum(episode.saturated)), float(np.sum(episode.rewards))))
    (steps, total), (steps_scaled, total_scaled) = results
    assert steps == steps_scaled and total == pytest.approx(total_scaled, abs=1e-6)
