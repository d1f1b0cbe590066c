"""``mobile-envs reproduce``: the report's quantitative claims, claim by claim, measured here.

Every claim is measured on the seed scenario (docs/math.md: R = 2 m, ω^d = 0.5 rad/s, dt = 0.01 s,
start O_m = (2, 0), θ0 = π, d = 0.15 m, the report's gains) by the shared evaluation code
(``mobile_envs.rollout``, ``mobile_envs.metrics``) and compared with the report's number. The
verdict is computed from the measurement with the tolerance stated in the claim's check; the
"why" line explains a claim that does not hold, or one that depends on the report's Simulink
solver rather than on the law.

Definitions used by the checks: "settles" = the error stays below 0.01 m (0.01 rad for a
heading) to the end of the episode; "oscillation" = half the peak-to-peak of each world-frame
error component over the last full period 2π/ω^d of a 40 s episode, the larger of x and y;
"P'" = the static law's controlled point (its errors are those the report plots for the static
law); "y overshoot" = ``mobile_envs.metrics.y_overshoot``.
"""

from __future__ import annotations

import argparse
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from baselines.cli import add_robots_argument, check_output_file
from baselines.markdown import markdown_table
from mobile_envs import ROBOT_ENV_IDS

# The report has a section per Campion type (δ_m, δ_s): a robot's claims are its type's (mobile_envs.registry).
TWO_ZERO, ONE_ONE = (2, 0), (1, 1)
STATIC_KP = {TWO_ZERO: 10.0, ONE_ONE: 5.0}  # the report's static gains K_p [1/s]
DYNAMIC_GAINS = {TWO_ZERO: (20.0, 10.0), ONE_ONE: (25.0, 10.0)}  # the report's (K_p [1/s²], K_d [1/s])
RADIUS, ANGULAR_SPEED, OFFSET = 2.0, 0.5, 0.15  # [m], [rad/s], [m]
PERIOD = 2 * math.pi / ANGULAR_SPEED  # [s]
TOLERANCE = 0.01  # [m] and [rad]
STEADY_WINDOW = 5.0  # [s] the end of an episode taken as its steady state
NEGLIGIBLE = 1e-6  # [m] an error below this is "negligible"
NEAR = 0.25  # a magnitude the report read off a plot "holds" within ±25 %
SPEED = RADIUS * ANGULAR_SPEED  # [m/s] V^d of the seed circle
STOP_TIME = 10.0  # [s] when seed-stop stops
LAG_TIME_CONSTANTS = (0.02, 0.05, 0.1, 0.2)  # [s] motor lags τ of the abrupt-stop rows (τ = 0 is the kinematic row)


def report_section(robot: str) -> tuple[int, int]:
    """The report's section of ``robot``: its Campion type (δ_m, δ_s), from the registry; a ValueError for a
    robot whose type the report does not treat."""
    from mobile_envs import registry

    robot_type = registry.spec(robot).robot_type
    if robot_type not in (TWO_ZERO, ONE_ONE):
        raise ValueError(f"the report treats the (2,0) and (1,1) types, not the {robot} robot's {robot_type}")
    return robot_type


def type_title(robot: str) -> str:
    """``"(2,0)"`` or ``"(1,1)"``: the robot's type, as the table's robot column shows it."""
    mobility, steerability = report_section(robot)
    return f"({mobility},{steerability})"


def near(measured: float, reported: float) -> bool:
    """``measured`` within ±NEAR of the report's ``reported`` magnitude."""
    return abs(measured - reported) <= NEAR * abs(reported)


@dataclass
class Claim:
    """One row of the reproduction table."""

    robot: str
    law: str
    claim: str
    report: str
    measured: str
    holds: bool
    why: str = ""  # shown where the claim does not hold
    note: str = ""  # shown always: where the result depends on the solver, not on the law

    def verdict(self) -> str:
        return "holds" if self.holds else "does not hold"

    def explanation(self) -> str:
        return "; ".join(text for text in (self.note, "" if self.holds else self.why) if text)


def configure(parser: argparse.ArgumentParser) -> None:
    """The arguments of ``mobile-envs reproduce``."""
    parser.add_argument("--out", default=None, help="write the markdown table to this file (default: print only)")
    add_robots_argument(parser, "whose claims to check")


