"""``mobile-envs mpc-timing``: the MPC controller's solve times on the seed circle, and its tracking.

For each robot (the five types by default), one seed-circle episode (20 s at dt = 0.01 s, one
solve per 0.05 s stage, the first one cold) with ``make_controller("mpc", env)`` at its default
settings (or ``--solver ipopt``, the same problem solved by Ipopt), run with
``mobile_envs.rollout``. Reported:

- the distribution of the solver call's wall time (``MPC.solver_log()``: min, p10, median,
  p90, p99, max, mean [ms]) and of the SQP iterations; the failed solves (fallbacks);
- the distribution of the whole ``predict`` call (solver plus the controller's Python);
- **the ratio to DiffDrive-v0's solve under the same load**: before each of the robot's solves,
  a DiffDrive-v0 MPC replays the observations of its own seed-circle episode (so it makes the
  solves of that episode, one for each of the robot's), and the ratio of the two medians is
  printed. The machine is shared: absolute times move with its load, the ratio much less;
- the episode's RMS position and heading errors next to the Lyapunov law's on the same
  episode (the benchmark's scoring, ``mobile_envs.metrics``), and whether the robot ever drove
  backwards (V < 0 in the observation).

The target is a median solve ≤ 5 ms. The tails (p99, max) move from run to run, the median
much less; run it twice to see.

    mobile-envs mpc-timing                 # the five types, sqpmethod + qpOASES
    mobile-envs mpc-timing --solver ipopt  # the same problems with Ipopt
"""

from __future__ import annotations

import argparse
import math
import platform
import time
from typing import Any

from baselines.cli import add_robots_argument, check_output_file

TARGET_MS = 5.0  # median solve time at the default settings [ms]
QUANTILES = (("min", 0.0), ("p10", 10.0), ("median", 50.0), ("p90", 90.0), ("p99", 99.0), ("max", 100.0))
MAX_EPISODE_SECONDS = 3600.0  # [s]: one episode is recorded in full


def configure(parser: argparse.ArgumentParser) -> None:
    """The arguments of ``mobile-envs mpc-timing``."""
    from baselines.robots import BENCHMARK_ROBOTS

    add_robots_argument(parser, "to time", BENCHMARK_ROBOTS)
    parser.add_argument("--solver", choices=("sqp", "ipopt"), default="sqp", help="NLP solver (default %(default)s)")
    parser.add_argument("--episode-seconds", type=float, default=20.0, help="episode length [s] (default 20)")
    parser.add_argument("--json", metavar="PATH", default=None, help="also write the numbers to this JSON file")


def distribution(values: Any) -> dict[str, float]:
    """Quantiles and mean of ``values`` (seconds) in milliseconds."""
    import numpy as np

    milliseconds = 1e3 * np.asarray(values, dtype=np.float64)
    row = {name: float(np.percentile(milliseconds, q)) for name, q in QUANTILES}
    row["mean"] = float(milliseconds.mean())
    row["count"] = int(milliseconds.size)
    return row


class _TimedPolicy:
    """Wraps a policy and records the wall time of every ``predict`` call [s]; before each call, the ``reference``
    (a DiffDrive-v0 MPC) makes the next solve of its recorded episode (``observations``, replayed in order)."""

    def __init__(self, policy: Any, reference: Any = None, observations: Any = None) -> None:
        self.policy, self.times = policy, []
        self.reference, self.observations, self._step, self._state = reference, observations, 0, None

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None, deterministic: bool = True):
        if self.reference is not None and self._step < len(self.observations):
            _, self._state = self.reference.predict(self.observations[self._step], self._state)
            self._step += 1
        begin = time.perf_counter()
        result = self.policy.predict(observation, state, episode_start, deterministic)
        self.times.append(time.perf_counter() - begin)
        return result


def reference_run(solver: str, episode_seconds: float) -> tuple[Any, Any]:
    """(a fresh DiffDrive-v0 MPC, the observations of its seed-circle episode): the replayed reference solves."""
    import gymnasium as gym

    from agents import make_controller
    from mobile_envs import ROBOT_ENV_IDS
    from mobile_envs.rollout import rollout

    env = gym.make(ROBOT_ENV_IDS["diff_drive"], reference_preview=True, episode_seconds=episode_seconds)
    try:
        (episode,) = rollout(env, make_controller("mpc", env, solver=solver), episodes=1, seed=0)
        return make_controller("mpc", env, solver=solver), episode.observations[:-1]
    finally:
        env.close()


