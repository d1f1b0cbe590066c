"""Per 2000-step episode of MPC on one env: the time in ``predict``, the CasADi solves' share and the rest (Python).

    python tools/time_mpc_python.py [--episodes 3]

Random-reference episodes (seeds 0, 1, …) with the preview; the solve time is each period's
``SolveReport.solve_time`` (the solver call alone), so ``predict − solver`` is the Python around it.
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym

import mobile_envs  # noqa: F401  (registers the ids)
from baselines.evaluate import make_policy

ROBOTS = ("Omni", "DiffDrive", "SteerCastor", "Tricycle", "DoubleSteer")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=3)
    args = parser.parse_args()
    for robot in ROBOTS:
        env = gym.make(f"mobile_envs/{robot}-v0", reference_preview=True, trajectory="random")
        policy = make_policy("mpc", env)
        predict = solver = 0.0
        solves = 0
        for episode in range(args.episodes):
            observation, _ = env.reset(seed=episode)
            state = None
            for _ in range(2000):
                begin = time.perf_counter()
                action, state = policy.predict(observation, state=state)
                predict += time.perf_counter() - begin
                solver += sum(report.solve_time for report in policy.diagnostics)
                solves += sum(report.status != "held" for report in policy.diagnostics)
                observation, _, terminated, truncated, _ = env.step(action)
                if terminated or truncated:
                    break
        n = args.episodes
        each = solver / max(solves, 1) * 1e3
        print(f"{robot:12s} predict {predict / n:.3f} s/episode, solver {solver / n:.3f}, "
              f"Python {(predict - solver) / n:.3f} ({solves / n:.0f} solves, {each:.2f} ms each)")


if __name__ == "__main__":
    main()
