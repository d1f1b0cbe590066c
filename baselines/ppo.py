"""Training the PPO baseline (stable-baselines3) with checkpoints, resume and evaluation.

The configuration is ``baselines.ppo_config``; the loadable agent is ``baselines.ppo_agent``.

Run directory (``out_dir``)::

    config.yml                      the configuration used (``--resume`` reads it)
    run.json                        env id, seed, total timesteps
    checkpoints/ppo_<T>_steps.zip   every checkpoint_freq steps, on Ctrl-C and at the end
    checkpoints/ppo_<T>_steps_vecnormalize.pkl   VecNormalize statistics, if used
    best_model.zip (+ _vecnormalize.pkl)         best seed-circle evaluation so far
    final_model.zip (+ _vecnormalize.pkl)        at the end of training
    evaluations.csv                 timesteps, episode reward, RMS position/heading error
    training_curve.png              those evaluations against the analytic laws (``mobile-envs train``)
    logs/progress.csv               SB3's training log (losses, entropy, fps, ...)

Every file is written to a temporary name and moved into place with ``os.replace``, so a kill
mid-write leaves the previous checkpoint intact. ``--timesteps`` is the run's total budget:
``--resume`` continues from the newest checkpoint (``num_timesteps`` preserved,
``reset_num_timesteps=False``) and trains the remaining ``timesteps − num_timesteps``.
"""

from __future__ import annotations

import csv
import io
import json
import os
import pickle
import re
import signal
import threading
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from baselines.ppo_agent import (
    PPOAgent,
    evaluate_episode,
    vecnormalize_path,
)

# The shipped zips pickled their learning-rate schedule as baselines.ppo.LinearSchedule: keep the
# name importable here so that a plain PPO.load of them finds it.
from baselines.ppo_config import (
    LinearSchedule,  # noqa: F401
    TrainConfig,
    default_config_path,
    load_config,
    make_env,
    ppo_kwargs,
)
from mobile_envs import ROBOT_ENV_IDS

Array = np.ndarray

CHECKPOINT_PATTERN = re.compile(r"^ppo_(\d+)_steps\.zip$")
KEPT_CHECKPOINTS = 3
EVALUATION_FIELDS = ("timesteps", "wall_seconds", "episode_reward", "rms_position_error", "rms_heading_error", "steps")


# -- saving ------------------------------------------------------------------------------------
def _atomic_write(path: Path, write: Callable[[io.BufferedWriter], None]) -> None:
    """Write ``path`` through ``<path>.tmp`` + fsync + ``os.replace`` (never a half-written file)."""
    temporary = path.with_name(path.name + ".tmp")
    with open(temporary, "wb") as handle:
        write(handle)
        handle.flush()
        os.fsync(handle.fileno())
    os.replace(temporary, path)


