"""The pose format: conversions, validation, files."""

from __future__ import annotations

import json

import numpy as np
import pytest

from ari_twin.gesture_retarget.pose_format import (
    BONES,
    PoseFormatError,
    PoseSequence,
    as_directions,
    directions_to_positions,
    load_poses,
    positions_to_directions,
    save_poses,
)


def _random_directions(rng, frames=5):
    d = rng.normal(size=(frames, 9, 3))
    return d / np.linalg.norm(d, axis=2, keepdims=True)


def test_positions_round_trip_and_bone_lengths():
    directions = _random_directions(np.random.default_rng(0))
    positions = directions_to_positions(directions, root=np.array([1.0, 2.0, 3.0]))
    np.testing.assert_allclose(positions[:, 0], [[1.0, 2.0, 3.0]] * 5)
    for parent, child, length in BONES:
        np.testing.assert_allclose(np.linalg.norm(positions[:, child] - positions[:, parent], axis=1), length)
    np.testing.assert_allclose(positions_to_directions(positions), directions, atol=1e-12)


def test_known_upright_pose():
    directions = np.zeros((1, 9, 3))
    directions[0, :, 1] = -1.0  # every bone straight up (y is down)
    positions = directions_to_positions(directions)
    assert positions[0, 3, 1] == pytest.approx(-(0.26 + 0.18 + 0.14))  # head top 0.58 m above the spine


def test_flat_27_layout_is_accepted():
    directions = _random_directions(np.random.default_rng(1))
    np.testing.assert_array_equal(as_directions(directions.reshape(5, 27)), directions)


@pytest.mark.parametrize(
    ("mutate", "message"),
    [
        (lambda d: d[:, :8], r"shape \(T, 9, 3\)"),
        (lambda d: d[:0], "empty"),
        (lambda d: _set(d, (2, 4), np.nan), "frame 2, bone left_shoulder->left_elbow: non-finite"),
        (lambda d: _set(d, (3, 8), 0.0), "frame 3, bone right_elbow->right_wrist: zero-length"),
        (lambda d: _set(d, (1, 0), 2.0), "frame 1, bone spine->thorax: length"),
    ],
)
def test_bad_poses_name_the_frame_and_bone(mutate, message):
    with pytest.raises(PoseFormatError, match=message):
        as_directions(mutate(_random_directions(np.random.default_rng(2))))


def _set(d, where, value):
    d = d.copy()
    d[where] = value
    return d


def test_zero_length_bone_from_positions():
    positions = np.zeros((1, 10, 3))
    with pytest.raises(PoseFormatError, match="frame 0, bone spine->thorax: zero-length"):
        positions_to_directions(positions)


@pytest.mark.parametrize("fps", [0.0, -15.0, np.nan, 1000.0])
def test_wrong_frame_rate_is_rejected(fps):
    with pytest.raises(PoseFormatError, match="frame rate"):
        PoseSequence(_random_directions(np.random.default_rng(3)), fps)


@pytest.mark.parametrize("suffix", [".npz", ".npy"])
def test_files_round_trip(tmp_path, suffix):
    poses = PoseSequence(_random_directions(np.random.default_rng(4)), 15.0)
    path = save_poses(tmp_path / f"p{suffix}", poses)
    loaded = load_poses(path)
    np.testing.assert_allclose(loaded.directions, poses.directions)
    assert loaded.fps == 15.0
    assert loaded.duration_s == pytest.approx(4 / 15)


def test_json_with_frame_rate(tmp_path):
    directions = _random_directions(np.random.default_rng(5))
    path = tmp_path / "p.json"
    path.write_text(json.dumps({"fps": 30, "frames": directions.reshape(5, 27).tolist()}))
    loaded = load_poses(path)
    assert loaded.fps == 30
    np.testing.assert_allclose(loaded.directions, directions)


def test_unreadable_and_unknown_files(tmp_path):
    with pytest.raises(PoseFormatError, match="unknown pose file type"):
        load_poses(tmp_path / "p.csv")
    with pytest.raises(PoseFormatError, match="cannot read"):
        load_poses(tmp_path / "missing.npy")
    bad = tmp_path / "bad.npz"
    np.savez(bad, other=np.zeros(3))
    with pytest.raises(PoseFormatError, match="no 'poses' or 'directions'"):
        load_poses(bad)
