"""A policy trained by the JAX backend (``baselines.jax_rl``) as an SB3-style ``predict``, in numpy.

The exported file (``.npz``, written by ``save_policy``; numpy only, no JAX needed to run it)
holds the actor's layers ``w0, b0, w1, b1, …`` (o ↦ tanh/relu/elu(o W_0 + b_0) … W_L + b_L),
``log_std`` (PPO's state-independent log σ) and, when the agent was trained with observation
normalisation, ``obs_mean`` / ``obs_var``; and ``meta``, a JSON string: format, version,
algo (``ppo`` or ``sac``), env_id, robot, action_scale, observation_names, observation_options,
activation, squash (SAC's tanh), normalize ({clip_obs, epsilon} or null), seed, timesteps.

``predict(observation, state=None, episode_start=None, deterministic=True) -> (action, state)``:

* o_n = clip((o − μ) / sqrt(σ² + ε), −c, c) if normalised;
* PPO: a = μ_φ(o_n) (deterministic) or a ~ N(μ_φ(o_n), exp(log σ)²); SAC: the actor's output
  is [μ, log σ] (log σ clipped to [−20, 2]) and a = tanh(μ) or tanh of a sample;
* u = action_scale ⊙ clip(a, −1, 1) [rad/s] (``baselines.policy_io.physical_action``).

``load_jax_policy(path, env)`` checks the robot, the observation size and options (the same
messages as ``baselines.ppo_agent.load_agent``); ``make_jax_policy("ppo-jax", env, model)``
is the hook for ``baselines.evaluate.make_policy``: ``model=None`` loads the shipped file
``baselines/pretrained/<algo>-jax_<robot>.npz`` (the median seed).

Every seed of a shipped run (``tools/ship_jax_run.py``) is in
``baselines/pretrained/<algo>-jax_<robot>/seed_<s>.npz`` (``shipped_seed_paths``), with the run's
``record.json`` (``shipped_record``). The benchmark's ``ppo-jax`` / ``sac-jax`` rows run all of
them: ``SeedSetPolicy`` is one policy over S seeds, seed k driving the k-th of S equal contiguous
blocks of the batch, each block through that seed's own ``JaxPolicy.predict`` (the same actions,
bit for bit).
"""

from __future__ import annotations

import json
import os
import zipfile
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from baselines.policy_io import observation_batch, physical_action

Array = np.ndarray

FORMAT = "mobile-envs-jax-policy"
VERSION = 1
JAX_AGENTS = ("ppo-jax", "sac-jax")  # the controller names of the policies this module loads
PRETRAINED_DIR = Path(__file__).parent / "pretrained"
LOG_STD_BOUNDS = (-20.0, 2.0)  # SAC's clip of the actor's log σ
_ACTIVATIONS = {
    "tanh": np.tanh,
    "relu": lambda x: np.maximum(x, 0.0),
    "elu": lambda x: np.where(x > 0.0, x, np.expm1(np.minimum(x, 0.0))),
}


