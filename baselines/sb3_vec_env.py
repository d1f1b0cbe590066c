"""An SB3 ``VecEnv`` over the native ``mobile_envs`` vector envs, and the policy's action scaling.

``SB3VecEnv`` steps one ``TrackingVectorEnv`` (N episodes in one batched kernel, Gymnasium
autoreset ``"SameStep"``) and speaks stable-baselines3's VecEnv dialect:

* ``step_wait`` returns ``(obs (N, k), rewards (N,), dones (N,), infos)`` with ``infos`` a list
  of N dicts; for a finished sub-env, ``obs[i]`` is already the first observation of the next
  episode, ``infos[i]["terminal_observation"]`` the last one of the finished episode, and
  ``infos[i]["TimeLimit.truncated"]`` is True when the episode was cut by the time limit (not
  terminated), so PPO bootstraps the value of the terminal observation (SB3
  ``OnPolicyAlgorithm.collect_rollouts``) for truncations only.
* ``reset()`` uses the seeds given by ``seed(s)`` (sub-env i gets s + i) once, as SB3 does.

Action scaling (the policy's action is not the env's). The env takes m physical actuator
rates (m = ``env.unwrapped.task.robot.n_actions``: 2 for the (2,0) and (1,1) robots, 3 for the
(3,0) omni, 4 for the (2,1) and (1,2) robots; wheel speeds, then steering rates, in the order of
``robot.action_names``), with wide limits (diff drive ±500 rad/s; the others ±300 rad/s wheel
speed, ±40 rad/s steering rate), while tracking needs ~10–40 rad/s. A unit-variance Gaussian
over ±500 rad/s is hopeless, so the policy acts in a = [−1, 1]^m and the env receives

    u = action_scale ⊙ clip(a, −1, 1)      [rad/s]

with ``action_scale`` (m physical half-ranges, each ≤ the env's limit of that action) stored in the
training configuration and in the saved agent (``baselines.ppo``). ``physical_action`` is the
one place this map lives; ``ScaledAction`` applies it to a single gymnasium env (for
``DummyVecEnv``), ``SB3VecEnv`` to the vector env, ``PPOAgent.predict`` to a loaded agent.

Training reward shaping (optional, k_p = ``position_penalty`` ≥ 0 [1/m], k_θ =
``heading_penalty`` ≥ 0 [1/rad]): the env's reward has its position term
0.6 exp(−‖e‖/0.1 m), which is flat (≈ 0) beyond ~0.5 m, so a policy that drifted away gets
no gradient back, and its heading term 0.4 (1 + cos e_θ)/2 rewards a fast initial turn
little. ``SB3VecEnv`` can train on

    r_train = r − k_p ‖h^d − O_m‖ − k_θ |e_θ|  − P [episode terminated (track lost)]

(dense, from ``info["position_error"]`` and ``info["heading_error"]``); evaluation always
reports the env's own reward. With large penalties r_train turns negative and ending the
episode early pays; ``termination_penalty`` P ≥ 0 removes that incentive.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from stable_baselines3.common.vec_env import VecEnv
from stable_baselines3.common.vec_env.base_vec_env import VecEnvIndices, VecEnvObs, VecEnvStepReturn

from baselines.policy_io import physical_action

Array = np.ndarray


def check_action_scale(action_scale: Sequence[float], action_space: spaces.Box) -> Array:
    """``action_scale`` as a float array, or ValueError unless 0 < scale_j ≤ the env's limit_j."""
    scale = np.asarray(action_scale, dtype=np.float64)
    high = np.asarray(action_space.high, dtype=np.float64)
    if scale.shape != high.shape or not np.all(np.isfinite(scale)) or np.any(scale <= 0) or np.any(scale > high):
        raise ValueError(
            f"action_scale must be {high.size} physical half-ranges in (0, limit] rad/s with limits "
            f"{high.tolist()}, got {np.asarray(action_scale).tolist()}"
        )
    return scale


def unit_box(size: int) -> spaces.Box:
    """The policy's action space, [−1, 1]^size."""
    return spaces.Box(-1.0, 1.0, shape=(size,), dtype=np.float32)


class ScaledAction(gym.ActionWrapper):
    """A single env whose action is the policy's a in [−1, 1]^m (see ``physical_action``)."""

    def __init__(self, env: gym.Env, action_scale: Sequence[float]) -> None:
        super().__init__(env)
        self.action_scale = check_action_scale(action_scale, env.action_space)
        self.action_space = unit_box(self.action_scale.size)

    def action(self, action: Array) -> Array:
        return physical_action(action, self.action_scale)


