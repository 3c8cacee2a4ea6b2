"""BVH motion capture: the reader, forward kinematics, skeleton maps, resampling, errors, and real recordings
(excerpts of bvhtools' test files) retargeted within ARI's limits."""

from __future__ import annotations

import json

import numpy as np
import pytest

from ari_twin.base.errors import MotionFileError
from ari_twin.cli.main import main
from ari_twin.controllers.joint_trajectory import load_trajectory
from ari_twin.gesture_retarget.bvh import (
    HEAD_TOP_EXTENDED,
    bvh_to_poses,
    parse_bvh,
    read_bvh,
    resample,
    skeleton_map,
)
from ari_twin.gesture_retarget.limit_check import check_trajectory
from ari_twin.gesture_retarget.pose_format import JOINT_NAMES
from tests.conftest import FIXTURES

EXCERPTS = FIXTURES / "bvh"

CHAIN = """HIERARCHY
ROOT root
{
  OFFSET 1 2 3
  CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation
  JOINT child
  {
    OFFSET 0 1 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 2 0
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.5
0 0 0 0 0 0 0 0 0
10 0 0 90 0 0 0 90 0
"""


def test_forward_kinematics_of_a_known_chain():
    motion = parse_bvh(CHAIN)
    assert motion.point_names() == ["root", "child", "child/end"]
    assert motion.fps == 2.0 and motion.duration_s == 0.5
    points = motion.positions()
    np.testing.assert_allclose(points[0], [[1, 2, 3], [1, 3, 3], [1, 5, 3]], atol=1e-12)
    # frame 1: root moved 10 along x and turned 90 deg about z (y -> -x); the child then turns 90 deg about x
    # (its y -> z), so the end site lies 2 along the world z from the child
    np.testing.assert_allclose(points[1], [[11, 2, 3], [10, 2, 3], [10, 2, 5]], atol=1e-12)


@pytest.mark.parametrize(
    ("name", "scheme", "frames", "fps"),
    [
        ("test_excerpt.bvh", "cmu-mixamo-genea", 120, 30.0),
        ("test2_excerpt.bvh", "cmu-mixamo-genea", 120, 30.0),
        ("test3_excerpt.bvh", "blender", 96, 24.0),
    ],
)
def test_real_recordings_map_to_the_pose_format(name, scheme, frames, fps):
    motion = read_bvh(EXCERPTS / name)
    assert len(motion.values) == frames and motion.fps == pytest.approx(fps, rel=1e-4)
    found, mapping = skeleton_map(motion)
    assert found == scheme and set(mapping) == set(JOINT_NAMES)
    poses = bvh_to_poses(motion, mapping)
    assert poses.fps == 15.0 and len(poses.directions) == int(np.floor(motion.duration_s * 15 + 1e-9)) + 1
    np.testing.assert_allclose(np.linalg.norm(poses.directions, axis=2), 1.0, atol=1e-9)
    spine_up = poses.directions[:, 0]  # person axes: y down, so the spine points along -y
    assert np.median(spine_up[:, 1]) < -0.7  # upright, give or take a bow


def test_biovision_naming_and_an_explicit_map():
    names = ["Hips", "Chest", "Neck", "Head", "LeftCollar", "LeftShoulder", "LeftElbow", "LeftWrist"]
    names += ["RightCollar", "RightShoulder", "RightElbow", "RightWrist"]
    parents = [-1, 0, 1, 2, 1, 4, 5, 6, 1, 8, 9, 10]
    offsets = [(0, 0, 0), (0, 20, 0), (0, 20, 0), (0, 10, 0), (5, 15, 0), (10, 0, 0), (30, 0, 0), (25, 0, 0)]
    offsets += [(-5, 15, 0), (-10, 0, 0), (-30, 0, 0), (-25, 0, 0)]
    text = _bvh_text(names, parents, offsets, head_end=(0, 15, 0))
    motion = parse_bvh(text)
    scheme, mapping = skeleton_map(motion)
    assert scheme == "biovision"
    assert motion.point_names()[mapping["left_shoulder"]] == "LeftShoulder"  # Biovision's shoulder is the joint
    assert motion.point_names()[mapping["head_top"]] == "Head/end"
    explicit = dict(zip(JOINT_NAMES, ["Hips", "Neck", "Head", "Head/end", *names[5:8], *names[9:12]]))
    assert skeleton_map(motion, explicit)[1] == mapping
    with pytest.raises(MotionFileError, match="not in the skeleton"):
        skeleton_map(motion, {**explicit, "left_wrist": "LeftHand"})


def test_a_head_end_site_on_its_joint_gives_an_extended_head_top():
    motion = read_bvh(EXCERPTS / "test_excerpt.bvh")  # its Head End Site has OFFSET 0 0 0
    _, mapping = skeleton_map(motion)
    assert mapping["head_top"] == HEAD_TOP_EXTENDED
    poses = bvh_to_poses(motion, mapping)
    np.testing.assert_allclose(poses.directions[:, 2], poses.directions[:, 1], atol=1e-9)


