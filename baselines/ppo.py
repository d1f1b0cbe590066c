"""The PPO baseline (stable-baselines3): configuration, training with checkpoints, loading an agent.

Training configuration: one YAML file per env id in the RL Zoo style
(``baselines/configs/<Name>-v0.yml``), a mapping ``{env_id: {key: value}}``. Keys:
``RUN_KEYS`` (policy, n_envs, n_timesteps, normalize, env_kwargs, action_scale, eval_freq,
eval_seconds, checkpoint_freq; position_penalty, heading_penalty, termination_penalty: the
training reward's shaping, ``baselines.sb3_vec_env``) and the PPO keywords in ``PPO_KEYS``. Differences from the Zoo:
no ``eval()`` of strings, so ``policy_kwargs`` is a YAML mapping (``activation_fn`` is a
name: tanh, relu, elu) and ``normalize`` is a bool or a mapping of ``VecNormalize`` keywords;
``learning_rate`` may be ``lin_<float>`` (linear decay to 0, as in the Zoo). Unknown keys are
refused with the list of valid ones.

Action scaling: the policy acts in [−1, 1]^m and the env receives ``action_scale ⊙ a``
[rad/s] (``baselines.sb3_vec_env``). ``action_scale`` is stored inside the saved zip (the
model's ``mobile_envs`` attribute, a JSON dict with env id, robot, action_scale,
observation_names), so a zip loaded with ``load_agent`` maps back to physical actions; the
zip still loads with plain ``PPO.load`` (whose ``predict`` then returns normalised actions).

Run directory (``out_dir``)::

    config.yml                      the configuration used (``--resume`` reads it)
    run.json                        env id, seed, total timesteps
    checkpoints/ppo_<T>_steps.zip   every checkpoint_freq steps, on Ctrl-C and at the end
    checkpoints/ppo_<T>_steps_vecnormalize.pkl   VecNormalize statistics, if used
    best_model.zip (+ _vecnormalize.pkl)         best seed-circle evaluation so far
    final_model.zip (+ _vecnormalize.pkl)        at the end of training
    evaluations.csv                 timesteps, episode reward, RMS position/heading error

Every file is written to a temporary name and moved into place with ``os.replace``, so a kill
mid-write leaves the previous checkpoint intact. ``--timesteps`` is the run's total budget:
``--resume`` continues from the newest checkpoint (``num_timesteps`` preserved,
``reset_num_timesteps=False``) and trains the remaining ``timesteps − num_timesteps``.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import os
import pickle
import re
import signal
import threading
import time
import zipfile
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from baselines.sb3_vec_env import physical_action
from mobile_envs import ROBOT_ENV_IDS

Array = np.ndarray

CONFIG_DIR = Path(__file__).parent / "configs"
PRETRAINED_DIR = Path(__file__).parent / "pretrained"
PPO_KEYS = (
    "learning_rate",
    "n_steps",
    "batch_size",
    "n_epochs",
    "gamma",
    "gae_lambda",
    "clip_range",
    "clip_range_vf",
    "normalize_advantage",
    "ent_coef",
    "vf_coef",
    "max_grad_norm",
    "use_sde",
    "sde_sample_freq",
    "target_kl",
    "policy_kwargs",
)
RUN_KEYS = (
    "policy",
    "n_envs",
    "n_timesteps",
    "normalize",
    "env_kwargs",
    "action_scale",
    "eval_freq",
    "eval_seconds",
    "checkpoint_freq",
    "position_penalty",
    "heading_penalty",
    "termination_penalty",
)
POLICY_KWARGS_KEYS = ("net_arch", "activation_fn", "log_std_init", "ortho_init")
NORMALIZE_KEYS = ("norm_obs", "norm_reward", "clip_obs", "clip_reward", "gamma")
ACTIVATIONS = ("tanh", "relu", "elu")
CHECKPOINT_PATTERN = re.compile(r"^ppo_(\d+)_steps\.zip$")
KEPT_CHECKPOINTS = 3
EVALUATION_FIELDS = ("timesteps", "wall_seconds", "episode_reward", "rms_position_error", "rms_heading_error", "steps")


# -- configuration ----------------------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class TrainConfig:
    """One env id's training configuration (a section of a ``baselines/configs`` YAML file)."""

    env_id: str
    action_scale: tuple[float, ...]
    policy: str = "MlpPolicy"
    n_envs: int = 16
    n_timesteps: int = 1_000_000
    normalize: dict[str, Any] | None = None
    env_kwargs: dict[str, Any] = dataclasses.field(default_factory=dict)
    eval_freq: int = 50_000
    eval_seconds: float = 20.0
    checkpoint_freq: int = 100_000
    position_penalty: float = 0.0
    heading_penalty: float = 0.0
    termination_penalty: float = 0.0
    ppo_kwargs: dict[str, Any] = dataclasses.field(default_factory=dict)

    def to_yaml_dict(self) -> dict[str, Any]:
        """The configuration in the YAML file's form, ``{env_id: {key: value}}``."""
        section = {key: getattr(self, key) for key in RUN_KEYS if key != "normalize"}
        section["action_scale"] = list(self.action_scale)
        section["normalize"] = self.normalize if self.normalize is not None else False
        section.update(self.ppo_kwargs)
        return {self.env_id: section}


