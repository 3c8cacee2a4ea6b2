"""Peer policies and paired benchmarking: known behaviour on constructed states, CrowdNav's visible setting,
common episodes for every policy, determinism."""

from __future__ import annotations

import ari_twin  # noqa: F401

# isort: split

import json

import numpy as np
import pytest

from ari_twin.base.errors import ConfigError
from ari_twin.learning.navigation.bench import BenchSetting, bench, episodes
from ari_twin.learning.navigation.episode import NavState
from ari_twin.learning.navigation.peers import PEERS, DynamicWindow, _clearances, make_peer
from ari_twin.learning.navigation.robots import AriBase, HolonomicRobot


def _state(robot, people=(), velocities=None) -> NavState:
    people = np.asarray(people, float).reshape(-1, 2)
    return NavState(
        robot_pose=robot.pose.copy(),
        robot_velocity=robot.velocity.copy(),
        robot_radius_m=robot.radius_m,
        robot_max_speed_m_s=robot.max_speed_m_s,
        goal=np.array([0.0, 4.0]),
        people_position=people,
        people_velocity=np.zeros_like(people) if velocities is None else np.asarray(velocities, float),
        people_radius_m=0.3,
        walls=(),
        step_s=0.25,
    )


@pytest.mark.parametrize("name", list(PEERS))
def test_with_nobody_about_every_peer_heads_for_the_goal(name):
    robot = HolonomicRobot()
    robot.reset(np.array([0.0, -4.0, np.pi / 2]))
    command = make_peer(name).command(_state(robot), robot)
    assert command[1] > 0.2 and abs(command[0]) < 0.05 * command[1] + 1e-6


def test_orca_steps_aside_for_a_person_in_the_way():
    robot = HolonomicRobot()
    robot.reset(np.array([0.0, -4.0, np.pi / 2]))
    robot.velocity = np.array([0.0, 1.0])
    command = make_peer("orca").command(_state(robot, [[0.0, -2.0]], [[0.0, -1.0]]), robot)
    assert abs(command[0]) > 0.1  # it swerves


def test_dwa_picks_a_command_that_keeps_clear_when_one_exists():
    robot = AriBase()
    robot.reset(np.array([0.0, -4.0, np.pi / 2]))
    for _ in range(6):  # cruising at 1 m/s toward the goal
        robot.apply(np.array([1.0, 0.0]), 0.25)
    state = _state(robot, [[0.3, 0.2]], [[0.0, -0.5]])  # someone walking at it, a little to one side
    command = DynamicWindow().command(state, robot)
    path = robot.predict(command[None], 2.0, 0.25)
    people = state.people_position[None] + np.arange(1, 9)[:, None, None] * 0.25 * state.people_velocity[None]
    candidates = robot.candidate_commands(0.25, 11)
    best_possible = _clearances(robot.predict(candidates, 2.0, 0.25), people, state).max()
    assert best_possible >= 0.0
    assert _clearances(robot.predict(np.array([[1.0, 0.0]]), 2.0, 0.25), people, state)[0] < 0.0  # straight on hits
    assert _clearances(path, people, state)[0] >= 0.0


def test_crowdnav_visible_setting_orca_robot_always_succeeds():
    result = bench("orca", make_peer("orca"), BenchSetting(episodes=20, holonomic=True, visible=True, seed=11))
    assert result["success_rate"] >= 0.95 and result["collision_rate"] == 0.0
    assert 9.0 < result["time_to_goal_s"] < 11.5  # CrowdNav reports about 10 s


def test_every_policy_meets_the_same_episodes_and_results_repeat():
    setting = BenchSetting(scenario="square-crossing", episodes=3, seed=5)
    first = [e.scenario.people.position.copy() for e in episodes(setting)]
    again = [e.scenario.people.position.copy() for e in episodes(setting)]
    for a, b in zip(first, again):
        np.testing.assert_array_equal(a, b)
    one = bench("dwa", make_peer("dwa"), setting)
    two = bench("dwa", make_peer("dwa"), setting)
    assert json.dumps(one["per_episode"]) == json.dumps(two["per_episode"])  # NaN-safe equality
    assert set(one) >= {
        "policy", "scenario", "episodes", "success_rate", "collision_rate", "timeout_rate", "time_to_goal_s",
        "path_length_m", "spl", "min_distance_m", "personal_space_intrusion", "per_episode",
    }  # fmt: skip


def test_unknown_peer_is_refused():
    with pytest.raises(ConfigError, match="unknown navigation policy 'sarl'; valid: go-to-goal, orca"):
        make_peer("sarl")
