"""The observation's layout: one flat vector in the robot frame, readable by name.

Every vector quantity is expressed in the mobile frame, R(θ)ᵀ v, so the observation does
not depend on where the reference lies in the world. ``e`` = R(θ)ᵀ (h^d − O_m) is the
position error of O_m, e_θ = θ^d − θ the heading error (wrapped to (−π, π]).

====  =========================  =======  ============================================
Num   Name                       Unit     Meaning
====  =========================  =======  ============================================
0     position_error_x           m        e_x, reference ahead of O_m when > 0
1     position_error_y           m        e_y, reference to the left when > 0
2     heading_error_sin          –        sin e_θ
3     heading_error_cos          –        cos e_θ
4     reference_velocity_x       m/s      R(θ)ᵀ ḣ^d, x
5     reference_velocity_y       m/s      R(θ)ᵀ ḣ^d, y
6     reference_acceleration_x   m/s²     R(θ)ᵀ ḧ^d, x
7     reference_acceleration_y   m/s²     R(θ)ᵀ ḧ^d, y
8     reference_speed            m/s      V^d
9     reference_yaw_rate         rad/s    ω^d
10    speed                      m/s      V of O_m, measured
11    yaw_rate                   rad/s    ω, measured
12    steering_angle             rad      β (tricycle only), measured
====  =========================  =======  ============================================

A robot built from a wheel table (``mobile_envs.wheeled``) has, after ``yaw_rate``:
``lateral_speed`` [m/s] (ᵐẏ of O_m, if the robot can move sideways), then its state's angles
[rad]: ``steering_angle`` (one steerable wheel) or ``steering_angle_<i>`` (wheel i of the
table), and ``castor_angle_<i>`` for each driven or steered castor. The (1,1) Table 2.1
robot's observation is the tricycle's, entry for entry.

Two options add entries after these (both off by default, so the observation above, and the
agents trained on it, are unchanged):

- ``previous_action=True``: the last command the policy sent, ``previous_<action name>``
  [rad/s] (a policy that must adapt to a lagging or delayed plant needs its own history);
- ``reference_preview``: for each look-ahead time τ [s], the reference at t + τ seen from the
  robot now: ``preview_x_<τ>s``, ``preview_y_<τ>s`` = R(θ)ᵀ (h^d(t + τ) − O_m) [m] and
  ``preview_heading_sin_<τ>s``, ``preview_heading_cos_<τ>s`` of θ^d(t + τ) − θ.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

Array = np.ndarray

COMMON_FIELDS: tuple[tuple[str, str], ...] = (
    ("position_error_x", "m"),
    ("position_error_y", "m"),
    ("heading_error_sin", "1"),
    ("heading_error_cos", "1"),
    ("reference_velocity_x", "m/s"),
    ("reference_velocity_y", "m/s"),
    ("reference_acceleration_x", "m/s^2"),
    ("reference_acceleration_y", "m/s^2"),
    ("reference_speed", "m/s"),
    ("reference_yaw_rate", "rad/s"),
    ("speed", "m/s"),
    ("yaw_rate", "rad/s"),
)


class ObservationLayout:
    """Names and units of a robot's observation entries, and access by name.

    Args:
        robot: a robot name (``mobile_envs.registry.ROBOT_NAMES``) or a robot object: what it
            measures and its action's names.
        previous_action: add the last command (see the module docstring).
        preview_times: the look-ahead times τ [s] of the reference preview (none by default).

    >>> layout = ObservationLayout("diff_drive")
    >>> layout.index("speed")
    10
    """

    def __init__(self, robot: Any, previous_action: bool = False, preview_times: Sequence[float] = ()) -> None:
        if isinstance(robot, str):
            from mobile_envs.registry import ROBOT_NAMES, make_robot

            if robot not in ROBOT_NAMES:
                raise ValueError(f"robot must be one of {sorted(ROBOT_NAMES)} or a robot object, got {robot!r}")
            robot = make_robot(robot)
        self.robot = robot.name
        self.previous_action = bool(previous_action)
        self.preview_times = tuple(float(t) for t in preview_times)
        fields = [*COMMON_FIELDS, *robot.measured_fields()]
        if self.previous_action:
            fields += [(f"previous_{name}", "rad/s") for name in robot.action_names]
        for t in self.preview_times:
            fields += [(f"preview_x_{t:g}s", "m"), (f"preview_y_{t:g}s", "m"), (f"preview_heading_sin_{t:g}s", "1"),
                       (f"preview_heading_cos_{t:g}s", "1")]  # fmt: skip
        self.names: tuple[str, ...] = tuple(name for name, _ in fields)
        self.units: tuple[str, ...] = tuple(unit for _, unit in fields)
        self._index = {name: i for i, name in enumerate(self.names)}

    @property
    def unit_entries(self) -> tuple[int, ...]:
        """Indices of the entries bounded by ±1 (sines and cosines)."""
        return tuple(i for i, unit in enumerate(self.units) if unit == "1")

    def __len__(self) -> int:
        return len(self.names)

    def index(self, name: str) -> int:
        """Position of the entry called ``name``."""
        if name not in self._index:
            raise ValueError(f"observation has no entry {name!r}; entries are {list(self.names)}")
        return self._index[name]

    def unpack(self, observation: Array) -> dict[str, Array]:
        """Entries by name from an observation of shape (k,) or a batch (N, k), as float64."""
        obs = np.asarray(observation, dtype=np.float64)
        if obs.shape[-1:] != (len(self),) or obs.ndim not in (1, 2):
            raise ValueError(
                f"observation must have shape ({len(self)},) or (N, {len(self)}) for the {self.robot} robot, "
                f"got {obs.shape}"
            )
        return {name: obs[..., i] for i, name in enumerate(self.names)}

    def heading_error(self, observation: Array) -> Array:
        """e_θ = atan2(sin e_θ, cos e_θ) [rad] from the observation."""
        fields = self.unpack(observation)
        return np.arctan2(fields["heading_error_sin"], fields["heading_error_cos"])

    def pack(self, **fields: Array) -> Array:
        """The (N, k) float32 observation from entries given by name (all are required)."""
        missing = sorted(set(self.names) - set(fields))
        extra = sorted(set(fields) - set(self.names))
        if missing or extra:
            raise ValueError(f"pack needs exactly {list(self.names)}; missing {missing}, unknown {extra}")
        return pack_rows([fields[name] for name in self.names])


def pack_rows(entries: Sequence[Array]) -> Array:
    """The (N, k) float32 observation from its k entries, each of shape (N,) (or a constant).

    Filled entry by entry into a (k, N) array (contiguous writes), then transposed once.
    """
    rows = np.empty((len(entries), len(entries[0])), dtype=np.float32)
    for i, entry in enumerate(entries):
        rows[i] = entry
    return np.ascontiguousarray(rows.T)
