"""The named robots: the only place in ``mobile_envs`` that knows a robot's name.

Every robot is a wheel table (``mobile_envs.wheels.WheelTable``) run by one robot class
(``mobile_envs.robots.TableRobot``). A ``RobotSpec`` says, for one name, everything that is
not in the table itself:

- its env id (``mobile_envs/<EnvName>-v0``) and Campion type (δ_m, δ_s);
- its parameter set (a frozen dataclass of named fields with units and defaults:
  ``DiffDriveParams``, ``TricycleParams``, ``WheeledParams``) and the table as a function of
  those parameters (``table_of``);
- which lengths the controllers' model error ε scales (``model_error_fields``, docs/math.md
  "Model error": the wheel radius and the track) and which the true plant's ``plant_scale``
  scales (``scaled_fields``: all of them);
- the fields that bound its actuators (``drive_limit`` for every driven wheel,
  ``steering_limit`` for every steered one, ``steering_stop`` for the steerable wheels'
  stops) and the maximum rim speed its default wheel-speed bound stands for;
- the action names and state class a robot keeps from before the tables (the (2,0) and
  (1,1) robots'); the others derive theirs from the table.

``make_robot(name, wheel_table)`` builds the robot; ``spec(name)``, ``spec_for_id(env_id)``
and ``spec_of_params(params)`` look a spec up. The integrator a robot defaults to is not
here: it follows from the table's structure (``mobile_envs.robots``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from mobile_envs.params import DEFAULT_MAX_RIM_SPEED, DiffDriveParams, TricycleParams
from mobile_envs.validation import check_choice
from mobile_envs.wheels import CANONICAL_TABLES, WheelTable


@dataclass(frozen=True)
class RobotSpec:
    """What the project knows of a named robot besides its wheel table (module docstring).

    Attributes:
        name: the robot's name (``"diff_drive"``).
        env_name: the env id's stem (``"DiffDrive"``: id ``mobile_envs/DiffDrive-v0``).
        robot_type: Campion's (δ_m, δ_s) of its default table.
        params_class: the frozen dataclass of its parameters.
        table_of: its ``WheelTable`` from a params object with float fields (the canonical
            table for the table robots, whose lengths ``WheeledParams.scale`` multiplies).
        model_error_fields: the lengths ε scales in the controllers' nominal model.
        scaled_fields: the lengths ``plant_scale`` scales in the true plant (all of them).
        drive_limit: the field bounding every driven wheel's |φ̇| [rad/s].
        steering_limit: the field bounding every steered wheel's |β̇| [rad/s].
        steering_stop: the field of the steerable wheels' stops |β| [rad].
        max_rim_speed: the rim speed r |φ̇| [m/s] the default ``drive_limit`` allows.
        action_names: the action's names, or None for the table's (``wheel_speed_<i>``...).
        state_class: the state's named tuple, or None for the table's.
        user_table: whether the env takes a ``wheel_table`` keyword (``Wheeled-v0``).
    """

    name: str
    env_name: str
    robot_type: tuple[int, int]
    params_class: type
    table_of: Callable[[Any], WheelTable]
    model_error_fields: tuple[str, ...]
    scaled_fields: tuple[str, ...]
    drive_limit: str = "max_wheel_speed"
    steering_limit: str = "max_steering_rate"
    steering_stop: str = "max_steering_angle"
    max_rim_speed: float = DEFAULT_MAX_RIM_SPEED
    action_names: tuple[str, ...] | None = None
    state_class: Any = None
    user_table: bool = False

    @property
    def env_id(self) -> str:
        return f"mobile_envs/{self.env_name}-v0"


def _table_robot(name: str, env_name: str, robot_type: tuple[int, int], **kw: Any) -> RobotSpec:
    from mobile_envs.wheeled import WheeledParams

    return RobotSpec(name, env_name, robot_type, WheeledParams, _scaled_table, ("scale",), ("scale",), **kw)


def _scaled_table(params: Any) -> WheelTable:
    """A table robot's table at its ``scale``."""
    return params.table.scaled(params.scale)


def _specs() -> dict[str, RobotSpec]:
    from mobile_envs.robots import DiffDriveState, TricycleState

    specs = [
        RobotSpec(
            "diff_drive", "DiffDrive", (2, 0), DiffDriveParams, WheelTable.type_2_0,
            model_error_fields=("wheel_radius", "half_track"), scaled_fields=("wheel_radius", "half_track"),
            action_names=("right_wheel_speed", "left_wheel_speed"), state_class=DiffDriveState,
        ),
        RobotSpec(
            "tricycle", "Tricycle", (1, 1), TricycleParams, WheelTable.type_1_1,
            model_error_fields=("wheel_radius", "rear_half_axle"),
            scaled_fields=("wheel_radius", "wheelbase", "rear_half_axle"), drive_limit="max_drive_speed",
            action_names=("drive_wheel_speed", "steering_rate"), state_class=TricycleState,
        ),
        _table_robot("omni", "Omni", (3, 0)),
        _table_robot("steer_castor", "SteerCastor", (2, 1)),
        _table_robot("double_steer", "DoubleSteer", (1, 2)),
        _table_robot("wheeled", "Wheeled", (1, 1), user_table=True),
    ]  # fmt: skip
    return {spec.name: spec for spec in specs}


