"""ARI's hands in retargeted gestures: the rule, the hand channel of the pose format, BVH finger joints."""

from __future__ import annotations

import numpy as np
import pytest

from ari_twin.gesture_retarget.bvh import bvh_to_poses, parse_bvh, skeleton_map
from ari_twin.gesture_retarget.hands import HAND_OPEN_RAD, hand_open_by_rule, hand_targets
from ari_twin.gesture_retarget.limit_check import check_trajectory
from ari_twin.gesture_retarget.pose_format import PoseFormatError, PoseSequence, load_poses, save_poses
from ari_twin.gesture_retarget.retarget import retarget
from ari_twin.models.ari_v1 import HAND_JOINTS
from ari_twin.sim.robot import load_model


def _arms_at(angle_deg: float, frames: int = 1) -> np.ndarray:
    """Person directions (T, 9, 3): upright, both upper arms raised sideways by angle_deg from hanging."""
    d = np.zeros((frames, 9, 3))
    d[:, [0, 1, 2], 1] = -1.0  # spine, neck, head up (y is down)
    d[:, 3] = [-1.0, 0.0, 0.0]  # thorax -> left shoulder
    d[:, 6] = [1.0, 0.0, 0.0]
    a = np.radians(angle_deg)
    d[:, 4] = [-np.sin(a), np.cos(a), 0.0]  # left upper arm: down at 0 deg, sideways at 90
    d[:, 7] = [np.sin(a), np.cos(a), 0.0]
    d[:, 5], d[:, 8] = d[:, 4], d[:, 7]
    return d


@pytest.mark.parametrize(("angle", "expected"), [(0.0, 0.0), (30.0, 0.0), (45.0, 0.5), (60.0, 1.0), (120.0, 1.0)])
def test_rule_opens_the_hands_as_the_arms_gesture_away_from_rest(angle, expected):
    np.testing.assert_allclose(hand_open_by_rule(_arms_at(angle)), [[expected, expected]], atol=1e-9)


def test_a_hand_channel_wins_over_the_rule_and_round_trips(tmp_path):
    poses = PoseSequence(_arms_at(90.0, 3), 15.0, np.array([[0.0, 1.0], [0.5, 0.5], [1.0, 0.0]]))
    np.testing.assert_allclose(hand_targets(poses)[:, 0], np.array([0.0, 0.5, 1.0]) * HAND_OPEN_RAD[0])
    again = load_poses(save_poses(tmp_path / "p.npz", poses))
    np.testing.assert_array_equal(again.hand_open, poses.hand_open)
    with pytest.raises(PoseFormatError, match=r"frame 1: hand_open 1.5 is not in \[0, 1\]"):
        PoseSequence(_arms_at(0.0, 2), 15.0, np.array([[0.0, 0.0], [1.5, 0.0]]))
    with pytest.raises(PoseFormatError, match="shape"):
        PoseSequence(_arms_at(0.0, 2), 15.0, np.zeros((2, 3)))


def test_retargeted_trajectories_move_the_hands_within_their_limits():
    angles = np.concatenate([np.linspace(0, 90, 15), np.full(15, 90.0)])
    poses = PoseSequence(np.concatenate([_arms_at(a) for a in angles]), 15.0)
    result = retarget(poses, load_model())
    trajectory = result.trajectory
    assert trajectory.joint_names[-2:] == HAND_JOINTS
    assert check_trajectory(trajectory) == []
    np.testing.assert_allclose(trajectory.q[-1, -2:], HAND_OPEN_RAD, atol=1e-6)  # arms up: hands open
    assert np.all(trajectory.q[0, -2:] == 0.0)  # arms down: closed (PAL's home)


FINGERED = """HIERARCHY
ROOT Hips
{{
  OFFSET 0 0 0
  CHANNELS 3 Zrotation Xrotation Yrotation
  JOINT Neck
  {{
    OFFSET 0 50 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    JOINT Head
    {{
      OFFSET 0 10 0
      CHANNELS 3 Zrotation Xrotation Yrotation
      End Site
      {{
        OFFSET 0 15 0
      }}
    }}
  }}
{arms}
}}
MOTION
Frames: 1
Frame Time: 0.0333333
{values}
"""


def _fingered_bvh(curl_deg: float) -> str:
    """A skeleton with an index finger on each hand (Mixamo names), the finger's 2nd joint bent by curl_deg."""
    arms, channels = [], 9
    for side, sign in (("Left", 1), ("Right", -1)):
        arms.append(
            f"""  JOINT {side}Arm
  {{
    OFFSET {sign * 15} 45 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    JOINT {side}ForeArm
    {{
      OFFSET {sign * 30} 0 0
      CHANNELS 3 Zrotation Xrotation Yrotation
      JOINT {side}Hand
      {{
        OFFSET {sign * 25} 0 0
        CHANNELS 3 Zrotation Xrotation Yrotation
        JOINT {side}HandIndex1
        {{
          OFFSET {sign * 8} 0 0
          CHANNELS 3 Zrotation Xrotation Yrotation
          JOINT {side}HandIndex2
          {{
            OFFSET {sign * 3} 0 0
            CHANNELS 3 Zrotation Xrotation Yrotation
            End Site
            {{
              OFFSET {sign * 3} 0 0
            }}
          }}
        }}
      }}
    }}
  }}"""
        )
        channels += 15
    values = np.zeros(channels)
    for start in (9 + 12, 9 + 15 + 12):  # the HandIndex2 joints' Zrotation
        values[start] = curl_deg
    return FINGERED.format(arms="\n".join(arms), values=" ".join(f"{v:g}" for v in values))


@pytest.mark.parametrize(("curl", "expected"), [(0.0, 1.0), (60.0, np.cos(np.radians(30))), (180.0, 0.0)])
def test_finger_joints_give_the_hand_channel(curl, expected):
    motion = parse_bvh(_fingered_bvh(curl))
    poses = bvh_to_poses(motion, skeleton_map(motion)[1])
    assert poses.hand_open is not None
    # the finger (base -> tip) is half straight (3 units) and half turned by curl: its direction is turned by curl/2
    np.testing.assert_allclose(poses.hand_open, [[expected, expected]], atol=1e-6)