def run(args: argparse.Namespace) -> int:
    """Measure every claim, print the table (and write it with ``--out``) and the count that hold."""
    out = check_output_file(args.out, "--out") if args.out else None  # before minutes of measuring
    start = time.perf_counter()
    claims = reproduce(args.robots)
    table = render(claims)
    print(table)
    if out is not None:
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(table + "\n")
    held = sum(c.holds for c in claims)
    print(f"{held} of {len(claims)} claims hold; measured in {time.perf_counter() - start:.1f} s")
    return 0


# -- running one case -------------------------------------------------------------------------
def episode(
    robot: str,
    law: str,
    seconds: float = 20.0,
    gains: dict[str, Any] | None = None,
    nominal_params: Any = None,
    **env_kwargs: Any,
) -> Any:
    """One recorded episode of ``law`` ("static", "dynamic" (kick start), "hybrid", "lyapunov")."""
    import gymnasium as gym

    import mobile_envs  # noqa: F401
    from agents import CONTROLLERS, make_controller
    from mobile_envs.rollout import rollout

    env = gym.make(ROBOT_ENV_IDS[robot], episode_seconds=seconds, **env_kwargs)
    if nominal_params is None:
        policy = make_controller(law, env, **(gains or {}))
    else:  # a controller whose model the env cannot express (e.g. an IKM radius 15× too large)
        factory = CONTROLLERS[law]
        template = factory(env, **(gains or {}))
        policy = type(template)(robot, nominal_params, env.unwrapped.task.dt, **_constructor_gains(law, gains))
    return rollout(env, policy, episodes=1, seed=0)[0]


def _constructor_gains(law: str, gains: dict[str, Any] | None) -> dict[str, Any]:
    extra = {"dynamic": {"start": "kick"}, "hybrid": {"start": "hybrid"}}.get(law, {})
    return {**extra, **(gains or {})}


def point_error(ep: Any) -> np.ndarray:
    """World-frame h^d − P' of the static law's controlled point."""
    return ep.controlled_point_error


def settling(ep: Any, error: np.ndarray, tolerance: float = TOLERANCE) -> float:
    from mobile_envs.metrics import settling_time

    return settling_time(ep.time, error, tolerance)


def oscillation(ep: Any, error: np.ndarray) -> float:
    from mobile_envs.metrics import oscillation_amplitude

    return oscillation_amplitude(ep.time, error, PERIOD)


def steady_heading(ep: Any) -> float:
    from mobile_envs.metrics import steady_heading_error

    return steady_heading_error(ep.time, ep.heading_error, PERIOD)


def peak_y(ep: Any) -> float:
    """The report's "the error in y overshoots to …": the peak |world-frame y error| of O_m [m]."""
    return float(np.max(np.abs(ep.position_error[:, 1])))


def stable(ep: Any, error: np.ndarray) -> bool:
    """Tracking held: not terminated, finite, and the error below 1e-3 m at the end."""
    return (not ep.terminated) and bool(np.all(np.isfinite(error))) and float(np.linalg.norm(error[-1])) < 1e-3


def _s(value: float, unit: str, digits: int = 3) -> str:
    return "never" if not math.isfinite(value) else f"{value:.{digits}g} {unit}"


