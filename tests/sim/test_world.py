"""Worlds: every scenario builds and steps cleanly; bad configurations fail; ground truth, sound, video."""

from __future__ import annotations

import json

import imageio.v3 as iio
import mujoco
import numpy as np
import pytest

from ari_twin.base.errors import ConfigError
from ari_twin.cli.render import RenderRequest, render_world
from ari_twin.sim.audio import SoundMapConfig, bin_centres, directions_of_arrival, sound_map
from ari_twin.sim.cameras import FisheyeCamera, PinholeCamera
from ari_twin.sim.ground_truth import (
    OCCLUDED,
    OUT_OF_VIEW,
    VISIBLE,
    PeopleIndex,
    PersonTruth,
    SequenceRecorder,
    people_truth,
)
from ari_twin.sim.people.avatar import LANDMARK_NAMES
from ari_twin.sim.world import SCENARIOS, World, WorldConfig


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_every_scenario_steps_1_s_under_control_noise_without_warnings(scenario):
    world = World(WorldConfig(scenario=scenario, num_people=3, seed=1))
    rng = np.random.default_rng(0)
    low, high = world.model.actuator_ctrlrange.T
    for _ in range(100):
        world.data.ctrl[:] = rng.uniform(low, high)
        world.sim.step_control_period()  # raises on any MuJoCo warning
    assert np.isfinite(world.data.qpos).all()


@pytest.mark.parametrize(
    ("config", "message"),
    [
        (WorldConfig(scenario="moon"), "unknown scenario 'moon'"),
        (WorldConfig(room_size_m=(-3.0, 10.0)), "room_size_m"),
        (WorldConfig(num_people=-1), "num_people"),
        (WorldConfig(scenario="corridor", num_people=200), "do not fit"),
        (WorldConfig(people_dt_s=0.015), "whole multiple"),
        (
            WorldConfig(robot_pose=(100.0, 100.0, 0.0)),
            r"robot_pose \(100.0, 100.0, 0.0\) is outside the 15 x 10 m room",
        ),
        (WorldConfig(robot_pose=(1.0, float("nan"), 0.0)), "three finite numbers"),
        (WorldConfig(num_people=47), "at most 46"),
    ],
)
def test_bad_configurations_fail_with_a_clear_message(config, message):
    with pytest.raises(ConfigError, match=message):
        config.resolved()


def test_same_seed_same_people_and_same_images():
    worlds = [World(WorldConfig(num_people=3, seed=5)) for _ in range(2)]
    images = []
    for world in worlds:
        for _ in range(50):
            world.sim.step_control_period()
        camera = FisheyeCamera(world.model, "ari/front_fisheye_camera", 160, 90)
        images.append(camera.render(world.data))
        camera.close()
    np.testing.assert_array_equal(worlds[0].crowd.position, worlds[1].crowd.position)
    np.testing.assert_array_equal(images[0], images[1])
    worlds[0].reset(seed=6)
    assert not np.allclose(worlds[0].crowd.position, worlds[1].crowd.position)


@pytest.fixture(scope="module")
def facing_world():
    """ARI at (2, 5) facing +x, people placed in front of it."""
    world = World(WorldConfig(num_people=3, seed=2, robot_pose=(2.0, 5.0, 0.0), groups=0))
    world.crowd.position[:] = [[4.0, 5.0], [5.5, 4.4], [3.5, 6.3]]
    world.crowd.heading[:] = np.pi
    world.place_people()
    mujoco.mj_forward(world.model, world.data)
    return world


