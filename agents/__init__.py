"""Scripted controllers (static decoupling, dynamic decoupling, Lyapunov) with SB3's ``predict`` interface.

>>> import gymnasium as gym, mobile_envs
>>> from agents import make_controller
>>> env = gym.make("mobile_envs/Tricycle-v0", model_error=0.1)
>>> controller = make_controller("lyapunov", env)
>>> observation, info = env.reset(seed=0)
>>> action, _ = controller.predict(observation)

Each law is also a pure function over an array namespace (floats, numpy, ``jax.numpy``
under ``jit``), for rollouts outside the Gymnasium loop (``agents.base``):

>>> import numpy as np
>>> fields = observation.astype(np.float64)[:, None]  # entries in layout order, batch of 1
>>> state = controller.initial_state(np, np.zeros(1))
>>> drive, steering_rate, state = controller.act(np, controller.nominal_params, fields, state)

A robot with m actuators (a table robot, e.g. ``mobile_envs/Omni-v0``) returns its m actions
then the state: ``*actions, state = controller.act(...)``.

``CONTROLLERS`` maps a name to a factory ``(env, **gains) -> Controller``, and
``SEARCH_SPACES`` the same names to the gains ``mobile-envs tune`` searches (``agents.gains``):

============  =======================================================================
static        ``StaticDecoupling``: P' ahead of O_m, K_p = 10 (2,0) / 5 (1,1), d = 0.15 m
dynamic       ``DynamicDecoupling(start="kick")``: O_m's ḧ = w, the report's 0.1 s open-loop kick, every type
hybrid        ``DynamicDecoupling`` (default ``start="hybrid"``): static until moving, then dynamic, every type
lyapunov      ``Lyapunov``: K_x = 5.4, K_y = 11.3, K_θ = 44.8
mpc           ``MPC``: nonlinear MPC on CasADi (optional extra ``mpc``) over the robot's compiled model, every type
pure_pursuit  ``PurePursuit``: the preview's point 0.3 s ahead, V = V^d + 2 s ≥ 0, every type
stanley       ``Stanley``: k = 2.5 1/s, k_s = 0.5 m/s, the same V, every type
============  =======================================================================

``mpc``, ``pure_pursuit`` and ``stanley`` read the reference preview: make their env with
``reference_preview=True`` (``PREVIEW_CONTROLLERS``).

``controllers_for(robot)`` names the laws that drive a robot (a robot object, or a registered
name resolved through ``mobile_envs.registry``), decided from its wheel table, never from its
name (``APPLIES``): ``static`` every table with two outputs to decouple; ``lyapunov``, pure
pursuit and Stanley every table that admits O_m's unicycle twist
(``agents.pure_pursuit.geometric_applies``); dynamic and hybrid decoupling every δ_m = 3 table
and every table that admits that twist (``agents.dynamic_decoupling.dynamic_plan``); MPC every
table with a driven wheel (its problem is written over the robot's compiled model,
``agents.mpc``). So all seven laws drive each of the five types and Wheeled-v0 with Table 2.1.

``make_controller(name, env, gains="tuned")`` takes the gains tuned for the env's robot from
the shipped ``agents/tuned_gains.yml`` (keyed by registered name) instead of the report's. A
robot without an entry for the law falls back to the report's gains (the laws' defaults)
where the file has no entry for that robot at all (Wheeled-v0's user table); a robot with
entries for other laws but not this one is an error naming the command that makes it.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from agents import dynamic_decoupling, mpc
from agents.base import DEFAULT_OFFSET, Controller, resolve_robot
from agents.dynamic_decoupling import HYBRID_SEARCH_SPACE, KICK_SEARCH_SPACE, DynamicDecoupling
from agents.gains import GAIN_SETS, GainRange, load_tuned_entries, tuned_gains
from agents.lyapunov import LYAPUNOV_SEARCH_SPACE, Lyapunov, lyapunov_applies
from agents.pure_pursuit import PURE_PURSUIT_SEARCH_SPACE, PurePursuit, geometric_applies
from agents.stanley import STANLEY_SEARCH_SPACE, Stanley
from agents.static_decoupling import STATIC_SEARCH_SPACE, StaticDecoupling, check_static_plan, static_plan
from mobile_envs.validation import check_choice


def _kick(env: Any, **gains: Any) -> Controller:
    return DynamicDecoupling.from_env(env, **{"start": "kick", **gains})


def _mpc(env: Any, **gains: Any) -> Controller:
    from agents.mpc import MPC  # imports CasADi only when an MPC is made

    return MPC.from_env(env, **gains)


CONTROLLERS: dict[str, Callable[..., Controller]] = {
    "static": StaticDecoupling.from_env,
    "dynamic": _kick,
    "hybrid": DynamicDecoupling.from_env,
    "lyapunov": Lyapunov.from_env,
    "mpc": _mpc,
    "pure_pursuit": PurePursuit.from_env,
    "stanley": Stanley.from_env,
}
# Controllers that read the reference preview (their env needs reference_preview=True).
PREVIEW_CONTROLLERS = ("mpc", "pure_pursuit", "stanley")
# The laws written for every type of robot (agents.table): they drive the table robots.
TABLE_CONTROLLERS = ("static", "lyapunov")


def _static_applies(robot: Any) -> bool:
    try:
        check_static_plan(robot.table, static_plan(robot.table), DEFAULT_OFFSET, 0.0)
    except ValueError:
        return False
    return True


APPLIES: dict[str, Callable[[Any], bool]] = {
    "static": _static_applies,
    "dynamic": lambda robot: dynamic_decoupling.dynamic_applies(robot.table),
    "hybrid": lambda robot: dynamic_decoupling.hybrid_applies(robot.table),
    "lyapunov": lambda robot: lyapunov_applies(robot.table),
    "mpc": lambda robot: mpc.applies(robot),
    "pure_pursuit": lambda robot: geometric_applies(robot.table),
    "stanley": lambda robot: geometric_applies(robot.table),
}
"""Per law, whether it drives a robot, from the robot's protocol (its table's structure, its integrators)."""


NOT_DRIVEN: dict[str, str] = {
    "static": "not defined: no two outputs to decouple on this table",
    "dynamic": dynamic_decoupling.NOT_DEFINED,
    "hybrid": dynamic_decoupling.NOT_DEFINED + "; or its static start phase is singular",
    "lyapunov": "not defined: the table cannot make O_m's unicycle twist",
    "mpc": "not defined: the table has no driven wheel, or steers a castor beside simulated castors",
    "pure_pursuit": "not defined: the table cannot follow an arc of O_m along its heading (the unicycle twist)",
    "stanley": "not defined: the table cannot follow an arc of O_m along its heading (the unicycle twist)",
}
"""Per law, the reason printed in a table's empty cell for a robot the law does not drive (``why_not``)."""


