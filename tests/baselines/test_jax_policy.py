"""baselines.jax_policy without JAX: the file format, predict's SB3 signature, and the loader's checks."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import mobile_envs  # noqa: F401
from baselines.jax_policy import JaxPolicy, load_jax_policy, make_jax_policy, read_policy, save_policy


def _meta(**extra):
    return {
        "algo": "ppo", "env_id": "mobile_envs/DiffDrive-v0", "robot": "diff_drive", "action_scale": [60.0, 60.0],
        "observation_options": {"previous_action": False, "reference_preview": False}, "activation": "tanh",
        "squash": False, "normalize": None, **extra,
    }  # fmt: skip


def _arrays(k=12, m=2, outputs=None):
    rng = np.random.default_rng(0)
    return {"w0": rng.normal(size=(k, 8)), "b0": rng.normal(size=8), "w1": 0.05 * rng.normal(size=(8, outputs or m)),
            "b1": rng.normal(size=outputs or m), "log_std": np.full(m, -2.0)}  # fmt: skip


def test_predict_is_the_mlp_then_the_action_scale(tmp_path):
    arrays = _arrays()
    path = save_policy(tmp_path / "p.npz", arrays, _meta())
    env = gym.make("mobile_envs/DiffDrive-v0")
    policy = load_jax_policy(path, env)
    obs, _ = env.reset(seed=0)
    mean = np.tanh(obs @ arrays["w0"] + arrays["b0"]) @ arrays["w1"] + arrays["b1"]
    action, state = policy.predict(obs, state="s", episode_start=np.array([True]), deterministic=True)
    np.testing.assert_allclose(action, 60.0 * np.clip(mean, -1, 1), rtol=1e-5)
    assert state == "s" and action.dtype == np.float32
    noisy, _ = policy.predict(obs, deterministic=False)
    assert noisy.shape == (2,) and not np.allclose(noisy, action)
    with pytest.raises(ValueError, match=r"shape \(12,\)"):
        policy.predict(np.zeros(5))


def test_sac_policy_squashes(tmp_path):
    arrays = _arrays(outputs=4)
    del arrays["log_std"]
    policy = JaxPolicy(arrays, _meta(algo="sac", squash=True))
    obs = np.ones(12)
    out = np.tanh(obs @ arrays["w0"] + arrays["b0"]) @ arrays["w1"] + arrays["b1"]
    np.testing.assert_allclose(policy.predict(obs)[0], 60.0 * np.tanh(out[:2]), rtol=1e-5)


def test_the_loader_refuses_other_robots_options_and_files(tmp_path, monkeypatch):
    path = save_policy(tmp_path / "p.npz", _arrays(k=14), _meta(observation_options={"previous_action": True}))
    with pytest.raises(ValueError, match="previous_action=True"):
        load_jax_policy(path, gym.make("mobile_envs/DiffDrive-v0"))
    assert load_jax_policy(path, gym.make("mobile_envs/DiffDrive-v0", previous_action=True)).observation_size == 14
    with pytest.raises(ValueError, match="trained for robot 'diff_drive'"):
        load_jax_policy(path, gym.make("mobile_envs/Tricycle-v0", previous_action=True))
    with pytest.raises(ValueError, match="holds a 'ppo' policy"):
        make_jax_policy("sac-jax", gym.make("mobile_envs/DiffDrive-v0", previous_action=True), path)
    with pytest.raises(FileNotFoundError):
        read_policy(tmp_path / "missing.npz")
    (tmp_path / "bad.npz").write_bytes(b"not a zip")
    with pytest.raises(ValueError, match="not a readable"):
        read_policy(tmp_path / "bad.npz")
    monkeypatch.setattr("baselines.jax_policy.PRETRAINED_DIR", tmp_path / "none")  # nothing shipped
    with pytest.raises(FileNotFoundError, match="no ppo-jax policy is shipped"):
        make_jax_policy("ppo-jax", gym.make("mobile_envs/Omni-v0"))
