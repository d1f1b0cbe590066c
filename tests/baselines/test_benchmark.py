"""`mobile-envs benchmark --quick` end to end: files, numbers recomputed, figures, determinism."""

from __future__ import annotations

import json
import math

import gymnasium as gym
import numpy as np
import pytest

from baselines import benchmark
from baselines.cli import main
from baselines.evaluate import make_policy
from baselines.robots import BENCHMARK_ROBOTS
from baselines.scenarios import QUICK_SUITE, ROBOT_ENV_IDS, SEED
from mobile_envs.metrics import episode_metrics
from mobile_envs.rollout import rollout


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("benchmark")
    assert main(["benchmark", "--quick", "--out", str(out), "--no-progress"]) == 0
    return out


@pytest.mark.slow  # the whole --quick run (a minute on 2 cores); the fast tests below check the same on a small run
def test_every_promised_file_exists(quick_run):
    for name in ("leaderboard.md", "metrics.csv", "metrics.json", "figures/rms_bars.png"):
        assert (quick_run / name).stat().st_size > 0, name
    labels = benchmark.controller_labels(benchmark.CONTROLLERS)  # the report's gains and the tuned ones
    assert labels == ["static", "static (tuned)", "dynamic", "dynamic (tuned)", "hybrid", "hybrid (tuned)",
                      "lyapunov", "lyapunov (tuned)", "mpc", "mpc (tuned)", "pure_pursuit", "pure_pursuit (tuned)",
                      "stanley", "stanley (tuned)", "ppo", "ppo-jax", "sac-jax"]  # fmt: skip
    for robot in BENCHMARK_ROBOTS:  # the five types, (3,0) to (1,2); "wheeled" (any table) is no row
        assert "ppo" in benchmark.controllers_for(robot, labels)
        for label in benchmark.controllers_for(robot, labels):
            for kind in ("trajectory", "errors"):
                assert (quick_run / "figures" / f"{robot}_{benchmark.figure_slug(label)}_{kind}.png").is_file()
    for robot in BENCHMARK_ROBOTS:  # a row that does not drive a robot (e.g. no shipped seeds) has no figure of it
        for label in set(labels) - set(benchmark.controllers_for(robot, labels)):
            assert not (quick_run / "figures" / f"{robot}_{benchmark.figure_slug(label)}_trajectory.png").exists()
    rows = json.loads((quick_run / "metrics.json").read_text())["rows"]
    cases = {(r["robot"], r["scenario"], r["controller"]) for r in rows}
    assert cases == {(r, s.name, c) for r in BENCHMARK_ROBOTS for s in QUICK_SUITE
                     for c in benchmark.controllers_for(r, labels)}  # fmt: skip
    assert [r["robot"] for r in rows if (r["scenario"], r["controller"]) == ("seed-circle", "ppo")] == list(
        BENCHMARK_ROBOTS)  # in Campion's order
    assert all(row["solver_failures"] >= 0 for row in rows if row["controller"] == "mpc")
    assert "solver_failures" not in next(row for row in rows if row["controller"] == "lyapunov")
    header = (quick_run / "metrics.csv").read_text().splitlines()[0].split(",")
    assert {"robot", "scenario", "controller", "rms_position_error", "rms_heading_error"} <= set(header)


@pytest.mark.slow  # the whole --quick run (a minute on 2 cores); the fast tests below check the same on a small run
@pytest.mark.parametrize(
    ("robot", "scenario", "controller", "gains"),
    [("tricycle", "seed-circle+10%", "lyapunov", "report"), ("diff_drive", "seed-circle", "hybrid (tuned)", "tuned"),
     ("diff_drive", "seed-circle-10%", "ppo", "report"), ("tricycle", "seed-circle", "mpc", "report"),
     ("diff_drive", "seed-circle+10%", "pure_pursuit", "report"), ("omni", "seed-circle", "ppo", "report"),
     ("steer_castor", "seed-circle-10%", "ppo", "report"), ("double_steer", "seed-circle+10%", "ppo", "report")],
)  # fmt: skip
def test_a_cell_is_what_the_evaluation_computes(quick_run, robot, scenario, controller, gains):
    check_cell(quick_run, robot, scenario, controller, gains, benchmark.QUICK_SECONDS)


