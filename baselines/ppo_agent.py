"""A trained PPO agent as a policy with ``predict``: loading, action scaling, one evaluation episode.

Action scaling: the policy acts in [−1, 1]^m and the env receives ``action_scale ⊙ a``
[rad/s] (``baselines.sb3_vec_env``). ``action_scale`` is stored inside the saved zip (the
model's ``mobile_envs`` attribute, a JSON dict with env id, robot, action_scale,
observation_names, observation_options), so a zip loaded with ``load_agent`` maps back to
physical actions; the zip still loads with plain ``PPO.load`` (whose ``predict`` then returns
normalised actions).

Observation options: the env keywords that add observation entries (``OBSERVATION_OPTIONS``:
``previous_action``, ``reference_preview``) are stored with the agent as it was trained.
``load_agent`` does not wrap or change the env it is given: an env made without the agent's
options is a ValueError naming the keyword to add. ``observation_kwargs(path, robot)`` reads
them from the zip (no torch), so the commands that build envs for the agent
(``evaluate``, ``benchmark``, ``robustness``) make them with the right observation.
"""

from __future__ import annotations

import contextlib
import json
import pickle
import warnings
import zipfile
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from baselines.policy_io import observation_batch, physical_action
from mobile_envs import ROBOT_ENV_IDS

Array = np.ndarray

PRETRAINED_DIR = Path(__file__).parent / "pretrained"
# The env keywords that add observation entries, with the value that adds none.
OBSERVATION_OPTIONS: dict[str, Any] = {"previous_action": False, "reference_preview": False}


def observation_options(env_kwargs: dict[str, Any]) -> dict[str, Any]:
    """The observation options (``OBSERVATION_OPTIONS``) set by ``env_kwargs``, defaults filled in,
    as JSON values (a preview's times as a list)."""
    options = {}
    for keyword, default in OBSERVATION_OPTIONS.items():
        value = env_kwargs.get(keyword, default)
        options[keyword] = value if isinstance(value, bool) else [float(t) for t in value]
    return options


def _env_options(task: Any) -> dict[str, Any]:
    """The observation options of an env's task, in ``observation_options`` form."""
    preview = [float(t) for t in task.layout.preview_times]
    return {"previous_action": bool(task.layout.previous_action), "reference_preview": preview or False}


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
        obs = np.asarray(observation)
        batch = observation_batch(obs, self.observation_size, np.float32)
        if self.normalizer is not None:
            batch = self.normalizer.normalize_obs(batch)
        import torch

        # The policy's layers directly (what PPO.predict calls, without its per-call checks and conversions:
        # about 2.5x faster for the benchmark's small batches); the deterministic action is the Gaussian's mean,
        # the action net's output (DiagGaussianDistribution.mode), so the distribution object is not built.
        policy = self.model.policy
        with torch.no_grad():
            tensor = torch.as_tensor(np.asarray(batch, dtype=np.float32))
            if deterministic:
                features = policy.extract_features(tensor, policy.pi_features_extractor)
                action = policy.action_net(policy.mlp_extractor.forward_actor(features)).numpy()
            else:
                action = policy.get_distribution(tensor).get_actions(deterministic=False).numpy()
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
    that is not an SB3 PPO zip, a model trained for another robot, or an env made without the
    observation options the agent was trained with (the message names the keyword to add; the
    env is never wrapped or changed here).
    """
    from stable_baselines3 import PPO

    task = env.unwrapped.task
    robot = task.robot.name
    path = model_path(path, robot)
    try:
        model = PPO.load(path, device="cpu")
    except (
        zipfile.BadZipFile,
        KeyError,
        ValueError,
        EOFError,
        RuntimeError,
        AssertionError,  # SB3 asserts on a zip without its "data" entry
        pickle.UnpicklingError,
    ) as error:
        raise ValueError(
            f"PPO model file {path} is not a readable stable-baselines3 PPO zip ({type(error).__name__}: {error})"
        ) from None
    meta = getattr(model, "mobile_envs", None)
    if not isinstance(meta, dict) or "action_scale" not in meta:
        raise ValueError(
            f"PPO model file {path} has no mobile_envs agent config (action_scale); was it saved by baselines.ppo?"
        )
    trained = meta.get("observation_options", dict(OBSERVATION_OPTIONS))
    if meta.get("robot") == robot:
        _check_observation_options(path, trained, task)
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
    _warn_beyond_limits(path, meta["action_scale"], task.action_space.high)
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


def _warn_beyond_limits(path: Path, action_scale: Any, high: Any) -> None:
    """Warn if the agent's action scale exceeds the env's action limits (it was trained under other limits).

    The agent's action is ``action_scale`` × its policy's output in [-1, 1]; where a scale is above the env's
    ``action_space.high`` the env clips it, so the agent drives another robot than the one it was trained on."""
    scale, limit = np.abs(np.asarray(action_scale, dtype=float)), np.asarray(high, dtype=float)
    over = np.flatnonzero(scale > limit * (1 + 1e-9))
    if over.size:
        entries = ", ".join(f"action {i}: {scale[i]:g} > {limit[i]:g}" for i in over)
        warnings.warn(
            f"PPO model file {path} was trained with an action scale beyond this env's limits ({entries}); "
            "the env clips those actions: retrain it under these limits (mobile-envs train)",
            stacklevel=3,
        )


def _check_observation_options(path: Path, trained: dict[str, Any], task: Any) -> None:
    """ValueError naming the keyword(s) to add unless ``task``'s observation is the one the agent was trained on."""
    want, have = _expanded(trained), _env_options(task)
    wrong = [key for key in OBSERVATION_OPTIONS if want[key] != have[key]]
    if wrong:
        fix = ", ".join(f"{key}={trained.get(key, OBSERVATION_OPTIONS[key])!r}" for key in wrong)
        raise ValueError(
            f"PPO model file {path} was trained on observations with {fix}, but the env has "
            f"{', '.join(f'{key}={have[key]!r}' for key in wrong)}; make the env with {fix} "
            f"(gym.make(env_id, {fix}, ...))"
        )


