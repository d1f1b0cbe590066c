"""``mobile-envs evaluate``: run one controller on one env and print its tracking metrics.

    mobile-envs evaluate --env mobile_envs/DiffDrive-v0 --controller lyapunov \\
        --trajectory seed-circle --model-error 0.1 --episodes 3 --json out.json

prints one row of metrics (``mobile_envs.metrics.episode_metrics``) per episode and their
mean, and with ``--json PATH`` writes them (and, with ``--series``, every episode's time
series). Episode j is seeded ``--seed + j``; ``--vector`` runs the episodes side by side in the
native vector env, in batches of up to ``VECTOR_BATCH`` (same results, faster for many
episodes). A run of several episodes prints its progress on stderr (``--no-progress``: none).
``--gains tuned`` runs an analytic law with its gains of ``agents/tuned_gains.yml``;
``--wheel-table FILE`` gives ``mobile_envs/Wheeled-v0`` its robot (``load_wheel_table``).
``--episodes`` is at most ``MAX_EPISODES`` (1,000) and episodes × steps at most
``MAX_RECORDED_STEPS`` (every episode is recorded in full).

Errors: arguments argparse can check (unknown ``--controller`` or ``--trajectory``, a
non-integer or < 1 ``--episodes``, a non-number) exit through ``parser.error`` (status 2,
usage line). Values only the env or the model loader can judge (unknown ``--env``,
``--model-error`` out of range, a missing or wrong ``--model`` file) raise ValueError or
FileNotFoundError, which ``baselines.cli.main`` prints as ``mobile-envs evaluate: error:
<message>`` on stderr, status 2.

JSON: numbers as numbers; a settling time that never happened (inf) as the string ``"inf"``
and an undefined metric (NaN, see ``mobile_envs.metrics``) as ``null``, so the file is strict
JSON. It is written to a temporary file and renamed, so an interrupted run leaves no
half-written file.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from baselines.cli import MAX_EPISODES, check_counts, check_output_file, check_recorded_steps
from mobile_envs import REFERENCES

CONTROLLERS = ("static", "dynamic", "hybrid", "lyapunov", "mpc", "pure_pursuit", "stanley", "ppo")
DEFAULT_ENV = "mobile_envs/DiffDrive-v0"
GAIN_SETS = ("report", "tuned")  # agents.make_controller's gain sets
VECTOR_BATCH = 256  # sub-envs of one --vector batch
PROGRESS_SECONDS = 2.0  # [s] between two progress lines

# (metric key, column header, format, meaning) of the printed table; the JSON holds every metric.
TABLE_COLUMNS: tuple[tuple[str, str, str, str], ...] = (
    ("rms_position_error", "rms e [m]", ".4f", "time-RMS of the position error ‖h^d − O_m‖"),
    ("final_position_error", "final e [m]", ".4f", "position error at the end"),
    ("settling_time", "settle [s]", ".2f", "time after which ‖h^d − O_m‖ stays below 0.01 m"),
    ("rms_point_error", "rms e_P' [m]", ".4f", "time-RMS of the error of the static law's controlled point P'"),
    ("point_settling_time", "settle_P' [s]", ".2f", "settling time of P' (0.01 m)"),
    ("final_heading_error", "e_th end [rad]", ".4f", "heading error θ^d − θ at the end"),
    ("steady_heading_error", "e_th last5s [rad]", ".4f", "mean heading error over the last 5 s"),
    ("y_overshoot", "y over [m]", ".4f", "largest world-frame y error after it first crosses zero"),
    ("oscillation_amplitude", "osc last5s [m]", ".4f", "half the peak-to-peak world-frame error over the last 5 s"),
    ("oscillation_frequency", "osc freq [rad/s]", ".3f", "frequency of that oscillation (nan: none to measure)"),
    ("normalized_control_effort", "effort [1]", ".4f", "mean (u/u_max)², the reward's effort term"),
    ("saturated_fraction", "sat [1]", ".3f", "fraction of steps whose command was clipped"),
    ("return", "return", ".1f", "sum of the env's rewards"),
    ("terminated", "lost", ".0f", "1 if the episode ended early because the position error passed the limit"),
)
VALUE_LEGEND = "inf: never settled within the episode; nan: undefined; -: not measured for this controller"


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {text!r}")
    return value


def configure(parser: argparse.ArgumentParser) -> None:
    """The arguments of ``mobile-envs evaluate``."""
    parser.add_argument("--env", default=DEFAULT_ENV, help=f"registered env id (default {DEFAULT_ENV})")
    parser.add_argument("--controller", choices=CONTROLLERS, default="lyapunov", help="policy (default lyapunov)")
    parser.add_argument(
        "--trajectory",
        default="seed-circle",
        choices=sorted(REFERENCES),
        metavar="NAME",
        help=f"reference trajectory, one of {', '.join(sorted(REFERENCES))} (default seed-circle)",
    )
    parser.add_argument("--model-error", type=float, default=0.0, help="IKM model error ε in (-0.5, 0.5) (default 0)")
    parser.add_argument(
        "--episodes", type=_positive_int, default=1, help=f"number of episodes, 1 to {MAX_EPISODES:,} (default 1)"
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of the first episode (default 0)")
    parser.add_argument("--episode-seconds", type=float, default=None, help="episode length [s] (default 20)")
    parser.add_argument("--observation-noise", type=float, default=0.0, help="observation noise std (default 0)")
    parser.add_argument("--vector", action="store_true", help="run the episodes at once in the native vector env")
    parser.add_argument(
        "--gains", choices=GAIN_SETS, default="report",
        help="an analytic law's gains: the report's or the tuned ones of agents/tuned_gains.yml (default report)",
    )
    parser.add_argument("--model", default=None, help="PPO model zip for --controller ppo (default: the shipped one)")
    parser.add_argument(
        "--wheel-table", default=None, metavar="FILE",
        help="mobile_envs/Wheeled-v0 only: the robot's wheel table, a YAML or JSON list of wheels (each a mapping "
        "of mobile_envs.wheels.Wheel's fields: kind, ell, alpha, radius, beta, ..., driven, steered)",
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress lines on stderr")
    parser.add_argument("--json", dest="json_path", default=None, metavar="PATH", help="write the metrics as JSON")
    parser.add_argument("--series", action="store_true", help="with --json: include every episode's time series")


def load_wheel_table(path: str | Path) -> list[dict[str, Any]]:
    """The wheel table in the YAML or JSON file ``path``: a list of mappings of
    ``mobile_envs.wheels.Wheel``'s fields (or a mapping whose ``wheels`` is that list), as
    ``gym.make("mobile_envs/Wheeled-v0", wheel_table=...)`` takes it (and checks it)."""
    import yaml

    path = Path(path)
    if path.is_dir():
        raise ValueError(f"--wheel-table {path}: is a folder; give a .yml or .json file")
    if not path.is_file():
        raise FileNotFoundError(f"--wheel-table {path}: no such file")
    try:
        document = yaml.safe_load(path.read_text(encoding="utf-8"))  # JSON is YAML
    except (yaml.YAMLError, UnicodeDecodeError) as error:
        raise ValueError(f"--wheel-table {path}: not valid YAML or JSON ({' '.join(str(error).split())})") from None
    wheels = document.get("wheels") if isinstance(document, dict) else document
    if not isinstance(wheels, list) or not wheels or not all(isinstance(wheel, dict) for wheel in wheels):
        raise ValueError(
            f"--wheel-table {path}: must hold a list of wheels, each a mapping of mobile_envs.wheels.Wheel's fields "
            "(e.g. - {kind: fixed, ell: 0.2, alpha: 1.5708, radius: 0.05, beta: 0.0, driven: true}), got "
            f"{type(document).__name__}"
        )
    return wheels


def make_policy(name: str, env: Any, model: str | None = None, **gains: Any) -> Any:
    """The policy called ``name`` (one of ``CONTROLLERS``) for ``env`` (single or native vector env).

    Analytic controllers come from ``agents.make_controller(name, env, **gains)``; ``"ppo"``
    loads ``baselines.ppo_agent.load_agent(model, env)`` (``model=None``: the shipped agent);
    ``"ppo-jax"`` / ``"sac-jax"`` (``baselines.jax_policy.JAX_AGENTS``) load
    ``baselines.jax_policy.make_jax_policy(name, env, model)`` (``model=None``: the shipped median seed).
    ``model`` is refused for analytic controllers and ``gains`` for PPO, rather than ignored.
    """
    from baselines.jax_policy import JAX_AGENTS

    if name in JAX_AGENTS:  # a JAX-trained policy file (model=None: the shipped median seed)
        if gains:
            raise ValueError(f"the {name} controller takes no gains, got {sorted(gains)}")
        from baselines.jax_policy import make_jax_policy

        return make_jax_policy(name, env, model)
    if name not in CONTROLLERS:
        raise ValueError(f"controller must be one of {[*CONTROLLERS, *JAX_AGENTS]}, got {name!r}")
    if name == "ppo":
        if gains:
            raise ValueError(f"the ppo controller takes no gains, got {sorted(gains)}")
        from baselines.ppo_agent import load_agent

        return load_agent(model, env)
    if model is not None:
        raise ValueError(f"a model file is only used with the ppo controller, not {name!r}; drop --model")
    from agents import make_controller

    return make_controller(name, env, **gains)


def make_env(env_id: str, episodes: int, vector: bool, **env_kwargs: Any) -> Any:
    """``gym.make(env_id)`` or, with ``vector``, the native vector env of ``episodes`` sub-envs."""
    import gymnasium as gym

    import mobile_envs

    if env_id not in mobile_envs.ENV_IDS:
        raise ValueError(f"env must be one of {list(mobile_envs.ENV_IDS)}, got {env_id!r}")
    if vector:
        return gym.make_vec(env_id, num_envs=episodes, vectorization_mode="vector_entry_point", **env_kwargs)
    return gym.make(env_id, **env_kwargs)


def evaluate(
    env_id: str,
    controller: str,
    episodes: int = 1,
    seed: int = 0,
    vector: bool = False,
    model: str | None = None,
    gains: str = "report",
    progress: Any = None,
    **env_kwargs: Any,
) -> tuple[list[Any], list[dict[str, float]]]:
    """Run ``controller`` on ``env_id`` for ``episodes`` episodes; returns (episodes, their metrics).

    For ``"ppo"`` the env gets the observation options the agent was trained with
    (``baselines.ppo_agent.observation_kwargs``, e.g. ``previous_action=True``) unless
    ``env_kwargs`` sets them; the preview controllers get ``reference_preview=True``.
    ``gains``: an analytic law's gain set (``agents.make_controller``). Episode j is seeded
    ``seed + j``; they run one at a time, or with ``vector`` in batches of up to
    ``VECTOR_BATCH`` sub-envs (the same episodes), and ``progress(done, episodes)`` is called
    after each episode (batch).
    """
    from agents import PREVIEW_CONTROLLERS
    from mobile_envs.metrics import episode_metrics
    from mobile_envs.rollout import rollout

    if controller in PREVIEW_CONTROLLERS:  # it reads the reference preview (agents.preview)
        env_kwargs.setdefault("reference_preview", True)
    if controller == "ppo":  # make the env with the observation the agent was trained on
        from baselines.ppo_agent import observation_kwargs
        from mobile_envs import ROBOT_ENV_IDS

        robots = {known: robot for robot, known in ROBOT_ENV_IDS.items()}
        if env_id in robots:
            env_kwargs = {**observation_kwargs(model, robots[env_id]), **env_kwargs}
    from baselines.jax_policy import JAX_AGENTS

    learned = controller == "ppo" or controller in JAX_AGENTS
    if controller in JAX_AGENTS:  # the observation the policy file was trained on
        from baselines.jax_policy import observation_kwargs, pretrained_jax_path
        from mobile_envs import ROBOT_ENV_IDS

        robot = {known: robot for robot, known in ROBOT_ENV_IDS.items()}.get(env_id)
        path = Path(model) if model is not None else pretrained_jax_path(controller, robot) if robot else None
        if path is not None and path.is_file():
            env_kwargs = {**observation_kwargs(path), **env_kwargs}
    batch = min(episodes, VECTOR_BATCH) if vector else 1
    env = make_env(env_id, batch, vector, **env_kwargs)
    try:
        if learned and gains != "report":
            raise ValueError(f"--gains {gains} is for the analytic laws; the {controller} controller has no gains")
        policy = make_policy(controller, env, model, **({} if learned else {"gains": gains}))
        recorded: list[Any] = []
        for start in range(0, episodes, batch):
            recorded += rollout(env, policy, episodes=min(batch, episodes - start), seed=seed + start)
            if progress is not None:
                progress(len(recorded), episodes)
    finally:
        env.close()
    return recorded, [episode_metrics(episode) for episode in recorded]


def mean_metrics(rows: Sequence[dict[str, float]]) -> dict[str, float]:
    """Plain mean over episodes of every metric (inf if one episode never settled, NaN if one is undefined)."""
    keys = [key for key in rows[0] if all(key in row for row in rows)]
    return {key: math.fsum(row[key] for row in rows) / len(rows) for key in keys}


def format_table(rows: Sequence[dict[str, float]], seeds: Sequence[int]) -> str:
    """One line per episode plus the mean; columns of ``TABLE_COLUMNS`` that some row has."""
    columns = [column for column in TABLE_COLUMNS if any(column[0] in row for row in rows)]
    labels = [str(seed) for seed in seeds] + ["mean"]
    table_rows = [*rows, mean_metrics(rows)]
    lines = [
        [label] + [_cell(row.get(key), fmt) for key, _, fmt, _ in columns]
        for label, row in zip(labels, table_rows, strict=True)
    ]
    header = ["seed"] + [title for _, title, _, _ in columns]
    widths = [max(len(header[i]), *(len(line[i]) for line in lines)) for i in range(len(header))]
    text = [" ".join(cell.rjust(width) for cell, width in zip(line, widths, strict=True)) for line in [header, *lines]]
    text.insert(1, " ".join("-" * width for width in widths))
    return "\n".join(text)


def format_legend(rows: Sequence[dict[str, float]]) -> str:
    """What each printed column of ``format_table`` means, and the special values."""
    columns = [column for column in TABLE_COLUMNS if any(column[0] in row for row in rows)]
    width = max(len(title) for _, title, _, _ in columns)
    lines = [f"  {title:<{width}}  {meaning}" for _, title, _, meaning in columns]
    return "\n".join(["columns:", *lines, f"  {VALUE_LEGEND}"])


def episode_limit(env_id: str, **env_kwargs: Any) -> tuple[float, int]:
    """The episode length limit [s] (truncation time) and steps of ``gym.make(env_id, **env_kwargs)``."""
    env = make_env(env_id, 1, False, **env_kwargs)
    try:
        task = env.unwrapped.task
        return float(task.max_steps * task.dt), int(task.max_steps)
    finally:
        env.close()


def _progress_lines(controller: str, env_id: str, every: float = PROGRESS_SECONDS) -> Any:
    """``progress(done, total)`` printing "evaluate: done/total episodes (t s)" on stderr, at most every
    ``every`` seconds and at the end."""
    start = time.perf_counter()
    last = [start]

    def progress(done: int, total: int) -> None:
        now = time.perf_counter()
        if done == total or now - last[0] >= every:
            last[0] = now
            print(f"evaluate: {done}/{total} episodes of {controller} on {env_id} ({now - start:.1f} s)",
                  file=sys.stderr, flush=True)  # fmt: skip

    return progress


def describe_episodes(episodes: Sequence[Any], limit: float) -> str:
    """"N episode(s) of at most L s" and, for each one that ended earlier, when and why."""
    text = f"{len(episodes)} episode(s) of at most {limit:g} s"
    early = [episode for episode in episodes if episode.time[-1] < limit - 0.5 * episode.dt]
    for episode in early:
        why = "tracking lost: position error above max_position_error" if episode.terminated else "cut short"
        text += f"; seed {episode.seed} ended at {episode.time[-1]:g} s ({why})"
    return text


def _cell(value: float | None, fmt: str) -> str:
    if value is None:
        return "-"
    if math.isnan(value):
        return "nan"
    if math.isinf(value):
        return "inf" if value > 0 else "-inf"
    return format(value, fmt)


def _json_value(value: Any) -> Any:
    """Strict-JSON form: numpy to lists, inf to "inf", NaN to null."""
    if isinstance(value, dict):
        return {key: _json_value(item) for key, item in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_value(item) for item in value]
    if hasattr(value, "tolist"):
        return _json_value(value.tolist())
    if isinstance(value, float):
        if math.isnan(value):
            return None
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
    return value


def _series(episode: Any) -> dict[str, Any]:
    names = ("time", "pose", "reference_pose", "position_error", "heading_error", "steering_angle", "observations",
             "actions", "rewards", "saturated", "controlled_point_error")
    return {name: getattr(episode, name) for name in names if getattr(episode, name) is not None}


def write_json(path: str | Path, document: dict[str, Any]) -> Path:
    """Write ``document`` as strict JSON through a temporary file renamed into place."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    temporary = path.with_name(path.name + ".tmp")
    try:
        with open(temporary, "w", encoding="utf-8") as handle:
            json.dump(_json_value(document), handle, indent=1, allow_nan=False)
        os.replace(temporary, path)
    finally:  # a failed write or rename (PATH a folder, a full disk) leaves no PATH.tmp behind
        with contextlib.suppress(FileNotFoundError):
            temporary.unlink()
    return path


