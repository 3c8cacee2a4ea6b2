"""Retargeting IK: Jacobians, round trips of ARI's own poses, and safety on hostile input."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from ari_twin.controllers.play_motion import load_motions
from ari_twin.controllers.self_collision import SelfCollision
from ari_twin.gesture_retarget.ari_skeleton import R_ARI_PERSON, RETARGET_JOINTS
from ari_twin.gesture_retarget.ik import MATCHED_BONES, IKSettings, RetargetIK, body_frame_directions
from ari_twin.gesture_retarget.limit_check import motion_trajectory
from ari_twin.gesture_retarget.pose_format import PoseSequence
from ari_twin.gesture_retarget.retarget import home_configuration, retarget
from ari_twin.models.ari_v1 import HOME_POSITIONS_RAD
from ari_twin.sim.robot import AriIndex, load_model, reset_to_home
from tests.gesture_retarget.conftest import smooth_random_joint_frames

FPS = 15.0


def test_direction_jacobian_matches_finite_differences(ik):
    rng = np.random.default_rng(0)
    for _ in range(5):
        q = rng.uniform(ik.lower, ik.upper)
        _, jacobian = ik._directions_and_jacobian(q)
        numeric = np.zeros_like(jacobian)
        for j in range(len(q)):
            step = np.zeros_like(q)
            step[j] = 1e-6
            plus = ik._directions(q + step)
            minus = ik._directions(q - step)
            numeric[:, j] = (plus - minus).ravel() / 2e-6
        np.testing.assert_allclose(jacobian, numeric, atol=1e-6)


def test_body_frame_undoes_a_turned_and_leaning_person(ik):
    directions = ik.skeleton.bone_directions(ik.skeleton.home)
    angle = 0.7
    turn = np.array([[np.cos(angle), 0, np.sin(angle)], [0, 1, 0], [-np.sin(angle), 0, np.cos(angle)]])  # about y
    np.testing.assert_allclose(
        body_frame_directions(directions @ turn.T), body_frame_directions(directions), atol=1e-12
    )


def _home_data(model: mujoco.MjModel) -> mujoco.MjData:
    data = mujoco.MjData(model)
    reset_to_home(model, data, AriIndex.build(model))
    return data


def _round_trip(ik, joint_frames):
    poses = PoseSequence(np.array([ik.skeleton.bone_directions(q) for q in joint_frames]), FPS)
    result = retarget(poses, load_model(), ik=ik, start=joint_frames[0])
    return result, np.sqrt(np.mean((result.frames - joint_frames) ** 2))


def _pal_joint_frames(motion):
    trajectory = motion_trajectory(motion, FPS)
    return np.array(
        [
            [
                q[trajectory.joint_names.index(j)] if j in trajectory.joint_names else HOME_POSITIONS_RAD[j]
                for j in RETARGET_JOINTS
            ]
            for q in trajectory.q
        ]
    )


def test_pal_motions_come_back(ik, pal_motions_file):
    for motion in load_motions(pal_motions_file).values():
        if len(motion.times_s) < 2:
            continue
        frames = np.clip(_pal_joint_frames(motion), ik.lower, ik.upper)
        result, rms = _round_trip(ik, frames)
        assert rms < 0.05, f"{motion.name}: joint RMS {rms:.4f} rad"
        assert np.median(result.residual_deg) < 3.0, motion.name
        assert np.median(result.performed_deg) < 3.0, motion.name  # and ARI's trajectory performs them so


def test_random_smooth_trajectories_come_back(ik):
    rng = np.random.default_rng(1)
    for _ in range(3):
        result, rms = _round_trip(ik, smooth_random_joint_frames(ik, rng))
        assert rms < 0.05
        assert np.median(result.residual_deg) < 3.0


unit_vectors = arrays(np.float64, (9, 3), elements=st.floats(-1, 1)).filter(
    lambda a: np.all(np.linalg.norm(a, axis=1) > 0.1)
)


@settings(max_examples=40, deadline=None)
@given(st.lists(unit_vectors, min_size=1, max_size=12), st.booleans())
def test_hostile_sequences_never_leave_the_limits(ik, raw_frames, behind_the_back):
    frames = np.array([f / np.linalg.norm(f, axis=1, keepdims=True) for f in raw_frames])
    if behind_the_back:  # arms pointing backwards and up: unreachable for ARI
        frames[:, [4, 5, 7, 8]] = np.array([0.0, -0.6, -0.8])
    frames = np.concatenate([frames, frames[-1:].repeat(2, axis=0)])  # frozen frames at the end
    q = ik.skeleton.home.copy()
    for directions in frames:
        result = ik.solve(directions, q, 1 / FPS)
        assert np.all(result.q >= ik.limits.lower) and np.all(result.q <= ik.limits.upper)
        assert np.all(np.abs(result.q - np.clip(q, ik.lower, ik.upper)) <= ik.limits.velocity / FPS + 1e-9)
        assert np.isfinite(result.residual_deg).all()
        q = result.q


def test_unreachable_pose_gives_the_closest_reachable_one(ik):
    reach_back = ik.skeleton.bone_directions(ik.skeleton.home)
    reach_back[[4, 5]] = [0.0, 0.0, -1.0]  # left arm straight backwards
    q = ik.skeleton.home.copy()
    for _ in range(40):
        result = ik.solve(reach_back, q, 1 / FPS)
        q = result.q
    assert result.limit_active
    target = ik.targets_in_ari(reach_back)[2]  # left upper arm, in ARI's frame
    achieved = ik._directions(q)[2]
    home = ik._directions(ik.skeleton.home)[2]
    assert achieved @ target > home @ target  # moved toward the target as far as the limits allow


def test_axis_convention_forward_is_ari_x():
    np.testing.assert_allclose(np.array([0.0, 0.0, 1.0]) @ R_ARI_PERSON.T, [1.0, 0.0, 0.0])  # forward
    np.testing.assert_allclose(np.array([1.0, 0.0, 0.0]) @ R_ARI_PERSON.T, [0.0, -1.0, 0.0])  # right = -y
    np.testing.assert_allclose(np.array([0.0, 1.0, 0.0]) @ R_ARI_PERSON.T, [0.0, 0.0, -1.0])  # down = -z


def _pressed_into_the_torso(ik) -> np.ndarray:
    """ARI's home pose with the right upper arm swung in, the forearm into the torso (10,) [rad]."""
    q = ik.skeleton.home.copy()
    q[RETARGET_JOINTS.index("arm_right_2_joint")] = -0.3
    return q


