"""``mobile-envs evaluate`` through ``baselines.cli.main`` (short episodes), and ``make_policy``."""

from __future__ import annotations

import json
import math

import gymnasium as gym
import numpy as np
import pytest

import mobile_envs  # noqa: F401
from baselines import evaluate as evaluate_module
from baselines.cli import main
from mobile_envs.metrics import episode_metrics
from mobile_envs.rollout import rollout

DIFF_DRIVE = "mobile_envs/DiffDrive-v0"
TRICYCLE = "mobile_envs/Tricycle-v0"
SHORT = ["--episode-seconds", "2"]


def run_cli(*argv: str) -> int:
    return main(["evaluate", *argv])


def test_table_has_a_row_per_episode_and_the_mean(capsys):
    assert run_cli("--env", DIFF_DRIVE, "--controller", "lyapunov", "--episodes", "2", "--seed", "5", *SHORT) == 0
    out = capsys.readouterr().out
    lines = out.strip().splitlines()
    assert lines[0].endswith("2 episode(s) of at most 2 s")  # the limit, not the first episode's end
    assert lines[1].split()[:2] == ["seed", "rms"]
    assert [line.split()[0] for line in lines[3:6]] == ["5", "6", "mean"]
    # a legend names every printed column and the special values
    legend = lines[lines.index("columns:") + 1 :]
    for _, title, _, _ in evaluate_module.TABLE_COLUMNS:
        if title in lines[1]:
            assert any(line.strip().startswith(title) for line in legend), title
    assert any(line.strip().startswith("inf: never settled") for line in legend)


def test_an_episode_that_ends_early_is_named_with_its_end_and_cause():
    class StandStill:
        def predict(self, observation, state=None, episode_start=None, deterministic=True):
            return np.zeros(2), state

    env = gym.make(DIFF_DRIVE, episode_seconds=3.0, max_position_error=0.5)
    episodes = rollout(env, StandStill(), episodes=2, seed=0)
    text = evaluate_module.describe_episodes(episodes, 3.0)
    # the reference runs away at 1 m/s: 0.5 m is passed after about 0.5 s
    assert text.startswith("2 episode(s) of at most 3 s; seed 0 ended at 0.")
    assert text.count("(tracking lost: position error above max_position_error)") == 2
    full = rollout(gym.make(DIFF_DRIVE, episode_seconds=0.5), StandStill(), seed=0)
    assert evaluate_module.describe_episodes(full, 0.5) == "1 episode(s) of at most 0.5 s"


def test_json_holds_the_metrics_of_the_same_rollout(tmp_path):
    path = tmp_path / "out" / "lyapunov.json"
    argv = ["--env", DIFF_DRIVE, "--controller", "lyapunov", "--model-error", "0.1", "--episodes", "2", *SHORT]
    assert run_cli(*argv, "--json", str(path)) == 0
    document = json.loads(path.read_text())  # strict JSON: json.loads would accept NaN, so check below
    assert "NaN" not in path.read_text() and "Infinity" not in path.read_text()
    assert document["controller"] == "lyapunov" and [e["seed"] for e in document["episodes"]] == [0, 1]
    # the same rollout made directly gives the same numbers
    from agents import make_controller

    env = gym.make(DIFF_DRIVE, model_error=0.1, episode_seconds=2.0)
    expected = episode_metrics(rollout(env, make_controller("lyapunov", env), seed=0)[0])
    got = document["episodes"][0]["metrics"]
    assert set(got) == set(expected)
    for key, value in expected.items():
        if math.isinf(value):
            assert got[key] == "inf"  # never settled: O_m keeps a residual error with the model error
        elif math.isnan(value):
            assert got[key] is None
        else:
            assert got[key] == pytest.approx(value, rel=1e-12, abs=1e-15), key
    assert document["mean"]["rms_position_error"] == pytest.approx(np.mean(
        [e["metrics"]["rms_position_error"] for e in document["episodes"]]))


def test_series_of_the_static_law_start_with_the_known_point_error(tmp_path):
    """At reset O_m = (2, 0) faces −x, so P' = O_m + d e_θ = (2 − d, 0) and h^d − P' = (d, 0), d = 0.15 m."""
    path = tmp_path / "static.json"
    assert run_cli("--env", DIFF_DRIVE, "--controller", "static", *SHORT, "--json", str(path), "--series") == 0
    episode = json.loads(path.read_text())["episodes"][0]
    series = episode["series"]
    assert len(series["time"]) == 201 and len(series["actions"]) == 200
    np.testing.assert_allclose(series["controlled_point_error"][0], [0.15, 0.0], atol=1e-12)
    assert episode["metrics"]["point_settling_time"] < 1.0  # K_p = 10: 0.15 e^{-10 t} < 0.01 m at 0.27 s
    assert "steering_angle" not in series


