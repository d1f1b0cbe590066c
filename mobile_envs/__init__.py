"""mobile-envs: Gymnasium environments for benchmarking mobile-robot controllers.

Importing the package registers ``mobile_envs/DiffDrive-v0`` and ``mobile_envs/Tricycle-v0``
(each with a native vector entry point for ``gym.make_vec``).
"""

from gymnasium.envs.registration import register, registry

from mobile_envs.envs import DiffDriveEnv, DiffDriveVectorEnv, TricycleEnv, TricycleVectorEnv
from mobile_envs.observation import ObservationLayout
from mobile_envs.params import DiffDriveParams, TricycleParams
from mobile_envs.references import REFERENCES, Reference, ReferenceState, make_reference

__version__ = "0.1.0"

ROBOT_ENV_IDS = {"diff_drive": "mobile_envs/DiffDrive-v0", "tricycle": "mobile_envs/Tricycle-v0"}
ENV_IDS = tuple(ROBOT_ENV_IDS.values())

for _id, _single, _vector in zip(
    ENV_IDS,
    ("mobile_envs.envs:DiffDriveEnv", "mobile_envs.envs:TricycleEnv"),
    ("mobile_envs.envs:DiffDriveVectorEnv", "mobile_envs.envs:TricycleVectorEnv"),
    strict=True,
):
    if _id not in registry:
        register(id=_id, entry_point=_single, vector_entry_point=_vector)

__all__ = [
    "ENV_IDS",
    "REFERENCES",
    "ROBOT_ENV_IDS",
    "DiffDriveEnv",
    "DiffDriveParams",
    "DiffDriveVectorEnv",
    "ObservationLayout",
    "Reference",
    "ReferenceState",
    "TricycleEnv",
    "TricycleParams",
    "TricycleVectorEnv",
    "make_reference",
]
