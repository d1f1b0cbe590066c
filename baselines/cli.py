"""The ``mobile-envs`` command line: one sub-command per module, imported only when run.

Each sub-command module provides ``configure(parser)`` (its arguments) and ``run(args) -> int``.
A user error (a value the command cannot use) is raised by the sub-command as one of
``USER_ERRORS`` (or an ``OSError``: a path it cannot write); ``main`` prints it as one line,
``mobile-envs <command>: error: <message>``, on stderr and returns 2, so no user mistake ends in
a traceback. argparse's own errors (an unknown option, a non-number) exit with status 2 through
``parser.error`` as usual. Ctrl-C is one line and status 130 (``INTERRUPTED_STATUS``); a
closed stdout (``mobile-envs evaluate | head -1``) ends quietly with status 141. Counts are
bounded (``MAX_*``; a run records every episode in full), and the message states the range.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import os
import sys
from collections.abc import Sequence
from importlib import metadata
from pathlib import Path

from gymnasium.error import DependencyNotInstalled

DESCRIPTION = (
    "Gymnasium environments for mobile-robot controllers (the five wheeled robot types of Campion's "
    "classification, from an omnidirectional robot to a two-steerable-wheel one): "
    "evaluate a controller, benchmark them all, check the lab report's claims, train a PPO agent, "
    "measure the envs' speed."
)
EPILOG = """examples:
  mobile-envs evaluate --controller lyapunov --trajectory seed-circle --model-error 0.1
  mobile-envs benchmark --out benchmark_results
  mobile-envs reproduce --out reproduction.md
  mobile-envs train --env mobile_envs/DiffDrive-v0 --timesteps 300000 --out runs/dd
  mobile-envs bench --quick
  mobile-envs tune --controller lyapunov --env mobile_envs/DiffDrive-v0 --trials 100 --out runs/tune/dd-lyapunov
  mobile-envs robustness --out robustness_results

Run "mobile-envs COMMAND --help" for a command's options."""

COMMANDS: dict[str, tuple[str, str]] = {
    "bench": ("baselines.bench", "measure env step speed against Gymnasium's Pendulum-v1 and CartPoleVectorEnv"),
    "evaluate": ("baselines.evaluate", "run a controller on an env and print its tracking metrics"),
    "reproduce": ("baselines.reproduce", "check the report's quantitative claims, claim by claim"),
    "train": ("baselines.train", "train a PPO agent (stable-baselines3)"),
    "benchmark": ("baselines.benchmark", "compare every controller on every scenario; write tables and figures"),
    "tune": ("baselines.tune", "tune an analytic law's gains with Optuna; write them with their held-out check"),
    "mpc-timing": ("baselines.mpc_timing", "measure the MPC controller's solve times on the seed circle"),
    "robustness": ("baselines.robustness", "sweep the true plant (size, motor lag, delay, slip) for every controller"),
}

# Errors that mean "the user asked for something this command cannot do": one line, status 2.
USER_ERRORS: tuple[type[BaseException], ...] = (ValueError, FileNotFoundError, DependencyNotInstalled)
USER_ERROR_STATUS = 2
INTERRUPTED_STATUS = 130  # 128 + SIGINT, as a shell reports a command stopped by Ctrl-C
BROKEN_PIPE_STATUS = 141  # 128 + SIGPIPE: stdout's reader went away (``| head -1``)

# Upper bounds of the counts (a run's memory grows with them: every episode is recorded in full).
MAX_EPISODES = 1000  # evaluate --episodes
MAX_BENCHMARK_EPISODES = 256  # benchmark / robustness --episodes (times every controller's block)
MAX_JOBS = 256  # --jobs worker processes
MAX_RECORDED_STEPS = 5_000_000  # episodes × steps per episode of one run (~1 GB of records)


def check_counts(*counts: tuple[str, int | None] | tuple[str, int | None, int]) -> None:
    """ValueError for the first (option, value[, most]) whose value is below 1 or above ``most``
    (None: not given, fine); the message states the range."""
    for name, value, *most in counts:
        if value is None:
            continue
        high = most[0] if most else None
        if value < 1 or (high is not None and value > high):
            bound = f"an integer in [1, {high:,}]" if high is not None else "an integer >= 1"
            raise ValueError(f"{name} must be {bound}, got {value:,}")