def run(args: argparse.Namespace) -> int:
    """Evaluate, print the table and its legend, write the JSON if asked.

    A value the env or the model loader refuses raises ValueError or FileNotFoundError, which
    ``baselines.cli.main`` prints as one line with status 2.
    """
    if args.series and args.json_path is None:
        raise ValueError("--series needs --json PATH (the series go into the JSON file)")
    json_path = check_output_file(args.json_path, "--json") if args.json_path is not None else None
    check_counts(("--episodes", args.episodes, MAX_EPISODES))
    env_kwargs: dict[str, Any] = {
        "trajectory": args.trajectory,
        "model_error": args.model_error,
        "observation_noise": args.observation_noise,
    }
    if args.episode_seconds is not None:
        env_kwargs["episode_seconds"] = args.episode_seconds
    if args.wheel_table is not None:
        env_kwargs["wheel_table"] = load_wheel_table(args.wheel_table)
    limit, steps = episode_limit(args.env, **env_kwargs)  # checks the env and its keywords first
    check_recorded_steps(args.episodes, steps)
    report = None if args.no_progress or args.episodes == 1 else _progress_lines(args.controller, args.env)
    episodes, rows = evaluate(args.env, args.controller, args.episodes, args.seed, args.vector, args.model,
                              args.gains, report, **env_kwargs)  # fmt: skip
    seeds = [episode.seed for episode in episodes]
    gains = f", {args.gains} gains" if args.controller != "ppo" else ""
    print(f"{args.controller}{gains} on {args.env}, trajectory {args.trajectory}, model error {args.model_error:g}, "
          f"observation noise {args.observation_noise:g}, {describe_episodes(episodes, limit)}")
    print(format_table(rows, seeds))
    print(format_legend(rows))
    if args.json_path is not None:
        document = {
            "env": args.env,
            "controller": args.controller,
            "gains": None if args.controller == "ppo" else args.gains,
            "model": args.model,
            "seed": args.seed,
            "env_kwargs": env_kwargs,
            "episodes": [
                {"seed": seed, "metrics": row, **({"series": _series(episode)} if args.series else {})}
                for seed, row, episode in zip(seeds, rows, episodes, strict=True)
            ],
            "mean": mean_metrics(rows),
        }
        print(f"wrote {write_json(json_path, document)}")
    return 0
