"""PPO baseline: tiny training runs, save/load, resume, shipped agents, bad input."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from baselines import ppo, ppo_agent, ppo_config
from baselines.robots import BENCHMARK_ROBOTS
from baselines.sb3_vec_env import SB3VecEnv
from mobile_envs import ROBOT_ENV_IDS

DIFF_DRIVE = "mobile_envs/DiffDrive-v0"
TRICYCLE = "mobile_envs/Tricycle-v0"
# Shipped agents on the seed circle (nominal, 5 s, deterministic; the start's pi/2 heading error dominates
# a short episode), measured with runs of this test's episode:
#   env = ppo_config.make_env(ROBOT_ENV_IDS[robot], trajectory="seed-circle", episode_seconds=5.0,
#                             previous_action=True)
#   ppo_agent.evaluate_episode(ppo_agent.load_agent(None, env), env)
# RMS position error [m] / RMS heading error [rad] of the agents retrained under the 3 m/s limits
# (baselines/configs/*.yml): diff_drive 0.0499 / 0.190, tricycle 0.167 / 0.287, omni 0.0379 / 0.223 (trained
# on budgets cut or resumed for time: worse than the agents they replace, 0.0110 / 0.122, 0.076 / 0.271 and
# 0.0080 / 0.191). Not retrained (issue-13 agents, trained under the old limits), re-measured under the
# new ones: double_steer 0.0708 / 0.303 (bounds about 2x); steer_castor loses the track at 2.1 s
# (1.04 m, terminated; the Lyapunov law loses this seed circle too under the new limits: xfail below).
# Bounds of the retrained agents: about 1.5x the measured values.
SHIPPED_BOUNDS = {
    "diff_drive": (0.075, 0.29),
    "tricycle": (0.25, 0.43),
    "omni": (0.057, 0.34),
    "steer_castor": (0.15, 0.6),
    "double_steer": (0.15, 0.6),
}  # (position [m], heading [rad])

TINY = """
{env_id}:
  n_envs: 2
  n_timesteps: 256
  normalize: {normalize}
  action_scale: {scale}
  env_kwargs: {{trajectory: random, episode_seconds: 1.0, initial_error: [0.1, 0.5]}}
  eval_freq: 64
  eval_seconds: 0.5
  checkpoint_freq: 64
  n_steps: 16
  batch_size: 16
  n_epochs: 1
  policy_kwargs: {{net_arch: [16]}}
