"""The report's figures, drawn with matplotlib (imported lazily, object API, no pyplot state).

- ``plot_trajectory``: the reference path, the robot's O_m path and, for static decoupling,
  the controlled point P' (report figures 1.1, 2.2).
- ``plot_errors``: world-frame x and y errors [m] and the heading error [rad] over time,
  one line per case (nominal, +10 %, −10 %; report figures 1.2–1.11, 2.3–2.12), with a
  zoomed heading panel after the start and, for static decoupling, P′'s errors and a note.
- ``plot_rms_bars``: RMS position error per controller and scenario, one panel per robot,
  linear axes.
- ``plot_training_curve``: a PPO run's seed-circle evaluations against the analytic laws.
- ``plot_degradation``: every controller's RMS error along one plant axis, with its
  worst-half band (``mobile-envs robustness``).

Every function writes a PNG at ``DPI`` (``FIGURE_SIZE`` inches unless it says otherwise) and
returns its path. Legends sit outside the axes, so they never cover data.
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


def plot_trajectory(episode: Any, title: str, path: str | Path) -> Path:
    """Reference, O_m and (if recorded) P' paths in the world plane [m], equal axes, legend below."""
    figure, axes = _figure()
    ax = axes[0, 0]
    reference = episode.reference_pose[:, :2]
    ax.plot(reference[:, 0], reference[:, 1], color="black", linestyle="--", linewidth=1.5, label="reference $h^d$")
    ax.plot(episode.pose[:, 0], episode.pose[:, 1], color=COLOURS[0], linewidth=1.5, label="robot $O_m$")
    if episode.controlled_point_error is not None:
        point = reference - episode.controlled_point_error
        ax.plot(point[:, 0], point[:, 1], color=COLOURS[1], linewidth=1.0, label="controlled point $P'$")
    ax.plot(*episode.pose[0, :2], marker="o", color=COLOURS[0], linestyle="none", label="start")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("world x [m]")
    ax.set_ylabel("world y [m]")
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    figure.legend(loc="outside lower center", ncol=4, fontsize=8)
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
    steady heading error is not flattened by the start's −π/2. Episodes with a controlled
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
    for ax, label in zip(axes[:, 0], labels, strict=True):
        ax.set_ylabel(label, fontsize=9)
        ax.grid(True, alpha=0.3)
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


def bar_axis_limit(values: Mapping[str, Sequence[float]]) -> float:
    """The y-axis top for one robot's bars: 1.15 × the largest value once the controller with the
    largest median is left out (so one off-scale controller, e.g. the static law whose O_m
    error is its designed offset, does not flatten the others). Bars above are clipped and
    labelled with their value."""
    finite = {name: [v for v in vals if np.isfinite(v)] for name, vals in values.items()}
    finite = {name: vals for name, vals in finite.items() if vals}
    if not finite:
        return 1.0
    if len(finite) > 1:
        dominant = max(finite, key=lambda name: float(np.median(finite[name])))
        finite = {name: vals for name, vals in finite.items() if name != dominant}
    return 1.15 * max(max(vals) for vals in finite.values())