class JaxPolicy:
    """An exported JAX policy: raw env observations in, physical actions out (module docstring)."""

    def __init__(self, arrays: Mapping[str, Array], meta: dict[str, Any], seed: int | None = None) -> None:
        self.meta = dict(meta)
        self.layers = []
        i = 0
        while f"w{i}" in arrays:
            self.layers.append((np.asarray(arrays[f"w{i}"], np.float64), np.asarray(arrays[f"b{i}"], np.float64)))
            i += 1
        if not self.layers:
            raise ValueError("the policy arrays hold no layer (w0, b0)")
        activation = meta.get("activation", "tanh")
        if activation not in _ACTIVATIONS:
            raise ValueError(f"activation must be one of {sorted(_ACTIVATIONS)}, got {activation!r}")
        self.activation = _ACTIVATIONS[activation]
        self.action_scale = np.asarray(meta["action_scale"], dtype=np.float64)
        self.squash = bool(meta.get("squash", False))
        self.log_std = np.asarray(arrays["log_std"], np.float64) if "log_std" in arrays else None
        self.normalize = meta.get("normalize")
        if self.normalize:
            self.obs_mean = np.asarray(arrays["obs_mean"], np.float64)
            self.obs_scale = 1.0 / np.sqrt(np.asarray(arrays["obs_var"], np.float64) + self.normalize["epsilon"])
        self.observation_size = int(self.layers[0][0].shape[0])
        self.robot = meta.get("robot", "")
        m = self.action_scale.size
        outputs = self.layers[-1][0].shape[1]
        if outputs != (2 * m if self.squash else m):
            raise ValueError(f"the actor has {outputs} outputs; {m} actions need {2 * m if self.squash else m}")
        self.rng = np.random.default_rng(seed)

    def forward(self, batch: Array) -> Array:
        """The actor's output for (B, k) raw observations (normalised first if trained so)."""
        x = np.asarray(batch, dtype=np.float64)
        if self.normalize:
            clip = self.normalize["clip_obs"]
            x = np.clip((x - self.obs_mean) * self.obs_scale, -clip, clip)
        for w, b in self.layers[:-1]:
            x = self.activation(x @ w + b)
        w, b = self.layers[-1]
        return x @ w + b

    def predict(
        self,
        observation: Array,
        state: Any = None,
        episode_start: Array | None = None,
        deterministic: bool = True,
    ) -> tuple[Array, Any]:
        """Physical action(s) for observation(s) of shape (k,) or (N, k); ``state`` passes through."""
        obs = np.asarray(observation)
        out = self.forward(observation_batch(obs, self.observation_size, np.float64))
        m = self.action_scale.size
        if self.squash:
            mean, log_std = out[:, :m], np.clip(out[:, m:], *LOG_STD_BOUNDS)
            action = mean if deterministic else mean + np.exp(log_std) * self.rng.standard_normal(mean.shape)
            action = np.tanh(action)
        else:
            action = out if deterministic else out + np.exp(self.log_std) * self.rng.standard_normal(out.shape)
        physical = physical_action(action, self.action_scale).astype(np.float32)
        return (physical[0] if obs.ndim == 1 else physical), state


# -- files ---------------------------------------------------------------------------------------
def save_policy(path: str | Path, arrays: Mapping[str, Array], meta: dict[str, Any]) -> Path:
    """Write the policy file atomically (``<path>.tmp`` + ``os.replace``)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    meta = {"format": FORMAT, "version": VERSION, **meta}
    temporary = path.with_name(path.name + ".tmp")
    with open(temporary, "wb") as handle:
        np.savez(handle, meta=np.asarray(json.dumps(meta)), **{k: np.asarray(v) for k, v in arrays.items()})
        handle.flush()
        os.fsync(handle.fileno())
    os.replace(temporary, path)
    return path


def read_policy(path: str | Path) -> tuple[dict[str, Array], dict[str, Any]]:
    """(arrays, meta) of a policy file; FileNotFoundError or a ValueError naming the file."""
    path = Path(path)
    if path.is_dir():
        raise ValueError(f"policy file {path} is a directory; give the .npz file (e.g. {path / 'policy.npz'})")
    if not path.is_file():
        raise FileNotFoundError(f"policy file {path} does not exist")
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {key: data[key] for key in data.files}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as error:
        raise ValueError(f"policy file {path} is not a readable .npz ({type(error).__name__}: {error})") from None
    try:
        meta = json.loads(str(arrays.pop("meta")))
    except (KeyError, json.JSONDecodeError) as error:
        raise ValueError(
            f"policy file {path} has no readable meta entry ({error}); was it saved by save_policy?"
        ) from None
    if meta.get("format") != FORMAT:
        raise ValueError(f"policy file {path} is not a {FORMAT} file (format {meta.get('format')!r})")
    return arrays, meta


def observation_kwargs(path: str | Path) -> dict[str, Any]:
    """The env keywords (observation options) the policy at ``path`` was trained with, non-default ones only."""
    from baselines.ppo_agent import OBSERVATION_OPTIONS

    _, meta = read_policy(path)
    trained = meta.get("observation_options", {})
    return {key: trained[key] for key in OBSERVATION_OPTIONS if trained.get(key, OBSERVATION_OPTIONS[key]) is not False}


def load_jax_policy(path: str | Path, env: Any, seed: int | None = None) -> JaxPolicy:
    """The policy at ``path`` for ``env`` (single or vector ``mobile_envs`` env): ValueError, naming the
    file, for another robot, another observation size, or an env without the agent's observation options."""
    from baselines.ppo_agent import OBSERVATION_OPTIONS, _check_observation_options

    arrays, meta = read_policy(path)
    task = env.unwrapped.task
    robot = task.robot.name
    if meta.get("robot") == robot:
        _check_observation_options(Path(path), meta.get("observation_options", dict(OBSERVATION_OPTIONS)), task)
    policy = JaxPolicy(arrays, meta, seed)
    expected = task.observation_space.shape
    if meta.get("robot") != robot or (policy.observation_size,) != expected:
        raise ValueError(
            f"policy file {path} was trained for robot {meta.get('robot')!r} with observations of shape "
            f"({policy.observation_size},), but the env is {robot!r} with observations of shape {expected}"
        )
    if policy.action_scale.shape != task.action_space.shape:
        raise ValueError(
            f"policy file {path} has {policy.action_scale.size} actions, the env {task.action_space.shape}"
        )
    return policy


