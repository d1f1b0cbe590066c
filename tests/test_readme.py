"""The README's quick start runs as written."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"


def test_quick_start_runs(capsys):
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), re.S)
    assert blocks, "the README has no python block"
    exec(compile(blocks[0], "README.md", "exec"), {})
    printed = capsys.readouterr().out.splitlines()
    assert float(printed[-1]) == pytest.approx(0.0320, abs=5e-5)  # the number the README states


def test_every_python_block_runs():
    """The JAX example (and any later block) runs as written too; a block needing a missing extra is skipped."""
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), re.S)
    for block in blocks[1:]:
        if "jax" in block:
            pytest.importorskip("jax", reason="the jax extra is not installed")
        namespace: dict = {}
        exec(compile(block, "README.md", "exec"), namespace)
        if "obs" in namespace and "jax" in block:
            assert namespace["obs"].shape == (4096, 12) and bool(namespace["reward"].min() > -0.05)
