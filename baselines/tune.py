"""``mobile-envs tune``: tune an analytic law's gains with Optuna, as PPO is trained.

    mobile-envs tune --controller lyapunov --env mobile_envs/DiffDrive-v0 --trials 100 --out runs/tune/dd-lyapunov

The study
---------
- **Search space**: the law's ``SEARCH_SPACES`` entry (``agents``; declared next to each
  law), changed per gain with ``--space NAME=LOW:HIGH[:log|:linear]``.
- **Sampler**: TPE, seeded. Before each ``ask`` the sampler is seeded with ``--seed`` plus the
  number of trials asked so far (not counting failed ones), so a study run in one go and one
  interrupted and resumed draw the same trials (when trials run one at a time, as they do
  locally). The first trial is the report's gains: the tuned gains are never worse than the
  report's on the training set.
- **Objective**: the RMS position error of O_m (``mobile_envs.metrics.rms``, the benchmark's
  scoring) of each of ``--episodes`` training episodes, seeded ``TRAIN_SEED`` … , averaged
  (``--objective mean``) or averaged over the worse half (``worst-half``), minimised. Heading
  and driving direction count: an episode driven the wrong way (``baselines.direction``:
  against the reference on most steps, or facing backwards, |e_θ| ≈ π) costs
  ``WRONG_WAY_COST`` = 2 m, as a lost track, whatever its position error, so a law that
  tracks h^d in reverse (a degenerate optimum of position alone) is never the best trial. The
  episodes are PPO's training distribution (``baselines.ppo_config.training_env_kwargs``:
  random references, random start errors, a random ±10 % IKM error, 10 s), all of a trial's
  episodes side by side in one native vector env, run by ``mobile_envs.rollout.rollout``.
- **Pruning**: a trial first runs its episodes for the first ``PRUNE_FRACTION`` of the horizon
  only (the same vector env, cut by ``max_steps``) and reports that objective to a
  ``MedianPruner`` (after ``STARTUP_TRIALS`` trials); a trial worse than the median of the
  earlier trials at that point is pruned there, at a quarter of a trial's cost. The others run
  in full (the prefix is repeated: a vector step costs about the same for 8 or 64 sub-envs on
  this machine, so splitting the episodes into chunks would cost more). ``--no-pruning`` runs
  every trial in full.
- **Storage**: ``DIR/study.db`` (SQLite, no server) by default, or ``--storage URL`` (any
  RDB URL Optuna accepts, e.g. ``postgresql://user@host/db``). Every finished trial is in the
  storage at once, so Ctrl-C or a kill loses at most the trials in flight: the same command
  resumes the study (trials left running are marked failed and run again) until it has
  ``--trials`` finished (complete or pruned) trials. Resuming with another objective,
  episode count or search space is refused, since their values would not compare.
- **On Ray** (``--ray-address``): this process stays the only client of the storage; it
  asks Optuna for trials and runs each trial's rollouts as Ray tasks, as many at once as the
  cluster has CPUs (TPE's constant liar keeps them apart). Workers need no database access,
  so the default SQLite file works on a cluster too. (Ray Tune with ``OptunaSearch`` would
  keep the study in the driver's memory and its own experiment state beside it; with Optuna's
  ask-and-tell the storage is the single record, and resuming is the same locally and on Ray.)

Outputs in ``DIR``: ``study.db`` (default storage), ``trials.csv`` (every trial: number, state,
value, gains) and ``tuned_gains.yml``, the entry of ``agents/tuned_gains.yml`` for this
robot and law: the best trial's gains (4 significant digits), the study's budget, and the RMS
of the tuned and of the report's gains on ``--held-out`` episodes with seeds the study never
saw (``HELD_OUT_SEED`` …). ``--gains-file PATH`` also merges that entry into ``PATH`` (e.g.
``agents/tuned_gains.yml``), under a file lock, keeping every other entry.
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import math
import os
import shlex
import sys
import time
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from gymnasium.error import DependencyNotInstalled

from baselines.cli import check_counts, check_output_file, check_output_folder, check_recorded_steps
from baselines.direction import WRONG_WAY_COST
from baselines.distributed import CellFailure, add_ray_argument

DEFAULT_TRIALS = 100
DEFAULT_EPISODES = 64
DEFAULT_HELD_OUT = 64
TRAIN_SEED = 0  # training episode j is seeded TRAIN_SEED + j
HELD_OUT_SEED = 1_000_000  # held-out episode j is seeded HELD_OUT_SEED + j
OBJECTIVES = ("mean", "worst-half")
PRUNE_FRACTION = 0.25  # of the episode horizon, run first and reported to the pruner
STARTUP_TRIALS = 10  # TPE's random start and the pruner's warm-up
GAIN_DIGITS = 4  # significant digits of the shipped gains
OPTUNA_PIP = 'pip install "mobile-envs[tune]"'
MAX_TRIALS = 100_000  # --trials
MAX_TUNE_EPISODES = 4096  # --episodes, --held-out (sub-envs of one vector env; also MAX_RECORDED_STEPS)


# -- the objective (runs in this process, a worker process or a Ray task) ----------------------
def episode_scores(
    env_id: str,
    controller: str,
    gains: Mapping[str, float],
    env_kwargs: Mapping[str, Any],
    seeds: Sequence[int],
    max_steps: int | None = None,
) -> list[tuple[float, bool]]:
    """(RMS position error of O_m [m], wrong way) of each episode, ``controller`` with ``gains``
    (its ``configure`` keywords; empty: the report's) on ``env_id`` with ``env_kwargs``.

    All episodes are sub-envs of one native vector env, sub-env j seeded ``seeds[j]``, run by
    ``mobile_envs.rollout.rollout`` (cut after ``max_steps`` steps if given) and scored by
    ``mobile_envs.metrics.rms`` (the benchmark's ``rms_position_error``) and
    ``baselines.direction.direction_metrics`` (the benchmark's ``wrong_way``).
    """
    import gymnasium as gym

    import mobile_envs  # noqa: F401  (registers the envs)
    from agents import make_controller
    from baselines.direction import direction_metrics
    from mobile_envs.metrics import rms
    from mobile_envs.rollout import rollout

    env = gym.make_vec(env_id, num_envs=len(seeds), vectorization_mode="vector_entry_point", **env_kwargs)
    try:
        episodes = rollout(env, make_controller(controller, env, **gains), seed=list(seeds), max_steps=max_steps)
    finally:
        env.close()
    return [
        (rms(episode.time, episode.position_error), bool(direction_metrics(episode)["wrong_way"]))
        for episode in episodes
    ]


def aggregate(values: Sequence[float], objective: str) -> float:
    """``mean``: the mean of ``values``; ``worst-half``: the mean of the largest ⌈n/2⌉."""
    ordered = sorted(float(v) for v in values)
    if objective == "worst-half":
        ordered = ordered[len(ordered) // 2 :]
    return float(sum(ordered) / len(ordered))


def objective_value(scores: Sequence[tuple[float, bool]], objective: str) -> float:
    """The study's objective [m]: ``aggregate`` of each episode's ``baselines.direction.episode_cost``
    (its RMS position error, or ``WRONG_WAY_COST`` = 2 m, a lost track, if it drove the wrong way)."""
    from baselines.direction import episode_cost

    return aggregate([episode_cost(value, wrong) for value, wrong in scores], objective)


@dataclass(frozen=True)
class Problem:
    """What a trial is evaluated on: the law, the env and its keywords, the episodes' seeds."""

    env_id: str
    controller: str
    env_kwargs: dict[str, Any]
    seeds: tuple[int, ...]
    objective: str
    horizon: int  # steps per episode
    prune_steps: int | None  # steps of the pruning prefix (None: no pruning)

    def robot(self) -> str:
        from mobile_envs import ROBOT_ENV_IDS

        return next(robot for robot, env_id in ROBOT_ENV_IDS.items() if env_id == self.env_id)


class TrialFailed(RuntimeError):
    """A trial's evaluation raised; the message names the trial and its gains."""


# -- the search space ----------------------------------------------------------------------------
def parse_space(controller: str, overrides: Sequence[str]) -> dict[str, Any]:
    """The law's declared search space with ``--space NAME=LOW:HIGH[:log|:linear]`` overrides applied."""
    import dataclasses

    from agents import SEARCH_SPACES

    if controller not in SEARCH_SPACES:
        raise ValueError(
            f"--controller must be one of {list(SEARCH_SPACES)} (the analytic laws; PPO's own hyper-parameters "
            f"are tuned with RL Zoo, see the README), got {controller!r}"
        )
    space = dict(SEARCH_SPACES[controller])
    for text in overrides:
        name, _, bounds = text.partition("=")
        parts = bounds.split(":")
        if not name or len(parts) not in (2, 3) or (len(parts) == 3 and parts[2] not in ("log", "linear")):
            raise ValueError(f"--space must be NAME=LOW:HIGH[:log|:linear], got {text!r}")
        if name not in space:
            raise ValueError(f"--space {text}: {controller} has no tunable gain {name!r}; its gains are {list(space)}")
        try:
            low, high = float(parts[0]), float(parts[1])
        except ValueError:
            raise ValueError(f"--space {text}: LOW and HIGH must be numbers") from None
        log = space[name].log if len(parts) == 2 else parts[2] == "log"
        space[name] = dataclasses.replace(space[name], low=low, high=high, log=log)  # validated by GainRange
    return space


def report_gains(env_id: str, controller: str, space: Mapping[str, Any]) -> dict[str, float]:
    """The report's values (the law's defaults for the env's robot) of the gains in ``space``."""
    import gymnasium as gym

    import mobile_envs  # noqa: F401
    from agents import PREVIEW_CONTROLLERS, make_controller

    env = gym.make(env_id, **({"reference_preview": True} if controller in PREVIEW_CONTROLLERS else {}))
    try:
        law = make_controller(controller, env)
        return {name: float(getattr(law, name)) for name in space}
    finally:
        env.close()


def round_gains(gains: Mapping[str, float], digits: int = GAIN_DIGITS) -> dict[str, float]:
    """Each gain to ``digits`` significant digits (what is shipped is what is validated)."""
    return {name: float(f"{value:.{digits}g}") for name, value in gains.items()}


# -- the study -----------------------------------------------------------------------------------
def import_optuna() -> Any:
    """The ``optuna`` module, or ``DependencyNotInstalled`` with the pip command."""
    try:
        import optuna
    except ImportError:
        raise DependencyNotInstalled(f"mobile-envs tune needs Optuna, which is not installed: {OPTUNA_PIP}") from None
    return optuna


def open_study(storage: str, study_name: str, settings: Mapping[str, Any], seed: int, pruning: bool) -> Any:
    """Create or load the study ``study_name`` in ``storage``; ValueError if Optuna cannot open the
    storage or the study was made with other ``settings``."""
    optuna = import_optuna()
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    try:
        rdb = optuna.storages.RDBStorage(storage)
    except Exception as error:  # sqlalchemy's and the drivers' errors: the boundary to the user's URL
        message = " ".join(str(error).split())[:300]
        raise ValueError(f"--storage {storage}: Optuna cannot open it ({type(error).__name__}: {message})") from None
    pruner = (
        optuna.pruners.MedianPruner(n_startup_trials=STARTUP_TRIALS) if pruning else optuna.pruners.NopPruner()
    )
    study = optuna.create_study(
        storage=rdb, study_name=study_name, direction="minimize", load_if_exists=True,
        sampler=make_sampler(seed), pruner=pruner,
    )
    stored = study.user_attrs.get("settings")
    if stored is None:
        study.set_user_attr("settings", dict(settings))
    elif stored != dict(settings):
        changed = sorted(key for key in set(stored) | set(settings) if stored.get(key) != settings.get(key))
        raise ValueError(
            f"study {study_name!r} in {storage} was made with other settings ({', '.join(changed)}: "
            f"{[stored.get(k) for k in changed]} there, {[settings.get(k) for k in changed]} now); "
            "rerun with the same options, or give another --out, --storage or --study-name"
        )
    return study


def make_sampler(seed: int) -> Any:
    """The seeded TPE sampler (random for the first ``STARTUP_TRIALS`` trials)."""
    import optuna

    return optuna.samplers.TPESampler(seed=seed, n_startup_trials=STARTUP_TRIALS)


def finished_trials(study: Any) -> list[Any]:
    """The study's complete and pruned trials (those that count towards ``--trials``)."""
    from optuna.trial import TrialState

    return study.get_trials(deepcopy=False, states=(TrialState.COMPLETE, TrialState.PRUNED))


def recover_interrupted(study: Any) -> int:
    """Mark the trials an interrupted run left running as failed and queue their gains again."""
    from optuna.trial import TrialState

    stale = study.get_trials(deepcopy=False, states=(TrialState.RUNNING,))
    for trial in stale:
        study.tell(trial.number, state=TrialState.FAIL)
        if trial.params:
            study.enqueue_trial(trial.params, user_attrs={"rerun_of": trial.number})
    return len(stale)


def optimize(
    study: Any, problem: Problem, space: Mapping[str, Any], trials: int, seed: int, pool: Any, log: Any = None
) -> None:
    """Run trials until ``study`` has ``trials`` finished ones, ``pool.capacity`` at a time.

    This process asks and tells (the only storage client); ``pool`` runs ``episode_scores``.
    ``log(number, value or None if pruned, finished, trials)`` is called as each trial ends.
    Raises ``TrialFailed`` after the trials in flight have finished if one raised.
    """
    import concurrent.futures

    import optuna
    from optuna.trial import TrialState

    distributions = {
        name: optuna.distributions.FloatDistribution(item.low, item.high, log=item.log) for name, item in space.items()
    }
    finished = len(finished_trials(study))
    in_flight: dict[concurrent.futures.Future, tuple[Any, bool]] = {}
    failure: str | None = None

    def start(trial: Any, prefix: bool) -> None:
        steps = problem.prune_steps if prefix else None
        args = (problem.env_id, problem.controller, trial.params, problem.env_kwargs, problem.seeds, steps)
        in_flight[pool.submit(episode_scores, *args)] = (trial, prefix)

    while in_flight or (failure is None and finished < trials):
        while failure is None and len(in_flight) < pool.capacity and finished + len(in_flight) < trials:
            study.sampler = make_sampler(seed + finished + len(in_flight))
            trial = study.ask(distributions)
            start(trial, prefix=problem.prune_steps is not None)
        done, _ = concurrent.futures.wait(in_flight, return_when=concurrent.futures.FIRST_COMPLETED)
        for future in done:
            trial, prefix = in_flight.pop(future)
            try:
                value = objective_value(future.result(), problem.objective)
            except Exception as error:
                reason = CellFailure.of(error).error
                trial.set_user_attr("error", reason)
                study.tell(trial, state=TrialState.FAIL)
                failure = failure or f"trial {trial.number} ({_format_gains(trial.params)}) failed: {reason}"
                continue
            if prefix:
                trial.report(value, problem.prune_steps)
                if not trial.should_prune():
                    start(trial, prefix=False)
                    continue
                study.tell(trial, state=TrialState.PRUNED)
            else:
                study.tell(trial, value)
            finished += 1
            if log is not None:
                log(trial.number, None if prefix else value, finished, trials)
    if failure is not None:
        raise TrialFailed(f"{failure}; the study's other trials are kept: run the same command to resume")


def _format_gains(gains: Mapping[str, float]) -> str:
    return ", ".join(f"{name}={value:.4g}" for name, value in gains.items())


# -- outputs -------------------------------------------------------------------------------------
def write_trials_csv(study: Any, space: Mapping[str, Any], path: Path) -> Path:
    """Every trial of ``study``: number, state, value, seconds, gains (empty where not sampled)."""
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["number", "state", "value", "seconds", *space])
        for trial in study.get_trials(deepcopy=False):
            seconds = trial.duration.total_seconds() if trial.duration is not None else ""
            value = "" if trial.value is None else repr(trial.value)
            writer.writerow([trial.number, trial.state.name, value, seconds, *(trial.params.get(n, "") for n in space)])
    return path


def write_yaml(path: Path, document: Mapping[str, Any], header: str = "") -> None:
    """``document`` as YAML (keys in order) to ``path``, through a temporary file and a rename."""
    import yaml

    temporary = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    text = yaml.safe_dump(dict(document), sort_keys=False, default_flow_style=None, width=100)
    temporary.write_text(header + text)
    os.replace(temporary, path)


GAINS_FILE_HEADER = (
    "# Tuned gains of the analytic laws, one entry per robot and law, written by\n"
    "# `mobile-envs tune ... --gains-file agents/tuned_gains.yml` (baselines/tune.py); read by\n"
    "# agents.make_controller(name, env, gains=\"tuned\"). `held_out` compares the tuned and the report's\n"
    "# gains on episodes the study never saw; `command` is the run that made the entry; `training.action_high`\n"
    "# the actuator limits it ran under (entries without it predate that field).\n"
)


@contextlib.contextmanager
def file_lock(path: Path) -> Iterator[None]:
    """An exclusive lock on ``path`` + ``.lock`` (POSIX ``flock``; no lock where it is missing)."""
    try:
        import fcntl
    except ImportError:  # Windows: one tune at a time per gains file
        yield
        return
    with open(path.with_name(path.name + ".lock"), "w") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


def merge_entry(path: Path, robot: str, law: str, entry: Mapping[str, Any]) -> None:
    """Put ``entry`` at ``path``[robot][law], keeping every other entry (under a file lock)."""
    from agents.gains import load_tuned_entries

    path.parent.mkdir(parents=True, exist_ok=True)
    with file_lock(path):
        document = load_tuned_entries(path) if path.is_file() else {}
        merged = {name: dict(document.get(name, {})) for name in ("diff_drive", "tricycle")}
        merged.update({name: value for name, value in document.items() if name not in merged})
        merged.setdefault(robot, {})[law] = dict(entry)
        write_yaml(path, {name: value for name, value in merged.items() if value}, GAINS_FILE_HEADER)


# -- the command ---------------------------------------------------------------------------------
def configure(parser: argparse.ArgumentParser) -> None:
    """The arguments of ``mobile-envs tune``."""
    parser.add_argument("--controller", required=True, metavar="NAME", help="law: static, dynamic, hybrid, lyapunov")
    parser.add_argument(
        "--env", required=True, metavar="ID", help="env id, e.g. mobile_envs/DiffDrive-v0 or mobile_envs/Omni-v0"
    )
    parser.add_argument("--trials", type=int, default=DEFAULT_TRIALS, help="finished trials (default %(default)s)")
    parser.add_argument("--out", required=True, metavar="DIR", help="run folder: study.db, trials.csv, tuned_gains.yml")
    parser.add_argument(
        "--episodes", type=int, default=DEFAULT_EPISODES, help="training episodes per trial (default %(default)s)"
    )
    parser.add_argument(
        "--objective", default="mean", choices=OBJECTIVES,
        help="mean RMS position error over the episodes, or over their worse half (default %(default)s)",
    )
    parser.add_argument("--seed", type=int, default=0, help="the TPE sampler's seed (default %(default)s)")
    parser.add_argument(
        "--episode-seconds", type=float, default=None,
        help="episode length [s] (default: that of PPO's training config, 10 s)",
    )
    parser.add_argument(
        "--space", action="append", default=[], metavar="NAME=LOW:HIGH[:log|:linear]",
        help="search gain NAME over [LOW, HIGH] instead of the declared range (repeatable)",
    )
    parser.add_argument("--no-pruning", action="store_true", help="run every trial in full (no MedianPruner)")
    parser.add_argument(
        "--storage", default=None, metavar="URL",
        help="Optuna RDB storage URL (default: sqlite:///DIR/study.db, resumed if it exists)",
    )
    parser.add_argument("--study-name", default=None, help="study name in the storage (default ROBOT-CONTROLLER)")
    parser.add_argument(
        "--held-out", type=int, default=DEFAULT_HELD_OUT, help="held-out validation episodes (default %(default)s)"
    )
    parser.add_argument(
        "--gains-file", default=None, metavar="PATH",
        help="also merge the result into this tuned-gains YAML (e.g. agents/tuned_gains.yml)",
    )
    add_ray_argument(parser, "the trials' rollouts (this process keeps the study)")


def run(args: argparse.Namespace) -> int:
    """Tune, validate on held-out seeds, write the outputs; 1 if a trial failed (the rest is kept)."""
    import gymnasium as gym

    import mobile_envs
    from baselines.distributed import executor
    from baselines.ppo_config import default_config_path, training_env_kwargs

    space = parse_space(args.controller, args.space)
    if args.env not in mobile_envs.ENV_IDS:
        raise ValueError(f"--env must be one of {list(mobile_envs.ENV_IDS)}, got {args.env!r}")
    check_counts(("--trials", args.trials, MAX_TRIALS), ("--episodes", args.episodes, MAX_TUNE_EPISODES),
                 ("--held-out", args.held_out, MAX_TUNE_EPISODES))  # fmt: skip
    out = check_output_folder(args.out)
    if args.gains_file:
        check_output_file(args.gains_file, "--gains-file")
    import_optuna()
    if not default_config_path(args.env).is_file():
        raise ValueError(
            f"--env {args.env}: tune draws its episodes from PPO's training config, and none is shipped for it "
            f"({default_config_path(args.env)}); tune on one of the named robots' envs"
        )
    env_kwargs = training_env_kwargs(args.env)
    from agents import PREVIEW_CONTROLLERS

    if args.controller in PREVIEW_CONTROLLERS:  # it reads the reference preview (agents.preview)
        env_kwargs.setdefault("reference_preview", True)
    if args.episode_seconds is not None:
        env_kwargs["episode_seconds"] = args.episode_seconds
    probe = gym.make(args.env, **env_kwargs)  # validates the keywords; gives the horizon
    horizon = probe.unwrapped.task.max_steps
    action_high = [float(f"{v:.6g}") for v in probe.unwrapped.task.action_space.high]  # the actuator limits
    probe.close()
    check_recorded_steps(max(args.episodes, args.held_out), horizon, "--episodes" if args.episodes >= args.held_out
                         else "--held-out")  # fmt: skip
    pruning = not args.no_pruning
    problem = Problem(
        env_id=args.env,
        controller=args.controller,
        env_kwargs=env_kwargs,
        seeds=tuple(range(TRAIN_SEED, TRAIN_SEED + args.episodes)),
        objective=args.objective,
        horizon=horizon,
        prune_steps=max(1, round(PRUNE_FRACTION * horizon)) if pruning else None,
    )
    robot = problem.robot()
    out.mkdir(parents=True, exist_ok=True)
    storage = args.storage or f"sqlite:///{(out / 'study.db').resolve()}"
    settings = {
        "controller": args.controller, "env": args.env, "objective": args.objective, "episodes": args.episodes,
        "env_kwargs": env_kwargs, "pruning": pruning, "space": {n: [r.low, r.high, r.log] for n, r in space.items()},
        "wrong_way_cost": WRONG_WAY_COST,
    }
    study = open_study(storage, args.study_name or f"{robot}-{args.controller}", settings, args.seed, pruning)
    rerun = recover_interrupted(study)
    report = report_gains(args.env, args.controller, space)
    if not study.get_trials(deepcopy=False) and all(space[n].contains(v) for n, v in report.items()):
        study.enqueue_trial(report, user_attrs={"gains": "report"})
    before = len(finished_trials(study))
    print(
        f"tune {args.controller} on {args.env}: {before} of {args.trials} trials done"
        + (f", {rerun} interrupted trial(s) to run again" if rerun else "")
        + f"; storage {storage}",
        flush=True,
    )
    start = time.perf_counter()
    status = 0
    with executor(1, args.ray_address) as pool:
        try:
            optimize(study, problem, space, args.trials, args.seed, pool, log=_progress)
        except TrialFailed as error:
            print(f"mobile-envs tune: error: {error}", file=sys.stderr)
            status = 1
        except KeyboardInterrupt:
            done = len(finished_trials(study))
            print(
                f"mobile-envs tune: interrupted with {done} of {args.trials} trials finished, all kept in {storage}; "
                "run the same command to resume",
                file=sys.stderr,
            )
            return 130
        seconds = time.perf_counter() - start
        entry = validate(study, problem, report, args.held_out, args.seed, pool) if _has_complete(study) else None
    write_trials_csv(study, space, out / "trials.csv")
    if entry is None:
        print("no complete trial yet: nothing to validate", file=sys.stderr)
        return status or 1
    entry["training"]["action_high"] = action_high
    entry["training"]["wall_time_s"] = round(seconds, 1)
    entry["training"]["new_trials"] = len(finished_trials(study)) - before
    entry["command"] = "mobile-envs tune " + " ".join(shlex.quote(a) for a in _command_args(args))
    write_yaml(out / "tuned_gains.yml", {robot: {args.controller: entry}}, GAINS_FILE_HEADER)
    if args.gains_file:
        merge_entry(Path(args.gains_file), robot, args.controller, entry)
    print(render_entry(robot, args.controller, entry, space))
    written = [out / "tuned_gains.yml", out / "trials.csv", *([args.gains_file] if args.gains_file else [])]
    print(f"wrote {', '.join(map(str, written))}")
    return status


def _has_complete(study: Any) -> bool:
    from optuna.trial import TrialState

    return bool(study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,)))


