"""Training configuration of the PPO baseline: RL-Zoo-style YAML files, validated.

One YAML file per env id (``baselines/configs/<Name>-v0.yml``), a mapping
``{env_id: {key: value}}``. Keys: ``RUN_KEYS`` (policy, n_envs, n_timesteps, normalize,
env_kwargs, action_scale, eval_freq, eval_seconds, checkpoint_freq; position_penalty,
heading_penalty, termination_penalty: the training reward's shaping, ``baselines.sb3_vec_env``)
and the PPO keywords in ``PPO_KEYS``. Differences from the Zoo: no ``eval()`` of strings, so
``policy_kwargs`` is a YAML mapping (``activation_fn`` is a name: tanh, relu, elu) and
``normalize`` is a bool or a mapping of ``VecNormalize`` keywords; ``learning_rate`` may be
``lin_<float>`` (linear decay to 0, as in the Zoo). Unknown keys are refused with the list of
valid ones.
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym

CONFIG_DIR = Path(__file__).parent / "configs"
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


def read_run(run_dir: Path) -> dict[str, Any]:
    """The ``run.json`` of a training run directory, for ``--resume`` (a FileNotFoundError if there is none)."""
    run_file = Path(run_dir) / "run.json"
    if not run_file.is_file():
        raise FileNotFoundError(f"--resume {run_dir}: no run.json there (not a training run directory)")
    return json.loads(run_file.read_text())


def check_run(run_dir: Path, run: dict[str, Any], **given: Any) -> None:
    """A ValueError for each ``given`` value (a command-line option; None: not given) that is not the run's own."""
    for name, value in given.items():
        if value is not None and value != run.get(name):
            raise ValueError(f"--resume {run_dir}: the run has {name}={run.get(name)!r}; do not pass {name}={value!r}")


def default_config_path(env_id: str) -> Path:
    """``baselines/configs/<Name>-v0.yml`` for ``mobile_envs/<Name>-v0``."""
    return CONFIG_DIR / f"{env_id.split('/')[-1]}.yml"


def _read_section(path: Path, env_id: str) -> dict[str, Any]:
    """``env_id``'s section of the YAML file ``path`` (``yaml.safe_load``), its keys checked."""
    import yaml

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
    return section


def _env_kwargs(path: Path, section: dict[str, Any]) -> dict[str, Any]:
    env_kwargs = section.get("env_kwargs") or {}
    if not isinstance(env_kwargs, dict):
        raise ValueError(f"hyperparameter file {path}: env_kwargs must be a mapping, got {env_kwargs!r}")
    return dict(env_kwargs)


def training_env_kwargs(env_id: str, path: str | Path | None = None) -> dict[str, Any]:
    """The env keywords PPO is trained on for ``env_id`` (its config's ``env_kwargs``; default
    the committed ``baselines/configs/<Name>-v0.yml``). Reads the file only: no torch import."""
    path = default_config_path(env_id) if path is None else Path(path)
    return _env_kwargs(path, _read_section(path, env_id))


def load_config(path: str | Path, env_id: str) -> TrainConfig:
    """Read and validate ``env_id``'s section of the YAML file ``path`` (``yaml.safe_load``)."""
    path = Path(path)
    section = _read_section(path, env_id)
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
    env_kwargs = _env_kwargs(path, section)
    names = ("policy", "n_envs", "n_timesteps", "eval_freq", "checkpoint_freq")
    values = {key: section[key] for key in names if key in section}
    for key in ("n_envs", "n_timesteps", "eval_freq", "checkpoint_freq"):
        if key in values:
            values[key] = _positive_int(path, key, values[key])
    config = TrainConfig(
        env_id=env_id,
        action_scale=tuple(float(v) for v in section["action_scale"]),
        normalize=normalize,
        env_kwargs=env_kwargs,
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
    """A float > 0, or ``lin_<float>`` with <float> > 0: lr(progress_remaining) = progress_remaining × <float>."""
    where = f"hyperparameter file {path}: " if path else ""
    expected = "a number > 0 or 'lin_<number > 0>' (e.g. 3e-4 or lin_3e-4)"
    if isinstance(value, str) and value.startswith("lin_"):
        try:
            initial = float(value[4:])
        except ValueError:
            raise ValueError(f"{where}learning_rate must be {expected}, got {value!r}") from None
        if not (math.isfinite(initial) and initial > 0):
            raise ValueError(f"{where}learning_rate must be {expected}, got {value!r}")
        return LinearSchedule(initial)
    if isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value) and value > 0:
        return float(value)
    raise ValueError(f"{where}learning_rate must be {expected}, got {value!r}")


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


def ppo_kwargs(config: TrainConfig) -> dict[str, Any]:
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
