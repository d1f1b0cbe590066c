"""The laws on robots built from a wheel table (agents.table, static decoupling, Lyapunov): known answers."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import mobile_envs  # noqa: F401  (registers the envs)
from agents import (
    CONTROLLERS,
    TABLE_CONTROLLERS,
    Lyapunov,
    StaticDecoupling,
    controllers_for,
    make_controller,
    tuned_gains,
)
from agents.lyapunov import lyapunov_applies
from agents.static_decoupling import static_determinant
from agents.table import TableGeometry, drive_commands, icr_steering_angle
from mobile_envs.backend import scalar
from mobile_envs.kinematics import tricycle_ikm
from mobile_envs.params import TricycleParams
from mobile_envs.wheeled import WheeledParams, WheeledRobot
from mobile_envs.wheels import CANONICAL_TABLES, Wheel, WheelTable, kernel_columns, wheel_rate_row

TABLE_ENVS = {
    "omni": ("mobile_envs/Omni-v0", {}),
    "steer_castor": ("mobile_envs/SteerCastor-v0", {}),
    "double_steer": ("mobile_envs/DoubleSteer-v0", {}),
    "wheeled_2_0": ("mobile_envs/Wheeled-v0", {"wheel_table": WheelTable.type_2_0()}),
    "wheeled_1_1": ("mobile_envs/Wheeled-v0", {}),
}
DT = 0.01


def _env(key: str, **kwargs):
    env_id, base = TABLE_ENVS[key]
    return gym.make(env_id, **base, **kwargs)


def _random_observations(names: tuple[str, ...], rows: int, seed: int = 0) -> np.ndarray:
    """Plausible observations (N, k): errors ±0.5 m, velocities ±1.5 m/s, any e_θ, angles within ±1.35 rad."""
    rng = np.random.default_rng(seed)
    obs = rng.uniform(-1.5, 1.5, size=(rows, len(names)))
    heading = rng.uniform(-math.pi, math.pi, size=rows)
    for k, name in enumerate(names):
        if name.startswith("position_error"):
            obs[:, k] *= 1.0 / 3.0
        if "angle" in name:
            obs[:, k] *= 0.9
    obs[:, names.index("heading_error_sin")] = np.sin(heading)
    obs[:, names.index("heading_error_cos")] = np.cos(heading)
    return obs


def _act(controller, obs: np.ndarray) -> np.ndarray:
    """float64 actions (N, m) through ``act`` on numpy (``predict`` rounds to float32)."""
    *actions, _ = controller.act(np, controller.nominal_params, list(obs.T), controller.initial_state(np, 0.0))
    return np.stack(np.broadcast_arrays(*actions), axis=-1)


# -- the generic IKM ------------------------------------------------------------------------------


def test_ikm_on_the_two_zero_table_is_the_differential_drive():
    """φ̇1,2 = (V ± L ω) / r for the (2,0) table (r = 0.05 m, L = 0.2 m)."""
    table = WheelTable.type_2_0()
    geometry, params = TableGeometry(WheeledRobot(table)), WheeledParams(table)
    speed, yaw_rate = np.array([0.7, -1.2, 0.0]), np.array([0.5, 2.0, -3.0])
    angles = [wheel.beta for wheel in table.wheels]
    nominal = geometry.nominal(params)
    right, left = drive_commands(np, geometry, nominal, (speed, 0.0 * speed, yaw_rate), (), angles, DT)
    np.testing.assert_allclose(right, (speed + 0.2 * yaw_rate) / 0.05, rtol=0, atol=1e-12)
    np.testing.assert_allclose(left, (speed - 0.2 * yaw_rate) / 0.05, rtol=0, atol=1e-12)


def test_ikm_on_table_2_1_is_the_tricycle_at_the_mid_period_angle():
    """ᵐẋ = V held: φ̇3 = V / (r cos β̄), β̄ = β + ½ dt β̇_delivered (also where the stop cuts β̇)."""
    table = WheelTable.type_1_1()
    geometry, params = TableGeometry(WheeledRobot(table)), WheeledParams(table)
    beta = np.array([0.0, 0.6, -1.2, 1.39])
    rate = np.array([30.0, -50.0, 10.0, 40.0])  # -50 is limited to -40; at 1.39 the stop cuts 40 to 1
    speed = np.array([1.0, 0.8, -0.5, 1.3])
    angles = [0.0, 0.0, beta]
    twist = (speed, 0.0 * speed, speed * np.tan(beta) / 0.4)  # Σ(β) u_m with ᵐẋ = V
    drive, steering = drive_commands(np, geometry, geometry.nominal(params), twist, (rate,), angles, DT)
    delivered = np.minimum(np.clip(rate, -40, 40), (1.4 - beta) / DT)
    expected = tricycle_ikm(np, speed, beta + 0.5 * DT * delivered, TricycleParams())
    np.testing.assert_allclose(drive, expected, rtol=1e-12)
    np.testing.assert_array_equal(steering, rate)


@pytest.mark.parametrize("robot_type", sorted(CANONICAL_TABLES))
def test_icr_steering_realises_the_unicycle_twist(robot_type):
    """With every steerable wheel at its ICR angle, the plant's twist of the IKM's rates is (V, 0, ω)."""
    table = CANONICAL_TABLES[robot_type]()
    assert lyapunov_applies(table)
    robot, params = WheeledRobot(table), WheeledParams(table)
    for speed, yaw_rate in ((1.0, 0.5), (-0.8, 0.3), (0.6, -1.0)):
        steering = [icr_steering_angle(scalar, table.wheels[i], speed, yaw_rate, 1.0, 0.05) for i in table.steerable]
        # Driven castors at their steady angle for that twist: the arm points against the contact
        # point's velocity (a fixed point, as the contact point moves with the angle).
        castors = []
        for i in robot.state_castors:
            wheel = table.wheels[i]
            beta = wheel.beta
            for _ in range(200):
                x = wheel.ell * math.cos(wheel.alpha) + wheel.d * math.cos(wheel.alpha + beta)
                y = wheel.ell * math.sin(wheel.alpha) + wheel.d * math.sin(wheel.alpha + beta)
                beta = math.atan2(-yaw_rate * x, -(speed - yaw_rate * y)) - wheel.alpha
            castors.append(beta)
        angles = robot.wheel_angles(robot.State(0.0, 0.0, 0.0, *steering, *castors))
        geometry = TableGeometry(robot)
        rates = drive_commands(scalar, geometry, geometry.nominal(params), (speed, 0.0, yaw_rate),
                               (0.0,) * len(steering), angles, DT)  # fmt: skip
        state = robot.State(0.0, 0.0, 0.0, *[angles[i] for i in (*table.steerable, *robot.state_castors)])
        twist = robot.twist_of(scalar, state, tuple(rates), params)
        np.testing.assert_allclose(twist, (speed, 0.0, yaw_rate), rtol=0, atol=1e-12)


def test_icr_angles_of_the_double_steer_robot():
    """(1,2), wheels at ±L/2: tan β_front = ω L / (2V), tan β_rear = −ω L / (2V) (ICR at (0, V/ω))."""
    table = WheelTable.type_1_2()
    front, rear = (table.wheels[i] for i in table.steerable)
    assert icr_steering_angle(scalar, front, 1.0, 0.5, 1.0, 0.05) == pytest.approx(math.atan(0.1), abs=1e-15)
    assert icr_steering_angle(scalar, rear, 1.0, 0.5, 1.0, 0.05) == pytest.approx(-math.atan(0.1), abs=1e-15)
    assert icr_steering_angle(scalar, front, 0.0, 0.5, 1.0, 0.05) == 0.0  # standstill: straight


# -- known answers: the (2,0) and (1,1) equations of docs/math.md -------------------------------------


KNOWN_ANSWER_ENVS = {  # env, (r, L) of the nominal model from its parameters [m]
    "diff_drive": ("mobile_envs/DiffDrive-v0", {}, lambda p: (p.wheel_radius, p.half_track)),
    "tricycle": ("mobile_envs/Tricycle-v0", {}, lambda p: (p.wheel_radius, p.wheelbase)),
    "wheeled_2_0": ("mobile_envs/Wheeled-v0", {"wheel_table": WheelTable.type_2_0()},
                    lambda p: (0.05 * p.scale, 0.2 * p.scale)),
    "wheeled_1_1": ("mobile_envs/Wheeled-v0", {}, lambda p: (0.1 * p.scale, 0.4 * p.scale)),
}  # fmt: skip


def _math_md_actions(law: str, controller, obs: np.ndarray, radius: float, length: float) -> np.ndarray:
    """The actions (N, 2) of docs/math.md's laws and IKMs, written out here from the equations.

    (2,0) static: w = ḣ^d + K_p (h^d − P'), V = w·e_θ, ω = w·e_⊥ / d; Lyapunov: V = V^d cos e_θ + K_x e_x,
    ω = ω^d + K_y V^d sinc(e_θ) e_y + K_θ e_θ; IKM φ̇1,2 = (V ± L ω)/r. (1,1) static: V = cos β (w·n),
    β̇ = (w·n_⊥)/d − sin β (w·n)/L; Lyapunov: β_des = atan(L ω V / max(V², v_min²)), β̇ = k_β (β_des − β)
    (clipped to the stops and the rate limit); IKM φ̇3 = V / (r cos β̄), β̄ = β + ½ dt β̇_delivered."""
    f = {name: obs[:, k] for k, name in enumerate(controller.layout.names)}
    params = controller.nominal_params
    heading = np.arctan2(f["heading_error_sin"], f["heading_error_cos"])
    bicycle = "steering_angle" in f
    if bicycle:
        stop, rate_limit = params.max_steering_angle, params.max_steering_rate
        beta = np.clip(f["steering_angle"], -stop, stop)
    if law == "static":
        kp, d = controller.kp, controller.d
        if not bicycle:
            wx = f["reference_velocity_x"] + kp * (f["position_error_x"] - d)
            wy = f["reference_velocity_y"] + kp * f["position_error_y"]
            speed, second = wx, wy / d
        else:
            wx = f["reference_velocity_x"] + kp * (f["position_error_x"] - length - d * np.cos(beta))
            wy = f["reference_velocity_y"] + kp * (f["position_error_y"] - d * np.sin(beta))
            along, across = np.cos(beta) * wx + np.sin(beta) * wy, np.cos(beta) * wy - np.sin(beta) * wx
            speed, second = np.cos(beta) * along, across / d - np.sin(beta) * along / length
    else:
        speed = f["reference_speed"] * np.cos(heading) + controller.kx * f["position_error_x"]
        sinc = np.sinc(heading / np.pi)
        second = (f["reference_yaw_rate"] + controller.ky * f["reference_speed"] * sinc * f["position_error_y"]
                  + controller.ktheta * heading)  # fmt: skip
        if bicycle:
            desired = np.arctan(length * second * speed / np.maximum(speed**2, controller.min_speed**2))
            second = controller.steering_gain * (np.clip(desired, -stop, stop) - beta)
    if not bicycle:
        actions = np.stack([(speed + length * second) / radius, (speed - length * second) / radius], axis=-1)
    else:
        rate = np.clip(second, -rate_limit, rate_limit)
        delivered = np.clip(rate, (-stop - beta) / DT, (stop - beta) / DT)  # lands on a stop, never past it
        actions = np.stack([speed / (radius * np.cos(beta + 0.5 * DT * delivered)), second], axis=-1)
    return np.clip(actions, controller.action_low, controller.action_high)


@pytest.mark.parametrize("key", sorted(KNOWN_ANSWER_ENVS))
@pytest.mark.parametrize("law", ["static", "lyapunov"])
@pytest.mark.parametrize("model_error", [0.0, 0.1])
def test_laws_on_the_two_zero_and_one_one_tables_are_the_equations_of_math_md(key, law, model_error):
    """Random observations and a closed-loop run's -> docs/math.md's actions to 1e-9 rad/s (nominal model with ε)."""
    env_id, kwargs, sizes = KNOWN_ANSWER_ENVS[key]
    env = gym.make(env_id, model_error=model_error, **kwargs)
    controller = make_controller(law, env)
    radius, length = sizes(controller.nominal_params)
    obs = _random_observations(controller.layout.names, 500)
    observation, _ = env.reset(seed=0)
    run, state = [], None
    for _ in range(300):
        run.append(observation)
        action, state = controller.predict(observation, state)
        observation, *_ = env.step(action)
    obs = np.concatenate([obs, np.asarray(run, dtype=np.float64)])
    expected = _math_md_actions(law, controller, obs, radius, length)
    assert np.ptp(expected, axis=0).min() > 1.0  # the data exercise both actuators
    np.testing.assert_allclose(_act(controller, obs), expected, rtol=1e-12, atol=1e-9)
    # The float path of predict too (float32 actions).
    np.testing.assert_allclose(controller.predict(obs[0])[0], expected[0], rtol=1e-6)


def test_static_determinants():
    """det K: d on the (2,0) table, d cos β on the (2,1) (P on the body), ±d L on Table 2.1 (Σ₃), never 0 there."""
    d = 0.15
    table = WheelTable.type_2_0()
    assert abs(static_determinant(table, "body", d, [w.beta for w in table.wheels])) == pytest.approx(d, rel=1e-12)
    table = WheelTable.type_2_1()
    for beta in (0.0, 0.7, -1.3):
        angles = [beta, *[w.beta for w in table.wheels[1:]]]
        assert abs(static_determinant(table, "body", d, angles)) == pytest.approx(d * math.cos(beta), rel=1e-12)
    table = WheelTable.type_1_1()
    for beta in (0.0, 0.9, -1.4):
        assert abs(static_determinant(table, "wheel", d, [0.0, 0.0, beta])) == pytest.approx(d * 0.4, rel=1e-12)
    # In general det K = d r (E₁ Σ): zero only where the carrying wheel would not roll.
    table = WheelTable.type_1_2()
    for front, rear in ((0.3, -0.5), (1.2, 0.4), (-1.4, 1.4)):
        angles = [front, rear, table.wheels[2].beta]
        (column,) = kernel_columns(scalar, table, angles)
        rolling = sum(a * b for a, b in zip(wheel_rate_row(scalar, table.wheels[0], front), column, strict=True))
        assert static_determinant(table, "wheel", d, angles) == pytest.approx(d * 0.1 * rolling, rel=1e-12)


# -- closed loop on the new envs ----------------------------------------------------------------------


# The table robots' wheel-speed bound before issue 18's 3 m/s rim speed: the linear analyses below need the
# start unsaturated.
FAST = {"max_wheel_speed": 300.0}


def _run(key: str, law: str, steps: int = 2000, **env_kwargs):
    env = _env(key, **env_kwargs)
    controller = make_controller(law, env)
    observation, info = env.reset(seed=0)
    names = env.unwrapped.observation_names
    point_errors, heading_errors, actions = [], [], []
    state = None
    for _ in range(steps):
        action, state = controller.predict(observation, state)
        observation, _, terminated, _truncated, info = env.step(action)
        assert not terminated
        actions.append(action)
        if law == "static":
            carried = controller.plan == "wheel"
            beta = info[next(k for k in info if k.startswith("steering_angle"))] if carried else None
            point = controller.controlled_point(np.atleast_2d(info["pose"]), beta)[0]
        else:
            point = info["pose"][:2]
        point_errors.append(np.linalg.norm(info["reference_pose"][:2] - point))
        heading_errors.append(info["heading_error"])
    return np.asarray(point_errors), np.asarray(heading_errors), np.asarray(actions), names, controller


@pytest.mark.parametrize("key", sorted(TABLE_ENVS))
def test_static_law_tracks_the_seed_circle(key):
    """P's error over the last second of 20 s is below 1e-6 m.

    The 0.13–0.52 m start error decays as (1 − K_p dt)^k: below 1e-40 m after 20 s. The hold adds
    nothing in the steady state: P on the circle, the body turning at ω^d and the steering still,
    the twist is constant and the robot's arc over a period is the reference's arc. What is left
    is the float32 rounding of the observation and of the action, relative 6e-8 of the 2 m circle
    (1.2e-7 m), and the plant integrator's error (RK4, Table 2.1: measured 2.5e-8 m).
    """
    errors, heading, actions, _, _ = _run(key, "static")
    bound = 1e-6
    assert errors[0] > 1e5 * bound  # it had something to correct
    assert np.max(errors[-100:]) < bound
    assert np.all(np.isfinite(actions))
    if key == "omni":  # the heading is the third output: e_θ → 0 too
        assert np.max(np.abs(heading[-100:])) < bound


def test_omni_heading_error_contracts_by_one_minus_kp_dt():
    """(3,0): θ̇ = ω^d + K_p e_θ held over the period and integrated exactly: e_{k+1} = (1 − K_p dt) e_k.

    Exact up to the float32 observation and action (relative 1e-7); a second-order effect of the
    hold would show at O(K_p dt)² = 1e-2."""
    _, heading, _, _, controller = _run("omni", "static", steps=60, **FAST)
    ratios = heading[1:] / heading[:-1]
    np.testing.assert_allclose(ratios, 1.0 - controller.kp * DT, rtol=0, atol=1e-6)  # float32 observations


# With the (2,1) robot's castors integrated to their own accuracy (dopri5), the report's Lyapunov gains at
# 300 rad/s lose the seed circle in 0.32 s (the castor commands saturate and fight; every converged integrator
# agrees, docs/math.md "Episode-level sensitivity"); it tracked only under the former coarse RK4 (n = 12).
CASTOR_LOST = pytest.mark.xfail(
    strict=True,
    reason="the converged (2,1) model: the report's Lyapunov gains lose the seed circle at 300 rad/s "
    "(docs/math.md, Driven castors)",
)


@pytest.mark.parametrize("key", [pytest.param(k, marks=CASTOR_LOST) if k == "steer_castor" else k
                                 for k in sorted(TABLE_ENVS)])  # fmt: skip
def test_lyapunov_law_tracks_the_seed_circle(key):
    """O_m's error decays at the slowest pole of the linearised error dynamics, the unicycle's.

    Every robot here realises the unicycle twist, so the errors obey the unicycle's error model;
    linearised at e = 0 on the reference (V^d, ω^d) = (1 m/s, 0.5 rad/s),
    ė = A e with A = [−K_x, ω^d, 0; −ω^d, 0, V^d; 0, −K_y V^d, −K_θ], eigenvalues −44.5, −5.35 and
    λ = −0.303 1/s. From 10 s to 20 s only λ's mode is left: |e(20)| / |e(10)| = e^{10 λ} = 0.0483
    (to 1 %: the steering's one-period lag and the hold shift it by 0.1 %), for e and e_θ alike.
    """
    errors, heading, actions, _, controller = _run(key, "lyapunov", **FAST)
    a = np.array([[-controller.kx, 0.5, 0.0], [-0.5, 0.0, 1.0], [0.0, -controller.ky, -controller.ktheta]])
    slowest = np.max(np.linalg.eigvals(a).real)
    assert slowest == pytest.approx(-0.303, abs=1e-3)
    assert errors[-1] / errors[999] == pytest.approx(math.exp(10.0 * slowest), rel=0.01)
    assert heading[-1] / heading[999] == pytest.approx(math.exp(10.0 * slowest), rel=0.01)
    # The last second within the slow mode's decay from 10 s (one second of margin): no other mode is left.
    assert np.max(errors[-100:]) < errors[999] * math.exp(9.0 * slowest)
    assert np.all(np.isfinite(actions))


# -- the controller interface on the table robots -------------------------------------------------------


@pytest.mark.parametrize("key", sorted(TABLE_ENVS))
@pytest.mark.parametrize("law", TABLE_CONTROLLERS)
def test_predict_shapes_bounds_and_finite_actions(key, law):
    env = _env(key)
    controller = make_controller(law, env)
    m = env.action_space.shape[0]
    assert controller.action_high.shape == (m,)
    observation, _ = env.reset(seed=1)
    action, state = controller.predict(observation)
    assert action.shape == (m,) and action.dtype == np.float32 and state is None
    batch = _random_observations(controller.layout.names, 64, seed=2)
    batch[:8] *= 1e12  # far outside any physical value: saturated, still finite
    actions, _ = controller.predict(batch)
    assert actions.shape == (64, m)
    assert np.all(np.isfinite(actions))
    assert np.all(actions <= env.action_space.high) and np.all(actions >= env.action_space.low)
    # One row of the batch through the float path gives the same action.
    np.testing.assert_allclose(controller.predict(batch[10])[0], actions[10], rtol=1e-6, atol=1e-5)
    with pytest.raises(ValueError, match="observation must have shape"):
        controller.predict(np.zeros(len(controller.layout.names) + 1))


def test_vector_env_with_randomized_model_error():
    """Nominal scale an array (N,): the batch path follows it row by row."""
    env = gym.make_vec("mobile_envs/DoubleSteer-v0", num_envs=3, vectorization_mode="vector_entry_point",
                       model_error=0.1)
    controller = make_controller("static", env)
    observation, _ = env.reset(seed=0)
    action, _ = controller.predict(observation)
    assert action.shape == (3, 4) and np.all(np.isfinite(action))


def test_registry():
    for robot in ("omni", "diff_drive", "steer_castor", "tricycle", "double_steer"):  # every law on every type
        assert controllers_for(robot) == tuple(CONTROLLERS)
    # Decided from the table, not the name: Wheeled-v0 with Table 2.1 and with the (2,0) table get them all too.
    assert controllers_for(gym.make("mobile_envs/Wheeled-v0").unwrapped.task.robot) == tuple(CONTROLLERS)
    assert controllers_for(_env("wheeled_2_0").unwrapped.task.robot) == tuple(CONTROLLERS)
    with pytest.raises(ValueError, match="robot must be one of"):
        controllers_for("hovercraft")
    # A table whose O_m cannot make the unicycle twist (it moves sideways only): the twist laws refuse it, by name.
    sideways = gym.make("mobile_envs/Wheeled-v0", wheel_table=_sideways_table(), reference_preview=True)
    refused = [name for name in CONTROLLERS if name not in controllers_for(sideways.unwrapped.task.robot)]
    assert {"lyapunov", "hybrid", "pure_pursuit", "stanley"} <= set(refused), refused
    for name in refused:
        with pytest.raises(ValueError, match=rf"the {name!r} law does not drive the wheeled robot"):
            make_controller(name, sideways)
    with pytest.raises(ValueError, match="O_m cannot move with the unicycle twist"):
        CONTROLLERS["hybrid"](sideways)
    # The shipped tuned gains of a named table robot; the report's for Wheeled-v0's table, which has none.
    tuned = make_controller("static", _env("steer_castor"), gains="tuned")
    assert (tuned.kp, tuned.d) == tuple(tuned_gains("steer_castor", "static")[key] for key in ("kp", "d"))
    assert (tuned.kp, tuned.d) != (10.0, 0.15)
    user = make_controller("static", gym.make("mobile_envs/Wheeled-v0"), gains="tuned")
    assert (user.kp, user.d) == (5.0, 0.15)
    assert make_controller("static", _env("double_steer")).kp == 5.0


def _sideways_table() -> WheelTable:
    """Two driven fixed wheels on the x_m axis rolling along y_m: (2,0), moves sideways and turns."""
    return WheelTable(
        (
            Wheel("fixed", 0.2, 0.0, 0.05, gamma=math.pi / 2, driven=True, name="front"),
            Wheel("fixed", 0.2, math.pi, 0.05, gamma=-math.pi / 2, driven=True, name="rear"),
        ),
        name="sideways",
    )


def test_laws_refuse_tables_where_they_do_not_apply():
    env = gym.make("mobile_envs/Wheeled-v0", wheel_table=_sideways_table())
    with pytest.raises(ValueError, match=r"wheel 0 \('front'\) of wheel table 'sideways' is not on the y_m axis"):
        Lyapunov.from_env(env)
    # P = O_m + d e_θ lies on the wheels' axle: it can only move along y_m.
    with pytest.raises(ValueError, match="static decoupling of wheel table 'sideways' is singular"):
        StaticDecoupling.from_env(env)
    with pytest.raises(ValueError, match="steering_target must be within the stops"):
        StaticDecoupling.from_env(_env("steer_castor"), steering_target=2.0)
    with pytest.raises(ValueError, match="has no gain"):
        StaticDecoupling.from_env(_env("omni"), kx=1.0)
    robot = _env("omni").unwrapped.task.robot
    with pytest.raises(ValueError, match="nominal_params must be a WheeledParams for the omni robot"):
        StaticDecoupling(robot, TricycleParams(), DT)
    with pytest.raises(ValueError, match=r"nominal_params\.table is"):
        StaticDecoupling(robot, WheeledParams(WheelTable.type_2_0()), DT)
    with pytest.raises(ValueError, match=r"action bounds must be 3 \(low, high\) pairs"):
        StaticDecoupling(robot, WheeledParams(robot.table), DT, action_high=np.ones(2))
    with pytest.raises(ValueError, match="observation must be finite"):
        StaticDecoupling(robot, WheeledParams(robot.table), DT).predict(np.full(13, np.nan))
    with pytest.raises(ValueError, match="steering_target and steering_gain steer the wheels that do not carry P"):
        make_controller("static", gym.make("mobile_envs/DiffDrive-v0"), steering_gain=50.0)


def test_jax_act_matches_numpy():
    """``act`` with xp = jax.numpy under jit (float32) equals the numpy path to float32 round-off."""
    jax = pytest.importorskip("jax")
    jnp = jax.numpy
    for key in ("double_steer", "steer_castor", "omni"):
        for law in TABLE_CONTROLLERS:
            controller = make_controller(law, _env(key))
            obs = _random_observations(controller.layout.names, 32, seed=3)
            params = controller.nominal_params

            @jax.jit
            def act(columns, controller=controller, params=params):
                *actions, _ = controller.act(jnp, params, list(columns), ())
                return jnp.stack(jnp.broadcast_arrays(*actions), axis=-1)

            result = np.asarray(act(jnp.asarray(obs.T, dtype=jnp.float32)))
            assert result.dtype == np.float32
            np.testing.assert_allclose(result, _act(controller, obs), rtol=1e-4, atol=1e-3)


@pytest.mark.parametrize("key", ["omni", "double_steer"])
def test_jitted_jax_rollout_of_the_static_law(key):
    """20 s of the seed circle under ``jax.jit`` + ``lax.scan`` (the task's kernel on jax.numpy, float32):
    at the end P is on the reference, so O_m's error is P's offset p, (d, 0) or ℓ e(α) + d n, to 1e-4 m."""
    jax = pytest.importorskip("jax")
    jnp = jax.numpy
    from mobile_envs.jax_env import JaxTrackingEnv

    env = _env(key)
    controller = make_controller("static", env)
    task, params = env.unwrapped.task, controller.nominal_params
    names = env.unwrapped.observation_names
    env_params = task.default_params
    _, state = JaxTrackingEnv(task.robot.name).reset_env(jax.random.PRNGKey(0), env_params)

    def observe(s):
        return task.observation(jnp, env_params, s, task.track(jnp, env_params, s))

    def step(s, _):
        *actions, _ = controller.act(jnp, params, list(observe(s)), ())
        s = task.transition(jnp, env_params, s, tuple(actions))
        return s, jnp.stack(jnp.broadcast_arrays(*observe(s)))

    _, observations = jax.jit(lambda s: jax.lax.scan(step, s, None, length=2000))(state)
    last = dict(zip(names, np.asarray(observations[-1], dtype=np.float64), strict=True))
    assert observations.dtype == jnp.float32
    if controller.plan == "wheel":
        wheel = controller.table.wheels[controller.table.steerable[0]]
        beta = last["steering_angle_0"]
        offset = (wheel.ell + controller.d * math.cos(beta), controller.d * math.sin(beta))
    else:
        offset = (controller.d, 0.0)
    np.testing.assert_allclose((last["position_error_x"], last["position_error_y"]), offset, rtol=0, atol=1e-4)


@pytest.mark.parametrize("law", [law for law in CONTROLLERS if law != "stanley"])
def test_a_law_on_the_two_zero_table_drives_wheeled_v0_as_it_drives_diff_drive_v0(law):
    """The laws read the robot's table, not its name: Wheeled-v0 with the (2,0) table (same r, L; DiffDrive-v0's
    wheel-speed bound) is DiffDrive-v0 to the plant's round-off, for every law that drives it."""
    if law == "mpc":
        pytest.importorskip("casadi")
    from mobile_envs.rollout import rollout

    kwargs = {"reference_preview": True, "episode_seconds": 5.0}
    named = gym.make("mobile_envs/DiffDrive-v0", **kwargs)
    table = gym.make("mobile_envs/Wheeled-v0", wheel_table=WheelTable.type_2_0(),
                     max_wheel_speed=float(named.action_space.high[0]), **kwargs)  # fmt: skip
    assert law in controllers_for(table.unwrapped.task.robot)
    (expected,) = rollout(named, make_controller(law, named), episodes=1, seed=0)
    (episode,) = rollout(table, make_controller(law, table), episodes=1, seed=0)
    assert np.ptp(expected.actions) > 1.0
    np.testing.assert_allclose(episode.actions, expected.actions, rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(episode.pose, expected.pose, rtol=0, atol=1e-9)
