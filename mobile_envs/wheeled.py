"""A robot built from its wheel table: the posture model of ``mobile_envs.wheels`` as a plant.

``WheeledRobot(table)`` is a robot like ``DiffDrive`` and ``Tricycle`` (``mobile_envs.robots``):
it holds no episode state, and every method takes the array namespace ``xp`` first and is
elementwise, so the single env (Python floats), the vector env (numpy) and the JAX env run it.

**State** z = (x, y, θ, β_s, β_c): the posture of O_m [m, m, rad], the steering angle of every
steerable wheel [rad] and the angle of every castor that is driven or steered [rad] (its
angle enters the actuation below). A passive castor does not change how O_m moves (its
no-slip constraint only sets its own β̇_c), so it is not simulated.

**Action** (the actuators' rates, held over a period): the driven wheels' φ̇ [rad/s], then
the steered wheels' β̇ [rad/s], each in table order. Limits: |φ̇| ≤ ``max_wheel_speed``,
|β̇| ≤ ``max_steering_rate``; a steerable wheel stops at |β| = ``max_steering_angle`` (a
rate that would pass a stop is reduced to land on it, as the tricycle's).

**Model** (the report's (2.14)–(2.19) for any table, ``mobile_envs.wheels``). With E and D the
rows φ̇ = E ᵐξ̇ and β̇_c = D ᵐξ̇ of the rolling and castor constraints, and Σ(β_s) the kernel
basis, the actuators' rates b fix the mobility inputs u_m by A(β) u_m = b, where A stacks
the driven wheels' rows of E Σ and the steered castors' rows of D Σ:

    u_m = A⁻¹ b                 when A is square (as many actuated rows as δ_m),
    u_m = (AᵀA)⁻¹ Aᵀ b          else: the least-squares fit of an over-actuated robot, whose
                                commanded wheels fight (slip) unless b is a rigid motion;
                                ``mobile_envs.wheels.posture_inputs`` reports the residual.

Then ᵐξ̇ = Σ(β_s) u_m, ξ̇ = R(θ) ᵐξ̇, β̇_s the (stopped) steering rates and β̇_c = D(β_c) ᵐξ̇.
The small solves are Cramer's rule, elementwise (δ_m ≤ 3); at an exactly singular A
(``det = 0``) u_m = 0.

**Integrators**: ``"rk4"`` (default) and ``"euler"``; a robot whose Σ and A do not depend on
its angles (no steerable wheel, no driven or steered castor: the (3,0) and (2,0) tables) has
its exact step first, ``"exact"``: the body twist is constant over a period, so O_m moves on
the arc x⁺ = x + R(θ + ω dt / 2) (ᵐẋ, ᵐẏ) dt sinc(ω dt / 2), θ⁺ = θ + ω dt.

**Parameters** ``WheeledParams``: the table, one ``scale`` of all its lengths (ℓ, d, r; the
nominal model's error and the true plant's size act on it), and the actuator limits.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from mobile_envs.integrators import euler_step, rk4_step
from mobile_envs.kinematics import sinc, wrap_angle
from mobile_envs.params import _field, _validate, make_params
from mobile_envs.robots import clip_actions, steering_rate_to_stop
from mobile_envs.validation import check_choice, check_known_keys, check_range
from mobile_envs.wheels import (
    CANONICAL_TABLES,
    Wheel,
    WheelTable,
    castor_rate_row,
    kernel_columns,
    wheel_rate_row,
)

Value = Any
SIDEWAYS_TOLERANCE = 1e-9
"""|ᵐẏ| per unit u_m [m/s] below which a kernel column counts as having no lateral motion (round-off)."""


@dataclass(frozen=True)
class WheeledParams:
    """Parameters of a robot built from a wheel table.

    Attributes:
        table: the robot's ``WheelTable`` (static: its structure sets the state and the action).
        scale: every length of the table (ℓ, d, r) × this [1]; 1 is the table as given.
        max_wheel_speed: bound on the driven wheels' |φ̇| [rad/s].
        max_steering_rate: bound on the steered wheels' |β̇| [rad/s].
        max_steering_angle: the steerable wheels' stops, |β| ≤ this, in (0, π) [rad].
    """

    table: WheelTable
    scale: float = _field(1.0, "1")
    max_wheel_speed: float = _field(300.0, "rad/s")
    max_steering_rate: float = _field(40.0, "rad/s")
    max_steering_angle: float = _field(1.4, "rad")

    def __post_init__(self) -> None:
        if not isinstance(self.table, WheelTable):
            raise ValueError(f"table must be a mobile_envs.wheels.WheelTable, got {type(self.table).__name__}")
        _validate(self, upper={"max_steering_angle": math.pi}, skip=("table",))


def as_wheel_table(value: Any) -> WheelTable:
    """A ``WheelTable`` from itself, or from a sequence of ``Wheel``s or of their keyword dicts."""
    if isinstance(value, WheelTable):
        return value
    if isinstance(value, (str, bytes)) or not isinstance(value, Sequence):
        raise ValueError(
            f"wheel_table must be a mobile_envs.wheels.WheelTable or a list of Wheel or of dicts of Wheel's fields, "
            f"got {value!r}"
        )
    wheels = []
    for index, wheel in enumerate(value):
        if isinstance(wheel, Mapping):
            fields = {field.name for field in dataclasses.fields(Wheel)}
            unknown = sorted(set(wheel) - fields)
            if unknown:
                raise ValueError(
                    f"wheel_table[{index}] has unknown field(s) {unknown}; a wheel's fields are {sorted(fields)}"
                )
            try:
                wheel = Wheel(**wheel)
            except TypeError as error:
                raise ValueError(f"wheel_table[{index}]: {error}") from None
        if not isinstance(wheel, Wheel):
            raise ValueError(f"wheel_table[{index}] must be a Wheel or a dict of its fields, got {wheel!r}")
        wheels.append(wheel)
    return WheelTable(tuple(wheels), name="user table")


class WheeledRobot:
    """The robot of a wheel table (module docstring): state, action, limits and the posture model.

    Args:
        table: the ``WheelTable``.
        name: the robot's name (``"omni"``, ``"steer_castor"``, ``"double_steer"``, ``"wheeled"``).
    """

    params_class = WheeledParams
    scaled_fields = ("scale",)

    def __init__(self, table: WheelTable, name: str = "wheeled") -> None:
        self.table = table
        self.name = name
        self.robot_type = table.characteristics.robot_type
        steerable, castors = table.steerable, table.castors
        self.state_castors = tuple(i for i in castors if i in table.driven or i in table.steered)
        single = len(steerable) == 1
        self.angle_names = tuple("steering_angle" if single else f"steering_angle_{i}" for i in steerable) + tuple(
            f"castor_angle_{i}" for i in self.state_castors
        )
        self.State = state_class(self.angle_names)
        self.action_names = tuple(f"wheel_speed_{i}" for i in table.driven) + tuple(
            f"steering_rate_{i}" for i in table.steered
        )
        self.action_units = ("rad/s",) * len(self.action_names)
        self.n_actions = len(self.action_names)
        self.slipping = (True,) * len(table.driven) + (False,) * len(table.steered)
        self.constant_twist = not steerable and not self.state_castors
        self.integrators = ("exact", "rk4", "euler") if self.constant_twist else ("rk4", "euler")
        self._precompute()
        self.lateral = self._moves_sideways()
        self._measured_fields = (("lateral_speed", "m/s"),) * self.lateral + tuple((n, "rad") for n in self.angle_names)
        # Where in the action each steerable wheel's rate is, and the steered castors' places.
        self._steering_places = tuple(len(table.driven) + table.steered.index(i) for i in steerable)
        self._steered_castors = tuple(
            (k, len(table.driven) + table.steered.index(i))
            for k, i in enumerate(self.state_castors)
            if i in table.steered
        )

    # -- parameters -------------------------------------------------------------------------------
    def param_names(self) -> tuple[str, ...]:
        """The keyword overrides an env takes for this robot (``WheeledParams``' numeric fields)."""
        return tuple(name for name in WheeledParams.__dataclass_fields__ if name != "table")

    def make_params(self, overrides: Mapping[str, Any]) -> WheeledParams:
        """``WheeledParams`` of this robot's table with keyword overrides (real numbers)."""
        check_known_keys("WheeledParams parameters", overrides, self.param_names())
        params = make_params(WheeledParams, {"table": self.table, **overrides}, skip=("table",))
        for i in self.table.steerable:
            if abs(self.table.wheels[i].beta) > params.max_steering_angle:
                raise ValueError(
                    f"{self.table.label(i)} beta must be within the steering stops ±max_steering_angle = "
                    f"±{params.max_steering_angle:g} rad, got {self.table.wheels[i].beta!r}"
                )
        return params

    @staticmethod
    def action_high(params: WheeledParams) -> tuple[float, ...]:
        """Upper actuator bounds [rad/s]: ``max_wheel_speed`` per driven wheel, ``max_steering_rate``
        per steered one."""
        table = params.table
        return (params.max_wheel_speed,) * len(table.driven) + (params.max_steering_rate,) * len(table.steered)

    def check_integrator(self, integrator: str) -> str:
        return check_choice("integrator", integrator, self.integrators)

    # -- the posture model -------------------------------------------------------------------------
    def limit(self, xp: Any, action: tuple, params: WheeledParams) -> tuple:
        """The command clipped to ±``action_high``."""
        return clip_actions(xp, action, self.action_high(params))

    def stop(self, xp: Any, state: Any, rates: tuple, params: WheeledParams, dt: float) -> tuple:
        """The steerable wheels' rates reduced to land on ±max_steering_angle rather than pass it."""
        rates = list(rates)
        for k, place in enumerate(self._steering_places):
            rates[place] = steering_rate_to_stop(xp, rates[place], state[3 + k], params.max_steering_angle, dt)
        return tuple(rates)

    def saturate(self, xp: Any, state: Any, action: tuple, params: WheeledParams, dt: float) -> tuple:
        """What the actuators deliver for ``action``: ``limit``, then ``stop``."""
        return self.stop(xp, state, self.limit(xp, action, params), params, dt)

    def wheel_angles(self, state: Any) -> list[Value]:
        """β of every wheel in table order: the state's for steerable and simulated castors, the table's else."""
        angles: list[Value] = [wheel.beta for wheel in self.table.wheels]
        for k, i in enumerate((*self.table.steerable, *self.state_castors)):
            angles[i] = state[3 + k]
        return angles

    def twist_of(self, xp: Any, state: Any, rates: tuple, params: WheeledParams) -> tuple[Value, Value, Value]:
        """ᵐξ̇ = (ᵐẋ [m/s], ᵐẏ [m/s], θ̇ [rad/s]) = Σ u_m for the actuators' ``rates`` (module docstring).

        The model is homogeneous in the table's lengths: scaling every ℓ, d and r by s scales
        the linear velocities by s and leaves θ̇ and every wheel's rate as they are. So the
        twist is solved on the table as given and its linear part multiplied by ``params.scale``.
        """
        forward, lateral, yaw_rate = self._unit_twist(xp, self.wheel_angles(state), rates)
        scale = params.scale
        return scale * forward, scale * lateral, yaw_rate

    def _unit_twist(self, xp: Any, angles: Sequence[Value], rates: tuple) -> tuple[Value, Value, Value]:
        """The twist of the table at scale 1; constant rows, Σ and A⁺ come precomputed (``_precompute``)."""
        table = self.table
        targets = [*rates[: len(table.driven)], *(rates[place] for _, place in self._steered_castors)]
        columns = self._columns or kernel_columns(xp, table, angles)
        if self._pseudo_inverse is not None:
            inputs = [_combine(row, targets) for row in self._pseudo_inverse]
        else:
            rows = [self._rows.get(i) or wheel_rate_row(xp, table.wheels[i], angles[i]) for i in table.driven]
            for k, _ in self._steered_castors:
                i = self.state_castors[k]
                rows.append(castor_rate_row(xp, table.wheels[i], angles[i]))
            matrix = [[dot(row, column) for column in columns] for row in rows]
            inputs = least_squares(xp, matrix, targets)
        return twist_from_inputs(columns, inputs)

    def _precompute(self) -> None:
        """The parts of the model that no state changes, as Python floats: the rolling rows of wheels with
        a constant angle, Σ without steerable wheels, and A's pseudo-inverse when A is constant too."""
        table, angles = self.table, [wheel.beta for wheel in self.table.wheels]
        variable = {*table.steerable, *self.state_castors}
        self._rows = {i: wheel_rate_row(math, table.wheels[i], angles[i]) for i in table.driven if i not in variable}
        self._columns = None if table.steerable else kernel_columns(math, table, angles)
        self._pseudo_inverse = None
        if self.constant_twist:
            matrix = np.array([[dot(self._rows[i], column) for column in self._columns] for i in table.driven])
            self._pseudo_inverse = np.linalg.pinv(matrix).tolist()

    def velocities(self, xp: Any, state: Any, rates: tuple, params: WheeledParams) -> tuple[Value, ...]:
        """(V = ᵐẋ [m/s], ω [rad/s]) of O_m, and ᵐẏ [m/s] if the robot moves sideways (``lateral``)."""
        forward, lateral, yaw_rate = self.twist_of(xp, state, rates, params)
        return (forward, yaw_rate, lateral) if self.lateral else (forward, yaw_rate)

    def derivative(self, xp: Any, state: Any, applied: tuple, params: WheeledParams) -> Any:
        """ż = (R(θ) ᵐξ̇, β̇_s, D(β_c) ᵐξ̇) (β̇_c from the unit-scale twist: D scales as 1/s)."""
        angles = self.wheel_angles(state)
        unit = self._unit_twist(xp, angles, applied)
        scale = params.scale
        forward, lateral, yaw_rate = scale * unit[0], scale * unit[1], unit[2]
        cos, sin = xp.cos(state.theta), xp.sin(state.theta)
        steering = [applied[place] for place in self._steering_places]
        castors = [dot(castor_rate_row(xp, self.table.wheels[i], angles[i]), unit) for i in self.state_castors]
        return self.State(cos * forward - sin * lateral, sin * forward + cos * lateral, yaw_rate, *steering, *castors)

    def advance(self, xp: Any, state: Any, applied: tuple, params: WheeledParams, dt: float, integrator: str) -> Any:
        """The state ``dt`` seconds later with the delivered rates held; θ and the castors' angles wrapped."""
        if integrator == "exact":
            return self.closed_form_step(xp, state, applied, params, dt)
        step = rk4_step if integrator == "rk4" else euler_step
        new = step(xp, self.derivative, state, applied, params, dt)
        castors = [wrap_angle(xp, angle) for angle in new[3 + len(self.table.steerable) :]]
        return self.State(new[0], new[1], wrap_angle(xp, new[2]), *new[3 : 3 + len(self.table.steerable)], *castors)

    def closed_form_step(self, xp: Any, state: Any, applied: tuple, params: WheeledParams, dt: float) -> Any:
        """``"exact"`` (constant twist only): the arc of the module docstring."""
        forward, lateral, yaw_rate = self.twist_of(xp, state, applied, params)
        half = (0.5 * dt) * yaw_rate
        chord = dt * sinc(xp, half)
        middle = state.theta + half
        cos, sin = xp.cos(middle), xp.sin(middle)
        x = state.x + chord * (cos * forward - sin * lateral)
        y = state.y + chord * (sin * forward + cos * lateral)
        return self.State(x, y, wrap_angle(xp, state.theta + 2.0 * half))

    # -- what the task and the renderer read --------------------------------------------------------
    def initial_angles(self, zero: Value, steering_angle: Any = None) -> tuple[Value, ...]:
        """The state's angles after a reset: the table's β (or ``steering_angle``, one value or one
        per steerable wheel), the castors' wrapped to (−π, π]."""
        steering = [self.table.wheels[i].beta for i in self.table.steerable]
        if steering_angle is not None:
            values = (
                list(steering_angle) if isinstance(steering_angle, (tuple, list)) else [steering_angle] * len(steering)
            )
            steering = values
        castors = [wrap_angle(math, self.table.wheels[i].beta) for i in self.state_castors]
        return tuple(zero + value for value in (*steering, *castors))

    def measured_fields(self) -> tuple[tuple[str, str], ...]:
        """The observation's (name, unit) entries after V and ω: ``lateral_speed`` (if ``lateral``), the angles."""
        return self._measured_fields

    def measured(self, state: Any, lateral_speed: Value) -> list[Value]:
        """The observation's entries after V and ω: ᵐẏ (if ``lateral``) and the state's angles."""
        return [lateral_speed] * self.lateral + list(state[3:])

    def wheel_poses(self, state: Any, params: WheeledParams) -> list[tuple[float, float, float, float]]:
        """Per wheel, for drawing: (x [m], y [m]) of its contact point in the mobile frame, its plane's angle ψ [rad]
        and its radius [m]; passive castors at their table angle."""
        poses = []
        for wheel, beta in zip(self.table.wheels, self.wheel_angles(state), strict=True):
            beta, scale = float(beta), float(params.scale)
            x = scale * (wheel.ell * math.cos(wheel.alpha) + wheel.d * math.cos(wheel.alpha + beta))
            y = scale * (wheel.ell * math.sin(wheel.alpha) + wheel.d * math.sin(wheel.alpha + beta))
            poses.append((x, y, wheel.alpha + beta + wheel.gamma, scale * wheel.radius))
        return poses

    def _moves_sideways(self) -> bool:
        """Whether Σ(β_s) has a lateral entry (beyond round-off) at the table's angles or turned by 0.5, −1 rad."""
        for turn in (0.0, 0.5, -1.0):
            angles = [wheel.beta + turn * (wheel.kind == "steerable") for wheel in self.table.wheels]
            if any(abs(column[1]) > SIDEWAYS_TOLERANCE for column in kernel_columns(math, self.table, angles)):
                return True
        return False

    def check_steering_angle(self, value: Any, limit: float) -> tuple[float, ...]:
        """The reset option ``steering_angle``: one angle for every steerable wheel or one per
        wheel [rad], within the stops ±``limit``."""
        count = len(self.table.steerable)
        values = list(value) if isinstance(value, (tuple, list)) else [value] * count
        if len(values) != count:
            raise ValueError(
                f"the reset option steering_angle must be one angle or {count} (one per steerable wheel), got {value!r}"
            )
        return tuple(check_range("steering_angle", v, -limit, limit, "rad") for v in values)


_STATE_PREFIX = "WheeledState__"
_STATE_CLASSES: dict[tuple[str, ...], type] = {}


def state_class(angle_names: Sequence[str]) -> type:
    """The named tuple (x, y, theta, *angle_names) of a table robot's state, one class per field set.

    Its name spells its fields, so that pickle (vector envs in subprocesses, saved envs) finds
    it again through this module's ``__getattr__``.
    """
    key = tuple(angle_names)
    if key not in _STATE_CLASSES:
        cls = NamedTuple(_STATE_PREFIX + "__".join(key), [(n, Any) for n in ("x", "y", "theta", *key)])
        cls.__module__ = __name__
        angles = ", ".join(key) or "no angles"
        cls.__doc__ = f"State of a robot built from a wheel table: x, y [m], theta [rad], {angles} [rad]."
        _STATE_CLASSES[key] = cls
    return _STATE_CLASSES[key]


def __getattr__(name: str) -> Any:
    """``WheeledState__<angle>__<angle>...``: the state classes, made on demand (``state_class``)."""
    if name.startswith(_STATE_PREFIX):
        rest = name[len(_STATE_PREFIX) :]
        return state_class(tuple(rest.split("__")) if rest else ())
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def least_squares(xp: Any, matrix: Sequence[Sequence[Value]], targets: Sequence[Value]) -> list[Value]:
    """u minimising ‖A u − b‖ for A (n × k, k ≤ 3, n ≥ k) given as rows of values: A⁻¹ b if square,
    else (AᵀA)⁻¹ Aᵀ b; Cramer's rule, elementwise; u = 0 where the determinant is exactly 0."""
    size = len(matrix[0])
    if len(matrix) != size:
        columns = list(zip(*matrix, strict=True))
        targets = [dot(column, targets) for column in columns]
        matrix = [[dot(a, b) for b in columns] for a in columns]
    return _cramer(xp, matrix, targets)


def _cramer(xp: Any, m: Sequence[Sequence[Value]], b: Sequence[Value]) -> list[Value]:
    """The solution of the square system m u = b (k ≤ 3) by Cramer's rule."""
    size = len(m)
    if size == 1:
        det = m[0][0]
        numerators = [b[0]]
    elif size == 2:
        (a, c), (d, e) = m
        det = a * e - c * d
        numerators = [b[0] * e - c * b[1], a * b[1] - b[0] * d]
    else:
        det = _det3(m)
        numerators = [
            _det3([[b[r] if col == j else m[r][col] for col in range(3)] for r in range(3)]) for j in range(3)
        ]
    if isinstance(det, (int, float)):  # a constant matrix: stay in Python floats (no dtype of their own)
        return [numerator * (1.0 / det) if det != 0.0 else 0.0 * numerator for numerator in numerators]
    singular = det == 0.0
    safe = xp.where(singular, 1.0, det)
    return [xp.where(singular, 0.0, numerator / safe) for numerator in numerators]


def _det3(m: Sequence[Sequence[Value]]) -> Value:
    (a, b, c), (d, e, f), (g, h, i) = m
    return a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)


