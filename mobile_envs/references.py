"""Reference trajectories, evaluated analytically and elementwise (no finite differences).

A reference gives, at time t [s], the desired point h^d [m], its velocity ḣ^d [m/s] and
acceleration ḧ^d [m/s²], the desired heading θ^d [rad] with its unit vector
(cos θ^d, sin θ^d), the speed V^d [m/s] and the yaw rate ω^d [rad/s] (docs/math.md,
"Reference"). A reference that stops holds h^d fixed with ḣ^d = ḧ^d = 0 and V^d = ω^d = 0,
and θ^d at its last value.

Names accepted by the envs' ``trajectory`` argument (see ``make_reference``):

============  ==============================================================================
seed-circle   the seed scenario: R = 2 m, ω^d = 0.5 rad/s counter-clockwise, robot starting
              at O_m = (2, 0) with θ = π (a heading error of −π/2).
circle        ``Circle(radius, angular_speed, direction)``; starts on the reference.
seed-stop     the seed circle, abruptly stopped at t = 10 s (report, "position regulation").
smooth-stop   the seed circle, braked at a constant tangential deceleration (0.5 m/s²) so
              that it comes to rest at the seed-stop's final point.
figure-eight  a lemniscate of Gerono, half-width 2 m, traversed at 0.25 rad/s.
line          a straight line at 1 m/s along x.
random        seeded smooth references for training: per episode, a random circle (radius,
              speed, direction) or a random smooth curve (drift plus sinusoids).
============  ==============================================================================

A reference is an object with three pure methods, each written against an array namespace
``xp`` (``mobile_envs.backend``), so that it runs on floats, numpy arrays and under
``jax.jit``:

- ``params()``: its constant parameters, a named tuple (a pytree the JAX env can vmap over);
- ``draw_specs(params)`` and ``episode(xp, params, draws)``: its per-episode randomness, as
  the standard variates it needs (``mobile_envs.backend.Draw``, in order) and the named tuple
  they make (empty for a deterministic reference); the envs draw the values from a numpy
  generator or a JAX key, so one definition serves both;
- ``evaluate(xp, params, episode, t) -> ReferenceState``.

``draw(xp, rng, params)`` draws an episode from a ``numpy.random.Generator``. A user's own
reference subclasses ``Reference`` and implements ``evaluate`` (and, if it has any,
``params``, ``draw_specs`` and ``episode``; a reference that overrides ``draw`` instead runs
on the numpy envs only); ``path_state`` completes a path given by h^d, ḣ^d, ḧ^d.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

from mobile_envs.backend import Draw, draw_numpy
from mobile_envs.validation import check_choice, check_finite, check_positive, check_range

Value = Any

SEED_RADIUS = 2.0  # [m]
SEED_ANGULAR_SPEED = 0.5  # [rad/s]
SEED_STOP_TIME = 10.0  # [s]
SEED_START_POSE = (2.0, 0.0, math.pi)  # O_m = (R, 0), θ0 = π


class ReferenceState(NamedTuple):
    """The reference at time t: every field a value of the namespace it was evaluated with."""

    x: Value  # h^d, x [m]
    y: Value  # h^d, y [m]
    velocity_x: Value  # ḣ^d [m/s]
    velocity_y: Value
    acceleration_x: Value  # ḧ^d [m/s²]
    acceleration_y: Value
    heading: Value  # θ^d [rad], not wrapped
    heading_cos: Value  # cos θ^d
    heading_sin: Value  # sin θ^d
    speed: Value  # V^d [m/s]
    yaw_rate: Value  # ω^d [rad/s]


class NoParams(NamedTuple):
    """The parameters (or per-episode draws) of a reference that has none."""


class Reference:
    """Base class of the references (see the module docstring)."""

    def params(self) -> Any:
        """The constant parameters, a named tuple of floats."""
        return NoParams()

    def draw_specs(self, params: Any) -> tuple[Draw, ...]:
        """The standard variates one episode needs, in order (a deterministic reference: none)."""
        return ()

    def episode(self, xp: Any, params: Any, draws: tuple[Any, ...]) -> Any:
        """The per-episode parameters made from the values of ``draw_specs`` (none by default)."""
        return NoParams()

    def draw(self, xp: Any, rng: Any, params: Any) -> Any:
        """Per-episode random parameters drawn from ``rng``, a ``numpy.random.Generator``."""
        return self.episode(xp, params, draw_numpy(rng, self.draw_specs(params)))

    def evaluate(self, xp: Any, params: Any, episode: Any, t: Value) -> ReferenceState:
        """The reference at time ``t`` [s]."""
        raise NotImplementedError

    def start_pose(self, xp: Any, params: Any, episode: Any, t: Value) -> tuple[Value, Value, Value]:
        """Where an episode starts by default, (x, y, θ) at time ``t`` (zeros): on the reference."""
        state = self.evaluate(xp, params, episode, t)
        return state.x, state.y, state.heading

    @property
    def name(self) -> str:
        """How the reference is named in info and on frames."""
        return type(self).__name__


def path_state(xp: Any, x: Value, y: Value, vx: Value, vy: Value, ax: Value, ay: Value) -> ReferenceState:
    """Complete (h, ḣ, ḧ) of a path whose speed never vanishes with the tangent heading.

    θ^d = atan2(ẏ, ẋ),  V^d = |ḣ|,  (cos θ^d, sin θ^d) = ḣ / |ḣ|,  ω^d = (ẋ ÿ − ẏ ẍ) / |ḣ|².
    """
    speed_sq = vx * vx + vy * vy
    speed = xp.sqrt(speed_sq)
    yaw_rate = (vx * ay - vy * ax) / speed_sq
    return ReferenceState(x, y, vx, vy, ax, ay, xp.arctan2(vy, vx), vx / speed, vy / speed, speed, yaw_rate)


class CircleParams(NamedTuple):
    center_x: float  # [m]
    center_y: float  # [m]
    radius: float  # R [m]
    rate: float  # ṡ while cruising, σ Ω [rad/s]
    phase: float  # s(0) [rad]
    stop_time: float  # t_s [s] (inf: never stops)
    brake_duration: float  # T [s] (0: an abrupt stop)


class Circle(Reference):
    """h^d = c + R (cos s, sin s) with arc angle s(t), optionally stopping.

    s(t) = s0 + σ Ω t while cruising (σ = +1 counter-clockwise, −1 clockwise), so
    ḣ^d = R ṡ (−sin s, cos s), ḧ^d = R s̈ (−sin s, cos s) − R ṡ² (cos s, sin s),
    θ^d = s + σ π/2 (so (cos θ^d, sin θ^d) = σ (−sin s, cos s)), V^d = σ R ṡ, ω^d = ṡ.
    For Ω = 0.5 rad/s, R = 2 m, σ = +1 this is the report's circle (θ^d = ω^d t + π/2,
    V^d = R ω^d).

    With ``stop_time`` t_s the reference comes to rest at the point s(t_s): abruptly at t_s
    when ``deceleration`` is None (ḣ^d jumps to 0), otherwise braking at the constant
    tangential deceleration a = ``deceleration`` [m/s²] over T = R Ω / a seconds, from
    t_s − T/2 on, so that it stops at the same point (which needs t_s ≥ T/2).
    """

    def __init__(
        self,
        radius: float = SEED_RADIUS,
        angular_speed: float = SEED_ANGULAR_SPEED,
        direction: str = "ccw",
        center: tuple[float, float] = (0.0, 0.0),
        phase: float = 0.0,
        stop_time: float | None = None,
        deceleration: float | None = None,
        start_pose: tuple[float, float, float] | None = None,
    ) -> None:
        radius = check_positive("radius", radius, "m")
        angular_speed = check_positive("angular_speed", angular_speed, "rad/s")
        self.sign = {"ccw": 1.0, "cw": -1.0}[check_choice("direction", direction, ("ccw", "cw"))]
        center = (check_finite("center[0]", center[0], "m"), check_finite("center[1]", center[1], "m"))
        stop = math.inf if stop_time is None else check_positive("stop_time", stop_time, "s")
        duration = 0.0
        if deceleration is not None:
            if stop_time is None:
                raise ValueError("deceleration needs a stop_time (the time the reference reaches its final point)")
            deceleration = check_positive("deceleration", deceleration, "m/s²")
            duration = radius * angular_speed / deceleration
            if stop < duration / 2.0:
                raise ValueError(
                    f"stop_time must be >= half the braking time R Ω / a / 2 = {duration / 2.0:g} s for deceleration "
                    f"{deceleration:g} m/s², got {stop_time!r}; raise stop_time or the deceleration"
                )
        self.stops = stop_time is not None
        self._params = CircleParams(
            center[0], center[1], radius, self.sign * angular_speed, check_finite("phase", phase, "rad"), stop, duration
        )
        self.braking = deceleration is not None
        self._start_pose = None
        if start_pose is not None:
            self._start_pose = tuple(check_finite(f"start_pose[{i}]", v) for i, v in enumerate(start_pose))

    def params(self) -> CircleParams:
        return self._params

    def _arc(self, xp: Any, p: CircleParams, t: Value) -> tuple[Value, Value, Value]:
        """(s, ṡ, s̈) at time t."""
        zero = 0.0 * t
        if not self.braking:
            moving = t < p.stop_time
            return p.phase + p.rate * xp.minimum(t, p.stop_time), xp.where(moving, p.rate, zero), zero
        duration = p.brake_duration
        start = p.stop_time - 0.5 * duration
        tau = xp.clip(t - start, 0.0, duration)
        s = p.phase + p.rate * (xp.minimum(t, start) + tau - tau * tau / (2.0 * duration))
        cruising, stopped = t < start, t >= start + duration
        rate = xp.where(cruising, p.rate, xp.where(stopped, zero, p.rate * (1.0 - tau / duration)))
        acceleration = xp.where(cruising | stopped, zero, zero - p.rate / duration)
        return s, rate, acceleration

    def evaluate(self, xp: Any, params: CircleParams, episode: Any, t: Value) -> ReferenceState:
        r, sign = params.radius, self.sign
        if not self.stops:  # cruising: ṡ, V^d, ω^d and the coefficients are constants
            s = params.phase + params.rate * t
            cos, sin = xp.cos(s), xp.sin(s)
            speed, radial = r * params.rate, r * params.rate * params.rate
            return ReferenceState(
                params.center_x + r * cos, params.center_y + r * sin, -speed * sin, speed * cos, -radial * cos,
                -radial * sin, s + sign * (0.5 * math.pi), -sign * sin, sign * cos, sign * speed + 0.0 * s,
                params.rate + 0.0 * s,
            )  # fmt: skip
        s, s_dot, s_ddot = self._arc(xp, params, t)
        cos, sin = xp.cos(s), xp.sin(s)
        speed = r * s_dot
        tangential, radial = r * s_ddot, speed * s_dot
        return ReferenceState(
            params.center_x + r * cos,
            params.center_y + r * sin,
            -speed * sin,
            speed * cos,
            -tangential * sin - radial * cos,
            tangential * cos - radial * sin,
            s + sign * (0.5 * math.pi),
            -sign * sin,
            sign * cos,
            sign * speed,
            s_dot,
        )

    def start_pose(self, xp: Any, params: Any, episode: Any, t: Value) -> tuple[Value, Value, Value]:
        if self._start_pose is None:
            return super().start_pose(xp, params, episode, t)
        x, y, theta = self._start_pose
        return x + 0.0 * t, y + 0.0 * t, theta + 0.0 * t


class FigureEightParams(NamedTuple):
    half_width: float  # A [m]
    rate: float  # Ω [rad/s]
    center_x: float  # [m]
    center_y: float  # [m]


class FigureEight(Reference):
    """Lemniscate of Gerono: h^d = c + A (sin φ, sin φ cos φ), φ = Ω t.

    ḣ^d = A Ω (cos φ, cos 2φ) never vanishes: its norm is least, A Ω √7 / 4, at cos²φ = 3/8,
    so θ^d, V^d and ω^d follow from ``path_state``. Peak speed √2 A Ω. sin 2φ and cos 2φ
    are products of sin φ and cos φ (no further trigonometry).
    """

    def __init__(
        self, half_width: float = 2.0, angular_speed: float = 0.25, center: tuple[float, float] = (0.0, 0.0)
    ) -> None:
        self._params = FigureEightParams(
            check_positive("half_width", half_width, "m"),
            check_positive("angular_speed", angular_speed, "rad/s"),
            check_finite("center[0]", center[0], "m"),
            check_finite("center[1]", center[1], "m"),
        )

    def params(self) -> FigureEightParams:
        return self._params

    def evaluate(self, xp: Any, params: FigureEightParams, episode: Any, t: Value) -> ReferenceState:
        a, w = params.half_width, params.rate
        phi = w * t
        sin1, cos1 = xp.sin(phi), xp.cos(phi)
        sin2, cos2 = 2.0 * sin1 * cos1, cos1 * cos1 - sin1 * sin1
        aw, aww = a * w, a * w * w
        return path_state(
            xp, params.center_x + a * sin1, params.center_y + 0.5 * a * sin2, aw * cos1, aw * cos2,
            -aww * sin1, -2.0 * aww * sin2,
        )  # fmt: skip


class LineParams(NamedTuple):
    speed: float  # V [m/s]
    heading: float  # ψ [rad]
    start_x: float  # [m]
    start_y: float  # [m]


class Line(Reference):
    """h^d = p0 + V t (cos ψ, sin ψ); θ^d = ψ, V^d = V, ω^d = 0."""

    def __init__(self, speed: float = 1.0, heading: float = 0.0, start: tuple[float, float] = (0.0, 0.0)) -> None:
        self._params = LineParams(
            check_positive("speed", speed, "m/s"),
            check_finite("heading", heading, "rad"),
            check_finite("start[0]", start[0], "m"),
            check_finite("start[1]", start[1], "m"),
        )

    def params(self) -> LineParams:
        return self._params

    def evaluate(self, xp: Any, params: LineParams, episode: Any, t: Value) -> ReferenceState:
        cos, sin = xp.cos(params.heading), xp.sin(params.heading)
        zero = 0.0 * t
        distance = params.speed * t
        return ReferenceState(
            params.start_x + distance * cos, params.start_y + distance * sin, zero + params.speed * cos,
            zero + params.speed * sin, zero, zero, zero + params.heading, zero + cos, zero + sin,
            zero + params.speed, zero,
        )  # fmt: skip


class RandomParams(NamedTuple):
    radius_low: float  # [m]
    radius_high: float
    speed_low: float  # [m/s]
    speed_high: float
    circle_probability: float


class RandomEpisode(NamedTuple):
    """One episode's random reference (see ``RandomReference``); waves ordered x1..x3, y1..y3."""

    is_circle: Value  # bool
    radius: Value  # R [m]
    rate: Value  # σ Ω [rad/s]
    start_x: Value  # R cos s0 [m]
    start_y: Value  # R sin s0 [m]
    phase: Value  # s0 [rad]
    drift_x: Value  # v0 cos ψ [m/s]
    drift_y: Value  # v0 sin ψ [m/s]
    offset_x: Value  # Σ a sin(p) over the x waves [m]
    offset_y: Value
    amplitude: tuple[Value, ...]  # a [m]
    frequency: tuple[Value, ...]  # ν [rad/s]
    wave_phase: tuple[Value, ...]  # p [rad]


