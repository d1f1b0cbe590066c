"""``mobile-envs benchmark``: every controller on the five robot types over the suite; tables and figures.

Robots: ``baselines.robots.BENCHMARK_ROBOTS`` (omni, diff_drive, steer_castor, tricycle,
double_steer: Campion's types (3,0), (2,0), (2,1), (1,1), (1,2), in that order), or
``--robots``. On each robot run the rows that drive it (``controllers_for``, i.e.
``baselines.robots.drives``): the analytic laws ``agents.controllers_for(robot)`` names, their
tuned rows where ``agents/tuned_gains.yml`` has gains for the robot (the hand-written two
only), and PPO where an agent is shipped (all five). A scenario defined for some robots only
(``Scenario.applies``) is skipped on the others, and the skip and its reason are printed on
stderr and kept in ``result["skipped"]``; with the shipped suite every scenario applies to all
five.

For each robot, the scenarios (``baselines.scenarios``) that differ only in the model error or the
plant's values (seed-circle, ±10 %, plant ±10 %; a robustness axis's points) run as rows of one
native vector env (``scenario_groups``; at most ``MAX_ROWS`` sub-envs), every controller's
episodes side by side (controller c drives sub-envs c R … c R + R − 1, the group's scenarios one
after another, and every controller meets the same seeds): one env step and one law call per
step for all of them. Each row's ε and plant values are set through ``env.params``; a row gets
the episode its scenario's own env gives, bit for bit (a one-episode scenario's row still runs
the law on Python floats, PPO sees batches as alone: ``ControllerMix``), which
tests/baselines/test_benchmark.py checks. All are scored by the shared evaluation code
(``mobile_envs.rollout`` and ``mobile_envs.metrics``), PPO included. Written
to ``--out`` (default ``benchmark_results/``):

- ``leaderboard.md``: RMS position error of O_m [m] (mean over episodes) per controller and
  scenario, one table per robot, the best of each column in bold; then the same for the
  RMS heading error [rad]. Heading and direction count (``baselines.direction``): a row driven
  the wrong way in any of its episodes (against the reference on most steps, or with its
  heading error near π) is marked ``†`` and never ranked best, whatever its position error;
- ``metrics.csv`` and ``metrics.json``: every metric of every (robot, scenario, controller),
  mean over episodes (the JSON also holds each episode's metrics), with ``reverse_fraction``,
  ``wrong_way_rate`` and the flag ``wrong_way``;
- ``figures/``: for each robot and controller, the seed-circle trajectory (reference, O_m and
  P') and the x, y, θ errors over time at nominal, +10 % and −10 % model error; and
  ``rms_bars.png``, the RMS error per controller and scenario.

Rows over training seeds (``LEARNED_ROWS``: ``ppo-jax``, ``sac-jax``, agents trained by
``mobile-envs train --backend jax``) run on the robots with shipped seeds
(``baselines/pretrained/<name>_<robot>/seed_<s>.npz``, ``tools/ship_jax_run.py``): every seed
on the same seeded episodes, seed k on the k-th of S blocks (``row_width``; one
``baselines.jax_policy.SeedSetPolicy`` per row). Such a row is reported by the IQM over seeds ×
episodes with its 95 % stratified bootstrap interval (``learned_statistics``; the episodes the
strata), its probability of improvement over each scenario's best law (``improvements``: a table
per robot, metrics.json's ``improvement``) and the performance profiles
(``figures/performance_profile.png``, ``profile_scores``); docs/benchmark.md, "Statistics".

Every run with the same arguments gives the same files (all seeds are fixed; the table
carries no timestamps). Ctrl-C stops the run within seconds (the workers are terminated), writes
the finished runs' tables (no figures) and exits with status 130.

Rows: each analytic law with the report's gains (``static``) and, with ``--gains both`` (the
default) or ``tuned``, with the gains of ``agents/tuned_gains.yml`` (``static (tuned)``,
``mobile-envs tune``). ``--ray-address`` runs one Ray task per robot × scenario × controller
block (``baselines.distributed``) and gathers them into the same tables; a task that raises is
listed with its cell on stderr (status 1) and the other cells are written as usual.

The preview controllers (``agents.PREVIEW_CONTROLLERS``: mpc, pure_pursuit, stanley) need
the reference preview, so a scenario's vector env is made with ``reference_preview=True``
when one of them runs. The preview entries come after the plain observation's, which is
otherwise unchanged (the same values, the same noise draws): the analytic laws read their
entries by name, and PPO's shipped agents are fed the first entries they were trained on (the
plain observation and the previous action: ``ControllerMix``'s ``observation_sizes``).
Every controller still meets the same seeded episodes. ``stanley`` is for the tricycle only
(``controllers_for``). MPC solves at every control period (0.2 ms median per solve), so it
needs neither a slower solve rate nor parallel cells beyond the usual ``--jobs`` workers; its
failed solves are the metric ``solver_failures``.
"""

from __future__ import annotations

import argparse
import csv
import functools
import itertools
import math
import os
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from baselines.cli import (
    INTERRUPTED_STATUS,
    MAX_BENCHMARK_EPISODES,
    MAX_JOBS,
    add_robots_argument,
    check_counts,
    check_output_folder,
)
from baselines.distributed import add_ray_argument
from baselines.markdown import markdown_table
from baselines.robots import BENCHMARK_ROBOTS, LEARNED_ROWS, TUNED_SUFFIX, drives, learned_seeds
from baselines.scenarios import QUICK_SUITE, ROBOT_ENV_IDS, SEED, SUITE, SUITE_VERSION, Scenario
from mobile_envs.plant import PLANT_KEYWORDS
from mobile_envs.validation import check_choice

CONTROLLERS = ("static", "dynamic", "hybrid", "lyapunov", "mpc", "pure_pursuit", "stanley", "ppo", *LEARNED_ROWS)
GAINS = ("report", "tuned", "both")
FIGURE_CASES = {"nominal": "seed-circle", "+10 %": "seed-circle+10%", "−10 %": "seed-circle-10%"}
LEADERBOARD_METRICS = (
    ("rms_position_error", "RMS position error of O_m [m]", 4),
    ("rms_heading_error", "RMS heading error [rad]", 4),
)
DEFAULT_EPISODES = 8
QUICK_EPISODES = 2
QUICK_SECONDS = 10.0  # [s] episode length of --quick


def configure(parser: argparse.ArgumentParser) -> None:
    """The arguments of ``mobile-envs benchmark``."""
    parser.add_argument("--out", default="benchmark_results", help="output folder (default: %(default)s)")
    parser.add_argument(
        "--episodes",
        type=int,
        default=None,
        help=f"episodes of each stochastic scenario, 1 to {MAX_BENCHMARK_EPISODES} (default {DEFAULT_EPISODES}, "
        f"{QUICK_EPISODES} with --quick)",
    )
    parser.add_argument(
        "--quick", action="store_true", help="a short suite (seed circle ±10 %%, random; 10 s episodes) for smoke tests"
    )
    parser.add_argument(
        "--controllers",
        nargs="+",
        default=None,
        choices=CONTROLLERS,
        metavar="NAME",
        help=f"controllers to run (default: all of {', '.join(CONTROLLERS)}; mpc only with CasADi installed)",
    )
    add_robots_argument(parser, "to run", BENCHMARK_ROBOTS)
    parser.add_argument(
        "--jobs",
        type=int,
        default=min(2, os.cpu_count() or 1),
        help=f"worker processes, 1 to {MAX_JOBS}; the (robot, scenario) runs are shared among them "
        "(default: %(default)s)",
    )
    parser.add_argument(
        "--gains",
        default="both",
        choices=GAINS,
        help="the analytic laws' gains: the report's, the tuned ones (agents/tuned_gains.yml, rows "
        "'NAME (tuned)'), or both side by side (default: %(default)s)",
    )
    add_ray_argument(parser, "one task per robot, scenario and controller")
    parser.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar (or progress lines)")


