"""Tracking metrics of one recorded episode (``mobile_envs.rollout.Episode``).

Each metric is a function of plain arrays (time [s] and errors), so it can be checked on
signals with known answers, and ``episode_metrics`` gathers them for an episode. Errors are
world-frame h^d − O_m unless said otherwise (docs/math.md: errors constant in the robot frame show
in the world frame as sinusoids at ω^d).

Undefined values, and only these, are NaN: ``sinusoid_fit``'s frequency when there is no
oscillation to measure (see there), ``control_effort``, ``saturated_fraction`` and
``mean_reward`` of an episode of no steps. A settling time that never happens is ``inf``
(never settled within the episode), not NaN. The window metrics always include the last
sample, so they are defined for any episode.
"""

from __future__ import annotations

from typing import Any

import numpy as np

Array = np.ndarray

SETTLING_TOLERANCE = 0.01  # [m]
STEADY_WINDOW = 5.0  # [s]
MIN_OSCILLATION = 1e-6  # [m]: an error spread below 1 µm is "no oscillation" (frequency NaN)


def error_norm(error: Array) -> Array:
    """‖e(t)‖ [m] of a (T+1, 2) error; a (T+1,) error is returned as |e(t)|."""
    error = np.asarray(error, dtype=np.float64)
    return np.abs(error) if error.ndim == 1 else np.sqrt(np.sum(error * error, axis=-1))


def rms(time: Array, error: Array) -> float:
    """Time-RMS of ‖e‖ [m]: √(∫ ‖e(t)‖² dt / (t_T − t_0)), trapezoidal rule on the samples.

    The trapezoidal rule makes e = a sin(ω t) over whole periods give a/√2 without the
    end-sample bias of a plain sample mean. One sample only: its norm.
    """
    squared = error_norm(error) ** 2
    time = np.asarray(time, dtype=np.float64)
    if squared.size == 1:
        return float(np.sqrt(squared[0]))
    return float(np.sqrt(np.trapezoid(squared, time) / (time[-1] - time[0])))


def final_error(error: Array) -> float:
    """‖e(t_T)‖ [m] at the last sample."""
    return float(error_norm(error)[-1])


def settling_time(time: Array, error: Array, tolerance: float = SETTLING_TOLERANCE) -> float:
    """First sample time t_k [s] with ‖e(t_j)‖ < tolerance [m] for every j ≥ k, to the end.

    Measured on the samples, so it is late by less than one dt. ``0.0`` if the error is
    below the tolerance from the start; ``inf`` if it is not below at the last sample (never
    settled within the episode). Example: e = 0.2 exp(−t) settles to 0.01 m at ln 20 s.
    """
    norm = error_norm(error)
    outside = np.flatnonzero(norm >= tolerance)
    if outside.size == 0:
        return float(time[0])
    if outside[-1] == norm.size - 1:
        return float("inf")
    return float(time[outside[-1] + 1])


def _window(time: Array, window: float | None) -> Array:
    """Boolean mask of the samples with t ≥ t_T − window (the second half when window is None)."""
    time = np.asarray(time, dtype=np.float64)
    if window is None:
        return time >= (time[0] + time[-1]) / 2.0
    if not window > 0.0:
        raise ValueError(f"window must be > 0 s, got {window!r}")
    return time >= time[-1] - window - 1e-9 * max(1.0, abs(time[-1]))


def final_heading_error(heading_error: Array) -> float:
    """e_θ(t_T) = θ^d − θ [rad] at the last sample, signed, in (−π, π]."""
    return float(np.asarray(heading_error)[-1])


def steady_heading_error(time: Array, heading_error: Array, window: float = STEADY_WINDOW) -> float:
    """Circular mean of e_θ over the last ``window`` seconds [rad], signed.

    atan2(mean sin e_θ, mean cos e_θ): equals the plain mean for small errors and stays right
    for errors near ±π, where a plain mean of wrapped angles would not. (Static decoupling on
    a circle of radius R tends to the constant asin(d/R), docs/math.md.)
    """
    angles = np.asarray(heading_error, dtype=np.float64)[_window(time, window)]
    return float(np.arctan2(np.mean(np.sin(angles)), np.mean(np.cos(angles))))


