"""Motion capture in BVH (Biovision Hierarchy): a small reader, forward kinematics, and the skeleton maps
that turn a recording into the gesture pose format.

The format: `HIERARCHY` (ROOT / JOINT / End Site blocks, each with an OFFSET and, for joints, CHANNELS
among X/Y/Zposition and X/Y/Zrotation in degrees), then `MOTION` (`Frames: N`, `Frame Time: s`, and N
rows of every channel in hierarchy order). A joint's transform in its parent is
translation(OFFSET + position channels) . rotation(rotation channels, composed in the order listed).
Every failure is a MotionFileError naming the file and the line.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ari_twin.base.errors import MotionFileError
from ari_twin.gesture_retarget.pose_format import JOINT_NAMES, POSE_FPS, PoseSequence, positions_to_directions

MAX_FRAMES = 1_000_000  # about 2.3 h at 120 fps
MAX_JOINTS = 1024
MAX_FILE_BYTES = 1 << 30
END = "/end"  # "Head/end" names the End Site below joint Head
CHANNEL_NAMES = ("Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation")


@dataclass(frozen=True)
class BvhJoint:
    """One joint of the hierarchy: its parent's index (-1 for a root), OFFSET (3,), CHANNELS, End Site OFFSET."""

    name: str
    parent: int
    offset: np.ndarray
    channels: tuple[str, ...]
    end_site: np.ndarray | None = None


@dataclass(frozen=True)
class BvhMotion:
    """A recording: the joints in hierarchy order, the frame time [s] and the channel values (T, C)."""

    source: str
    joints: tuple[BvhJoint, ...]
    frame_time_s: float
    values: np.ndarray

    @property
    def fps(self) -> float:
        """Frames per second."""
        return 1.0 / self.frame_time_s

    @property
    def duration_s(self) -> float:
        """Time of the last frame [s]."""
        return (len(self.values) - 1) * self.frame_time_s

    def point_names(self) -> list[str]:
        """Names of the points `positions()` returns: every joint, then `NAME/end` for every End Site."""
        return [j.name for j in self.joints] + [j.name + END for j in self.joints if j.end_site is not None]

    def positions(self) -> np.ndarray:
        """World positions (T, P, 3) of the joints and End Sites, in the file's units and axes."""
        frames = len(self.values)
        rotations = np.empty((len(self.joints), frames, 3, 3))
        origins = np.empty((len(self.joints), frames, 3))
        ends = []
        column = 0
        for k, joint in enumerate(self.joints):
            values = self.values[:, column : column + len(joint.channels)]
            column += len(joint.channels)
            translation = np.broadcast_to(joint.offset, (frames, 3)).copy()
            rotation = np.broadcast_to(np.eye(3), (frames, 3, 3)).copy()
            for channel, value in zip(joint.channels, values.T):
                axis = "XYZ".index(channel[0])
                if channel.endswith("position"):
                    translation[:, axis] += value
                else:
                    rotation = rotation @ _axis_rotation(axis, np.radians(value))
            if joint.parent < 0:
                rotations[k], origins[k] = rotation, translation
            else:
                parent_rotation = rotations[joint.parent]
                origins[k] = origins[joint.parent] + np.einsum("tij,tj->ti", parent_rotation, translation)
                rotations[k] = parent_rotation @ rotation
            if joint.end_site is not None:
                ends.append(origins[k] + rotations[k] @ joint.end_site)  # (T, 3)
        return np.concatenate([origins.transpose(1, 0, 2), *(end[:, None] for end in ends)], axis=1)


def _axis_rotation(axis: int, angle_rad: np.ndarray) -> np.ndarray:
    """Rotations (T, 3, 3) about the x, y or z axis by angles (T,)."""
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    r = np.zeros((len(angle_rad), 3, 3))
    i, j = [a for a in range(3) if a != axis]
    r[:, axis, axis] = 1.0
    r[:, i, i], r[:, i, j], r[:, j, i], r[:, j, j] = c, -s, s, c
    return r


