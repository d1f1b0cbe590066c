"""``mobile-envs robustness``: every controller's degradation as the true plant departs from the nominal robot.

For each robot, one axis of the true plant (``mobile_envs.plant``) is swept at a time while the
others stay nominal (``AXES``):

==================  ===============================================  ==========================
axis (env keyword)  values                                           unit
==================  ===============================================  ==========================
plant_scale         δ = −30, −20, −10, −5, 0, 5, 10, 20, 30          % of every robot length
motor_time_constant τ = 0, 0.02, 0.05, 0.1, 0.2                      s (first-order motor lag)
action_delay        k = 0, 1, 2, 4                                   control periods (10 ms)
wheel_slip          s = 0, 2, 5, 10                                  % of the rim speed lost
==================  ===============================================  ==========================

Every point runs ``EPISODES`` (16) seeded episodes of the benchmark's ``random`` scenario
(``baselines.scenarios``: random circles and smooth curves, random start errors of up to
0.2 m and 0.3 rad, 20 s at dt = 0.01 s). Episode j is seeded ``SEED + j`` at every point, so
all points and controllers meet the same references and starts (common random numbers: a
curve's changes come from the plant, not from other draws). The controllers' nominal model
stays the default robot's, and the controller list is the benchmark's
(``baselines.benchmark.CONTROLLERS``), PPO included, except MPC by default
and the rows over training seeds (``DEFAULT_CONTROLLERS``): MPC's solves (about 0.7 ms every five periods, one
row at a time) would take the sweep to about four minutes on a 2-core machine, and a row over S training seeds
(``ppo-jax``, ``sac-jax``) runs S times a law's episodes (the sweep: 92.9 s without them, 167.4 s with ``ppo-jax``'s
5–8 seeds per robot, measured on 2026-12-18, night); ``--controllers mpc …`` or ``--controllers … ppo-jax`` adds them
(docs/robustness was made with ``ppo-jax``).
``--gains both`` (or ``tuned``) adds the analytic laws with the tuned gains of
``agents/tuned_gains.yml`` as rows ``NAME (tuned)`` (the benchmark's labels; dashed in the
figures, in their law's colour); the default is the report's gains, which keeps the full sweep
within two minutes.
The robots are the benchmark's five types (``baselines.robots.BENCHMARK_ROBOTS``), and a
controller runs on the robots it drives (``baselines.benchmark.controllers_for``: Stanley on the
tricycle only, the analytic laws where ``agents.controllers_for`` names them, PPO on all five).
On a robot where PPO is the only controller there is nothing to compare it with, so the target
check has no row for it. The rows over training seeds (``ppo-jax``, ``sac-jax``, on the robots with
shipped seeds: ``baselines.robots.drives``) run every seed on every point's episodes; their mean,
CVaR and failure rate are over seeds × episodes, and their table has one more column, the IQM
over seeds × episodes with its 95 % stratified bootstrap interval (the episodes the strata:
``baselines.benchmark.learned_statistics``); the target check compares PPO with the laws only.

Per (robot, axis, point, controller), from the episodes' ``mobile_envs.metrics``:

- ``rms_position_error``: mean over episodes of the time-RMS ‖h^d − O_m‖ [m];
- ``cvar_rms_position_error``: the mean of the worst half of those RMS values (CVaR at
  α = 0.5, as safe-control-gym reports it) [m];
- ``failure_rate``: the fraction of episodes terminated by the 2 m position-error limit (their
  RMS runs to the termination, so it is counted in both means);
- ``rms_heading_error``: mean time-RMS of e_θ [rad];
- ``wrong_way_rate`` and the flag ``wrong_way`` (``baselines.direction``): the fraction of the
  episodes driven against the reference or facing backwards; a flagged row is marked ``†``
  and is never the bold best of its point, nor the best other controller of the target check.

Ctrl-C stops the sweep within seconds, writes the finished blocks' tables (no figures) and
exits with status 130.

How it runs: each (robot, axis, point) is a benchmark scenario, run by the benchmark's own
machinery (``baselines.benchmark.run_benchmark``): a robot's points differ only in plant values,
so they run as rows of a few native vector envs (``baselines.benchmark.scenario_groups``: up to
``MAX_ROWS`` sub-envs each, every plant effect on, each row its own values; the zero point shared
by the four axes runs once), each controller on its own block of sub-envs, one law call per
step for all its points, the groups shared among ``--jobs`` processes. A row
depends only on its (robot, axis, point, controller) and the seeds: sub-env i of a vector env
is the single env seeded s + i, and a controller's block reads only its own rows. So the sweep
is a list of independent blocks (``blocks``) that a distributed runner may run one by one or
in any grouping (``run_blocks``) with the same results.

Written to ``--out`` (default ``robustness_results/``): ``robustness.md`` (one table per robot
and axis, the target check), ``metrics.csv``, ``metrics.json`` (with every episode's values)
and ``figures/<robot>_<axis>.png`` (the degradation curves).
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from baselines.benchmark import (
    CONTROLLERS,
    GAINS,
    available_controllers,
    check_drives,
    controller_labels,
    controllers_for,
    ordered_labels,
    why_not_row,
)
from baselines.cli import (
    INTERRUPTED_STATUS,
    MAX_BENCHMARK_EPISODES,
    MAX_JOBS,
    add_robots_argument,
    check_counts,
    check_output_folder,
)
from baselines.markdown import markdown_table
from baselines.robots import BENCHMARK_ROBOTS, LEARNED_ROWS
from baselines.scenarios import SEED, Scenario, scenario

DEFAULT_CONTROLLERS = tuple(name for name in CONTROLLERS if name != "mpc" and name not in LEARNED_ROWS)  # their cost
"""The sweep's controllers unless ``--controllers`` names others: the benchmark's but MPC and the rows over training
seeds (module docstring)."""

EPISODES = 16
QUICK_EPISODES = 2
QUICK_SECONDS = 5.0  # [s] episode length of --quick
CVAR_ALPHA = 0.5  # the worst half
BASE_SCENARIO = "random"  # the benchmark scenario every point departs from
EPISODE_KEYS = ("rms_position_error", "rms_heading_error", "terminated", "reverse_fraction", "wrong_way")
# The target of issue 10: PPO's CVaR at most the best analytic law's where the plant is close to nominal.
TARGET_REGION = {"plant_scale": 0.1, "motor_time_constant": 0.05, "action_delay": 1}


@dataclass(frozen=True)
class Axis:
    """One swept plant keyword: its values, and how they are shown (value × ``factor`` in ``unit``)."""

    keyword: str
    values: tuple[float, ...]
    quick_values: tuple[float, ...]
    label: str
    unit: str
    factor: float = 1.0

    def shown(self, value: float) -> str:
        """The value as the tables write it, e.g. "−10 %" or "0.05 s"."""
        return f"{value * self.factor:g} {self.unit}".replace("-", "−")

    def kwargs(self, value: float) -> dict[str, Any]:
        """The env keyword for ``value`` (the delay as an int, as the env requires)."""
        return {self.keyword: int(value) if self.keyword == "action_delay" else float(value)}


AXES: dict[str, Axis] = {
    axis.keyword: axis
    for axis in (
        Axis(
            "plant_scale", (-0.3, -0.2, -0.1, -0.05, 0.0, 0.05, 0.1, 0.2, 0.3), (-0.1, 0.0, 0.1), "plant size δ", "%",
            100.0,
        ),
        Axis("motor_time_constant", (0.0, 0.02, 0.05, 0.1, 0.2), (0.0, 0.05), "motor time constant τ", "s"),
        Axis("action_delay", (0, 1, 2, 4), (0, 1), "action delay k", "periods"),
        Axis("wheel_slip", (0.0, 0.02, 0.05, 0.1), (0.0, 0.05), "wheel slip s", "%", 100.0),
    )
}


@dataclass(frozen=True)
class Block:
    """The unit of work: one controller's episodes at one point of one axis, for one robot."""

    robot: str
    axis: str
    value: float
    controller: str

    @property
    def point(self) -> str:
        """The point's scenario name, e.g. ``plant_scale=-0.1``."""
        return f"{self.axis}={self.value:g}"


