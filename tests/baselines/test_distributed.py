"""--ray-address: the benchmark's tables on a local 2-CPU Ray runtime equal the local run's, a cell that
raises is reported and the others kept, a tuning study on Ray records every trial, bad addresses are
a one-line error in bounded time, and without the flag nothing of Ray is imported."""

from __future__ import annotations

import json
import socket
import subprocess
import sys
import time

import pytest

from baselines import benchmark, distributed
from baselines.cli import main
from baselines.robots import BENCHMARK_ROBOTS
from baselines.scenarios import SUITE, Scenario
from mobile_envs import ROBOT_ENV_IDS

DD = ROBOT_ENV_IDS["diff_drive"]
SMALL_SUITE = [s for s in SUITE if s.name in ("seed-circle+10%", "random")]
LABELS = ["hybrid", "lyapunov (tuned)", "ppo"]
BENCH = {"episodes": 2, "controllers": LABELS, "episode_seconds": 2.0}


@pytest.fixture(scope="module")
def ray_runtime():
    """One local Ray runtime of 2 CPUs for the module; the code under test reuses it (``executor``)."""
    ray = pytest.importorskip("ray")
    ray.init(address="local", num_cpus=2, include_dashboard=False, logging_level="warning")
    yield ray
    ray.shutdown()


def strip(rows):
    return json.loads(json.dumps(rows, default=float))


def test_benchmark_on_ray_equals_the_local_run_and_keeps_the_cells_of_a_failed_task(ray_runtime):
    local = benchmark.run_benchmark(suite=SMALL_SUITE, **BENCH)
    broken = Scenario("broken", {"trajectory": "no-such-reference"})
    remote = benchmark.run_benchmark(suite=[*SMALL_SUITE, broken], ray_address="local", **BENCH)
    assert local["failures"] == []
    # one task per robot x scenario x controller; the failed ones are named, the others' rows kept
    assert [f["cell"] for f in remote["failures"]] == sorted(
        f"{robot} / broken / {label}"
        for robot in BENCHMARK_ROBOTS
        for label in benchmark.controllers_for(robot, LABELS)
    )
    assert all(f["error"].startswith("ValueError: trajectory must be one of") for f in remote["failures"])
    assert strip(remote["rows"]) == strip(local["rows"])  # every metric of every episode, bit for bit
    assert benchmark.render_leaderboard(remote["rows"]) == benchmark.render_leaderboard(local["rows"])
    assert remote["figures"].keys() == local["figures"].keys()


def test_a_tuning_study_on_ray_records_every_trial(ray_runtime, tmp_path):
    import optuna

    from baselines import tune
    from baselines.ppo_config import training_env_kwargs

    args = ["tune", "--controller", "lyapunov", "--env", DD, "--trials", "6", "--out", str(tmp_path),
            "--episodes", "4", "--episode-seconds", "2", "--held-out", "2", "--ray-address", "local"]
    assert main(args) == 0
    study = optuna.load_study(study_name="diff_drive-lyapunov", storage=f"sqlite:///{tmp_path / 'study.db'}")
    states = [t.state.name for t in study.trials]
    assert len(states) == 6 and set(states) <= {"COMPLETE", "PRUNED"}
    kwargs = {**training_env_kwargs(DD), "episode_seconds": 2.0}
    for trial in study.trials:  # each recorded value is the objective of its gains, wherever it ran
        if trial.state.name == "COMPLETE":
            scores = tune.episode_scores(DD, "lyapunov", trial.params, kwargs, (0, 1, 2, 3))
            expected = tune.objective_value(scores, "mean")
            assert trial.value == pytest.approx(expected, rel=1e-12)
    assert (tmp_path / "tuned_gains.yml").is_file()


@pytest.mark.parametrize("command", ["benchmark", "tune"])
def test_nothing_listening_at_the_address_is_a_one_line_error_within_seconds(command, capsys, tmp_path):
    if command == "tune":
        extra = ["--controller", "lyapunov", "--env", DD, "--trials", "1", "--out", str(tmp_path)]
    else:
        extra = ["--quick", "--no-figures", "--no-progress", "--out", str(tmp_path)]
    start = time.perf_counter()
    assert main([command, *extra, "--ray-address", "127.0.0.1:9"]) == 2
    assert time.perf_counter() - start < distributed.PROBE_TIMEOUT + 5.0
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "--ray-address 127.0.0.1:9: nothing answers at 127.0.0.1:9" in err


def test_a_port_that_answers_but_is_not_ray_is_an_error_within_the_connect_timeout(monkeypatch, capsys, tmp_path):
    pytest.importorskip("ray")
    monkeypatch.setattr(distributed, "CONNECT_TIMEOUT", 4.0)
    with socket.socket() as server:  # accepts TCP connections (backlog) and never speaks gRPC
        server.bind(("127.0.0.1", 0))
        server.listen(8)
        port = server.getsockname()[1]
        start = time.perf_counter()
        address = f"127.0.0.1:{port}"
        status = main(["benchmark", "--quick", "--no-figures", "--out", str(tmp_path), "--ray-address", address])
        elapsed = time.perf_counter() - start
    assert status == 2 and elapsed < 4.0 + 5.0
    assert "no Ray cluster accepted a connection within 4 s" in capsys.readouterr().err


def test_a_malformed_address_is_refused(capsys, tmp_path):
    assert main(["benchmark", "--quick", "--out", str(tmp_path), "--ray-address", "http://head"]) == 2
    expected = "--ray-address must be local, auto, HOST:PORT or ray://HOST:PORT, got 'http://head'"
    assert expected in capsys.readouterr().err


def test_asking_for_ray_without_it_names_the_pip_command(monkeypatch, capsys, tmp_path):
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray raises ImportError
    assert main(["benchmark", "--quick", "--out", str(tmp_path), "--ray-address", "local"]) == 2
    assert 'pip install "mobile-envs[distributed]"' in capsys.readouterr().err


def test_without_the_flag_nothing_of_ray_is_imported(tmp_path):
    code = (
        "import sys\n"
        "from baselines.cli import main\n"
        f"assert main(['tune', '--controller', 'static', '--env', '{DD}', '--trials', '2', '--out', r'{tmp_path}',"
        " '--episodes', '2', '--episode-seconds', '1', '--held-out', '1']) == 0\n"
        f"assert main(['benchmark', '--quick', '--robots', 'diff_drive', '--controllers', 'static', '--no-figures',"
        f" '--no-progress', '--out', r'{tmp_path / 'bench'}']) == 0\n"
        "print(sorted(m for m in sys.modules if m == 'ray' or m.startswith('ray.')))\n"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert result.stdout.strip().splitlines()[-1] == "[]"
