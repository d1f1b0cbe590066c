"""The Gymnasium envs: API checks over the registry, known answers, vector = singles, bad input."""

from __future__ import annotations

import math
import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest
from env_commands import command_scale, straight_command
from gymnasium.utils.env_checker import check_env as gym_check_env

import mobile_envs

ENV_IDS = sorted(env_id for env_id in gym.registry if env_id.startswith("mobile_envs/"))
# Two hints of the checkers are design choices, documented in the env: actions are in physical
# units (wheel speeds in rad/s), and entries that depend on the reference (its speed, its
# acceleration) or on the distance to it have no finite bound. Every other warning fails.
NORMALIZED_ACTION_HINT = r".*(symmetric and normalized|normalized action space|infinity).*"
RANDOM = {
    "trajectory": "random",
    "initial_error": (0.3, 0.5),
    "randomize_model_error": 0.1,
    "observation_noise": 0.01,
    "max_position_error": 50.0,
}


def make(env_id: str, **kwargs):
    return gym.make(env_id, **kwargs)


def make_vec(env_id: str, num_envs: int, **kwargs):
    return gym.make_vec(env_id, num_envs=num_envs, vectorization_mode="vector_entry_point", **kwargs)


def actions_for(env_id: str, steps: int, num: int) -> np.ndarray:
    """A fixed, varied command sequence (seeded) inside the actuator limits."""
    rng = np.random.default_rng(123)
    scale = command_scale(env_id)
    return (rng.uniform(-0.2, 1.0, size=(steps, num, len(scale))) * scale).astype(np.float32)


def test_registry_holds_both_robots():
    assert ENV_IDS == sorted(mobile_envs.ENV_IDS)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_gymnasium_env_checker_passes(env_id):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the checker's warnings count as failures
        warnings.filterwarnings("ignore", message=NORMALIZED_ACTION_HINT)
        gym_check_env(make(env_id).unwrapped, skip_render_check=True)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_stable_baselines3_env_checker_passes(env_id):
    from stable_baselines3.common.env_checker import check_env

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warnings.filterwarnings("ignore", message=NORMALIZED_ACTION_HINT)
        check_env(make(env_id).unwrapped, warn=True)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_seed_circle_start_observation_and_info(env_id):
    env = make(env_id)
    obs, info = env.reset(seed=0)
    fields = env.unwrapped.task.layout.unpack(obs)
    # O_m = (2, 0) heading π on the circle at (2, 0) where θ^d = π/2: e = 0, e_θ = −π/2;
    # ḣ^d = (0, 1) and ḧ^d = (−0.5, 0) in the world are (0, −1) and (0.5, 0) in the robot frame.
    expected = {
        "position_error_x": 0.0,
        "position_error_y": 0.0,
        "heading_error_sin": -1.0,
        "heading_error_cos": 0.0,
        "reference_velocity_x": 0.0,
        "reference_velocity_y": -1.0,
        "reference_acceleration_x": 0.5,
        "reference_acceleration_y": 0.0,
        "reference_speed": 1.0,
        "reference_yaw_rate": 0.5,
        "speed": 0.0,
        "yaw_rate": 0.0,
    }
    for name, value in expected.items():
        assert fields[name] == pytest.approx(value, abs=1e-6), name
    np.testing.assert_allclose(info["pose"], [2.0, 0.0, math.pi])
    np.testing.assert_allclose(info["reference_pose"], [2.0, 0.0, math.pi / 2])
    assert info["heading_error"] == pytest.approx(-math.pi / 2)
    assert info["time"] == 0.0
    assert obs.dtype == np.float32 and obs in env.observation_space


def test_straight_drive_is_measured_at_r_phi_dot():
    env = make("mobile_envs/DiffDrive-v0")
    env.reset(seed=0, options={"pose": (0.0, 0.0, 0.0)})
    for _ in range(100):
        obs, *_, info = env.step(np.array([20.0, 20.0], dtype=np.float32))
    fields = env.unwrapped.task.layout.unpack(obs)
    assert fields["speed"] == pytest.approx(1.0) and fields["yaw_rate"] == pytest.approx(0.0)
    np.testing.assert_allclose(info["pose"], [1.0, 0.0, 0.0], atol=1e-12)
    assert info["time"] == pytest.approx(1.0)