def run(args: argparse.Namespace) -> int:
    """Run the suite, write the outputs, print the leaderboard; ValueError for a count < 1."""
    episodes = args.episodes if args.episodes is not None else (QUICK_EPISODES if args.quick else DEFAULT_EPISODES)
    check_counts(("--episodes", episodes, MAX_BENCHMARK_EPISODES), ("--jobs", args.jobs, MAX_JOBS))
    out = check_output_folder(args.out)
    check_drives(args.controllers, args.robots)
    start = time.perf_counter()
    result = run_benchmark(
        episodes=episodes,
        suite=QUICK_SUITE if args.quick else SUITE,
        controllers=controller_labels(available_controllers(args.controllers, "benchmark"), args.gains),
        robots=args.robots,
        progress=not args.no_progress,
        episode_seconds=QUICK_SECONDS if args.quick else None,
        jobs=args.jobs,
        ray_address=args.ray_address,
    )
    if result["interrupted"]:  # the finished runs' tables, no figures: Ctrl-C should stop within seconds
        paths = write_outputs(result, out, figures=False) if result["rows"] else []
        kept = f"their rows written to {out}/ (no figures)" if paths else "nothing written"
        print(f"mobile-envs benchmark: interrupted after {result['finished']} of {result['tasks']} runs; {kept}",
              file=sys.stderr)  # fmt: skip
        return INTERRUPTED_STATUS
    paths = write_outputs(result, out, figures=not args.no_figures, jobs=args.jobs) if result["rows"] else []
    print(render_leaderboard(result["rows"], result.get("improvement")))
    print(f"wrote {len(paths)} files to {out}/ in {time.perf_counter() - start:.1f} s")
    for item in result["skipped"]:
        print(f"mobile-envs benchmark: {item['robot']} / {item['scenario']} skipped: {item['reason']}", file=sys.stderr)
    for failure in result["failures"]:
        print(f"mobile-envs benchmark: cell {failure['cell']} failed: {failure['error']}", file=sys.stderr)
    return 1 if result["failures"] else 0


class Progress:
    """One progress report for the whole run, drawn by the main process only.

    On a terminal (the stream is a TTY and tqdm is installed): one tqdm bar of finished
    (robot, scenario) runs. Otherwise (a log file, a pipe): one line per finished run, so
    the workers never interleave partial bars. ``enabled=False``: silent.
    """

    def __init__(self, total: int, enabled: bool, stream: Any = None, label: str = "benchmark") -> None:
        self.total, self.done, self.enabled, self.label = total, 0, enabled, label
        self.stream = sys.stderr if stream is None else stream
        self.start = time.perf_counter()
        self.bar = None
        if enabled and getattr(self.stream, "isatty", lambda: False)():
            try:
                from tqdm import tqdm
            except ImportError:
                pass
            else:
                self.bar = tqdm(total=total, unit="run", desc=label, file=self.stream)

    def finished(self, robot: str, scenario: str) -> None:
        """Report that ``robot``'s ``scenario`` is done."""
        self.done += 1
        if not self.enabled:
            return
        if self.bar is not None:
            self.bar.set_postfix_str(f"{robot} {scenario}")
            self.bar.update(1)
            return
        elapsed = time.perf_counter() - self.start
        line = f"{self.label}: {self.done}/{self.total} {robot} {scenario} done ({elapsed:.1f} s)"
        print(line, file=self.stream, flush=True)

    def close(self) -> None:
        """Close the bar (if any)."""
        if self.bar is not None:
            self.bar.close()


class ControllerMix:
    """Several policies, each driving its own block of ``block`` consecutive sub-envs.

    ``predict`` splits the batch by block and calls each policy on its rows: an analytic law or MPC
    gets its whole block in one call (the laws' rows run on Python floats, one after the other, or on
    numpy past ``agents.base.FLOAT_BATCH`` rows: the same bits as each row alone in its env); for PPO,
    a block of several scenarios (``starts``: where each scenario's rows begin) passes each scenario of
    fewer than ``PPO_BATCH`` rows alone (as that scenario alone in its env would) and the others' rows
    as one batch.
    ``controlled_point`` gives each block its own policy's point (O_m for policies that
    control O_m itself), so the rollout records P' for the static law's rows only. ``sources``:
    per policy, the ``RowParams`` its model follows (None: the env's parameters, one for all rows).

    A policy with ``row_blocks`` = S (``baselines.jax_policy.SeedSetPolicy``: S training seeds) drives S
    consecutive blocks (S ``block`` sub-envs, seed-major) and gets all its rows in one call per step (its
    numpy MLPs give a row the same bits in any batch).
    """

    def __init__(
        self, policies: Sequence[Any], block: int, observation_sizes: Sequence[int | None] | None = None,
        sources: Sequence[RowParams | None] | None = None, starts: Sequence[int] | None = None,
    ) -> None:  # fmt: skip
        self.policies, self.block = list(policies), block
        # Per policy, the first of its sub-envs: policy i drives row_blocks(i) blocks of ``block`` sub-envs.
        widths = [int(getattr(policy, "row_blocks", 1)) for policy in self.policies]
        self.offsets = [int(v) for v in np.cumsum([0, *widths]) * block]
        # Per policy, how many leading observation entries it reads (None: all of them).
        self.observation_sizes = list(observation_sizes or [None] * len(self.policies))
        self.sources = list(sources or [None] * len(self.policies))
        from agents.base import Controller

        # Per policy, its calls per step: one for its whole block (an analytic law's rows on floats, or on numpy
        # past FLOAT_BATCH rows: the same bits; MPC's solver per row, its log one row per period: ``failures``),
        # PPO's rows as they would be alone in their env (``PPO_BATCH``).
        self.parts = [
            _block_parts(block, starts, PPO_BATCH) if width == 1 and not isinstance(policy, Controller)
            and not hasattr(policy, "failures") else [slice(0, width * block)]
            for policy, width in zip(self.policies, widths, strict=True)
        ]  # fmt: skip

    def predict(
        self, observation: Any, state: Any = None, episode_start: Any = None, deterministic: bool = True
    ) -> tuple[Any, list[Any]]:
        """The blocks' actions, and ``state`` as one entry per policy (per part of its block, its own ``predict``
        state)."""
        actions: Any = None
        states = []
        for i, policy in enumerate(self.policies):
            columns = slice(None, self.observation_sizes[i])
            first = self.offsets[i]
            source = self.sources[i]
            held = [None] * len(self.parts[i]) if state is None else state[i]
            mine = []
            for part, own_state in zip(self.parts[i], held, strict=True):
                if isinstance(part, int):  # one row, passed as one observation (the float path of the laws)
                    rows: Any = slice(first + part, first + part + 1)
                    own = observation[first + part, columns]
                else:
                    rows = slice(first + part.start, first + part.stop) if isinstance(part, slice) else first + part
                    own = observation[rows, columns]
                start = None if episode_start is None else episode_start[rows]
                if source is not None:
                    source.current = part
                action, own_state = policy.predict(own, state=own_state, episode_start=start,
                                                   deterministic=deterministic)  # fmt: skip
                action = np.asarray(action, dtype=np.float64)
                if actions is None:
                    actions = np.empty((len(observation), action.shape[-1]))
                actions[rows] = action.reshape(-1, action.shape[-1])
                mine.append(own_state)
            if source is not None:
                source.current = None
            states.append(mine)
        return actions, states

    def controlled_point(self, pose: Any, steering_angle: Any) -> Any:
        """P' per block; ``pose`` rows are time-major, so row j belongs to sub-env j mod N."""
        sub_env = np.arange(len(pose)) % self.offsets[-1]
        owner = np.searchsorted(self.offsets, sub_env, side="right") - 1
        within = sub_env - np.asarray(self.offsets)[owner]
        point = np.array(pose[:, :2], dtype=np.float64)
        for i, policy in enumerate(self.policies):
            mask = owner == i
            if not hasattr(policy, "controlled_point") or not mask.any():
                continue
            source = self.sources[i]
            if source is None:
                steering = None if steering_angle is None else steering_angle[mask]
                point[mask] = policy.controlled_point(pose[mask], steering)
                continue
            for row in range(self.block):  # each row's own model (its ε): P' from its nominal lengths
                own = mask & (within == row)
                source.current = row
                try:
                    steering = None if steering_angle is None else steering_angle[own]
                    point[own] = policy.controlled_point(pose[own], steering)
                finally:
                    source.current = None
        return point


