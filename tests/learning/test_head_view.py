"""The gaze scene's extent, projection into the head camera, occlusion, facing, and heatmaps."""

from __future__ import annotations

import numpy as np
import pytest

from ari_twin.learning.envs.head_view import (
    CameraView,
    GazeScene,
    HeadCameraKinematics,
    facing_camera,
    landmark_heatmaps,
    occluded,
    view_points,
)
from ari_twin.sim.people.avatar import LANDMARK_NAMES

SCENE = GazeScene()
# A camera at 1.5 m looking along world +x: optical x right = world -y, y down = world -z, z forward = +x.
CAMERA = np.array([0.0, 0.0, 1.5])
LOOK_X = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])


def test_scene_extent_and_steps_follow_the_joint_ranges_and_the_lens():
    a0, a1 = SCENE.azimuth_range_rad
    e0, e1 = SCENE.elevation_range_rad
    assert np.degrees(a1 - a0) == pytest.approx(150 + 80, abs=0.01)
    assert np.degrees(e1 - e0) == pytest.approx(40 + 64.3664, abs=0.01)
    np.testing.assert_allclose(SCENE.max_step_rad, [0.08 * (a1 - a0), 0.11 * (e1 - e0)])
    assert SCENE.scene_coordinates(0.0, 0.0) == pytest.approx((0.0, (0.0 - e0) / (e1 - e0) - 0.5))
    assert SCENE.scene_coordinates(a1, -e1) == pytest.approx((1.0, 0.5))
    config = SCENE.sound_map_config()
    assert config.bins == (14, 8) and config.azimuth_range_rad == SCENE.azimuth_range_rad


def test_projection_known_directions_and_image_bounds():
    azimuth = np.radians(30.0)  # to the left: negative optical x
    points = np.array([[[5.0, 0.0, 1.5], [5.0, 5.0 * np.tan(azimuth), 1.5], [5.0, 0.0, 1.5 + 5.0], [-5, 0, 1.5]]])
    view = view_points(CAMERA, LOOK_X, points, np.array([[50.0, 50.0]]), np.array([1.7]), SCENE)
    assert view.image_xy[0, 0] == pytest.approx([0.0, 0.0])
    assert view.image_xy[0, 1, 0] == pytest.approx(-np.tan(azimuth) / np.tan(np.radians(40.0)))
    np.testing.assert_array_equal(view.visible[0], [True, True, False, False])  # 45 deg up is out; behind is out


def test_a_person_in_front_hides_the_one_behind_but_not_their_own_landmarks():
    people = np.array([[3.0, 0.0], [6.0, 0.0]])
    heights = np.array([1.8, 1.8])
    points = np.array([[[3.0, 0.0, 1.0]], [[6.0, 0.0, 1.0]]])
    np.testing.assert_array_equal(occluded(CAMERA, points, people, heights), [[False], [True]])
    high = np.array([[[3.0, 0.0, 1.0]], [[6.0, 0.0, 6.0]]])  # the far point's ray passes above the near person
    assert not occluded(CAMERA, high, people, heights)[1, 0]
    aside = np.array([[3.0, 0.0], [6.0, 1.0]])
    assert not occluded(CAMERA, np.array([[[3.0, 0.0, 1.0]], [[6.0, 1.0, 1.0]]]), aside, heights)[1, 0]


def test_faces_turned_away_hide_eyes_nose_and_the_far_ear():
    landmarks = np.zeros((2, 18, 3))
    landmarks[:, :, 0] = 5.0
    facing = facing_camera(CAMERA, landmarks, np.array([np.pi, 0.0]))  # the first looks at the camera
    nose, left_ear, right_ear = (LANDMARK_NAMES.index(n) for n in ("nose", "left_ear", "right_ear"))
    assert facing[0, nose] and not facing[1, nose]
    side = facing_camera(CAMERA, landmarks, np.array([np.pi / 2, np.pi / 2]))  # looking +y: the left ear is at -x
    assert side[0, left_ear] and not side[0, right_ear]


def test_heatmaps_peak_in_the_cell_of_each_visible_landmark():
    image_xy = np.zeros((2, 18, 2))
    image_xy[0, 0] = (-1.0 + 1 / 7, -1.0 + 1 / 7)  # centre of cell (row 0, column 0)
    image_xy[1, 0] = (0.0, 6 / 7)  # centre of cell (row 6, column 3)
    visible = np.zeros((2, 18), bool)
    visible[:, 0] = True
    heat = landmark_heatmaps(CameraView(image_xy, visible))
    assert heat.shape == (18, 7, 7) and heat[0, 0, 0] == pytest.approx(1.0) and heat[0, 6, 3] == pytest.approx(1.0)
    assert heat[1:].max() == 0.0 and heat[0, 3, 3] < 0.01


def test_head_camera_kinematics_turns_with_pan():
    camera = HeadCameraKinematics()
    _, ahead = camera.optical_in_base(0.0, 0.0)
    _, left = camera.optical_in_base(np.pi / 4, 0.0)
    assert ahead[:, 2] @ [1.0, 0.0, 0.0] > 0.99  # optical z forward along the base's x at home
    np.testing.assert_allclose(left[:2, 2] / np.linalg.norm(left[:2, 2]), [np.cos(np.pi / 4), np.sin(np.pi / 4)])


def test_heatmaps_hold_no_subnormal_floats():
    from ari_twin.learning.envs.gaze import AriGazeEnv

    env = AriGazeEnv()
    env.action_space.seed(0)
    obs, _ = env.reset(seed=3)
    observations = [obs]
    for _ in range(20):
        obs, *_ = env.step(env.action_space.sample())
        observations.append(obs)
    values = np.abs(np.concatenate([np.ravel(o) for o in observations]).astype(np.float32))
    assert not np.any((values > 0) & (values < np.finfo(np.float32).tiny))
