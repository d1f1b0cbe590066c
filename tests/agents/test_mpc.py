"""The MPC controller on every type: known answers of its problem, closed-loop tracking, fallbacks, bad settings.

Known answers are written from the math, independently of ``agents.mpc``: the wheels' rolling rows
(``mobile_envs.wheels.wheel_rate_row``) for the straight line, and for DiffDrive-v0 and Tricycle-v0 the former
hand-written problems (the (2,0) arc and the tricycle's exact β, θ and Simpson's x, y, docs/math.md), solved here by
Ipopt to 1e-10, against which the generic problem over the robot's compiled model must give the same plan.
"""

from __future__ import annotations

import importlib.util
import math
import sys

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.error import DependencyNotInstalled

import mobile_envs  # noqa: F401
from agents import CONTROLLERS, NOT_DRIVEN, SEARCH_SPACES, controllers_for, make_controller
from agents.mpc import FAILED, HELD, SOLVED
from mobile_envs import ROBOT_ENV_IDS
from mobile_envs.metrics import episode_metrics
from mobile_envs.registry import ROBOT_TYPES
from mobile_envs.rollout import rollout
from mobile_envs.wheels import wheel_rate_row

needs_casadi = pytest.mark.skipif(
    importlib.util.find_spec("casadi") is None, reason='MPC needs CasADi (pip install "mobile-envs[mpc]")'
)

TYPES = tuple(ROBOT_TYPES)  # omni (3,0), diff_drive (2,0), steer_castor (2,1), tricycle (1,1), double_steer (1,2)


def _env(robot: str, **kwargs):
    return gym.make(ROBOT_ENV_IDS[robot], reference_preview=True, **kwargs)


def test_mpc_drives_every_type_and_has_a_search_space():
    for robot in TYPES:
        assert "mpc" in controllers_for(robot)
    assert set(SEARCH_SPACES["mpc"]) == {"position_weight", "heading_weight", "speed_weight", "turn_weight"}
    assert NOT_DRIVEN["mpc"].startswith("not defined")


# -- known answers ---------------------------------------------------------------------------------
@pytest.mark.parametrize("robot", TYPES)
@needs_casadi
def test_on_a_straight_line_from_the_reference_the_plan_is_the_feed_forward(robot):
    """Started on the line at its pose, the optimum tracks it exactly: ᵐξ̇ = (1 m/s, 0, 0), no steering. Each driven
    wheel then turns at φ̇_i = E_i(β_i) · (1, 0, 0) at its table angle (its rolling row; castors trail along x_m)."""
    env = _env(robot, trajectory="line")
    controller = make_controller("mpc", env)
    observation, _ = env.reset(seed=0, options={"pose": (0.0, 0.0, 0.0)})
    action, _ = controller.predict(observation)
    assert controller.diagnostics[0].success
    robot_model = env.unwrapped.task.robot
    table = robot_model.table
    scale = getattr(controller.nominal_params, "scale", 1.0)
    drives = [wheel_rate_row(math, table.wheels[i], table.wheels[i].beta, scale)[0] for i in table.driven]
    expected = drives + [0.0] * len(table.steered)
    np.testing.assert_allclose(action, expected, atol=1e-4)


def _hand_problem(robot: str, horizon: int, step: float, weights: tuple, params) -> tuple:
    """The former hand-written problem of the (2,0) or (1,1) robot (docs/math.md), on CasADi: (nlp, bounds maker)."""
    import casadi as ca

    q_p, q_theta, r_v, r_w = weights
    u = ca.SX.sym("u", 2, horizon)
    p = ca.SX.sym("p", 6 * horizon + 1)
    x = y = theta = 0.0
    beta = p[6 * horizon]
    cost, g = 0, []

    def sinc(a):
        return ca.if_else(a == 0, 1.0, ca.sin(a) / ca.if_else(a == 0, 1.0, a))

    for k in range(horizon):
        x_d, y_d, sin_d, cos_d, v_d, w_d = (p[6 * k + i] for i in range(6))
        if robot == "diff_drive":  # V = r (φ̇_R + φ̇_L) / 2, ω = r (φ̇_R − φ̇_L) / (2 L); the exact arc
            r, half_track = params.wheel_radius, params.half_track
            speed, yaw_rate = r * (u[0, k] + u[1, k]) / 2, r * (u[0, k] - u[1, k]) / (2 * half_track)
            chord = step * sinc(yaw_rate * step / 2)
            x = x + speed * chord * ca.cos(theta + yaw_rate * step / 2)
            y = y + speed * chord * ca.sin(theta + yaw_rate * step / 2)
            theta = theta + yaw_rate * step
            turn = yaw_rate
        else:  # V = r φ̇3 cos β, θ̇ = r φ̇3 sin β / L with β = β0 + β̇ t: θ exact, x and y by Simpson's rule
            r, wheelbase = params.wheel_radius, params.wheelbase
            rim, rate = r * u[0, k], u[1, k]
            speed = rim * ca.cos(beta)

            def heading(t, beta=beta, rim=rim, rate=rate, theta=theta, wheelbase=wheelbase):
                return theta + rim / wheelbase * t * ca.sin(beta + rate * t / 2) * sinc(rate * t / 2)

            nodes = [(0.0, 1.0), (step / 2, 4.0), (step, 1.0)]
            x = x + step / 6 * sum(w * rim * ca.cos(beta + rate * t) * ca.cos(heading(t)) for t, w in nodes)
            y = y + step / 6 * sum(w * rim * ca.cos(beta + rate * t) * ca.sin(heading(t)) for t, w in nodes)
            theta, beta = heading(step), beta + rate * step
            turn = rate
            g.append(beta)
        cost += r_v * (speed - v_d) ** 2 + r_w * (turn - w_d) ** 2
        cost += q_p * ((x - x_d) ** 2 + (y - y_d) ** 2) + q_theta * ((ca.cos(theta) - cos_d) ** 2
                                                                     + (ca.sin(theta) - sin_d) ** 2)  # fmt: skip
    return {"x": ca.vec(u), "p": p, "f": cost, "g": ca.vertcat(*g)}


