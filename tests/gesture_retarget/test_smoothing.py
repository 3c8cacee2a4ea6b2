"""ruckig smoothing of 15 fps targets: on time, within the limits, no spikes at frame boundaries."""

from __future__ import annotations

import numpy as np
import pytest

from ari_twin.base.errors import ConfigError
from ari_twin.controllers.limits import JointLimits
from ari_twin.gesture_retarget.ari_skeleton import RETARGET_JOINTS
from ari_twin.gesture_retarget.limit_check import check_trajectory
from ari_twin.gesture_retarget.smoothing import SMOOTHING_RATE_HZ, frame_velocities, smooth_frames
from tests.gesture_retarget.conftest import smooth_random_joint_frames

FPS = 15.0
LIMITS = JointLimits.for_joints(RETARGET_JOINTS)


def test_smoothed_trajectory_passes_through_the_frames_within_limits(ik):
    frames = smooth_random_joint_frames(ik, np.random.default_rng(2), 240)  # slow enough to follow on time
    trajectory = smooth_frames(frames, FPS, LIMITS)
    ticks = int(SMOOTHING_RATE_HZ / FPS)
    on_frames = trajectory.q[: len(frames) * ticks : ticks]
    error = np.abs(on_frames - frames[: len(on_frames)])
    assert np.median(error) < 1e-3 and error.max() < 0.05
    assert check_trajectory(trajectory) == []
    jerk = np.diff(trajectory.qdd, axis=0) * SMOOTHING_RATE_HZ
    assert np.all(np.abs(jerk) <= LIMITS.jerk + 1e-6)


def test_no_velocity_spikes_at_frame_boundaries(ik):
    frames = smooth_random_joint_frames(ik, np.random.default_rng(3), 90)
    trajectory = smooth_frames(frames, FPS, LIMITS)
    dv = np.abs(np.diff(trajectory.qd, axis=0))
    ticks = int(SMOOTHING_RATE_HZ / FPS)
    boundary = dv[ticks - 1 :: ticks]
    assert boundary.max() <= LIMITS.acceleration.max() / SMOOTHING_RATE_HZ + 1e-9  # no jump beyond a_max dt
    assert boundary.max() <= 3 * np.percentile(dv, 99) + 1e-9


def test_impossible_jumps_lag_but_never_exceed_a_limit():
    frames = np.zeros((8, len(RETARGET_JOINTS)))
    frames[1:, 4] = 1.5  # a 1.5 rad jump in one frame on a 1.95 rad/s joint
    trajectory = smooth_frames(frames, FPS, LIMITS)
    assert check_trajectory(trajectory) == []
    assert trajectory.q[-1, 4] == pytest.approx(1.5)
    np.testing.assert_allclose(trajectory.qd[-1], 0.0, atol=1e-12)


def test_frame_velocities_are_central_differences():
    frames = np.array([[0.0], [0.1], [0.3], [0.3]])
    np.testing.assert_allclose(frame_velocities(frames, 10.0, np.array([5.0]))[:, 0], [0.0, 1.5, 1.0, 0.0])


def test_rate_must_be_a_multiple_of_the_frame_rate():
    with pytest.raises(ConfigError, match="whole multiple"):
        smooth_frames(np.zeros((3, len(RETARGET_JOINTS))), 15.0, LIMITS, rate_hz=100.0)


def _on_frames(trajectory, count: int) -> np.ndarray:
    ticks = int(SMOOTHING_RATE_HZ / FPS)
    return trajectory.q[: count * ticks : ticks]


def test_a_sine_the_limits_allow_is_followed_on_time():
    # 0.3 rad at 0.5 Hz from rest: at most 0.94 rad/s, 3 rad/s^2, 9.3 rad/s^3. Aiming at the next frame only,
    # the plan swung +-0.1 rad around it; aiming LOOKAHEAD_FRAMES ahead it keeps within 0.02 rad.
    t = np.arange(90) / FPS
    frames = np.zeros((len(t), len(RETARGET_JOINTS)))
    frames[:, 0] = 0.3 * (1 - np.cos(np.pi * t))
    error = np.abs(_on_frames(smooth_frames(frames, FPS, LIMITS), len(t))[:, 0] - frames[:, 0])
    assert error[t >= 1.0].max() < 0.02


def test_groups_are_planned_on_their_own():
    frames = np.zeros((30, len(RETARGET_JOINTS)))
    frames[5:, 0] = 1.5  # one joint jumps: more than a frame period can do
    frames[:, 4] = 0.2 * (1 - np.cos(np.arange(30) / FPS))  # another moves slowly, from rest
    left, rest = RETARGET_JOINTS[:4], RETARGET_JOINTS[4:]
    grouped = smooth_frames(frames, FPS, LIMITS, groups=(left, rest))
    together = smooth_frames(frames, FPS, LIMITS)
    alone = smooth_frames(frames[:, 4:], FPS, JointLimits.for_joints(rest))
    np.testing.assert_allclose(grouped.q[: len(alone.q), 4:], alone.q)  # as if the jump were not there
    slow_grouped = np.abs(_on_frames(grouped, 30)[:, 4] - frames[:, 4]).max()
    slow_together = np.abs(_on_frames(together, 30)[:, 4] - frames[:, 4]).max()
    assert slow_grouped < 0.01 < slow_together  # together, the jump holds the slow joint back
    assert check_trajectory(grouped) == []
    np.testing.assert_allclose(grouped.q[-1], frames[-1], atol=1e-9)  # every group ends at rest on its last frame


def test_groups_must_hold_every_joint_once_and_a_check_one_group():
    frames = np.zeros((3, len(RETARGET_JOINTS)))
    with pytest.raises(ConfigError, match="each of"):
        smooth_frames(frames, FPS, LIMITS, groups=(RETARGET_JOINTS[:4], RETARGET_JOINTS[3:]))
    with pytest.raises(ConfigError, match="one group"):
        smooth_frames(
            frames, FPS, LIMITS, configuration_check=lambda q: True, groups=(RETARGET_JOINTS[:4], RETARGET_JOINTS[4:])
        )
