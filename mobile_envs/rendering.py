"""Top-view rendering of one sub-env with pygame (imported lazily, only when rendering).

The frame shows, in the world frame with equal scales on both axes and a 1 m grid:

- the reference path h^d(t) over the episode (grey) and the current reference point (red);
- the robot's trace: the positions of O_m recorded since the episode started (blue);
- the robot, drawn with its TRUE parameters (drawing is not a policy) from the robot protocol's
  ``wheel_poses(state, params)`` (every robot is a wheel table): a disc through its outermost
  wheel, an arm from O_m to each wheel's contact point, each wheel a rectangle of length 2r
  (its diameter) in its plane ψ (steerable wheels and simulated castors at their state's
  angles, passive castors at their table angle), and the heading e_θ.

The view is fitted once per episode to the reference path (with a margin) and grows, until
the next episode, whenever the robot would leave it. An episode change is seen either by
``reset()`` or by the step counter of the drawn row going back (the vector env's autoreset).

A key at the bottom names the colours. ``render_mode="rgb_array"`` draws off-screen (a
pygame Surface: no window and no video driver) and returns an (H, W, 3) uint8 array;
``"human"`` opens a window and paces it at ``fps`` frames per second (the env's
``render_fps`` = 1 / dt: real time). On a machine without a display (no ``DISPLAY`` nor
``WAYLAND_DISPLAY``, e.g. CI or Gymnasium's ``check_env`` on a server) ``"human"`` draws to
SDL's dummy driver instead, with one warning, unless ``SDL_VIDEODRIVER`` says otherwise.

The renderer reads the env through ``env.render_view(row) -> (task, state, tracking)``, the
row's state and tracking as Python floats.
"""

from __future__ import annotations

import math
import os
from typing import Any

import numpy as np
from gymnasium.error import DependencyNotInstalled

from mobile_envs.validation import check_choice

Array = np.ndarray

RENDER_MODES = ("human", "rgb_array")
PATH_SAMPLES = 400  # points of the drawn reference path
VIEW_MARGIN = 0.5  # [m] around the reference path
MIN_VIEW = 1.0  # [m] smallest side of the view (a reference that stands still)
GRID_STEP = 1.0  # [m]

BACKGROUND = (250, 250, 248)
GRID = (226, 226, 222)
PATH = (150, 150, 150)
TRACE = (40, 110, 220)
REFERENCE_POINT = (220, 40, 40)
BODY = (255, 190, 60)
OUTLINE = (60, 60, 60)
WHEEL = (30, 30, 30)
TEXT = (40, 40, 40)
KEY = ((PATH, "reference path"), (REFERENCE_POINT, "h^d(t)"), (TRACE, "trace of O_m"), (BODY, "robot, true size"),
       (GRID, "grid 1 m"))  # fmt: skip


