"""Reward components of gaze control and social navigation on constructed states; navigation metrics."""

from __future__ import annotations

import numpy as np
import pytest

from ari_twin.learning.envs.gaze import gaze_reward_components
from ari_twin.learning.envs.social_rewards import (
    NavigationRecorder,
    SocialRewardParameters,
    angle_between,
    distances_to_robot,
    social_reward_components,
)
from ari_twin.sim.world import footprint_at

P = SocialRewardParameters()


def _distances(robot: np.ndarray, people: np.ndarray) -> np.ndarray:
    return distances_to_robot(footprint_at(tuple(robot)), people)


def test_gaze_components_match_eqs_5_23_to_5_25():
    in_view = np.array([True, True, False, True])
    speaking = np.array([False, True, True, False])
    since_seen = np.array([0.2, np.inf, 3.0, 1.0])
    action = np.array([0.6, -0.8])
    r_vis, r_aud, r_mov = gaze_reward_components(in_view, speaking, since_seen, action)
    assert r_vis == pytest.approx((2 - np.exp(-0.2)) + 2.0 + (2 - np.exp(-1.0)))
    assert r_aud == pytest.approx(2.0)  # one speaker in view
    assert r_mov == pytest.approx(-16.0)  # |a| = 1
    nobody = np.zeros(4, bool)
    assert gaze_reward_components(in_view, nobody, since_seen, np.zeros(2))[1] == 0.0
    out_of_view = np.array([False, False, True, False])
    assert gaze_reward_components(in_view, out_of_view, since_seen, np.zeros(2))[1] == -0.5
    assert gaze_reward_components(nobody, speaking, since_seen, np.zeros(2))[0] == 0.0


def test_social_components_facing_person_ahead():
    robot = np.array([5.0, 5.0, 0.0])  # facing +x; footprint front edge at x = 5 - 0.22 + 0.38 = 5.16
    person = np.array([[7.0, 5.0]])
    goal = np.array([1.0, 5.0])
    r_g, r_c, r_s, r_a, r_v = social_reward_components(
        robot, 0.5, goal, person, _distances(robot, person), np.array([np.pi]), P
    )
    d = 7.0 - 5.16
    assert r_g == pytest.approx(1 - 4.0 / P.goal_normaliser_m)
    assert r_c == 0.0
    assert r_s == pytest.approx(d / 1.2 - 1)
    assert r_a == pytest.approx(1.0)  # seen head-on (theta_ir = 0), driving straight at them (theta_ri = 0)
    assert r_v == pytest.approx(-np.exp(0.5))


def test_social_components_person_walking_away_and_close():
    robot = np.array([5.0, 5.0, 0.0])
    people = np.array([[5.3, 5.0], [5.0, 8.0]])  # the first inside the collision distance, ahead of the robot
    heading = np.array([0.0, np.pi / 2])  # the first walks away (+x): the robot is behind them
    _, r_c, r_s, r_a, r_v = social_reward_components(
        robot, 1.0, np.array([1.0, 5.0]), people, _distances(robot, people), heading, P
    )
    d_near = 5.3 - 5.16
    assert r_c == -1.0
    assert r_s == pytest.approx(d_near / 1.2 - 1)
    # first: theta_ir = pi -> visible = -1, direction 1; second: walking away, theta_ir = pi -> -1 too.
    assert r_a == pytest.approx(-1.0)
    assert r_v == 0.0  # nobody sees the robot
    th = P.visibility_rad
    theta = np.pi / 2  # a person beside the robot, facing it from the left: theta_ir = 0, theta_ri = pi / 2
    beside = np.array([[5.0, 8.0]])
    _, _, _, r_a, r_v = social_reward_components(
        robot, 0.0, np.array([1.0, 5.0]), beside, _distances(robot, beside), np.array([-theta]), P
    )
    assert r_a == pytest.approx(1.0 * (1 - theta / (np.pi / 2)))
    assert r_v == pytest.approx(-1.0 * (1 - 0.0 / th))


def test_the_corrected_form_rewards_low_awareness_and_costs_nothing_at_rest():
    corrected = SocialRewardParameters(corrected=True)
    robot = np.array([5.0, 5.0, 0.0])
    ahead = np.array([[7.0, 5.0]])

    def components(people, heading, speed, p):
        return social_reward_components(
            robot, speed, np.array([1.0, 5.0]), people, _distances(robot, people), heading, p
        )

    seen_head_on = np.array([np.pi])  # facing the robot, which drives at them
    assert components(ahead, seen_head_on, 0.5, P)[3] == pytest.approx(1.0)  # printed: the most aware is best
    assert components(ahead, seen_head_on, 0.5, corrected)[3] == pytest.approx(-1.0)  # corrected: the worst
    walking_away = np.array([0.0])  # the robot behind them: visible = -1
    assert components(ahead, walking_away, 0.5, corrected)[3] == pytest.approx(1.0)
    assert components(ahead, seen_head_on, 0.0, P)[4] == pytest.approx(-1.0)  # printed: -e^0 standing still
    assert components(ahead, seen_head_on, 0.0, corrected)[4] == 0.0
    assert components(ahead, seen_head_on, 0.5, corrected)[4] == pytest.approx(-(np.exp(0.5) - 1.0))
    np.testing.assert_array_equal(
        components(ahead, seen_head_on, 0.5, P)[:3], components(ahead, seen_head_on, 0.5, corrected)[:3]
    )


def test_angles_and_distances():
    directions = np.array([[1.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    vectors = np.array([[2.0, 0.0], [-1.0, 0.0], [1.0, 1.0]])
    np.testing.assert_allclose(angle_between(directions, vectors), [0.0, np.pi, np.pi / 4])
    footprint = footprint_at((0.0, 0.0, 0.0))
    np.testing.assert_allclose(distances_to_robot(footprint, np.array([[1.16, 0.0], [0.0, 0.0]])), [1.0, 0.0])


def test_navigation_metrics_on_a_constructed_episode():
    recorder = NavigationRecorder(np.array([0.0, 0.0]), goal_radius_m=0.5, step_s=0.2, collision_m=0.3)
    path = [(3.0, 0.0), (2.0, 0.0), (1.0, 0.0), (0.4, 0.0), (0.4, 1.0)]
    distances = [5.0, 3.0, 1.0, 0.2, 0.4]
    for xy, d in zip(path, distances):
        recorder.add(np.array(xy), np.array([d, d + 1.0]))
    m = recorder.metrics()
    assert m["success"] == 1.0
    assert m["time_to_goal_s"] == pytest.approx(3 * 0.2)
    assert m["path_length_m"] == pytest.approx(2.6)  # up to the first arrival, not after
    assert m["min_distance_m"] == pytest.approx(0.2)
    assert m["collision_rate"] == pytest.approx(1 / 5)
    assert m["intimate_intrusion_rate"] == pytest.approx(2 / 5)
    assert m["personal_intrusion_rate"] == pytest.approx(3 / 5)
    assert m["social_intrusion_rate"] == pytest.approx(4 / 5)
    never = NavigationRecorder(np.array([0.0, 0.0]), 0.5, 0.2, 0.3)
    never.add(np.array([3.0, 0.0]), np.array([9.0]))
    never.add(np.array([2.0, 0.0]), np.array([9.0]))
    assert never.metrics()["success"] == 0.0 and np.isnan(never.metrics()["time_to_goal_s"])
    assert never.metrics()["path_length_m"] == pytest.approx(1.0)