def check_recorded_steps(episodes: int, steps: int, option: str = "--episodes") -> None:
    """ValueError if ``episodes`` episodes of ``steps`` steps exceed ``MAX_RECORDED_STEPS`` (memory)."""
    if episodes * steps > MAX_RECORDED_STEPS:
        most = max(1, MAX_RECORDED_STEPS // steps)
        raise ValueError(
            f"{option} {episodes:,} of {steps:,} steps each would record {episodes * steps:,} steps, more than "
            f"{MAX_RECORDED_STEPS:,}: with these episodes {option} must be in [1, {most:,}] (or shorten them)"
        )


def check_output_folder(path: str, option: str = "--out") -> Path:
    """``path`` as a folder to write into: ValueError if it exists and is not a directory."""
    folder = Path(path)
    if folder.exists() and not folder.is_dir():
        raise ValueError(f"{option} {path}: exists and is not a folder; give a folder (new or existing)")
    _check_parents(folder, option)
    return folder


def _check_parents(path: Path, option: str) -> None:
    for parent in path.parents:
        if parent.exists() and not parent.is_dir():
            raise ValueError(f"{option} {path}: {parent} is a file, so the folder cannot be made there")


def check_output_file(path: str, option: str) -> Path:
    """``path`` as a file to write: ValueError if it is a folder or its parent cannot be a folder."""
    file = Path(path)
    if file.is_dir():
        raise ValueError(f"{option} {path}: is a folder; give a file name, e.g. {file / 'out.json'}")
    _check_parents(file, option)
    return file


def add_robots_argument(parser: argparse.ArgumentParser, purpose: str, robots: Sequence[str] | None = None) -> None:
    """``--robots ROBOT [ROBOT ...]``: a subset of ``robots`` (default all of them), with help saying ``purpose``.

    ``robots`` defaults to ``baselines.robots.HAND_WRITTEN_ROBOTS`` (the (2,0) and (1,1) robots, which
    ``bench``, ``reproduce`` and ``mpc-timing`` are written for); the benchmark and the robustness
    sweep pass ``BENCHMARK_ROBOTS``, the five types.
    """
    from baselines.robots import HAND_WRITTEN_ROBOTS

    robots = list(HAND_WRITTEN_ROBOTS if robots is None else robots)
    parser.add_argument(
        "--robots",
        nargs="+",
        default=robots,
        choices=robots,
        metavar="ROBOT",
        help=f"robots {purpose} (default: all of {', '.join(robots)})",
    )


def version() -> str:
    """The installed distribution's version, or the package's own when it is not installed."""
    try:
        return metadata.version("mobile-envs")
    except metadata.PackageNotFoundError:
        from mobile_envs import __version__

        return __version__


def build_parser() -> argparse.ArgumentParser:
    """The ``mobile-envs`` parser with one sub-parser per entry of ``COMMANDS``."""
    parser = argparse.ArgumentParser(
        prog="mobile-envs",
        description=DESCRIPTION,
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {version()}")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, (module_name, help_text) in COMMANDS.items():
        sub = commands.add_parser(name, help=help_text, description=help_text)
        sub.set_defaults(module=module_name)
        importlib.import_module(module_name).configure(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``mobile-envs`` with ``argv`` (default ``sys.argv[1:]``); returns the exit status.

    A user error is one line and status 2; Ctrl-C that a command does not handle itself is one
    line and status 130; a closed stdout (``| head -1``) ends the command quietly.
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    module = importlib.import_module(args.module)
    try:
        status = int(module.run(args) or 0)
        sys.stdout.flush()  # a closed pipe shows here, not in the interpreter's final flush
        return status
    except USER_ERRORS as error:
        print(f"mobile-envs {args.command}: error: {_one_line(error)}", file=sys.stderr)
        return USER_ERROR_STATUS
    except OSError as error:  # a path the command could not write or read (permissions, a full disk, ...)
        if isinstance(error, BrokenPipeError):
            return _closed_stdout()
        print(f"mobile-envs {args.command}: error: {_one_line(error)}", file=sys.stderr)
        return USER_ERROR_STATUS
    except KeyboardInterrupt:
        print(f"mobile-envs {args.command}: interrupted", file=sys.stderr)
        return INTERRUPTED_STATUS


def _one_line(error: BaseException) -> str:
    return " ".join(str(error).split()) or type(error).__name__


def _closed_stdout() -> int:
    """The reader of stdout went away (``| head -1``): point stdout at /dev/null so the interpreter's
    final flush does not fail again; status ``BROKEN_PIPE_STATUS``, as a command killed by SIGPIPE."""
    with contextlib.suppress(OSError, ValueError):
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    return BROKEN_PIPE_STATUS


if __name__ == "__main__":
    sys.exit(main())