def default_config_path(env_id: str) -> Path:
    """``baselines/configs/<Name>-v0.yml`` for ``mobile_envs/<Name>-v0``."""
    return CONFIG_DIR / f"{env_id.split('/')[-1]}.yml"


def load_config(path: str | Path, env_id: str) -> TrainConfig:
    """Read and validate ``env_id``'s section of the YAML file ``path`` (``yaml.safe_load``)."""
    import yaml

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"hyperparameter file {path} does not exist")
    try:
        document = yaml.safe_load(path.read_text())
    except yaml.YAMLError as error:
        raise ValueError(f"hyperparameter file {path} is not valid YAML: {error}") from None
    if not isinstance(document, dict) or env_id not in document:
        found = sorted(document) if isinstance(document, dict) else type(document).__name__
        raise ValueError(f"hyperparameter file {path} has no section for {env_id!r} (found {found})")
    section = document[env_id]
    if not isinstance(section, dict):
        raise ValueError(f"hyperparameter file {path}: section {env_id!r} must be a mapping, got {section!r}")
    _refuse_unknown(path, env_id, section, RUN_KEYS + PPO_KEYS)
    if "action_scale" not in section:
        raise ValueError(f"hyperparameter file {path}: {env_id!r} needs action_scale (physical half-ranges, rad/s)")
    ppo_kwargs = {key: section[key] for key in PPO_KEYS if key in section}
    if "policy_kwargs" in ppo_kwargs:
        _refuse_unknown(path, f"{env_id}.policy_kwargs", ppo_kwargs["policy_kwargs"], POLICY_KWARGS_KEYS)
        activation = ppo_kwargs["policy_kwargs"].get("activation_fn", "tanh")
        if activation not in ACTIVATIONS:
            raise ValueError(
                f"hyperparameter file {path}: activation_fn must be one of {ACTIVATIONS}, got {activation!r}"
            )
    if "learning_rate" in ppo_kwargs:
        _learning_rate(ppo_kwargs["learning_rate"], path)
    normalize = section.get("normalize", False)
    if isinstance(normalize, dict):
        _refuse_unknown(path, f"{env_id}.normalize", normalize, NORMALIZE_KEYS)
        normalize = dict(normalize)
    elif isinstance(normalize, bool):
        normalize = {"norm_obs": True, "norm_reward": False} if normalize else None
    else:
        raise ValueError(f"hyperparameter file {path}: normalize must be true, false or a mapping, got {normalize!r}")
    env_kwargs = section.get("env_kwargs") or {}
    if not isinstance(env_kwargs, dict):
        raise ValueError(f"hyperparameter file {path}: env_kwargs must be a mapping, got {env_kwargs!r}")
    names = ("policy", "n_envs", "n_timesteps", "eval_freq", "checkpoint_freq")
    values = {key: section[key] for key in names if key in section}
    for key in ("n_envs", "n_timesteps", "eval_freq", "checkpoint_freq"):
        if key in values:
            values[key] = _positive_int(path, key, values[key])
    config = TrainConfig(
        env_id=env_id,
        action_scale=tuple(float(v) for v in section["action_scale"]),
        normalize=normalize,
        env_kwargs=dict(env_kwargs),
        eval_seconds=float(section.get("eval_seconds", 20.0)),
        position_penalty=float(section.get("position_penalty", 0.0)),
        heading_penalty=float(section.get("heading_penalty", 0.0)),
        termination_penalty=float(section.get("termination_penalty", 0.0)),
        ppo_kwargs=ppo_kwargs,
        **values,
    )
    _check_env(config, path)
    return config


