"""``mobile-envs bench`` runs end to end and reports positive finite numbers (no timing assertions)."""

from __future__ import annotations

import json
import math

import pytest

from baselines import bench, cli
from mobile_envs import registry


def test_quick_bench_prints_and_writes_every_number(tmp_path, capsys):
    path = tmp_path / "bench.json"
    argv = ["bench", "--quick", "--sizes", "1", "8", "--rounds", "1", "--steps", "10", "--json", str(path)]
    assert cli.main(argv) == 0
    printed = capsys.readouterr().out
    results = json.loads(path.read_text())

    assert set(results) == {"meta", "single", "relative", "vector", "trig", "jax"}
    assert set(results["single"]) == set(results["vector"]) == set(registry.ROBOT_NAMES)  # all six ids
    assert {(row["robot"], row["over"]) for row in results["relative"]} == {
        *((robot, "diff_drive") for robot in registry.ROBOT_NAMES if robot != "diff_drive"),
        ("wheeled", "tricycle"),
    }
    for row in results["relative"]:
        ratio = results["single"][row["robot"]]["ours_us"] / results["single"][row["over"]]["ours_us"]
        assert row["ratio"] == pytest.approx(ratio) and row["met"] == (ratio <= row["target"])
    assert results["single"]["diff_drive"]["target"] == 1.0 and results["single"]["tricycle"]["target"] == 1.3
    for robot, row in results["single"].items():
        assert bench.ROBOT_ENV_IDS[robot] in printed
        for key in ("ours_us", "reference_us", "ratio"):
            assert math.isfinite(row[key]) and row[key] > 0
        printed_row = next(line for line in printed.splitlines() if line.startswith(bench.ROBOT_ENV_IDS[robot]))
        assert printed_row.split()[-1] == ("yes" if row["met"] else "NO")  # the table says what the JSON says
        assert float(printed_row.split()[1]) == pytest.approx(row["ours_us"], abs=0.05)
    for dtypes in results["vector"].values():
        assert set(dtypes) == {"float64", "float32"}
        for sizes in dtypes.values():
            assert set(sizes) == {"1", "8"}
            for n, row in sizes.items():
                assert row["num_envs"] == int(n) and row["calls"] == 10
                for key in ("ours_steps_per_s", "reference_steps_per_s", "ratio"):
                    assert math.isfinite(row[key]) and row[key] > 0
                assert row["met"] is None  # the target is stated at N = 4096 only
    if results["jax"]:  # with the jax extra: its rows at the same sizes, and the device
        assert "cpu" in results["jax"]["device"].lower() or "gpu" in results["jax"]["device"].lower()
        for robot in registry.ROBOT_NAMES:
            if "skipped" in results["jax"][robot]:
                continue
            assert set(results["jax"][robot]) == {"1", "8"}
            assert all(row["ours_steps_per_s"] > 0 and row["met"] is None for row in results["jax"][robot].values())
        assert "JAX env" in printed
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


def test_single_row_known_answers():
    # ours 100 µs vs Pendulum 400 µs: a quarter of its time, within the 1.0x target
    row = bench.single_row(1e-4, 4e-4)
    assert row["ours_us"] == pytest.approx(100.0) and row["reference_us"] == pytest.approx(400.0)
    assert row["ratio"] == pytest.approx(0.25) and row["met"] is True
    # 500 µs vs 400 µs: 1.25x, slower than a 1.0x target allows, within the default 1.3x
    row = bench.single_row(5e-4, 4e-4, 1.0)
    assert row["ratio"] == pytest.approx(1.25) and row["met"] is False and row["target"] == 1.0
    assert bench.single_row(5e-4, 4e-4)["met"] is True and bench.single_row(5e-4, 4e-4)["target"] == 1.3
    assert bench.single_row(4e-4, 4e-4, 1.0)["met"] is True  # exactly on the target counts as met


def test_relative_rows_compare_with_diff_drive_and_wheeled_with_tricycle():
    single = {name: {"ours_us": us} for name, us in (("diff_drive", 10.0), ("tricycle", 14.0), ("wheeled", 16.0))}
    rows = {(row["robot"], row["over"]): row for row in bench.relative_rows(single)}
    assert set(rows) == {("tricycle", "diff_drive"), ("wheeled", "diff_drive"), ("wheeled", "tricycle")}
    assert rows[("tricycle", "diff_drive")]["ratio"] == pytest.approx(1.4) and rows[("tricycle", "diff_drive")]["met"]
    assert rows[("wheeled", "diff_drive")]["met"] is False  # 1.6x > 1.5x
    assert rows[("wheeled", "tricycle")]["ratio"] == pytest.approx(16 / 14) and not rows[("wheeled", "tricycle")]["met"]


def test_vector_row_known_answers():
    # N = 4096 at 1 ms per call = 4.096e6 sub-env steps/s; CartPole at 4 ms per call = 1.024e6: 4x, met
    row = bench.vector_row(4096, 100, 1e-3, 4e-3, 2.0, 4096)
    assert row["ours_steps_per_s"] == pytest.approx(4.096e6) and row["reference_steps_per_s"] == pytest.approx(1.024e6)
    assert row["ratio"] == pytest.approx(4.0) and row["met"] is True and row["target"] == 2.0
    # 1.5x at N = 4096 misses a 2x target and meets a 1x one; at another N there is no target
    assert bench.vector_row(4096, 100, 2e-3, 3e-3, 2.0, 4096)["met"] is False
    assert bench.vector_row(4096, 100, 2e-3, 3e-3, 1.0, 4096)["met"] is True
    row = bench.vector_row(256, 100, 2e-3, 3e-3, 2.0, 4096)
    assert row["met"] is None and row["target"] is None and row["ratio"] == pytest.approx(1.5)


def test_timed_steps_measures_the_steps():
    import time

    seconds = bench.timed_steps(lambda _: time.sleep(0.002), range(10))
    assert seconds >= 0.02  # at least the sleeps (a lower bound: no flaky upper bound on a busy machine)
