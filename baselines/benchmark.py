"""``mobile-envs benchmark``: every controller on both robots over the suite; tables and figures.

For each robot and scenario (``baselines.scenarios``) one native vector env runs every
controller's episodes side by side (controller c drives sub-envs c K … c K + K − 1, and every
controller meets the same K seeds), and all are scored by the shared evaluation code
(``mobile_envs.rollout`` and ``mobile_envs.metrics``), PPO included. Written
to ``--out`` (default ``benchmark_results/``):

- ``leaderboard.md``: RMS position error of O_m [m] (mean over episodes) per controller and
  scenario, one table per robot, the best of each column in bold; then the same for the
  RMS heading error [rad];
- ``metrics.csv`` and ``metrics.json``: every metric of every (robot, scenario, controller),
  mean over episodes (the JSON also holds each episode's metrics);
- ``figures/``: for each robot and controller, the seed-circle trajectory (reference, O_m and
  P') and the x, y, θ errors over time at nominal, +10 % and −10 % model error; and
  ``rms_bars.png``, the RMS error per controller and scenario.

Every run with the same arguments gives the same files (all seeds are fixed; the table
carries no timestamps).
"""

from __future__ import annotations

import argparse
import csv
import functools
import math
import os
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from baselines.cli import add_robots_argument
from baselines.markdown import markdown_table
from baselines.scenarios import QUICK_SUITE, ROBOT_ENV_IDS, SEED, SUITE, SUITE_VERSION, Scenario

CONTROLLERS = ("static", "dynamic", "hybrid", "lyapunov", "ppo")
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
        help=f"episodes of each stochastic scenario (default {DEFAULT_EPISODES}, {QUICK_EPISODES} with --quick)",
    )
    parser.add_argument(
        "--quick", action="store_true", help="a short suite (seed circle ±10 %%, random; 10 s episodes) for smoke tests"
    )
    parser.add_argument(
        "--controllers",
        nargs="+",
        default=list(CONTROLLERS),
        choices=CONTROLLERS,
        metavar="NAME",
        help=f"controllers to run (default: all of {', '.join(CONTROLLERS)})",
    )
    add_robots_argument(parser, "to run")
    parser.add_argument(
        "--jobs",
        type=int,
        default=min(2, os.cpu_count() or 1),
        help="worker processes; the (robot, scenario) runs are shared among them (default: %(default)s)",
    )
    parser.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar (or progress lines)")


def run(args: argparse.Namespace) -> int:
    """Run the suite, write the outputs, print the leaderboard; ValueError for a count < 1."""
    episodes = args.episodes if args.episodes is not None else (QUICK_EPISODES if args.quick else DEFAULT_EPISODES)
    for name, value in (("--episodes", episodes), ("--jobs", args.jobs)):
        if value < 1:
            raise ValueError(f"{name} must be an integer >= 1, got {value}")
    start = time.perf_counter()
    result = run_benchmark(
        episodes=episodes,
        suite=QUICK_SUITE if args.quick else SUITE,
        controllers=args.controllers,
        robots=args.robots,
        progress=not args.no_progress,
        episode_seconds=QUICK_SECONDS if args.quick else None,
        jobs=args.jobs,
    )
    paths = write_outputs(result, Path(args.out), figures=not args.no_figures)
    print(render_leaderboard(result["rows"]))
    print(f"wrote {len(paths)} files to {args.out}/ in {time.perf_counter() - start:.1f} s")
    return 0


class Progress:
    """One progress report for the whole run, drawn by the main process only.

    On a terminal (the stream is a TTY and tqdm is installed): one tqdm bar of finished
    (robot, scenario) runs. Otherwise (a log file, a pipe): one line per finished run, so
    the workers never interleave partial bars. ``enabled=False``: silent.
    """

    def __init__(self, total: int, enabled: bool, stream: Any = None) -> None:
        self.total, self.done, self.enabled = total, 0, enabled
        self.stream = sys.stderr if stream is None else stream
        self.start = time.perf_counter()
        self.bar = None
        if enabled and getattr(self.stream, "isatty", lambda: False)():
            try:
                from tqdm import tqdm
            except ImportError:
                pass
            else:
                self.bar = tqdm(total=total, unit="run", desc="benchmark", file=self.stream)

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
        line = f"benchmark: {self.done}/{self.total} {robot} {scenario} done ({elapsed:.1f} s)"
        print(line, file=self.stream, flush=True)

    def close(self) -> None:
        """Close the bar (if any)."""
        if self.bar is not None:
            self.bar.close()


