"""``mobile-envs train --backend jax``: N seeds of PPO or SAC vmapped in one jitted program.

    mobile-envs train --backend jax --algo ppo --seeds 8 --env mobile_envs/DiffDrive-v0 --out runs/dd-jax
    mobile-envs train --resume runs/dd-jax        # after Ctrl-C or a kill

The seeds are ``seed, seed + 1, …, seed + N − 1``; each is an independent learner (own
network, optimiser, N_env sub-envs, PRNG stream) and ``jax.vmap`` runs them side by side: one
compiled program advances all of them by a chunk of updates (``lax.scan``). Between chunks,
in Python: the progress line, the seed-circle evaluations (every ``eval_freq`` timesteps per
seed, each seed's exported policy on the numpy env, scored like the benchmark), checkpoints
(every ``checkpoint_freq``), and the stop check. ``--timesteps`` is per seed and is rounded up
to whole chunks (``CHUNK_STEPS`` env steps per seed, at least one update).

Run directory::

    config.yml, run.json                 the configuration and the run (backend, algo, seeds, budget)
    checkpoints/<algo>_<T>_steps.npz     the learners' whole state (the newest 3 kept)
    progress.csv                         per update and seed: episodes, return, losses
    evaluations.csv                      per evaluation and seed: seed-circle reward and RMS errors
    policies/seed_<s>.npz                each seed's final policy (``baselines.jax_policy``)
    interrupted/seed_<s>.npz             an interrupted run's policies at its last update
    policy.npz                           the median seed's (by seed-circle RMS position error)
    summary.json                         per-seed evaluation, the median seed, speed

Ctrl-C (or SIGTERM) sets a flag; the chunk running finishes (seconds), a checkpoint is saved at
its last update and the run returns ``interrupted``; a second Ctrl-C stops at once (losing the
chunk). Files are written to a temporary name and moved into place (``os.replace``).
"""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import math
import os
import re
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from baselines.jax_rl.common import require_jax, training_env

ALGORITHMS = ("ppo", "sac")
KEPT_CHECKPOINTS = 3
CHUNK_STEPS = 4096  # env steps per learner per compiled call (at least one update)
MAX_SEEDS = 256
CHECKPOINT_PATTERN = re.compile(r"^(ppo|sac)_(\d+)_steps\.npz$")
EVALUATION_FIELDS = ("timesteps", "seed", "episode_reward", "rms_position_error", "rms_heading_error", "steps",
                     "terminated")  # fmt: skip
PROGRESS_FIELDS = ("timesteps", "wall_seconds", "seed", "episodes", "episode_return", "episode_length", "terminated",
                   "reused_starts", "mean_distance")  # fmt: skip


def make_learner(algo: str, config: Any, n_envs: int | None = None) -> Any:
    """The learner (``PPO`` or ``SAC``) of ``algo`` for a ``TrainConfig``."""
    if algo == "ppo":
        from baselines.jax_rl.ppo import PPO, PPOSettings

        settings = PPOSettings.from_config(config, n_envs)
        return PPO(training_env(config, settings.n_envs), settings)
    if algo == "sac":
        from baselines.jax_rl.sac import SAC, SACSettings

        settings = SACSettings.from_config(config, n_envs)
        return SAC(training_env(config, settings.n_envs), settings)
    raise ValueError(f"algo must be one of {ALGORITHMS}, got {algo!r}")


# -- files -------------------------------------------------------------------------------------
def _atomic_bytes(path: Path, data: bytes) -> None:
    temporary = path.with_name(path.name + ".tmp")
    with open(temporary, "wb") as handle:
        handle.write(data)
        handle.flush()
        os.fsync(handle.fileno())
    os.replace(temporary, path)


def checkpoints(run_dir: str | Path) -> list[tuple[int, Path]]:
    """The run's checkpoints, oldest first, as (timesteps per seed, path)."""
    directory = Path(run_dir) / "checkpoints"
    found = [(int(m.group(2)), p) for p in directory.glob("*_steps.npz") if (m := CHECKPOINT_PATTERN.match(p.name))]
    return sorted(found)