def check_cell(out, robot, scenario, controller, gains, seconds):
    """Recompute one cell on its own env (one controller, no mixing; the plain observation for the laws without
    the preview) and compare: the preview's extra entries change nothing for them, PPO gets its plain observation."""
    from agents import PREVIEW_CONTROLLERS

    item = next(s for s in QUICK_SUITE if s.name == scenario)
    from baselines.ppo_agent import observation_kwargs

    options = {"reference_preview": True} if controller in PREVIEW_CONTROLLERS else {}
    if controller == "ppo":  # the observation the shipped agent was trained on
        options = observation_kwargs(None, robot)
    kwargs = {**item.kwargs_for(robot, seconds), **options}
    if robot == "steer_castor":  # its driven castors amplify the float/numpy rounding difference of the single
        # env (docs/math.md, "Driven castors": measured 0.0536 against 0.0544 m here), so the cell is checked
        # against the same kernel path: the native vector env of one sub-env (evaluate --vector)
        env = gym.make_vec(ROBOT_ENV_IDS[robot], num_envs=1, vectorization_mode="vector_entry_point", **kwargs)
    else:
        env = gym.make(ROBOT_ENV_IDS[robot], **kwargs)
    tuned = {"gains": "tuned"} if gains == "tuned" else {}
    policy = make_policy(controller.removesuffix(benchmark.TUNED_SUFFIX), env, **tuned)
    (episode,) = rollout(env, policy, episodes=1, seed=SEED)
    expected = episode_metrics(episode)["rms_position_error"]
    rows = json.loads((out / "metrics.json").read_text())["rows"]
    row = next(r for r in rows if (r["robot"], r["scenario"], r["controller"]) == (robot, scenario, controller))
    assert row["rms_position_error"] == pytest.approx(expected, rel=1e-9)
    leaderboard = (out / "leaderboard.md").read_text()
    table = leaderboard.split(f"**{robot}**, RMS position error")[1].split("\n\n")[1].splitlines()
    column = table[0].split(" | ").index(scenario)
    cells = next(row for row in table if row.startswith(f"| {controller} |")).split(" | ")
    dagger = " †" if row["wrong_way"] else ""  # a wrong-way row's cells carry the dagger (baselines.direction)
    assert cells[column].strip("* |") == f"{expected:.4f}{dagger}"


@pytest.mark.slow  # the whole --quick run (a minute on 2 cores); the fast tests below check the same on a small run
def test_figures_are_real_images_with_content(quick_run):
    check_figures(quick_run, len(BENCHMARK_ROBOTS))


def check_figures(out, robots):
    from matplotlib.image import imread

    from baselines.figures import bar_figure_size, profile_figure_size

    bars = round(100 * bar_figure_size(robots)[1])  # 2 + 3 in per robot panel, 100 dpi
    assert bars == 100 * (2 + 3 * robots)
    learned = {r["robot"] for r in json.loads((out / "metrics.json").read_text())["rows"] if "training_seeds" in r}
    profile = (round(100 * profile_figure_size(len(learned))[1]), 1000)  # a panel per robot with rows over seeds
    sizes = {"trajectory": (600, 800), "errors": (800, 800), "bars": (bars, 1000), "profile": profile}  # (h, w) [px]
    for path in sorted((out / "figures").glob("*.png")):
        image = imread(path)
        assert image.shape[:2] == sizes[path.stem.split("_")[-1]], path.name
        pixels = image[::2, ::2, :3].reshape(-1, 3)  # every 4th pixel: np.unique on all of them is slow
        assert pixels.std() > 0.05, path.name  # not a blank canvas
        assert len(np.unique(np.round(pixels, 2), axis=0)) > 20, path.name
        assert (pixels.min(axis=1) < 0.5).mean() > 0.005, path.name  # enough dark (drawn) pixels


@pytest.mark.slow  # the whole --quick run (a minute on 2 cores); the fast tests below check the same on a small run
def test_the_same_seed_gives_the_same_table(quick_run, tmp_path):
    """Also with one process instead of the fixture's two workers: the split does not change a number."""
    assert main(["benchmark", "--quick", "--out", str(tmp_path), "--no-progress", "--no-figures", "--jobs", "1"]) == 0
    assert (tmp_path / "leaderboard.md").read_text() == (quick_run / "leaderboard.md").read_text()
    assert (tmp_path / "metrics.json").read_text() == (quick_run / "metrics.json").read_text()


