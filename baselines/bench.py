"""``mobile-envs bench``: env step speed as ratios to Gymnasium's own envs, measured in one process.

Three measurements, each a ratio to a Gymnasium reference run in the same process:

- single env: time per ``step`` of ``gym.make("mobile_envs/<Robot>-v0")`` (with the default
  wrappers ``gym.make`` adds, and the full ``info``) over the time per step of
  ``gym.make("Pendulum-v1")``; targets (issue 18): ≤ 1.0× for DiffDrive-v0 and Omni-v0, ≤ 1.3×
  for the others. Each robot's step is also given over DiffDrive-v0's (target ≤ 1.5×) and
  Wheeled-v0's (Table 2.1) over Tricycle-v0's (the same robot, target ≤ 1.1×), when both ran.
- vector env: sub-env steps per second (num_envs × calls per second) of
  ``gym.make_vec(..., vectorization_mode="vector_entry_point")`` in float64 (the default) and
  with ``dtype="float32"``, over those of Gymnasium's ``CartPoleVectorEnv``
  (``gym.make_vec("CartPole-v1", ...)``) at the same N; targets at N = 4096: ≥ 0.3× in float64,
  ≥ 0.6× in float32.
- JAX env (when the ``jax`` extra is installed): a jitted ``lax.scan`` rollout of the JAX env
  (``mobile_envs.jax_env``) vmapped over N sub-envs, gymnax's ``step`` with autoreset, random
  actions and one key per sub-env and step (drawn before the timed loop, as the numpy runs'
  actions are: on this CPU JAX's threefry sampling alone costs as much as the env), in JAX's
  default float32; sub-env steps per second over CartPoleVectorEnv's at the same N; target ≥ 2×
  at N = 65536. The device is printed, so the same command gives a GPU figure where JAX has one.

Method (the machine is noisy): reference and ours are timed alternately in repeated rounds
(the order flips every round) and the median over rounds is reported. Random actions of the
right shape are drawn before the timed loop; resets happen outside it: our envs get
``episode_seconds`` and ``max_position_error`` so large that no episode ends, Pendulum a
``max_episode_steps`` as large (the JAX rollout keeps the defaults and autoresets, as a JAX
training loop does). CartPoleVectorEnv autoresets its own sub-envs inside ``step`` (as it
does in training); that is part of the reference's cost. Garbage collection is off while a
loop is timed; the JAX rollout is compiled before it is timed.

It also reports the cost of ``np.sin``/``np.cos`` in float64 vs float32 at N = 65536 (the
reason for the float32 mode) and the OPENBLAS_CORETYPE setting.
"""

from __future__ import annotations

import argparse
import gc
import json
import math
import os
import platform
import statistics
import time
from collections.abc import Callable
from typing import Any

from baselines.cli import add_robots_argument, check_counts
from mobile_envs.registry import ROBOT_ENV_IDS, ROBOT_NAMES

SIZES = (1, 256, 4096, 65536)
QUICK_MAX_SIZE = 4096
SINGLE_TARGET = 1.3  # our step time / Pendulum-v1's, at most (SINGLE_TARGETS: the robots with a lower one)
SINGLE_TARGETS = {"diff_drive": 1.0, "omni": 1.0}
SINGLE_AIM = 0.5
BASELINE_ROBOT = "diff_drive"  # every robot's step over this robot's: at most RELATIVE_TARGET
RELATIVE_TARGET = 1.5
SAME_ROBOT = ("wheeled", "tricycle", 1.1)  # Wheeled-v0 (Table 2.1) over Tricycle-v0: at most 1.1×
VECTOR_TARGETS = {"float64": 0.3, "float32": 0.6}  # our sub-env steps/s / CartPoleVectorEnv's, at least
VECTOR_TARGET_SIZE = 4096
JAX_SIZES = (4096, 65536)
JAX_TARGET = 2.0
JAX_TARGET_SIZE = 65536
TRIG_SIZE = 65536
VECTOR_STEP_BUDGET = 2_000_000  # sub-env steps per timed vector run (fewer calls at large N)
NEVER = 1e9  # episode_seconds [s] and max_position_error [m] that no benchmark run reaches


