"""Kinematic models and integrators against closed-form motion (docs/math.md)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mobile_envs.backend import scalar
from mobile_envs.integrators import euler_step, rk4_step
from mobile_envs.kinematics import (
    diff_drive_dkm,
    diff_drive_ikm,
    sinc,
    tricycle_dkm,
    tricycle_ikm,
    tricycle_rear_wheel_speeds,
    wrap_angle,
)
from mobile_envs.params import DiffDriveParams, TricycleParams, with_model_error
from mobile_envs.robots import DiffDrive, DiffDriveState, Tricycle, TricycleState

DT = 0.01


def simulate(robot, params, state, action, seconds, integrator="rk4", xp=scalar):
    """``seconds`` of a held command from ``state`` (a tuple), saturated as the plant does, θ wrapped."""
    state = robot.State(*state)
    for _ in range(round(seconds / DT)):
        state = robot.advance(xp, state, robot.saturate(xp, state, action, params, DT), params, DT, integrator)
    return state


def test_diff_drive_dkm_known_values():
    params = DiffDriveParams(wheel_radius=0.05, half_track=0.2)
    speed, yaw_rate = diff_drive_dkm(np.array([20.0, 10.0, 30.0]), np.array([20.0, -10.0, 10.0]), params)
    np.testing.assert_allclose(speed, [1.0, 0.0, 1.0])  # r (φ̇1 + φ̇2) / 2
    np.testing.assert_allclose(yaw_rate, [0.0, 2.5, 2.5])  # r (φ̇1 − φ̇2) / (2L)


@pytest.mark.parametrize("params", [DiffDriveParams(), DiffDriveParams(wheel_radius=0.031, half_track=0.27)])
def test_diff_drive_dkm_inverts_ikm(params):
    rng = np.random.default_rng(0)
    speed, yaw_rate = rng.normal(size=(2, 50))
    back = diff_drive_dkm(*diff_drive_ikm(speed, yaw_rate, params), params)
    np.testing.assert_allclose(back, (speed, yaw_rate), rtol=1e-12, atol=1e-12)


def test_tricycle_dkm_inverts_ikm_and_gives_tan_beta_over_l():
    params = TricycleParams()
    rng = np.random.default_rng(1)
    speed = rng.normal(size=40)
    steering = rng.uniform(-1.3, 1.3, size=40)
    back_speed, yaw_rate = tricycle_dkm(np, tricycle_ikm(np, speed, steering, params), steering, params)
    np.testing.assert_allclose(back_speed, speed, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(yaw_rate, speed * np.tan(steering) / params.wheelbase, rtol=1e-10, atol=1e-12)


def test_tricycle_rear_wheels_roll_without_slipping():
    params = TricycleParams(wheel_radius=0.1, rear_half_axle=0.2)
    wheels = tricycle_rear_wheel_speeds(1.0, 2.0, params)
    np.testing.assert_allclose(wheels, [(1.0 - 0.4) / 0.1, (1.0 + 0.4) / 0.1])


@pytest.mark.parametrize("integrator", ["exact", "rk4", "euler"])
def test_equal_wheel_speeds_drive_a_straight_line_at_r_phi_dot(integrator):
    params = DiffDriveParams()
    heading = 0.3
    end = simulate(DiffDrive, params, (1.0, -2.0, heading), (12.0, 12.0), 10.0, integrator)
    distance = params.wheel_radius * 12.0 * 10.0
    np.testing.assert_allclose(
        end, [1.0 + distance * math.cos(heading), -2.0 + distance * math.sin(heading), heading], atol=1e-9
    )


def test_opposite_wheel_speeds_turn_on_the_spot_at_r_phi_dot_over_l():
    params = DiffDriveParams()
    end = simulate(DiffDrive, params, (0.5, 0.5, 0.0), (4.0, -4.0), 1.0, "exact")
    yaw_rate = params.wheel_radius * 4.0 / params.half_track  # 1 rad/s
    np.testing.assert_allclose(end, [0.5, 0.5, yaw_rate * 1.0], atol=1e-12)


def circle_closed_form(speed, yaw_rate, heading0, t):
    """Exact unicycle motion from the origin with constant (V, ω): an arc of radius V/ω."""
    radius = speed / yaw_rate
    heading = heading0 + yaw_rate * t
    x = radius * (math.sin(heading) - math.sin(heading0))
    return np.array([x, -radius * (math.cos(heading) - math.cos(heading0))])


@pytest.mark.parametrize(("integrator", "tolerance"), [("exact", 1e-12), ("rk4", 1e-6)])
def test_integrators_trace_the_circle_of_radius_v_over_omega_over_10_s(integrator, tolerance):
    """The exact arc matches the closed form to rounding; RK4 (local error O(dt⁵)) to 1e-6 m."""
    params = DiffDriveParams()
    wheels = (24.0, 16.0)
    speed, yaw_rate = diff_drive_dkm(*wheels, params)
    assert speed / yaw_rate == pytest.approx(1.0)  # V = 1 m/s, ω = 1 rad/s
    state, worst = DiffDriveState(0.0, 0.0, 0.4), 0.0
    for k in range(1, 1001):
        state = DiffDrive.advance(scalar, state, wheels, params, DT, integrator)
        worst = max(worst, float(np.hypot(*(np.array(state[:2]) - circle_closed_form(speed, yaw_rate, 0.4, k * DT)))))
    assert worst < tolerance
    if integrator == "rk4":
        assert worst > 1e-12  # RK4 is not exact: the exact arc's tolerance would catch a mix-up
    # Euler is first order: visibly worse at the same step (the integrator choice matters).
    euler = simulate(DiffDrive, params, (0.0, 0.0, 0.4), wheels, 10.0, "euler")
    assert np.hypot(*(np.array(euler[:2]) - circle_closed_form(speed, yaw_rate, 0.4, 10.0))) > 1e-3


def test_exact_arc_is_continuous_at_zero_yaw_rate():
    """The sinc form has no 1/ω: a yaw rate of 1e-12 rad/s drives the straight line's distance."""
    params = DiffDriveParams()
    straight = DiffDrive.closed_form_step(scalar, DiffDriveState(0.0, 0.0, 0.0), (20.0, 20.0), params, DT)
    nearly = DiffDrive.closed_form_step(scalar, DiffDriveState(0.0, 0.0, 0.0), (20.0, 20.0 - 1e-10), params, DT)
    assert straight.x == pytest.approx(0.01, abs=1e-15) and straight.y == 0.0
    assert nearly.x == pytest.approx(straight.x, abs=1e-13) and abs(nearly.y) < 1e-14  # V is 2.5e-12 m/s less


