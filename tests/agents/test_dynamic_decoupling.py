"""Dynamic decoupling (kick and hybrid starts) against the math, both robots."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from controller_runs import ANGULAR_SPEED, DT, ENV_IDS, RADIUS, run_episode

import mobile_envs  # noqa: F401
from agents import DynamicDecoupling
from agents.steering import guarded_inverse
from mobile_envs.backend import scalar

GAINS = {"diff_drive": (20.0, 10.0), "tricycle": (25.0, 10.0)}  # the report's (K_p, K_d)


@pytest.mark.parametrize("robot", ["diff_drive", "tricycle"])
@pytest.mark.parametrize("law", ["hybrid", "dynamic"])
def test_exact_parameters_drive_position_and_heading_errors_to_zero(robot, law):
    """ë + K_d ė + K_p e = 0: slowest pole −2.76 (2,0), −5 (1,1) s⁻¹. The start transient
    (< 0.5 m) has decayed by e^(−2.76 · 8) ≈ 3e-10 well before 10 s."""
    log = run_episode(robot, law)
    late = log.t >= 10.0
    assert np.max(np.linalg.norm(log.e[late], axis=-1)) < 1e-6
    assert np.max(np.abs(log.eth[late])) < 1e-6
    assert np.max(np.abs(log.speed[late] - RADIUS * ANGULAR_SPEED)) < 1e-6


def steady_error(robot: str, model_error: float, lateral_gain: float = 1.0) -> float:
    """|e| of the steady robot-frame error with the model error, from the linear loop.

    The plant gives V = V_c / (1 + ε) (the IKM's r is 1 + ε too large). The law divides by
    the measured V, so the lateral acceleration is exactly w_⊥ ((2,0): V ω_c with ω = ω_c as
    r and L scale alike; (1,1): V² tan β / L with tan β = L w_⊥ / V²), and the longitudinal one
    is V̇ = a w_∥, a = 1/(1 + ε): in the robot frame ḧ = D w, D = diag(a, ``lateral_gain``).
    A robot-frame error e, constant while the frame turns at ω^d, has world-frame ė = ω^d J e
    and ë = −ω^d² e, and ḧ = ḧ^d − ë with ḧ^d = (0, R ω^d²) (robot frame, to first order in
    the heading error). With w = ḧ^d + K_d ė + K_p e:
        (D (K_p I + K_d ω^d J) − ω^d² I) e = (I − D) (0, R ω^d²),
    which is zero for D = diag(a, 1): no steady error. (Dividing by the integrator's V
    instead would give D = diag(a, a), and for (2,0) |e| = |ε| R ω^d² / |K_p − (1 + ε) ω^d² + i K_d ω^d|.)
    """
    kp, kd = GAINS[robot]
    a = 1.0 / (1.0 + model_error)
    d = np.diag([a, lateral_gain])
    rotation = np.array([[0.0, -1.0], [1.0, 0.0]])
    w = ANGULAR_SPEED
    matrix = d @ (kp * np.eye(2) + kd * w * rotation) - w * w * np.eye(2)
    error = np.linalg.solve(matrix, (np.eye(2) - d) @ np.array([0.0, RADIUS * w * w]))
    return float(np.linalg.norm(error))


def test_steady_error_formula_matches_the_closed_form_of_the_rejected_design():
    """The helper's linear algebra against the scalar closed form for D = diag(a, a)."""
    kp, kd = GAINS["diff_drive"]
    w, eps = ANGULAR_SPEED, 0.1
    closed = eps * RADIUS * w * w / abs(kp - (1 + eps) * w * w + 1j * kd * w)
    assert steady_error("diff_drive", eps, lateral_gain=1 / (1 + eps)) == pytest.approx(closed, rel=1e-12)


# The lateral channel's gain if the law divided by the integrator's V = (1 + ε) V_meas instead
# of the measured V: (2,0) 1/(1+ε), (1,1) 1/(1+ε)² (tan β = L w_⊥ / V²).
REJECTED_LATERAL_POWER = {"diff_drive": 1, "tricycle": 2}


@pytest.mark.parametrize("robot", ["diff_drive", "tricycle"])
@pytest.mark.parametrize("model_error", [0.1, -0.1])
def test_model_error_leaves_no_steady_error(robot, model_error):
    """D = diag(1/(1+ε), 1): the integrator absorbs the longitudinal gain error and the lateral
    channel is exact, so position and heading errors vanish (the transient stays bounded).
    Dividing by the integrator's V would leave a steady error of a few mm (``steady_error``):
    the measured one is a thousand times smaller."""
    log = run_episode(robot, "hybrid", model_error=model_error)
    late = log.t >= 10.0
    rejected = steady_error(robot, model_error, (1 + model_error) ** -REJECTED_LATERAL_POWER[robot])
    assert rejected > 2e-3
    assert np.max(np.linalg.norm(log.e, axis=-1)) < 0.6
    assert np.max(np.linalg.norm(log.e[late], axis=-1)) < min(1e-6, 1e-3 * rejected)
    assert np.max(np.abs(log.eth[late])) < 1e-6


@pytest.mark.parametrize("model_error", [0.1, -0.1])
def test_lateral_acceleration_is_exact_at_every_dynamic_step_with_the_model_error(model_error):
    """(2,0): ω_c = w_⊥ / V_meas, and the plant turns at ω = ω_c (r and L both (1 + ε) too
    large), so V_meas ω = w_⊥ = ḧ^d_y + K_d ḣ^d_y + K_p e_y at every dynamic step, with the
    ω measured over the next period. Dividing by the integrator's V would give w_⊥/(1 + ε)."""
    kp, kd = GAINS["diff_drive"]
    env = gym.make(ENV_IDS["diff_drive"], model_error=model_error)
    controller = DynamicDecoupling.from_env(env)
    observation, _ = env.reset(seed=0)
    ratios, state = [], None
    for _ in range(400):
        action, state = controller.predict(observation, state)
        lateral = observation[7] + kd * observation[5] + kp * observation[1]  # w_⊥ [m/s²]
        speed = observation[10]
        dynamic = bool(state.dynamic)
        observation, *_ = env.step(action)
        if dynamic and abs(speed) >= 0.05 and abs(lateral) > 0.1:
            ratios.append(speed * observation[11] / lateral)
    assert len(ratios) > 300
    np.testing.assert_allclose(ratios, 1.0, rtol=1e-5)


def _trace(robot: str, start: str, steps: int):
    env = gym.make(ENV_IDS[robot])
    controller = DynamicDecoupling.from_env(env, start=start)
    observation, _ = env.reset(seed=0)
    dynamic, speed, measured, actions, state = [], [], [], [], None
    for _ in range(steps):
        measured.append(observation[10])
        action, state = controller.predict(observation, state)
        dynamic.append(bool(state.dynamic))
        speed.append(float(state.speed))
        actions.append(action)
        observation, *_ = env.step(action)
    return np.array(dynamic), np.array(speed), np.array(measured), np.array(actions)


@pytest.mark.parametrize("robot", ["diff_drive", "tricycle"])
def test_hybrid_switches_once_moving_forwards_without_a_jump_in_speed(robot):
    dynamic, speed, measured, _ = _trace(robot, "hybrid", 150)
    switch = int(np.argmax(dynamic))
    assert 0 < switch and dynamic[switch:].all()
    # The static phase starts by backing up (|V| large, but against V^d): no switch then.
    assert np.min(speed[:switch]) < -0.5
    assert measured[switch] >= 0.5 * RADIUS * ANGULAR_SPEED
    # The integrator starts at the last commanded V, so the switch step is one Euler step
    # dt·V̇ like the ones after it; restarting at 0 or at V^d would jump by ≳ 0.5 m/s.
    jumps = np.abs(np.diff(speed))
    assert jumps[switch - 1] < 0.2
    assert jumps[switch - 1] <= 2.0 * np.max(jumps[switch : switch + 5])


def test_kick_is_the_reports_open_loop_command_for_0_1_s():
    _, speed, _, actions = _trace("diff_drive", "kick", 12)
    wheel_speed = RADIUS * ANGULAR_SPEED / 0.05  # V^d / r, straight ahead [rad/s]
    np.testing.assert_allclose(actions[:10], wheel_speed, rtol=1e-6)
    assert np.abs(actions[10, 0] - actions[10, 1]) > 1.0  # then the dynamic law turns
    np.testing.assert_allclose(speed[:10], RADIUS * ANGULAR_SPEED)


@pytest.mark.parametrize("robot", ["diff_drive", "tricycle"])
def test_abrupt_stop_brakes_backs_onto_the_final_point_and_stays_finite(robot):
    """At the stop ḣ^d and ḧ^d jump to 0: w = −K_d V e_θ + K_p (h^d − h) brakes along the
    heading, the robot overshoots the final point, V changes sign and it backs onto it, all on
    the tangent line. Along that line the sampled law is exactly the recursion
    V_{k+1} = V_k + dt (−K_d V_k − K_p x_k), x_{k+1} = x_k + dt V_{k+1} (zero-order hold,
    straight motion), whose peak overshoot is 0.0692 m for (2,0) (the continuous-time
    x'' + K_d x' + K_p x = 0 would give 0.0762 m: K_d dt = 0.1 is not small)."""
    log = run_episode(robot, "hybrid", trajectory="seed-stop")
    after = log.t > 10.0
    assert np.all(np.isfinite(log.action))
    assert np.min(log.speed[after]) < -0.01  # it reverses
    assert np.linalg.norm(log.e[-1]) < 1e-3
    assert abs(log.speed[-1]) < 1e-3
    kp, kd = GAINS[robot]
    position, speed, peak = 0.0, RADIUS * ANGULAR_SPEED, 0.0
    for _ in range(200):
        speed = speed + DT * (-kd * speed - kp * position)
        position = position + DT * speed
        peak = max(peak, position)
    tolerance = 1e-6 if robot == "diff_drive" else 0.05  # the tricycle's steering loop lags
    assert np.max(np.linalg.norm(log.e[after], axis=-1)) == pytest.approx(peak, rel=tolerance)


def test_low_speed_guard_is_the_law_above_v_min_and_fades_to_zero():
    v_min = 0.05
    speed = np.array([-1.0, -0.05, -0.01, 0.0, 0.01, 0.05, 2.0])
    value = np.full_like(speed, 3.0)
    guarded = guarded_inverse(np, value, speed, v_min)
    np.testing.assert_allclose(guarded[[0, 1, 5, 6]], value[[0, 1, 5, 6]] / speed[[0, 1, 5, 6]])
    np.testing.assert_allclose(guarded[[2, 3, 4]], value[[2, 3, 4]] * speed[[2, 3, 4]] / v_min**2)
    assert guarded[3] == 0.0
    # The same expression on Python floats.
    assert [guarded_inverse(scalar, 3.0, v, v_min) for v in speed.tolist()] == pytest.approx(guarded, rel=1e-15)


def test_integrator_resets_on_episode_start_rows_only():
    env = gym.make_vec(ENV_IDS["diff_drive"], num_envs=3, vectorization_mode="vector_entry_point")
    controller = DynamicDecoupling.from_env(env, start="kick")
    observation, _ = env.reset(seed=0)
    state = None
    for _ in range(20):
        action, state = controller.predict(observation, state)
        observation, *_ = env.step(action)
    before = state
    _, state = controller.predict(observation, state, episode_start=np.array([False, True, False]))
    assert state.steps.tolist() == [21, 1, 21]
    assert state.speed[1] == pytest.approx(RADIUS * ANGULAR_SPEED)  # kicking again
    assert state.speed[0] != before.speed[0]  # integrating on
    assert before.steps.tolist() == [20, 20, 20]  # the state passed in is not changed
    _, state = controller.predict(observation)  # state=None: every row starts anew
    assert state.steps.tolist() == [1, 1, 1]
    assert state.dynamic.tolist() == [False, False, False]  # every row kicking again
    np.testing.assert_allclose(state.speed, observation[:, 8])  # at its V^d


@pytest.mark.parametrize(("dt", "kicking_steps"), [(0.01, 10), (0.02, 5), (0.03, 4)])
def test_kick_lasts_kick_duration_whatever_the_control_period(dt, kicking_steps):
    """The kick holds V = V^d straight ahead while k dt < 0.1 s: ⌈0.1 / dt⌉ periods."""
    env = gym.make(ENV_IDS["diff_drive"], dt=dt)
    controller = DynamicDecoupling.from_env(env, start="kick")
    observation, _ = env.reset(seed=0)
    phases, state = [], None
    for _ in range(kicking_steps + 3):
        action, state = controller.predict(observation, state)
        phases.append(bool(state.dynamic))
        observation, *_ = env.step(action)
    assert phases == [False] * kicking_steps + [True] * 3


@pytest.mark.parametrize("robot", ["diff_drive", "tricycle"])
def test_hybrid_turns_round_where_the_kick_ends_up_tracking_backwards(robot):
    """Start on h^d(0) facing against the reference (θ0 = θ^d(0) − π = −π/2).

    The kick drives straight ahead, i.e. away from the reference's direction, and the
    dynamic law then tracks O_m with V < 0: position error → 0, heading error → π (the
    report's "the platform might move in reverse"). The hybrid falls back to static
    decoupling while V is against V^d, turns round and tracks forwards.
    """
    results = {}
    for law in ("dynamic", "hybrid"):
        env = gym.make(ENV_IDS[robot])
        controller = DynamicDecoupling.from_env(env, start="kick" if law == "dynamic" else "hybrid")
        observation, info = env.reset(seed=0, options={"pose": (RADIUS, 0.0, -np.pi / 2)})
        state = None
        for _ in range(1000):
            action, state = controller.predict(observation, state)
            observation, _, terminated, _, info = env.step(action)
            assert not terminated
        results[law] = (np.linalg.norm(info["position_error"]), abs(info["heading_error"]), observation[10])
    assert results["hybrid"][0] < 1e-4 and results["hybrid"][1] < 1e-4
    assert results["hybrid"][2] == pytest.approx(RADIUS * ANGULAR_SPEED, abs=1e-3)
    assert results["dynamic"][0] < 1e-4 and results["dynamic"][1] == pytest.approx(np.pi, abs=1e-3)
    assert results["dynamic"][2] == pytest.approx(-RADIUS * ANGULAR_SPEED, abs=1e-3)