PPO_BATCH = 16
"""Rows from which PPO's batches are merged: torch's CPU matrix products give a row the same bits in any batch of
16 rows or more, other bits in smaller batches (measured on the shipped agents, one torch thread); so a scenario's
rows go to PPO as they would alone in their env."""


def _block_parts(block: int, starts: Sequence[int] | None, merge: int) -> list[Any]:
    """The calls of one policy per step (``ControllerMix``): a scenario (rows ``starts[k]`` to ``starts[k+1]``) of
    fewer than ``merge`` rows alone (one row as an int: one observation, the float path of the laws), the rows
    of the others together (a slice if they are contiguous, else an index array): PPO's, whose rows are not
    elementwise below ``PPO_BATCH`` rows (``merge``)."""
    if starts is None:
        starts = [0, block]
    bounds = [int(value) for value in starts]
    parts: list[Any] = []
    batch: list[int] = []
    for first, end in itertools.pairwise(bounds):
        if end - first >= merge:
            batch += range(first, end)
        else:
            parts.append(first if end - first == 1 else slice(first, end))
    if batch:
        contiguous = batch == list(range(batch[0], batch[-1] + 1))
        parts.append(slice(batch[0], batch[-1] + 1) if contiguous else np.array(batch))
    return parts


def controller_labels(controllers: Sequence[str], gains: str = "both") -> list[str]:
    """The benchmark's rows for ``controllers`` and the gain sets ``gains`` (report, tuned, both).

    A tuned law (``agents.SEARCH_SPACES``) ``name`` gives the row ``name`` (the report's gains)
    and/or ``name (tuned)`` (``agents/tuned_gains.yml``), side by side; the others (MPC, pure
    pursuit, Stanley, PPO) have one row whatever ``gains`` says.
    """
    from agents import SEARCH_SPACES

    check_choice("gains", gains, GAINS)
    labels = []
    for name in controllers:
        tunable = name in SEARCH_SPACES
        if not tunable or gains in ("report", "both"):
            labels.append(name)
        if tunable and gains in ("tuned", "both"):
            labels.append(f"{name}{TUNED_SUFFIX}")
    return labels


def ordered_labels(labels: Sequence[str]) -> list[str]:
    """``labels`` once each, in ``CONTROLLERS`` order, a law's tuned row after its report row, unknown
    labels last in their order: the tables' row order whatever robot ran first (the (3,0) robot,
    first in Campion's order, runs only three rows)."""
    unique = list(dict.fromkeys(labels))

    def key(label: str) -> tuple[int, int, int]:
        law = label.removesuffix(TUNED_SUFFIX)
        rank = CONTROLLERS.index(law) if law in CONTROLLERS else len(CONTROLLERS)
        return rank, int(label != law), unique.index(label)

    return sorted(unique, key=key)


def make_row_policy(label: str, env: Any) -> Any:
    """The policy of a row label of ``controller_labels`` for ``env`` (a ``LEARNED_ROWS`` label: every shipped seed,
    ``baselines.jax_policy.SeedSetPolicy``)."""
    from baselines.evaluate import make_policy

    if label == "ppo":
        return _shipped_ppo(env.unwrapped.task.robot.name)
    if label in LEARNED_ROWS:
        return _shipped_seed_set(label, env.unwrapped.task.robot.name)
    if label.endswith(TUNED_SUFFIX):  # the tuned gains as keywords (agents.gains parses the file once per version)
        import agents

        law = label.removesuffix(TUNED_SUFFIX)
        return make_policy(law, env, **agents.tuned_gains(env.unwrapped.task.robot.name, law))
    return make_policy(label, env)


def run_benchmark(
    episodes: int = DEFAULT_EPISODES,
    suite: Sequence[Scenario] = SUITE,
    controllers: Sequence[str] = CONTROLLERS,
    robots: Sequence[str] = BENCHMARK_ROBOTS,
    progress: bool | Progress = False,
    episode_seconds: float | None = None,
    jobs: int = 1,
    ray_address: str | None = None,
    light: bool = False,
) -> dict[str, Any]:
    """Run every (robot, scenario, controller); returns rows of mean metrics and the figure episodes.

    ``light``: per episode only ``LIGHT_METRICS`` (what the robustness sweep reports), not every metric of
    ``mobile_envs.metrics.episode_metrics`` (whose sinusoid fit costs ~6 ms per 20 s episode).

    ``controllers`` are row labels (``controller_labels``). Locally each robot's group of
    scenarios (``scenario_groups``) is one task, all its controllers side by side in one vector
    env; with ``jobs`` > 1 the tasks run in that many worker processes (groups are cut smaller
    when there are fewer than ``jobs``). With ``ray_address`` each (robot, scenario,
    controller) block is one Ray task (``baselines.distributed``). A block's sub-envs meet the
    same seeds alone as beside the others, every task is seeded and independent, and the
    results are put back in suite order, so the tables are the same either way. A task that
    raises loses only its own cells: it is listed in ``result["failures"]`` (the cell and the
    error) and the other cells' rows are kept. ``progress``: a bool (a report of its own) or a
    ``Progress`` shared with other calls (the robustness sweep's).

    Ctrl-C (``KeyboardInterrupt``) stops the workers at once (``baselines.distributed``) and
    returns what had finished, with ``result["interrupted"] = True``.
    """
    from baselines.distributed import CellFailure, executor, gather

    def blocks(robot: str) -> list[tuple[str, ...]]:  # the controllers that drive the robot, one block or one each
        mine = controllers_for(robot, controllers)
        return [(c,) for c in mine] if ray_address is not None else [mine] if mine else []

    applying = {robot: [item for item in suite if item.applies(robot)] for robot in robots}

    def plan(max_rows: int) -> list[tuple[Any, ...]]:
        return [
            (robot, episodes, group, block, episode_seconds, light)
            for robot in robots
            for block in blocks(robot)
            for group in scenario_groups(robot, applying[robot], episodes, block, episode_seconds, max_rows)
        ]

    tasks = plan(MAX_ROWS)
    if ray_address is None and len(tasks) < jobs:
        # Fewer groups than workers: smaller groups, so that every worker has one (the rows do not change).
        tasks = plan(max(1, math.ceil(sum(_task_rows(task) for task in tasks) / jobs)))
    skipped = [{"robot": robot, "scenario": item.name, "reason": f"{item.name} sets robot-specific keywords and has "
                "none for this robot (baselines/scenarios.py)"} for robot in robots for item in suite
               if not item.applies(robot)]  # fmt: skip
    runs = sum(len(task[2]) for task in tasks)  # (robot, scenario) runs, per controller block with Ray
    report = progress if isinstance(progress, Progress) else Progress(runs, progress)
    parts: list[Any] = [None] * len(tasks)
    failures: list[dict[str, str]] = []
    interrupted = False
    futures: dict[Any, int] = {}
    try:
        with executor(min(jobs, len(tasks)), ray_address) as pool:  # local workers are spawned (distributed.py)
            # The largest tasks (most sub-envs) first, so no worker is left with a long one at the end.
            order = sorted(range(len(tasks)), key=lambda i: -_task_rows(tasks[i]))
            for i in order:  # in the loop, not a comprehension: Ctrl-C during an inline run keeps the runs done
                futures[pool.submit(_run_group, tasks[i])] = i
            for i, outcome in gather(futures):
                robot, _, group, block = tasks[i][:4]
                if isinstance(outcome, CellFailure):
                    for item in group:
                        failures.append({"cell": f"{robot} / {item.name} / {', '.join(block)}", "error": outcome.error})
                else:
                    parts[i] = outcome
                for item in group:
                    report.finished(robot, item.name if ray_address is None else f"{item.name} {block[0]}")
    except KeyboardInterrupt:
        interrupted = True
        for future, i in futures.items():  # finished but not yet gathered
            if parts[i] is None and future.done() and not future.cancelled() and future.exception() is None:
                parts[i] = future.result()
    finally:
        if report is not progress:
            report.close()
    done = [part for part in parts if part is not None]
    # Suite order (robot, scenario, controller), whatever the grouping of the scenarios into tasks.
    rank = {(robot, item.name): (r, s) for r, robot in enumerate(robots) for s, item in enumerate(suite)}
    labels = list(controllers)
    rows = sorted(
        (row for part_rows, _ in done for row in part_rows),
        key=lambda row: (*rank[(row["robot"], row["scenario"])], labels.index(row["controller"])),
    )
    figure_episodes = {key: value for _, part_figures in done for key, value in part_figures.items()}
    suite_name = SUITE_VERSION if episode_seconds is None else f"{SUITE_VERSION} ({episode_seconds:g} s episodes)"
    result = {"suite": suite_name, "seed": SEED, "episodes": episodes, "rows": rows, "figures": figure_episodes}
    failures = sorted(failures, key=lambda failure: failure["cell"])
    return {**result, "skipped": skipped, "failures": failures, "interrupted": interrupted, "tasks": runs,
            "finished": sum(len(tasks[i][2]) for i, part in enumerate(parts) if part is not None)}  # fmt: skip


