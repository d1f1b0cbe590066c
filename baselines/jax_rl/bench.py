"""``mobile-envs bench --training``: training env steps per second, SB3 PPO against JAX PPO, one process.

Both train PPO with the same config (``baselines/configs/<Name>-v0.yml``: its training
distribution, n_envs, n_steps, batch size, epochs, network): stable-baselines3 on the native
vector env (``baselines.ppo.make_training_env``, torch on one thread as ``mobile-envs train``
runs it) and the JAX backend with ``seeds`` learners vmapped (``baselines.jax_rl.train``).
A round times one slice of each, alternately (the order flips every round; the machine is
shared): ``rollouts`` SB3 updates (``model.learn``) and ``chunks`` compiled JAX calls of one
update per learner. Env steps per second count every learner's steps (n_steps × n_envs per
update, × seeds for JAX); collection and learning are both inside the timed slice, model
construction and JAX's compilation outside it (the compilation time is printed apart). The
medians over rounds and the median of the per-round ratios are reported; the issue's target
is a ratio ≥ 10 with 8 seeds on DiffDrive-v0.
"""

from __future__ import annotations

import argparse
import statistics
import time
from typing import Any

TARGET_RATIO = 10.0
DEFAULT_ENV = "mobile_envs/DiffDrive-v0"


def configure(parser: argparse.ArgumentParser) -> None:
    """The options of the training section (added to ``mobile-envs bench``)."""
    parser.add_argument(
        "--training", action="store_true",
        help=f"measure training speed instead: SB3 PPO vs JAX PPO on one config (env {DEFAULT_ENV} unless "
        "--training-env), env steps/s and their ratio (target >= 10x with 8 seeds)",
    )  # fmt: skip
    parser.add_argument("--training-env", default=DEFAULT_ENV, help=f"env id of --training (default {DEFAULT_ENV})")
    parser.add_argument("--training-seeds", type=int, default=8, help="JAX learners vmapped in --training (default 8)")


def bench_training(
    env_id: str = DEFAULT_ENV,
    seeds: int = 8,
    rounds: int = 3,
    rollouts: int = 2,
    chunks: int = 1,
    config_path: str | None = None,
) -> dict[str, Any]:
    """Measure (module docstring); returns the per-round and median numbers."""
    import jax
    import jax.numpy as jnp
    import torch
    from stable_baselines3 import PPO

    from baselines.jax_rl.train import build_program, make_learner
    from baselines.ppo import make_training_env
    from baselines.ppo_config import default_config_path, load_config, ppo_kwargs

    config = load_config(config_path or default_config_path(env_id), env_id)
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        venv = make_training_env(config, seed=0)
        model = PPO(config.policy, venv, seed=0, device="cpu", verbose=0, **ppo_kwargs(config))
        rollout = model.n_steps * venv.num_envs
        model.learn(total_timesteps=rollout, reset_num_timesteps=False)  # warm-up: first rollout, buffers

        learner = make_learner("ppo", config)
        keys = jnp.stack([jax.random.PRNGKey(s) for s in range(seeds)])
        init, _, compile_chunk = build_program(learner, keys, 1)
        started = time.perf_counter()
        compiled = compile_chunk()
        state = init(keys)
        jax.block_until_ready(state)
        compile_seconds = time.perf_counter() - started
        total = jnp.int32(10**6)
        state, _ = jax.block_until_ready(compiled(state, total))  # warm-up call

        def sb3_slice() -> float:
            start = time.perf_counter()
            model.learn(total_timesteps=rollouts * rollout, reset_num_timesteps=False)
            return rollouts * rollout / (time.perf_counter() - start)

        def jax_slice() -> float:
            nonlocal state
            start = time.perf_counter()
            for _ in range(chunks):
                state, _ = compiled(state, total)
            jax.block_until_ready(state)
            return chunks * learner.steps_per_update * seeds / (time.perf_counter() - start)

        rows = []
        for index in range(rounds):
            order = (sb3_slice, jax_slice) if index % 2 == 0 else (jax_slice, sb3_slice)
            measured = {function.__name__: function() for function in order}
            sb3, ours = measured["sb3_slice"], measured["jax_slice"]
            rows.append({"sb3_steps_per_second": sb3, "jax_steps_per_second": ours, "ratio": ours / sb3})
        venv.close()
    finally:
        torch.set_num_threads(threads)
    ratio = statistics.median(row["ratio"] for row in rows)
    return {
        "env_id": env_id,
        "seeds": seeds,
        "n_envs": config.n_envs,
        "steps_per_update": learner.steps_per_update,
        "rounds": rows,
        "sb3_steps_per_second": statistics.median(row["sb3_steps_per_second"] for row in rows),
        "jax_steps_per_second": statistics.median(row["jax_steps_per_second"] for row in rows),
        "ratio": ratio,
        "target": TARGET_RATIO,
        "met": ratio >= TARGET_RATIO,
        "jax_compile_seconds": compile_seconds,
        "device": str(jax.devices()[0]),
    }


def run_training_bench(args: argparse.Namespace) -> dict[str, Any]:
    """``bench --training``: measure, print the table, return the numbers (``bench`` writes --json)."""
    from baselines.cli import check_counts

    rounds = args.rounds if args.rounds is not None else (2 if args.quick else 3)
    check_counts(("--rounds", rounds), ("--training-seeds", args.training_seeds, 256))
    print(
        f"mobile-envs bench --training: PPO on {args.training_env} with its config, SB3 (1 torch thread) vs JAX "
        f"({args.training_seeds} seeds vmapped); median of {rounds} interleaved rounds"
    )
    result = bench_training(args.training_env, args.training_seeds, rounds, rollouts=1 if args.quick else 2)
    print(f"JAX device {result['device']}, compilation {result['jax_compile_seconds']:.1f} s (not timed)")
    print(f"{'round':>6}{'SB3 [steps/s]':>16}{'JAX [steps/s]':>16}{'ratio':>9}")
    for index, row in enumerate(result["rounds"]):
        sb3, ours = row["sb3_steps_per_second"], row["jax_steps_per_second"]
        print(f"{index:>6}{sb3:>16,.0f}{ours:>16,.0f}{row['ratio']:>8.1f}x")
    print(
        f"{'median':>6}{result['sb3_steps_per_second']:>16,.0f}{result['jax_steps_per_second']:>16,.0f}"
        f"{result['ratio']:>8.1f}x  (target >= {TARGET_RATIO:g}x: {'yes' if result['met'] else 'NO'})"
    )
    return result
