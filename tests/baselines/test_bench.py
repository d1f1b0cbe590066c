"""``mobile-envs bench`` runs end to end and reports positive finite numbers (no timing assertions)."""

from __future__ import annotations

import json
import math

import pytest

from baselines import bench, cli


def test_quick_bench_prints_and_writes_every_number(tmp_path, capsys):
    path = tmp_path / "bench.json"
    argv = ["bench", "--quick", "--sizes", "1", "8", "--rounds", "1", "--steps", "10", "--json", str(path)]
    assert cli.main(argv) == 0
    printed = capsys.readouterr().out
    results = json.loads(path.read_text())

    assert set(results) == {"meta", "single", "vector", "trig"}
    assert set(results["single"]) == set(results["vector"]) == {"diff_drive", "tricycle"}
    for robot, row in results["single"].items():
        assert bench.ROBOT_ENV_IDS[robot] in printed
        for key in ("ours_us", "reference_us", "ratio"):
            assert math.isfinite(row[key]) and row[key] > 0
        assert row["ratio"] == pytest.approx(row["ours_us"] / row["reference_us"])
        assert row["target"] == bench.SINGLE_TARGET and row["met"] == (row["ratio"] <= bench.SINGLE_TARGET)
    for sizes in results["vector"].values():
        assert set(sizes) == {"1", "8"}
        for n, row in sizes.items():
            assert row["num_envs"] == int(n) and row["calls"] == 10
            for key in ("ours_steps_per_s", "reference_steps_per_s", "ratio"):
                assert math.isfinite(row[key]) and row[key] > 0
            assert row["ratio"] == pytest.approx(row["ours_steps_per_s"] / row["reference_steps_per_s"])
            assert row["met"] is None  # the target is stated at N = 4096 only
    for name in ("sin", "cos"):
        assert all(math.isfinite(v) and v > 0 for v in results["trig"][name].values())
    assert "Pendulum" in printed and "CartPole" in printed and "np.sin" in printed


def test_vector_calls_shrink_with_the_batch():
    assert bench.vector_calls(1, 2000) == 2000
    assert bench.vector_calls(65536, 2000) == bench.VECTOR_STEP_BUDGET // 65536
    assert bench.vector_calls(10**9, 2000) == 5


def test_interleaved_median_alternates_and_takes_the_median():
    calls = []

    def run(name, values):
        values = iter(values)

        def function():
            calls.append(name)
            return next(values)

        return function

    reference, ours = bench.interleaved_median(run("r", [3.0, 1.0, 2.0]), run("o", [9.0, 7.0, 8.0]), rounds=3)
    assert (reference, ours) == (2.0, 8.0)
    assert calls == ["r", "o", "o", "r", "r", "o"]


def test_bad_counts_are_refused():
    with pytest.raises(ValueError, match="--rounds"):
        cli.main(["bench", "--rounds", "0"])
    with pytest.raises(ValueError, match="--sizes"):
        cli.main(["bench", "--sizes", "0"])