@pytest.mark.parametrize("robot", ["diff_drive", "tricycle"])
@needs_casadi
def test_the_generic_problem_has_the_hand_written_problems_solution(robot):
    """Mid-episode on the seed circle (tracking, V ≈ 1 m/s > 0: the V ≥ 0 constraint inactive), the generic problem's
    plan equals the former hand-written problem's, solved by Ipopt to 1e-10, to the SQP's tolerance (1e-6 on the
    KKT conditions: the plans agree to ~1e-4 rad/s; 1e-3 rad/s of 10–60 rad/s is asserted)."""
    import casadi as ca

    env = _env(robot)
    controller = make_controller("mpc", env)
    (episode,) = rollout(env, controller, episodes=1, seed=0, max_steps=300)
    row = np.asarray(episode.observations[-1], dtype=np.float64)
    fresh = make_controller("mpc", env)
    _, state = fresh.predict(row.astype(np.float32))
    assert fresh.diagnostics[0].success
    plan = state[0].plan
    params = fresh.nominal_params
    nlp = _hand_problem(robot, fresh.horizon, fresh.step, fresh.weights, params)
    beta = [float(row[fresh.layout.index("steering_angle")])] if robot == "tricycle" else [0.0]
    p = np.concatenate([fresh.stage_references(row.astype(np.float32).astype(np.float64)).ravel(), beta])
    solver = ca.nlpsol("hand", "ipopt", nlp, {"print_time": False, "ipopt.print_level": 0, "ipopt.sb": "yes",
                                               "ipopt.tol": 1e-10})  # fmt: skip
    high = np.tile(fresh.action_high, fresh.horizon)
    stops = np.full(nlp["g"].shape[0], 1.4)
    solution = solver(x0=plan, p=p, lbx=-high, ubx=high, lbg=-stops, ubg=stops)
    assert solver.stats()["success"]
    np.testing.assert_allclose(plan, np.asarray(solution["x"]).ravel(), atol=1e-3)
    assert np.max(np.abs(plan)) > 5.0  # a real plan, not zeros


# -- closed loop -------------------------------------------------------------------------------------
@pytest.mark.parametrize("robot", TYPES)
@needs_casadi
def test_every_type_tracks_the_seed_circle_forwards(robot):
    """The seed circle (R = 2 m, 1 m/s; start on the circle with a −π/2 heading error), 20 s, nominal = true plant.

    Bound on the RMS position error, from the start: turning π/2 at the yaw-rate limits of these robots (≥ 7.5 rad/s)
    takes ≤ 0.2 s, over which the reference gains at most V^d · 0.2 s = 0.2 m; an error that then decays within
    0.5 s contributes at most 0.2 m · √(0.5 s / 20 s) = 0.032 m to the RMS, the rest of the circle nothing (the
    model is exact): RMS < 0.03 m. The final error must be the solver's, not the transient's: < 1 mm. Never
    backwards: V ≥ 0 in every observation (the (2,1) robot's too: its castors' first-stage swing bound keeps the
    plant's least-squares fit of its three wheels' rates from backing up at the start; docs/math.md)."""
    env = _env(robot)
    controller = make_controller("mpc", env)
    (episode,) = rollout(env, controller, episodes=1, seed=0)
    metrics = episode_metrics(episode)
    assert not episode.terminated and len(episode.actions) == 2000
    assert metrics["rms_position_error"] < 0.03
    assert metrics["final_position_error"] < 1e-3
    speed = np.asarray(episode.observations)[:, env.unwrapped.task.layout.index("speed")]
    assert speed.min() > -1e-3
    assert controller.failures() <= 2  # the tricycle's first two solves from the seed start stop at 30 iterations