def why_not(name: str, robot: Any) -> str | None:
    """None if the law ``name`` drives ``robot`` (a robot, or a registered name), else the reason it does not."""
    if name not in CONTROLLERS:
        raise ValueError(f"controller must be one of {sorted(CONTROLLERS)}, got {name!r}")
    return None if APPLIES[name](resolve_robot(robot)) else NOT_DRIVEN[name]


def controllers_for(robot: Any) -> tuple[str, ...]:
    """The names of the laws (keys of ``CONTROLLERS``) that drive ``robot`` (a robot, or a registered name)."""
    model = resolve_robot(robot)
    return tuple(name for name in CONTROLLERS if APPLIES[name](model))


SEARCH_SPACES: dict[str, dict[str, GainRange]] = {
    "static": STATIC_SEARCH_SPACE,
    "dynamic": KICK_SEARCH_SPACE,
    "hybrid": HYBRID_SEARCH_SPACE,
    "lyapunov": LYAPUNOV_SEARCH_SPACE,
    "mpc": mpc.MPC_SEARCH_SPACE,
    "pure_pursuit": PURE_PURSUIT_SEARCH_SPACE,
    "stanley": STANLEY_SEARCH_SPACE,
}


def make_controller(name: str, env: Any, gains: str = "report", **overrides: Any) -> Controller:
    """The controller called ``name`` (a key of ``CONTROLLERS``) for ``env``.

    ``gains``: ``"report"`` (the report's gains, the laws' defaults) or ``"tuned"`` (the
    entry for the env's robot in ``agents/tuned_gains.yml``, ``agents.gains.tuned_gains``; the
    report's for a robot the file has no entry for).
    Keyword ``overrides`` (the law's ``configure`` keywords) take precedence over either.
    """
    if name not in CONTROLLERS:
        raise ValueError(f"controller must be one of {sorted(CONTROLLERS)}, got {name!r}")
    check_choice("gains", gains, GAIN_SETS)
    task = getattr(getattr(env, "unwrapped", env), "task", None)
    robot = getattr(task, "robot", None)
    if robot is not None:  # (not a mobile_envs env: from_env below says so)
        laws = controllers_for(robot)
        if name not in laws:
            raise ValueError(
                f"the {name!r} law does not drive the {robot.name} robot; the laws that do are {list(laws)}"
            )
    if gains == "tuned" and robot is not None:
        try:
            overrides = {**tuned_gains(robot.name, name), **overrides}
        except ValueError:
            if robot.name in load_tuned_entries():  # the robot's gains are shipped: a missing law is an error
                raise
            # A robot the file does not hold (Wheeled-v0's user table): the report's gains.
    return CONTROLLERS[name](env, **overrides)


__all__ = [
    "APPLIES",
    "CONTROLLERS",
    "NOT_DRIVEN",
    "PREVIEW_CONTROLLERS",
    "SEARCH_SPACES",
    "TABLE_CONTROLLERS",
    "Controller",
    "DynamicDecoupling",
    "GainRange",
    "Lyapunov",
    "PurePursuit",
    "Stanley",
    "StaticDecoupling",
    "controllers_for",
    "make_controller",
    "tuned_gains",
    "why_not",
]