def y_overshoot(error: Array, zero_band: float = 1e-9) -> float:
    """Peak overshoot of the world-frame y error [m].

    With e_y = error[:, 1] and s the sign of its first sample with |e_y| > ``zero_band`` [m]
    (the band keeps rounding noise, e.g. at a start on the reference, from setting the sign),
    the y error "first crosses zero" at the first later sample k0 with s e_y(t_k0) ≤ 0. The
    overshoot is max_{k ≥ k0} |e_y(t_k)|, the largest |e_y| from that crossing to the end of
    the episode (so a sustained oscillation after the crossing counts too). 0.0 if e_y never
    crosses zero, or never leaves the band: no overshoot. The report: "the error in y
    overshoots to 0.16 m then settles".
    """
    y = np.asarray(error, dtype=np.float64)[:, 1]
    outside = np.flatnonzero(np.abs(y) > zero_band)
    if outside.size == 0:
        return 0.0
    first = outside[0]
    crossed = np.flatnonzero(np.sign(y[first]) * y[first:] <= 0.0)
    if crossed.size == 0:
        return 0.0
    return float(np.max(np.abs(y[first + crossed[0] :])))


def oscillation_amplitude(time: Array, error: Array, window: float = STEADY_WINDOW) -> float:
    """Half the peak-to-peak of each world-frame error component over the last ``window`` s, max of x and y [m].

    max over c in (x, y) of (max e_c − min e_c) / 2 on t ≥ t_T − window. For a sinusoid this is
    its amplitude only if the window holds at least a full period: at ω^d = 0.5 rad/s (period
    12.6 s) a 5 s window sees less than half a period and under-estimates it; use
    ``sinusoid_fit`` (any window of at least half a period) for the amplitude of a slow
    oscillation.
    """
    part = np.asarray(error, dtype=np.float64)[_window(time, window)]
    return float(np.max((part.max(axis=0) - part.min(axis=0)) / 2.0))


def sinusoid_fit(
    time: Array, error: Array, window: float | None = None, max_frequency: float | None = None
) -> tuple[float, float]:
    """Dominant frequency ω [rad/s] and amplitude [m] of the world-frame error oscillation.

    Over the window (default: the second half of the episode, of length W) both components
    e_c, c = x, y, have their mean removed. The peak of their summed, zero-padded power
    spectrum locates ω roughly; then a least-squares fit of e_c(t) ≈ a_c + b_c cos ωt +
    c_c sin ωt on a fine grid of ω within ±2 FFT bins (±4π/W) of that peak, refined by a
    parabola through the best point and its neighbours, gives ω; the amplitude is the larger
    √(b_c² + c_c²). The fit matters because an FFT alone resolves only 2π/W (0.6 rad/s for a
    10 s window, useless at ω^d = 0.5 rad/s), while the fit recovers a clean sinusoid from
    half a period of data. ω is searched in [π/W, min(max_frequency, π/dt)] (half a period in
    the window up to the Nyquist rate). Returns (NaN, 0.0) when the error's spread in the
    window is below 1e-6 m (no oscillation worth a frequency), a NaN frequency when the
    best fit is the slowest ω searched (a drift slower than the window resolves), and (NaN,
    NaN) for a window of fewer than 4 samples.
    """
    time = np.asarray(time, dtype=np.float64)
    mask = _window(time, window)
    t = time[mask] - time[mask][0]
    centred = np.asarray(error, dtype=np.float64)[mask]
    centred = centred - centred.mean(axis=0)
    if t.size < 4:
        return float("nan"), float("nan")
    if np.max(np.abs(centred)) < MIN_OSCILLATION:
        return float("nan"), 0.0
    span, step = t[-1], float(np.median(np.diff(t)))
    low = np.pi / span
    high = np.pi / step if max_frequency is None else min(max_frequency, np.pi / step)
    if not high > low:
        return float("nan"), float("nan")
    size = 8 * 2 ** int(np.ceil(np.log2(t.size)))
    power = np.sum(np.abs(np.fft.rfft(centred, n=size, axis=0)) ** 2, axis=-1)
    omega = 2.0 * np.pi * np.fft.rfftfreq(size, step)
    inside = (omega >= low) & (omega <= high)
    peak = omega[inside][np.argmax(power[inside])]
    grid = np.linspace(max(low, peak - 4.0 * np.pi / span), min(high, peak + 4.0 * np.pi / span), 81)
    residual = _fit_residual(grid, t, centred)
    best = int(np.argmin(residual))
    if best == 0 and grid[0] == low:
        return float("nan"), _fit_amplitude(grid[0], t, centred)
    frequency = grid[best]
    if 0 < best < grid.size - 1:
        r0, r1, r2 = residual[best - 1 : best + 2]
        curvature = r0 - 2.0 * r1 + r2
        if curvature > 0.0:
            frequency += 0.5 * (r0 - r2) / curvature * (grid[1] - grid[0])
    return float(frequency), _fit_amplitude(frequency, t, centred)


def _design(frequency: float, t: Array) -> Array:
    return np.column_stack([np.ones_like(t), np.cos(frequency * t), np.sin(frequency * t)])


