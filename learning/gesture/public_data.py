"""Readers for the public co-speech gesture data sets, giving talks in the pose format.

- Yoon et al.'s TED gesture dataset (the 3-D version of "Speech Gesture Generation from the Trimodal
  Context", ACM TOG 2020): an LMDB folder whose values are videos `{"vid": str, "clips": [clip, ...]}`,
  each clip with `skeletons_3d` (n, 10, 3) in the pose format's joint order, `words` ([word, start, end]
  in seconds of the video), `start_time` and `end_time` [s]. The values were written with
  `pyarrow.serialize`, which pyarrow removed in 2.0: this reader takes values pickled (convert once with
  an old pyarrow: `pickle.dumps(pyarrow.deserialize(value))`) and says so when it meets the old format.
  Speakers are numbered by video id in sorted order.
- GENEA / BEAT style: a BVH recording and its word timings (TextGrid, JSON or TSV; see `words`).
The skeleton is turned to the person's axes from its torso, as the BVH reader does.
"""

from __future__ import annotations

import pickle
from pathlib import Path

import numpy as np

from ari_twin.base.errors import MotionFileError
from ari_twin.gesture_retarget.bvh import bvh_to_poses, person_axes, read_bvh, resample, skeleton_map
from ari_twin.gesture_retarget.pose_format import POSE_FPS, PoseFormatError, positions_to_directions
from ari_twin.learning.gesture.samples import Talk
from ari_twin.learning.gesture.words import Word, check_words, read_words

TED_JOINTS = 10  # spine, neck, nose, head, left shoulder, elbow, wrist, right shoulder, elbow, wrist
MIN_CLIP_FRAMES = 2


def talk_from_bvh(
    bvh_path: Path | str, words_path: Path | str, speaker: int = 0, explicit_map: dict[str, str] | None = None
) -> Talk:
    """A BVH recording and its word timings as one talk at 15 fps (words kept that start within it)."""
    motion = read_bvh(bvh_path)
    _, mapping = skeleton_map(motion, explicit_map)
    poses = bvh_to_poses(motion, mapping, POSE_FPS)
    words = read_words(words_path)
    duration = len(poses.directions) / POSE_FPS
    return Talk(
        Path(bvh_path).stem,
        speaker,
        poses.directions.astype(np.float32),
        tuple(w for w in words if w.start_s < duration),
    )


def talk_from_ted_clip(clip: dict, name: str, speaker: int) -> Talk:
    """One TED clip (see the module docstring) as a talk: skeleton resampled to 15 fps, in the person's axes."""
    try:
        skeleton = np.asarray(clip["skeletons_3d"], float)
        start_s, end_s = float(clip["start_time"]), float(clip["end_time"])
        raw_words = list(clip["words"])
    except (KeyError, TypeError, ValueError) as error:
        raise MotionFileError(f"{name}: a TED clip needs skeletons_3d, words, start_time, end_time ({error})") from None
    if skeleton.ndim == 2 and skeleton.shape[1] == TED_JOINTS * 3:
        skeleton = skeleton.reshape(len(skeleton), TED_JOINTS, 3)
    if skeleton.ndim != 3 or skeleton.shape[1:] != (TED_JOINTS, 3) or len(skeleton) < MIN_CLIP_FRAMES:
        raise MotionFileError(f"{name}: skeletons_3d must be (n >= 2, 10, 3); got {skeleton.shape}")
    if not end_s > start_s:
        raise MotionFileError(f"{name}: end_time {end_s} is not after start_time {start_s}")
    if not np.isfinite(skeleton).all():
        raise MotionFileError(f"{name}: skeletons_3d holds non-finite values")
    rate = (len(skeleton) - 1) / (end_s - start_s)
    positions = resample(skeleton, rate, POSE_FPS)
    try:
        directions = positions_to_directions(positions)
    except PoseFormatError as error:
        raise MotionFileError(f"{name}: {error}") from None
    directions = directions @ person_axes(positions, spine=0, thorax=1, left=4, right=7)
    try:
        words = [Word(str(w[0]), float(w[1]) - start_s, float(w[2]) - start_s) for w in raw_words]
    except (IndexError, TypeError, ValueError):
        raise MotionFileError(f"{name}: words must be [word, start, end] triples") from None
    return Talk(name, speaker, directions.astype(np.float32), check_words(words, name))


def _deserialise(value: bytes, where: str) -> dict:
    try:
        video = pickle.loads(value)
    except Exception:
        raise MotionFileError(
            f"{where}: the value is not pickled; values written by pyarrow.serialize (removed in pyarrow 2.0) "
            "must be converted once with an old pyarrow: pickle.dumps(pyarrow.deserialize(value))"
        ) from None
    if not isinstance(video, dict) or "clips" not in video or "vid" not in video:
        raise MotionFileError(f"{where}: expected a video {{'vid', 'clips'}}, got {type(video).__name__}")
    return video


def read_ted_lmdb(folder: Path | str, max_videos: int | None = None) -> list[Talk]:
    """Every clip of a TED gesture LMDB folder (e.g. `lmdb_train`) as a talk; speakers by sorted video id."""
    folder = Path(folder)
    if not (folder / "data.mdb").is_file():
        raise MotionFileError(f"{folder}: not an LMDB folder (no data.mdb)")
    try:
        import lmdb
    except ImportError:
        raise MotionFileError("reading the TED dataset needs the lmdb package: pip install lmdb") from None
    videos = []
    with lmdb.open(str(folder), readonly=True, lock=False) as env, env.begin() as txn:
        for key, value in txn.cursor():
            videos.append(_deserialise(value, f"{folder}, key {key.decode('ascii', 'replace')}"))
            if max_videos is not None and len(videos) >= max_videos:
                break
    speaker_of = {vid: k for k, vid in enumerate(sorted({str(v["vid"]) for v in videos}))}
    talks = []
    for video in videos:
        for c, clip in enumerate(video["clips"]):
            name = f"{video['vid']}/clip{c}"
            talks.append(talk_from_ted_clip(clip, name, speaker_of[str(video["vid"])]))
    return talks
