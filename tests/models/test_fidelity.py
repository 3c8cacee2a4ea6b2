"""The MJCF against ARI's fact table: kinematics, limits, inertias, shape."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from ari_twin.models import ari_v1
from ari_twin.models.shell import SHELL_OBJ, collision_boxes, shell_obj_text
from tests.fact_kinematics import link_pose

# Our site -> the vendor frame it stands for.
FRAMES = {
    "arm_left_tool": "arm_left_tool_link",
    "arm_right_tool": "arm_right_tool_link",
    "front_fisheye_camera": "front_fisheye_camera_optical_frame",
    "head_front_camera": "head_front_camera_color_optical_frame",
}


def _random_configuration(model: mujoco.MjModel, rng: np.random.Generator) -> dict[str, float]:
    return {name: rng.uniform(lim.lower_rad, lim.upper_rad) for name, lim in ari_v1.JOINT_LIMITS.items()}


def test_sites_and_cameras_match_fact_kinematics_for_random_configurations(robot_model, facts):
    data = mujoco.MjData(robot_model)
    rng = np.random.default_rng(7)
    root = robot_model.body("base_footprint").id
    for _ in range(50):
        q = _random_configuration(robot_model, rng)
        data.qpos[:] = robot_model.qpos0
        for name, value in q.items():
            data.qpos[robot_model.joint(name).qposadr[0]] = value
        mujoco.mj_kinematics(robot_model, data)
        world_base = data.xpos[root], data.xmat[root].reshape(3, 3)
        for site, frame in FRAMES.items():
            s = robot_model.site(site).id
            position = world_base[1].T @ (data.site_xpos[s] - world_base[0])
            rotation = world_base[1].T @ data.site_xmat[s].reshape(3, 3)
            ref_position, ref_rotation = link_pose(facts, frame, q)
            assert np.linalg.norm(position - ref_position) < 0.005, (site, q)
            angle = np.arccos(np.clip((np.trace(ref_rotation.T @ rotation) - 1) / 2, -1, 1))
            assert np.degrees(angle) < 1.0, (site, q)


def test_fisheye_mount_is_pitched_up_19_degrees(robot_model):
    data = mujoco.MjData(robot_model)
    mujoco.mj_kinematics(robot_model, data)
    optical_z = data.site_xmat[robot_model.site("front_fisheye_camera").id].reshape(3, 3)[:, 2]
    assert np.degrees(np.arcsin(optical_z[2])) == pytest.approx(19.0, abs=0.01)
    assert optical_z[0] > 0.9  # looks forward


def test_head_camera_looks_along_its_optical_z(robot_model):
    data = mujoco.MjData(robot_model)
    mujoco.mj_forward(robot_model, data)
    camera = data.cam_xmat[robot_model.camera("head_front_camera").id].reshape(3, 3)
    optical = data.site_xmat[robot_model.site("head_front_camera").id].reshape(3, 3)
    np.testing.assert_allclose(-camera[:, 2], optical[:, 2], atol=1e-9)  # MuJoCo cameras look along -z
    np.testing.assert_allclose(camera[:, 1], -optical[:, 1], atol=1e-9)  # image up is optical -y
    assert robot_model.cam_fovy[robot_model.camera("head_front_camera").id] == pytest.approx(
        ari_v1.HEAD_CAMERA_VERTICAL_FOV_DEG, abs=1e-3
    )


def test_joint_limits_axes_and_constants_match_facts(robot_model, facts):
    for joint in facts["joints"]:
        if joint["type"] not in ("revolute", "continuous") or "virtual" in joint["name"]:
            continue
        model_joint = robot_model.joint(joint["name"])
        np.testing.assert_allclose(model_joint.axis, joint["axis"], atol=1e-12)
        if joint["type"] == "revolute":
            np.testing.assert_allclose(model_joint.range, [joint["lower"], joint["upper"]], atol=1e-12)
            limit = ari_v1.JOINT_LIMITS[joint["name"]]
            assert (limit.lower_rad, limit.upper_rad) == (joint["lower"], joint["upper"])
            assert (limit.velocity_rad_s, limit.effort_nm) == (joint["velocity"], joint["effort"])
            np.testing.assert_allclose(robot_model.jnt_actfrcrange[model_joint.id], [-joint["effort"], joint["effort"]])
        elif "wheel" in joint["name"]:
            assert joint["velocity"] == ari_v1.WHEEL_VELOCITY_MAX_RAD_S
            assert joint["effort"] == ari_v1.WHEEL_EFFORT_MAX_NM


def test_link_masses_com_and_inertias_match_facts(robot_model, facts):
    for link in facts["links"]:
        body = robot_model.body(link["name"])
        assert body.mass[0] == pytest.approx(link["mass"], rel=1e-9)
        np.testing.assert_allclose(body.ipos, link["com"], atol=1e-9)
        i = link["inertia"]
        tensor = np.array(
            [[i["ixx"], i["ixy"], i["ixz"]], [i["ixy"], i["iyy"], i["iyz"]], [i["ixz"], i["iyz"], i["izz"]]]
        )
        rotation = np.zeros(9)
        mujoco.mju_quat2Mat(rotation, body.iquat)
        r = rotation.reshape(3, 3)
        np.testing.assert_allclose(r @ np.diag(body.inertia) @ r.T, tensor, atol=1e-8)


def test_base_facts(facts):
    base = facts["base"]
    assert base["wheel_radius"] == ari_v1.WHEEL_RADIUS_M
    assert base["wheel_separation"] == ari_v1.WHEEL_SEPARATION_M
    limits = base["limits"]
    assert limits["linear_velocity_max"] == ari_v1.BASE_LINEAR_VELOCITY_MAX_M_S
    assert limits["linear_velocity_min"] == ari_v1.BASE_LINEAR_VELOCITY_MIN_M_S
    assert np.degrees(ari_v1.BASE_ANGULAR_VELOCITY_MAX_RAD_S) == pytest.approx(limits["angular_velocity_max_deg_s"])
    sections = facts["shape"]["base_link_body_silhouette"]["sections"]
    assert tuple((s["z"], *s["x"], *s["y"]) for s in sections) == ari_v1.BODY_SECTIONS_M


def test_robot_is_1_65_m_tall(scene_model):
    data = mujoco.MjData(scene_model)
    mujoco.mj_resetDataKeyframe(scene_model, data, scene_model.key("home").id)
    mujoco.mj_forward(scene_model, data)
    top = max(
        data.geom_xpos[g][2]
        + (scene_model.geom_size[g][:3].max() if scene_model.geom_type[g] != mujoco.mjtGeom.mjGEOM_MESH else 0)
        for g in range(scene_model.ngeom)
        if scene_model.geom_bodyid[g] > 0
    )
    assert top == pytest.approx(ari_v1.TOTAL_HEIGHT_M, abs=0.02)


def test_collision_boxes_cover_every_section(robot_model):
    base = robot_model.body("base_link").id
    boxes = [
        (robot_model.geom_pos[g], robot_model.geom_size[g])
        for g in range(robot_model.ngeom)
        if robot_model.geom_bodyid[g] == base
        and robot_model.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX
        and robot_model.geom_contype[g]
    ]
    expected = collision_boxes()
    assert len(boxes) == len(expected)
    for (pos, size), (centre, half) in zip(boxes, expected):
        np.testing.assert_allclose(pos, centre, atol=1e-4)
        np.testing.assert_allclose(size, half, atol=1e-4)
    for z, x0, x1, y0, y1 in ari_v1.BODY_SECTIONS_M:
        covering = [(p, s) for p, s in boxes if p[2] - s[2] - 1e-9 <= z <= p[2] + s[2] + 1e-9]
        lo = np.min([p[:2] - s[:2] for p, s in covering], axis=0)
        hi = np.max([p[:2] + s[:2] for p, s in covering], axis=0)
        assert np.all(lo <= np.add([x0, y0], 1e-4)) and np.all(hi >= np.subtract([x1, y1], 1e-4))


def test_shell_mesh_file_is_up_to_date():
    assert SHELL_OBJ.read_text() == shell_obj_text()


def test_home_keyframe_is_the_last_point_of_start_ari(robot_model, pal_motions_file):
    from ari_twin.controllers.play_motion import load_motions

    start = load_motions(pal_motions_file)["start_ari"]
    key = robot_model.key("home")
    for name, value in zip(start.joints, start.positions_rad[-1]):
        assert key.qpos[robot_model.joint(name).qposadr[0]] == pytest.approx(value)
        assert ari_v1.HOME_POSITIONS_RAD[name] == pytest.approx(value)
        actuator = next(
            a for a in range(robot_model.nu) if robot_model.actuator_trnid[a, 0] == robot_model.joint(name).id
        )
        assert key.ctrl[actuator] == pytest.approx(value)
