"""The reference preview, read by the laws that look ahead (MPC, pure pursuit, Stanley).

With ``reference_preview`` on, the observation holds, for each look-ahead time τ_j [s]
(``mobile_envs.observation``), the reference at t + τ_j seen from the robot now:

    p_j = R(θ)ᵀ (h^d(t + τ_j) − O_m)  [m],      (sin ψ_j, cos ψ_j),  ψ_j = θ^d(t + τ_j) − θ  [rad].

The entries of the plain observation give the sample at τ_0 = 0: p_0 = (e_x, e_y) and
ψ_0 = e_θ. In this robot frame O_m is the origin and the robot heads along x.

Between two samples τ_j ≤ τ ≤ τ_{j+1} the reference is interpolated linearly,
p(τ) = (1 − λ) p_j + λ p_{j+1} with λ = (τ − τ_j)/(τ_{j+1} − τ_j), and its heading by the
normalised linear blend of the unit vectors. On a curve of radius R the interpolated point
lies a distance of at most R (1 − cos(ω^d Δτ / 2)) inside the reference (0.6 mm on the seed
circle at Δτ = 0.1 s); at a preview time it is exact.

Every function here is elementwise over ``xp`` (``agents.base``) and pure, except the checks,
which run once at construction.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping
from typing import Any

from mobile_envs.observation import ObservationLayout
from mobile_envs.validation import check_finite

Value = Any

# The entries of the sample at τ = 0 (the current reference), in (x, y, sin, cos) order.
CURRENT_SAMPLE = ("position_error_x", "position_error_y", "heading_error_sin", "heading_error_cos")
# τ within this of a preview time counts as that time (the times are typed in as decimals) [s].
TIME_TOLERANCE = 1e-9


def require_preview(layout: ObservationLayout, controller: str) -> tuple[float, ...]:
    """The layout's preview times [s], or a ValueError saying the env needs ``reference_preview``."""
    if not layout.preview_times:
        raise ValueError(
            f"the {controller} controller reads the reference preview, but the env's observation has none: make the "
            f"env with reference_preview=True (0.1, 0.2, ..., 1.0 s) or a tuple of times, e.g. "
            f"gym.make('mobile_envs/DiffDrive-v0', reference_preview=True)"
        )
    return layout.preview_times


def sample_names(layout: ObservationLayout) -> list[tuple[float, tuple[str, str, str, str]]]:
    """(τ_j, entry names of (x, y, sin ψ, cos ψ)) for τ_0 = 0 and every preview time, in time order."""
    samples = [(0.0, CURRENT_SAMPLE)]
    for t in layout.preview_times:
        samples.append((t, (f"preview_x_{t:g}s", f"preview_y_{t:g}s", f"preview_heading_sin_{t:g}s",
                            f"preview_heading_cos_{t:g}s")))  # fmt: skip
    return samples


def check_lookahead(name: str, value: float, layout: ObservationLayout, controller: str) -> float:
    """``value`` [s] if 0 < value ≤ the last preview time, else a ValueError naming ``name`` and the range."""
    times = require_preview(layout, controller)
    number = check_finite(name, value, "s")
    if not 0.0 < number <= times[-1] + TIME_TOLERANCE:
        raise ValueError(
            f"{name} must be in (0, {times[-1]:g}] s, the env's reference preview (reference_preview times "
            f"{list(times)}), got {value!r}; shorten it or give the env longer preview times"
        )
    return number


def bracket(layout: ObservationLayout, time: float) -> tuple[tuple[str, ...], tuple[str, ...], float]:
    """(names of the sample at or before ``time``, names of the one after, λ) for interpolation at ``time``.

    ``time`` [s] must lie within [0, last preview time] (see ``check_lookahead``); at a sample
    time λ = 0 and both names are that sample's.
    """
    samples = sample_names(layout)
    for (t0, names0), (t1, names1) in itertools.pairwise(samples):
        if abs(time - t0) <= TIME_TOLERANCE:
            return names0, names0, 0.0
        if t0 < time < t1 - TIME_TOLERANCE:
            return names0, names1, (time - t0) / (t1 - t0)
    last_time, last = samples[-1]
    if abs(time - last_time) <= TIME_TOLERANCE:
        return last, last, 0.0
    raise ValueError(f"time must be in [0, {last_time:g}] s (the reference preview), got {time!r}")


def reference_at(
    xp: Any, fields: Mapping[str, Value], names: tuple[tuple[str, ...], tuple[str, ...], float]
) -> tuple[Value, Value, Value, Value]:
    """(x [m], y [m], sin ψ, cos ψ) of the reference at the time ``names`` (from ``bracket``) was made for.

    Linear in position; the heading's unit vector is blended linearly and renormalised
    (its norm is at least cos(Δψ/2) > 0 for a heading change Δψ < π between samples; the
    guard keeps a degenerate blend finite).
    """
    before, after, weight = names
    x0, y0, s0, c0 = (fields[name] for name in before)
    if weight == 0.0:
        return x0, y0, s0, c0
    x1, y1, s1, c1 = (fields[name] for name in after)
    keep = 1.0 - weight
    sin, cos = keep * s0 + weight * s1, keep * c0 + weight * c1
    norm = xp.maximum(xp.sqrt(sin * sin + cos * cos), 1e-12)
    return keep * x0 + weight * x1, keep * y0 + weight * y1, sin / norm, cos / norm


def timing_speed(xp: Any, fields: Mapping[str, Value], speed_gain: float) -> Value:
    """V = max(0, V^d + k_v s max(0, cos e_θ)) [m/s]: the reference's speed plus a correction of the along-track
    error, never < 0.

    s = e_x cos e_θ + e_y sin e_θ [m] is the current reference point's distance ahead of O_m
    along the reference's heading θ^d (the x entry of R(θ^d)ᵀ (h^d − O_m)); k_v [1/s]. On a path
    followed at the reference's pace (e_θ ≈ 0) the lag obeys ṡ = −k_v s to first order, so the
    robot keeps the reference's timing (a purely geometric law, run at V^d, would drift behind
    or ahead of it).

    Two guards against driving the wrong way:

    - s is measured along θ^d, not along the robot's heading (e_x): with V = V^d + k_v e_x a
      robot facing away from the path with the reference 2 V^d / k_v behind it backs along the
      path at V = −V^d, a stable wrong-way motion (measured on 1 to 3 of the tuner's 64 held-out
      episodes of each robot and law before this form);
    - the correction acts by the fraction max(0, cos e_θ) of the heading that lies along the path:
      a robot facing across or away from the path runs at the reference's pace V^d while the law
      turns it round (a faster one would turn on a wider arc and, on the (2,0) robot, saturate
      its outer wheel), then catches up.

    A robot ahead of the reference (s cos e_θ < −V^d / k_v) waits, V = 0.
    """
    cos = fields["heading_error_cos"]
    along = fields["position_error_x"] * cos + fields["position_error_y"] * fields["heading_error_sin"]
    return xp.maximum(fields["reference_speed"] + speed_gain * along * xp.maximum(cos, 0.0), 0.0)