def test_sinc_is_sin_u_over_u_and_one_at_zero():
    u = np.array([0.0, 1e-9, 1e-3, 0.5, -2.0])
    np.testing.assert_allclose(sinc(np, u), [1.0, 1.0, math.sin(1e-3) / 1e-3, math.sin(0.5) / 0.5, math.sin(2) / 2],
                               rtol=1e-15)  # fmt: skip
    assert sinc(scalar, 0.0) == 1.0


def test_tricycle_with_fixed_steering_traces_a_circle_of_radius_l_over_tan_beta():
    params = TricycleParams()
    steering = 0.3
    end = simulate(Tricycle, params, (0.0, 0.0, 0.0, steering), (10.0, 0.0), 10.0)
    speed = params.wheel_radius * 10.0 * math.cos(steering)
    yaw_rate = speed * math.tan(steering) / params.wheelbase
    np.testing.assert_allclose(end[:2], circle_closed_form(speed, yaw_rate, 0.0, 10.0), atol=1e-6)
    assert end.theta == pytest.approx(wrap_angle(scalar, yaw_rate * 10.0), abs=1e-9)
    assert end.steering_angle == steering


@pytest.mark.parametrize("rate", [0.0, 0.5, -3.0, 30.0])
def test_tricycle_simpson_step_matches_a_fine_rk4_reference(rate):
    """Exact β and θ, Simpson for x, y, against a 100× finer RK4 over up to 1 s: θ to 1e-9 rad, and the
    position as accurate as RK4 at the same dt (both O(dt⁵) per step): within 1.5× RK4's error, or
    1e-9 m where both are below that. Measured: 1.1e-7 vs 8.5e-8 m at β̇ = 30 rad/s, 2.5e-11 vs
    1.3e-10 m at 0.5 rad/s."""
    params = TricycleParams(max_steering_angle=1.5)
    start, action = (0.3, -0.2, 0.4, -0.5), (12.0, rate)
    seconds = min(1.0, round(0.9 / max(abs(rate), 1e-9), 2))  # β stays 0.1 rad clear of the stops
    fine = TricycleState(*start)
    for _ in range(round(seconds / DT) * 100):
        fine = rk4_step(scalar, Tricycle.derivative, fine, action, params, DT / 100)
    simpson = simulate(Tricycle, params, start, action, seconds, "simpson")
    rk4 = TricycleState(*start)  # one RK4 step per period (the rk4 integrator sub-steps the steering)
    for _ in range(round(seconds / DT)):
        rk4 = rk4_step(scalar, Tricycle.derivative, rk4, action, params, DT)
    error, rk4_error = (math.hypot(end.x - fine.x, end.y - fine.y) for end in (simpson, rk4))
    assert error < max(1.5 * rk4_error, 1e-9)
    assert abs(simpson.theta - wrap_angle(scalar, fine.theta)) < 1e-9


def test_tricycle_heading_follows_its_closed_form_while_steering():
    """With φ̇3 and β̇ held: θ(t) = θ0 + (r φ̇3 / (L β̇)) (cos β0 − cos(β0 + β̇ t)) (docs/math.md)."""
    params = TricycleParams()
    drive, rate, beta0 = 8.0, 0.5, -0.4
    end = simulate(Tricycle, params, (0.0, 0.0, 0.2, beta0), (drive, rate), 1.0)
    turn = params.wheel_radius * drive / (params.wheelbase * rate)
    expected = 0.2 + turn * (math.cos(beta0) - math.cos(beta0 + rate))
    assert end.theta == pytest.approx(expected, abs=1e-9)
    assert end.steering_angle == pytest.approx(beta0 + rate, abs=1e-12)


