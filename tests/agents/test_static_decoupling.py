"""Static decoupling against its known answers (docs/math.md, "Facts"), both robots."""

from __future__ import annotations

import math

import numpy as np
import pytest
from controller_runs import ANGULAR_SPEED, DT, OFFSET, RADIUS, WHEELBASE, dominant_frequency, run_episode

import mobile_envs  # noqa: F401
from agents import StaticDecoupling
from mobile_envs.params import DiffDriveParams, TricycleParams


def _late(log, after: float = 5.0):
    return log.t >= after


def test_diff_drive_steady_state_on_the_seed_circle():
    """P' converges; e_θ → asin(d/R); V → ω^d √(R² − d²).

    Steady state: P' on the circle at speed R ω^d, the body turning at ω^d, so
    ḣ_P' = V e_θ + d ω^d e_⊥ has |ḣ_P'|² = V² + d² ω^d² = R² ω^d², and ḣ_P' (direction θ^d)
    leads e_θ by atan(d ω^d / V) = asin(d/R): θ^d − θ = +asin(d/R) (the robot points outwards).
    """
    log = run_episode("diff_drive", "static")
    late = _late(log)
    assert np.max(np.linalg.norm(log.e_point[late], axis=-1)) < 1e-3
    assert np.max(np.abs(log.eth[late] - math.asin(OFFSET / RADIUS))) < 1e-3
    assert np.max(np.abs(log.speed[late] - ANGULAR_SPEED * math.sqrt(RADIUS**2 - OFFSET**2))) < 1e-3
    # O_m itself does not converge: it stays d from h^d (P' = h^d, O_m = P' − d e_θ).
    assert np.linalg.norm(log.e[-1]) == pytest.approx(OFFSET, abs=1e-3)


def test_tricycle_steady_state_on_the_seed_circle():
    """The (1,1) steady state, derived from the geometry.

    On a steady circle the instantaneous centre of rotation C is the circle's centre. It lies
    on the rear axle line at ρ = L / tan β from O_m, and the front wheel centre F = O_m + L e_θ
    rolls perpendicular to CF, so |CF| = L / sin β and P' = F + d n is at |CP'|² = |CF|² + d²
    = R²: sin β = L / √(R² − d²). Then V = ρ ω^d = ω^d √(R² − d² − L²), and the heading error
    is the angle at C between C→O_m and C→P': e_θ = β + atan(d / |CF|) = β + asin(d/R).
    """
    beta = math.asin(WHEELBASE / math.sqrt(RADIUS**2 - OFFSET**2))
    log = run_episode("tricycle", "static")
    late = _late(log, 8.0)
    assert np.max(np.linalg.norm(log.e_point[late], axis=-1)) < 1e-3
    assert np.max(np.abs(log.steering[late] - beta)) < 1e-3
    assert np.max(np.abs(log.eth[late] - (beta + math.asin(OFFSET / RADIUS)))) < 1e-3
    speed = ANGULAR_SPEED * math.sqrt(RADIUS**2 - OFFSET**2 - WHEELBASE**2)
    assert np.max(np.abs(log.speed[late] - speed)) < 1e-3


@pytest.mark.parametrize("robot", ["diff_drive", "tricycle"])
@pytest.mark.parametrize("kp_dt", [1.5, 1.8])
def test_sampled_error_recursion_contracts_by_one_minus_kp_dt(robot, kp_dt):
    """With a zero-order hold, e_{k+1} = e_k + dt (ḣ^d − w) + O(dt²) = (1 − K_p dt) e_k + O(dt²).

    Measured over steps 2..5 (the first step may saturate the wheels), while the error is
    large enough that the O(dt²) terms are negligible.
    """
    log = run_episode(robot, "static", steps=8, fast=True, kp=kp_dt / DT)
    error = np.linalg.norm(log.e_point, axis=-1)
    ratio = (error[5] / error[2]) ** (1.0 / 3.0)
    assert ratio == pytest.approx(abs(1.0 - kp_dt), rel=0.06)


@pytest.mark.parametrize("robot", ["diff_drive", "tricycle"])
def test_sampled_law_converges_below_kp_dt_2_and_not_above(robot):
    stable = run_episode(robot, "static", steps=300, fast=True, kp=1.8 / DT)
    unstable = run_episode(robot, "static", steps=300, fast=True, kp=2.2 / DT)
    assert np.linalg.norm(stable.e_point[-1]) < 1e-6
    assert np.all(np.isfinite(unstable.action))
    assert np.min(np.linalg.norm(unstable.e_point[-100:], axis=-1)) > 0.05  # never settles