def twist_from_inputs(columns: Sequence[Sequence[Value]], inputs: Sequence[Value]) -> tuple[Value, Value, Value]:
    """ᵐξ̇ = Σ u_m [m/s, m/s, rad/s] from Σ's columns and the mobility inputs u_m."""
    return tuple(_combine([column[j] for column in columns], inputs) for j in range(3))


def dot(a: Sequence[Value], b: Sequence[Value]) -> Value:
    """Σ a_k b_k of two sequences of values (a wheel's row and a twist, elementwise)."""
    if len(a) == 3 == len(b):  # a wheel's row and a twist: the common case, unrolled
        return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
    return sum(x * y for x, y in zip(a, b, strict=True))


def _combine(coefficients: Sequence[Value], values: Sequence[Value]) -> Value:
    """Σ c_k v_k, skipping the constant coefficients 0 and not multiplying by a constant 1 (fewer array calls)."""
    total: Value = 0.0
    for c, v in zip(coefficients, values, strict=True):
        if isinstance(c, (int, float)) and not isinstance(c, bool):
            if c == 0.0:
                continue
            if c == 1.0:
                total = total + v
                continue
        total = total + c * v
    return total


# The named robots of the types the hand-written models lack, from their canonical tables.
TABLE_ROBOTS = {"omni": (3, 0), "steer_castor": (2, 1), "double_steer": (1, 2)}


def make_wheeled_robot(name: str, wheel_table: Any = None) -> WheeledRobot:
    """The robot ``name`` (a key of ``TABLE_ROBOTS``, or ``"wheeled"`` with ``wheel_table``, default Table 2.1;
    ``mobile_envs.task.make_robot`` refuses a table for the others)."""
    if name == "wheeled":
        table = CANONICAL_TABLES[(1, 1)]() if wheel_table is None else as_wheel_table(wheel_table)
        return WheeledRobot(table, "wheeled")
    return WheeledRobot(CANONICAL_TABLES[TABLE_ROBOTS[name]](), name)
