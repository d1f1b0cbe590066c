"""Dynamic decoupling (kick and hybrid starts) on every type of wheeled robot: known answers and closed loops.

docs/math.md, "Dynamic decoupling on every type". The law is the hand-written one of the two robots on the
(2,0) table and on Table 2.1 (tests/agents/reference_dynamic_decoupling.py, to 1e-9 rad/s); on the others the
closed loop's error follows the sampled ë + K_d ė + K_p e = 0 of the chosen poles.
"""

from __future__ import annotations

import functools
import math
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from reference_dynamic_decoupling import HandWrittenDynamicDecoupling

import mobile_envs  # noqa: F401  (registers the envs)
from agents import NOT_DRIVEN, DynamicDecoupling, controllers_for, make_controller, why_not
from agents.dynamic_decoupling import (
    DYNAMIC_GAINS,
    DynamicState,
    curvature_steering_angle,
    decoupling_matrix,
    dynamic_applies,
    dynamic_plan,
)
from agents.table import icr_steering_angle
from mobile_envs.backend import scalar
from mobile_envs.rollout import rollout
from mobile_envs.wheeled import least_squares
from mobile_envs.wheels import CANONICAL_TABLES, Wheel, WheelTable, kernel_columns

DT = 0.01
TYPE_ENVS = {
    (3, 0): "mobile_envs/Omni-v0",
    (2, 0): "mobile_envs/DiffDrive-v0",
    (2, 1): "mobile_envs/SteerCastor-v0",
    (1, 1): "mobile_envs/Tricycle-v0",
    (1, 2): "mobile_envs/DoubleSteer-v0",
}
PLAN_OF_TYPE = {(3, 0): "velocity", (2, 0): "turn", (2, 1): "turn", (1, 1): "steer", (1, 2): "steer"}
LAWS = ("dynamic", "hybrid")


def _make(env_id: str, **kwargs):
    return gym.make(env_id, **kwargs)


# -- which robots, which plan ---------------------------------------------------------------------------


@pytest.mark.parametrize("robot_type", sorted(TYPE_ENVS))
def test_every_type_gets_dynamic_and_hybrid(robot_type):
    env = _make(TYPE_ENVS[robot_type])
    robot = env.unwrapped.task.robot
    assert robot.table.characteristics.robot_type == robot_type
    assert {"dynamic", "hybrid"} <= set(controllers_for(robot))
    assert why_not("dynamic", robot) is None and why_not("hybrid", robot) is None
    for law in LAWS:
        controller = make_controller(law, env)
        assert isinstance(controller, DynamicDecoupling) and controller.name == law
        assert controller.plan == PLAN_OF_TYPE[robot_type]
        assert (controller.kp, controller.kd) == DYNAMIC_GAINS[controller.plan]
    # Wheeled-v0's default table (Table 2.1) too: decided from the table, not from the name.
    user = gym.make("mobile_envs/Wheeled-v0")
    assert make_controller("dynamic", user).plan == "steer"


def _sideways_table() -> WheelTable:
    """Two driven fixed wheels on the x_m axis rolling along y_m: O_m cannot move along e_θ."""
    return WheelTable(
        (
            Wheel("fixed", 0.2, 0.0, 0.05, gamma=math.pi / 2, driven=True, name="front"),
            Wheel("fixed", 0.2, math.pi, 0.05, gamma=-math.pi / 2, driven=True, name="rear"),
        ),
        name="sideways",
    )


def test_a_table_without_the_unicycle_twist_is_refused_with_the_reason():
    table = _sideways_table()
    assert not dynamic_applies(table)
    with pytest.raises(ValueError, match=r"not defined on wheel table 'sideways' \(type \(2, 0\)\): O_m cannot move "
                       r"with the unicycle twist .*wheel 0 \('front'\)"):  # fmt: skip
        dynamic_plan(table)
    with pytest.raises(ValueError, match="O_m cannot move with the unicycle twist"):
        DynamicDecoupling.from_env(gym.make("mobile_envs/Wheeled-v0", wheel_table=table), start="kick")
    env = gym.make("mobile_envs/Wheeled-v0", wheel_table=table)
    robot = env.unwrapped.task.robot
    assert "dynamic" not in controllers_for(robot) and "hybrid" not in controllers_for(robot)
    assert why_not("dynamic", robot) == NOT_DRIVEN["dynamic"]
    with pytest.raises(ValueError, match="does not drive"):
        make_controller("hybrid", env)


