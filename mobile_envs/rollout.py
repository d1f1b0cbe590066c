"""Run a policy with SB3's ``predict`` on a mobile_envs env and record every episode.

``rollout`` accepts a single env (``gym.make``; episodes run one after another, seeded
``seed``, ``seed + 1``, ...) or the native vector env (``gym.make_vec(...,
vectorization_mode="vector_entry_point")``; ``num_envs`` episodes run side by side in one
batched loop, sub-env i seeded ``seed + i``). Both give the same episodes for a
deterministic policy, because sub-env i of the vector env makes the draws of a single env
seeded ``seed + i``; the vector path is the fast one (one ``predict`` and one ``step`` per
time step for all episodes).

The vector env must use Gymnasium's ``"NextStep"`` autoreset (the default): a sub-env that
ends is reset on the following ``step`` and everything it returns from then on is ignored.
``episode_start`` is True exactly where the observation given to ``predict`` is the first
of an episode.

Each ``Episode`` holds the initial state after reset (index 0) and one sample per step, so
the errors at t = 0 are included. All world-frame quantities come from ``info`` (true
values, never noisy); ``observations`` are what the policy saw (with noise, if any).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode

Array = np.ndarray


class Policy(Protocol):
    """SB3's ``PolicyPredictor``: ``predict(observation, state, episode_start, deterministic)``."""

    def predict(
        self, observation: Array, state: Any = None, episode_start: Array | None = None, deterministic: bool = True
    ) -> tuple[Array, Any]: ...


@dataclass
class Episode:
    """One recorded episode of T steps; index 0 is the state right after reset.

    Attributes:
        time: t [s], shape (T+1,).
        pose: true (x [m], y [m], θ [rad]) of O_m, shape (T+1, 3).
        reference_pose: (x^d, y^d, θ^d), shape (T+1, 3).
        position_error: world-frame h^d − O_m [m], shape (T+1, 2).
        heading_error: wrapped θ^d − θ [rad], shape (T+1,).
        steering_angle: β [rad], shape (T+1,): the tricycle's, or a wheel table's first steerable
            wheel's (None for a robot without steerable wheels).
        observations: what the policy saw, shape (T+1, k).
        actions: the policy's commands [rad/s], shape (T, m) (before saturation).
        rewards: shape (T,).
        saturated: True where the limits clipped the command or a steering stop cut it, shape (T,).
        terminated: the env ended the episode (tracking lost); False if it was truncated
            or cut at ``max_steps``.
        dt: control period [s].
        action_high: the actuator bounds [rad/s], shape (m,) (the lower ones are −action_high).
        seed: the seed of the reset that started the episode.
        controlled_point_error: world-frame h^d − P' [m], shape (T+1, 2), when the policy
            has ``controlled_point(pose, steering_angle)`` (static decoupling's P'); None otherwise.
    """

    time: Array
    pose: Array
    reference_pose: Array
    position_error: Array
    heading_error: Array
    steering_angle: Array | None
    observations: Array
    actions: Array
    rewards: Array
    saturated: Array
    terminated: bool
    dt: float
    action_high: Array
    seed: int
    controlled_point_error: Array | None = None

    @property
    def steps(self) -> int:
        """T, the number of steps."""
        return int(self.rewards.shape[0])