def _fit_residual(grid: Array, t: Array, signal: Array) -> Array:
    """Sum over components of the least-squares residual of a + b cos ωt + c sin ωt, per ω in grid."""
    phase = np.outer(grid, t)
    basis = np.stack([np.ones_like(phase), np.cos(phase), np.sin(phase)], axis=1)  # (G, 3, n)
    gram = basis @ basis.transpose(0, 2, 1)  # (G, 3, 3)
    rhs = basis @ signal  # (G, 3, components)
    coefficients = np.linalg.solve(gram + 1e-12 * np.eye(3), rhs)
    explained = np.sum(coefficients * rhs, axis=(1, 2))
    return np.sum(signal * signal) - explained


def _fit_amplitude(frequency: float, t: Array, signal: Array) -> float:
    coefficients, *_ = np.linalg.lstsq(_design(frequency, t), signal, rcond=None)
    return float(np.max(np.hypot(coefficients[1], coefficients[2])))


def control_effort(actions: Array, action_high: Array) -> tuple[float, float]:
    """Mean ‖u‖² [(rad/s)²] and the normalised mean ‖u/u_max‖²/m [1, in [0, 1]] over the steps.

    u is the command clipped to ±action_high (what the motors could deliver; the tricycle's
    steering stop, which can cut β̇ further, is not modelled here). The normalised value is
    the effort term of the env's reward. NaN for an episode of no steps.
    """
    actions = np.asarray(actions, dtype=np.float64)
    if actions.shape[0] == 0:
        return float("nan"), float("nan")
    high = np.asarray(action_high, dtype=np.float64)
    applied = np.clip(actions, -high, high)
    effort = np.mean(np.sum(applied * applied, axis=-1))
    normalised = np.mean((applied / high) ** 2)
    return float(effort), float(normalised)


def episode_metrics(
    episode: Any,
    tolerance: float = SETTLING_TOLERANCE,
    steady_window: float = STEADY_WINDOW,
    frequency_window: float | None = None,
) -> dict[str, float]:
    """All metrics of one ``Episode`` as floats (keys and units below).

    - ``duration`` [s], ``steps``, ``terminated`` (1.0 if the env ended it: tracking lost).
    - ``rms_position_error``, ``final_position_error`` [m]: of O_m (``rms``, ``final_error``).
    - ``settling_time`` [s]: of O_m to ``tolerance`` (inf if never).
    - ``rms_heading_error`` [rad]: time-RMS of the wrapped e_θ (``rms``).
    - ``final_heading_error``, ``steady_heading_error`` [rad] (last ``steady_window`` s).
    - ``y_overshoot`` [m].
    - ``oscillation_amplitude`` [m]: half peak-to-peak over the last ``steady_window`` s.
    - ``oscillation_frequency`` [rad/s], ``oscillation_fit_amplitude`` [m]: ``sinusoid_fit``
      over ``frequency_window`` s (default the second half of the episode).
    - ``control_effort`` [(rad/s)²], ``normalized_control_effort`` [1].
    - ``saturated_fraction`` [1]: fraction of steps whose command was clipped or stopped (``info["saturated"]``).
    - ``mean_reward``, ``return``.
    - Only when the episode has a controlled point (static decoupling): ``rms_point_error``,
      ``final_point_error`` [m], ``point_settling_time`` [s] of P'. The keys are absent, not
      NaN, for other controllers.
    """
    time, error = episode.time, episode.position_error
    frequency, fit_amplitude = sinusoid_fit(time, error, frequency_window)
    effort, normalised = control_effort(episode.actions, episode.action_high)
    rewards = np.asarray(episode.rewards, dtype=np.float64)
    metrics = {
        "duration": float(time[-1] - time[0]),
        "steps": float(episode.steps),
        "terminated": float(episode.terminated),
        "rms_position_error": rms(time, error),
        "final_position_error": final_error(error),
        "settling_time": settling_time(time, error, tolerance),
        "rms_heading_error": rms(time, episode.heading_error),
        "final_heading_error": final_heading_error(episode.heading_error),
        "steady_heading_error": steady_heading_error(time, episode.heading_error, steady_window),
        "y_overshoot": y_overshoot(error),
        "oscillation_amplitude": oscillation_amplitude(time, error, steady_window),
        "oscillation_frequency": frequency,
        "oscillation_fit_amplitude": fit_amplitude,
        "control_effort": effort,
        "normalized_control_effort": normalised,
        "saturated_fraction": float(np.mean(episode.saturated)) if episode.steps else float("nan"),
        "mean_reward": float(np.mean(rewards)) if rewards.size else float("nan"),
        "return": float(np.sum(rewards)),
    }
    point = episode.controlled_point_error
    if point is not None:
        metrics["rms_point_error"] = rms(time, point)
        metrics["final_point_error"] = final_error(point)
        metrics["point_settling_time"] = settling_time(time, point, tolerance)
    return metrics
