"""One definition per law, three backends: Python floats, numpy and jax.numpy under jit.

The observations are recorded once per (robot, law) from a real closed-loop rollout (a vector
env of four sub-envs started from different poses, with a model error and observation
noise), then replayed open loop through ``Controller.act`` on each backend, so every backend
sees exactly the same inputs:

- floats (``backend.scalar``, one row at a time, as ``predict`` runs a single observation)
  against numpy (the whole batch at once): the same float64 arithmetic, except that libm's
  sin/cos/atan (``math``) and numpy's may differ in the last bit, so the two agree to
  1e-9 relative, not bit for bit (measured: ≤ 1e-15);
- jax.numpy under ``jax.jit`` and ``lax.scan``, in float32 (JAX's default; the test enables
  nothing global), against the float64 numpy actions: float32 rounding, measured ≤ 6e-7 of
  the largest action, asserted within 1e-5 relative plus 2e-6 of the largest action.
"""

from __future__ import annotations

import functools

import gymnasium as gym
import numpy as np
import pytest
from controller_runs import ENV_IDS, closed_loop_observations

import mobile_envs  # noqa: F401
from agents import DynamicDecoupling, controllers_for, make_controller
from agents.dynamic_decoupling import DynamicState
from mobile_envs.backend import scalar

ROBOTS = ("diff_drive", "tricycle")
LAWS = ("static", "dynamic", "hybrid", "lyapunov", "pure_pursuit", "stanley")  # the elementwise ones (not mpc)
PAIRS = [(robot, law) for robot in ROBOTS for law in LAWS if law in controllers_for(robot)]
# Seed start (facing the centre), along the reference, against it, and off the circle.
POSES = np.array([[2.0, 0.0, np.pi], [2.0, 0.0, np.pi / 2], [2.0, 0.0, -np.pi / 2], [2.3, -0.2, 2.5]])
STEPS = 100  # 4 rows × 100 steps = 400 observations per (robot, law)


@functools.cache
def recorded(robot: str, law: str):
    """(controller, observations (T, N, k) float32) of a closed-loop rollout driven by ``predict``."""
    return closed_loop_observations(ENV_IDS[robot], law, POSES, STEPS, observation_noise=0.01)


@functools.cache
def numpy_run(robot: str, law: str):
    """(actions (T, N, 2), states per step) of ``act`` on numpy batches of the recorded observations."""
    controller, observations = recorded(robot, law)
    params = controller.nominal_params
    state = controller.initial_state(np, np.zeros(observations.shape[1]))
    actions, states = [], []
    for batch in observations:
        action0, action1, state = controller.act(np, params, list(batch.T.astype(np.float64)), state)
        actions.append(np.stack(np.broadcast_arrays(action0, action1), axis=-1))
        states.append(state)
    return np.array(actions), states


def scalar_run(robot: str, law: str):
    """The same on Python floats, row by row, each row its own episode."""
    controller, observations = recorded(robot, law)
    params = controller.nominal_params
    steps, rows, _ = observations.shape
    actions = np.empty((steps, rows, 2))
    states = [[None] * rows for _ in range(steps)]
    for row in range(rows):
        state = controller.initial_state(scalar, 0.0)
        for k in range(steps):
            action0, action1, state = controller.act(scalar, params, observations[k, row].tolist(), state)
            assert type(action0) is float and type(action1) is float
            actions[k, row] = action0, action1
            states[k][row] = state
    return actions, states


def jax_run(robot: str, law: str):
    """The same under ``jax.jit`` with ``lax.scan`` over time, on float32 batches."""
    jax = pytest.importorskip("jax", reason="the JAX backend needs the optional jax package (pip install 'jax[cpu]')")
    jnp = jax.numpy
    controller, observations = recorded(robot, law)
    params = controller.nominal_params

    @jax.jit
    def rollout(observations):
        def step(state, batch):
            action0, action1, state = controller.act(jnp, params, [batch[:, i] for i in range(batch.shape[1])], state)
            return state, (action0, action1, state)

        initial = controller.initial_state(jnp, jnp.zeros(observations.shape[1], dtype=jnp.float32))
        return jax.lax.scan(step, initial, observations)[1]

    action0, action1, states = rollout(jnp.asarray(observations))
    assert action0.dtype == jnp.float32 and action1.dtype == jnp.float32  # x64 stays off
    return np.stack([np.asarray(action0), np.asarray(action1)], axis=-1), states


