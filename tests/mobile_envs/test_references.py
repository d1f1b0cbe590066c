"""References: analytic values against docs/math.md and against numerical derivatives of h^d."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mobile_envs.backend import stack_rows, tree_map
from mobile_envs.references import (
    REFERENCES,
    Circle,
    FigureEight,
    Line,
    NoParams,
    RandomReference,
    make_reference,
)

NAMES = sorted(REFERENCES)


class Evaluated:
    """A reference's state on numpy arrays, with the position, velocity and acceleration as (N, 2)."""

    def __init__(self, state):
        self.state = state
        n = np.broadcast(*state).shape
        self.position = np.stack(np.broadcast_arrays(state.x, state.y), -1).reshape(*n, 2)
        self.velocity = np.stack(np.broadcast_arrays(state.velocity_x, state.velocity_y), -1).reshape(*n, 2)
        self.acceleration = np.stack(np.broadcast_arrays(state.acceleration_x, state.acceleration_y), -1).reshape(*n, 2)
        for name in ("heading", "heading_cos", "heading_sin", "speed", "yaw_rate"):
            setattr(self, name, np.broadcast_to(getattr(state, name), n))


def evaluate(reference, t, episode=None):
    t = np.asarray(t, dtype=np.float64)
    return Evaluated(reference.evaluate(np, reference.params(), NoParams() if episode is None else episode, t))


def drawn(name: str, num: int = 6):
    """A reference and ``num`` episodes' draws, episode i from a generator seeded 7 + i."""
    reference, _ = make_reference(name)
    rows = [reference.draw(np, np.random.default_rng(7 + i), reference.params()) for i in range(num)]
    return reference, stack_rows([tree_map(lambda v: np.asarray(v).item(), row) for row in rows])


def test_seed_circle_matches_math_md():
    reference, _ = make_reference("seed-circle")
    t = np.array([0.0, 1.0, 3.7])
    state = evaluate(reference, t)
    w, r = 0.5, 2.0
    np.testing.assert_allclose(state.position, np.column_stack([r * np.cos(w * t), r * np.sin(w * t)]))
    np.testing.assert_allclose(state.velocity, np.column_stack([-r * w * np.sin(w * t), r * w * np.cos(w * t)]))
    np.testing.assert_allclose(state.acceleration, -r * w * w * np.column_stack([np.cos(w * t), np.sin(w * t)]))
    np.testing.assert_allclose(state.heading, w * t + np.pi / 2)
    np.testing.assert_allclose(state.speed, r * w)
    np.testing.assert_allclose(state.yaw_rate, w)
    np.testing.assert_allclose(state.heading_cos, np.cos(state.heading), atol=1e-15)
    np.testing.assert_allclose(state.heading_sin, np.sin(state.heading), atol=1e-15)
    start = reference.start_pose(np, reference.params(), NoParams(), np.zeros(2))
    np.testing.assert_allclose(np.stack(start, -1), [[2.0, 0.0, np.pi]] * 2)


@pytest.mark.parametrize("name", NAMES)
def test_derivatives_agree_with_finite_differences_of_the_position(name):
    """ḣ^d, ḧ^d are analytic; central differences of h^d (a check only) must agree."""
    reference, episode = drawn(name)
    eps = 1e-5
    for t0 in (0.7, 4.3, 13.9):
        t = np.full(6, t0)
        mid, ahead, behind = (evaluate(reference, time, episode) for time in (t, t + eps, t - eps))
        np.testing.assert_allclose(mid.velocity, (ahead.position - behind.position) / (2 * eps), atol=1e-6)
        np.testing.assert_allclose(mid.acceleration, (ahead.velocity - behind.velocity) / (2 * eps), atol=1e-5)
        moving = mid.speed > 1e-9
        np.testing.assert_allclose(mid.speed, np.linalg.norm(mid.velocity, axis=1), atol=1e-12)
        heading = np.arctan2(mid.velocity[moving, 1], mid.velocity[moving, 0])
        np.testing.assert_allclose(np.cos(mid.heading[moving] - heading), 1.0, atol=1e-9)
        turn = np.angle(np.exp(1j * (ahead.heading - behind.heading))) / (2 * eps)
        np.testing.assert_allclose(mid.yaw_rate, turn, atol=1e-5)
        # the unit tangent the reference supplies is that of its heading
        np.testing.assert_allclose(mid.heading_cos, np.cos(mid.heading), atol=1e-12)
        np.testing.assert_allclose(mid.heading_sin, np.sin(mid.heading), atol=1e-12)


def test_clockwise_circle_turns_right_at_positive_speed():
    state = evaluate(Circle(radius=1.5, angular_speed=0.8, direction="cw"), np.array([2.0]))
    assert state.yaw_rate[0] == pytest.approx(-0.8)
    assert state.speed[0] == pytest.approx(1.2)