def point_scenario(axis: str, value: float) -> Scenario:
    """The benchmark scenario of one point: ``BASE_SCENARIO`` with the axis keyword set to ``value``."""
    base = scenario(BASE_SCENARIO)
    return Scenario(f"{axis}={value:g}", {**base.env_kwargs, **AXES[axis].kwargs(value)}, stochastic=True)


def blocks(
    robots: Sequence[str] = BENCHMARK_ROBOTS,
    axes: Sequence[str] = tuple(AXES),
    controllers: Sequence[str] = DEFAULT_CONTROLLERS,
    quick: bool = False,
) -> list[Block]:
    """Every block of the sweep, robot-major, then axis, point and controller (those that drive the robot)."""
    return [
        Block(robot, axis, value, controller)
        for robot in robots
        for axis in axes
        for value in (AXES[axis].quick_values if quick else AXES[axis].values)
        for controller in controllers_for(robot, controllers)
    ]


def cvar(values: Sequence[float], alpha: float = CVAR_ALPHA) -> float:
    """The mean of the worst (largest) ⌈α n⌉ of ``values``: CVaR at level α of a cost."""
    if not 0.0 < alpha <= 1.0:
        raise ValueError(f"alpha must be in (0, 1], got {alpha!r}")
    ordered = np.sort(np.asarray(values, dtype=np.float64))[::-1]
    if ordered.size == 0:
        raise ValueError("cvar needs at least one value")
    return float(np.mean(ordered[: math.ceil(alpha * ordered.size)]))


