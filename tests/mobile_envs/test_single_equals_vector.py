"""A single env and sub-env 0 of a vector env are the same env, bit for bit (issue 18, item 6).

For every id, under NextStep and SameStep autoreset, with and without observation noise and
plant effects: 200 random actions over the full action box (so the limits and the stops act)
through ``gym.make`` (Python floats) and through sub-env 0 of the native vector env and of
``SyncVectorEnv`` (numpy arrays, seeded ``seed + i``). Observations, rewards, flags and every
info entry must be ``==``-identical, as Gymnasium's own vector tests compare them.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import mobile_envs

STEPS = 200
SEED = 7
NUM_ENVS = 3
EFFECTS = {
    "nominal": {},
    "noise-and-plant": {
        "observation_noise": 0.02,
        "trajectory": "random",
        "initial_error": (0.3, 0.5),
        "randomize_model_error": 0.1,
        "randomize_plant": {"plant_scale": 0.2, "motor_time_constant": 0.05, "action_delay": 2, "wheel_slip": 0.1},
    },
}


def row(info: dict[str, Any], i: int = 0) -> dict[str, Any]:
    """Sub-env ``i``'s entries of a vector info (the masked keys and the final_* entries left out)."""
    return {k: v[i] for k, v in info.items() if not k.startswith("_") and k not in ("final_obs", "final_info")}


def assert_identical(vector: Any, single: Any, what: str) -> None:
    if isinstance(single, dict):
        assert sorted(vector) == sorted(single), (what, sorted(vector), sorted(single))
        for key in single:
            assert_identical(vector[key], single[key], f"{what}/{key}")
        return
    a, b = np.asarray(vector), np.asarray(single)
    assert a.shape == b.shape, (what, a.shape, b.shape)
    assert np.array_equal(a, b), (what, a, b)


@pytest.mark.parametrize("effects", sorted(EFFECTS))
@pytest.mark.parametrize("mode", ["NextStep", "SameStep"])
@pytest.mark.parametrize("env_id", mobile_envs.ENV_IDS)
def test_a_single_env_equals_sub_env_0_of_a_vector_env_bit_for_bit(env_id, mode, effects):
    kwargs = {"episode_seconds": 0.6, **EFFECTS[effects]}
    single = gym.make(env_id, **kwargs)
    vectors = {
        vectorization: gym.make_vec(
            env_id, NUM_ENVS, vectorization_mode=vectorization, autoreset_mode=mode, **kwargs
        ) if vectorization == "vector_entry_point" else gym.make_vec(
            env_id, NUM_ENVS, vectorization_mode=vectorization, vector_kwargs={"autoreset_mode": mode}, **kwargs
        )
        for vectorization in ("vector_entry_point", "sync")
    }  # fmt: skip
    high = single.action_space.high
    actions = np.random.default_rng(3).uniform(-high, high, size=(STEPS, NUM_ENVS, len(high))).astype(np.float32)

    obs, info = single.reset(seed=SEED)
    outputs = {name: env.reset(seed=SEED) for name, env in vectors.items()}
    for name, (vector_obs, vector_info) in outputs.items():
        assert_identical(vector_obs[0], obs, f"{name} reset obs")
        assert_identical(row(vector_info), info, f"{name} reset info")

    ends, done = 0, False
    for t, action in enumerate(actions):
        if done and mode == "NextStep":  # the vector env resets sub-env 0 now, ignoring its action
            obs, info = single.reset()
            reward, terminated, truncated = 0.0, False, False
        else:
            obs, reward, terminated, truncated, info = single.step(action[0])
        final = None
        done = terminated or truncated
        if done and mode == "SameStep":  # the vector env returns the next episode's start, the last in final_*
            final = (obs, info)
            obs, info = single.reset()
        ends += done
        for name, env in vectors.items():
            vector_obs, vector_reward, vector_terminated, vector_truncated, vector_info = env.step(action)
            where = f"{name} step {t}"
            assert_identical(vector_obs[0], obs, f"{where} obs")
            assert_identical(vector_reward[0], reward, f"{where} reward")
            assert (bool(vector_terminated[0]), bool(vector_truncated[0])) == (terminated, truncated), where
            assert_identical(row(vector_info), info, f"{where} info")
            if final is not None:
                assert_identical(vector_info["final_obs"][0], final[0], f"{where} final_obs")
                assert_identical(row(vector_info["final_info"]), final[1], f"{where} final_info")
    assert ends >= 2  # episodes of 0.6 s (or lost sooner): the autoreset paths ran
    for env in vectors.values():
        env.close()