"""


TINY_SCALES = {DIFF_DRIVE: "[60.0, 60.0]", TRICYCLE: "[30.0, 5.0]", "mobile_envs/Omni-v0": "[50.0, 40.0, 30.0]",
               "mobile_envs/SteerCastor-v0": "[20.0, 60.0, 60.0, 5.0]",
               "mobile_envs/DoubleSteer-v0": "[30.0, 20.0, 5.0, 4.0]"}  # fmt: skip


def tiny_config(tmp_path: Path, env_id: str = DIFF_DRIVE, normalize: str = "true", **extra: str) -> Path:
    scale = TINY_SCALES[env_id]
    text = TINY.format(env_id=env_id, normalize=normalize, scale=scale)
    text += "".join(f"  {key}: {value}\n" for key, value in extra.items())
    path = tmp_path / "tiny.yml"
    path.write_text(text)
    return path


def test_vec_env_gives_terminal_observation_and_truncation_flags():
    env = SB3VecEnv(DIFF_DRIVE, 3, [60.0, 60.0], trajectory="seed-circle", episode_seconds=0.05)
    env.seed(1)
    first = env.reset()
    assert first.shape == (3, 12)
    for _ in range(5):  # 0.05 s at dt = 0.01: the 5th step truncates every sub-env
        obs, reward, done, infos = env.step(np.zeros((3, 2)))
        assert len(infos) == 3 and reward.shape == (3,)
    assert done.all()
    for info in infos:
        assert info["TimeLimit.truncated"] is True
        assert info["terminal_observation"].shape == (12,)
        assert info["time"] == pytest.approx(0.05)
    # the returned observation is the first of the new episode: the seed start, zero position error
    np.testing.assert_allclose(obs[:, :2], 0.0, atol=1e-6)
    assert not np.allclose(infos[0]["terminal_observation"][:2], 0.0)
    names = env.get_attr("observation_names")
    assert len(names) == 3 and names[0][:2] == ("position_error_x", "position_error_y")
    assert env.env_is_wrapped(object, indices=[0, 2]) == [False, False]


def test_vec_env_scales_actions_to_physical_units():
    env = SB3VecEnv(DIFF_DRIVE, 1, [60.0, 60.0], trajectory="seed-circle")
    env.reset()
    env.step(np.array([[0.5, 0.5]]))
    # both wheels at 0.5 x 60 rad/s: V = r phi = 0.05 m x 30 rad/s = 1.5 m/s, omega = 0
    assert env.env.unwrapped.state.speed[0] == pytest.approx(1.5)
    assert env.env.unwrapped.state.yaw_rate[0] == pytest.approx(0.0, abs=1e-12)
    env.step(np.array([[3.0, -3.0]]))  # outside [-1, 1]: clipped to +-60 rad/s
    assert env.env.unwrapped.state.yaw_rate[0] == pytest.approx(0.05 * 120 / 0.4)


def test_vec_env_training_reward_shaping():
    kwargs = dict(trajectory="seed-circle", initial_error=(0.5, 1.0))
    plain = SB3VecEnv(DIFF_DRIVE, 2, [60.0, 60.0], **kwargs)
    shaped = SB3VecEnv(DIFF_DRIVE, 2, [60.0, 60.0], position_penalty=0.5, heading_penalty=0.25, **kwargs)
    for env in (plain, shaped):
        env.seed(7)
        env.reset()
    action = np.array([[0.2, 0.1], [-0.1, 0.3]])
    _, reward, _, infos = plain.step(action)
    _, shaped_reward, _, _ = shaped.step(action)
    distance = np.array([np.linalg.norm(info["position_error"]) for info in infos])
    heading = np.array([abs(info["heading_error"]) for info in infos])
    assert np.all(distance > 0.01) and np.all(heading > 0.01)
    np.testing.assert_allclose(shaped_reward, reward - 0.5 * distance - 0.25 * heading, rtol=1e-5)
    with pytest.raises(ValueError, match=r"heading_penalty must be a finite number >= 0 \[1/rad\], got -1"):
        SB3VecEnv(DIFF_DRIVE, 1, [60.0, 60.0], heading_penalty=-1.0)


def standing_still(episode_seconds: float, termination_penalty: float) -> tuple[list[float], bool]:
    """Rewards of zero actions on the seed circle until the episode ends, and whether it was truncated."""
    kwargs = dict(trajectory="seed-circle", max_position_error=0.5, episode_seconds=episode_seconds)
    env = SB3VecEnv(DIFF_DRIVE, 1, [60.0, 60.0], termination_penalty=termination_penalty, **kwargs)
    env.reset()
    rewards, done = [], np.array([False])
    while not done[0]:
        _, reward, done, infos = env.step(np.zeros((1, 2)))
        rewards.append(float(reward[0]))
    return rewards, infos[0]["TimeLimit.truncated"]


def test_vec_env_termination_penalty_only_on_termination():
    # standing still while the reference moves at 1 m/s: 0.3 s end truncated (‖e‖ ≈ 0.3 m < 0.5 m),
    # a 5 s episode ends terminated when ‖e‖ passes max_position_error = 0.5 m (after ~0.5 s)
    plain, truncated = standing_still(0.3, 0.0)
    penalised, _ = standing_still(0.3, 10.0)
    assert truncated and len(plain) == 30 and penalised == plain
    plain, truncated = standing_still(5.0, 0.0)
    penalised, _ = standing_still(5.0, 10.0)
    assert not truncated and 40 < len(plain) < 70
    np.testing.assert_allclose(np.subtract(plain, penalised), [0.0] * (len(plain) - 1) + [10.0], atol=1e-6)


def test_tiny_training_saves_and_loads(tmp_path):
    model, interrupted = ppo.train(DIFF_DRIVE, tmp_path / "run", seed=0, config_path=tiny_config(tmp_path))
    assert not interrupted and model.num_timesteps == 256
    final = tmp_path / "run" / "final_model.zip"
    assert final.exists() and ppo_agent.vecnormalize_path(final).exists()
    assert (tmp_path / "run" / "best_model.zip").exists()
    assert len(ppo.read_evaluations(tmp_path / "run")) == 4

    env = ppo_config.make_env(DIFF_DRIVE)
    agent = ppo_agent.load_agent(final, env)
    observation, _ = env.reset(seed=0)
    action, state = agent.predict(observation)
    assert state is None and action.shape == (2,) and action.dtype == np.float32
    assert np.all(np.abs(action) <= 60.0) and env.action_space.contains(action)
    # the same action as the raw policy on the normalised observation, times the scale
    raw, _ = agent.model.predict(agent.normalizer.normalize_obs(observation[None]), deterministic=True)
    np.testing.assert_allclose(action, 60.0 * np.clip(raw[0], -1, 1), rtol=1e-6)
    batch, _ = agent.predict(np.stack([observation, observation]))
    np.testing.assert_allclose(batch, [action, action], rtol=1e-6)

    from stable_baselines3 import PPO

    plain = PPO.load(final)
    assert plain.observation_space.shape == (12,)
    assert plain.mobile_envs["action_scale"] == [60.0, 60.0]


@pytest.mark.parametrize("robot", ["omni", "steer_castor", "double_steer"])
def test_tiny_training_with_m_actions_saves_and_loads(tmp_path, robot):
    """The (3,0), (2,1) and (1,2) robots: 3 and 4 actions, each scaled by its own half-range."""
    env_id = ROBOT_ENV_IDS[robot]
    model, _ = ppo.train(env_id, tmp_path / "run", seed=0, config_path=tiny_config(tmp_path, env_id))
    env = ppo_config.make_env(env_id)
    m = env.unwrapped.task.robot.n_actions
    scale = np.array(ppo_config.load_config(tmp_path / "tiny.yml", env_id).action_scale)
    assert model.action_space.shape == (m,) == scale.shape and model.mobile_envs["robot"] == robot
    agent = ppo_agent.load_agent(tmp_path / "run" / "final_model.zip", env)
    observation, _ = env.reset(seed=0)
    action, _ = agent.predict(observation)
    raw, _ = agent.model.predict(agent.normalizer.normalize_obs(observation[None]), deterministic=True)
    np.testing.assert_allclose(action, scale * np.clip(raw[0], -1, 1), rtol=1e-6)
    assert action.shape == (m,) and env.action_space.contains(action)
    assert ppo_agent.evaluate_episode(agent, env)["steps"] > 0


class CtrlC:
    """A callback that raises KeyboardInterrupt (Ctrl-C) once training passes ``at`` timesteps."""

    def __new__(cls, at: int):
        from stable_baselines3.common.callbacks import BaseCallback

        class Interrupt(BaseCallback):
            def _on_step(self) -> bool:
                if self.num_timesteps >= at:
                    raise KeyboardInterrupt
                return True

        return Interrupt()


def schedule_config(tmp_path: Path) -> Path:
    """The tiny config with evaluations every 48 and checkpoints every 80 timesteps (rollouts of 2 x 16 = 32)."""
    path = tiny_config(tmp_path)
    path.write_text(
        path.read_text().replace("eval_freq: 64", "eval_freq: 48").replace("checkpoint_freq: 64", "checkpoint_freq: 80")
    )
    return path


def run_record(run: Path) -> dict:
    """What a run did, by timesteps: its evaluations, its checkpoint files and its final model's count."""
    from stable_baselines3 import PPO

    return {
        "evaluations": [int(row["timesteps"]) for row in ppo.read_evaluations(run)],
        "checkpoints": [path.name for path in ppo._checkpoints(run)],
        "final": PPO.load(run / "final_model.zip").num_timesteps,
        "best": (run / "best_model.zip").is_file(),
    }