class _Lines:
    """Tokenised lines of a BVH file with their line numbers, for error messages."""

    def __init__(self, source: str, text: str) -> None:
        self.source = source
        self.lines = text.splitlines()
        self.next = 0

    def error(self, message: str, line: int | None = None) -> MotionFileError:
        return MotionFileError(f"{self.source}: line {self.next if line is None else line}: {message}")

    def take(self) -> list[str]:
        """The next non-empty line's tokens."""
        while self.next < len(self.lines):
            self.next += 1
            tokens = self.lines[self.next - 1].split()
            if tokens:
                return tokens
        raise MotionFileError(f"{self.source}: the file ends inside the HIERARCHY or MOTION header")

    def numbers(self, tokens: list[str], count: int, what: str) -> np.ndarray:
        try:
            values = np.array([float(t) for t in tokens], float)
        except ValueError:
            raise self.error(f"{what} must be numbers, got {' '.join(tokens)!r}") from None
        if len(values) != count or not np.isfinite(values).all():
            raise self.error(f"{what} needs {count} finite numbers, got {' '.join(tokens)!r}")
        return values


def _parse_joint(lines: _Lines, name: str, parent: int, joints: list[BvhJoint]) -> None:
    """Read one joint's block (after its ROOT/JOINT line) and its children into `joints`."""
    if lines.take() != ["{"]:
        raise lines.error(f"joint '{name}' must open with '{{'")
    tokens = lines.take()
    if tokens[0] != "OFFSET":
        raise lines.error(f"joint '{name}' needs an OFFSET first")
    offset = lines.numbers(tokens[1:], 3, f"joint '{name}' OFFSET")
    tokens = lines.take()
    if tokens[0] != "CHANNELS" or len(tokens) < 2 or not tokens[1].isdigit():
        raise lines.error(f"joint '{name}' needs 'CHANNELS n ...' after its OFFSET")
    channels = tuple(tokens[2:])
    if len(channels) != int(tokens[1]) or not channels or any(c not in CHANNEL_NAMES for c in channels):
        raise lines.error(f"joint '{name}': CHANNELS {tokens[1]} must list that many of {', '.join(CHANNEL_NAMES)}")
    if len(joints) >= MAX_JOINTS:
        raise lines.error(f"more than {MAX_JOINTS} joints")
    index = len(joints)
    joints.append(BvhJoint(name, parent, offset, channels))
    while True:
        tokens = lines.take()
        if tokens == ["}"]:
            return
        if tokens[0] == "JOINT" and len(tokens) == 2:
            _parse_joint(lines, tokens[1], index, joints)
        elif tokens[:2] == ["End", "Site"]:
            if lines.take() != ["{"]:
                raise lines.error(f"End Site of '{name}' must open with '{{'")
            tokens = lines.take()
            if tokens[0] != "OFFSET":
                raise lines.error(f"End Site of '{name}' needs an OFFSET")
            end = lines.numbers(tokens[1:], 3, f"End Site of '{name}' OFFSET")
            if lines.take() != ["}"]:
                raise lines.error(f"End Site of '{name}' must close with '}}'")
            joints[index] = BvhJoint(name, parent, offset, channels, end)
        else:
            raise lines.error(f"expected JOINT, End Site or '}}' in joint '{name}', got {' '.join(tokens)!r}")