def test_ground_truth_boxes_contain_their_masks_and_landmarks_lie_on_the_avatar(facing_world):
    world = facing_world
    index = PeopleIndex.build(world.model, 3)
    for camera in (
        FisheyeCamera(world.model, "ari/front_fisheye_camera", 800, 448),
        PinholeCamera(world.model, "ari/head_front_camera", 320, 240),
    ):
        frames = camera.render_frames(world.data)
        truths = people_truth(world.model, world.data, camera, frames, index, np.array([True, False, False]))
        mask_owner = np.where(frames.segmentation >= 0, index.geom_person[np.maximum(frames.segmentation, 0)], -1)
        for truth in truths:
            ys, xs = np.nonzero(mask_owner == truth.track_id - 1)
            if truth.visible_box is None:
                assert len(xs) == 0
                continue
            x0, y0, x1, y1 = truth.visible_box
            assert (xs.min(), ys.min(), xs.max(), ys.max()) == (x0, y0, x1, y1)
            fx0, fy0, fx1, fy1 = truth.full_box
            assert fx0 <= x0 and fy0 <= y0 and fx1 >= x1 and fy1 >= y1  # the full box holds the visible one
            assert 0 < truth.visibility <= 1
            visible = truth.landmark_flags == VISIBLE
            px = np.round(truth.landmarks[visible]).astype(int)
            owners = mask_owner[np.clip(px[:, 1], 0, camera.height - 1), np.clip(px[:, 0], 0, camera.width - 1)]
            assert np.mean(owners == truth.track_id - 1) > 0.6  # visible landmarks sit on their own avatar
        assert truths[0].speaking and not truths[1].speaking
        planar = np.linalg.norm(np.array([[4.0, 5.0], [5.5, 4.4], [3.5, 6.3]]) - [2.0, 5.0], axis=1)
        assert np.all(np.abs([t.distance_m for t in truths] - planar) < 0.5)  # the neck, from cameras 1-1.5 m high
        camera.close()


@pytest.fixture(scope="module")
def one_person_world():
    """ARI at (2, 5) facing +x; one person 2 m ahead, turned as each test needs."""
    return World(WorldConfig(num_people=1, seed=2, robot_pose=(2.0, 5.0, 0.0), groups=0))


@pytest.mark.parametrize(
    ("heading", "visible", "occluded"),
    [
        (np.pi, ("nose", "right_eye", "left_eye"), ()),  # facing ARI
        (0.0, (), ("nose", "right_eye", "left_eye")),  # the back of the head toward ARI
        (np.pi / 2, ("left_eye", "left_ear", "left_wrist"), ("right_eye", "right_ear", "right_wrist")),  # left side
    ],
    ids=["front", "back", "side"],
)
def test_landmarks_on_the_far_side_of_the_head_or_behind_the_torso_are_occluded(
    one_person_world, heading, visible, occluded
):
    world = one_person_world
    world.crowd.position[:] = [[4.0, 5.0]]
    world.crowd.heading[:] = heading
    world.place_people()
    mujoco.mj_forward(world.model, world.data)
    index = PeopleIndex.build(world.model, 1)
    for camera in (
        FisheyeCamera(world.model, "ari/front_fisheye_camera", 800, 448),
        PinholeCamera(world.model, "ari/head_front_camera", 320, 240),
    ):
        truth = people_truth(
            world.model, world.data, camera, camera.render_frames(world.data), index, np.zeros(1, bool)
        )
        flags = dict(zip(LANDMARK_NAMES, truth[0].landmark_flags))
        assert all(flags[name] == VISIBLE for name in visible), (type(camera).__name__, flags)
        assert all(flags[name] == OCCLUDED for name in occluded), (type(camera).__name__, flags)
        camera.close()


def test_landmarks_behind_the_camera_are_out_of_view(facing_world):
    world = facing_world
    camera = PinholeCamera(world.model, "ari/head_front_camera", 160, 120)
    world.crowd.position[0] = [1.0, 5.0]  # behind ARI
    world.place_people()
    mujoco.mj_forward(world.model, world.data)
    frames = camera.render_frames(world.data)
    truths = people_truth(world.model, world.data, camera, frames, PeopleIndex.build(world.model, 3), np.zeros(3, bool))
    assert np.all(truths[0].landmark_flags == OUT_OF_VIEW) and truths[0].full_box is None
    camera.close()


