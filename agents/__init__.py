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
dynamic       ``DynamicDecoupling(start="kick")``: the report's 0.1 s open-loop kick
hybrid        ``DynamicDecoupling`` (default ``start="hybrid"``): static until moving, then dynamic
lyapunov      ``Lyapunov``: K_x = 5.4, K_y = 11.3, K_θ = 44.8
mpc           ``MPC``: nonlinear MPC on CasADi (optional extra ``mpc``), 20 stages of 0.05 s
pure_pursuit  ``PurePursuit``: the preview's point 0.3 s ahead, V = V^d + 2 e_x
stanley       ``Stanley`` (tricycle only): k = 2.5 1/s, k_s = 0.5 m/s, V = V^d + 2 e_x
============  =======================================================================

``mpc``, ``pure_pursuit`` and ``stanley`` read the reference preview: make their env with
``reference_preview=True`` (``PREVIEW_CONTROLLERS``); ``ROBOT_ONLY`` names the laws that are
for one robot.

``controllers_for(robot_name)`` names the laws that drive a robot: every law for
``"diff_drive"`` (Stanley's only for ``"tricycle"``), and ``static`` and ``lyapunov`` (written
for every type, ``agents.table``) for the robots built from a wheel table: ``"omni"``,
``"steer_castor"``, ``"double_steer"``, ``"wheeled"`` (Lyapunov only where the table admits
the unicycle twist, which ``make_controller`` checks on the env's table).

``make_controller(name, env, gains="tuned")`` takes the gains tuned for the env's robot from
the shipped ``agents/tuned_gains.yml`` instead of the report's. The file holds static and
Lyapunov for the three named table robots (``omni``, ``steer_castor``, ``double_steer``); a
table robot without an entry (``Wheeled-v0``'s user table) falls back to the report's gains
(the laws' defaults), where a hand-written robot's missing entry is an error.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from agents.base import ROBOT_NAMES, Controller
from agents.dynamic_decoupling import HYBRID_SEARCH_SPACE, KICK_SEARCH_SPACE, DynamicDecoupling
from agents.gains import GAIN_SETS, GainRange, tuned_gains
from agents.lyapunov import LYAPUNOV_SEARCH_SPACE, Lyapunov
from agents.pure_pursuit import PurePursuit
from agents.stanley import Stanley
from agents.static_decoupling import STATIC_SEARCH_SPACE, StaticDecoupling
from mobile_envs.validation import check_choice
from mobile_envs.wheeled import TABLE_ROBOTS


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
# Controllers defined for one robot only (every other one drives both).
ROBOT_ONLY = {"stanley": "tricycle"}
# The laws written for the robots built from a wheel table (agents.table).
TABLE_CONTROLLERS = ("static", "lyapunov")
# The robots built from a wheel table (mobile_envs.wheeled): the named types and Wheeled-v0's.
TABLE_ROBOT_NAMES = (*TABLE_ROBOTS, "wheeled")


def controllers_for(robot_name: str) -> tuple[str, ...]:
    """The names of the laws (keys of ``CONTROLLERS``) that drive the robot ``robot_name``.

    ``"diff_drive"`` / ``"tricycle"``: every law but those of ``ROBOT_ONLY`` for the other one;
    a table robot (``TABLE_ROBOT_NAMES``): ``TABLE_CONTROLLERS``.
    """
    if robot_name in ROBOT_NAMES:
        return tuple(name for name in CONTROLLERS if ROBOT_ONLY.get(name, robot_name) == robot_name)
    if robot_name in TABLE_ROBOT_NAMES:
        return TABLE_CONTROLLERS
    raise ValueError(f"robot_name must be one of {[*ROBOT_NAMES, *TABLE_ROBOT_NAMES]}, got {robot_name!r}")


SEARCH_SPACES: dict[str, dict[str, GainRange]] = {
    "static": STATIC_SEARCH_SPACE,
    "dynamic": KICK_SEARCH_SPACE,
    "hybrid": HYBRID_SEARCH_SPACE,
    "lyapunov": LYAPUNOV_SEARCH_SPACE,
}


def make_controller(name: str, env: Any, gains: str = "report", **overrides: Any) -> Controller:
    """The controller called ``name`` (a key of ``CONTROLLERS``) for ``env``.

    ``gains``: ``"report"`` (the report's gains, the laws' defaults) or ``"tuned"`` (the
    entry for the env's robot in ``agents/tuned_gains.yml``, ``agents.gains.tuned_gains``; the
    report's for a table robot without one).
    Keyword ``overrides`` (the law's ``configure`` keywords) take precedence over either.
    """
    if name not in CONTROLLERS:
        raise ValueError(f"controller must be one of {sorted(CONTROLLERS)}, got {name!r}")
    check_choice("gains", gains, GAIN_SETS)
    task = getattr(getattr(env, "unwrapped", env), "task", None)
    robot = getattr(getattr(task, "robot", None), "name", None)
    if robot is not None:  # (not a mobile_envs env: from_env below says so)
        laws = controllers_for(robot) if robot in (*ROBOT_NAMES, *TABLE_ROBOT_NAMES) else ()
        if name not in laws:
            raise ValueError(f"the {name!r} law does not drive the {robot} robot; the laws that do are {list(laws)}")
    if gains == "tuned" and robot is not None:
        try:
            overrides = {**tuned_gains(robot, name), **overrides}
        except ValueError:
            if robot not in TABLE_ROBOT_NAMES:  # a hand-written robot's gains are shipped: their absence is an error
                raise
            # A table robot without an entry (Wheeled-v0's user table, a law not tuned there): the report's gains.
    return CONTROLLERS[name](env, **overrides)


__all__ = [
    "CONTROLLERS",
    "PREVIEW_CONTROLLERS",
    "ROBOT_ONLY",
    "SEARCH_SPACES",
    "TABLE_CONTROLLERS",
    "TABLE_ROBOT_NAMES",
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
]