def test_tricycle_yaw_rate_is_v_tan_beta_over_l():
    env = make("mobile_envs/Tricycle-v0")
    obs, _ = env.reset(seed=0, options={"pose": (0.0, 0.0, 0.0), "steering_angle": 0.25})
    assert env.unwrapped.task.layout.unpack(obs)["steering_angle"] == pytest.approx(0.25)
    obs, *_ = env.step(np.array([10.0, 0.0], dtype=np.float32))
    fields = env.unwrapped.task.layout.unpack(obs)
    speed = 0.1 * 10.0 * math.cos(0.25)
    assert fields["speed"] == pytest.approx(speed, rel=1e-6)
    assert fields["yaw_rate"] == pytest.approx(speed * math.tan(0.25) / 0.4, rel=1e-6)


def test_standing_still_terminates_when_the_circle_is_2_m_away():
    """The chord 4 sin(t/4) from (2, 0) exceeds max_position_error = 2 m at t = 4 asin(1/2)."""
    env = make("mobile_envs/DiffDrive-v0")
    env.reset(seed=0)
    rewards = []
    rewards, terminated, truncated = [], False, False
    while not (terminated or truncated):
        _, reward, terminated, truncated, _ = env.step(np.zeros(2, dtype=np.float32))
        rewards.append(reward)
    assert len(rewards) == math.ceil(4 * math.asin(0.5) / 0.01)
    assert not truncated
    # Far from the reference the position term 0.6 exp(−‖e‖/0.1) vanishes; only the heading
    # term, at most 0.4, is left.
    assert max(rewards[-50:]) < 0.4 + 1e-6


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_reward_is_bounded_and_perfect_tracking_scores_one(env_id):
    env = make(env_id, trajectory="line")
    env.reset(seed=0)
    # On the line at its own pose: driving at V = 1 m/s straight keeps e = 0, e_θ = 0.
    command = straight_command(env_id, 1.0)
    _, reward, *_ = env.step(command)
    high = env.action_space.high
    assert reward == pytest.approx(1.0 - 0.05 * np.mean((command / high) ** 2), abs=1e-9)
    _, reward, *_ = env.step(env.action_space.high)
    assert -0.05 <= reward <= 1.0


def test_episode_truncates_after_episode_seconds():
    env = make("mobile_envs/DiffDrive-v0", episode_seconds=0.5, trajectory="line")
    env.reset(seed=0)
    for step in range(1, 51):
        *_, terminated, truncated, _ = env.step(np.array([20.0, 20.0], dtype=np.float32))
        assert not terminated
        assert truncated == (step == 50)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_model_error_changes_what_controllers_read_not_the_plant(env_id):
    exact, wrong = make(env_id), make(env_id, model_error=0.1)
    poses = []
    for env in (exact, wrong):
        env.reset(seed=3)
        for action in actions_for(env_id, 50, 1):
            *_, info = env.step(action[0])
        poses.append(info["pose"])
    np.testing.assert_array_equal(poses[0], poses[1])
    true, nominal = exact.unwrapped.task.params, wrong.unwrapped.nominal_params
    if hasattr(true, "table"):  # a wheel table: every length, through the scale
        assert nominal.scale == pytest.approx(1.1 * true.scale) and nominal.table == true.table
    else:
        assert nominal.wheel_radius == pytest.approx(1.1 * true.wheel_radius)
    assert exact.unwrapped.nominal_params == true


def test_randomized_model_error_is_drawn_per_reset_within_range():
    env = make("mobile_envs/DiffDrive-v0", randomize_model_error=(-0.1, 0.05))
    radii = []
    for seed in range(20):
        env.reset(seed=seed)
        radii.append(env.unwrapped.nominal_params.wheel_radius / 0.05 - 1.0)
    assert min(radii) >= -0.1 and max(radii) <= 0.05 and np.std(radii) > 0.01