class RandomReference(Reference):
    """Seeded smooth references for training, drawn anew at every reset.

    With probability ``circle_probability`` a circle h^d = R (cos s, sin s) − R (cos s0, sin s0),
    s = σ Ω t + s0, with R ~ U(radius), V^d = R Ω ~ U(speed), σ = ±1; otherwise a smooth curve
    h^d = v0 t (cos ψ, sin ψ) + Σ_k a_k (sin(ν_k t + p_k) − sin p_k) per axis, k = 1..3, whose
    wiggle speed Σ a ν is capped at half the drift speed, so |ḣ^d| ≥ v0 / 2 > 0 everywhere.
    Every curve starts at the origin. All quantities are analytic; the draws come from the
    episode's generator in a fixed order.
    """

    WAVES = 3

    def __init__(
        self,
        radius: tuple[float, float] = (1.0, 4.0),
        speed: tuple[float, float] = (0.3, 1.5),
        circle_probability: float = 0.5,
    ) -> None:
        radius_low, radius_high = _interval("radius", radius, "m")
        speed_low, speed_high = _interval("speed", speed, "m/s")
        probability = check_range("circle_probability", circle_probability, 0.0, 1.0)
        self._params = RandomParams(radius_low, radius_high, speed_low, speed_high, probability)

    def params(self) -> RandomParams:
        return self._params

    def draw_specs(self, params: RandomParams) -> tuple[Draw, ...]:
        """In order: the shape, the radius, the speed, the direction, the phase, the drift heading
        (U[0, 1) each), the 2 × 3 wave frequencies (U[0, 1)), the amplitude weights (Dirichlet over
        six), the 2 × 3 wave phases (U[0, 1))."""
        k = 2 * self.WAVES
        return (*(Draw("uniform"),) * 6, Draw("uniform", k), Draw("dirichlet", k), Draw("uniform", k))

    def episode(self, xp: Any, params: RandomParams, draws: tuple[Any, ...]) -> RandomEpisode:
        u_circle, u_radius, u_speed, u_sign, u_phase, u_heading, u_frequency, weights, u_wave_phase = draws
        is_circle = u_circle < params.circle_probability
        radius = params.radius_low + (params.radius_high - params.radius_low) * u_radius
        speed = params.speed_low + (params.speed_high - params.speed_low) * u_speed
        sign = xp.where(u_sign < 0.5, 1.0, -1.0)
        phase = _uniform(-math.pi, math.pi, u_phase)
        heading = _uniform(-math.pi, math.pi, u_heading)
        frequency = tuple(_uniform(0.1, 1.0, u) for u in u_frequency)
        amplitude = tuple(w * (0.5 * speed) / nu for w, nu in zip(weights, frequency, strict=True))  # Σ a ν = v0 / 2
        wave_phase = tuple(_uniform(-math.pi, math.pi, u) for u in u_wave_phase)
        k = self.WAVES
        terms = [a * xp.sin(p) for a, p in zip(amplitude, wave_phase, strict=True)]
        offset_x, offset_y = terms[0] + terms[1] + terms[2], terms[k] + terms[k + 1] + terms[k + 2]
        return RandomEpisode(
            is_circle, radius, sign * speed / radius, radius * xp.cos(phase), radius * xp.sin(phase), phase,
            speed * xp.cos(heading), speed * xp.sin(heading), offset_x, offset_y, amplitude, frequency, wave_phase,
        )  # fmt: skip

    def evaluate(self, xp: Any, params: RandomParams, episode: RandomEpisode, t: Value) -> ReferenceState:
        e = episode
        s = e.phase + e.rate * t
        cos, sin = xp.cos(s), xp.sin(s)
        circle_speed = e.radius * e.rate
        circle_radial = circle_speed * e.rate
        curve = [[e.drift_x * t - e.offset_x, e.drift_x, 0.0 * t], [e.drift_y * t - e.offset_y, e.drift_y, 0.0 * t]]
        for index, (a, nu, p) in enumerate(zip(e.amplitude, e.frequency, e.wave_phase, strict=True)):
            angle = nu * t + p
            wave_sin, wave_cos = xp.sin(angle), xp.cos(angle)
            axis = curve[index // self.WAVES]
            axis[0] = axis[0] + a * wave_sin
            axis[1] = axis[1] + a * nu * wave_cos
            axis[2] = axis[2] - a * nu * nu * wave_sin
        pick = e.is_circle
        return path_state(
            xp,
            xp.where(pick, e.radius * cos - e.start_x, curve[0][0]),
            xp.where(pick, e.radius * sin - e.start_y, curve[1][0]),
            xp.where(pick, -circle_speed * sin, curve[0][1]),
            xp.where(pick, circle_speed * cos, curve[1][1]),
            xp.where(pick, -circle_radial * cos, curve[0][2]),
            xp.where(pick, -circle_radial * sin, curve[1][2]),
        )

    @property
    def name(self) -> str:
        return "random"


def _uniform(low: float, high: float, u: Value) -> Value:
    """low + (high − low) u: U(low, high) from U[0, 1), as numpy's ``Generator.uniform`` computes it."""
    return low + (high - low) * u


def _interval(name: str, value: tuple[float, float], unit: str) -> tuple[float, float]:
    low, high = (check_positive(f"{name}[{i}]", v, unit) for i, v in enumerate(value))
    if low > high:
        raise ValueError(f"{name} must be (low, high) with 0 < low <= high {unit}, got {value!r}")
    return low, high


REFERENCES: dict[str, Any] = {
    "seed-circle": lambda: Circle(start_pose=SEED_START_POSE),
    "circle": Circle,
    "seed-stop": lambda: Circle(stop_time=SEED_STOP_TIME, start_pose=SEED_START_POSE),
    "smooth-stop": lambda: Circle(stop_time=SEED_STOP_TIME, deceleration=0.5, start_pose=SEED_START_POSE),
    "figure-eight": FigureEight,
    "line": Line,
    "random": RandomReference,
}


def make_reference(trajectory: str | Reference) -> tuple[Reference, str]:
    """A reference and its name, from a name in ``REFERENCES`` or a user's ``Reference`` object."""
    if isinstance(trajectory, Reference):
        return trajectory, trajectory.name
    if not isinstance(trajectory, str) or trajectory not in REFERENCES:
        raise ValueError(
            f"trajectory must be one of {sorted(REFERENCES)} or a mobile_envs.references.Reference, got {trajectory!r}"
        )
    return REFERENCES[trajectory](), trajectory
