"""The ``mobile-envs`` command line: one sub-command per module, imported only when run.

Each sub-command module provides ``configure(parser)`` (its arguments) and ``run(args) -> int``.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

COMMANDS: dict[str, tuple[str, str]] = {
    "bench": ("baselines.bench", "measure env step speed against Gymnasium's Pendulum-v1 and CartPoleVectorEnv"),
    "evaluate": ("baselines.evaluate", "run a controller on an env and print its tracking metrics"),
    "reproduce": ("baselines.reproduce", "check the report's quantitative claims, claim by claim"),
    "train": ("baselines.train", "train a PPO agent (stable-baselines3)"),
    "benchmark": ("baselines.benchmark", "compare every controller on every scenario; write tables and figures"),
}


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="mobile-envs", description=__doc__.splitlines()[0])
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, (module_name, help_text) in COMMANDS.items():
        sub = commands.add_parser(name, help=help_text, description=help_text)
        sub.set_defaults(module=module_name)
        importlib.import_module(module_name).configure(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    module = importlib.import_module(args.module)
    return int(module.run(args) or 0)


if __name__ == "__main__":
    sys.exit(main())
