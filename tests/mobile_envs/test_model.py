"""The compiled posture model (mobile_envs.robots, mobile_envs.compile): known answers, exactness, backends."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from mobile_envs import registry
from mobile_envs.backend import scalar
from mobile_envs.compile import TRACER, trace

DT = 0.01
FINE = 1000  # RK4 sub-steps of the reference period


def random_state(robot, rng):
    """A state with every steering angle within the stops and every castor angle anywhere in (−π, π]."""
    params = robot.defaults
    n_s = len(robot.table.steerable)
    stop = getattr(params, robot.spec.steering_stop, 1.0)
    angles = [rng.uniform(-stop, stop) for _ in range(n_s)]
    angles += [rng.uniform(-math.pi, math.pi) for _ in robot.state_castors]
    return robot.State(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-math.pi, math.pi), *angles)


def random_action(robot, rng, corner=False):
    high = np.array(robot.action_high(robot.defaults), dtype=float)
    if corner:
        return tuple((high * rng.choice([-1.0, 1.0], size=high.size)).tolist())
    return tuple((high * rng.uniform(-1.0, 1.0, size=high.size)).tolist())


def reference_period(robot, state, applied, params, dt=DT, steps=FINE, measure=False):
    """One period by FINE RK4 steps of the compiled derivative, without sub-steps of its own (and, with
    ``measure``, the least ``singular_distance`` on the way)."""
    h = dt / steps
    step = robot._functions["rk4"]
    lengths = robot._lengths(params)
    distance = singular_distance(robot, state)
    for _ in range(steps):
        state = step(scalar, *state, *applied, *lengths, h)
        if measure:
            distance = min(distance, singular_distance(robot, state))
    end = robot._wrap(scalar, state)
    return (end, distance) if measure else end


def angle_difference(a, b):
    return abs((a - b + math.pi) % (2 * math.pi) - math.pi)


# -- known answers: the hand-written models of the (2,0) and (1,1) robots -------------------------


def diff_drive_arc(state, right, left, r, half_track, dt):
    """The former hand-written DiffDrive step: V, ω from the DKM and the exact arc."""
    speed, yaw_rate = 0.5 * r * (right + left), 0.5 * r * (right - left) / half_track
    half = 0.5 * dt * yaw_rate
    chord = speed * dt * (math.sin(half) / half if half != 0.0 else 1.0)
    return (state.x + chord * math.cos(state.theta + half), state.y + chord * math.sin(state.theta + half),
            state.theta + 2 * half)  # fmt: skip


def tricycle_simpson(state, drive, rate, r, wheelbase, dt):
    """The former hand-written Tricycle step: exact β, θ; Simpson's rule for x, y (direct trigonometry)."""
    beta0, theta0 = state.steering_angle, state.theta

    def theta(t):
        a = 0.5 * rate * t
        sinc = math.sin(a) / a if a != 0.0 else 1.0
        return theta0 + (r * drive * t / wheelbase) * math.sin(beta0 + a) * sinc

    nodes = [(0.0, 1.0), (0.5 * dt, 4.0), (dt, 1.0)]
    x = state.x + dt / 6 * sum(w * r * drive * math.cos(beta0 + rate * t) * math.cos(theta(t)) for t, w in nodes)
    y = state.y + dt / 6 * sum(w * r * drive * math.cos(beta0 + rate * t) * math.sin(theta(t)) for t, w in nodes)
    return x, y, theta(dt), beta0 + rate * dt


def test_the_2_0_robots_compiled_model_is_its_dkm_and_arc():
    robot = registry.make_robot("diff_drive")
    params = robot.make_params({"wheel_radius": 0.06, "half_track": 0.23})
    rng = np.random.default_rng(0)
    for _ in range(200):
        state, (right, left) = random_state(robot, rng), random_action(robot, rng)
        speed, yaw_rate = robot.velocities(scalar, state, (right, left), params)
        assert speed == pytest.approx(0.5 * 0.06 * (right + left), rel=1e-12, abs=1e-12)
        assert yaw_rate == pytest.approx(0.5 * 0.06 * (right - left) / 0.23, rel=1e-12, abs=1e-12)
        new = robot.advance(scalar, state, (right, left), params, DT, "exact")
        x, y, theta = diff_drive_arc(state, right, left, 0.06, 0.23, DT)
        assert (new.x, new.y) == pytest.approx((x, y), abs=1e-12)
        assert angle_difference(new.theta, theta) < 1e-12
    straight = robot.advance(scalar, robot.State(0.0, 0.0, 0.0), (10.0, 10.0), params, 1.0, "exact")
    assert straight == (pytest.approx(0.6), 0.0, 0.0)  # V = r φ̇, exactly straight: no round-off rotation