def parse_bvh(text: str, source: str = "<string>") -> BvhMotion:
    """Parse BVH text (see the module docstring)."""
    lines = _Lines(source, text)
    if lines.take() != ["HIERARCHY"]:
        raise lines.error("a BVH file starts with HIERARCHY")
    joints: list[BvhJoint] = []
    tokens = lines.take()
    while tokens[0] == "ROOT" and len(tokens) == 2:
        _parse_joint(lines, tokens[1], -1, joints)
        tokens = lines.take()
    if not joints:
        raise lines.error("the HIERARCHY has no ROOT joint")
    names = [j.name for j in joints]
    if len(set(names)) != len(names):
        twice = sorted({n for n in names if names.count(n) > 1})
        raise MotionFileError(f"{source}: joint name(s) {twice} appear twice in the HIERARCHY")
    if tokens != ["MOTION"]:
        raise lines.error(f"expected MOTION after the HIERARCHY, got {' '.join(tokens)!r}")
    tokens = lines.take()
    if tokens[0] != "Frames:" or len(tokens) != 2 or not tokens[1].isdigit():
        raise lines.error("expected 'Frames: N'")
    frames = int(tokens[1])
    if not 1 <= frames <= MAX_FRAMES:
        raise lines.error(f"Frames: {frames} is outside 1..{MAX_FRAMES}")
    tokens = lines.take()
    if tokens[:2] != ["Frame", "Time:"] or len(tokens) != 3:
        raise lines.error("expected 'Frame Time: seconds'")
    frame_time = float(lines.numbers(tokens[2:], 1, "Frame Time")[0])
    if not 1e-4 <= frame_time <= 10.0:
        raise lines.error(f"Frame Time {frame_time} s is outside 0.0001..10 s")
    header_end = lines.next
    rows = [line for line in lines.lines[header_end:] if line.strip()]
    if len(rows) != frames:
        raise MotionFileError(f"{source}: 'Frames: {frames}' but {len(rows)} frame lines follow (line {header_end})")
    width = sum(len(j.channels) for j in joints)
    values = np.empty((frames, width))
    for k, row in enumerate(rows):
        tokens = row.split()
        line = header_end + k + 1
        if len(tokens) != width:
            raise lines.error(f"frame {k} has {len(tokens)} values for {width} channels", line)
        try:
            values[k] = np.array(tokens, float)
        except ValueError:
            raise lines.error(f"frame {k} must be numbers", line) from None
    bad = np.argwhere(~np.isfinite(values))
    if bad.size:
        raise lines.error(f"frame {bad[0][0]} has a non-finite value", header_end + int(bad[0][0]) + 1)
    return BvhMotion(source, tuple(joints), frame_time, values)


def read_bvh(path: Path | str) -> BvhMotion:
    """Read a BVH file; errors name the file and the line."""
    path = Path(path)
    try:
        if path.stat().st_size > MAX_FILE_BYTES:
            raise MotionFileError(f"{path}: larger than {MAX_FILE_BYTES >> 20} MB")
        text = path.read_text(encoding="utf-8", errors="strict")
    except UnicodeDecodeError as err:
        raise MotionFileError(f"{path}: not a text file ({err.reason} at byte {err.start})") from err
    except OSError as err:
        raise MotionFileError(f"cannot read {path}: {err.strerror or err}") from err
    return parse_bvh(text, str(path))


# --- skeleton maps: the 10 pose joints (pose_format.JOINT_NAMES) as points of a BVH skeleton ----------
# Each entry lists candidates, the first present wins; "NAME/end" is NAME's End Site. Names compare without
# case and without a namespace prefix ("mixamorig:LeftArm" is "LeftArm").
SKELETON_SCHEMES: dict[str, dict[str, tuple[str, ...]]] = {
    "cmu-mixamo-genea": {
        "spine": ("Hips",),
        "thorax": ("Neck", "Neck1", "Spine3", "Spine2"),
        "nose": ("Head",),
        "head_top": ("HeadTop_End", "Head/end", "Head_end"),
        "left_shoulder": ("LeftArm",),
        "left_elbow": ("LeftForeArm",),
        "left_wrist": ("LeftHand", "LeftForeArm/end"),
        "right_shoulder": ("RightArm",),
        "right_elbow": ("RightForeArm",),
        "right_wrist": ("RightHand", "RightForeArm/end"),
    },
    "biovision": {
        "spine": ("Hips",),
        "thorax": ("Neck", "Chest2", "Chest"),
        "nose": ("Head",),
        "head_top": ("Head/end",),
        "left_shoulder": ("LeftShoulder",),
        "left_elbow": ("LeftElbow",),
        "left_wrist": ("LeftWrist", "LeftElbow/end"),
        "right_shoulder": ("RightShoulder",),
        "right_elbow": ("RightElbow",),
        "right_wrist": ("RightWrist", "RightElbow/end"),
    },
    "blender": {
        "spine": ("pelvis", "hips", "spine"),
        "thorax": ("neck", "spine.003", "spine.002", "chest"),
        "nose": ("face/end", "face", "head"),  # the face bone's End Site sits in front of the head
        "head_top": ("head/end",),
        "left_shoulder": ("upper_arm.L",),
        "left_elbow": ("forearm.L",),
        "left_wrist": ("hand.L", "forearm.L/end"),
        "right_shoulder": ("upper_arm.R",),
        "right_elbow": ("forearm.R",),
        "right_wrist": ("hand.R", "forearm.R/end"),
    },
}
# A scheme is recognised by its shoulder joints: Mixamo's "LeftShoulder" is the collar bone, Biovision's the shoulder.
HEAD_TOP_EXTENDED = -1  # a mapping's head_top when the skeleton has no head-top point
_SCHEME_SIGNATURE = {"cmu-mixamo-genea": "LeftForeArm", "biovision": "LeftCollar", "blender": "upper_arm.L"}