class SB3VecEnv(VecEnv):
    """stable-baselines3 ``VecEnv`` over a native ``mobile_envs`` vector env (any robot, m actions).

    Args:
        env_id: a registered id, e.g. ``"mobile_envs/DiffDrive-v0"``.
        num_envs: N sub-envs, all in one batched ``TrackingTask``.
        action_scale: physical half-range of each of the m actions [rad/s]; the VecEnv's action space is
            [−1, 1]^m (see the module docstring). None keeps the physical action space.
        position_penalty: k_p [1/m] of the training reward (module docstring; 0: none).
        heading_penalty: k_θ [1/rad] of the training reward (module docstring; 0: none).
        termination_penalty: P, subtracted once when an episode terminates (module docstring).
        **env_kwargs: keywords of the env (``trajectory``, ``episode_seconds``, ...).
    """

    def __init__(
        self,
        env_id: str,
        num_envs: int,
        action_scale: Sequence[float] | None = None,
        position_penalty: float = 0.0,
        heading_penalty: float = 0.0,
        termination_penalty: float = 0.0,
        **env_kwargs: Any,
    ) -> None:
        import mobile_envs  # noqa: F401  (registers the ids)

        self.env = gym.make_vec(
            env_id, num_envs=num_envs, vectorization_mode="vector_entry_point", autoreset_mode="SameStep", **env_kwargs
        )
        self.env_id = env_id
        penalties = (
            ("position_penalty", position_penalty, "1/m"),
            ("heading_penalty", heading_penalty, "1/rad"),
            ("termination_penalty", termination_penalty, "reward"),
        )
        for name, value, unit in penalties:
            if not np.isfinite(value) or value < 0:
                raise ValueError(f"{name} must be a finite number >= 0 [{unit}], got {value!r}")
        self.position_penalty = float(position_penalty)
        self.heading_penalty = float(heading_penalty)
        self.termination_penalty = float(termination_penalty)
        single_action_space = self.env.single_action_space
        if action_scale is None:
            self.action_scale = None
            action_space = single_action_space
        else:
            self.action_scale = check_action_scale(action_scale, single_action_space)
            action_space = unit_box(self.action_scale.size)
        self.render_mode = None
        super().__init__(num_envs, self.env.single_observation_space, action_space)
        self._actions: Array | None = None

    @property
    def task(self) -> Any:
        """The batched ``TrackingTask`` behind the sub-envs."""
        return self.env.unwrapped.task

    def reset(self) -> VecEnvObs:
        seeds = None if self._seeds[0] is None else [int(s) for s in self._seeds]
        options = self._options[0] or None
        observation, info = self.env.reset(seed=seeds, options=options)
        self.reset_infos = self._split(info)
        self._reset_seeds()
        self._reset_options()
        return observation

    def step_async(self, actions: Array) -> None:
        actions = np.asarray(actions, dtype=np.float64).reshape(self.num_envs, -1)
        self._actions = actions if self.action_scale is None else physical_action(actions, self.action_scale)

    def step_wait(self) -> VecEnvStepReturn:
        observation, reward, terminated, truncated, info = self.env.step(self._actions)
        done = terminated | truncated
        final = info.get("final_info", info) if done.any() else info
        if self.position_penalty > 0.0:
            reward = reward - self.position_penalty * np.linalg.norm(final["position_error"], axis=-1)
        if self.heading_penalty > 0.0:
            reward = reward - self.heading_penalty * np.abs(final["heading_error"])
        if self.termination_penalty > 0.0:
            reward = reward - self.termination_penalty * terminated
        infos = self._split(final)
        for i in np.flatnonzero(done):
            infos[i]["terminal_observation"] = info["final_obs"][i]
            infos[i]["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
        if done.any():  # SB3's reset_infos hold the info of each sub-env's newest reset
            fresh = self._split(info)
            for i in np.flatnonzero(done):
                self.reset_infos[i] = fresh[i]
        return observation, reward.astype(np.float32), done, infos

    def _split(self, info: dict[str, Any]) -> list[dict[str, Any]]:
        """Gymnasium's dict of (N, ...) arrays -> SB3's list of N dicts (masks dropped)."""
        keys = [key for key in info if not key.startswith("_") and key not in ("final_obs", "final_info")]
        return [{key: info[key][i] for key in keys} for i in range(self.num_envs)]

    def close(self) -> None:
        self.env.close()

    # -- attribute access: one batched env, so every index sees the same object ----------------
    def _indices(self, indices: VecEnvIndices) -> list[int]:
        if indices is None:
            return list(range(self.num_envs))
        if isinstance(indices, (int, np.integer)):
            return [int(indices)]
        return [int(i) for i in indices]

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        if attr_name == "render_mode":
            return [None for _ in self._indices(indices)]
        value = getattr(self.env.unwrapped, attr_name)
        return [value for _ in self._indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        if self._indices(indices) != list(range(self.num_envs)):
            raise ValueError(f"set_attr({attr_name!r}) acts on the whole batched env; pass indices=None")
        setattr(self.env.unwrapped, attr_name, value)

    def env_method(
        self, method_name: str, *method_args: Any, indices: VecEnvIndices = None, **method_kwargs: Any
    ) -> list[Any]:
        result = getattr(self.env.unwrapped, method_name)(*method_args, **method_kwargs)
        return [result for _ in self._indices(indices)]

    def env_is_wrapped(self, wrapper_class: type[gym.Wrapper], indices: VecEnvIndices = None) -> list[bool]:
        return [False for _ in self._indices(indices)]

    def get_images(self) -> Sequence[Array | None]:
        return [None for _ in range(self.num_envs)]
