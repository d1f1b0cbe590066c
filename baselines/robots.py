"""The robots the baselines score, and which controllers drive each.

``BENCHMARK_ROBOTS`` are the five types of Campion's classification with a registered env, in
his order (δ_m, δ_s) = (3,0), (2,0), (2,1), (1,1), (1,2). ``mobile_envs.ROBOT_ENV_IDS`` also
holds ``"wheeled"`` (``mobile_envs/Wheeled-v0``, any wheel table: the user's own robot, by
default the tricycle's table), which is not a type of its own and so no row of the benchmark;
``--robots`` does not offer it. The commands built on the two hand-written robots' claims and
solvers (``bench``, ``reproduce``, ``mpc-timing``) keep ``HAND_WRITTEN_ROBOTS``.

Which controllers drive a robot (``drives``): PPO drives every robot that has a shipped agent,
the JAX-trained rows (``LEARNED_ROWS``: ``ppo-jax``, ``sac-jax``) every robot with shipped seeds
(``baselines/pretrained/<name>_<robot>/seed_<s>.npz``, ``tools/ship_jax_run.py``);
an analytic law drives the robots ``agents.controllers_for(robot)`` names (decided from the
robot's wheel table). A law's tuned row (``NAME (tuned)``) needs the robot's entry in
``agents/tuned_gains.yml`` besides.
"""

from __future__ import annotations

import functools

from mobile_envs import ROBOT_TYPES  # (δ_m, δ_s) of each named robot, in Campion's order

BENCHMARK_ROBOTS = tuple(ROBOT_TYPES)
HAND_WRITTEN_ROBOTS = ("diff_drive", "tricycle")
TUNED_SUFFIX = " (tuned)"
LEARNED_ROWS = ("ppo-jax", "sac-jax")  # rows over every shipped training seed (baselines.jax_policy.JAX_AGENTS)


@functools.cache
def learned_seeds(robot: str, label: str) -> tuple[int, ...]:
    """The shipped training seeds of the learned row ``label`` (``LEARNED_ROWS``) on ``robot``; () if none."""
    from baselines.jax_policy import shipped_seed_paths

    return tuple(int(path.stem.removeprefix("seed_")) for path in shipped_seed_paths(label, robot))


@functools.cache
def laws_for(robot: str) -> tuple[str, ...]:
    """The analytic controllers (names of ``agents.CONTROLLERS``) that drive ``robot``."""
    import agents

    return tuple(name for name in agents.controllers_for(robot) if name in agents.CONTROLLERS)


@functools.cache
def has_tuned_gains(robot: str, law: str) -> bool:
    """Whether ``agents/tuned_gains.yml`` holds gains of ``law`` for ``robot``."""
    from agents import tuned_gains

    try:
        tuned_gains(robot, law)
    except ValueError:
        return False
    return True


def robot_title(robot: str) -> str:
    """``robot`` with its type, e.g. ``"omni (3,0)"``, for figure titles (the name alone if not benchmarked)."""
    if robot not in ROBOT_TYPES:
        return robot
    mobility, steerability = ROBOT_TYPES[robot]
    return f"{robot} ({mobility},{steerability})"


def drives(robot: str, label: str) -> bool:
    """Whether the row ``label`` (a controller name, ``NAME (tuned)``, ``ppo`` or a ``LEARNED_ROWS`` name) applies
    to ``robot``."""
    if label == "ppo":
        from baselines.ppo_agent import pretrained_path

        return pretrained_path(robot).is_file()
    if label in LEARNED_ROWS:
        return bool(learned_seeds(robot, label))
    law = label.removesuffix(TUNED_SUFFIX)
    if law not in laws_for(robot):
        return False
    return law == label or has_tuned_gains(robot, law)
