"""Kinematic models and integrators against closed-form motion (MATH.md)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mobile_envs.integrators import euler_step, get_integrator, rk4_step
from mobile_envs.kinematics import (
    diff_drive_dkm,
    diff_drive_ikm,
    tricycle_dkm,
    tricycle_ikm,
    tricycle_rear_wheel_speeds,
    wrap_angle,
)
from mobile_envs.params import DiffDriveParams, TricycleParams, with_model_error
from mobile_envs.robots import DiffDrive, Tricycle

DT = 0.01


def simulate(robot, params, state, action, seconds, step=rk4_step):
    state = np.array(state, dtype=np.float64)
    action = np.array(action, dtype=np.float64)
    for _ in range(round(seconds / DT)):
        state = step(robot.derivative, state, robot.saturate(state, action, params, DT), DT, params)
    return state


def test_diff_drive_dkm_known_values():
    params = DiffDriveParams(wheel_radius=0.05, half_track=0.2)
    speed, yaw_rate = diff_drive_dkm(np.array([[20.0, 20.0], [10.0, -10.0], [30.0, 10.0]]), params)
    np.testing.assert_allclose(speed, [1.0, 0.0, 1.0])  # r (φ̇1 + φ̇2) / 2
    np.testing.assert_allclose(yaw_rate, [0.0, 2.5, 2.5])  # r (φ̇1 − φ̇2) / (2L)


@pytest.mark.parametrize("params", [DiffDriveParams(), DiffDriveParams(wheel_radius=0.031, half_track=0.27)])
def test_diff_drive_dkm_inverts_ikm(params):
    rng = np.random.default_rng(0)
    speed, yaw_rate = rng.normal(size=(2, 50))
    back = diff_drive_dkm(diff_drive_ikm(speed, yaw_rate, params), params)
    np.testing.assert_allclose(back, (speed, yaw_rate), rtol=1e-12, atol=1e-12)


def test_tricycle_dkm_inverts_ikm_and_gives_tan_beta_over_l():
    params = TricycleParams()
    rng = np.random.default_rng(1)
    speed = rng.normal(size=40)
    steering = rng.uniform(-1.3, 1.3, size=40)
    back_speed, yaw_rate = tricycle_dkm(tricycle_ikm(speed, steering, params), steering, params)
    np.testing.assert_allclose(back_speed, speed, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(yaw_rate, speed * np.tan(steering) / params.wheelbase, rtol=1e-10, atol=1e-12)


def test_tricycle_rear_wheels_roll_without_slipping():
    params = TricycleParams(wheel_radius=0.1, rear_half_axle=0.2)
    wheels = tricycle_rear_wheel_speeds(np.array([1.0]), np.array([2.0]), params)
    np.testing.assert_allclose(wheels, [[(1.0 - 0.4) / 0.1, (1.0 + 0.4) / 0.1]])


def test_equal_wheel_speeds_drive_a_straight_line_at_r_phi_dot():
    params = DiffDriveParams()
    heading = 0.3
    end = simulate(DiffDrive, params, [[1.0, -2.0, heading]], [[12.0, 12.0]], 10.0)
    distance = params.wheel_radius * 12.0 * 10.0
    np.testing.assert_allclose(
        end[0], [1.0 + distance * math.cos(heading), -2.0 + distance * math.sin(heading), heading], atol=1e-9
    )


def test_opposite_wheel_speeds_turn_on_the_spot_at_r_phi_dot_over_l():
    params = DiffDriveParams()
    end = simulate(DiffDrive, params, [[0.5, 0.5, 0.0]], [[4.0, -4.0]], 1.0)
    yaw_rate = params.wheel_radius * 4.0 / params.half_track  # 1 rad/s
    np.testing.assert_allclose(end[0], [0.5, 0.5, yaw_rate * 1.0], atol=1e-12)


def circle_closed_form(speed, yaw_rate, heading0, t):
    """Exact unicycle motion from the origin with constant (V, ω): an arc of radius V/ω."""
    radius = speed / yaw_rate
    heading = heading0 + yaw_rate * t
    return np.stack(
        [radius * (np.sin(heading) - math.sin(heading0)), -radius * (np.cos(heading) - math.cos(heading0))], -1
    )


def test_rk4_traces_the_circle_of_radius_v_over_omega_within_1e6_m_over_10_s():
    params = DiffDriveParams()
    wheels = np.array([[24.0, 16.0]])
    speed, yaw_rate = (float(v[0]) for v in diff_drive_dkm(wheels, params))
    assert speed / yaw_rate == pytest.approx(1.0)  # V = 1 m/s, ω = 1 rad/s
    state = np.array([[0.0, 0.0, 0.4]])
    worst = 0.0
    for k in range(1, 1001):
        state = rk4_step(DiffDrive.derivative, state, wheels, DT, params)
        worst = max(worst, float(np.linalg.norm(state[0, :2] - circle_closed_form(speed, yaw_rate, 0.4, k * DT))))
    assert worst < 1e-6
    # Euler is first order: visibly worse at the same step (the integrator choice matters).
    euler = simulate(DiffDrive, params, [[0.0, 0.0, 0.4]], wheels, 10.0, step=euler_step)
    assert np.linalg.norm(euler[0, :2] - circle_closed_form(speed, yaw_rate, 0.4, 10.0)) > 1e-3


def test_tricycle_with_fixed_steering_traces_a_circle_of_radius_l_over_tan_beta():
    params = TricycleParams()
    steering = 0.3
    state = np.array([[0.0, 0.0, 0.0, steering]])
    end = simulate(Tricycle, params, state, [[10.0, 0.0]], 10.0)
    speed = params.wheel_radius * 10.0 * math.cos(steering)
    yaw_rate = speed * math.tan(steering) / params.wheelbase
    np.testing.assert_allclose(end[0, :2], circle_closed_form(speed, yaw_rate, 0.0, 10.0), atol=1e-6)
    assert end[0, 2] == pytest.approx(yaw_rate * 10.0, abs=1e-9)
    assert end[0, 3] == steering


def test_tricycle_steering_stops_at_the_limit_and_lands_on_it():
    params = TricycleParams(max_steering_angle=0.5, max_steering_rate=40.0)
    state = np.array([[0.0, 0.0, 0.0, 0.45]])
    applied = Tricycle.saturate(state, np.array([[0.0, 20.0]]), params, DT)
    assert applied[0, 1] == pytest.approx(5.0)  # (0.5 − 0.45) / 0.01
    end = simulate(Tricycle, params, state, [[0.0, 20.0]], 0.5)
    assert end[0, 3] == pytest.approx(0.5, abs=1e-12)


def test_actuator_limits_saturate():
    params = DiffDriveParams(max_wheel_speed=30.0)
    applied = DiffDrive.saturate(np.zeros((1, 3)), np.array([[100.0, -45.0]]), params, DT)
    np.testing.assert_array_equal(applied, [[30.0, -30.0]])


def test_model_error_follows_math_md_for_the_diff_drive():
    """V = V_c/(1+ε), ω = ω_c when the IKM's radius and track are both (1+ε) × true."""
    true = DiffDriveParams()
    nominal = with_model_error(true, 0.1)
    assert nominal.wheel_radius == pytest.approx(0.055) and nominal.half_track == pytest.approx(0.22)
    assert nominal.max_wheel_speed == true.max_wheel_speed
    wheels = diff_drive_ikm(np.array([1.0]), np.array([0.5]), nominal)
    speed, yaw_rate = diff_drive_dkm(wheels, true)
    assert speed[0] == pytest.approx(1.0 / 1.1) and yaw_rate[0] == pytest.approx(0.5)


