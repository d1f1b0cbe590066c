"""The laws' side of a robot's wheel table: its lengths, measured angles, the generic IKM, its forms.

Every function is elementwise over an array namespace ``xp`` (floats, numpy, ``jax.numpy``)
and pure (``agents.base``). ``geometry`` is a robot's ``TableGeometry`` (every robot is a wheel
table), ``params`` its NOMINAL parameters (fields may be arrays of shape (N,)).

**What a law outputs.** A desired body twist ᵐξ̇ = (ᵐẋ [m/s], ᵐẏ [m/s], θ̇ [rad/s]) evaluated at
the measured steering angles β, and one rate β̇ [rad/s] per steerable wheel (table order).

**The generic IKM** (``drive_commands``). The steering rates are limited to ±β̇_max and
reduced by the plant's stop rule (``mobile_envs.robots.steering_rate_to_stop``); the
steerable wheels' angles at the middle of the period are β̄ = β + ½ dt β̇_delivered. The
twist is carried to β̄ through the mobility inputs u_m (ᵐξ̇ = Σ(β) u_m):

- δ_m = 3, or no steerable wheel (Σ constant): ᵐξ̇ as given;
- δ_m = 2 with steerable wheels: u_m = the least-squares fit of Σ(β) u_m = ᵐξ̇ (exact when
  ᵐξ̇ is a motion the robot can make), held over the period: ᵐξ̇ = Σ(β̄) u_m. Σ's columns are a
  unit translation and a unit rotation, physical quantities worth holding;
- δ_m = 1: Σ's one column has an arbitrary scale (a cross product), so the forward speed of
  O_m is held instead, as the tricycle's IKM does: u_m = ᵐẋ / Σ_x(β̄), ᵐξ̇ = Σ(β̄) u_m
  (guarded, ᵐẋ Σ_x / max(Σ_x², ε²), ε = ``FORWARD_GUARD``; the canonical (1,1) and (1,2)
  tables have Σ_x ≠ 0 everywhere within the steering stops).

Each driven wheel then turns at φ̇_i = E_i(β̄_i) · ᵐξ̇ (``mobile_envs.wheels.wheel_rate_row``),
nominal scale; a driven castor at its mid-period angle β̄_c = β_c + ½ dt D(β_c) · ᵐξ̇; a steered
castor's rate command is D(β_c) · ᵐξ̇ (its no-slip constraint). On the (2,0) table this is
φ̇ = (V ± L ω) / r; on Table 2.1, with ᵐẋ = V held, φ̇3 = L u_m / r = V / (r cos β̄): the
tricycle's IKM φ̇3 = V / (r cos β̄) (docs/math.md; tests/agents/test_table_laws.py checks both).

**Lengths from the nominal parameters** (``TableGeometry``). Every robot is a wheel table
(``robot.table``); a law reads its structure from the table and its lengths from the
controller's NOMINAL parameters: the table robots' ``WheeledParams.scale`` multiplies every
length; the (2,0) and (1,1) robots' named lengths (``DiffDriveParams``: r, L;
``TricycleParams``: r, L, a, the registry's ``scaled_fields``) each make some of the table's
lengths, found once by doubling each field (``length_map``). The laws then run on the wheels
with those lengths (floats, or arrays of one value per row under a randomised model error).
"""

from __future__ import annotations

import dataclasses
import math
import types
from collections.abc import Mapping, Sequence
from typing import Any, NamedTuple

from agents.steering import guarded_inverse
from mobile_envs import registry
from mobile_envs.robots import steering_rate_to_stop
from mobile_envs.wheeled import dot, least_squares, twist_from_inputs
from mobile_envs.wheels import WheelTable, castor_rate_row, kernel_columns, no_slip_row, wheel_rate_row

Value = Any

FORWARD_GUARD = 1e-6
"""ε [m] of the δ_m = 1 IKM's guarded division by Σ_x(β̄) (Σ's column is a cross product of no-slip rows, in m)."""
STRUCTURE_TOLERANCE = 1e-9
"""|entries| [1, m] below which a structural test on a table (an axle through O_m, a wheel on x_m) counts as 0."""
VIEWS = 64
"""Tables at float lengths a ``TableGeometry`` keeps (a model error drawn at every reset makes a new one each)."""
LENGTHS = ("ell", "radius", "d")
"""A wheel's lengths [m] (its angles are the table's, whatever the parameters)."""


class NominalTable(NamedTuple):
    """The robot as the law sees it at the nominal parameters: the wheels with their lengths, and the scale."""

    table: Any  # the structure of ``robot.table``, with ``wheels`` of the nominal lengths (floats or arrays)
    scale: Value  # × every length of ``table`` [1] (the table robots' ``WheeledParams.scale``; else 1)
    params: Any  # the nominal parameters themselves (limits: ``max_steering_rate``, ``max_steering_angle``)


