"""The controllers' common interface: predict, construction from envs, SB3, bad input, finiteness."""

from __future__ import annotations

import importlib.util
import warnings

import gymnasium as gym
import numpy as np
import pytest
from controller_runs import ENV_IDS
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import mobile_envs  # noqa: F401
from agents import (
    CONTROLLERS,
    PREVIEW_CONTROLLERS,
    DynamicDecoupling,
    Lyapunov,
    PurePursuit,
    Stanley,
    StaticDecoupling,  # fmt: skip
    controllers_for,
    make_controller,
)
from agents.mpc import MPC
from mobile_envs.observation import ObservationLayout
from mobile_envs.params import DiffDriveParams, TricycleParams
from mobile_envs.task import DEFAULT_PREVIEW

ROBOTS = ("diff_drive", "tricycle")
ALL_LAWS = ("static", "dynamic", "hybrid", "lyapunov", "mpc", "pure_pursuit", "stanley")
HAS_CASADI = importlib.util.find_spec("casadi") is not None  # MPC needs the mpc extra
LAWS = tuple(law for law in ALL_LAWS if law != "mpc" or HAS_CASADI)
CLASSES = {"static": StaticDecoupling, "dynamic": DynamicDecoupling, "hybrid": DynamicDecoupling,
           "lyapunov": Lyapunov, "mpc": MPC, "pure_pursuit": PurePursuit, "stanley": Stanley}
PARAMS = {"diff_drive": DiffDriveParams(), "tricycle": TricycleParams()}
SIZES = {"diff_drive": 12, "tricycle": 13}
# Every (robot, law) pair that exists: stanley is for the tricycle only.
PAIRS = [(robot, law) for robot in ROBOTS for law in LAWS if law in controllers_for(robot)]
STATELESS = ("static", "lyapunov", "pure_pursuit", "stanley")  # predict returns None as their state


def _env(robot: str, **kwargs):
    """The robot's env with the reference preview: the preview laws need it, the others read the same first entries."""
    return gym.make(ENV_IDS[robot], reference_preview=True, **kwargs)


def _direct(robot: str, law: str):
    extra = {"start": "kick"} if law == "dynamic" else {}
    layout = ObservationLayout(robot, preview_times=DEFAULT_PREVIEW) if law in PREVIEW_CONTROLLERS else None
    return CLASSES[law](robot, PARAMS[robot], 0.01, layout=layout, **extra)


def test_registry_names_and_unknown_name():
    assert sorted(CONTROLLERS) == sorted(ALL_LAWS)
    env = gym.make(ENV_IDS["diff_drive"])
    assert make_controller("dynamic", env).start == "kick"
    assert make_controller("hybrid", env).start == "hybrid"
    with pytest.raises(ValueError, match=r"controller must be one of \['dynamic', 'hybrid', 'lyapunov', 'mpc', "
                                         r"'pure_pursuit', 'stanley', 'static'\]"):  # fmt: skip
        make_controller("pid", env)


@pytest.mark.parametrize(("robot", "law"), PAIRS)
def test_predict_shapes_dtype_bounds_and_batch_rows(robot, law):
    env = _env(robot)
    controller = make_controller(law, env)
    observation, _ = env.reset(seed=0)
    action, state = controller.predict(observation)
    assert action.shape == (2,) and action.dtype == np.float32
    assert (state is None) == (law in STATELESS)  # SB3: None for a policy without state
    assert env.action_space.contains(action)
    batch = np.stack([observation, observation * 0.5, observation * 2.0])
    fresh = make_controller(law, env)
    actions, _ = fresh.predict(batch, episode_start=np.ones(3, dtype=bool))
    assert actions.shape == (3, 2) and actions.dtype == np.float32
    for row in range(3):
        # A single observation runs on Python floats, the batch on numpy: the same law, equal
        # but for the last bits of libm's and numpy's sin/cos, which float32 rounding may show.
        single, _ = make_controller(law, env).predict(batch[row])
        np.testing.assert_allclose(actions[row], single, rtol=1e-6, atol=1e-9)


@pytest.mark.parametrize("robot", ROBOTS)
def test_from_env_reads_the_nominal_parameters(robot):
    env = gym.make(ENV_IDS[robot], model_error=0.1)
    controller = make_controller("lyapunov", env)
    true = env.unwrapped.task.params
    assert controller.nominal_params.wheel_radius == pytest.approx(1.1 * true.wheel_radius)
    assert controller.dt == env.unwrapped.task.dt
    # A model error drawn at every reset: the controller follows the current nominal parameters.
    vector = gym.make_vec(ENV_IDS[robot], num_envs=4, vectorization_mode="vector_entry_point",
                          randomize_model_error=0.2)
    controller = make_controller("hybrid", vector)
    vector.reset(seed=1)
    first = controller.nominal_params.wheel_radius.copy()
    vector.reset(seed=2)
    assert first.shape == (4,)
    assert not np.allclose(controller.nominal_params.wheel_radius, first)
    np.testing.assert_array_equal(controller.nominal_params.wheel_radius, vector.unwrapped.nominal_params.wheel_radius)