def point_row(block: Block, per_episode: Sequence[dict[str, float]], found: dict[str, Any] | None = None
              ) -> dict[str, Any]:  # fmt: skip
    """The reported statistics of one block from its episodes' metrics (module docstring); a row over training
    seeds (``found``, the benchmark's row, carries ``baselines.benchmark.learned_statistics``) keeps its IQM and
    interval of the RMS position error over seeds × episodes, its seeds and each seed's mean."""
    from baselines.direction import row_flags

    rms = [m["rms_position_error"] for m in per_episode]
    learned = {}
    if found is not None and "training_seeds" in found:
        learned = {key: found[key] for key in LEARNED_KEYS}
        learned["per_seed"] = {"rms_position_error": found["per_seed"]["rms_position_error"]}
    keys = EPISODE_KEYS + (("training_seed",) if learned else ())
    return {
        "robot": block.robot,
        "axis": block.axis,
        "value": block.value,
        "controller": block.controller,
        "episodes": len(per_episode),
        "rms_position_error": float(np.mean(rms)),
        "cvar_rms_position_error": cvar(rms),
        "failure_rate": float(np.mean([m["terminated"] for m in per_episode])),
        "rms_heading_error": float(np.mean([m["rms_heading_error"] for m in per_episode])),
        **row_flags(per_episode),
        **learned,
        "per_episode": [{key: m[key] for key in keys} for m in per_episode],
    }


LEARNED_KEYS = ("seeds", "training_seeds", *(f"rms_position_error_{k}" for k in ("iqm", "low", "high")))
"""What a point's row over training seeds keeps of ``baselines.benchmark.learned_statistics`` (with ``per_seed``)."""


class SweepInterrupted(KeyboardInterrupt):
    """Ctrl-C during ``run_blocks``: ``rows`` holds the rows of the blocks that had finished."""

    def __init__(self, rows: list[dict[str, Any]]) -> None:
        super().__init__(f"{len(rows)} rows finished")
        self.rows = rows