class _Recorder:
    """Pre-allocated (H+1, N, ...) buffers filled one time index at a time, for all N at once."""

    def __init__(
        self, horizon: int, num: int, observation: Array, info: dict[str, Any], action_size: int,
        observations: bool = True,
    ) -> None:  # fmt: skip
        # β of the tricycle, or of a wheel table's first steerable wheel (``steering_angle_<i>`` when it has several).
        self.steering_key = next((key for key in info if key.startswith("steering_angle")), None)
        self.has_steering = self.steering_key is not None
        shapes = {
            "time": (),
            "pose": (3,),
            "reference_pose": (3,),
            "position_error": (2,),
            "heading_error": (),
            "observations": (observation.shape[-1] if observations else 0,),
        }
        if self.has_steering:
            shapes["steering_angle"] = ()
        self.states = {key: np.zeros((horizon + 1, num, *shape)) for key, shape in shapes.items()}
        self.actions = np.zeros((horizon, num, action_size))
        self.rewards = np.zeros((horizon, num))
        self.saturated = np.zeros((horizon, num), dtype=bool)
        self.point_error: Array | None = None
        self.record_state(0, observation, info)

    def record_state(self, index: int, observation: Array, info: dict[str, Any]) -> None:
        states = self.states
        if states["observations"].shape[-1]:
            states["observations"][index] = observation
        for key in ("time", "pose", "reference_pose", "position_error", "heading_error"):
            states[key][index] = info[key]
        if self.has_steering:
            states["steering_angle"][index] = info[self.steering_key]

    def record_points(self, policy: Any, filled: int) -> None:
        """h^d − P' for the first ``filled`` time indices, from one ``controlled_point`` call on all their poses."""
        pose = self.states["pose"][:filled].reshape(-1, 3)
        steering = self.states["steering_angle"][:filled].reshape(-1) if self.has_steering else None
        point = np.asarray(policy.controlled_point(pose, steering), dtype=np.float64).reshape(filled, -1, 2)
        self.point_error = np.zeros_like(self.states["position_error"])
        self.point_error[:filled] = self.states["reference_pose"][:filled, :, :2] - point

    def record_step(self, index: int, action: Array, reward: Array, info: dict[str, Any]) -> None:
        self.actions[index] = action
        self.rewards[index] = reward
        self.saturated[index] = info["saturated"]

    def episode(self, row: int, steps: int, terminated: bool, dt: float, action_high: Array, seed: int) -> Episode:
        states = {key: value[: steps + 1, row].copy() for key, value in self.states.items()}
        point = None if self.point_error is None else self.point_error[: steps + 1, row].copy()
        return Episode(
            time=states["time"],
            pose=states["pose"],
            reference_pose=states["reference_pose"],
            position_error=states["position_error"],
            heading_error=states["heading_error"],
            steering_angle=states.get("steering_angle"),
            observations=states["observations"],
            actions=self.actions[:steps, row].copy(),
            rewards=self.rewards[:steps, row].copy(),
            saturated=self.saturated[:steps, row].copy(),
            terminated=bool(terminated),
            dt=float(dt),
            action_high=action_high.copy(),
            seed=int(seed),
            controlled_point_error=point,
        )


def rollout(
    env: gym.Env | gym.vector.VectorEnv,
    policy: Policy,
    episodes: int | None = None,
    seed: int | Sequence[int] = 0,
    options: dict[str, Any] | None = None,
    max_steps: int | None = None,
    record_observations: bool = True,
) -> list[Episode]:
    """Run ``policy`` (deterministically) on ``env`` and return the recorded episodes.

    Args:
        env: a mobile_envs single env or native vector env (NextStep autoreset).
        policy: anything with SB3's ``predict``; if it also has ``controlled_point(pose (M, 3),
            steering_angle (M,) or None) -> (M, 2)``, the error of that point is recorded. It
            is called once per batch, after the run, on the poses of all recorded times
            (M = (T+1) N rows), so P' must be a function of the pose, the steering angle and
            fixed geometry (d, the wheelbase), as the static law's point is.
        episodes: how many episodes; default 1 for a single env and ``num_envs`` for a
            vector env. A vector env runs them in batches of ``num_envs`` (batch b reset
            with seed ``seed + b num_envs``, so episode j is always seeded ``seed + j``);
            the last batch's surplus sub-envs run but are not returned. A sub-env whose
            episode has ended is stepped with the action 0 (the robot held still: in every
            action box, and the cheapest step, a castor at rest) until the batch's last
            episode ends; the policy is still called on all rows, and what it returns for
            an ended row is not applied.
        seed: seed of the first episode; or, for a vector env, one seed per sub-env (a list of
            ``num_envs`` ints, one batch), so that several policies mixed in one vector env
            can meet the same episodes.
        options: reset options (``{"pose": ..., "steering_angle": ...}``), used at every reset.
        max_steps: cut every episode after this many steps (default: the env's own limit,
            ``episode_seconds / dt``).
        record_observations: False: keep no observations (``Episode.observations`` of shape
            (T+1, 0)), for evaluations of many episodes that score the true state only
            (``mobile_envs.metrics`` reads no observation): (T+1) N k floats less.
    """
    vector = isinstance(env, gym.vector.VectorEnv)
    task = getattr(env.unwrapped, "task", None)
    if task is None:
        raise ValueError(f"rollout needs a mobile_envs env (with .unwrapped.task), got {env!r}")
    default = env.num_envs if vector else 1
    episodes = default if episodes is None else episodes
    if isinstance(episodes, bool) or not isinstance(episodes, (int, np.integer)) or episodes < 1:
        raise ValueError(f"episodes must be an integer >= 1, got {episodes!r}")
    horizon = task.max_steps if max_steps is None else max_steps
    if isinstance(horizon, bool) or not isinstance(horizon, (int, np.integer)) or horizon < 1:
        raise ValueError(f"max_steps must be an integer >= 1 or None, got {max_steps!r}")
    if vector and isinstance(seed, Sequence):
        seeds = [int(s) for s in seed]
        if len(seeds) != env.num_envs or episodes != env.num_envs:
            raise ValueError(f"a list of seeds needs one seed per sub-env ({env.num_envs}), got {len(seeds)}")
        horizon = int(horizon)
        action_high = np.asarray(task.action_space.high, dtype=np.float64)
        return _run_vector(env, policy, seeds, options, horizon, task.dt, action_high, record_observations)
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
        raise ValueError(f"seed must be an integer (or, for a vector env, a list of num_envs ints), got {seed!r}")
    horizon, seed = int(horizon), int(seed)
    action_high = np.asarray(task.action_space.high, dtype=np.float64)
    run = _run_vector if vector else _run_single
    if vector and env.metadata.get("autoreset_mode", AutoresetMode.NEXT_STEP) != AutoresetMode.NEXT_STEP:
        raise ValueError(
            f"rollout needs autoreset_mode='NextStep' (the default), got {env.metadata['autoreset_mode']!r}; "
            "make the env without the autoreset_mode keyword"
        )
    result: list[Episode] = []
    batch = env.num_envs if vector else 1
    for start in range(seed, seed + episodes, batch):
        result.extend(run(env, policy, start, options, horizon, task.dt, action_high, record_observations))
    return result[:episodes]


