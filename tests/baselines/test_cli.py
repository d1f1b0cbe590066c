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
        "- {kind: fixed, ell: 0.2, alpha: -1.5707963267948966, radius: 0.05, gamma: 1.5707963267948966, "
        "driven: true, name: right}\n"
        "- {kind: fixed, ell: 0.2, alpha: 1.5707963267948966, radius: 0.05, gamma: -1.5707963267948966, "
        "driven: true, name: left}\n"
        "- {kind: castor, ell: 0.2, alpha: 3.141592653589793, radius: 0.025, gamma: 3.141592653589793, d: 0.05, "
        "name: castor}\n"
    )
    return str(path)


def _sideways_table(tmp_path):
    """Two driven fixed wheels on the x_m axis rolling along y_m (a (2,0) table whose O_m moves sideways) as YAML."""
    path = tmp_path / "sideways.yml"
    path.write_text(
        "- {kind: fixed, ell: 0.2, alpha: 0.0, radius: 0.05, gamma: 1.5707963267948966, driven: true, name: front}\n"
        "- {kind: fixed, ell: 0.2, alpha: 3.141592653589793, radius: 0.05, gamma: -1.5707963267948966, "
        "driven: true, name: rear}\n"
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
    # a law that does not drive the robot (every law drives the five types: a user's table that only moves sideways)
    (["evaluate", "--env", "mobile_envs/Wheeled-v0", "--wheel-table", "{sideways}", "--controller", "lyapunov"],
     "the 'lyapunov' law does not drive the wheeled robot; the laws that do are ['mpc']"),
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
    (["mpc-timing", "--json", "{tmp}"], "--json {tmp}: is a folder"),
    (["mpc-timing", "--episode-seconds", "1e9"], "--episode-seconds must be in (0, 3600] s"),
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
             "file": str(tmp_path / "file.txt"), "table": _wheel_table(tmp_path),
             "sideways": _sideways_table(tmp_path)}  # fmt: skip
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


def test_version(capsys):
    from baselines.cli import version

    with pytest.raises(SystemExit) as exit_info:
        main(["--version"])
    assert exit_info.value.code == 0
    assert capsys.readouterr().out.strip() == f"mobile-envs {version()}"


def test_a_closed_stdout_ends_quietly():
    """`mobile-envs evaluate ... | head -1`: no BrokenPipeError traceback."""
    command = (f"{sys.executable} -m baselines.cli evaluate --episodes 2 --episode-seconds 1 --no-progress"
               " | head -1")  # fmt: skip
    result = subprocess.run(["bash", "-c", command], capture_output=True, text=True, timeout=120)
    assert result.stdout.startswith("lyapunov, report gains on mobile_envs/DiffDrive-v0")
    assert result.stderr == "", result.stderr


def test_a_failed_json_write_leaves_no_temporary_file(tmp_path):
    from baselines.evaluate import write_json

    (tmp_path / "out.json").mkdir()  # os.replace onto a folder fails
    with pytest.raises(OSError):
        write_json(tmp_path / "out.json", {"a": 1})
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.json"]


def test_evaluate_runs_the_tuned_gains(tmp_path, capsys):
    import json

    from agents import tuned_gains

    common = ["evaluate", "--controller", "lyapunov", "--episode-seconds", "2", "--no-progress"]
    assert main([*common, "--json", str(tmp_path / "report.json")]) == 0
    assert main([*common, "--gains", "tuned", "--json", str(tmp_path / "tuned.json")]) == 0
    out = capsys.readouterr().out
    assert "lyapunov, tuned gains on" in out and "lyapunov, report gains on" in out
    report, tuned = (json.loads((tmp_path / f"{name}.json").read_text()) for name in ("report", "tuned"))
    assert tuned["gains"] == "tuned" and report["gains"] == "report"
    assert tuned["mean"]["rms_position_error"] != report["mean"]["rms_position_error"]
    assert tuned_gains("diff_drive", "lyapunov")  # the gains the tuned run used exist


def test_evaluate_prints_progress_and_keeps_the_episodes(capsys):
    from baselines.evaluate import evaluate

    calls = []
    single, _ = evaluate("mobile_envs/DiffDrive-v0", "lyapunov", 3, seed=4, progress=lambda d, n: calls.append((d, n)),
                         episode_seconds=1.0)  # fmt: skip
    assert calls == [(1, 3), (2, 3), (3, 3)] and [e.seed for e in single] == [4, 5, 6]
    assert main(["evaluate", "--episodes", "3", "--episode-seconds", "1"]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].startswith("evaluate: 3/3 episodes of lyapunov on mobile_envs/DiffDrive-v0")


def test_a_vector_run_in_batches_is_the_same_episodes(monkeypatch):
    import numpy as np

    from baselines import evaluate as module

    whole, _ = module.evaluate("mobile_envs/DiffDrive-v0", "lyapunov", 5, seed=1, vector=True, trajectory="random",
                               episode_seconds=1.0)  # fmt: skip
    monkeypatch.setattr(module, "VECTOR_BATCH", 2)
    batched, _ = module.evaluate("mobile_envs/DiffDrive-v0", "lyapunov", 5, seed=1, vector=True, trajectory="random",
                                 episode_seconds=1.0)  # fmt: skip
    assert [e.seed for e in batched] == [1, 2, 3, 4, 5]
    for a, b in zip(whole, batched, strict=True):
        np.testing.assert_allclose(a.pose, b.pose, rtol=0, atol=1e-12)


def test_evaluate_reads_a_wheel_table_file(tmp_path, capsys):
    """The differential drive's table given to Wheeled-v0 on the command line drives as DiffDrive-v0 does."""
    table = _wheel_table(tmp_path)
    common = ["--controller", "static", "--episode-seconds", "2", "--no-progress"]
    assert main(["evaluate", "--env", "mobile_envs/Wheeled-v0", "--wheel-table", table, *common]) == 0
    wheeled = capsys.readouterr().out
    assert main(["evaluate", "--env", "mobile_envs/DiffDrive-v0", *common]) == 0
    named = capsys.readouterr().out
    (row,) = [line.split() for line in wheeled.splitlines() if line.strip().startswith("mean")]
    (same,) = [line.split() for line in named.splitlines() if line.strip().startswith("mean")]
    assert row[:10] == same[:10]  # the tracking columns (the effort is normalised by each env's own limits)
