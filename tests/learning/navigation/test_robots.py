"""The benchmark's robots: limits under any command, the holonomic-to-unicycle rule, prediction, wall contact."""

from __future__ import annotations

import ari_twin  # noqa: F401

# isort: split

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from ari_twin.learning.navigation.robots import SUBSTEPS, AriBase, HolonomicRobot, bodies_touch
from ari_twin.models.ari_v1 import (
    BASE_ANGULAR_VELOCITY_MAX_RAD_S,
    BASE_LINEAR_ACCELERATION_MAX_M_S2,
    BASE_LINEAR_VELOCITY_MAX_M_S,
    BASE_LINEAR_VELOCITY_MIN_M_S,
)
from ari_twin.sim.people.crowd import Rectangle
from ari_twin.sim.people.pedestrians import Disc

ANY_NUMBER = st.floats(allow_nan=True, allow_infinity=True, width=64)


def test_holonomic_robot_moves_at_its_capped_velocity():
    robot = HolonomicRobot()
    robot.reset(np.zeros(3))
    poses = robot.apply(np.array([3.0, 4.0]), 0.25)
    assert poses.shape == (SUBSTEPS + 1, 3)
    np.testing.assert_allclose(robot.velocity, [0.6, 0.8])
    np.testing.assert_allclose(robot.pose[:2], [0.15, 0.2])


def test_ari_accelerates_within_its_limit():
    robot = AriBase()
    robot.reset(np.zeros(3))
    robot.apply(np.array([1.0, 0.0]), 0.25)
    assert robot.twist[0] == pytest.approx(BASE_LINEAR_ACCELERATION_MAX_M_S2 * 0.25)


@given(st.lists(st.tuples(ANY_NUMBER, ANY_NUMBER), min_size=1, max_size=12))
def test_ari_stays_within_its_base_limits_under_any_command(commands):
    robot = AriBase()
    robot.reset(np.array([1.0, 2.0, 0.3]))
    for command in commands:
        robot.apply(np.array(command), 0.25)
        v, w = robot.twist
        assert BASE_LINEAR_VELOCITY_MIN_M_S - 1e-9 <= v <= BASE_LINEAR_VELOCITY_MAX_M_S + 1e-9
        assert abs(w) <= BASE_ANGULAR_VELOCITY_MAX_RAD_S + 1e-9
        assert np.isfinite(robot.pose).all()


@pytest.mark.parametrize(
    ("velocity", "expected"),
    [
        ((0.8, 0.0), (0.8, 0.0)),  # straight ahead: drive, no turn
        ((0.0, 0.5), (0.0, BASE_ANGULAR_VELOCITY_MAX_RAD_S)),  # to the left: turn on the spot (pi / 2 / 0.5 s, capped)
        ((-1.0, 0.0), (0.0, BASE_ANGULAR_VELOCITY_MAX_RAD_S)),  # behind: turn, never back up
        ((1.0, 1.0 * np.tan(0.2)), (np.hypot(1.0, np.tan(0.2)) * np.cos(0.2), 0.4)),
    ],
)
def test_ari_follows_a_wanted_velocity_by_turning_toward_it(velocity, expected):
    robot = AriBase()
    robot.reset(np.zeros(3))
    np.testing.assert_allclose(robot.command_from_velocity(np.array(velocity)), expected, atol=1e-9)


@pytest.mark.parametrize("robot", [AriBase(), HolonomicRobot()])
def test_prediction_matches_motion_once_the_command_is_reached(robot):
    command = np.array([0.6, 0.5]) if isinstance(robot, AriBase) else np.array([0.6, -0.3])
    robot.reset(np.array([0.5, -1.0, 0.2]))
    for _ in range(8):  # reach the commanded twist
        robot.apply(command, 0.25)
    predicted = robot.predict(command[None], 1.0, 0.25)[0]  # (4, 2)
    for expected in predicted:
        robot.apply(command, 0.25)
        np.testing.assert_allclose(robot.disc_centre(robot.pose), expected, atol=2e-3)


def test_the_dynamic_window_is_reachable_and_within_limits():
    robot = AriBase()
    robot.reset(np.zeros(3))
    commands = robot.candidate_commands(0.25, 5)
    assert commands.shape == (25, 2)
    assert commands[:, 0].min() == pytest.approx(BASE_LINEAR_VELOCITY_MIN_M_S)
    assert commands[:, 0].max() == pytest.approx(0.25)
    assert np.abs(commands[:, 1]).max() == pytest.approx(np.radians(120) * 0.25)


def test_bodies_touch_walls_by_separating_axes():
    wall = Rectangle((0.0, 0.0), (1.0, 0.1))  # y in [-0.1, 0.1]
    assert bodies_touch(Rectangle((0.0, 0.35), (0.5, 0.3)), wall)
    assert not bodies_touch(Rectangle((0.0, 0.45), (0.5, 0.3)), wall)
    # diamonds by the wall's corner (1, 0.1): their bounding boxes overlap the wall in both cases
    assert not bodies_touch(Rectangle((1.12, 0.22), (0.1, 0.1), np.pi / 4), wall)  # separated along the diagonal
    assert bodies_touch(Rectangle((1.05, 0.15), (0.1, 0.1), np.pi / 4), wall)
    assert bodies_touch(Disc((0.0, 0.35), 0.3), wall)
    assert not bodies_touch(Disc((0.0, 0.45), 0.3), wall)