def run_blocks(
    work: Sequence[Block],
    episodes: int = EPISODES,
    episode_seconds: float | None = None,
    jobs: int = 1,
    progress: bool = False,
) -> list[dict[str, Any]]:
    """The rows of ``work`` (any blocks, returned in their order), run by the benchmark's machinery.

    The blocks of one (robot, point) run in one vector env, and robots that share the same
    points in one ``run_benchmark`` call with the union of their controllers, when each robot's
    own controllers are exactly those of the union that drive it (``controllers_for``; a full
    sweep is one call, so its (robot, point) runs share the ``jobs`` workers from first to
    last); a block's row does not depend on this grouping (module docstring). ``progress``: one
    report for the sweep, "robustness: done/total robot point". Ctrl-C raises ``SweepInterrupted``
    with the finished rows (the workers are stopped at once).
    """
    from baselines.benchmark import Progress, run_benchmark

    controllers_at: dict[tuple[str, str, float], list[str]] = {}
    for block in work:
        controllers_at.setdefault((block.robot, block.axis, block.value), []).append(block.controller)
    points_of: dict[tuple[str, tuple[str, ...]], list[tuple[str, float]]] = {}
    for (robot, axis, value), controllers in controllers_at.items():
        points_of.setdefault((robot, tuple(controllers)), []).append((axis, value))
    groups: dict[tuple[tuple[str, float], ...], list[tuple[str, tuple[str, ...]]]] = {}
    for (robot, controllers), points in points_of.items():
        groups.setdefault(tuple(points), []).append((robot, controllers))
    calls: list[tuple[tuple[str, ...], tuple[tuple[str, float], ...], list[str]]] = []
    for points, members in groups.items():
        union = tuple(ordered_labels([c for _, controllers in members for c in controllers]))
        shared = [robot for robot, controllers in members if set(controllers_for(robot, union)) == set(controllers)]
        calls.append((union, points, shared))
        calls += [(controllers, points, [robot]) for robot, controllers in members if robot not in shared]
    rows: dict[Block, dict[str, Any]] = {}
    report = Progress(len(controllers_at), progress, label="robustness")  # one run per (robot, point)
    try:
        for controllers, points, robots in calls:
            if not robots:
                continue
            suite = {point_scenario(axis, value).name: (axis, value) for axis, value in points}
            scenarios = [point_scenario(axis, value) for axis, value in points]
            result = run_benchmark(episodes, scenarios, controllers, robots, report, episode_seconds, jobs, light=True)
            for row in result["rows"]:
                block = Block(row["robot"], *suite[row["scenario"]], row["controller"])
                rows[block] = point_row(block, row["per_episode"], row)
            if result["interrupted"]:
                raise SweepInterrupted([rows[block] for block in work if block in rows])
    finally:
        report.close()
    return [rows[block] for block in work]


# -- the tables --------------------------------------------------------------------------------
def _index(rows: Sequence[dict[str, Any]]) -> dict[tuple[str, str, float, str], dict[str, Any]]:
    return {(r["robot"], r["axis"], r["value"], r["controller"]): r for r in rows}


def _ordered(rows: Sequence[dict[str, Any]], key: str) -> list[Any]:
    return list(dict.fromkeys(row[key] for row in rows))


def render_tables(rows: Sequence[dict[str, Any]], requested: Sequence[str] = ()) -> str:
    """One markdown table per robot and axis: per point and controller, the four statistics;
    the lowest CVaR of each point in bold, among the rows that are not wrong way (marked ``†``,
    ``baselines.direction``). Under a robot's tables, the controllers of ``requested`` (or of other
    robots' rows) that do not drive it, with the reason (``baselines.benchmark.why_not_row``)."""
    from baselines.direction import WRONG_WAY_MARK, WRONG_WAY_NOTE

    index, lines = _index(rows), []
    controllers = ordered_labels([row["controller"] for row in rows] + list(requested))
    for robot in _ordered(rows, "robot"):
        for axis in _ordered([r for r in rows if r["robot"] == robot], "axis"):
            values = _ordered([r for r in rows if r["robot"] == robot and r["axis"] == axis], "value")
            with_seeds = any("training_seeds" in r for r in rows if r["robot"] == robot and r["axis"] == axis)
            spec = AXES[axis]
            lines += [f"**{robot}**, {spec.label} [{spec.unit}]", ""]
            table, flagged = [], False
            for value in values:
                found = [index[(robot, axis, value, c)] for c in controllers if (robot, axis, value, c) in index]
                ranked = [r["cvar_rms_position_error"] for r in found if not r.get("wrong_way", False)]
                best = min(ranked) if ranked else None
                for r in found:
                    worst = f"{r['cvar_rms_position_error']:.4f}"
                    wrong = r.get("wrong_way", False)
                    flagged = flagged or wrong
                    table.append([
                        spec.shown(value), r["controller"] + (f" {WRONG_WAY_MARK}" if wrong else ""),
                        f"{r['rms_position_error']:.4f}",
                        f"**{worst}**" if not wrong and r["cvar_rms_position_error"] == best else worst,
                        f"{r['failure_rate']:.0%}", f"{r['rms_heading_error']:.4f}",
                    ] + ([iqm_cell(r)] if with_seeds else []))  # fmt: skip
            header = [spec.label, "controller", "RMS e mean [m]", "RMS e worst half (CVaR 0.5) [m]",
                      "failure rate", "RMS e_θ mean [rad]"]  # fmt: skip
            if with_seeds:
                header.append("RMS e IQM over seeds × episodes (95 % interval) [m]")
            lines += markdown_table(header, table)
            lines += ["", WRONG_WAY_NOTE, ""] if flagged else [""]
            absent = [(c, why_not_row(robot, c)) for c in controllers
                      if not any(key[0] == robot and key[3] == c for key in index)]  # fmt: skip
            notes = [f"{c} ({reason})" for c, reason in absent if reason is not None]
            if notes:
                lines += [f"Not run on {robot}: " + "; ".join(notes) + ".", ""]
    return "\n".join(lines)