def test_model_error_on_the_tricycle_scales_radius_and_rear_axle_only():
    true = TricycleParams()
    nominal = with_model_error(true, -0.1)
    assert nominal.wheel_radius == pytest.approx(0.09) and nominal.rear_half_axle == pytest.approx(0.18)
    assert nominal.wheelbase == true.wheelbase


def test_batched_params_broadcast():
    nominal = with_model_error(DiffDriveParams(), np.array([0.0, 0.1, -0.1]))
    wheels = diff_drive_ikm(np.ones(3), np.zeros(3), nominal)
    np.testing.assert_allclose(wheels[:, 0], 1.0 / (0.05 * np.array([1.0, 1.1, 0.9])))


def test_wrap_angle_range():
    angles = np.array([-3 * np.pi, -np.pi, 0.0, np.pi, 2.5 * np.pi])
    np.testing.assert_allclose(wrap_angle(angles), [np.pi, np.pi, 0.0, np.pi, 0.5 * np.pi])


@pytest.mark.parametrize(
    ("cls", "field", "value"),
    [
        (DiffDriveParams, "wheel_radius", -0.05),
        (DiffDriveParams, "half_track", 0.0),
        (DiffDriveParams, "max_wheel_speed", math.nan),
        (TricycleParams, "wheelbase", -1.0),
        (TricycleParams, "rear_half_axle", math.inf),
        (TricycleParams, "max_drive_speed", 0.0),
        (TricycleParams, "max_steering_angle", 2.0),
        (TricycleParams, "max_steering_rate", -3.0),
    ],
)
def test_invalid_parameters_name_the_field_and_range(cls, field, value):
    with pytest.raises(ValueError, match=rf"{field} must be .*(> 0|in \(0, 1.5708\)).*got"):
        cls(**{field: value})


def test_unknown_integrator_is_refused():
    with pytest.raises(ValueError, match=r"integrator must be one of \['rk4', 'euler'\], got 'rk5'"):
        get_integrator("rk5")
