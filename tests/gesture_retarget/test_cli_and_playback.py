"""`ari-twin retarget` and `ari-twin check-limits`, and retargeted gestures played on the twin."""

from __future__ import annotations

import json

import imageio.v3 as iio
import numpy as np
import pytest

from ari_twin.base.errors import ConfigError
from ari_twin.cli.main import main
from ari_twin.controllers.ari import AriController
from ari_twin.controllers.joint_trajectory import JointTrajectory, load_trajectory, save_trajectory
from ari_twin.gesture_retarget.ari_skeleton import RETARGET_JOINTS
from ari_twin.gesture_retarget.limit_check import check_trajectory
from ari_twin.gesture_retarget.pose_format import PoseSequence, save_poses
from ari_twin.gesture_retarget.retarget import retarget
from ari_twin.models.ari_v1 import HAND_JOINTS
from tests.conftest import FIXTURES
from tests.gesture_retarget.conftest import smooth_random_joint_frames


def _poses(ik, frames=45):
    joint_frames = smooth_random_joint_frames(ik, np.random.default_rng(4), frames)
    return PoseSequence(np.array([ik.skeleton.bone_directions(q) for q in joint_frames]))


def test_retargeted_gesture_plays_on_the_twin_with_small_tracking_error(ik, sim):
    result = retarget(_poses(ik, 90), sim.model, ik=ik)
    ari = AriController(sim)
    follower = ari.follow(result.trajectory)
    columns = follower.columns
    errors = []
    while not follower.done:
        ari.step()
        errors.append(sim.index.arm_head.positions(sim.data)[columns] - follower.reference())
    assert np.sqrt(np.mean(np.square(errors))) < 0.03
    final = result.trajectory.q[-1]
    for _ in range(50):  # the trajectory controllers hold the last sample afterwards
        ari.step()
    np.testing.assert_allclose(sim.index.arm_head.positions(sim.data)[columns], final, atol=0.01)


def test_a_trajectory_begun_where_the_robot_is_starts_there_and_joins_the_gesture(ik, sim):
    poses = _poses(ik, 30)
    plain = retarget(poses, sim.model, ik=ik).trajectory
    now = plain.q[len(plain.q) // 2]  # a configuration ARI can be in, away from the gesture's first frame
    result = retarget(poses, sim.model, ik=ik, begin_at=now)
    begun = result.trajectory
    np.testing.assert_array_equal(begun.q[0], now)
    assert np.abs(plain.q[0] - now).max() > 0.05
    last_frame = np.concatenate([result.frames[-1], result.hands[-1]])
    np.testing.assert_allclose(begun.q[-1], last_frame, atol=1e-3)  # it comes to rest on the last frame
    assert begun.duration_s >= 30 / 15 - 1e-9  # one more frame: 30 frame periods at least
    assert check_trajectory(begun) == []
    with pytest.raises(ConfigError, match="begin_at must be 12 finite joint positions"):
        retarget(poses, sim.model, ik=ik, begin_at=now[:10])


def test_retarget_command_writes_trajectory_and_video(ik, tmp_path, capsys):
    poses = save_poses(tmp_path / "poses.npz", _poses(ik, 20))
    out, video = tmp_path / "gesture.npz", tmp_path / "gesture.mp4"
    assert main(["retarget", str(poses), "--out", str(out), "--video", str(video)]) == 0
    trajectory = load_trajectory(out)
    assert trajectory.joint_names == RETARGET_JOINTS + HAND_JOINTS
    frames = list(iio.imiter(video))
    assert len(frames) == int(trajectory.duration_s * 30) + 1
    assert frames[0].shape == (480, 960, 3)
    assert "tracked the trajectory with RMS error" in capsys.readouterr().out


def test_check_limits_exit_codes_and_json(tmp_path, capsys):
    clean = save_trajectory(
        tmp_path / "clean.npz",
        JointTrajectory(("head_1_joint",), np.linspace(0, 2, 200), np.linspace(0, 0.3, 200)[:, None]),
    )
    assert main(["check-limits", str(clean)]) == 0
    fast = save_trajectory(
        tmp_path / "fast.npz", JointTrajectory(("head_1_joint",), np.array([0.0, 0.1]), np.array([[0.0], [1.0]]))
    )
    capsys.readouterr()
    assert main(["check-limits", str(fast), "--json"]) == 1
    report = json.loads(capsys.readouterr().out)
    assert report["ok"] is False
    assert report["trajectories"]["fast"][0]["quantity"] == "velocity"
    assert main(["check-limits", str(FIXTURES / "motions.yaml")]) == 0


def test_bad_pose_file_fails_cleanly(tmp_path, capsys):
    bad = tmp_path / "bad.npy"
    np.save(bad, np.zeros((3, 9, 3)))
    out = tmp_path / "out.npz"
    assert main(["retarget", str(bad), "--out", str(out)]) == 2
    assert "frame 0, bone spine->thorax: zero-length" in capsys.readouterr().err
    assert not out.exists()
