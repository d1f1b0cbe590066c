"""Pure pursuit and Stanley on the (2,0) and (1,1) robots: known answers on a circle and a line, the preview's
reading, bad keywords (every type: tests/agents/test_geometric_every_type.py)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from controller_runs import ANGULAR_SPEED, ENV_IDS, RADIUS, WHEELBASE

import mobile_envs  # noqa: F401
from agents import PurePursuit, Stanley, make_controller
from agents.preview import bracket, reference_at
from mobile_envs.observation import ObservationLayout
from mobile_envs.params import DiffDriveParams, TricycleParams

SPEED_GAIN = 2.0  # k_v, the default


def steady_circle(robot: str, law: str, model_error: float = 0.0, seconds: float = 40.0, **gains: float):
    """Radii |O_m| (the circle's centre is the origin) and along-track errors e_x over the last 5 s."""
    env = gym.make(ENV_IDS[robot], reference_preview=True, model_error=model_error, episode_seconds=seconds)
    controller = make_controller(law, env, **gains)
    observation, _ = env.reset(seed=0)
    radii, along, state = [], [], None
    for k in range(round(seconds / 0.01)):
        action, state = controller.predict(observation, state)
        observation, _, terminated, _, info = env.step(action)
        assert not terminated
        if k >= round((seconds - 5.0) / 0.01):
            radii.append(np.hypot(*info["pose"][:2]))
            along.append(observation[0])
    return np.array(radii), np.array(along)


def pursuit_fixed_point(model_error: float, lookahead: float, gain: float = SPEED_GAIN) -> tuple[float, float]:
    """(ρ, δ): the (2,0) robot's steady radius and lag angle under pure pursuit (agents.pure_pursuit).

    Speed (1 + ε) ρ ω^d = V^d + k_v ρ sin δ cos δ and curvature 2 (1 + ε) ρ (ρ − R cos Δ) = R² + ρ² − 2 R ρ cos Δ,
    Δ = δ + ω^d τ_ℓ; solved by Newton's method from (R, 0).
    """
    eps, radius, rate = model_error, RADIUS, ANGULAR_SPEED

    def equations(z: np.ndarray) -> np.ndarray:
        rho, lag = z
        ahead = lag + rate * lookahead
        return np.array([
            (1 + eps) * rho * rate - radius * rate - gain * rho * np.sin(lag) * np.cos(lag),
            2 * (1 + eps) * rho * (rho - radius * np.cos(ahead))
            - (radius**2 + rho**2 - 2 * radius * rho * np.cos(ahead)),
        ])  # fmt: skip

    z = np.array([radius, 0.0])
    for _ in range(50):
        jacobian = np.column_stack([(equations(z + h) - equations(z - h)) / 2e-7 for h in np.eye(2) * 1e-7])
        z = z - np.linalg.solve(jacobian, equations(z))
    assert np.max(np.abs(equations(z))) < 1e-12
    return float(z[0]), float(z[1])


@pytest.mark.parametrize("robot", ["diff_drive", "tricycle"])
@pytest.mark.parametrize("lookahead", [0.3, 1.0])
def test_pure_pursuit_on_the_circle_has_no_steady_cross_track_error(robot, lookahead):
    """With the goal on the reference the arc through O_m and G is the circle itself: ρ = R exactly."""
    radii, along = steady_circle(robot, "pure_pursuit", lookahead_time=lookahead)
    assert np.max(np.abs(radii - RADIUS)) < 1e-6
    assert np.max(np.abs(along)) < 1e-6  # and at the reference's pace (V = V^d + k_v e_x with e_x → 0)


@pytest.mark.parametrize("lookahead", [0.3, 1.0])
def test_pure_pursuit_cross_track_error_under_a_model_error_matches_the_closed_form(lookahead):
    """(2,0), ε = +10 %: the executed curvature is (1 + ε) κ; the steady radius solves the two equations of
    agents.pure_pursuit. It depends on the lookahead (2.8 mm at 0.3 s, 24 mm at 1 s inside the circle)."""
    rho, lag = pursuit_fixed_point(0.1, lookahead)
    radii, along = steady_circle("diff_drive", "pure_pursuit", model_error=0.1, lookahead_time=lookahead)
    assert RADIUS - rho > 2e-3  # a real offset, which the check below resolves to 1 %
    np.testing.assert_allclose(radii, rho, atol=1e-5)
    np.testing.assert_allclose(along, RADIUS * np.sin(lag), atol=1e-5)  # e_x = R sin δ


def test_pure_pursuit_closed_form_grows_with_the_lookahead():
    short, long = (RADIUS - pursuit_fixed_point(0.1, t)[0] for t in (0.3, 1.0))
    assert short == pytest.approx(0.00276, abs=1e-5) and long == pytest.approx(0.02408, abs=1e-5)


def test_pure_pursuit_goal_between_preview_times_is_the_linear_blend():
    layout = ObservationLayout("diff_drive", preview_times=(0.1, 0.2, 0.4))
    fields = {name: 0.0 for name in layout.names}
    fields.update({"preview_x_0.2s": 1.0, "preview_y_0.2s": 0.2, "preview_x_0.4s": 2.0, "preview_y_0.4s": 0.6,
                   "preview_heading_cos_0.2s": 1.0, "preview_heading_sin_0.4s": 1.0})  # fmt: skip
    x, y, sin, cos = reference_at(np, fields, bracket(layout, 0.3))
    assert (x, y) == pytest.approx((1.5, 0.4))
    assert (sin, cos) == pytest.approx((np.sqrt(0.5), np.sqrt(0.5)))  # the blended heading, renormalised
    controller = PurePursuit("diff_drive", DiffDriveParams(), 0.01, layout=layout, lookahead_time=0.3)
    assert controller.curvature(np, fields) == pytest.approx(2 * 0.4 / (1.5**2 + 0.4**2))


def test_stanley_on_a_straight_line_ends_with_zero_heading_and_cross_track_error():
    """Started 0.3 m to the left of the line y = 0 and turned 0.3 rad away from it."""
    env = gym.make(ENV_IDS["tricycle"], trajectory="line", reference_preview=True, episode_seconds=15.0)
    controller = make_controller("stanley", env)
    observation, _ = env.reset(seed=0, options={"pose": (0.0, 0.3, 0.3)})
    headings, lateral, largest, state = [], [], 0.0, None
    for k in range(1500):
        action, state = controller.predict(observation, state)
        observation, _, terminated, _, info = env.step(action)
        assert not terminated
        largest = max(largest, abs(info["heading_error"]))
        if k >= 1000:
            headings.append(info["heading_error"])
            lateral.append(info["pose"][1])
    assert largest > 0.29  # it did have to turn (from the start's 0.3 rad)
    assert np.max(np.abs(headings)) < 1e-6
    assert np.max(np.abs(lateral)) < 1e-6
    assert abs(observation[0]) < 1e-6  # on time: e_x → 0


def test_stanley_on_the_circle_tracks_its_front_wheel():
    """The front wheel runs on the reference, O_m inside it on the circle of radius √(R² − L²)."""
    radii, _ = steady_circle("tricycle", "stanley")
    # The foot of F is interpolated on the chord between preview samples, at most R (1 − cos(ω^d Δτ / 2)) = 0.6 mm
    # inside the circle (agents.preview): measured 0.28 mm.
    np.testing.assert_allclose(radii, np.sqrt(RADIUS**2 - WHEELBASE**2), atol=6.5e-4)


def test_stanley_path_errors_from_the_preview():
    """The path y = 0.1 + 0.5 x ahead (heading atan 0.5): F = (L, 0) lies 0.3/√1.25 to its right."""
    layout = ObservationLayout("tricycle", preview_times=(0.1, 0.2, 0.3))
    params = TricycleParams()
    fields = {name: 0.0 for name in layout.names}
    angle = np.arctan(0.5)
    for i, t in enumerate((0.0, 0.1, 0.2, 0.3)):
        names = (
            ("position_error_x", "position_error_y", "heading_error_sin", "heading_error_cos")
            if t == 0
            else (
                f"preview_x_{t:g}s",
                f"preview_y_{t:g}s",
                f"preview_heading_sin_{t:g}s",
                f"preview_heading_cos_{t:g}s",
            )
        )
        x = 0.25 * i
        fields.update(zip(names, (x, 0.1 + 0.5 * x, np.sin(angle), np.cos(angle)), strict=True))
    controller = Stanley("tricycle", params, 0.01, layout=layout)
    cross_track, heading = controller.path_errors(np, fields, params.wheelbase)
    assert cross_track == pytest.approx((0.1 + 0.5 * 0.4) / np.sqrt(1.25))
    assert heading == pytest.approx(angle)


@pytest.mark.parametrize(
    ("law", "robot", "keywords", "message"),
    [
        ("pure_pursuit", "diff_drive", {"lookahead_time": 1.5},
         r"lookahead_time must be in \(0, 1\] s, the env's reference preview .* got 1.5"),
        ("pure_pursuit", "tricycle", {"lookahead_time": 0.0}, r"lookahead_time must be in \(0, 1\] s"),
        ("pure_pursuit", "tricycle", {"speed_gain": -1.0}, "speed_gain must be > 0"),
        ("stanley", "tricycle", {"cross_track_gain": 0.0}, "cross_track_gain must be > 0"),
        ("stanley", "tricycle", {"softening_speed": -0.5}, "softening_speed must be > 0"),
        ("stanley", "tricycle", {"virtual_wheelbase": 0.3},
         r"virtual_wheelbase sets the front axle .* wheel 2 \('3s'\) of .* is that front axle; remove"),
        ("stanley", "diff_drive", {"virtual_wheelbase": 0.0}, "virtual_wheelbase must be > 0"),
    ],
)  # fmt: skip
def test_bad_keywords_name_the_keyword_value_and_range(law, robot, keywords, message):
    env = gym.make(ENV_IDS[robot], reference_preview=True)
    with pytest.raises(ValueError, match=message):
        make_controller(law, env, **keywords)


@pytest.mark.parametrize(("law", "robot"), [("pure_pursuit", "diff_drive"), ("stanley", "tricycle")])
def test_an_env_without_the_preview_is_refused_with_the_keyword_to_set(law, robot):
    with pytest.raises(ValueError, match=f"the {law} controller reads the reference preview.*reference_preview=True"):
        make_controller(law, gym.make(ENV_IDS[robot]))