def _expanded(options: dict[str, Any]) -> dict[str, Any]:
    """Stored observation options in ``_env_options`` form (``reference_preview=True`` as its default times)."""
    from mobile_envs.task import DEFAULT_PREVIEW

    preview = options.get("reference_preview", False)
    preview = list(DEFAULT_PREVIEW) if preview is True else [float(t) for t in preview or ()] or False
    return {"previous_action": bool(options.get("previous_action", False)), "reference_preview": preview}


def observation_kwargs(path: str | Path | None, robot: str) -> dict[str, Any]:
    """The env keywords (``OBSERVATION_OPTIONS``) the agent at ``path`` (None: the shipped one for
    ``robot``) was trained with, the non-default ones only; read from the zip without torch."""
    path = model_path(path, robot)
    with zipfile.ZipFile(path) as archive:
        try:
            meta = json.loads(archive.read("data")).get("mobile_envs", {})
        except (json.JSONDecodeError, UnicodeDecodeError, AttributeError) as error:
            raise ValueError(f"PPO model file {path} has an unreadable data entry ({error})") from None
    trained = meta.get("observation_options", {}) if isinstance(meta, dict) else {}
    return {key: trained[key] for key in OBSERVATION_OPTIONS if trained.get(key, OBSERVATION_OPTIONS[key]) is not False}


def model_path(path: str | Path | None, robot: str) -> Path:
    """``path`` (None: the shipped agent of ``robot``) after checking it is an intact model zip:
    ValueError for a directory or a damaged file, FileNotFoundError for a missing one."""
    if path is None and not pretrained_path(robot).is_file():
        env_id = ROBOT_ENV_IDS[robot]
        raise FileNotFoundError(
            f"no PPO agent is shipped for {env_id} (expected {pretrained_path(robot)}); train one with "
            f"'mobile-envs train --env {env_id} --config FILE --out DIR' and pass --model DIR/best_model.zip"
        )
    path = pretrained_path(robot) if path is None else Path(path)
    if path.is_dir():
        raise ValueError(f"PPO model file {path} is a directory; give the .zip file (e.g. {path / 'best_model.zip'})")
    if not path.is_file():
        raise FileNotFoundError(f"PPO model file {path} does not exist")
    check_model_zip(path)
    return path


MODEL_ZIP_ENTRIES = ("data", "policy.pth")  # what every SB3 PPO save holds


def check_model_zip(path: Path) -> None:
    """ValueError, naming ``path``, unless it is an intact zip with SB3's entries (an empty,
    truncated or corrupted file is the likeliest real damage)."""
    size = path.stat().st_size
    if size == 0:
        raise ValueError(f"PPO model file {path} is empty (0 bytes); was its training run stopped while saving?")
    try:
        with zipfile.ZipFile(path) as archive:
            missing = [name for name in MODEL_ZIP_ENTRIES if name not in archive.namelist()]
            damaged = archive.testzip()
    except (zipfile.BadZipFile, EOFError, OSError) as error:
        raise ValueError(
            f"PPO model file {path} ({size} bytes) is not a readable zip, perhaps truncated ({error})"
        ) from None
    if missing:
        raise ValueError(
            f"PPO model file {path} ({size} bytes) is a zip without {missing}: truncated, or not a "
            "stable-baselines3 PPO save"
        )
    if damaged is not None:
        raise ValueError(f"PPO model file {path} is damaged: its entry {damaged!r} fails the CRC check")


@contextlib.contextmanager
def one_torch_thread() -> Iterator[None]:
    """Run the block with ``torch.set_num_threads(1)`` and restore the caller's count after it.

    The agents' networks are small (64 × 64): one thread is fastest, and where processes share
    the cores (the benchmark's ``--jobs`` workers, other users' jobs) torch's default of one
    thread per core lets the processes' spinning threads fight over them (measured on the
    2-core machine: one 5 s robustness point of the (3,0) robot with PPO took 15.2 s beside a
    sweep's two workers at two threads each, and 0.88 s on the quiet machine).
    """
    import torch

    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        yield
    finally:
        torch.set_num_threads(threads)


# -- evaluation --------------------------------------------------------------------------------
def evaluate_episode(
    policy: Any, env: gym.Env, seed: int = 0, options: dict[str, Any] | None = None
) -> dict[str, float]:
    """One deterministic episode of ``policy.predict`` on a single env, scored like the benchmark.

    The episode is recorded by ``mobile_envs.rollout.rollout`` and scored by
    ``mobile_envs.metrics.episode_metrics`` (the one scoring path of the project: time-RMS by
    the trapezoid rule from t = 0). Returns the episode reward (the metrics' ``return``), RMS
    ‖h^d − O_m‖ [m], RMS e_θ [rad], the step count and whether the episode terminated
    (tracking lost).
    """
    from mobile_envs.metrics import episode_metrics
    from mobile_envs.rollout import rollout

    (episode,) = rollout(env, policy, episodes=1, seed=seed, options=options)
    metrics = episode_metrics(episode)
    return {
        "episode_reward": metrics["return"],
        "rms_position_error": metrics["rms_position_error"],
        "rms_heading_error": metrics["rms_heading_error"],
        "steps": episode.steps,
        "terminated": episode.terminated,
    }
