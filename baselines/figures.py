"""The report's figures, drawn with matplotlib (imported lazily, object API, no pyplot state).

- ``plot_trajectory``: the reference path, the robot's O_m path and, for static decoupling,
  the controlled point P' (report figures 1.1, 2.2).
- ``plot_errors``: world-frame x and y errors [m] and the heading error [rad] over time,
  one line per case (nominal, +10 %, −10 %; report figures 1.2–1.11, 2.3–2.12).
- ``plot_rms_bars``: RMS position error per controller and scenario, one panel per robot.
- ``plot_training_curve``: a PPO run's seed-circle evaluations against the analytic laws.

Every function writes a PNG of ``FIGURE_SIZE`` inches at ``DPI`` and returns its path.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from gymnasium.error import DependencyNotInstalled

FIGURE_SIZE = (8.0, 6.0)  # [in]
DPI = 100  # 800 × 600 pixels
COLOURS = ("tab:blue", "tab:red", "tab:green", "tab:purple", "tab:orange", "tab:brown")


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
    """Reference, O_m and (if recorded) P' paths in the plane [m], equal axes."""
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
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    return _save(figure, path)


def plot_errors(episodes: Mapping[str, Any], title: str, path: str | Path) -> Path:
    """x^d − x, y^d − y [m] and θ^d − θ [rad] over time [s], one line per labelled episode."""
    figure, axes = _figure(3, 1, sharex=True)
    labels = ("x error [m]", "y error [m]", "θ error [rad]")
    for colour, (label, episode) in zip(COLOURS, episodes.items(), strict=False):
        series = (episode.position_error[:, 0], episode.position_error[:, 1], episode.heading_error)
        for ax, values in zip(axes[:, 0], series, strict=True):
            ax.plot(episode.time, values, color=colour, linewidth=1.0, label=label)
    for ax, label in zip(axes[:, 0], labels, strict=True):
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    axes[0, 0].set_title(title)
    axes[0, 0].legend(loc="upper right", fontsize=8)
    axes[-1, 0].set_xlabel("time [s]")
    return _save(figure, path)


def plot_rms_bars(rows: Sequence[Mapping[str, Any]], path: str | Path, metric: str = "rms_position_error") -> Path:
    """Grouped bars of ``metric`` (log scale) per scenario and controller, one panel per robot.

    ``rows`` are leaderboard rows with keys ``robot``, ``scenario``, ``controller`` and ``metric``.
    """
    robots = sorted({row["robot"] for row in rows})
    scenarios = list(dict.fromkeys(row["scenario"] for row in rows))
    controllers = list(dict.fromkeys(row["controller"] for row in rows))
    figure, axes = _figure(len(robots), 1)
    width = 0.8 / max(len(controllers), 1)
    positions = np.arange(len(scenarios))
    for ax, robot in zip(axes[:, 0], robots, strict=True):
        for i, controller in enumerate(controllers):
            values = [
                next(
                    (r[metric] for r in rows if (r["robot"], r["scenario"], r["controller"]) == (robot, s, controller)),
                    np.nan,
                )
                for s in scenarios
            ]
            ax.bar(
                positions + (i - (len(controllers) - 1) / 2) * width,
                values,
                width,
                label=controller,
                color=COLOURS[i % len(COLOURS)],
            )
        ax.set_yscale("log")
        ax.set_xticks(positions, scenarios, rotation=30, ha="right", fontsize=8)
        ax.set_ylabel(f"{metric.replace('_', ' ')} [m]")
        ax.set_title(robot)
        ax.grid(True, axis="y", alpha=0.3)
    axes[0, 0].legend(fontsize=8, ncol=len(controllers))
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
    axes[0, -1].legend(fontsize=8)
    figure.suptitle(title)
    return _save(figure, path)