def iqm_cell(row: dict[str, Any]) -> str:
    """A row over training seeds' ``IQM [low, high]`` of the RMS position error [m]; "—" for a law or PPO."""
    if "training_seeds" not in row or not math.isfinite(row["rms_position_error_iqm"]):
        return "—"
    low, high = row["rms_position_error_low"], row["rms_position_error_high"]
    return f"{row['rms_position_error_iqm']:.4f} [{low:.4f}, {high:.4f}]"


def in_target_region(axis: str, value: float) -> bool:
    """Whether the point is one where the target applies (``TARGET_REGION``: |δ| ≤ 10 %, τ ≤ 0.05 s, k ≤ 1)."""
    return axis in TARGET_REGION and abs(value) <= TARGET_REGION[axis] + 1e-12


def target_check(rows: Sequence[dict[str, Any]], learned: str = "ppo") -> list[dict[str, Any]]:
    """Per robot and point of the target region: ``learned``'s CVaR against the best other controller's
    (a wrong-way row, ``baselines.direction``, is not a best to compare with, nor a row over training seeds,
    ``LEARNED_ROWS``: the target compares with the analytic laws)."""
    index, checks = _index(rows), []
    for robot, axis, value in dict.fromkeys((r["robot"], r["axis"], r["value"]) for r in rows):
        if not in_target_region(axis, value) or (robot, axis, value, learned) not in index:
            continue
        others = [r for (rb, a, v, c), r in index.items() if (rb, a, v) == (robot, axis, value) and c != learned
                  and c not in LEARNED_ROWS and not r.get("wrong_way", False)]  # fmt: skip
        if not others:
            continue
        best = min(others, key=lambda r: r["cvar_rms_position_error"])
        mine = index[(robot, axis, value, learned)]["cvar_rms_position_error"]
        checks.append({
            "robot": robot, "axis": axis, "value": value, "learned": mine, "best": best["cvar_rms_position_error"],
            "best_controller": best["controller"], "met": mine <= best["cvar_rms_position_error"],
        })  # fmt: skip
    return checks