def configure(parser: argparse.ArgumentParser) -> None:
    """The arguments of ``mobile-envs bench``."""
    parser.add_argument("--quick", action="store_true", help=f"fewer rounds and steps, N up to {QUICK_MAX_SIZE}")
    add_robots_argument(parser, "to measure", ROBOT_NAMES)
    parser.add_argument(
        "--sizes", nargs="+", type=int, default=None,
        help=f"vector and JAX env sizes N (default {SIZES} for the vector env, {JAX_SIZES} for JAX)",
    )  # fmt: skip
    parser.add_argument("--rounds", type=int, default=None, help="timed rounds per measurement (default 7, quick 3)")
    parser.add_argument("--steps", type=int, default=None, help="steps per timed run (default 2000, quick 500)")
    parser.add_argument("--json", metavar="PATH", default=None, help="also write the numbers to this JSON file")
    from baselines.jax_rl.bench import configure as configure_training

    configure_training(parser)  # --training: the SB3-vs-JAX training speed (baselines.jax_rl.bench)


def run(args: argparse.Namespace) -> int:
    """Measure, print the tables and write the JSON if asked; ValueError for a count < 1."""
    if getattr(args, "training", False):
        return _run_training(args)
    rounds = args.rounds if args.rounds is not None else (3 if args.quick else 7)
    steps = args.steps if args.steps is not None else (500 if args.quick else 2000)
    sizes = args.sizes if args.sizes is not None else [n for n in SIZES if not args.quick or n <= QUICK_MAX_SIZE]
    check_counts(("--rounds", rounds), ("--steps", steps), *(("--sizes", n) for n in sizes))

    import numpy as np

    import mobile_envs  # noqa: F401  (registers the env ids)

    results: dict[str, Any] = {
        "meta": {
            "rounds": rounds,
            "steps": steps,
            "numpy": np.__version__,
            "python": platform.python_version(),
            "cpus": os.cpu_count(),
            "OPENBLAS_CORETYPE": os.environ.get("OPENBLAS_CORETYPE"),
        },
        "single": {},
        "vector": {},
    }
    print(f"mobile-envs bench: median of {rounds} interleaved rounds, {steps} steps per single-env run")
    print(
        f"numpy {np.__version__}, python {platform.python_version()}, {os.cpu_count()} cpus, "
        f"OPENBLAS_CORETYPE={os.environ.get('OPENBLAS_CORETYPE')}"
    )

    lower = ", ".join(f"{ROBOT_ENV_IDS[robot]} {target}x" for robot, target in SINGLE_TARGETS.items())
    print(
        f"\nsingle env, gym.make with default wrappers: time per step (target <= {SINGLE_TARGET}x Pendulum-v1; "
        f"{lower}; aim {SINGLE_AIM}x)"
    )
    print(f"{'env':<30}{'ours [us]':>11}{'Pendulum [us]':>15}{'ratio':>8}{'target':>8}  met")
    for robot in args.robots:
        row = bench_single(ROBOT_ENV_IDS[robot], rounds, steps, SINGLE_TARGETS.get(robot, SINGLE_TARGET))
        results["single"][robot] = row
        print(
            f"{ROBOT_ENV_IDS[robot]:<30}{row['ours_us']:>11.1f}{row['reference_us']:>15.1f}{row['ratio']:>7.2f}x"
            f"{row['target']:>7.1f}x  {'yes' if row['met'] else 'NO'}"
        )
    results["relative"] = relative_rows(results["single"])
    for row in results["relative"]:
        print(
            f"  {ROBOT_ENV_IDS[row['robot']]} / {ROBOT_ENV_IDS[row['over']]}: {row['ratio']:.2f}x "
            f"(target <= {row['target']}x) {'yes' if row['met'] else 'NO'}"
        )

    targets = ", ".join(f">= {target}x in {dtype}" for dtype, target in VECTOR_TARGETS.items())
    print(
        f"\nvector env, vector_entry_point: sub-env steps/s (targets at N = {VECTOR_TARGET_SIZE}: {targets}, "
        f"against CartPoleVectorEnv)"
    )
    print(
        f"{'robot':<12}{'dtype':>8}{'N':>7}{'calls':>7}{'ours [steps/s]':>16}{'CartPole [steps/s]':>20}"
        f"{'ratio':>8}  met"
    )
    for robot in args.robots:
        results["vector"][robot] = {}
        for dtype in VECTOR_TARGETS:
            results["vector"][robot][dtype] = {}
            for n in sizes:
                row = bench_vector(ROBOT_ENV_IDS[robot], n, rounds, vector_calls(n, steps), dtype)
                results["vector"][robot][dtype][str(n)] = row
                print(_vector_line(robot, dtype, row))

    jax_sizes = args.sizes or [n for n in JAX_SIZES if not args.quick or n <= QUICK_MAX_SIZE]
    results["jax"] = bench_jax_section(args.robots, rounds, steps, jax_sizes)

    trig = bench_trig(TRIG_SIZE, rounds)
    results["trig"] = trig
    print(f"\nnp.sin / np.cos at N = {TRIG_SIZE}: float64 vs float32 [us per call]")
    for name in ("sin", "cos"):
        f64, f32 = trig[name]["float64_us"], trig[name]["float32_us"]
        print(f"  np.{name}: float64 {f64:8.1f}   float32 {f32:8.1f}   float64/float32 {f64 / f32:5.2f}x")

    if args.json:
        with open(args.json, "w") as file:
            json.dump(results, file, indent=2)
        print(f"\nwrote {args.json}")
    return 0


