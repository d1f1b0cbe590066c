"""The two robots as pure plant models, elementwise over an array namespace.

A robot class holds no state and no parameters: every method takes the namespace ``xp``,
the state (a named tuple of fields), the action (a tuple of the actuator commands) and the
parameters, and returns new values. The single env (Python floats), the vector env (numpy
arrays of shape (N,)), the JAX env and the controllers share this one copy of the physics.

Each period of ``dt`` seconds holds the action constant (zero-order hold). ``advance``
saturates nothing: ``saturate`` first turns the command into what the actuators deliver.
"""

from __future__ import annotations

from typing import Any, ClassVar, NamedTuple

from mobile_envs.integrators import euler_step, rk4_step
from mobile_envs.kinematics import diff_drive_dkm, sinc, tricycle_dkm, wrap_angle
from mobile_envs.params import DiffDriveParams, TricycleParams, make_params
from mobile_envs.validation import check_choice, check_range
from mobile_envs.wheels import WheelTable

Value = Any


class DiffDriveState(NamedTuple):
    """Posture of the (2,0) robot: O_m = (x, y) [m], heading θ [rad]."""

    x: Value
    y: Value
    theta: Value


class TricycleState(NamedTuple):
    """Configuration of the (1,1) robot: O_m = (x, y) [m], heading θ [rad], steering angle β [rad]."""

    x: Value
    y: Value
    theta: Value
    steering_angle: Value


class Robot:
    """What the task needs of a robot; ``DiffDrive`` and ``Tricycle`` fill it in, and
    ``mobile_envs.wheeled.WheeledRobot`` (an instance per wheel table) has the same interface."""

    name: ClassVar[str]
    table: ClassVar[WheelTable]  # its wheel table at the default parameters
    robot_type: ClassVar[tuple[int, int]]  # Campion's (δ_m, δ_s)
    params_class: ClassVar[type]
    State: ClassVar[type]
    action_names: ClassVar[tuple[str, ...]]
    action_units: ClassVar[tuple[str, ...]] = ("rad/s", "rad/s")
    n_actions: ClassVar[int] = 2
    integrators: ClassVar[tuple[str, ...]]
    scaled_fields: ClassVar[tuple[str, ...]]  # the lengths that plant_scale multiplies
    angle_names: ClassVar[tuple[str, ...]] = ()  # the state's fields after (x, y, θ), all angles [rad]
    lateral: ClassVar[bool] = False  # whether O_m can move sideways (an observed lateral_speed)
    slipping: ClassVar[tuple[bool, ...]]  # which actuators drive a wheel on the ground (wheel_slip)

    @classmethod
    def param_names(cls) -> tuple[str, ...]:
        """The keyword overrides an env takes for the robot (its parameter class's fields)."""
        return tuple(cls.params_class.__dataclass_fields__)

    @classmethod
    def make_params(cls, overrides: dict[str, Any]) -> Any:
        """The robot's parameters with keyword overrides (real numbers)."""
        return make_params(cls.params_class, overrides)

    @classmethod
    def measured_fields(cls) -> tuple[tuple[str, str], ...]:
        """The observation's (name, unit) entries after V and ω: the state's angles."""
        return tuple((name, "rad") for name in cls.angle_names)

    @classmethod
    def measured(cls, state: Any, lateral_speed: Value) -> list[Value]:
        """The values of ``measured_fields`` at ``state``."""
        return list(state[3:])

    @classmethod
    def initial_angles(cls, zero: Value, steering_angle: Any = None) -> tuple[Value, ...]:
        """The state's angles after a reset (the tricycle's β: ``steering_angle``, default 0)."""
        return tuple(zero + (0.0 if steering_angle is None else steering_angle) for _ in cls.angle_names)

    @classmethod
    def check_steering_angle(cls, value: Any, limit: float) -> float:
        """The reset option ``steering_angle`` [rad], within the stops ±``limit``."""
        return check_range("steering_angle", value, -limit, limit, "rad")

    @staticmethod
    def action_high(params: Any) -> tuple[float, ...]:
        """Upper actuator bounds (the lower ones are their negatives) [rad/s]."""
        raise NotImplementedError

    @classmethod
    def limit(cls, xp: Any, action: tuple, params: Any) -> tuple:
        """The command clipped to the actuator limits ±``action_high``."""
        return clip_actions(xp, action, cls.action_high(params))

    @classmethod
    def stop(cls, xp: Any, state: Any, rates: tuple, params: Any, dt: float) -> tuple:
        """The rates the mechanism lets through over the period (no stops: all of them)."""
        return rates

    @classmethod
    def saturate(cls, xp: Any, state: Any, action: tuple, params: Any, dt: float) -> tuple:
        """What the actuators deliver for the command ``action``: ``limit``, then ``stop``."""
        return cls.stop(xp, state, cls.limit(xp, action, params), params, dt)

    @staticmethod
    def velocities(xp: Any, state: Any, applied: tuple[Value, Value], params: Any) -> tuple[Value, Value]:
        """(V [m/s], ω [rad/s]) of O_m for the delivered action at ``state``."""
        raise NotImplementedError

    @classmethod
    def derivative(cls, xp: Any, state: Any, applied: tuple[Value, Value], params: Any) -> Any:
        """ż, a ``State`` of rates."""
        raise NotImplementedError

    @classmethod
    def check_integrator(cls, integrator: str) -> str:
        """``integrator`` if the robot has it (``integrators``), else a ValueError listing them."""
        return check_choice("integrator", integrator, cls.integrators)

    @classmethod
    def advance(cls, xp: Any, state: Any, applied: tuple[Value, Value], params: Any, dt: float, integrator: str) -> Any:
        """The state ``dt`` seconds later with the delivered action held, by ``integrator``; θ wrapped."""
        if integrator == "rk4":
            new = rk4_step(xp, cls.derivative, state, applied, params, dt)
        elif integrator == "euler":
            new = euler_step(xp, cls.derivative, state, applied, params, dt)
        else:
            return cls.closed_form_step(xp, state, applied, params, dt)
        return cls.State(new[0], new[1], wrap_angle(xp, new[2]), *new[3:])

    @classmethod
    def closed_form_step(cls, xp: Any, state: Any, applied: Any, params: Any, dt: float) -> Any:
        """The robot's own integrator (the first of ``integrators``), θ wrapped."""
        raise NotImplementedError