def seed_targets(rows: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """The target per training seed of each row over seeds (``LEARNED_ROWS``): for robot, row and seed, at how many
    points of the target region that seed alone (its CVaR over its own episodes) is at most the best analytic law's
    CVaR (``target_check``; neither PPO nor another row over seeds counts as a law)."""
    laws = [r for r in rows if r["controller"] != "ppo" and r["controller"] not in LEARNED_ROWS]
    out = []
    for (robot, label), learned in _group(r for r in rows if "training_seeds" in r):
        for seed in learned[0]["training_seeds"]:
            own = [{**r, "controller": f"{label} seed {seed}",
                    "cvar_rms_position_error": cvar([m["rms_position_error"] for m in r["per_episode"]
                                                     if m["training_seed"] == seed])} for r in learned]  # fmt: skip
            checks = target_check([*laws, *own], learned=f"{label} seed {seed}")
            out.append({"robot": robot, "controller": label, "seed": seed, "met": sum(c["met"] for c in checks),
                        "points": len(checks)})  # fmt: skip
    return out


def _group(rows: Any) -> list[tuple[tuple[str, str], list[dict[str, Any]]]]:
    groups: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for row in rows:
        groups.setdefault((row["robot"], row["controller"]), []).append(row)
    return list(groups.items())


def render_seed_targets(found: Sequence[dict[str, Any]]) -> str:
    """``seed_targets`` as a markdown table: per robot and row over seeds, each seed's points met."""
    table = [[f["robot"], f["controller"], str(f["seed"]), f"{f['met']} of {f['points']}"] for f in found]
    return "\n".join(markdown_table(["robot", "row", "training seed", "target met at"], table))


def render_target(checks: Sequence[dict[str, Any]], learned: str = "ppo") -> str:
    """The target check as a markdown table and a one-line count per robot."""
    table = [
        [c["robot"], f"{AXES[c['axis']].label} = {AXES[c['axis']].shown(c['value'])}", f"{c['learned']:.4f}",
         f"{c['best']:.4f} ({c['best_controller']})", f"{c['learned'] / c['best']:.2f}", "yes" if c["met"] else "no"]
        for c in checks
    ]  # fmt: skip
    header = ["robot", "point", f"{learned} CVaR [m]", "best other CVaR [m]", "ratio", "met"]
    lines = markdown_table(header, table)
    for robot in dict.fromkeys(c["robot"] for c in checks):
        mine = [c for c in checks if c["robot"] == robot]
        lines.append("")
        lines.append(f"{robot}: met at {sum(c['met'] for c in mine)} of {len(mine)} points.")
    return "\n".join(lines)


# -- outputs -----------------------------------------------------------------------------------
def write_outputs(
    result: dict[str, Any], out: Path, figures: bool = True, requested: Sequence[str] = ()
) -> list[Path]:
    """``robustness.md``, ``metrics.csv``, ``metrics.json`` and (``figures``) one PNG per robot and axis."""
    from baselines.evaluate import write_json

    out.mkdir(parents=True, exist_ok=True)
    rows = result["rows"]
    paths = [out / "robustness.md", out / "metrics.csv", out / "metrics.json"]
    interrupted = "**Interrupted** (Ctrl-C): the finished blocks only.\n\n" if result.get("interrupted") else ""
    header = (
        f"# Robustness sweep ({result['episodes']} episodes per point, seeds {SEED}…{SEED + result['episodes'] - 1}, "
        f"{result['seconds']:g} s episodes)\n\n"
        "Made by `mobile-envs robustness`; see `baselines/robustness.py` for the axes and statistics. Every point is "
        f"the benchmark's `{BASE_SCENARIO}` scenario with one plant keyword changed; the controllers' model stays "
        "the default robot's.\n\n"
    )
    checks = target_check(rows)
    target = ""
    if checks:
        target = ("## Target: PPO's CVaR at most the best analytic law's (|δ| ≤ 10 %, τ ≤ 0.05 s, k ≤ 1)\n\n"
                  + render_target(checks) + "\n\n")  # fmt: skip
    per_seed = seed_targets(rows)
    if per_seed:
        target += ("## The same target per training seed of the rows over seeds\n\nEach seed's CVaR over its own "
                   "episodes against the best analytic law's, at the same points.\n\n" + render_seed_targets(per_seed)
                   + "\n\n")  # fmt: skip
    paths[0].write_text(header + interrupted + target + "## Every point\n\n" + render_tables(rows, requested))
    keys = [key for key in rows[0] if key != "per_episode"]
    keys += [key for key in LEARNED_KEYS if key != "training_seeds" and key not in keys
             and any(key in row for row in rows)]  # fmt: skip
    keys = [key for key in keys if key not in ("training_seeds", "per_seed")]  # lists: metrics.json only
    with paths[1].open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=keys, extrasaction="ignore", restval="")
        writer.writeheader()
        writer.writerows(rows)
    write_json(paths[2], {**result, "target": checks})
    if figures:
        from baselines.figures import plot_degradation

        for robot in _ordered(rows, "robot"):
            for axis in _ordered([r for r in rows if r["robot"] == robot], "axis"):
                mine = [r for r in rows if r["robot"] == robot and r["axis"] == axis]
                spec = AXES[axis]
                paths.append(
                    plot_degradation(
                        mine,
                        f"{spec.label} [{spec.unit}]",
                        spec.factor,
                        f"{robot}, {spec.label}: {result['episodes']} episodes per point",
                        out / "figures" / f"{robot}_{axis}.png",
                    )
                )
    return paths