def plot_rms_bars(rows: Sequence[Mapping[str, Any]], path: str | Path, metric: str = "rms_position_error") -> Path:
    """Grouped bars of ``metric`` per scenario and controller, one panel per robot, linear axes.

    ``rows`` are leaderboard rows with keys ``robot``, ``scenario``, ``controller`` and ``metric``.
    Bar length is proportional to the value. A bar above the axis (``bar_axis_limit``) is
    drawn hatched to the top and labelled with its value; a bar below 2 % of the axis,
    too short to see, is labelled too. The legend sits below the panels. A law's tuned row
    (``NAME (tuned)``) has its law's colour, lightened, beside it.
    """
    from matplotlib.colors import to_rgb

    from baselines.benchmark import TUNED_SUFFIX, ordered_labels
    from baselines.robots import robot_title

    robots = list(dict.fromkeys(row["robot"] for row in rows))  # the rows' order (the benchmark's: Campion's)
    scenarios = list(dict.fromkeys(row["scenario"] for row in rows))
    controllers = ordered_labels([row["controller"] for row in rows])
    figure, axes = _figure(len(robots), 1, size=bar_figure_size(len(robots)))
    width = 0.8 / max(len(controllers), 1)
    positions = np.arange(len(scenarios))
    index = {(r["robot"], r["scenario"], r["controller"]): r.get(metric, np.nan) for r in rows}
    colours = {}
    for c in controllers:
        base = np.array(to_rgb(law_colour(c)))
        colours[c] = tuple(0.45 * base + 0.55) if c.endswith(TUNED_SUFFIX) else tuple(base)
    for ax, robot in zip(axes[:, 0], robots, strict=True):
        values = {c: [index.get((robot, s, c), np.nan) for s in scenarios] for c in controllers}
        limit = bar_axis_limit(values)
        for i, controller in enumerate(controllers):
            x = positions + (i - (len(controllers) - 1) / 2) * width
            shown = np.minimum(values[controller], limit)
            clipped = np.asarray(values[controller]) > limit
            bars = ax.bar(x, shown, width, label=controller, color=colours[controller])
            for bar, value, cut in zip(bars, values[controller], clipped, strict=True):
                if cut:
                    bar.set_hatch("//")
                    bar.set_edgecolor("white")
                if np.isfinite(value) and (cut or value < 0.02 * limit):
                    y, where = (0.97 * limit, "top") if cut else (value + 0.01 * limit, "bottom")
                    box = {"facecolor": "white", "edgecolor": "none", "pad": 0.5} if cut else None
                    ax.text(bar.get_x() + width / 2, y, f"{value:.2g}", rotation=90, ha="center", va=where,
                            fontsize=7, bbox=box)
        ax.set_ylim(0.0, limit)
        ax.set_xticks(positions, scenarios, rotation=30, ha="right", fontsize=8)
        ax.set_ylabel(f"{metric.replace('_', ' ')} [m]")
        ax.set_title(f"{robot_title(robot)} (linear scale; hatched bars are cut at the top, their value written "
                     "in them)", fontsize=10)  # fmt: skip
        ax.grid(True, axis="y", alpha=0.3)
    handles, names = axes[0, 0].get_legend_handles_labels()
    figure.legend(handles, names, loc="outside lower center", ncol=min(len(controllers), 5), fontsize=9)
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
        ax.set_xlabel("timesteps")
        ax.set_ylabel(label)
        if key != "episode_reward":
            ax.set_yscale("log")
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
    episodes), ``cvar_rms_position_error`` (the band's top: the worst half's mean) and
    ``failure_rate``; x is value × ``factor``. Two panels: the full range, and a zoom on the
    best controllers (y up to ``ZOOM_FACTOR`` × the median over the points of the lowest
    worst-half mean). In the zoom, points above the axis are drawn on its top edge as triangles
    with their value, and a controller wholly above it is named in the panel with its range. A
    black × marks points where episodes were lost (terminated by the position-error limit).
    The legend sits outside the panels, on the right.
    """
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
    worst = np.array([s["cvar_rms_position_error"] for s in series.values()])
    top = 1.05 * float(np.nanmax(worst))
    limit = min(top, ZOOM_FACTOR * float(np.nanmedian(np.nanmin(worst, axis=0))))
    off_scale, stacked = [], {}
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
            for xi, value in zip(x[mean > cut], mean[mean > cut], strict=True):
                stacked[(id(ax), xi)] = below = stacked.get((id(ax), xi), -1) + 1  # labels at one x go downwards
                ax.plot(xi, cut, marker="^", color=colour, markersize=8, clip_on=False)
                ax.annotate(f"{value:.2g} m", (xi, cut), textcoords="offset points", xytext=(-7, -11 - 10 * below),
                            fontsize=7, color=colour, ha="right")  # fmt: skip
            lost = s["failure_rate"] > 0
            if lost.any():
                ax.plot(x[lost], np.minimum(mean[lost], cut), linestyle="none", marker="x", color="black",
                        markersize=7)  # fmt: skip
        ax.set_ylim(0.0, cut)
        ax.set_xlabel(xlabel)
        ax.set_ylabel("RMS position error of O_m [m]")
        ax.grid(True, alpha=0.3)
    full.set_title(f"{title}: full range", fontsize=10)
    zoom.set_title("zoom on the best controllers" + (f"; off scale: {', '.join(off_scale)}" if off_scale else ""),
                   fontsize=9)  # fmt: skip
    handles, names = full.get_legend_handles_labels()
    handles += [Patch(color="grey", alpha=0.3), full.plot([], [], "kx", linestyle="none")[0]]
    names += ["band: mean to worst-half mean\n(CVaR at 0.5)", "episodes lost\n(failure rate > 0)"]
    figure.legend(handles, names, loc="outside right upper", fontsize=8)
    return _save(figure, path)


ZOOM_FACTOR = 4.0  # the zoom panel of plot_degradation: y up to 4 × the best controllers' typical worst-half mean
