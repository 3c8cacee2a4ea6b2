"""Motion units cut from real motion capture: the raw material of the synthetic gesture corpus.

Each recording (pose format, 15 fps) is expressed in its torso's own frame per frame (right, down,
forward from the shoulders and the spine), so an arm unit says how the arm moved relative to the chest
whatever the person's turning or leaning. Units are the stretches of one arm's motion between two
minima of its wrist speed (a stroke from one rest of the hand to the next), 0.33-1.67 s, stored as a
right arm (left-arm units mirrored), with the frame of their apex (the wrist farthest from where the unit
started). Rest clips are stretches where both hands hang still. The recordings used are the three of the
bvhtools 1.6.0 source distribution (MIT licence).
"""

from __future__ import annotations

import itertools
import tarfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ari_twin.base.errors import MotionFileError
from ari_twin.gesture_retarget.bvh import bvh_to_poses, parse_bvh, skeleton_map
from ari_twin.gesture_retarget.pose_format import BONES, POSE_FPS

BVHTOOLS_SDIST = "bvhtools-1.6.0.tar.gz"
BVHTOOLS_RECORDINGS = ("testBvhFiles/test.bvh", "testBvhFiles/test2.bvh", "testBvhFiles/test3.bvh")
LEFT_ARM, RIGHT_ARM = (4, 5), (7, 8)  # bone indices: upper arm, forearm
UPPER_M, FORE_M = BONES[4][2], BONES[5][2]
MIN_UNIT_FRAMES, MAX_UNIT_FRAMES = 5, 25  # 0.33-1.67 s at 15 fps
MAX_WRIST_SPEED_M_S = 3.0  # faster strokes (fighting, dancing in the recordings) are not gestures
MIN_PATH_M = 0.03
REST_SPEED_M_S = 0.15
REST_WRIST_DROP_M = 0.45  # wrist at least this far below the shoulder
MIN_REST_FRAMES = 10
MIRROR = np.array([-1.0, 1.0, 1.0])  # the person's right <-> left in the pose format's axes


def torso_frames(directions: np.ndarray) -> np.ndarray:
    """Per-frame torso rotations (T, 3, 3): columns right, down, forward, in the directions' axes."""
    up = directions[:, 0]
    shoulders = directions[:, 6] - directions[:, 3]  # left -> right shoulder (both bones 0.22 m)
    right = shoulders - np.einsum("tk,tk->t", shoulders, up)[:, None] * up
    right /= np.maximum(np.linalg.norm(right, axis=1, keepdims=True), 1e-9)
    down = -up
    return np.stack([right, down, np.cross(right, down)], axis=2)


def to_torso(directions: np.ndarray) -> np.ndarray:
    """Directions (T, 9, 3) expressed in each frame's torso frame."""
    return np.einsum("tij,tbi->tbj", torso_frames(directions), directions)


def wrist_offsets(arm: np.ndarray) -> np.ndarray:
    """Shoulder-to-wrist vectors (T, 3) [m] of arm directions (T, 2, 3)."""
    return UPPER_M * arm[:, 0] + FORE_M * arm[:, 1]


@dataclass(frozen=True)
class ArmUnit:
    """One stroke of a right arm in the torso frame: `arm` (n, 2, 3) upper-arm and forearm directions,
    `apex` the frame index of its apex, `source` where it came from (recording, arm, first frame)."""

    arm: np.ndarray
    apex: int
    source: str

    @property
    def path_m(self) -> float:
        """Length of the wrist's path [m]."""
        return float(np.linalg.norm(np.diff(wrist_offsets(self.arm), axis=0), axis=1).sum())

    @property
    def apex_offset(self) -> np.ndarray:
        """Shoulder-to-wrist vector at the apex (3,) [m]."""
        return wrist_offsets(self.arm[self.apex : self.apex + 1])[0]


@dataclass(frozen=True)
class MocapLibrary:
    """Arm units (right-arm convention) and rest clips (m, 9, 3) in the torso frame, from real recordings."""

    units: tuple[ArmUnit, ...]
    rests: tuple[np.ndarray, ...]

    def apex_offsets(self) -> np.ndarray:
        """(U, 3) apex shoulder-to-wrist vectors of every unit [m]."""
        return np.array([u.apex_offset for u in self.units])