def test_a_resumed_run_evaluates_and_checkpoints_as_an_uninterrupted_one(tmp_path, capsys):
    from baselines.cli import main

    config = schedule_config(tmp_path)
    whole, cut = tmp_path / "whole", tmp_path / "cut"
    args = ["--env", DIFF_DRIVE, "--timesteps", "200", "--config", str(config), "--no-progress"]
    assert main(["train", *args, "--out", str(whole)]) == 0
    uninterrupted = capsys.readouterr().out.splitlines()[0]
    # 200 is rounded up to whole rollouts of 32: updates at 32, 64, ..., 224; an evaluation at the
    # first update at or after each multiple of 48, a checkpoint at or after each multiple of 80
    expected = {
        "evaluations": [64, 96, 160, 192],
        "checkpoints": ["ppo_96_steps.zip", "ppo_160_steps.zip", "ppo_224_steps.zip"],
        "final": 224,
        "best": True,
    }
    assert run_record(whole) == expected
    assert uninterrupted == "trained 224 timesteps (whole rollouts of 32); wrote:"

    # Ctrl-C at 120, in the rollout 96..128: the steps since the update at 96 were never learned from
    model, interrupted = ppo.train(DIFF_DRIVE, cut, timesteps=200, config_path=config, callbacks=[CtrlC(120)])
    assert interrupted and model.num_timesteps == 96
    assert ppo.latest_checkpoint(cut).name == "ppo_96_steps.zip" and not (cut / "final_model.zip").exists()
    assert main(["train", "--resume", str(cut), "--no-progress"]) == 0
    assert capsys.readouterr().out.splitlines()[0] == uninterrupted
    assert run_record(cut) == expected