def available_controllers(requested: Sequence[str] | None, command: str) -> list[str]:
    """The controllers to run: ``requested``, or by default all of ``CONTROLLERS`` but MPC when CasADi is
    missing (said on stderr); MPC asked for by name without CasADi is ``DependencyNotInstalled``."""
    import importlib.util

    from gymnasium.error import DependencyNotInstalled

    has_casadi = importlib.util.find_spec("casadi") is not None
    if requested is None:
        if not has_casadi:
            print(f'mobile-envs {command}: MPC left out, CasADi is not installed (pip install "mobile-envs[mpc]")',
                  file=sys.stderr)  # fmt: skip
        return [name for name in CONTROLLERS if name != "mpc" or has_casadi]
    if "mpc" in requested and not has_casadi:
        raise DependencyNotInstalled('the mpc controller needs CasADi: pip install "mobile-envs[mpc]"')
    return list(requested)


def check_drives(controllers: Sequence[str] | None, robots: Sequence[str]) -> None:
    """ValueError if one of the ``controllers`` asked for by name (None: the default list) drives none of
    ``robots`` (``baselines.robots.drives``): the run would have nothing to show for it. A ``LEARNED_ROWS`` name
    without shipped seeds on any of them is said on stderr instead (its seeds arrive robot by robot)."""
    for name in controllers or ():
        if any(drives(robot, name) for robot in robots):
            continue
        if name in LEARNED_ROWS:  # seeds are shipped robot by robot as their runs finish: said, not refused
            print(f"mobile-envs: {name} not run: {why_not_row(robots[0], name)}"
                  + (f" (nor for {', '.join(robots[1:])})" if len(robots) > 1 else ""), file=sys.stderr)  # fmt: skip
            continue
        drivers = sorted({c for robot in robots for c in CONTROLLERS if drives(robot, c)}, key=CONTROLLERS.index)
        kind = "agent" if name == "ppo" or name in LEARNED_ROWS else "law"
        if len(robots) == 1:
            raise ValueError(f"the {name!r} {kind} does not drive the {robots[0]} robot; "
                             f"the controllers that do are {drivers}")  # fmt: skip
        raise ValueError(f"the {name!r} {kind} drives none of the robots {list(robots)}; "
                         f"the controllers that drive them are {drivers}")  # fmt: skip


def controllers_for(robot: str, controllers: Sequence[str]) -> tuple[str, ...]:
    """The row labels of ``controllers`` that drive ``robot`` (``baselines.robots.drives``: the laws
    ``agents.controllers_for`` names for it, their tuned rows where tuned gains exist, PPO where an
    agent is shipped)."""
    return tuple(label for label in controllers if drives(robot, label))


@functools.cache
def _shipped_ppo(robot: str) -> Any:
    """The shipped PPO agent of ``robot``, loaded once per process: it reads only the env's
    spaces, so one load serves every scenario of the robot."""
    import gymnasium as gym

    from baselines.evaluate import make_policy
    from baselines.ppo_agent import observation_kwargs

    env = gym.make(ROBOT_ENV_IDS[robot], **observation_kwargs(None, robot))
    try:
        return make_policy("ppo", env)
    finally:
        env.close()


@functools.cache
def _shipped_seed_set(label: str, robot: str) -> Any:
    """Every shipped seed of the learned row ``label`` on ``robot``, loaded once per process (numpy MLPs that read
    only the env's spaces)."""
    import gymnasium as gym

    from baselines.jax_policy import load_seed_set

    env = gym.make(ROBOT_ENV_IDS[robot], **learned_observation_kwargs(label, robot))
    try:
        return load_seed_set(label, env)
    finally:
        env.close()


def learned_observation_kwargs(label: str, robot: str) -> dict[str, Any]:
    """The observation options (env keywords) the shipped seeds of ``label`` on ``robot`` were trained with."""
    from baselines.jax_policy import observation_kwargs, shipped_seed_paths

    return observation_kwargs(shipped_seed_paths(label, robot)[0])


def row_width(robot: str, label: str) -> int:
    """Blocks of sub-envs the row ``label`` takes on ``robot``: its shipped seeds (a ``LEARNED_ROWS`` label), else 1."""
    return max(1, len(learned_seeds(robot, label))) if label in LEARNED_ROWS else 1


STATISTICS_METRICS = tuple(metric for metric, _, _ in LEADERBOARD_METRICS)
"""The metrics a learned row reports with ``baselines.stats`` (IQM and interval) besides their mean."""


def learned_statistics(per_episode: Sequence[dict[str, Any]], seeds: Sequence[int], count: int,
                       metrics: Sequence[str] = STATISTICS_METRICS) -> dict[str, Any]:  # fmt: skip
    """A learned row's statistics over its S training seeds × ``count`` episodes (``per_episode`` seed-major).

    Per metric: ``<metric>_iqm`` (the IQM of the S·count scores), ``<metric>_low`` / ``<metric>_high`` (its 95 %
    stratified bootstrap interval, ``baselines.stats.iqm_interval``, 2000 resamples, seed 0; the strata are the
    episodes: episode j's S scores, one per seed, are resampled among themselves, so the interval is over training
    seeds, each seeded episode (reference and start) keeping its weight), and ``per_seed[metric]``, each seed's
    mean over its episodes. NaN fields if a score is not finite."""
    from baselines import stats

    out: dict[str, Any] = {"seeds": len(seeds), "training_seeds": list(seeds), "per_seed": {}}
    for metric in metrics:
        values = np.array([m[metric] for m in per_episode], dtype=np.float64).reshape(len(seeds), count)
        out["per_seed"][metric] = {str(seed): float(v) for seed, v in zip(seeds, values.mean(axis=1), strict=True)}
        if not np.all(np.isfinite(values)):
            out.update({f"{metric}_iqm": math.nan, f"{metric}_low": math.nan, f"{metric}_high": math.nan})
            continue
        estimate = stats.iqm_interval({f"episode {j}": values[:, j] for j in range(count)})
        out.update({f"{metric}_iqm": estimate.value, f"{metric}_low": estimate.low, f"{metric}_high": estimate.high})
    return out


