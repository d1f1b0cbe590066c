"""The table robots' parameters (``WheeledParams``) and ``WheeledRobot``, the robot of any wheel table.

Every robot is a ``mobile_envs.robots.TableRobot``; ``WheeledRobot(table)`` is the one whose
parameters are ``WheeledParams`` (the Omni-v0, SteerCastor-v0, DoubleSteer-v0 and Wheeled-v0
robots): ``WheeledRobot(table, name)`` is the ``TableRobot`` of the registry entry ``name`` with
any ``table`` and ``WheeledParams(table)`` (pickled by its table). It adds nothing to the model.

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

**Integrators** (``mobile_envs.robots``): ``"exact"`` for a constant twist, ``"simpson"`` for
Table 2.1's structure, ``"gauss"`` for other steerable wheels without a simulated castor,
``"dopri5"`` (error-controlled per row) with one, ``"rk4"`` and ``"euler"`` on request; the
default chosen from the table.

**Parameters** ``WheeledParams``: the table, one ``scale`` of all its lengths (ℓ, d, r; the
nominal model's error and the true plant's size act on it), and the actuator limits.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from mobile_envs.params import DEFAULT_MAX_RIM_SPEED, _field, _validate
from mobile_envs.robots import TableRobot, state_class
from mobile_envs.wheels import Wheel, WheelTable, _cramer, _det3, dot, least_squares, twist_from_inputs

__all__ = [
    "WheeledParams",
    "WheeledRobot",
    "as_wheel_table",
    "dot",
    "least_squares",
    "make_wheeled_robot",
    "state_class",
    "twist_from_inputs",
]
_ = (_cramer, _det3)  # re-exported for the tests of the solve


@dataclass(frozen=True)
class WheeledParams:
    """Parameters of a robot built from a wheel table.

    Attributes:
        table: the robot's ``WheelTable`` (static: its structure sets the state and the action).
        scale: every length of the table (ℓ, d, r) × this [1]; 1 is the table as given.
        max_wheel_speed: bound on the driven wheels' |φ̇| [rad/s]; default (None) the rate at which the
            smallest driven wheel's rim moves at ``DEFAULT_MAX_RIM_SPEED`` = 3 m/s.
        max_steering_rate: bound on the steered wheels' |β̇| [rad/s].
        max_steering_angle: the steerable wheels' stops, |β| ≤ this, in (0, π) [rad].
    """

    table: WheelTable
    scale: float = _field(1.0, "1")
    max_wheel_speed: float = _field(None, "rad/s")  # type: ignore[assignment]
    max_steering_rate: float = _field(40.0, "rad/s")
    max_steering_angle: float = _field(1.4, "rad")

    def __post_init__(self) -> None:
        if not isinstance(self.table, WheelTable):
            raise ValueError(f"table must be a mobile_envs.wheels.WheelTable, got {type(self.table).__name__}")
        if self.max_wheel_speed is None:
            smallest = min(self.table.wheels[i].radius for i in self.table.driven)
            object.__setattr__(self, "max_wheel_speed", DEFAULT_MAX_RIM_SPEED / (smallest * float(self.scale)))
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


class WheeledRobot(TableRobot):
    """The robot of a wheel table with ``WheeledParams`` (module docstring).

    Args:
        table: the ``WheelTable``.
        name: the robot's name (``"omni"``, ``"steer_castor"``, ``"double_steer"``, ``"wheeled"``).
    """

    def __init__(self, table: WheelTable, name: str = "wheeled") -> None:
        from mobile_envs import registry

        super().__init__(registry.spec(name), table, WheeledParams(table))

    def __reduce__(self) -> tuple:
        return WheeledRobot, (self.table, self.name)


def __getattr__(name: str) -> Any:
    """``WheeledState__<angle>__<angle>...``: the state classes, made on demand (``state_class``)."""
    if name.startswith("__"):
        raise AttributeError(name)
    prefix = "WheeledState__"
    if name.startswith(prefix):
        rest = name[len(prefix) :]
        return state_class(tuple(rest.split("__")) if rest else ())
    if name == "TABLE_ROBOTS":
        from mobile_envs import registry

        return registry.table_robot_types()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def make_wheeled_robot(name: str, wheel_table: Any = None) -> TableRobot:
    """The robot ``name`` (``mobile_envs.registry.make_robot``)."""
    from mobile_envs import registry

    return registry.make_robot(name, wheel_table)