# -- the claims -------------------------------------------------------------------------------
def static_claims(robot: str) -> list[Claim]:
    kind = report_section(robot)  # the report's section: (2,0) or (1,1)
    title = type_title(robot)
    kp = STATIC_KP[kind]
    claims: list[Claim] = []
    nominal = episode(robot, "static")
    error = point_error(nominal)
    settle = settling(nominal, error)
    x0 = error[0, 0]
    x_overshoot = float(max(0.0, np.max(-np.sign(x0) * error[:, 0])))
    claims.append(
        Claim(
            title,
            "static",
            f"K_p = {kp:g}: P' converges fast without overshoot" + (" (x within 1 s)" if kind == TWO_ZERO else ""),
            "settles within 1 s, no overshoot" if kind == TWO_ZERO else "converges in a very short time",
            f"P' settles in {_s(settle, 's')}; x overshoot {x_overshoot:.1e} m",
            settle <= 1.0 and x_overshoot < 1e-3,
            "the sampled law converges as (1 − K_p dt)^k",
        )
    )
    steady = nominal.time >= nominal.time[-1] - STEADY_WINDOW
    lateral = float(np.max(np.abs(error[steady, 1])))
    if kind == TWO_ZERO:
        claims.append(
            Claim(
                title,
                "static",
                "P' y error negligible",
                "of the order of 1e-11 m",
                f"steady (last {STEADY_WINDOW:g} s) max of the absolute y error of P': {lateral:.1e} m "
                f"(negligible: below {NEGLIGIBLE:g} m)",
                lateral < NEGLIGIBLE,
                "the report's continuous solver; sampled at dt = 0.01 s the reference moves during each period, "
                "which leaves an O(dt²) error",
            )
        )
    heading = steady_heading(nominal)
    if kind == TWO_ZERO:
        expected, report = math.asin(OFFSET / RADIUS), "constant ≈ 0.8 rad"
        formula = "asin(d/R)"
    else:
        from mobile_envs.params import TricycleParams

        wheelbase = TricycleParams().wheelbase
        rear = math.sqrt(RADIUS**2 - wheelbase**2 - OFFSET**2)
        expected = math.atan(wheelbase / rear) + math.atan(OFFSET / math.hypot(rear, wheelbase))
        report, formula = "constant ≈ 0.14 rad", "atan(L/R_O) + atan(d/R_F)"
    report_value = 0.8 if kind == TWO_ZERO else 0.14
    claims.append(
        Claim(
            title,
            "static",
            "heading error tends to a non-zero constant",
            report,
            f"{heading:.4f} rad; {formula} = {expected:.4f} rad",
            abs(heading - report_value) < 0.1 * report_value,
            "docs/math.md: the steady heading error is asin(d/R) = 0.075 rad for d = 0.15 m, R = 2 m; the report's own "
            "±10 % value, 0.08 rad, suggests 0.8 is a misprint of 0.08"
            if kind == TWO_ZERO
            else "on the circle P', the front wheel and O_m turn about the centre "
            "(R_O = √(R² − L² − d²), R_F = √(R_O² + L²));"
            " with the suggested wheelbase L = 0.4 m (docs/math.md) this is 0.277 rad; 0.14 rad needs L ≈ 0.13 m "
            "(the report gives no L)",
        )
    )
    amplitudes, headings = [], []
    for error_sign in (0.1, -0.1):
        ep = episode(robot, "static", seconds=40.0, model_error=error_sign)
        amplitudes.append(oscillation(ep, point_error(ep)))
        headings.append(steady_heading(ep))
    report_amplitude = 0.01 if kind == TWO_ZERO else 0.02
    predicted = static_residual(robot, 0.1, kp)
    along = "ḣ^d·e_θ = ω^d √(R² − d²)" if kind == TWO_ZERO else "ḣ^d·n ≈ R ω^d"
    claims.append(
        Claim(
            title,
            "static",
            "±10 % model error: P' oscillates about the reference",
            f"±{report_amplitude:g} m",
            f"+10 %: {amplitudes[0]:.4f} m, −10 %: {amplitudes[1]:.4f} m; predicted ε ({along}) / K_p = "
            f"{predicted:.4f} m for either sign",
            all(near(a, report_amplitude) for a in amplitudes),
            f"the residual is ε ({along}) / K_p: the law must command (1+ε) times the speed the robot needs, so "
            "K_p e = ε ḣ^d along the driven direction; it scales with 1/K_p",
        )
    )
    if kind == TWO_ZERO:
        ok = all(abs(h - 0.08) < 0.15 * 0.08 for h in headings)
        claims.append(
            Claim(
                title,
                "static",
                "±10 % model error: heading error constant",
                "0.08 rad",
                f"+10 %: {headings[0]:.4f} rad, −10 %: {headings[1]:.4f} rad (nominal {heading:.4f})",
                ok,
            )
        )
    else:
        ok = all(abs(h - heading) < 0.1 * heading for h in headings)
        claims.append(
            Claim(
                title,
                "static",
                "±10 % model error: heading error without noticeable difference from nominal",
                "0.14 rad, as nominal",
                f"+10 %: {headings[0]:.4f} rad, −10 %: {headings[1]:.4f} rad (nominal {heading:.4f}; within 10 %)",
                ok,
            )
        )
    claims += stop_claims(robot, kp)
    claims += lagged_stop_claims(robot, kp)
    claims += moving_law_stop_claims(robot)
    if kind == TWO_ZERO:
        claims += solver_claims()
    return claims