@pytest.mark.parametrize(("robot", "law"), PAIRS)
def test_vector_env_of_64_matches_single_envs(robot, law):
    """Sub-envs started from different poses; rows 0, 31, 63 against single envs with those poses."""
    rng = np.random.default_rng(3)
    poses = np.column_stack([2.0 + rng.uniform(-0.3, 0.3, 64), rng.uniform(-0.3, 0.3, 64),
                             np.pi + rng.uniform(-1.0, 1.0, 64)])
    vector = gym.make_vec(ENV_IDS[robot], num_envs=64, vectorization_mode="vector_entry_point", reference_preview=True)
    controller = make_controller(law, vector)
    observation, _ = vector.reset(seed=0, options={"pose": poses})
    steps = 120
    vector_actions = np.empty((steps, 64, 2), dtype=np.float32)
    state = None
    for k in range(steps):
        vector_actions[k], state = controller.predict(observation, state, episode_start=np.full(64, k == 0))
        observation, *_ = vector.step(vector_actions[k])
    for row in (0, 31, 63):
        env = _env(robot)
        single = make_controller(law, env)
        observation, _ = env.reset(seed=row, options={"pose": poses[row]})
        state = None
        for k in range(steps):
            action, state = single.predict(observation, state)
            np.testing.assert_allclose(action, vector_actions[k, row], rtol=1e-9, atol=1e-9)
            observation, *_ = env.step(action)