class ControllerMix:
    """Several policies, each driving its own block of ``block`` consecutive sub-envs.

    ``predict`` splits the batch by block and calls each policy on its rows;
    ``controlled_point`` gives each block its own policy's point (O_m for policies that
    control O_m itself), so the rollout records P' for the static law's rows only.
    """

    def __init__(self, policies: Sequence[Any], block: int) -> None:
        self.policies, self.block = list(policies), block

    def predict(
        self, observation: Any, state: Any = None, episode_start: Any = None, deterministic: bool = True
    ) -> tuple[Any, None]:
        import numpy as np

        parts = []
        for i, policy in enumerate(self.policies):
            rows = slice(i * self.block, (i + 1) * self.block)
            start = None if episode_start is None else episode_start[rows]
            action, _ = policy.predict(observation[rows], episode_start=start, deterministic=deterministic)
            parts.append(np.asarray(action, dtype=np.float64).reshape(self.block, -1))
        return np.concatenate(parts), None

    def controlled_point(self, pose: Any, steering_angle: Any) -> Any:
        """P' per block; ``pose`` rows are time-major, so row j belongs to sub-env j mod N."""
        import numpy as np

        owner = (np.arange(len(pose)) % (self.block * len(self.policies))) // self.block
        point = np.array(pose[:, :2], dtype=np.float64)
        for i, policy in enumerate(self.policies):
            mask = owner == i
            if hasattr(policy, "controlled_point") and mask.any():
                steering = None if steering_angle is None else steering_angle[mask]
                point[mask] = policy.controlled_point(pose[mask], steering)
        return point


def run_benchmark(
    episodes: int = DEFAULT_EPISODES,
    suite: Sequence[Scenario] = SUITE,
    controllers: Sequence[str] = CONTROLLERS,
    robots: Sequence[str] = tuple(ROBOT_ENV_IDS),
    progress: bool = False,
    episode_seconds: float | None = None,
    jobs: int = 1,
) -> dict[str, Any]:
    """Run every (robot, scenario, controller); returns rows of mean metrics and the figure episodes.

    Each (robot, scenario) is one task; with ``jobs`` > 1 the tasks run in that many worker
    processes. Every task is seeded and independent and the results are put back in suite
    order, so the result is the same for any ``jobs``.
    """
    tasks = [(robot, episodes, item, tuple(controllers), episode_seconds) for robot in robots for item in suite]
    report = Progress(len(tasks), progress)
    parts: list[Any] = [None] * len(tasks)
    try:
        if jobs > 1 and len(tasks) > 1:
            import multiprocessing
            from concurrent.futures import ProcessPoolExecutor, as_completed

            # "spawn", not fork: a forked worker of a process whose torch thread pool is running
            # (a caller that loaded an agent, e.g. a test session) can hang on a lock it inherited.
            context = multiprocessing.get_context("spawn")
            with ProcessPoolExecutor(max_workers=min(jobs, len(tasks)), mp_context=context) as pool:
                futures = {pool.submit(_run_scenario, task): i for i, task in enumerate(tasks)}
                for future in as_completed(futures):
                    i = futures[future]
                    parts[i] = future.result()
                    report.finished(tasks[i][0], tasks[i][2].name)
        else:
            for i, task in enumerate(tasks):
                parts[i] = _run_scenario(task)
                report.finished(task[0], task[2].name)
    finally:
        report.close()
    rows = [row for part_rows, _ in parts for row in part_rows]
    figure_episodes = {key: value for _, part_figures in parts for key, value in part_figures.items()}
    suite_name = SUITE_VERSION if episode_seconds is None else f"{SUITE_VERSION} ({episode_seconds:g} s episodes)"
    return {"suite": suite_name, "seed": SEED, "episodes": episodes, "rows": rows, "figures": figure_episodes}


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


def _run_scenario(task: tuple[Any, ...]) -> tuple[list[dict[str, Any]], dict[tuple[str, str, str], Any]]:
    """One robot's scenario: rows of mean metrics and the episodes the figures need."""
    robot, episodes, item, controllers, episode_seconds = task
    import gymnasium as gym
    import numpy as np

    import mobile_envs  # noqa: F401  (registers the envs)
    from baselines.evaluate import make_policy
    from mobile_envs.metrics import episode_metrics
    from mobile_envs.rollout import rollout

    rows: list[dict[str, Any]] = []
    figure_episodes: dict[tuple[str, str, str], Any] = {}
    count = item.episodes(episodes)
    env_kwargs = item.kwargs_for(robot, episode_seconds)
    if "ppo" in controllers:  # the observation the shipped agent was trained on (the laws read entries by name)
        from baselines.ppo_agent import observation_kwargs

        env_kwargs.update(observation_kwargs(None, robot))
    env = gym.make_vec(
        ROBOT_ENV_IDS[robot],
        num_envs=count * len(controllers),
        vectorization_mode="vector_entry_point",
        **env_kwargs,
    )
    # Analytic laws are built per env (they read its nominal parameters).
    policies = [_shipped_ppo(robot) if name == "ppo" else make_policy(name, env) for name in controllers]
    mix = ControllerMix(policies, count)
    seeds = [SEED + j for _ in controllers for j in range(count)]
    recorded = rollout(env, mix, seed=seeds)
    for i, controller in enumerate(controllers):
        mine = recorded[i * count : (i + 1) * count]
        if not hasattr(mix.policies[i], "controlled_point"):
            for episode in mine:  # the mix gave this block O_m itself: no controlled point of its own
                episode.controlled_point_error = None
        per_episode = [episode_metrics(episode) for episode in mine]
        mean = {key: float(np.mean([m[key] for m in per_episode])) for key in per_episode[0]}
        row = {"robot": robot, "scenario": item.name, "controller": controller, "episodes": count}
        rows.append({**row, **mean, "per_episode": per_episode})
        if item.name in FIGURE_CASES.values():
            figure_episodes[(robot, controller, item.name)] = mine[0]
    env.close()
    return rows, figure_episodes


