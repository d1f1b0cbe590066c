"""`mobile-envs tune`: the objective is the benchmark's scoring, studies resume, bad input is one line,
and the shipped tuned gains are what `make_controller(..., gains="tuned")` builds and what was validated."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import optuna
import pytest

from agents import PREVIEW_CONTROLLERS, SEARCH_SPACES, GainRange, make_controller
from agents.gains import TUNED_GAINS_PATH, load_tuned_entries, tuned_gains
from baselines import tune
from baselines.cli import main
from baselines.direction import direction_metrics
from baselines.ppo_config import training_env_kwargs
from baselines.robots import BENCHMARK_ROBOTS, HAND_WRITTEN_ROBOTS
from mobile_envs import ROBOT_ENV_IDS
from mobile_envs.metrics import episode_metrics
from mobile_envs.rollout import rollout

DD = ROBOT_ENV_IDS["diff_drive"]
# A tiny study: 4 training episodes of 2 s (200 steps), 2 held-out ones.
TINY = ["--episodes", "4", "--episode-seconds", "2", "--held-out", "2"]


def tiny_tune(out, trials, *extra):
    return main(["tune", "--controller", "lyapunov", "--env", DD, "--trials", str(trials), "--out", str(out), *TINY,
                 *extra])


def load(out, name="diff_drive-lyapunov"):
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    return optuna.load_study(study_name=name, storage=f"sqlite:///{out / 'study.db'}")


def finished(study):
    return [t for t in study.trials if t.state.name in ("COMPLETE", "PRUNED")]


def test_the_objective_is_the_benchmark_scoring_of_each_episode():
    kwargs = {"trajectory": "random", "initial_error": (0.3, 1.8), "episode_seconds": 1.5}
    gains = {"kx": 3.0, "ky": 20.0, "ktheta": 10.0}
    scores = tune.episode_scores(DD, "lyapunov", gains, kwargs, seeds=(5, 9, 11))
    for seed, (value, wrong) in zip((5, 9, 11), scores, strict=True):
        env = gym.make(DD, **kwargs)
        (episode,) = rollout(env, make_controller("lyapunov", env, **gains), seed=seed)
        assert value == pytest.approx(episode_metrics(episode)["rms_position_error"], rel=1e-12)
        assert wrong is bool(direction_metrics(episode)["wrong_way"])
    cut = tune.episode_scores(DD, "lyapunov", gains, kwargs, seeds=(5,), max_steps=30)
    assert cut[0][0] != pytest.approx(scores[0][0], rel=1e-3)  # the prefix is scored on its own samples


def test_a_wrong_way_episode_costs_a_lost_track():
    assert tune.objective_value([(0.01, False), (0.03, False)], "mean") == pytest.approx(0.02)
    # A 1 mm track driven backwards costs WRONG_WAY_COST (2 m), as a lost one.
    assert tune.objective_value([(0.001, True), (0.03, False)], "mean") == pytest.approx((2.0 + 0.03) / 2)


def test_objectives_mean_and_worst_half():
    assert tune.aggregate([4.0, 1.0, 3.0, 2.0], "mean") == pytest.approx(2.5)
    assert tune.aggregate([4.0, 1.0, 3.0, 2.0], "worst-half") == pytest.approx(3.5)
    assert tune.aggregate([1.0, 2.0, 3.0], "worst-half") == pytest.approx(2.5)  # the worse ⌈n/2⌉


@pytest.mark.parametrize("law", sorted(SEARCH_SPACES))
def test_every_search_space_holds_the_reports_gains_of_both_robots(law):
    space = SEARCH_SPACES[law]
    for env_id in (ROBOT_ENV_IDS[robot] for robot in HAND_WRITTEN_ROBOTS):  # the robots with tuned gains
        report = tune.report_gains(env_id, law, space)
        assert set(report) == set(space)
        for name, value in report.items():
            assert space[name].contains(value), (law, env_id, name, value)
    for item in space.values():
        if item.log:  # log ranges are there because the gain spans decades
            assert item.high / item.low >= 10.0


def test_gain_ranges_refuse_empty_and_non_positive_log_ranges():
    with pytest.raises(ValueError, match=r"range of kp \[5.0, 5.0\] 1/s is empty"):
        GainRange("kp", 5.0, 5.0, "1/s")
    with pytest.raises(ValueError, match=r"kp .* must be > 0 on a log scale"):
        GainRange("kp", 0.0, 10.0, "1/s")
    assert GainRange("shift", -1.0, 1.0, log=False).contains(0.0)


@pytest.mark.parametrize(
    ("extra", "expected"),
    [
        (["--controller", "pid"], f"--controller must be one of {list(SEARCH_SPACES)}"),
        (["--trials", "0"], "--trials must be an integer in [1, 100,000], got 0"),
        (["--episodes", "100000"], "--episodes must be an integer in [1, 4,096], got 100,000"),
        (["--env", "mobile_envs/Wheeled-v0"], "tune draws its episodes from PPO's training config"),
        (["--gains-file", "{tmp}"], "--gains-file {tmp}: is a folder"),
        (["--space", "kx=5:5"], "the log range of kx [5.0, 5.0] 1/s is empty"),
        (["--space", "kx=0:10"], "must be > 0 on a log scale"),
        (["--space", "kx=1:10:cubic"], "--space must be NAME=LOW:HIGH[:log|:linear], got 'kx=1:10:cubic'"),
        (["--space", "kp=1:10"], "lyapunov has no tunable gain 'kp'; its gains are ['kx', 'ky', 'ktheta']"),
        (["--env", "CartPole-v1"], "--env must be one of"),
        (["--storage", "nosuchdb://x"], "--storage nosuchdb://x: Optuna cannot open it"),
        (["--storage", "sqlite:////no/such/folder/study.db"], "Optuna cannot open it"),
    ],
)
def test_bad_input_is_one_line_and_status_2(tmp_path, capsys, extra, expected):
    extra, expected = [word.format(tmp=tmp_path) for word in extra], expected.format(tmp=tmp_path)
    args = ["tune", "--controller", "lyapunov", "--env", DD, "--trials", "2", "--out", str(tmp_path), *TINY]
    for i in range(0, len(extra), 2):  # replace an option given above, or add it
        if extra[i] in args:
            args[args.index(extra[i]) + 1] = extra[i + 1]
        else:
            args += extra[i : i + 2]
    assert main(args) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("mobile-envs tune: error: ") and "\n" not in err
    assert expected in err


def test_an_interrupted_study_resumes_to_the_same_trials_as_an_uninterrupted_one(tmp_path, capsys):
    whole, parts = tmp_path / "whole", tmp_path / "parts"
    assert tiny_tune(whole, 5) == 0
    assert tiny_tune(parts, 2) == 0  # stopped after 2 trials ...

    class CtrlC:  # ... resumed, and interrupted (Ctrl-C) in the middle of the 4th trial
        capacity, calls = 1, 0

        def submit(self, function, *args):
            from baselines.distributed import InlineExecutor

            self.calls += 1
            if self.calls == 3:  # the 4th trial: the 3rd's prefix and full run were calls 1 and 2
                raise KeyboardInterrupt
            return InlineExecutor().submit(function, *args)

    study = load(parts)
    kwargs = {**training_env_kwargs(DD), "episode_seconds": 2.0}
    problem = tune.Problem(DD, "lyapunov", kwargs, seeds=(0, 1, 2, 3), objective="mean", horizon=200, prune_steps=50)
    with pytest.raises(KeyboardInterrupt):
        tune.optimize(study, problem, SEARCH_SPACES["lyapunov"], 5, 0, CtrlC())
    states = [t.state.name for t in load(parts).trials]
    assert states == ["COMPLETE", "COMPLETE", "COMPLETE", "RUNNING"]
    capsys.readouterr()
    assert tiny_tune(parts, 5) == 0  # the same command again
    assert "1 interrupted trial(s) to run again" in capsys.readouterr().out
    resumed, reference = finished(load(parts)), finished(load(whole))
    assert len(resumed) == 5  # --trials counts finished trials
    assert [t.params for t in resumed] == [t.params for t in reference]
    assert [t.value for t in resumed] == [t.value for t in reference]
    assert load(parts).trials[0].params == {"kx": 5.4, "ky": 11.3, "ktheta": 44.8}  # the report's gains first
    assert (parts / "tuned_gains.yml").read_text().count("rms_tuned") == 1


def test_resuming_with_other_settings_is_refused(tmp_path, capsys):
    assert tiny_tune(tmp_path, 1) == 0
    capsys.readouterr()
    assert tiny_tune(tmp_path, 2, "--objective", "worst-half") == 2
    assert "was made with other settings (objective: ['mean'] there, ['worst-half'] now)" in capsys.readouterr().err


def test_hopeless_trials_are_pruned_after_the_prefix(tmp_path, monkeypatch):
    monkeypatch.setattr(tune, "STARTUP_TRIALS", 2)
    assert tiny_tune(tmp_path, 8, "--space", "kx=0.3:300") == 0
    study = load(tmp_path)
    pruned = [t for t in study.trials if t.state.name == "PRUNED"]
    complete = [t for t in study.trials if t.state.name == "COMPLETE"]
    assert pruned and len(pruned) + len(complete) == 8
    prefix = 50  # a quarter of the 200 steps
    for trial in pruned:  # MedianPruner: worse than the median of the trials before it, at the prefix
        assert list(trial.intermediate_values) == [prefix]
        earlier = [t.intermediate_values[prefix] for t in complete if t.number < trial.number]
        assert trial.intermediate_values[prefix] > float(np.median(earlier))
    for trial in complete:
        assert trial.value != pytest.approx(trial.intermediate_values[prefix], rel=1e-6)


def test_the_result_merges_into_a_gains_file_and_builds_the_controller(tmp_path):
    gains_file = tmp_path / "gains.yml"
    gains_file.write_text("tricycle:\n  static:\n    gains: {kp: 2.0, d: 0.1}\n")
    assert tiny_tune(tmp_path / "run", 3, "--gains-file", str(gains_file)) == 0
    entries = load_tuned_entries(gains_file)
    assert entries["tricycle"]["static"]["gains"] == {"kp": 2.0, "d": 0.1}  # kept
    entry = entries["diff_drive"]["lyapunov"]
    best = load(tmp_path / "run").best_trial
    assert entry["gains"] == tune.round_gains(best.params)
    assert entry["training"]["trials"] == 3 and entry["training"]["steps_per_episode"] == 200
    assert entry["command"].startswith("mobile-envs tune --controller lyapunov --env mobile_envs/DiffDrive-v0")
    assert tuned_gains("diff_drive", "lyapunov", gains_file) == entry["gains"]


def test_unknown_gain_set_and_missing_entry_are_refused(tmp_path):
    env = gym.make(DD)
    with pytest.raises(ValueError, match=r"gains must be one of \['report', 'tuned'\], got 'best'"):
        make_controller("lyapunov", env, gains="best")
    (tmp_path / "empty.yml").write_text("{}\n")
    with pytest.raises(ValueError, match="no tuned gains for 'hybrid' on the diff_drive robot"):
        tuned_gains("diff_drive", "hybrid", tmp_path / "empty.yml")


# -- the shipped file --------------------------------------------------------------------------------
SHIPPED = load_tuned_entries() if TUNED_GAINS_PATH.is_file() else {}


def _tunable(robot):
    """The tunable laws that drive ``robot`` (all four on the hand-written two, static and Lyapunov on the others)."""
    from agents import controllers_for

    return sorted(set(SEARCH_SPACES) & set(controllers_for(robot)))


def test_every_law_is_tuned_for_every_benchmarked_robot():
    assert {robot: sorted(laws) for robot, laws in SHIPPED.items()} == {
        robot: _tunable(robot) for robot in BENCHMARK_ROBOTS
    }
    assert all(_tunable(robot) == sorted(SEARCH_SPACES) for robot in HAND_WRITTEN_ROBOTS)


@pytest.mark.parametrize(("robot", "law"), [(r, law) for r in BENCHMARK_ROBOTS for law in _tunable(r)])
def test_tuned_gains_build_the_controller_inside_the_search_space(robot, law):
    entry = SHIPPED[robot][law]
    env = gym.make(ROBOT_ENV_IDS[robot], reference_preview=law in PREVIEW_CONTROLLERS)
    controller = make_controller(law, env, gains="tuned")
    for name, value in entry["gains"].items():
        assert getattr(controller, name) == value
        assert SEARCH_SPACES[law][name].contains(value)
    assert make_controller(law, env, gains="tuned", **{name: 1.0}).__getattribute__(name) == 1.0  # overrides win
    held = entry["held_out"]
    assert held["episodes"] == tune.DEFAULT_HELD_OUT and held["first_seed"] == tune.HELD_OUT_SEED
    assert entry["training"]["report_value"] >= entry["training"]["best_value"]  # trial 0 is the report's gains


# An entry tuned with heading and direction counted (issue 19), which records its actuator limits.
REPRODUCED = ("tricycle", "dynamic")


def test_a_shipped_held_out_number_is_what_the_code_computes():
    entry = SHIPPED[REPRODUCED[0]][REPRODUCED[1]]
    training = entry["training"]
    env = gym.make(ROBOT_ENV_IDS[REPRODUCED[0]])
    limits = [float(f"{v:.6g}") for v in env.unwrapped.task.action_space.high]
    if training["action_high"] != limits:  # the number belongs to the plant it was measured on
        pytest.skip(f"entry tuned under actuator limits {training['action_high']}, the env has {limits}")
    kwargs = {key: tuple(v) if isinstance(v, list) else v for key, v in training["env_kwargs"].items()}
    seeds = range(entry["held_out"]["first_seed"], entry["held_out"]["first_seed"] + entry["held_out"]["episodes"])
    scores = tune.episode_scores(ROBOT_ENV_IDS[REPRODUCED[0]], REPRODUCED[1], entry["gains"], kwargs, tuple(seeds))
    values = [value for value, _ in scores]
    assert tune.aggregate(values, "mean") == pytest.approx(entry["held_out"]["rms_tuned"], rel=1e-5)
    assert math.isfinite(entry["held_out"]["rms_report"])


def test_rl_zoo_reads_the_same_ppo_configs():
    from baselines import rl_zoo
    from baselines.ppo_config import default_config_path, load_config

    assert sorted(rl_zoo.hyperparams) == sorted(ROBOT_ENV_IDS[robot] for robot in BENCHMARK_ROBOTS)  # not Wheeled-v0
    for env_id, section in rl_zoo.hyperparams.items():
        config = load_config(default_config_path(env_id), env_id)
        assert section["env_kwargs"] == config.env_kwargs and section["n_envs"] == config.n_envs
        (wrapper,) = section["env_wrapper"]
        bound = wrapper["gymnasium.wrappers.RescaleAction"]["max_action"]
        env = gym.make(env_id)
        # the agent's +1 is +action_scale rad/s: RescaleAction maps +bound onto the env's +high
        np.testing.assert_allclose(env.action_space.high / bound, config.action_scale, rtol=1e-6)
