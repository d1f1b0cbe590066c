"""The two robots as pure, batch-first plant models: state layout, actuator limits, rates.

A robot object holds no state and no parameters: every method takes the batch of states
(N, k), the batch of actions (N, m) and the parameters, so the single env (N = 1), the vector
env and the controllers share one copy of the physics.
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from mobile_envs.kinematics import columns, diff_drive_dkm, posture_rates, tricycle_dkm
from mobile_envs.params import DiffDriveParams, TricycleParams

Array = np.ndarray


class DiffDrive:
    """Type (2,0). State (x [m], y [m], θ [rad]); action (φ̇1 right, φ̇2 left) [rad/s]."""

    name: ClassVar[str] = "diff_drive"
    params_class: ClassVar[type] = DiffDriveParams
    state_names: ClassVar[tuple[str, ...]] = ("x", "y", "theta")
    action_names: ClassVar[tuple[str, ...]] = ("right_wheel_speed", "left_wheel_speed")
    action_units: ClassVar[tuple[str, ...]] = ("rad/s", "rad/s")

    @staticmethod
    def action_high(params: DiffDriveParams) -> Array:
        """Upper actuator bounds (the lower ones are their negatives) [rad/s]."""
        return np.array([params.max_wheel_speed, params.max_wheel_speed], dtype=np.float64)

    @classmethod
    def saturate(cls, state: Array, action: Array, params: DiffDriveParams, dt: float) -> Array:
        """Clip each wheel speed to ±max_wheel_speed, as a motor would."""
        high = cls.action_high(params)
        return np.clip(action, -high, high)

    @staticmethod
    def velocities(state: Array, action: Array, params: DiffDriveParams) -> tuple[Array, Array]:
        """(V [m/s], ω [rad/s]) of O_m from the DKM."""
        return diff_drive_dkm(action, params)

    @classmethod
    def derivative(cls, state: Array, action: Array, params: DiffDriveParams) -> Array:
        """ξ̇ = (V cos θ, V sin θ, ω), shape (N, 3)."""
        speed, yaw_rate = cls.velocities(state, action, params)
        return posture_rates(state[:, 2], speed, yaw_rate)


class Tricycle:
    """Type (1,1). State (x, y [m], θ, β [rad]); action (φ̇3 drive, β̇ steering rate) [rad/s].

    The steering angle β is a state: the steering motor turns it at the commanded rate β̇
    until a stop at ±max_steering_angle. With the zero-order hold the rate is constant over
    a control period, so a command that would pass a stop is reduced to the rate that lands
    exactly on it at the end of the period (``saturate``); β then stays within the stops
    and is linear in time over every period, which keeps the integrator's accuracy.
    """

    name: ClassVar[str] = "tricycle"
    params_class: ClassVar[type] = TricycleParams
    state_names: ClassVar[tuple[str, ...]] = ("x", "y", "theta", "steering_angle")
    action_names: ClassVar[tuple[str, ...]] = ("drive_wheel_speed", "steering_rate")
    action_units: ClassVar[tuple[str, ...]] = ("rad/s", "rad/s")

    @staticmethod
    def action_high(params: TricycleParams) -> Array:
        """Upper actuator bounds (the lower ones are their negatives) [rad/s]."""
        return np.array([params.max_drive_speed, params.max_steering_rate], dtype=np.float64)

    @classmethod
    def saturate(cls, state: Array, action: Array, params: TricycleParams, dt: float) -> Array:
        """Clip to the actuator limits, then stop the steering at ±max_steering_angle."""
        high = cls.action_high(params)
        clipped = np.clip(action, -high, high)
        steering = state[:, 3]
        limit = params.max_steering_angle
        rate = np.clip(clipped[:, 1], (-limit - steering) / dt, (limit - steering) / dt)
        return columns(clipped[:, 0], rate)

    @staticmethod
    def velocities(state: Array, action: Array, params: TricycleParams) -> tuple[Array, Array]:
        """(V [m/s], ω [rad/s]) of O_m from the DKM at the state's steering angle."""
        return tricycle_dkm(action[:, 0], state[:, 3], params)

    @classmethod
    def derivative(cls, state: Array, action: Array, params: TricycleParams) -> Array:
        """ż = (V cos θ, V sin θ, V tan β / L, β̇), shape (N, 4) (report (2.14))."""
        speed, yaw_rate = cls.velocities(state, action, params)
        heading = state[:, 2]
        return columns(speed * np.cos(heading), speed * np.sin(heading), yaw_rate, action[:, 1])


ROBOTS: dict[str, type] = {robot.name: robot for robot in (DiffDrive, Tricycle)}