_SPECS: dict[str, RobotSpec] | None = None


def specs() -> dict[str, RobotSpec]:
    """Every named robot's spec, by name, in Campion's order of the env ids (the user's ``wheeled`` last)."""
    global _SPECS
    if _SPECS is None:
        _SPECS = _specs()
    return _SPECS


ROBOT_NAMES = ("diff_drive", "tricycle", "omni", "steer_castor", "double_steer", "wheeled")
"""Every robot name, in the order of the env ids."""
ROBOT_ENV_NAMES = {
    "diff_drive": "DiffDrive",
    "tricycle": "Tricycle",
    "omni": "Omni",
    "steer_castor": "SteerCastor",
    "double_steer": "DoubleSteer",
    "wheeled": "Wheeled",
}
ROBOT_ENV_IDS = {name: f"mobile_envs/{env_name}-v0" for name, env_name in ROBOT_ENV_NAMES.items()}
"""Env id of every robot name."""
ROBOT_TYPES = {"omni": (3, 0), "diff_drive": (2, 0), "steer_castor": (2, 1), "tricycle": (1, 1), "double_steer": (1, 2)}
"""Campion's type (δ_m, δ_s) of each named robot, in his order: one robot per type (``"wheeled"`` is the user's)."""
ENV_IDS = tuple(ROBOT_ENV_IDS.values())


def spec(name: str) -> RobotSpec:
    """The spec of robot ``name`` (a ValueError listing ``ROBOT_NAMES`` otherwise)."""
    check_choice("robot", name, ROBOT_NAMES)
    return specs()[name]


def spec_for_id(env_id: str) -> RobotSpec:
    """The spec of the robot of env id ``env_id``."""
    names = {env: name for name, env in ROBOT_ENV_IDS.items()}
    check_choice("env id", env_id, tuple(names))
    return specs()[names[env_id]]


def spec_of_params(params: Any) -> RobotSpec:
    """The spec whose parameter class ``params`` is (the first: the table robots share ``WheeledParams``)."""
    for item in specs().values():
        if isinstance(params, item.params_class):
            return item
    raise ValueError(f"params must be robot parameters of mobile_envs.registry's robots, got {type(params).__name__}")


def default_table(name: str, wheel_table: Any = None) -> WheelTable:
    """The table robot ``name`` runs: its canonical one, or ``wheel_table`` (``"wheeled"`` only, default Table 2.1)."""
    item = spec(name)
    if wheel_table is not None and not item.user_table:
        raise ValueError(f"wheel_table is a keyword of mobile_envs/Wheeled-v0, not of the {name} robot")
    if item.user_table and wheel_table is not None:
        from mobile_envs.wheeled import as_wheel_table

        return as_wheel_table(wheel_table)
    if item.params_class is DiffDriveParams or item.params_class is TricycleParams:
        return item.table_of(item.params_class())
    return CANONICAL_TABLES[item.robot_type]()


LEGACY_ROBOTS = ("diff_drive", "tricycle")
"""The robots that had hand-written models (their parameter classes and state classes are kept)."""

_ROBOTS: dict[str, Any] = {}


def make_robot(name: str, wheel_table: Any = None) -> Any:
    """The robot called ``name`` (``ROBOT_NAMES``); ``wheel_table`` only for ``"wheeled"``.

    Robots hold no state, so the canonical ones are made once and shared.
    """
    item = spec(name)
    if wheel_table is not None and not item.user_table:
        raise ValueError(f"wheel_table is a keyword of mobile_envs/Wheeled-v0, not of the {name} robot")
    if wheel_table is None and name in _ROBOTS:
        return _ROBOTS[name]
    from mobile_envs.robots import TableRobot
    from mobile_envs.wheeled import WheeledParams, WheeledRobot

    if item.params_class is WheeledParams:
        robot = WheeledRobot(default_table(name, wheel_table), name)
    else:
        robot = TableRobot(item)
    if wheel_table is None:
        _ROBOTS[name] = robot
    return robot


def legacy_robot_by_class_name(class_name: str) -> Any:
    """The robot a former class name stood for (``"DiffDrive"``, ``"Tricycle"``), or None."""
    for name in LEGACY_ROBOTS:
        if spec(name).env_name == class_name:
            return make_robot(name)
    return None


def table_robot_types() -> dict[str, tuple[int, int]]:
    """{name: type} of the named robots whose parameters are ``WheeledParams`` (not ``"wheeled"``)."""
    from mobile_envs.wheeled import WheeledParams

    return {n: s.robot_type for n, s in specs().items() if s.params_class is WheeledParams and not s.user_table}
