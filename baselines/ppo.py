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
mid-write leaves the previous checkpoint intact. ``--timesteps`` is the run's total budget,
rounded up to whole rollouts (n_steps × n_envs timesteps: PPO updates after each).
``--resume`` continues from the newest checkpoint (``num_timesteps`` preserved,
``reset_num_timesteps=False``) and trains the rest of the budget. Evaluations and checkpoints
fall on policy updates (``_callbacks``) and an interrupted run's checkpoint is taken at its
last update, so a resumed run evaluates and checkpoints at the same timesteps, ends at the
same count and reports the same as an uninterrupted one (its ``wall_seconds`` restart at 0).
"""

from __future__ import annotations

import csv
import io
import json
import math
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
    observation_options,
    vecnormalize_path,
)

# The shipped zips pickled their learning-rate schedule as baselines.ppo.LinearSchedule: keep the
# name importable here so that a plain PPO.load of them finds it.
from baselines.ppo_config import (
    LinearSchedule,  # noqa: F401
    TrainConfig,
    check_run,
    default_config_path,
    load_config,
    make_env,
    ppo_kwargs,
    read_run,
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
    """``<run_dir>/checkpoints/ppo_<num_timesteps>_steps.zip``."""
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
def crossed(previous: int, current: int, every: int) -> bool:
    """True when a multiple of ``every`` lies in (previous, current]: something due every ``every``
    timesteps is due at ``current``."""
    return current // every > previous // every


def final_timesteps(start: int, budget: int, rollout: int) -> int:
    """Where training from ``start`` to ``budget`` stops: PPO updates after whole rollouts of
    ``rollout`` = n_steps × n_envs timesteps, so the budget is rounded up to one."""
    return start if budget <= start else start + math.ceil((budget - start) / rollout) * rollout


def _callbacks(config: TrainConfig, run_dir: Path, start_time: float, best: float) -> Any:
    """The run's schedule (evaluations, best model, checkpoints) as one SB3 callback.

    Everything happens at update boundaries only: at the start of each rollout (the policy has
    just been updated on all the timesteps before it) and at the end of training. An
    evaluation is due at the first boundary at or after each multiple of ``eval_freq``, a
    checkpoint at the first at or after each multiple of ``checkpoint_freq``; the evaluation
    is made first. Because a checkpoint is always taken at a boundary and a resumed run
    starts from one, a resumed run meets the same boundaries, and so evaluates and
    checkpoints at the same timesteps, as an uninterrupted run.
    """
    from stable_baselines3.common.callbacks import BaseCallback

    class Schedule(BaseCallback):
        def _on_training_start(self) -> None:
            self.env = make_env(
                config.env_id,
                trajectory="seed-circle",
                episode_seconds=config.eval_seconds,
                **observation_options(config.env_kwargs),
            )
            self.boundary = self.model.num_timesteps  # everything before it has been learned from
            self.best = best

        def _on_step(self) -> bool:
            return True

        def _on_rollout_start(self) -> None:
            self.at_boundary()

        def _on_training_end(self) -> None:
            self.at_boundary()
            self.close()

        def close(self) -> None:
            """Close the evaluation env (also after an interrupt, when SB3 skips the training end)."""
            if getattr(self, "env", None) is not None:
                self.env.close()
                self.env = None

        def at_boundary(self) -> None:
            previous, self.boundary = self.boundary, self.model.num_timesteps
            if crossed(previous, self.boundary, config.eval_freq):
                self.evaluate()
            if crossed(previous, self.boundary, config.checkpoint_freq):
                save_checkpoint(self.model, run_dir)

        def evaluate(self) -> None:
            """One deterministic seed-circle episode (nominal parameters, ``eval_seconds``), scored by
            the benchmark's metrics; a row in evaluations.csv; best_model.zip kept by reward."""
            agent = PPOAgent(self.model, config.action_scale, self.model.get_vec_normalize_env())
            result = evaluate_episode(agent, self.env)
            row = {"timesteps": self.model.num_timesteps, "wall_seconds": time.perf_counter() - start_time, **result}
            append_evaluation(run_dir, row)
            self.logger.record("eval/episode_reward", result["episode_reward"])
            self.logger.record("eval/rms_position_error", result["rms_position_error"])
            self.logger.record("eval/rms_heading_error", result["rms_heading_error"])
            if result["episode_reward"] > self.best:
                self.best = result["episode_reward"]
                save_agent(self.model, run_dir / "best_model.zip")

    return Schedule()


