"""The ``mobile-envs`` command line: every sub-command parses, and parsing imports no heavy library."""

from __future__ import annotations

import subprocess
import sys

import pytest

from baselines.cli import COMMANDS, main


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_every_sub_command_has_help(command, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main([command, "--help"])
    assert exit_info.value.code == 0
    assert "usage: mobile-envs" in capsys.readouterr().out


def test_building_the_parser_imports_neither_torch_nor_plotting():
    code = (
        "import sys; from baselines.cli import build_parser; build_parser(); "
        "print(sorted(m for m in ('torch', 'stable_baselines3', 'matplotlib', 'pygame') if m in sys.modules))"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert result.stdout.strip() == "[]"


def test_unknown_command_is_refused(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["fly"])
    assert exit_info.value.code == 2
    assert "invalid choice: 'fly'" in capsys.readouterr().err
