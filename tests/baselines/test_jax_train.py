"""The JAX training backend (baselines.jax_rl): a tiny jitted PPO and SAC run end to end, the exported
policy on the numpy env, and the pieces with known answers (GAE, running statistics, median seed)."""

from __future__ import annotations

import json
import textwrap
from types import SimpleNamespace

import numpy as np
import pytest

pytest.importorskip("jax")
pytest.importorskip("gymnax")
pytest.importorskip("optax")

ENV_ID = "mobile_envs/DiffDrive-v0"

# The training distribution's pieces (plant randomised per reset, previous action in the observation,
# action scaling, reward shaping, observation normalisation) on the seed circle, which compiles fastest.
TINY = textwrap.dedent(
    """\
    mobile_envs/DiffDrive-v0:
      n_envs: 4
      n_timesteps: 1024
      normalize: {norm_obs: true, norm_reward: false}
      action_scale: [60.0, 60.0]
      env_kwargs:
        episode_seconds: 1.0
        initial_error: [0.3, 1.8]
        previous_action: true
        randomize_plant:
          {plant_scale: 0.15, motor_time_constant: [0.0, 0.1], action_delay: [0, 2], wheel_slip: [0.0, 0.05]}
      eval_freq: 1024
      eval_seconds: 1.0
      checkpoint_freq: 100000
      position_penalty: 0.5
      heading_penalty: 0.5
      n_steps: 64
      batch_size: 128
      n_epochs: 2
      learning_rate: lin_3e-4
      policy_kwargs: {net_arch: [16, 16], activation_fn: tanh, log_std_init: -2.2}
    """
)


@pytest.fixture
def config_path(tmp_path):
    path = tmp_path / "tiny.yml"
    path.write_text(TINY)
    return path


def _numpy_env(run_dir):
    import gymnasium as gym

    import mobile_envs  # noqa: F401
    from baselines.jax_policy import observation_kwargs

    return gym.make(ENV_ID, episode_seconds=1.0, **observation_kwargs(run_dir / "policy.npz"))


# PPO runs in the default suite (CI's end-to-end check); SAC is marked slow: its compilation (the env's
# reset and step, ~10-20 s of CPU each on this machine, plus the learner's) alone exceeds the default budget.
@pytest.mark.parametrize("algo", ["ppo", pytest.param("sac", marks=pytest.mark.slow)])
def test_tiny_jitted_training_end_to_end(tmp_path, config_path, algo):
    from baselines.jax_policy import load_jax_policy, make_jax_policy
    from baselines.jax_rl.train import checkpoints, read_evaluations, train_jax
    from baselines.ppo_agent import evaluate_episode

    run_dir = tmp_path / "run"
    result, interrupted = train_jax(ENV_ID, run_dir, algo, seeds=2, seed=3, timesteps=2048, config_path=config_path,
                                    progress=False, chunk_steps=1024)  # fmt: skip
    assert not interrupted and result.seeds == [3, 4] and result.timesteps == 2048
    assert result.env_steps == 2 * 2048 and result.steps_per_second > 0
    assert [t for t, _ in checkpoints(run_dir)] == [2048]
    assert {p.name for p in (run_dir / "policies").iterdir()} == {"seed_3.npz", "seed_4.npz"}
    progress = (run_dir / "progress.csv").read_text().splitlines()
    assert len(progress) == 1 + 2 * 2  # header + (2 chunks × 2 seeds)
    # The periodic evaluations (every 1024 steps, in a thread beside the training) and the final one
    # share the last boundary: one row per seed and boundary.
    evaluations = [(int(r["timesteps"]), int(r["seed"])) for r in read_evaluations(run_dir)]
    assert evaluations == [(1024, 3), (1024, 4), (2048, 3), (2048, 4)]
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["median_seed"]["seed"] in (3, 4) and len(summary["seed_circle"]) == 2
    # The median seed's file is what policy.npz holds, and the numpy env runs it through predict.
    median = summary["median_seed"]["seed"]
    assert (run_dir / "policy.npz").read_bytes() == (run_dir / "policies" / f"seed_{median}.npz").read_bytes()
    env = _numpy_env(run_dir)
    policy = make_jax_policy(f"{algo}-jax", env, run_dir / "policy.npz")
    obs, _ = env.reset(seed=0)
    action, state = policy.predict(obs, deterministic=True)
    assert action.shape == (2,) and state is None and np.all(np.abs(action) <= 60.0)
    batch, _ = policy.predict(np.stack([obs, obs]))
    np.testing.assert_allclose(batch[0], action, rtol=1e-6)
    result_row = evaluate_episode(policy, env)
    assert np.isfinite(result_row["rms_position_error"]) and result_row["steps"] > 0
    other = load_jax_policy(run_dir / "policies" / "seed_3.npz", env)
    assert other.meta["seed"] == 3 and other.meta["algo"] == algo
    env.close()


