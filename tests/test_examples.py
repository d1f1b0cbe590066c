"""Every script of examples/ runs as a user runs it (its own process, from the repository's root) and
prints what it says; a script needing a missing extra is skipped."""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = sorted((ROOT / "examples").glob("*.py"))
NEEDS = {"jax_rollout.py": "jax"}  # the extra a script needs beyond gymnasium and numpy


def test_there_are_examples():
    assert {path.name for path in EXAMPLES} >= {"controller.py", "vector_env.py", "jax_rollout.py", "wheel_table.py"}


@pytest.mark.parametrize("script", EXAMPLES, ids=[path.name for path in EXAMPLES])
def test_the_example_runs(script):
    module = NEEDS.get(script.name)
    if module and importlib.util.find_spec(module) is None:
        pytest.skip(f"{script.name} needs {module}")
    done = subprocess.run([sys.executable, str(script)], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.strip(), f"{script.name} printed nothing"
    assert "Traceback" not in done.stderr
