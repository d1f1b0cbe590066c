"""Rendering: frames of the right shape that show the robot, its wheels, the path and the trace."""

from __future__ import annotations

import sys

import gymnasium as gym
import numpy as np
import pytest
from env_commands import command_scale, straight_command

import mobile_envs
from mobile_envs.backend import take_rows
from mobile_envs.rendering import BACKGROUND, BODY, PATH, WHEEL, Renderer

pytest.importorskip("pygame")


def make(env_id: str, **kwargs):
    env = gym.make(env_id, render_mode="rgb_array", **kwargs)
    env.reset(seed=0)
    return env


def pixel(frame: np.ndarray, renderer: Renderer, point) -> np.ndarray:
    """The colour of the frame at a world point [m]."""
    ((u, v),) = renderer.world_to_pixel(np.asarray(point, dtype=np.float64))
    return frame[int(v), int(u)]


def pose_of(env) -> np.ndarray:
    """(x, y, θ) of the single env's robot."""
    robot = env.unwrapped.state.robot
    return np.array([robot.x, robot.y, robot.theta])


def forward_action(env_id: str) -> np.ndarray:
    """A command that drives the robot forward and turns it (diff drive: V = 1 m/s, ω = 2.5 rad/s)."""
    if "DiffDrive" in env_id:
        return np.array([30.0, 10.0], dtype=np.float32)
    steering = command_scale(env_id) < 5.0
    return np.where(steering, 2.0, 0.9 * straight_command(env_id, 1.0) + 5.0 * ~steering).astype(np.float32)


@pytest.mark.parametrize("env_id", mobile_envs.ENV_IDS)
def test_rgb_array_frame_shows_the_robot(env_id):
    env = make(env_id)
    frame = env.render()
    assert frame.shape == (600, 600, 3) and frame.dtype == np.uint8
    assert len(np.unique(frame.reshape(-1, 3), axis=0)) >= 6  # background, grid, path, body, wheels, point
    renderer = env.unwrapped._renderer
    pose = pose_of(env)
    assert tuple(pixel(frame, renderer, pose[:2])) != BACKGROUND
    assert np.sum(np.all(frame == BODY, axis=-1)) > 20  # the body is filled
    env.close()


@pytest.mark.parametrize("env_id", mobile_envs.ENV_IDS)
def test_frame_changes_and_trace_grows(env_id):
    env = make(env_id)
    renderer = env.unwrapped._renderer
    first = env.render()
    assert len(renderer.trace) == 1  # the start pose
    for _ in range(30):
        env.step(forward_action(env_id))
    assert len(renderer.trace) == 31
    assert np.allclose(renderer.trace[-1], pose_of(env)[:2])
    assert np.any(env.render() != first)
    env.reset(seed=1)
    assert len(renderer.trace) == 1
    env.close()


def test_view_fits_the_seed_circle():
    # Seed circle R = 2 m plus a 0.5 m margin: 5 m over 600 px, centred on the origin.
    env = make("mobile_envs/DiffDrive-v0")
    frame = env.render()
    renderer = env.unwrapped._renderer
    assert np.allclose(
        renderer.world_to_pixel(np.array([[0.0, 0.0], [2.0, 0.0], [0.0, 2.0]])),
        [(300, 300), (540, 300), (300, 60)],
        atol=0.1,
    )  # 0.1 px: the path is sampled
    # the path's far side (the robot starts at (2, 0)) is drawn, within a pixel of (-2, 0)
    ((u, v),) = renderer.world_to_pixel(np.array([-2.0, 0.0]))
    near = frame[int(v) - 1 : int(v) + 2, int(u) - 1 : int(u) + 2]
    assert np.any(np.all(near == PATH, axis=-1))
    assert not np.any(np.all(frame[250:350, 250:350] == PATH, axis=-1))  # and not at the centre
    env.close()