# -- the decoupling matrix, from the table's Σ(β_s) ---------------------------------------------------------


def test_velocity_plan_the_static_law_already_decouples():
    """(3,0): Σ = I, so ḣ = R(θ) v: the decoupling matrix of O_m is the rotation R(θ) (orthogonal, det 1),
    never singular, V = 0 included; the dynamic extension of v keeps it (ḧ = R(θ) (v̇ + θ̇ J v))."""
    table = CANONICAL_TABLES[(3, 0)]()
    assert dynamic_plan(table) == "velocity"
    np.testing.assert_array_equal(kernel_columns(scalar, table, [w.beta for w in table.wheels]), np.eye(3))
    for theta in (0.0, 0.7, -2.5):
        matrix = decoupling_matrix("velocity", theta, 0.0)
        np.testing.assert_allclose(matrix.T @ matrix, np.eye(2), atol=1e-15)
        assert np.linalg.det(matrix) == pytest.approx(1.0, abs=1e-15)
    assert np.linalg.det(decoupling_matrix("turn", 0.3, 0.8)) == pytest.approx(0.8, rel=1e-14)
    assert np.linalg.det(decoupling_matrix("steer", 0.3, 0.8)) == pytest.approx(0.64, rel=1e-14)
    assert np.linalg.det(decoupling_matrix("turn", 0.3, 0.0)) == 0.0  # singular at V = 0


@pytest.mark.parametrize("robot_type", [(2, 0), (2, 1)])
def test_turn_plan_the_unicycle_twist_is_in_the_kernel(robot_type):
    """δ_m = 2: with the steerable wheels at the ICR angles, (V, 0, ω) ∈ span Σ(β_s), so O_m moves along e_θ
    and ḧ = V̇ e_θ + V ω e_⊥: inputs (V̇, ω), the decoupling matrix diag(1, V) in the robot frame."""
    table = CANONICAL_TABLES[robot_type]()
    assert dynamic_plan(table) == "turn"
    for speed, yaw_rate in ((1.0, 0.5), (-0.7, 2.0), (0.3, -1.5)):
        angles = [wheel.beta for wheel in table.wheels]
        for i in table.steerable:
            angles[i] = icr_steering_angle(scalar, table.wheels[i], speed, yaw_rate, 1.0, 0.05)
        columns = kernel_columns(scalar, table, angles)
        rows = [[column[j] for column in columns] for j in range(3)]
        inputs = least_squares(scalar, rows, [speed, 0.0, yaw_rate])
        fitted = [sum(row[k] * inputs[k] for k in range(2)) for row in rows]
        np.testing.assert_allclose(fitted, (speed, 0.0, yaw_rate), rtol=0, atol=1e-14)