MAX_ROWS = 1024
"""Sub-envs of one vector env at most (its recorded episodes hold about 16 (T+1) N floats: 260 MB at T = 2000)."""
ROW_KEYWORDS = ("model_error", *PLANT_KEYWORDS)
"""Env keywords that may differ between the scenarios of one vector env: each row's own value in ``EnvParams``."""
_ROW_DEFAULTS = {"model_error": 0.0, "plant_scale": 0.0, "motor_time_constant": 0.0, "action_delay": 0,
                 "wheel_slip": 0.0}  # fmt: skip


def share_key(kwargs: dict[str, Any]) -> str | None:
    """The key of the scenarios that can run as rows of one vector env: the same keywords but ``ROW_KEYWORDS``.
    None for keywords that draw per reset (``randomize_*``): such a scenario runs alone.

    The env is then made with every plant effect that one of them has on, and a row whose effect is zero
    (δ = 0, τ = 0, k = 0 in a longer queue, s = 0) gets the same episode bit for bit as in an env without that
    effect: a zero lag's factors are exactly 0, a zero slip's 1, a delay selects the command sent k periods
    ago with ``where`` (tests/baselines/test_benchmark.py compares the grouped and the one-scenario runs)."""
    if any(key.startswith("randomize_") for key in kwargs):
        return None
    return repr(sorted((key, repr(value)) for key, value in kwargs.items() if key not in ROW_KEYWORDS))


def scenario_groups(
    robot: str, items: Sequence[Scenario], episodes: int, controllers: Sequence[str],
    episode_seconds: float | None = None, max_rows: int = MAX_ROWS,
) -> list[tuple[Scenario, ...]]:  # fmt: skip
    """``items`` (scenarios that apply to ``robot``) in groups that each run as one vector env (``share_key``),
    in suite order, each of at most ``max_rows`` sub-envs (one scenario at least): scenarios that differ only in
    the model error, or in the values of the same plant effects, share one env, one row per (controller,
    scenario, episode). Scenarios whose keywords are equal (e.g. the zero point of every robustness axis) count
    once: they are the same episodes."""
    width = max(1, sum(row_width(robot, label) for label in controllers_for(robot, controllers)))
    by_key: dict[Any, list[Scenario]] = {}
    for item in items:
        key = share_key(item.kwargs_for(robot, episode_seconds))
        by_key.setdefault(item.name if key is None else key, []).append(item)
    groups: list[tuple[Scenario, ...]] = []
    for members in by_key.values():
        chunk: list[Scenario] = []
        seen: set[str] = set()
        rows = 0
        for item in members:
            same = repr(sorted(item.kwargs_for(robot, episode_seconds).items()))
            size = 0 if same in seen else item.episodes(episodes) * width
            if chunk and rows + size > max_rows:
                groups.append(tuple(chunk))
                chunk, seen, rows = [], set(), 0
                size = item.episodes(episodes) * width
            chunk.append(item)
            seen.add(same)
            rows += size
        groups.append(tuple(chunk))
    return groups


def _task_rows(task: tuple[Any, ...]) -> int:
    robot, episodes, group, block = task[:4]
    return sum(item.episodes(episodes) for item in group) * max(1, sum(row_width(robot, label) for label in block))


class RowParams:
    """The nominal parameters of a block of sub-envs whose model errors differ: ``robot.nominal_params`` of the
    env's robot parameters at each row's ε (``errors``, one per row of the block), for the rows ``current``
    names (``ControllerMix`` sets it before each call: an int, one row, as floats; a slice or an index array; None,
    the whole block). Kept per part, so the float path's parameters are the same object from call to call."""

    def __init__(self, env: Any, errors: Any) -> None:
        self.env, self.errors = env, np.asarray(errors, dtype=np.float64)
        self.current: Any = None
        self._cache: dict[int, tuple[Any, Any]] = {}

    def __call__(self) -> Any:
        part = self.current
        held = self._cache.get(id(part))
        if held is None or held[0] is not part:
            error = float(self.errors[part]) if isinstance(part, int) else self.errors[part] if part is not None \
                else self.errors  # fmt: skip
            held = self._cache[id(part)] = (part, self.env.task.robot.nominal_params(self.env.params.robot, error))
        return held[1]


LIGHT_METRICS = ("terminated", "rms_position_error", "rms_heading_error")
"""The metrics of ``run_benchmark(light=True)`` (with ``baselines.direction.direction_metrics``'s)."""


def light_metrics(episode: Any) -> dict[str, float]:
    """``LIGHT_METRICS`` of one episode, the values ``episode_metrics`` gives them (the same functions)."""
    from mobile_envs.metrics import rms

    return {"terminated": float(episode.terminated), "rms_position_error": rms(episode.time, episode.position_error),
            "rms_heading_error": rms(episode.time, episode.heading_error)}  # fmt: skip


def _run_scenario(task: tuple[Any, ...]) -> tuple[list[dict[str, Any]], dict[tuple[str, str, str], Any]]:
    """One robot's scenario (``(robot, episodes, scenario, controllers, episode_seconds)``): ``_run_group`` of it."""
    robot, episodes, item, controllers, episode_seconds = task
    return _run_group((robot, episodes, (item,), controllers, episode_seconds))


