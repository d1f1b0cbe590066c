"""Pure pursuit and Stanley on every type (agents.pure_pursuit, agents.stanley): known answers and closed loops.

The equations (docs/math.md, "Pure pursuit and Stanley on every type") are written out here, not taken from
the code: the arc through the goal κ = 2 y_g / ℓ² (and the turn toward a goal behind), Stanley's
δ = ψ + atan(k e / (k_s + |V|)) with κ = tan δ / ℓ_F, the speed V = max(0, V^d + k_v s max(0, cos e_θ)) with
s = e_x cos e_θ + e_y sin e_θ, the twist (V, 0, V κ), the ICR angles tan φ = (κ ℓ − sin α) / cos α, the wheels'
rolling rates.
"""

from __future__ import annotations

import functools
import math

import gymnasium as gym
import numpy as np
import pytest
from test_geometric_trackers import pursuit_fixed_point

import mobile_envs  # noqa: F401  (registers the envs)
from agents import NOT_DRIVEN, PurePursuit, Stanley, controllers_for, make_controller, why_not
from agents.stanley import VIRTUAL_STEERING_STOP, VIRTUAL_WHEELBASE, front_wheel
from mobile_envs.backend import scalar
from mobile_envs.wheels import Wheel, WheelTable

DT = 0.01
RADIUS, ANGULAR_SPEED, REFERENCE_SPEED = 2.0, 0.5, 1.0  # the seed circle: R [m], ω^d [rad/s], V^d = R ω^d [m/s]
SPEED_GAIN = 2.0  # k_v [1/s], the default

ENVS = {  # key: (env id, env keywords, ℓ_F of Stanley's front axle [m])
    "omni": ("mobile_envs/Omni-v0", {}, VIRTUAL_WHEELBASE),
    "diff_drive": ("mobile_envs/DiffDrive-v0", {}, VIRTUAL_WHEELBASE),
    "steer_castor": ("mobile_envs/SteerCastor-v0", {}, VIRTUAL_WHEELBASE),  # its wheel is at O_m: virtual axle
    "tricycle": ("mobile_envs/Tricycle-v0", {}, 0.4),  # the steered wheel, L ahead
    "double_steer": ("mobile_envs/DoubleSteer-v0", {}, 0.2),  # the front wheel, L/2 ahead
    "wheeled_1_1": ("mobile_envs/Wheeled-v0", {}, 0.4),  # Table 2.1
    "wheeled_2_0": ("mobile_envs/Wheeled-v0", {"wheel_table": WheelTable.type_2_0()}, VIRTUAL_WHEELBASE),
}
LAWS = ("pure_pursuit", "stanley")


def _env(key: str, **kwargs):
    env_id, base, _ = ENVS[key]
    return gym.make(env_id, **base, **{"reference_preview": True, **kwargs})


# -- which robots the laws drive --------------------------------------------------------------------


@pytest.mark.parametrize("key", sorted(ENVS))
@pytest.mark.parametrize("law", LAWS)
def test_both_laws_drive_every_type(key, law):
    env = _env(key)
    robot = env.unwrapped.task.robot
    assert law in controllers_for(robot) and why_not(law, robot) is None
    controller = make_controller(law, env)
    observation, _ = env.reset(seed=3)
    action, state = controller.predict(observation)
    assert action.shape == env.action_space.shape and np.all(np.isfinite(action)) and state is None


def test_stanley_front_axle_per_table():
    """The steerable wheel on x_m ahead of O_m (Table 2.1's 3s, the (1,2)'s front wheel) or none."""
    assert front_wheel(WheelTable.type_1_1()) == 2
    assert front_wheel(WheelTable.type_1_2()) == 0
    for table in (WheelTable.type_3_0(), WheelTable.type_2_0(), WheelTable.type_2_1()):
        assert front_wheel(table) is None


def _sideways_table() -> WheelTable:
    """Two driven fixed wheels on the x_m axis rolling along y_m: (2,0), but it cannot move along its heading."""
    return WheelTable(
        (
            Wheel("fixed", 0.2, 0.0, 0.05, gamma=math.pi / 2, driven=True, name="front"),
            Wheel("fixed", 0.2, math.pi, 0.05, gamma=-math.pi / 2, driven=True, name="rear"),
        ),
        name="sideways",
    )


