"""From a person's pose sequence to a joint trajectory ARI can perform: IK per frame, kept clear of ARI's
body and within what the smoothing can follow, then ruckig smoothing limb by limb whose path keeps ARI's
forearms and hands clear of its torso, head and each other (frames raised where it does not; the checked
smoothing as the last resort)."""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from tqdm import tqdm

from ari_twin.base.errors import ConfigError
from ari_twin.controllers.joint_trajectory import JointTrajectory
from ari_twin.controllers.limits import JointLimits
from ari_twin.controllers.trajectory import PATH_CHECK_STEP_RAD, ConfigurationCheck
from ari_twin.gesture_retarget.ari_skeleton import RETARGET_JOINTS
from ari_twin.gesture_retarget.hands import hand_targets
from ari_twin.gesture_retarget.ik import MATCHED_BONES, IKSettings, RetargetIK
from ari_twin.gesture_retarget.pose_format import PoseSequence
from ari_twin.gesture_retarget.smoothing import FrameMotion, smooth_frames, trackable_frames
from ari_twin.models.ari_v1 import (
    ARM_LEFT_JOINTS,
    ARM_RIGHT_JOINTS,
    HAND_JOINTS,
    HEAD_JOINTS,
    HOME_POSITIONS_RAD,
)

ARM_BONE_COLUMNS = [MATCHED_BONES.index(b) for b in (4, 5, 7, 8)]  # residual columns of the upper arms, forearms
LIMBS = (  # smoothed each on its own
    ARM_LEFT_JOINTS + HAND_JOINTS[:1],
    ARM_RIGHT_JOINTS + HAND_JOINTS[1:],
    HEAD_JOINTS,
)
REPAIR_STEP_M = 0.02  # how much further out the frames around a too-close stretch of the path are solved again
REJOIN_FRAMES = 3  # frames after a raised run solved again too, to rejoin the frames that follow
LEAD_FRAMES = 6  # frames before a too-close sample raised too: an arm needs them to brake or swerve


@dataclass(frozen=True)
class RetargetResult:
    """Arm and head frames (T, 10) [rad] from IK, hand targets (T, 2) [rad], the IK's residuals (T, 6) [deg]
    and limit flags (T,), the clearance from ARI's body each frame was solved for (T,) [m], the smoothed
    trajectory of all 12 joints, and its bone direction errors at the frames' times (T, 6) [deg]: what ARI
    performs, where the residuals are what the IK found."""

    frames: np.ndarray
    hands: np.ndarray
    residual_deg: np.ndarray
    limit_active: np.ndarray
    clearance_m: np.ndarray
    trajectory: JointTrajectory
    performed_deg: np.ndarray

    def summary(self) -> dict:
        """Median and largest IK bone direction error, the performed trajectory's median [deg], share of frames
        with a limit active, the largest clearance a frame was solved for [m], duration [s]."""
        return {
            "frames": len(self.frames),
            "median_bone_error_deg": float(np.median(self.residual_deg)),
            "max_bone_error_deg": float(self.residual_deg.max()),
            "median_performed_error_deg": float(np.median(self.performed_deg)),
            "frames_with_limit_active": float(self.limit_active.mean()),
            "max_clearance_m": float(self.clearance_m.max()),
            "duration_s": self.trajectory.duration_s,
        }


def home_configuration() -> np.ndarray:
    """ARI's home pose (12,) [rad] for the retargeted joints (RETARGET_JOINTS, then HAND_JOINTS): where a
    trajectory for the real robot should begin (`retarget(..., begin_at=home_configuration())`)."""
    return np.array([HOME_POSITIONS_RAD[n] for n in RETARGET_JOINTS + HAND_JOINTS])


def retarget(
    poses: PoseSequence,
    model: mujoco.MjModel,
    *,
    settings: IKSettings | None = None,
    start: np.ndarray | None = None,
    progress: bool = False,
    ik: RetargetIK | None = None,
    begin_at: np.ndarray | None = None,
) -> RetargetResult:
    """Retarget poses onto ARI's arms, head and hands (gesture_retarget.hands); the IK starts from `start`
    (default: the home pose). With `begin_at`, the configuration (12,) the robot is in now (the trajectory's
    joints, in its order), the smoothed trajectory starts there and reaches the first frame one frame
    period later (or as soon as the limits allow)."""
    ik = ik or RetargetIK(model, settings)
    if begin_at is not None:
        names = ik.limits.names + HAND_JOINTS
        begin_at = np.asarray(begin_at, float)
        if begin_at.shape != (len(names),) or not np.isfinite(begin_at).all():
            raise ConfigError(f"begin_at must be {len(names)} finite joint positions of {', '.join(names)}")
    q = ik.skeleton.home.copy() if start is None else np.asarray(start, float)
    frames, limited = [], []
    dt = 1.0 / poses.fps
    hand_limits = JointLimits.for_joints(HAND_JOINTS, model)
    hands_start = ik.hands_home if begin_at is None else begin_at[-len(HAND_JOINTS) :]
    hands = trackable_frames(hand_targets(poses), poses.fps, hand_limits, hands_start)
    motion = FrameMotion(ik.limits, poses.fps, q)
    for directions, hands_now in tqdm(
        zip(poses.directions, hands), total=len(hands), desc="retarget", unit="frame", disable=not progress
    ):
        result = ik.solve(directions, motion.position, dt, hands_now, bounds=motion.bounds())
        frames.append(motion.advance(result.q))
        limited.append(result.limit_active)
    limits = JointLimits.for_joints(ik.limits.names + HAND_JOINTS, model)
    frames_array, limited_array, clearance, trajectory = _clear_smoothing(
        ik, poses, q, (np.array(frames), np.array(limited)), hands, begin_at, limits, ik.self_collision.clear
    )
    first = trajectory.t[0] + (0.0 if begin_at is None else dt)  # where the first pose falls
    columns = [trajectory.joint_names.index(n) for n in ik.limits.names]
    targets = [ik.targets_in_ari(directions) for directions in poses.directions]
    residuals = [ik.bone_errors_deg(q, t) for q, t in zip(frames_array, targets)]
    performed = [ik.bone_errors_deg(trajectory.sample(first + k * dt)[0][columns], t) for k, t in enumerate(targets)]
    return RetargetResult(
        frames_array, hands, np.array(residuals), limited_array, clearance, trajectory, np.array(performed)
    )