def _refuse_unknown(path: Path, where: str, mapping: Any, valid: Sequence[str]) -> None:
    if not isinstance(mapping, dict):
        raise ValueError(f"hyperparameter file {path}: {where} must be a mapping, got {mapping!r}")
    unknown = sorted(set(mapping) - set(valid))
    if unknown:
        raise ValueError(
            f"hyperparameter file {path}: unknown key(s) {unknown} in {where}; valid keys: {', '.join(valid)}"
        )


def _positive_int(path: Path, key: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or value < 1 or value != int(value):
        raise ValueError(f"hyperparameter file {path}: {key} must be a positive integer, got {value!r}")
    return int(value)


def _learning_rate(value: Any, path: Path | str = "") -> float | Callable[[float], float]:
    """A float, or ``lin_<float>``: lr(progress_remaining) = progress_remaining × <float>."""
    if isinstance(value, str) and value.startswith("lin_"):
        initial = float(value[4:])
        return LinearSchedule(initial)
    if isinstance(value, (int, float)) and not isinstance(value, bool) and value > 0:
        return float(value)
    raise ValueError(f"hyperparameter file {path}: learning_rate must be > 0 or 'lin_<float>', got {value!r}")


@dataclasses.dataclass(frozen=True)
class LinearSchedule:
    """lr = initial × progress_remaining (1 at the start of training, 0 at the end)."""

    initial: float

    def __call__(self, progress_remaining: float) -> float:
        return progress_remaining * self.initial


def _check_env(config: TrainConfig, path: Path) -> None:
    """Build the env once so bad env_kwargs or action_scale fail now, naming the file."""
    from baselines.sb3_vec_env import check_action_scale

    try:
        env = make_env(config.env_id, **config.env_kwargs)
    except (TypeError, ValueError) as error:
        raise ValueError(f"hyperparameter file {path}: bad env_kwargs for {config.env_id}: {error}") from None
    try:
        check_action_scale(config.action_scale, env.action_space)
    except ValueError as error:
        raise ValueError(f"hyperparameter file {path}: {error}") from None
    finally:
        env.close()


def make_env(env_id: str, **env_kwargs: Any) -> gym.Env:
    """``gym.make(env_id, **env_kwargs)`` after registering the mobile_envs ids."""
    import mobile_envs  # noqa: F401

    return gym.make(env_id, **env_kwargs)


def _ppo_kwargs(config: TrainConfig) -> dict[str, Any]:
    import torch.nn as nn

    kwargs = dict(config.ppo_kwargs)
    if "learning_rate" in kwargs:
        kwargs["learning_rate"] = _learning_rate(kwargs["learning_rate"])
    if "policy_kwargs" in kwargs:
        policy_kwargs = dict(kwargs["policy_kwargs"])
        activation = policy_kwargs.pop("activation_fn", "tanh")
        policy_kwargs["activation_fn"] = {"tanh": nn.Tanh, "relu": nn.ReLU, "elu": nn.ELU}[activation]
        kwargs["policy_kwargs"] = policy_kwargs
    return kwargs


# -- the agent ----------------------------------------------------------------------------------
class PPOAgent:
    """A trained PPO policy that reads raw env observations and returns physical actions.

    ``predict`` applies, in order: the VecNormalize observation statistics (if the agent was
    trained with them), the policy, and u = action_scale ⊙ clip(a, −1, 1) [rad/s].
    """

    def __init__(self, model: Any, action_scale: Sequence[float], normalizer: Any = None, robot: str = "") -> None:
        self.model = model
        self.action_scale = np.asarray(action_scale, dtype=np.float64)
        self.normalizer = normalizer
        self.robot = robot
        self.observation_size = int(model.observation_space.shape[0])
        model.policy.set_training_mode(False)

    def predict(
        self,
        observation: Array,
        state: Any = None,
        episode_start: Array | None = None,
        deterministic: bool = True,
    ) -> tuple[Array, Any]:
        """Physical action(s) for observation(s) of shape (k,) or (N, k); ``state`` passes through."""
        obs = np.asarray(observation, dtype=np.float32)
        if obs.shape[-1:] != (self.observation_size,) or obs.ndim not in (1, 2):
            size = self.observation_size
            raise ValueError(f"observation must have shape ({size},) or (N, {size}), got {obs.shape}")
        batch = obs.reshape(-1, self.observation_size)
        if self.normalizer is not None:
            batch = self.normalizer.normalize_obs(batch)
        import torch

        # The policy's distribution directly (what PPO.predict calls, without its per-call
        # checks and conversions: about 2.5x faster for the benchmark's small batches).
        with torch.no_grad():
            tensor = torch.as_tensor(np.asarray(batch, dtype=np.float32))
            action = self.model.policy.get_distribution(tensor).get_actions(deterministic=deterministic).numpy()
        physical = physical_action(action, self.action_scale).astype(np.float32)
        return (physical[0] if obs.ndim == 1 else physical), state


def vecnormalize_path(model_path: str | Path) -> Path:
    """Where the VecNormalize statistics of ``<stem>.zip`` live: ``<stem>_vecnormalize.pkl``."""
    model_path = Path(model_path)
    return model_path.with_name(model_path.stem + "_vecnormalize.pkl")


def pretrained_path(robot: str) -> Path:
    """The shipped agent for ``robot``: ``baselines/pretrained/ppo_<robot>.zip``."""
    if robot not in ROBOT_ENV_IDS:
        raise ValueError(f"robot must be one of {sorted(ROBOT_ENV_IDS)}, got {robot!r}")
    return PRETRAINED_DIR / f"ppo_{robot}.zip"


def load_agent(path: str | Path | None, env: Any) -> PPOAgent:
    """Load a saved PPO agent for ``env`` (single or vector ``mobile_envs`` env).

    ``path=None`` loads the shipped agent for the env's robot. Raises FileNotFoundError for a
    missing model (or its VecNormalize statistics) and ValueError, naming the file, for a file
    that is not an SB3 PPO zip or a model trained for another robot.
    """
    from stable_baselines3 import PPO

    task = env.unwrapped.task
    robot = task.robot.name
    path = pretrained_path(robot) if path is None else Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"PPO model file {path} does not exist")
    try:
        model = PPO.load(path, device="cpu")
    except (zipfile.BadZipFile, KeyError, ValueError, EOFError, RuntimeError, pickle.UnpicklingError) as error:
        raise ValueError(
            f"PPO model file {path} is not a readable stable-baselines3 PPO zip ({type(error).__name__}: {error})"
        ) from None
    meta = getattr(model, "mobile_envs", None)
    if not isinstance(meta, dict) or "action_scale" not in meta:
        raise ValueError(
            f"PPO model file {path} has no mobile_envs agent config (action_scale); was it saved by baselines.ppo?"
        )
    expected = task.observation_space.shape
    if meta.get("robot") != robot or model.observation_space.shape != expected:
        raise ValueError(
            f"PPO model file {path} was trained for robot {meta.get('robot')!r} with observations of shape "
            f"{model.observation_space.shape}, but the env is {robot!r} with observations of shape {expected}"
        )
    if model.action_space.shape != task.action_space.shape or len(meta["action_scale"]) != task.action_space.shape[0]:
        raise ValueError(
            f"PPO model file {path} has action shape {model.action_space.shape}, the env {task.action_space.shape}"
        )
    normalizer = None
    if meta.get("normalize"):
        stats = vecnormalize_path(path)
        if not stats.is_file():
            raise FileNotFoundError(f"PPO model file {path} was trained with VecNormalize but {stats} does not exist")
        try:
            with open(stats, "rb") as handle:
                normalizer = pickle.load(handle)
        except (pickle.UnpicklingError, EOFError, AttributeError) as error:
            raise ValueError(f"VecNormalize statistics {stats} are unreadable ({error})") from None
    return PPOAgent(model, meta["action_scale"], normalizer, robot)