def _progress(number: int, value: float | None, finished: int, trials: int) -> None:
    text = "pruned" if value is None else f"{value:.4f} m"
    print(f"trial {number:4d} [{finished}/{trials}] {text:>10}", flush=True)


def _command_args(args: argparse.Namespace) -> list[str]:
    """The command line that reproduces this run (its options, without --ray-address)."""
    words = ["--controller", args.controller, "--env", args.env, "--trials", str(args.trials), "--out", args.out]
    for option, default in (("episodes", DEFAULT_EPISODES), ("objective", "mean"), ("seed", 0),
                            ("held_out", DEFAULT_HELD_OUT), ("episode_seconds", None)):
        value = getattr(args, option)
        if value != default:
            words += [f"--{option.replace('_', '-')}", str(value)]
    for text in args.space:
        words += ["--space", text]
    if args.no_pruning:
        words.append("--no-pruning")
    if args.gains_file:
        words += ["--gains-file", args.gains_file]
    return words


def validate(
    study: Any, problem: Problem, report: Mapping[str, float], held_out: int, seed: int, pool: Any
) -> dict[str, Any]:
    """The entry of the tuned-gains file: the best trial's gains (rounded), the study, and the
    held-out RMS of the tuned and of the report's gains (``held_out`` episodes, new seeds)."""
    from baselines.distributed import gather

    best = study.best_trial
    gains = round_gains(best.params)
    seeds = tuple(range(HELD_OUT_SEED, HELD_OUT_SEED + held_out))
    futures = {
        pool.submit(episode_scores, problem.env_id, problem.controller, chosen, problem.env_kwargs, seeds): key
        for key, chosen in (("tuned", gains), ("report", {}))
    }
    scores = dict(gather(futures))
    for key, outcome in scores.items():
        if isinstance(outcome, CellFailure):
            raise TrialFailed(f"the held-out run of the {key} gains failed: {outcome.error}")
    results = {key: [value for value, _ in outcome] for key, outcome in scores.items()}
    wrong_way = {key: sum(wrong for _, wrong in outcome) for key, outcome in scores.items()}
    trials = finished_trials(study)
    first = study.get_trials(deepcopy=False)[0]
    report_value = first.value if first.user_attrs.get("gains") == "report" and first.state.name == "COMPLETE" else None
    # At most (an episode that loses track ends early): the prefix of every trial, the rest of complete ones.
    sub_env_steps = len(problem.seeds) * sum(
        (problem.prune_steps or 0) + (problem.horizon if t.state.name == "COMPLETE" else 0) for t in trials
    )
    return {
        "gains": gains,
        "report_gains": dict(report),
        "objective": f"{problem.objective} RMS position error of O_m [m], a wrong-way episode counted as "
        f"{WRONG_WAY_COST:g} m (baselines/direction.py)",
        "training": {
            "env_kwargs": {k: list(v) if isinstance(v, tuple) else v for k, v in problem.env_kwargs.items()},
            "episodes": len(problem.seeds),
            "first_seed": problem.seeds[0],
            "steps_per_episode": problem.horizon,
            "trials": len(trials),
            "pruned": sum(t.state.name == "PRUNED" for t in trials),
            "pruning_prefix_steps": problem.prune_steps,
            "sub_env_steps": sub_env_steps,
            "sampler": f"TPE, seed {seed}",
            "best_trial": best.number,
            "best_value": _round(best.value),
            "report_value": _round(report_value),
        },
        "held_out": {
            "episodes": held_out,
            "first_seed": seeds[0],
            "rms_tuned": _round(aggregate(results["tuned"], "mean")),
            "rms_report": _round(aggregate(results["report"], "mean")),
            "worst_half_tuned": _round(aggregate(results["tuned"], "worst-half")),
            "worst_half_report": _round(aggregate(results["report"], "worst-half")),
            "wrong_way_tuned": wrong_way["tuned"],
            "wrong_way_report": wrong_way["report"],
        },
    }


