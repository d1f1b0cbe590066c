"""The Stanley steering law from the reference preview, for the (1,1) robot.

Hoffmann, Tomlin, Montemerlo and Thrun, "Autonomous automobile trajectory tracking for
off-road driving: controller design, experimental validation and racing", ACC 2007, eq. (3)
(Thrun et al., J. Field Robotics 23(9), 2006, section 9.2; Snider, CMU-RI-TR-09-08, 2009,
section 2.3; as in PythonRobotics' ``stanley_controller.py``). The law steers the front
wheel, whose centre is F = O_m + L e_θ, i.e. (L, 0) in the robot frame:

    β = ψ + atan(k e / (k_s + |V|))      [rad]

- ψ = θ_path − θ: the path's heading at the point nearest F, relative to the robot;
- e: the signed distance from F to the path, positive when the path lies to the robot's
  left [m]; k [1/s] the cross-track gain, k_s [m/s] the softening speed that keeps the law
  finite at standstill; V the measured speed of O_m [m/s].

The path near F comes from the preview (``agents.preview``): the samples p_j (τ_0 = 0 is the
current reference) with their tangents t_j = (cos ψ_j, sin ψ_j) and left normals n_j. For
each sample, s_j = (F − p_j)·t_j is how far F lies ahead of it along the path. F's foot is
on the first segment with s_j ≥ 0 > s_{j+1}, at λ = s_j / (s_j − s_{j+1}); there

    e = −[(1 − λ) (F − p_j)·n_j + λ (F − p_{j+1})·n_{j+1}],     ψ = angle of the blended tangent.

If F is behind the first sample (s_0 < 0) the tangent line at p_0 is used, beyond the last
one that at the last sample.

The speed keeps the reference's timing, V = V^d + k_v e_x (``agents.preview.timing_speed``);
β is clipped to the nominal stops and reached through the steering-rate loop of
``agents.steering``.

What it gives: on a straight line the robot converges onto the line with zero heading
error (e → 0 gives β → ψ → 0; the test checks it). Stanley tracks the front wheel, not O_m:
on a circle of radius R the front wheel runs on the reference and O_m on the concentric
circle of radius √(R² − L²), R − √(R² − L²) = 40 mm inside on the seed circle (L = 0.4 m), a
designed offset like static decoupling's P'.

The law has no state; it is written once, elementwise over ``xp`` (``agents.base``).
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping
from typing import Any

from agents.base import Controller, Value
from agents.preview import require_preview, sample_names, timing_speed
from agents.pure_pursuit import DEFAULT_SPEED_GAIN
from agents.steering import check_steering_gain, steering_rate
from agents.table import NominalTable, check_form
from mobile_envs.validation import check_positive

# The tables the law is written for (agents.table.drive_form): a steerable, driven front wheel ahead of a fixed axle.
FORMS = ("bicycle",)


class Stanley(Controller):
    """The Stanley law of the front wheel (module docstring): a (1,1)-type table with a fixed axle through O_m and
    one steerable, driven wheel on x_m ahead of it (``agents.table.drive_form`` ``"bicycle"``).

    Args:
        robot, nominal_params, dt, action_low, action_high, layout: see
            ``Controller`` (the layout must hold the reference preview).
        cross_track_gain: k > 0 [1/s] (default 2.5, Hoffmann et al.'s value).
        softening_speed: k_s > 0 [m/s] (default 0.5).
        speed_gain: k_v > 0 [1/s] of the timing law V = V^d + k_v e_x (default 2).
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
        steering_gain: float | None = None,
    ) -> None:
        """The law's parameters (see the class docstring), validated; called by ``Controller.__init__``."""
        check_form("stanley", self.table, FORMS)  # it steers a front wheel
        require_preview(self.layout, self.name)
        self._samples = [names for _, names in sample_names(self.layout)]
        self.cross_track_gain = check_positive("cross_track_gain", cross_track_gain, "1/s")
        self.softening_speed = check_positive("softening_speed", softening_speed, "m/s")
        self.speed_gain = check_positive("speed_gain", speed_gain, "1/s")
        self.steering_gain = check_steering_gain(steering_gain, self.dt)

    def path_errors(self, xp: Any, fields: Mapping[str, Value], wheelbase: Value) -> tuple[Value, Value]:
        """(e [m], ψ [rad]) of the front wheel F = (L, 0) against the previewed path (module docstring)."""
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

    def law(
        self, xp: Any, nominal: NominalTable, fields: Mapping[str, Value], angles: list[Value], state: tuple
    ) -> tuple[tuple[Value, Value, Value], tuple[Value, ...], tuple]:
        """(V, 0, 0) (the IKM holds ᵐẋ = V) and β̇ toward β = ψ + atan(k e / (k_s + |V|)); no state."""
        table = nominal.table
        steer = table.steerable[0]
        cross_track, heading = self.path_errors(xp, fields, nominal.scale * table.wheels[steer].ell)
        damping = self.softening_speed + xp.abs(fields["speed"])
        beta_des = heading + xp.arctan(self.cross_track_gain * cross_track / damping)
        speed = timing_speed(xp, fields, self.speed_gain)
        rate = steering_rate(xp, beta_des, angles[steer], self.steering_gain, nominal.params)
        return (speed, 0.0 * speed, 0.0 * speed), (rate,), state
