"""The benchmark's named, versioned suite of scenarios.

A scenario is a set of env keywords (the same for every controller) and a number of
episodes. Deterministic scenarios (no random draws anywhere) run one episode: every further
episode would repeat it exactly. Stochastic ones (random references, observation noise)
run ``--episodes`` episodes, seeded ``SEED``, ``SEED + 1``, ... so the suite is the same
every time it runs.

Suite v1 (every episode 20 s at dt = 0.01 s):

==================  ==========================================================================
seed-circle         the seed scenario of docs/math.md, nominal parameters
seed-circle+10%     the same with the controller's wheel radius and track 10 % too large
seed-circle-10%     … and 10 % too small
plant+10%           the same IKM error as seed-circle+10 %, made by a smaller robot: true wheel
                    radius and track (rear axle) are the defaults / 1.1, so the controllers'
                    nominal model is the default robot. PPO reads no parameters, so only here
                    (and in plant-10 %) does the model error reach it: a plant it was not
                    trained on
plant-10%           … a larger robot (defaults / 0.9)
seed-stop           the seed circle, abruptly stopped at t = 10 s
smooth-stop         the seed circle braked at 0.5 m/s² to the same final point
figure-eight        lemniscate, 2 m half-width, 0.25 rad/s, started on the reference
random              random circles and smooth curves, random start errors (0.2 m, 0.3 rad)
observation-noise   the seed circle, Gaussian noise σ = 0.01 (m, rad, m/s, rad/s) on every
                    measured entry of the observation
saturation          the seed circle with realistic actuator limits: (2,0) wheel speed
                    ±25 rad/s (1.25 m/s); (1,1) drive ±12.5 rad/s (1.25 m/s), steering
                    rate ±2 rad/s, steering stops ±0.6 rad
==================  ==========================================================================
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from mobile_envs import ROBOT_ENV_IDS

SUITE_VERSION = "v1"
SEED = 2026
EPISODE_SECONDS = 20.0

def scaled_plant(model_error: float) -> dict[str, dict[str, float]]:
    """Per robot, true wheel radius and track = default / (1 + ε): with ``model_error`` ε the
    controllers' nominal model is then the default robot."""
    from mobile_envs.params import MODEL_ERROR_FIELDS, params_class

    sizes = {}
    for robot in ROBOT_ENV_IDS:
        default = params_class(robot)()
        names = MODEL_ERROR_FIELDS[type(default).__name__]
        sizes[robot] = {name: getattr(default, name) / (1.0 + model_error) for name in names}
    return sizes


SATURATION_LIMITS = {
    "diff_drive": {"max_wheel_speed": 25.0},
    "tricycle": {"max_drive_speed": 12.5, "max_steering_rate": 2.0, "max_steering_angle": 0.6},
}


@dataclass(frozen=True)
class Scenario:
    """One row of the suite: env keywords shared by all controllers, and how many episodes."""

    name: str
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    stochastic: bool = False
    robot_kwargs: dict[str, dict[str, Any]] = field(default_factory=dict)

    def kwargs_for(self, robot: str, episode_seconds: float | None = None) -> dict[str, Any]:
        """The env keywords of this scenario for ``robot`` (episodes of ``episode_seconds``, default 20 s)."""
        seconds = EPISODE_SECONDS if episode_seconds is None else episode_seconds
        return {"episode_seconds": seconds, **self.env_kwargs, **self.robot_kwargs.get(robot, {})}

    def episodes(self, requested: int) -> int:
        """Episodes to run: ``requested`` for a stochastic scenario, else 1."""
        return requested if self.stochastic else 1


SUITE: tuple[Scenario, ...] = (
    Scenario("seed-circle", {"trajectory": "seed-circle"}),
    Scenario("seed-circle+10%", {"trajectory": "seed-circle", "model_error": 0.1}),
    Scenario("seed-circle-10%", {"trajectory": "seed-circle", "model_error": -0.1}),
    Scenario("plant+10%", {"trajectory": "seed-circle", "model_error": 0.1}, robot_kwargs=scaled_plant(0.1)),
    Scenario("plant-10%", {"trajectory": "seed-circle", "model_error": -0.1}, robot_kwargs=scaled_plant(-0.1)),
    Scenario("seed-stop", {"trajectory": "seed-stop"}),
    Scenario("smooth-stop", {"trajectory": "smooth-stop"}),
    Scenario("figure-eight", {"trajectory": "figure-eight"}),
    Scenario("random", {"trajectory": "random", "initial_error": (0.2, 0.3)}, stochastic=True),
    Scenario("observation-noise", {"trajectory": "seed-circle", "observation_noise": 0.01}, stochastic=True),
    Scenario("saturation", {"trajectory": "seed-circle"}, robot_kwargs=SATURATION_LIMITS),
)
QUICK_SUITE = tuple(s for s in SUITE if s.name in ("seed-circle", "seed-circle+10%", "seed-circle-10%", "random"))


def scenario(name: str) -> Scenario:
    """The scenario called ``name``."""
    for item in SUITE:
        if item.name == name:
            return item
    raise ValueError(f"scenario must be one of {[s.name for s in SUITE]}, got {name!r}")