def test_the_1_1_robots_compiled_model_is_its_dkm_and_closed_form_step():
    robot = registry.make_robot("tricycle")
    assert robot.integrators[0] == "simpson"  # chosen from the table's structure
    params = robot.make_params({"wheel_radius": 0.12, "wheelbase": 0.45})
    rng = np.random.default_rng(1)
    for k in range(200):
        state, (drive, rate) = random_state(robot, rng), random_action(robot, rng)
        rate = 0.0 if k % 10 == 0 else rate  # u = 0: the sinc at 0
        speed, yaw_rate = robot.velocities(scalar, state, (drive, rate), params)
        beta = state.steering_angle
        assert speed == pytest.approx(0.12 * drive * math.cos(beta), rel=1e-12, abs=1e-12)
        assert yaw_rate == pytest.approx(0.12 * drive * math.sin(beta) / 0.45, rel=1e-12, abs=1e-12)
        new = robot.advance(scalar, state, (drive, rate), params, DT, "simpson")
        x, y, theta, beta1 = tricycle_simpson(state, drive, rate, 0.12, 0.45, DT)
        assert (new.x, new.y, new.steering_angle) == pytest.approx((x, y, beta1), abs=1e-12)
        assert angle_difference(new.theta, theta) < 1e-12


def test_a_tables_integrators_follow_from_its_structure():
    expected = {"diff_drive": "exact", "omni": "exact", "tricycle": "simpson", "wheeled": "simpson",
                "steer_castor": "dopri5", "double_steer": "gauss"}  # fmt: skip
    for name in registry.ROBOT_NAMES:
        assert registry.make_robot(name).integrators[0] == expected[name], name
    # A rear-driven tricycle: its drive rows depend on β, so u_m is not constant: Gauss on β(t).
    from mobile_envs.wheels import Wheel, WheelTable

    table = WheelTable(
        (Wheel("fixed", 0.2, math.pi / 2, 0.1, gamma=-math.pi / 2, driven=True),
         Wheel("fixed", 0.2, -math.pi / 2, 0.1, gamma=math.pi / 2),
         Wheel("steerable", 0.4, 0.0, 0.1, steered=True)),
    )  # fmt: skip
    assert registry.make_robot("wheeled", table).integrators[0] == "gauss"


# -- exactness: one period against a 1000-step reference ---------------------------------------------


def period_errors(robot, params, samples=40, seed=2, converged=1e-8):
    """Per sample: the worst of |Δx|, |Δy| and every angle's difference between one period by the default
    integrator and the fine reference; whether that reference is converged (FINE RK4 steps, or, where they
    differ from 2 FINE by more than ``converged``, 4 FINE checked against 8 FINE); and the path's least
    ``singular_distance``."""
    rng = np.random.default_rng(seed)
    errors, resolved, distances = [], [], []
    for k in range(samples):
        state = random_state(robot, rng)
        applied = robot.saturate(scalar, state, random_action(robot, rng, corner=k % 2 == 1), params, DT)
        new = robot.advance(scalar, state, applied, params, DT, robot.integrators[0])
        fine, distance = reference_period(robot, state, applied, params, measure=True)
        ok = True
        if difference(fine, reference_period(robot, state, applied, params, steps=2 * FINE)) > converged:
            fine = reference_period(robot, state, applied, params, steps=4 * FINE)
            ok = difference(fine, reference_period(robot, state, applied, params, steps=8 * FINE)) <= converged
        errors.append(difference(new, fine))
        resolved.append(ok)
        distances.append(distance)
    return np.array(errors), np.array(resolved), np.array(distances)


def singular_distance(robot, state):
    """For a robot with two simulated driven castors (the (2,1)), hypot(sin β_c1, sin β_c2): zero where both
    castor arms point at O_m, the configuration where no castor row sees ω, A(β) is singular and the
    least-squares ω is unbounded (docs/math.md, "Driven castors"); infinite for the other robots."""
    if len(robot.state_castors) != 2:
        return math.inf
    first, second = state[-2:]
    return math.hypot(math.sin(first), math.sin(second))


SINGULAR = 0.1
"""Periods whose fine path comes within this ``singular_distance`` are not held to 1e-6 (measured: 5 % of
the (2,1) robot's random periods; their references converge only partly and their castors spin at up to
10⁴ rad/s)."""


def difference(a, b):
    """max(|Δx|, |Δy|, every angle's |Δ| wrapped) [m, rad]."""
    return max([abs(a.x - b.x), abs(a.y - b.y)] + [angle_difference(p, q) for p, q in zip(a[2:], b[2:], strict=True)])


