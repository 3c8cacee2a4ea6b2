"""The compiled model matches models/ari_v1.py: servo gains derived from frequency, damping and inertia."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from ari_twin.models import ari_v1


def test_servo_gains_are_derived_from_the_design(robot_model):
    for name, servo_name in ari_v1.SERVO_OF_JOINT.items():
        servo = ari_v1.SERVOS[servo_name]
        joint = robot_model.joint(name).id
        actuator = next(a for a in range(robot_model.nu) if robot_model.actuator_trnid[a, 0] == joint)
        assert robot_model.actuator_gainprm[actuator, 0] == pytest.approx(servo.kp, rel=1e-3), name
        assert -robot_model.actuator_biasprm[actuator, 2] == pytest.approx(servo.kv, rel=1e-3), name
        np.testing.assert_allclose(robot_model.actuator_ctrlrange[actuator], robot_model.jnt_range[joint])


def test_servo_design_inertia_matches_the_mass_matrix_at_home(robot_model):
    data = mujoco.MjData(robot_model)
    mujoco.mj_resetDataKeyframe(robot_model, data, robot_model.key("home").id)
    mujoco.mj_forward(robot_model, data)
    mass = np.zeros((robot_model.nv, robot_model.nv))
    mujoco.mj_fullM(robot_model, data, mass)
    for servo_name, servo in ari_v1.SERVOS.items():
        joints = [j for j, s in ari_v1.SERVO_OF_JOINT.items() if s == servo_name]
        inertia = max(mass[d, d] for d in (robot_model.joint(j).dofadr[0] for j in joints))
        assert servo.inertia_kg_m2 == pytest.approx(inertia, rel=0.1), servo_name
        assert 2 * math.pi * servo.natural_frequency_hz * robot_model.opt.timestep < 0.2


def test_wheel_actuators_match_constants(robot_model):
    for name in ari_v1.WHEEL_JOINTS:
        actuator = robot_model.actuator(name.removesuffix("_joint").replace("_joint", ""))
        assert actuator.gainprm[0] == ari_v1.WHEEL_VELOCITY_GAIN_NM_S
        np.testing.assert_allclose(
            actuator.ctrlrange, [-ari_v1.WHEEL_VELOCITY_MAX_RAD_S, ari_v1.WHEEL_VELOCITY_MAX_RAD_S]
        )
        np.testing.assert_allclose(actuator.forcerange, [-ari_v1.WHEEL_EFFORT_MAX_NM, ari_v1.WHEEL_EFFORT_MAX_NM])


def test_armature_matches_constants(robot_model):
    for name in ari_v1.POSITION_JOINTS:
        joint = robot_model.joint(name)
        assert joint.armature[0] == ari_v1.JOINT_ARMATURE_KG_M2[ari_v1.joint_family(name)], name


def test_joint_family_rejects_unknown_joints():
    with pytest.raises(KeyError, match="arm_left_5_joint"):
        ari_v1.joint_family("arm_left_5_joint")


def test_the_fisheye_link_is_pitched_up_by_the_constant(robot_model):
    body = robot_model.body("front_fisheye_camera_link")
    rotation = np.zeros(9)
    mujoco.mju_quat2Mat(rotation, body.quat)
    pitch = math.atan2(-rotation.reshape(3, 3)[2, 0], rotation.reshape(3, 3)[0, 0])
    assert -pitch == pytest.approx(ari_v1.FISHEYE_PITCH_UP_RAD, abs=1e-12)  # about -y: up is negative pitch


def test_the_footprint_covers_every_body_section():
    (cx, cy), (hx, hy) = ari_v1.FOOTPRINT_CENTRE_M, ari_v1.FOOTPRINT_HALF_M
    for _, x_min, x_max, y_min, y_max in ari_v1.BODY_SECTIONS_M:
        assert cx - hx <= x_min and x_max <= cx + hx
        assert cy - hy <= y_min and y_max <= cy + hy