def save_checkpoint(run_dir: Path, algo: str, state: Any, timesteps: int) -> Path:
    """The learners' state as ``checkpoints/<algo>_<timesteps>_steps.npz``; the newest ``KEPT_CHECKPOINTS`` kept."""
    jax, _, _ = require_jax()
    leaves = jax.tree_util.tree_leaves(state)
    path = run_dir / "checkpoints" / f"{algo}_{timesteps}_steps.npz"
    path.parent.mkdir(parents=True, exist_ok=True)
    buffer = io.BytesIO()
    np.savez(buffer, **{f"leaf_{i}": np.asarray(leaf) for i, leaf in enumerate(leaves)})
    _atomic_bytes(path, buffer.getvalue())
    for _, old in checkpoints(run_dir)[:-KEPT_CHECKPOINTS]:
        old.unlink(missing_ok=True)
    return path


def load_checkpoint(path: Path, template: Any) -> Any:
    """The state saved at ``path``, in the structure of ``template`` (shapes and dtypes checked)."""
    jax, jnp, _ = require_jax()
    leaves, treedef = jax.tree_util.tree_flatten(template)
    with np.load(path, allow_pickle=False) as data:
        if len(data.files) != len(leaves):
            raise ValueError(f"checkpoint {path} holds {len(data.files)} arrays, this run's state {len(leaves)}")
        loaded = [data[f"leaf_{i}"] for i in range(len(leaves))]
    for i, (saved, leaf) in enumerate(zip(loaded, leaves, strict=True)):
        if saved.shape != leaf.shape or saved.dtype != leaf.dtype:
            raise ValueError(
                f"checkpoint {path}: array {i} is {saved.dtype}{list(saved.shape)}, the run's state "
                f"{leaf.dtype}{list(leaf.shape)} (another config or number of seeds?)"
            )
    return jax.tree_util.tree_unflatten(treedef, [jnp.asarray(x) for x in loaded])


def _rows(path: Path) -> list[dict[str, float]]:
    if not path.is_file():
        return []
    with open(path, newline="") as handle:
        return [{key: float(value) for key, value in row.items()} for row in csv.DictReader(handle)]


def _write_rows(path: Path, fields: tuple[str, ...], rows: list[dict[str, Any]], append: bool = True) -> None:
    new = not path.exists() or not append
    text = io.StringIO()
    writer = csv.DictWriter(text, fieldnames=fields, extrasaction="ignore", lineterminator="\n")
    if new:
        writer.writeheader()
    writer.writerows(rows)
    if append and not new:
        with open(path, "a") as handle:
            handle.write(text.getvalue())
    else:
        _atomic_bytes(path, text.getvalue().encode())


def read_evaluations(run_dir: str | Path) -> list[dict[str, float]]:
    """The rows of ``evaluations.csv`` (timesteps, seed, episode_reward, RMS errors, ...)."""
    return _rows(Path(run_dir) / "evaluations.csv")


# -- stop on signal ----------------------------------------------------------------------------
class StopFlag:
    """Set by the first SIGINT/SIGTERM; a second one raises KeyboardInterrupt at once."""

    def __init__(self) -> None:
        self.requested = False

    def __call__(self, signum: int, frame: Any) -> None:
        if self.requested:
            raise KeyboardInterrupt(f"signal {signum}")
        self.requested = True
        print(f"\nsignal {signum}: stopping after the current chunk (Ctrl-C again to stop now)", file=sys.stderr)


