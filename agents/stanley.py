"""The Stanley steering law from the reference preview, on every table that can make O_m's unicycle twist.

Hoffmann, Tomlin, Montemerlo and Thrun, "Autonomous automobile trajectory tracking for
off-road driving: controller design, experimental validation and racing", ACC 2007, eq. (3)
(Thrun et al., J. Field Robotics 23(9), 2006, section 9.2; Snider, CMU-RI-TR-09-08, 2009,
section 2.3; as in PythonRobotics' ``stanley_controller.py``). The law steers a front axle
whose centre is F = O_m + ℓ_F e_θ, i.e. (ℓ_F, 0) in the robot frame, of a bicycle whose rear
axle is O_m:

    δ = ψ + atan(k e / (k_s + |V|))      [rad]

- ψ = θ_path − θ: the path's heading at the point nearest F, relative to the robot;
- e: the signed distance from F to the path, positive when the path lies to the robot's
  left [m]; k [1/s] the cross-track gain, k_s [m/s] the softening speed that keeps the law
  finite at standstill; V the measured speed of O_m [m/s].

δ is clipped to the steering stops ±δ_max, and the bicycle's arc has the curvature
κ = tan δ / ℓ_F [1/m] at O_m, which the robot follows as pure pursuit does
(``agents.pure_pursuit.follow_curvature``: the twist (V, 0, V κ), every steerable wheel toward
its ICR angle at a bounded rate). The front axle, per table (``front_wheel``):

- a steerable wheel on x_m ahead of O_m (α = 0, γ = 0 mod π, ℓ > 0; the first in table order)
  is F itself: ℓ_F its nominal arm, δ_max the nominal steering stops. Its ICR angle is
  atan(ℓ_F κ) = δ: the wheel is steered to the Stanley angle, as in the literature. The (1,1)
  robot (Table 2.1): F the steered wheel, ℓ_F = L; the (1,2) robot: F the front wheel,
  ℓ_F = L/2, and the rear wheel steers to −δ (ICR on the y_m axis through O_m: a
  four-wheel-steered car with O_m's velocity along its heading);
- the twist types ((3,0), (2,0), and (2,1), whose wheel is at O_m): a virtual front axle at
  ℓ_F = ``virtual_wheelbase`` (default 0.15 m, the report's offset d of the static law's P'),
  δ_max = ``VIRTUAL_STEERING_STOP`` = π/4 (the tightest arc a radius ℓ_F / tan δ_max = ℓ_F),
  mapped to the yaw rate ω = V tan δ / ℓ_F. The point F then moves exactly as a bicycle's front
  wheel, at V / cos δ along θ + δ (Ḟ = V e_θ + ω ℓ_F e_θ⊥), so Stanley's analysis holds: near a
  straight path the front error obeys ė = −V k e / (k_s + V) and the heading relaxes at V / ℓ_F
  (6.7 1/s on the seed circle, well below 1/dt).

The path near F comes from the preview (``agents.preview``): the samples p_j (τ_0 = 0 is the
current reference) with their tangents t_j = (cos ψ_j, sin ψ_j) and left normals n_j. For
each sample, s_j = (F − p_j)·t_j is how far F lies ahead of it along the path. F's foot is
on the first segment with s_j ≥ 0 > s_{j+1}, at λ = s_j / (s_j − s_{j+1}); there

    e = −[(1 − λ) (F − p_j)·n_j + λ (F − p_{j+1})·n_{j+1}],     ψ = angle of the blended tangent.

If F is behind the first sample (s_0 < 0) the tangent line at p_0 is used, beyond the last
one that at the last sample.

The speed keeps the reference's timing and is never negative,
V = max(0, V^d + k_v s max(0, cos e_θ)), s = e_x cos e_θ + e_y sin e_θ (``agents.preview.timing_speed``).

What it gives: on a straight line the robot converges onto the line with zero heading
error (e → 0 gives δ → ψ → 0; the test checks it). Stanley tracks the front axle, not O_m:
on a circle of radius R the front axle runs on the reference and O_m on the concentric
circle of radius √(R² − ℓ_F²), a designed offset like static decoupling's P': on the seed
circle R − √(R² − ℓ_F²) = 5.6 mm (twist types, ℓ_F = 0.15 m), 10 mm ((1,2), 0.2 m) and 40 mm
((1,1), 0.4 m). O_m then runs at ρ ω^d < V^d with a lag angle e_θ behind h^d: e_x = R sin e_θ,
s = ρ sin e_θ, and the timing law holds ρ ω^d = V^d + k_v ρ sin e_θ cos e_θ.

The law has no state; it is written once, elementwise over ``xp`` (``agents.base``).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping
from typing import Any

from agents.base import DEFAULT_OFFSET, Controller, Value
from agents.gains import GainRange, search_space
from agents.preview import require_preview, sample_names, timing_speed
from agents.pure_pursuit import DEFAULT_SPEED_GAIN, SPEED_GAIN_RANGE, follow_curvature, geometric_applies
from agents.steering import check_steering_gain
from agents.table import STRUCTURE_TOLERANCE, NominalTable
from mobile_envs.validation import check_positive

VIRTUAL_WHEELBASE = DEFAULT_OFFSET
"""ℓ_F [m] of the virtual front axle on tables without a steerable wheel on x_m ahead of O_m (module docstring)."""
VIRTUAL_STEERING_STOP = math.pi / 4
"""δ_max [rad] of the virtual front axle: its tightest arc has the radius ℓ_F."""

# What ``mobile-envs tune`` searches (``agents.gains``), two decades or more around the defaults
# (Hoffmann et al.'s k = 2.5 1/s; k_s = 0.5 m/s). The front error's pole V k / (k_s + V) must stay
# below 2/dt = 200 1/s for the sampled loop: k ≤ 50 1/s keeps it there for every k_s at V ≤ 4 m/s.
STANLEY_SEARCH_SPACE = search_space(
    GainRange("cross_track_gain", 0.25, 50.0, "1/s"),
    GainRange("softening_speed", 0.05, 5.0, "m/s"),
    SPEED_GAIN_RANGE,
)


class Stanley(Controller):
    """The Stanley law of a front axle (module docstring), every table that makes the unicycle twist.

    Args:
        robot, nominal_params, dt, action_low, action_high, layout: see
            ``Controller`` (the layout must hold the reference preview).
        cross_track_gain: k > 0 [1/s] (default 2.5, Hoffmann et al.'s value).
        softening_speed: k_s > 0 [m/s] (default 0.5).
        speed_gain: k_v > 0 [1/s] of the timing law (``agents.preview.timing_speed``, default 2).
        virtual_wheelbase: ℓ_F > 0 [m] of the virtual front axle (default 0.15 m); only for a
            table without a steerable wheel on x_m ahead of O_m (that wheel is the front axle).
        steering_gain: k_β of the steering loop [1/s] (default 1/dt).

    >>> import gymnasium as gym, mobile_envs
    >>> controller = Stanley.from_env(gym.make("mobile_envs/Tricycle-v0", reference_preview=True))
    """

    name = "stanley"

    def configure(
        self,
        *,
        cross_track_gain: float = 2.5,
        softening_speed: float = 0.5,
        speed_gain: float = DEFAULT_SPEED_GAIN,
        virtual_wheelbase: float | None = None,
        steering_gain: float | None = None,
    ) -> None:
        """The law's parameters (see the class docstring), validated; called by ``Controller.__init__``."""
        geometric_applies(self.table, "stanley", raise_error=True)
        require_preview(self.layout, self.name)
        self._samples = [names for _, names in sample_names(self.layout)]
        self.cross_track_gain = check_positive("cross_track_gain", cross_track_gain, "1/s")
        self.softening_speed = check_positive("softening_speed", softening_speed, "m/s")
        self.speed_gain = check_positive("speed_gain", speed_gain, "1/s")
        self.steering_gain = check_steering_gain(steering_gain, self.dt)
        self.front = front_wheel(self.table)
        if self.front is not None and virtual_wheelbase is not None:
            raise ValueError(
                f"virtual_wheelbase sets the front axle of a table without a steerable wheel on x_m ahead of O_m, but "
                f"{self.table.label(self.front)} of {self.table.title} is that front axle; remove virtual_wheelbase"
            )
        wheelbase = VIRTUAL_WHEELBASE if virtual_wheelbase is None else virtual_wheelbase
        self.virtual_wheelbase = check_positive("virtual_wheelbase", wheelbase, "m")

    def front_axle(self, nominal: NominalTable) -> tuple[Value, Value]:
        """(ℓ_F [m], δ_max [rad]): the front wheel's nominal arm and steering stops, or the virtual axle's."""
        if self.front is None:
            return self.virtual_wheelbase, VIRTUAL_STEERING_STOP
        return nominal.scale * nominal.table.wheels[self.front].ell, nominal.params.max_steering_angle

    def path_errors(self, xp: Any, fields: Mapping[str, Value], wheelbase: Value) -> tuple[Value, Value]:
        """(e [m], ψ [rad]) of the front axle F = (ℓ_F, 0) against the previewed path (module docstring)."""
        lines = []  # per sample: s_j, (F − p_j)·n_j, sin ψ_j, cos ψ_j
        for x_name, y_name, sin_name, cos_name in self._samples:
            sin, cos = fields[sin_name], fields[cos_name]
            dx, dy = wheelbase - fields[x_name], -fields[y_name]
            lines.append((dx * cos + dy * sin, dy * cos - dx * sin, sin, cos))
        # Beyond the last sample: its tangent line; then the first bracketing segment wins.
        _, side, sin, cos = lines[-1]
        for (s0, side0, sin0, cos0), (s1, side1, sin1, cos1) in reversed(list(itertools.pairwise(lines))):
            inside = (s0 >= 0.0) & (s1 < 0.0)
            weight = s0 / xp.where(inside, s0 - s1, 1.0)
            keep = 1.0 - weight
            side = xp.where(inside, keep * side0 + weight * side1, side)
            sin = xp.where(inside, keep * sin0 + weight * sin1, sin)
            cos = xp.where(inside, keep * cos0 + weight * cos1, cos)
        s0, side0, sin0, cos0 = lines[0]
        behind = s0 < 0.0
        side = xp.where(behind, side0, side)
        return -side, xp.arctan2(xp.where(behind, sin0, sin), xp.where(behind, cos0, cos))

    def steering_angle(self, xp: Any, nominal: NominalTable, fields: Mapping[str, Value]) -> Value:
        """δ = clip(ψ + atan(k e / (k_s + |V|)), ±δ_max) [rad] of the front axle (module docstring)."""
        wheelbase, stop = self.front_axle(nominal)
        cross_track, heading = self.path_errors(xp, fields, wheelbase)
        damping = self.softening_speed + xp.abs(fields["speed"])
        return xp.clip(heading + xp.arctan(self.cross_track_gain * cross_track / damping), -stop, stop)

    def law(
        self, xp: Any, nominal: NominalTable, fields: Mapping[str, Value], angles: list[Value], state: tuple
    ) -> tuple[tuple[Value, Value, Value], tuple[Value, ...], tuple]:
        """The twist (V, 0, V κ), κ = tan δ / ℓ_F, and the steering rates toward the ICR angles of κ (the front
        wheel's is δ); no state."""
        wheelbase, _ = self.front_axle(nominal)
        delta = self.steering_angle(xp, nominal, fields)
        curvature = xp.sin(delta) / (xp.cos(delta) * wheelbase)  # |δ| ≤ δ_max < π/2: cos δ > 0
        speed = timing_speed(xp, fields, self.speed_gain)
        twist, steering = follow_curvature(xp, nominal, speed, curvature, angles, self.steering_gain)
        return twist, steering, state


def front_wheel(table: Any) -> int | None:
    """The index of the first steerable wheel on x_m ahead of O_m with its plane along its arm (α = 0 mod 2π,
    γ = 0 mod π, ℓ > 0): the front axle of the Stanley law; None if the table has none."""
    for i in table.steerable:
        wheel = table.wheels[i]
        alpha = math.remainder(wheel.alpha, 2.0 * math.pi)
        gamma = math.remainder(wheel.gamma, math.pi)
        if abs(alpha) <= STRUCTURE_TOLERANCE and abs(gamma) <= STRUCTURE_TOLERANCE and wheel.ell > STRUCTURE_TOLERANCE:
            return i
    return None