def test_view_keeps_a_robot_that_leaves_the_path():
    env = make("mobile_envs/DiffDrive-v0", max_position_error=10.0)
    env.reset(seed=0, options={"pose": (6.0, -4.0, 0.0)})
    env.render()
    ((u, v),) = env.unwrapped._renderer.world_to_pixel(np.array([6.0, -4.0]))
    assert 0 <= u < 600 and 0 <= v < 600
    env.close()


def test_diff_drive_wheels_use_the_true_half_track():
    # The controller's half-track is 20 % larger; the drawing shows the robot as it is.
    env = make("mobile_envs/DiffDrive-v0", model_error=0.2)
    frame = env.render()
    renderer, task = env.unwrapped._renderer, env.unwrapped.task
    x, y, heading = pose_of(env)
    left = np.array([-np.sin(heading), np.cos(heading)])
    for side in (1.0, -1.0):
        assert tuple(pixel(frame, renderer, (x, y) + side * task.params.half_track * left)) == WHEEL
        nominal = env.unwrapped.nominal_params.half_track
        assert tuple(pixel(frame, renderer, (x, y) + side * nominal * left)) != WHEEL
    env.close()


def test_tricycle_front_wheel_is_steered():
    env = make("mobile_envs/Tricycle-v0")
    steering = 1.0
    env.reset(seed=0, options={"steering_angle": steering})
    frame = env.render()
    renderer, params = env.unwrapped._renderer, env.unwrapped.task.params
    x, y, heading = pose_of(env)
    front = np.array([x, y]) + params.wheelbase * np.array([np.cos(heading), np.sin(heading)])
    along_wheel = 0.8 * params.wheel_radius * np.array([np.cos(heading + steering), np.sin(heading + steering)])
    along_heading = 0.8 * params.wheel_radius * np.array([np.cos(heading), np.sin(heading)])
    assert tuple(pixel(frame, renderer, front)) == WHEEL
    assert tuple(pixel(frame, renderer, front + along_wheel)) == WHEEL
    assert tuple(pixel(frame, renderer, front - along_wheel)) == WHEEL
    assert tuple(pixel(frame, renderer, front + along_heading)) != WHEEL  # not drawn straight ahead
    left = np.array([-np.sin(heading), np.cos(heading)])
    for side in (1.0, -1.0):  # the rear wheels at ±a
        assert tuple(pixel(frame, renderer, np.array([x, y]) + side * params.rear_half_axle * left)) == WHEEL
    env.close()


@pytest.mark.parametrize("env_id", mobile_envs.ENV_IDS)
def test_vector_env_renders_one_frame_per_sub_env(env_id):
    envs = gym.make_vec(
        env_id, num_envs=3, vectorization_mode="vector_entry_point", render_mode="rgb_array", initial_error=(0.5, 0.5)
    )
    envs.reset(seed=0)
    first = envs.render()
    assert isinstance(first, tuple) and len(first) == 3
    assert all(frame.shape == (600, 600, 3) and frame.dtype == np.uint8 for frame in first)
    assert not np.array_equal(first[0], first[1])  # different random starts, different frames
    for _ in range(10):
        envs.step(np.tile(forward_action(env_id), (3, 1)))
    assert all(len(renderer.trace) == 11 for renderer in envs.unwrapped._renderers.values())
    assert np.any(envs.render()[2] != first[2])
    envs.close()


def test_vector_frames_equal_the_single_envs_frames():
    """Frame i of the vector env is what the single env seeded seed + i draws."""
    kwargs = {"trajectory": "random", "initial_error": (0.3, 0.3)}
    envs = gym.make_vec("mobile_envs/DiffDrive-v0", num_envs=2, vectorization_mode="vector_entry_point",
                        render_mode="rgb_array", **kwargs)  # fmt: skip
    envs.reset(seed=4)
    single = make("mobile_envs/DiffDrive-v0", **kwargs)
    single.reset(seed=5)
    np.testing.assert_array_equal(envs.render()[1], single.render())


