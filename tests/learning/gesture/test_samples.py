"""Talks, D6.5's 34-pose samples, split files, and the public-data readers (TED LMDB, BVH + words)."""

from __future__ import annotations

import json
import pickle

import numpy as np
import pytest

from ari_twin.base.errors import MotionFileError
from ari_twin.gesture_retarget.pose_format import directions_to_positions
from ari_twin.learning.gesture.public_data import read_ted_lmdb, talk_from_bvh, talk_from_ted_clip
from ari_twin.learning.gesture.samples import SAMPLE_POSES, Talk, cut_samples, load_talks, save_talks
from ari_twin.learning.gesture.words import Word
from tests.conftest import FIXTURES


def upright_motion(frames: int, seed: int = 0) -> np.ndarray:
    """(frames, 9, 3) directions: an upright torso and arms swinging smoothly (unit vectors)."""
    rng = np.random.default_rng(seed)
    rest = np.array(
        [
            [0, -1, 0],
            [0, -0.9, 0.44],
            [0, -1, 0.1],
            [-1, 0, 0],
            [0, 1, 0],
            [0, 1, 0.2],
            [1, 0, 0],
            [0, 1, 0],
            [0, 1, 0.2],
        ],
        float,
    )
    t = np.arange(frames)[:, None] / 15.0
    motion = np.repeat(rest[None], frames, axis=0)
    for bone in (4, 5, 7, 8):
        motion[:, bone, 2] += 0.6 * np.sin(2 * np.pi * rng.uniform(0.3, 1.0) * t[:, 0] + rng.uniform(0, 6))
        motion[:, bone, 0] += 0.3 * np.cos(2 * np.pi * rng.uniform(0.3, 1.0) * t[:, 0])
    return motion / np.linalg.norm(motion, axis=2, keepdims=True)


def test_samples_are_34_poses_with_the_words_of_their_last_2_seconds():
    words = (Word("a", 0.0, 0.2), Word("good", 0.3, 0.6), Word("day", 0.6, 1.0), Word("now", 2.5, 2.7))
    talk = Talk("t", 3, upright_motion(60).astype(np.float32), words)
    samples = cut_samples([talk, talk], stride=10)
    # windows start at frames 0, 10, 20 of each talk; window 10 speaks from 0.93 s: "day now"
    assert samples.starts.tolist() == [0, 10, 60, 70]  # the window at frame 20 (1.6-3.6 s) has one word
    assert samples.texts[0] == "good day" and samples.texts[1] == "day now"
    assert samples.speakers.tolist() == [3] * 4 and samples.talk_of.tolist() == [0, 0, 1, 1]
    poses = samples.poses()
    assert poses.shape == (4, SAMPLE_POSES, 27) and poses.dtype == np.float32
    np.testing.assert_array_equal(poses[1], talk.directions[10:44].reshape(34, 27))
    with pytest.raises(ValueError, match="stride"):
        cut_samples([talk], stride=0)


def test_split_files_round_trip_and_refuse_damage(tmp_path):
    talks = [Talk(f"t{k}", k, upright_motion(40 + k, k).astype(np.float32), (Word("hi", 0.1, 0.4),)) for k in range(3)]
    path = save_talks(tmp_path / "train.npz", talks)
    back = load_talks(path)
    assert [t.name for t in back] == ["t0", "t1", "t2"] and [t.speaker for t in back] == [0, 1, 2]
    for a, b in zip(talks, back, strict=True):
        np.testing.assert_array_equal(a.directions, b.directions)
        assert a.words == b.words
    np.savez(
        tmp_path / "bad.npz",
        directions=np.zeros((3, 9, 3)),
        offsets=np.array([0, 2]),
        speakers=np.array([0]),
        talks_json=np.array("[]"),
    )
    with pytest.raises(MotionFileError, match="disagree"):
        load_talks(tmp_path / "bad.npz")
    (tmp_path / "junk.npz").write_text("x")
    with pytest.raises(MotionFileError, match="not a talks file"):
        load_talks(tmp_path / "junk.npz")
    with pytest.raises(MotionFileError, match="no such split file"):
        load_talks(tmp_path / "none.npz")


def _ted_clip(directions: np.ndarray) -> dict:
    return {
        "skeletons_3d": directions_to_positions(directions).astype(np.float32),  # 30 fps over 2 s
        "words": [["hello", 10.5, 11.0], ["there", 11.0, 11.4]],
        "start_time": 10.0,
        "end_time": 12.0,
        "start_frame_no": 300,
        "end_frame_no": 360,
    }


def test_a_ted_clip_is_resampled_to_15_fps_with_words_from_its_start():
    motion = upright_motion(61)
    talk = talk_from_ted_clip(_ted_clip(motion), "vid/clip0", 2)
    assert talk.directions.shape == (31, 9, 3)
    np.testing.assert_allclose(talk.directions, motion[::2], atol=1e-5)
    assert talk.words == (Word("hello", 0.5, 1.0), Word("there", 1.0, pytest.approx(1.4)))


def test_ted_lmdb_reader_numbers_speakers_by_video(tmp_path):
    lmdb = pytest.importorskip("lmdb")
    folder = tmp_path / "lmdb_train"
    with lmdb.open(str(folder), map_size=1 << 24) as env, env.begin(write=True) as txn:
        for k, vid in enumerate(["zeta", "alpha"]):
            video = {"vid": vid, "clips": [_ted_clip(upright_motion(61, k)), _ted_clip(upright_motion(61, k + 5))]}
            txn.put(f"{k:010}".encode("ascii"), pickle.dumps(video))
        txn.put(b"9999999999", b"ARROW1\x00not a pickle")
    with pytest.raises(MotionFileError, match=r"pyarrow\.serialize"):
        read_ted_lmdb(folder)
    talks = read_ted_lmdb(folder, max_videos=2)
    assert [t.name for t in talks] == ["zeta/clip0", "zeta/clip1", "alpha/clip0", "alpha/clip1"]
    assert [t.speaker for t in talks] == [1, 1, 0, 0]
    with pytest.raises(MotionFileError, match="not an LMDB folder"):
        read_ted_lmdb(tmp_path)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"skeletons_3d": np.zeros((5, 8, 3))}, r"must be \(n >= 2, 10, 3\)"),
        ({"end_time": 9.0}, "is not after start_time"),
        ({"words": [["a", 11.0]]}, "triples"),
        ({"skeletons_3d": np.zeros((5, 10, 3))}, "zero-length bone"),
    ],
)
def test_bad_ted_clips_name_the_problem(change, message):
    clip = {**_ted_clip(upright_motion(61)), **change}
    with pytest.raises(MotionFileError, match=message):
        talk_from_ted_clip(clip, "vid/clip0", 0)


def test_a_bvh_recording_with_json_words_is_a_talk(tmp_path):
    words = {"words": [{"word": "look", "start": 0.5, "end": 0.8}, {"word": "later", "start": 99.0, "end": 99.5}]}
    (tmp_path / "w.json").write_text(json.dumps(words))
    talk = talk_from_bvh(FIXTURES / "bvh" / "test_excerpt.bvh", tmp_path / "w.json", speaker=4)
    assert talk.speaker == 4 and talk.directions.shape == (60, 9, 3)  # 4 s at 15 fps
    assert [w.text for w in talk.words] == ["look"]  # a word after the recording's end is dropped
