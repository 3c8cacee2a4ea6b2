"""One kinematic truth: Pinocchio (through the exported URDF) agrees with MuJoCo; the URDF loads in ROS tools."""

from __future__ import annotations

import mujoco
import numpy as np
import pinocchio as pin
import pytest
import yourdfpy

from ari_twin.models import ari_v1
from ari_twin.sim.kinematics import build_pinocchio_model, pinocchio_configuration
from ari_twin.sim.urdf_export import fixed_joint_name, quat_to_rpy, write_urdf
from tests.fact_kinematics import rpy_matrix


def _random_qpos(model: mujoco.MjModel, rng: np.random.Generator) -> np.ndarray:
    qpos = model.qpos0.copy()
    qpos[:3] = rng.normal(size=3)
    quat = rng.normal(size=4)
    qpos[3:7] = quat / np.linalg.norm(quat)
    for j in range(model.njnt):
        if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE:
            low, high = model.jnt_range[j] if model.jnt_limited[j] else (-np.pi, np.pi)
            qpos[model.jnt_qposadr[j]] = rng.uniform(low, high)
    return qpos


def test_pinocchio_forward_kinematics_agrees_with_mujoco(robot_model):
    pin_model = build_pinocchio_model(robot_model)
    pin_data = pin_model.createData()
    data = mujoco.MjData(robot_model)
    rng = np.random.default_rng(11)
    for _ in range(50):
        data.qpos[:] = _random_qpos(robot_model, rng)
        mujoco.mj_kinematics(robot_model, data)
        pin.framesForwardKinematics(pin_model, pin_data, pinocchio_configuration(pin_model, robot_model, data.qpos))
        for body in range(1, robot_model.nbody):
            frame = pin_data.oMf[pin_model.getFrameId(robot_model.body(body).name)]
            np.testing.assert_allclose(frame.translation, data.xpos[body], atol=1e-6)
            np.testing.assert_allclose(frame.rotation, data.xmat[body].reshape(3, 3), atol=1e-6)


def test_urdf_loads_with_yourdfpy_and_keeps_the_vendor_names(robot_model, tmp_path):
    path = write_urdf(robot_model, tmp_path / "ari.urdf")
    urdf = yourdfpy.URDF.load(str(path))
    joints = {j.name: j for j in urdf.robot.joints}
    for name in ari_v1.POSITION_JOINTS + ari_v1.WHEEL_JOINTS:
        assert name in urdf.actuated_joint_names
    for name, limit in ari_v1.JOINT_LIMITS.items():
        assert joints[name].limit.lower == pytest.approx(limit.lower_rad)
        assert joints[name].limit.velocity == pytest.approx(limit.velocity_rad_s)
        assert joints[name].limit.effort == pytest.approx(limit.effort_nm)
    for fixed in ("base_footprint_joint", "arm_left_tool_joint", "front_fisheye_camera_optical_joint"):
        assert joints[fixed].type == "fixed"
    assert joints["wheel_left_joint"].type == "continuous"
    links = {link.name for link in urdf.robot.links}
    assert {"base_footprint", "base_link", "head_2_link", "front_fisheye_camera_optical_frame"} <= links
    assert not list(tmp_path.glob(".*partial*"))  # written atomically


def test_quat_to_rpy_round_trip():
    rng = np.random.default_rng(5)
    for _ in range(100):
        rpy = rng.uniform([-np.pi, -np.pi / 2 + 1e-3, -np.pi], [np.pi, np.pi / 2 - 1e-3, np.pi])
        quat = np.zeros(4)
        mujoco.mju_mat2Quat(quat, rpy_matrix(list(rpy)).ravel())
        np.testing.assert_allclose(rpy_matrix(list(quat_to_rpy(quat))), rpy_matrix(list(rpy)), atol=1e-9)


def test_fixed_joint_names_follow_the_vendor():
    assert fixed_joint_name("base_link") == "base_footprint_joint"
    assert fixed_joint_name("head_front_camera_color_optical_frame") == "head_front_camera_color_optical_joint"
    assert fixed_joint_name("arm_right_tool_link") == "arm_right_tool_joint"