def stop_claims(robot: str, kp: float) -> list[Claim]:
    """The abrupt stop at a final point (seed-stop: the circle stopped at t = 10 s)."""
    title = type_title(robot)
    rows = []
    for gain in (kp, kp / 2):
        ep = episode(robot, "static", gains={"kp": gain}, trajectory="seed-stop")
        final = ep.reference_pose[-1, :2]
        after = ep.time >= 10.0
        point = ep.reference_pose[:, :2] - point_error(ep)
        beyond = float(np.max(np.linalg.norm(point[after] - final, axis=1)))
        rows.append(
            (gain, beyond, float(np.linalg.norm(point_error(ep)[-1])), float(np.linalg.norm(ep.position_error[-1])))
        )
    (k1, beyond1, p1, o1), (k2, beyond2, _, _) = rows
    return [
        Claim(
            title,
            "static",
            "abrupt stop: the robot overshoots the final point, more for smaller K_p, and does not return",
            "overshoot, larger for smaller K_p; cannot return",
            f"K_p = {k1:g}: P' at most {beyond1:.1e} m from the point, final P' {p1:.1e} m, O_m {o1:.3f} m; "
            f"K_p = {k2:g}: {beyond2:.1e} m",
            beyond1 > 0.01 and beyond2 > beyond1,
            "with ḣ^d = 0 from the stop on, ė = −K_p e: P' stops on the final point (O_m stays d behind it, which is "
            "the only error left); the report's overshoot needs a lag that the kinematic law does not have (the "
            "motor-lag rows below)",
        )
    ]


def stop_overshoot(ep: Any, stop_time: float = STOP_TIME) -> tuple[float, float, float]:
    """The static law's P' at an abrupt stop [m]: (how far it passes the final point along the
    reference's direction of travel at the stop, its distance short of the point when the
    reference stops, its distance from the point at the end of the episode)."""
    final = ep.reference_pose[-1, :2]
    at_stop = int(np.argmax(ep.time >= stop_time))
    travel = ep.reference_pose[at_stop - 1, :2] - ep.reference_pose[at_stop - 2, :2]
    point = ep.reference_pose[:, :2] - point_error(ep)
    past = float(max(0.0, np.max((point[at_stop:] - final) @ (travel / np.linalg.norm(travel)))))
    return past, float(np.linalg.norm(point[at_stop] - final)), float(np.linalg.norm(point[-1] - final))


def lagged_stop_claims(robot: str, kp: float) -> list[Claim]:
    """The abrupt stop with a first-order motor lag τ (``motor_time_constant``): does the report's
    overshoot appear, from which τ on, and does the robot return?"""
    title = type_title(robot)
    claims, finals, overshooting = [], [], []
    for tau in LAG_TIME_CONSTANTS:
        measured = {}
        for gain in (kp, kp / 2):
            ep = episode(robot, "static", gains={"kp": gain}, trajectory="seed-stop", motor_time_constant=tau)
            measured[gain] = stop_overshoot(ep)
            finals.append(measured[gain][2])
        (past1, short1, _), (past2, _, _) = measured[kp], measured[kp / 2]
        holds = past1 > TOLERANCE and past2 > past1
        if holds:
            overshooting.append(f"{tau:g}")
        why = (
            f"with K_p = {kp:g} P' is still {short1:.2f} m short of the point when the reference stops (the lag has "
            "cost it the tracking), so it arrives without passing it"
            if short1 > TOLERANCE
            else f"the overshoot is below the {TOLERANCE:g} m tolerance or not larger for the smaller gain"
        )
        claims.append(
            Claim(
                title,
                "static",
                f"abrupt stop with a motor lag τ = {tau:g} s: P' overshoots the final point, more for smaller K_p",
                "overshoot, larger for smaller K_p",
                f"P' passes the point by {past1:.4f} m (K_p = {kp:g}), {past2:.4f} m (K_p = {kp / 2:g}); "
                f"V^d τ = {SPEED * tau:.3f} m",
                holds,
                why,
                note="the motors keep turning for about τ after the command drops: P' coasts up to V^d τ past the "
                "point, less what the feedback recovers, and a smaller K_p recovers less",
            )
        )
    worst = max(finals)
    onset = f"at τ = {', '.join(overshooting)} s" if overshooting else "at no τ measured"
    claims.append(
        Claim(
            title,
            "static",
            "abrupt stop with a motor lag: the robot cannot return to the final point",
            "cannot return",
            f"overshoot above {TOLERANCE:g} m, larger for smaller K_p, {onset} (none at τ = 0); P' ends at most "
            f"{worst:.1e} m from the point at 20 s (τ ≤ {max(LAG_TIME_CONSTANTS):g} s, K_p = {kp:g} and {kp / 2:g})",
            worst > TOLERANCE,
            "P' returns: once the motors have followed the command, ė = −K_p e again, and the static law can drive "
            "backwards",
        )
    )
    return claims


