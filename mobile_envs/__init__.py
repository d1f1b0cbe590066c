"""mobile-envs: Gymnasium environments for benchmarking mobile-robot controllers.

Importing the package registers, each with a native vector entry point for ``gym.make_vec``:
``mobile_envs/DiffDrive-v0`` (2,0) and ``mobile_envs/Tricycle-v0`` (1,1), hand-written;
``mobile_envs/Omni-v0`` (3,0), ``mobile_envs/SteerCastor-v0`` (2,1) and
``mobile_envs/DoubleSteer-v0`` (1,2), built from their canonical wheel tables; and
``mobile_envs/Wheeled-v0``, the robot of any wheel table (``wheel_table=...``).
"""

from gymnasium.envs.registration import register, registry

from mobile_envs.envs import TrackingEnv, TrackingVectorEnv
from mobile_envs.observation import ObservationLayout
from mobile_envs.params import DiffDriveParams, TricycleParams
from mobile_envs.references import REFERENCES, Reference, ReferenceState, make_reference
from mobile_envs.wheeled import WheeledParams
from mobile_envs.wheels import Wheel, WheelTable

__version__ = "0.1.0"

_ENV_CLASSES = {
    "diff_drive": "DiffDrive",
    "tricycle": "Tricycle",
    "omni": "Omni",
    "steer_castor": "SteerCastor",
    "double_steer": "DoubleSteer",
    "wheeled": "Wheeled",
}
ROBOT_ENV_IDS = {robot: f"mobile_envs/{name}-v0" for robot, name in _ENV_CLASSES.items()}
ROBOT_TYPES = {"omni": (3, 0), "diff_drive": (2, 0), "steer_castor": (2, 1), "tricycle": (1, 1), "double_steer": (1, 2)}
"""Campion's type (δ_m, δ_s) of each named robot, in his order: one robot per type (``"wheeled"`` is the user's)."""
ENV_IDS = tuple(ROBOT_ENV_IDS.values())

for _robot, _id in ROBOT_ENV_IDS.items():
    if _id not in registry:
        register(
            id=_id,
            entry_point="mobile_envs.envs:TrackingEnv",
            vector_entry_point="mobile_envs.envs:TrackingVectorEnv",
            kwargs={"robot": _robot},
        )


def __getattr__(name: str) -> type:
    """The per-robot aliases of ``mobile_envs.envs`` (``DiffDriveEnv``, ...), made on first use."""
    from mobile_envs import envs

    return getattr(envs, name)


__all__ = [
    "ENV_IDS",
    "REFERENCES",
    "ROBOT_ENV_IDS",
    "ROBOT_TYPES",
    "DiffDriveEnv",
    "DiffDriveParams",
    "DiffDriveVectorEnv",
    "DoubleSteerEnv",
    "DoubleSteerVectorEnv",
    "ObservationLayout",
    "OmniEnv",
    "OmniVectorEnv",
    "Reference",
    "ReferenceState",
    "SteerCastorEnv",
    "SteerCastorVectorEnv",
    "TrackingEnv",
    "TrackingVectorEnv",
    "TricycleEnv",
    "TricycleParams",
    "TricycleVectorEnv",
    "Wheel",
    "WheelTable",
    "WheeledEnv",
    "WheeledParams",
    "WheeledVectorEnv",
    "make_reference",
]
