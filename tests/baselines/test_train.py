"""The ``mobile-envs train`` sub-command, called through ``baselines.cli.main``."""

from __future__ import annotations

import importlib.util

import pytest

pytest.importorskip("stable_baselines3")

from baselines.cli import main

DIFF_DRIVE = "mobile_envs/DiffDrive-v0"
TINY = """
mobile_envs/DiffDrive-v0:
  n_envs: 2
  normalize: {normalize}
  action_scale: [60.0, 60.0]
  env_kwargs: {{trajectory: random, episode_seconds: 1.0}}
  eval_freq: 32
  eval_seconds: 0.2
  checkpoint_freq: 32
  n_steps: 16
  batch_size: 16
  n_epochs: 1
  policy_kwargs: {{net_arch: [16]}}
"""


def tiny_config(tmp_path, normalize: str = "true"):
    path = tmp_path / "tiny.yml"
    path.write_text(TINY.format(normalize=normalize))
    return path


def test_train_command_writes_a_loadable_model(tmp_path, capsys):
    out = tmp_path / "run"
    code = main(["train", "--env", DIFF_DRIVE, "--algo", "ppo", "--timesteps", "64", "--seed", "3",
                 "--config", str(tiny_config(tmp_path, normalize="false")), "--out", str(out), "--no-progress"])
    assert code == 0
    printed = capsys.readouterr().out
    assert "trained 64 timesteps (whole rollouts of 32); wrote:" in printed
    assert "evaluations.csv: 2 seed-circle evaluation(s), at 32, 64 timesteps" in printed
    assert "training_curve.png: the training curve" in printed
    from baselines import ppo_agent, ppo_config

    agent = ppo_agent.load_agent(out / "final_model.zip", ppo_config.make_env(DIFF_DRIVE))
    assert agent.normalizer is None
    from matplotlib.image import imread

    curve = imread(out / "training_curve.png")  # the evaluations against the analytic laws
    assert curve.shape[:2] == (340, 1200) and curve[..., :3].std() > 0.05


def test_train_refuses_an_existing_run_without_resume(tmp_path, capsys):
    out = tmp_path / "run"
    args = ["train", "--env", DIFF_DRIVE, "--timesteps", "32", "--config", str(tiny_config(tmp_path)),
            "--out", str(out), "--no-progress"]
    assert main(args) == 0
    assert main(args) == 2
    assert "already holds checkpoints; use --resume" in capsys.readouterr().err


def test_resume_of_a_directory_that_is_not_a_run(tmp_path, capsys):
    assert main(["train", "--resume", str(tmp_path)]) == 2
    assert "no run.json there" in capsys.readouterr().err


@pytest.mark.skipif(importlib.util.find_spec("tensorboard") is not None, reason="tensorboard is installed")
def test_tensorboard_flag_without_tensorboard(tmp_path, capsys):
    code = main(["train", "--env", DIFF_DRIVE, "--timesteps", "32", "--config", str(tiny_config(tmp_path)),
                 "--out", str(tmp_path / "run"), "--tensorboard", "--no-progress"])
    assert code == 2
    assert "pip install tensorboard" in capsys.readouterr().err


def test_a_short_run_says_what_it_wrote_and_why_not_the_rest(tmp_path, capsys):
    """Fewer timesteps than eval_freq: no evaluation, so no best model and no curve, and the output says so."""
    config = tiny_config(tmp_path, normalize="false")
    config.write_text(config.read_text().replace("eval_freq: 32", "eval_freq: 1000"))
    out = tmp_path / "run"
    assert main(["train", "--env", DIFF_DRIVE, "--timesteps", "64", "--config", str(config), "--out", str(out),
                 "--no-progress"]) == 0
    printed = capsys.readouterr().out
    assert "best_model.zip" not in {path.name for path in out.iterdir()}
    assert f"  {out / 'final_model.zip'}\n" in printed
    assert ("no best_model.zip, no evaluations.csv: no evaluation ran (the first is due at eval_freq = 1,000 "
            "timesteps, the run has 64); use final_model.zip") in printed
    assert "no training curve: it plots the evaluations, and there are none" in printed
    assert f"  {out / 'best_model.zip'}\n" not in printed
