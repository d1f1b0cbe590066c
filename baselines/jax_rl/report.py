"""A JAX run's seeds against the analytic laws, with ``baselines.stats``: IQM, intervals, P(improvement), profiles.

    python -m baselines.jax_rl.report RUN_DIR [--episodes 4] [--seconds 20] [--figure FILE]

Every seed's policy (``RUN_DIR/policies/seed_<s>.npz``) and every law that drives the robot
(``baselines.robots.laws_for``, nominal gains; not those that read a reference preview, which the
policies' observation lacks, MPC among them) run the same episodes (seeds 0 … episodes − 1)
of each scenario (the seed circle and random references, nominal plant) on the numpy env; the
score is the RMS position error [m] (``mobile_envs.metrics.episode_metrics``). The run is
reported by the IQM over seeds × episodes with its stratified (by scenario) bootstrap 95 %
interval, a law by its IQM over episodes, and the run's probability of improvement over each
law; ``--figure`` writes the performance profiles.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import numpy as np

SCENARIOS = {"seed circle": {"trajectory": "seed-circle"}, "random": {"trajectory": "random"}}


def scores(run_dir: str | Path, episodes: int = 4, seconds: float = 20.0) -> dict[str, dict[str, Any]]:
    """{method: {scenario: array}}: the run's (seeds, episodes) RMS position errors [m] and each law's (episodes,)."""
    import gymnasium as gym

    import mobile_envs  # noqa: F401
    from agents import PREVIEW_CONTROLLERS, make_controller
    from baselines.jax_policy import load_jax_policy, observation_kwargs
    from baselines.robots import laws_for
    from mobile_envs.metrics import episode_metrics
    from mobile_envs.rollout import rollout

    run_dir = Path(run_dir)
    run = json.loads((run_dir / "run.json").read_text())
    files = sorted((run_dir / "policies").glob("seed_*.npz"), key=lambda p: int(p.stem.split("_")[1]))
    if not files:
        raise FileNotFoundError(f"{run_dir}/policies holds no seed_<s>.npz (is the run finished?)")
    options = observation_kwargs(files[0])
    label = f"{run['algo']}-jax ({len(files)} seeds)"
    out: dict[str, dict[str, Any]] = {label: {}}
    for scenario, kwargs in SCENARIOS.items():
        env = gym.make(run["env_id"], episode_seconds=seconds, **kwargs, **options)
        robot = env.unwrapped.task.robot.name

        def errors(policy: Any, env: Any = env) -> np.ndarray:
            recorded = rollout(env, policy, episodes=episodes, seed=0)
            return np.array([episode_metrics(e)["rms_position_error"] for e in recorded])

        out[label][scenario] = np.stack([errors(load_jax_policy(f, env)) for f in files])
        for law in (name for name in laws_for(robot) if name not in PREVIEW_CONTROLLERS):
            out.setdefault(law, {})[scenario] = errors(make_controller(law, env))
        env.close()
    return out


def main(argv: list[str] | None = None) -> int:
    from baselines import stats

    parser = argparse.ArgumentParser(prog="python -m baselines.jax_rl.report", description=__doc__.splitlines()[0])
    parser.add_argument("run_dir")
    parser.add_argument("--episodes", type=int, default=4)
    parser.add_argument("--seconds", type=float, default=20.0)
    parser.add_argument("--figure", default=None)
    args = parser.parse_args(argv)
    table = scores(args.run_dir, args.episodes, args.seconds)
    run_label = next(iter(table))
    laws = [name for name in table if name != run_label]
    summary = stats.summarize(table, laws)
    print(f"RMS position error [m], IQM [95 % stratified bootstrap]; {args.episodes} episodes of {args.seconds:g} s "
          f"per scenario ({', '.join(SCENARIOS)})")  # fmt: skip
    for name, item in summary.items():
        per = ", ".join(f"{s} {stats.iqm(v):.4f}" for s, v in table[name].items())
        print(f"  {name:<24} {item['iqm']}   ({per})")
    for law, estimate in summary[run_label]["improvement"].items():
        print(f"  P({run_label} better than {law}) = {estimate}")
    seeds = table[run_label]
    per_seed = np.mean([np.mean(v, axis=1) for v in seeds.values()], axis=0)
    print("  per seed (mean over scenarios and episodes): " + ", ".join(f"{e:.4f}" for e in per_seed))
    if args.figure:
        print(f"  wrote {stats.plot_performance_profiles(table, args.figure)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