# -- evaluation --------------------------------------------------------------------------------
def evaluate_episode(
    policy: Any, env: gym.Env, seed: int = 0, options: dict[str, Any] | None = None
) -> dict[str, float]:
    """One deterministic episode of ``policy.predict`` on a single env.

    Returns the episode reward, RMS ‖h^d − O_m‖ [m] and RMS e_θ [rad] over the steps (from
    ``info["position_error"]`` and ``info["heading_error"]``), the step count and whether the
    episode terminated (tracking lost).
    """
    observation, _ = env.reset(seed=seed, options=options)
    total, squared_position, squared_heading, steps = 0.0, 0.0, 0.0, 0
    terminated = truncated = False
    episode_start = np.array([True])
    while not (terminated or truncated):
        action, _ = policy.predict(observation, episode_start=episode_start, deterministic=True)
        episode_start = np.array([False])
        observation, reward, terminated, truncated, info = env.step(action)
        total += reward
        squared_position += float(np.sum(np.square(info["position_error"])))
        squared_heading += float(info["heading_error"]) ** 2
        steps += 1
    return {
        "episode_reward": total,
        "rms_position_error": float(np.sqrt(squared_position / steps)),
        "rms_heading_error": float(np.sqrt(squared_heading / steps)),
        "steps": steps,
        "terminated": bool(terminated),
    }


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


