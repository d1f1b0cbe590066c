"""``mobile-envs tune --gains-file``: merging an entry keeps the others, for a robot the file does not hold yet too."""

from __future__ import annotations

from agents.gains import load_tuned_entries
from baselines.tune import merge_entry


def test_merging_adds_a_new_robot_and_keeps_every_other_entry(tmp_path):
    path = tmp_path / "tuned_gains.yml"
    merge_entry(path, "tricycle", "static", {"gains": {"kp": 7.0, "d": 0.2}})
    merge_entry(path, "omni", "lyapunov", {"gains": {"kx": 1.0, "ky": 2.0, "ktheta": 3.0}})
    merge_entry(path, "omni", "static", {"gains": {"kp": 20.0, "d": 0.05}})
    entries = load_tuned_entries(path)
    assert entries["tricycle"]["static"]["gains"] == {"kp": 7.0, "d": 0.2}
    assert entries["omni"]["lyapunov"]["gains"] == {"kx": 1.0, "ky": 2.0, "ktheta": 3.0}
    assert entries["omni"]["static"]["gains"] == {"kp": 20.0, "d": 0.05}
