"""`mobile-envs robustness`: the grid, the statistics, independent blocks, and the quick run's files."""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest

from baselines import robots, robustness
from baselines.benchmark import CONTROLLERS, controllers_for
from baselines.cli import main
from baselines.robots import BENCHMARK_ROBOTS
from baselines.robustness import AXES, Block
from baselines.scenarios import SEED

pytest.importorskip("matplotlib")


def test_the_grid_is_the_issues():
    assert AXES["plant_scale"].values == (-0.3, -0.2, -0.1, -0.05, 0.0, 0.05, 0.1, 0.2, 0.3)
    assert AXES["motor_time_constant"].values == (0.0, 0.02, 0.05, 0.1, 0.2)
    assert AXES["action_delay"].values == (0, 1, 2, 4)
    assert AXES["wheel_slip"].values == (0.0, 0.02, 0.05, 0.1)
    work = robustness.blocks()
    # robots × points × controllers: the benchmark's list but MPC and the rows over seeds, each where it drives
    # (baselines.robots.drives: every law and PPO on all five types)
    per_robot = {robot: controllers_for(robot, robustness.DEFAULT_CONTROLLERS) for robot in BENCHMARK_ROBOTS}
    assert len(work) == 22 * sum(len(names) for names in per_robot.values())
    assert list(dict.fromkeys(b.robot for b in work)) == list(BENCHMARK_ROBOTS)
    driving = {c for c in CONTROLLERS if any(robots.drives(r, c) for r in BENCHMARK_ROBOTS)}  # rows over seeds:
    assert {b.controller for b in work} == driving - {"mpc", *robots.LEARNED_ROWS}  # PPO included, not by default
    assert {b.robot for b in work if b.controller == "stanley"} == set(BENCHMARK_ROBOTS)
    assert {b.robot for b in work if b.controller == "ppo"} == set(BENCHMARK_ROBOTS)
    assert robustness.EPISODES >= 16


def test_a_point_is_the_random_scenario_with_one_plant_keyword():
    kwargs = robustness.point_scenario("action_delay", 2).kwargs_for("tricycle")
    assert kwargs == {"episode_seconds": 20.0, "trajectory": "random", "initial_error": (0.2, 0.3), "action_delay": 2}
    assert isinstance(kwargs["action_delay"], int)
    assert robustness.AXES["plant_scale"].shown(-0.1) == "−10 %"
    assert robustness.AXES["motor_time_constant"].shown(0.05) == "0.05 s"


def test_cvar_is_the_mean_of_the_worst_half():
    assert robustness.cvar([1.0, 4.0, 2.0, 3.0]) == pytest.approx(3.5)
    assert robustness.cvar([1.0, 2.0, 3.0]) == pytest.approx(2.5)  # ceil(1.5) = 2 worst
    assert robustness.cvar([5.0]) == 5.0
    assert robustness.cvar([1.0, 2.0, 3.0], alpha=1.0) == pytest.approx(2.0)
    with pytest.raises(ValueError, match=r"alpha must be in \(0, 1\], got 0"):
        robustness.cvar([1.0], alpha=0)


def test_a_row_is_what_the_evaluation_computes_and_does_not_depend_on_its_group():
    """The row of one block, run alone or beside another controller, against `evaluate` of the same episodes."""
    from baselines.evaluate import evaluate

    lyapunov = Block("diff_drive", "action_delay", 1, "lyapunov")
    alone = robustness.run_blocks([lyapunov], episodes=3, episode_seconds=2.0)[0]
    grouped = robustness.run_blocks([Block("diff_drive", "action_delay", 1, "static"), lyapunov], episodes=3,
                                    episode_seconds=2.0)[1]  # fmt: skip
    for key in ("rms_position_error", "cvar_rms_position_error", "failure_rate", "rms_heading_error"):
        assert alone[key] == grouped[key]
    _, metrics = evaluate("mobile_envs/DiffDrive-v0", "lyapunov", episodes=3, seed=SEED, trajectory="random",
                          initial_error=(0.2, 0.3), action_delay=1, episode_seconds=2.0)  # fmt: skip
    rms = [m["rms_position_error"] for m in metrics]
    assert alone["rms_position_error"] == pytest.approx(np.mean(rms), rel=1e-12)
    assert alone["cvar_rms_position_error"] == pytest.approx(np.mean(sorted(rms)[1:]), rel=1e-12)
    assert alone["rms_heading_error"] == pytest.approx(np.mean([m["rms_heading_error"] for m in metrics]), rel=1e-12)
    assert alone["failure_rate"] == 0.0