class TableGeometry:
    """A robot's table for the laws: its structure, the observation's angle names, and its nominal lengths.

    ``robot``: any robot of ``mobile_envs`` (``robot.table``, ``robot.name``, ``robot.angle_names``,
    ``robot.action_high``). ``nominal(params)`` gives the ``NominalTable`` at the nominal parameters.
    """

    def __init__(self, robot: Any) -> None:
        table = robot.table
        self.robot, self.table = robot, table
        self.steering_fields = tuple(robot.angle_names[: len(table.steerable)])
        # The castors the plant simulates (driven or steered); their angles follow in the observation.
        self.castors = tuple(i for i in table.castors if i in table.driven or i in table.steered)
        self.castor_fields = tuple(robot.angle_names[len(table.steerable) :])
        if len(self.castor_fields) != len(self.castors):
            raise ValueError(f"the {robot.name} robot's angles {robot.angle_names} do not match {table.title}")
        spec = registry.spec(robot.name)
        self.fields = tuple(spec.scaled_fields)
        self.scaled = self.fields == ("scale",)  # every length × params.scale
        self._map = None if self.scaled else _cached_length_map(spec, self.fields, table)
        names = ("characteristics", "kernel_sign", "kernel_rows", "star", "fixed", "steerable", "castors", "driven",
                 "steered", "title")  # fmt: skip
        self._structure = {name: getattr(table, name) for name in names}
        self._wheel_fields = [{f.name: getattr(wheel, f.name) for f in dataclasses.fields(wheel)}
                              for wheel in table.wheels]  # fmt: skip
        self._views: dict[tuple[Any, ...], Any] = {}

    def nominal(self, params: Any) -> NominalTable:
        """The table with the lengths of ``params`` (fields floats, or arrays of one value per row).

        With float lengths the view is kept by value (the lengths' tuple, at most ``VIEWS`` of them), so the
        float path of ``predict`` does not rebuild it at every call."""
        if self.scaled:
            return NominalTable(self.table, params.scale, params)
        values = tuple(getattr(params, name) for name in self.fields)
        floats = all(type(value) is float for value in values)
        view = self._views.get(values) if floats else None
        if view is None:
            wheels = []
            for fields, entry in zip(self._wheel_fields, self._map, strict=True):
                lengths = {attr: coefficient * values[k] for attr, (coefficient, k) in entry.items()}
                wheels.append(types.SimpleNamespace(**{**fields, **lengths}))
            # The table's structure (indices, characteristics, kernel rows) with the wheels at these lengths.
            view = types.SimpleNamespace(wheels=tuple(wheels), **self._structure)
            if floats:
                if len(self._views) >= VIEWS:
                    self._views.clear()
                self._views[values] = view
        return NominalTable(view, 1.0, params)


_LENGTH_MAPS: dict[tuple[str, tuple[str, ...]], tuple[WheelTable, list[dict[str, tuple[float, int]]]]] = {}


def _cached_length_map(spec: Any, fields: tuple[str, ...], table: WheelTable) -> list[dict[str, tuple[float, int]]]:
    """``length_map`` of a registered robot, found once per process for its table (building the doubled
    tables costs tens of milliseconds, and a benchmark builds a controller per row and scenario group)."""
    key = (spec.name, fields)
    held = _LENGTH_MAPS.get(key)
    if held is None or held[0] != table:
        held = _LENGTH_MAPS[key] = (table, length_map(spec.table_of, spec.params_class(), fields, table))
    return held[1]


def length_map(
    table_of: Any, params: Any, fields: Sequence[str], table: WheelTable
) -> list[dict[str, tuple[float, int]]]:
    """Per wheel, {length: (c, k)}: that length is c × the k-th of ``fields`` [m] (lengths absent: constants).

    Found by doubling each field of ``params`` in turn (``table_of(params)`` is the table): a length
    that doubles with exactly one field and no other is proportional to it. A length that moves
    otherwise, or an angle that moves, is a ValueError (the table is not linear in its lengths).
    """
    values = [float(getattr(params, name)) for name in fields]
    doubled = [table_of(dataclasses.replace(params, **{name: 2.0 * value}))
               for name, value in zip(fields, values, strict=True)]  # fmt: skip
    out = []
    for i, wheel in enumerate(table.wheels):
        entry = {}
        for attr in dataclasses.fields(wheel):
            base = getattr(wheel, attr.name)
            moved = [k for k, other in enumerate(doubled) if getattr(other.wheels[i], attr.name) != base]
            if not moved:
                continue
            if attr.name not in LENGTHS or len(moved) != 1 or not math.isclose(
                    getattr(doubled[moved[0]].wheels[i], attr.name), 2.0 * base, rel_tol=1e-12):  # fmt: skip
                raise ValueError(f"{table.label(i)} {attr.name} of {table.title} is not one of {list(fields)} times a "
                                 "constant")  # fmt: skip
            entry[attr.name] = (base / values[moved[0]], moved[0])
        out.append(entry)
    return out