# -- the command -------------------------------------------------------------------------------
def configure(parser: argparse.ArgumentParser) -> None:
    """The arguments of ``mobile-envs robustness``."""
    import os

    parser.add_argument("--out", default="robustness_results", help="output folder (default: %(default)s)")
    parser.add_argument(
        "--episodes",
        type=int,
        default=None,
        help=f"seeded episodes per point, 1 to {MAX_BENCHMARK_EPISODES} (default {EPISODES}, {QUICK_EPISODES} "
        "with --quick)",
    )
    parser.add_argument(
        "--quick", action="store_true", help=f"2 or 3 points per axis, {QUICK_SECONDS:g} s episodes (smoke tests)"
    )
    parser.add_argument(
        "--controllers",
        nargs="+",
        default=None,
        choices=CONTROLLERS,
        metavar="NAME",
        help=f"controllers to run (default: {', '.join(DEFAULT_CONTROLLERS)}: the benchmark's but MPC and the "
        "rows over training seeds, ppo-jax and sac-jax)",
    )
    parser.add_argument(
        "--gains",
        choices=GAINS,
        default="report",
        help="gain sets of the analytic laws: the report's, the tuned ones (NAME (tuned)) or both (default: report)",
    )
    parser.add_argument(
        "--axes",
        nargs="+",
        default=list(AXES),
        choices=list(AXES),
        metavar="AXIS",
        help=f"plant keywords to sweep (default: all of {', '.join(AXES)})",
    )
    add_robots_argument(parser, "to sweep", BENCHMARK_ROBOTS)
    parser.add_argument(
        "--jobs",
        type=int,
        default=min(2, os.cpu_count() or 1),
        help="worker processes; the (robot, point) runs are shared among them (default: %(default)s)",
    )
    parser.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar (or progress lines)")


def run(args: argparse.Namespace) -> int:
    """Run the sweep, write the outputs, print the target check and the wall time."""
    episodes = args.episodes if args.episodes is not None else (QUICK_EPISODES if args.quick else EPISODES)
    check_counts(("--episodes", episodes, MAX_BENCHMARK_EPISODES), ("--jobs", args.jobs, MAX_JOBS))
    out = check_output_folder(args.out)
    check_drives(args.controllers, args.robots)  # by name only: the default list may hold laws a robot lacks
    start = time.perf_counter()
    seconds = QUICK_SECONDS if args.quick else None
    requested = list(DEFAULT_CONTROLLERS) if args.controllers is None else args.controllers
    labels = controller_labels(available_controllers(requested, "robustness"), args.gains)
    work = blocks(args.robots, args.axes, labels, quick=args.quick)
    if not work:  # e.g. --gains tuned on robots without tuned gains for the laws asked for
        raise ValueError(f"no controller of {labels} drives the robots {args.robots} (baselines/robots.py: drives)")
    base = scenario(BASE_SCENARIO).kwargs_for(args.robots[0], seconds)
    result: dict[str, Any] = {"base_scenario": BASE_SCENARIO, "seed": SEED, "episodes": episodes,
                              "seconds": base["episode_seconds"]}  # fmt: skip
    try:
        rows = run_blocks(work, episodes, seconds, args.jobs, progress=not args.no_progress)
    except SweepInterrupted as stop:  # the finished blocks' tables, no figures: Ctrl-C should stop within seconds
        partial = {**result, "rows": stop.rows, "interrupted": True}
        paths = write_outputs(partial, out, figures=False, requested=labels) if stop.rows else []
        kept = f"their rows written to {out}/ (no figures)" if paths else "nothing written"
        print(f"mobile-envs robustness: interrupted after {len(stop.rows)} of {len(work)} blocks; {kept}",
              file=sys.stderr)  # fmt: skip
        return INTERRUPTED_STATUS
    result["rows"] = rows
    paths = write_outputs(result, out, figures=not args.no_figures, requested=labels)
    checks = target_check(rows)
    if checks:
        print(render_target(checks))
    print(f"wrote {len(paths)} files to {args.out}/; {len(work)} blocks in {time.perf_counter() - start:.1f} s")
    return 0