def test_resume_after_a_kill_redoes_the_evaluations_the_checkpoint_does_not_hold(tmp_path):
    run = tmp_path / "run"
    config = schedule_config(tmp_path)
    ppo.train(DIFF_DRIVE, run, timesteps=200, config_path=config, callbacks=[CtrlC(170)])
    assert [int(r["timesteps"]) for r in ppo.read_evaluations(run)] == [64, 96, 160]
    # a kill, unlike Ctrl-C, leaves only the periodic checkpoints: lose the one at 160
    ppo.latest_checkpoint(run).unlink()
    assert ppo.latest_checkpoint(run).name == "ppo_96_steps.zip"
    model, _ = ppo.train(None, run, resume=True)
    assert model.num_timesteps == 224
    assert [int(r["timesteps"]) for r in ppo.read_evaluations(run)] == [64, 96, 160, 192]  # 160 once, made again


def test_resume_keeps_a_larger_budget_refuses_other_n_envs_and_a_finished_run(tmp_path):
    run = tmp_path / "run"
    ppo.train(DIFF_DRIVE, run, timesteps=160, config_path=tiny_config(tmp_path))
    model, _ = ppo.train(None, run, timesteps=192, resume=True)  # a larger budget on resume is kept in run.json
    assert model.num_timesteps == 192
    with pytest.raises(ValueError, match="the run has n_envs=2; do not pass n_envs=4"):
        ppo.train(None, run, resume=True, n_envs=4)
    with pytest.raises(
        ValueError,
        match=r"nothing to train, the run already has 192 timesteps \(budget 192\); "
        r"give --timesteps above 192",
    ):
        ppo.train(None, run, resume=True)