def rollout_single(env_id: str, seed: int, actions: np.ndarray, **kwargs):
    env = make(env_id, **kwargs)
    obs, info = env.reset(seed=seed)
    observations, poses, rewards = [obs], [info["pose"]], []
    for action in actions:
        obs, reward, terminated, truncated, info = env.step(action)
        observations.append(obs)
        poses.append(info["pose"])
        rewards.append(reward)
        assert not (terminated or truncated)
    return np.array(observations), np.array(poses), np.array(rewards)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_vector_env_of_8_equals_8_single_envs_with_the_same_seeds(env_id):
    steps, num = 200, 8
    actions = actions_for(env_id, steps, num)
    envs = make_vec(env_id, num, **RANDOM)
    obs, info = envs.reset(seed=10)
    observations, poses, rewards = [obs], [info["pose"]], []
    for action in actions:
        obs, reward, terminated, truncated, info = envs.step(action)
        assert not (terminated.any() or truncated.any())
        observations.append(obs)
        poses.append(info["pose"])
        rewards.append(reward)
    observations, poses, rewards = np.array(observations), np.array(poses), np.array(rewards)
    # The single env computes on Python floats (libm's sin/cos), the vector env with numpy: they
    # agree to the last bits, and the float32 observations to one float32 rounding.
    for i in range(num):
        single = rollout_single(env_id, 10 + i, actions[:, i], **RANDOM)
        np.testing.assert_allclose(observations[:, i], single[0], rtol=1e-6, atol=1e-6)
        np.testing.assert_allclose(poses[:, i], single[1], rtol=0, atol=1e-12)
        np.testing.assert_allclose(rewards[:, i], single[2], rtol=0, atol=1e-12)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_same_seed_gives_bit_identical_rollouts(env_id):
    actions = actions_for(env_id, 100, 1)[:, 0]
    first, second = (rollout_single(env_id, 5, actions, **RANDOM) for _ in range(2))
    for a, b in zip(first, second, strict=True):
        np.testing.assert_array_equal(a, b)
    other = rollout_single(env_id, 6, actions, **RANDOM)
    assert not np.array_equal(first[1], other[1])


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_envs_pickle_and_continue_identically(env_id):
    env = make(env_id, **RANDOM)
    env.reset(seed=1)
    actions = actions_for(env_id, 20, 1)[:, 0]
    for action in actions[:10]:
        env.step(action)
    clone = pickle.loads(pickle.dumps(env))
    for action in actions[10:]:
        a, b = env.step(action), clone.step(action)
        np.testing.assert_array_equal(a[0], b[0])
    vec = make_vec(env_id, 4, **RANDOM)
    vec.reset(seed=2)
    vec_clone = pickle.loads(pickle.dumps(vec))
    action = actions_for(env_id, 1, 4)[0]
    np.testing.assert_array_equal(vec.step(action)[0], vec_clone.step(action)[0])


def test_vector_next_step_autoreset_matches_a_reset_single_env():
    env_id, kwargs = "mobile_envs/DiffDrive-v0", {"episode_seconds": 0.05, **RANDOM}
    envs = make_vec(env_id, 2, **kwargs)
    envs.reset(seed=0)
    action = np.full((2, 2), 15.0, dtype=np.float32)
    for _ in range(5):
        obs, reward, terminated, truncated, _ = envs.step(action)
    assert truncated.all()
    obs, reward, terminated, truncated, info = envs.step(action)  # the reset step
    np.testing.assert_array_equal(reward, 0.0)
    assert not terminated.any() and not truncated.any()
    single = make(env_id, **kwargs)
    single.reset(seed=1)
    for _ in range(5):
        single.step(action[1])
    second_obs, _ = single.reset()  # the generator continues, as in the vector env
    np.testing.assert_array_equal(obs[1], second_obs)
    assert info["time"][1] == 0.0


def test_vector_same_step_autoreset_returns_the_final_observation():
    envs = make_vec("mobile_envs/DiffDrive-v0", 3, episode_seconds=0.05, autoreset_mode="SameStep")
    envs.reset(seed=0)
    for _ in range(5):
        obs, _, _, truncated, info = envs.step(np.full((3, 2), 15.0, dtype=np.float32))
    assert truncated.all() and info["_final_obs"].all()
    assert info["final_obs"][0].shape == (12,)
    assert not np.array_equal(info["final_obs"][0], obs[0])
    np.testing.assert_array_equal(info["time"], 0.0)
    np.testing.assert_allclose(info["final_info"]["time"], 0.05)