def test_vector_gives_the_same_metrics_as_single(tmp_path):
    single, vector = tmp_path / "single.json", tmp_path / "vector.json"
    common = ["--env", TRICYCLE, "--controller", "hybrid", "--episodes", "2", "--observation-noise", "0.001", *SHORT]
    assert run_cli(*common, "--json", str(single)) == 0
    assert run_cli(*common, "--vector", "--json", str(vector)) == 0
    a, b = json.loads(single.read_text()), json.loads(vector.read_text())
    for x, y in zip(a["episodes"], b["episodes"], strict=True):
        for key, value in x["metrics"].items():
            if isinstance(value, float):
                assert y["metrics"][key] == pytest.approx(value, rel=1e-6, abs=1e-9), key
            else:
                assert y["metrics"][key] == value, key


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--env", "mobile_envs/Unicycle-v0"], "env must be one of"),
        (["--model-error", "0.7"], "model_error"),
        (["--observation-noise", "-1"], "observation_noise"),
        (["--series"], "--series needs --json"),
        (["--controller", "lyapunov", "--model", "x.zip"], "only used with the ppo controller"),
        (["--controller", "ppo", "--model", "does_not_exist.zip"], "does not exist"),
    ],
)
def test_bad_values_print_a_message_and_return_2(capsys, argv, message):
    assert run_cli(*argv, *SHORT) == 2
    err = capsys.readouterr().err
    assert err.startswith("mobile-envs evaluate: error:") and message in err


@pytest.mark.parametrize(
    "argv",
    [["--controller", "pid"], ["--episodes", "0"], ["--episodes", "two"], ["--seed", "x"], ["--trajectory", "spiral"]],
)
def test_bad_arguments_exit_through_argparse(capsys, argv):
    with pytest.raises(SystemExit) as exit_info:
        run_cli(*argv)
    assert exit_info.value.code == 2
    assert "usage:" in capsys.readouterr().err


def test_make_policy_names_and_refusals():
    env = gym.make(TRICYCLE)
    for name in ("static", "dynamic", "hybrid", "lyapunov"):
        action, _ = evaluate_module.make_policy(name, env).predict(env.reset(seed=0)[0])
        assert action.shape == (2,) and np.all(np.isfinite(action))
    with pytest.raises(ValueError, match="controller must be one of"):
        evaluate_module.make_policy("pid", env)
    with pytest.raises(ValueError, match="no gains"):
        evaluate_module.make_policy("ppo", env, kp=1.0)


def test_shipped_ppo_agent_runs_when_present(tmp_path):
    from baselines.ppo_agent import pretrained_path

    if not pretrained_path("diff_drive").is_file():
        pytest.skip("no shipped PPO agent yet (baselines/pretrained/ppo_diff_drive.zip)")
    path = tmp_path / "ppo.json"
    assert run_cli("--env", DIFF_DRIVE, "--controller", "ppo", "--episode-seconds", "1", "--json", str(path)) == 0
    metrics = json.loads(path.read_text())["episodes"][0]["metrics"]
    assert metrics["steps"] <= 100


def test_rollout_of_the_agents_static_law_shows_math_md_facts():
    """docs/math.md, static decoupling on a circle R > d: P' → h^d, ‖h^d − O_m‖ → d, e_θ → asin(d/R)."""
    env = gym.make_vec(DIFF_DRIVE, num_envs=2, vectorization_mode="vector_entry_point", episode_seconds=12.0)
    episodes = rollout(env, evaluate_module.make_policy("static", env))
    for result in map(episode_metrics, episodes):
        assert result["final_point_error"] < 1e-4
        assert result["final_position_error"] == pytest.approx(0.15, abs=1e-3)
        assert abs(result["steady_heading_error"]) == pytest.approx(math.asin(0.15 / 2.0), abs=2e-3)


def test_controllers_of_o_m_record_no_separate_point_error():
    env = gym.make(DIFF_DRIVE, episode_seconds=0.5)
    (episode,) = rollout(env, evaluate_module.make_policy("lyapunov", env))
    assert episode.controlled_point_error is None
    assert not any("point" in key for key in episode_metrics(episode))


def test_tricycle_static_point_error_at_reset_and_after_convergence():
    """(1,1): P' = O_m + L e_θ + d n; at reset β = 0, θ = π, O_m = h^d = (2, 0): h^d − P' = (L + d, 0) = (0.55, 0)."""
    env = gym.make_vec(TRICYCLE, num_envs=2, vectorization_mode="vector_entry_point", episode_seconds=4.0)
    for episode in rollout(env, evaluate_module.make_policy("static", env)):
        np.testing.assert_allclose(episode.controlled_point_error[0], [0.55, 0.0], atol=1e-12)
        assert episode_metrics(episode)["final_point_error"] < 1e-3