def measured_angles(xp: Any, geometry: TableGeometry, fields: Mapping[str, Value], params: Any) -> list[Value]:
    """β of every wheel in table order [rad]: the steerable wheels' measured angles clipped to the
    nominal stops, the simulated castors' measured angles, the table's β for the others."""
    table = geometry.table
    angles: list[Value] = [wheel.beta for wheel in table.wheels]
    if table.steerable:
        limit = params.max_steering_angle
        for i, name in zip(table.steerable, geometry.steering_fields, strict=True):
            angles[i] = xp.clip(fields[name], -limit, limit)
    for i, name in zip(geometry.castors, geometry.castor_fields, strict=True):
        angles[i] = fields[name]
    return angles


def drive_commands(
    xp: Any,
    geometry: TableGeometry,
    nominal: NominalTable,
    twist: Sequence[Value],
    steering: Sequence[Value],
    angles: Sequence[Value],
    dt: float,
) -> list[Value]:
    """The actuator commands [rad/s] in the action's order (driven φ̇, then steered β̇) from the law's
    ``twist`` (at the measured ``angles``, every wheel's, table order) and ``steering`` (one rate per
    steerable wheel, table order): the generic IKM of the module docstring, at the ``nominal`` lengths.
    Steering rates are returned as given (the caller clips to the action bounds; the plant applies
    its stop rule)."""
    table, scale, params = nominal
    mid = list(angles)
    for i, rate in zip(table.steerable, steering, strict=True):
        limited = xp.clip(rate, -params.max_steering_rate, params.max_steering_rate)
        delivered = steering_rate_to_stop(xp, limited, angles[i], params.max_steering_angle, dt)
        mid[i] = angles[i] + (0.5 * dt) * delivered
    delta_m = table.characteristics.delta_m
    if table.steerable and delta_m < 3:
        now = kernel_columns(xp, table, angles, scale)
        later = kernel_columns(xp, table, mid, scale)
        if delta_m == 2:
            inputs = least_squares(xp, [[column[j] for column in now] for j in range(3)], list(twist))
        else:
            forward = later[0][0]
            guard = FORWARD_GUARD * scale
            inputs = [twist[0] * forward / xp.maximum(forward * forward, guard * guard)]
        twist = twist_from_inputs(later, inputs)
    castor_rates = {}
    for i in geometry.castors:
        castor_rates[i] = dot(castor_rate_row(xp, table.wheels[i], angles[i], scale), twist)
        mid[i] = angles[i] + (0.5 * dt) * castor_rates[i]
    drives = [dot(wheel_rate_row(xp, table.wheels[i], mid[i], scale), twist) for i in table.driven]
    steering_by_wheel = dict(zip(table.steerable, steering, strict=True))
    rates = [steering_by_wheel[i] if i in steering_by_wheel else castor_rates[i] for i in table.steered]
    return [*drives, *rates]


def top_speed(xp: Any, geometry: TableGeometry, nominal: NominalTable) -> Value:
    """V_max [m/s]: the largest forward speed ᵐẋ of O_m (ᵐẏ = θ̇ = 0, wheels at the table's angles) that no
    driven wheel's bound forbids, min_i φ̇_max,i / |E_i,x| (the (2,0) and (1,1) robots: r φ̇_max)."""
    table, scale, params = nominal
    limits = geometry.robot.action_high(params)[: len(table.driven)]
    top = None
    for i, limit in zip(table.driven, limits, strict=True):
        wheel = table.wheels[i]
        # φ̇_i per unit ᵐẋ [rad/m]: E_i,x = cos(ψ + η) / (r cos η) (``wheel_rate_row``), at the table's angle.
        per_speed = math.cos(wheel.alpha + wheel.beta + wheel.gamma + wheel.roller_angle) / (
            scale * wheel.radius * math.cos(wheel.roller_angle)
        )
        speed = limit / xp.maximum(xp.abs(per_speed), 1e-12)
        top = speed if top is None else xp.minimum(top, speed)
    return top