def test_vector_env_spaces_and_randomized_nominal_params():
    envs = make_vec("mobile_envs/Tricycle-v0", 16, randomize_model_error=0.1)
    obs, _ = envs.reset(seed=0)
    assert obs.shape == (16, 13) and envs.single_action_space.shape == (2,)
    radius = envs.unwrapped.nominal_params.wheel_radius
    assert radius.shape == (16,) and np.all(np.abs(radius / 0.1 - 1.0) <= 0.1) and np.std(radius) > 0


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"dt": -0.01}, r"dt must be in \(0, 1\] s, got -0.01"),
        ({"dt": 0.0}, r"dt must be in \(0, 1\] s, got 0.0"),
        ({"episode_seconds": 0}, r"episode_seconds must be > 0 s, got 0"),
        ({"trajectory": "square"}, r"trajectory must be one of .* got 'square'"),
        ({"model_error": 0.7}, r"model_error must be in \(-0.5, 0.5\), got 0.7"),
        ({"randomize_model_error": 0.6}, r"randomize_model_error must be in \[0, 0.5\), got 0.6"),
        ({"model_error": 0.1, "randomize_model_error": 0.1}, r"not both"),
        ({"observation_noise": -1.0}, r"observation_noise must be in \[0, inf\), got -1.0"),
        ({"initial_error": (0.1,)}, r"initial_error must be \(position \[m\], heading \[rad\]\)"),
        ({"initial_error": (0.1, 4.0)}, r"initial_error\[1\] \(heading\) must be in \[0, 3.14159\] rad, got 4.0"),
        ({"max_position_error": 0.0}, r"max_position_error must be > 0 m"),
        ({"integrator": "rk5"}, r"integrator must be one of \['exact', 'rk4', 'euler'\]"),
        ({"dt": True}, r"dt must be a finite number s, got True"),
        ({"dt": "0.01"}, r"dt must be a finite number s, got '0.01'"),
        ({"wheel_radius": np.array([0.05, 0.06])}, r"wheel_radius must be a finite number m, got array"),
        ({"wheel_radius": -0.05}, r"wheel_radius must be > 0 m, got -0.05"),
        ({"wheelbase": 0.4}, r"unknown keyword\(s\) \['wheelbase'\]; valid keys are .*'half_track'"),
        ({"episode_second": 5}, r"unknown keyword\(s\) \['episode_second'\]; valid keys are .*'episode_seconds'"),
        ({"render_mode": "ascii"}, r"render_mode must be one of \['human', 'rgb_array'\], got 'ascii'"),
    ],
)
def test_invalid_keywords_raise_value_errors_naming_them(kwargs, message):
    with pytest.raises(ValueError, match=message):
        make("mobile_envs/DiffDrive-v0", **kwargs)


def test_invalid_tricycle_parameter():
    with pytest.raises(ValueError, match=r"max_steering_angle must be in \(0, 1.5708\) rad, got 1.6"):
        make("mobile_envs/Tricycle-v0", max_steering_angle=1.6)


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
@pytest.mark.parametrize("env_id", ENV_IDS)
def test_non_finite_actions_raise(env_id, bad):
    env = make(env_id)
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"action must be finite .* rad/s\), got"):
        env.step(np.array([bad] + [1.0] * (env.action_space.shape[0] - 1), dtype=np.float32))


def test_wrong_action_shape_raises():
    envs = make_vec("mobile_envs/DiffDrive-v0", 4)
    envs.reset(seed=0)
    with pytest.raises(ValueError, match=r"action must have shape \(4, 2\), got \(2,\)"):
        envs.step(np.zeros(2))


