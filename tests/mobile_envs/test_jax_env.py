"""The JAX env: the same kernel as the float and numpy paths, under jit, vmap and scan."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from env_commands import command_scale

import mobile_envs
from mobile_envs.references import REFERENCES

jax = pytest.importorskip("jax", reason="the jax extra is not installed (pip install 'mobile-envs[jax]')")
jnp = jax.numpy

from mobile_envs.jax_env import make_jax  # noqa: E402  (after the importorskip)
from mobile_envs.params import replace_unchecked  # noqa: E402

STEPS = 300


def actions_for(env_id: str, steps: int) -> np.ndarray:
    rng = np.random.default_rng(5)
    scale = command_scale(env_id)
    return (rng.uniform(-0.2, 1.0, size=(steps, len(scale))) * scale).astype(np.float32)


@pytest.mark.parametrize("trajectory", sorted(REFERENCES))
@pytest.mark.parametrize("env_id", mobile_envs.ENV_IDS)
def test_scalar_numpy_and_jax_paths_agree(env_id, trajectory):
    """One action sequence through the single env (floats), the vector env (numpy) and the JAX env.

    The JAX env starts from the numpy env's state after reset (the random reference's draws
    come from numpy's generator there), so all three run the same episode. Floats and numpy
    agree to rounding (1e-9 m); JAX, in float32, to float32 accuracy over 3 s (1e-3 m).
    """
    kwargs = {"trajectory": trajectory, "initial_error": (0.2, 0.3), "max_position_error": 50.0}
    single = gym.make(env_id, **kwargs)
    vector = gym.make_vec(env_id, num_envs=1, vectorization_mode="vector_entry_point", **kwargs)
    env = make_jax(env_id, **kwargs)
    single.reset(seed=3)
    vector.reset(seed=3)
    state = jax.tree_util.tree_map(lambda leaf: jnp.asarray(leaf[0]), vector.unwrapped.state)
    step = jax.jit(env.step_env)
    params = env.default_params
    for t, action in enumerate(actions_for(env_id, STEPS)):
        obs_single, reward_single, *_, info_single = single.step(action)
        obs_vector, reward_vector, *_, info_vector = vector.step(action[None])
        obs_jax, state, reward_jax, _, info_jax = step(jax.random.key(t), state, jnp.asarray(action), params)
        np.testing.assert_allclose(info_vector["pose"][0], info_single["pose"], rtol=0, atol=1e-9)
        np.testing.assert_allclose(obs_vector[0], obs_single, rtol=1e-5, atol=1e-5)
        assert reward_vector[0] == pytest.approx(reward_single, abs=1e-9)
    np.testing.assert_allclose(np.asarray(info_jax["pose"][:2]), info_single["pose"][:2], atol=1e-3)
    assert math.cos(float(info_jax["pose"][2]) - info_single["pose"][2]) == pytest.approx(1.0, abs=1e-6)
    np.testing.assert_allclose(np.asarray(obs_jax), obs_single, rtol=2e-3, atol=2e-3)
    assert float(reward_jax) == pytest.approx(reward_single, abs=2e-3)


def test_jit_vmap_scan_rollout_with_autoreset_and_vmapped_params():
    """A batch of 8 sub-envs, each with its own wheel radius, rolled out for 150 steps of 0.5 s
    episodes (autoreset twice): finite, seeded and sensitive to the vmapped parameter."""
    env = make_jax("mobile_envs/DiffDrive-v0", trajectory="random", initial_error=(0.3, 0.5), episode_seconds=0.5,
                   observation_noise=0.01)  # fmt: skip
    base = env.default_params
    radii = jnp.linspace(0.04, 0.06, 8)
    params = base._replace(robot=replace_unchecked(base.robot, {"wheel_radius": radii}))
    robot_axes = replace_unchecked(base.robot, {"wheel_radius": 0, "half_track": None, "max_wheel_speed": None})
    axes = jax.tree_util.tree_map(lambda _: None, base)._replace(robot=robot_axes)

    def rollout(key):
        keys = jax.random.split(key, 8)
        _, state = jax.vmap(env.reset, in_axes=(0, axes))(keys, params)

        def body(state, key):
            keys = jax.random.split(key, 8)
            action = jnp.full((8, 2), 20.0)
            obs, state, reward, terminated, truncated, info = jax.vmap(env.step, in_axes=(0, 0, 0, axes))(
                keys, state, action, params
            )
            return state, (obs, reward, terminated | truncated, info["pose"])

        return jax.lax.scan(body, state, jax.random.split(key, 150))

    run = jax.jit(rollout)
    _, (obs, reward, done, _) = run(jax.random.key(0))
    _, (obs_again, *_) = run(jax.random.key(0))
    np.testing.assert_array_equal(np.asarray(obs), np.asarray(obs_again))  # seeded: bit-identical
    assert np.isfinite(np.asarray(obs)).all() and np.isfinite(np.asarray(reward)).all()
    assert int(done.sum()) == 8 * 3  # 50 steps per episode: ends at steps 50, 100, 150
    # Equal wheel speeds drive V = r φ̇: each sub-env's measured speed follows its own radius.
    speeds = np.asarray(obs[0, :, 10])
    np.testing.assert_allclose(speeds, np.asarray(radii) * 20.0, rtol=0, atol=0.05)  # noise σ = 0.01 m/s
    assert speeds[-1] > speeds[0] + 0.2


def test_float32_by_default_and_the_library_never_enables_x64():
    env = make_jax("mobile_envs/Tricycle-v0")
    obs, state = env.reset(jax.random.key(0))
    assert obs.dtype == jnp.float32 and state.robot.x.dtype == jnp.float32
    assert not jax.config.jax_enable_x64


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"dt": -0.01}, r"dt must be in \(0, 1\] s, got -0.01"),
        ({"trajectory": "square"}, r"trajectory must be one of .* got 'square'"),
        ({"wheel_radius": -0.05}, r"wheel_radius must be > 0 m, got -0.05"),
        ({"episode_second": 5}, r"unknown keyword\(s\) \['episode_second'\]"),
    ],
)
def test_keywords_are_validated_at_construction_with_the_numpy_envs_messages(kwargs, message):
    with pytest.raises(ValueError, match=message):
        make_jax("mobile_envs/DiffDrive-v0", **kwargs)
    with pytest.raises(ValueError, match=message):
        gym.make("mobile_envs/DiffDrive-v0", **kwargs)


def test_a_non_finite_action_stops_the_motors_and_is_flagged():
    env = make_jax("mobile_envs/DiffDrive-v0")
    obs, state = env.reset(jax.random.key(0))
    obs, state, _, _, _, info = jax.jit(env.step)(jax.random.key(1), state, jnp.array([jnp.nan, 1.0]))
    assert bool(info["invalid_action"]) and np.isfinite(np.asarray(obs)).all()
    assert float(obs[10]) == 0.0  # V = 0: the command was replaced by zero
    with pytest.raises(ValueError, match=r"action must have shape \(2,\)"):
        env.step(jax.random.key(2), state, jnp.zeros(3))


def _law_cases() -> list[tuple[str, str]]:
    from agents import controllers_for

    robots = {env_id: robot for robot, env_id in mobile_envs.ROBOT_ENV_IDS.items()}
    laws = ("static", "hybrid", "lyapunov")
    return [(env_id, law) for env_id in mobile_envs.ENV_IDS for law in laws if law in controllers_for(robots[env_id])]


@pytest.mark.parametrize(("env_id", "law"), _law_cases())
def test_an_analytic_law_closes_the_loop_inside_a_jitted_rollout(env_id, law):
    """Env and controller both jitted in one lax.scan (the law's ``act`` on jax.numpy, its state carried):
    the seed-circle episode's RMS position error equals the numpy rollout's to float32 accuracy."""
    from agents import make_controller
    from mobile_envs.metrics import episode_metrics
    from mobile_envs.rollout import rollout

    # The (2,1) robot under Lyapunov from the seed start (e_θ = −π/2, so ω ≈ K_θ π/2 = 70 rad/s): its driven
    # castors saturate at ±300 rad/s and swing through their unstable leading angle, and a 2e-9 m difference
    # at step 2 grows to 5 cm by step 10, in float64 too (docs/math.md). A reference started on the robot's
    # own pose has no such transient.
    trajectory = "circle" if (env_id, law) == ("mobile_envs/SteerCastor-v0", "lyapunov") else "seed-circle"
    numpy_env = gym.make(env_id, model_error=0.1, episode_seconds=5.0, trajectory=trajectory)
    controller = make_controller(law, numpy_env)
    (episode,) = rollout(numpy_env, controller, seed=0)
    expected = episode_metrics(episode)["rms_position_error"]

    env = make_jax(env_id, model_error=0.1, episode_seconds=5.0, trajectory=trajectory)
    params = env.default_params
    nominal = controller.nominal_params  # the controller's model: true × (1 + ε)

    def run(key):
        obs, state = env.reset(key, params)
        law_state = controller.initial_state(jnp, jnp.zeros(()))

        def body(carry, key):
            obs, state, law_state = carry
            *actions, law_state = controller.act(jnp, nominal, list(obs), law_state)
            obs, state, _, _, info = env.step_env(key, state, jnp.stack(actions), params)
            return (obs, state, law_state), info["position_error"]

        _, errors = jax.lax.scan(body, (obs, state, law_state), jax.random.split(key, env.task.max_steps))
        return errors

    errors = np.asarray(jax.jit(run)(jax.random.key(0)))
    distance = np.hypot(errors[:, 0], errors[:, 1])
    start = np.hypot(*episode.position_error[0])
    # The trapezoid rule over t = 0 … T, as mobile_envs.metrics scores it (sample 0 is the start).
    samples = np.concatenate([[start], distance])
    rms = np.sqrt(np.trapezoid(samples**2, dx=env.task.dt) / (env.task.max_steps * env.task.dt))
    assert rms == pytest.approx(expected, rel=2e-3, abs=1e-5)


@pytest.mark.parametrize("env_id", mobile_envs.ENV_IDS)
def test_gymnax_api_checks(env_id):
    """The checks gymnax's own tests make of its envs (it ships no checker): a subclass of its Environment;
    reset and step under jit with actions sampled from ``action_space(params)``; observations in
    ``observation_space(params)``; then its autoreset: truncation at ``max_steps_in_episode`` with
    ``final_observation``, ``discount`` 1 on truncation and 0 only on termination; vmap over keys."""
    from gymnax.environments import spaces
    from gymnax.environments.environment import Environment

    env = make_jax(env_id, episode_seconds=0.05)
    params = env.default_params
    assert isinstance(env, Environment) and env.name == env_id
    action_space, observation_space = env.action_space(params), env.observation_space(params)
    assert isinstance(action_space, spaces.Box) and isinstance(observation_space, spaces.Box)
    assert action_space.shape == (env.num_actions,) and observation_space.shape == env.task.observation_space.shape
    assert params.max_steps_in_episode == 5
    key = jax.random.key(0)
    for _ in range(2):  # two episodes, as gymnax's tests loop over episodes
        key, key_reset = jax.random.split(key)
        obs, state = env.reset(key_reset, params)
        assert bool(observation_space.contains(obs))
        for t in range(5):
            key, key_action, key_step = jax.random.split(key, 3)
            action = action_space.sample(key_action)
            assert bool(action_space.contains(action))
            obs, state, reward, terminated, truncated, info = env.step(key_step, state, action, params)
            assert bool(observation_space.contains(obs)) and bool(observation_space.contains(info["final_observation"]))
            assert np.isfinite(float(reward)) and not bool(terminated)
            assert bool(truncated) == (t == 4) and float(info["discount"]) == 1.0
        assert float(state.step) == 0.0  # autoreset after the 5th step
        np.testing.assert_array_equal(np.asarray(env.observe(key, state, None, params)), np.asarray(obs))
        assert not np.array_equal(np.asarray(obs), np.asarray(info["final_observation"]))
    # Termination: a 1 mm tolerance is lost at once; discount 0.
    lost = params.replace(max_position_error=1e-3)
    obs, state = env.reset(jax.random.key(1), lost)
    *_, terminated, truncated, info = env.step(jax.random.key(2), state, action_space.high, lost)
    assert bool(terminated) and float(info["discount"]) == 0.0
    # vmap over keys, jit of the whole step.
    keys = jax.random.split(jax.random.key(3), 4)
    obs, states = jax.vmap(env.reset, in_axes=(0, None))(keys, params)
    actions = jnp.zeros((4, env.num_actions))
    obs, *_ = jax.jit(jax.vmap(env.step, in_axes=(0, 0, 0, None)))(keys, states, actions, params)
    assert obs.shape == (4, *observation_space.shape)


def test_a_vmapped_limit_changes_the_action_space_and_the_clip():
    env = make_jax("mobile_envs/DiffDrive-v0")
    params = env.default_params.replace(robot=replace_unchecked(env.default_params.robot, {"max_wheel_speed": 10.0}))
    assert float(env.action_space(params).high[0]) == 10.0
    _, state = env.reset(jax.random.key(0), params)
    _, state, *_ = env.step_env(jax.random.key(1), state, jnp.array([50.0, 50.0]), params)
    assert float(state.speed) == pytest.approx(10.0 * 0.05, rel=1e-6) and bool(state.saturated)


def test_randomize_plant_with_action_delay_on_the_jax_env():
    """Issue 18: ``randomize_plant={"action_delay": [0, 2]}`` raised AttributeError. Every delay in {0, 1, 2}
    is drawn, and each episode's robot starts moving exactly after its delay."""
    env = make_jax("mobile_envs/DiffDrive-v0", randomize_plant={"action_delay": [0, 2]}, max_position_error=50.0)
    params = env.default_params
    keys = jax.random.split(jax.random.key(0), 64)
    _, states = jax.vmap(env.reset, in_axes=(0, None))(keys, params)
    delays = np.asarray(states.plant.delay)
    assert set(delays.tolist()) == {0.0, 1.0, 2.0}

    def moved_at(state, key):
        def body(state, key):
            _, state, *_ = env.step_env(key, state, jnp.array([20.0, 20.0]), params)
            return state, state.speed

        return jax.lax.scan(body, state, jax.random.split(key, 4))[1]

    speeds = np.asarray(jax.vmap(moved_at)(states, keys))  # (64, 4): V after each step
    first_moving = np.argmax(speeds > 0.0, axis=1)
    np.testing.assert_array_equal(first_moving, delays)  # a delay of k: the k+1-th period is the first to move
    # The ranges are parameters: a batch whose high end is 0 has no delay at all.
    none = params.replace(plant_high=params.plant_high._replace(delay=0.0))
    _, state = env.reset(jax.random.key(1), none)
    assert float(state.plant.delay) == 0.0


def test_every_randomize_plant_entry_runs_on_the_jax_env():
    spec = {"plant_scale": 0.2, "motor_time_constant": 0.05, "action_delay": 3, "wheel_slip": 0.2}
    for env_id in ("mobile_envs/Tricycle-v0", "mobile_envs/Omni-v0"):
        env = make_jax(env_id, randomize_plant=spec, trajectory="random", initial_error=(0.2, 0.2),
                       randomize_model_error=0.1, observation_noise=0.01)  # fmt: skip
        obs, state = env.reset(jax.random.key(0), env.default_params)
        action = env.action_space(env.default_params).sample(jax.random.key(1))
        obs, state, *_, info = env.step(jax.random.key(2), state, action, env.default_params)
        assert np.isfinite(np.asarray(obs)).all() and set(spec) <= set(info)


def test_five_tuple_adapter_for_libraries_of_the_old_gymnax_api():
    from mobile_envs.jax_env import FiveTupleStep

    env = FiveTupleStep(make_jax("mobile_envs/DiffDrive-v0", episode_seconds=0.02))
    _, state = env.reset(jax.random.key(0), env.default_params)
    for t in range(2):
        _, state, _, done, info = env.step(jax.random.key(t), state, jnp.zeros(2), env.default_params)
    assert bool(done) and bool(info["truncated"]) and env.num_actions == 2


@pytest.mark.parametrize("missing", ["jax", "gymnax"])
def test_a_missing_jax_extra_names_the_pip_command(monkeypatch, missing):
    import importlib
    import sys

    monkeypatch.delitem(sys.modules, "mobile_envs.jax_env", raising=False)
    for name in [m for m in sys.modules if m == missing or m.startswith(f"{missing}.")]:
        monkeypatch.setitem(sys.modules, name, None)
    monkeypatch.setitem(sys.modules, missing, None)  # makes `import <missing>` fail
    with pytest.raises(gym.error.DependencyNotInstalled, match=r'pip install "mobile-envs\[jax\]"'):
        importlib.import_module("mobile_envs.jax_env")


def test_make_jax_takes_every_keyword_gym_make_takes():
    kwargs = {
        "trajectory": "figure-eight", "dt": 0.02, "episode_seconds": 1.0, "randomize_model_error": (-0.1, 0.1),
        "observation_noise": 0.01, "initial_error": (0.1, 0.1), "max_position_error": 3.0, "integrator": "rk4",
        "previous_action": True, "reference_preview": (0.1, 0.5), "plant_scale": 0.1, "motor_time_constant": 0.02,
        "action_delay": 1, "wheel_slip": 0.05, "max_drive_speed": 200.0,
    }  # fmt: skip
    env = make_jax("mobile_envs/Tricycle-v0", **kwargs)
    numpy_env = gym.make("mobile_envs/Tricycle-v0", **kwargs)
    params = env.default_params
    obs, state = env.reset(jax.random.key(0), params)
    assert obs.shape == numpy_env.observation_space.shape and params.max_steps_in_episode == 50
    obs, *_ = env.step(jax.random.key(1), state, jnp.array([250.0, 1.0]), params)
    assert np.isfinite(np.asarray(obs)).all() and float(env.action_space(params).high[0]) == 200.0
