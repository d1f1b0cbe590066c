"""The README as a newcomer meets it: short, its python blocks run as written, and its results table is
the one ``tools/readme_table.py`` generates from ``docs/benchmark/metrics.json``."""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"


def python_blocks() -> list[str]:
    return re.findall(r"```python\n(.*?)```", README.read_text(), re.S)


def load_tool(name: str):
    spec = importlib.util.spec_from_file_location(name, ROOT / "tools" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_readme_is_at_most_200_lines():
    assert len(README.read_text().splitlines()) <= 200


def test_the_minimal_example_needs_only_gymnasium_and_numpy():
    minimal = python_blocks()[0]
    assert len(minimal.strip().splitlines()) == 3
    imported = set(re.findall(r"^\s*(?:import|from)\s+([\w.]+)", minimal, re.M)) | set(
        re.findall(r"import [\w., ]*?,\s*(\w+)", minimal)
    )
    assert imported <= {"gymnasium", "mobile_envs", "numpy"}, imported
    namespace: dict = {}
    exec(compile(minimal, "README.md", "exec"), namespace)
    assert namespace["obs"].shape == (12,)


def stated_number(block: str) -> tuple[float, float]:
    """The number the block's print line states in its comment (``# 0.03 m: ...``) and half a unit of
    its last written digit: the README's number is right to the digits it writes."""
    line = next(line for line in block.splitlines() if line.startswith("print(") and "#" in line)
    text = re.search(r"#\s*([0-9]+\.([0-9]+))", line)
    assert text, f"no stated number in {line!r}"
    return float(text.group(1)), 0.5 * 10.0 ** -len(text.group(2))


def test_quick_start_runs(capsys):
    quick = next(block for block in python_blocks() if "make_controller" in block)
    exec(compile(quick, "README.md", "exec"), {})
    printed = capsys.readouterr().out.splitlines()
    value, tolerance = stated_number(quick)
    assert float(printed[-1]) == pytest.approx(value, abs=tolerance)  # the number the README states


def test_the_stated_number_rule_can_fail():
    assert stated_number("print(x)  # 0.0320 m: text") == (0.032, pytest.approx(5e-5))
    assert abs(0.0331 - stated_number("print(x)  # 0.0320 m")[0]) > stated_number("print(x)  # 0.0320 m")[1]


def test_the_results_table_is_the_generated_one():
    tool = load_tool("readme_table")
    text = README.read_text()
    assert tool.with_table(text, tool.headline_table(tool.load_metrics())) == text, (
        "README.md's headline table is stale: run `python tools/readme_table.py`"
    )


def test_the_table_ranks_no_wrong_way_row_and_marks_it():
    tool = load_tool("readme_table")
    row = {"robot": "tricycle", "scenario": "seed-circle", "episodes": 1, "terminated": 0.0}
    rows = [
        {**row, "controller": "dynamic (tuned)", "rms_position_error": 0.001, "wrong_way": True},
        {**row, "controller": "mpc", "rms_position_error": 0.007, "wrong_way": False},
        {**row, "controller": "ppo", "rms_position_error": 0.04, "wrong_way": False},
    ]
    table = tool.headline_table({"rows": rows})
    assert "mpc 0.0070 / 0.0400" in table and "dynamic (tuned)" not in table
    assert "† wrong way" in table
    rows[0]["wrong_way"] = False
    assert "dynamic (tuned) 0.0010 / 0.0400" in tool.headline_table({"rows": rows})


def test_the_two_setup_commands_are_what_ci_runs():
    text = README.read_text()
    setup = text.split("## Set-up: two commands", 1)[1].split("\n## ", 1)[0]
    commands = re.findall(r"```bash\n(.*?)\n```", setup, re.S)[:2]
    assert commands[0].endswith("mobile-envs benchmark") and commands[1].endswith("python -m pytest")
    ci = (ROOT / ".ci" / "run").read_text()
    install, test = commands[1].split(" && ")[1:]
    assert install in ci and test in ci
