"""The report's figures, drawn with matplotlib (imported lazily, object API, no pyplot state).

- ``plot_trajectory``: the reference path, the robot's O_m path and, for static decoupling,
  the controlled point P' (report figures 1.1, 2.2).
- ``plot_errors``: world-frame x and y errors [m] and the heading error [rad] over time,
  one line per case (nominal, +10 %, −10 %; report figures 1.2–1.11, 2.3–2.12), with a
  zoomed heading panel after the start and, for static decoupling, P′'s errors and a note.
- ``plot_rms_bars``: RMS position error per controller and scenario, one panel per robot, on a
  log axis (the errors span three decades, from MPC's millimetres to the static law's designed
  offset and lost tracks), the best ranked row of each scenario labelled.
- ``plot_training_curve``: a PPO run's seed-circle evaluations against the analytic laws.
- ``plot_degradation``: every controller's RMS error along one plant axis, with its
  worst-half band (``mobile-envs robustness``).
- ``plot_performance_profiles``: per robot, the fraction of runs with RMS position error ≤ τ
  of the learned rows (every seed) and the best laws, on a log τ axis.

Every function writes a PNG at ``DPI`` (``FIGURE_SIZE`` inches unless it says otherwise) and
returns its path. Legends sit outside the axes, so they never cover data. A row the benchmark
flags ``wrong_way`` (it drives against the reference, or ends heading ≈ π off) is marked in
the bar chart and the degradation curves, and the trajectory figure draws the robot's heading.
"""

from __future__ import annotations

import textwrap
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from gymnasium.error import DependencyNotInstalled

FIGURE_SIZE = (8.0, 6.0)  # [in]
DPI = 100  # 800 × 600 pixels
COLOURS = ("tab:blue", "tab:red", "tab:green", "tab:purple", "tab:orange", "tab:brown", "tab:pink", "tab:olive",
           "tab:cyan", "tab:gray")  # fmt: skip
FLAG = "wrong_way"  # the benchmark's and the robustness sweep's per-row flag (baselines.direction)
MIN_SPAN = {"position": 0.01, "heading": 0.01}  # [m], [rad]: an error panel's y axis spans at least this


def flagged(row: Mapping[str, Any]) -> bool:
    """Whether ``row`` was flagged as driving the wrong way (rows without the field: not flagged)."""
    return bool(row.get(FLAG, False))


def widen(ax: Any, span: float) -> None:
    """Give ``ax``'s y axis at least ``span`` around its data, so rounding noise (1e-9 rad) does not
    fill the panel as if it were a signal."""
    low, high = ax.get_ylim()
    if high - low < span:
        middle = 0.5 * (low + high)
        ax.set_ylim(middle - span / 2, middle + span / 2)


def law_colour(label: str) -> str:
    """One colour per law in every figure (its place in ``baselines.benchmark.CONTROLLERS``), so a law
    has the same colour on every robot's panel; a tuned row (``NAME (tuned)``) has its law's."""
    from baselines.benchmark import CONTROLLERS, TUNED_SUFFIX

    law = label.removesuffix(TUNED_SUFFIX)
    index = CONTROLLERS.index(law) if law in CONTROLLERS else len(CONTROLLERS) + sum(map(ord, law))
    return COLOURS[index % len(COLOURS)]


def _figure(rows: int = 1, columns: int = 1, size: tuple[float, float] = FIGURE_SIZE, **kwargs: Any) -> tuple[Any, Any]:
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError as error:
        raise DependencyNotInstalled('matplotlib is not installed, run `pip install "mobile-envs[plot]"`') from error
    figure = Figure(figsize=size, dpi=DPI, layout="constrained")
    FigureCanvasAgg(figure)
    return figure, figure.subplots(rows, columns, squeeze=False, **kwargs)


def _save(figure: Any, path: str | Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=DPI)
    return path


HEADING_ARROWS = 16  # arrows of the robot's and the reference's heading along a trajectory figure