def test_a_delay_of_four_periods_destabilises_the_lyapunov_law():
    """A 40 ms command delay against K_θ = 44.8 s⁻¹, too fast a heading loop for it, with actuators that do not
    saturate (max_wheel_speed = 500 rad/s, the former limit: at the 3 m/s default the clipped turn rate slows the
    loop and hides the delay margin). The sweep's delay row is the env with that ``action_delay``."""
    import gymnasium as gym

    from agents import make_controller
    from mobile_envs.metrics import episode_metrics
    from mobile_envs.rollout import rollout

    rms = []
    for delay in (0, 4):
        env = gym.make("mobile_envs/DiffDrive-v0", trajectory="seed-circle", episode_seconds=3.0,
                       action_delay=delay, max_wheel_speed=500.0)  # fmt: skip
        (episode,) = rollout(env, make_controller("lyapunov", env), seed=0)
        rms.append(episode_metrics(episode)["rms_position_error"])
    assert rms[1] > 2.5 * rms[0]
    rows = robustness.run_blocks([Block("diff_drive", "action_delay", 4, "lyapunov")], episodes=1,
                                 episode_seconds=1.0)  # fmt: skip
    assert rows[0]["episodes"] == 1 and math.isfinite(rows[0]["rms_position_error"])


def _row(axis, value, controller, cvar_value, failure=0.0, robot="diff_drive"):
    return {"robot": robot, "axis": axis, "value": value, "controller": controller, "episodes": 2,
            "rms_position_error": 0.8 * cvar_value, "cvar_rms_position_error": cvar_value, "failure_rate": failure,
            "rms_heading_error": 0.1, "per_episode": []}  # fmt: skip


def test_the_target_check_covers_the_near_nominal_points_only():
    rows = [
        _row("plant_scale", 0.1, "ppo", 0.010), _row("plant_scale", 0.1, "lyapunov", 0.020),
        _row("plant_scale", 0.2, "ppo", 0.050), _row("plant_scale", 0.2, "lyapunov", 0.020),
        _row("action_delay", 1, "ppo", 0.030), _row("action_delay", 1, "dynamic", 0.029),
        _row("wheel_slip", 0.02, "ppo", 0.5), _row("wheel_slip", 0.02, "dynamic", 0.01),
    ]  # fmt: skip
    checks = robustness.target_check(rows)
    assert [(c["axis"], c["value"], c["met"]) for c in checks] == [("plant_scale", 0.1, True),
                                                                   ("action_delay", 1, False)]  # fmt: skip
    assert checks[1]["best_controller"] == "dynamic"
    text = robustness.render_target(checks)
    assert "diff_drive: met at 1 of 2 points." in text and "| 1.03 | no |" in text


def test_the_degradation_figure_lists_an_off_scale_controller(tmp_path):
    from baselines.figures import plot_degradation

    rows = [_row("wheel_slip", v, c, x, failure=f) for v, c, x, f in (
        (0.0, "static", 0.15, 0.0), (0.1, "static", 0.16, 0.0), (0.0, "ppo", 0.01, 0.0), (0.1, "ppo", 0.03, 0.5),
        (0.0, "lyapunov", 0.02, 0.0), (0.1, "lyapunov", 0.2, 0.0))]  # fmt: skip
    path = plot_degradation(rows, "wheel slip s [%]", 100.0, "test", tmp_path / "f.png")
    assert path.stat().st_size > 10_000


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("robustness")
    assert main(["robustness", "--quick", "--out", str(out), "--no-progress"]) == 0
    return out