def test_leaderboard_bolds_the_best_of_each_column():
    rows = [
        {"robot": "diff_drive", "scenario": "s", "controller": c, "rms_position_error": p, "rms_heading_error": h}
        for c, p, h in (("a", 0.2, 0.1), ("b", 0.1, math.nan))
    ]
    text = benchmark.render_leaderboard(rows)
    assert "| b | **0.1000** |" in text and "| a | 0.2000 |" in text and "| b | — |" in text


def test_progress_is_one_line_per_finished_run_off_a_terminal():
    import io

    stream = io.StringIO()  # not a TTY, like a log file
    progress = benchmark.Progress(3, enabled=True, stream=stream)
    for robot, scenario in (("tricycle", "random"), ("diff_drive", "seed-circle"), ("tricycle", "seed-stop")):
        progress.finished(robot, scenario)
    progress.close()
    lines = stream.getvalue().splitlines()
    assert [line.split(" (")[0] for line in lines] == [
        "benchmark: 1/3 tricycle random done",
        "benchmark: 2/3 diff_drive seed-circle done",
        "benchmark: 3/3 tricycle seed-stop done",
    ]
    silent = io.StringIO()
    quiet = benchmark.Progress(1, enabled=False, stream=silent)
    quiet.finished("diff_drive", "random")
    assert silent.getvalue() == ""


def test_error_figures_explain_the_static_offset():
    from baselines.figures import offset_note

    env = gym.make(ROBOT_ENV_IDS["diff_drive"], episode_seconds=2.0)
    (static,) = rollout(env, make_policy("static", env), seed=0)
    (lyapunov,) = rollout(env, make_policy("lyapunov", env), seed=0)
    assert "0.15 m from $O_m$" in offset_note(static)  # d = 0.15 m, measured from the episode
    assert offset_note(lyapunov) is None


def test_the_plant_scenarios_scale_the_true_robot_not_the_model():
    """plant+10 % is plant_scale = 0.1; for the (2,0) robot that is exactly the IKM error 1/1.1 − 1
    (V = 1.1 V_c, ω = ω_c) while nothing saturates (the IKM error's commands are 1.1× larger in rad/s, so the
    3 m/s default limit would clip them first: the comparison runs at the former 500 rad/s)."""
    from agents import make_controller
    from baselines.scenarios import scenario
    from mobile_envs.rollout import rollout

    kwargs = scenario("plant+10%").kwargs_for("tricycle")
    assert kwargs["plant_scale"] == 0.1 and "model_error" not in kwargs and "wheel_radius" not in kwargs
    assert scenario("plant-10%").kwargs_for("diff_drive")["plant_scale"] == -0.1
    episodes = []
    for extra in ({"plant_scale": 0.1}, {"model_error": 1 / 1.1 - 1}):
        env = gym.make("mobile_envs/DiffDrive-v0", trajectory="seed-circle", episode_seconds=2.0,
                       max_wheel_speed=500.0, **extra)  # fmt: skip
        episodes.append(rollout(env, make_controller("lyapunov", env))[0])
    np.testing.assert_allclose(episodes[0].position_error, episodes[1].position_error, atol=1e-9)
    assert np.max(np.abs(episodes[0].position_error[-1])) > 1e-3  # and the error is there to compare


def test_without_casadi_the_default_leaves_mpc_out_and_asking_for_it_is_a_named_error(monkeypatch, capsys):
    import importlib.util

    from gymnasium.error import DependencyNotInstalled

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None if name == "casadi" else real(name, *a))
    assert "mpc" not in benchmark.available_controllers(None, "benchmark")
    assert "MPC left out, CasADi is not installed" in capsys.readouterr().err
    with pytest.raises(DependencyNotInstalled, match=r"mobile-envs\[mpc\]"):
        benchmark.available_controllers(["lyapunov", "mpc"], "benchmark")
    assert benchmark.available_controllers(["lyapunov"], "benchmark") == ["lyapunov"]


def _per_episode(rows):
    """Per (scenario, controller), the episodes' metrics, NaN (an undefined metric) as the string "nan" so that
    ``==`` compares them too."""
    return {(row["scenario"], row["controller"]): [{key: "nan" if value != value else value for key, value in
            episode.items()} for episode in row["per_episode"]] for row in rows}  # fmt: skip