def pretrained_jax_path(name: str, robot: str) -> Path:
    """The shipped file of controller ``name`` (``JAX_AGENTS``) for ``robot``: ``pretrained/<name>_<robot>.npz``."""
    if name not in JAX_AGENTS:
        raise ValueError(f"name must be one of {JAX_AGENTS}, got {name!r}")
    return PRETRAINED_DIR / f"{name}_{robot}.npz"


def shipped_seed_dir(name: str, robot: str) -> Path:
    """The folder of every shipped seed of ``name`` (``JAX_AGENTS``) on ``robot``: ``pretrained/<name>_<robot>/``."""
    return pretrained_jax_path(name, robot).with_suffix("")


def shipped_seed_paths(name: str, robot: str) -> list[Path]:
    """The shipped seeds' files ``seed_<s>.npz`` of ``name`` on ``robot``, by seed (empty if none is shipped)."""
    folder = shipped_seed_dir(name, robot)
    files = folder.glob("seed_*.npz") if folder.is_dir() else []
    return sorted(files, key=lambda path: int(path.stem.removeprefix("seed_")))


def shipped_record(name: str, robot: str) -> dict[str, Any]:
    """The shipped run's ``record.json`` (``tools/ship_jax_run.py``); {} if there is none."""
    path = shipped_seed_dir(name, robot) / "record.json"
    return json.loads(path.read_text()) if path.is_file() else {}