def _clear_smoothing(
    ik: RetargetIK,
    poses: PoseSequence,
    start: np.ndarray,
    solved: tuple[np.ndarray, np.ndarray],
    hands: np.ndarray,
    begin_at: np.ndarray | None,
    limits: JointLimits,
    clear: ConfigurationCheck,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, JointTrajectory]:
    """Smooth IK frames (T, 10), solved from `start` (10,) (`solved`: the frames and their limit flags (T,)),
    and hands (T, 2) into a trajectory whose every sample passes `clear`.

    The frames keep `ik.settings.clearance_m` from ARI's body, but the smoothed path lags them and can come
    closer (and an arm moving fast toward the body cannot always brake in time). So: smooth limb by limb and
    check the path; if some samples fail, raise by REPAIR_STEP_M the clearance of the frames from
    LEAD_FRAMES before to two after each, solve them again in order from the first raised one of each run,
    and smooth all joints as one group planning with the check itself (every planned path clear; it lags
    where the frames cannot be reached). (Smoothing the raised frames limb by limb again, or raising them
    again, did not make the path clear on 12 held-out utterances, and what ARI performed got no better.)
    Returns the frames, their limit flags, their clearances (T,) [m] and the trajectory.
    """
    frames, limited = solved[0].copy(), solved[1].copy()
    clearance = np.full(len(frames), ik.settings.clearance_m)
    offset = 0 if begin_at is None else 1  # joint frame of pose 0
    dt = 1.0 / poses.fps

    def joint_frames() -> np.ndarray:
        stacked = np.hstack([frames, hands])
        return stacked if begin_at is None else np.vstack([begin_at, stacked])

    trajectory = smooth_frames(joint_frames(), poses.fps, limits, groups=LIMBS)
    failing = _failing_samples(trajectory.q, clear)
    if not failing.any():
        return frames, limited, clearance, trajectory
    near = np.floor((trajectory.t[failing] - trajectory.t[0]) * poses.fps).astype(int) - offset
    raised = np.unique(np.clip(near[:, None] + np.arange(-LEAD_FRAMES, 3), 0, len(frames) - 1))
    clearance[raised] += REPAIR_STEP_M
    starts = raised[np.diff(raised, prepend=-2) > 1]  # first frame of each run
    ends = raised[np.diff(raised, append=len(frames) + 1) > 1] + REJOIN_FRAMES
    for first, last in zip(starts, np.minimum(ends, len(frames) - 1)):
        before = np.vstack([start, start, frames[:first]])[-2:]
        motion = FrameMotion.following(ik.limits, poses.fps, before)
        for k in range(first, last + 1):
            result = ik.solve(poses.directions[k], motion.position, dt, hands[k], clearance[k], motion.bounds())
            frames[k], limited[k] = motion.advance(result.q), result.limit_active
    return frames, limited, clearance, smooth_frames(joint_frames(), poses.fps, limits, configuration_check=clear)


def _failing_samples(q: np.ndarray, clear: ConfigurationCheck) -> np.ndarray:
    """Which samples (N,) of a path (N, J) [rad] fail the check: tested where the largest joint has moved
    PATH_CHECK_STEP_RAD since the last test (as the trajectory controller checks its plans), a failing test
    marking the samples since the last one."""
    travel = np.concatenate([[0.0], np.cumsum(np.abs(np.diff(q, axis=0)).max(axis=1))])
    step = np.floor(travel / PATH_CHECK_STEP_RAD)
    tested = np.unique(np.append(np.flatnonzero(np.diff(step, prepend=-1.0) > 0), len(q) - 1))
    failing = np.zeros(len(q), dtype=bool)
    for before, k in zip(np.concatenate([[0], tested[:-1] + 1]), tested):
        if not clear(q[k]):
            failing[before : k + 1] = True
    return failing