def plot_trajectory(episode: Any, title: str, path: str | Path) -> Path:
    """Reference, O_m and (if recorded) P' paths in the world plane [m], equal axes, legend below.

    Arrows at ``HEADING_ARROWS`` instants show the robot's heading θ beside the reference's θ^d,
    so a robot that follows the path backwards (θ ≈ θ^d + π) shows it."""
    figure, axes = _figure()
    ax = axes[0, 0]
    reference = episode.reference_pose[:, :2]
    ax.plot(reference[:, 0], reference[:, 1], color="black", linestyle="--", linewidth=1.5, label="reference $h^d$")
    ax.plot(episode.pose[:, 0], episode.pose[:, 1], color=COLOURS[0], linewidth=1.5, label="robot $O_m$")
    if episode.controlled_point_error is not None:
        point = reference - episode.controlled_point_error
        ax.plot(point[:, 0], point[:, 1], color=COLOURS[1], linewidth=1.0, label="controlled point $P'$")
    ax.plot(*episode.pose[0, :2], marker="o", color=COLOURS[0], linestyle="none", label="start")
    every = max(1, len(episode.pose) // HEADING_ARROWS)
    pose, target = episode.pose[::every], episode.reference_pose[::every]
    ax.quiver(pose[:, 0], pose[:, 1], np.cos(pose[:, 2]), np.sin(pose[:, 2]), color=COLOURS[0], width=0.006,
              scale=22, alpha=0.7, label="robot heading θ")  # fmt: skip
    ax.quiver(target[:, 0], target[:, 1], np.cos(target[:, 2]), np.sin(target[:, 2]), color="black", width=0.0025,
              scale=22, zorder=3, label="reference heading $θ^d$")  # fmt: skip
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("world x [m]")
    ax.set_ylabel("world y [m]")
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    figure.legend(loc="outside lower center", ncol=3, fontsize=8)
    return _save(figure, path)


ERROR_FIGURE_SIZE = (8.0, 8.0)  # [in]: four panels
STEADY_FROM = 2.0  # [s] the zoomed heading panel starts here, after the start transient


def offset_note(episode: Any) -> str | None:
    """For an episode with a controlled point P' (static decoupling): what O_m's error means.

    O_m − P' is fixed in the robot (d ahead of O_m for the (2,0) robot), so once P' tracks
    the reference O_m's world-frame error is that offset turning with the robot: a sinusoid
    at ω^d by design, not an oscillation. The offset is measured from the episode.
    """
    if episode.controlled_point_error is None:
        return None
    offset = np.linalg.norm(episode.position_error - episode.controlled_point_error, axis=1)
    return (
        f"The static law controls P′, {np.median(offset):.2f} m from $O_m$: $O_m$'s world-frame error is that "
        "designed offset turning with the robot (a sinusoid by design, not an oscillation); P′ (dashed) converges."
    )


def plot_errors(episodes: Mapping[str, Any], title: str, path: str | Path) -> Path:
    """World-frame x^d − x, y^d − y [m] and θ^d − θ [rad] over time [s], one colour per labelled episode.

    Four panels: x, y, θ over the whole episode, and θ again from ``STEADY_FROM`` s on, so the
    steady heading error is not flattened by the start's −π/2. Every panel spans at least
    ``MIN_SPAN`` (0.01 m, 0.01 rad), so a converged error's rounding noise stays a flat line near
    zero instead of filling the panel. Episodes with a controlled
    point also show P′'s x and y errors dashed, with ``offset_note`` above the panels. The
    legend sits below the panels, off the data.
    """
    figure, axes = _figure(4, 1, size=ERROR_FIGURE_SIZE, sharex=True)
    labels = (
        "x error [m]\n(world frame)",
        "y error [m]\n(world frame)",
        "θ error [rad]",
        f"θ error [rad]\nfrom t = {STEADY_FROM:g} s",
    )
    note = None
    for colour, (label, episode) in zip(COLOURS, episodes.items(), strict=False):
        steady = episode.time >= STEADY_FROM
        series = (episode.position_error[:, 0], episode.position_error[:, 1], episode.heading_error)
        for ax, values in zip(axes[:3, 0], series, strict=True):
            ax.plot(episode.time, values, color=colour, linewidth=1.0, label=f"{label}: $O_m$")
        axes[3, 0].plot(episode.time[steady], episode.heading_error[steady], color=colour, linewidth=1.0)
        if episode.controlled_point_error is not None:
            for ax, values in zip(axes[:2, 0], episode.controlled_point_error.T, strict=True):
                ax.plot(episode.time, values, color=colour, linewidth=1.0, linestyle="--", label=f"{label}: P′")
            note = offset_note(episode)
    for ax, label, span in zip(axes[:, 0], labels, ("position", "position", "heading", "heading"), strict=True):
        ax.set_ylabel(label, fontsize=9)
        ax.grid(True, alpha=0.3)
        widen(ax, MIN_SPAN[span])
    axes[-1, 0].set_xlabel("time [s]")
    figure.suptitle(f"{title}: $h^d - O_m$ in the world frame")
    if note is not None:
        axes[0, 0].set_title(textwrap.fill(note, 110), fontsize=8)
    handles, names = axes[0, 0].get_legend_handles_labels()
    figure.legend(handles, names, loc="outside lower center", ncol=min(len(names), 3), fontsize=8)
    return _save(figure, path)


BAR_FIGURE_SIZE = (10.0, 8.0)  # [in] for two robots; bar_figure_size adds 3 in per further robot


def bar_figure_size(robots: int) -> tuple[float, float]:
    """The size [in] of ``plot_rms_bars``'s figure for ``robots`` panels: 10 in wide, 2 + 3 per panel high."""
    return (BAR_FIGURE_SIZE[0], BAR_FIGURE_SIZE[1] + 3.0 * (robots - 2))


BAR_FLOOR = 1e-5  # [m] the log axis's lowest bottom: a smaller error is drawn at it


def bar_axis_range(values: Mapping[str, Sequence[float]]) -> tuple[float, float]:
    """The log y axis (bottom, top) [m] for one robot's bars: from ``BAR_FLOOR`` (or the decade
    below the smallest error, if larger) to the decade above the largest, so every bar, from
    MPC's millimetres to a lost track's metre, is inside the axis and none is cut."""
    finite = [v for vals in values.values() for v in vals if np.isfinite(v) and v > 0]
    if not finite:
        return BAR_FLOOR, 1.0
    low = max(BAR_FLOOR, 10.0 ** np.floor(np.log10(min(finite))))
    high = 10.0 ** np.ceil(np.log10(max(finite)) + 0.3)  # headroom for the best-value labels above the bars
    return float(low), float(high)


def plot_rms_bars(rows: Sequence[Mapping[str, Any]], path: str | Path, metric: str = "rms_position_error") -> Path:
    """Grouped bars of ``metric`` per scenario and controller, one panel per robot, log y axis.

    ``rows`` are leaderboard rows with keys ``robot``, ``scenario``, ``controller`` and ``metric``
    (and the flag ``wrong_way``). The axis is logarithmic because the point of the figure is to
    compare errors three decades apart (the axis label says so); bars start at the axis's
    bottom, ``bar_axis_range``. One colour per law; a law's tuned row (``NAME (tuned)``) has
    its law's colour, hatched with dots, beside it. A wrong-way row's bar is drawn hatched in
    black and marked † above it. Above each scenario's group the best ranked row's value is
    written in its law's colour (one label per group, so labels cannot overlap). The legend
    sits below the panels.
    """
    from matplotlib.patches import Patch

    from baselines.benchmark import TUNED_SUFFIX, ordered_labels
    from baselines.robots import robot_title

    robots = list(dict.fromkeys(row["robot"] for row in rows))  # the rows' order (the benchmark's: Campion's)
    scenarios = list(dict.fromkeys(row["scenario"] for row in rows))
    controllers = ordered_labels([row["controller"] for row in rows])
    figure, axes = _figure(len(robots), 1, size=bar_figure_size(len(robots)))
    width = 0.8 / max(len(controllers), 1)
    positions = np.arange(len(scenarios))
    index = {(r["robot"], r["scenario"], r["controller"]): r for r in rows}
    any_flag = False
    for ax, robot in zip(axes[:, 0], robots, strict=True):
        mine = {(s, c): index.get((robot, s, c)) for s in scenarios for c in controllers}
        values = {c: [float(mine[s, c][metric]) if mine[s, c] else np.nan for s in scenarios] for c in controllers}
        low, high = bar_axis_range(values)
        for i, controller in enumerate(controllers):
            x = positions + (i - (len(controllers) - 1) / 2) * width
            shown = np.where(np.isfinite(values[controller]), np.maximum(values[controller], low), np.nan)
            tuned = controller.endswith(TUNED_SUFFIX)
            bars = ax.bar(x, shown - low, width, bottom=low, label=controller, color=law_colour(controller),
                          hatch="...." if tuned else None, edgecolor="white" if tuned else None,
                          linewidth=0)  # fmt: skip
            for bar, scenario in zip(bars, scenarios, strict=True):
                row = mine[scenario, controller]
                if row is not None and flagged(row):
                    any_flag = True
                    bar.set_hatch("xxxx")
                    bar.set_edgecolor("black")
                    ax.text(bar.get_x() + width / 2, bar.get_y() + bar.get_height(), "†", ha="center", va="bottom",
                            fontsize=9, fontweight="bold")  # fmt: skip
        for position, scenario in zip(positions, scenarios, strict=True):
            ranked = [mine[scenario, c] for c in controllers if mine[scenario, c] is not None]
            ranked = [r for r in ranked if not flagged(r) and np.isfinite(float(r[metric]))]
            if ranked:
                winner = min(ranked, key=lambda r: float(r[metric]))
                ax.text(position, high / 1.5, f"{float(winner[metric]):.2g}", ha="center", va="top", fontsize=7,
                        color=law_colour(winner["controller"]), fontweight="bold")  # fmt: skip
        ax.set_yscale("log")
        ax.set_ylim(low, high)
        ax.set_xlim(-0.5, len(scenarios) - 0.5)
        ax.set_xticks(positions, scenarios, rotation=30, ha="right", fontsize=8)
        ax.set_ylabel(f"{metric.replace('_', ' ')} [m]\n(log scale)", fontsize=9)
        ax.set_title(f"{robot_title(robot)}: the number above each group is its best ranked row's value, "
                     "in that law's colour", fontsize=10)  # fmt: skip
        ax.grid(True, axis="y", which="major", alpha=0.3)
    handles, names = axes[0, 0].get_legend_handles_labels()
    seen = dict(zip(names, handles, strict=True))
    for other in axes[1:, 0]:  # a row that only another robot runs (e.g. stanley) is in the legend too
        for handle, name in zip(*other.get_legend_handles_labels(), strict=True):
            seen.setdefault(name, handle)
    names = [c for c in controllers if c in seen]
    handles = [seen[c] for c in names]
    if any_flag:
        handles.append(Patch(facecolor="white", edgecolor="black", hatch="xxxx"))
        names.append("† wrong way: not ranked")
    figure.legend(handles, names, loc="outside lower center", ncol=min(len(names), 6), fontsize=9)
    return _save(figure, path)


def plot_training_curve(
    rows: Sequence[Mapping[str, float]],
    path: str | Path,
    title: str = "",
    references: Mapping[str, Mapping[str, float]] | None = None,
) -> Path:
    """Episode reward, RMS position [m] and heading [rad] error against timesteps, 12 × 3.4 in.

    ``rows`` are evaluations (keys ``timesteps``, ``episode_reward``, ``rms_position_error``,
    ``rms_heading_error``); the star marks the highest reward (the kept ``best_model.zip``);
    ``references`` (label → values of the same keys) are drawn as dashed lines.
    """
    from matplotlib.ticker import FuncFormatter, MaxNLocator

    figure, axes = _figure(1, 3, size=(12.0, 3.4))
    steps = [row["timesteps"] for row in rows]
    best = max(rows, key=lambda row: row["episode_reward"])
    panels = (
        ("episode_reward", "episode reward"),
        ("rms_position_error", "RMS position error [m]"),
        ("rms_heading_error", "RMS heading error [rad]"),
    )
    for ax, (key, label) in zip(axes[0], panels, strict=True):
        ax.plot(steps, [row[key] for row in rows], marker=".", color=COLOURS[0], label="PPO")
        ax.plot(
            best["timesteps"],
            best[key],
            marker="*",
            markersize=12,
            linestyle="none",
            color=COLOURS[4],
            label="best (kept)",
        )
        for index, (name, values) in enumerate((references or {}).items()):
            if key in values:
                ax.axhline(
                    values[key], linestyle="--", linewidth=1, color=COLOURS[(1 + index) % len(COLOURS)], label=name
                )
        ax.set_xlabel("timesteps [millions]")
        ax.xaxis.set_major_formatter(FuncFormatter(lambda x, _: f"{x / 1e6:g}"))
        ax.xaxis.set_major_locator(MaxNLocator(nbins=5))
        ax.set_ylabel(label)
        if key != "episode_reward":  # errors over a run span decades: the log scale is the point
            ax.set_yscale("log")
            ax.set_ylabel(f"{label}, log scale")
        ax.grid(True, alpha=0.3)
    figure.suptitle(title)
    handles, names = axes[0, -1].get_legend_handles_labels()
    figure.legend(handles, names, loc="outside right upper", fontsize=8)
    return _save(figure, path)


def plot_degradation(
    rows: Sequence[Mapping[str, Any]], xlabel: str, factor: float, title: str, path: str | Path
) -> Path:
    """Degradation curves of one robot along one plant axis (``baselines.robustness``), linear axes.

    ``rows`` have ``value``, ``controller``, ``rms_position_error`` (the line: the mean over
    episodes), ``cvar_rms_position_error`` (the band's top: the worst half's mean),
    ``failure_rate`` and the flag ``wrong_way``; x is value × ``factor``, with a tick at every
    swept value (so an integer axis, the delay in periods, has integer ticks only). Two panels:
    the full range, and a zoom on the best controllers (y up to ``ZOOM_FACTOR`` × the median
    over the points of the lowest worst-half mean). In the zoom, points above the axis are
    drawn as open triangles on its top edge (their values are in the full panel above, so no
    label is stacked or cut there), and a controller wholly above it is named in the panel's
    title with its range. A black × marks points where episodes were lost (terminated by the
    position-error limit), a black diamond points flagged wrong way. Every marker is in the
    legend, which sits outside the panels, on the right.
    """
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    from baselines.benchmark import TUNED_SUFFIX

    figure, axes = _figure(2, 1, size=(9.0, 8.0))
    full, zoom = axes[0, 0], axes[1, 0]
    controllers = list(dict.fromkeys(row["controller"] for row in rows))
    series = {}
    for controller in controllers:
        mine = sorted((r for r in rows if r["controller"] == controller), key=lambda r: r["value"])
        series[controller] = {
            key: np.array([r[key] for r in mine], dtype=np.float64)
            for key in ("value", "rms_position_error", "cvar_rms_position_error", "failure_rate")
        }
        series[controller]["wrong_way"] = np.array([flagged(r) for r in mine], dtype=bool)
    worst = np.array([s["cvar_rms_position_error"] for s in series.values()])
    top = 1.05 * float(np.nanmax(worst))
    limit = min(top, ZOOM_FACTOR * float(np.nanmedian(np.nanmin(worst, axis=0))))
    ticks = sorted({float(v) * factor for r in rows for v in [r["value"]]})
    off_scale, above, lost_any, flag_any = [], False, False, False
    for ax, cut in ((full, top), (zoom, limit)):
        for controller in controllers:
            s = series[controller]
            colour = law_colour(controller)  # a tuned row: its law's colour
            style = "--" if controller.endswith(TUNED_SUFFIX) else "-"
            x, mean, bad = s["value"] * factor, s["rms_position_error"], s["cvar_rms_position_error"]
            if np.all(mean > cut):
                off_scale.append(f"{controller} ({np.nanmin(mean):.3f}–{np.nanmax(bad):.3f} m)")
                continue
            ax.fill_between(x, np.minimum(mean, cut), np.minimum(bad, cut), color=colour, alpha=0.18, linewidth=0)
            ax.plot(x, np.minimum(mean, cut), color=colour, marker="o", markersize=4, linestyle=style,
                    label=controller if ax is full else "_nolegend_")  # fmt: skip
            over = mean > cut
            if over.any():
                above = True
                ax.plot(x[over], np.full(over.sum(), cut), linestyle="none", marker="^", markersize=8,
                        markerfacecolor="white", markeredgecolor=colour, clip_on=False)  # fmt: skip
            lost = s["failure_rate"] > 0
            if lost.any():
                lost_any = True
                ax.plot(x[lost], np.minimum(mean[lost], cut), linestyle="none", marker="x", color="black",
                        markersize=7)  # fmt: skip
            if s["wrong_way"].any():
                flag_any = True
                ax.plot(x[s["wrong_way"]], np.minimum(mean[s["wrong_way"]], cut), linestyle="none", marker="D",
                        markerfacecolor="none", markeredgecolor="black", markersize=9)  # fmt: skip
        ax.set_ylim(0.0, cut)
        ax.set_xticks(ticks, [f"{tick:g}".replace("-", "−") for tick in ticks])
        ax.set_xlabel(xlabel)
        ax.set_ylabel("RMS position error of O_m [m]")
        ax.grid(True, alpha=0.3)
    full.set_title(f"{title}: full range", fontsize=10)
    zoom.set_title(textwrap.fill("zoom on the best controllers" + (f"; off scale: {', '.join(off_scale)}"
                                                                   if off_scale else ""), 100), fontsize=9)  # fmt: skip
    handles, names = full.get_legend_handles_labels()
    handles.append(Patch(color="grey", alpha=0.3))
    names.append("band: mean to worst-half mean\n(CVaR at 0.5)")
    markers = (
        (above, Line2D([], [], linestyle="none", marker="^", markerfacecolor="white", markeredgecolor="grey",
                       markersize=8), "above the zoom's top\n(value in the full panel)"),
        (lost_any, Line2D([], [], linestyle="none", marker="x", color="black", markersize=7),
         "episodes lost\n(failure rate > 0)"),
        (flag_any, Line2D([], [], linestyle="none", marker="D", markerfacecolor="none", markeredgecolor="black",
                          markersize=9), "wrong way (drives against\nthe reference)"),
    )  # fmt: skip
    for shown, handle, name in markers:
        if shown:
            handles.append(handle)
            names.append(name)
    figure.legend(handles, names, loc="outside right upper", fontsize=8)
    return _save(figure, path)


ZOOM_FACTOR = 4.0  # the zoom panel of plot_degradation: y up to 4 × the best controllers' typical worst-half mean


PROFILE_PANEL = (10.0, 3.0)  # [in] width and height of one robot's panel of ``plot_performance_profiles``


def profile_figure_size(robots: int) -> tuple[float, float]:
    """The size [in] of ``plot_performance_profiles``'s figure: 10 in wide, 0.6 + 3 per robot panel high."""
    return (PROFILE_PANEL[0], 0.6 + PROFILE_PANEL[1] * robots)


def plot_performance_profiles(
    scores: Mapping[str, Mapping[str, Sequence[float]]],
    path: str | Path,
    metric_label: str = "RMS position error τ [m]",
) -> Path:
    """Performance profiles (``baselines.stats.performance_profile``), one panel per robot: for each row of
    ``scores`` ({robot: {row label: per-run errors}}), the fraction of its runs (scenario × episode, × seed for a
    learned row) whose error is ≤ τ, against τ.

    The τ axis is logarithmic: the errors span three decades (MPC's millimetres, a learned row's centimetres, a
    lost track's metre), and on a linear axis every good row's curve would rise within the first few pixels. A
    higher curve is better everywhere; where two curves cross, one row has more runs below that error. A learned
    row is a solid line, a law dashed (its tuned row dotted), in the law's colour of every figure
    (``law_colour``); the legend, right of each panel, gives each row's number of runs."""
    from baselines import stats
    from baselines.benchmark import TUNED_SUFFIX
    from baselines.robots import robot_title

    if not scores:
        raise ValueError("scores must hold at least one robot")
    robots = list(scores)
    figure, axes = _figure(len(robots), 1, profile_figure_size(len(robots)))
    every = [v for rows in scores.values() for values in rows.values() for v in np.asarray(values, float).ravel()]
    positive = [v for v in every if np.isfinite(v) and v > 0]
    low = min(positive) / 1.25 if positive else 1e-4  # the data's range and a margin (not whole decades:
    high = max(positive) * 1.25 if positive else 1.0  # a decade of empty axis would squeeze the curves)
    taus = np.geomspace(low, high, 400)
    for ax, robot in zip(axes[:, 0], robots, strict=True):
        for label, values in scores[robot].items():
            values = np.asarray(values, dtype=np.float64)
            learned = not any(label.removesuffix(TUNED_SUFFIX) == law for law in _law_names())
            style = "-" if learned else (":" if label.endswith(TUNED_SUFFIX) else "--")
            ax.step(taus, stats.performance_profile(values, taus), where="post", color=law_colour(label),
                    linestyle=style, linewidth=2.2 if learned else 1.5,
                    label=f"{label} ({values.size} runs)")  # fmt: skip
        ax.set_xscale("log")
        ax.set_xlim(low, high)
        ax.set_ylim(0.0, 1.02)
        ax.grid(True, which="both", alpha=0.3)
        ax.set_ylabel("fraction of runs\nwith error ≤ τ")
        ax.set_title(robot_title(robot), loc="left", fontsize=11)
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, frameon=False, fontsize=9)
    axes[-1, 0].set_xlabel(metric_label + " (log scale)")
    figure.suptitle(
        "Performance profiles: share of (scenario, episode[, seed]) runs at least this good; higher is better"
    )
    return _save(figure, path)


def _law_names() -> tuple[str, ...]:
    from agents import CONTROLLERS as LAWS

    return tuple(LAWS)