def moving_law_stop_claims(robot: str) -> list[Claim]:
    """The abrupt stop for the dynamic and Lyapunov laws (the report describes only the static law's)."""
    title = type_title(robot)
    measured = {}
    for law in ("dynamic", "hybrid", "lyapunov"):
        ep = episode(robot, law, trajectory="seed-stop")
        after = ep.time >= 10.0
        distance = np.linalg.norm(ep.position_error, axis=1)
        measured[law] = (float(np.max(distance[after])), float(distance[-1]))
    text = "; ".join(
        f"{law}: at most {peak:.3f} m from the point after the stop, {final:.1e} m at 20 s"
        for law, (peak, final) in measured.items()
    )
    dynamic_ok = measured["dynamic"][1] < 1e-3 and measured["hybrid"][1] < 1e-3
    return [
        Claim(
            title,
            "dynamic / lyapunov",
            "abrupt stop: dynamic decoupling brings O_m onto the final point; Lyapunov, with V^d = ω^d = 0, no longer "
            "corrects the lateral error (docs/math.md: e_y needs a moving reference)",
            "not in the report",
            text,
            dynamic_ok and measured["lyapunov"][1] > 1e-4,
            "see the measured distances",
        )
    ]


def solver_claims() -> list[Claim]:
    """K_p, ω^d and d limits of the sampled static law ((2,0)): K_p dt < 2 (docs/math.md)."""
    robot, title, claims = "diff_drive", "(2,0)", []
    results = {}
    for kp, dt in (
        (100.0, 0.01),
        (190.0, 0.01),
        (210.0, 0.01),
        (250.0, 0.01),
        (300.0, 0.01),
        (250.0, 0.001),
        (300.0, 0.001),
    ):
        ep = episode(robot, "static", seconds=10.0 if dt == 0.01 else 3.0, gains={"kp": kp}, dt=dt)
        results[(kp, dt)] = stable(ep, point_error(ep))

    def works(kp: float, dt: float) -> str:
        return "works" if results[(kp, dt)] else "fails"

    claims.append(
        Claim(
            title,
            "static",
            "K_p from 5 to 100 works; up to 250 works; 300 fails within seconds",
            "250 works, 300 fails",
            f"dt = 0.01 s: K_p = 100 {works(100.0, 0.01)}, 190 {works(190.0, 0.01)}, 210 {works(210.0, 0.01)}, "
            f"250 {works(250.0, 0.01)}; dt = 0.001 s: 250 {works(250.0, 0.001)}, 300 {works(300.0, 0.001)}",
            results[(250.0, 0.01)] and not results[(300.0, 0.01)],
            note="solver, not law: sampled with a zero-order hold the error obeys e_{k+1} = (1 − K_p dt) e_k, "
            "stable for K_p dt < 2 (K_p < 200 at dt = 0.01 s); with a finer step both 250 and 300 work",
        )
    )
    speeds = {}
    for angular_speed in (10.0, 14.0, 16.0, 19.0, 20.0):
        from mobile_envs.references import SEED_START_POSE, Circle

        reference = Circle(radius=RADIUS, angular_speed=angular_speed, start_pose=SEED_START_POSE)
        ep = episode(robot, "static", seconds=5.0, trajectory=reference, max_wheel_speed=1e5)
        speeds[angular_speed] = stable(ep, point_error(ep))
    claims.append(
        Claim(
            title,
            "static",
            "ω^d > 19 rad/s makes the robot unable to follow",
            "19 works, 20 fails",
            ", ".join(f"{w:g} {'works' if ok else 'fails'}" for w, ok in speeds.items())
            + " (rad/s; wheel limits lifted as in the report)",
            speeds[19.0] and not speeds[20.0],
            note="solver, not law: the heading follows P' like a trailer, θ̇ = V^d sin(ψ − θ)/d, "
            "whose sampled form is stable "
            "only for V^d dt / d < 2, i.e. ω^d < 2d/(R dt) = 15 rad/s at dt = 0.01 s",
        )
    )
    offsets = {}
    for offset in (0.003, 0.0045, 0.0055, 0.008):
        ep = episode(robot, "static", seconds=10.0, gains={"d": offset})
        offsets[offset] = stable(ep, point_error(ep))
    claims.append(
        Claim(
            title,
            "static",
            "d < 0.005 m makes the tracking erratic",
            "erratic below 0.005 m",
            ", ".join(f"d = {d:g} m {'works' if ok else 'fails'}" for d, ok in offsets.items()),
            not offsets[0.003] and not offsets[0.0045] and offsets[0.0055] and offsets[0.008],
            note="the same sampled heading loop: stable for d > V^d dt / 2 = 0.005 m at V^d = 1 m/s, dt = 0.01 s; the "
            "report's threshold is the sampling's",
        )
    )
    return claims


