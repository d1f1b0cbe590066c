"""``mobile-envs train``: train a PPO agent (stable-baselines3) on a mobile_envs env.

    mobile-envs train --env mobile_envs/DiffDrive-v0 --algo ppo --timesteps 2000000 --seed 0 \\
        --out runs/dd [--config FILE] [--n-envs K] [--tensorboard]
    mobile-envs train --resume runs/dd          # after Ctrl-C or a kill: continue where it stopped

Hyperparameters come from ``baselines/configs/<Name>-v0.yml`` unless ``--config`` is given;
``--timesteps`` is the run's total budget (``--resume`` trains what is left of it). Ctrl-C
saves a final checkpoint and exits with status 130. Only light modules are imported here;
torch and stable-baselines3 load in ``run``.
"""

from __future__ import annotations

import argparse

from gymnasium.error import DependencyNotInstalled

from baselines.cli import check_counts, check_output_folder

MAX_TIMESTEPS = 10**10  # --timesteps
MAX_N_ENVS = 1024  # --n-envs sub-envs

ALGORITHMS = ("ppo",)


def configure(parser: argparse.ArgumentParser) -> None:
    """The arguments of ``mobile-envs train``."""
    parser.add_argument("--env", help="env id, e.g. mobile_envs/DiffDrive-v0 (not needed with --resume)")
    parser.add_argument("--algo", default="ppo", choices=ALGORITHMS, help="the algorithm (default: ppo)")
    parser.add_argument("--timesteps", type=int, help="total timesteps of the run (default: the config's n_timesteps)")
    parser.add_argument("--seed", type=int, default=0, help="random seed (default: 0)")
    parser.add_argument("--config", help="hyperparameter YAML file (default: baselines/configs/<Name>-v0.yml)")
    parser.add_argument("--out", help="run directory for checkpoints, best/final models and evaluations")
    parser.add_argument("--resume", metavar="DIR", help="continue the run in DIR from its newest checkpoint")
    parser.add_argument("--tensorboard", action="store_true", help="write TensorBoard logs (needs tensorboard)")
    parser.add_argument(
        "--n-envs", type=int, help=f"number of parallel sub-envs, 1 to {MAX_N_ENVS} (default: the config's n_envs)"
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def run(args: argparse.Namespace) -> int:
    """Train or resume; print what was written. Bad arguments raise ValueError (status 2 via
    ``baselines.cli``); an interrupted run returns 130."""
    if args.resume is None and (args.env is None or args.out is None):
        raise ValueError("give --env and --out, or --resume DIR")
    if args.resume is not None and args.out is not None and args.out != args.resume:
        raise ValueError("--resume DIR writes into DIR; do not pass a different --out")
    check_counts(("--timesteps", args.timesteps, MAX_TIMESTEPS), ("--n-envs", args.n_envs, MAX_N_ENVS))
    check_output_folder(args.resume or args.out, "--resume" if args.resume else "--out")
    if args.resume is None and args.config is None:
        from baselines.ppo_config import default_config_path

        if not default_config_path(args.env).is_file() and args.env.startswith("mobile_envs/"):
            raise ValueError(
                f"no hyperparameter file is shipped for {args.env} ({default_config_path(args.env)}); give one with "
                "--config FILE, e.g. a copy of baselines/configs/Tricycle-v0.yml with its section renamed "
                f"{args.env} (and, for Wheeled-v0, the robot's table under env_kwargs: wheel_table:)"
            )
    from baselines.ppo import describe_run, train, write_training_curve

    out = args.resume or args.out
    model, interrupted = train(
        args.env,
        out,
        timesteps=args.timesteps,
        seed=args.seed,
        config_path=args.config,
        resume=args.resume is not None,
        tensorboard=args.tensorboard,
        n_envs=args.n_envs,
        progress_bar=not args.no_progress,
    )
    if interrupted:
        print(
            f"interrupted: checkpoint saved at {model.num_timesteps:,} timesteps (the last policy update); "
            f"continue with: mobile-envs train --resume {out}"
        )
        return 130
    print(f"trained {model.num_timesteps:,} timesteps (whole rollouts of {model.n_steps * model.n_envs:,}); wrote:")
    for line in describe_run(out, model):
        print(f"  {line}")
    try:
        curve = write_training_curve(out)
    except DependencyNotInstalled as error:  # matplotlib is the plot extra
        print(f"  no training curve: {error}")
    else:
        if curve is None:
            print("  no training curve: it plots the evaluations, and there are none")
        else:
            print(f"  {curve}: the training curve")
    return 0
