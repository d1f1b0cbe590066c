"""Metrics against known answers on synthetic signals (analytic values, not the code's own output)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mobile_envs import metrics
from mobile_envs.rollout import Episode

DT = 0.01


def times(end: float, start: float = 0.0) -> np.ndarray:
    return start + DT * np.arange(round((end - start) / DT) + 1)


def planar(x: np.ndarray, y: np.ndarray | float = 0.0) -> np.ndarray:
    return np.column_stack([x, np.broadcast_to(y, np.shape(x))])


# -- RMS and final error --------------------------------------------------------------------
def test_rms_of_a_sinusoid_over_whole_periods_is_amplitude_over_root_two():
    t = np.linspace(0.0, 4.0 * np.pi / 0.5, 2513)  # exactly two periods
    assert metrics.rms(t, planar(0.01 * np.sin(0.5 * t))) == pytest.approx(0.01 / math.sqrt(2.0), rel=1e-6)


def test_rms_uses_the_norm_of_both_components():
    t = times(10.0)
    circle = 0.03 * np.column_stack([np.cos(0.7 * t), np.sin(0.7 * t)])  # ‖e‖ = 0.03 at all times
    assert metrics.rms(t, circle) == pytest.approx(0.03, rel=1e-12)


def test_rms_of_a_ramp_is_final_over_root_three():
    t = times(10.0)
    # ∫0^T (a t)² dt / T = a² T² / 3; the trapezoidal error is O(dt²)
    assert metrics.rms(t, planar(0.02 * t)) == pytest.approx(0.2 / math.sqrt(3.0), rel=1e-5)


def test_final_error_is_the_norm_of_the_last_sample():
    error = np.array([[1.0, 1.0], [0.3, -0.4]])
    assert metrics.final_error(error) == pytest.approx(0.5)


# -- settling time --------------------------------------------------------------------------
def test_settling_time_of_an_exponential_decay_is_ln_20_within_dt():
    t = times(10.0)
    settle = metrics.settling_time(t, planar(0.2 * np.exp(-t)), tolerance=0.01)
    assert math.log(20.0) <= settle <= math.log(20.0) + DT


def test_settling_time_is_after_the_last_exit_from_the_band():
    t = times(10.0)
    norm = np.full_like(t, 0.001)
    norm[(t > 3.0) & (t < 4.0)] = 0.05  # leaves the 0.01 m band between 3 and 4 s
    settle = metrics.settling_time(t, planar(0.0 * t, norm))
    assert 4.0 <= settle <= 4.0 + DT


def test_settling_time_is_zero_inside_the_band_and_inf_when_never_settled():
    t = times(5.0)
    assert metrics.settling_time(t, planar(0.005 * np.cos(t))) == 0.0
    assert metrics.settling_time(t, planar(0.2 * np.exp(-0.1 * t))) == math.inf  # still 0.12 m at the end


# -- heading --------------------------------------------------------------------------------
def test_steady_heading_error_is_the_mean_over_the_last_window():
    t = times(20.0)
    # 0.075 rad plus a ripple of two whole periods over the last 5 s (ω = 0.8 π rad/s)
    heading = 0.075 + 0.02 * np.sin(0.8 * np.pi * t) + np.where(t < 15.0, 1.0, 0.0)
    assert metrics.steady_heading_error(t, heading, window=5.0) == pytest.approx(0.075, abs=2e-4)
    assert metrics.final_heading_error(heading) == pytest.approx(0.075, abs=1e-12)


def test_steady_heading_error_near_pi_is_a_circular_mean():
    t = times(10.0)
    heading = np.where(np.arange(t.size) % 2 == 0, np.pi - 0.01, -np.pi + 0.01)  # both 0.01 rad from ±π
    # 501 samples in the window (251 of one sign): the circular mean is π − atan(tan(0.01)/501), ~2e-5 from π
    expected = np.pi - math.atan(math.tan(0.01) / 501)
    assert abs(metrics.steady_heading_error(t, heading)) == pytest.approx(expected, abs=1e-9)
    assert abs(np.mean(heading[t >= 5.0])) < 0.01  # what a plain mean would give


# -- y overshoot ----------------------------------------------------------------------------
def test_y_overshoot_of_a_damped_cosine():
    t = times(20.0)
    y = 0.4 * np.exp(-t) * np.cos(t)  # crosses zero at π/2; |y| then peaks where cos t + sin t = 0, t = 3π/4
    expected = 0.4 * math.exp(-3.0 * math.pi / 4.0) * math.cos(math.pi / 4.0)
    assert metrics.y_overshoot(planar(0.0 * t, y)) == pytest.approx(expected, rel=1e-4)


def test_y_overshoot_when_the_error_starts_at_zero():
    t = times(20.0)
    y = 0.4 * np.exp(-t) * np.sin(t)  # y(0) = 0; positive first, crosses zero at π, peak at 5π/4
    expected = 0.4 * math.exp(-5.0 * math.pi / 4.0) * math.sin(math.pi / 4.0)
    assert metrics.y_overshoot(planar(0.0 * t, y)) == pytest.approx(expected, rel=1e-4)


def test_y_overshoot_ignores_rounding_noise_before_the_error_grows():
    y = np.array([0.0, -1e-15, 0.01, 0.05, 0.02, -0.01, -0.03, -0.005, 0.001])
    assert metrics.y_overshoot(planar(0.0 * y, y)) == pytest.approx(0.03)  # not the 0.05 before the crossing


def test_y_overshoot_is_zero_without_a_crossing():
    t = times(10.0)
    assert metrics.y_overshoot(planar(0.0 * t, 0.3 * np.exp(-t))) == 0.0
    assert metrics.y_overshoot(planar(0.0 * t, 0.0 * t)) == 0.0


# -- oscillation ----------------------------------------------------------------------------
def test_oscillation_amplitude_over_a_window_of_whole_periods():
    t = times(40.0)
    error = planar(0.01 * np.sin(0.5 * t), 0.004 * np.cos(0.5 * t))
    assert metrics.oscillation_amplitude(t, error, window=4.0 * np.pi) == pytest.approx(0.01, rel=1e-4)


def test_oscillation_amplitude_over_5_s_at_half_a_rad_per_s_underestimates_as_documented():
    t = times(40.0)
    error = planar(0.01 * np.sin(0.5 * t))
    # over t in [35, 40] the phase runs 17.5 -> 20 rad: sin rises monotonically from sin 17.5 to sin 20
    expected = 0.01 * (math.sin(20.0) - math.sin(17.5)) / 2.0
    assert metrics.oscillation_amplitude(t, error, window=5.0) == pytest.approx(expected, rel=1e-6)
    assert expected < 0.0095


def test_sinusoid_fit_finds_half_a_rad_per_s_over_the_second_half():
    t = times(40.0)
    error = planar(0.01 * np.sin(0.5 * t))
    frequency, amplitude = metrics.sinusoid_fit(t, error)
    assert frequency == pytest.approx(0.5, rel=1e-3)
    assert amplitude == pytest.approx(0.01, rel=1e-3)


def test_sinusoid_fit_from_less_than_a_period_with_an_offset():
    t = times(20.0)  # second half: 10 s = 0.8 period at 0.5 rad/s
    error = 0.05 * np.column_stack([np.cos(0.5 * t + 0.3), np.sin(0.5 * t + 0.3)]) + [0.01, -0.02]
    frequency, amplitude = metrics.sinusoid_fit(t, error)
    assert frequency == pytest.approx(0.5, rel=1e-2)
    assert amplitude == pytest.approx(0.05, rel=1e-2)


@pytest.mark.parametrize("omega", [3.0, 40.0, 300.0])
def test_sinusoid_fit_fast_oscillations_with_noise(omega):
    t = times(20.0)
    noise = 1e-4 * np.random.default_rng(0).normal(size=t.size)
    frequency, amplitude = metrics.sinusoid_fit(t, planar(0.0 * t, 0.003 * np.sin(omega * t) + noise))
    assert frequency == pytest.approx(omega, rel=1e-3)
    assert amplitude == pytest.approx(0.003, rel=2e-2)


def test_sinusoid_fit_without_oscillation_is_documented_nan():
    t = times(20.0)
    frequency, amplitude = metrics.sinusoid_fit(t, planar(0.0 * t + 0.1))
    assert math.isnan(frequency) and amplitude == 0.0
    frequency, _ = metrics.sinusoid_fit(t, planar(0.2 * np.exp(-t)))  # a decay: slowest ω searched
    assert math.isnan(frequency)


def test_window_must_be_positive():
    with pytest.raises(ValueError, match="window"):
        metrics.oscillation_amplitude(times(1.0), planar(times(1.0)), window=0.0)


# -- effort ---------------------------------------------------------------------------------
def test_control_effort_and_its_normalisation():
    actions = np.tile([3.0, 4.0], (10, 1))
    effort, normalised = metrics.control_effort(actions, np.array([10.0, 10.0]))
    assert effort == pytest.approx(25.0)
    assert normalised == pytest.approx((0.09 + 0.16) / 2.0)


def test_control_effort_clips_to_the_bounds():
    actions = np.array([[20.0, 0.0], [-20.0, 0.0]])
    effort, normalised = metrics.control_effort(actions, np.array([10.0, 5.0]))
    assert effort == pytest.approx(100.0)
    assert normalised == pytest.approx(0.5)


# -- episode_metrics ------------------------------------------------------------------------
def synthetic_episode(point: bool) -> Episode:
    t = times(20.0)
    steps = t.size - 1
    error = planar(0.2 * np.exp(-t), 0.0)
    return Episode(
        time=t,
        pose=np.zeros((t.size, 3)),
        reference_pose=np.zeros((t.size, 3)),
        position_error=error,
        heading_error=0.05 * np.exp(-t),
        steering_angle=None,
        observations=np.zeros((t.size, 12)),
        actions=np.tile([3.0, 4.0], (steps, 1)),
        rewards=np.full(steps, 0.5),
        saturated=np.arange(steps) < steps // 4,
        terminated=False,
        dt=DT,
        action_high=np.array([10.0, 10.0]),
        seed=0,
        controlled_point_error=planar(0.1 * np.exp(-2.0 * t)) if point else None,
    )


def test_episode_metrics_values():
    result = metrics.episode_metrics(synthetic_episode(point=True))
    assert result["duration"] == pytest.approx(20.0)
    assert result["steps"] == 2000
    assert result["terminated"] == 0.0
    # ∫0^20 0.04 e^{-2t} dt / 20 = 0.02 (1 − e^{-40}) / 20
    assert result["rms_position_error"] == pytest.approx(math.sqrt(0.001), rel=1e-4)
    assert result["final_position_error"] == pytest.approx(0.2 * math.exp(-20.0))
    # e_θ = 0.05 e^{-t}: ∫0^20 0.0025 e^{-2t} dt / 20 = 0.0025 / 40
    assert result["rms_heading_error"] == pytest.approx(math.sqrt(0.0025 / 40.0), rel=1e-4)
    assert math.log(20.0) <= result["settling_time"] <= math.log(20.0) + DT
    assert math.log(10.0) / 2.0 <= result["point_settling_time"] <= math.log(10.0) / 2.0 + DT
    assert result["final_point_error"] == pytest.approx(0.1 * math.exp(-40.0))
    assert result["y_overshoot"] == 0.0
    assert result["control_effort"] == pytest.approx(25.0)
    assert result["normalized_control_effort"] == pytest.approx(0.125)
    assert result["saturated_fraction"] == pytest.approx(0.25)
    assert result["mean_reward"] == pytest.approx(0.5)
    assert result["return"] == pytest.approx(1000.0)
    assert math.isnan(result["oscillation_frequency"])  # a decay has no oscillation (documented)
    defined = {key: value for key, value in result.items() if key != "oscillation_frequency"}
    assert all(math.isfinite(value) for value in defined.values()), defined


def test_episode_metrics_omit_point_keys_without_a_controlled_point():
    result = metrics.episode_metrics(synthetic_episode(point=False))
    assert not any("point" in key for key in result)
    assert set(metrics.episode_metrics(synthetic_episode(point=True))) - set(result) == {
        "rms_point_error", "final_point_error", "point_settling_time"
    }