@pytest.mark.parametrize("robot_type", [(1, 1), (1, 2)])
def test_steer_plan_the_curvature_comes_through_sigma(robot_type):
    """δ_m = 1: at the steering angles of curvature κ, Σ(β_s) ∝ (1, λ, κ) with λ = Σ_y / Σ_x = 0 (O_m moves
    along e_θ) and Σ_θ / Σ_x = κ: ḧ = V̇ e_θ + V² κ e_⊥, inputs (V̇, κ), decoupling matrix diag(1, V²).
    Table 2.1: tan β = L κ (L = 0.4 m); (1,2): tan β_front = κ L / 2 = −tan β_rear."""
    table = CANONICAL_TABLES[robot_type]()
    assert dynamic_plan(table) == "steer"
    for curvature in (0.0, 0.8, -2.5, 6.0):
        angles = [wheel.beta for wheel in table.wheels]
        steering = [curvature_steering_angle(scalar, table.wheels[i], curvature, 1.0) for i in table.steerable]
        for i, beta in zip(table.steerable, steering, strict=True):
            angles[i] = beta
        ((sx, sy, stheta),) = kernel_columns(scalar, table, angles)
        assert abs(sy / sx) < 1e-14
        assert stheta / sx == pytest.approx(curvature, abs=1e-12)
        if robot_type == (1, 1):
            assert steering == [pytest.approx(math.atan(0.4 * curvature), abs=1e-15)]
        else:
            assert steering == [pytest.approx(math.atan(0.2 * curvature), abs=1e-15),
                                pytest.approx(-math.atan(0.2 * curvature), abs=1e-15)]  # fmt: skip
        # The same angle as the ICR angle of (V, V κ), forwards and backwards.
        for speed in (1.3, -0.6):
            icr = [icr_steering_angle(scalar, table.wheels[i], speed, speed * curvature, 1.0, 0.05)
                   for i in table.steerable]  # fmt: skip
            np.testing.assert_allclose(icr, steering, rtol=0, atol=1e-15)


# -- known answer: the hand-written law of the two robots -----------------------------------------------------

KNOWN_ANSWER_ENVS = {
    "diff_drive": ("mobile_envs/DiffDrive-v0", {}),
    "tricycle": ("mobile_envs/Tricycle-v0", {}),
    "wheeled_2_0": ("mobile_envs/Wheeled-v0", {"wheel_table": WheelTable.type_2_0()}),
    "wheeled_1_1": ("mobile_envs/Wheeled-v0", {}),
}


