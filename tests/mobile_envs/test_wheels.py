"""Wheel tables (mobile_envs/wheels.py) against the report's chapter 2, the hand-written models and the literature."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from mobile_envs.kinematics import diff_drive_dkm, diff_drive_ikm, tricycle_ikm, tricycle_rear_wheel_speeds
from mobile_envs.params import DiffDriveParams, TricycleParams
from mobile_envs.robots import Tricycle, TricycleState
from mobile_envs.wheels import (
    CANONICAL_TABLES,
    Wheel,
    WheelTable,
    actuation_matrix,
    c1_star,
    characteristics,
    configuration_matrices,
    configuration_matrix,
    kernel_basis,
    no_slip_constraints,
    posture_derivative,
    posture_inputs,
    posture_matrix,
    rolling_constraints,
    rotation,
    trailing_castor,
    wheel_rates,
)

PI = math.pi
N = 64  # random configurations per test
TRICYCLES = [TricycleParams(), TricycleParams(wheel_radius=0.07, wheelbase=0.55, rear_half_axle=0.17)]
DIFF_DRIVES = [DiffDriveParams(), DiffDriveParams(wheel_radius=0.031, half_track=0.27)]


def random_configuration(table: WheelTable, rng: np.random.Generator, size: int = N):
    """θ, β_s (within ±1.4 rad, the tricycle's stops), β_c (any angle): one array of ``size`` each."""
    theta = rng.uniform(-PI, PI, size)
    beta_s = tuple(rng.uniform(-1.4, 1.4, size) for _ in table.steerable)
    beta_c = tuple(rng.uniform(-PI, PI, size) for _ in table.castors)
    return theta, beta_s, beta_c


def rows(*entries):
    """A batch of matrices from rows of entries (arrays of one shape, or floats)."""
    shape = np.broadcast_shapes(*(np.shape(e) for row in entries for e in row))
    return np.stack([np.stack([np.broadcast_to(e, shape) for e in row], -1) for row in entries], -2)


# -- the report's (1,1) robot: Tables 2.1 and 2.2, (2.8)–(2.9), (2.12), (2.17), (2.19) ---------------


def test_type_1_1_is_table_2_1_row_by_row():
    p = TricycleParams()
    table = WheelTable.type_1_1(p)
    a, wheelbase = p.rear_half_axle, p.wheelbase
    # Table 2.1: wheel, L (ℓ), d, α, β, γ, ψ = α + β + γ (β3s at its nominal 0)
    report = [("1f", a, 0.0, PI / 2, 0.0, -PI / 2, 0.0), ("2f", a, 0.0, -PI / 2, 0.0, PI / 2, 0.0)]
    report.append(("3s", wheelbase, 0.0, 0.0, 0.0, 0.0, 0.0))
    for wheel, (name, ell, d, alpha, beta, gamma, psi) in zip(table.wheels, report, strict=True):
        assert (wheel.name, wheel.ell, wheel.d, wheel.alpha, wheel.beta, wheel.gamma) == (
            name,
            ell,
            d,
            alpha,
            beta,
            gamma,
        )
        assert wheel.alpha + wheel.beta + wheel.gamma == psi
    assert [w.kind for w in table.wheels] == ["fixed", "fixed", "steerable"]
    assert [(w.driven, w.steered) for w in table.wheels] == [(False, False), (False, False), (True, True)]


def test_table_2_1_gives_table_2_2():
    c = WheelTable.type_1_1().characteristics
    assert (c.delta_m, c.delta_s, c.delta_f, c.delta_M) == (1, 1, 1, 2)
    assert (c.n_fixed, c.n_steerable, c.n_castor, c.n_swedish, c.n_total) == (2, 1, 0, 0, 3)
    assert c.robot_type == (1, 1)


@pytest.mark.parametrize("p", TRICYCLES)
def test_j1_j2_c1_c2_are_those_of_2_8_and_2_9_entry_by_entry(p):
    table = WheelTable.type_1_1(p)
    a, wheelbase, r = p.rear_half_axle, p.wheelbase, p.wheel_radius
    beta = np.random.default_rng(0).uniform(-PI, PI, N)
    cos, sin = np.cos(beta), np.sin(beta)
    j1, j2 = rolling_constraints(np, table, (beta,))
    c1, c2 = no_slip_constraints(np, table, (beta,))
    np.testing.assert_allclose(j1, rows([1, 0, -a], [1, 0, a], [cos, sin, wheelbase * sin]), rtol=0, atol=1e-15)
    np.testing.assert_array_equal(j2, -r * np.eye(3))
    np.testing.assert_allclose(c1, rows([0, 1, 0], [0, 1, 0], [-sin, cos, wheelbase * cos]), rtol=0, atol=1e-15)
    assert c2.shape == (3, 0)  # no castor: C₂ β̇_c is empty
    np.testing.assert_allclose(c1_star(np, table, (beta,)), c1)  # C₁ = C₁*(β3s), as the report says


@pytest.mark.parametrize("p", TRICYCLES)
def test_kernel_basis_of_table_2_1_is_the_reports_sigma_3_and_sigma_2_is_its_rescaling(p):
    table = WheelTable.type_1_1(p)
    beta = np.random.default_rng(1).uniform(-PI, PI, N)
    sigma = kernel_basis(np, table, (beta,))
    assert sigma.shape == (N, 3, 1)
    zero = np.zeros(N)
    sigma_3 = rows([p.wheelbase * np.cos(beta)], [zero], [np.sin(beta)])  # (2.12), regular for every β
    np.testing.assert_allclose(sigma, sigma_3, rtol=0, atol=1e-15)
    np.testing.assert_allclose(np.matmul(c1_star(np, table, (beta,)), sigma), 0.0, atol=1e-15)
    sigma_2 = rows([np.ones(N)], [zero], [np.tan(beta) / p.wheelbase])  # the report's choice, u_m = V
    np.testing.assert_allclose(sigma / (p.wheelbase * np.cos(beta))[:, None, None], sigma_2, rtol=1e-12, atol=1e-12)
    at_right_angle = kernel_basis(np, table, (PI / 2,))[:, 0]  # Σ₂ is singular here, Σ₃ turns about O_m
    np.testing.assert_allclose(at_right_angle, [0.0, 0.0, 1.0], atol=1e-15)


@pytest.mark.parametrize("p", TRICYCLES)
def test_e_is_2_17_and_the_wheel_speeds_are_2_19(p):
    table = WheelTable.type_1_1(p)
    a, wheelbase, r = p.rear_half_axle, p.wheelbase, p.wheel_radius
    rng = np.random.default_rng(2)
    beta, speed = rng.uniform(-1.4, 1.4, N), rng.normal(0.0, 2.0, N)
    cos, sin, tan = np.cos(beta), np.sin(beta), np.tan(beta)
    d, e = configuration_matrices(np, table, (beta,))
    assert d.shape == (N, 0, 3)  # no castor, no D(β_c)
    np.testing.assert_allclose(e, rows([1, 0, -a], [1, 0, a], [cos, sin, wheelbase * sin]) / r, rtol=0, atol=1e-14)
    u_m = speed / (wheelbase * cos)  # the report's u_m = V in the basis Σ₃ (V = L cos β u_m)
    castors, phi_dot = wheel_rates(np, table, (beta,), (), u_m[:, None])
    report = (speed / r)[:, None] * np.stack([1 - a * tan / wheelbase, 1 + a * tan / wheelbase, cos + sin * tan], -1)
    assert castors.shape == (N, 0)
    np.testing.assert_allclose(phi_dot, report, rtol=1e-12, atol=1e-12)


# -- the hand-written models: kinematics.py and robots.py --------------------------------------------


@pytest.mark.parametrize("p", DIFF_DRIVES)
def test_type_2_0_gives_the_diff_drive_dkm_and_ikm(p):
    table = WheelTable.type_2_0(p)
    rng = np.random.default_rng(3)
    right, left = rng.normal(0.0, 30.0, (2, N))
    beta_c = (rng.uniform(-PI, PI, N),)
    speed, yaw_rate = diff_drive_dkm(right, left, p)
    u = posture_inputs(np, table, (), beta_c, (right, left))  # the DKM: u_m = (V, ω) in this basis
    np.testing.assert_allclose(u.u_m, np.stack([speed, yaw_rate], -1), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(u.residual, 0.0, atol=1e-12)  # two wheels for δ_m = 2: exact
    twist = np.matmul(kernel_basis(np, table), u.u_m[..., None])[..., 0]
    np.testing.assert_allclose(twist, np.stack([speed, 0.0 * speed, yaw_rate], -1), rtol=1e-12, atol=1e-12)
    speed, yaw_rate = rng.normal(0.0, 1.5, (2, N))
    phi_dot = wheel_rates(np, table, (), beta_c, np.stack([speed, yaw_rate], -1))[1]
    np.testing.assert_allclose(phi_dot[:, :2], np.stack(diff_drive_ikm(speed, yaw_rate, p), -1), rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("p", TRICYCLES)
def test_type_1_1_gives_the_tricycle_posture_model(p):
    table = WheelTable.type_1_1(p)
    rng = np.random.default_rng(4)
    state = TricycleState(*rng.uniform(-3.0, 3.0, (2, N)), rng.uniform(-PI, PI, N), rng.uniform(-1.4, 1.4, N))
    action = (rng.normal(0.0, 30.0, N), rng.normal(0.0, 5.0, N))  # (φ̇3, β̇) [rad/s]
    expected = np.stack(Tricycle.derivative(np, state, action, p), -1)
    u = posture_inputs(np, table, (state.steering_angle,), (), (action[0],), (action[1],))
    np.testing.assert_allclose(u.u_m[:, 0], p.wheel_radius * action[0] / p.wheelbase, rtol=1e-12)  # u_m = r φ̇3 / L
    z_dot = posture_derivative(np, table, state.theta, (state.steering_angle,), np.concatenate([u.u_m, u.u_s], -1))
    np.testing.assert_allclose(z_dot, expected, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("p", TRICYCLES)
def test_type_1_1_in_the_reports_input_v_beta_dot_and_its_wheel_speeds(p):
    """(V, β̇) -> u = (V / (L cos β), β̇): (2.14), then φ̇ = E Σ u_m is tricycle_ikm and the rear wheels'."""
    table = WheelTable.type_1_1(p)
    rng = np.random.default_rng(5)
    theta, beta = rng.uniform(-PI, PI, N), rng.uniform(-1.4, 1.4, N)
    speed, rate = rng.normal(0.0, 2.0, N), rng.normal(0.0, 3.0, N)
    u_m = speed / (p.wheelbase * np.cos(beta))
    z_dot = posture_derivative(np, table, theta, (beta,), np.stack([u_m, rate], -1))
    yaw_rate = speed * np.tan(beta) / p.wheelbase
    report = np.stack([speed * np.cos(theta), speed * np.sin(theta), yaw_rate, rate], -1)
    np.testing.assert_allclose(z_dot, report, rtol=1e-12, atol=1e-12)
    phi_dot = wheel_rates(np, table, (beta,), (), u_m[:, None])[1]
    np.testing.assert_allclose(phi_dot[:, 2], tricycle_ikm(np, speed, beta, p), rtol=1e-12, atol=1e-12)
    rear = np.stack(tricycle_rear_wheel_speeds(speed, yaw_rate, p), -1)
    np.testing.assert_allclose(phi_dot[:, :2], rear, rtol=1e-12, atol=1e-12)


# -- the five types -----------------------------------------------------------------------------------

COUNTS = {  # (N_f, N_s, N_c, N_sw) of each canonical table
    (3, 0): (0, 0, 0, 3),
    (2, 0): (2, 0, 1, 0),
    (2, 1): (0, 1, 2, 0),
    (1, 1): (2, 1, 0, 0),
    (1, 2): (0, 2, 1, 0),
}


@pytest.mark.parametrize("robot_type", list(CANONICAL_TABLES))
def test_every_canonical_table_is_classified_as_its_type(robot_type):
    c = CANONICAL_TABLES[robot_type]().characteristics
    assert c.robot_type == robot_type
    assert c.delta_M == sum(robot_type)
    assert (c.n_fixed, c.n_steerable, c.n_castor, c.n_swedish) == COUNTS[robot_type]
    assert c.delta_f == min(c.n_fixed, 1)  # the fixed wheels share one axle


SIGMA_AT_THE_TABLES_OWN_ANGLES = {  # u_m > 0 moves O_m forward: Σ's first column there
    (3, 0): [1.0, 0.0, 0.0],  # Σ = I
    (2, 0): [1.0, 0.0, 0.0],  # u_m = (V, ω)
    (2, 1): [1.0, 0.0, 0.0],  # u_m = (speed along the steerable wheel, ω)
    (1, 1): [0.4, 0.0, 0.0],  # Σ₃ = (L cos β, 0, sin β)
    (1, 2): [0.4, 0.0, 0.0],  # −(c_front × c_rear) = (L, 0, 0) at β = (0, 0)
}


@pytest.mark.parametrize("robot_type", list(CANONICAL_TABLES))
def test_the_kernel_basis_is_oriented_forward(robot_type):
    table = CANONICAL_TABLES[robot_type]()
    sigma = kernel_basis(np, table, table.nominal_beta_s)
    np.testing.assert_allclose(sigma[:, 0], SIGMA_AT_THE_TABLES_OWN_ANGLES[robot_type], atol=1e-15)


def random_wheel(kind: str, rng: np.random.Generator) -> Wheel:
    ell, alpha, beta, radius = (
        rng.uniform(0.05, 0.5),
        rng.uniform(-PI, PI),
        rng.uniform(-PI, PI),
        rng.uniform(0.02, 0.2),
    )
    if kind == "castor":
        return Wheel(kind, ell, alpha, radius, beta, gamma=PI * rng.integers(2), d=rng.uniform(0.01, 0.1), name="x")
    eta = rng.uniform(-1.4, 1.4) if kind == "swedish" else 0.0
    return Wheel(kind, ell, alpha, radius, beta, rng.uniform(-PI, PI), roller_angle=eta, steered=kind == "steerable")


@pytest.mark.parametrize("kind", ["fixed", "steerable", "castor", "swedish"])
def test_the_constraint_rows_are_the_contact_points_velocity(kind):
    """Rows of J₁, J₂, C₁, C₂ from the geometry: p = ℓ e(α) + d e(α+β) moves at
    (ẋ_m − θ̇ p_y, ẏ_m + θ̇ p_x) + d β̇ e(α+β+π/2); it rolls along e(ψ+η) at r cos η φ̇ and not across e(ψ+π/2)."""
    rng = np.random.default_rng(12)
    omni = WheelTable.type_3_0().wheels  # three driven omniwheels keep every such table movable and driven
    for _ in range(20):
        wheel = random_wheel(kind, rng)
        table = WheelTable((*omni, wheel))
        beta = rng.uniform(-PI, PI)
        beta_s, beta_c = ((beta,), ()) if kind == "steerable" else ((), (beta,)) if kind == "castor" else ((), ())
        beta = beta if kind in ("steerable", "castor") else wheel.beta
        arm = wheel.alpha + beta
        p = wheel.ell * np.array([math.cos(wheel.alpha), math.sin(wheel.alpha)]) + wheel.d * np.array(
            [math.cos(arm), math.sin(arm)]
        )
        velocities = np.array([[1.0, 0.0], [0.0, 1.0], [-p[1], p[0]]])  # of p, per unit ẋ_m, ẏ_m, θ̇
        swivel = wheel.d * np.array([-math.sin(arm), math.cos(arm)])  # per unit β̇
        psi = arm + wheel.gamma
        rolling = np.array([math.cos(psi + wheel.roller_angle), math.sin(psi + wheel.roller_angle)])
        normal = np.array([-math.sin(psi), math.cos(psi)])
        j1, j2 = rolling_constraints(np, table, beta_s, beta_c)
        np.testing.assert_allclose(j1[3], velocities @ rolling, rtol=1e-12, atol=1e-15)
        assert j2[3, 3] == pytest.approx(-wheel.radius * math.cos(wheel.roller_angle), rel=1e-15)
        assert abs(swivel @ rolling) < 1e-15  # a castor's swivel does not turn its wheel
        if kind != "swedish":
            c1, c2 = no_slip_constraints(np, table, beta_s, beta_c)
            np.testing.assert_allclose(c1[-1], velocities @ normal, rtol=1e-12, atol=1e-15)
            np.testing.assert_allclose(c2[-1], [swivel @ normal] if kind == "castor" else [], rtol=1e-12)


@pytest.mark.parametrize("robot_type", list(CANONICAL_TABLES))
def test_the_configuration_model_satisfies_every_constraint(robot_type):
    """q̇ = S(q) u for random q, u: J₁ Rᵀ ξ̇ + J₂ φ̇ = 0, C₁ Rᵀ ξ̇ + C₂ β̇_c = 0, β̇_s = u_s, rank Σ = δ_m."""
    table = CANONICAL_TABLES[robot_type]()
    rng = np.random.default_rng(6)
    theta, beta_s, beta_c = random_configuration(table, rng)
    delta_m, n_s, n_c = robot_type[0], len(table.steerable), len(table.castors)
    u = rng.normal(0.0, 2.0, (N, delta_m + n_s))
    q_dot = np.matmul(configuration_matrix(np, table, theta, beta_s, beta_c), u[..., None])[..., 0]
    xi_dot, beta_s_dot, beta_c_dot, phi_dot = np.split(q_dot, np.cumsum([3, n_s, n_c]), axis=-1)
    twist = np.matmul(np.swapaxes(rotation(np, theta), -1, -2), xi_dot[..., None])[..., 0]  # R(θ)ᵀ ξ̇
    j1, j2 = rolling_constraints(np, table, beta_s, beta_c)
    c1, c2 = no_slip_constraints(np, table, beta_s, beta_c)
    np.testing.assert_allclose(np.matmul(j1, twist[..., None])[..., 0] + phi_dot @ j2.T, 0.0, atol=1e-12)
    np.testing.assert_allclose(np.matmul(c1, twist[..., None])[..., 0] + beta_c_dot @ c2.T, 0.0, atol=1e-12)
    np.testing.assert_array_equal(beta_s_dot, u[:, delta_m:])
    np.testing.assert_allclose(
        posture_matrix(np, table, theta, beta_s), configuration_matrix(np, table, theta, beta_s, beta_c)[:, : 3 + n_s]
    )
    sigma = kernel_basis(np, table, beta_s)
    assert np.all(np.linalg.matrix_rank(sigma, tol=1e-9) == delta_m)


@pytest.mark.parametrize("robot_type", list(CANONICAL_TABLES))
def test_batched_matrices_are_the_stacked_single_ones(robot_type):
    table = CANONICAL_TABLES[robot_type]()
    theta, beta_s, beta_c = random_configuration(table, np.random.default_rng(7), size=5)
    batched = configuration_matrix(np, table, theta, beta_s, beta_c)
    for k in range(5):
        single = configuration_matrix(np, table, theta[k], [b[k] for b in beta_s], [b[k] for b in beta_c])
        np.testing.assert_array_equal(batched[k], single)


def test_the_type_is_taken_at_generic_angles_and_drops_where_two_axles_align():
    table = WheelTable.type_1_2()  # steerable wheels at (±0.2 m, 0)
    aligned = characteristics(table, (PI / 2, PI / 2))  # both roll sideways: both axles on the x axis
    assert aligned.robot_type == (2, 1) and table.characteristics.robot_type == (1, 2)
    np.testing.assert_allclose(kernel_basis(np, table, (PI / 2, PI / 2)), 0.0, atol=1e-15)  # Σ = c₁ × c₂ vanishes
    assert characteristics(table, (0.3, -0.2)).robot_type == (1, 2)


def test_a_trailing_castor_swivels_as_its_arm_requires():
    """The (2,0) castor's steering axis L behind O_m, contact d further back: β̇_c = −(L + d) ω / d turning on
    the spot, β̇_c = −V sin β_c / d driving straight (β_c relaxes to 0: the castor trails)."""
    table = WheelTable.type_2_0()
    castor = table.wheels[table.castors[0]]
    offset, half_track = castor.d, DiffDriveParams().half_track
    beta_c = np.random.default_rng(8).uniform(-PI, PI, N)
    spin = wheel_rates(np, table, (), (0.0,), np.array([0.0, 2.0]))[0]
    np.testing.assert_allclose(spin, [-(half_track + offset) * 2.0 / offset], rtol=1e-12)
    straight = wheel_rates(np, table, (), (beta_c,), np.array([1.5, 0.0]))[0][:, 0]
    np.testing.assert_allclose(straight, -1.5 * np.sin(beta_c) / offset, rtol=1e-12, atol=1e-12)


def test_three_omniwheels_turn_and_translate_as_expected():
    table = WheelTable.type_3_0(wheel_radius=0.05, ell=0.2)
    alpha = np.array([w.alpha for w in table.wheels])
    spin = wheel_rates(np, table, (), (), np.array([0.0, 0.0, 1.5]))[1]
    np.testing.assert_allclose(spin, np.full(3, 0.2 * 1.5 / 0.05), rtol=1e-12)  # every wheel at ℓ ω / r
    forward = wheel_rates(np, table, (), (), np.array([1.0, 0.0, 0.0]))[1]
    np.testing.assert_allclose(forward, -np.sin(alpha) / 0.05, atol=1e-12)
    u = posture_inputs(np, table, (), (), tuple(spin))
    np.testing.assert_allclose(u.u_m, [0.0, 0.0, 1.5], atol=1e-12)


def mecanum(lx: float = 0.25, ly: float = 0.2, r: float = 0.05) -> WheelTable:
    """Four mecanum wheels (rollers at ±45°) at (±lx, ±ly), all rolling forward (ψ = 0)."""
    corners = {"FL": (lx, ly, -PI / 4), "FR": (lx, -ly, PI / 4), "RL": (-lx, ly, PI / 4), "RR": (-lx, -ly, -PI / 4)}
    return WheelTable(
        tuple(
            Wheel(
                "swedish",
                math.hypot(x, y),
                math.atan2(y, x),
                r,
                gamma=-math.atan2(y, x),
                roller_angle=eta,
                driven=True,
                name=name,
            )
            for name, (x, y, eta) in corners.items()
        )
    )


def test_mecanum_wheels_give_the_textbook_inverse_kinematics():
    """φ̇ = (vx ∓ vy ∓ (lx + ly) ω) / r (FL −,−; FR +,+; RL +,−; RR −,+), e.g. Taheri et al. 2015."""
    table, (lx, ly, r) = mecanum(), (0.25, 0.2, 0.05)
    assert table.characteristics.robot_type == (3, 0)
    vx, vy, omega = np.random.default_rng(9).normal(0.0, 1.0, (3, N))
    k = (lx + ly) * omega
    textbook = np.stack([vx - vy - k, vx + vy + k, vx + vy - k, vx - vy + k], -1) / r
    phi_dot = wheel_rates(np, table, (), (), np.stack([vx, vy, omega], -1))[1]
    np.testing.assert_allclose(phi_dot, textbook, rtol=1e-12, atol=1e-12)
    u = posture_inputs(np, table, (), (), tuple(phi_dot.T))  # four wheels for δ_m = 3: least squares, exact here
    np.testing.assert_allclose(u.u_m, np.stack([vx, vy, omega], -1), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(u.residual, 0.0, atol=1e-12)


def all_driven(table: WheelTable) -> WheelTable:
    return WheelTable(tuple(dataclasses.replace(w, driven=True) for w in table.wheels), name="all driven")


@pytest.mark.parametrize("table", [all_driven(WheelTable.type_1_1()), WheelTable.type_1_2(), WheelTable.type_2_1()])
def test_an_over_actuated_robot_is_fitted_by_least_squares_with_its_residual(table):
    rng = np.random.default_rng(10)
    _, beta_s, beta_c = random_configuration(table, rng)
    delta_m, n_driven = table.characteristics.delta_m, len(table.driven)
    assert n_driven > delta_m
    steering = tuple(rng.normal(0.0, 1.0, N) for _ in table.steered)
    u_m = rng.normal(0.0, 2.0, (N, delta_m))
    consistent = wheel_rates(np, table, beta_s, beta_c, u_m)[1][:, list(table.driven)]
    fit = posture_inputs(np, table, beta_s, beta_c, tuple(consistent.T), steering)
    np.testing.assert_allclose(fit.u_m, u_m, rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(fit.residual, 0.0, atol=1e-10)
    np.testing.assert_array_equal(fit.u_s, np.stack([steering[table.steered.index(i)] for i in table.steerable], -1))
    fighting = consistent + rng.normal(0.0, 3.0, consistent.shape)  # wheels that do not agree
    fit = posture_inputs(np, table, beta_s, beta_c, tuple(fighting.T), steering)
    matrix = actuation_matrix(np, table, beta_s, beta_c)
    for k in range(N):
        expected, (squares,), _, _ = np.linalg.lstsq(matrix[k], fighting[k], rcond=None)
        np.testing.assert_allclose(fit.u_m[k], expected, rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(fit.residual[k], math.sqrt(squares), rtol=1e-9)
    assert np.all(fit.residual > 1e-3)


# -- tables that are refused --------------------------------------------------------------------------


def table_2_1_with(index: int, **changes) -> WheelTable:
    """Table 2.1 with ``changes`` to wheel ``index``."""
    return changed(WheelTable.type_1_1(), {index: changes})


def changed(table: WheelTable, changes: dict[int, dict]) -> WheelTable:
    """``table`` with the fields ``changes[i]`` of wheel i replaced."""
    return WheelTable(tuple(dataclasses.replace(w, **changes.get(i, {})) for i, w in enumerate(table.wheels)))


BAD_TABLES = {
    "three fixed wheels not on one axle": (  # axles x = 0 (1f), x = L (3s) and 2f's, turned by 0.3 rad
        lambda: changed(WheelTable.type_1_1(), {1: {"beta": 0.3}, 2: {"kind": "fixed", "steered": False}}),
        r"cannot move: δ_m = 3 − rank C₁\*\(β_s\) = 0.*wheel 0 \('1f'\), wheel 1 \('2f'\), wheel 2 \('3s'\)",
    ),
    "an independently steered second front wheel (Ackermann needs coordination)": (
        lambda: WheelTable(
            (*WheelTable.type_1_1().wheels, Wheel("steerable", 0.45, 0.4, 0.1, steered=True, name="4s"))
        ),
        r"cannot move.*wheel 3 \('4s'\)",
    ),
    "an unknown kind": (lambda: table_2_1_with(1, kind="wheelbarrow"), r"wheel 1 \('2f'\) kind must be one of"),
    "a zero radius": (lambda: table_2_1_with(2, radius=0.0), r"wheel 2 \('3s'\) radius must be > 0 m, got 0.0"),
    "a negative radius": (lambda: table_2_1_with(0, radius=-0.1), r"wheel 0 \('1f'\) radius must be > 0 m, got -0.1"),
    "a NaN angle": (lambda: table_2_1_with(0, alpha=math.nan), r"wheel 0 \('1f'\) alpha must be a finite number rad"),
    "a NaN distance": (lambda: table_2_1_with(1, ell=math.nan), r"wheel 1 \('2f'\) ell must be a finite number m"),
    "a steerable wheel without a steering motor": (
        lambda: table_2_1_with(2, steered=False),
        r"wheel 2 \('3s'\) steered must be True for a steerable wheel",
    ),
    "a steered fixed wheel": (lambda: table_2_1_with(0, steered=True), r"wheel 0 \('1f'\) steered must be False"),
    "an off-centred steerable wheel": (lambda: table_2_1_with(2, d=0.05), r"wheel 2 \('3s'\) d must be 0 m"),
    "a castor without offset": (
        lambda: table_2_1_with(2, kind="castor", steered=False),
        r"wheel 2 \('3s'\) d must be > 0 m for a castor",
    ),
    "rollers on a fixed wheel": (
        lambda: table_2_1_with(0, roller_angle=0.3),
        r"wheel 0 \('1f'\) roller_angle must be 0",
    ),
    "rollers across the wheel": (
        lambda: WheelTable((Wheel("swedish", 0.2, 0.0, 0.05, roller_angle=PI / 2, driven=True, name="w"),)),
        r"wheel 0 \('w'\) roller_angle must be in \(-1.5708, 1.5708\) rad",
    ),
    "one driven wheel of a differential drive": (
        lambda: changed(WheelTable.type_2_0(), {1: {"driven": False}}),
        r"the driven wheels \[wheel 0 \('right'\)\] cannot produce u: their rates fix 1 of the "
        r"δ_m = 2",
    ),
    "a tricycle with nothing driven": (
        lambda: table_2_1_with(2, driven=False),
        r"the driven wheels \[\] cannot produce u: their rates fix 0 of the δ_m = 1",
    ),
    "three driven omniwheels rolling towards the centre (no torque)": (
        lambda: WheelTable(
            tuple(Wheel("swedish", 0.2, a, 0.05, driven=True, name=f"w{k}") for k, a in enumerate((0.0, 2.1, 4.2)))
        ),
        r"\[wheel 0 \('w0'\), wheel 1 \('w1'\), wheel 2 \('w2'\)\] cannot produce u: their rates fix 2 of the δ_m = 3",
    ),
    "one active castor (two rates for δ_m = 3)": (
        lambda: WheelTable((trailing_castor(0.1, 0.0, 0.05, 0.02, driven=True, steered=True, name="c"),)),
        r"the driven wheels \[wheel 0 \('c'\)\] and steered castors \[wheel 0 \('c'\)\] cannot produce u: their "
        r"rates fix 2 of the δ_m = 3",
    ),
}


@pytest.mark.parametrize("case", list(BAD_TABLES))
def test_a_bad_table_is_a_value_error_naming_the_wheel_and_why(case):
    build, message = BAD_TABLES[case]
    with pytest.raises(ValueError, match=message):
        build()


def test_a_good_table_that_differs_in_one_field_is_accepted():
    """The bad tables above fail for the field they change: Table 2.1 with rear-wheel drive is fine."""
    table = table_2_1_with(0, driven=True)
    assert table.driven == (0, 2) and table.characteristics.robot_type == (1, 1)
    active_castors = [trailing_castor(0.2 * math.cos(a), 0.2 * math.sin(a), 0.05, 0.02, True, True) for a in (0, 2.1)]
    assert WheelTable(tuple(active_castors)).characteristics.robot_type == (3, 0)  # four rates for δ_m = 3


def test_rates_of_the_wrong_length_are_refused():
    table = WheelTable.type_1_1()
    with pytest.raises(ValueError, match=r"beta_s must hold one value per steerable wheel \(1\), got 2"):
        kernel_basis(np, table, (0.1, 0.2))
    with pytest.raises(ValueError, match=r"drive_rates must hold one value per driven wheel \(1\), got 0"):
        posture_inputs(np, table, (0.1,), (), (), (0.0,))


# -- numpy and jax.numpy ------------------------------------------------------------------------------


def every_matrix(xp, table, theta, beta_s, beta_c, drive, steering):
    return {
        "J1": rolling_constraints(xp, table, beta_s, beta_c)[0],
        "J2": rolling_constraints(xp, table, beta_s, beta_c)[1],
        "C1": no_slip_constraints(xp, table, beta_s, beta_c)[0],
        "C2": no_slip_constraints(xp, table, beta_s, beta_c)[1],
        "Sigma": kernel_basis(xp, table, beta_s),
        "B": posture_matrix(xp, table, theta, beta_s),
        "D": configuration_matrices(xp, table, beta_s, beta_c)[0],
        "E": configuration_matrices(xp, table, beta_s, beta_c)[1],
        "S": configuration_matrix(xp, table, theta, beta_s, beta_c),
        "A": actuation_matrix(xp, table, beta_s, beta_c),
        **posture_inputs(xp, table, beta_s, beta_c, drive, steering)._asdict(),
    }


@pytest.mark.parametrize("robot_type", list(CANONICAL_TABLES))
def test_numpy_and_jax_give_the_same_matrices(robot_type):
    jax = pytest.importorskip("jax", reason="the jax extra is not installed (pip install 'mobile-envs[jax]')")
    jnp = jax.numpy
    table = CANONICAL_TABLES[robot_type]()
    rng = np.random.default_rng(11)
    theta, beta_s, beta_c = random_configuration(table, rng, size=7)
    drive = tuple(rng.normal(0.0, 10.0, 7) for _ in table.driven)
    steering = tuple(rng.normal(0.0, 1.0, 7) for _ in table.steered)
    expected = every_matrix(np, table, theta, beta_s, beta_c, drive, steering)
    as_jax = [tuple(jnp.asarray(v, dtype=jnp.float32) for v in values) for values in (beta_s, beta_c, drive, steering)]
    got = jax.jit(lambda theta, *args: every_matrix(jnp, table, theta, *args))(jnp.asarray(theta, jnp.float32), *as_jax)
    assert set(got) == set(expected) == {*"J1 J2 C1 C2 Sigma B D E S A u_m u_s residual".split()}
    for name, want in expected.items():
        assert got[name].dtype == jnp.float32 and got[name].shape == want.shape, name
        scale = max(1.0, float(np.max(np.abs(want), initial=0.0)))
        np.testing.assert_allclose(np.asarray(got[name]), want, rtol=1e-4, atol=1e-5 * scale, err_msg=name)


def test_two_fixed_wheels_with_crossing_axles_are_refused():
    """Axles that meet in one point leave δ_m = 1, δ_s = 0: O_m can only circle that point (δ_M = 1 < 2)."""
    import math

    from mobile_envs.wheels import Wheel, WheelTable

    crossing = (
        Wheel(kind="fixed", ell=0.2, alpha=math.pi / 2, radius=0.05, driven=True),
        Wheel(kind="fixed", ell=0.2, alpha=0.0, radius=0.05, driven=True),
    )
    with pytest.raises(ValueError, match=r"δ_M = δ_m \+ δ_s = 1, below the 2"):
        WheelTable(crossing)
    one_axle = (  # Table 2.1's rear axle: the (2,0) robot
        Wheel(kind="fixed", ell=0.2, alpha=math.pi / 2, gamma=-math.pi / 2, radius=0.05, driven=True),
        Wheel(kind="fixed", ell=0.2, alpha=-math.pi / 2, gamma=math.pi / 2, radius=0.05, driven=True),
    )
    assert WheelTable(one_axle).characteristics.robot_type == (2, 0)