def test_sound_map_peaks_at_the_speaker():
    config = SoundMapConfig(doa_noise_rad=0.0, clutter=0.0)
    mouths = np.array([[3.0, 3.0, 1.5], [0.0, -4.0, 1.6]])
    azimuth, elevation = directions_of_arrival(mouths, (0.0, 0.0, 0.0))
    sound = sound_map(
        config, mouths, np.array([1, 2]), np.array([True, False]), (0.0, 0.0, 0.0), np.random.default_rng(0)
    )
    assert sound.heatmap.shape == (14, 8) and sound.heatmap.max() == pytest.approx(1.0)
    a, e = np.unravel_index(np.argmax(sound.heatmap), sound.heatmap.shape)
    centres_a, centres_e = bin_centres(config)
    width_a, width_e = np.diff(centres_a)[0], np.diff(centres_e)[0]
    assert abs(centres_a[a] - azimuth[0]) <= width_a and abs(centres_e[e] - elevation[0]) <= width_e
    assert azimuth[0] == pytest.approx(np.arctan2(3.0, 3.0 + 0.12173), abs=1e-9)  # to ARI's left
    assert [d[0] for d in sound.directions] == [1]
    silent = sound_map(config, mouths, np.array([1, 2]), np.zeros(2, bool), (0.0, 0.0, 0.0), np.random.default_rng(0))
    assert silent.heatmap.max() == 0.0 and silent.directions == []


def test_render_video_has_requested_frames_and_exports_ground_truth(tmp_path):
    request = RenderRequest(
        world=WorldConfig(num_people=2, seed=3), seconds=0.5, fps=10.0, annotate=True, export_gt=tmp_path / "gt"
    )
    video = render_world(request, tmp_path / "world.mp4")
    frames = list(iio.imiter(video))
    assert len(frames) == 5
    assert frames[0].shape == (448, 800 + 600 + 800 + 448, 3)
    rows = (tmp_path / "gt" / "fisheye" / "gt" / "gt.txt").read_text().split()
    assert all(len(row.split(",")) == 9 for row in rows)
    coco = json.loads((tmp_path / "gt" / "head" / "keypoints.json").read_text())
    assert len(coco["images"]) == 5 and len(coco["categories"][0]["keypoints"]) == 18


def test_render_rejects_unknown_views():
    with pytest.raises(ConfigError, match="unknown view"):
        RenderRequest(world=WorldConfig(), seconds=1.0, views=("thermal",)).validate()


def _truth(track_id: int, box: tuple[float, float, float, float] | None, flags: list[int]) -> PersonTruth:
    landmarks = np.tile([[10.0, 20.0]], (18, 1)) + np.arange(18)[:, None]
    return PersonTruth(track_id, box, box, 0.75, landmarks, np.array(flags), speaking=track_id == 2)


def test_recorder_writes_mot_rows_and_coco_keypoints_of_the_people_in_view():
    recorder = SequenceRecorder("cam", 100, 80)
    flags = [VISIBLE] * 6 + [OCCLUDED] * 6 + [OUT_OF_VIEW] * 6
    recorder.add([_truth(1, (10.0, 20.0, 29.0, 59.0), flags), _truth(2, None, [OUT_OF_VIEW] * 18)])
    recorder.add([_truth(2, (0.0, 0.0, 9.0, 9.0), [VISIBLE] * 18)])
    # MOTChallenge: 1-based frame and id, left, top, width, height, conf 1, class 1, visibility; no row out of view.
    assert recorder.mot_lines() == ["1,1,10.00,20.00,19.00,39.00,1,1,0.750", "2,2,0.00,0.00,9.00,9.00,1,1,0.750"]
    coco = recorder.coco()
    assert [image["id"] for image in coco["images"]] == [1, 2]
    assert coco["images"][0]["width"] == 100 and coco["images"][0]["height"] == 80
    first, second = coco["annotations"]
    assert (first["image_id"], first["track_id"], second["image_id"], second["track_id"]) == (1, 1, 2, 2)
    assert first["bbox"] == [10.0, 20.0, 20.0, 40.0]  # COCO [x, y, w, h] of an inclusive pixel box
    assert first["area"] == 800.0 and first["num_keypoints"] == 12 and not first["speaking"] and second["speaking"]
    keypoints = np.array(first["keypoints"]).reshape(18, 3)
    np.testing.assert_array_equal(keypoints[:, 2], flags)
    np.testing.assert_array_equal(keypoints[:12, :2], np.tile([[10.0, 20.0]], (12, 1)) + np.arange(12)[:, None])
    assert (keypoints[12:, :2] == 0).all()  # COCO writes (0, 0, 0) for a keypoint out of view
