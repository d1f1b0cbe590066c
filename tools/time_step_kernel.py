"""The fused step kernel of a native vector env alone: microseconds per call at N sub-envs (numpy, float64).

    python tools/time_step_kernel.py Tricycle [--envs 4096] [--keep-temporaries]

One random action from the action space (seed 0), the kernel called 9 × 50 times on the same state;
the minimum of the 9 is printed. ``--keep-temporaries``: the kernel compiled without the ``del`` of each
temporary after its last read (``mobile_envs.compile._free_dead``), for the comparison. ``mobile-envs bench``
measures the whole step against CartPoleVectorEnv.
"""

from __future__ import annotations

import argparse
import timeit

import gymnasium as gym
import numpy as np

import mobile_envs  # noqa: F401  (registers the ids)
from mobile_envs import compile as compiler


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("robot", help="an id's name, e.g. Tricycle for mobile_envs/Tricycle-v0")
    parser.add_argument("--envs", type=int, default=4096)
    parser.add_argument("--keep-temporaries", action="store_true", help="compile without the del statements")
    args = parser.parse_args()
    if args.keep_temporaries:
        compiler._free_dead = lambda lines, returned: list(lines)
    env = gym.make_vec(f"mobile_envs/{args.robot}-v0", num_envs=args.envs, vectorization_mode="vector_entry_point")
    vector = env.unwrapped
    vector.reset(seed=0)
    vector.action_space.seed(0)
    action = vector.action_space.sample()
    vector.step(action)
    kernel = vector._kernel
    before = kernel.tree.flatten(vector._state)
    arguments = (np, before, tuple(action.T), vector._param_leaves, (), kernel.trig(np, before))
    seconds = min(timeit.repeat(lambda: kernel.function(*arguments), number=50, repeat=9)) / 50
    print(f"{args.robot} at N = {args.envs}: {seconds * 1e6:.0f} us per kernel call")


if __name__ == "__main__":
    main()