class Renderer:
    """Draws sub-env ``row`` of a mobile_envs env (see the module docstring).

    Args:
        env: the env to draw (read only), with ``render_view(row)`` and ``num_envs`` (1 if absent).
        row: which sub-env to draw.
        render_mode: ``"rgb_array"`` or ``"human"``.
        fps: frame rate of the ``"human"`` window [1/s].
        size: (width, height) of the frame [px].
    """

    def __init__(
        self,
        env: Any,
        row: int = 0,
        render_mode: str = "rgb_array",
        fps: float = 50,
        size: tuple[int, int] = (600, 600),
    ) -> None:
        check_choice("render_mode", render_mode, RENDER_MODES)
        num_envs = getattr(env, "num_envs", 1)
        if not 0 <= row < num_envs:
            raise ValueError(f"row must be in [0, {num_envs - 1}] (the sub-env to draw), got {row!r}")
        self.env, self.row, self.render_mode, self.fps = env, int(row), render_mode, fps
        self.task = env.task
        self.size = (int(size[0]), int(size[1]))
        os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
        try:
            import pygame
        except ImportError as error:
            raise DependencyNotInstalled('pygame is not installed, run `pip install "mobile-envs[render]"`') from error
        self._pygame = pygame
        pygame.font.init()
        self._font = pygame.font.Font(None, 22)
        self._surface = pygame.Surface(self.size)
        self._window: Any = None
        self._clock: Any = None
        self.trace: list[tuple[float, float]] = []
        self._last_step = -1
        self._path: Array | None = None
        self._bounds: Array | None = None  # (x_min, y_min, x_max, y_max) [m]
        self._origin = np.zeros(2)  # world point [m] at the bottom-left pixel
        self._scale = 1.0  # [px/m]

    # -- episode life -------------------------------------------------------------------------
    def reset(self) -> None:
        """Forget the trace and the view: a new episode starts."""
        self.trace = []
        self._last_step = -1
        self._path = None
        self._bounds = None

    def record(self) -> None:
        """Append the current position of O_m to the trace (called after every reset and step)."""
        _, state, _ = self.env.render_view(self.row)
        step = int(state.step)
        if step < self._last_step:  # the row was reset without reset() (autoreset)
            self.reset()
        elif step == self._last_step:
            return
        self._last_step = step
        self.trace.append((state.robot.x, state.robot.y))

    # -- geometry -------------------------------------------------------------------------------
    def reference_path(self) -> Array:
        """h^d(t) of the drawn row at ``PATH_SAMPLES`` times over the episode, shape (PATH_SAMPLES, 2) [m]."""
        task, state, _ = self.env.render_view(self.row)
        times = np.linspace(0.0, task.max_steps * task.dt, PATH_SAMPLES)
        reference = task.reference.evaluate(np, task.reference_params, state.episode, times)
        return np.stack(np.broadcast_arrays(reference.x, reference.y), axis=-1).astype(np.float64)

    def _fit_view(self, pose: Array, reference_point: Array) -> None:
        """Set the world-to-pixel map (origin, scale); grow the view to keep the robot in."""
        if self._path is None:
            self._path = self.reference_path()
            self._bounds = np.concatenate([self._path.min(axis=0) - VIEW_MARGIN, self._path.max(axis=0) + VIEW_MARGIN])
        reach = self._robot_reach()
        points = np.vstack([pose[None, :2] - reach, pose[None, :2] + reach, reference_point[None]])
        low = np.minimum(self._bounds[:2], points.min(axis=0))
        high = np.maximum(self._bounds[2:], points.max(axis=0))
        self._bounds = np.concatenate([low, high])
        span = np.maximum(high - low, MIN_VIEW)
        width, height = self.size
        self._scale = min(width / span[0], height / span[1])
        self._origin = (low + high) / 2.0 - np.array([width, height]) / (2.0 * self._scale)

    def world_to_pixel(self, points: Array) -> list[tuple[float, float]]:
        """World points (k, 2) [m] -> pixel coordinates (u right, v down) in the last frame drawn."""
        pixels = (np.atleast_2d(points) - self._origin) * self._scale
        return [(float(u), float(self.size[1] - v)) for u, v in pixels]

    def _true_params(self) -> Any:
        """The parameters of the plant the drawn row runs (drawing is not a policy)."""
        task, state, _ = self.env.render_view(self.row)
        return task.true_params(state)

    def _robot_reach(self) -> float:
        """Radius [m] around O_m that holds the whole drawn robot."""
        params = self._true_params()
        _, state, _ = self.env.render_view(self.row)
        return max(math.hypot(x, y) + r for x, y, _, r in self.task.robot.wheel_poses(state.robot, params))

    # -- drawing --------------------------------------------------------------------------------
    def draw(self) -> Array | None:
        """Draw the current frame: an (H, W, 3) uint8 array for ``"rgb_array"``, None for ``"human"``."""
        pygame = self._pygame
        task, state, tracking = self.env.render_view(self.row)
        robot = state.robot
        pose = np.array([robot.x, robot.y, robot.theta], dtype=np.float64)
        reference_point = np.array([tracking.reference.x, tracking.reference.y], dtype=np.float64)
        self._fit_view(pose, reference_point)
        surface = self._surface
        surface.fill(BACKGROUND)
        self._draw_grid()
        pygame.draw.lines(surface, PATH, False, self.world_to_pixel(self._path), 2)
        if len(self.trace) > 1:
            pygame.draw.lines(surface, TRACE, False, self.world_to_pixel(np.array(self.trace)), 2)
        self._draw_robot(pose, task.robot.wheel_poses(robot, self._true_params()))
        pygame.draw.circle(surface, REFERENCE_POINT, self.world_to_pixel(reference_point)[0], 5)
        distance = np.hypot(*(reference_point - pose[:2]))
        self._draw_text(
            f"{task.robot.name}, {task.trajectory_name}   t = {state.step * task.dt:.2f} s   "
            f"|h^d - O_m| = {distance:.3f} m",
            (8, 6),
        )
        self._draw_key()

        if self.render_mode == "human":
            if self._window is None:
                _headless_video_driver()
                pygame.display.init()
                pygame.display.set_caption(f"mobile-envs: {task.robot.name} on {task.trajectory_name}")
                self._window = pygame.display.set_mode(self.size)
                self._clock = pygame.time.Clock()
            pygame.event.pump()
            self._window.blit(surface, (0, 0))
            pygame.display.flip()
            self._clock.tick(self.fps)
            return None
        return np.transpose(pygame.surfarray.array3d(surface), (1, 0, 2)).astype(np.uint8, copy=False)

    def _draw_grid(self) -> None:
        pygame, (width, height), origin, scale = self._pygame, self.size, self._origin, self._scale
        x_max, y_max = origin + np.array([width, height]) / scale
        for x in np.arange(np.ceil(origin[0] / GRID_STEP), np.floor(x_max / GRID_STEP) + 1) * GRID_STEP:
            u = (x - origin[0]) * scale
            pygame.draw.line(self._surface, GRID, (u, 0), (u, height))
        for y in np.arange(np.ceil(origin[1] / GRID_STEP), np.floor(y_max / GRID_STEP) + 1) * GRID_STEP:
            v = height - (y - origin[1]) * scale
            pygame.draw.line(self._surface, GRID, (0, v), (width, v))

    def _draw_key(self) -> None:
        """The colours' meaning, along the bottom edge."""
        x, y = 8, self.size[1] - 22
        for colour, label in KEY:
            self._pygame.draw.line(self._surface, colour, (x, y + 8), (x + 18, y + 8), 4)
            x = self._draw_text(label, (x + 24, y)) + 14

    def _draw_robot(self, pose: Array, wheels: list[tuple[float, float, float, float]]) -> None:
        """The robot from its wheel poses: a disc through its outermost wheel, an arm from O_m to
        each wheel, each wheel in its plane ψ at its contact point, and the heading e_θ."""
        pygame, surface, to_pixels = self._pygame, self._surface, self.world_to_pixel
        x, y, heading = pose
        rotation = np.array([[np.cos(heading), -np.sin(heading)], [np.sin(heading), np.cos(heading)]])

        def world(points: Array) -> Array:
            return np.array([x, y]) + np.atleast_2d(points) @ rotation.T

        extent = max([math.hypot(px, py) for px, py, _, _ in wheels] + [0.05])
        pygame.draw.circle(surface, BODY, to_pixels(world([0.0, 0.0]))[0], extent * self._scale)
        pygame.draw.circle(surface, OUTLINE, to_pixels(world([0.0, 0.0]))[0], extent * self._scale, 1)
        for px, py, angle, radius in wheels:
            pygame.draw.line(surface, OUTLINE, *to_pixels(world([[0.0, 0.0], [px, py]])), 2)
            along = radius * np.array([np.cos(angle), np.sin(angle)])
            across = 0.35 * radius * np.array([-np.sin(angle), np.cos(angle)])
            corners = np.array([px, py]) + np.array([along + across, along - across, -along - across, -along + across])
            pygame.draw.polygon(surface, WHEEL, to_pixels(world(corners)))
        pygame.draw.line(surface, OUTLINE, *to_pixels(world([[0.0, 0.0], [0.8 * extent, 0.0]])), 2)
        pygame.draw.circle(surface, OUTLINE, to_pixels(world([0.0, 0.0]))[0], 3)

    def _draw_text(self, text: str, position: tuple[int, int]) -> int:
        """Draw ``text`` with its top-left corner at ``position``; returns the x of its right end."""
        rendered = self._font.render(text, True, TEXT)
        self._surface.blit(rendered, position)
        return position[0] + rendered.get_width()

    def close(self) -> None:
        """Close the window (if any); the renderer must not be used afterwards."""
        if self._window is not None:
            self._pygame.display.quit()
            self._window = None


def _headless_video_driver() -> None:
    """SDL's dummy video driver when there is no display and the user chose no driver (module docstring).

    Without it SDL prints "XDG_RUNTIME_DIR is invalid or not set" on a headless machine, once per window.
    """
    if os.environ.get("SDL_VIDEODRIVER") or os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"):
        return
    from gymnasium import logger

    logger.warn('render_mode="human" without a display: drawing off-screen (SDL_VIDEODRIVER=dummy)')
    os.environ["SDL_VIDEODRIVER"] = "dummy"
