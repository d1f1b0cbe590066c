"""Reference trajectories, evaluated analytically and batch-first (no finite differences).

A reference gives, at times t of shape (N,), the desired point h^d [m], its velocity ḣ^d
[m/s] and acceleration ḧ^d [m/s²], the desired heading θ^d [rad], speed V^d [m/s] and yaw
rate ω^d [rad/s] (MATH.md, "Reference"). A reference that stops holds h^d fixed with
ḣ^d = ḧ^d = 0 and V^d = ω^d = 0, and θ^d at its last value.

Names accepted by the envs' ``trajectory`` argument (see ``make_reference``):

============  ==============================================================================
seed-circle   MATH.md's seed scenario: R = 2 m, ω^d = 0.5 rad/s counter-clockwise, robot
              starting at O_m = (2, 0) with θ = π (a heading error of −π/2).
circle        ``Circle(radius, angular_speed, direction)``; starts on the reference.
seed-stop     the seed circle, abruptly stopped at t = 10 s (report, "position regulation").
smooth-stop   the seed circle, braked at a bounded tangential deceleration (0.5 m/s²) so
              that it comes to rest at the seed-stop's final point.
figure-eight  a lemniscate of Gerono, half-width 2 m, traversed at 0.25 rad/s.
line          a straight line at 1 m/s along x.
random        seeded smooth references for training: per episode, a random circle (radius,
              speed, direction) or a random smooth curve (drift plus sinusoids).
============  ==============================================================================

A user's own reference subclasses ``Reference`` and implements ``evaluate``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from mobile_envs.kinematics import columns
from mobile_envs.validation import check_choice, check_finite, check_positive, check_range

Array = np.ndarray

SEED_RADIUS = 2.0  # [m]
SEED_ANGULAR_SPEED = 0.5  # [rad/s]
SEED_STOP_TIME = 10.0  # [s]
SEED_START_POSE = (2.0, 0.0, math.pi)  # O_m = (R, 0), θ0 = π


class ReferenceState(NamedTuple):
    """The reference at N times; arrays of shape (N, 2) or (N,)."""

    position: Array  # h^d [m]
    velocity: Array  # ḣ^d [m/s]
    acceleration: Array  # ḧ^d [m/s²]
    heading: Array  # θ^d [rad]
    speed: Array  # V^d [m/s]
    yaw_rate: Array  # ω^d [rad/s]


class Reference:
    """Base class of a batch of reference trajectories.

    Subclasses implement ``evaluate(t)``. A reference with random parameters also
    overrides ``batch`` (a copy sized for N sub-envs) and ``resample`` (new parameters
    for some sub-envs, each drawn from that sub-env's own generator).
    """

    def evaluate(self, t: Array) -> ReferenceState:
        """The reference at times ``t`` [s], shape (N,)."""
        raise NotImplementedError

    def start_pose(self, num: int) -> Array:
        """Where an episode starts by default, (x, y, θ) of shape (num, 3): on the reference."""
        state = self.evaluate(np.zeros(num))
        return np.column_stack([state.position, state.heading])

    def batch(self, num_envs: int) -> Reference:
        """An independent copy for ``num_envs`` sub-envs (deterministic references share self)."""
        return self

    def resample(self, rngs: Sequence[np.random.Generator], rows: Array) -> None:
        """Draw new parameters for the sub-envs ``rows`` (a deterministic reference has none)."""


def path_state(position: Array, velocity: Array, acceleration: Array) -> ReferenceState:
    """Complete (h, ḣ, ḧ) of a path whose speed never vanishes with the tangent heading.

    θ^d = atan2(ẏ, ẋ),  V^d = |ḣ|,  ω^d = (ẋ ÿ − ẏ ẍ) / |ḣ|²  (exact, from the derivatives).
    """
    vx, vy = velocity[:, 0], velocity[:, 1]
    speed_sq = vx * vx + vy * vy
    yaw_rate = (vx * acceleration[:, 1] - vy * acceleration[:, 0]) / speed_sq
    return ReferenceState(position, velocity, acceleration, np.arctan2(vy, vx), np.sqrt(speed_sq), yaw_rate)


class Circle(Reference):
    """h^d = c + R (cos s, sin s) with arc angle s(t), optionally stopping.

    s(t) = s0 + σ Ω t while cruising (σ = +1 counter-clockwise, −1 clockwise), so
    ḣ^d = R ṡ (−sin s, cos s), ḧ^d = R s̈ (−sin s, cos s) − R ṡ² (cos s, sin s),
    θ^d = s + σ π/2, V^d = σ R ṡ, ω^d = ṡ. For Ω = 0.5 rad/s, R = 2 m, σ = +1 this is
    MATH.md's circle (θ^d = ω^d t + π/2, V^d = R ω^d).

    With ``stop_time`` t_s the reference comes to rest at the point s(t_s):
    abruptly at t_s when ``deceleration`` is None (ḣ^d jumps to 0), otherwise braking at the
    constant tangential deceleration a = ``deceleration`` [m/s²] over T = R Ω / a seconds,
    starting at t_s − T/2 so that it stops at the same point.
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
        self.radius = check_positive("radius", radius, "m")
        self.angular_speed = check_positive("angular_speed", angular_speed, "rad/s")
        self.sign = {"ccw": 1.0, "cw": -1.0}[check_choice("direction", direction, ("ccw", "cw"))]
        self.center = np.array([check_finite("center[0]", center[0], "m"), check_finite("center[1]", center[1], "m")])
        self.phase = check_finite("phase", phase, "rad")
        self.stop_time = None if stop_time is None else check_positive("stop_time", stop_time, "s")
        self.deceleration = None if deceleration is None else check_positive("deceleration", deceleration, "m/s²")
        if self.deceleration is not None and self.stop_time is None:
            raise ValueError("deceleration needs a stop_time (the time the reference reaches its final point)")
        self._start_pose = None if start_pose is None else np.array(start_pose, dtype=np.float64)

    def _arc(self, t: Array) -> tuple[Array, Array, Array]:
        """(s, ṡ, s̈) at times t."""
        rate = self.sign * self.angular_speed
        if self.stop_time is None:
            return self.phase + rate * t, np.full_like(t, rate), np.zeros_like(t)
        if self.deceleration is None:
            moving = t < self.stop_time
            s = self.phase + rate * np.minimum(t, self.stop_time)
            return s, np.where(moving, rate, 0.0), np.zeros_like(t)
        duration = self.radius * self.angular_speed / self.deceleration
        brake_start = max(self.stop_time - duration / 2.0, 0.0)
        duration = 2.0 * (self.stop_time - brake_start)
        tau = np.clip(t - brake_start, 0.0, duration)
        cruise = np.minimum(t, brake_start)
        s = self.phase + rate * (cruise + tau - tau * tau / (2.0 * duration))
        braking = (t >= brake_start) & (t < brake_start + duration)
        rate_now = np.where(t < brake_start, rate, np.where(braking, rate * (1.0 - tau / duration), 0.0))
        return s, rate_now, np.where(braking, -rate / duration, 0.0)

    def evaluate(self, t: Array) -> ReferenceState:
        s, s_dot, s_ddot = self._arc(np.asarray(t, dtype=np.float64))
        cos, sin = np.cos(s), np.sin(s)
        r = self.radius
        position = columns(self.center[0] + r * cos, self.center[1] + r * sin)
        speed = r * s_dot
        velocity = columns(-speed * sin, speed * cos)
        tangential, radial = r * s_ddot, speed * s_dot
        acceleration = columns(-tangential * sin - radial * cos, tangential * cos - radial * sin)
        heading = s + self.sign * (np.pi / 2.0)
        return ReferenceState(position, velocity, acceleration, heading, self.sign * speed, s_dot)

    def start_pose(self, num: int) -> Array:
        if self._start_pose is None:
            return super().start_pose(num)
        return np.tile(self._start_pose, (num, 1))


class FigureEight(Reference):
    """Lemniscate of Gerono: h^d = c + A (sin φ, sin φ cos φ), φ = Ω t.

    ḣ^d = A Ω (cos φ, cos 2φ) never vanishes: its norm is least, A Ω √7 / 4, at cos²φ = 3/8,
    so θ^d, V^d and ω^d follow from ``path_state``. Peak speed √2 A Ω.
    """

    def __init__(
        self, half_width: float = 2.0, angular_speed: float = 0.25, center: tuple[float, float] = (0.0, 0.0)
    ) -> None:
        self.half_width = check_positive("half_width", half_width, "m")
        self.angular_speed = check_positive("angular_speed", angular_speed, "rad/s")
        self.center = np.asarray(center, dtype=np.float64)

    def evaluate(self, t: Array) -> ReferenceState:
        phi = self.angular_speed * np.asarray(t, dtype=np.float64)
        a, w = self.half_width, self.angular_speed
        sin1, cos1, sin2, cos2 = np.sin(phi), np.cos(phi), np.sin(2 * phi), np.cos(2 * phi)
        position = self.center + a * np.stack([sin1, 0.5 * sin2], axis=-1)
        velocity = a * w * np.stack([cos1, cos2], axis=-1)
        acceleration = -a * w * w * np.stack([sin1, 2.0 * sin2], axis=-1)
        return path_state(position, velocity, acceleration)


class Line(Reference):
    """h^d = p0 + V t (cos ψ, sin ψ); θ^d = ψ, V^d = V, ω^d = 0."""

    def __init__(self, speed: float = 1.0, heading: float = 0.0, start: tuple[float, float] = (0.0, 0.0)) -> None:
        self.speed = check_positive("speed", speed, "m/s")
        self.heading = check_finite("heading", heading, "rad")
        self.start = np.asarray(start, dtype=np.float64)

    def evaluate(self, t: Array) -> ReferenceState:
        t = np.asarray(t, dtype=np.float64)
        direction = np.array([math.cos(self.heading), math.sin(self.heading)])
        position = self.start + (self.speed * t)[:, None] * direction
        velocity = np.broadcast_to(self.speed * direction, position.shape).copy()
        zeros = np.zeros_like(t)
        return ReferenceState(
            position, velocity, np.zeros_like(position), zeros + self.heading, zeros + self.speed, zeros
        )


class RandomReference(Reference):
    """Seeded smooth references for training, one per sub-env, drawn at every reset.

    With probability ``circle_probability`` a circle h^d = R (cos s, sin s), s = σ Ω t + s0,
    with R ~ U(radius), V^d = R Ω ~ U(speed), σ = ±1; otherwise a smooth curve
    h^d = v0 t (cos ψ, sin ψ) + Σ_k a_k (sin(ν_k t + p_k), sin(μ_k t + q_k)), k = 1..3, whose
    wiggle speed is capped at half the drift speed, so |ḣ^d| ≥ v0 / 2 > 0 everywhere.
    All quantities are analytic; draws use each sub-env's own generator, in a fixed order.
    """

    WAVES = 3

    def __init__(
        self,
        radius: tuple[float, float] = (1.0, 4.0),
        speed: tuple[float, float] = (0.3, 1.5),
        circle_probability: float = 0.5,
        num_envs: int = 1,
    ) -> None:
        self.radius = _interval("radius", radius, "m")
        self.speed = _interval("speed", speed, "m/s")
        self.circle_probability = check_range("circle_probability", circle_probability, 0.0, 1.0)
        n, k = num_envs, self.WAVES
        self.is_circle = np.ones(n, dtype=bool)
        self.circle = np.tile([SEED_RADIUS, SEED_ANGULAR_SPEED, 0.0], (n, 1))  # R, σΩ, s0
        self.drift = np.zeros((n, 2))  # v0 (cos ψ, sin ψ)
        self.amplitude = np.zeros((n, 2, k))
        self.frequency = np.ones((n, 2, k))
        self.wave_phase = np.zeros((n, 2, k))

    def batch(self, num_envs: int) -> RandomReference:
        return RandomReference(self.radius, self.speed, self.circle_probability, num_envs)

    def resample(self, rngs: Sequence[np.random.Generator], rows: Array) -> None:
        k = self.WAVES
        for row in rows:
            rng = rngs[row]
            self.is_circle[row] = rng.random() < self.circle_probability
            radius = rng.uniform(*self.radius)
            speed = rng.uniform(*self.speed)
            sign = 1.0 if rng.random() < 0.5 else -1.0
            self.circle[row] = (radius, sign * speed / radius, rng.uniform(-np.pi, np.pi))
            heading = rng.uniform(-np.pi, np.pi)
            self.drift[row] = speed * np.array([math.cos(heading), math.sin(heading)])
            frequency = rng.uniform(0.1, 1.0, size=(2, k))
            weights = rng.dirichlet(np.ones(2 * k)).reshape(2, k)
            # Σ a ν over both axes = v0 / 2 bounds the wiggle's speed by half the drift.
            self.amplitude[row] = weights * (0.5 * speed) / frequency
            self.frequency[row] = frequency
            self.wave_phase[row] = rng.uniform(-np.pi, np.pi, size=(2, k))

    def evaluate(self, t: Array) -> ReferenceState:
        t = np.asarray(t, dtype=np.float64)
        radius, rate, phase = self.circle[:, 0], self.circle[:, 1], self.circle[:, 2]
        s = phase + rate * t
        radial = np.stack([np.cos(s), np.sin(s)], axis=-1)
        tangent = np.stack([-radial[:, 1], radial[:, 0]], axis=-1)
        start = np.stack([np.cos(phase), np.sin(phase)], axis=-1)
        circle_pos = radius[:, None] * (radial - start)  # every curve starts at the origin
        circle_vel = (radius * rate)[:, None] * tangent
        circle_acc = -(radius * rate * rate)[:, None] * radial

        angle = self.frequency * t[:, None, None] + self.wave_phase
        wiggle = self.amplitude * np.sin(angle)
        wiggle_vel = self.amplitude * self.frequency * np.cos(angle)
        wiggle_acc = -self.amplitude * self.frequency**2 * np.sin(angle)
        curve_pos = self.drift * t[:, None] + wiggle.sum(-1) - (self.amplitude * np.sin(self.wave_phase)).sum(-1)
        curve_vel = self.drift + wiggle_vel.sum(-1)
        curve_acc = wiggle_acc.sum(-1)

        pick = self.is_circle[:, None]
        return path_state(
            np.where(pick, circle_pos, curve_pos),
            np.where(pick, circle_vel, curve_vel),
            np.where(pick, circle_acc, curve_acc),
        )


def _interval(name: str, value: tuple[float, float], unit: str) -> tuple[float, float]:
    low, high = (check_positive(f"{name}[{i}]", v, unit) for i, v in enumerate(value))
    if low > high:
        raise ValueError(f"{name} must be (low, high) with 0 < low <= high {unit}, got {value!r}")
    return low, high


def seed_circle() -> Circle:
    """MATH.md's seed scenario: R = 2 m, ω^d = 0.5 rad/s, start O_m = (2, 0), θ0 = π."""
    return Circle(start_pose=SEED_START_POSE)


REFERENCES = {
    "seed-circle": seed_circle,
    "circle": Circle,
    "seed-stop": lambda: Circle(stop_time=SEED_STOP_TIME, start_pose=SEED_START_POSE),
    "smooth-stop": lambda: Circle(stop_time=SEED_STOP_TIME, deceleration=0.5, start_pose=SEED_START_POSE),
    "figure-eight": FigureEight,
    "line": Line,
    "random": RandomReference,
}


def make_reference(trajectory: str | Reference) -> Reference:
    """A reference from a name in ``REFERENCES`` or a user's ``Reference`` object."""
    if isinstance(trajectory, Reference):
        return trajectory
    if not isinstance(trajectory, str) or trajectory not in REFERENCES:
        raise ValueError(
            f"trajectory must be one of {sorted(REFERENCES)} or a mobile_envs.references.Reference, got {trajectory!r}"
        )
    return REFERENCES[trajectory]()
