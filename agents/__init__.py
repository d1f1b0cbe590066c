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

``CONTROLLERS`` maps a name to a factory ``(env, **gains) -> Controller``:

=========  =======================================================================
static     ``StaticDecoupling``: P' ahead of O_m, K_p = 10 (2,0) / 5 (1,1), d = 0.15 m
dynamic    ``DynamicDecoupling(start="kick")``: the report's 0.1 s open-loop kick
hybrid     ``DynamicDecoupling`` (default ``start="hybrid"``): static until moving, then dynamic
lyapunov   ``Lyapunov``: K_x = 5.4, K_y = 11.3, K_θ = 44.8
=========  =======================================================================
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from agents.base import Controller
from agents.dynamic_decoupling import DynamicDecoupling
from agents.lyapunov import Lyapunov
from agents.static_decoupling import StaticDecoupling


def _kick(env: Any, **gains: Any) -> Controller:
    return DynamicDecoupling.from_env(env, **{"start": "kick", **gains})


CONTROLLERS: dict[str, Callable[..., Controller]] = {
    "static": StaticDecoupling.from_env,
    "dynamic": _kick,
    "hybrid": DynamicDecoupling.from_env,
    "lyapunov": Lyapunov.from_env,
}


def make_controller(name: str, env: Any, **gains: Any) -> Controller:
    """The controller called ``name`` (a key of ``CONTROLLERS``) for ``env``, with optional gains."""
    if name not in CONTROLLERS:
        raise ValueError(f"controller must be one of {sorted(CONTROLLERS)}, got {name!r}")
    return CONTROLLERS[name](env, **gains)


__all__ = ["CONTROLLERS", "Controller", "DynamicDecoupling", "Lyapunov", "StaticDecoupling", "make_controller"]