def dynamic_claims(robot: str) -> list[Claim]:
    kind = report_section(robot)  # the report's section: (2,0) or (1,1)
    title = type_title(robot)
    kp, kd = DYNAMIC_GAINS[kind]
    claims = []
    kick = episode(robot, "dynamic")
    heading_settle = settling(kick, kick.heading_error)
    x_settle = settling(kick, kick.position_error[:, 0])
    overshoot = peak_y(kick)
    within = 2.0 if kind == TWO_ZERO else 3.0
    claims.append(
        Claim(
            title,
            "dynamic (kick)",
            f"K_p = {kp:g}, K_d = {kd:g}: heading and position converge "
            f"(θ within {within:g} s" + (", x within 2.5 s)" if kind == TWO_ZERO else ")"),
            "θ within 2 s, x within 2.5 s" if kind == TWO_ZERO else "all errors below 3 s",
            f"θ settles in {_s(heading_settle, 's')}, x in {_s(x_settle, 's')}, "
            f"‖e‖ in {_s(settling(kick, kick.position_error), 's')}",
            heading_settle <= within and (kind != TWO_ZERO or x_settle <= 2.5),
        )
    )
    claims.append(
        Claim(
            title,
            "dynamic (kick)",
            "the y error rises to a peak, then settles",
            "0.16 m",
            f"peak |y error| {overshoot:.3f} m",
            near(overshoot, 0.16),
            "the overshoot comes from the open-loop kick and the start (θ0 = π, a heading error of −π/2); "
            "the report's "
            "kick values are not given, so this depends on the kick chosen here (V = V^d straight ahead for 0.1 s)",
        )
    )
    hybrid = episode(robot, "hybrid")
    claims.append(
        Claim(
            title,
            "hybrid",
            "handling V = 0 better than the kick reduces the start-up errors",
            "expected (report, conclusions)",
            f"RMS ‖e‖: kick {_rms(kick):.4f} m, hybrid {_rms(hybrid):.4f} m; peak |y error| kick {overshoot:.3f} m, "
            f"hybrid {peak_y(hybrid):.3f} m",
            _rms(hybrid) < _rms(kick),
            "the static start backs the robot up before it can switch",
        )
    )
    amplitudes = []
    for error_sign in (0.1, -0.1):
        ep = episode(robot, "hybrid", seconds=40.0, model_error=error_sign)
        amplitudes.append(oscillation(ep, ep.position_error))
    lyapunov = [
        oscillation(ep, ep.position_error)
        for ep in (episode(robot, "lyapunov", seconds=40.0, model_error=e) for e in (0.1, -0.1))
    ]
    claims.append(
        Claim(
            title,
            "dynamic",
            "±10 % model error: robust, errors settle (to zero within 3 s)",
            "robust, ≈ 0",
            f"oscillation +10 %: {amplitudes[0]:.1e} m, −10 %: {amplitudes[1]:.1e} m",
            max(amplitudes) < TOLERANCE,
            note=""
            if max(amplitudes) < 1e-3
            else "they settle to a small oscillation at ω^d, not to zero: the feed-forward "
            "ḧ^d goes through the wrong model",
        )
    )
    if kind == ONE_ONE:
        from mobile_envs.params import TricycleParams

        ep = episode(robot, "dynamic", seconds=40.0, nominal_params=TricycleParams(wheel_radius=1.5))
        amplitude = oscillation(ep, ep.position_error)
        claims.append(
            Claim(
                title,
                "dynamic (kick)",
                "robust even with a wheel radius of 1.5 m in the IKM",
                "robust",
                f"IKM radius 1.5 m (15×): final ‖e‖ {np.linalg.norm(ep.position_error[-1]):.1e} m, "
                f"oscillation {amplitude:.1e} m",
                float(np.linalg.norm(ep.position_error[-1])) < TOLERANCE,
            )
        )
    claims.append(
        Claim(
            title,
            "dynamic vs Lyapunov",
            "under ±10 % the dynamic law is more robust than Lyapunov",
            "dynamic more robust",
            f"oscillation dynamic {max(amplitudes):.1e} m, Lyapunov {max(lyapunov):.1e} m",
            max(amplitudes) < max(lyapunov),
        )
    )
    return claims