@contextmanager
def stop_on_signal() -> Iterator[StopFlag]:
    flag = StopFlag()
    if threading.current_thread() is not threading.main_thread():
        yield flag
        return
    previous = {sig: signal.signal(sig, flag) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield flag
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


# -- evaluation and export ---------------------------------------------------------------------
def seed_state(state: Any, index: int) -> Any:
    """Learner ``index`` of the vmapped state."""
    jax, _, _ = require_jax()
    return jax.tree.map(lambda x: x[index], state)


def policy_meta(learner: Any, config: Any, seed: int, timesteps: int) -> dict[str, Any]:
    from baselines.ppo_agent import observation_options

    task = learner.env.env.task
    return {
        "algo": learner.algo,
        "env_id": config.env_id,
        "robot": task.robot.name,
        "action_scale": list(config.action_scale),
        "observation_names": list(task.layout.names),
        "observation_options": observation_options(config.env_kwargs),
        "seed": seed,
        "timesteps": timesteps,
        **learner.policy_meta(),
    }


def export_policy(learner: Any, config: Any, state: Any, index: int, seed: int, timesteps: int, path: Path) -> Path:
    """Write learner ``index``'s policy to ``path`` (``baselines.jax_policy`` format)."""
    from baselines.jax_policy import save_policy

    return save_policy(
        path, learner.policy_arrays(seed_state(state, index)), policy_meta(learner, config, seed, timesteps)
    )


def evaluate_seeds(learner: Any, config: Any, state: Any, seeds: list[int], timesteps: int) -> list[dict[str, Any]]:
    """One deterministic seed-circle episode (nominal parameters, ``eval_seconds``) per seed, on the numpy
    env, of each seed's exported policy, scored like the benchmark (``baselines.ppo_agent.evaluate_episode``)."""
    policies = [(seed, learner.policy_arrays(seed_state(state, index))) for index, seed in enumerate(seeds)]
    return evaluate_policies(learner, config, policies, timesteps)


def evaluate_policies(
    learner: Any, config: Any, policies: list[tuple[int, dict[str, Any]]], timesteps: int
) -> list[dict[str, Any]]:
    """``evaluate_seeds`` for policies already exported to numpy arrays ((seed, arrays) pairs): no JAX
    call, so it can run in a thread beside the next compiled chunk."""
    from baselines.jax_policy import JaxPolicy
    from baselines.ppo_agent import evaluate_episode, observation_options
    from baselines.ppo_config import make_env

    env = make_env(
        config.env_id, trajectory="seed-circle", episode_seconds=config.eval_seconds,
        **observation_options(config.env_kwargs),
    )  # fmt: skip
    rows = []
    try:
        for seed, arrays in policies:
            policy = JaxPolicy(arrays, policy_meta(learner, config, seed, timesteps))
            result = evaluate_episode(policy, env)
            rows.append({"timesteps": timesteps, "seed": seed, **result, "terminated": int(result["terminated"])})
    finally:
        env.close()
    return rows


class _Evaluations:
    """The periodic evaluations, each in a thread beside the next chunks (the numpy episodes hold the GIL,
    the compiled chunk releases it); the rows are written by the training thread, in order."""

    def __init__(self, learner: Any, config: Any, run_dir: Path) -> None:
        self.learner, self.config, self.run_dir = learner, config, run_dir
        self.pending: tuple[threading.Thread, dict[str, Any]] | None = None

    def start(self, state: Any, seeds: list[int], timesteps: int) -> None:
        self.finish()
        policies = [(seed, self.learner.policy_arrays(seed_state(state, i))) for i, seed in enumerate(seeds)]
        box: dict[str, Any] = {}

        def work() -> None:
            try:
                box["rows"] = evaluate_policies(self.learner, self.config, policies, timesteps)
            except BaseException as error:  # re-raised by finish, in the training thread
                box["error"] = error

        thread = threading.Thread(target=work, name="evaluation", daemon=True)
        thread.start()
        self.pending = (thread, box)

    def finish(self) -> None:
        if self.pending is None:
            return
        thread, box = self.pending
        self.pending = None
        thread.join()
        if "error" in box:
            raise box["error"]
        _write_rows(self.run_dir / "evaluations.csv", EVALUATION_FIELDS, box["rows"])


def median_seed(rows: list[dict[str, Any]], key: str = "rms_position_error") -> dict[str, Any]:
    """The row of the median seed by ``key`` (the lower median for an even count): the shipped agent
    is the median seed, never the best."""
    ordered = sorted(rows, key=lambda row: (row[key], row["seed"]))
    return ordered[(len(ordered) - 1) // 2]


# -- the run -----------------------------------------------------------------------------------
@dataclasses.dataclass
class RunResult:
    """What ``train_jax`` did: the per-seed timesteps reached, the speed, the final evaluation."""

    run_dir: Path
    timesteps: int  # per seed
    seeds: list[int]
    env_steps: int  # all seeds, this invocation
    compile_seconds: float
    train_seconds: float
    evaluations: list[dict[str, Any]]
    median: dict[str, Any] | None

    @property
    def steps_per_second(self) -> float:
        """Env steps of all seeds per second of compiled training (compilation excluded)."""
        return self.env_steps / self.train_seconds if self.train_seconds > 0 else float("nan")


def _progress_printer(enabled: bool) -> Callable[[str, bool], None]:
    tty = sys.stderr.isatty()
    last = [0.0]

    def show(line: str, final: bool = False) -> None:
        if not enabled:
            return
        now = time.perf_counter()
        if tty:
            print(f"\r{line}\033[K", end="\n" if final else "", file=sys.stderr, flush=True)
        elif final or now - last[0] >= 10.0:
            print(line, file=sys.stderr, flush=True)
            last[0] = now

    return show


def build_program(learner: Any, keys: Any, chunk: int) -> tuple[Any, Any, Callable[[], Any]]:
    """``(init, shapes, compile_chunk)`` for the learners of the raw keys ``keys`` (S, 2): ``init(keys)`` makes
    their state (jitted, vmapped), ``shapes`` its abstract value, ``compile_chunk()`` the compiled
    ``(state, total_updates) -> (state, metrics)`` that runs ``chunk`` updates of every learner."""
    jax, jnp, _ = require_jax()
    init = jax.jit(jax.vmap(learner.init))
    shapes = jax.eval_shape(init, keys)

    def update(state: Any, total: Any) -> tuple[Any, Any]:
        if not hasattr(learner, "collect"):
            return jax.vmap(learner.update, in_axes=(0, None))(state, total)
        # The rollouts vmapped (one batched env step for every seed's sub-envs), the learning one seed
        # after the other: XLA's CPU matmuls of a (seeds, 512, 64) batch ran 30 % slower than the seeds'
        # plain ones in turn (lax.map), measured for the 64 x 64 networks on this machine.
        state, batch = jax.vmap(learner.collect)(state)
        return jax.lax.map(lambda item: learner.learn(item[0], item[1], total), (state, batch))

    def run_chunk(state: Any, total: Any) -> tuple[Any, Any]:
        state, metrics = jax.lax.scan(lambda carry, _: update(carry, total), state, None, chunk)
        return state, jax.tree.map(lambda x: jnp.moveaxis(x, 0, 1), metrics)  # (seeds, chunk, ...)

    program = jax.jit(run_chunk)
    return init, shapes, lambda: program.lower(shapes, jnp.int32(0)).compile()


def train_jax(
    env_id: str | None,
    out_dir: str | Path,
    algo: str = "ppo",
    seeds: int = 1,
    seed: int = 0,
    timesteps: int | None = None,
    config_path: str | Path | None = None,
    resume: bool = False,
    n_envs: int | None = None,
    progress: bool = True,
    chunk_steps: int = CHUNK_STEPS,
    evaluate: bool = True,
    stop: StopFlag | None = None,
) -> tuple[RunResult, bool]:
    """Train (or resume) ``seeds`` learners of ``algo`` in ``out_dir``; see the module docstring.

    Returns ``(result, interrupted)``. Bad arguments raise ValueError before anything is written.
    ``evaluate=False`` skips the seed-circle evaluations (the speed benchmark); ``stop`` is a flag to
    poll instead of installing signal handlers (Ray workers, tests).
    """
    import yaml

    from baselines.ppo import _robot_of
    from baselines.ppo_config import check_run, default_config_path, load_config, read_run

    jax, jnp, _ = require_jax()
    run_dir = Path(out_dir)
    run_file = run_dir / "run.json"
    if resume:
        run = read_run(run_dir)
        if run.get("backend") != "jax":
            raise ValueError(f"--resume {run_dir} is not a JAX run (backend {run.get('backend', 'sb3')!r})")
        check_run(run_dir, run, env_id=env_id, n_envs=n_envs)
        if config_path is not None:
            raise ValueError(f"--resume {run_dir} uses the run's own config.yml; do not pass --config")
        env_id, algo, seed, seeds, n_envs = run["env_id"], run["algo"], run["seed"], run["seeds"], run["n_envs"]
        chunk_steps = run.get("chunk_steps", chunk_steps)  # the run's own chunks: its checkpoints lie on them
        timesteps = int(timesteps or run["timesteps"])
        config = load_config(run_dir / "config.yml", env_id)
        found = checkpoints(run_dir)
        if not found:
            raise FileNotFoundError(f"--resume {run_dir}: no checkpoint (checkpoints/{algo}_<T>_steps.npz)")
        done, checkpoint = found[-1]
        if timesteps <= done:
            raise ValueError(
                f"--resume {run_dir}: nothing to train, the run already has {done:,} timesteps per seed "
                f"(budget {timesteps:,}); give --timesteps above {done:,} to train further"
            )
    else:
        if env_id is None:
            raise ValueError("env_id is required (or resume a run)")
        if algo not in ALGORITHMS:
            raise ValueError(f"algo must be one of {ALGORITHMS}, got {algo!r}")
        if isinstance(seeds, bool) or not isinstance(seeds, int) or not 1 <= seeds <= MAX_SEEDS:
            raise ValueError(f"seeds must be an integer in [1, {MAX_SEEDS}], got {seeds!r}")
        _robot_of(env_id)
        config = load_config(config_path or default_config_path(env_id), env_id)
        timesteps = int(timesteps or config.n_timesteps)
        if checkpoints(run_dir):
            raise ValueError(f"{run_dir} already holds checkpoints; use --resume {run_dir} or another --out")
    if timesteps < 1:
        raise ValueError(f"timesteps must be a positive integer, got {timesteps!r}")
    learner = make_learner(algo, config, n_envs)
    n_envs = learner.env.num_envs
    if not resume:
        run_dir.mkdir(parents=True, exist_ok=True)
        _atomic_bytes(run_dir / "config.yml", yaml.safe_dump(config.to_yaml_dict(), sort_keys=False).encode())
    run = {"backend": "jax", "algo": algo, "env_id": env_id, "seed": seed, "seeds": seeds, "timesteps": timesteps,
           "n_envs": n_envs, "chunk_steps": chunk_steps, "settings": dataclasses.asdict(learner.settings)}  # fmt: skip
    _atomic_bytes(run_file, json.dumps(run, indent=1).encode())
    seed_list = list(range(seed, seed + seeds))

    per_update = learner.steps_per_update
    chunk = max(1, round(chunk_steps / per_update))
    total_updates = math.ceil(timesteps / (per_update * chunk)) * chunk  # whole chunks
    keys = jnp.stack([jax.random.PRNGKey(s) for s in seed_list])
    show = _progress_printer(progress)
    show(f"{algo} {env_id}: {seeds} seed(s) × {n_envs} envs, {total_updates:,} updates of {per_update:,} steps; "
         "compiling ...", True)  # fmt: skip
    started = time.perf_counter()
    init, shapes, compile_chunk = build_program(learner, keys, chunk)
    # The chunk program compiles in a thread while the initial state is made (or loaded): two cores, half the
    # wait. A daemon thread, so that Ctrl-C during the compilation ends the process at once.
    box: dict[str, Any] = {}

    def compile_in_thread() -> None:
        try:
            box["compiled"] = compile_chunk()
        except BaseException as error:  # re-raised in the caller's thread
            box["error"] = error

    thread = threading.Thread(target=compile_in_thread, name="jax-compile", daemon=True)
    thread.start()
    if resume:
        state = load_checkpoint(checkpoint, shapes)
        _truncate_after(run_dir, done)
    else:
        state = init(keys)
    thread.join()
    if "error" in box:
        raise box["error"]
    compiled = box["compiled"]
    compile_seconds = time.perf_counter() - started

    updates = int(np.asarray(state.update)[0])
    start_updates = updates
    train_seconds, interrupted = 0.0, False
    wall0 = time.perf_counter()
    context = stop_on_signal() if stop is None else _given(stop)
    evaluations = _Evaluations(learner, config, run_dir)
    with context as flag:
        while updates < total_updates and not flag.requested:
            t0 = time.perf_counter()
            state, metrics = compiled(state, jnp.int32(total_updates))
            metrics = jax.tree.map(np.asarray, jax.block_until_ready(metrics))
            train_seconds += time.perf_counter() - t0
            previous, updates = updates, updates + chunk
            steps_done = updates * per_update
            stats = chunk_summary(metrics)
            _log_progress(run_dir, stats, seed_list, steps_done, time.perf_counter() - wall0)
            rate = (updates - start_updates) * per_update * seeds / max(train_seconds, 1e-9)
            returns = stats["episode_return"]
            eta = (total_updates - updates) * per_update * seeds / max(rate, 1e-9)
            show(f"{algo} {env_id} seeds {seeds}: {steps_done:,}/{total_updates * per_update:,} steps/seed, "
                 f"{rate:,.0f} env steps/s, episode return median {np.median(returns):.1f} "
                 f"[{returns.min():.1f}, {returns.max():.1f}], eta {eta:.0f} s")  # fmt: skip
            if evaluate and _crossed(previous * per_update, steps_done, config.eval_freq):
                evaluations.start(state, seed_list, steps_done)
            if _crossed(previous * per_update, steps_done, config.checkpoint_freq):
                save_checkpoint(run_dir, algo, state, steps_done)
        interrupted = updates < total_updates
        evaluations.finish()
    steps_done = updates * per_update
    show("", True) if progress and sys.stderr.isatty() else None
    found = checkpoints(run_dir)
    if not found or found[-1][0] != steps_done:
        save_checkpoint(run_dir, algo, state, steps_done)
    result = RunResult(run_dir, steps_done, seed_list, (updates - start_updates) * per_update * seeds,
                       compile_seconds, train_seconds, [], None)  # fmt: skip
    if interrupted:  # the policies of the last update, to look at; policy.npz is made by a finished run only
        for index, s in enumerate(seed_list):
            export_policy(learner, config, state, index, s, steps_done, run_dir / "interrupted" / f"seed_{s}.npz")
        return result, True
    for index, s in enumerate(seed_list):
        export_policy(learner, config, state, index, s, steps_done, run_dir / "policies" / f"seed_{s}.npz")
    if evaluate:
        rows = evaluate_seeds(learner, config, state, seed_list, steps_done)
        if not any(row["timesteps"] == steps_done for row in read_evaluations(run_dir)):
            _write_rows(run_dir / "evaluations.csv", EVALUATION_FIELDS, rows)
        result.evaluations, result.median = rows, median_seed(rows)
        median = result.median["seed"]
        _atomic_bytes(run_dir / "policy.npz", (run_dir / "policies" / f"seed_{median}.npz").read_bytes())
    summary = {
        "algo": algo, "env_id": env_id, "seeds": seed_list, "timesteps_per_seed": steps_done,
        "env_steps_this_run": result.env_steps, "compile_seconds": compile_seconds,
        "train_seconds": train_seconds, "env_steps_per_second": result.steps_per_second,
        "seed_circle": result.evaluations, "median_seed": result.median,
    }  # fmt: skip
    _atomic_bytes(run_dir / "summary.json", json.dumps(summary, indent=1).encode())
    return result, False


@contextmanager
def _given(flag: StopFlag) -> Iterator[StopFlag]:
    yield flag


def _crossed(previous: int, current: int, every: int) -> bool:
    """A multiple of ``every`` lies in (previous, current]."""
    return current // every > previous // every


def chunk_summary(metrics: dict[str, Any]) -> dict[str, Any]:
    """Per seed, over a chunk's updates: finished episodes, their mean return and length, how many lost
    tracking, the mean distance ‖e‖ [m] over the steps."""
    episodes = metrics["episodes"].sum(1)
    weight = np.maximum(episodes, 1.0)
    return {
        "episodes": episodes,
        "episode_return": (metrics["episodes"] * metrics["episode_return"]).sum(1) / weight,
        "episode_length": (metrics["episodes"] * metrics["episode_length"]).sum(1) / weight,
        "terminated": metrics["terminated"].sum(1),
        "reused_starts": metrics["reused_starts"].sum(1) if "reused_starts" in metrics else np.zeros_like(episodes),
        "mean_distance": metrics["mean_distance"].mean(1),
    }


def _log_progress(run_dir: Path, summary: dict[str, Any], seeds: list[int], timesteps: int, wall: float) -> None:
    """One progress.csv row per seed for the chunk that ended at ``timesteps`` (per seed)."""
    rows = []
    for index, s in enumerate(seeds):
        row = {key: float(summary[key][index]) for key in PROGRESS_FIELDS if key in summary}
        rows.append({**row, "timesteps": timesteps, "wall_seconds": round(wall, 2), "seed": s})
    _write_rows(run_dir / "progress.csv", PROGRESS_FIELDS, rows)


def _truncate_after(run_dir: Path, timesteps: int) -> None:
    """Drop the progress and evaluation rows after the checkpoint a run resumes from (the resumed run makes
    them again)."""
    for name, fields in (("progress.csv", PROGRESS_FIELDS), ("evaluations.csv", EVALUATION_FIELDS)):
        path = run_dir / name
        rows = _rows(path)
        kept = [row for row in rows if row["timesteps"] <= timesteps]
        if len(kept) != len(rows):
            for row in kept:
                for key in ("timesteps", "seed", "steps", "terminated", "episodes"):
                    if key in row:
                        row[key] = int(row[key])
            _write_rows(path, fields, kept, append=False)


# -- groups of seeds on Ray --------------------------------------------------------------------
def seed_groups(first: int, count: int, per_group: int) -> list[list[int]]:
    """Seeds ``first … first + count − 1`` in consecutive groups of at most ``per_group``."""
    seeds = list(range(first, first + count))
    return [seeds[i : i + per_group] for i in range(0, count, per_group)]


def _train_group(
    env_id: str, group_dir: str, algo: str, seeds: list[int], timesteps: int | None, config_text: str,
    resume: bool, n_envs: int | None,
) -> dict[str, Any]:  # fmt: skip
    """One Ray task: train ``seeds`` in ``group_dir`` (on the worker's disk) and return the policies' bytes
    and evaluations, so a remote worker's results reach the driver."""
    import tempfile

    group = Path(group_dir)
    with tempfile.TemporaryDirectory() as folder:
        config_path = None
        if not resume:
            config_path = Path(folder) / "config.yml"
            config_path.write_text(config_text)
        result, interrupted = train_jax(
            env_id, group, algo, len(seeds), seeds[0], timesteps, config_path, resume, n_envs, progress=False,
            stop=StopFlag(),
        )  # fmt: skip
    policies = {} if interrupted else {s: (group / "policies" / f"seed_{s}.npz").read_bytes() for s in seeds}
    return {
        "result": dataclasses.replace(result, run_dir=str(group)), "interrupted": interrupted, "policies": policies,
    }  # fmt: skip


def train_jax_distributed(
    env_id: str | None,
    out_dir: str | Path,
    algo: str,
    seeds: int,
    ray_address: str,
    seeds_per_worker: int | None = None,
    timesteps: int | None = None,
    seed: int = 0,
    config_path: str | Path | None = None,
    resume: bool = False,
    n_envs: int | None = None,
) -> tuple[RunResult, bool]:
    """``train_jax`` with the seeds split into groups, one Ray task each (``baselines.distributed``).

    Each group is a run directory of its own, ``<out>/groups/seeds_<first>-<last>`` on the worker's
    disk (checkpoints and ``--resume`` need the same machine or a shared file system); the policies
    and evaluations come back to ``<out>`` (``policies/``, ``evaluations.csv``, ``policy.npz`` = the
    median seed over all groups, ``summary.json``). The default group size spreads the seeds over
    the cluster's CPUs.
    """
    import yaml

    from baselines.distributed import CellFailure, executor, gather
    from baselines.ppo_config import default_config_path, load_config, read_run

    run_dir = Path(out_dir)
    run_file = run_dir / "run.json"
    if resume:
        run = read_run(run_dir)
        if not run.get("groups"):
            raise ValueError(f"--resume {run_dir} is not a run of seed groups; resume it without --ray-address")
        env_id, algo, groups = run["env_id"], run["algo"], run["groups"]
        config_text = (run_dir / "config.yml").read_text()
    else:
        if env_id is None:
            raise ValueError("env_id is required (or resume a run)")
        config = load_config(config_path or default_config_path(env_id), env_id)
        config_text = yaml.safe_dump(config.to_yaml_dict(), sort_keys=False)
        groups = None
    with executor(1, ray_address) as pool:
        if groups is None:
            per = seeds_per_worker or max(1, math.ceil(seeds / pool.capacity))
            groups = seed_groups(seed, seeds, per)
            run_dir.mkdir(parents=True, exist_ok=True)
            _atomic_bytes(run_dir / "config.yml", config_text.encode())
            run = {"backend": "jax", "algo": algo, "env_id": env_id, "seed": seed, "seeds": seeds,
                   "timesteps": timesteps, "n_envs": n_envs, "groups": groups}  # fmt: skip
            _atomic_bytes(run_file, json.dumps(run, indent=1).encode())
        futures = {}
        for group in groups:
            group_dir = str((run_dir / "groups" / f"seeds_{group[0]}-{group[-1]}").resolve())
            args = (env_id, group_dir, algo, group, timesteps, config_text, resume, n_envs)
            futures[pool.submit(_train_group, *args)] = tuple(group)
        outcomes = dict(gather(futures))
    failures = {g: o for g, o in outcomes.items() if isinstance(o, CellFailure)}
    if failures:
        text = "; ".join(f"seeds {list(g)}: {o}" for g, o in failures.items())
        raise RuntimeError(f"{len(failures)} of {len(groups)} seed group(s) failed: {text}")
    results = [outcomes[tuple(g)] for g in groups]
    rows = [row for item in results for row in item["result"].evaluations]
    for item in results:
        for s, data in item["policies"].items():
            (run_dir / "policies").mkdir(parents=True, exist_ok=True)
            _atomic_bytes(run_dir / "policies" / f"seed_{s}.npz", data)
    interrupted = any(item["interrupted"] for item in results)
    parts = [item["result"] for item in results]
    merged = RunResult(
        run_dir, min(p.timesteps for p in parts), [s for p in parts for s in p.seeds], sum(p.env_steps for p in parts),
        max(p.compile_seconds for p in parts), max(p.train_seconds for p in parts), rows,
        median_seed(rows) if rows else None,
    )  # fmt: skip
    if rows:
        _write_rows(run_dir / "evaluations.csv", EVALUATION_FIELDS, rows, append=False)
        data = (run_dir / "policies" / f"seed_{merged.median['seed']}.npz").read_bytes()
        _atomic_bytes(run_dir / "policy.npz", data)
        summary = {"algo": algo, "env_id": env_id, "seeds": merged.seeds, "groups": groups,
                   "timesteps_per_seed": merged.timesteps, "seed_circle": rows,
                   "median_seed": merged.median}  # fmt: skip
        _atomic_bytes(run_dir / "summary.json", json.dumps(summary, indent=1).encode())
    return merged, interrupted
