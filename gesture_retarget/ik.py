"""Per-frame inverse kinematics: ARI's arm and head bones follow a person's bone directions.

For each frame, Gauss-Newton on

    sum_b |d_b(q) - d*_b|^2 + w_prev |q - q_prev|^2 + w_home |q - q_home|^2 + w_clear sum_p max(0, c - s_p(q))^2

over the 10 arm and head joints, each step a bound-constrained QP: the joints stay inside their soft
position limits (hard constraints) and within velocity_limit / fps of the previous frame (or inside given
bounds: retargeting asks for frames the smoothing can follow, gesture_retarget.smoothing.FrameMotion). Matched
bones: thorax->nose, nose->head top, and each arm's upper arm and forearm. The last term keeps ARI's
forearms and hands a clearance c from its torso, head and each other (s_p: the signed distance of
self-collision pair p, linearised at every step), so that the frames are ones the smoothing, whose paths
must stay 2 cm clear (controllers.self_collision), can reach. Warm-started from the previous frame.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import mujoco
import numpy as np

from ari_twin.controllers.limits import JointLimits
from ari_twin.controllers.self_collision import SelfCollision
from ari_twin.gesture_retarget.ari_skeleton import R_ARI_PERSON, RETARGET_JOINTS, AriSkeleton
from ari_twin.gesture_retarget.box_qp import solve_box_qp
from ari_twin.gesture_retarget.pose_format import BONES
from ari_twin.models.ari_v1 import HAND_JOINTS, HOME_POSITIONS_RAD
from ari_twin.sim.robot import AriIndex, reset_to_home

MATCHED_BONES = (1, 2, 4, 5, 7, 8)  # indices into BONES
_BOUND_TOLERANCE = 1e-9
_CLEARANCE_BAND_M = 0.015  # pairs this much beyond the clearance are watched: a step may bring them short


@dataclass(frozen=True, kw_only=True)
class IKSettings:
    """Weights of the regularisers (per rad^2, against squared direction error) and solver settings.

    The weights are small: the arms' weakest direction (shoulder yaw against upper-arm roll) has a
    squared singular value of only about 0.03-0.08, and a larger weight holds it at the previous
    frame (measured: round-trip joint RMS 0.075 rad at weight 0.02, 0.022 rad at 0.001).
    """

    previous_weight: float = 0.001
    home_weight: float = 0.0001
    clearance_m: float = 0.03  # between the check's 2 cm and the 4.5 cm of ARI's home pose
    clearance_weight: float = 1e4  # per m^2: 1 cm short costs as much as one bone 1 rad off its direction
    iterations: int = 10
    step_tolerance_rad: float = 1e-3  # 1e-5 changed no error by 0.2 deg and took 1.5x as long


class FrameResult(NamedTuple):
    """One solved frame: joint angles (10,) [rad], bone direction error (6,) [deg], a limit was active."""

    q: np.ndarray
    residual_deg: np.ndarray
    limit_active: bool


def body_frame_directions(directions: np.ndarray) -> np.ndarray:
    """Bone directions (9, 3) re-expressed in the person's own torso frame (person axes).

    The torso frame: up along spine->thorax, right from the left to the right shoulder (made
    orthogonal to up), forward = right x down. A person who turns or leans is retargeted as if
    facing ARI's forward, upright.
    """
    up = directions[0]
    shoulders = BONES[6][2] * directions[6] - BONES[3][2] * directions[3]  # thorax->R minus thorax->L
    right = shoulders - (shoulders @ up) * up
    norm = np.linalg.norm(right)
    right = np.array([1.0, 0.0, 0.0]) if norm < 1e-9 else right / norm
    down = -up
    forward = np.cross(right, down)
    torso = np.column_stack([right, down, forward])  # person axes of the torso frame
    return directions @ torso


class RetargetIK:
    """Solves ARI's 10 arm and head joints frame by frame."""

    def __init__(self, model: mujoco.MjModel, settings: IKSettings | None = None) -> None:
        self.settings = settings or IKSettings()
        self.skeleton = AriSkeleton(model)
        self.limits = JointLimits.for_joints(RETARGET_JOINTS, model)
        self.lower, self.upper = self.limits.soft_bounds()
        index = AriIndex.build(model)
        home_data = mujoco.MjData(model)
        reset_to_home(model, home_data, index)
        self.self_collision = SelfCollision(model, home_data, index, RETARGET_JOINTS + HAND_JOINTS)
        self.hands_home = np.array([HOME_POSITIONS_RAD[n] for n in HAND_JOINTS])

    def targets_in_ari(self, directions: np.ndarray) -> np.ndarray:
        """The matched bones' target directions (6, 3) in base_footprint, from a person's frame (9, 3)."""
        return body_frame_directions(directions)[list(MATCHED_BONES)] @ R_ARI_PERSON.T

    def bone_errors_deg(self, q: np.ndarray, targets: np.ndarray) -> np.ndarray:
        """Angle [deg] between ARI's matched bones at q and the targets (6, 3)."""
        achieved = self._directions(q)
        cosine = np.clip(np.sum(achieved * targets, axis=1), -1.0, 1.0)
        return np.degrees(np.arccos(cosine))

    def _directions(self, q: np.ndarray) -> np.ndarray:
        """ARI's matched bone directions (6, 3) at q."""
        points = self.skeleton.points(q)
        vectors = np.array([points[BONES[b][1]] - points[BONES[b][0]] for b in MATCHED_BONES])
        return vectors / np.linalg.norm(vectors, axis=1, keepdims=True)

    def _directions_and_jacobian(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Matched bone directions (6, 3) at q and their Jacobian (18, 10): d(v/|v|) = (I - d d^T) dv / |v|."""
        points, jacobians = self.skeleton.points_and_jacobians(q)
        directions, rows = [], []
        for b in MATCHED_BONES:
            parent, child, _ = BONES[b]
            vector = points[child] - points[parent]
            length = np.linalg.norm(vector)
            d = vector / length
            directions.append(d)
            rows.append((np.eye(3) - np.outer(d, d)) / length @ (jacobians[child] - jacobians[parent]))
        return np.array(directions), np.vstack(rows)

    def solve(
        self,
        directions: np.ndarray,
        q_previous: np.ndarray,
        dt_s: float,
        hands: np.ndarray | None = None,
        clearance_m: float | None = None,
        bounds: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> FrameResult:
        """Joint angles for one person frame (9, 3), starting from and staying near q_previous (10,), kept
        clearance_m (default: the settings') clear of ARI's body with the hand joints at `hands` (2,) [rad]
        (default: closed, as at home), inside `bounds` (lower, upper) (10,) [rad] (e.g. where the smoothing
        can follow: gesture_retarget.smoothing.FrameMotion; default: the soft limits and the velocity
        limits from q_previous)."""
        s = self.settings
        clearance = s.clearance_m if clearance_m is None else clearance_m
        targets = self.targets_in_ari(directions)
        hands = self.hands_home if hands is None else np.asarray(hands, float)
        q_previous = np.clip(q_previous, self.lower, self.upper)
        lower, upper = self.limits.step_bounds(q_previous, dt_s, soft=True) if bounds is None else bounds
        q = q_previous.copy()
        home = self.skeleton.home
        regular = s.previous_weight + s.home_weight
        bounded = np.zeros(len(q), dtype=bool)  # the last step's active bounds, the next one's first guess
        for _ in range(s.iterations):
            achieved, jacobian = self._directions_and_jacobian(q)
            residual = (achieved - targets).ravel()
            hessian = jacobian.T @ jacobian + regular * np.eye(len(q))
            gradient = jacobian.T @ residual + s.previous_weight * (q - q_previous) + s.home_weight * (q - home)
            step, bounded = self._clear_step(q, hands, clearance, hessian, gradient, lower - q, upper - q, bounded)
            q = np.clip(q + step, lower, upper)
            if np.abs(step).max() < s.step_tolerance_rad:
                break
        at_bound = (q <= lower + _BOUND_TOLERANCE) | (q >= upper - _BOUND_TOLERANCE)
        return FrameResult(q, self.bone_errors_deg(q, targets), bool(at_bound.any()))

    def _clear_step(
        self,
        q: np.ndarray,
        hands: np.ndarray,
        clearance_m: float,
        hessian: np.ndarray,
        gradient: np.ndarray,
        step_lower: np.ndarray,
        step_upper: np.ndarray,
        bounded: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray]:
        """The Gauss-Newton step (10,) [rad] with the clearance term, and the bounds it is held at (10,)
        bool (`bounded`: a guess of them). The pairs short of the clearance, and those within
        _CLEARANCE_BAND_M more that the step would bring short of it, are penalised on their linearised
        distance (an active set that grows until the step brings no other pair that close)."""
        s = self.settings
        if s.clearance_weight <= 0:
            return solve_box_qp(hessian, gradient, step_lower, step_upper, guess=bounded)
        within = clearance_m + _CLEARANCE_BAND_M
        distances, gradients = self.self_collision.clearances(np.concatenate([q, hands]), within)
        towards = gradients[:, : len(q)]  # (P, 10): how each pair's distance changes with the joints
        active = distances < clearance_m
        while True:
            rows, shortfall = towards[active], clearance_m - distances[active]
            h = hessian + s.clearance_weight * rows.T @ rows
            g = gradient - s.clearance_weight * rows.T @ shortfall
            step, bounded = solve_box_qp(h, g, step_lower, step_upper, guess=bounded)
            brought_short = (distances + towards @ step < clearance_m) & ~active
            if not brought_short.any():
                return step, bounded
            active |= brought_short
