"""Ship a finished JAX training run (``mobile-envs train --backend jax``) into the package.

    python tools/ship_jax_run.py RUN_DIR [RUN_DIR ...] [--dest baselines/pretrained]

A run is finished when ``RUN_DIR/summary.json`` exists (``baselines/jax_rl/train.py``). For the
run's algorithm ``A`` (ppo, sac) and robot ``R`` (read from the policies' meta), it writes:

- ``<dest>/A-jax_R/seed_<s>.npz``: every seed's policy (``RUN_DIR/policies/seed_<s>.npz``, copied
  byte for byte; tens of kB each). These are the benchmark's ``A-jax`` row on ``R``: every seed
  on the same seeded episodes (``baselines.benchmark``);
- ``<dest>/A-jax_R/record.json``: the command, timesteps per seed, the seeds, each seed's
  seed-circle RMS position error [m] from ``summary.json``, the median seed, the speed;
- ``<dest>/A-jax_R.npz``: the median seed's policy (``summary.json``'s ``median_seed``: by
  seed-circle RMS position error, the lower median for an even count), which
  ``baselines.jax_policy.make_jax_policy("A-jax", env)`` loads. The shipped agent is the median
  seed, never the best.

Seeds already shipped for the same (A, R) that the run does not hold are removed, so the folder
is always one run's seeds. Exit status 1 with a message for a run that is not finished or whose
files disagree (a policy of another robot or algorithm, a median seed without its file).
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:  # run as a script (sys.path[0] is tools/): this checkout's baselines
    sys.path.insert(0, str(ROOT))
DEST = ROOT / "baselines" / "pretrained"
RECORD = "record.json"


def _seed_of(path: Path) -> int:
    return int(path.stem.removeprefix("seed_"))


def ship(run_dir: str | Path, dest: str | Path = DEST) -> dict[str, Any]:
    """Copy the finished run at ``run_dir`` into ``dest`` (module docstring); returns the record written.

    ValueError naming the file for an unfinished run or inconsistent files."""
    from baselines.jax_policy import read_policy

    run_dir, dest = Path(run_dir), Path(dest)
    summary_path = run_dir / "summary.json"
    if not summary_path.is_file():
        raise ValueError(f"{run_dir} is not a finished run: {summary_path} does not exist (is the training done?)")
    summary = json.loads(summary_path.read_text())
    run = json.loads((run_dir / "run.json").read_text()) if (run_dir / "run.json").is_file() else {}
    files = sorted((run_dir / "policies").glob("seed_*.npz"), key=_seed_of)
    if not files:
        raise ValueError(f"{run_dir}/policies holds no seed_<s>.npz")
    algo = summary.get("algo", run.get("algo"))
    metas = {_seed_of(path): read_policy(path)[1] for path in files}
    robots = {meta.get("robot") for meta in metas.values()}
    algos = {meta.get("algo") for meta in metas.values()}
    if len(robots) != 1 or algos != {algo}:
        raise ValueError(f"{run_dir}/policies mixes robots {sorted(map(str, robots))} or algorithms "
                         f"{sorted(map(str, algos))} (the run's algorithm is {algo!r})")  # fmt: skip
    robot = robots.pop()
    seeds = sorted(metas)
    evaluated = {int(row["seed"]): row for row in summary.get("seed_circle", [])}
    if set(evaluated) != set(seeds):
        raise ValueError(f"{summary_path} evaluates seeds {sorted(evaluated)}, {run_dir}/policies holds {seeds}")
    median = int(summary["median_seed"]["seed"])
    if median not in metas:
        raise ValueError(f"{summary_path}: the median seed {median} has no policies/seed_{median}.npz")
    name = f"{algo}-jax_{robot}"
    folder = dest / name
    folder.mkdir(parents=True, exist_ok=True)
    for old in folder.glob("seed_*.npz"):  # another run's seeds: the folder holds one run
        if _seed_of(old) not in metas:
            old.unlink()
    for path in files:
        _copy(path, folder / path.name)
    _copy(run_dir / "policies" / f"seed_{median}.npz", dest / f"{name}.npz")
    timesteps = int(summary.get("timesteps_per_seed", run.get("timesteps", 0)))
    command = (f"mobile-envs train --backend jax --algo {algo} --seeds {len(seeds)} --seed {seeds[0]} "
               f"--env {summary.get('env_id', run.get('env_id'))} --timesteps {run.get('timesteps', timesteps)} "
               f"--out {run_dir.name}")  # fmt: skip
    record = {
        "command": command,
        "algo": algo,
        "env_id": summary.get("env_id", run.get("env_id")),
        "robot": robot,
        "timesteps_per_seed": timesteps,
        "seeds": seeds,
        "median_seed": median,
        "shipped": f"{name}.npz is the median seed by seed-circle RMS position error (20 s, nominal plant), "
        "not the best; every seed is in this folder",
        "seed_circle_rms_position_error_m": {
            str(s): round(float(evaluated[s]["rms_position_error"]), 6) for s in seeds
        },
        "env_steps_per_second": round(float(summary.get("env_steps_per_second", 0.0))),
        "train_seconds": round(float(summary.get("train_seconds", 0.0)), 1),
    }
    temporary = folder / (RECORD + ".tmp")
    temporary.write_text(json.dumps(record, indent=1) + "\n")
    os.replace(temporary, folder / RECORD)
    return record


def _copy(source: Path, target: Path) -> None:
    temporary = target.with_name(target.name + ".tmp")
    shutil.copyfile(source, temporary)
    os.replace(temporary, target)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run_dirs", nargs="+", metavar="RUN_DIR", help="finished run folders (with summary.json)")
    parser.add_argument("--dest", default=str(DEST), help="the package's pretrained folder (default: %(default)s)")
    args = parser.parse_args(argv)
    status = 0
    for run_dir in args.run_dirs:
        try:
            record = ship(run_dir, args.dest)
        except (ValueError, OSError) as error:
            print(f"ship_jax_run: {error}", file=sys.stderr)
            status = 1
            continue
        name = f"{record['algo']}-jax_{record['robot']}"
        print(f"{run_dir}: {len(record['seeds'])} seeds -> {args.dest}/{name}/, median seed {record['median_seed']} "
              f"-> {args.dest}/{name}.npz")  # fmt: skip
    return status


if __name__ == "__main__":
    sys.exit(main())
