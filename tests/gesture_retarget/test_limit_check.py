"""The limit checker: known violations found with their size and time, clean trajectories pass."""

from __future__ import annotations

import numpy as np
import pytest

from ari_twin.base.errors import ConfigError, MotionFileError
from ari_twin.controllers.joint_trajectory import JointTrajectory, load_trajectory, save_trajectory
from ari_twin.controllers.play_motion import parse_motions
from ari_twin.gesture_retarget.limit_check import (
    check_trajectory,
    load_any_trajectories,
    motion_trajectory,
    quintic_hermite,
    violations_json,
    violations_table,
)
from tests.conftest import FIXTURES


def _trajectory(q: np.ndarray, rate_hz: float = 100.0, joints=("head_1_joint",)) -> JointTrajectory:
    return JointTrajectory(tuple(joints), np.arange(len(q)) / rate_hz, q.reshape(len(q), -1))


def test_position_violation_is_found_with_excess_and_time():
    q = np.zeros(200)
    q[150] = 1.5  # head_1 upper limit 1.309
    found = [v for v in check_trajectory(_trajectory(q)) if v.quantity == "position"]
    assert len(found) == 1
    assert found[0].joint == "head_1_joint" and found[0].count == 1
    assert found[0].largest_excess == pytest.approx(1.5 - 1.3089969389957472)
    assert found[0].at_time_s == pytest.approx(1.5)


def test_velocity_acceleration_and_jerk_of_a_known_sine():
    t = np.arange(0, 2, 0.001)
    amplitude, omega = 0.5, 2 * np.pi * 1.5  # peak speed 4.7 rad/s > 3; accel 44 > 6; jerk 419 > 60
    trajectory = JointTrajectory(("head_1_joint",), t, (amplitude * np.sin(omega * t))[:, None])
    by_quantity = {v.quantity: v for v in check_trajectory(trajectory)}
    assert set(by_quantity) == {"velocity", "acceleration", "jerk"}
    assert by_quantity["velocity"].largest_excess == pytest.approx(amplitude * omega - 3.0, rel=1e-3)
    assert by_quantity["acceleration"].largest_excess == pytest.approx(amplitude * omega**2 - 6.0, rel=1e-2)


def test_slow_motion_is_clean_and_reported_as_such():
    q = 0.2 * np.sin(np.linspace(0, np.pi, 400))
    results = {"slow": check_trajectory(_trajectory(q))}
    assert results["slow"] == []
    assert "within all limits" in violations_table(results)
    assert violations_json(results)["ok"] is True


def test_quintic_hermite_meets_its_end_conditions():
    s = np.linspace(0, 1, 10001)
    p = quintic_hermite(np.array([0.0]), np.array([1.0]), np.array([2.0]), np.array([-1.0]), 2.0, s)[:, 0]
    dt = 2.0 / (len(s) - 1)
    v = np.gradient(p, dt)
    a = np.gradient(v, dt)
    assert (p[0], p[-1]) == pytest.approx((0.0, 2.0))
    assert (v[0], v[-1]) == pytest.approx((1.0, -1.0), abs=1e-3)
    assert (a[1], a[-2]) == pytest.approx((0.0, 0.0), abs=1e-2)


def test_motion_is_sampled_through_its_points():
    motion = parse_motions((FIXTURES / "motions.yaml").read_text())["tilt_and_reach"]
    trajectory = motion_trajectory(motion)
    for t, q in zip(motion.times_s, motion.positions_rad):
        k = int(np.argmin(np.abs(trajectory.t - t)))
        np.testing.assert_allclose(trajectory.q[k], q, atol=1e-9)


def test_npz_round_trip_and_yaml_loading(tmp_path):
    trajectory = _trajectory(np.linspace(0, 0.2, 50), joints=("head_1_joint",))
    path = save_trajectory(tmp_path / "t.npz", trajectory)
    loaded = load_trajectory(path)
    assert loaded.joint_names == ("head_1_joint",)
    np.testing.assert_allclose(loaded.q, trajectory.q)
    assert set(load_any_trajectories(FIXTURES / "motions.yaml")) == {"tilt_and_reach", "close_hands"}


def test_bad_trajectory_files(tmp_path):
    with pytest.raises(MotionFileError, match=r"valid: \.npz, \.yaml"):
        load_any_trajectories(tmp_path / "x.csv")
    bad = tmp_path / "bad.npz"
    np.savez(bad, t=np.arange(3.0), q=np.zeros((3, 1)))
    with pytest.raises(MotionFileError, match=r"missing array\(s\) \['joint_names'\]"):
        load_trajectory(bad)
    with pytest.raises(MotionFileError, match="increasing"):
        JointTrajectory(("head_1_joint",), np.array([0.0, 0.0]), np.zeros((2, 1)))
    with pytest.raises(MotionFileError, match="not finite at sample 1, joint 'head_1_joint'"):
        JointTrajectory(("head_1_joint",), np.array([0.0, 1.0]), np.array([[0.0], [np.nan]]))
    with pytest.raises(ConfigError, match="arm_left_9_joint"):
        check_trajectory(JointTrajectory(("arm_left_9_joint",), np.array([0.0]), np.zeros((1, 1))))
