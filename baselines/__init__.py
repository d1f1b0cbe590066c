"""Baselines: PPO training and evaluation, benchmarks, figures and the ``mobile-envs`` command line."""