def test_exported_policy_is_the_jax_actor(config_path):
    """The numpy forward pass of the export equals the JAX actor on the same (normalised) observations."""
    import jax
    import jax.numpy as jnp

    from baselines.jax_policy import JaxPolicy
    from baselines.jax_rl.common import RunningStats, init_mlp, mlp
    from baselines.jax_rl.train import make_learner, policy_meta
    from baselines.ppo_config import load_config

    config = load_config(config_path, ENV_ID)
    learner = make_learner("ppo", config)  # no env reset: the actor and the statistics are made here
    actor = init_mlp(jax.random.PRNGKey(0), (14, 16, 16, 2), [1.0, 1.0, 0.3])
    stats = RunningStats(jnp.arange(14.0) * 0.1, jnp.linspace(0.5, 2.0, 14), jnp.asarray(100.0))
    state = SimpleNamespace(params={"actor": actor, "log_std": jnp.full(2, -2.2)}, stats=stats)
    policy = JaxPolicy(learner.policy_arrays(state), policy_meta(learner, config, 0, 0))
    obs = np.random.default_rng(0).normal(size=(5, 14)).astype(np.float32)
    expected = mlp(state.params["actor"], stats.normalize(jnp.asarray(obs), 10.0), jnp.tanh)
    np.testing.assert_allclose(policy.forward(obs), np.asarray(expected), rtol=1e-4, atol=1e-6)
    action, _ = policy.predict(obs[0])
    np.testing.assert_allclose(action, 60.0 * np.clip(np.asarray(expected[0]), -1, 1), rtol=1e-4, atol=1e-5)


def test_gae_hand_computed():
    import jax.numpy as jnp

    from baselines.jax_rl.ppo import gae

    # One env, 3 steps, episode ends after step 1: γ = 0.5, λ = 0.5.
    rewards, values = jnp.array([[1.0], [2.0], [3.0]]), jnp.array([[0.5], [1.0], [2.0]])
    dones = jnp.array([[False], [True], [False]])
    out = np.asarray(gae(rewards, values, dones, jnp.array([4.0]), 0.5, 0.5))[:, 0]
    a2 = 3.0 + 0.5 * 4.0 - 2.0  # δ_2 = 3
    a1 = 2.0 - 1.0  # done: δ_1 = r − V = 1, no bootstrap
    a0 = (1.0 + 0.5 * 1.0 - 0.5) + 0.25 * a1  # δ_0 = 1, + γλ Â_1
    np.testing.assert_allclose(out, [a0, a1, a2])


def test_running_stats_equal_the_pooled_mean_and_variance():
    import jax.numpy as jnp

    from baselines.jax_rl.common import COUNT_EPSILON, RunningStats

    rng = np.random.default_rng(0)
    a, b = rng.normal(1.0, 2.0, (50, 3)), rng.normal(-1.0, 0.5, (70, 3))
    stats = RunningStats.create(3).update(jnp.asarray(a)).update(jnp.asarray(b))
    pooled = np.concatenate([a, b])
    np.testing.assert_allclose(np.asarray(stats.mean), pooled.mean(0), rtol=1e-4, atol=1e-4)
    np.testing.assert_allclose(np.asarray(stats.var), pooled.var(0), rtol=1e-3)
    assert float(stats.count) == pytest.approx(120 + COUNT_EPSILON)


def test_median_seed_is_the_lower_median_not_the_best():
    from baselines.jax_rl.train import median_seed, seed_groups

    rows = [{"seed": s, "rms_position_error": e} for s, e in zip(range(4), [0.4, 0.1, 0.3, 0.2], strict=True)]
    assert median_seed(rows)["seed"] == 3  # sorted 0.1 (1), 0.2 (3), 0.3 (2), 0.4 (0): the lower median
    assert median_seed(rows[:3])["seed"] == 2
    assert seed_groups(5, 5, 2) == [[5, 6], [7, 8], [9]]


def test_settings_refuse_what_they_do_not_implement(config_path):
    from baselines.jax_rl.ppo import PPOSettings

    with pytest.raises(ValueError, match="batch_size must divide"):
        PPOSettings(n_envs=4, n_steps=10, batch_size=16)
    with pytest.raises(ValueError, match="activation_fn"):
        PPOSettings(activation="sigmoid")


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--algo", "sac"], "--algo sac needs --backend jax"),
        (["--seeds", "4"], "--seeds needs --backend jax"),
        (["--backend", "jax", "--seeds", "0"], "--seeds must be an integer in"),
        (["--backend", "jax", "--tensorboard"], "--tensorboard is for --backend sb3"),
        (["--backend", "jax", "--seeds-per-worker", "2"], "--seeds-per-worker needs --ray-address"),
    ],
)
def test_train_cli_refuses_options_of_the_other_backend(tmp_path, capsys, argv, message):
    from baselines.cli import main

    assert main(["train", "--env", ENV_ID, "--out", str(tmp_path / "r"), *argv]) == 2
    assert message in capsys.readouterr().err