def _run_group(task: tuple[Any, ...]) -> tuple[list[dict[str, Any]], dict[tuple[str, str, str], Any]]:
    """One robot's group of scenarios (``scenario_groups``) in one vector env: rows of mean metrics and the
    episodes the figures need.

    Sub-envs are controller-major: controller c drives rows c R … c R + R − 1, R the episodes of the group's
    distinct scenarios, scenario after scenario, episode j of each seeded ``SEED + j`` (so every controller and
    every scenario meets the same seeds). Where the scenarios' model errors or plant values differ, the env is
    made with the group's plant effects on (the longest delay: the queue's length) and each row gets its own
    values through ``env.params``; each controller's model follows its rows' ε (``RowParams``). A row's episode
    is the one its scenario's own env gives (tests/baselines/test_benchmark.py checks it).
    """
    robot, episodes, items, controllers, episode_seconds = task[:5]
    light = len(task) > 5 and bool(task[5])
    import gymnasium as gym

    import mobile_envs  # noqa: F401  (registers the envs)
    from agents import PREVIEW_CONTROLLERS
    from baselines.direction import direction_metrics, row_flags
    from mobile_envs.metrics import episode_metrics
    from mobile_envs.plant import PlantDraws
    from mobile_envs.rollout import rollout

    rows: list[dict[str, Any]] = []
    figure_episodes: dict[tuple[str, str, str], Any] = {}
    controllers = controllers_for(robot, controllers)
    preview = any(name in PREVIEW_CONTROLLERS for name in controllers)
    kwargs_of = {item.name: item.kwargs_for(robot, episode_seconds) for item in items}
    distinct: dict[str, Scenario] = {}  # equal keywords: the same episodes, run once
    same_as = {}
    for item in items:
        same_as[item.name] = distinct.setdefault(repr(sorted(kwargs_of[item.name].items())), item).name
    runs = list(distinct.values())
    counts = [item.episodes(episodes) for item in runs]
    starts = np.cumsum([0, *counts])
    block = int(starts[-1])
    env_kwargs = dict(kwargs_of[runs[0].name])
    varied: dict[str, Any] = {}  # keyword: its value per row of a block
    for key in ROW_KEYWORDS:
        values = [kwargs_of[item.name].get(key, _ROW_DEFAULTS[key]) for item in runs]
        if len(set(values)) > 1:
            varied[key] = np.repeat(np.array(values, dtype=np.float64), counts)
            env_kwargs[key] = max(values, key=abs)  # the effect on (the delay: the queue of the longest)
    if "ppo" in controllers:  # the observation the shipped agent was trained on (the laws read entries by name)
        from baselines.ppo_agent import observation_kwargs

        env_kwargs.update(observation_kwargs(None, robot))
    for label in controllers:  # the JAX seeds' options too (the previous action: entries after the plain ones)
        if label in LEARNED_ROWS:
            env_kwargs.update(learned_observation_kwargs(label, robot))
    widths = [row_width(robot, label) for label in controllers]  # blocks of sub-envs per row (seeds)
    env = gym.make_vec(
        ROBOT_ENV_IDS[robot],
        num_envs=block * sum(widths),
        vectorization_mode="vector_entry_point",
        **env_kwargs,
        **({"reference_preview": True} if preview else {}),
    )
    unwrapped = env.unwrapped
    if varied:
        params = unwrapped.params
        changes: dict[str, Any] = {}
        if "model_error" in varied:
            changes["model_error"] = np.tile(varied["model_error"], sum(widths))
        if any(key in varied for key in PLANT_KEYWORDS):
            plant = PlantDraws(*(np.tile(varied[key], sum(widths)) if key in varied else value
                                 for key, value in zip(PLANT_KEYWORDS, params.plant, strict=True)))  # fmt: skip
            changes.update(plant=plant, plant_low=plant, plant_high=plant)
        unwrapped.params = params.replace(**changes)
    # Analytic laws are built per env (they read its nominal parameters and its layout by name);
    # PPO reads the observation it was trained on (with its options, e.g. the previous action):
    # the first entries of the env's, before any preview entries.
    policies = [make_row_policy(label, env) for label in controllers]
    for label, policy, width in zip(controllers, policies, widths, strict=True):
        if int(getattr(policy, "row_blocks", 1)) != width:
            raise RuntimeError(f"{label} on {robot}: {getattr(policy, 'row_blocks', 1)} seeds loaded, {width} shipped")
        if label in LEARNED_ROWS:  # the entries it reads must be the ones it was trained on, in order
            names = list(unwrapped.task.layout.names[: policy.observation_size])
            if names != list(policy.meta.get("observation_names", names)):
                raise ValueError(f"{label} on {robot} was trained on observations {policy.meta['observation_names']}, "
                                 f"the benchmark's env gives {names} first")  # fmt: skip
    sources: list[RowParams | None] = [None] * len(controllers)
    if "model_error" in varied:
        for i, policy in enumerate(policies):
            if hasattr(policy, "follow"):  # the laws (PPO and the JAX seeds read no parameters)
                sources[i] = RowParams(unwrapped, varied["model_error"])
                policy.follow(sources[i])
    pairs = zip(controllers, policies, strict=True)
    sizes = [policy.observation_size if label == "ppo" or label in LEARNED_ROWS else None for label, policy in pairs]
    mix = ControllerMix(policies, block, sizes, sources, starts)
    seeds = [SEED + j for width in widths for _ in range(width) for count in counts for j in range(count)]
    if "ppo" in controllers:  # one torch thread per worker process (baselines.ppo_agent.one_torch_thread)
        from baselines.ppo_agent import one_torch_thread

        with one_torch_thread():
            recorded = rollout(env, mix, seed=seeds, record_observations=False)
    else:
        recorded = rollout(env, mix, seed=seeds, record_observations=False)
    results: dict[tuple[str, str], tuple[dict[str, Any], Any]] = {}
    for i, controller in enumerate(controllers):
        for run, start, count in zip(runs, starts, counts, strict=False):
            first_row = mix.offsets[i] + start  # seed k of a learned row: k block further
            mine = [
                e for k in range(widths[i]) for e in recorded[first_row + k * block : first_row + k * block + count]
            ]
            if not hasattr(mix.policies[i], "controlled_point"):
                for episode in mine:  # the mix gave this block O_m itself: no controlled point of its own
                    episode.controlled_point_error = None
            scores = light_metrics if light else episode_metrics
            per_episode = [{**scores(episode), **direction_metrics(episode)} for episode in mine]
            if hasattr(mix.policies[i], "failures"):  # MPC: failed solves (fallbacks) within each episode
                for j, (metrics, episode) in enumerate(zip(per_episode, mine, strict=True)):
                    metrics["solver_failures"] = float(mix.policies[i].failures(start + j, episode.steps))
            keys = [key for key in per_episode[0] if key != "wrong_way"]
            mean = {key: float(np.mean([m[key] for m in per_episode])) for key in keys}
            shown = mine[0]
            extra: dict[str, Any] = {}
            if widths[i] > 1 or controller in LEARNED_ROWS:  # seed-major: seed k's episodes k count … (k+1) count − 1
                policy = mix.policies[i]
                for k, training_seed in enumerate(policy.seeds):
                    for metrics in per_episode[k * count : (k + 1) * count]:
                        metrics["training_seed"] = training_seed
                extra = learned_statistics(per_episode, policy.seeds, count)
                if policy.median_seed is not None:  # the figures show the shipped agent: the median seed
                    shown = mine[policy.seeds.index(policy.median_seed) * count]
            row = {**mean, **row_flags(per_episode), **extra, "per_episode": per_episode}
            results[(run.name, controller)] = (row, shown)
    for item in items:
        for controller in controllers:
            found, first = results[(same_as[item.name], controller)]
            if same_as[item.name] != item.name:
                found = {**found, "per_episode": [dict(m) for m in found["per_episode"]]}
            row = {"robot": robot, "scenario": item.name, "controller": controller, "episodes": item.episodes(episodes)}
            rows.append({**row, **found})
            if item.name in FIGURE_CASES.values():
                figure_episodes[(robot, controller, item.name)] = first
    env.close()
    return rows, figure_episodes


def why_not_row(robot: str, label: str) -> str | None:
    """Why the row ``label`` (a law, ``NAME (tuned)`` or ``ppo``) does not run on ``robot``: the law's reason
    (``agents.why_not``), no tuned gains, no shipped agent; None if it runs (or is no controller of ours)."""
    from agents import CONTROLLERS as LAWS
    from agents import why_not

    law = label.removesuffix(TUNED_SUFFIX)
    if law == "ppo":
        return None if label != law or drives(robot, "ppo") else "no shipped PPO agent for this robot"
    if label in LEARNED_ROWS:
        return (
            None
            if drives(robot, label)
            else (
                f"no shipped {label} seeds for this robot (baselines/pretrained/"
                f"{label}_{robot}/; tools/ship_jax_run.py RUN_DIR ships a run)"
            )
        )
    if law not in LAWS:
        return None
    reason = why_not(law, robot)
    if reason is None and label != law and not drives(robot, label):
        reason = "no tuned gains for this robot in agents/tuned_gains.yml"
    return reason


def _cell(value: float, digits: int) -> str:
    return "—" if value is None or not math.isfinite(value) else f"{value:.{digits}f}"