def test_vector_autoreset_restarts_the_trace():
    envs = gym.make_vec(
        "mobile_envs/DiffDrive-v0",
        num_envs=2,
        vectorization_mode="vector_entry_point",
        render_mode="rgb_array",
        episode_seconds=0.05,
    )  # 5 steps per episode
    envs.reset(seed=0)
    envs.render()
    for _ in range(8):
        envs.step(np.zeros((2, 2), dtype=np.float32))
    renderer = envs.unwrapped._renderers[0]
    assert len(renderer.trace) == envs.unwrapped.state.step[0] + 1 == 3  # steps 6, 7, 8 of the second episode
    envs.close()


def test_random_reference_path_is_the_drawn_rows():
    envs = gym.make_vec("mobile_envs/DiffDrive-v0", num_envs=3, vectorization_mode="vector_entry_point",
                        render_mode="rgb_array", trajectory="random")  # fmt: skip
    envs.reset(seed=0)
    envs.render()
    task, state = envs.unwrapped.task, envs.unwrapped.state
    path = envs.unwrapped._renderers[1].reference_path()
    times = np.linspace(0.0, task.max_steps * task.dt, len(path))
    episode = take_rows(state.episode, [1, 1, 1])
    for k in (0, 57, len(path) - 1):
        reference = task.reference.evaluate(np, task.reference_params, episode, np.full(3, times[k]))
        assert np.allclose(path[k], [reference.x[0], reference.y[0]])
    assert not np.allclose(path, envs.unwrapped._renderers[2].reference_path())


@pytest.mark.parametrize("env_id", mobile_envs.ENV_IDS)
def test_human_mode_under_the_dummy_driver(env_id, monkeypatch):
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    env = gym.make(env_id, render_mode="human")
    env.reset(seed=0)
    for _ in range(3):
        env.step(forward_action(env_id))
    assert env.render() is None
    assert env.unwrapped._renderer._window is not None
    env.close()


@pytest.mark.filterwarnings("ignore:.*render_mode='ansi'")
def test_invalid_render_mode_is_refused():
    with pytest.raises(ValueError, match="render_mode"):
        gym.make("mobile_envs/DiffDrive-v0", render_mode="ansi")
    with pytest.raises(ValueError, match="render_mode"):
        gym.make_vec(
            "mobile_envs/Tricycle-v0", num_envs=2, vectorization_mode="vector_entry_point", render_mode="human"
        )
    with pytest.raises(ValueError, match="render_mode"):
        Renderer(gym.make("mobile_envs/Tricycle-v0").unwrapped, render_mode="rgb")
    envs = gym.make_vec("mobile_envs/Tricycle-v0", num_envs=2, vectorization_mode="vector_entry_point")
    with pytest.raises(ValueError, match="row"):
        Renderer(envs.unwrapped, row=2)


def test_missing_pygame_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "pygame", None)  # makes `import pygame` fail
    with pytest.raises(gym.error.DependencyNotInstalled, match=r"mobile-envs\[render\]"):
        Renderer(gym.make("mobile_envs/DiffDrive-v0").unwrapped)


def test_human_mode_without_a_display_draws_off_screen_quietly():
    """Headless ``check_env`` (it opens every render mode): no SDL "XDG_RUNTIME_DIR is invalid" line."""
    import os
    import subprocess
    import sys

    pytest.importorskip("pygame")
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY", "SDL_VIDEODRIVER",
                                                           "XDG_RUNTIME_DIR")}
    code = (
        "import gymnasium as gym, mobile_envs\n"
        "from gymnasium.utils.env_checker import check_env\n"
        "for env_id in mobile_envs.ENV_IDS[:2]:\n"
        "    check_env(gym.make(env_id).unwrapped)\n"
    )
    result = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert "XDG_RUNTIME_DIR" not in result.stderr + result.stdout
    assert result.stderr.count("WARN: render_mode=\"human\" without a display") == 1