def _cell(value: float, digits: int) -> str:
    return "—" if value is None or not math.isfinite(value) else f"{value:.{digits}f}"


def render_leaderboard(rows: Sequence[dict[str, Any]]) -> str:
    """Markdown tables: controllers × scenarios, per robot and leaderboard metric; best in bold."""
    lines: list[str] = []
    robots = list(dict.fromkeys(row["robot"] for row in rows))
    scenarios = list(dict.fromkeys(row["scenario"] for row in rows))
    controllers = list(dict.fromkeys(row["controller"] for row in rows))
    index = {(r["robot"], r["scenario"], r["controller"]): r for r in rows}
    for metric, label, digits in LEADERBOARD_METRICS:
        for robot in robots:
            lines += [f"**{robot}**, {label} (mean over episodes; lower is better)", ""]
            best = {}
            for s in scenarios:
                values = [index[(robot, s, c)].get(metric, math.nan) for c in controllers if (robot, s, c) in index]
                finite = [v for v in values if math.isfinite(v)]
                best[s] = min(finite) if finite else None
            table = []
            for c in controllers:
                cells = [c]
                for s in scenarios:
                    value = index.get((robot, s, c), {}).get(metric, math.nan)
                    text = _cell(value, digits)
                    cells.append(f"**{text}**" if best[s] is not None and value == best[s] else text)
                table.append(cells)
            lines += markdown_table(["controller", *scenarios], table)
            lines.append("")
    return "\n".join(lines)


def write_outputs(result: dict[str, Any], out: Path, figures: bool = True) -> list[Path]:
    """Write the leaderboard, the CSV and JSON of metrics (strict JSON: inf as "inf"), and the figures."""
    from baselines.evaluate import write_json

    out.mkdir(parents=True, exist_ok=True)
    rows = result["rows"]
    header = (
        f"# Benchmark (suite {result['suite']}, seed {result['seed']}, {result['episodes']} episodes per "
        "stochastic scenario)\n\nMade by `mobile-envs benchmark`; see `baselines/scenarios.py` for the suite.\n\n"
    )
    paths = [out / "leaderboard.md", out / "metrics.csv", out / "metrics.json"]
    paths[0].write_text(header + render_leaderboard(rows))
    keys = [k for k in rows[0] if k != "per_episode"]
    extra = sorted({k for row in rows for k in row} - set(keys) - {"per_episode"})
    with paths[1].open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=keys + extra, restval="")
        writer.writeheader()
        for row in rows:
            writer.writerow({k: v for k, v in row.items() if k != "per_episode"})
    write_json(paths[2], {k: v for k, v in result.items() if k != "figures"})
    if figures:
        paths += write_figures(result, out / "figures")
    return paths


def write_figures(result: dict[str, Any], folder: Path) -> list[Path]:
    """The trajectory and error figures per robot and controller, and the RMS bar chart."""
    from baselines.figures import plot_errors, plot_rms_bars, plot_trajectory

    paths = []
    episodes = result["figures"]
    for robot, controller in dict.fromkeys((r, c) for r, c, _ in episodes):
        nominal = episodes.get((robot, controller, FIGURE_CASES["nominal"]))
        if nominal is not None:
            paths.append(
                plot_trajectory(
                    nominal,
                    f"{robot}, {controller}: seed circle, nominal",
                    folder / f"{robot}_{controller}_trajectory.png",
                )
            )
        cases = {
            label: episodes[(robot, controller, name)]
            for label, name in FIGURE_CASES.items()
            if (robot, controller, name) in episodes
        }
        if cases:
            paths.append(
                plot_errors(
                    cases, f"{robot}, {controller}: seed circle errors", folder / f"{robot}_{controller}_errors.png"
                )
            )
    paths.append(plot_rms_bars(result["rows"], folder / "rms_bars.png"))
    return paths
