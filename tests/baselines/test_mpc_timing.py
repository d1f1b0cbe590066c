"""``mobile-envs mpc-timing``: every type by default, the paired DiffDrive-v0 reference, the summary table."""

from __future__ import annotations

import importlib.util
import json
import math

import pytest

from baselines.cli import main
from baselines.mpc_timing import _TimedPolicy, time_robot
from baselines.robots import BENCHMARK_ROBOTS

pytestmark = pytest.mark.skipif(
    importlib.util.find_spec("casadi") is None, reason='MPC needs CasADi (pip install "mobile-envs[mpc]")'
)


def test_the_default_robots_are_the_five_types(capsys):
    from baselines.cli import build_parser

    args = build_parser().parse_args(["mpc-timing"])
    assert tuple(args.robots) == BENCHMARK_ROBOTS


def test_a_short_run_reports_the_solves_the_ratio_and_the_direction():
    row = time_robot("double_steer", episode_seconds=0.5)
    assert row["settings"]["horizon"] == 10 and row["settings"]["step"] == 0.1  # the (1,2)'s coarse stages
    assert row["solve_ms"]["count"] == 5  # one solve per 0.1 s stage
    assert math.isfinite(row["ratio_to_diff_drive"]) and row["ratio_to_diff_drive"] > 0.0
    assert row["min_speed"] >= -1e-3 and row["failures"] == 0


def test_the_reference_replays_its_own_episode_one_period_per_call():
    """The paired DiffDrive-v0 MPC makes one period of its recorded episode before each timed call."""

    class _Policy:
        def predict(self, observation, state=None, episode_start=None, deterministic=True):
            return observation, state

    class _Reference:
        def __init__(self):
            self.seen = []

        def predict(self, observation, state=None):
            self.seen.append(observation)
            return observation, len(self.seen)

    reference = _Reference()
    timed = _TimedPolicy(_Policy(), reference, [10, 11, 12])
    for k in range(5):
        timed.predict(k)
    assert reference.seen == [10, 11, 12] and len(timed.times) == 5  # then it stops: the episode has run out


def test_the_command_prints_a_summary_and_writes_the_json(tmp_path, capsys):
    path = tmp_path / "timing.json"
    assert main(["mpc-timing", "--robots", "omni", "--episode-seconds", "0.2", "--json", str(path)]) == 0
    out = capsys.readouterr().out
    assert "summary: robot, median solve [ms], x DiffDrive-v0" in out and "omni" in out
    (row,) = json.loads(path.read_text())["results"]
    assert row["robot"] == "omni" and row["settings"]["mode"] == "actions"
