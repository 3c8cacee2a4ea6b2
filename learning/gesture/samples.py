"""Talks and D6.5's samples: a speaker's continuous motion with its words, cut into 34-pose windows.

A talk is one speaker's upper-body motion in the pose format (bone directions (T, 9, 3) at 15 fps) and
the words spoken, timed from its first frame. A sample (D6.5 § 5.2, after Yoon et al. 2020) is 4 seed
poses followed by 30 poses (2 s) and the text spoken during those 2 s. A split is stored as one `.npz`:
`directions` (F, 9, 3) float32 of all its talks end to end, `offsets` (n + 1,), `speakers` (n,), and
`talks_json`, the talks' names and words as a JSON string.
"""

from __future__ import annotations

import json
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ari_twin.base.atomic import atomic_output
from ari_twin.base.errors import MotionFileError
from ari_twin.gesture_retarget.pose_format import POSE_FPS, validate_directions
from ari_twin.learning.gesture.words import Word, check_words, text_of, words_between

SEED_POSES = 4
GENERATED_POSES = 30
SAMPLE_POSES = SEED_POSES + GENERATED_POSES  # 34
TEXT_SECONDS = GENERATED_POSES / POSE_FPS  # 2 s of speech a sample
SPLITS = ("train", "val", "test")


@dataclass(frozen=True)
class Talk:
    """One speaker's motion: `directions` (T, 9, 3) at 15 fps, `words` timed from frame 0 [s]."""

    name: str
    speaker: int
    directions: np.ndarray
    words: tuple[Word, ...]

    @property
    def duration_s(self) -> float:
        """Length of the motion [s]."""
        return len(self.directions) / POSE_FPS


@dataclass(frozen=True)
class Samples:
    """The samples of a list of talks: window starts into the concatenated motion, their texts and speakers.

    `poses(indices)` gives (N, 34, 27) float32 pose windows; sample k is frames
    `starts[k] .. starts[k] + 34` of `directions` and its text is the words in its last 30 frames.
    """

    directions: np.ndarray  # (F, 27) float32
    starts: np.ndarray  # (N,) int64
    texts: tuple[str, ...]
    speakers: np.ndarray  # (N,) int64
    talk_of: np.ndarray  # (N,) int64, index of the talk

    def __len__(self) -> int:
        return len(self.starts)

    def poses(self, indices: np.ndarray | None = None) -> np.ndarray:
        """Pose windows (N, 34, 27) float32 of the samples `indices` (all by default)."""
        starts = self.starts if indices is None else self.starts[np.asarray(indices)]
        return self.directions[starts[:, None] + np.arange(SAMPLE_POSES)[None]]


def cut_samples(talks: list[Talk], stride: int = 10, min_words: int = 2) -> Samples:
    """Every 34-pose window of every talk, `stride` frames apart, whose 2 s of text has >= `min_words` words
    (Yoon et al. keep windows of two words or more)."""
    if stride < 1:
        raise ValueError(f"stride must be >= 1 frame, got {stride}")
    starts, texts, speakers, talk_of = [], [], [], []
    offset = 0
    for k, talk in enumerate(talks):
        for start in range(0, len(talk.directions) - SAMPLE_POSES + 1, stride):
            begin_s = (start + SEED_POSES) / POSE_FPS
            words = words_between(talk.words, begin_s, begin_s + TEXT_SECONDS)
            if len(words) >= min_words:
                starts.append(offset + start)
                texts.append(text_of(words))
                speakers.append(talk.speaker)
                talk_of.append(k)
        offset += len(talk.directions)
    directions = (
        np.concatenate([t.directions.reshape(-1, 27) for t in talks]).astype(np.float32)
        if talks
        else np.zeros((0, 27), np.float32)
    )
    return Samples(
        directions, np.array(starts, np.int64), tuple(texts), np.array(speakers, np.int64), np.array(talk_of, np.int64)
    )


def save_talks(path: Path | str, talks: list[Talk]) -> Path:
    """Write talks as one `.npz` split file, atomically."""
    path = Path(path)
    offsets = np.cumsum([0] + [len(t.directions) for t in talks])
    meta = [{"name": t.name, "words": [[w.text, w.start_s, w.end_s] for w in t.words]} for t in talks]
    directions = (
        np.concatenate([t.directions for t in talks]).astype(np.float32) if talks else np.zeros((0, 9, 3), np.float32)
    )
    with atomic_output(path) as tmp, tmp.open("wb") as f:
        np.savez(
            f,
            directions=directions,
            offsets=offsets.astype(np.int64),
            speakers=np.array([t.speaker for t in talks], np.int64),
            talks_json=np.array(json.dumps(meta)),
        )
    return path


def load_talks(path: Path | str) -> list[Talk]:
    """The talks of a split file written by `save_talks`; a MotionFileError names what is wrong."""
    path = Path(path)
    if not path.is_file():
        raise MotionFileError(f"{path}: no such split file")
    try:
        with np.load(path, allow_pickle=False) as archive:
            directions = archive["directions"]
            offsets = archive["offsets"]
            speakers = archive["speakers"]
            meta = json.loads(str(archive["talks_json"]))
    except (OSError, KeyError, ValueError, zipfile.BadZipFile, json.JSONDecodeError) as error:
        raise MotionFileError(f"{path}: not a talks file ({error})") from None
    if len(offsets) != len(meta) + 1 or len(speakers) != len(meta) or offsets[-1] != len(directions):
        raise MotionFileError(f"{path}: offsets, speakers and talks disagree")
    talks = []
    for k, item in enumerate(meta):
        motion = directions[offsets[k] : offsets[k + 1]]
        validate_directions(motion)
        words = check_words([Word(str(t), float(s), float(e)) for t, s, e in item["words"]], f"{path}, talk {k}")
        talks.append(Talk(item["name"], int(speakers[k]), motion, words))
    return talks