def time_robot(
    robot: str, solver: str = "sqp", episode_seconds: float = 20.0, reference: bool = True
) -> dict[str, Any]:
    """Solve-time and predict-time distributions, failures and RMS errors of MPC (and Lyapunov) on ``robot``, and
    (``reference``) the ratio of its median solve to DiffDrive-v0's under the same load (module docstring)."""
    import gymnasium as gym
    import numpy as np

    from agents import make_controller
    from mobile_envs import ROBOT_ENV_IDS
    from mobile_envs.metrics import episode_metrics
    from mobile_envs.rollout import rollout

    env = gym.make(ROBOT_ENV_IDS[robot], reference_preview=True, episode_seconds=episode_seconds)
    try:
        built = time.perf_counter()
        controller = make_controller("mpc", env, solver=solver)
        build_seconds = time.perf_counter() - built
        paired, observations = reference_run(solver, episode_seconds) if reference else (None, None)
        timed = _TimedPolicy(controller, paired, observations)
        (episode,) = rollout(env, timed, episodes=1, seed=0)
        log = controller.solver_log()
        solved = log["status"][:, 0] != controller.HELD
        (lyapunov,) = rollout(env, make_controller("lyapunov", env), episodes=1, seed=0)
    finally:
        env.close()
    mpc_metrics, lyapunov_metrics = episode_metrics(episode), episode_metrics(lyapunov)
    iterations = log["iterations"][solved, 0]
    ratio = math.nan
    if paired is not None:
        reference_log = paired.solver_log()
        reference_times = reference_log["solve_time"][reference_log["status"][:, 0] != paired.HELD, 0]
        ratio = float(np.median(log["solve_time"][solved, 0]) / np.median(reference_times))
    speed = np.asarray(episode.observations)[:, env.unwrapped.task.layout.index("speed")]
    return {
        "robot": robot,
        "solver": solver,
        "settings": {
            "horizon": controller.horizon,
            "step": controller.step,
            "weights": list(controller.weights),
            "max_iterations": controller.max_iterations,
            "solve_every": controller.solve_every,
            "mode": controller.mode,
            "substeps": controller.substeps,
        },
        "build_seconds": build_seconds,
        "solve_ms": distribution(log["solve_time"][solved, 0]),
        "predict_ms": distribution(timed.times),
        "iterations": {"median": float(np.median(iterations)), "max": int(iterations.max())},
        "failures": controller.failures(),
        "ratio_to_diff_drive": ratio,
        "min_speed": float(speed.min()),
        **{
            key: {"mpc": mpc_metrics[key], "lyapunov": lyapunov_metrics[key]}
            for key in ("rms_position_error", "rms_heading_error")
        },
    }


def run(args: argparse.Namespace) -> int:
    """Time every robot, print the tables and write the JSON if asked; ValueError for a bad episode length."""
    if not 0.0 < args.episode_seconds <= MAX_EPISODE_SECONDS:
        raise ValueError(f"--episode-seconds must be in (0, {MAX_EPISODE_SECONDS:g}] s, got {args.episode_seconds}")
    if args.json:
        check_output_file(args.json, "--json")
    results = [time_robot(robot, args.solver, args.episode_seconds) for robot in args.robots]
    print(f"mobile-envs mpc-timing: solver {args.solver}, seed circle, {args.episode_seconds:g} s episode, "
          f"python {platform.python_version()} (a shared machine: the tails are noisy)")  # fmt: skip
    header = "".join(f"{name:>9}" for name, _ in QUANTILES) + f"{'mean':>9}"
    for row in results:
        settings = row["settings"]
        print(f"\n{row['robot']}: horizon {settings['horizon']} x {settings['step']:g} s, {settings['mode']}, "
              f"{settings['substeps']} sub-step(s), solver built in {row['build_seconds']:.2f} s")  # fmt: skip
        print(f"{'[ms]':<22}{header}{'count':>8}")
        for key, label in (("solve_ms", "solver call"), ("predict_ms", "predict (all)")):
            values = row[key]
            cells = "".join(f"{values[name]:>9.3f}" for name, _ in QUANTILES) + f"{values['mean']:>9.3f}"
            print(f"{label:<22}{cells}{values['count']:>8}")
        met = "met" if row["solve_ms"]["median"] <= TARGET_MS else "NOT met"
        print(f"median solve {row['solve_ms']['median']:.3f} ms (target <= {TARGET_MS:g} ms: {met}); "
              f"SQP iterations median {row['iterations']['median']:g}, max {row['iterations']['max']}; "
              f"failed solves {row['failures']}; x DiffDrive-v0's median under the same load: "
              f"{row['ratio_to_diff_drive']:.2f}")  # fmt: skip
        position, heading = row["rms_position_error"], row["rms_heading_error"]
        print(f"RMS position error [m]: mpc {position['mpc']:.4f}, lyapunov {position['lyapunov']:.4f}; "
              f"RMS heading error [rad]: mpc {heading['mpc']:.4f}, lyapunov {heading['lyapunov']:.4f}; "
              f"min V {row['min_speed']:.3f} m/s")  # fmt: skip
    print("\nsummary: robot, median solve [ms], x DiffDrive-v0, RMS position error [m], min V [m/s]")
    for row in results:
        print(
            f"  {row['robot']:<14}{row['solve_ms']['median']:>8.3f}{row['ratio_to_diff_drive']:>8.2f}"
            f"{row['rms_position_error']['mpc']:>10.4f}{row['min_speed']:>8.3f}"
        )
    if args.json:
        from baselines.evaluate import write_json

        print(f"\nwrote {write_json(args.json, {'results': results})}")
    return 0