def is_learned(row: dict[str, Any]) -> bool:
    """Whether ``row`` is a learned row over several training seeds (it carries ``learned_statistics``)."""
    return "training_seeds" in row


def shown_value(row: dict[str, Any], metric: str) -> float:
    """The value a table shows and ranks for ``row``: a learned row's IQM over seeds × episodes, else the mean."""
    return row.get(f"{metric}_iqm", math.nan) if is_learned(row) else row.get(metric, math.nan)


def statistic_cell(row: dict[str, Any], metric: str, digits: int = 4) -> str:
    """A learned row's ``IQM [low, high]`` (``learned_statistics``), another row's mean."""
    value = shown_value(row, metric)
    if not is_learned(row) or not math.isfinite(value):
        return _cell(value, digits)
    return f"{value:.{digits}f} [{row[f'{metric}_low']:.{digits}f}, {row[f'{metric}_high']:.{digits}f}]"


def best_law(rows: Sequence[dict[str, Any]], metric: str = "rms_position_error") -> dict[str, Any] | None:
    """The ranked-best row of a scenario that is not learned (neither PPO nor a ``LEARNED_ROWS`` row) and not
    flagged wrong way (``baselines.direction``): the lowest mean ``metric``; None if there is none."""
    ranked = [r for r in rows if r["controller"] != "ppo" and not is_learned(r) and r["controller"] not in LEARNED_ROWS
              and not r.get("wrong_way", False) and math.isfinite(r.get(metric, math.nan))]  # fmt: skip
    return min(ranked, key=lambda r: r[metric], default=None)


def improvements(rows: Sequence[dict[str, Any]], metric: str = "rms_position_error") -> list[dict[str, Any]]:
    """Per robot, scenario and learned row: P(learned row better than the scenario's ``best_law``) on ``metric``.

    The tasks are the scenario's seeded episodes: on episode j, each of the S seeds' scores against the law's
    score of the same episode (the Mann–Whitney probability, a tie counting ½), averaged over the episodes
    (``baselines.stats.improvement_interval``: its 95 % interval resamples the seeds within each episode, the
    law's one score per episode being deterministic)."""
    from baselines import stats

    out = []
    keys = list(dict.fromkeys((r["robot"], r["scenario"]) for r in rows))
    for robot, scenario in keys:
        mine = [r for r in rows if (r["robot"], r["scenario"]) == (robot, scenario)]
        law = best_law(mine, metric)
        for row in (r for r in mine if is_learned(r)):
            if law is None:
                continue
            count = len(law["per_episode"])
            values = np.array([m[metric] for m in row["per_episode"]], dtype=np.float64).reshape(-1, count)
            own = np.array([m[metric] for m in law["per_episode"]], dtype=np.float64)
            if not (np.all(np.isfinite(values)) and np.all(np.isfinite(own))):
                continue
            tasks = range(count)
            estimate = stats.improvement_interval({j: values[:, j] for j in tasks}, {j: own[j : j + 1] for j in tasks})
            out.append({"robot": robot, "scenario": scenario, "controller": row["controller"], "metric": metric,
                        "best_law": law["controller"], "best_law_value": float(law[metric]),
                        "probability": estimate.value, "low": estimate.low, "high": estimate.high,
                        "seeds": len(values), "episodes": count})  # fmt: skip
    return out


def render_improvements(found: Sequence[dict[str, Any]], robot: str) -> list[str]:
    """The markdown lines of ``robot``'s probability-of-improvement table (``improvements``); [] if it has none."""
    mine = [item for item in found if item["robot"] == robot]
    if not mine:
        return []
    learned = ordered_labels([item["controller"] for item in mine])
    scenarios = list(dict.fromkeys(item["scenario"] for item in mine))
    index = {(item["scenario"], item["controller"]): item for item in mine}
    table = []
    for scenario in scenarios:
        some = next(item for item in mine if item["scenario"] == scenario)
        cells = [scenario, f"{some['best_law']} {some['best_law_value']:.4f}"]
        for label in learned:
            item = index.get((scenario, label))
            cells.append("—" if item is None else f"{item['probability']:.2f} [{item['low']:.2f}, {item['high']:.2f}]")
        table.append(cells)
    seeds = ", ".join(
        f"{label} {next(i['seeds'] for i in mine if i['controller'] == label)} seeds" for label in learned
    )
    lines = [f"**{robot}**, probability of improvement over the best law of each scenario ({seeds}; RMS position "
             "error of O_m)", ""]  # fmt: skip
    lines += markdown_table(["scenario", "best law [m]", *(f"P({label} better)" for label in learned)], table)
    lines += ["", "P(X better) = P(X's error < the law's) + ½ P(equal) over every (seed, episode), each scenario's "
              "seeded episodes the strata; [95 % stratified bootstrap interval over seeds]; 0.5 is a tie, 0 means "
              "no seed beats the law on any episode. The best law: the lowest mean among the laws (tuned rows and "
              "MPC included, PPO and † rows not).", ""]  # fmt: skip
    return lines


LEARNED_NOTE = (
    "Laws and PPO: the mean over the scenario's episodes (a deterministic scenario has one episode, so a law's "
    "value there is that episode's, with no interval). Rows over training seeds ({learned}): the interquartile "
    "mean (IQM) over seeds × episodes, [its 95 % stratified bootstrap interval], the episodes the strata (the "
    "seeds are resampled within each episode): the interval says how much another set of training seeds could "
    "move the IQM (docs/benchmark.md, 'Statistics')."
)


def render_leaderboard(rows: Sequence[dict[str, Any]], found: Sequence[dict[str, Any]] | None = None) -> str:
    """Markdown tables: controllers × scenarios, per robot and leaderboard metric; best in bold.

    A wrong-way row (``baselines.direction``: against the reference, or facing backwards) has
    its cells marked ``†``, explained under the table, and is never the bold best. A row that
    does not drive the table's robot (``why_not_row``) says why in its first cell. A learned row
    over several seeds shows its IQM and interval (``statistic_cell``) and is ranked by its IQM;
    after each robot's position table, the probability of improvement of its learned rows over
    the best law of each scenario (``improvements``, computed here when ``found`` is None).
    """
    from baselines.direction import WRONG_WAY_MARK, WRONG_WAY_NOTE

    lines: list[str] = []
    robots = list(dict.fromkeys(row["robot"] for row in rows))
    scenarios = list(dict.fromkeys(row["scenario"] for row in rows))
    controllers = ordered_labels([row["controller"] for row in rows])
    index = {(r["robot"], r["scenario"], r["controller"]): r for r in rows}
    learned = [c for c in controllers if any(is_learned(r) for r in rows if r["controller"] == c)]
    if found is None:
        found = improvements(rows) if learned else []
    for metric, label, digits in LEADERBOARD_METRICS:
        for robot in robots:
            mine = [r for r in rows if r["robot"] == robot]
            kind = "mean over episodes" if not any(is_learned(r) for r in mine) else \
                "mean over episodes; rows over training seeds: IQM [95 % interval]"  # fmt: skip
            lines += [f"**{robot}**, {label} ({kind}; lower is better)", ""]
            best = {}
            for s in scenarios:
                ranked = [index[(robot, s, c)] for c in controllers if (robot, s, c) in index]
                values = [shown_value(r, metric) for r in ranked if not r.get("wrong_way", False)]
                finite = [v for v in values if math.isfinite(v)]
                best[s] = min(finite) if finite else None
            table, flagged = [], False
            for c in controllers:
                if not any((robot, s, c) in index for s in scenarios):
                    reason = why_not_row(robot, c)  # a row the law does not drive: its reason, once
                    if reason is not None:
                        table.append([c, f"not run: {reason}", *[""] * (len(scenarios) - 1)])
                    continue
                cells = [c]
                for s in scenarios:
                    found_row = index.get((robot, s, c), {})
                    value = shown_value(found_row, metric) if found_row else math.nan
                    text = statistic_cell(found_row, metric, digits) if found_row else _cell(math.nan, digits)
                    if found_row.get("wrong_way", False):
                        cells.append(f"{text} {WRONG_WAY_MARK}")
                        flagged = True
                    else:
                        cells.append(f"**{text}**" if best[s] is not None and value == best[s] else text)
                table.append(cells)
            lines += markdown_table(["controller", *scenarios], table)
            lines += ["", WRONG_WAY_NOTE, ""] if flagged else [""]
            if any(is_learned(r) for r in mine):
                mine_learned = [c for c in learned if any(r["controller"] == c and is_learned(r) for r in mine)]
                seeds = ", ".join(f"{c}: {next(r['seeds'] for r in mine if r['controller'] == c)} seeds"
                                  for c in mine_learned)  # fmt: skip
                lines += [LEARNED_NOTE.format(learned=seeds), ""]
            if metric == "rms_position_error":
                lines += render_improvements(found, robot)
    return "\n".join(lines)


