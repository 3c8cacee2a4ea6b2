"""Benchmark scenarios: CrowdNav's generators' rules, our layouts, determinism and the error paths."""

from __future__ import annotations

import ari_twin  # noqa: F401

# isort: split

import numpy as np
import pytest

from ari_twin.base.errors import ConfigError
from ari_twin.learning.navigation.scenarios import BUILDERS, DEFAULT_HUMANS, DISCOMFORT_M, make_scenario
from ari_twin.sim.people.pedestrians import HUMAN_RADIUS_M

CLEARANCE_M = 2 * HUMAN_RADIUS_M + DISCOMFORT_M


def _pairwise_min(points: np.ndarray) -> float:
    d = np.hypot(*(points[:, None] - points[None]).transpose(2, 0, 1))
    np.fill_diagonal(d, np.inf)
    return float(d.min())


@pytest.mark.parametrize("name", list(BUILDERS))
def test_every_scenario_is_drawn_the_same_from_the_same_seed(name):
    a = make_scenario(name, np.random.default_rng([7, 1]))
    b = make_scenario(name, np.random.default_rng([7, 1]))
    c = make_scenario(name, np.random.default_rng([7, 2]))
    assert len(a.people) == DEFAULT_HUMANS[name]
    np.testing.assert_array_equal(a.people.position, b.people.position)
    np.testing.assert_array_equal(a.robot_goal, b.robot_goal)
    if name != "frontal-approach" and name != "group-join":  # those two vary only a little
        assert not np.array_equal(a.people.position, c.people.position)
    for wall in a.walls:  # nobody starts inside a wall
        gaps = np.hypot(*(a.people.position - wall.closest_points(a.people.position)).T)
        assert gaps.min(initial=np.inf) >= HUMAN_RADIUS_M


def test_circle_crossing_follows_crowdnav():
    s = make_scenario("circle-crossing", np.random.default_rng(0), humans=10)
    starts, goals = s.people.position, s.people.goal
    np.testing.assert_allclose(goals, -starts)
    radii = np.hypot(*starts.T)
    assert np.all(np.abs(radii - 4.0) <= np.hypot(0.5, 0.5) + 1e-9)
    assert _pairwise_min(starts) >= CLEARANCE_M
    np.testing.assert_allclose(s.robot_start, [0.0, -4.0, np.pi / 2])
    np.testing.assert_allclose(s.robot_goal, [0.0, 4.0])
    assert s.time_limit_s == 25.0


def test_square_crossing_walks_from_one_half_to_the_other():
    s = make_scenario("square-crossing", np.random.default_rng(1), humans=10)
    starts, goals = s.people.position, s.people.goal
    assert np.all(np.sign(starts[:, 0]) == -np.sign(goals[:, 0]))
    assert np.all(np.abs(starts) <= 5.0) and np.all(np.abs(goals) <= 5.0)
    assert _pairwise_min(starts) >= CLEARANCE_M and _pairwise_min(goals) >= CLEARANCE_M


def test_group_join_leaves_one_place_free_for_the_robot():
    s = make_scenario("group-join", np.random.default_rng(2), humans=3)
    centre = np.array([0.0, 2.0])
    places = np.vstack([s.robot_goal, s.people.position])
    np.testing.assert_allclose(np.hypot(*(places - centre).T), 0.9)
    np.testing.assert_allclose(s.people.goal, s.people.position)  # they stand


def test_room_walkers_use_the_social_force_model_and_get_new_goals():
    s = make_scenario("room", np.random.default_rng(3))
    assert s.people.motion == "social-force" and s.people.goal_region is not None
    assert make_scenario("room", np.random.default_rng(3), motion="orca").people.motion == "orca"


def test_bad_scenarios_are_refused():
    with pytest.raises(ConfigError, match="unknown scenario 'maze'; valid: circle-crossing, square-crossing"):
        make_scenario("maze", np.random.default_rng(0))
    with pytest.raises(ConfigError, match="humans must be >= 0"):
        make_scenario("corridor", np.random.default_rng(0), humans=-1)
    with pytest.raises(ConfigError, match="scenario 'corridor': no free place left"):
        make_scenario("corridor", np.random.default_rng(0), humans=60)