class DiffDrive(Robot):
    """Type (2,0). State (x [m], y [m], θ [rad]); action (φ̇1 right, φ̇2 left) [rad/s].

    Integrators: ``"exact"`` (default), ``"rk4"``, ``"euler"``. With the wheel speeds held
    over a period, V and ω are constant and O_m moves on a circular arc (docs/math.md):

        x⁺ = x + V dt sinc(ω dt / 2) cos(θ + ω dt / 2)
        y⁺ = y + V dt sinc(ω dt / 2) sin(θ + ω dt / 2),     θ⁺ = θ + ω dt

    with sinc(u) = sin(u)/u (1 at 0): exact for every ω, straight lines included.
    """

    name = "diff_drive"
    table = WheelTable.type_2_0()
    robot_type = (2, 0)
    params_class = DiffDriveParams
    State = DiffDriveState
    action_names = ("right_wheel_speed", "left_wheel_speed")
    integrators = ("exact", "rk4", "euler")
    scaled_fields = ("wheel_radius", "half_track")
    slipping = (True, True)

    @staticmethod
    def action_high(params: DiffDriveParams) -> tuple[float, float]:
        return params.max_wheel_speed, params.max_wheel_speed

    @staticmethod
    def velocities(xp: Any, state: Any, applied: tuple[Value, Value], params: Any) -> tuple[Value, Value]:
        return diff_drive_dkm(applied[0], applied[1], params)

    @classmethod
    def derivative(cls, xp: Any, state: DiffDriveState, applied: Any, params: Any) -> DiffDriveState:
        """ξ̇ = (V cos θ, V sin θ, ω)."""
        speed, yaw_rate = diff_drive_dkm(applied[0], applied[1], params)
        return DiffDriveState(speed * xp.cos(state.theta), speed * xp.sin(state.theta), yaw_rate)

    @classmethod
    def closed_form_step(cls, xp: Any, state: DiffDriveState, applied: Any, params: Any, dt: float) -> DiffDriveState:
        """``"exact"``: the arc of the class docstring."""
        speed, yaw_rate = diff_drive_dkm(applied[0], applied[1], params)
        half = (0.5 * dt) * yaw_rate
        chord = (speed * dt) * sinc(xp, half)
        middle = state.theta + half
        x, y = state.x + chord * xp.cos(middle), state.y + chord * xp.sin(middle)
        return DiffDriveState(x, y, wrap_angle(xp, state.theta + 2.0 * half))


