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


def test_top_level_help_is_user_text(capsys):
    with pytest.raises(SystemExit):
        main(["--help"])
    out = capsys.readouterr().out
    assert "``" not in out and "sub-command module" not in out
    assert "examples:" in out and "mobile-envs evaluate --controller lyapunov" in out
    for command in COMMANDS:
        assert command in out


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_every_option_has_help_and_no_rest_markup(command, capsys):
    with pytest.raises(SystemExit):
        main([command, "--help"])
    out = capsys.readouterr().out
    assert "``" not in out
    parser = __import__("baselines.cli", fromlist=["build_parser"]).build_parser()
    sub = parser._subparsers._group_actions[0].choices[command]
    for action in sub._actions:
        assert action.help, f"{command} {action.option_strings} has no help"


def test_trajectory_help_lists_the_names(capsys):
    import mobile_envs

    with pytest.raises(SystemExit):
        main(["evaluate", "--help"])
    out = " ".join(capsys.readouterr().out.split())
    for name in mobile_envs.REFERENCES:
        assert name in out


def _empty_zip(tmp_path):
    path = tmp_path / "empty.zip"
    path.write_bytes(b"")
    return str(path)


def _truncated_zip(tmp_path):
    from baselines.ppo_agent import pretrained_path

    content = pretrained_path("tricycle").read_bytes()
    path = tmp_path / "truncated.zip"
    path.write_bytes(content[: len(content) // 3])
    return str(path)


def _wheel_table(tmp_path):
    """The differential drive's table (two fixed driven wheels and a castor) as a YAML file."""
    path = tmp_path / "table.yml"
    path.write_text(
        "- {kind: fixed, ell: 0.2, alpha: 1.5707963267948966, radius: 0.05, driven: true, name: 1f}\n"
        "- {kind: fixed, ell: 0.2, alpha: -1.5707963267948966, radius: 0.05, beta: 3.141592653589793, driven: true, "
        "name: 2f}\n"
        "- {kind: castor, ell: 0.2, alpha: 3.141592653589793, radius: 0.025, d: 0.05, name: 3c}\n"
    )
    return str(path)


# (argv with {tmp} for a temporary folder and {empty}/{truncated} for damaged zips, words of the message)
USER_ERRORS = [
    (["bench", "--sizes", "0"], "--sizes must be an integer >= 1, got 0"),
    (["bench", "--steps", "0"], "--steps must be an integer >= 1, got 0"),
    (["bench", "--rounds", "0"], "--rounds must be an integer >= 1, got 0"),
    (["benchmark", "--episodes", "0", "--no-figures"], "--episodes must be an integer in [1, 256], got 0"),
    (["benchmark", "--episodes", "10000000", "--no-figures"],
     "--episodes must be an integer in [1, 256], got 10,000,000"),
    (["benchmark", "--jobs", "0", "--no-figures"], "--jobs must be an integer in [1, 256], got 0"),
    (["robustness", "--episodes", "100000", "--no-figures"], "--episodes must be an integer in [1, 256]"),
    (["evaluate", "--episodes", "100000000", "--vector"],
     "--episodes must be an integer in [1, 1,000], got 100,000,000"),
    (["evaluate", "--episodes", "1000", "--episode-seconds", "100"],
     "--episodes 1,000 of 10,000 steps each would record"),
    (["tune", "--controller", "lyapunov", "--env", "mobile_envs/DiffDrive-v0", "--trials", "1000000", "--out",
      "{tmp}/t"],
     "--trials must be an integer in [1, 100,000], got 1,000,000"),
    (["train", "--env", "mobile_envs/DiffDrive-v0", "--out", "{tmp}/r", "--n-envs", "100000"],
     "--n-envs must be an integer in [1, 1,024], got 100,000"),
    # a file where a folder is wanted, and a folder where a file is
    (["benchmark", "--out", "{file}", "--no-figures"], "--out {file}: exists and is not a folder"),
    (["benchmark", "--out", "{file}/sub", "--no-figures"], "is a file, so the folder cannot be made there"),
    (["robustness", "--out", "{file}", "--no-figures"], "--out {file}: exists and is not a folder"),
    (["train", "--env", "mobile_envs/DiffDrive-v0", "--out", "{file}"], "--out {file}: exists and is not a folder"),
    (["tune", "--controller", "lyapunov", "--env", "mobile_envs/DiffDrive-v0", "--out", "{file}"],
     "--out {file}: exists and is not a folder"),
    (["evaluate", "--json", "{tmp}"], "--json {tmp}: is a folder; give a file name"),
    (["evaluate", "--json", "{file}/out.json"], "is a file, so the folder cannot be made there"),
    # a controller that drives none of the robots: evaluate's and tune's message
    (["benchmark", "--controllers", "dynamic", "--robots", "omni", "--no-figures"],
     "the 'dynamic' law does not drive the omni robot; the controllers that do are"),
    (["robustness", "--controllers", "dynamic", "--robots", "omni", "--no-figures"],
     "the 'dynamic' law does not drive the omni robot; the controllers that do are"),
    (["benchmark", "--controllers", "stanley", "--robots", "omni", "diff_drive", "--no-figures"],
     "the 'stanley' law drives none of the robots ['omni', 'diff_drive']"),
    (["evaluate", "--env", "mobile_envs/Omni-v0", "--controller", "dynamic"],
     "the 'dynamic' law does not drive the omni robot"),
    # Wheeled-v0, the user's own robot: what to do
    (["evaluate", "--env", "mobile_envs/Wheeled-v0", "--controller", "ppo"],
     "no PPO agent is shipped for mobile_envs/Wheeled-v0"),
    (["train", "--env", "mobile_envs/Wheeled-v0", "--out", "{tmp}/w"],
     "no hyperparameter file is shipped for mobile_envs/Wheeled-v0"),
    (["evaluate", "--env", "mobile_envs/Wheeled-v0", "--wheel-table", "{tmp}/none.yml"], "--wheel-table"),
    (["evaluate", "--env", "mobile_envs/Wheeled-v0", "--wheel-table", "{file}"], "must hold a list of wheels"),
    (["evaluate", "--env", "mobile_envs/DiffDrive-v0", "--wheel-table", "{table}"],
     "wheel_table is a keyword of mobile_envs/Wheeled-v0"),
    (["evaluate", "--controller", "ppo", "--gains", "tuned"], "the ppo controller has no gains"),
    (["evaluate", "--controller", "ppo", "--model", "{empty}"], "is empty (0 bytes)"),
    (["evaluate", "--controller", "ppo", "--model", "{truncated}"], "truncated, or not a stable-baselines3"),
    (["evaluate", "--controller", "ppo", "--model", "{tmp}"], "is a directory; give the .zip file"),
    (["evaluate", "--model-error", "0.7"], "model_error"),
    (["train", "--timesteps", "10"], "give --env and --out, or --resume DIR"),
    (["train", "--env", "mobile_envs/DiffDrive-v0", "--out", "{tmp}/r", "--timesteps", "0"],
     "--timesteps must be an integer in [1, 10,000,000,000], got 0"),
]


@pytest.mark.parametrize(("argv", "message"), USER_ERRORS, ids=[" ".join(a) for a, _ in USER_ERRORS])
def test_a_user_error_is_one_line_and_status_2(tmp_path, capsys, argv, message):
    (tmp_path / "file.txt").write_text("not a folder\n")
    names = {"tmp": str(tmp_path), "empty": _empty_zip(tmp_path), "truncated": _truncated_zip(tmp_path),
             "file": str(tmp_path / "file.txt"), "table": _wheel_table(tmp_path)}  # fmt: skip
    argv = [arg.format(**names) for arg in argv]
    message = message.format(**names)
    assert main(argv) == 2  # returned, not raised: no traceback
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1, captured.err
    assert lines[0].startswith(f"mobile-envs {argv[0]}: error: ") and message in lines[0]
    assert "Traceback" not in captured.out + captured.err


def test_an_unexpected_error_is_not_hidden(monkeypatch):
    """Only user errors become a one-line message; a bug still raises with its traceback."""
    from baselines import bench

    def broken(args):
        raise ZeroDivisionError("a bug")

    monkeypatch.setattr(bench, "run", broken)
    with pytest.raises(ZeroDivisionError):
        main(["bench"])
