"""The wrong-way rule (baselines/direction.py) on known motions, and on the known case: the old tuned
dynamic law on the (1,1) tricycle tracks the seed circle in reverse, which the benchmark flags."""

from __future__ import annotations

import math

import numpy as np
import pytest

from baselines import direction
from baselines.benchmark import render_leaderboard, run_benchmark
from baselines.scenarios import scenario

DT = 0.01


def line(speed: float, heading: float, steps: int = 100) -> np.ndarray:
    """Poses moving at ``speed`` [m/s] along x with a fixed heading [rad]."""
    t = np.arange(steps + 1) * DT
    return np.column_stack([speed * t, np.zeros_like(t), np.full_like(t, heading)])


def test_forward_speed_is_the_speed_along_the_heading():
    assert direction.forward_speed(line(0.5, 0.0), DT) == pytest.approx(np.full(100, 0.5))
    assert direction.forward_speed(line(0.5, math.pi), DT) == pytest.approx(np.full(100, -0.5))
    assert direction.forward_speed(line(0.5, math.pi / 2), DT) == pytest.approx(np.zeros(100), abs=1e-12)


def test_reverse_fraction_counts_the_steps_against_the_reference():
    reference = line(1.0, 0.0)
    assert direction.reverse_fraction(line(1.0, 0.0), reference, DT) == 0.0
    assert direction.reverse_fraction(line(1.0, math.pi), reference, DT) == 1.0  # same path, driven backwards
    half = line(1.0, 0.0)
    half[50:, 2] = math.pi  # turned around halfway, still moving along +x: steps 50 … 99 are backwards
    assert direction.reverse_fraction(half, reference, DT) == pytest.approx(0.5)
    assert math.isnan(direction.reverse_fraction(line(1.0, 0.0), line(0.0, 0.0), DT))  # a standing reference


@pytest.mark.parametrize(
    ("reverse", "heading", "wrong"),
    [(0.0, 0.0, False), (0.51, 0.0, True), (0.5, 0.0, False), (0.0, 2.4, True), (0.0, -3.1, True),
     (0.0, 2.3, False), (math.nan, 0.1, False), (math.nan, math.pi, True)],
)  # fmt: skip
def test_the_wrong_way_rule(reverse, heading, wrong):
    assert direction.is_wrong_way(reverse, heading) is wrong


def test_row_flags():
    assert direction.row_flags([{"wrong_way": 0.0}, {"wrong_way": 0.0}]) == {"wrong_way_rate": 0.0, "wrong_way": False}
    assert direction.row_flags([{"wrong_way": 1.0}, {"wrong_way": 0.0}]) == {"wrong_way_rate": 0.5, "wrong_way": True}


# The gains `mobile-envs tune` found for the dynamic law on the tricycle when its objective read position
# only (agents/tuned_gains.yml before issue 19): the seed circle at ~1 mm, driven backwards.
OLD_TRICYCLE_DYNAMIC = {"kp": 395.0, "kd": 25.13}


def test_the_benchmark_flags_a_law_that_tracks_the_circle_in_reverse(monkeypatch):
    import agents

    original = agents.tuned_gains  # the benchmark's tuned rows read their gains here

    def old_tuned(robot, law):
        return dict(OLD_TRICYCLE_DYNAMIC) if (robot, law) == ("tricycle", "dynamic") else original(robot, law)

    monkeypatch.setattr(agents, "tuned_gains", old_tuned)
    result = run_benchmark(1, [scenario("seed-circle")], ["dynamic", "dynamic (tuned)"], ["tricycle"],
                           episode_seconds=10.0)  # fmt: skip
    rows = {row["controller"]: row for row in result["rows"]}
    backwards, report = rows["dynamic (tuned)"], rows["dynamic"]
    assert backwards["reverse_fraction"] > 0.9 and backwards["wrong_way"] and backwards["wrong_way_rate"] == 1.0
    assert abs(backwards["final_heading_error"]) > 3.0
    assert backwards["rms_position_error"] < report["rms_position_error"]  # position alone would rank it first
    assert report["reverse_fraction"] == 0.0 and not report["wrong_way"]
    table = render_leaderboard(result["rows"])
    assert f"{backwards['rms_position_error']:.4f} {direction.WRONG_WAY_MARK}" in table
    assert f"**{report['rms_position_error']:.4f}**" in table  # the best among the rows driven the right way
    assert direction.WRONG_WAY_NOTE in table


def test_robustness_never_bolds_or_compares_with_a_wrong_way_row():
    from baselines import robustness

    def row(controller, cvar, wrong):
        return {"robot": "tricycle", "axis": "plant_scale", "value": 0.0, "controller": controller,
                "rms_position_error": cvar, "cvar_rms_position_error": cvar, "failure_rate": 0.0,
                "rms_heading_error": 3.1 if wrong else 0.1, "wrong_way": wrong,
                "wrong_way_rate": float(wrong)}  # fmt: skip

    rows = [row("dynamic", 0.001, True), row("lyapunov", 0.02, False), row("ppo", 0.01, False)]
    table = robustness.render_tables(rows)
    assert f"dynamic {direction.WRONG_WAY_MARK}" in table and "**0.0010**" not in table
    assert "**0.0100**" in table and direction.WRONG_WAY_NOTE in table
    (check,) = robustness.target_check(rows)
    assert check["best_controller"] == "lyapunov" and check["met"]  # not the backwards 1 mm row