class Tricycle(Robot):
    """Type (1,1). State (x, y [m], θ, β [rad]); action (φ̇3 drive, β̇ steering rate) [rad/s].

    The steering angle β is a state: the steering motor turns it at the commanded rate β̇
    until a stop at ±max_steering_angle. With the zero-order hold the rate is constant over
    a period, so a command that would pass a stop is reduced to the rate that lands exactly
    on it at the end of the period (``saturate``); β then stays within the stops and is
    linear in time over every period, which keeps the integrator's accuracy.

    Integrators: ``"simpson"`` (default), ``"rk4"``, ``"euler"``. With φ̇3 = w and β̇ = u held
    over the period, β and θ have closed forms (docs/math.md), V = r w cos β, and

        β(t) = β0 + u t,    θ(t) = θ0 + (r w t / L) sin(β0 + u t / 2) sinc(u t / 2),

    (sinc(a) = sin(a)/a: no 1/u, exact at u = 0), but x and y do not (Fresnel-type
    integrals). ``"simpson"`` keeps β and θ exact and integrates ẋ = V cos θ, ẏ = V sin θ by
    Simpson's rule on the nodes t = 0, dt/2, dt, a local error O(dt⁵) like RK4's, with 10
    sines and cosines where RK4 needs 16; the angles at the nodes come from products of the
    sines and cosines of β0 and u dt / 4.
    """

    name = "tricycle"
    table = WheelTable.type_1_1()
    robot_type = (1, 1)
    params_class = TricycleParams
    State = TricycleState
    action_names = ("drive_wheel_speed", "steering_rate")
    integrators = ("simpson", "rk4", "euler")
    scaled_fields = ("wheel_radius", "wheelbase", "rear_half_axle")
    angle_names = ("steering_angle",)
    slipping = (True, False)

    @staticmethod
    def action_high(params: TricycleParams) -> tuple[float, float]:
        return params.max_drive_speed, params.max_steering_rate

    @classmethod
    def stop(cls, xp: Any, state: Any, rates: tuple[Value, Value], params: Any, dt: float) -> tuple[Value, Value]:
        """The steering rate reduced to land on ±max_steering_angle rather than pass it."""
        drive, rate = rates
        return drive, steering_rate_to_stop(xp, rate, state.steering_angle, params.max_steering_angle, dt)

    @staticmethod
    def velocities(xp: Any, state: Any, applied: tuple[Value, Value], params: Any) -> tuple[Value, Value]:
        """(V, ω) from the DKM at the state's steering angle."""
        return tricycle_dkm(xp, applied[0], state.steering_angle, params)

    @classmethod
    def derivative(cls, xp: Any, state: TricycleState, applied: Any, params: Any) -> TricycleState:
        """ż = (V cos θ, V sin θ, V tan β / L, β̇) (report (2.14))."""
        speed, yaw_rate = tricycle_dkm(xp, applied[0], state.steering_angle, params)
        return TricycleState(speed * xp.cos(state.theta), speed * xp.sin(state.theta), yaw_rate, applied[1])

    @classmethod
    def closed_form_step(cls, xp: Any, state: TricycleState, applied: Any, params: Any, dt: float) -> TricycleState:
        """``"simpson"``: exact β and θ, Simpson's rule for x and y (class docstring)."""
        drive, rate = applied
        turn = params.wheel_radius * drive / params.wheelbase  # r w / L [rad/s]
        quarter = (0.25 * dt) * rate  # u dt / 4
        cos0, sin0 = xp.cos(state.steering_angle), xp.sin(state.steering_angle)
        cos4, sin4 = xp.cos(quarter), xp.sin(quarter)
        cos2, sin2 = cos4 * cos4 - sin4 * sin4, 2.0 * sin4 * cos4  # of u dt / 2
        zero = quarter == 0.0  # sinc(a) = (sin a + [a = 0]) / (a + [a = 0]), as kinematics.sinc
        sinc4 = (sin4 + zero) / (quarter + zero)
        sinc2 = (sin2 + zero) / (2.0 * quarter + zero)
        cos_mid, sin_mid = cos0 * cos2 - sin0 * sin2, sin0 * cos2 + cos0 * sin2  # β(dt/2)
        cos_end = cos_mid * cos2 - sin_mid * sin2  # β(dt)
        theta_mid = state.theta + (0.5 * dt) * turn * (sin0 * cos4 + cos0 * sin4) * sinc4
        theta_end = state.theta + dt * turn * sin_mid * sinc2
        rim = params.wheel_radius * drive  # V = r w cos β
        speeds = (rim * cos0, 4.0 * rim * cos_mid, rim * cos_end)  # Simpson's weights 1, 4, 1
        headings = (state.theta, theta_mid, theta_end)
        sixth = dt / 6.0
        x = state.x + sixth * sum(v * xp.cos(a) for v, a in zip(speeds, headings, strict=True))
        y = state.y + sixth * sum(v * xp.sin(a) for v, a in zip(speeds, headings, strict=True))
        return TricycleState(x, y, wrap_angle(xp, theta_end), state.steering_angle + dt * rate)


def clip_actions(xp: Any, action: tuple, high: tuple) -> tuple:
    """Each actuator's command clipped to ±its bound."""
    if len(action) == 2:  # the hand-written robots: unrolled (the single env's step is a few µs)
        return xp.clip(action[0], -high[0], high[0]), xp.clip(action[1], -high[1], high[1])
    return tuple(xp.clip(value, -bound, bound) for value, bound in zip(action, high, strict=True))


def any_changed(before: tuple, after: tuple) -> Value:
    """Whether any actuator's value differs (elementwise, a bool of the values' shape)."""
    if len(before) == 2:  # unrolled, as clip_actions
        return (before[0] != after[0]) | (before[1] != after[1])
    changed = before[0] != after[0]
    for old, new in zip(before[1:], after[1:], strict=True):
        changed = changed | (old != new)
    return changed


def steering_rate_to_stop(xp: Any, rate: Value, steering_angle: Value, limit: Value, dt: float) -> Value:
    """β̇ reduced so that β + β̇ dt stays within ±limit: clip(β̇, (−limit − β)/dt, (limit − β)/dt)."""
    return xp.clip(rate, (-limit - steering_angle) / dt, (limit - steering_angle) / dt)


ROBOTS: dict[str, type[Robot]] = {robot.name: robot for robot in (DiffDrive, Tricycle)}
"""The hand-written robots; ``mobile_envs.wheeled`` builds the others from wheel tables."""