@pytest.mark.parametrize("name", registry.ROBOT_NAMES)
def test_one_period_equals_a_fine_rk4_reference(name):
    """Over the full action box (random and corner commands) at the documented limits and random states
    (castor angles anywhere): the default integrator's period is within 1e-6 m and 1e-6 rad of 1000 RK4
    steps (of 4000 where 1000 are not converged themselves), except near the (2,1) robot's singular
    configuration (``SINGULAR``), which few periods reach."""
    robot = registry.make_robot(name)
    errors, resolved, distances = period_errors(robot, robot.defaults, samples=60 if robot.state_castors else 40)
    away = distances >= SINGULAR
    assert away.mean() > 0.85, (~away).sum()
    assert resolved[away].all(), f"{(~resolved[away]).sum()} periods without a converged reference"
    assert errors[away].max() < 1e-6, errors[away].max()


@pytest.mark.slow
def test_the_2_1_robots_period_is_exact_away_from_its_singular_configuration():
    """400 more states and commands of the (2,1) robot: the same 1e-6, and how few periods come near A's
    singular configuration."""
    robot = registry.make_robot("steer_castor")
    errors, resolved, distances = period_errors(robot, robot.defaults, samples=400, seed=7)
    away = distances >= SINGULAR
    assert away.mean() > 0.9, (~away).sum()
    assert resolved[away].all() and errors[away].max() < 1e-6, errors[away].max()


# -- one compiled body on every backend ------------------------------------------------------------


@pytest.mark.parametrize("name", registry.ROBOT_NAMES)
def test_floats_and_numpy_rows_are_bit_identical(name):
    robot = registry.make_robot(name)
    params = robot.defaults
    rng = np.random.default_rng(3)
    states = [random_state(robot, rng) for _ in range(16)]
    actions = [robot.saturate(scalar, s, random_action(robot, rng), params, DT) for s in states]
    batch_state = robot.State(*(np.array(v) for v in zip(*states, strict=True)))
    batch_action = tuple(np.array(v) for v in zip(*actions, strict=True))
    for integrator in robot.integrators:
        rows = [robot.advance(scalar, s, a, params, DT, integrator) for s, a in zip(states, actions, strict=True)]
        batch = robot.advance(np, batch_state, batch_action, params, DT, integrator)
        for field, column in zip(batch, zip(*rows, strict=True), strict=True):
            assert np.array_equal(field, np.array(column)), (name, integrator)
        velocities = [robot.velocities(scalar, s, a, params) for s, a in zip(states, actions, strict=True)]
        batch_velocities = robot.velocities(np, batch_state, batch_action, params)
        for field, column in zip(batch_velocities, zip(*velocities, strict=True), strict=True):
            assert np.array_equal(field, np.array(column))


@pytest.mark.parametrize("name", ["tricycle", pytest.param("steer_castor", marks=pytest.mark.slow)])
def test_the_compiled_step_runs_under_jax_jit(name):
    jax = pytest.importorskip("jax")
    import jax.numpy as jnp

    jax.config.update("jax_enable_x64", True)
    try:
        robot = registry.make_robot(name)
        params = robot.defaults
        rng = np.random.default_rng(4)
        state = random_state(robot, rng)
        applied = robot.saturate(scalar, state, random_action(robot, rng), params, DT)

        @jax.jit
        def step(state, applied, scale):
            return robot.advance(jnp, state, applied, robot.true_params(params, scale), DT, robot.integrators[0])

        out = step(robot.State(*map(jnp.asarray, state)), tuple(map(jnp.asarray, applied)), jnp.asarray(0.0))
        expected = robot.advance(scalar, state, applied, params, DT, robot.integrators[0])
        np.testing.assert_allclose(np.array(out), np.array(expected), rtol=0, atol=1e-12)
    finally:
        jax.config.update("jax_enable_x64", False)


def test_the_tracer_folds_constants_and_shares_subexpressions():
    def model(xp, a, b):
        c = xp.sin(a) * b
        d = xp.sin(a) * b  # the same expression: one node
        return c + d, xp.cos(0.5 * math.pi) * a + 0.0 * b, 1.0 * a - a

    outputs, lines = trace(model, ["a", "b"])
    assert outputs[1] == 0.0 and outputs[2] == 0.0  # cos(π/2) snapped to 0; a − a = 0
    assert sum("xp.sin" in line for line in lines) == 1
    with pytest.raises(TypeError, match=r"xp\.where"):
        trace(lambda xp, a: (a if a > 0 else -a,), ["a"])
    assert TRACER.is_static(1.0)