class SeedSetPolicy:
    """Several seeds' ``JaxPolicy`` as one policy: for a batch of S·R observations, seed k (``seeds[k]``) acts
    on rows k R … (k + 1) R − 1 with its own MLP: the seeds' layers stacked, one batched matmul per layer for all
    of them (``_stack``; a loop over the seeds' own ``predict`` when their architectures differ, or for sampled
    actions), the same actions as seed k's own ``JaxPolicy.predict`` on its rows, bit for bit.

    ``row_blocks`` = S tells ``baselines.benchmark.ControllerMix`` how many blocks of sub-envs the row spans.
    ``observation_size`` is the seeds' (all equal); ``median_seed`` the shipped one (None if unknown)."""

    def __init__(self, policies: list[JaxPolicy], seeds: list[int], median_seed: int | None = None) -> None:
        if not policies or len(policies) != len(seeds):
            raise ValueError(f"a seed set needs one policy per seed, got {len(policies)} policies for seeds {seeds}")
        sizes = {policy.observation_size for policy in policies}
        if len(sizes) != 1:
            raise ValueError(f"the seeds' policies read observations of different sizes {sorted(sizes)}")
        if median_seed is not None and median_seed not in seeds:
            raise ValueError(f"median_seed must be one of the seeds {seeds}, got {median_seed!r}")
        self.policies, self.seeds, self.median_seed = list(policies), list(seeds), median_seed
        self.observation_size = sizes.pop()
        self.row_blocks = len(policies)
        self.meta = policies[0].meta
        self.stacked = self._stack()

    def _stack(self) -> dict[str, Any] | None:
        """The seeds' arrays stacked along a leading seed axis, when they share one architecture (layer shapes,
        activation, squash, normalisation, action scale): one batched matmul per layer for all seeds. None
        otherwise (``predict`` then loops over the seeds)."""
        first = self.policies[0]
        same = all(
            [w.shape for w, _ in p.layers] == [w.shape for w, _ in first.layers] and p.activation is first.activation
            and p.squash == first.squash and p.normalize == first.normalize
            and np.array_equal(p.action_scale, first.action_scale)
            for p in self.policies
        )  # fmt: skip
        if not same:
            return None
        stacked: dict[str, Any] = {
            "layers": [(np.stack([p.layers[i][0] for p in self.policies]),
                        np.stack([p.layers[i][1] for p in self.policies])[:, None, :])
                       for i in range(len(first.layers))],
        }  # fmt: skip
        if first.normalize:
            stacked["mean"] = np.stack([p.obs_mean for p in self.policies])[:, None, :]
            stacked["scale"] = np.stack([p.obs_scale for p in self.policies])[:, None, :]
        return stacked

    def predict(
        self,
        observation: Array,
        state: Any = None,
        episode_start: Array | None = None,
        deterministic: bool = True,
    ) -> tuple[Array, Any]:
        """Actions for (S R, k) observations, seed-major (class docstring); ``state`` passes through."""
        obs = np.asarray(observation)
        count = len(self.policies)
        if obs.ndim != 2 or len(obs) % count:
            raise ValueError(f"a seed set of {count} seeds needs a batch of a multiple of {count} observations, "
                             f"got shape {obs.shape}")  # fmt: skip
        rows = len(obs) // count
        if self.stacked is None or not deterministic:  # each seed's own predict (its own noise stream)
            parts = [policy.predict(obs[k * rows : (k + 1) * rows], deterministic=deterministic)[0]
                     for k, policy in enumerate(self.policies)]  # fmt: skip
            return np.concatenate(parts), state
        # JaxPolicy.forward and predict, step by step, on a (S, R, k) stack: the same operations on the same
        # operands (np.matmul multiplies each seed's (R, k) slice as the 2-D product does; the tests check the bits)
        first = self.policies[0]
        x = observation_batch(obs, self.observation_size, np.float64).reshape(count, rows, self.observation_size)
        if first.normalize:
            clip = first.normalize["clip_obs"]
            x = np.clip((x - self.stacked["mean"]) * self.stacked["scale"], -clip, clip)
        layers = self.stacked["layers"]
        for w, b in layers[:-1]:
            x = first.activation(np.matmul(x, w) + b)
        w, b = layers[-1]
        out = np.matmul(x, w) + b
        action = np.tanh(out[..., : first.action_scale.size]) if first.squash else out
        physical = physical_action(action, first.action_scale).astype(np.float32)
        return physical.reshape(count * rows, -1), state


def load_seed_set(name: str, env: Any) -> SeedSetPolicy:
    """Every shipped seed of ``name`` (``JAX_AGENTS``) for ``env``'s robot as one ``SeedSetPolicy``;
    FileNotFoundError naming the folder if none is shipped."""
    robot = env.unwrapped.task.robot.name
    paths = shipped_seed_paths(name, robot)
    if not paths:
        raise FileNotFoundError(f"no {name} seeds are shipped for robot {robot!r} (expected "
                                f"{shipped_seed_dir(name, robot)}/seed_<s>.npz); ship a finished run with "
                                "'python tools/ship_jax_run.py RUN_DIR'")  # fmt: skip
    policies = [make_jax_policy(name, env, path) for path in paths]
    seeds = [int(path.stem.removeprefix("seed_")) for path in paths]
    median = shipped_record(name, robot).get("median_seed")
    return SeedSetPolicy(policies, seeds, median if median in seeds else None)


def make_jax_policy(name: str, env: Any, model: str | Path | None = None) -> JaxPolicy:
    """The hook for ``make_policy``: controller ``name`` (``"ppo-jax"`` or ``"sac-jax"``) for ``env``,
    from ``model`` or (None) the shipped file of the env's robot."""
    robot = env.unwrapped.task.robot.name
    path = pretrained_jax_path(name, robot) if model is None else Path(model)
    if model is None and not path.is_file():
        raise FileNotFoundError(
            f"no {name} policy is shipped for robot {robot!r} (expected {path}); train one with "
            f"'mobile-envs train --backend jax --algo {name.split('-')[0]} --env ENV --out DIR' and pass DIR/policy.npz"
        )
    policy = load_jax_policy(path, env)
    algo = name.split("-")[0]
    if policy.meta.get("algo") != algo:
        raise ValueError(f"policy file {path} holds a {policy.meta.get('algo')!r} policy, not {algo!r} ({name})")
    return policy