def test_resampling_is_linear_and_keeps_the_ends():
    values = np.arange(31, dtype=float)[:, None]  # 1 s at 30 fps
    out = resample(values, 30.0, 15.0)
    np.testing.assert_allclose(out[:, 0], np.arange(0, 31, 2))
    np.testing.assert_allclose(resample(values, 30.0, 7.0)[:, 0], np.arange(8) * 30 / 7)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda t: t.replace("Frames: 2", "Frames: 3"), "'Frames: 3' but 2 frame lines"),
        (lambda t: t.replace("0 90 0\n", "0 90\n"), "frame 1 has 8 values for 9 channels"),
        (lambda t: t.replace("10 0 0 90", "10 0 nan 90"), "frame 1 has a non-finite value"),
        (lambda t: t.replace("0 90 0\n", "0 ninety 0\n"), "frame 1 must be numbers"),
        (lambda t: t.replace("Frame Time: 0.5", "Frame Time: 0"), "Frame Time 0.0 s is outside"),
        (lambda t: t.replace("Frames: 2", "Frames: 99999999"), "outside 1..1000000"),
        (lambda t: t.replace("CHANNELS 3 Zrotation", "CHANNELS 4 Zrotation"), "must list that many"),
        (lambda t: t.replace("JOINT child", "JOINT root"), "appear twice"),
        (lambda t: t.split("MOTION")[0], "the file ends inside"),
        (lambda t: t.replace("HIERARCHY", "HIERARCHIE"), "starts with HIERARCHY"),
    ],
)
def test_malformed_files_name_the_problem(change, message):
    with pytest.raises(MotionFileError, match=message):
        parse_bvh(change(CHAIN), "x.bvh")


def test_unknown_skeletons_and_non_text_files_are_clear_errors(tmp_path):
    with pytest.raises(MotionFileError, match="--skeleton-map"):
        skeleton_map(parse_bvh(CHAIN))
    binary = tmp_path / "b.bvh"
    binary.write_bytes(b"HIERARCHY\n\xff\xfe")
    with pytest.raises(MotionFileError, match="not a text file"):
        read_bvh(binary)


def test_retarget_command_reads_bvh_and_stays_within_the_limits(tmp_path, capsys):
    out, errors = tmp_path / "g.npz", tmp_path / "g.csv"
    assert main(["retarget", str(EXCERPTS / "test3_excerpt.bvh"), "--out", str(out), "--errors", str(errors)]) == 0
    assert "blender skeleton" in capsys.readouterr().out
    assert check_trajectory(load_trajectory(out)) == []
    table = np.loadtxt(errors, delimiter=",", skiprows=1)
    assert table.shape == (60, 8) and np.all(table[:, 2:] >= 0)


def test_retarget_command_with_a_skeleton_map_file(tmp_path):
    names = dict(zip(JOINT_NAMES, ["pelvis", "neck", "face", "face/end"]))
    names.update(
        {
            f"{s}_{j}": f"{b}.{s[0].upper()}"
            for s in ("left", "right")
            for j, b in (("shoulder", "upper_arm"), ("elbow", "forearm"))
        }
    )
    names.update({"left_wrist": "forearm.L/end", "right_wrist": "forearm.R/end"})
    mapping = tmp_path / "map.json"
    mapping.write_text(json.dumps(names))
    out = tmp_path / "g.npz"
    assert (
        main(["retarget", str(EXCERPTS / "test3_excerpt.bvh"), "--out", str(out), "--skeleton-map", str(mapping)]) == 0
    )


def _bvh_text(names, parents, offsets, head_end):
    """A one-frame BVH of a skeleton (joints in depth-first order) with 3 rotation channels per joint."""
    children = {k: [c for c, p in enumerate(parents) if p == k] for k in range(len(names))}
    lines = ["HIERARCHY"]

    def block(k, depth):
        pad = "  " * depth
        lines.append(f"{pad}{'ROOT' if parents[k] < 0 else 'JOINT'} {names[k]}")
        lines.append(f"{pad}{{")
        lines.append(f"{pad}  OFFSET {' '.join(map(str, offsets[k]))}")
        lines.append(f"{pad}  CHANNELS 3 Zrotation Xrotation Yrotation")
        for c in children[k]:
            block(c, depth + 1)
        if names[k] == "Head":
            lines.extend(
                [f"{pad}  End Site", f"{pad}  {{", f"{pad}    OFFSET {' '.join(map(str, head_end))}", f"{pad}  }}"]
            )
        lines.append(f"{pad}}}")

    block(0, 0)
    lines += ["MOTION", "Frames: 1", "Frame Time: 0.0333333", " ".join(["0"] * 3 * len(names))]
    return "\n".join(lines) + "\n"