@pytest.mark.parametrize(("law", "cls"), [("pure_pursuit", PurePursuit), ("stanley", Stanley)])
def test_a_table_that_cannot_follow_an_arc_is_refused_with_the_reason(law, cls):
    env = gym.make("mobile_envs/Wheeled-v0", wheel_table=_sideways_table(), reference_preview=True)
    robot = env.unwrapped.task.robot
    assert law not in controllers_for(robot) and why_not(law, robot) == NOT_DRIVEN[law]
    with pytest.raises(ValueError, match=rf"the {law.replace('_', ' ')} law follows an arc of O_m .* wheel 0"):
        cls.from_env(env)


# -- known answers on hand-made observations ---------------------------------------------------------


def _fields(controller, path, speed: float = REFERENCE_SPEED, measured_speed: float = REFERENCE_SPEED):
    """The observation entries by name: the previewed path ``path(τ) -> (x, y, ψ)`` in the robot frame, the
    reference's speed, the measured speed, every steering angle 0 and every castor at its table angle (trailing)."""
    layout = controller.layout
    fields = {name: 0.0 for name in layout.names}
    _put_path(fields, layout, path, math)
    fields["reference_speed"] = speed
    fields["speed"] = measured_speed
    geometry = controller.geometry
    for i, name in zip(geometry.castors, geometry.castor_fields, strict=True):
        fields[name] = controller.table.wheels[i].beta
    return fields


def _put_path(fields, layout, path, xp):
    """The current sample (t = 0) and the preview's of ``path(t) -> (x, y, heading)`` into ``fields``: position and
    heading's sine and cosine, in the robot frame (``xp``: math for floats, numpy for arrays)."""
    samples = [(0.0, ("position_error_x", "position_error_y", "heading_error_sin", "heading_error_cos"))]
    samples += [(t, (f"preview_x_{t:g}s", f"preview_y_{t:g}s", f"preview_heading_sin_{t:g}s",
                     f"preview_heading_cos_{t:g}s")) for t in layout.preview_times]  # fmt: skip
    for t, names in samples:
        x, y, heading = path(t)
        fields.update(zip(names, (x, y, xp.sin(heading), xp.cos(heading)), strict=True))


def _law(controller, fields):
    """(twist, steering rates) the law asks for, at the measured angles (``Controller.law``)."""
    params = controller.nominal_params
    nominal = controller.geometry.nominal(params)
    angles = [wheel.beta for wheel in nominal.table.wheels]
    for i in nominal.table.steerable:
        angles[i] = 0.0
    twist, steering, _ = controller.law(scalar, nominal, fields, angles, ())
    return twist, steering


def _icr_angles(table, curvature: float) -> list[float]:
    """Each steerable wheel's angle through the arc's centre (0, 1/κ): tan(β + γ) = (κ ℓ − sin α) / cos α."""
    angles = []
    for i in table.steerable:
        wheel = table.wheels[i]
        phi = math.atan((curvature * wheel.ell - math.sin(wheel.alpha)) / math.cos(wheel.alpha))
        angles.append(math.remainder(phi - wheel.gamma, math.pi))
    return angles


@pytest.mark.parametrize("key", sorted(ENVS))
@pytest.mark.parametrize("law", LAWS)
def test_a_straight_reference_with_zero_error_gives_exactly_the_feed_forward(key, law):
    """On the line ahead at the reference's pace: V = V^d, κ = 0, no steering; every driven wheel rolls at
    φ̇_i = V^d cos(ψ_i + η_i) / (r_i cos η_i) (its rolling constraint for ᵐξ̇ = (V^d, 0, 0)), exactly."""
    env = _env(key)
    controller = make_controller(law, env)
    fields = _fields(controller, lambda t: (REFERENCE_SPEED * t, 0.0, 0.0))
    *actions, _ = controller.act(scalar, controller.nominal_params, fields, ())
    table = controller.table
    expected = []
    for i in table.driven:
        wheel = table.wheels[i]
        beta = 0.0 if i in table.steerable else wheel.beta
        psi = wheel.alpha + beta + wheel.gamma
        expected.append(
            REFERENCE_SPEED * math.cos(psi + wheel.roller_angle) / (wheel.radius * math.cos(wheel.roller_angle))
        )
    expected += [0.0] * len(table.steered)
    assert max(abs(a) for a in expected) > 1.0  # the wheels do roll
    np.testing.assert_allclose(actions, expected, rtol=1e-12, atol=1e-12)


