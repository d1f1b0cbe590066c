"""The benchmark's named, versioned suite of scenarios.

A scenario is a set of env keywords (the same for every controller) and a number of
episodes. Deterministic scenarios (no random draws anywhere) run one episode: every further
episode would repeat it exactly. Stochastic ones (random references, observation noise)
run ``--episodes`` episodes, seeded ``SEED``, ``SEED + 1``, ... so the suite is the same
every time it runs.

Suite v2 (every episode 20 s at dt = 0.01 s; v2 changed only the two plant scenarios):

==================  ==========================================================================
seed-circle         the seed scenario of docs/math.md, nominal parameters
seed-circle+10%     the same with the controller's wheel radius and track 10 % too large
seed-circle-10%     … and 10 % too small
plant+10%           the true robot 10 % larger than the controllers' model, which stays the
                    default robot (``plant_scale=0.1``: wheel radius, track, and for the tricycle
                    rear axle and wheelbase; mobile_envs/plant.py). For the IKM this is a model
                    error of 1/1.1 − 1 = −9.1 %. PPO reads no parameters, so here (and in
                    plant-10 %) the robot's size reaches it. (In v1 these were a robot
                    1/1.1 and 1/0.9 the default size, with its wheel radius and track set by
                    hand and the same IKM error as seed-circle±10 %.)
plant-10%           … 10 % smaller (``plant_scale=-0.1``; IKM error +11.1 %)
seed-stop           the seed circle, abruptly stopped at t = 10 s
smooth-stop         the seed circle braked at 0.5 m/s² to the same final point
figure-eight        lemniscate, 2 m half-width, 0.25 rad/s, started on the reference
random              random circles and smooth curves, random start errors (0.2 m, 0.3 rad)
observation-noise   the seed circle, Gaussian noise σ = 0.01 (m, rad, m/s, rad/s) on every
                    measured entry of the observation
saturation          the seed circle with realistic actuator limits: (2,0) wheel speed
                    ±25 rad/s (1.25 m/s); (1,1) drive ±12.5 rad/s (1.25 m/s), steering
                    rate ±2 rad/s, steering stops ±0.6 rad; the three wheel-table robots by
                    the same rule (``SATURATION_LIMITS``)
==================  ==========================================================================

Every scenario applies to the five robot types of ``baselines.robots.BENCHMARK_ROBOTS``: the
keywords above are the same on every env (``model_error`` and ``plant_scale`` scale all the
lengths of a wheel table, ``mobile_envs.wheeled``), except the actuator limits of
``saturation``, which are set per robot. The rule for the wheel-table robots (a choice; the
issue gives no limits): every driven wheel's rim at most 1.25 m/s, as the (2,0) and (1,1)
limits, with one ``max_wheel_speed`` for all the wheels of a robot, so the fastest-turning wheel
(the smallest radius) sets it, and the (1,1) robot's steering rate and stops:

- (3,0) omni: ±25 rad/s (r = 0.05 m);
- (2,1) steer_castor: ±50 rad/s (its castor wheels, r = 0.025 m; the steerable wheel, r = 0.1 m,
  could then roll at 5 m/s), steering rate ±2 rad/s, stops ±0.6 rad;
- (1,2) double_steer: ±12.5 rad/s (r = 0.1 m), steering rates ±2 rad/s, stops ±0.6 rad.

A robot without an entry in ``SATURATION_LIMITS`` (``Scenario.applies``) has no ``saturation``
row: with the default limits it would repeat ``seed-circle``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from mobile_envs import ROBOT_ENV_IDS  # noqa: F401  (re-exported: the benchmark imports it from here)

SUITE_VERSION = "v2"
SEED = 2026
EPISODE_SECONDS = 20.0

SATURATION_LIMITS = {
    "omni": {"max_wheel_speed": 25.0},
    "diff_drive": {"max_wheel_speed": 25.0},
    "steer_castor": {"max_wheel_speed": 50.0, "max_steering_rate": 2.0, "max_steering_angle": 0.6},
    "tricycle": {"max_drive_speed": 12.5, "max_steering_rate": 2.0, "max_steering_angle": 0.6},
    "double_steer": {"max_wheel_speed": 12.5, "max_steering_rate": 2.0, "max_steering_angle": 0.6},
}


@dataclass(frozen=True)
class Scenario:
    """One row of the suite: env keywords shared by all controllers, and how many episodes."""

    name: str
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    stochastic: bool = False
    robot_kwargs: dict[str, dict[str, Any]] = field(default_factory=dict)
    robot_specific: bool = False  # True: the scenario is defined only for the robots of robot_kwargs

    def kwargs_for(self, robot: str, episode_seconds: float | None = None) -> dict[str, Any]:
        """The env keywords of this scenario for ``robot`` (episodes of ``episode_seconds``, default 20 s)."""
        seconds = EPISODE_SECONDS if episode_seconds is None else episode_seconds
        return {"episode_seconds": seconds, **self.env_kwargs, **self.robot_kwargs.get(robot, {})}

    def applies(self, robot: str) -> bool:
        """Whether the scenario is defined for ``robot`` (a robot-specific one needs its keywords)."""
        return not self.robot_specific or robot in self.robot_kwargs

    def episodes(self, requested: int) -> int:
        """Episodes to run: ``requested`` for a stochastic scenario, else 1."""
        return requested if self.stochastic else 1


SUITE: tuple[Scenario, ...] = (
    Scenario("seed-circle", {"trajectory": "seed-circle"}),
    Scenario("seed-circle+10%", {"trajectory": "seed-circle", "model_error": 0.1}),
    Scenario("seed-circle-10%", {"trajectory": "seed-circle", "model_error": -0.1}),
    Scenario("plant+10%", {"trajectory": "seed-circle", "plant_scale": 0.1}),
    Scenario("plant-10%", {"trajectory": "seed-circle", "plant_scale": -0.1}),
    Scenario("seed-stop", {"trajectory": "seed-stop"}),
    Scenario("smooth-stop", {"trajectory": "smooth-stop"}),
    Scenario("figure-eight", {"trajectory": "figure-eight"}),
    Scenario("random", {"trajectory": "random", "initial_error": (0.2, 0.3)}, stochastic=True),
    Scenario("observation-noise", {"trajectory": "seed-circle", "observation_noise": 0.01}, stochastic=True),
    Scenario("saturation", {"trajectory": "seed-circle"}, robot_kwargs=SATURATION_LIMITS, robot_specific=True),
)
QUICK_SUITE = tuple(s for s in SUITE if s.name in ("seed-circle", "seed-circle+10%", "seed-circle-10%", "random"))


def scenario(name: str) -> Scenario:
    """The scenario called ``name``."""
    for item in SUITE:
        if item.name == name:
            return item
    raise ValueError(f"scenario must be one of {[s.name for s in SUITE]}, got {name!r}")