def _run_single(
    env: gym.Env, policy: Policy, seed: int, options: Any, horizon: int, dt: float, high: Array,
    observations: bool = True,
) -> list[Episode]:  # fmt: skip
    observation, info = env.reset(seed=seed, options=options)
    recorder = _Recorder(horizon, 1, observation, info, high.size, observations)
    state, terminated, steps = None, False, 0
    for t in range(horizon):
        action, state = policy.predict(observation, state=state, episode_start=np.array([t == 0]), deterministic=True)
        action = np.asarray(action, dtype=np.float64).reshape(high.size)
        observation, reward, terminated, truncated, info = env.step(action)
        recorder.record_step(t, action, reward, info)
        recorder.record_state(t + 1, observation, info)
        steps = t + 1
        if terminated or truncated:
            break
    if hasattr(policy, "controlled_point"):
        recorder.record_points(policy, steps + 1)
    return [recorder.episode(0, steps, terminated, dt, high, seed)]


def _run_vector(
    env: gym.vector.VectorEnv,
    policy: Policy,
    seed: int | list[int],
    options: Any,
    horizon: int,
    dt: float,
    high: Array,
    observations: bool = True,
) -> list[Episode]:
    num = env.num_envs
    seeds = list(seed) if isinstance(seed, list) else [seed + i for i in range(num)]
    observation, info = env.reset(seed=seeds, options=options)
    recorder = _Recorder(horizon, num, observation, info, high.size, observations)
    steps = np.full(num, horizon)  # the step at which each episode ended (horizon if it did not)
    terminated = np.zeros(num, dtype=bool)
    running = np.ones(num, dtype=bool)
    episode_start = np.ones(num, dtype=bool)
    needs_reset = np.zeros(num, dtype=bool)
    state = None
    for t in range(horizon):
        action, state = policy.predict(observation, state=state, episode_start=episode_start, deterministic=True)
        action = np.asarray(action, dtype=np.float64).reshape(num, high.size)
        if not running.all():  # an ended row's next episodes are not returned: held still (0 is in every
            action[~running] = 0.0  # action box, ±high), it costs the least to step (a castor at rest)
        observation, reward, term, trunc, info = env.step(action)
        # Rows that have ended keep being written, but only [: steps + 1] is returned.
        recorder.record_step(t, action, reward, info)
        recorder.record_state(t + 1, observation, info)
        ended = running & (term | trunc)
        if ended.any():
            steps[ended] = t + 1
            terminated[ended] = term[ended]
            running &= ~ended
            if not running.any():
                break
        # NextStep: a sub-env that ended at this step is reset by the next one, whose
        # observation is then the first of a new episode.
        episode_start = needs_reset
        needs_reset = term | trunc
    if hasattr(policy, "controlled_point"):
        recorder.record_points(policy, int(steps.max()) + 1)
    return [recorder.episode(i, int(steps[i]), bool(terminated[i]), dt, high, seeds[i]) for i in range(num)]