def plot_training_curve(
    run_dir: str | Path,
    output: str | Path,
    title: str = "",
    references: dict[str, dict[str, float]] | None = None,
) -> Path:
    """PNG of the seed-circle evaluations vs timesteps: episode reward, RMS position and heading error.

    The star marks the evaluation with the highest reward (the kept ``best_model.zip``).
    ``references`` maps a label (e.g. ``"lyapunov"``) to values of the same keys
    (``episode_reward``, ``rms_position_error``, ``rms_heading_error``), drawn as dashed lines.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = read_evaluations(run_dir)
    if not rows:
        raise ValueError(f"no evaluations.csv rows in {run_dir} to plot")
    steps = [row["timesteps"] for row in rows]
    best = max(rows, key=lambda row: row["episode_reward"])
    figure, axes = plt.subplots(1, 3, figsize=(12, 3.4))
    for axis, key, label in zip(
        axes,
        ("episode_reward", "rms_position_error", "rms_heading_error"),
        ("episode reward", "RMS position error [m]", "RMS heading error [rad]"),
        strict=True,
    ):
        axis.plot(steps, [row[key] for row in rows], marker=".", label="PPO")
        axis.plot(best["timesteps"], best[key], marker="*", markersize=12, linestyle="", label="best (kept)")
        for index, (name, values) in enumerate((references or {}).items()):
            if key in values:
                axis.axhline(values[key], linestyle="--", linewidth=1, color=f"C{2 + index}", label=name)
        axis.set_xlabel("timesteps")
        axis.set_ylabel(label)
        if key != "episode_reward":
            axis.set_yscale("log")
        axis.grid(alpha=0.3)
    axes[-1].legend(fontsize=8)
    figure.suptitle(title or f"PPO seed-circle evaluation ({Path(run_dir).name})")
    figure.tight_layout()
    output = Path(output)
    figure.savefig(output, dpi=100)
    plt.close(figure)
    return output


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
        model = PPO(config.policy, venv, seed=seed, device="cpu", verbose=verbose, tensorboard_log=tensorboard_log,
                    **_ppo_kwargs(config))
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