@pytest.mark.parametrize(("robot", "law"), [(robot, law) for robot, law in PAIRS if law not in STATELESS])
@pytest.mark.parametrize("batch", [False, True])
def test_one_controller_drives_two_envs_stepped_alternately_as_two_controllers_do(robot, law, batch):
    """SB3's contract: the state is predict's, not the object's. Two envs from different starts, stepped
    alternately with one controller, get exactly the actions of one controller each (single envs: the float
    path; ``batch``: vector envs of 2, the numpy path, with an episode_start on one row half-way)."""
    steps = 40
    starts = [(2.0, 0.0, np.pi), (2.2, -0.1, np.pi - 0.4)]

    def make(k: int):
        if not batch:
            env = _env(robot)
            return env, env.reset(seed=k, options={"pose": starts[k]})[0]
        env = gym.make_vec(ENV_IDS[robot], num_envs=2, vectorization_mode="vector_entry_point", reference_preview=True)
        return env, env.reset(seed=k, options={"pose": np.array([starts[k], starts[1 - k]])})[0]

    def flags(t: int):
        if not batch:
            return None
        return np.array([t == 0, t in (0, steps // 2)])

    shared = make_controller(law, _env(robot))
    envs = [make(0), make(1)]
    observations = [observation for _, observation in envs]
    states, actions = [None, None], [[], []]
    for t in range(steps):
        for k, (env, _) in enumerate(envs):
            action, states[k] = shared.predict(observations[k], states[k], episode_start=flags(t))
            actions[k].append(action)
            observations[k], *_ = env.step(action)
    for k in range(2):
        own = make_controller(law, _env(robot))
        env, observation = make(k)
        state = None
        for t in range(steps):
            action, state = own.predict(observation, state, episode_start=flags(t))
            np.testing.assert_array_equal(action, actions[k][t])
            observation, *_ = env.step(action)
    assert np.ptp(np.array(actions[0]), axis=0).max() > 0.1  # the laws did act


@pytest.mark.parametrize("law", ["dynamic", "hybrid"])
def test_state_none_and_episode_start_give_the_first_action_again(law):
    env = _env("tricycle")
    controller = make_controller(law, env)
    observation, _ = env.reset(seed=0)
    state = None
    for _ in range(60):  # past the kick and the hybrid's switch: the dynamic law, its integrator running
        action, state = controller.predict(observation, state)
        observation, *_ = env.step(action)
    assert bool(state.dynamic) and state.steps == 60.0
    fresh, _ = controller.predict(observation)  # state=None: a new episode starts here
    carried_on, _ = controller.predict(observation, state)
    assert not np.array_equal(carried_on, fresh)
    np.testing.assert_array_equal(controller.predict(observation, state, episode_start=np.array([True]))[0], fresh)


def test_a_state_of_other_rows_is_refused():
    controller = make_controller("hybrid", gym.make(ENV_IDS["diff_drive"]))
    size = SIZES["diff_drive"]
    _, state = controller.predict(np.zeros((3, size)))
    with pytest.raises(ValueError, match=r"state must be the state predict returned for the same 2 row\(s\)"):
        controller.predict(np.zeros((2, size)), state)
    _, one = controller.predict(np.zeros(size))  # one row of floats: a (1, k) batch may carry it on
    _, carried = controller.predict(np.zeros((1, size)), one)
    assert carried.steps.tolist() == [2.0]


@pytest.mark.parametrize("law", [law for law in ("hybrid", "mpc", "pure_pursuit", "stanley") if law in LAWS])
def test_evaluate_policy_resets_the_internal_state_between_episodes(law):
    """SB3's evaluate_policy passes episode_start: both episodes from the same start are equal."""
    from stable_baselines3.common.evaluation import evaluate_policy

    env = _env("tricycle", episode_seconds=1.0)
    controller = make_controller(law, env)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        rewards, lengths = evaluate_policy(controller, env, n_eval_episodes=2, return_episode_rewards=True)
    assert lengths == [100, 100]
    assert rewards[0] == pytest.approx(rewards[1], rel=1e-12)
    # The same return as our own loop.
    own = make_controller(law, env)
    observation, _ = env.reset()
    total, state = 0.0, None
    for _ in range(100):
        action, state = own.predict(observation, state)
        observation, reward, *_ = env.step(action)
        total += reward
    assert rewards[0] == pytest.approx(total, rel=1e-6)


@pytest.mark.parametrize(
    ("law", "gains", "message"),
    [
        ("static", {"d": 0.0}, "d .* must be > 0"),
        ("static", {"d": -0.1}, "d .* must be > 0"),
        ("static", {"kp": 0.0}, "kp must be > 0"),
        ("hybrid", {"kd": -1.0}, "kd must be > 0"),
        ("hybrid", {"d": 0.0}, "d .* must be > 0"),
        ("hybrid", {"start": "ramp"}, r"start must be one of \['hybrid', 'kick'\]"),
        ("hybrid", {"switch_fraction": 0.0}, "switch_fraction must be in"),
        ("hybrid", {"min_speed": 0.0}, "min_speed must be > 0"),
        ("lyapunov", {"ky": -11.3}, "ky must be > 0"),
        ("lyapunov", {"ktheta": float("nan")}, "ktheta must be a finite number"),
        ("lyapunov", {"steering_gain": 250.0}, r"steering_gain \* dt must be in \(0, 1\]"),
    ],
)
def test_bad_gains_raise_value_errors_that_say_what_to_change(law, gains, message):
    env = gym.make(ENV_IDS["tricycle"])
    with pytest.raises(ValueError, match=message):
        make_controller(law, env, **gains)


def test_unknown_gain_keyword_is_refused():
    gains = r"\['kp', 'd', 'steering_target', 'steering_gain'\]"
    with pytest.raises(ValueError, match=r"StaticDecoupling has no gain\(s\) \['k_p'\]; its gains are " + gains):
        make_controller("static", gym.make(ENV_IDS["diff_drive"]), k_p=3.0)


def test_envs_it_cannot_drive():
    with pytest.raises(ValueError, match="needs a mobile_envs env"):
        make_controller("lyapunov", gym.make("CartPole-v1"))
    rescaled = gym.wrappers.RescaleAction(gym.make(ENV_IDS["diff_drive"]), np.float32(-1.0), np.float32(1.0))
    with pytest.raises(ValueError, match="remove the action wrapper"):
        make_controller("static", rescaled)
    with pytest.raises(ValueError, match="nominal_params must be a TricycleParams"):
        Lyapunov("tricycle", DiffDriveParams(), 0.01)
    with pytest.raises(ValueError, match="robot must be one of"):
        Lyapunov("unicycle", DiffDriveParams(), 0.01)


@pytest.mark.parametrize("robot", ROBOTS)
def test_wrong_observations(robot):
    controller = _direct(robot, "lyapunov")
    size = SIZES[robot]
    for shape in [(size + 1,), (3, size - 1), (2, 3, size), ()]:
        with pytest.raises(ValueError, match=rf"observation must have shape \({size},\) or \(N, {size}\)"):
            controller.predict(np.zeros(shape, dtype=np.float32))
    with pytest.raises(ValueError, match="observation must be finite"):
        controller.predict(np.full(size, np.nan))
    # A batch of 2 with 2 flags is fine; 3 flags for it are refused, on a first call or later.
    actions, _ = controller.predict(np.zeros((2, size)), episode_start=np.ones(2, dtype=bool))
    assert actions.shape == (2, 2)
    with pytest.raises(ValueError, match=r"episode_start must have shape \(2,\), got \(3,\)"):
        controller.predict(np.zeros((2, size)), episode_start=np.ones(3, dtype=bool))
    with pytest.raises(ValueError, match=r"episode_start must have shape \(1,\), got \(2,\)"):
        _direct(robot, "hybrid").predict(np.zeros(size), episode_start=np.ones(2, dtype=bool))


def _observations(size: int):
    finite = st.floats(allow_nan=False, allow_infinity=False, width=32)
    rows = st.integers(min_value=1, max_value=4)
    batch = rows.flatmap(lambda n: arrays(np.float32, (n, size), elements=finite))
    return st.one_of(arrays(np.float32, (size,), elements=finite), batch)


@pytest.mark.parametrize(("robot", "law"), PAIRS)
@settings(max_examples=60, deadline=None)
@given(data=st.data())
def test_no_finite_observation_gives_a_non_finite_or_out_of_range_action(robot, law, data):
    controller = _direct(robot, law)
    high = controller.action_high
    state, shape = None, None
    for _ in range(3):  # a few calls, so the dynamic law's integrator and phases run
        observation = data.draw(_observations(len(controller.layout)))
        state = state if observation.shape == shape else None  # a state belongs to its rows
        action, state = controller.predict(observation, state)
        shape = observation.shape
        assert action.shape == (*observation.shape[:-1], 2)
        assert np.all(np.isfinite(action))
        assert np.all(np.abs(action) <= high.astype(np.float32))


def test_mid_period_steering_angle_follows_the_plant_onto_the_stop():
    """Issue 9, item 15. The tricycle's IKM divides by cos β̄, β̄ = β + ½ dt β̇_delivered, with
    β̇_delivered the plant's rate (``steering_rate_to_stop``): a command that would pass the
    stop is reduced to the rate that lands on it. From β = 1.2 rad the static law asks for
    β̇ = 40 rad/s (the rate limit; 44 unclipped); the plant delivers (1.4 − 1.2)/dt = 20 rad/s,
    so β̄ = 1.3 rad and the plant's speed r φ̇3 cos β(t), averaged over the period
    (mean cos β = (sin 1.4 − sin 1.2)/0.2), is V cos-mean / cos 1.3 = 0.9983 V. Clipping
    β + ½ dt β̇ = 1.4 to the stop instead gave cos-mean / cos 1.4 = 1.571 V, 57 % too fast.
    """
    params = TricycleParams()
    dt, beta, limit = 0.01, 1.2, params.max_steering_angle
    controller = StaticDecoupling("tricycle", params, dt)
    layout = controller.layout
    fields = {name: np.zeros(1) for name in layout.names}
    fields.update(heading_error_cos=np.ones(1), steering_angle=np.full(1, beta),
                  reference_velocity_x=np.full(1, -3.9), reference_velocity_y=np.full(1, 4.2))
    observation = layout.pack(**fields)[0]
    # The law (docs/math.md): w = ḣ^d + K_p (h^d − P'), P' − O_m = (L + d cos β, d sin β), V = cos β (w·n).
    kp, d, wheelbase = controller.kp, controller.d, params.wheelbase
    wx = observation[4] - kp * (wheelbase + d * np.cos(beta))
    wy = observation[5] - kp * d * np.sin(beta)
    speed = np.cos(beta) * (np.cos(beta) * wx + np.sin(beta) * wy)
    action, _ = controller.predict(observation)
    assert action[1] == pytest.approx(params.max_steering_rate)  # past the stop: beta + dt·40 = 1.6
    assert action[0] == pytest.approx(speed / (params.wheel_radius * np.cos(0.5 * (beta + limit))), rel=1e-6)
    # The plant: one period from β = 1.2 (true parameters = nominal); V from the distance covered.
    env = gym.make(ENV_IDS["tricycle"])
    env.reset(seed=0, options={"pose": (0.0, 0.0, 0.0), "steering_angle": beta})
    _, _, _, _, info = env.step(action)
    assert info["steering_angle"] == pytest.approx(limit, abs=1e-12)
    covered = np.linalg.norm(info["pose"][:2]) / dt  # the chord; the arc is 5e-5 longer
    mean_cos = (np.sin(limit) - np.sin(beta)) / (limit - beta)
    assert covered == pytest.approx(speed * mean_cos / np.cos(0.5 * (beta + limit)), rel=1e-4)
    assert covered == pytest.approx(speed, rel=0.003)


def test_why_not_names_a_reason_exactly_for_the_laws_a_robot_does_not_get():
    from agents import CONTROLLERS, controllers_for, why_not
    from mobile_envs.registry import ROBOT_TYPES

    for robot in ROBOT_TYPES:
        laws = controllers_for(robot)
        for name in CONTROLLERS:
            reason = why_not(name, robot)
            assert (reason is None) == (name in laws), (robot, name, reason)
            assert reason is None or len(reason) > 10