def test_out_of_range_actions_saturate_and_are_flagged():
    env = make("mobile_envs/DiffDrive-v0", max_wheel_speed=30.0)
    env.reset(seed=0, options={"pose": (0.0, 0.0, 0.0)})
    obs, *_, info = env.step(np.array([100.0, 100.0], dtype=np.float32))
    assert info["saturated"]
    assert env.unwrapped.task.layout.unpack(obs)["speed"] == pytest.approx(0.05 * 30.0)


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"pose": (1.0, 2.0)}, r"reset option pose must be finite \(x \[m\], y \[m\], theta \[rad\]\)"),
        ({"pose": (1.0, math.nan, 0.0)}, r"reset option pose must be finite"),
        ({"start": (0, 0, 0)}, r"unknown reset option\(s\) \['start'\]"),
        ({"steering_angle": 0.1}, r"steering_angle is for robots with steerable wheels"),
    ],
)
def test_invalid_reset_options(options, message):
    env = make("mobile_envs/DiffDrive-v0")
    with pytest.raises(ValueError, match=message):
        env.reset(seed=0, options=options)


def test_tricycle_reset_steering_beyond_stops():
    env = make("mobile_envs/Tricycle-v0")
    with pytest.raises(ValueError, match=r"steering_angle must be in \[-1.4, 1.4\] rad, got 2.0"):
        env.reset(seed=0, options={"steering_angle": 2.0})


def test_invalid_num_envs():
    with pytest.raises(ValueError, match=r"num_envs must be an integer >= 1, got 0"):
        make_vec("mobile_envs/DiffDrive-v0", 0)


@pytest.mark.parametrize("vector", [False, True])
def test_a_reference_that_gives_nan_is_an_error_not_a_nan_observation(vector):
    from mobile_envs.references import Circle

    class Broken(Circle):
        def evaluate(self, xp, params, episode, t):
            state = super().evaluate(xp, params, episode, t)
            return state._replace(speed=xp.where(t >= 0.05, math.nan, state.speed))

    env = make_vec("mobile_envs/DiffDrive-v0", 2, trajectory=Broken()) if vector else make(
        "mobile_envs/DiffDrive-v0", trajectory=Broken()
    )
    action = np.full((2, 2) if vector else 2, 20.0, dtype=np.float32)
    env.reset(seed=0)
    for _ in range(4):
        env.step(action)
    rows = r"\[0, 1\]" if vector else r"\[0\]"
    with pytest.raises(ValueError, match=rf"observation of sub-env\(s\) {rows} is not finite at t = \[0.05.*\] s: "
                                         r"the reference 'Broken'.*'reference_speed': nan"):
        env.step(action)


def test_spinning_on_the_spot_cannot_exploit_the_reward():
    """Turning in place keeps O_m where it is: the episode ends as for standing still, and the
    heading term averages about 0.4 · 1/2 over the turns instead of 0.4."""
    env = make("mobile_envs/DiffDrive-v0")
    env.reset(seed=0)
    rewards, terminated = [], False
    while not terminated:
        _, reward, terminated, truncated, _ = env.step(np.array([40.0, -40.0], dtype=np.float32))  # ω = 10 rad/s
        rewards.append(reward)
        assert not truncated
    assert len(rewards) == math.ceil(4 * math.asin(0.5) / 0.01)
    assert np.mean(rewards) == pytest.approx(0.2, abs=0.03)  # far below the 1.0 of perfect tracking


@pytest.mark.parametrize("shape", [(2, 1), (1, 2), (3,)])
def test_single_env_refuses_actions_of_another_shape(shape):
    env = make("mobile_envs/DiffDrive-v0")
    env.reset(seed=0)
    with pytest.raises(ValueError, match=rf"action must have shape \(2,\), got \({shape[0]},"):
        env.step(np.zeros(shape, dtype=np.float32))


def test_numpy_integers_are_seeds_and_bad_seeds_are_named():
    env = make("mobile_envs/DiffDrive-v0", initial_error=(0.3, 0.3))
    first, _ = env.reset(seed=np.int64(3))
    again, _ = env.reset(seed=3)
    np.testing.assert_array_equal(first, again)
    with pytest.raises(ValueError, match=r"seed must be None or an integer >= 0, got -1"):
        env.reset(seed=-1)