def _rms(ep: Any) -> float:
    from mobile_envs.metrics import rms

    return rms(ep.time, ep.position_error)


def lyapunov_claims(robot: str) -> list[Claim]:
    kind = report_section(robot)  # the report's section: (2,0) or (1,1)
    title = type_title(robot)
    nominal = episode(robot, "lyapunov")
    x_settle, heading_settle = settling(nominal, nominal.position_error[:, 0]), settling(nominal, nominal.heading_error)
    overshoot = peak_y(nominal)
    claims = [
        Claim(
            title,
            "lyapunov",
            "K_x = 5.4, K_y = 11.3, K_θ = 44.8: x and θ converge within 1.5 s",
            "1.5 s",
            f"x settles in {_s(x_settle, 's')}, θ in {_s(heading_settle, 's')}",
            x_settle <= 1.5 and heading_settle <= 1.5,
            "the report's gains leave a slow mode: the linearised e_y–e_θ loop, s² + K_θ s + K_y (V^d)² = 0, has "
            f"λ ≈ −K_y (V^d)² / K_θ = {slow_mode():.2f} s⁻¹; "
            "the (2,0) robot turns on the spot and barely excites it, the tricycle must roll while it turns "
            "(β on its stop for the first 0.2 s), and the e_y this leaves decays with that mode",
        ),
        Claim(
            title,
            "lyapunov",
            "the y error rises to a peak, then settles",
            "0.03 m",
            f"peak |y error| {overshoot:.3f} m",
            near(overshoot, 0.03),
            "the peak depends on the start transient: the (2,0) robot turns on the spot first (K_θ e_θ) and "
            "barely leaves the circle"
            if kind == TWO_ZERO
            else "the peak depends on the start transient: the tricycle cannot turn on the spot and rolls round "
            "on its steering stop while the reference runs ahead",
        ),
    ]
    amplitudes, headings = [], []
    for error_sign in (0.1, -0.1):
        ep = episode(robot, "lyapunov", seconds=40.0, model_error=error_sign)
        amplitudes.append(oscillation(ep, ep.position_error))
        headings.append(steady_heading(ep))
    predicted = ""
    if kind == TWO_ZERO:
        predicted = "; small-error steady state " + ", ".join(
            f"{e:+.0%}: {lyapunov_steady_error(e):.4f} m" for e in (0.1, -0.1)
        )
    claims.append(
        Claim(
            title,
            "lyapunov",
            "±10 % model error: oscillations within 0.02 m",
            "≤ 0.02 m",
            f"+10 %: {amplitudes[0]:.4f} m, −10 %: {amplitudes[1]:.4f} m{predicted}",
            max(amplitudes) <= 0.02,
            "the errors are constant in the robot frame (a sinusoid of amplitude ‖e‖ in the world): for (2,0), "
            "V = V_c/(1+ε), ω = ω_c give e_x = εV^d / (K_x + (1+ε)K_θ(ω^d)²/(K_y (V^d)²)), "
            "e_y = −K_θ ω^d e_x / (K_y (V^d)²), ‖e‖ ≈ 0.034 m with the report's gains"
            if kind == TWO_ZERO
            else "the errors are constant in the robot frame (a sinusoid of amplitude ‖e‖ in the world), as for "
            "(2,0): the law must command V_c = (1+ε) V^d, which needs a steady e_x ≈ ε V^d / K_x",
        )
    )
    signs_ok = headings[0] > 0 > headings[1] and all(0.005 <= abs(h) <= 0.015 for h in headings)
    claims.append(
        Claim(
            title,
            "lyapunov",
            "±10 % model error: constant heading error of +0.01 rad (+10 %), −0.01 rad (−10 %)",
            "±0.01 rad",
            f"+10 %: {headings[0]:+.4f} rad, −10 %: {headings[1]:+.4f} rad",
            signs_ok,
            "the steady heading error is set by how the wrong model scales V and ω; see the measured signs and sizes",
        )
    )
    return claims


