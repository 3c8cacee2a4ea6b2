"""The gesture pose format (after Yoon et al. 2020): 10 joints, 9 bones, one unit direction per bone.

Joints: 0 spine, 1 thorax, 2 nose, 3 head top, 4 L shoulder, 5 L elbow, 6 L wrist, 7 R shoulder,
8 R elbow, 9 R wrist. A frame is 9 unit vectors (child minus parent), 27 numbers, in the person's
axes: x the person's right, y down, z forward (the way the person faces). 15 frames per second.
Optionally a hand channel: how open each hand is, (T, 2) for (left, right), 0 closed to 1 open.
"""

from __future__ import annotations

import json
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ari_twin.base.atomic import atomic_output
from ari_twin.base.errors import AriTwinError

JOINT_NAMES = (
    "spine",
    "thorax",
    "nose",
    "head_top",
    "left_shoulder",
    "left_elbow",
    "left_wrist",
    "right_shoulder",
    "right_elbow",
    "right_wrist",
)
# (parent, child, length [m]) of each bone, in the format's order.
BONES = (
    (0, 1, 0.26),
    (1, 2, 0.18),
    (2, 3, 0.14),
    (1, 4, 0.22),
    (4, 5, 0.36),
    (5, 6, 0.33),
    (1, 7, 0.22),
    (7, 8, 0.36),
    (8, 9, 0.33),
)
BONE_NAMES = tuple(f"{JOINT_NAMES[p]}->{JOINT_NAMES[c]}" for p, c, _ in BONES)
POSE_FPS = 15.0
UNIT_TOLERANCE = 1e-3  # |d| may differ from 1 by this much
MAX_FPS = 240.0


class PoseFormatError(AriTwinError, ValueError):
    """A pose sequence is malformed (names the frame and the bone)."""


@dataclass(frozen=True)
class PoseSequence:
    """Bone directions (T, 9, 3), unit vectors in the person's axes, at `fps` frames per second, and
    optionally how open the hands are, (T, 2) in [0, 1] for (left, right)."""

    directions: np.ndarray
    fps: float = POSE_FPS
    hand_open: np.ndarray | None = None

    def __post_init__(self) -> None:
        validate_directions(self.directions)
        if not np.isfinite(self.fps) or not 0 < self.fps <= MAX_FPS:
            raise PoseFormatError(f"frame rate {self.fps} fps is invalid; expected 0 < fps <= {MAX_FPS:g}")
        if self.hand_open is not None:
            hands = np.asarray(self.hand_open)
            if hands.shape != (len(self.directions), 2):
                raise PoseFormatError(f"hand_open must have shape ({len(self.directions)}, 2), got {hands.shape}")
            bad = np.argwhere(~(np.isfinite(hands) & (hands >= 0) & (hands <= 1)))
            if bad.size:
                raise PoseFormatError(f"frame {bad[0][0]}: hand_open {hands[tuple(bad[0])]} is not in [0, 1]")

    @property
    def duration_s(self) -> float:
        """Time of the last frame [s]."""
        return (len(self.directions) - 1) / self.fps


def validate_directions(directions: np.ndarray) -> None:
    """Raise PoseFormatError unless directions is (T >= 1, 9, 3), finite, each vector of unit length."""
    array = np.asarray(directions)
    if array.ndim != 3 or array.shape[1:] != (9, 3):
        raise PoseFormatError(f"pose directions must have shape (T, 9, 3) or (T, 27); got {array.shape}")
    if len(array) == 0:
        raise PoseFormatError("the pose sequence is empty")
    bad = np.argwhere(~np.isfinite(array).all(axis=2))
    if bad.size:
        frame, bone = bad[0]
        raise PoseFormatError(f"frame {frame}, bone {BONE_NAMES[bone]}: non-finite direction {array[frame, bone]}")
    norms = np.linalg.norm(array, axis=2)
    bad = np.argwhere(np.abs(norms - 1) > UNIT_TOLERANCE)
    if bad.size:
        frame, bone = bad[0]
        what = "zero-length" if norms[frame, bone] < 1e-9 else f"length {norms[frame, bone]:.4f}, not unit"
        raise PoseFormatError(f"frame {frame}, bone {BONE_NAMES[bone]}: {what} direction")