def test_a_pose_into_the_torso_is_solved_clear_of_it(ik):
    pressed = _pressed_into_the_torso(ik)
    directions = ik.skeleton.bone_directions(pressed)
    careless = RetargetIK(load_model(), IKSettings(clearance_weight=0.0))
    for solver in (ik, careless):
        q = solver.skeleton.home.copy()
        for _ in range(30):
            q = solver.solve(directions, q, 1 / FPS).q
        distances, _ = solver.self_collision.clearances(np.concatenate([q, solver.hands_home]), 0.1)
        if solver is ik:
            assert distances.min() > ik.settings.clearance_m - 0.003
        else:
            assert distances.min() < 0.0  # without the term the IK follows the arm into the body


def test_retargeted_trajectory_keeps_clear_of_the_body(ik):
    pressed = _pressed_into_the_torso(ik)
    weights = np.concatenate([np.linspace(0, 1, 20), np.ones(20), np.linspace(1, 0, 20)])
    joint_frames = ik.skeleton.home + weights[:, None] * (pressed - ik.skeleton.home)
    poses = PoseSequence(np.array([ik.skeleton.bone_directions(q) for q in joint_frames]), FPS)
    model = load_model()
    result = retarget(poses, model, ik=ik, begin_at=home_configuration())
    check = SelfCollision(model, _home_data(model), AriIndex.build(model), result.trajectory.joint_names)
    assert all(check.clear(q) for q in result.trajectory.q[::3])
    assert result.clearance_m.min() == pytest.approx(ik.settings.clearance_m)
    right_arm = [MATCHED_BONES.index(b) for b in (7, 8)]
    held_off = result.residual_deg[:, right_arm]
    assert np.median(held_off) > 5.0  # the arm swings in only as far as the clearance lets it
    assert np.median(np.abs(result.performed_deg[:, right_arm] - held_off)) < 1.0  # and ARI performs that