@needs_casadi
def test_one_solve_per_stage_holds_the_plan_in_between():
    env = _env("diff_drive", episode_seconds=0.2)
    controller = make_controller("mpc", env)
    assert controller.solve_every == 5  # Δ / dt = 0.05 / 0.01
    rollout(env, controller, episodes=1, seed=0)
    status = controller.solver_log()["status"][:, 0]
    assert status.tolist() == [SOLVED, HELD, HELD, HELD, HELD] * 4
    assert controller.failures() == 0


@needs_casadi
def test_the_prediction_of_the_rk4_model_converges_at_fourth_order():
    """DoubleSteer-v0 (RK4 on ż, Δ = 0.1 s): the predicted postures for a steering plan; the
    error of n sub-steps against 16 falls as n⁻⁴ (ratio 16 per halving, asserted within 8–32), n = 1 within 1 mm."""
    env = _env("double_steer")
    observation, _ = env.reset(seed=0)
    row = observation.astype(np.float64)
    rng = np.random.default_rng(0)
    controllers = {n: make_controller("mpc", env, substeps=n) for n in (1, 2, 4, 16)}
    plan = np.tile([10.0, 10.0, 0.0, 0.0], controllers[1].horizon) + rng.uniform(-1, 1, 40) * np.tile([3, 3, 2, 2], 10)
    postures = {n: c.predicted_postures(row, plan) for n, c in controllers.items()}
    errors = {n: np.abs(postures[n][:, :2] - postures[16][:, :2]).max() for n in (1, 2, 4)}
    assert 8.0 < errors[1] / errors[2] < 32.0 and 8.0 < errors[2] / errors[4] < 32.0
    assert errors[1] < 1e-3


# -- fallbacks ---------------------------------------------------------------------------------------
class _Broken:
    """A stand-in solver: returns a NaN plan that claims success, or raises like CasADi does."""

    def __init__(self, mode: str, size: int) -> None:
        self.mode, self.size = mode, size

    def __call__(self, *args):
        if self.mode == "raise":
            raise RuntimeError("Error in Function::call for 'mpc' [Sqpmethod]")
        nan = np.full(self.size, np.nan)
        return nan, 0.0, np.zeros(0), nan, np.zeros(0), np.zeros(0)

    def stats(self):
        return {"return_status": "Solve_Succeeded", "success": True, "iter_count": 3}


@pytest.mark.parametrize("mode", ["nan", "raise"])
@needs_casadi
def test_a_failed_solve_applies_the_shifted_previous_plan_and_is_counted(mode):
    env = _env("diff_drive")
    controller = make_controller("mpc", env, solve_every=1)
    observation, _ = env.reset(seed=0)
    actions, state = [], None
    for _ in range(3):
        action, state = controller.predict(observation, state)
        actions.append(action)
        observation, *_ = env.step(action)
    memory = state[0]
    plan = memory.plan.copy()
    memory.solver = _Broken(mode, plan.size)
    for k in range(12):  # 12 periods of 0.01 s: stages 0, 1 and 2 of the 0.05 s plan, made 1 period ago
        action, state = controller.predict(observation, state)
        report = controller.diagnostics[0]
        assert not report.success and report.fallback
        stage = (k + 1) // 5
        np.testing.assert_array_equal(action, plan[2 * stage : 2 * stage + 2].astype(np.float32))
        observation, *_ = env.step(action)
    assert report.status == ("non-finite plan" if mode == "nan" else "error: Error in Function::call for 'mpc' "
                             "[Sqpmethod]")  # fmt: skip
    assert controller.failures() == 12 and controller.failures(0, 5) == 2
    assert controller.solver_log()["status"][:3, 0].tolist() == [SOLVED] * 3


@needs_casadi
def test_a_first_solve_that_fails_applies_its_last_iterate_or_else_the_feed_forward_guess():
    env = _env("tricycle")
    controller = make_controller("mpc", env, max_iterations=1)  # the seed start needs ~20 iterations
    observation, _ = env.reset(seed=0)
    action, state = controller.predict(observation)
    assert controller.diagnostics[0].status == "Maximum_Iterations_Exceeded"
    assert controller.solver_log()["status"][0, 0] == FAILED
    iterate = state[0].warm[0]
    np.testing.assert_array_equal(action, iterate[:2].astype(np.float32))  # feasible: within the bounds
    assert np.all(np.abs(action) <= controller.action_high) and not np.allclose(action, (10.0, 0.0))
    assert action[0] >= 0.0  # V = r φ̇3 cos β ≥ 0: the iterate satisfies the (linear at β = 0) V ≥ 0 constraint
    # A solver that raises leaves no iterate: the feed-forward guess φ̇3 = V^d / (r cos β), β̇ = 0.
    fresh = make_controller("mpc", env)
    _, state = fresh.predict(observation)  # makes the row's memory
    action, _ = fresh.predict(observation, (type(state[0])(solver=_Broken("raise", 40)),))
    np.testing.assert_allclose(action, (1.0 / 0.1, 0.0))