def _random_fields(names: tuple[str, ...], rows: int, seed: int) -> np.ndarray:
    """Observations (N, k): errors ±0.5 m, velocities ±1.5 m/s (a quarter of them below v_min), any e_θ, angles
    within ±1.35 rad."""
    rng = np.random.default_rng(seed)
    obs = rng.uniform(-1.5, 1.5, size=(rows, len(names)))
    for k, name in enumerate(names):
        if name.startswith("position_error"):
            obs[:, k] *= 1.0 / 3.0
        if "angle" in name:
            obs[:, k] *= 0.9
    obs[: rows // 4, names.index("speed")] *= 0.03  # |V_meas| < v_min = 0.05 m/s: the guard
    obs[rows // 8 : rows // 4, names.index("reference_speed")] = 0.0
    heading = rng.uniform(-math.pi, math.pi, size=rows)
    obs[:, names.index("heading_error_sin")] = np.sin(heading)
    obs[:, names.index("heading_error_cos")] = np.cos(heading)
    return obs


@pytest.mark.parametrize("key", sorted(KNOWN_ANSWER_ENVS))
@pytest.mark.parametrize("start", ["kick", "hybrid"])
@pytest.mark.parametrize("model_error", [0.0, 0.1])
def test_generic_law_is_the_hand_written_law_on_the_two_zero_table_and_table_2_1(key, start, model_error):
    """Random observations and states, and a closed-loop run with each law on its own state: the actions to
    1e-9 rad/s, the integrator V to 1e-12 m/s, the phase flag and the step count exactly."""
    env_id, kwargs = KNOWN_ANSWER_ENVS[key]
    env = gym.make(env_id, model_error=model_error, **kwargs)
    generic = DynamicDecoupling.from_env(env, start=start)
    reference = HandWrittenDynamicDecoupling.from_env(env, start=start)
    params = generic.nominal_params
    rows = 600
    obs = _random_fields(generic.layout.names, rows, seed=1)
    rng = np.random.default_rng(2)
    speed = rng.uniform(-1.5, 1.5, rows)
    flag = rng.uniform(size=rows) < 0.5
    steps = rng.integers(0, 20, rows).astype(np.float64)
    new = DynamicState(speed, 0.0 * speed, flag, steps)
    old = reference.initial_state(np, np.zeros(rows))._replace(speed=speed, dynamic=flag, steps=steps)
    *actions, state = generic.act(np, params, list(obs.T), new)
    *expected, expected_state = reference.act(np, params, list(obs.T), old)
    assert np.ptp(np.stack(expected), axis=1).min() > 1.0  # both actuators exercised
    np.testing.assert_allclose(np.stack(actions), np.stack(expected), rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(state.speed, expected_state.speed, rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(state.dynamic, expected_state.dynamic)
    np.testing.assert_array_equal(state.steps, expected_state.steps)
    np.testing.assert_array_equal(state.lateral, 0.0)
    # Closed loop: the generic law drives, the hand-written one sees the same observations on its own state.
    observation, _ = env.reset(seed=0)
    state, old_state, switched = None, None, False
    for _ in range(400):
        action, state = generic.predict(observation, state)
        expected_action, old_state = reference.predict(observation, old_state)
        np.testing.assert_allclose(action, expected_action, rtol=1e-6, atol=1e-6)  # float32 actions
        assert state.speed == pytest.approx(old_state.speed, rel=1e-12, abs=1e-12)
        assert state.dynamic == old_state.dynamic and state.steps == old_state.steps
        switched |= bool(state.dynamic)
        observation, *_ = env.step(action)
    assert switched


# -- closed loop: the error decays as the poles predict ---------------------------------------------------------


def _sampled_error(plan: str, channel: str, kp: float, kd: float, e0: float, steps: int) -> np.ndarray:
    """e_k of the sampled loop ë = −K_d ė − K_p e from (e0, ė0 = 0), one control period dt per step.

    The acceleration a_k = −K_d ė_k − K_p e_k is delivered over period k as the plan's actuation makes it:
    - the integrator's V (longitudinal, every plan; both components on δ_m = 3): V_{k+1} = V_k + dt a_k, held
      over the period: ė_{k+1} = ė_k + dt a_k, e_{k+1} = e_k + dt ė_{k+1};
    - ω held ("turn", lateral): the heading turns linearly, the lateral velocity V sin θ grows linearly (to
      first order), a zero-order hold on the acceleration: e_{k+1} = e_k + dt ė_k + ½ dt² a_k;
    - the steering ("steer", lateral): the deadbeat loop takes β linearly from β_k to β_des over the period,
      so the curvature, and the acceleration V² κ, ramp from a_{k−1} to a_k (first order in β): a first-order
      hold, ė_{k+1} = ė_k + ½ dt (a_{k−1} + a_k), e_{k+1} = e_k + dt ė_k + dt² (a_{k−1}/3 + a_k/6), with
      a_{−1} = 0 (the wheels straight after the kick).
    """
    e, rate, previous, out = e0, 0.0, 0.0, []
    hold = "euler" if channel == "x" or plan == "velocity" else ("zoh" if plan == "turn" else "foh")
    for _ in range(steps):
        a = -kd * rate - kp * e
        if hold == "euler":
            rate = rate + DT * a
            e = e + DT * rate
        elif hold == "zoh":
            e, rate = e + DT * rate + 0.5 * DT * DT * a, rate + DT * a
        else:
            e, rate = e + DT * rate + DT * DT * (previous / 3.0 + a / 6.0), rate + 0.5 * DT * (previous + a)
            previous = a
        out.append(e)
    return np.array(out)


def _continuous_error(kp: float, kd: float, t: np.ndarray) -> np.ndarray:
    """e(t) / e0 of ë + K_d ė + K_p e = 0 from (e0, 0): (p₂ e^{p₁ t} − p₁ e^{p₂ t}) / (p₂ − p₁), or (1 − p t) e^{p t}
    for a double pole p."""
    p1, p2 = np.roots([1.0, kd, kp]).astype(complex)
    if abs(p1 - p2) < 1e-6:
        p = (p1 + p2).real / 2.0
        return (1.0 - p * t) * np.exp(p * t)
    return ((p2 * np.exp(p1 * t) - p1 * np.exp(p2 * t)) / (p2 - p1)).real


@pytest.mark.parametrize(("plan", "channel"), [("velocity", "x"), ("turn", "y"), ("steer", "y")])
@pytest.mark.parametrize("gains", sorted(set(DYNAMIC_GAINS.values())))
def test_sampled_loops_follow_the_chosen_poles_to_first_order_in_dt(plan, channel, gains):
    """The sampled loops are ë + K_d ė + K_p e = 0 to first order in dt ((20, 10): poles −5 ± √5 = −2.76, −7.24
    1/s; (25, 10): −5 twice). The Euler loop's determinant is 1 − K_d dt, so its pole sum ln(1 − K_d dt) / dt
    = −K_d (1 + ½ K_d dt + …): a relative shift of ½ K_d dt = 5 %; the responses from (e0, 0) stay within
    that, ½ K_d dt e0, of the continuous one over 2.9 s, and both have decayed below 1e-3 e0 at its end."""
    kp, kd = gains
    steps = 290
    sampled = _sampled_error(plan, channel, kp, kd, 1.0, steps)
    continuous = _continuous_error(kp, kd, DT * np.arange(1, steps + 1))
    assert np.max(np.abs(sampled - continuous)) <= 0.5 * kd * DT
    assert abs(sampled[-1]) < 1e-3 and abs(continuous[-1]) < 1e-3


@functools.cache
def _line_run(robot_type: tuple[int, int], offset: float):
    """The kick start on the straight line (1 m/s along x), O_m behind and to the right of the reference
    by ``offset`` [m] in both directions, heading along it: 3 s."""
    env = gym.make(TYPE_ENVS[robot_type], trajectory="line", episode_seconds=3.0)
    controller = make_controller("dynamic", env)
    (episode,) = rollout(env, controller, episodes=1, seed=0, options={"pose": (-offset, -offset, 0.0)})
    return episode, controller


def _line_residual(robot_type: tuple[int, int], offset: float) -> tuple[np.ndarray, np.ndarray, float, Any]:
    """(errors from t = 0.1 s, (N+1, 2); the sampled model's (N, 2); the second-order tolerance [m]; controller)."""
    episode, controller = _line_run(robot_type, offset)
    errors = episode.position_error[controller.kick_steps :]  # from the end of the kick
    steps = len(errors) - 1
    args = (controller.kp, controller.kd, offset, steps)
    predicted = np.stack([_sampled_error(controller.plan, channel, *args) for channel in ("x", "y")], axis=-1)
    theta_max = np.max(np.abs(np.diff(np.concatenate([[offset], predicted[:, 1]])))) / DT  # max |ė_y| / V^d
    slowest = np.max(np.roots([1.0, controller.kd, controller.kp]).real)
    beta_max = 0.4 * controller.kp * offset if controller.plan == "steer" else 0.0
    tolerance = theta_max**2 / abs(slowest) + offset * (theta_max**2 + beta_max**2) + 1e-7
    return errors, predicted, tolerance, controller


@pytest.mark.parametrize("robot_type", sorted(TYPE_ENVS))
def test_closed_loop_error_decays_as_the_chosen_poles_predict(robot_type):
    """After the 0.1 s kick (V = V^d straight ahead: e = (e0, e0) and ė = 0 unchanged), the world-frame error
    follows ``_sampled_error`` in both directions, for every type.

    The law is exact (feedback linearisation) in continuous time and the sampled model is exact for the linear
    motion; what is left is of second order in the motion's small angles: the heading θ ≈ ė_y / V^d, in the
    forward speed V^d (1 − cos θ) ≈ V^d θ²/2, whose integral, θ decaying at the slowest pole p at least, is
    below V^d θ_max² / |p| (V^d = 1 m/s), and in the lateral one sin θ ≈ θ (e0 θ_max²); where the curvature
    comes through a steering angle tan β ≈ β (e0 β_max², β ≈ L a / V^d², a ≤ K_p e0, L ≤ 0.4 m); plus 1e-7 m
    for the float32 observation. That the residual is of second order shows directly: halving e0 divides it by
    4 (to 12 %, the third-order terms). (3,0) has no such term (its velocity is the input, the heading stays
    aligned): the residual is the float32 rounding. The robot never backs up: V > 0.9 V^d throughout."""
    offset = 0.01
    errors, predicted, tolerance, controller = _line_residual(robot_type, offset)
    np.testing.assert_allclose(errors[0], (offset, offset), rtol=0, atol=1e-7)
    residual = np.max(np.abs(errors[1:] - predicted), axis=0)
    assert np.all(residual <= tolerance), (residual, tolerance)
    errors_half, predicted_half, _, _ = _line_residual(robot_type, offset / 2)
    half = np.max(np.abs(errors_half[1:] - predicted_half), axis=0)
    if controller.plan == "velocity":
        assert np.all(residual < 1e-7) and np.all(half < 1e-7)
        assert np.max(np.abs(_line_run(robot_type, offset)[0].heading_error)) < 1e-7  # θ̇ = ω^d + K_d e_θ ≈ 0: aligned
    else:
        np.testing.assert_allclose(residual / half, 4.0, rtol=0.12)
    assert np.max(np.abs(errors[-1])) < 2e-3 * offset  # decayed (``_continuous_error``: ≤ 6e-4 e0 at 2.9 s)
    assert np.min(_line_run(robot_type, offset)[0].observations[1:, 10]) > 0.9  # never backwards


def test_omni_heading_error_contracts_by_one_minus_kd_dt():
    """(3,0): θ̇ = ω^d + K_d e_θ, held over the period and integrated exactly: e_{k+1} = (1 − K_d dt) e_k once the
    kick is over (during it θ̇ = 0), to the float32 observation (relative 1e-6)."""
    env = gym.make(TYPE_ENVS[(3, 0)], trajectory="line", episode_seconds=0.5)
    controller = make_controller("dynamic", env)
    (episode,) = rollout(env, controller, episodes=1, seed=0, options={"pose": (0.0, 0.0, 0.1)})
    heading = episode.heading_error
    np.testing.assert_allclose(heading[: controller.kick_steps + 1], -0.1, rtol=1e-12)
    ratios = heading[controller.kick_steps + 1 :] / heading[controller.kick_steps : -1]
    np.testing.assert_allclose(ratios, 1.0 - controller.kd * DT, rtol=0, atol=1e-6)


# -- the seed circle, every type -------------------------------------------------------------------------------


@functools.cache
def _circle_run(robot_type: tuple[int, int], law: str, model_error: float = 0.0):
    env = gym.make(TYPE_ENVS[robot_type], model_error=model_error)
    (episode,) = rollout(env, make_controller(law, env), episodes=1, seed=0)
    return episode


@pytest.mark.parametrize("robot_type", sorted(TYPE_ENVS))
@pytest.mark.parametrize("law", LAWS)
def test_seed_circle_exact_parameters_drive_position_and_heading_errors_to_zero(robot_type, law):
    """ë + K_d ė + K_p e = 0, slowest pole −2.76 ((20, 10)) or −5 ((25, 10)) 1/s: a start transient below 0.6 m
    has decayed below 1e-6 m well before 10 s (0.6 e^{−2.76 · 8} = 1.5e-10; the (2,1) robot's kick, its castors
    resolved by the error-controlled integrator, peaks at 0.62 m: the bound is 0.7 m, 0.7 e^{−2.76 · 8} = 1.8e-10);
    the heading follows the path's
    tangent, θ^d on the circle, and the robot drives forwards at V^d = 1 m/s."""
    episode = _circle_run(robot_type, law)
    late = episode.time >= 10.0
    assert np.max(np.linalg.norm(episode.position_error, axis=-1)) < 0.7
    assert np.max(np.linalg.norm(episode.position_error[late], axis=-1)) < 1e-6
    assert np.max(np.abs(episode.heading_error[late])) < 1e-6
    np.testing.assert_allclose(episode.observations[late, 10], 1.0, rtol=0, atol=1e-6)


@pytest.mark.parametrize("robot_type", [(3, 0), (2, 1)])
@pytest.mark.parametrize("model_error", [0.1, -0.1])
def test_model_error_leaves_no_steady_error_where_the_lateral_channel_is_exact(robot_type, model_error):
    """The table robots' model error scales every nominal length by 1 + ε. (2,1) ("turn"): ω is exact (ℓ and r
    scale alike), V_meas ω = w_⊥, and the integrator absorbs V = V_c / (1 + ε): no steady error, as on the (2,0)
    robot. (3,0) ("velocity"): v = v_c / (1 + ε) in both components, θ̇ exact; the rotation term of
    v̇ = w − θ̇ J v is taken at the measured v, so on the circle the integrator settles where θ̇ J v_meas = ḧ^d:
    no steady error (with the integrator's v it would settle at (1 + ε) ḧ^d: 2.5 mm)."""
    episode = _circle_run(robot_type, "hybrid", model_error)
    late = episode.time >= 10.0
    assert np.max(np.linalg.norm(episode.position_error[late], axis=-1)) < 1e-6
    assert np.max(np.abs(episode.heading_error[late])) < 1e-6


def _steady_error(kp: float, kd: float, longitudinal: float, lateral: float) -> float:
    """|e| of the steady robot-frame error on the seed circle (R = 2 m, ω^d = 0.5 rad/s) when the plant gives
    ḧ = D w, D = diag(``longitudinal``, ``lateral``) in the robot frame (tests/agents/test_dynamic_decoupling.py's
    derivation): (D (K_p I + K_d ω^d J) − ω^d² I) e = (I − D) (0, R ω^d²)."""
    radius, w = 2.0, 0.5
    d = np.diag([longitudinal, lateral])
    rotation = np.array([[0.0, -1.0], [1.0, 0.0]])
    matrix = d @ (kp * np.eye(2) + kd * w * rotation) - w * w * np.eye(2)
    return float(np.linalg.norm(np.linalg.solve(matrix, (np.eye(2) - d) @ np.array([0.0, radius * w * w]))))


@pytest.mark.parametrize("model_error", [0.1, -0.1])
def test_double_steer_model_error_leaves_the_steady_error_of_its_lateral_gain(model_error):
    """(1,2): the nominal wheelbase is 1 + ε too long, so the curvature of the commanded angles is (1 + ε) κ and
    the lateral acceleration (1 + ε) w_⊥ (the division by V_meas² makes it independent of the speed error):
    D = diag(1/(1 + ε), 1 + ε), a steady error of 1.8 mm (ε = 0.1) / 2.2 mm (ε = −0.1), to 2 % (the rest
    of the transient and second-order terms). The controller cannot know the true length."""
    episode = _circle_run((1, 2), "hybrid", model_error)
    late = episode.time >= 15.0
    measured = np.linalg.norm(episode.position_error[late], axis=-1)
    kp, kd = DYNAMIC_GAINS["steer"]
    expected = _steady_error(kp, kd, 1.0 / (1.0 + model_error), 1.0 + model_error)
    assert expected > 1e-3
    np.testing.assert_allclose(measured, expected, rtol=0.02)


@pytest.mark.parametrize("robot_type", sorted(TYPE_ENVS))
def test_kick_is_straight_ahead_at_the_reference_speed_on_every_type(robot_type):
    """The first ⌈0.1 s / dt⌉ = 10 periods: V = V^d = 1 m/s straight ahead, no turn, the wheels straight, the
    lateral error of 5 cm left as it is (open loop)."""
    env = gym.make(TYPE_ENVS[robot_type], trajectory="line", episode_seconds=0.2)
    controller = make_controller("dynamic", env)
    (episode,) = rollout(env, controller, episodes=1, seed=0, options={"pose": (0.0, 0.05, 0.0)})
    names = controller.layout.names
    during = episode.observations[1 : controller.kick_steps + 1]
    np.testing.assert_allclose(during[:, names.index("speed")], 1.0, rtol=0, atol=1e-6)
    np.testing.assert_allclose(during[:, names.index("yaw_rate")], 0.0, rtol=0, atol=1e-6)
    assert np.max(np.abs(episode.position_error[: controller.kick_steps + 1, 1] + 0.05)) < 1e-6  # open loop
    # Then the loop closes: O_m turns toward the reference, or (3,0) slides toward it.
    turning = "lateral_speed" if controller.plan == "velocity" else "yaw_rate"
    assert np.max(np.abs(episode.observations[controller.kick_steps + 2 :, names.index(turning)])) > 0.01


@pytest.mark.parametrize("robot_type", sorted(TYPE_ENVS))
def test_predict_on_extreme_observations_is_finite_and_within_bounds(robot_type):
    env = gym.make(TYPE_ENVS[robot_type])
    for law in LAWS:
        controller = make_controller(law, env)
        batch = _random_fields(controller.layout.names, 64, seed=3)
        batch[:8] *= 1e12
        actions, state = controller.predict(batch)
        assert actions.shape == (64, env.action_space.shape[0]) and np.all(np.isfinite(actions))
        assert np.all(actions <= env.action_space.high) and np.all(actions >= env.action_space.low)
        assert all(np.all(np.isfinite(leaf)) for leaf in state)
        np.testing.assert_allclose(controller.predict(batch[10])[0], actions[10], rtol=1e-6, atol=1e-5)


@pytest.mark.parametrize("robot_type", [(3, 0), (2, 1), (1, 2)])
def test_jitted_jax_act_matches_numpy_on_the_new_types(robot_type):
    """``act`` on jax.numpy under jit (float32) equals the numpy path to float32 round-off: 1e-5 relative, and
    1e-3 rad/s absolute (a few 1e-6 rad of float32 angle error times the steering loop's k_β = 1/dt = 100 1/s,
    then through the castors' and wheels' rates, up to 120 rad/s); the state V to 1e-6 m/s."""
    jax = pytest.importorskip("jax")
    jnp = jax.numpy
    env = gym.make(TYPE_ENVS[robot_type])
    for law in LAWS:
        controller = make_controller(law, env)
        params = controller.nominal_params
        obs = _random_fields(controller.layout.names, 32, seed=5)
        rng = np.random.default_rng(6)
        state = controller.initial_state(np, np.zeros(32))._replace(
            speed=rng.uniform(-1.0, 1.0, 32), dynamic=rng.uniform(size=32) < 0.5, steps=np.arange(32.0)
        )
        *expected, expected_state = controller.act(np, params, list(obs.T), state)

        @jax.jit
        def act(columns, state, controller=controller, params=params):
            *actions, state = controller.act(jnp, params, list(columns), state)
            return jnp.stack(jnp.broadcast_arrays(*actions), axis=-1), state

        as_jax = DynamicState(*(jnp.asarray(leaf, dtype=jnp.float32) for leaf in state[:2]),
                              jnp.asarray(state.dynamic), jnp.asarray(state.steps, dtype=jnp.float32))  # fmt: skip
        actions, new_state = act(jnp.asarray(obs.T, dtype=jnp.float32), as_jax)
        assert np.asarray(actions).dtype == np.float32
        np.testing.assert_allclose(np.asarray(actions), np.stack(np.broadcast_arrays(*expected), axis=-1),
                                   rtol=1e-5, atol=1e-3)  # fmt: skip
        np.testing.assert_allclose(np.asarray(new_state.speed), expected_state.speed, rtol=0, atol=1e-6)
        np.testing.assert_array_equal(np.asarray(new_state.dynamic), expected_state.dynamic)
