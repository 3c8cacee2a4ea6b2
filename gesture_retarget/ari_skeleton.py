"""ARI's own skeleton in the pose format: where its 'spine', 'thorax', 'nose', shoulders, elbows, wrists are.

Points on the Pinocchio model of the twin (fixed base, only the 10 arm and head joints free):
shoulders, elbows and wrists are the origins of `arm_*_2_link` (where the two shoulder axes meet),
`arm_*_4_link` (the elbow axis) and `arm_*_tool_link`; the thorax is the midpoint of the arm bases,
the spine 0.26 m (the format's spine length) below it; nose and head top are points on `head_2_link`
at the front of the face and the top of the head. Their bone directions, in the person's axes, are what
the IK matches to a person's.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pinocchio as pin

from ari_twin.gesture_retarget.pose_format import BONES
from ari_twin.models.ari_v1 import ARM_LEFT_JOINTS, ARM_RIGHT_JOINTS, HEAD_JOINTS, HOME_POSITIONS_RAD
from ari_twin.sim.kinematics import build_pinocchio_model

RETARGET_JOINTS = ARM_LEFT_JOINTS + ARM_RIGHT_JOINTS + HEAD_JOINTS  # PAL's motion order
# Person axes (x right, y down, z forward) to ARI's base_footprint (x forward, y left, z up): rows are ARI's axes.
R_ARI_PERSON = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])
# Pseudo-joints on head_2_link (x forward, y up, z to ARI's right) [m], inside the head's extents.
NOSE_ON_HEAD_M = (0.12, 0.08, 0.0)
HEAD_TOP_ON_HEAD_M = (-0.015, 0.224, 0.0)
SPINE_LENGTH_M = BONES[0][2]
# Frames of the ten pose joints; the first two are made at construction.
SKELETON_FRAMES = (
    "gesture_spine",
    "gesture_thorax",
    "gesture_nose",
    "gesture_head_top",
    "arm_left_2_link",
    "arm_left_4_link",
    "arm_left_tool_link",
    "arm_right_2_link",
    "arm_right_4_link",
    "arm_right_tool_link",
)


class AriSkeleton:
    """Pinocchio model of ARI's arms and head with the pose-format pseudo-joints as frames."""

    def __init__(self, model: mujoco.MjModel) -> None:
        full = build_pinocchio_model(model, floating_base=False)
        keep = set(RETARGET_JOINTS)
        lock = [j for j in range(1, full.njoints) if full.names[j] not in keep]
        self.model = pin.buildReducedModel(full, lock, pin.neutral(full))
        self._add_pseudo_frames()
        self.data = self.model.createData()
        self.index_q = np.array([self.model.joints[self.model.getJointId(n)].idx_q for n in RETARGET_JOINTS])
        self.frame_ids = [self.model.getFrameId(name) for name in SKELETON_FRAMES]
        self.home = np.array([HOME_POSITIONS_RAD[n] for n in RETARGET_JOINTS])

    def _add_pseudo_frames(self) -> None:
        m = self.model
        left = m.frames[m.getFrameId("arm_left_base_link")]
        right = m.frames[m.getFrameId("arm_right_base_link")]
        thorax = (left.placement.translation + right.placement.translation) / 2
        base = m.getFrameId("base_link")
        for name, point in (("gesture_thorax", thorax), ("gesture_spine", thorax - [0, 0, SPINE_LENGTH_M])):
            m.addFrame(pin.Frame(name, left.parentJoint, base, pin.SE3(np.eye(3), point), pin.FrameType.OP_FRAME))
        head = m.getJointId("head_2_joint")
        head_frame = m.getFrameId("head_2_link")
        for name, point in (("gesture_nose", NOSE_ON_HEAD_M), ("gesture_head_top", HEAD_TOP_ON_HEAD_M)):
            placement = pin.SE3(np.eye(3), np.array(point))
            m.addFrame(pin.Frame(name, head, head_frame, placement, pin.FrameType.OP_FRAME))

    def configuration(self, q: np.ndarray) -> np.ndarray:
        """Pinocchio q of the reduced model from the 10 joint angles (RETARGET_JOINTS order) [rad]."""
        full = pin.neutral(self.model)
        full[self.index_q] = q
        return full

    def points(self, q: np.ndarray) -> np.ndarray:
        """The 10 pose joints in base_footprint (10, 3) [m]."""
        pin.forwardKinematics(self.model, self.data, self.configuration(q))
        pin.updateFramePlacements(self.model, self.data)
        return np.array([self.data.oMf[f].translation for f in self.frame_ids])

    def points_and_jacobians(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The 10 pose joints (10, 3) [m] and their translation Jacobians (10, 3, 10) [m/rad]."""
        pin.computeJointJacobians(self.model, self.data, self.configuration(q))
        pin.updateFramePlacements(self.model, self.data)
        positions = np.array([self.data.oMf[f].translation for f in self.frame_ids])
        frame = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        jacobians = np.array(
            [pin.getFrameJacobian(self.model, self.data, f, frame)[:3, self.index_q] for f in self.frame_ids]
        )
        return positions, jacobians

    def bone_directions(self, q: np.ndarray) -> np.ndarray:
        """ARI's own pose: bone directions (9, 3) in the person's axes (ARI as the person)."""
        positions = self.points(q)
        vectors = np.array([positions[c] - positions[p] for p, c, _ in BONES])
        return (vectors / np.linalg.norm(vectors, axis=1, keepdims=True)) @ R_ARI_PERSON