def as_directions(array: np.ndarray) -> np.ndarray:
    """Accept (T, 9, 3) or (T, 27) and return a float (T, 9, 3) copy."""
    array = np.asarray(array, dtype=float)
    if array.ndim == 2 and array.shape[1] == 27:
        array = array.reshape(-1, 9, 3)
    validate_directions(array)
    return array.copy()


def directions_to_positions(directions: np.ndarray, root: np.ndarray | None = None) -> np.ndarray:
    """Joint positions (T, 10, 3) [m] from directions (T, 9, 3), with the format's bone lengths."""
    directions = np.asarray(directions, float)
    positions = np.zeros((len(directions), len(JOINT_NAMES), 3))
    if root is not None:
        positions[:, 0] = root
    for b, (parent, child, length) in enumerate(BONES):
        positions[:, child] = positions[:, parent] + length * directions[:, b]
    return positions


def positions_to_directions(positions: np.ndarray) -> np.ndarray:
    """Unit bone directions (T, 9, 3) from joint positions (T, 10, 3); zero-length bones raise."""
    positions = np.asarray(positions, float)
    vectors = np.stack([positions[:, c] - positions[:, p] for p, c, _ in BONES], axis=1)
    norms = np.linalg.norm(vectors, axis=2, keepdims=True)
    bad = np.argwhere(norms[..., 0] < 1e-9)
    if bad.size:
        frame, bone = bad[0]
        raise PoseFormatError(f"frame {frame}, bone {BONE_NAMES[bone]}: zero-length bone")
    return vectors / norms


def load_poses(path: Path | str, fps: float | None = None) -> PoseSequence:
    """Read a pose sequence: `.npy` (array), `.npz` (`poses` or `directions`, optional `fps`, `hand_open`), or
    `.json`.

    JSON is either a list of frames or {"fps": F, "frames": [...], "hand_open": [[l, r], ...]}; frames are
    (9, 3) or 27 numbers.
    `fps` overrides the file's frame rate (default 15).
    """
    path = Path(path)
    try:
        if path.suffix == ".npy":
            array, file_fps, hands = np.load(path, allow_pickle=False), None, None
        elif path.suffix == ".npz":
            with np.load(path, allow_pickle=False) as archive:
                key = next((k for k in ("poses", "directions") if k in archive), None)
                if key is None:
                    raise PoseFormatError(f"{path}: no 'poses' or 'directions' array; found {list(archive)}")
                array = archive[key]
                file_fps = float(archive["fps"]) if "fps" in archive else None
                hands = np.asarray(archive["hand_open"], float) if "hand_open" in archive else None
        elif path.suffix == ".json":
            document = json.loads(path.read_text())
            frames = document.get("frames") if isinstance(document, dict) else document
            file_fps = document.get("fps") if isinstance(document, dict) else None
            array = np.array(frames, dtype=float)
            hand_list = document.get("hand_open") if isinstance(document, dict) else None
            hands = None if hand_list is None else np.array(hand_list, dtype=float)
        else:
            raise PoseFormatError(f"{path}: unknown pose file type '{path.suffix}'; valid: .npy, .npz, .json")
    except (OSError, ValueError, TypeError, EOFError, zipfile.BadZipFile, json.JSONDecodeError) as err:
        if isinstance(err, PoseFormatError):
            raise
        raise PoseFormatError(f"{path}: cannot read poses ({err})") from err
    try:
        rate = fps if fps is not None else (file_fps if file_fps is not None else POSE_FPS)
        return PoseSequence(as_directions(array), float(rate), hands)
    except PoseFormatError as err:
        raise PoseFormatError(f"{path}: {err}") from err


def save_poses(path: Path | str, poses: PoseSequence) -> Path:
    """Write a pose sequence as `.npz` (`poses` (T, 9, 3), `fps`, `hand_open` if any) or `.npy`, atomically."""
    path = Path(path)
    with atomic_output(path) as tmp:
        if path.suffix == ".npz":
            with tmp.open("wb") as f:
                if poses.hand_open is None:
                    np.savez(f, poses=poses.directions, fps=poses.fps)
                else:
                    np.savez(f, poses=poses.directions, fps=poses.fps, hand_open=poses.hand_open)
        elif path.suffix == ".npy":
            with tmp.open("wb") as f:
                np.save(f, poses.directions)
        else:
            raise PoseFormatError(f"{path}: poses are written as .npz or .npy")
    return path