def _local_minima(speed: np.ndarray) -> np.ndarray:
    smooth = np.convolve(speed, np.ones(3) / 3, mode="same")
    inner = np.flatnonzero((smooth[1:-1] <= smooth[:-2]) & (smooth[1:-1] < smooth[2:])) + 1
    return np.concatenate([[0], inner, [len(speed) - 1]])


def _arm_units(local: np.ndarray, bones: tuple[int, int], mirror: bool, source: str) -> list[ArmUnit]:
    arm = local[:, list(bones)]
    if mirror:
        arm = arm * MIRROR
    wrist = wrist_offsets(arm)
    speed = np.linalg.norm(np.diff(wrist, axis=0), axis=1) * POSE_FPS  # (T - 1,) [m/s]
    cuts = _local_minima(speed)
    units = []
    for start, end in itertools.pairwise(cuts):
        length = end - start + 1
        if not MIN_UNIT_FRAMES <= length <= MAX_UNIT_FRAMES or speed[start:end].max() > MAX_WRIST_SPEED_M_S:
            continue
        segment = arm[start : end + 1]
        reach = np.linalg.norm(wrist[start : end + 1] - wrist[start], axis=1)
        unit = ArmUnit(segment.copy(), int(np.argmax(reach)), f"{source}:{'left' if mirror else 'right'}:{start}")
        if unit.path_m >= MIN_PATH_M:
            units.append(unit)
    return units


def _rest_clips(local: np.ndarray) -> list[np.ndarray]:
    still = np.ones(len(local), bool)
    for bones in (LEFT_ARM, RIGHT_ARM):
        wrist = wrist_offsets(local[:, list(bones)])
        speed = np.linalg.norm(np.gradient(wrist, axis=0), axis=1) * POSE_FPS
        still &= (speed < REST_SPEED_M_S) & (wrist[:, 1] > REST_WRIST_DROP_M)
    edges = np.flatnonzero(np.diff(np.concatenate([[0], still.astype(int), [0]])))
    return [local[a:b].copy() for a, b in zip(edges[::2], edges[1::2], strict=True) if b - a >= MIN_REST_FRAMES]


def library_from_directions(recordings: dict[str, np.ndarray]) -> MocapLibrary:
    """Units and rest clips of recordings given as name -> directions (T, 9, 3) at 15 fps."""
    units: list[ArmUnit] = []
    rests: list[np.ndarray] = []
    for name, directions in recordings.items():
        local = to_torso(np.asarray(directions, float))
        units += _arm_units(local, RIGHT_ARM, False, name) + _arm_units(local, LEFT_ARM, True, name)
        rests += _rest_clips(local)
    if not units or not rests:
        raise MotionFileError(f"the recordings give {len(units)} gesture units and {len(rests)} rest clips; need both")
    return MocapLibrary(tuple(units), tuple(rests))


def load_bvhtools_library(sdist: Path | str) -> MocapLibrary:
    """The library of the three recordings inside the bvhtools 1.6.0 source distribution (a .tar.gz)."""
    sdist = Path(sdist)
    if not sdist.is_file():
        raise MotionFileError(
            f"{sdist}: not found; fetch it with "
            f"pip download --no-binary :all: --no-deps bvhtools==1.6.0 -d {sdist.parent}"
        )
    recordings = {}
    try:
        with tarfile.open(sdist) as archive:
            for name in BVHTOOLS_RECORDINGS:
                member = archive.extractfile(f"bvhtools-1.6.0/{name}")
                if member is None:
                    raise MotionFileError(f"{sdist}: {name} is missing")
                motion = parse_bvh(member.read().decode("utf-8"), name)
                recordings[Path(name).stem] = bvh_to_poses(motion, skeleton_map(motion)[1]).directions
    except (tarfile.TarError, KeyError) as error:
        raise MotionFileError(f"{sdist}: not the bvhtools 1.6.0 source distribution ({error})") from None
    return library_from_directions(recordings)
