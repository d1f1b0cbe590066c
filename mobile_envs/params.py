"""Robot parameters: frozen, validated dataclasses in SI units.

A field holds a float for one robot, or an array of shape (N,) for a batch of robots that
differ only in that parameter (the vector env's nominal parameters when the model error is
drawn per sub-env). The kinematic functions broadcast either form.

The default sizes are those suggested in docs/math.md (the report gives none). The default
actuator limits are a maximum rim speed r |φ̇| of ``DEFAULT_MAX_RIM_SPEED`` = 3 m/s for every
robot (a fast research platform; 3× the report's 1 m/s seed circle, so that a law has room to
correct an error), i.e. 60 rad/s on the (2,0) robot's 0.05 m wheels and 30 rad/s on the
tricycle's 0.1 m wheel (docs/math.md, "Actuator limits"); the ``actuator-saturation``
benchmark scenario lowers them.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, TypeVar

import numpy as np

from mobile_envs.validation import check_finite, check_known_keys

P = TypeVar("P", "DiffDriveParams", "TricycleParams")

DEFAULT_MAX_RIM_SPEED = 3.0
"""The rim speed r |φ̇| [m/s] every robot's default wheel-speed bound allows (module docstring)."""


def _validate(params: Any, upper: dict[str, float] | None = None, skip: tuple[str, ...] = ()) -> None:
    upper = upper or {}
    for field in dataclasses.fields(params):
        if field.name in skip:
            continue
        value = getattr(params, field.name)
        if isinstance(value, (bool, np.bool_, str, bytes)):
            raise ValueError(f"{field.name} must be a number [{field.metadata.get('unit', '')}], got {value!r}")
        array = np.asarray(value, dtype=np.float64)
        unit = field.metadata.get("unit", "")
        high = upper.get(field.name, math.inf)
        bound = f"in (0, {high:g}) {unit}" if math.isfinite(high) else f"> 0 {unit}"
        if array.ndim > 1 or not np.all(np.isfinite(array)) or not np.all(array > 0):
            raise ValueError(f"{field.name} must be {bound}, got {value!r}")
        if not np.all(array < high):
            raise ValueError(f"{field.name} must be {bound}, got {value!r}")
        object.__setattr__(params, field.name, float(array) if array.ndim == 0 else array)


def _field(default: float, unit: str) -> Any:
    return dataclasses.field(default=default, metadata={"unit": unit})


@dataclass(frozen=True)
class DiffDriveParams:
    """Type (2,0) differential-drive robot.

    Attributes:
        wheel_radius: r [m].
        half_track: L, half the distance between the two fixed wheels (l = 2L) [m].
        max_wheel_speed: bound on |φ̇1|, |φ̇2| [rad/s].
    """

    wheel_radius: float = _field(0.05, "m")
    half_track: float = _field(0.2, "m")
    max_wheel_speed: float = _field(DEFAULT_MAX_RIM_SPEED / 0.05, "rad/s")  # 60 rad/s: 3 m/s at r = 0.05 m

    def __post_init__(self) -> None:
        _validate(self)


@dataclass(frozen=True)
class TricycleParams:
    """Type (1,1) tricycle: one front wheel, driven and steered; two passive rear wheels.

    Attributes:
        wheel_radius: r of the steerable front wheel [m].
        wheelbase: L, distance from O_m (middle of the rear axle) to the front wheel [m].
        rear_half_axle: a, distance of each rear wheel from O_m [m].
        max_drive_speed: bound on |φ̇3| [rad/s].
        max_steering_angle: the steering stops, |β| <= this, below π/2 [rad].
        max_steering_rate: bound on |β̇| [rad/s].
    """

    wheel_radius: float = _field(0.1, "m")
    wheelbase: float = _field(0.4, "m")
    rear_half_axle: float = _field(0.2, "m")
    max_drive_speed: float = _field(DEFAULT_MAX_RIM_SPEED / 0.1, "rad/s")  # 30 rad/s: 3 m/s at r = 0.1 m
    max_steering_angle: float = _field(1.4, "rad")
    max_steering_rate: float = _field(40.0, "rad/s")

    def __post_init__(self) -> None:
        _validate(self, upper={"max_steering_angle": math.pi / 2})


