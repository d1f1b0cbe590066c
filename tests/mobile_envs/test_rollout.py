"""rollout: single and vector paths, seeding, episode_start, NextStep autoreset, controlled point."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import mobile_envs  # noqa: F401
from mobile_envs.kinematics import diff_drive_ikm
from mobile_envs.metrics import episode_metrics
from mobile_envs.rollout import Episode, rollout

DIFF_DRIVE = "mobile_envs/DiffDrive-v0"
TRICYCLE = "mobile_envs/Tricycle-v0"


def make(env_id: str = DIFF_DRIVE, num_envs: int | None = None, **kwargs):
    if num_envs is None:
        return gym.make(env_id, **kwargs)
    return gym.make_vec(env_id, num_envs=num_envs, vectorization_mode="vector_entry_point", **kwargs)


class Lyapunov:
    """docs/math.md's Lyapunov law for the (2,0) robot, written here from the observation (test policy).

    V = V^d cos e_θ + K_x e_x, ω = ω^d + K_y V^d sinc(e_θ) e_y + K_θ e_θ, then the IKM.
    """

    def __init__(self, env, gains=(5.4, 11.3, 44.8)):
        self.params = env.unwrapped.nominal_params
        self.layout = env.unwrapped.task.layout
        self.gains = gains
        self.calls: list[tuple[np.ndarray, np.ndarray]] = []

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        self.calls.append((np.array(observation, copy=True), np.array(episode_start, copy=True)))
        obs = np.atleast_2d(observation)
        fields = self.layout.unpack(obs)
        heading_error = self.layout.heading_error(obs)
        k_x, k_y, k_theta = self.gains
        speed_d, yaw_rate_d = fields["reference_speed"], fields["reference_yaw_rate"]
        speed = speed_d * np.cos(heading_error) + k_x * fields["position_error_x"]
        yaw_rate = yaw_rate_d + k_y * speed_d * np.sinc(heading_error / np.pi) * fields["position_error_y"]
        yaw_rate = yaw_rate + k_theta * heading_error
        action = np.stack(diff_drive_ikm(speed, yaw_rate, self.params), axis=-1)
        return (action[0] if np.ndim(observation) == 1 else action), state


class StaticDecoupling(Lyapunov):
    """docs/math.md's static decoupling of the (2,0) robot at P' = O_m + d e_θ, in the robot frame.

    In the robot frame h^d − P' = e − (d, 0) and w = R(θ)ᵀ ḣ^d + K_p (e − (d, 0)); V = w_x, ω = w_y / d.
    """

    def __init__(self, env, gain=10.0, offset=0.15):
        super().__init__(env)
        self.gain, self.offset = gain, offset

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        fields = self.layout.unpack(np.atleast_2d(observation))
        w_x = fields["reference_velocity_x"] + self.gain * (fields["position_error_x"] - self.offset)
        w_y = fields["reference_velocity_y"] + self.gain * fields["position_error_y"]
        action = np.stack(diff_drive_ikm(w_x, w_y / self.offset, self.params), axis=-1)
        return (action[0] if np.ndim(observation) == 1 else action), state

    def controlled_point(self, pose, steering_angle):
        assert steering_angle is None
        return pose[:, :2] + self.offset * np.column_stack([np.cos(pose[:, 2]), np.sin(pose[:, 2])])


class Constant:
    def __init__(self, action):
        self.action = np.asarray(action, dtype=np.float64)

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        shape = self.action.shape if np.ndim(observation) == 1 else (len(observation), self.action.size)
        return np.broadcast_to(self.action, shape), state


class RunAway(Lyapunov):
    """Tracks in sub-env 0 and drives sub-env 1 backwards at full speed until tracking is lost."""

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        action, state = super().predict(observation, state, episode_start, deterministic)
        action = np.array(action, copy=True)
        action[1] = -400.0
        return action, state


def test_episode_holds_the_initial_state_and_has_consistent_shapes():
    env = make(episode_seconds=1.0)
    (episode,) = rollout(env, Lyapunov(env))
    assert isinstance(episode, Episode)
    assert episode.steps == 100 and not episode.terminated and episode.dt == 0.01
    assert episode.time.shape == (101,) and episode.time[0] == 0.0 and episode.time[-1] == pytest.approx(1.0)
    np.testing.assert_allclose(episode.pose[0], [2.0, 0.0, np.pi])  # docs/math.md's seed pose: O_m = (R, 0), θ0 = π
    np.testing.assert_allclose(episode.position_error[0], [0.0, 0.0], atol=1e-15)
    assert episode.reference_pose.shape == (101, 3) and episode.heading_error.shape == (101,)
    assert episode.observations.shape == (101, 12) and episode.actions.shape == (100, 2)
    assert episode.rewards.shape == (100,) and episode.saturated.shape == (100,)
    assert episode.steering_angle is None and episode.controlled_point_error is None
    # position_error is h^d − O_m from the recorded poses
    np.testing.assert_allclose(episode.position_error, episode.reference_pose[:, :2] - episode.pose[:, :2], atol=1e-12)


def test_tricycle_records_the_steering_angle():
    env = make(TRICYCLE, episode_seconds=0.5)
    (episode,) = rollout(env, Constant([10.0, 1.0]), options={"steering_angle": 0.2})
    assert episode.steering_angle.shape == (51,)
    # β̇ = 1 rad/s from β = 0.2 rad: β(t) = 0.2 + t
    np.testing.assert_allclose(episode.steering_angle, 0.2 + episode.time, atol=1e-12)


@pytest.mark.parametrize("env_id", [DIFF_DRIVE, TRICYCLE])
def test_vector_and_single_give_the_same_episodes_for_the_same_seeds(env_id):
    kwargs = {"episode_seconds": 0.5, "observation_noise": 0.01}  # noise makes every seed differ
    action = [10.0, 0.5] if env_id == TRICYCLE else [10.0, 9.0]
    single = rollout(make(env_id, **kwargs), Constant(action), episodes=3, seed=7)
    vector = rollout(make(env_id, num_envs=2, **kwargs), Constant(action), episodes=3, seed=7)
    assert [e.seed for e in single] == [e.seed for e in vector] == [7, 8, 9]
    for a, b in zip(single, vector, strict=True):
        np.testing.assert_allclose(a.observations, b.observations, rtol=0, atol=1e-6)
        np.testing.assert_allclose(a.pose, b.pose, rtol=0, atol=1e-12)
        np.testing.assert_allclose(a.rewards, b.rewards, rtol=0, atol=1e-12)
    assert not np.allclose(single[0].observations, single[1].observations)


def test_vector_env_takes_one_seed_per_sub_env():
    env = make(num_envs=3, episode_seconds=0.3, observation_noise=0.01)
    first, again, other = rollout(env, Constant([10.0, 9.0]), seed=[5, 5, 6])
    assert [first.seed, again.seed, other.seed] == [5, 5, 6]
    np.testing.assert_array_equal(first.observations, again.observations)
    assert not np.array_equal(first.observations, other.observations)
    with pytest.raises(ValueError, match=r"one seed per sub-env \(3\), got 2"):
        rollout(env, Constant([10.0, 9.0]), seed=[1, 2])


def test_vector_default_runs_num_envs_episodes_and_single_default_runs_one():
    assert len(rollout(make(episode_seconds=0.1), Constant([1.0, 1.0]))) == 1
    assert len(rollout(make(num_envs=3, episode_seconds=0.1), Constant([1.0, 1.0]))) == 3


def test_vector_env_keeps_each_episode_until_its_first_end_and_flags_episode_start():
    env = make(num_envs=2, episode_seconds=3.0, max_position_error=0.5)
    policy = RunAway(env)
    tracked, lost = rollout(env, policy)
    assert not tracked.terminated and tracked.steps == 300
    assert lost.terminated and lost.steps < 100
    assert np.linalg.norm(lost.position_error[-1]) > 0.5  # the step that ended it is recorded
    assert np.all(np.linalg.norm(lost.position_error[:-1], axis=1) <= 0.5)
    # episode_start: True for both at the first call; for sub-env 1 again two calls after its end
    # (NextStep: the call after the end gets the final observation, its action is ignored and the
    # env resets; the next call sees the new episode's first observation), L = lost.steps.
    starts = np.array([start for _, start in policy.calls])
    assert starts.shape == (300, 2) and starts[0].all()
    assert np.flatnonzero(starts[:, 0]).tolist() == [0]
    assert np.flatnonzero(starts[:, 1]).tolist()[:2] == [0, lost.steps + 1]
    np.testing.assert_allclose(policy.calls[lost.steps + 1][0][1], lost.observations[0], atol=1e-7)


def test_vector_env_holds_an_ended_row_still():
    """After its first end a row's next episodes are not returned: the rollout steps it with the stop command 0
    (in every action box), whatever the policy says, and the other rows are unchanged."""
    env = make(num_envs=2, episode_seconds=3.0, max_position_error=0.5)
    applied = []
    step = env.step

    def recording(action):
        applied.append(np.array(action))
        return step(action)

    env.step = recording
    tracked, lost = rollout(env, RunAway(env))
    actions = np.array(applied)
    assert actions.shape == (300, 2, 2)
    assert np.all(actions[lost.steps :, 1] == 0.0) and np.any(actions[: lost.steps, 1] != 0.0)
    np.testing.assert_array_equal(actions[:, 0], tracked.actions)


def test_single_env_episode_start_only_at_the_first_step():
    env = make(episode_seconds=0.2)
    policy = Lyapunov(env)
    rollout(env, policy, episodes=2)
    starts = [bool(np.asarray(start).item()) for _, start in policy.calls]
    assert starts == ([True] + [False] * 19) * 2


def test_max_steps_cuts_episodes():
    (episode,) = rollout(make(), Constant([1.0, 1.0]), max_steps=7)
    assert episode.steps == 7 and not episode.terminated and episode.time[-1] == pytest.approx(0.07)


def test_static_decoupling_known_answers_on_the_seed_circle():
    """docs/math.md: P' → h^d, ‖h^d − O_m‖ → d, heading error → asin(d/R) (R = 2 m, d = 0.15 m)."""
    env = make(num_envs=1, episode_seconds=12.0)
    policy = StaticDecoupling(env)
    (episode,) = rollout(env, policy)
    # at t = 0, O_m = (2, 0) facing −x, so P' = (2 − d, 0) and h^d − P' = (d, 0)
    np.testing.assert_allclose(episode.controlled_point_error[0], [0.15, 0.0], atol=1e-12)
    result = episode_metrics(episode)
    assert result["final_point_error"] < 1e-4
    assert result["point_settling_time"] < 1.0  # ‖h^d − P'‖ decays as 0.15 e^{−10 t}: below 0.01 m at ~0.27 s
    assert result["point_settling_time"] == pytest.approx(math.log(15.0) / 10.0, abs=0.05)
    assert result["final_position_error"] == pytest.approx(0.15, abs=1e-3)
    assert math.isinf(result["settling_time"])  # O_m stays d away: never within 0.01 m
    assert abs(result["steady_heading_error"]) == pytest.approx(math.asin(0.15 / 2.0), abs=2e-3)


