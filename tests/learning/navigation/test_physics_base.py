"""ARI's base at the physics fidelity of the benchmark: the world built from a scenario, the avatars following
the pedestrians, and an episode that agrees with the fast fidelity."""

from __future__ import annotations

import ari_twin  # noqa: F401

# isort: split

import dataclasses

import numpy as np
import pytest

from ari_twin.base.errors import ConfigError
from ari_twin.learning.navigation.bench import BenchSetting, bench, make_robot
from ari_twin.learning.navigation.peers import make_peer
from ari_twin.learning.navigation.physics import PhysicsAriBase, physics_world
from ari_twin.learning.navigation.scenarios import make_scenario


def test_open_scenarios_sit_in_the_middle_of_a_14_m_room():
    scenario = make_scenario("circle-crossing", np.random.default_rng(0))
    config, offset = physics_world(scenario)
    assert config.room_size_m == (14.0, 14.0) and config.furniture == ()
    np.testing.assert_allclose(offset, [7.0, 7.0])
    np.testing.assert_allclose(config.robot_pose, [7.0, 3.0, np.pi / 2])
    assert config.num_people == 5


def test_the_doorway_wall_becomes_two_partitions():
    config, offset = physics_world(make_scenario("doorway", np.random.default_rng(0)))
    assert config.room_size_m == (10.0, 6.0)
    np.testing.assert_allclose(offset, [0.0, 0.0])
    centres = sorted(piece.centre for piece in config.furniture)
    np.testing.assert_allclose(centres, [(5.0, 1.2), (5.0, 4.8)])
    assert {piece.kind for piece in config.furniture} == {"partition"}


def test_physics_episode_moves_the_avatars_with_the_pedestrians_and_agrees_with_the_fast_base():
    setting = BenchSetting(scenario="frontal-approach", visible=True, episodes=1)
    physics = bench("go-to-goal", make_peer("go-to-goal"), dataclasses.replace(setting, fidelity="physics"))
    fast = bench("go-to-goal", make_peer("go-to-goal"), setting)
    assert physics["per_episode"][0]["outcome"] == fast["per_episode"][0]["outcome"] == "success"
    assert physics["time_to_goal_s"] == pytest.approx(fast["time_to_goal_s"], abs=0.75)
    scenario = make_scenario("frontal-approach", np.random.default_rng(0))
    robot = PhysicsAriBase()
    robot.begin(scenario)
    world = robot.world
    for _ in range(4):
        robot.apply(np.array([0.5, 0.0]), 0.25)
        scenario.people.step(0.25, None)
    world.place_people()  # the avatars move before each control period; this puts them where the people are now
    segments = world.data.mocap_pos[world.mocap[0]]  # person 0's avatar segments (S, 3), where the pedestrian is
    np.testing.assert_allclose(segments[:, :2].mean(axis=0), scenario.people.position[0] + [7.0, 7.0], atol=0.2)


def test_the_holonomic_robot_has_no_physics_model():
    with pytest.raises(ConfigError, match="holonomic robot has no physics model"):
        make_robot(BenchSetting(holonomic=True, fidelity="physics"))
