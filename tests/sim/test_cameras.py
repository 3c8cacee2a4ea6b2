"""Fisheye and pinhole cameras: the lens model's mathematics, and renders that agree with project()."""

from __future__ import annotations

import gc

import cv2
import mujoco
import numpy as np
import pytest

from ari_twin.base.errors import ConfigError
from ari_twin.sim.cameras import _FACE_PAD, FisheyeCamera, KannalaBrandtLens, PinholeCamera

# A camera site looking along world +x (optical z), x right = world -y, y down = world -z, a small ball,
# a floor, and a camera for the pinhole tests with the same view.
SCENE = """<mujoco><compiler angle="radian"/>
<worldbody><light pos="0 0 3" directional="true" dir="0 0 -1"/>
<site name="cam" pos="0 0 1" xyaxes="0 -1 0 0 0 -1"/>
<camera name="pin" pos="0 0 1" xyaxes="0 -1 0 0 0 1" fovy="60"/>
<body name="ball" mocap="true" pos="1 0 1"><geom name="ball" type="sphere" size="0.012" rgba="1 0 0 1"/></body>
<geom type="box" pos="0 0 -0.1" size="5 5 0.1" rgba="0.5 0.5 0.5 1"/>
</worldbody></mujoco>"""


@pytest.fixture(scope="module")
def scene():
    model = mujoco.MjModel.from_xml_string(SCENE)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    return model, data


def test_vendor_lens_known_values():
    lens = KannalaBrandtLens.vendor_default(1280, 960)
    assert lens.fx == pytest.approx(386.3, abs=0.1)
    assert (lens.cx, lens.cy) == (640, 480)
    assert lens.k[0] == pytest.approx(1 / 48)
    # The vendor's mapping r = s tan(theta / 4), s chosen so 90 deg reaches the image edge.
    s = 640 / np.tan(3.1415 / 8)
    for theta in np.radians([10.0, 45.0, 89.0, 100.0, 110.0]):
        point = np.array([[np.sin(theta), 0.0, np.cos(theta)]])
        assert lens.project(point)[0, 0] - 640 == pytest.approx(s * np.tan(theta / 4), rel=2e-5)


def test_project_unproject_round_trip_past_90_degrees():
    lens = KannalaBrandtLens.vendor_default(800, 448)
    rng = np.random.default_rng(0)
    theta = rng.uniform(0, np.radians(115), 2000)
    phi = rng.uniform(-np.pi, np.pi, 2000)
    rays = np.column_stack([np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi), np.cos(theta)])
    np.testing.assert_allclose(lens.unproject(lens.project(rays * 3.7)), rays, atol=1e-9)
    pixels = rng.uniform([0, 0], [800, 448], (500, 2))
    np.testing.assert_allclose(lens.project(lens.unproject(pixels)), pixels, atol=1e-7)


def test_agrees_with_opencv_fisheye_below_90_degrees():
    lens = KannalaBrandtLens.vendor_default(1280, 960)
    camera_matrix, distortion = lens.intrinsics()
    rng = np.random.default_rng(1)
    points = rng.normal(size=(200, 3)) + np.array([0.0, 0.0, 4.0])
    points = points[np.arctan2(np.hypot(points[:, 0], points[:, 1]), points[:, 2]) < np.radians(85)]
    expected, _ = cv2.fisheye.projectPoints(points[None], np.zeros(3), np.zeros(3), camera_matrix, distortion)
    np.testing.assert_allclose(lens.project(points), expected[0], atol=1e-6)