def test_lyapunov_converges_on_the_seed_circle():
    env = make(episode_seconds=10.0)
    (episode,) = rollout(env, Lyapunov(env))
    result = episode_metrics(episode)
    assert result["final_position_error"] < 1e-3 and abs(result["final_heading_error"]) < 1e-3
    assert math.isfinite(result["settling_time"]) and result["terminated"] == 0.0


def test_model_error_residual_oscillates_at_the_reference_rate():
    """docs/math.md: with model error, errors constant in the robot frame are world-frame sinusoids at ω^d."""
    env = make(episode_seconds=40.0, model_error=0.1)
    (episode,) = rollout(env, Lyapunov(env, gains=(1.0, 2.0, 2.0)))
    result = episode_metrics(episode)
    assert result["oscillation_frequency"] == pytest.approx(0.5, rel=0.02)
    assert result["oscillation_fit_amplitude"] == pytest.approx(np.linalg.norm(episode.position_error[-1]), rel=0.05)


def test_bad_arguments_are_refused():
    env = make()
    with pytest.raises(ValueError, match="episodes"):
        rollout(env, Constant([0.0, 0.0]), episodes=0)
    with pytest.raises(ValueError, match="max_steps"):
        rollout(env, Constant([0.0, 0.0]), max_steps=0)
    with pytest.raises(ValueError, match="NextStep"):
        rollout(make(num_envs=2, autoreset_mode="SameStep"), Constant([0.0, 0.0]))
    with pytest.raises(ValueError, match="mobile_envs env"):
        rollout(gym.make("Pendulum-v1"), Constant([0.0]))
