"""Simulated people: social forces, avatars, and crowd behaviour over time."""

from __future__ import annotations

import numpy as np
import pytest

from ari_twin.sim.people.avatar import CrowdPose, _rot, matrices_to_quats, pose_segments, sample_look
from ari_twin.sim.people.crowd import Crowd, Rectangle
from ari_twin.sim.people.social_force import SocialForceParameters, goal_forces, obstacle_forces, people_forces

P = SocialForceParameters()


def test_standing_people_repel_along_the_line_with_the_known_magnitude():
    positions = np.array([[0.0, 0.0], [1.0, 0.0]])
    force = people_forces(positions, np.zeros((2, 2)), P)
    # Standing: b = |r|, so |f| = V0 / sigma exp(-r / sigma).
    expected = P.people_strength_m2_s2 / P.people_range_m * np.exp(-1.0 / P.people_range_m)
    np.testing.assert_allclose(force[0], [-expected, 0.0], rtol=1e-4)
    np.testing.assert_allclose(force[1], [expected, 0.0], rtol=1e-4)


def test_forces_from_behind_count_half():
    positions = np.array([[0.0, 0.0], [1.0, 0.0]])
    velocities = np.array([[-1.0, 0.0], [0.0, 0.0]])  # person 0 walks away from person 1
    ahead = people_forces(positions, np.array([[1.0, 0.0], [0.0, 0.0]]), P)[0]
    behind = people_forces(positions, velocities, P)[0]
    assert np.linalg.norm(behind) < np.linalg.norm(ahead)


def test_goal_and_wall_forces():
    force = goal_forces(np.zeros((1, 2)), np.zeros((1, 2)), np.array([[10.0, 0.0]]), np.array([1.2]), P)
    np.testing.assert_allclose(force, [[1.2 / P.relaxation_time_s, 0.0]])
    wall = obstacle_forces(np.array([[0.5, 0.0]]), np.array([[[0.0, 0.0]]]), np.zeros((1, 2)), P)
    magnitude = P.obstacle_strength_m2_s2 / P.obstacle_range_m * np.exp(-(0.5 - P.body_radius_m) / P.obstacle_range_m)
    np.testing.assert_allclose(wall, [[magnitude, 0.0]])


def test_rectangle_push_out_and_closest_points():
    box = Rectangle((0.0, 0.0), (1.0, 0.5), np.pi / 6)
    rng = np.random.default_rng(0)
    points = rng.uniform(-2, 2, (500, 2))
    moved = box.push_out(points, 0.2)
    clearance = np.linalg.norm(moved - box.closest_points(moved), axis=1)
    assert np.all(clearance >= 0.2 - 1e-9)
    untouched = np.linalg.norm(points - box.closest_points(points), axis=1) >= 0.2
    np.testing.assert_allclose(moved[untouched], points[untouched])


def test_quaternions_match_rotation_matrices():
    rng = np.random.default_rng(1)
    rotations = _rot(2, rng.uniform(-3, 3, 100)) @ _rot(1, rng.uniform(-3, 3, 100)) @ _rot(0, rng.uniform(-3, 3, 100))
    q = matrices_to_quats(rotations)
    w, x, y, z = q.T
    back = np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
            np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
            np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
        ],
        axis=1,
    )
    np.testing.assert_allclose(back, rotations, atol=1e-12)
    assert np.all(q[:, 0] >= 0)


def test_avatar_is_as_tall_as_its_look_and_stands_on_the_floor():
    rng = np.random.default_rng(2)
    looks = [sample_look(rng) for _ in range(20)]
    heights = np.array([look.height_m for look in looks])
    assert heights.min() >= 1.5 and heights.max() <= 1.95
    n = len(looks)
    state = CrowdPose(
        np.zeros(n),
        np.zeros(n),
        np.zeros(n),
        np.zeros(n),
        np.zeros(n),
        np.zeros(n, bool),
        np.zeros(n),
        np.zeros(n),
        0.0,
    )
    positions, rotations = pose_segments(heights, np.ones(n), state)
    head = positions[:, 3, 2]
    np.testing.assert_allclose(head, heights * (0.818 + 0.052 + 0.075), rtol=0.02)  # head centre near 0.94 H
    feet = positions[:, -1, 2]
    assert np.all(np.abs(feet - 0.039 * heights) < 0.03)  # ankles at ankle height
    np.testing.assert_allclose(np.linalg.det(rotations), 1.0, atol=1e-12)


def _crowd(seed: int, n: int = 6) -> Crowd:
    obstacles = [Rectangle((5.0, 5.0), (1.0, 0.5)), Rectangle((10.0, 3.0), (0.4, 0.4), 0.3)]
    return Crowd((15.0, 10.0), obstacles, np.full(n, 1.7), np.random.default_rng(seed), groups=1)


def _simulate(crowd: Crowd, seconds: float, dt: float = 0.04) -> dict:
    gaps, arrivals, speaking = [], 0, []
    goals = crowd.goal.copy()
    inside = 0
    for _ in range(int(seconds / dt)):
        crowd.step(dt)
        arrivals += int(np.sum(np.any(crowd.goal != goals, axis=1)))
        goals = crowd.goal.copy()
        d = np.linalg.norm(crowd.position[:, None] - crowd.position[None], axis=-1)
        gaps.append(d[np.triu_indices(len(d), 1)].min())
        for o in crowd.obstacles:
            inside += int(np.sum(o.contains(crowd.position, 0.2 - 1e-6)))
        inside += int(np.sum((crowd.position < 0.2 - 1e-6) | (crowd.position > crowd.room - 0.2 + 1e-6)))
        speaking.append(crowd.speaking.copy())
    return {"gaps": np.array(gaps), "arrivals": arrivals, "inside": inside, "speaking": np.array(speaking)}


@pytest.fixture(scope="module")
def long_run():
    return _simulate(_crowd(3), 120.0)


def test_people_keep_apart_and_out_of_walls_and_furniture(long_run):
    assert np.mean(long_run["gaps"] >= 0.2) >= 0.99  # centre distances
    assert long_run["inside"] == 0


def test_people_reach_goals_and_talk_in_turns(long_run):
    assert long_run["arrivals"] >= 6
    speaking = long_run["speaking"]
    assert speaking.any()
    talking = speaking.sum(axis=1)
    assert np.mean(talking[talking > 0] == 1) > 0.5  # turns: mostly one voice at a time


def test_same_seed_same_trajectories_and_reset_randomises():
    a, b, c = _crowd(7), _crowd(7), _crowd(8)
    for crowd in (a, b, c):
        _simulate(crowd, 5.0)
    np.testing.assert_array_equal(a.position, b.position)
    assert not np.allclose(a.position, c.position)