@pytest.mark.slow  # the whole --quick sweep (a minute on 2 cores); test_a_small_sweep_writes_... is its fast stand-in
def test_the_quick_run_writes_tables_csv_json_and_one_figure_per_robot_and_axis(quick_run):
    text = (quick_run / "robustness.md").read_text()
    assert text.count("\n|---|") == 1 + len(BENCHMARK_ROBOTS) * len(AXES)  # the target check, one table per robot, axis
    with (quick_run / "metrics.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == len(robustness.blocks(quick=True))
    document = json.loads((quick_run / "metrics.json").read_text())
    assert all(len(row["per_episode"]) == robustness.QUICK_EPISODES * row.get("seeds", 1) for row in document["rows"])
    assert {c["axis"] for c in document["target"]} == {"plant_scale", "motor_time_constant", "action_delay"}
    for row in document["rows"]:
        assert 0.0 <= row["failure_rate"] <= 1.0 and row["cvar_rms_position_error"] >= row["rms_position_error"]
        assert math.isfinite(row["rms_heading_error"])
    figures = sorted(p.name for p in (quick_run / "figures").glob("*.png"))
    assert figures == sorted(f"{robot}_{axis}.png" for robot in BENCHMARK_ROBOTS for axis in AXES)


def test_bad_counts_are_one_line_errors(capsys):
    assert main(["robustness", "--episodes", "0", "--no-figures"]) == 2
    expected = "mobile-envs robustness: error: --episodes must be an integer in [1, 256], got 0"
    assert capsys.readouterr().err.strip() == expected


def test_tuned_rows_join_the_sweep_with_gains_both(tmp_path):
    """``--gains both`` adds ``NAME (tuned)`` rows beside the report's gains; the default keeps the report's only."""
    from baselines import cli

    out = tmp_path / "sweep"
    argv = ["robustness", "--quick", "--robots", "diff_drive", "--axes", "wheel_slip", "--controllers", "lyapunov",
            "ppo", "--gains", "both", "--episodes", "1", "--jobs", "1", "--no-progress", "--out", str(out)]  # fmt: skip
    assert cli.main(argv) == 0
    import json

    rows = json.loads((out / "metrics.json").read_text())["rows"]
    assert {row["controller"] for row in rows} == {"lyapunov", "lyapunov (tuned)", "ppo"}
    tuned = [row["rms_position_error"] for row in rows if row["controller"] == "lyapunov (tuned)"]
    report = [row["rms_position_error"] for row in rows if row["controller"] == "lyapunov"]
    assert tuned != report  # other gains, other errors
    assert (out / "figures" / "diff_drive_wheel_slip.png").is_file()


def test_the_sweep_reports_progress_under_its_own_name(capsys):
    work = robustness.blocks(["diff_drive"], ["action_delay"], ["static"], quick=True)
    rows = robustness.run_blocks(work, episodes=1, episode_seconds=0.5, progress=True)
    assert len(rows) == len(work) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert [line.split(" diff_drive")[0] for line in lines] == ["robustness: 1/2", "robustness: 2/2"]
    assert all("wrong_way" in row and "wrong_way_rate" in row for row in rows)


def test_a_small_sweep_writes_tables_csv_json_and_one_figure_per_axis(tmp_path):
    """The quick run's checks on one robot and two axes (the fast stand-in of the slow test above): the points of
    both axes run as rows of one vector env per group (baselines.benchmark.scenario_groups)."""
    out = tmp_path / "sweep"
    axes = ["plant_scale", "action_delay"]
    argv = ["robustness", "--quick", "--robots", "omni", "--axes", *axes, "--episodes", "2", "--no-progress",
            "--out", str(out)]  # fmt: skip
    assert main(argv) == 0
    text = (out / "robustness.md").read_text()
    assert text.count("\n|---|") == 1 + len(axes)  # the target check, one table per axis
    with (out / "metrics.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    work = robustness.blocks(["omni"], axes, robustness.DEFAULT_CONTROLLERS, quick=True)
    assert [(r["axis"], float(r["value"]), r["controller"]) for r in rows] == [(b.axis, b.value, b.controller)
                                                                                for b in work]  # fmt: skip
    document = json.loads((out / "metrics.json").read_text())
    assert all(len(row["per_episode"]) == 2 * row.get("seeds", 1) for row in document["rows"])  # × seeds if learned
    assert {c["axis"] for c in document["target"]} == set(axes)
    for row in document["rows"]:
        assert 0.0 <= row["failure_rate"] <= 1.0 and row["cvar_rms_position_error"] >= row["rms_position_error"]
    zero = {row["controller"]: row["per_episode"] for row in document["rows"] if row["value"] == 0}
    assert len(zero) == len(controllers_for("omni", robustness.DEFAULT_CONTROLLERS))  # the two zero points: one run
    assert sorted(p.name for p in (out / "figures").glob("*.png")) == [f"omni_{axis}.png" for axis in sorted(axes)]
    absent = [c for c in robustness.DEFAULT_CONTROLLERS if c not in controllers_for("omni", CONTROLLERS)]
    if absent:  # a law that does not drive the robot says why (agents.why_not)
        assert "Not run on omni: " in text


def test_the_target_per_training_seed_counts_each_seeds_own_episodes():
    """Two target points; the law's CVaR 0.10 m at both. Seed 0's episodes (0.05, 0.07) beat it at both points,
    seed 1's (0.2, 0.3) at neither; a worse PPO row and a wrong-way law do not count as the law to beat."""

    def row(controller, value, cvar, **extra):
        return {"robot": "diff_drive", "axis": "plant_scale", "value": value, "controller": controller,
                "cvar_rms_position_error": cvar, "wrong_way": False, **extra}  # fmt: skip

    episodes = [{"rms_position_error": e, "training_seed": s} for s, e in ((0, 0.05), (0, 0.07), (1, 0.2), (1, 0.3))]
    rows = []
    for value in (0.0, 0.05):
        rows += [row("static", value, 0.10), row("ppo", value, 0.01), row("lyapunov", value, 0.001, wrong_way=True),
                 row("ppo-jax", value, 0.25, training_seeds=[0, 1], per_episode=episodes)]  # fmt: skip
    found = robustness.seed_targets(rows)
    assert [(f["seed"], f["met"], f["points"]) for f in found] == [(0, 2, 2), (1, 0, 2)]
    assert "0 of 2" in robustness.render_seed_targets(found)
