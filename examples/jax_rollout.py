"""The JAX env (the `jax` extra): 256 episodes rolled out in one jitted lax.scan, vmapped over keys.

Run: python examples/jax_rollout.py
"""

import jax
import jax.numpy as jnp

from mobile_envs.jax_env import make_jax

env = make_jax("mobile_envs/DiffDrive-v0", trajectory="random")
params = env.default_params
batch, steps = 256, 500


@jax.jit
def rollout(key):
    reset_key, step_key = jax.random.split(key)
    _, state = jax.vmap(env.reset, in_axes=(0, None))(jax.random.split(reset_key, batch), params)
    step = jax.vmap(env.step, in_axes=(0, 0, 0, None))

    def body(state, key):
        action = jnp.full((batch, 2), 20.0)  # both wheels at 20 rad/s: a straight run at 1 m/s
        # gymnax >= 1.0: (obs, state, reward, terminated, truncated, info), autoreset inside
        _, state, reward, _, _, _ = step(jax.random.split(key, batch), state, action, params)
        return state, reward

    _, rewards = jax.lax.scan(body, state, jax.random.split(step_key, steps))
    return rewards  # (steps, batch)


rewards = rollout(jax.random.key(0))
print(f"rewards {rewards.shape}, mean {float(rewards.mean()):.3f}")