def _key(name: str) -> str:
    return name.rsplit(":", 1)[-1].lower()


def skeleton_map(motion: BvhMotion, explicit: dict[str, str] | None = None) -> tuple[str, dict[str, int]]:
    """The scheme's name and {pose joint: point index in motion.positions()}: from `explicit` (pose joint ->
    BVH point name) if given, else the first scheme of SKELETON_SCHEMES the skeleton's names match."""
    points = {_key(n): k for k, n in enumerate(motion.point_names())}
    for joint in motion.joints:  # an End Site on its joint says nothing about the bone's direction
        if joint.end_site is not None and not np.any(joint.end_site):
            del points[_key(joint.name + END)]
    if explicit is not None:
        missing = [j for j in JOINT_NAMES if j not in explicit]
        if missing:
            raise MotionFileError(f"skeleton map: no entry for pose joint(s) {missing}")
        absent = {j: explicit[j] for j in JOINT_NAMES if _key(explicit[j]) not in points}
        if absent:
            raise MotionFileError(
                f"{motion.source}: skeleton map names {absent}, not in the skeleton: {motion.point_names()}"
            )
        return "explicit", {j: points[_key(explicit[j])] for j in JOINT_NAMES}
    for scheme, signature in _SCHEME_SIGNATURE.items():
        if _key(signature) not in points:
            continue
        candidates = SKELETON_SCHEMES[scheme]
        found = {j: next((points[_key(c)] for c in candidates[j] if _key(c) in points), None) for j in JOINT_NAMES}
        if found["head_top"] is None:
            found["head_top"] = HEAD_TOP_EXTENDED
        missing = [j for j, index in found.items() if index is None]
        if missing:
            raise MotionFileError(
                f"{motion.source}: looks like a {scheme} skeleton but has no point for {missing}; "
                "give --skeleton-map FILE.json"
            )
        return scheme, {j: int(i) for j, i in found.items() if i is not None}
    raise MotionFileError(
        f"{motion.source}: the joint names match none of the known skeletons ({', '.join(SKELETON_SCHEMES)}); "
        f"give --skeleton-map FILE.json mapping {list(JOINT_NAMES)} to these: {motion.point_names()}"
    )


def load_skeleton_map(path: Path | str) -> dict[str, str]:
    """Read a JSON object {pose joint: BVH joint or 'NAME/end'}; errors name the file and the entry."""
    path = Path(path)
    try:
        document = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as err:
        raise MotionFileError(f"cannot read skeleton map {path}: {err}") from err
    if not isinstance(document, dict) or not all(isinstance(v, str) for v in document.values()):
        raise MotionFileError(f"{path}: a skeleton map is a JSON object of pose joint -> BVH joint name")
    unknown = sorted(set(document) - set(JOINT_NAMES))
    if unknown:
        raise MotionFileError(f"{path}: unknown pose joint(s) {unknown}; valid: {list(JOINT_NAMES)}")
    return {str(k): str(v) for k, v in document.items()}


def person_axes(points: np.ndarray, spine: int, thorax: int, left: int, right: int) -> np.ndarray:
    """The rotation (3, 3) whose columns are the person's right, down and forward in the file's axes, from the
    mean torso over the recording's first second (up: spine -> thorax; right: left -> right shoulder)."""
    first = points[: max(1, min(len(points), 30))]
    up = (first[:, thorax] - first[:, spine]).mean(axis=0)
    up /= np.linalg.norm(up)
    shoulders = (first[:, right] - first[:, left]).mean(axis=0)
    right_axis = shoulders - (shoulders @ up) * up
    right_axis /= np.linalg.norm(right_axis)
    return np.column_stack([right_axis, -up, np.cross(right_axis, -up)])