def test_scenarios_grouped_in_one_vector_env_give_the_episodes_they_give_alone():
    """The batched evaluation (``scenario_groups``: scenarios that differ in the model error or the plant values as
    rows of one vector env, the plant effects of all of them on) against each scenario in its own env, as the
    benchmark ran them before: every metric of every episode equal (``==``: the rows with a zero effect get the
    same bits, the laws' one-episode rows still run on floats, PPO's rows in batches as alone)."""
    from baselines.robustness import point_scenario
    from baselines.scenarios import scenario

    items = [scenario(name) for name in ("seed-circle", "seed-circle+10%", "plant-10%")]
    items += [point_scenario(axis, value) for axis, value in (("plant_scale", 0.0), ("motor_time_constant", 0.05),
              ("action_delay", 2), ("wheel_slip", 0.0), ("action_delay", 1))]  # fmt: skip
    labels = ("static", "hybrid (tuned)", "ppo")
    groups = benchmark.scenario_groups("tricycle", items, 2, labels, 0.5)
    assert [[item.name for item in group] for group in groups] == [
        ["seed-circle", "seed-circle+10%", "plant-10%"],
        ["plant_scale=0", "motor_time_constant=0.05", "action_delay=2", "wheel_slip=0", "action_delay=1"],
    ]
    grouped = [row for group in groups for row in benchmark._run_group(("tricycle", 2, group, labels, 0.5))[0]]
    alone = [row for item in items for row in benchmark._run_scenario(("tricycle", 2, item, labels, 0.5))[0]]
    assert _per_episode(grouped) == _per_episode(alone)
    assert len(grouped) == len(items) * len(labels)
    by_name = _per_episode(grouped)  # equal keywords are the same episodes (run once, copied)
    assert by_name[("plant_scale=0", "static")] == by_name[("wheel_slip=0", "static")]
    assert by_name[("seed-circle", "static")] != by_name[("seed-circle+10%", "static")]  # each row its own ε


def test_a_group_is_cut_at_max_rows_and_keeps_suite_order():
    from baselines.scenarios import SUITE

    groups = benchmark.scenario_groups("diff_drive", SUITE, 8, ("static", "ppo"), None, max_rows=8)
    names = [item.name for group in groups for item in group]
    assert sorted(names, key=[s.name for s in SUITE].index) == [s.name for s in SUITE]  # each scenario once
    assert max(sum(item.episodes(8) * 2 for item in group) for group in groups) == 16  # one scenario at least
    assert ("seed-circle", "seed-circle+10%", "seed-circle-10%", "plant+10%") == tuple(i.name for i in groups[0])


def test_block_parts_batch_what_is_batch_invariant():
    # one-episode scenarios alone (floats), the others' rows merged (laws) or kept apart below PPO_BATCH (PPO)
    assert benchmark._block_parts(12, [0, 1, 2, 10, 12], 2) == [0, 1, slice(2, 12)]
    assert benchmark._block_parts(12, [0, 1, 2, 10, 12], benchmark.PPO_BATCH) == [0, 1, slice(2, 10), slice(10, 12)]
    parts = benchmark._block_parts(40, [0, 16, 17, 40], 16)
    assert parts[0] == 16 and parts[1].tolist() == [*range(16), *range(17, 40)]
    assert benchmark._block_parts(1, None, 2) == [0]


def test_a_law_that_does_not_drive_the_robot_says_why_in_its_row():
    rows = [{"robot": robot, "scenario": "s", "controller": c, "rms_position_error": 0.1, "rms_heading_error": 0.2}
            for robot, controllers in (("wheeled", ("static",)), ("tricycle", ("static", "ppo")))
            for c in controllers]  # fmt: skip
    wheeled = benchmark.render_leaderboard(rows).split("**tricycle**")[0]
    assert "| ppo | not run: no shipped PPO agent for this robot |" in wheeled
    assert "| static | **0.1000** |" in wheeled
    assert benchmark.why_not_row("tricycle", "stanley") is None and benchmark.why_not_row("omni", "stanley") is None
    no_gains = "no tuned gains for this robot in agents/tuned_gains.yml"
    assert benchmark.why_not_row("wheeled", "static (tuned)") == no_gains
    assert benchmark.why_not_row("omni", "ppo") is None
    assert benchmark.why_not_row("omni", "unknown") is None


SMALL_ROBOTS = ("omni", "tricycle")
SMALL_SECONDS = 1.0  # [s]
SMALL_SUITE = tuple(s for s in QUICK_SUITE if s.name != "seed-circle-10%")  # seed circle, +10 %, random


