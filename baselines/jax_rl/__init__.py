"""Training on the JAX env (``mobile-envs train --backend jax``): PPO and SAC in plain JAX + optax.

``common`` (the training env, observation statistics, MLPs), ``ppo``, ``sac`` (the learners,
one seed each, pure functions of a pytree state), ``train`` (seeds vmapped in one jitted
program, checkpoints, resume, progress, export, Ray groups), ``bench`` (the SB3-vs-JAX training
speed of ``mobile-envs bench --training``). The exported policy runs in numpy:
``baselines.jax_policy``. Why not a library: docs/jax-training.md.
"""