def resample(values: np.ndarray, fps_in: float, fps_out: float) -> np.ndarray:
    """values (T, ...) at fps_in, linearly interpolated at fps_out from the first frame to the last."""
    duration = (len(values) - 1) / fps_in
    times = np.arange(int(np.floor(duration * fps_out + 1e-9)) + 1) / fps_out
    position = times * fps_in
    k = np.minimum(position.astype(int), len(values) - 2) if len(values) > 1 else np.zeros(len(times), int)
    a = (position - k).reshape(-1, *([1] * (values.ndim - 1))) if len(values) > 1 else 0.0
    if len(values) == 1:
        return values[:1].copy()
    return (1 - a) * values[k] + a * values[k + 1]


FINGERS = ("thumb", "index", "middle", "ring", "pinky")


def finger_chains(motion: BvhMotion, side: str) -> list[tuple[int, int]]:
    """(base, tip) point indices of each finger of the `side` ("left" or "right") hand: the finger's first
    joint (e.g. Mixamo's LeftHandIndex1) and the last point below it."""
    names = motion.point_names()
    keys = [_key(n) for n in names]
    children = {k: [c for c, j in enumerate(motion.joints) if j.parent == k] for k in range(len(motion.joints))}
    chains = []
    for finger in FINGERS:
        base = next(
            (k for k, n in enumerate(keys[: len(motion.joints)]) if side in n and finger in n and n.endswith("1")), None
        )
        if base is None:
            continue
        tip = base
        while children[tip]:
            tip = children[tip][0]
        end = names.index(names[tip] + END) if names[tip] + END in names else tip
        if end != base:
            chains.append((base, end))
    return chains


def hand_open_from_fingers(motion: BvhMotion, points: np.ndarray, wrists: tuple[int, int]) -> np.ndarray | None:
    """How open each hand is (T, 2) in [0, 1] from the finger joints: per finger, the cosine between the
    hand's direction (forearm -> wrist -> finger base) and the finger's (base -> tip), clipped at 0, averaged;
    None unless both hands have fingers."""
    openness = []
    for side, wrist in zip(("left", "right"), wrists):
        chains = finger_chains(motion, side)
        if not chains:
            return None
        cosines = []
        for base, tip in chains:
            hand = points[:, base] - points[:, wrist]
            finger = points[:, tip] - points[:, base]
            norms = np.linalg.norm(hand, axis=1) * np.linalg.norm(finger, axis=1)
            cosines.append(np.einsum("tk,tk->t", hand, finger) / np.maximum(norms, 1e-12))
        openness.append(np.clip(np.mean(cosines, axis=0), 0.0, 1.0))
    return np.stack(openness, axis=1)


def bvh_to_poses(motion: BvhMotion, mapping: dict[str, int], fps: float = POSE_FPS) -> PoseSequence:
    """The recording as a pose sequence at `fps`, in the person's axes (x right, y down, z forward), with the
    hand channel when both hands have finger joints."""
    names = list(JOINT_NAMES)
    every_point = motion.positions()
    points = every_point[:, [max(mapping[j], 0) for j in JOINT_NAMES]]  # (T, 10, 3)
    if mapping["head_top"] == HEAD_TOP_EXTENDED:  # the head top continues the thorax -> nose line
        nose, thorax = points[:, names.index("nose")], points[:, names.index("thorax")]
        points[:, names.index("head_top")] = 2 * nose - thorax
    axes = person_axes(points, 0, 1, names.index("left_shoulder"), names.index("right_shoulder"))
    poses = resample(points @ axes, motion.fps, fps)
    wrists = (mapping["left_wrist"], mapping["right_wrist"])
    hands = hand_open_from_fingers(motion, every_point, wrists)
    return PoseSequence(
        positions_to_directions(poses), fps, None if hands is None else resample(hands, motion.fps, fps)
    )
