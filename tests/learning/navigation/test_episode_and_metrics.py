"""Navigation episodes and their metrics: outcomes on constructed scenes, known metric values, time to collision."""

from __future__ import annotations

import ari_twin  # noqa: F401

# isort: split

import numpy as np
import pytest

from ari_twin.learning.navigation.episode import NavEpisode, time_to_collision
from ari_twin.learning.navigation.metrics import episode_metrics, summarise
from ari_twin.learning.navigation.peers import GoToGoal
from ari_twin.learning.navigation.robots import AriBase, HolonomicRobot
from ari_twin.learning.navigation.scenarios import Scenario
from ari_twin.sim.people.crowd import Rectangle
from ari_twin.sim.people.pedestrians import Pedestrians


def _scene(starts, goals, walls=(), start=(0.0, -4.0, np.pi / 2), goal=(0.0, 4.0), limit=25.0) -> Scenario:
    people = Pedestrians(np.array(starts, float).reshape(-1, 2), np.array(goals, float).reshape(-1, 2), walls=walls)
    return Scenario("test", np.array(start), np.array(goal), people, tuple(walls), limit, ((-7, -7), (7, 7)))


def _run(episode: NavEpisode, command=None) -> dict:
    policy = GoToGoal()
    while not episode.done:
        episode.step(policy.command(episode.state(), episode.robot) if command is None else np.asarray(command))
    return episode_metrics(episode)


def test_time_to_collision_known_values():
    here, still = np.zeros(2), np.zeros(2)
    head_on = time_to_collision(here, np.array([1.0, 0.0]), np.array([[5.0, 0.0]]), np.array([[-1.0, 0.0]]), 1.0)
    assert head_on == pytest.approx(2.0)  # gap 5 - 1 closed at 2 m/s
    assert time_to_collision(here, still, np.array([[5.0, 0.0]]), np.array([[0.0, 1.0]]), 1.0) == np.inf
    assert time_to_collision(here, still, np.array([[0.5, 0.0]]), np.array([[0.0, 0.0]]), 1.0) == 0.0
    assert time_to_collision(here, still, np.zeros((0, 2)), np.zeros((0, 2)), 1.0) == np.inf


def test_an_empty_crossing_succeeds_on_the_straight_line():
    m = _run(NavEpisode(_scene(np.zeros((0, 2)), np.zeros((0, 2))), HolonomicRobot(), visible=False))
    assert m["outcome"] == "success"
    assert m["time_to_goal_s"] == pytest.approx(7.75)  # 7.7 m to within 0.3 m of the goal at 1 m/s, in 0.25 s steps
    assert m["spl"] == pytest.approx(1.0, abs=0.01)
    assert m["min_distance_m"] == np.inf and m["personal_space_intrusion"] == 0.0
    assert m["path_irregularity_rad_m"] == pytest.approx(0.0, abs=1e-9)


def test_ari_takes_longer_than_the_holonomic_robot_because_it_accelerates():
    ari = _run(NavEpisode(_scene(np.zeros((0, 2)), np.zeros((0, 2))), AriBase(), visible=False))
    assert ari["outcome"] == "success"
    assert 7.75 < ari["time_to_goal_s"] <= 8.5  # 0.5 s more to reach 1 m/s at 1 m/s^2
    assert ari["acceleration_max_m_s2"] == pytest.approx(1.0, abs=0.01)


def test_a_person_standing_on_the_line_is_hit_by_a_blind_robot_who_does_not_see_it():
    scene = _scene([[0.0, 0.0]], [[0.0, 0.0]])
    m = _run(NavEpisode(scene, HolonomicRobot(), visible=False))
    assert m["outcome"] == "collision_human"
    assert m["min_distance_m"] < 0.0 and m["min_ttc_s"] == 0.0
    assert m["intimate_space_intrusion"] > 0.0


def test_driving_into_a_wall_is_a_wall_collision_and_standing_still_times_out():
    wall = Rectangle((0.0, -3.0), (2.0, 0.1))
    m = _run(NavEpisode(_scene(np.zeros((0, 2)), np.zeros((0, 2)), walls=(wall,)), HolonomicRobot(), visible=False))
    assert m["outcome"] == "collision_wall"
    still = NavEpisode(_scene(np.zeros((0, 2)), np.zeros((0, 2)), limit=5.0), AriBase(), visible=False)
    m = _run(still, command=(0.0, 0.0))
    assert m["outcome"] == "timeout" and m["duration_s"] == pytest.approx(5.0) and m["path_length_m"] == 0.0
    with pytest.raises(RuntimeError, match="after the episode ended"):
        still.step(np.zeros(2))


def test_a_seen_robot_is_avoided_and_an_unseen_one_is_not():
    def outcome(visible: bool) -> str:
        scene = _scene([[0.0, 4.0]], [[0.0, -4.0]])  # head-on along the robot's line
        return _run(NavEpisode(scene, HolonomicRobot(), visible=visible))["outcome"]

    assert outcome(True) == "success"
    assert outcome(False) == "collision_human"


def test_summary_rates_and_means():
    per_episode = [
        {"outcome": "success", "success": True, "time_to_goal_s": 10.0, "path_length_m": 8.0, "spl": 0.9},
        {"outcome": "success", "success": True, "time_to_goal_s": 12.0, "path_length_m": 9.0, "spl": 0.8},
        {"outcome": "collision_human", "success": False, "time_to_goal_s": np.nan, "path_length_m": 3.0, "spl": 0},
        {"outcome": "timeout", "success": False, "time_to_goal_s": np.nan, "path_length_m": 1.0, "spl": 0.0},
    ]
    s = summarise(per_episode)
    assert (s["success_rate"], s["collision_rate"], s["timeout_rate"]) == (0.5, 0.25, 0.25)
    assert s["time_to_goal_s"] == 11.0 and s["path_length_m"] == 8.5  # over successes, as CrowdNav
    assert s["spl"] == pytest.approx(0.425)
    with pytest.raises(ValueError, match="no episodes"):
        summarise([])
