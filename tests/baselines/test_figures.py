"""baselines.figures: the axes a reader needs (log bars that hold millimetres and metres, error panels
that do not magnify rounding noise, integer ticks on an integer sweep) and the wrong-way marks."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("matplotlib")

from baselines import figures


def test_the_log_bar_axis_holds_the_smallest_and_the_largest_error():
    low, high = figures.bar_axis_range({"mpc": [0.0017, 0.005], "static": [1.4, 0.15], "ppo": [math.nan]})
    assert low <= 0.0017 and high >= 1.4 * 1.5  # room above the tallest bar for the best-value labels
    assert low == pytest.approx(1e-3)
    assert figures.bar_axis_range({"x": [1e-9]})[0] == figures.BAR_FLOOR  # a figure-eight's ~0 sits on the floor
    assert figures.bar_axis_range({"x": [math.nan]}) == (figures.BAR_FLOOR, 1.0)


def test_an_error_panel_spans_at_least_its_minimum():
    _, axes = figures._figure()
    ax = axes[0, 0]
    ax.plot([0, 1], [1e-9, -1e-9])
    figures.widen(ax, 0.01)
    low, high = ax.get_ylim()
    assert high - low == pytest.approx(0.01) and low < 0 < high
    ax.set_ylim(-1.0, 1.0)
    figures.widen(ax, 0.01)  # a panel that already shows a signal is left alone
    assert ax.get_ylim() == (-1.0, 1.0)


def rows_of(values, controllers, flag=None):
    return [
        {"value": v, "controller": c, "rms_position_error": 0.01 * (1 + i) * (1 + v), "cvar_rms_position_error":
         0.02 * (1 + i) * (1 + v), "failure_rate": 0.0, "wrong_way": (c, v) == flag}
        for i, c in enumerate(controllers) for v in values
    ]  # fmt: skip


def test_the_degradation_figure_ticks_every_swept_value(tmp_path, monkeypatch):
    seen = {}
    original = figures._save

    def keep(figure, path):
        seen["ticks"] = [list(ax.get_xticks()) for ax in figure.axes]
        return original(figure, path)

    monkeypatch.setattr(figures, "_save", keep)
    rows = rows_of([0, 1, 2, 4], ["dynamic", "lyapunov", "ppo"], flag=("lyapunov", 4))
    path = figures.plot_degradation(rows, "action delay k [periods]", 1.0, "test", tmp_path / "d.png")
    assert path.stat().st_size > 10_000
    assert seen["ticks"][:2] == [[0.0, 1.0, 2.0, 4.0]] * 2  # integers only, no half periods


def test_the_bar_chart_draws_flagged_rows(tmp_path):
    rows = [
        {"robot": "tricycle", "scenario": s, "controller": c, "rms_position_error": e, "wrong_way": c == "dynamic"}
        for s in ("seed-circle", "random") for c, e in (("static", 0.55), ("dynamic", 1e-4), ("mpc", 0.0069))
    ]  # fmt: skip
    path = figures.plot_rms_bars(rows, tmp_path / "rms_bars.png")
    from matplotlib.image import imread

    image = imread(path)
    assert image.shape[:2] == (round(100 * figures.bar_figure_size(1)[1]), 1000)
    assert np.asarray(image)[..., :3].std() > 0.05