def small_labels():
    return benchmark.controller_labels(benchmark.available_controllers(None, "benchmark"))


@pytest.fixture(scope="module")
def small_run(tmp_path_factory):
    """The fast stand-in of ``quick_run``: two robots, three scenarios of the quick suite, 1 s episodes, through the
    code the command runs (``run_benchmark`` on two workers, ``write_outputs`` with the figures)."""
    out = tmp_path_factory.mktemp("small")
    result = benchmark.run_benchmark(episodes=2, suite=SMALL_SUITE, controllers=small_labels(), robots=SMALL_ROBOTS,
                                     episode_seconds=SMALL_SECONDS, jobs=2)  # fmt: skip
    assert not result["failures"] and not result["interrupted"]
    figures = {key: episode for key, episode in result["figures"].items() if key[0] == "omni"}  # one robot's: fast
    benchmark.write_outputs({**result, "figures": figures}, out)
    return out, result


def test_a_small_run_writes_every_promised_file(small_run):
    out, _ = small_run
    for name in ("leaderboard.md", "metrics.csv", "metrics.json", "figures/rms_bars.png"):
        assert (out / name).stat().st_size > 0, name
    labels = small_labels()
    for robot in SMALL_ROBOTS[:1]:  # the fixture draws one robot's figures
        for label in benchmark.controllers_for(robot, labels):
            for kind in ("trajectory", "errors"):
                assert (out / "figures" / f"{robot}_{benchmark.figure_slug(label)}_{kind}.png").is_file()
    rows = json.loads((out / "metrics.json").read_text())["rows"]
    expected = [(r, s.name, c) for r in SMALL_ROBOTS for s in SMALL_SUITE for c in benchmark.controllers_for(r, labels)]
    assert [(r["robot"], r["scenario"], r["controller"]) for r in rows] == expected  # suite order, whatever the groups
    seeds = {(r["robot"], r["controller"]): r.get("seeds", 1) for r in rows}  # a row over seeds: each seed's
    assert all(len(r["per_episode"]) == (2 if r["scenario"] == "random" else 1) * seeds[(r["robot"], r["controller"])]
               for r in rows)  # episodes  # fmt: skip
    assert all(row["solver_failures"] >= 0 for row in rows if row["controller"] == "mpc")
    assert "solver_failures" not in next(row for row in rows if row["controller"] == "lyapunov")
    header = (out / "metrics.csv").read_text().splitlines()[0].split(",")
    assert {"robot", "scenario", "controller", "rms_position_error", "rms_heading_error"} <= set(header)
    board = (out / "leaderboard.md").read_text()  # every law drives both robots (agents.why_not); the rows over
    assert all("not run: no shipped" in line for line in board.splitlines() if "not run" in line)  # seeds: if shipped


@pytest.mark.parametrize(
    ("robot", "scenario", "controller", "gains"),
    [("tricycle", "seed-circle+10%", "lyapunov", "report"), ("tricycle", "seed-circle", "hybrid (tuned)", "tuned"),
     ("tricycle", "seed-circle+10%", "static", "report"), ("omni", "seed-circle+10%", "ppo", "report"),
     ("tricycle", "seed-circle", "mpc", "report"), ("omni", "seed-circle", "static (tuned)", "tuned")],
)  # fmt: skip
def test_a_small_run_cell_is_what_the_evaluation_computes(small_run, robot, scenario, controller, gains):
    if controller == "mpc":
        pytest.importorskip("casadi")
    check_cell(small_run[0], robot, scenario, controller, gains, SMALL_SECONDS)


def test_the_split_among_workers_does_not_change_a_number(small_run):
    """The fixture's two workers against one process, on one robot: the same rows, every episode's metrics."""
    _, result = small_run
    alone = benchmark.run_benchmark(episodes=2, suite=SMALL_SUITE, controllers=small_labels(), robots=("omni",),
                                    episode_seconds=SMALL_SECONDS, jobs=1)  # fmt: skip
    mine = [row for row in result["rows"] if row["robot"] == "omni"]
    assert _per_episode(alone["rows"]) == _per_episode(mine)
    assert [row["rms_position_error"] for row in alone["rows"]] == [row["rms_position_error"] for row in mine]


def test_small_run_figures_are_real_images_with_content(small_run):
    check_figures(small_run[0], len(SMALL_ROBOTS))
