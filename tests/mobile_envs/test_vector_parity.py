"""The native vector env is indistinguishable from Gymnasium's Sync/AsyncVectorEnv of the single env.

Same seeds, same actions: equal observations, rewards, terminations, truncations and infos
(keys, dtypes, masks and values), ``final_obs`` / ``final_info`` included on steps where
some and where all sub-envs end; the same ``np_random_seed``; Gymnasium's vector wrappers run
on it. The single env computes on Python floats and the native env on numpy: values agree
to the last bits of libm's sin and cos (1e-9), float32 observations to one rounding.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import mobile_envs

# Random references, random starts, a drawn model error and noise; episodes of 0.4 s (all
# sub-envs truncate together) that some end earlier (terminated at 0.32 m from the reference).
KWARGS = {
    "trajectory": "random",
    "initial_error": (0.3, 0.5),
    "randomize_model_error": 0.1,
    "observation_noise": 0.01,
    "episode_seconds": 0.4,
    "max_position_error": 0.32,
}


def assert_same(native: Any, reference: Any, path: str = "") -> None:
    """Recursive equality of vector-env outputs: types, dtypes, shapes, masks exactly; floats to 1e-9."""
    if isinstance(reference, dict):
        assert isinstance(native, dict), path
        assert sorted(native) == sorted(reference), (path, sorted(native), sorted(reference))
        for key in reference:
            assert_same(native[key], reference[key], f"{path}/{key}")
        return
    assert type(native) is type(reference), (path, type(native), type(reference))
    if isinstance(reference, (tuple, list)):
        assert len(native) == len(reference), path
        for i, (a, b) in enumerate(zip(native, reference, strict=True)):
            assert_same(a, b, f"{path}[{i}]")
    elif isinstance(reference, np.ndarray):
        assert native.dtype == reference.dtype, (path, native.dtype, reference.dtype)
        assert native.shape == reference.shape, (path, native.shape, reference.shape)
        if reference.dtype == object:
            for a, b in zip(native, reference, strict=True):
                assert (a is None) == (b is None), path
                if b is not None:
                    assert_same(a, b, path)
        elif reference.dtype.kind == "f":
            tolerance = 1e-5 if reference.dtype == np.float32 else 1e-9
            np.testing.assert_allclose(native, reference, rtol=tolerance, atol=tolerance, err_msg=path)
        else:
            np.testing.assert_array_equal(native, reference, err_msg=path)
    else:
        assert native == pytest.approx(reference, abs=1e-9), path


def run_side_by_side(
    env_id: str, mode: str, vectorization: str, num_envs: int, steps: int, **changes: Any
) -> dict[str, int]:
    kwargs = {**KWARGS, **changes}
    native = gym.make_vec(env_id, num_envs, vectorization_mode="vector_entry_point", autoreset_mode=mode, **kwargs)
    vector_kwargs: dict[str, Any] = {"autoreset_mode": mode}
    if vectorization == "async":  # spawned workers: forking a process that has imported JAX can deadlock
        vector_kwargs["context"] = "spawn"
    other = gym.make_vec(env_id, num_envs, vectorization_mode=vectorization, vector_kwargs=vector_kwargs, **kwargs)
    size = (steps, num_envs, gym.spec(env_id).make().action_space.shape[0])
    actions = np.random.default_rng(0).uniform(-5.0, 25.0, size=size).astype(np.float32)
    assert_same(native.reset(seed=11), other.reset(seed=11))
    assert native.np_random_seed == other.np_random_seed == tuple(range(11, 11 + num_envs))
    ends = {"some": 0, "all": 0}
    for action in actions:
        result, expected = native.step(action), other.step(action)
        assert_same(result, expected)
        done = expected[2] | expected[3]
        ends["all" if done.all() else "some"] += bool(done.any())
    native.close()
    other.close()
    return ends


@pytest.mark.parametrize("mode", ["NextStep", "SameStep"])
@pytest.mark.parametrize("env_id", mobile_envs.ENV_IDS)
def test_native_vector_env_equals_sync_vector_env(env_id, mode):
    assert run_side_by_side(env_id, mode, "sync", num_envs=4, steps=300)["some"] > 0
    # Without terminations every episode truncates at the same step: all sub-envs end together.
    assert run_side_by_side(env_id, mode, "sync", num_envs=4, steps=100, max_position_error=50.0)["all"] == 2


@pytest.mark.parametrize("mode", ["NextStep", "SameStep"])
def test_native_vector_env_equals_async_vector_env(mode):
    assert run_side_by_side("mobile_envs/Tricycle-v0", mode, "async", num_envs=3, steps=120)["some"] > 0
    assert run_side_by_side("mobile_envs/Tricycle-v0", mode, "async", num_envs=3, steps=41, max_position_error=50.0)[
        "all"
    ] == 1


def test_same_step_with_noise_keeps_each_sub_env_equal_to_its_single_env():
    """The defect of old: under SameStep with noise, an ending sub-env made the others draw extra noise."""
    num, steps = 4, 200
    native = gym.make_vec("mobile_envs/DiffDrive-v0", num, vectorization_mode="vector_entry_point",
                          autoreset_mode="SameStep", **KWARGS)  # fmt: skip
    actions = np.random.default_rng(1).uniform(-5.0, 25.0, size=(steps, num, 2)).astype(np.float32)
    observations = [native.reset(seed=20)[0]]
    for action in actions:
        observations.append(native.step(action)[0])
    observations = np.array(observations)
    for i in range(num):
        single = gym.make("mobile_envs/DiffDrive-v0", **KWARGS)
        obs, _ = single.reset(seed=20 + i)
        expected = [obs]
        for action in actions[:, i]:
            obs, _, terminated, truncated, _ = single.step(action)
            if terminated or truncated:
                obs, _ = single.reset()  # SameStep: the returned observation is the next episode's first
            expected.append(obs)
        np.testing.assert_allclose(observations[:, i], np.array(expected), rtol=1e-5, atol=1e-5)


def test_reset_mask_resets_only_the_marked_sub_envs():
    native = gym.make_vec("mobile_envs/DiffDrive-v0", 3, vectorization_mode="vector_entry_point", **KWARGS)
    sync = gym.make_vec("mobile_envs/DiffDrive-v0", 3, vectorization_mode="sync", **KWARGS)
    action = np.full((3, 2), 10.0, dtype=np.float32)
    for env in (native, sync):
        env.reset(seed=5)
        env.step(action)
    mask = np.array([False, True, False])
    assert_same(native.reset(options={"reset_mask": mask}), sync.reset(options={"reset_mask": mask}))
    with pytest.raises(ValueError, match=r"reset_mask must be a bool array of shape \(3,\)"):
        native.reset(options={"reset_mask": np.array([1, 0, 0])})


def test_gymnasium_vector_wrappers_run_on_the_native_env(tmp_path):
    from gymnasium.wrappers.vector import DictInfoToList, RecordEpisodeStatistics

    env = RecordEpisodeStatistics(
        gym.make_vec("mobile_envs/DiffDrive-v0", 2, vectorization_mode="vector_entry_point", episode_seconds=0.05)
    )
    env.reset(seed=0)
    for _ in range(5):
        *_, info = env.step(np.full((2, 2), 20.0, dtype=np.float32))
    assert info["_episode"].all() and np.all(info["episode"]["l"] == 5)
    listed = DictInfoToList(gym.make_vec("mobile_envs/Tricycle-v0", 2, vectorization_mode="vector_entry_point"))
    _, infos = listed.reset(seed=0)
    assert isinstance(infos, list) and len(infos) == 2 and infos[1]["pose"].shape == (3,)
    pytest.importorskip("moviepy", reason="vector RecordVideo needs moviepy (the dev extra installs it)")
    pytest.importorskip("pygame", reason="rendering needs pygame (the render extra)")
    from gymnasium.wrappers.vector import RecordVideo

    recorded = RecordVideo(
        gym.make_vec("mobile_envs/DiffDrive-v0", 2, vectorization_mode="vector_entry_point", render_mode="rgb_array",
                     episode_seconds=0.05),
        video_folder=str(tmp_path / "videos"), episode_trigger=lambda episode: True,
    )  # fmt: skip
    recorded.reset(seed=0)
    for _ in range(6):
        recorded.step(np.full((2, 2), 20.0, dtype=np.float32))
    recorded.close()
    assert list((tmp_path / "videos").glob("*.mp4"))


def test_time_aware_observation_with_the_documented_max_episode_steps():
    from gymnasium.wrappers import TimeAwareObservation

    env = TimeAwareObservation(gym.make("mobile_envs/DiffDrive-v0", episode_seconds=0.5, max_episode_steps=50))
    obs, _ = env.reset(seed=0)
    assert obs.shape == (13,)
    for _ in range(50):
        obs, _, _, truncated, _ = env.step(np.full(2, 20.0, dtype=np.float32))
    assert truncated and obs[-1] == 50