def _progress_bar(start: int, total: int) -> Any:
    """A tqdm bar of the run's own timesteps, from ``start`` (a resumed run's checkpoint) to ``total``."""
    from stable_baselines3.common.callbacks import BaseCallback
    from tqdm import tqdm

    class ProgressBar(BaseCallback):
        def _on_training_start(self) -> None:
            self.bar = tqdm(total=total, initial=start, unit="step", desc="timesteps")

        def _on_step(self) -> bool:
            self.bar.update(self.training_env.num_envs)
            return True

        def close(self) -> None:
            if hasattr(self, "bar"):
                self.bar.close()

    return ProgressBar()


def _drop_evaluations_after(run_dir: Path, timesteps: int) -> float:
    """Keep the evaluations made up to ``timesteps`` (the checkpoint a run resumes from) and return
    the best reward among them.

    Rows after it belong to training that the checkpoint does not hold (a kill between an
    evaluation and the next checkpoint); the resumed run makes them again. If the best model
    came from such a row, best_model.zip is removed and the next evaluation writes a new one
    (returns -inf).
    """
    rows = read_evaluations(run_dir)
    kept = [row for row in rows if row["timesteps"] <= timesteps]
    dropped = [row for row in rows if row["timesteps"] > timesteps]
    best = max((row["episode_reward"] for row in kept), default=-np.inf)
    if not dropped:
        return best
    path = run_dir / "evaluations.csv"
    _atomic_write(path, lambda handle: handle.write(_evaluations_csv(kept).encode()))
    if max(row["episode_reward"] for row in dropped) > best:
        (run_dir / "best_model.zip").unlink(missing_ok=True)
        vecnormalize_path(run_dir / "best_model.zip").unlink(missing_ok=True)
        return -np.inf
    return best


def _evaluations_csv(rows: Sequence[dict[str, Any]]) -> str:
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=EVALUATION_FIELDS, extrasaction="ignore", lineterminator="\n")
    writer.writeheader()
    for row in rows:
        integers = ("timesteps", "steps")
        writer.writerow({key: int(row[key]) if key in integers else row[key] for key in EVALUATION_FIELDS})
    return buffer.getvalue()


def append_evaluation(run_dir: Path, row: dict[str, Any]) -> None:
    """Append ``row`` (``EVALUATION_FIELDS``) to ``run_dir/evaluations.csv``, writing the header first if new."""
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
    evaluations (``evaluate_episode``), for the laws that drive the run's robot
    (``baselines.robots.laws_for``; a robot none of them drives gets a curve without
    references). Returns None when the run has no evaluation yet.
    """
    from agents import make_controller
    from baselines.figures import plot_training_curve
    from baselines.robots import laws_for

    run_dir = Path(run_dir)
    rows = read_evaluations(run_dir)
    if not rows:
        return None
    env_id = json.loads((run_dir / "run.json").read_text())["env_id"]
    seconds = load_config(run_dir / "config.yml", env_id).eval_seconds
    laws = laws_for(_robot_of(env_id))
    references = {}
    for label, law, model_error in (
        ("lyapunov (nominal)", "lyapunov", 0.0),
        ("dynamic (nominal)", "dynamic", 0.0),
        ("lyapunov (+10 %)", "lyapunov", 0.1),
    ):
        if law not in laws:
            continue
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
    a final checkpoint is saved at the last policy update and ``interrupted`` is True.
    Resuming a run that has already reached ``timesteps`` raises ValueError (nothing to do).
    torch runs on one thread during training (the fastest for these small networks); the
    caller's ``torch.get_num_threads()`` is restored on return, also after an error.
    """
    import torch

    threads = torch.get_num_threads()
    torch.set_num_threads(1)  # small networks: one thread is fastest; restored below
    try:
        return _train(env_id, out_dir, timesteps, seed, config_path, resume, tensorboard, n_envs, progress_bar,
                      callbacks, verbose)
    finally:
        torch.set_num_threads(threads)