def test_pure_pursuit_lateral_offset_gives_the_arc_through_the_goal():
    """The line y = y_0 to the left, on time: G = (V^d τ_ℓ, y_0), κ = 2 y_0 / (x_g² + y_0²) > 0 (turn left),
    ω = V^d κ; the steerable wheels toward the ICR angles (Table 2.1: atan(L κ); (1,2): ±atan(κ L/2); (2,1): 0),
    reached in one period (k_β = 1/dt) when the rate limit allows."""
    offset = 0.01
    for key in sorted(ENVS):
        controller = make_controller("pure_pursuit", _env(key))
        fields = _fields(controller, lambda t: (REFERENCE_SPEED * t, offset, 0.0))
        twist, steering = _law(controller, fields)
        goal_x = REFERENCE_SPEED * controller.lookahead_time
        curvature = 2.0 * offset / (goal_x**2 + offset**2)
        assert curvature == pytest.approx(0.2219, abs=1e-4)
        np.testing.assert_allclose(twist, (REFERENCE_SPEED, 0.0, REFERENCE_SPEED * curvature), rtol=1e-12, atol=1e-15)
        expected = [angle / DT for angle in _icr_angles(controller.table, curvature)]
        np.testing.assert_allclose(steering, expected, rtol=1e-12, atol=1e-12)
        if controller.table.steerable and front_wheel(controller.table) is not None:
            assert steering[0] > 0.0  # the front wheel turns left, toward the line


def test_stanley_lateral_offset_gives_the_formula():
    """The line y = y_0 to the left, parallel: e = y_0, ψ = 0, δ = atan(k y_0 / (k_s + |V|)) > 0, κ = tan δ / ℓ_F;
    the front wheel is steered to δ itself, the (1,2)'s rear wheel to −δ."""
    offset = 0.01
    for key, (_, _, wheelbase) in sorted(ENVS.items()):
        controller = make_controller("stanley", _env(key))
        fields = _fields(controller, lambda t: (REFERENCE_SPEED * t, offset, 0.0))
        twist, steering = _law(controller, fields)
        delta = math.atan(2.5 * offset / (0.5 + REFERENCE_SPEED))
        curvature = math.tan(delta) / wheelbase
        np.testing.assert_allclose(twist, (REFERENCE_SPEED, 0.0, REFERENCE_SPEED * curvature), rtol=1e-12, atol=1e-15)
        expected = [angle / DT for angle in _icr_angles(controller.table, curvature)]
        np.testing.assert_allclose(steering, expected, rtol=1e-12, atol=1e-12)
        if front_wheel(controller.table) is not None:
            assert steering[0] == pytest.approx(delta / DT, rel=1e-12)
        if len(controller.table.steerable) == 2:
            assert steering[1] == pytest.approx(-delta / DT, rel=1e-12)


def test_stanley_virtual_axle_stops_at_its_steering_stop():
    """A path through F turned 1 rad away (ψ = 1 > π/4): δ = π/4, κ = 1 / ℓ_F on the twist types, at
    V = V^d + k_v s cos e_θ (the path's p_0 = F, so e = (ℓ_F, 0), e_θ = 1 rad, s = ℓ_F cos e_θ)."""
    controller = make_controller("stanley", _env("diff_drive"))
    fields = _fields(controller, lambda t: (VIRTUAL_WHEELBASE + t * math.cos(1.0), t * math.sin(1.0), 1.0))
    twist, _ = _law(controller, fields)
    assert VIRTUAL_STEERING_STOP == pytest.approx(math.pi / 4)
    speed = REFERENCE_SPEED + SPEED_GAIN * VIRTUAL_WHEELBASE * math.cos(1.0) ** 2
    assert twist[0] == pytest.approx(speed, rel=1e-12)
    assert twist[2] == pytest.approx(speed / VIRTUAL_WHEELBASE, rel=1e-12)