def test_ball_renders_where_project_says_anywhere_in_the_image(scene):
    model, data = scene
    camera = FisheyeCamera(model, "cam", 800, 448)
    rotation = data.site_xmat[camera.site_id].reshape(3, 3)
    ball = model.geom("ball").id
    pixels = np.array([[400, 224], [40, 30], [770, 420], [20, 224], [790, 10], [400, 5], [250, 300]], float)
    assert np.degrees(np.arccos(camera.unproject(pixels[1:2])[0, 2])) > 90  # corners lie past 90 deg
    try:
        for pixel in pixels:
            ray = camera.unproject(pixel[None])[0]
            data.mocap_pos[0] = data.site_xpos[camera.site_id] + rotation @ (0.8 * ray)
            mujoco.mj_forward(model, data)
            frames = camera.render_frames(data)
            ys, xs = np.nonzero(frames.segmentation == ball)
            assert len(xs) > 0
            centroid = np.array([xs.mean(), ys.mean()])
            assert np.linalg.norm(centroid - camera.project(camera.world_to_optical(data, data.mocap_pos[:1]))[0]) < 1.0
            near = np.round(camera.project((0.8 * ray)[None])[0]).astype(int)
            assert frames.depth[near[1], near[0]] == pytest.approx(0.8 - 0.012, abs=0.01)  # radial depth [m]
    finally:
        camera.close()


def test_no_sample_crosses_a_cube_face_border(scene):
    model, _ = scene
    camera = FisheyeCamera(model, "cam", 320, 180)
    try:
        n = camera.face_px
        face = np.floor((camera._map_x + 0.5) / n)
        inside_x = camera._map_x - face * n
        # bilinear sampling reads x..x+1: both must lie in the same face, with margin from the pad
        assert inside_x.min() >= 0 and inside_x.max() <= n - 1
        assert camera._map_y.min() >= 0 and camera._map_y.max() <= n - 1
        margin = n / 2 * (1 - 1 / _FACE_PAD)
        assert inside_x.min() >= margin - 1 and inside_x.max() <= n - margin
    finally:
        camera.close()


def test_pinhole_projection_matches_its_render(scene):
    model, data = scene
    camera = PinholeCamera(model, "pin", 320, 240)
    try:
        data.mocap_pos[0] = [1.0, 0.2, 1.1]
        mujoco.mj_forward(model, data)
        frames = camera.render_frames(data)
        ys, xs = np.nonzero(frames.segmentation == model.geom("ball").id)
        expected = camera.project(camera.world_to_optical(data, data.mocap_pos[:1]))[0]
        assert np.linalg.norm([xs.mean(), ys.mean()] - expected) < 0.5
        assert frames.depth[int(expected[1]), int(expected[0])] == pytest.approx(
            np.linalg.norm([1.0, 0.2, 0.1]) - 0.012, abs=0.01
        )
    finally:
        camera.close()


def test_bad_camera_requests_fail_clearly(scene):
    model, _ = scene
    with pytest.raises(ConfigError, match="unknown site 'nope'"):
        FisheyeCamera(model, "nope")
    with pytest.raises(ConfigError, match="positive"):
        FisheyeCamera(model, "cam", -800, 448)
    with pytest.raises(ConfigError, match="unknown camera 'nope'"):
        PinholeCamera(model, "nope")
    with pytest.raises(ConfigError, match="lens is for"):
        FisheyeCamera(model, "cam", 800, 448, lens=KannalaBrandtLens.vendor_default(1280, 960))


def test_a_camera_dropped_or_closed_while_another_renders_leaves_the_others_images_alone(scene):
    model, data = scene
    reference = FisheyeCamera(model, "cam", 160, 90)
    expected = reference.render_frames(data)
    reference.close()
    reference.close()  # twice: nothing
    dropped = FisheyeCamera(model, "cam", 160, 90)
    other = FisheyeCamera(model, "cam", 160, 90)  # its GL context is the current one when the first is dropped
    del dropped
    gc.collect()
    frames = other.render_frames(data)
    np.testing.assert_array_equal(frames.segmentation, expected.segmentation)
    np.testing.assert_array_equal(frames.rgb, expected.rgb)
    with pytest.raises(RuntimeError, match="render after close"):
        reference.render_frames(data)
    other.close()