def test_tricycle_steering_stops_at_the_limit_and_lands_on_it():
    params = TricycleParams(max_steering_angle=0.5, max_steering_rate=40.0)
    state = TricycleState(0.0, 0.0, 0.0, 0.45)
    applied = Tricycle.saturate(scalar, state, (0.0, 20.0), params, DT)
    assert applied[1] == pytest.approx(5.0)  # (0.5 − 0.45) / 0.01
    end = simulate(Tricycle, params, state, (0.0, 20.0), 0.5)
    assert end.steering_angle == pytest.approx(0.5, abs=1e-12)


def test_actuator_limits_saturate():
    params = DiffDriveParams(max_wheel_speed=30.0)
    applied = DiffDrive.saturate(scalar, DiffDriveState(0.0, 0.0, 0.0), (100.0, -45.0), params, DT)
    assert applied == (30.0, -30.0)


@pytest.mark.parametrize("robot", [DiffDrive, Tricycle])
def test_floats_and_numpy_give_the_same_motion(robot):
    """One definition, two namespaces: 200 random held commands on floats and as a numpy batch of 3."""
    params = robot.params_class()
    rng = np.random.default_rng(2)
    high = np.array(robot.action_high(params))
    actions = rng.uniform(-0.3, 1.0, size=(200, 3, 2)) * high * 0.1
    integrator = robot.integrators[0]
    batch = robot.State(*np.zeros((len(robot.State._fields), 3)))
    singles = [robot.State(*[0.0] * len(robot.State._fields)) for _ in range(3)]
    for action in actions:
        batch = robot.advance(np, batch, robot.saturate(np, batch, tuple(action.T), params, DT), params, DT, integrator)
        singles = [
            robot.advance(scalar, s, robot.saturate(scalar, s, tuple(a.tolist()), params, DT), params, DT, integrator)
            for s, a in zip(singles, action, strict=True)
        ]
    for i, single in enumerate(singles):
        np.testing.assert_allclose([field[i] for field in batch], single, rtol=0, atol=1e-12)


def test_euler_and_rk4_are_generic_over_the_state_fields():
    params = DiffDriveParams()
    state = DiffDriveState(0.0, 0.0, 0.0)
    first = euler_step(scalar, DiffDrive.derivative, state, (20.0, 20.0), params, DT)
    assert first == DiffDriveState(pytest.approx(0.01), 0.0, 0.0)
    fourth = rk4_step(scalar, DiffDrive.derivative, state, (20.0, 20.0), params, DT)
    assert isinstance(fourth, DiffDriveState) and fourth.x == pytest.approx(0.01)


def test_model_error_follows_the_math_for_the_diff_drive():
    """V = V_c/(1+ε), ω = ω_c when the IKM's radius and track are both (1+ε) × true."""
    true = DiffDriveParams()
    nominal = with_model_error(true, 0.1)
    assert nominal.wheel_radius == pytest.approx(0.055) and nominal.half_track == pytest.approx(0.22)
    assert nominal.max_wheel_speed == true.max_wheel_speed
    speed, yaw_rate = diff_drive_dkm(*diff_drive_ikm(1.0, 0.5, nominal), true)
    assert speed == pytest.approx(1.0 / 1.1) and yaw_rate == pytest.approx(0.5)


def test_model_error_on_the_tricycle_scales_radius_and_rear_axle_only():
    true = TricycleParams()
    nominal = with_model_error(true, -0.1)
    assert nominal.wheel_radius == pytest.approx(0.09) and nominal.rear_half_axle == pytest.approx(0.18)
    assert nominal.wheelbase == true.wheelbase


def test_batched_params_broadcast():
    nominal = with_model_error(DiffDriveParams(), np.array([0.0, 0.1, -0.1]))
    right, _ = diff_drive_ikm(np.ones(3), np.zeros(3), nominal)
    np.testing.assert_allclose(right, 1.0 / (0.05 * np.array([1.0, 1.1, 0.9])))


def test_wrap_angle_range():
    angles = np.array([-3 * np.pi, -np.pi, 0.0, np.pi, 2.5 * np.pi])
    np.testing.assert_allclose(wrap_angle(np, angles), [np.pi, np.pi, 0.0, np.pi, 0.5 * np.pi])
    assert wrap_angle(scalar, -math.pi) == math.pi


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


@pytest.mark.parametrize("value", [True, "0.05"])
def test_parameters_refuse_booleans_and_strings(value):
    with pytest.raises(ValueError, match=r"wheel_radius must be a number \[m\], got"):
        DiffDriveParams(wheel_radius=value)


def test_unknown_integrator_is_refused():
    with pytest.raises(ValueError, match=r"integrator must be one of \['exact', 'rk4', 'euler'\], got 'rk5'"):
        DiffDrive.check_integrator("rk5")
    with pytest.raises(ValueError, match=r"integrator must be one of \['simpson', 'rk4', 'euler'\], got 'exact'"):
        Tricycle.check_integrator("exact")
