"""What every learned policy's ``predict`` shares, in numpy only (no SB3 or torch import): its input batch and its
output's units.

A policy acts in [−1, 1]^m; the env takes physical commands u = action_scale ⊙ clip(a, −1, 1) [rad/s]
(``physical_action``), one half-range per actuator (``action_scale`` of the training config and of the saved agent).
"""

from __future__ import annotations

from typing import Any

import numpy as np


def observation_batch(observation: Any, size: int, dtype: Any) -> np.ndarray:
    """``observation`` of shape (size,) or (N, size) as an (N, size) array of ``dtype`` (a policy's ``predict`` input).

    ValueError naming both shapes for any other shape."""
    obs = np.asarray(observation, dtype=dtype)
    if obs.shape[-1:] != (size,) or obs.ndim not in (1, 2):
        raise ValueError(f"observation must have shape ({size},) or (N, {size}), got {obs.shape}")
    return obs.reshape(-1, size)


def physical_action(normalized_action: np.ndarray, action_scale: np.ndarray) -> np.ndarray:
    """u = action_scale ⊙ clip(a, −1, 1): the policy's action a in [−1, 1] in physical units [rad/s]."""
    return np.asarray(action_scale) * np.clip(normalized_action, -1.0, 1.0)