def test_seed_stop_holds_the_final_point_after_10_s():
    reference, _ = make_reference("seed-stop")
    before, after = evaluate(reference, [9.99]), evaluate(reference, [10.0, 15.0])
    final = 2.0 * np.array([math.cos(5.0), math.sin(5.0)])
    np.testing.assert_allclose(after.position, [final, final])
    np.testing.assert_array_equal(after.velocity, 0.0)
    np.testing.assert_array_equal(after.acceleration, 0.0)
    np.testing.assert_array_equal(after.speed, 0.0)
    np.testing.assert_array_equal(after.yaw_rate, 0.0)
    np.testing.assert_allclose(after.heading, 5.0 + np.pi / 2)
    assert before.speed[0] == pytest.approx(1.0)


def test_smooth_stop_brakes_at_bounded_deceleration_to_the_same_final_point():
    (smooth, _), (abrupt, _) = make_reference("smooth-stop"), make_reference("seed-stop")
    t = np.arange(0.0, 20.0, 0.01)
    state = evaluate(smooth, t)
    tangential = np.sum(state.acceleration * state.velocity, axis=1) / np.maximum(state.speed, 1e-12)
    assert tangential.min() == pytest.approx(-0.5, abs=1e-9)  # braking at exactly 0.5 m/s²
    assert np.all(np.diff(state.speed) <= 1e-12)
    assert state.speed[t >= 11.0].max() == 0.0  # braking from 1 m/s takes 2 s, from 9 s to 11 s
    np.testing.assert_allclose(evaluate(smooth, [20.0]).position, evaluate(abrupt, [20.0]).position)


def test_smooth_stop_refuses_a_stop_before_half_its_braking_time():
    """Braking from 1 m/s at 0.5 m/s² takes 2 s, centred on the stop time: t_s = 0.5 s is too early."""
    with pytest.raises(ValueError, match=r"stop_time must be >= half the braking time .* = 1 s .* got 0.5"):
        Circle(stop_time=0.5, deceleration=0.5)


def test_figure_eight_crosses_itself_and_never_stops():
    reference = FigureEight()
    period = 2 * np.pi / 0.25
    t = np.linspace(0.0, period, 5001)
    state = evaluate(reference, t)
    # |ḣ|² = (AΩ)² (u + (2u − 1)²), u = cos²φ, is least at u = 3/8: |ḣ| = AΩ √7 / 4.
    assert state.speed.min() == pytest.approx(0.5 * math.sqrt(7) / 4, rel=1e-5)  # 5001 samples
    np.testing.assert_allclose(evaluate(reference, [0.0, period / 2]).position, 0.0, atol=1e-12)


def test_line_moves_at_constant_speed():
    state = evaluate(Line(speed=0.7, heading=0.5), [0.0, 2.0])
    np.testing.assert_allclose(state.position[1], 1.4 * np.array([math.cos(0.5), math.sin(0.5)]))
    np.testing.assert_allclose(state.yaw_rate, 0.0)


def test_random_references_are_seeded_and_keep_moving():
    (reference, first), (_, second) = drawn("random", 64), drawn("random", 64)
    for t in np.linspace(0.0, 30.0, 61):
        # |ḣ^d| ≥ half the drift speed of a curve (≥ 0.3 m/s) or the circle's speed.
        assert evaluate(reference, np.full(64, t), first).speed.min() >= 0.15 - 1e-12
    a, b = evaluate(reference, np.full(64, 3.3), first), evaluate(reference, np.full(64, 3.3), second)
    np.testing.assert_array_equal(a.position, b.position)
    assert 0 < first.is_circle.sum() < 64  # both kinds are drawn


def test_random_reference_starts_at_the_origin():
    reference, episode = drawn("random", 16)
    np.testing.assert_allclose(evaluate(reference, np.zeros(16), episode).position, 0.0, atol=1e-12)


def test_unknown_trajectory_name_lists_the_valid_ones():
    with pytest.raises(ValueError, match=r"trajectory must be one of .*'seed-circle'.*got 'square'"):
        make_reference("square")


@pytest.mark.parametrize(
    ("build", "message"),
    [
        (lambda: Circle(radius=-1.0), r"radius must be > 0 m, got -1.0"),
        (lambda: Circle(angular_speed=0.0), r"angular_speed must be > 0 rad/s"),
        (lambda: Circle(direction="up"), r"direction must be one of \['ccw', 'cw'\]"),
        (lambda: Circle(deceleration=1.0), r"deceleration needs a stop_time"),
        (lambda: RandomReference(radius=(3.0, 1.0)), r"radius must be \(low, high\)"),
        (lambda: Line(speed=math.nan), r"speed must be a finite number"),
    ],
)
def test_invalid_reference_arguments(build, message):
    with pytest.raises(ValueError, match=message):
        build()