def unicycle_obstacle(table: WheelTable) -> tuple[int, float, float] | None:
    """The first fixed wheel that forbids O_m's unicycle twist (V, 0, ω), as (index, c_x, c_θ [m]), or None.

    A fixed wheel allows it iff its no-slip row c = (−sin ψ, cos ψ, ℓ cos(β + γ)) has c_x = c_θ = 0 (the
    wheel on the y_m axis, its plane along x_m)."""
    for i in table.fixed:
        c_x, _, c_theta = no_slip_row(math, table.wheels[i], table.wheels[i].beta)
        if abs(c_x) > STRUCTURE_TOLERANCE or abs(c_theta) > STRUCTURE_TOLERANCE:
            return i, c_x, c_theta
    return None


def unicycle_problem(table: WheelTable) -> str | None:
    """Why ``table``'s robot cannot drive O_m along its heading on a turn (the unicycle twist (V, 0, ω), every
    steerable wheel's axle through the turn's centre), or None: a fixed wheel that forbids the twist
    (``unicycle_obstacle``), or a steerable wheel whose ICR angle tan φ = (ω ℓ − V sin α) / (V cos α) does not
    exist (cos α = 0). The laws that need the twist (Lyapunov, pure pursuit, Stanley) name it in their errors."""
    obstacle = unicycle_obstacle(table)
    if obstacle is not None:
        i, c_x, c_theta = obstacle
        return (f"{table.label(i)} of {table.title} is not on the y_m axis with its plane along x_m (its no-slip row "
                f"has c_x = {c_x:.3g}, c_θ = {c_theta:.3g} m)")  # fmt: skip
    for i in table.steerable:
        if abs(math.cos(table.wheels[i].alpha)) < STRUCTURE_TOLERANCE:
            return (f"{table.label(i)} of {table.title} has α = {table.wheels[i].alpha!r} rad, and its angle through "
                    "a turn's centre, tan φ = (ω ℓ − V sin α) / (V cos α), needs cos α ≠ 0")  # fmt: skip
    return None


def allows_unicycle_twist(table: WheelTable) -> bool:
    """Whether every fixed wheel allows O_m's unicycle twist (V, 0, ω) (``unicycle_obstacle``)."""
    return unicycle_obstacle(table) is None


def icr_steering_angle(xp: Any, wheel: Any, speed: Value, yaw_rate: Value, scale: Value, min_speed: float) -> Value:
    """β [rad] that points a steerable wheel's axle through the instantaneous centre of rotation of the
    unicycle twist (V, 0, ω): with φ = β + γ, tan φ = (ω ℓ − V sin α) / (V cos α), wrapped modulo π
    into (−π/2, π/2]. The division is ``agents.steering.guarded_inverse``'s (0 at V = 0), so the
    angle is continuous through V = 0 and 0 − γ (mod π) at standstill; it needs cos α ≠ 0
    (``agents.lyapunov.lyapunov_applies``). Table 2.1: β = atan(L ω / V) (2.36)."""
    cos_alpha = math.cos(wheel.alpha)
    across = yaw_rate * (scale * wheel.ell) - speed * math.sin(wheel.alpha)
    along = speed * cos_alpha
    phi = xp.arctan(guarded_inverse(xp, across, along, min_speed * abs(cos_alpha)))
    gamma = wheel.gamma - math.pi * round(wheel.gamma / math.pi)  # γ mod π, in [−π/2, π/2]
    if gamma == 0.0:
        return phi
    beta = phi - gamma  # in (−π, π): fold into (−π/2, π/2]
    return xp.where(beta > 0.5 * math.pi, beta - math.pi, xp.where(beta <= -0.5 * math.pi, beta + math.pi, beta))


def curvature_steering_angle(xp: Any, wheel: Any, curvature: Value, scale: Value) -> Value:
    """β [rad] that points a steerable wheel's axle through the centre (0, 1/κ) of O_m's arc of curvature κ [1/m]:
    with φ = β + γ, tan φ = (κ ℓ − sin α) / cos α (ℓ the nominal arm, ``scale`` × the table's), wrapped modulo π
    into (−π/2, π/2]. κ = 0 gives the straight wheel, φ = −α (mod π). Needs cos α ≠ 0 (``geometric_applies``).
    Table 2.1: β = atan(L κ)."""
    cos_alpha = math.cos(wheel.alpha)
    phi = xp.arctan((curvature * (scale * wheel.ell) - math.sin(wheel.alpha)) / cos_alpha)
    gamma = wheel.gamma - math.pi * round(wheel.gamma / math.pi)  # γ mod π, in [−π/2, π/2]
    if gamma == 0.0:
        return phi
    beta = phi - gamma  # in (−π, π): fold into (−π/2, π/2]
    return xp.where(beta > 0.5 * math.pi, beta - math.pi, xp.where(beta <= -0.5 * math.pi, beta + math.pi, beta))