def vector_calls(num_envs: int, steps: int) -> int:
    """Calls to ``step`` per timed vector run: ``steps``, fewer at large N (at least 5)."""
    return max(5, min(steps, VECTOR_STEP_BUDGET // num_envs))


def interleaved_median(reference: Callable[[], float], ours: Callable[[], float], rounds: int) -> tuple[float, float]:
    """Median seconds of ``reference()`` and ``ours()``, run alternately (order flipped each round)."""
    times: dict[str, list[float]] = {"reference": [], "ours": []}
    runs = [("reference", reference), ("ours", ours)]
    for i in range(rounds):
        for name, function in runs if i % 2 == 0 else runs[::-1]:
            times[name].append(function())
    return statistics.median(times["reference"]), statistics.median(times["ours"])


def timed_steps(step: Callable[[Any], Any], actions: Any) -> float:
    """Seconds spent calling ``step(action)`` for every action (garbage collection off)."""
    enabled = gc.isenabled()
    gc.disable()
    try:
        start = time.perf_counter()
        for action in actions:
            step(action)
        return time.perf_counter() - start
    finally:
        if enabled:
            gc.enable()


def random_actions(space: Any, count: int, seed: int) -> list[Any]:
    """``count`` actions drawn from ``space`` (seeded) before timing."""
    space.seed(seed)
    return [space.sample() for _ in range(count)]


def relative_rows(single: dict[str, dict[str, Any]]) -> list[dict[str, Any]]:
    """Each robot's single step over DiffDrive-v0's (≤ RELATIVE_TARGET), and Wheeled-v0's over Tricycle-v0's."""
    rows = []
    pairs = [(robot, BASELINE_ROBOT, RELATIVE_TARGET) for robot in single if robot != BASELINE_ROBOT]
    pairs.append(SAME_ROBOT)
    for robot, over, target in pairs:
        if robot in single and over in single:
            ratio = single[robot]["ours_us"] / single[over]["ours_us"]
            rows.append({"robot": robot, "over": over, "ratio": ratio, "target": target, "met": bool(ratio <= target)})
    return rows


def bench_single(env_id: str, rounds: int, steps: int, target: float = SINGLE_TARGET) -> dict[str, Any]:
    """Median µs per ``step`` of ``env_id`` and of Pendulum-v1, and their ratio."""
    import gymnasium as gym

    ours_env = gym.make(env_id, episode_seconds=NEVER, max_position_error=NEVER)
    reference_env = gym.make("Pendulum-v1", max_episode_steps=10**9)
    runs = []
    for env, seed in ((reference_env, 0), (ours_env, 1)):
        env.reset(seed=seed)
        actions = random_actions(env.action_space, steps, seed)
        timed_steps(env.step, actions[: min(steps, 50)])  # warm-up (and the env checker's first call)
        runs.append(lambda env=env, actions=actions: timed_steps(env.step, actions) / len(actions))
    reference, ours = interleaved_median(*runs, rounds)
    ours_env.close()
    reference_env.close()
    return single_row(ours, reference, target)


def single_row(ours: float, reference: float, target: float = SINGLE_TARGET) -> dict[str, Any]:
    """The single-env result from seconds per step of ours and of Pendulum-v1 (met: ours ≤ ``target`` × theirs)."""
    ratio = ours / reference
    return {
        "ours_us": ours * 1e6,
        "reference_us": reference * 1e6,
        "ratio": ratio,
        "target": target,
        "met": bool(ratio <= target),
    }


def bench_vector(env_id: str, num_envs: int, rounds: int, calls: int, dtype: str = "float64") -> dict[str, Any]:
    """Median sub-env steps per second of ``env_id`` (in ``dtype``) and of CartPoleVectorEnv at N = ``num_envs``."""
    import gymnasium as gym

    ours_env = gym.make_vec(
        env_id,
        num_envs=num_envs,
        vectorization_mode="vector_entry_point",
        episode_seconds=NEVER,
        max_position_error=NEVER,
        dtype=dtype,
    )
    reference_env = gym.make_vec("CartPole-v1", num_envs=num_envs, vectorization_mode="vector_entry_point")
    runs = []
    for env, seed in ((reference_env, 0), (ours_env, 1)):
        env.reset(seed=seed)
        actions = random_actions(env.action_space, calls, seed)
        timed_steps(env.step, actions[: min(calls, 5)])  # warm-up
        runs.append(lambda env=env, actions=actions: timed_steps(env.step, actions) / len(actions))
    reference, ours = interleaved_median(*runs, rounds)
    ours_env.close()
    reference_env.close()
    return vector_row(num_envs, calls, ours, reference, VECTOR_TARGETS[dtype], VECTOR_TARGET_SIZE)


def vector_row(
    num_envs: int, calls: int, ours: float, reference: float, target: float, target_size: int
) -> dict[str, Any]:
    """A batched result from seconds per ``step`` call (or per rollout step) of ours and of CartPoleVectorEnv.

    Throughput is N / (seconds per call) sub-env steps/s; met (only at N = ``target_size``):
    ours ≥ ``target`` × theirs.
    """
    ratio = reference / ours  # (N / ours) / (N / reference)
    stated = num_envs == target_size
    return {
        "num_envs": num_envs,
        "calls": calls,
        "ours_steps_per_s": num_envs / ours,
        "reference_steps_per_s": num_envs / reference,
        "ratio": ratio,
        "target": target if stated else None,
        "met": bool(ratio >= target) if stated else None,
    }


def _vector_line(robot: str, dtype: str, row: dict[str, Any]) -> str:
    met = "" if row["met"] is None else ("yes" if row["met"] else "NO")
    return (
        f"{robot:<12}{dtype:>8}{row['num_envs']:>7}{row['calls']:>7}{row['ours_steps_per_s']:>16.3g}"
        f"{row['reference_steps_per_s']:>20.3g}{row['ratio']:>7.2f}x  {met}"
    )


def bench_jax_section(robots: list[str], rounds: int, steps: int, sizes: list[int]) -> dict[str, Any]:
    """The JAX rows (module docstring), printed; {} with a line saying why when jax is not installed."""
    try:
        import jax
    except ImportError:
        print('\nJAX env: skipped, jax is not installed (pip install "mobile-envs[jax]")')
        return {}
    device = str(jax.devices()[0])
    print(
        f"\nJAX env, jit(lax.scan) rollout with autoreset on {device} ({jax.numpy.zeros(()).dtype}): sub-env steps/s "
        f"(target >= {JAX_TARGET}x CartPoleVectorEnv at N = {JAX_TARGET_SIZE})"
    )
    print(
        f"{'robot':<12}{'dtype':>8}{'N':>7}{'steps':>7}{'ours [steps/s]':>16}{'CartPole [steps/s]':>20}"
        f"{'ratio':>8}  met"
    )
    results: dict[str, Any] = {"device": device}
    for robot in robots:
        results[robot] = {}
        for n in sizes:
            try:
                row = bench_jax(ROBOT_ENV_IDS[robot], n, rounds, vector_calls(n, steps))
            except Exception as error:  # a robot the JAX env does not run yet: say so, measure the others
                print(f"{robot:<12} skipped: {type(error).__name__}: {' '.join(str(error).split())[:100]}")
                results[robot] = {"skipped": f"{type(error).__name__}: {error}"}
                break
            results[robot][str(n)] = row
            print(_vector_line(robot, str(jax.numpy.zeros(()).dtype), row))
    results["trig"] = bench_jax_trig(TRIG_SIZE, rounds)
    print(
        f"jit(jnp.sin + jnp.cos) at N = {TRIG_SIZE}, float32: {results['trig']['jax_ns']:.2f} ns per element and pair "
        f"(np.sin + np.cos in float32: {results['trig']['numpy_ns']:.2f} ns)"
    )
    return results


def bench_jax_trig(size: int, rounds: int, repeats: int = 50) -> dict[str, float]:
    """Nanoseconds per element of a jitted sin and cos pair on ``size`` float32 values, and of numpy's."""
    import jax
    import jax.numpy as jnp
    import numpy as np

    values = np.random.default_rng(0).uniform(-math.pi, math.pi, size).astype(np.float32)
    device_values = jnp.asarray(values)
    pair = jax.jit(lambda x: jnp.sin(x) + jnp.cos(x))
    jax.block_until_ready(pair(device_values))

    def jax_run() -> float:
        return timed_steps(lambda _: jax.block_until_ready(pair(device_values)), range(repeats)) / repeats

    def numpy_run() -> float:
        return timed_steps(lambda _: np.sin(values) + np.cos(values), range(repeats)) / repeats

    numpy_time, jax_time = interleaved_median(numpy_run, jax_run, max(rounds, 3))
    return {"jax_ns": jax_time / size * 1e9, "numpy_ns": numpy_time / size * 1e9}


def bench_jax(env_id: str, num_envs: int, rounds: int, steps: int) -> dict[str, Any]:
    """Median sub-env steps/s of a jitted rollout of ``steps`` steps of the JAX env, and CartPoleVectorEnv's."""
    import gymnasium as gym
    import jax
    import jax.numpy as jnp

    from mobile_envs.jax_env import make_jax

    env = make_jax(env_id)
    params = env.default_params
    high = jnp.asarray(env.action_space(params).high)

    @jax.jit
    def draws(key: Any) -> tuple[Any, Any]:
        """Random actions and one key per sub-env and step, drawn before the timed loop (as for numpy)."""
        key_action, key_step = jax.random.split(key)
        actions = jax.random.uniform(key_action, (steps, num_envs, high.shape[0]), minval=-high, maxval=high)
        return actions, jax.random.split(key_step, (steps, num_envs))

    @jax.jit
    def rollout(key: Any, actions: Any, keys: Any) -> Any:
        _, state = jax.vmap(env.reset, in_axes=(0, None))(jax.random.split(key, num_envs), params)

        def body(state: Any, inputs: tuple[Any, Any]) -> tuple[Any, Any]:
            action, step_keys = inputs
            _, state, reward, *_ = jax.vmap(env.step, in_axes=(0, 0, 0, None))(step_keys, state, action, params)
            return state, reward.sum()

        return jax.lax.scan(body, state, (actions, keys))[1]

    inputs = jax.block_until_ready(draws(jax.random.key(1)))
    jax.block_until_ready(rollout(jax.random.key(0), *inputs))  # compile, outside the timing

    def ours() -> float:
        start = time.perf_counter()
        jax.block_until_ready(rollout(jax.random.key(0), *inputs))
        return (time.perf_counter() - start) / steps

    reference_env = gym.make_vec("CartPole-v1", num_envs=num_envs, vectorization_mode="vector_entry_point")
    reference_env.reset(seed=0)
    actions = random_actions(reference_env.action_space, steps, 0)
    timed_steps(reference_env.step, actions[: min(steps, 5)])
    reference, ours_time = interleaved_median(
        lambda: timed_steps(reference_env.step, actions) / len(actions), ours, rounds
    )
    reference_env.close()
    return vector_row(num_envs, steps, ours_time, reference, JAX_TARGET, JAX_TARGET_SIZE)


def bench_trig(size: int, rounds: int, repeats: int = 50) -> dict[str, dict[str, float]]:
    """Median µs per call of np.sin and np.cos on ``size`` float64 and float32 values."""
    import numpy as np

    values = np.random.default_rng(0).uniform(-math.pi, math.pi, size)
    results: dict[str, dict[str, float]] = {}
    for name, function in (("sin", np.sin), ("cos", np.cos)):
        runs = [_ufunc_run(function, values.astype(dtype), repeats) for dtype in (np.float64, np.float32)]
        f64, f32 = interleaved_median(runs[0], runs[1], max(rounds, 3))
        results[name] = {"float64_us": f64 * 1e6, "float32_us": f32 * 1e6, "ratio": f64 / f32}
    return results


def _ufunc_run(function: Any, values: Any, repeats: int) -> Callable[[], float]:
    """A timed run of ``function(values, out=...)`` (no allocation), seconds per call."""
    out = values.copy()
    return lambda: timed_steps(lambda _: function(values, out=out), range(repeats)) / repeats


def _run_training(args: argparse.Namespace) -> int:
    """``bench --training`` (baselines.jax_rl.bench): the training section only."""
    from baselines.jax_rl.bench import run_training_bench

    result = run_training_bench(args)
    if args.json:
        with open(args.json, "w") as file:
            json.dump({"training": result}, file, indent=2)
        print(f"\nwrote {args.json}")
    return 0