@needs_casadi
def test_the_twist_form_maps_its_plan_through_the_ikm_to_rates_the_plant_turns_into_that_twist():
    """SteerCastor-v0 (the ``"twist"`` form): the inputs (η, β̇) of the first stage become wheel rates by the IKM;
    at trailing castors the plant's own least-squares fit gives back ᵐξ̇ = Σ(β) η (a rigid motion: no fight)."""
    env = _env("steer_castor", trajectory="line")
    controller = make_controller("mpc", env)
    assert controller.mode == "twist" and controller.width == 3
    observation, _ = env.reset(seed=0, options={"pose": (0.0, 0.0, 0.0)})
    row = observation.astype(np.float64)
    robot = env.unwrapped.task.robot
    params = controller.nominal_params
    state = robot.State(0.0, 0.0, 0.0, *(row[controller.layout.index(n)] for n in robot.angle_names))
    for eta in ([0.8, 0.0], [1.0, 0.3], [0.5, -0.2]):  # translation along the steerable wheel [m/s], rotation [rad/s]
        rates = controller.actions_of(np.array([*eta, 0.0]), row, params)
        twist = robot.twist_of(math, state, tuple(rates), params)
        np.testing.assert_allclose(twist, (eta[0], 0.0, eta[1]), atol=2e-3)  # castors move 0.5 dt D ξ̇ in the IKM


@needs_casadi
def test_the_plan_of_a_row_depends_on_its_own_observations_only():
    """One solver per row and episode (qpOASES hot-starts from its last QP): batch rows equal fresh single runs."""
    env = _env("tricycle")
    observation, _ = env.reset(seed=0)
    batch = np.stack([observation * 2.0, observation])
    batched, _ = make_controller("mpc", env).predict(batch)
    single, _ = make_controller("mpc", env).predict(observation)
    np.testing.assert_array_equal(batched[1], single)


# -- bad settings ------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("keywords", "message"),
    [
        ({"horizon": 0}, "horizon must be an integer >= 1, got 0"),
        ({"horizon": 2.5}, "horizon must be an integer >= 1, got 2.5"),
        ({"step": -0.1}, "step must be > 0 s"),
        ({"horizon": 30}, r"horizon \* step must be in \(0, 1\] s, the env's reference preview .* got 1.5"),
        ({"position_weight": -1.0}, r"position_weight must be in \[0, inf\] 1/m\^2, got -1.0"),
        ({"turn_weight": -1e-3}, r"turn_weight must be in \[0, inf\] s\^2/rad\^2"),
        ({"position_weight": 0.0, "heading_weight": 0.0}, "must not both be 0"),
        ({"max_iterations": 0}, "max_iterations must be an integer >= 1"),
        ({"solve_every": 0}, "solve_every must be an integer >= 1"),
        ({"substeps": 0}, "substeps must be an integer >= 1"),
        ({"solver": "snopt"}, r"solver must be one of \['sqp', 'ipopt'\]"),
    ],
)
@needs_casadi
def test_bad_settings_name_the_keyword_value_and_range(keywords, message):
    with pytest.raises(ValueError, match=message):
        make_controller("mpc", _env("diff_drive"), **keywords)


@needs_casadi
def test_an_env_without_the_preview_is_refused_with_the_keyword_to_set():
    with pytest.raises(ValueError, match=r"the mpc controller reads the reference preview.*reference_preview=True"):
        make_controller("mpc", gym.make(ROBOT_ENV_IDS["tricycle"]))


def test_without_casadi_the_error_says_how_to_install_it(monkeypatch):
    monkeypatch.setitem(sys.modules, "casadi", None)  # `import casadi` now raises ImportError
    with pytest.raises(DependencyNotInstalled, match=r'pip install "mobile-envs\[mpc\]"'):
        make_controller("mpc", _env("diff_drive"))


@needs_casadi
def test_act_is_refused_with_the_reason():
    controller = make_controller("mpc", _env("diff_drive"))
    with pytest.raises(NotImplementedError, match="use predict"):
        controller.act(np, controller.nominal_params, {}, ())
    assert "mpc" in CONTROLLERS