def save_agent(model: Any, path: str | Path) -> Path:
    """Save ``model`` (and its VecNormalize statistics, if any) atomically at ``path`` (.zip)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    normalizer = model.get_vec_normalize_env()
    if normalizer is not None:  # the statistics first: the zip is what marks a checkpoint complete
        _atomic_write(vecnormalize_path(path), lambda handle: pickle.dump(normalizer, handle))
    _atomic_write(path, model.save)
    return path


def checkpoint_path(run_dir: str | Path, num_timesteps: int) -> Path:
    return Path(run_dir) / "checkpoints" / f"ppo_{num_timesteps}_steps.zip"


def save_checkpoint(model: Any, run_dir: str | Path) -> Path:
    """Save ``checkpoints/ppo_<num_timesteps>_steps.zip`` and keep the newest ``KEPT_CHECKPOINTS``."""
    path = save_agent(model, checkpoint_path(run_dir, model.num_timesteps))
    for old in _checkpoints(run_dir)[:-KEPT_CHECKPOINTS]:
        old.unlink(missing_ok=True)
        vecnormalize_path(old).unlink(missing_ok=True)
    return path


def _checkpoints(run_dir: str | Path) -> list[Path]:
    directory = Path(run_dir) / "checkpoints"
    found = [(int(m.group(1)), p) for p in directory.glob("ppo_*_steps.zip") if (m := CHECKPOINT_PATTERN.match(p.name))]
    return [p for _, p in sorted(found)]


def latest_checkpoint(run_dir: str | Path) -> Path:
    """The newest complete checkpoint in ``run_dir``, or FileNotFoundError."""
    found = _checkpoints(run_dir)
    if not found:
        raise FileNotFoundError(f"no checkpoint (checkpoints/ppo_<steps>_steps.zip) in run directory {run_dir}")
    return found[-1]


# -- callbacks ---------------------------------------------------------------------------------
def _callbacks(config: TrainConfig, run_dir: Path, start_time: float) -> list[Any]:
    from stable_baselines3.common.callbacks import BaseCallback

    class CheckpointEvery(BaseCallback):
        """Save a checkpoint every ``config.checkpoint_freq`` timesteps (atomically)."""

        def _on_training_start(self) -> None:
            self.last = self.num_timesteps

        def _on_step(self) -> bool:
            if self.num_timesteps - self.last >= config.checkpoint_freq:
                save_checkpoint(self.model, run_dir)
                self.last = self.num_timesteps
            return True

    class SeedCircleEval(BaseCallback):
        """Every ``config.eval_freq`` timesteps, one deterministic seed-circle episode (nominal
        parameters, ``eval_seconds``); a row in evaluations.csv; best_model.zip kept by reward."""

        def _on_training_start(self) -> None:
            self.env = make_env(config.env_id, trajectory="seed-circle", episode_seconds=config.eval_seconds)
            self.last = self.num_timesteps
            rows = read_evaluations(run_dir)
            self.best = max((row["episode_reward"] for row in rows), default=-np.inf)

        def _on_step(self) -> bool:
            if self.num_timesteps - self.last >= config.eval_freq:
                self.evaluate()
            return True

        def evaluate(self) -> None:
            self.last = self.num_timesteps
            agent = PPOAgent(self.model, config.action_scale, self.model.get_vec_normalize_env())
            result = evaluate_episode(agent, self.env)
            row = {"timesteps": self.num_timesteps, "wall_seconds": time.perf_counter() - start_time, **result}
            append_evaluation(run_dir, row)
            self.logger.record("eval/episode_reward", result["episode_reward"])
            self.logger.record("eval/rms_position_error", result["rms_position_error"])
            self.logger.record("eval/rms_heading_error", result["rms_heading_error"])
            if result["episode_reward"] > self.best:
                self.best = result["episode_reward"]
                save_agent(self.model, run_dir / "best_model.zip")

        def _on_training_end(self) -> None:
            self.env.close()

    return [CheckpointEvery(), SeedCircleEval()]


def append_evaluation(run_dir: Path, row: dict[str, Any]) -> None:
    path = Path(run_dir) / "evaluations.csv"
    new = not path.exists()
    with open(path, "a", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=EVALUATION_FIELDS, extrasaction="ignore")
        if new:
            writer.writeheader()
        writer.writerow(row)


def read_evaluations(run_dir: str | Path) -> list[dict[str, float]]:
    """The rows of ``run_dir/evaluations.csv`` as floats (empty if there is none)."""
    path = Path(run_dir) / "evaluations.csv"
    if not path.exists():
        return []
    with open(path, newline="") as handle:
        return [{key: float(value) for key, value in row.items()} for row in csv.DictReader(handle)]


def write_training_curve(run_dir: str | Path, output: str | Path | None = None) -> Path | None:
    """``<run_dir>/training_curve.png``: the seed-circle evaluations against the analytic laws.

    The references are one seed-circle episode of the Lyapunov and dynamic (kick) laws at
    nominal parameters and of the Lyapunov law at +10 % model error, scored like the
    evaluations (``evaluate_episode``). Returns None when the run has no evaluation yet.
    """
    from agents import make_controller
    from baselines.figures import plot_training_curve

    run_dir = Path(run_dir)
    rows = read_evaluations(run_dir)
    if not rows:
        return None
    env_id = json.loads((run_dir / "run.json").read_text())["env_id"]
    seconds = load_config(run_dir / "config.yml", env_id).eval_seconds
    references = {}
    for label, law, model_error in (
        ("lyapunov (nominal)", "lyapunov", 0.0),
        ("dynamic (nominal)", "dynamic", 0.0),
        ("lyapunov (+10 %)", "lyapunov", 0.1),
    ):
        env = make_env(env_id, trajectory="seed-circle", episode_seconds=seconds, model_error=model_error)
        references[label] = evaluate_episode(make_controller(law, env), env)
    title = f"PPO {env_id}: seed-circle evaluation ({seconds:g} s, nominal) during training"
    return plot_training_curve(rows, output or run_dir / "training_curve.png", title, references)


# -- training ----------------------------------------------------------------------------------
def _robot_of(env_id: str) -> str:
    for robot, known in ROBOT_ENV_IDS.items():
        if known == env_id:
            return robot
    raise ValueError(f"env_id must be one of {sorted(ROBOT_ENV_IDS.values())}, got {env_id!r}")


def make_training_env(config: TrainConfig, seed: int, n_envs: int | None = None) -> Any:
    """SB3VecEnv (native batched env, actions in [−1, 1]) + VecMonitor (+ VecNormalize)."""
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    from baselines.sb3_vec_env import SB3VecEnv

    venv = SB3VecEnv(
        config.env_id,
        n_envs or config.n_envs,
        config.action_scale,
        position_penalty=config.position_penalty,
        heading_penalty=config.heading_penalty,
        termination_penalty=config.termination_penalty,
        **config.env_kwargs,
    )
    venv.seed(seed)
    venv = VecMonitor(venv)
    if config.normalize is not None:
        venv = VecNormalize(venv, **config.normalize)
    return venv


def check_tensorboard() -> None:
    """Raise DependencyNotInstalled unless tensorboard is importable."""
    import importlib.util

    if importlib.util.find_spec("tensorboard") is None:
        raise gym.error.DependencyNotInstalled(
            "--tensorboard needs the tensorboard package, which is not installed; "
            "run `pip install tensorboard` or train without --tensorboard"
        )


def train(
    env_id: str | None,
    out_dir: str | Path,
    timesteps: int | None = None,
    seed: int = 0,
    config_path: str | Path | None = None,
    resume: bool = False,
    tensorboard: bool = False,
    n_envs: int | None = None,
    progress_bar: bool = False,
    callbacks: Sequence[Any] = (),
    verbose: int = 0,
) -> tuple[Any, bool]:
    """Train (or, with ``resume``, continue) a PPO agent in ``out_dir``; see the module docstring.

    Returns ``(model, interrupted)``: on KeyboardInterrupt (Ctrl-C, or SIGTERM while training)
    a final checkpoint is saved and ``interrupted`` is True.
    """
    import torch
    import yaml
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecNormalize

    torch.set_num_threads(1)
    if tensorboard:
        check_tensorboard()
    run_dir = Path(out_dir)
    run_file = run_dir / "run.json"
    if resume:
        if not run_file.is_file():
            raise FileNotFoundError(f"--resume {run_dir}: no run.json there (not a training run directory)")
        run = json.loads(run_file.read_text())
        if env_id is not None and env_id != run["env_id"]:
            raise ValueError(f"--resume {run_dir} is a run of {run['env_id']!r}, not {env_id!r}")
        if config_path is not None:
            raise ValueError(f"--resume {run_dir} uses the run's own config.yml; do not pass --config")
        if n_envs is not None and n_envs != run["n_envs"]:
            raise ValueError(f"--resume {run_dir}: the run has n_envs={run['n_envs']}; do not pass n_envs={n_envs}")
        env_id, seed, n_envs = run["env_id"], run["seed"], run["n_envs"]
        timesteps = _check_timesteps(timesteps or run["timesteps"])
        config = load_config(run_dir / "config.yml", env_id)
    else:
        if env_id is None:
            raise ValueError("env_id is required (or resume a run)")
        _robot_of(env_id)  # a known id, before anything is written
        config = load_config(config_path or default_config_path(env_id), env_id)
        timesteps = _check_timesteps(timesteps or config.n_timesteps)
        n_envs = n_envs or config.n_envs
        if _checkpoints(run_dir):
            raise ValueError(f"{run_dir} already holds checkpoints; use --resume {run_dir} or another --out")
        run_dir.mkdir(parents=True, exist_ok=True)
        config_text = yaml.safe_dump(config.to_yaml_dict(), sort_keys=False).encode()
        _atomic_write(run_dir / "config.yml", lambda handle: handle.write(config_text))
    run = {"env_id": env_id, "seed": seed, "timesteps": timesteps, "n_envs": n_envs}
    _atomic_write(run_file, lambda handle: handle.write(json.dumps(run).encode()))  # a new budget is kept
    robot = _robot_of(env_id)

    venv = make_training_env(config, seed, n_envs)
    tensorboard_log = str(run_dir / "tensorboard") if tensorboard else None
    if resume:
        checkpoint = latest_checkpoint(run_dir)
        if config.normalize is not None:
            venv = VecNormalize.load(str(vecnormalize_path(checkpoint)), venv.venv)
        model = PPO.load(checkpoint, env=venv, device="cpu", tensorboard_log=tensorboard_log)
        venv.seed(seed + model.num_timesteps)  # fresh episodes, reproducible from the step count
    else:
        model = PPO(
            config.policy,
            venv,
            seed=seed,
            device="cpu",
            verbose=verbose,
            tensorboard_log=tensorboard_log,
            **ppo_kwargs(config),
        )
    if not tensorboard:  # SB3's default logger would make a new SB3-<date> folder in /tmp at every learn()
        from stable_baselines3.common.logger import configure

        model.set_logger(configure(str(run_dir / "logs"), ["csv", "stdout"] if verbose else ["csv"]))
    model.mobile_envs = {
        "env_id": env_id,
        "robot": robot,
        "action_scale": list(config.action_scale),
        "observation_names": list(venv.unwrapped.task.layout.names),
        "normalize": config.normalize is not None,
    }
    remaining = timesteps - model.num_timesteps
    interrupted = False
    if remaining > 0:
        start = time.perf_counter()
        previous = _raise_on_sigterm()
        try:
            model.learn(
                total_timesteps=remaining,
                reset_num_timesteps=False,
                callback=[*_callbacks(config, run_dir, start), *callbacks],
                progress_bar=progress_bar,
                tb_log_name="PPO",
            )
        except KeyboardInterrupt:
            interrupted = True
        finally:
            _restore_sigterm(previous)
    save_checkpoint(model, run_dir)
    if not interrupted:
        save_agent(model, run_dir / "final_model.zip")
    venv.close()
    return model, interrupted


def _check_timesteps(timesteps: Any) -> int:
    if isinstance(timesteps, bool) or not isinstance(timesteps, (int, np.integer)) or timesteps < 1:
        raise ValueError(f"timesteps must be a positive integer, got {timesteps!r}")
    return int(timesteps)


def _raise_on_sigterm() -> Any:
    """Turn SIGTERM into KeyboardInterrupt while training (main thread only), so a kill saves too."""
    if threading.current_thread() is not threading.main_thread():
        return None

    def handler(signum: int, frame: Any) -> None:
        raise KeyboardInterrupt(f"signal {signum}")

    return signal.signal(signal.SIGTERM, handler)


def _restore_sigterm(previous: Any) -> None:
    if previous is not None:
        signal.signal(signal.SIGTERM, previous)