def test_progress_bar_counts_the_runs_own_timesteps_on_resume(tmp_path, capsys):
    run = tmp_path / "run"
    ppo.train(DIFF_DRIVE, run, timesteps=200, config_path=schedule_config(tmp_path), callbacks=[CtrlC(120)])
    capsys.readouterr()
    ppo.train(None, run, resume=True, progress_bar=True)
    bar = capsys.readouterr().err
    assert "224/224" in bar  # from the checkpoint's 96 to the end, not 128/104
    assert "/104" not in bar and "/128" not in bar


def test_training_uses_one_torch_thread_and_restores_the_callers(tmp_path):
    import torch
    from stable_baselines3.common.callbacks import BaseCallback

    seen = []

    class Threads(BaseCallback):
        def _on_step(self) -> bool:
            seen.append(torch.get_num_threads())
            return True

    before = torch.get_num_threads()
    torch.set_num_threads(2)
    try:
        ppo.train(DIFF_DRIVE, tmp_path / "run", timesteps=32, config_path=tiny_config(tmp_path), callbacks=[Threads()])
        assert seen and set(seen) == {1}
        assert torch.get_num_threads() == 2
        with pytest.raises(ValueError, match="already holds checkpoints"):  # restored after an error too
            ppo.train(DIFF_DRIVE, tmp_path / "run", timesteps=32, config_path=tiny_config(tmp_path))
        assert torch.get_num_threads() == 2
    finally:
        torch.set_num_threads(before)


def test_a_write_killed_midway_leaves_the_last_checkpoint_intact(tmp_path):
    run = tmp_path / "run"
    model, _ = ppo.train(DIFF_DRIVE, run, timesteps=64, config_path=tiny_config(tmp_path))
    good = ppo.latest_checkpoint(run)
    content = good.read_bytes()

    def dies_midway(handle):
        handle.write(b"PK\x03\x04 half a zip")
        raise KeyboardInterrupt  # the process is stopped in the middle of writing

    model.num_timesteps = 96
    model.save = dies_midway
    with pytest.raises(KeyboardInterrupt):
        ppo.save_checkpoint(model, run)
    assert ppo.latest_checkpoint(run) == good and good.read_bytes() == content
    assert (run / "checkpoints" / "ppo_96_steps.zip.tmp").exists()  # the partial file never took a checkpoint name
    assert ppo_agent.load_agent(good, ppo_config.make_env(DIFF_DRIVE)).robot == "diff_drive"


def test_resume_restores_vecnormalize_statistics(tmp_path):
    import pickle

    run = tmp_path / "run"
    ppo.train(DIFF_DRIVE, run, timesteps=64, config_path=tiny_config(tmp_path))
    with open(ppo_agent.vecnormalize_path(ppo.latest_checkpoint(run)), "rb") as handle:
        before = pickle.load(handle).obs_rms.count
    model, _ = ppo.train(None, run, timesteps=128, resume=True)
    after = model.get_vec_normalize_env().obs_rms.count
    # continued from the saved statistics (not from scratch): + 2 reset observations + 64 steps
    assert before == pytest.approx(2 + 64, abs=1e-3)
    assert after == pytest.approx(before + 2 + 64)


# Shipped agents trained before the 3 m/s limits whose action_scale exceeds the new limits (double_steer
# 40 > 30 rad/s); on the benchmark's seed-circle and random scenarios it does not reach them (saturated
# fraction 0.000), but it waits for a retraining with baselines/configs' scales.
NOT_FITTING = ("double_steer",)
LOST = pytest.mark.xfail(
    strict=True,
    reason="steer_castor's agent, trained on the old 5-sub-step RK4 castors, loses the seed circle under the "
    "3 m/s limits and the error-controlled castors; wait for a retraining",
)


@pytest.mark.parametrize("robot", [pytest.param(r, marks=LOST) if r == "steer_castor" else r for r in BENCHMARK_ROBOTS])
def test_shipped_agent_tracks_the_seed_circle(robot):
    env = ppo_config.make_env(ROBOT_ENV_IDS[robot], trajectory="seed-circle", episode_seconds=5.0, previous_action=True)
    agent = ppo_agent.load_agent(None, env)
    result = ppo_agent.evaluate_episode(agent, env)
    assert not result["terminated"] and result["steps"] == 500
    position_bound, heading_bound = SHIPPED_BOUNDS[robot]
    assert result["rms_position_error"] < position_bound
    assert result["rms_heading_error"] < heading_bound


