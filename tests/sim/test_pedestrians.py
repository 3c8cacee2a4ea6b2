"""Pedestrians of the navigation benchmarks: ORCA and social-force walking, a seen or unseen robot, goals."""

from __future__ import annotations

import ari_twin  # noqa: F401

# isort: split

import numpy as np
import pytest

from ari_twin.base.errors import ConfigError
from ari_twin.sim.people.crowd import Rectangle
from ari_twin.sim.people.pedestrians import HUMAN_RADIUS_M, Disc, Pedestrians, SeenRobot, orca_velocities


def _walk(people: Pedestrians, seconds: float, robot: SeenRobot | None = None, dt: float = 0.25) -> np.ndarray:
    """Positions (T, N, 2) over the walk."""
    track = [people.position.copy()]
    for _ in range(round(seconds / dt)):
        people.step(dt, robot)
        track.append(people.position.copy())
    return np.array(track)


def test_disc_closest_points():
    disc = Disc((1.0, 0.0), 0.5)
    points = np.array([[3.0, 0.0], [1.0, 0.2], [1.0, -2.0]])
    np.testing.assert_allclose(disc.closest_points(points), [[1.5, 0.0], [1.0, 0.2], [1.0, -0.5]])


def test_orca_agent_alone_takes_its_preferred_velocity_capped_at_its_speed():
    one = np.zeros((1, 2))
    velocity = orca_velocities(one, one, np.array([[0.6, 0.0]]), np.array([0.3]), np.array([1.0]), (), 0.25)
    np.testing.assert_allclose(velocity, [[0.6, 0.0]], atol=1e-6)
    capped = orca_velocities(one, one, np.array([[3.0, 4.0]]), np.array([0.3]), np.array([1.0]), (), 0.25)
    assert np.hypot(*capped[0]) == pytest.approx(1.0, abs=1e-5)


@pytest.mark.parametrize("motion", ["orca", "social-force"])
def test_two_people_swap_places_without_touching(motion):
    starts = np.array([[-4.0, 0.0], [4.0, 0.05]])
    people = Pedestrians(starts, -starts, motion=motion)
    track = _walk(people, 20.0)
    gaps = np.hypot(*(track[:, 0] - track[:, 1]).T)
    assert gaps.min() > 2 * HUMAN_RADIUS_M - 0.02
    np.testing.assert_allclose(people.position, -starts, atol=0.35)


@pytest.mark.parametrize("motion", ["orca", "social-force"])
def test_people_avoid_a_robot_they_see_and_walk_into_one_they_do_not(motion):
    robot = SeenRobot(Disc((0.0, 0.0), 0.3), np.zeros(2), 0.3, np.zeros(2))
    start = np.array([[-4.0, 0.02]])
    seen = _walk(Pedestrians(start, -start, motion=motion), 12.0, robot)
    unseen = _walk(Pedestrians(start, -start, motion=motion), 12.0, None)
    assert np.hypot(*seen[:, 0].T).min() > 0.6 - 0.05
    assert np.hypot(*unseen[:, 0].T).min() < 0.1


def test_people_stay_at_their_goal_or_walk_on_inside_the_goal_region():
    start, goal = np.array([[1.0, 1.0]]), np.array([[2.0, 1.0]])
    staying = Pedestrians(start, goal)
    _walk(staying, 5.0)
    np.testing.assert_allclose(staying.position, goal, atol=0.05)
    region = ((5.0, 5.0), (6.0, 6.0))
    wandering = Pedestrians(start, goal, goal_region=region, rng=np.random.default_rng(3))
    _walk(wandering, 3.0)
    assert np.all((wandering.goal >= 5.0) & (wandering.goal <= 6.0))


@pytest.mark.parametrize("motion", ["orca", "social-force"])
def test_walls_are_not_walked_through(motion):
    wall = Rectangle((0.0, 0.0), (0.1, 3.0))
    start = np.array([[-2.0, 0.0]])
    people = Pedestrians(start, -start, motion=motion, walls=(wall,))
    track = _walk(people, 15.0)
    assert np.all(track[:, 0, 0] < -0.1 - HUMAN_RADIUS_M + 0.05)


def test_a_goal_region_needs_its_generator():
    with pytest.raises(ConfigError, match="goal_region need the generator"):
        Pedestrians(np.zeros((1, 2)), np.ones((1, 2)), goal_region=((0.0, 0.0), (1.0, 1.0)))


def test_unknown_motion_is_refused():
    with pytest.raises(ConfigError, match="unknown pedestrian motion 'rvo'; valid: orca, social-force"):
        Pedestrians(np.zeros((1, 2)), np.ones((1, 2)), motion="rvo")  # type: ignore[arg-type]


def test_pose_drives_avatars():
    people = Pedestrians(np.array([[0.0, 0.0], [20.0, 20.0]]), np.array([[3.0, 0.0], [20.0, 25.0]]))
    _walk(people, 1.0)
    pose = people.pose()
    np.testing.assert_allclose(pose.heading, [0.0, np.pi / 2], atol=1e-6)
    assert np.all(pose.speed > 0.9) and not pose.speaking.any()
