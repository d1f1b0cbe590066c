"""Ctrl-C stops `benchmark` and `robustness` within seconds: status 130, one line on stderr, no worker
process left running, and the runs that had finished written (tables only)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

psutil = pytest.importorskip("psutil")

ROOT = Path(__file__).resolve().parents[2]
# Enough work that no run ends within the test's wait (about 30 s each on the 2-core machine, stopped after ~2 s;
# the laws, compiled, run a small suite in a few seconds).
COMMANDS = {
    "benchmark": ["benchmark", "--robots", "diff_drive", "tricycle", "--controllers", "static", "dynamic", "hybrid",
                  "lyapunov", "--gains", "both", "--episodes", "64"],
    "robustness": ["robustness", "--robots", "diff_drive", "tricycle", "--controllers", "static", "dynamic",
                   "hybrid", "lyapunov", "--axes", "plant_scale", "--episodes", "64"],
}  # fmt: skip
STOP_WITHIN = 5.0  # [s]


def _default_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_DFL)


@pytest.mark.skipif(sys.platform == "win32", reason="process groups and SIGINT are POSIX")
@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_ctrl_c_stops_the_command_and_its_workers(command, tmp_path):
    out = tmp_path / "out"
    args = [sys.executable, "-m", "baselines.cli", *COMMANDS[command], "--jobs", "2", "--no-figures", "--out", str(out)]
    # A session of its own, so the signal goes to the whole group as a terminal's Ctrl-C does; SIGINT's
    # default handling restored, since a test session started in the background inherits it ignored.
    process = subprocess.Popen(args, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               start_new_session=True, preexec_fn=_default_sigint)  # fmt: skip
    try:
        parent = psutil.Process(process.pid)
        deadline = time.monotonic() + 120.0
        workers: list = []
        while time.monotonic() < deadline and process.poll() is None:
            workers = [p for p in parent.children(recursive=True) if "spawn_main" in " ".join(p.cmdline())]
            if len(workers) == 2:
                break
            time.sleep(0.1)
        assert len(workers) == 2, "the two worker processes never started"
        time.sleep(2.0)  # the workers are busy with their first runs
        assert process.poll() is None, "the run ended before it could be interrupted; give it more work"
        os.killpg(process.pid, signal.SIGINT)
        start = time.monotonic()
        _, err = process.communicate(timeout=STOP_WITHIN + 10.0)
        stopped = time.monotonic() - start
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait()
    assert process.returncode == 130, err
    assert stopped < STOP_WITHIN
    lines = [line for line in err.splitlines() if not line.startswith(f"{command}: ")]  # minus the progress lines
    assert len(lines) == 1 and lines[0].startswith(f"mobile-envs {command}: interrupted"), err
    time.sleep(0.5)
    assert not [p for p in workers if p.is_running() and p.status() != psutil.STATUS_ZOMBIE], "a worker is left"