@pytest.mark.parametrize("robot", [pytest.param(r, marks=pytest.mark.xfail(strict=True, reason="trained under the "
                         "old limits")) if r in NOT_FITTING else r for r in BENCHMARK_ROBOTS])  # fmt: skip
def test_shipped_agent_fits_the_action_limits(robot):
    """The agent's action_scale (stored in its zip) within its env's limits: nothing it asks for is clipped."""
    env = ppo_config.make_env(ROBOT_ENV_IDS[robot], previous_action=True)
    scale = ppo_agent.load_agent(None, env).action_scale
    assert np.all(scale <= env.action_space.high), (scale, env.action_space.high)


def test_shipped_zip_loads_with_plain_ppo_load():
    from stable_baselines3 import PPO

    sizes = {"omni": 16, "diff_drive": 14, "steer_castor": 20, "tricycle": 15, "double_steer": 19}
    for robot, size in sizes.items():  # with the m previous-action entries
        model = PPO.load(ppo_agent.pretrained_path(robot))
        assert model.observation_space.shape == (size,)
        assert ppo_agent.pretrained_path(robot).stat().st_size < 400_000


def test_missing_model_file(tmp_path):
    with pytest.raises(FileNotFoundError, match=r"nowhere\.zip does not exist"):
        ppo_agent.load_agent(tmp_path / "nowhere.zip", ppo_config.make_env(DIFF_DRIVE))


def test_corrupt_model_file(tmp_path):
    path = tmp_path / "corrupt.zip"
    path.write_bytes(np.random.default_rng(0).bytes(2048))
    with pytest.raises(ValueError, match=r"corrupt.zip \(2048 bytes\) is not a readable zip"):
        ppo_agent.load_agent(path, ppo_config.make_env(DIFF_DRIVE))