def test_diff_drive_stability_threshold_includes_the_arc_of_the_held_command():
    """The lateral channel's exact threshold is K_p dt (1 + V dt / (2d)) < 2, not K_p dt < 2.

    Over one period with (V, ω) held, P' moves sideways by d ω dt + V ω dt²/2 =
    d ω dt (1 + V dt / (2d)) (O_m's arc adds V ω dt²/2), so the lateral error contracts by
    1 − K_p dt (1 + V dt / (2d)). At V = ω^d √(R² − d²) ≈ 1 m/s, d = 0.15 m, dt = 0.01 s the
    bound is K_p dt < 1.936: 1.92 converges and 1.96 does not.
    """
    speed = ANGULAR_SPEED * math.sqrt(RADIUS**2 - OFFSET**2)
    threshold = 2.0 / (1.0 + speed * DT / (2.0 * OFFSET))
    assert 1.92 < threshold < 1.96
    assert np.linalg.norm(run_episode("diff_drive", "static", steps=1000, fast=True, kp=1.92 / DT).e_point[-1]) < 1e-6
    assert np.linalg.norm(run_episode("diff_drive", "static", steps=1000, fast=True, kp=1.96 / DT).e_point[-1]) > 1e-2


@pytest.mark.parametrize("model_error", [0.1, -0.1])
def test_diff_drive_model_error_gives_a_constant_robot_frame_error(model_error):
    """ε scales r and L alike: V = V_c / (1 + ε), ω = ω_c. The longitudinal channel then needs
    K_p e_x ≈ ε V_ss, so |e_P'| → |ε| ω^d √(R² − d²) / K_p (to O((ω^d/K_p)²)); in the world frame
    the constant robot-frame error turns at ω^d."""
    kp = 10.0
    log = run_episode("diff_drive", "static", model_error=model_error)
    late = _late(log, 8.0)
    expected = abs(model_error) * ANGULAR_SPEED * math.sqrt(RADIUS**2 - OFFSET**2) / kp
    magnitude = np.linalg.norm(log.e_point[late], axis=-1)
    assert np.max(np.abs(magnitude - expected)) < 0.03 * expected
    frequency, bin_width = dominant_frequency(log.t, log.e_point[:, 0])
    assert abs(frequency - ANGULAR_SPEED / (2.0 * np.pi)) <= bin_width


@pytest.mark.parametrize("model_error", [0.1, -0.1])
def test_tricycle_model_error_bounded_and_turning_at_the_reference_rate(model_error):
    """ε scales r only: V = V_c / (1 + ε), and the along-n channel (≈ |ḣ^d| = R ω^d) needs
    K_p e ≈ ε R ω^d: |e_P'| → |ε| R ω^d / K_p = 0.02 m to leading order."""
    kp = 5.0
    log = run_episode("tricycle", "static", model_error=model_error)
    late = _late(log, 8.0)
    expected = abs(model_error) * RADIUS * ANGULAR_SPEED / kp
    magnitude = np.linalg.norm(log.e_point[late], axis=-1)
    assert np.max(np.abs(magnitude - expected)) < 0.1 * expected
    frequency, bin_width = dominant_frequency(log.t, log.e_point[:, 0])
    assert abs(frequency - ANGULAR_SPEED / (2.0 * np.pi)) <= bin_width


def test_controlled_point_geometry():
    diff = StaticDecoupling("diff_drive", DiffDriveParams(), DT, d=0.15)
    pose = np.array([[1.0, 2.0, np.pi / 2], [0.0, 0.0, 0.0]])
    np.testing.assert_allclose(diff.controlled_point(pose), [[1.0, 2.15], [0.15, 0.0]], atol=1e-12)
    tricycle = StaticDecoupling("tricycle", TricycleParams(wheelbase=0.4), DT, d=0.15)
    point = tricycle.controlled_point(np.array([[1.0, 0.0, np.pi / 2]]), np.array([np.pi / 2 - 0.1]))
    # O_m + L e_θ + d n with θ = π/2, θ + β = π − 0.1.
    expected = [[1.0 + 0.15 * np.cos(np.pi - 0.1), 0.4 + 0.15 * np.sin(np.pi - 0.1)]]
    np.testing.assert_allclose(point, expected, atol=1e-12)
    with pytest.raises(ValueError, match="steering angle"):
        tricycle.controlled_point(pose)
