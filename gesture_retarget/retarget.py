"""From a person's pose sequence to a joint trajectory ARI can perform: IK per frame, then ruckig smoothing
whose path keeps ARI's forearms and hands clear of its torso, head and each other."""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from tqdm import tqdm

from ari_twin.controllers.joint_trajectory import JointTrajectory
from ari_twin.controllers.limits import JointLimits
from ari_twin.controllers.self_collision import SelfCollision
from ari_twin.controllers.trajectory import ConfigurationCheck
from ari_twin.gesture_retarget.hands import hand_targets
from ari_twin.gesture_retarget.ik import MATCHED_BONES, IKSettings, RetargetIK
from ari_twin.gesture_retarget.pose_format import PoseSequence
from ari_twin.gesture_retarget.smoothing import smooth_frames
from ari_twin.models.ari_v1 import HAND_JOINTS
from ari_twin.sim.robot import AriIndex, reset_to_home

ARM_BONE_COLUMNS = [MATCHED_BONES.index(b) for b in (4, 5, 7, 8)]  # residual columns of the upper arms, forearms


@dataclass(frozen=True)
class RetargetResult:
    """Arm and head frames (T, 10) [rad] from IK, hand targets (T, 2) [rad], the IK's residuals (T, 6) [deg]
    and limit flags (T,), and the smoothed trajectory of all 12 joints."""

    frames: np.ndarray
    hands: np.ndarray
    residual_deg: np.ndarray
    limit_active: np.ndarray
    trajectory: JointTrajectory

    def summary(self) -> dict:
        """Median and largest bone direction error [deg], share of frames with a limit active."""
        return {
            "frames": len(self.frames),
            "median_bone_error_deg": float(np.median(self.residual_deg)),
            "max_bone_error_deg": float(self.residual_deg.max()),
            "frames_with_limit_active": float(self.limit_active.mean()),
            "duration_s": self.trajectory.duration_s,
        }


def retarget(
    poses: PoseSequence,
    model: mujoco.MjModel,
    *,
    settings: IKSettings | None = None,
    start: np.ndarray | None = None,
    progress: bool = False,
    ik: RetargetIK | None = None,
) -> RetargetResult:
    """Retarget poses onto ARI's arms, head and hands (gesture_retarget.hands); the IK starts from `start`
    (default: the home pose)."""
    ik = ik or RetargetIK(model, settings)
    q = ik.skeleton.home.copy() if start is None else np.asarray(start, float)
    frames, residuals, limited = [], [], []
    dt = 1.0 / poses.fps
    for directions in tqdm(poses.directions, desc="retarget", unit="frame", disable=not progress):
        result = ik.solve(directions, q, dt)
        q = result.q
        frames.append(q)
        residuals.append(result.residual_deg)
        limited.append(result.limit_active)
    frames_array = np.array(frames)
    hands = hand_targets(poses)
    limits = JointLimits.for_joints(ik.limits.names + HAND_JOINTS, model)
    clear = _self_collision_check(model, limits.names)
    trajectory = smooth_frames(np.hstack([frames_array, hands]), poses.fps, limits, configuration_check=clear)
    return RetargetResult(frames_array, hands, np.array(residuals), np.array(limited), trajectory)


def _self_collision_check(model: mujoco.MjModel, joints: tuple[str, ...]) -> ConfigurationCheck:
    """ARI's self-collision check for configurations of `joints`, everything else at the home pose."""
    index = AriIndex.build(model)
    data = mujoco.MjData(model)
    reset_to_home(model, data, index)
    return SelfCollision(model, data, index, joints).clear