def static_residual(robot: str, model_error: float, kp: float) -> float:
    """|e_P'| [m] of the static law's steady state on the seed circle with model error ε.

    The controller's IKM scales the driven speed by 1 + ε, so the law must command (1 + ε)
    times what the robot needs along its driven direction: K_p e = ε ḣ^d along it, i.e.
    |e| = |ε| (ḣ^d·e_θ) / K_p with ḣ^d·e_θ = ω^d √(R² − d²) for the (2,0) robot (heading
    error asin(d/R)), and to leading order |ε| R ω^d / K_p along n for the tricycle.
    """
    kind = report_section(robot)  # the report's section: (2,0) or (1,1)
    if kind == TWO_ZERO:
        along = ANGULAR_SPEED * math.sqrt(RADIUS**2 - OFFSET**2)
    else:
        along = RADIUS * ANGULAR_SPEED
    return abs(model_error) * along / kp


def slow_mode(ky: float = 11.3, ktheta: float = 44.8) -> float:
    """The slow root [1/s] of the linearised Lyapunov e_y–e_θ loop s² + K_θ s + K_y (V^d)² = 0 on the
    seed circle: about −K_y (V^d)² / K_θ when K_θ² ≫ 4 K_y (V^d)²."""
    speed = RADIUS * ANGULAR_SPEED
    return (-ktheta + math.sqrt(ktheta**2 - 4.0 * ky * speed**2)) / 2.0


def lyapunov_steady_error(model_error: float, kx: float = 5.4, ky: float = 11.3, ktheta: float = 44.8) -> float:
    """‖e‖ [m] of the (2,0) Lyapunov law's steady state on the seed circle with model error ε.

    Linearised, with V = V_c/(1+ε), ω = ω_c (docs/math.md, model error), ė = 0 and ω = ω^d give
    e_θ = ω^d e_x / V^d, e_y = −K_θ e_θ / (K_y V^d) and (1+ε) ω^d e_y + ε V^d − K_x e_x = 0.
    """
    speed = RADIUS * ANGULAR_SPEED
    coupling = ktheta * ANGULAR_SPEED**2 / (ky * speed**2)
    e_x = model_error * speed / (kx + (1 + model_error) * coupling)
    e_y = -ktheta * ANGULAR_SPEED * e_x / (ky * speed**2)
    return math.hypot(e_x, e_y)


def reproduce(robots: list[str] | tuple[str, ...] = tuple(ROBOT_ENV_IDS)) -> list[Claim]:
    """Measure every claim for ``robots``."""
    claims: list[Claim] = []
    sections: tuple[Callable[[str], list[Claim]], ...] = (static_claims, dynamic_claims, lyapunov_claims)
    for robot in robots:
        for section in sections:
            claims += section(robot)
    return claims


def render(claims: list[Claim]) -> str:
    """The claim-by-claim markdown table (``|`` inside a cell escaped)."""
    header = ("robot", "law", "claim", "report", "measured here", "verdict", "why")
    rows = [(c.robot, c.law, c.claim, c.report, c.measured, c.verdict(), c.explanation()) for c in claims]
    return "\n".join(markdown_table(header, rows))