def _train(
    env_id: str | None,
    out_dir: str | Path,
    timesteps: int | None,
    seed: int,
    config_path: str | Path | None,
    resume: bool,
    tensorboard: bool,
    n_envs: int | None,
    progress_bar: bool,
    callbacks: Sequence[Any],
    verbose: int,
) -> tuple[Any, bool]:
    import yaml
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecNormalize

    if tensorboard:
        check_tensorboard()
    run_dir = Path(out_dir)
    run_file = run_dir / "run.json"
    if resume:
        run = read_run(run_dir)
        check_run(run_dir, run, env_id=env_id, n_envs=n_envs)
        if config_path is not None:
            raise ValueError(f"--resume {run_dir} uses the run's own config.yml; do not pass --config")
        env_id, seed, n_envs = run["env_id"], run["seed"], run["n_envs"]
        timesteps = _check_timesteps(timesteps or run["timesteps"])
        checkpoint = latest_checkpoint(run_dir)
        done = int(CHECKPOINT_PATTERN.match(checkpoint.name).group(1))
        if timesteps <= done:
            raise ValueError(
                f"--resume {run_dir}: nothing to train, the run already has {done:,} timesteps "
                f"(budget {timesteps:,}); give --timesteps above {done:,} to train further"
            )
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
        if config.normalize is not None:
            venv = VecNormalize.load(str(vecnormalize_path(checkpoint)), venv.venv)
        model = PPO.load(checkpoint, env=venv, device="cpu", tensorboard_log=tensorboard_log)
        venv.seed(seed + model.num_timesteps)  # fresh episodes, reproducible from the step count
        best = _drop_evaluations_after(run_dir, model.num_timesteps)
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
        best = -np.inf
    if not tensorboard:  # SB3's default logger would make a new SB3-<date> folder in /tmp at every learn()
        from stable_baselines3.common.logger import configure

        model.set_logger(configure(str(run_dir / "logs"), ["csv", "stdout"] if verbose else ["csv"]))
    model.mobile_envs = {
        "env_id": env_id,
        "robot": robot,
        "action_scale": list(config.action_scale),
        "observation_names": list(venv.unwrapped.task.layout.names),
        "observation_options": observation_options(config.env_kwargs),
        "normalize": config.normalize is not None,
    }
    start_steps = model.num_timesteps
    schedule = _callbacks(config, run_dir, time.perf_counter(), best)
    end_steps = final_timesteps(start_steps, timesteps, model.n_steps * venv.num_envs)
    bar = _progress_bar(start_steps, end_steps) if progress_bar else None
    interrupted = False
    previous = _raise_on_sigterm()
    try:
        model.learn(
            total_timesteps=timesteps - start_steps,
            reset_num_timesteps=False,
            callback=[schedule, *([bar] if bar else []), *callbacks],
            progress_bar=False,
            tb_log_name="PPO",
        )
    except KeyboardInterrupt:
        interrupted = True
        # The timesteps collected since the last update were never learned from: the checkpoint
        # is taken at that update, where a resumed run starts its next rollout.
        model.num_timesteps = getattr(schedule, "boundary", start_steps)
    finally:
        _restore_sigterm(previous)
        schedule.close()
        if bar is not None:
            bar.close()
    if not _checkpoints(run_dir) or latest_checkpoint(run_dir) != checkpoint_path(run_dir, model.num_timesteps):
        save_checkpoint(model, run_dir)
    if not interrupted:
        save_agent(model, run_dir / "final_model.zip")
    venv.close()
    return model, interrupted


def describe_run(run_dir: str | Path, model: Any) -> list[str]:
    """What a finished (or interrupted) run left in ``run_dir``, and why an expected file is missing."""
    run_dir = Path(run_dir)
    config = load_config(run_dir / "config.yml", json.loads((run_dir / "run.json").read_text())["env_id"])
    lines = []
    for name in ("final_model.zip", "best_model.zip"):
        if (run_dir / name).is_file():
            lines.append(f"{run_dir / name}")
    rows = read_evaluations(run_dir)
    if rows:
        best = max(rows, key=lambda row: row["episode_reward"])
        steps = ", ".join(f"{int(row['timesteps']):,}" for row in rows)
        lines.append(f"{run_dir / 'evaluations.csv'}: {len(rows)} seed-circle evaluation(s), at {steps} timesteps; "
                     f"best reward {best['episode_reward']:.1f} at {int(best['timesteps']):,}")
        if not (run_dir / "best_model.zip").is_file():
            lines.append("no best_model.zip: the best evaluation's model was lost with the training after the last "
                         "checkpoint; the next evaluation of a resumed run writes one")
    else:
        lines.append(
            f"no best_model.zip, no evaluations.csv: no evaluation ran (the first is due at eval_freq = "
            f"{config.eval_freq:,} timesteps, the run has {model.num_timesteps:,}); use final_model.zip"
        )
    found = _checkpoints(run_dir)
    if found:
        lines.append(f"{run_dir / 'checkpoints'}: {', '.join(p.name for p in found)} "
                     f"(every {config.checkpoint_freq:,} timesteps and at the end)")
    return lines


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
