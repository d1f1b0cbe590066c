"""mobile-envs: Gymnasium environments for benchmarking mobile-robot controllers.

Importing the package registers, each with a native vector entry point for ``gym.make_vec``:
``mobile_envs/DiffDrive-v0`` (2,0) and ``mobile_envs/Tricycle-v0`` (1,1), hand-written;
``mobile_envs/Omni-v0`` (3,0), ``mobile_envs/SteerCastor-v0`` (2,1) and
``mobile_envs/DoubleSteer-v0`` (1,2), built from their canonical wheel tables; and
``mobile_envs/Wheeled-v0``, the robot of any wheel table (``wheel_table=...``).
"""

from gymnasium.envs import registration as _registration

from mobile_envs.envs import (
    DiffDriveEnv,
    DiffDriveVectorEnv,
    DoubleSteerEnv,
    DoubleSteerVectorEnv,
    OmniEnv,
    OmniVectorEnv,
    SteerCastorEnv,
    SteerCastorVectorEnv,
    TricycleEnv,
    TricycleVectorEnv,
    WheeledEnv,
    WheeledVectorEnv,
)
from mobile_envs.observation import ObservationLayout
from mobile_envs.params import DiffDriveParams, TricycleParams
from mobile_envs.references import REFERENCES, Reference, ReferenceState, make_reference
from mobile_envs.registry import ENV_IDS, ROBOT_ENV_IDS, ROBOT_ENV_NAMES, ROBOT_TYPES
from mobile_envs.wheeled import WheeledParams
from mobile_envs.wheels import Wheel, WheelTable

__version__ = "0.1.0"

for _robot, _name in ROBOT_ENV_NAMES.items():
    if ROBOT_ENV_IDS[_robot] not in _registration.registry:
        _registration.register(
            id=ROBOT_ENV_IDS[_robot],
            entry_point=f"mobile_envs.envs:{_name}Env",
            vector_entry_point=f"mobile_envs.envs:{_name}VectorEnv",
        )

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