def test_params_are_pytrees_that_jax_can_vmap_over_a_parameter():
    jax = pytest.importorskip("jax")
    import jax.numpy as jnp

    robot = registry.make_robot("tricycle")
    params = robot.defaults
    state = robot.State(0.0, 0.0, 0.0, 0.3)

    def final_x(scale):
        true = robot.true_params(params, scale)  # a TricycleParams with traced lengths: a pytree
        return robot.advance(jnp, state, (10.0, 1.0), true, DT, "simpson").x, true

    xs, trues = jax.vmap(final_x)(jnp.array([0.0, 0.5]))
    assert trues.wheel_radius.shape == (2,) and isinstance(trues, type(params))
    assert float(xs[1]) == pytest.approx(1.5 * float(xs[0]), rel=1e-5)  # x ∝ r at a fixed β path
    nominal = jax.jit(lambda eps: robot.nominal_params(params, eps))(jnp.asarray(0.1))
    assert float(nominal.wheel_radius) == pytest.approx(0.11, rel=1e-6)


def test_the_laws_closed_form_dkms_equal_the_compiled_model():
    from mobile_envs.kinematics import diff_drive_dkm, tricycle_dkm

    rng = np.random.default_rng(5)
    for name, dkm in (("diff_drive", lambda s, a, p: diff_drive_dkm(a[0], a[1], p)),
                      ("tricycle", lambda s, a, p: tricycle_dkm(scalar, a[0], s.steering_angle, p))):  # fmt: skip
        robot = registry.make_robot(name)
        for _ in range(50):
            state, action = random_state(robot, rng), random_action(robot, rng)
            assert robot.velocities(scalar, state, action, robot.defaults) == pytest.approx(
                dkm(state, action, robot.defaults), rel=1e-12, abs=1e-12
            )


def test_the_gauss_legendre_tableau_is_the_known_one():
    """Three nodes: the closed form (Butcher); any count: Σ_j a_ij = c_i, Σ b_i = 1, and b, c integrate
    polynomials of degree 2s − 1 exactly (the order 2s of the collocation)."""
    from mobile_envs.robots import gauss_legendre

    root = math.sqrt(15.0)
    c, b, a = gauss_legendre(3)
    assert c == pytest.approx((0.5 - root / 10, 0.5, 0.5 + root / 10), abs=1e-15)
    assert b == pytest.approx((5 / 18, 4 / 9, 5 / 18), abs=1e-15)
    assert a[0] == pytest.approx((5 / 36, 2 / 9 - root / 15, 5 / 36 - root / 30), abs=1e-15)
    assert a[1] == pytest.approx((5 / 36 + root / 24, 2 / 9, 5 / 36 - root / 24), abs=1e-15)
    for stages in (2, 4, 5):
        c, b, a = gauss_legendre(stages)
        assert [sum(row) for row in a] == pytest.approx(c, abs=1e-14)
        for power in range(2 * stages):
            assert sum(w * x**power for w, x in zip(b, c, strict=True)) == pytest.approx(1 / (power + 1), abs=1e-14)


def test_compiled_functions_delete_each_temporary_after_its_last_read():
    """``compile_groups`` emits ``del`` of every shared temporary right after the line that reads it last, never of
    one the return reads, and the function's values are those of the traced body (numpy and floats)."""
    from mobile_envs.compile import compile_groups

    def body(xp, inputs, _):
        a, b = inputs
        s = xp.sin(a) * b  # shared: read by u and v
        u = s + xp.cos(s)
        v = s * s + u * u  # u shared: read here and returned
        return [[v, u]]

    kernel = compile_groups(body, [2, 0], [True, False], name="free_dead_example")
    lines = [line.strip() for line in kernel.source.splitlines()]
    deleted = [name for line in lines if line.startswith("del ") for name in line[4:].split(", ")]
    assigned = [line.split(" = ")[0] for line in lines if line.startswith("t") and " = " in line]
    assert deleted and set(deleted) <= set(assigned)
    for name in deleted:
        delete_at = next(i for i, line in enumerate(lines) if line.startswith("del ") and name in line[4:].split(", "))
        assert not any(re.search(rf"\b{name}\b", line) for line in lines[delete_at + 1 :]), name
        assert re.search(rf"\b{name}\b", "\n".join(lines[:delete_at]))
    a, b = np.array([0.3, -1.2]), np.array([2.0, 0.5])
    v, u = kernel.function(np, [a, b], [])[0]
    s = np.sin(a) * b
    np.testing.assert_array_equal(u, s + np.cos(s))
    np.testing.assert_array_equal(v, s * s + (s + np.cos(s)) * (s + np.cos(s)))
    assert kernel.function(scalar, [0.3, 2.0], [])[0] == [float(v[0]), float(u[0])]