def _round(value: float | None) -> float | None:
    return None if value is None or not math.isfinite(value) else float(f"{value:.6g}")


def render_entry(robot: str, law: str, entry: Mapping[str, Any], space: Mapping[str, Any]) -> str:
    """The result as a few lines: gains (report, tuned, range) and the held-out comparison."""
    training, held = entry["training"], entry["held_out"]
    lines = [
        f"{law} on {robot}: {training['trials']} trials ({training['pruned']} pruned), best trial "
        f"{training['best_trial']}: {training['best_value']:.4f} m on the training episodes"
        + (f" (report's gains {training['report_value']:.4f} m)" if training["report_value"] is not None else ""),
        f"{'gain':<16}{'report':>10}{'tuned':>10}  searched",
    ]
    for name, item in space.items():
        lines.append(f"{name:<16}{entry['report_gains'][name]:>10.4g}{entry['gains'][name]:>10.4g}  {item.describe()}")
    lines.append(
        f"held out ({held['episodes']} episodes from seed {held['first_seed']}): RMS position error "
        f"report {held['rms_report']:.4f} m, tuned {held['rms_tuned']:.4f} m; worse half "
        f"{held['worst_half_report']:.4f} m, {held['worst_half_tuned']:.4f} m"
        + (f"; wrong-way episodes report {held['wrong_way_report']}, tuned {held['wrong_way_tuned']}"
           if "wrong_way_tuned" in held else "")
    )
    return "\n".join(lines)
