"""``mobile-envs train``: train a PPO agent (stable-baselines3), or PPO / SAC on the JAX env, on a mobile_envs env.

    mobile-envs train --env mobile_envs/DiffDrive-v0 --algo ppo --timesteps 2000000 --seed 0 \\
        --out runs/dd [--config FILE] [--n-envs K] [--tensorboard]
    mobile-envs train --resume runs/dd          # after Ctrl-C or a kill: continue where it stopped
    mobile-envs train --backend jax --algo ppo --seeds 8 --env mobile_envs/DiffDrive-v0 --out runs/dd-jax \\
        [--ray-address local]                   # 8 seeds vmapped in one jitted program (baselines.jax_rl)

``--backend sb3`` (the default) is stable-baselines3's PPO (``baselines.ppo``), one seed per run;
``--backend jax`` trains ``--seeds N`` learners of ``--algo ppo`` or ``sac`` side by side on the
JAX env (``baselines.jax_rl.train``), with the same config file; ``--ray-address`` sends groups of
seeds to Ray workers. ``--resume`` reads the backend from the run directory.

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

ALGORITHMS = ("ppo", "sac")
BACKENDS = ("sb3", "jax")


def configure(parser: argparse.ArgumentParser) -> None:
    """The arguments of ``mobile-envs train``."""
    parser.add_argument("--env", help="env id, e.g. mobile_envs/DiffDrive-v0 (not needed with --resume)")
    parser.add_argument(
        "--backend", choices=BACKENDS, default=None,
        help="sb3: stable-baselines3 PPO (default); jax: PPO or SAC on the JAX env, --seeds vmapped "
        "(needs the jaxrl extra)",
    )  # fmt: skip
    parser.add_argument(
        "--algo", default="ppo", choices=ALGORITHMS, help="the algorithm (default: ppo; sac: --backend jax)"
    )
    parser.add_argument("--seeds", type=int, default=None, help="--backend jax: learners seed, seed+1, ... (default 1)")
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
    from baselines.distributed import add_ray_argument

    add_ray_argument(parser, "groups of --seeds (--backend jax)")
    parser.add_argument(
        "--seeds-per-worker", type=int, default=None,
        help="--ray-address: seeds per Ray task (default: spread over the cluster's CPUs)",
    )  # fmt: skip


def run(args: argparse.Namespace) -> int:
    """Train or resume; print what was written. Bad arguments raise ValueError (status 2 via
    ``baselines.cli``); an interrupted run returns 130."""
    if args.resume is None and (args.env is None or args.out is None):
        raise ValueError("give --env and --out, or --resume DIR")
    if args.resume is not None and args.out is not None and args.out != args.resume:
        raise ValueError("--resume DIR writes into DIR; do not pass a different --out")
    check_counts(("--timesteps", args.timesteps, MAX_TIMESTEPS), ("--n-envs", args.n_envs, MAX_N_ENVS))
    check_output_folder(args.resume or args.out, "--resume" if args.resume else "--out")
    backend = _backend(args)
    if backend == "jax":
        return _run_jax(args)
    for option, value in (("--seeds", args.seeds), ("--ray-address", args.ray_address),
                          ("--seeds-per-worker", args.seeds_per_worker)):  # fmt: skip
        if value is not None:
            raise ValueError(f"{option} needs --backend jax (the sb3 backend trains one seed per run)")
    if args.algo != "ppo":
        raise ValueError(f"--algo {args.algo} needs --backend jax (the sb3 backend trains PPO)")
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


def _backend(args: argparse.Namespace) -> str:
    """The backend: --backend, or for --resume the run's own (run.json), else sb3."""
    if args.resume is not None:
        import json
        from pathlib import Path

        run_file = Path(args.resume) / "run.json"
        found = json.loads(run_file.read_text()).get("backend", "sb3") if run_file.is_file() else None
        if found is not None and args.backend is not None and args.backend != found:
            raise ValueError(f"--resume {args.resume} is a {found} run; do not pass --backend {args.backend}")
        return found or args.backend or "sb3"
    return args.backend or "sb3"


def _run_jax(args: argparse.Namespace) -> int:
    """``--backend jax``: train (or resume) with ``baselines.jax_rl.train``; print the seeds' evaluation."""
    from baselines.jax_rl.train import MAX_SEEDS, train_jax, train_jax_distributed

    if args.tensorboard:
        raise ValueError("--tensorboard is for --backend sb3; the JAX run writes progress.csv")
    check_counts(("--seeds", args.seeds, MAX_SEEDS), ("--seeds-per-worker", args.seeds_per_worker, MAX_SEEDS))
    out = args.resume or args.out
    common = dict(
        timesteps=args.timesteps, seed=args.seed, config_path=args.config, resume=args.resume is not None,
        n_envs=args.n_envs,
    )  # fmt: skip
    if args.ray_address is not None:
        result, interrupted = train_jax_distributed(
            args.env, out, args.algo, args.seeds or 1, args.ray_address, args.seeds_per_worker, **common
        )
    else:
        if args.seeds_per_worker is not None:
            raise ValueError("--seeds-per-worker needs --ray-address")
        result, interrupted = train_jax(args.env, out, args.algo, args.seeds or 1, progress=not args.no_progress,
                                        **common)  # fmt: skip
    if interrupted:
        print(
            f"interrupted: checkpoint saved at {result.timesteps:,} timesteps per seed (the last update); "
            f"continue with: mobile-envs train --resume {out}"
        )
        return 130
    print(
        f"trained {len(result.seeds)} seed(s) to {result.timesteps:,} timesteps each: "
        f"{result.env_steps:,} env steps in {result.train_seconds:.1f} s = {result.steps_per_second:,.0f} env steps/s "
        f"(compilation {result.compile_seconds:.1f} s, not counted); wrote {out}"
    )
    if result.evaluations:
        print("seed-circle evaluation (nominal plant), RMS position error [m] per seed:")
        for row in result.evaluations:
            print(f"  seed {row['seed']}: {row['rms_position_error']:.4f} m, reward {row['episode_reward']:.1f}")
        print(
            f"median seed {result.median['seed']} -> {out}/policy.npz (load with baselines.jax_policy.load_jax_policy)"
        )
    return 0