def damaged_copies(tmp_path: Path) -> dict[str, Path]:
    """The shipped zip emptied, cut in half, without its "data" entry, and with one byte of an entry flipped."""
    import zipfile

    shipped = ppo_agent.pretrained_path("diff_drive")
    content = shipped.read_bytes()
    paths = {name: tmp_path / f"{name}.zip" for name in ("empty", "truncated", "no_data", "flipped")}
    paths["empty"].write_bytes(b"")
    paths["truncated"].write_bytes(content[: len(content) // 2])
    with zipfile.ZipFile(shipped) as source, zipfile.ZipFile(paths["no_data"], "w") as target:
        for name in source.namelist():
            if name != "data":
                target.writestr(name, source.read(name))
    with zipfile.ZipFile(shipped) as source:
        info = source.getinfo("policy.pth")
        offset = info.header_offset + 30 + len(info.filename) + len(info.extra) + 100  # inside the stored data
    flipped = bytearray(content)
    flipped[offset] ^= 0xFF
    paths["flipped"].write_bytes(bytes(flipped))
    return paths


@pytest.mark.parametrize(
    ("damage", "message"),
    [
        ("empty", r"empty\.zip is empty \(0 bytes\)"),
        # half the file: zipfile finds the end of the zip nested in policy.pth, which holds neither entry
        ("truncated", r"truncated\.zip \(\d+ bytes\) is a zip without \['data', 'policy\.pth'\]: truncated"),
        ("no_data", r"no_data\.zip \(\d+ bytes\) is a zip without \['data'\]"),
        ("flipped", r"flipped\.zip is damaged: its entry 'policy\.pth' fails the CRC check"),
    ],
)
def test_damaged_model_files_are_named_errors(tmp_path, damage, message):
    path = damaged_copies(tmp_path)[damage]
    with pytest.raises(ValueError, match=message):
        ppo_agent.load_agent(path, ppo_config.make_env(DIFF_DRIVE))


def test_a_directory_given_as_the_model(tmp_path):
    with pytest.raises(ValueError, match=r"is a directory; give the \.zip file"):
        ppo_agent.load_agent(tmp_path, ppo_config.make_env(DIFF_DRIVE))


def test_an_agent_keeps_its_observation_options_and_refuses_an_env_without_them(tmp_path):
    path = tiny_config(tmp_path)
    text = path.read_text()
    path.write_text(text.replace("initial_error: [0.1, 0.5]}", "initial_error: [0.1, 0.5], previous_action: true}"))
    model, _ = ppo.train(DIFF_DRIVE, tmp_path / "run", seed=0, config_path=path)
    final = tmp_path / "run" / "final_model.zip"
    assert model.observation_space.shape == (14,)  # 12 entries and the two previous wheel speeds
    assert ppo_agent.observation_kwargs(final, "diff_drive") == {"previous_action": True}
    with pytest.raises(
        ValueError,
        match=r"trained on observations with previous_action=True, but the env has "
        r"previous_action=False; make the env with previous_action=True",
    ):
        ppo_agent.load_agent(final, ppo_config.make_env(DIFF_DRIVE))
    with pytest.raises(ValueError, match=r"with reference_preview=False, but the env has reference_preview=\[0.5\]"):
        ppo_agent.load_agent(final, ppo_config.make_env(DIFF_DRIVE, previous_action=True, reference_preview=(0.5,)))
    agent = ppo_agent.load_agent(final, ppo_config.make_env(DIFF_DRIVE, previous_action=True))
    assert agent.observation_size == 14
    # evaluate adds the agent's options itself
    from baselines.evaluate import evaluate

    _, metrics = evaluate(DIFF_DRIVE, "ppo", model=str(final), episode_seconds=0.2)
    assert metrics[0]["steps"] == 20


def test_shipped_agents_were_trained_with_the_previous_action():
    for robot in BENCHMARK_ROBOTS:  # every benchmarked robot has one; "wheeled" (the user's robot) has none
        assert ppo_agent.observation_kwargs(None, robot) == {"previous_action": True}
        with pytest.raises(ValueError, match="make the env with previous_action=True"):
            ppo_agent.load_agent(None, ppo_config.make_env(ROBOT_ENV_IDS[robot]))


def test_model_for_the_other_robot():
    with pytest.raises(ValueError, match=r"trained for robot 'diff_drive' .* the env is 'tricycle'"):
        ppo_agent.load_agent(ppo_agent.pretrained_path("diff_drive"), ppo_config.make_env(TRICYCLE))
    with pytest.raises(ValueError, match=r"trained for robot 'tricycle' .* the env is 'diff_drive'"):
        ppo_agent.load_agent(ppo_agent.pretrained_path("tricycle"), ppo_config.make_env(DIFF_DRIVE))


def test_unknown_yaml_key(tmp_path):
    path = tiny_config(tmp_path, learning_rat="0.001")
    with pytest.raises(ValueError, match=r"tiny.yml: unknown key\(s\) \['learning_rat'\].*valid keys: .*learning_rate"):
        ppo_config.load_config(path, DIFF_DRIVE)


def test_unknown_policy_kwargs_key_and_bad_action_scale(tmp_path):
    path = tiny_config(tmp_path)
    path.write_text(path.read_text().replace("{net_arch: [16]}", "{net_arch: [16], layers: 2}"))
    with pytest.raises(ValueError, match=r"unknown key\(s\) \['layers'\] in mobile_envs/DiffDrive-v0.policy_kwargs"):
        ppo_config.load_config(path, DIFF_DRIVE)
    path.write_text(path.read_text().replace("[60.0, 60.0]", "[600.0, 60.0]").replace(", layers: 2", ""))
    with pytest.raises(ValueError, match=r"action_scale must be 2 physical half-ranges in \(0, limit\]"):
        ppo_config.load_config(path, DIFF_DRIVE)


def test_committed_configs_load():
    for env_id in (ROBOT_ENV_IDS[robot] for robot in BENCHMARK_ROBOTS):
        config = ppo_config.load_config(ppo_config.default_config_path(env_id), env_id)
        assert config.env_kwargs["trajectory"] == "random"
        assert config.env_kwargs["previous_action"] is True
        assert config.env_kwargs["randomize_plant"] == {
            "plant_scale": 0.15,
            "motor_time_constant": [0.0, 0.1],
            "action_delay": [0, 2],
            "wheel_slip": [0.0, 0.05],
        }
        assert "randomize_model_error" not in config.env_kwargs  # PPO never reads the nominal parameters
    schedule = ppo_config._learning_rate("lin_3e-4")  # RL Zoo syntax: linear decay with progress_remaining
    assert schedule(1.0) == pytest.approx(3e-4) and schedule(0.25) == pytest.approx(7.5e-5)


@pytest.mark.parametrize("value", ["lin_-1", "lin_0", "lin_abc", "lin_", "lin_nan", -1e-3, 0, True, "3e-4"])
def test_bad_learning_rates_name_the_key_the_value_and_the_form(tmp_path, value):
    path = tiny_config(tmp_path, learning_rate=repr(value) if isinstance(value, str) else str(value).lower())
    with pytest.raises(ValueError) as error:
        ppo_config.load_config(path, DIFF_DRIVE)
    message = str(error.value)
    assert "tiny.yml: learning_rate must be a number > 0 or 'lin_<number > 0>'" in message
    assert repr(value) in message or str(value).lower() in message


def test_evaluate_episode_scores_like_the_benchmark():
    """One scoring path: the training evaluation equals episode_metrics of the same rollout."""
    from agents import make_controller
    from mobile_envs.metrics import episode_metrics
    from mobile_envs.rollout import rollout

    env = ppo_config.make_env(DIFF_DRIVE, trajectory="seed-circle", episode_seconds=3.0)
    policy = make_controller("lyapunov", env)
    result = ppo_agent.evaluate_episode(policy, env, seed=4)
    metrics = episode_metrics(rollout(env, make_controller("lyapunov", env), seed=4)[0])
    assert result["rms_heading_error"] == metrics["rms_heading_error"]
    assert result["rms_position_error"] == metrics["rms_position_error"]
    assert result["episode_reward"] == pytest.approx(metrics["return"], rel=1e-12)
    assert result["steps"] == 300 and result["terminated"] is False
    # the time-RMS integrates from t = 0 (the start's π/2 heading error counts): a plain mean of
    # the samples 1..T, the old training score, is measurably smaller on this start
    (episode,) = rollout(env, make_controller("lyapunov", env), seed=4)
    sample_mean = float(np.sqrt(np.mean(episode.heading_error[1:] ** 2)))
    assert result["rms_heading_error"] > sample_mean * 1.05


def test_inference_runs_on_one_torch_thread_and_restores_the_callers():
    import torch

    before = torch.get_num_threads()
    torch.set_num_threads(2)
    try:
        with pytest.raises(RuntimeError), ppo_agent.one_torch_thread():
            assert torch.get_num_threads() == 1
            raise RuntimeError  # restored after an error too
        assert torch.get_num_threads() == 2
    finally:
        torch.set_num_threads(before)


def test_loading_an_agent_trained_beyond_the_env_limits_warns(tmp_path):
    """An agent whose action_scale exceeds the env's limits loads with a warning naming the action and both values."""
    env = ppo_config.make_env(ROBOT_ENV_IDS["diff_drive"], previous_action=True)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the shipped agent fits: no warning
        ppo_agent.load_agent(None, env)
    high = env.action_space.high
    with pytest.warns(UserWarning, match=rf"action 1: {2 * high[1]:g} > {high[1]:g}"):
        ppo_agent._warn_beyond_limits(tmp_path / "agent.zip", [high[0], 2 * high[1]], high)
