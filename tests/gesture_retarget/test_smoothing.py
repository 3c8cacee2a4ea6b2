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