class _StopAfter:
    """A stop flag that turns on after ``checks`` polls (the loop polls once before each chunk)."""

    def __init__(self, checks: int) -> None:
        self.checks = checks

    @property
    def requested(self) -> bool:
        self.checks -= 1
        return self.checks < 0


@pytest.mark.slow
def test_an_interrupted_run_resumes_to_the_same_policies(tmp_path, config_path):
    """Stopped after one of two chunks, then resumed: the same policies, bit for bit, as the run never stopped."""
    from baselines.jax_policy import read_policy
    from baselines.jax_rl.train import checkpoints, train_jax

    options = dict(seeds=2, timesteps=2048, config_path=config_path, progress=False, chunk_steps=1024, evaluate=False)
    whole, _ = train_jax(ENV_ID, tmp_path / "whole", "ppo", **options)
    result, interrupted = train_jax(ENV_ID, tmp_path / "cut", "ppo", stop=_StopAfter(1), **options)
    assert interrupted and result.timesteps == 1024 and [t for t, _ in checkpoints(tmp_path / "cut")] == [1024]
    assert not (tmp_path / "cut" / "policies").exists()
    resumed, interrupted = train_jax(None, tmp_path / "cut", resume=True, progress=False, evaluate=False)
    assert not interrupted and resumed.timesteps == whole.timesteps == 2048
    for seed in (0, 1):
        a, _ = read_policy(tmp_path / "whole" / "policies" / f"seed_{seed}.npz")
        b, _ = read_policy(tmp_path / "cut" / "policies" / f"seed_{seed}.npz")
        assert a.keys() == b.keys() and all(np.array_equal(a[k], b[k]) for k in a)
    rows = (tmp_path / "cut" / "progress.csv").read_text().splitlines()
    assert len(rows) == 1 + 2 * 2  # the resumed run's rows continue the cut one's, none repeated


def test_pooled_resets_start_the_pool_entries_in_order():
    """An episode end starts the sub-env's next pool entry; past the last one it is reused and flagged."""
    import jax
    import jax.numpy as jnp

    from baselines.jax_rl.common import TrainingEnv

    dt = 0.02
    env = TrainingEnv(ENV_ID, 2, (60.0, 60.0), {"dt": dt, "episode_seconds": 2 * dt, "initial_error": (0.3, 1.0)})
    pool = jax.jit(env.reset_pool, static_argnums=1)(jax.random.PRNGKey(0), 2)
    _, state = jax.jit(env.reset)(jax.random.PRNGKey(1))
    step = jax.jit(env.step_pooled)
    action = jnp.zeros((2, 2))
    ends = []
    for k in range(6):  # episodes of 2 steps: ends at steps 2, 4, 6
        state, t, pool = step(jax.random.split(jax.random.PRNGKey(10 + k), 2), state, action, pool)
        if bool(t.truncated[0]):
            ends.append((np.asarray(t.obs), bool(t.reused[0])))
    assert len(ends) == 3 and np.asarray(pool.used).tolist() == [3, 3]
    np.testing.assert_array_equal(ends[0][0], np.asarray(pool.obs[0]))  # the first end starts entry 0
    np.testing.assert_array_equal(ends[1][0], np.asarray(pool.obs[1]))  # the second entry 1
    assert [reused for _, reused in ends] == [False, False, True]  # the third reuses entry 1, flagged
    np.testing.assert_array_equal(ends[2][0], np.asarray(pool.obs[1]))


@pytest.mark.slow
def test_seed_groups_merge_into_one_run(tmp_path, config_path):
    """The --ray-address path with the in-process executor (ray_address=None): two groups of one seed each,
    their policies and evaluations gathered into the run, policy.npz the median seed of both."""
    from baselines.jax_rl.train import train_jax_distributed

    result, interrupted = train_jax_distributed(
        ENV_ID, tmp_path / "run", "ppo", seeds=2, ray_address=None, seeds_per_worker=1, timesteps=1024,
        config_path=config_path,
    )  # fmt: skip
    assert not interrupted and result.seeds == [0, 1] and len(result.evaluations) == 2
    run = tmp_path / "run"
    assert {p.name for p in (run / "groups").iterdir()} == {"seeds_0-0", "seeds_1-1"}
    assert {p.name for p in (run / "policies").iterdir()} == {"seed_0.npz", "seed_1.npz"}
    median = result.median["seed"]
    assert (run / "policy.npz").read_bytes() == (run / "policies" / f"seed_{median}.npz").read_bytes()