def write_outputs(result: dict[str, Any], out: Path, figures: bool = True, jobs: int = 1) -> list[Path]:
    """Write the leaderboard, the CSV and JSON of metrics (strict JSON: inf as "inf"), and the figures."""
    from baselines.evaluate import write_json

    out.mkdir(parents=True, exist_ok=True)
    rows = result["rows"]
    header = (
        f"# Benchmark (suite {result['suite']}, seed {result['seed']}, {result['episodes']} episodes per "
        "stochastic scenario)\n\nMade by `mobile-envs benchmark`; see `baselines/scenarios.py` for the suite.\n\n"
    )
    if result.get("interrupted"):
        done = f"{result['finished']} of {result['tasks']} runs finished"
        header += f"**Interrupted** (Ctrl-C): {done}, their rows only.\n\n"
    paths = [out / "leaderboard.md", out / "metrics.csv", out / "metrics.json"]
    if "improvement" not in result:  # computed once, for the table, the JSON and the printed leaderboard
        result["improvement"] = improvements(rows) if any(is_learned(row) for row in rows) else []
    paths[0].write_text(header + render_leaderboard(rows, result["improvement"]))
    listed = ("per_episode", *LIST_FIELDS)  # the JSON's only (the CSV keeps one value per cell)
    keys = [k for k in rows[0] if k not in listed]
    extra = sorted({k for row in rows for k in row} - set(keys) - set(listed))
    with paths[1].open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=keys + extra, restval="")
        writer.writeheader()
        for row in rows:
            writer.writerow({k: v for k, v in row.items() if k not in listed})
    bookkeeping = () if result.get("interrupted") else ("interrupted", "tasks", "finished")
    write_json(paths[2], {k: v for k, v in result.items() if k != "figures" and k not in bookkeeping})
    if figures:
        paths += write_figures(result, out / "figures", jobs)
    return paths


LIST_FIELDS = ("training_seeds", "per_seed")
"""Fields of a learned row that hold lists or mappings (``learned_statistics``): in metrics.json only."""


def figure_slug(label: str) -> str:
    """A row label as a file-name part: ``lyapunov (tuned)`` -> ``lyapunov_tuned``."""
    return label.removesuffix(TUNED_SUFFIX) + ("_tuned" if label.endswith(TUNED_SUFFIX) else "")


def write_figures(result: dict[str, Any], folder: Path, jobs: int = 1) -> list[Path]:
    """The trajectory and error figures per robot and controller, and the RMS bar chart; the (robot,
    controller) pairs drawn in ``jobs`` worker processes (``baselines.distributed``: a third of a second each,
    a hundred of them on the full suite)."""
    from baselines.distributed import CellFailure, executor, gather
    from baselines.figures import plot_rms_bars

    episodes = result["figures"]
    pairs = []
    for robot, controller in dict.fromkeys((r, c) for r, c, _ in episodes):
        cases = {label: episodes[(robot, controller, name)] for label, name in FIGURE_CASES.items()
                 if (robot, controller, name) in episodes}  # fmt: skip
        pairs.append((robot, controller, cases, folder))
    drawn: dict[int, list[Path]] = {}
    with executor(max(1, min(jobs, len(pairs))), None) as pool:
        futures = {pool.submit(_draw_pair, pair): i for i, pair in enumerate(pairs)}
        for i, outcome in gather(futures):
            if isinstance(outcome, CellFailure):
                raise RuntimeError(f"the figures of {pairs[i][0]} / {pairs[i][1]} failed: {outcome.error}")
            drawn[i] = outcome
    paths = [path for i in range(len(pairs)) for path in drawn[i]]
    paths.append(plot_rms_bars(result["rows"], folder / "rms_bars.png"))
    if any(is_learned(row) for row in result["rows"]):
        from baselines.figures import plot_performance_profiles

        paths.append(plot_performance_profiles(profile_scores(result["rows"]), folder / "performance_profile.png"))
    return paths


def profile_scores(rows: Sequence[dict[str, Any]], metric: str = "rms_position_error") -> dict[str, dict[str, Any]]:
    """{robot: {row label: array}}: the per-run ``metric`` of the rows the performance profiles draw, for the robots
    with a learned row: every learned row (PPO and those over seeds: all seeds × scenarios × episodes) and the
    ``PROFILE_LAWS`` best laws (all their scenarios × episodes): those that are the ``best_law`` of the most
    scenarios, then by their mean error over all runs; a row flagged wrong way in a scenario is no candidate."""
    out: dict[str, dict[str, Any]] = {}
    for robot in dict.fromkeys(row["robot"] for row in rows):
        mine = [row for row in rows if row["robot"] == robot]
        if not any(is_learned(row) for row in mine):
            continue
        scenarios = list(dict.fromkeys(row["scenario"] for row in mine))
        winners = [best_law([r for r in mine if r["scenario"] == s], metric) for s in scenarios]
        wins = [w["controller"] for w in winners if w is not None]
        candidates = {r["controller"] for r in mine if r["controller"] != "ppo" and not is_learned(r)
                      and r["controller"] not in LEARNED_ROWS and not r.get("wrong_way", False)}  # fmt: skip
        mean = {c: np.mean([m[metric] for r in mine if r["controller"] == c for m in r["per_episode"]])
                for c in candidates}  # fmt: skip
        laws = sorted(candidates, key=lambda c: (-wins.count(c), mean[c], c))[:PROFILE_LAWS]
        labels = ordered_labels([r["controller"] for r in mine if r["controller"] == "ppo" or is_learned(r)])
        labels = laws + labels
        out[robot] = {label: np.array([m[metric] for r in mine if r["controller"] == label
                                       for m in r["per_episode"]], dtype=np.float64) for label in labels}  # fmt: skip
    return out


PROFILE_LAWS = 3
"""The performance profiles draw this many laws per robot (``profile_scores``)."""


def _draw_pair(pair: tuple[str, str, dict[str, Any], Path]) -> list[Path]:
    """One robot and controller's figures: the nominal seed-circle trajectory and the errors at ±10 %."""
    from baselines.figures import plot_errors, plot_trajectory

    robot, controller, cases, folder = pair
    paths = []
    nominal = cases.get("nominal")
    if nominal is not None:
        title = f"{robot}, {controller}: seed circle, nominal"
        paths.append(plot_trajectory(nominal, title, folder / f"{robot}_{figure_slug(controller)}_trajectory.png"))
    if cases:
        title = f"{robot}, {controller}: seed circle errors"
        paths.append(plot_errors(cases, title, folder / f"{robot}_{figure_slug(controller)}_errors.png"))
    return paths
