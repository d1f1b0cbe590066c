"""Driving direction and heading: the rule that flags an episode driven the wrong way.

Position error alone cannot tell a robot that follows the reference from one that follows it
backwards: on the (1,1) tricycle a law can track h^d with O_m at ~1 mm while driving in reverse
with θ = θ^d + π. The benchmark, the robustness sweep and the tuner therefore check every
episode with one rule:

- V = ẋ cos θ + ẏ sin θ [m/s], the measured forward speed of O_m along its heading, and
  V^d = ẋ^d cos θ^d + ẏ^d sin θ^d, the reference's along θ^d, from the recorded poses
  (forward differences over one control period);
- ``reverse_fraction`` = the fraction of the steps with |V^d| ≥ ``MIN_REFERENCE_SPEED`` on which
  V V^d < 0 (NaN when the reference never moves that fast: it has no direction to drive in);
- the episode is **wrong way** when ``reverse_fraction`` > ``REVERSE_LIMIT`` (against the
  reference on most steps) or the steady heading error (circular mean of e_θ over the last
  5 s, ``mobile_envs.metrics.steady_heading_error``) exceeds ``HEADING_LIMIT`` = 3π/4 in
  magnitude (≈ π: facing backwards).

A row of a table (several episodes) carries ``wrong_way_rate``, the fraction of its episodes
that are wrong way, and ``wrong_way`` (the flag): true when any is. A flagged row is marked
``WRONG_WAY_MARK`` and never ranked best; the tuner counts a wrong-way episode as
``WRONG_WAY_COST`` (a lost track) instead of its RMS position error.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

MIN_REFERENCE_SPEED = 0.05  # [m/s]: slower reference steps have no driving direction to check
REVERSE_LIMIT = 0.5  # fraction of the steps: "most steps"
HEADING_LIMIT = 0.75 * math.pi  # [rad]: |steady heading error| above this is "≈ π"
WRONG_WAY_COST = 2.0  # [m]: the env's max_position_error, the tuner's cost of a wrong-way episode
WRONG_WAY_MARK = "†"
WRONG_WAY_NOTE = (
    f"{WRONG_WAY_MARK} wrong way: in at least one episode the robot drove against the reference on most steps "
    f"or its heading error stayed near π (|mean e_θ over the last 5 s| > 3π/4); not ranked (baselines/direction.py)"
)


def forward_speed(pose: Any, dt: float) -> np.ndarray:
    """V_k = ((x_{k+1} − x_k) cos θ_k + (y_{k+1} − y_k) sin θ_k) / dt [m/s] of a (T+1, 3) pose; shape (T,)."""
    pose = np.asarray(pose, dtype=np.float64)
    step = np.diff(pose[:, :2], axis=0)
    return (step[:, 0] * np.cos(pose[:-1, 2]) + step[:, 1] * np.sin(pose[:-1, 2])) / dt


def reverse_fraction(pose: Any, reference_pose: Any, dt: float) -> float:
    """The fraction of the steps with |V^d| ≥ ``MIN_REFERENCE_SPEED`` on which V V^d < 0; NaN if none."""
    speed, reference = forward_speed(pose, dt), forward_speed(reference_pose, dt)
    moving = np.abs(reference) >= MIN_REFERENCE_SPEED
    if not moving.any():
        return float("nan")
    return float(np.mean(speed[moving] * reference[moving] < 0.0))


def is_wrong_way(reverse: float, steady_heading_error: float) -> bool:
    """The rule of the module docstring on one episode's ``reverse_fraction`` and steady e_θ [rad]."""
    return bool((math.isfinite(reverse) and reverse > REVERSE_LIMIT) or abs(steady_heading_error) > HEADING_LIMIT)


def direction_metrics(episode: Any) -> dict[str, float]:
    """``reverse_fraction`` and ``wrong_way`` (1.0 or 0.0) of a ``mobile_envs.rollout.Episode``."""
    from mobile_envs.metrics import steady_heading_error

    reverse = reverse_fraction(episode.pose, episode.reference_pose, episode.dt)
    heading = steady_heading_error(episode.time, episode.heading_error)
    return {"reverse_fraction": reverse, "wrong_way": float(is_wrong_way(reverse, heading))}


def row_flags(per_episode: Sequence[Mapping[str, float]]) -> dict[str, Any]:
    """``wrong_way_rate`` (fraction of the episodes that are wrong way) and the row's flag ``wrong_way``."""
    rate = float(np.mean([m["wrong_way"] for m in per_episode]))
    return {"wrong_way_rate": rate, "wrong_way": rate > 0.0}


def episode_cost(rms_position_error: float, wrong_way: bool) -> float:
    """The tuner's cost of one episode [m]: its RMS position error, at least ``WRONG_WAY_COST`` if wrong way."""
    return max(WRONG_WAY_COST, float(rms_position_error)) if wrong_way else float(rms_position_error)