def params_class(robot: str) -> type:
    """The parameter class of a robot name (``mobile_envs.registry.ROBOT_NAMES``)."""
    from mobile_envs.registry import spec

    return spec(robot).params_class


def make_params(cls: type[P], overrides: dict[str, Any], skip: tuple[str, ...] = ()) -> P:
    """Build ``cls`` from keyword overrides (one robot: every value a real number but the ``skip`` fields),
    refusing unknown keys."""
    check_known_keys(f"{cls.__name__} parameters", overrides, [f.name for f in dataclasses.fields(cls)])
    for name, value in overrides.items():
        if name in skip:
            continue
        unit = cls.__dataclass_fields__[name].metadata.get("unit", "")
        check_finite(name, value, unit)
    return cls(**overrides)


def with_model_error(params: P, model_error: Any) -> P:
    """The controller's nominal parameters: the lengths ε scales (wheel radius and track) times (1 + model_error).

    docs/math.md, "Model error": the report's "+10 % error in the IKM" means the IKM's wheel
    radius and track are 10 % larger than the real robot's. Which fields those are is the
    robot's (``mobile_envs.registry.RobotSpec.model_error_fields``). ``model_error`` may be an
    array of shape (N,) (one error per robot), which gives array-valued fields, or a JAX value
    (inside ``jit`` the fields are not validated again: the JAX env validated its inputs).
    """
    from mobile_envs.registry import spec_of_params

    names = spec_of_params(params).model_error_fields
    if not isinstance(model_error, (int, float, np.ndarray, np.number)):  # a JAX array or tracer
        return replace_unchecked(params, {name: getattr(params, name) * (1.0 + model_error) for name in names})
    factor = 1.0 + np.asarray(model_error, dtype=np.float64)
    return dataclasses.replace(params, **{name: getattr(params, name) * factor for name in names})


def replace_unchecked(params: P, changes: dict[str, Any]) -> P:
    """``params`` with ``changes``, without ``__post_init__``'s checks (for values traced by JAX)."""
    out = object.__new__(type(params))
    for field in dataclasses.fields(params):
        object.__setattr__(out, field.name, changes.get(field.name, getattr(params, field.name)))
    return out


_PYTREES_REGISTERED: set[type] = set()


def register_jax_pytrees(*classes: type) -> None:
    """Make robot parameter dataclasses JAX pytrees (leaves: their numeric fields, no re-validation on
    unflatten; a ``WheeledParams``' table is static auxiliary data), so JAX can vmap over a parameter.

    Called with no argument: every class of ``mobile_envs.registry``. Idempotent. It runs when
    ``mobile_envs.robots`` is imported after JAX, and whenever a robot's ``nominal_params`` or
    ``true_params`` is given a JAX value (``TableRobot``): JAX stays an optional extra.
    """
    import jax

    if not classes:
        from mobile_envs.registry import specs

        classes = tuple(dict.fromkeys(item.params_class for item in specs().values()))
    for cls in classes:
        if cls in _PYTREES_REGISTERED:
            continue
        names = tuple(field.name for field in dataclasses.fields(cls) if field.name != "table")

        def flatten(params: Any, names: tuple[str, ...] = names) -> tuple[list[Any], Any]:
            return [getattr(params, name) for name in names], getattr(params, "table", None)

        def unflatten(table: Any, children: Any, cls: type = cls, names: tuple[str, ...] = names) -> Any:
            out = object.__new__(cls)
            if table is not None:
                object.__setattr__(out, "table", table)
            for name, value in zip(names, children, strict=True):
                object.__setattr__(out, name, value)
            return out

        try:
            jax.tree_util.register_pytree_node(cls, flatten, unflatten)
        except ValueError:  # already registered (by mobile_envs.jax_env, or a reload)
            pass
        _PYTREES_REGISTERED.add(cls)

