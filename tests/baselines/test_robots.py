"""baselines.robots: the five benchmarked types in Campion's order, and which rows drive each robot."""

from __future__ import annotations

import gymnasium as gym

import mobile_envs
from baselines import robots
from baselines.benchmark import CONTROLLERS, controller_labels, controllers_for


def test_the_benchmarked_robots_are_the_five_types_in_campions_order():
    assert robots.BENCHMARK_ROBOTS == ("omni", "diff_drive", "steer_castor", "tricycle", "double_steer")
    assert [robots.ROBOT_TYPES[r] for r in robots.BENCHMARK_ROBOTS] == [(3, 0), (2, 0), (2, 1), (1, 1), (1, 2)]
    assert tuple(mobile_envs.ROBOT_TYPES) == robots.BENCHMARK_ROBOTS
    assert set(mobile_envs.ROBOT_ENV_IDS) == {*robots.BENCHMARK_ROBOTS, "wheeled"}  # the user's robot: no row
    for robot in ("omni", "steer_castor", "double_steer"):  # the wheel-table robots say their own type
        env = gym.make(mobile_envs.ROBOT_ENV_IDS[robot])
        assert env.unwrapped.task.robot.table.characteristics.robot_type == robots.ROBOT_TYPES[robot]
    assert robots.robot_title("steer_castor") == "steer_castor (2,1)"


def test_every_row_drives_the_robots_it_is_made_for():
    labels = controller_labels(CONTROLLERS)
    for robot in robots.BENCHMARK_ROBOTS:
        mine = controllers_for(robot, labels)
        assert "ppo" in mine  # a shipped agent for each of the five
        for label in mine:
            law = label.removesuffix(robots.TUNED_SUFFIX)
            assert label == "ppo" or law in robots.laws_for(robot) or label in robots.LEARNED_ROWS
            if label in robots.LEARNED_ROWS:  # rows over training seeds: where seeds are shipped
                assert robots.learned_seeds(robot, label)
            if label.endswith(robots.TUNED_SUFFIX):
                assert robots.has_tuned_gains(robot, law)
    for robot in robots.BENCHMARK_ROBOTS:  # every law drives every one of the five types (issue 20)
        assert set(robots.laws_for(robot)) == set(CONTROLLERS) - {"ppo", *robots.LEARNED_ROWS}, robot
    assert not robots.drives("wheeled", "ppo")  # no shipped agent for the user's robot
    for robot in robots.HAND_WRITTEN_ROBOTS:  # every law of the report drives the hand-written two
        assert {"static", "dynamic", "hybrid", "lyapunov", "pure_pursuit"} <= set(robots.laws_for(robot))