def test_pure_pursuit_turns_toward_a_goal_behind():
    """Goal behind (x_g < 0): κ = sgn(y_g) max(2/ℓ, −x_g / (ℓ r_t)), r_t = 0.15 m; continuous at x_g = 0 (|y_g| = ℓ:
    κ = ±2/ℓ from both sides); 1/r_t toward the left for a goal right behind (y_g = 0)."""
    controller = make_controller("pure_pursuit", _env("diff_drive"))
    t = controller.lookahead_time

    def curvature(x: float, y: float) -> float:
        fields = {name: 0.0 for name in controller.layout.names}
        fields.update({f"preview_x_{t:g}s": x, f"preview_y_{t:g}s": y})
        return controller.curvature(scalar, fields)

    assert curvature(-0.3, 0.0) == pytest.approx(1 / 0.15, rel=1e-12)  # right behind: left at 1/r_t
    assert curvature(-0.3, -1e-9) == pytest.approx(-1 / 0.15, rel=1e-9)
    assert curvature(-0.03, 0.4) == pytest.approx(2 / math.hypot(0.03, 0.4), rel=1e-12)  # the chord's arc is tighter
    for y in (0.4, -0.25):
        assert curvature(-1e-12, y) == pytest.approx(curvature(1e-12, y), rel=1e-9)  # continuous abeam
        assert curvature(0.0, y) == pytest.approx(2 / y, rel=1e-12)


@pytest.mark.parametrize("key", ["omni", "diff_drive", "steer_castor", "tricycle", "double_steer"])
@pytest.mark.parametrize("law", LAWS)
def test_a_start_facing_away_turns_round_and_converges(key, law):
    """Line y = 0, the robot 0.3 m behind its start facing backwards (e_θ = π): with V = V^d + k_v e_x it would back
    along the path with the reference ahead of it (e_x = −2 V^d / k_v, V = −V^d: a stable wrong-way motion). Here
    s = e_x cos e_θ > 0 and cos e_θ < 0 give V = V^d forward, the law turns round, and after 15 s the robot is on the
    line at the reference's pace (errors below 1e-6 m and rad); it never runs backwards (the (2,1)'s first step:
    its castors, as in ``test_never_drives_backwards``)."""
    env = _env(key, trajectory="line", episode_seconds=15.0)
    controller = make_controller(law, env)
    names = env.unwrapped.observation_names
    observation, _ = env.reset(seed=0, options={"pose": (-0.3, 0.0, math.pi)})
    speeds, state = [], None
    for _ in range(1500):
        action, state = controller.predict(observation, state)
        observation, _, terminated, _, info = env.step(action)
        assert not terminated
        speeds.append(observation[names.index("speed")])
    first = 1 if key == "steer_castor" else 0
    assert min(speeds[first:]) > 0.0
    assert np.hypot(*info["position_error"]) < 1e-6 and abs(info["heading_error"]) < 1e-6


# -- the generic law on the (2,0) and (1,1) robots is the hand-written one -----------------------------------


KNOWN_ANSWER_ENVS = {  # env, keywords, (r, L) of the nominal model [m]
    "diff_drive": ("mobile_envs/DiffDrive-v0", {}, lambda p: (p.wheel_radius, p.half_track)),
    "tricycle": ("mobile_envs/Tricycle-v0", {}, lambda p: (p.wheel_radius, p.wheelbase)),
    "wheeled_2_0": ("mobile_envs/Wheeled-v0", {"wheel_table": WheelTable.type_2_0()},
                    lambda p: (0.05 * p.scale, 0.2 * p.scale)),
    "wheeled_1_1": ("mobile_envs/Wheeled-v0", {}, lambda p: (0.1 * p.scale, 0.4 * p.scale)),
}  # fmt: skip