def test_render_fps_is_real_time():
    assert make("mobile_envs/DiffDrive-v0").metadata["render_fps"] == pytest.approx(100.0)
    assert make("mobile_envs/Tricycle-v0", dt=0.02).metadata["render_fps"] == pytest.approx(50.0)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_float32_vector_env_tracks_the_float64_one(env_id):
    """dtype="float32": the state is float32 and stays within 1e-4 m of float64 over 2 s."""
    actions = actions_for(env_id, 200, 4)
    poses = {}
    for dtype in ("float64", "float32"):
        envs = make_vec(env_id, 4, dtype=dtype, **RANDOM)
        envs.reset(seed=1)
        for action in actions:
            *_, info = envs.step(action)
        assert envs.unwrapped.state.robot.x.dtype == np.dtype(dtype)
        poses[dtype] = info["pose"]
    np.testing.assert_allclose(poses["float32"][:, :2], poses["float64"][:, :2], atol=1e-4)
    with pytest.raises(ValueError, match=r"dtype must be one of \['float64', 'float32'\], got 'float16'"):
        make_vec(env_id, 2, dtype="float16")


def test_env_params_are_explicit_and_vary_per_sub_env():
    """``env.params`` (an EnvParams) is what the kernel runs: a vector env takes one value per sub-env, and a
    sub-env with the default values stays the single env, bit for bit."""
    from mobile_envs.params import replace_unchecked
    from mobile_envs.task import EnvParams

    vector = make_vec("mobile_envs/DiffDrive-v0", 3, episode_seconds=1.0)
    base = vector.unwrapped.params
    assert isinstance(base, EnvParams) and base.max_steps_in_episode == 100
    vector.unwrapped.params = base.replace(
        max_position_error=np.array([1e-3, 2.0, 2.0]),
        robot=replace_unchecked(base.robot, {"wheel_radius": np.array([0.05, 0.05, 0.1])}),
    )
    single = make("mobile_envs/DiffDrive-v0", episode_seconds=1.0)
    single.reset(seed=4)
    vector.reset(seed=[None, 4, None])
    action = np.array([20.0, 20.0], np.float32)
    lost = []
    for _ in range(3):
        obs, reward, terminated, _, _ = vector.step(np.tile(action, (3, 1)))
        obs_single, reward_single, *_ = single.step(action)
        assert np.array_equal(obs[1], obs_single) and reward[1] == reward_single
        lost.append(terminated.tolist())
    assert lost == [[True, False, False], [False, False, False], [True, False, False]]  # 1 mm lost at once; NextStep
    assert obs[2, 10] == pytest.approx(2.0, rel=1e-6) and obs[1, 10] == pytest.approx(1.0, rel=1e-6)  # V = r φ̇
    assert vector.unwrapped.nominal_params.wheel_radius[2] == 0.1  # the controllers see the row's own robot
    with pytest.raises(ValueError, match=r"params values must have a shape in \[\(\), \(3,\)\]"):
        vector.unwrapped.params = base.replace(max_position_error=np.ones(4))
    with pytest.raises(ValueError, match=r"params must be a mobile_envs.task.EnvParams"):
        single.unwrapped.params = {"max_position_error": 1.0}
    single.unwrapped.params = single.unwrapped.params.replace(max_steps_in_episode=4)
    *_, truncated, _ = single.step(action)
    assert truncated  # the 4th step of the episode


def test_vector_nominal_params_follow_each_rows_model_error():
    """ε set per row through ``env.params`` reaches the controllers' nominal parameters at the next reset:
    r and L × (1 + ε) row by row (the single env does the same with its one ε)."""
    env = gym.make_vec("mobile_envs/DiffDrive-v0", num_envs=3, vectorization_mode="vector_entry_point")
    vector = env.unwrapped
    assert vector.nominal_params.wheel_radius == 0.05  # one ε for every row: floats
    errors = np.array([0.0, 0.1, -0.1])
    vector.params = vector.params.replace(model_error=errors)
    env.reset(seed=0)
    np.testing.assert_allclose(vector.nominal_params.wheel_radius, 0.05 * (1 + errors), rtol=1e-15)
    np.testing.assert_allclose(vector.nominal_params.half_track, 0.2 * (1 + errors), rtol=1e-15)
    single = gym.make("mobile_envs/DiffDrive-v0", model_error=0.1)
    single.reset(seed=0)
    assert single.unwrapped.nominal_params.wheel_radius == vector.nominal_params.wheel_radius[1]