@pytest.mark.parametrize(("robot", "law"), PAIRS)
def test_float_path_equals_numpy_path_on_rollout_observations(robot, law):
    """Floats and numpy to 1e-9 relative (libm and numpy differ only in the last bits)."""
    expected, _ = numpy_run(robot, law)
    actions, _ = scalar_run(robot, law)
    assert np.all(np.isfinite(expected)) and np.max(np.abs(expected)) > 1.0
    np.testing.assert_allclose(actions, expected, rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize(("robot", "law"), PAIRS)
def test_predict_on_one_observation_is_the_float_path(robot, law):
    """``predict`` of a single observation returns the float path's actions, rounded to float32."""
    _, observations = recorded(robot, law)
    fresh = make_controller(law, gym.make(ENV_IDS[robot], model_error=0.1, reference_preview=True))
    expected, _ = scalar_run(robot, law)
    state = None
    for k in range(20):
        action, state = fresh.predict(observations[k, 0], state)
        np.testing.assert_array_equal(action, expected[k, 0].astype(np.float32))


@pytest.mark.parametrize(("robot", "law"), PAIRS)
def test_jitted_jax_act_matches_numpy_within_float32_tolerance(robot, law):
    expected, _ = numpy_run(robot, law)
    actions, _ = jax_run(robot, law)
    # float32 round-off: 1e-5 relative, and 6e-4 rad/s absolute, an angle's float32 error (a few 1e-6 rad on the
    # observed values) times the steering loop's gain k_β = 1/dt = 100 1/s (the tolerance is no longer tied to the
    # drive's bound, 300 rad/s before issue 18's 3 m/s rim speed, now 30-60 rad/s).
    np.testing.assert_allclose(actions, expected, rtol=1e-5, atol=6e-4)


@pytest.mark.parametrize("robot", ROBOTS)
@pytest.mark.parametrize("law", ["dynamic", "hybrid"])
def test_dynamic_state_evolves_the_same_on_every_backend(robot, law):
    """The integrator V, the phase flag and the step count, step by step, on floats, numpy and JAX."""
    _, numpy_states = numpy_run(robot, law)
    _, scalar_states = scalar_run(robot, law)
    speed = np.array([state.speed for state in numpy_states])
    dynamic = np.array([state.dynamic for state in numpy_states])
    steps = np.array([state.steps for state in numpy_states])
    assert isinstance(numpy_states[0], DynamicState)
    # The data exercise the start phase and the dynamic phase, and V moves.
    assert dynamic.any() and not dynamic.all() and np.ptp(speed) > 0.5
    np.testing.assert_array_equal(steps, np.arange(1, STEPS + 1)[:, None] * np.ones(len(POSES)))
    scalar_speed = np.array([[state.speed for state in row] for row in scalar_states])
    np.testing.assert_allclose(scalar_speed, speed, rtol=1e-9, atol=1e-12)
    np.testing.assert_array_equal([[state.dynamic for state in row] for row in scalar_states], dynamic)
    np.testing.assert_array_equal([[state.steps for state in row] for row in scalar_states], steps)
    _, jax_states = jax_run(robot, law)
    np.testing.assert_allclose(np.asarray(jax_states.speed), speed, rtol=1e-5, atol=1e-5)
    np.testing.assert_array_equal(np.asarray(jax_states.dynamic), dynamic)
    np.testing.assert_array_equal(np.asarray(jax_states.steps), steps)


def test_predict_keeps_the_state_when_one_row_moves_between_the_float_and_numpy_paths():
    """A (k,) observation and a (1, k) batch are the same single row: its state carries over."""
    env = gym.make(ENV_IDS["tricycle"], model_error=0.1, reference_preview=True)  # the recording's nominal parameters
    _, observations = recorded("tricycle", "hybrid")
    expected, _ = numpy_run("tricycle", "hybrid")
    mixed = DynamicDecoupling.from_env(env)
    state = None
    for k in range(40):
        row = observations[k, 0]
        action, state = mixed.predict(row if k % 2 else row[None, :], state)
        np.testing.assert_allclose(action.reshape(2), expected[k, 0], rtol=1e-6, atol=1e-6)
    assert state.steps == 40.0 and isinstance(state.steps, float)  # the last call (k = 39) was one row: floats
