"""The ``mobile-envs`` command line: one sub-command per module, imported only when run.

Each sub-command module provides ``configure(parser)`` (its arguments) and ``run(args) -> int``.
A user error (a value the command cannot use) is raised by the sub-command as one of
``USER_ERRORS``; ``main`` prints it as one line, ``mobile-envs <command>: error: <message>``,
on stderr and returns 2, so no user mistake ends in a traceback. argparse's own errors
(an unknown option, a non-number) exit with status 2 through ``parser.error`` as usual.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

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


def check_counts(*counts: tuple[str, int | None]) -> None:
    """ValueError for the first (option, value) whose value is below 1 (None: not given, fine)."""
    for name, value in counts:
        if value is not None and value < 1:
            raise ValueError(f"{name} must be an integer >= 1, got {value}")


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


def build_parser() -> argparse.ArgumentParser:
    """The ``mobile-envs`` parser with one sub-parser per entry of ``COMMANDS``."""
    parser = argparse.ArgumentParser(
        prog="mobile-envs",
        description=DESCRIPTION,
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, (module_name, help_text) in COMMANDS.items():
        sub = commands.add_parser(name, help=help_text, description=help_text)
        sub.set_defaults(module=module_name)
        importlib.import_module(module_name).configure(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``mobile-envs`` with ``argv`` (default ``sys.argv[1:]``); returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    module = importlib.import_module(args.module)
    try:
        return int(module.run(args) or 0)
    except USER_ERRORS as error:
        message = " ".join(str(error).split()) or type(error).__name__
        print(f"mobile-envs {args.command}: error: {message}", file=sys.stderr)
        return USER_ERROR_STATUS


if __name__ == "__main__":
    sys.exit(main())
