"""``predict``'s compiled law (``agents.law_kernel``) against the law's definition, ``Controller.act``.

The kernel is ``act`` traced once; ``predict`` calls it on one observation (floats), on a small
batch row by row (floats, ``FLOAT_BATCH``) and on a larger batch (numpy). Checked here, on
closed-loop observations of every elementwise law on every type (replayed open loop, so every
path sees the same inputs):

- every law on every type has a kernel (a law that falls back to the interpreted path is ~10×
  slower: the benchmark's budget depends on it);
- the kernel's actions and states equal ``act``'s (interpreted, numpy) to 1e-12 relative plus
  1e-12 of the largest action: the same operations but for ``mobile_envs.compile``'s exceptions
  (dropped x + 0, a sine of a wrapped angle; measured ≤ 1e-11 relative);
- one row at a time, a batch of 8 (floats, row by row) and a batch of 24 (numpy) give ``==``
  actions and states over the run: what lets the benchmark group scenarios without changing a
  bit;
- a law the tracer cannot follow (a Python branch on an observation entry) has no kernel and
  ``predict`` still gives ``act``'s actions.
"""

from __future__ import annotations

import functools

import gymnasium as gym
import numpy as np
import pytest
from controller_runs import closed_loop_observations

import mobile_envs  # noqa: F401
from agents import StaticDecoupling, controllers_for
from agents.base import FLOAT_BATCH, tree_leaves
from agents.law_kernel import LawKernel
from mobile_envs.backend import scalar
from mobile_envs.registry import ROBOT_ENV_IDS

ROBOTS = ("omni", "diff_drive", "steer_castor", "tricycle", "double_steer")
LAWS = ("static", "dynamic", "hybrid", "lyapunov", "pure_pursuit", "stanley")
PAIRS = [(robot, law) for robot in ROBOTS for law in LAWS if law in controllers_for(robot)]
ROWS = 24  # > FLOAT_BATCH: the numpy path; its first 8 rows: the float loop
STEPS = 40


@functools.cache
def recorded(robot: str, law: str):
    """(controller, observations (T, N, k) float64) of a closed-loop rollout from spread poses, with noise."""
    rng = np.random.default_rng(3)
    poses = np.column_stack([rng.uniform(1.5, 2.5, ROWS), rng.uniform(-0.5, 0.5, ROWS), rng.uniform(-3, 3, ROWS)])
    controller, observations = closed_loop_observations(ROBOT_ENV_IDS[robot], law, poses, STEPS, 0.02)
    return controller, observations.astype(np.float64)


def test_the_batch_sizes_cover_both_batch_paths():
    assert 8 <= FLOAT_BATCH < ROWS


@pytest.mark.parametrize(("robot", "law"), PAIRS)
def test_every_law_on_every_type_has_a_kernel(robot, law):
    controller, _ = recorded(robot, law)
    assert controller._law_kernel(controller.nominal_params) is not None


@pytest.mark.parametrize(("robot", "law"), PAIRS)
def test_kernel_equals_the_interpreted_law(robot, law):
    controller, observations = recorded(robot, law)
    params = controller.nominal_params
    kernel = LawKernel(controller, params, controller.initial_state(scalar, 0.0))
    act_state = controller.initial_state(np, np.zeros(ROWS))
    kernel_state = act_state
    scale = max(float(np.max(np.abs(controller.action_high))), 1.0)
    for observation in observations:
        *expected, act_state = controller.act(np, params, list(observation.T), act_state)
        actions, kernel_state = kernel(np, observation.T, params, kernel_state, rows=ROWS)
        for got, want in zip(actions, expected, strict=True):
            np.testing.assert_allclose(np.broadcast_to(got, (ROWS,)), want, rtol=1e-12, atol=1e-12 * scale)
        for got, want in zip(tree_leaves(kernel_state), tree_leaves(act_state), strict=True):
            np.testing.assert_allclose(np.asarray(got, dtype=np.float64), np.asarray(want, dtype=np.float64),
                                       rtol=1e-12, atol=1e-12)  # fmt: skip


@pytest.mark.parametrize(("robot", "law"), PAIRS)
def test_one_row_a_small_batch_and_a_large_batch_agree_bit_for_bit(robot, law):
    controller, observations = recorded(robot, law)
    small = 8
    row_states: list = [None] * small
    small_state = large_state = None
    for observation in observations:
        large, large_state = controller.predict(observation, large_state)
        batch, small_state = controller.predict(observation[:small], small_state)
        rows = []
        for j in range(small):
            action, row_states[j] = controller.predict(observation[j], row_states[j])
            rows.append(action)
        assert np.array_equal(batch, large[:small])
        assert np.array_equal(np.array(rows), batch)
    if large_state is not None:
        for j in range(small):
            for got, want in zip(tree_leaves(row_states[j]), tree_leaves(large_state), strict=True):
                assert got == want[j]


class BranchingStatic(StaticDecoupling):
    """The static law with a Python ``if`` on an observation entry: the tracer cannot follow it."""

    def law(self, xp, nominal, fields, angles, state):
        twist, steering, state = super().law(xp, nominal, fields, angles, state)
        if fields["reference_speed"] > 1e9:  # never true; a traced value has no truth value
            twist = (0.0 * twist[0], *twist[1:])
        return twist, steering, state


def test_a_law_the_tracer_cannot_follow_runs_interpreted():
    env = gym.make("mobile_envs/DiffDrive-v0")
    controller = BranchingStatic.from_env(env)
    observation, _ = env.reset(seed=0)
    assert controller._law_kernel(controller.nominal_params) is None
    action, _ = controller.predict(observation)
    *expected, _ = controller.act(scalar, controller.nominal_params, list(map(float, observation)), ())
    np.testing.assert_array_equal(action, np.array(expected, dtype=np.float32))


@pytest.mark.parametrize(("robot", "law"), [("diff_drive", "dynamic"), ("tricycle", "lyapunov")])
def test_over_rows_takes_each_rows_own_parameters(robot, law):
    """Parameters with one value per row (the benchmark's ε per row, ``robot.nominal_params`` of an array): each row
    of ``over_rows`` gets the actions and state of that row alone with its own float parameters, bit for bit."""
    controller, observations = recorded(robot, law)
    errors = np.linspace(-0.1, 0.1, 6)
    task = gym.make(ROBOT_ENV_IDS[robot]).unwrapped.task
    per_row = task.nominal_params(errors)
    alone = [task.nominal_params(float(e)) for e in errors]
    assert any(np.ndim(v) == 1 for k, v in vars(per_row).items() if k != "table")
    kernel = LawKernel(controller, alone[0], controller.initial_state(scalar, 0.0))
    state = controller.initial_state(np, np.zeros(len(errors)))
    states = [controller.initial_state(scalar, 0.0)] * len(errors)
    for observation in observations[:10]:
        rows = observation[: len(errors)].tolist()
        actions, state = kernel.over_rows(rows, per_row, state)
        for j, params in enumerate(alone):
            own, states[j] = kernel(scalar, rows[j], params, states[j])
            assert actions[j].tolist() == [float(a) for a in own]
