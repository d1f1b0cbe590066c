"""The MPC controller: its problem's known answers, tracking against Lyapunov, fallbacks, bad settings."""

from __future__ import annotations

import importlib.util
import sys

import gymnasium as gym
import numpy as np
import pytest
from controller_runs import ENV_IDS
from gymnasium.error import DependencyNotInstalled

import mobile_envs  # noqa: F401
from agents import make_controller
from agents.mpc import FAILED, HELD, SOLVED
from mobile_envs.kinematics import diff_drive_ikm
from mobile_envs.metrics import episode_metrics
from mobile_envs.params import DiffDriveParams
from mobile_envs.rollout import rollout

needs_casadi = pytest.mark.skipif(
    importlib.util.find_spec("casadi") is None, reason='MPC needs CasADi (pip install "mobile-envs[mpc]")'
)

ROBOTS = ("diff_drive", "tricycle")


def _env(robot: str, **kwargs):
    return gym.make(ENV_IDS[robot], reference_preview=True, **kwargs)


@pytest.mark.parametrize("robot", ROBOTS)
@needs_casadi
def test_on_a_straight_line_from_the_reference_the_plan_is_the_feed_forward(robot):
    """Started on the line at its speed's pose, the optimum tracks it exactly: V = V^d = 1 m/s, no turn."""
    env = _env(robot, trajectory="line")
    controller = make_controller("mpc", env)
    observation, _ = env.reset(seed=0, options={"pose": (0.0, 0.0, 0.0)})
    action, _ = controller.predict(observation)
    assert controller.diagnostics[0].success
    expected = diff_drive_ikm(1.0, 0.0, DiffDriveParams()) if robot == "diff_drive" else (1.0 / 0.1, 0.0)
    np.testing.assert_allclose(action, expected, atol=1e-4)


@pytest.mark.parametrize(("robot", "mpc_rms", "lyapunov_rms"), [("diff_drive", 0.0046, 0.0081),
                                                                 ("tricycle", 0.0154, 0.0393)])  # fmt: skip
@needs_casadi
def test_seed_circle_tracking_beats_lyapunov(robot, mpc_rms, lyapunov_rms):
    """The figures of ``mobile-envs mpc-timing`` (RMS position error of O_m, 20 s), at the default actuator limits
    (3 m/s rim speed since issue 18; with the former 25-30 m/s they were 1.7 / 4.2 mm and 6.9 / 31.1 mm)."""
    env = _env(robot)
    (mpc,) = rollout(env, make_controller("mpc", env), episodes=1, seed=0)
    (lyapunov,) = rollout(env, make_controller("lyapunov", env), episodes=1, seed=0)
    assert episode_metrics(mpc)["rms_position_error"] == pytest.approx(mpc_rms, abs=2e-4)
    assert episode_metrics(lyapunov)["rms_position_error"] == pytest.approx(lyapunov_rms, abs=1e-4)
    assert episode_metrics(mpc)["rms_position_error"] < episode_metrics(lyapunov)["rms_position_error"]
    assert episode_metrics(mpc)["final_position_error"] < 5e-4  # 0.3 mm: the plan is held over each 0.05 s stage


@needs_casadi
def test_one_solve_per_stage_holds_the_plan_in_between():
    env = _env("diff_drive", episode_seconds=0.2)
    controller = make_controller("mpc", env)
    assert controller.solve_every == 5  # Δ / dt = 0.05 / 0.01
    rollout(env, controller, episodes=1, seed=0)
    status = controller.solver_log()["status"][:, 0]
    assert status.tolist() == [SOLVED, HELD, HELD, HELD, HELD] * 4
    assert controller.failures() == 0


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
    # A solver that raises leaves no iterate: the feed-forward guess φ̇3 = V^d / (r cos β), β̇ = 0.
    fresh = make_controller("mpc", env)
    _, state = fresh.predict(observation)  # makes the row's memory
    action, _ = fresh.predict(observation, (type(state[0])(solver=_Broken("raise", 40)),))
    np.testing.assert_allclose(action, (1.0 / 0.1, 0.0))


@needs_casadi
def test_the_plan_of_a_row_depends_on_its_own_observations_only():
    """One solver per row and episode (qpOASES hot-starts from its last QP): batch rows equal fresh single runs."""
    env = _env("tricycle")
    observation, _ = env.reset(seed=0)
    batch = np.stack([observation * 2.0, observation])
    batched, _ = make_controller("mpc", env).predict(batch)
    single, _ = make_controller("mpc", env).predict(observation)
    np.testing.assert_array_equal(batched[1], single)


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
        make_controller("mpc", gym.make(ENV_IDS["tricycle"]))


def test_without_casadi_the_error_says_how_to_install_it(monkeypatch):
    monkeypatch.setitem(sys.modules, "casadi", None)  # `import casadi` now raises ImportError
    with pytest.raises(DependencyNotInstalled, match=r'pip install "mobile-envs\[mpc\]"'):
        make_controller("mpc", _env("diff_drive"))


@needs_casadi
def test_act_is_refused_with_the_reason():
    controller = make_controller("mpc", _env("diff_drive"))
    with pytest.raises(NotImplementedError, match="use predict"):
        controller.act(np, controller.nominal_params, {}, ())
