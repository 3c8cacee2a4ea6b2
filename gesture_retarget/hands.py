"""ARI's hands in a retargeted gesture: how open each hand is, from the input or by a rule.

ARI's hand joint closes at 0 rad (PAL's home pose) and opens to its upper limit (75 deg). With a hand
channel in the poses (`PoseSequence.hand_open`, e.g. from a BVH recording's finger joints) the hands
follow it. Without one, the rule: a hand opens while its arm gestures away from rest, closed while the
upper arm hangs within 30 deg of the torso's down direction, open from 60 deg, linear between.
"""

from __future__ import annotations

import numpy as np

from ari_twin.gesture_retarget.pose_format import PoseSequence
from ari_twin.models.ari_v1 import HAND_JOINTS, JOINT_LIMITS

HAND_OPEN_RAD = np.array([JOINT_LIMITS[n].upper_rad for n in HAND_JOINTS])  # (left, right)
AT_REST_DEG, GESTURING_DEG = 30.0, 60.0
UPPER_ARMS = (4, 7)  # pose_format.BONES: left and right shoulder -> elbow


def hand_open_by_rule(directions: np.ndarray) -> np.ndarray:
    """How open each hand is (T, 2) in [0, 1] from the arms' bone directions (T, 9, 3) (module docstring)."""
    down = -directions[:, 0]  # the spine bone points up
    cosine = np.einsum("tbk,tk->tb", directions[:, list(UPPER_ARMS)], down)
    angle = np.degrees(np.arccos(np.clip(cosine, -1.0, 1.0)))
    return np.clip((angle - AT_REST_DEG) / (GESTURING_DEG - AT_REST_DEG), 0.0, 1.0)


def hand_targets(poses: PoseSequence) -> np.ndarray:
    """ARI's hand joint targets (T, 2) [rad], (left, right): the poses' hand channel, else the rule."""
    hand_open = poses.hand_open if poses.hand_open is not None else hand_open_by_rule(poses.directions)
    return np.asarray(hand_open) * HAND_OPEN_RAD