def _random_arcs(controller, rows: int, seed: int = 0) -> dict[str, np.ndarray]:
    """Observations of previewed arcs: start (±0.5 m, ±0.5 m), heading anywhere, curvature ±2 1/m, speed 0.1–1.5
    m/s; measured speed ±1.5 m/s and steering angles within ±1.3 rad."""
    rng = np.random.default_rng(seed)
    layout = controller.layout
    x0, y0 = rng.uniform(-0.5, 0.5, rows), rng.uniform(-0.5, 0.5, rows)
    psi0, curvature = rng.uniform(-math.pi, math.pi, rows), rng.uniform(-2.0, 2.0, rows)
    speed = rng.uniform(0.1, 1.5, rows)
    fields = {name: rng.uniform(-1.5, 1.5, rows) for name in layout.names}

    def arc(t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        s = speed * t
        turn = curvature * s
        chord_x = np.where(np.abs(turn) > 1e-12, np.sin(turn) / np.where(turn == 0, 1, curvature), s)
        chord_y = np.where(np.abs(turn) > 1e-12, (1 - np.cos(turn)) / np.where(turn == 0, 1, curvature), 0.0)
        c, si = np.cos(psi0), np.sin(psi0)
        return x0 + c * chord_x - si * chord_y, y0 + si * chord_x + c * chord_y, psi0 + turn

    _put_path(fields, layout, arc, np)
    fields["reference_speed"] = speed
    for name in layout.names:
        if "angle" in name:
            fields[name] = rng.uniform(-1.3, 1.3, rows)
    return fields


def _timing_speed(f) -> np.ndarray:
    """V = max(0, V^d + k_v s max(0, cos e_θ)), s = e_x cos e_θ + e_y sin e_θ (agents.preview.timing_speed)."""
    cos, sin = f["heading_error_cos"], f["heading_error_sin"]
    along = f["position_error_x"] * cos + f["position_error_y"] * sin
    return np.maximum(f["reference_speed"] + SPEED_GAIN * along * np.maximum(cos, 0.0), 0.0)


def _hand_written(law: str, controller, f: dict[str, np.ndarray], radius: float, length: float) -> np.ndarray:
    """The (2,0) and (1,1) forms, written out: V of ``_timing_speed``.

    Pure pursuit: κ = 2 y_g / max(ℓ², ℓ_min²) ahead, sgn(y_g) max(2/ℓ, −x_g / (ℓ r_t)) behind; (2,0)
    φ̇1,2 = (V ± L V κ)/r, (1,1) β_des = atan(L κ). Stanley (1,1): β_des = ψ + atan(k e / (k_s + |V|)) (e, ψ of
    the front wheel from ``path_errors``, checked on its own in test_geometric_trackers.py); (2,0):
    δ = clip(ψ + atan(k e / (k_s + |V|)), ±π/4) at F = (ℓ_F, 0), ω = V tan δ / ℓ_F. (1,1):
    β̇ = clip(k_β (clip(β_des, ±β_max) − β), ±β̇_max), φ̇3 = V / (r cos β̄), β̄ = β + ½ dt β̇_delivered.
    """
    params = controller.nominal_params
    speed = _timing_speed(f)
    bicycle = "steering_angle" in f
    if law == "pure_pursuit":
        t = controller.lookahead_time
        x, y = f[f"preview_x_{t:g}s"], f[f"preview_y_{t:g}s"]
        chord = np.maximum(x * x + y * y, controller.min_chord**2)
        behind = np.where(y >= 0, 1.0, -1.0) * np.maximum(2 / np.sqrt(chord), -x / (np.sqrt(chord) * 0.15))
        curvature = np.where(x >= 0, 2 * y / chord, behind)
        desired = np.arctan(length * curvature) if bicycle else None
    else:
        wheelbase = length if bicycle else VIRTUAL_WHEELBASE
        cross_track, heading = controller.path_errors(np, f, wheelbase)
        delta = heading + np.arctan(2.5 * cross_track / (0.5 + np.abs(f["speed"])))
        if bicycle:
            desired = delta
        else:
            curvature = np.tan(np.clip(delta, -np.pi / 4, np.pi / 4)) / wheelbase
    if not bicycle:
        yaw_rate = speed * curvature
        actions = np.stack([(speed + length * yaw_rate) / radius, (speed - length * yaw_rate) / radius], axis=-1)
    else:
        stop, rate_limit = params.max_steering_angle, params.max_steering_rate
        beta = np.clip(f["steering_angle"], -stop, stop)
        rate = np.clip((np.clip(desired, -stop, stop) - beta) / DT, -rate_limit, rate_limit)
        delivered = np.clip(rate, (-stop - beta) / DT, (stop - beta) / DT)
        actions = np.stack([speed / (radius * np.cos(beta + 0.5 * DT * delivered)), rate], axis=-1)
    return np.clip(actions, controller.action_low, controller.action_high)


@pytest.mark.parametrize("key", sorted(KNOWN_ANSWER_ENVS))
@pytest.mark.parametrize("law", LAWS)
@pytest.mark.parametrize("model_error", [0.0, 0.1])
def test_generic_laws_on_the_two_zero_and_one_one_tables_are_the_hand_written_forms(key, law, model_error):
    """Random previewed arcs -> the forms above to 1e-9 rad/s (the nominal model with ε)."""
    env_id, kwargs, sizes = KNOWN_ANSWER_ENVS[key]
    controller = make_controller(law, gym.make(env_id, model_error=model_error, reference_preview=True, **kwargs))
    radius, length = sizes(controller.nominal_params)
    fields = _random_arcs(controller, 400)
    *actions, _ = controller.act(np, controller.nominal_params, fields, ())
    expected = _hand_written(law, controller, fields, radius, length)
    assert np.ptp(expected, axis=0).min() > 1.0  # the data exercise both actuators
    if law == "pure_pursuit":  # both branches of κ
        t = controller.lookahead_time
        assert 50 < np.sum(fields[f"preview_x_{t:g}s"] < 0) < 350
    assert 10 < np.sum(_timing_speed(fields) == 0.0) < 350  # and of V
    np.testing.assert_allclose(np.stack(actions, axis=-1), expected, rtol=1e-12, atol=1e-9)


# -- closed loop on the seed circle, every type ------------------------------------------------------------

FINE_PREVIEW = tuple(round(0.01 * k, 2) for k in range(1, 61))  # Δτ = 0.01 s to 0.6 s


@functools.cache
def _circle(key: str, law: str, model_error: float = 0.0, preview: tuple | bool = True, seconds: float = 30.0):
    """One seed-circle episode; per step: |O_m| (the circle's centre is the origin), e_x, e_θ, the measured
    speed ᵐẋ and the commanded V (``_timing_speed`` of the observation the law read)."""
    env = _env(key, model_error=model_error, reference_preview=preview, episode_seconds=seconds)
    controller = make_controller(law, env)
    names = env.unwrapped.observation_names
    observation, _ = env.reset(seed=0)
    log: dict[str, list] = {"radius": [], "along": [], "heading": [], "speed": [], "commanded": []}
    state = None
    for _ in range(round(seconds / DT)):
        log["commanded"].append(_timing_speed({name: observation[k] for k, name in enumerate(names)}))
        action, state = controller.predict(observation, state)
        observation, _, terminated, _, info = env.step(action)
        assert not terminated
        log["radius"].append(np.hypot(*info["pose"][:2]))
        log["along"].append(observation[0])
        log["heading"].append(info["heading_error"])
        log["speed"].append(observation[names.index("speed")])
    return {name: np.asarray(values) for name, values in log.items()}


LAST = slice(-500, None)  # the last 5 s


@pytest.mark.parametrize("key", sorted(ENVS))
def test_pure_pursuit_on_the_circle_every_type_has_no_steady_error(key):
    """The arc through O_m and the goal on the reference is the circle itself: a robot on it at its pace is a fixed
    point on every type, ρ = R, e_x = 0, e_θ = 0 (up to the float32 observation, 1.2e-7 m of the 2 m circle)."""
    run = _circle(key, "pure_pursuit")
    assert np.max(np.abs(run["radius"][LAST] - RADIUS)) < 1e-6
    assert np.max(np.abs(run["along"][LAST])) < 1e-6
    assert np.max(np.abs(run["heading"][LAST])) < 1e-6


@pytest.mark.parametrize("key", sorted(ENVS))
@pytest.mark.parametrize("law", LAWS)
def test_never_drives_backwards(key, law):
    """From the seed start (at rest on h^d, facing π/2 away from it) the law never asks for V < 0 and the robot
    never runs backwards; the heading error leaves π/2 within the first second and never returns.

    One exception, measured and kept: the (2,1) robot's first step, where its castors, at rest across the sharp
    first turn, swing at their drive's bound and the plant's least-squares twist of the saturated rates runs
    back at 6.5 cm/s for 10 ms while the law asks for V = 1 m/s."""
    run = _circle(key, law)
    assert np.min(run["commanded"]) > 0.0
    first = 1 if key == "steer_castor" else 0
    assert run["speed"][first:].min() > 0.0
    if first:
        assert run["speed"][0] > -0.1
    assert np.max(np.abs(run["heading"][100:])) < 1.0


@pytest.mark.parametrize("key", ["omni", "steer_castor", "double_steer", "wheeled_2_0", "wheeled_1_1"])
def test_pure_pursuit_model_error_offset_on_the_table_robots_is_the_closed_form(key):
    """ε = +10 % scales every nominal length of a table robot: the twist types execute ω = ω_c at V_c / (1 + ε),
    the steered ones tan β = (1 + ε) ℓ κ on the true arm ℓ; both make the curvature (1 + ε) κ at the speed
    V_c / (1 + ε), as on the (2,0) robot, so ρ is the (2,0)'s closed form (2.76 mm inside at τ_ℓ = 0.3 s)."""
    rho, lag = pursuit_fixed_point(0.1, 0.3)  # the (2,0) robot's, test_geometric_trackers
    assert RADIUS - rho == pytest.approx(0.00276, abs=1e-5)
    run = _circle(key, "pure_pursuit", model_error=0.1)
    np.testing.assert_allclose(run["radius"][LAST], rho, atol=1e-5)
    np.testing.assert_allclose(run["along"][LAST], RADIUS * np.sin(lag), atol=1e-5)  # e_x = R sin δ


# One robot per kind of front axle by default (virtual, the (1,2)'s front wheel, Table 2.1's); the others are slow
# (a 60-sample preview costs 2-3 s per episode).
DEFAULT_KEYS = ("diff_drive", "double_steer", "tricycle")
STANLEY_CIRCLE_KEYS = [
    key if key in DEFAULT_KEYS else pytest.param(key, marks=pytest.mark.slow) for key in sorted(ENVS)
]


@pytest.mark.parametrize("key", STANLEY_CIRCLE_KEYS)
def test_stanley_on_the_circle_every_type_puts_its_front_axle_on_the_reference(key):
    """F = O_m + ℓ_F e_θ runs on the circle, so O_m runs on ρ = √(R² − ℓ_F²): 5.6 mm inside (virtual axle, 0.15 m),
    10 mm ((1,2), 0.2 m), 40 mm ((1,1), 0.4 m). With the preview at Δτ = 0.01 s the foot of F is blended between
    the tangent lines of two samples, at most (V^d Δτ / 2)² / (2R) = 6.25e-6 m off the circle. O_m circles at ω^d
    with the lag angle e_θ behind h^d (both headings tangents): e_x = R sin e_θ, s = ρ sin e_θ, so
    V = ρ ω^d = V^d + k_v ρ sin e_θ cos e_θ."""
    wheelbase = ENVS[key][2]
    run = _circle(key, "stanley", preview=FINE_PREVIEW)
    rho = math.sqrt(RADIUS**2 - wheelbase**2)
    interpolation = (REFERENCE_SPEED * 0.01 / 2) ** 2 / (2 * RADIUS)
    radius = run["radius"][LAST]
    assert np.max(np.abs(radius - rho)) < interpolation + 2e-7  # + the float32 observation's rounding
    heading = run["heading"][LAST]
    assert np.max(np.abs(heading)) > 5e-4  # a real lag, which the checks below resolve to 1e-4
    expected = (radius - RADIUS) * ANGULAR_SPEED / (SPEED_GAIN * radius)
    # The law reads float32 entries of order 1 (V^d, cos e_θ): V to 6e-8 m/s, so ρ sin e_θ cos e_θ to 6e-8 / k_v m
    # (1.5e-8 in sin e_θ cos e_θ; measured 1.6e-8).
    np.testing.assert_allclose(np.sin(heading) * np.cos(heading), expected, rtol=0, atol=5e-8)
    np.testing.assert_allclose(run["along"][LAST], RADIUS * np.sin(heading), atol=1e-7)


@pytest.mark.parametrize("key", sorted(ENVS))
@pytest.mark.parametrize("law", LAWS)
def test_batch_and_float_paths_agree_and_stay_finite_and_bounded(key, law):
    """predict on a batch (numpy) and on one row (Python floats) give the same actions (float32), within the
    action bounds and finite even for observations 1e12 outside any physical value (saturated by ``act``)."""
    env = _env(key)
    controller = make_controller(law, env)
    fields = _random_arcs(controller, 32, seed=5)
    batch = np.stack([fields[name] for name in controller.layout.names], axis=-1)
    batch[:4] *= 1e12
    actions, state = controller.predict(batch)
    assert state is None and actions.shape == (32, env.action_space.shape[0])
    assert np.all(np.isfinite(actions))
    assert np.all(actions <= env.action_space.high) and np.all(actions >= env.action_space.low)
    for row in (4, 11, 27):
        np.testing.assert_allclose(controller.predict(batch[row])[0], actions[row], rtol=1e-6, atol=1e-5)
