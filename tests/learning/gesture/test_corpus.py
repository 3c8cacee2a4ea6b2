"""The synthetic corpus: motion units from recordings, the grammar, the composer, sentences, splits."""

from __future__ import annotations

import dataclasses
import itertools
import tarfile

import numpy as np
import pytest

from ari_twin.base.errors import ConfigError, MotionFileError
from ari_twin.gesture_retarget.bvh import bvh_to_poses, read_bvh, skeleton_map
from ari_twin.learning.gesture.compose import Composer, rotation_between, slerp, two_link_arm
from ari_twin.learning.gesture.corpus import CorpusConfig, generate_corpus
from ari_twin.learning.gesture.grammar import BEAT, MIN_STROKE_GAP_S, lexeme_of, normalise, plan_gestures
from ari_twin.learning.gesture.mocap_units import MIRROR, library_from_directions, to_torso, wrist_offsets
from ari_twin.learning.gesture.samples import load_talks
from ari_twin.learning.gesture.sentences import sentence_pool, split_of, time_words
from ari_twin.learning.gesture.speakers import sample_speakers
from ari_twin.learning.gesture.words import Word
from tests.conftest import FIXTURES
from tests.learning.gesture.synthetic_motion import REST, synthetic_library


@pytest.fixture(scope="module")
def library():
    return synthetic_library()


def test_units_run_between_speed_minima_and_left_arms_are_mirrored(library):
    units = [u for u in library.units if u.source.startswith("a:")]
    rights = [u for u in units if ":right:" in u.source]
    lefts = [u for u in units if ":left:" in u.source]
    assert len(rights) == len(lefts) >= 6  # 4 s of swings of 1 s stop every 0.5 s
    for right, left in zip(rights, lefts, strict=True):
        np.testing.assert_allclose(right.arm, left.arm, atol=1e-9)  # a mirrored left arm is the right arm
        assert 7 <= len(right.arm) <= 10  # half a period (7.5 frames) from minimum to minimum, +-1 of smoothing
        assert right.path_m > 0.2
    assert len(library.rests) >= 2 and all(len(r) >= 10 for r in library.rests)


def test_a_library_needs_motion_and_rest():
    with pytest.raises(MotionFileError, match="0 gesture units"):
        library_from_directions({"still": np.repeat(REST[None] / np.linalg.norm(REST, axis=1)[:, None], 60, 0)})


def test_real_recording_excerpts_give_units_in_the_torso_frame():
    motion = read_bvh(FIXTURES / "bvh" / "test_excerpt.bvh")
    directions = bvh_to_poses(motion, skeleton_map(motion)[1]).directions
    local = to_torso(directions)
    np.testing.assert_allclose(local[:, 0], np.tile([0, -1, 0], (len(local), 1)), atol=1e-9)  # spine is "up"
    with pytest.raises(MotionFileError, match="rest clips"):  # an excerpt cut where the arms move most
        library_from_directions({"excerpt": directions})


def test_vector_helpers_known_values():
    a, b = np.array([1.0, 0, 0]), np.array([0, 1.0, 0])
    np.testing.assert_allclose(slerp(a, b, 0.5), [np.sqrt(0.5), np.sqrt(0.5), 0], atol=1e-12)
    np.testing.assert_allclose(slerp(a, b, 2.0), [-1, 0, 0], atol=1e-12)  # extrapolated along the arc
    np.testing.assert_allclose(rotation_between(a, b) @ a, b, atol=1e-12)
    np.testing.assert_allclose(rotation_between(a, -a) @ a, -a, atol=1e-12)
    for target in ([0.0, 0.45, 0.25], [-0.13, 0.45, 0.25], [0.3, 0.1, 0.4]):
        arm = two_link_arm(np.array(target))
        np.testing.assert_allclose(wrist_offsets(arm[None])[0], target, atol=1e-9)
        assert arm[0, 1] > 0  # the elbow hangs below the shoulder


def test_the_grammar_gives_lexicon_words_their_gesture_and_spaces_strokes():
    assert normalise("Don't,") == "dont" and lexeme_of("Don't").name == "shake"
    assert lexeme_of("YOU").name == "addressee" and lexeme_of("table") is None
    words = tuple(
        Word(w, 0.3 * k, 0.3 * k + 0.28)
        for k, w in enumerate(["hello", "you", "the", "museum", "is", "big", "and", "left"])
    )
    plans = plan_gestures(words, gesture_rate=1.0, right_handed=1.0, both_hands=0.0, rng=np.random.default_rng(0))
    names = [(words[p.word_index].text, p.lexeme.name, p.arms) for p in plans]
    assert ("hello", "wave", "right") in names and ("big", "big", "both") in names and ("left", "left", "left") in names
    for arm in ("left", "right"):
        apexes = [
            p.apex_s
            for p in plans
            if (p.arms in (arm, "both") and p.lexeme.target_m is not None)
            or (p.lexeme is BEAT and p.arms in (arm, "both"))
        ]
        assert np.all(np.diff(apexes) >= MIN_STROKE_GAP_S - 1e-9)
    none = plan_gestures((Word("table", 0, 0.3),), 0.0, 1.0, 0.0, np.random.default_rng(0))
    assert none == []


def _style(**change):
    return dataclasses.replace(sample_speakers(1, 10, 0)[0], **change)


def test_composed_gestures_do_what_their_words_say(library):
    composer = Composer(library)
    style = _style(right_handed=1.0, gesture_rate=0.0, sway_rad=0.0, rest_pose="hanging")
    words = (Word("hello", 2.0, 2.3), Word("yes", 5.0, 5.3), Word("left", 8.0, 8.3))
    motion = composer.compose(words, 160, style, np.random.default_rng(1))
    assert motion.shape == (160, 9, 3)
    np.testing.assert_allclose(np.linalg.norm(motion, axis=2), 1.0, atol=1e-9)
    right, left = wrist_offsets(motion[:, [7, 8]]), wrist_offsets(motion[:, [4, 5]])
    assert right[31:45, 1].max() < -0.05  # waving for 1 s from the apex: the right wrist above the shoulder
    nose = motion[:, 1]
    assert np.ptp(nose[76:88, 2]) > 0.05 and np.ptp(nose[100:115, 2]) < 1e-6  # the nod, then a still head
    assert left[118:126, 0].min() < -0.4  # pointing left: the left wrist out to the person's left
    np.testing.assert_allclose(motion[:5, [4, 5, 7, 8]], np.broadcast_to(REST[[4, 5, 7, 8]], (5, 4, 3)), atol=1e-9)
    again = composer.compose(words, 160, style, np.random.default_rng(1))
    np.testing.assert_array_equal(motion, again)


def test_rest_targets_hold_the_wrists_in_front(library):
    motion = Composer(library).compose((), 40, _style(rest_pose="clasped", sway_rad=0.0), np.random.default_rng(0))
    np.testing.assert_allclose(wrist_offsets(motion[:, [7, 8]]), np.tile([-0.13, 0.45, 0.25], (40, 1)), atol=1e-6)
    np.testing.assert_allclose(
        wrist_offsets(motion[:, [4, 5]]), np.tile(np.array([-0.13, 0.45, 0.25]) * MIRROR, (40, 1)), atol=1e-6
    )


def test_sentences_split_by_text_and_are_timed_at_the_speakers_rate():
    pool = sentence_pool(600, seed=3)
    assert all(split_of(s) == split for split, sentences in pool.items() for s in sentences)
    assert not set(pool["test"]) & set(pool["train"]) and len(pool["test"]) > 20
    words = time_words(pool["train"][:20], 0.33, 1.0, np.random.default_rng(0))
    assert words[0].start_s == 1.0 and all(b.start_s >= a.end_s for a, b in itertools.pairwise(words))
    speaking = sum(w.end_s - w.start_s for w in words) / len(words)
    assert speaking == pytest.approx(0.33, rel=0.15)


def test_a_small_corpus_is_deterministic_with_unseen_test_sentences(tmp_path, library):
    config = CorpusConfig(speakers=3, fraction=0.0015, talk_seconds=12.0, sentences=800, seed=5)
    summary = generate_corpus(tmp_path / "a", library, config, progress=False)
    generate_corpus(tmp_path / "b", library, config, progress=False)
    assert summary["synthetic"] is True and len(summary["speakers"]) == 3
    for split in ("train", "val", "test"):
        assert summary["splits"][split]["samples"] >= config.target(split)
        a, b = load_talks(tmp_path / "a" / f"{split}.npz"), load_talks(tmp_path / "b" / f"{split}.npz")
        assert [t.words for t in a] == [t.words for t in b]
        np.testing.assert_array_equal(
            np.concatenate([t.directions for t in a]), np.concatenate([t.directions for t in b])
        )
    train_text = " ".join(w.text for t in load_talks(tmp_path / "a" / "train.npz") for w in t.words)
    test_sentences = sentence_pool(800, 5)["test"]
    assert not any(" ".join(s.replace(",", "").replace(".", "").split()) in train_text for s in test_sentences[:30])
    with pytest.raises(ConfigError, match="fraction"):
        CorpusConfig(fraction=0.0)


def test_corpus_command_reads_the_sdist_and_names_what_is_missing(tmp_path, capsys):
    from ari_twin.cli.main import main

    def sdist(name: str, members: dict[str, str]) -> str:
        path = tmp_path / name
        with tarfile.open(path, "w:gz") as archive:
            for member, source in members.items():
                archive.add(FIXTURES / "bvh" / source, arcname=f"bvhtools-1.6.0/testBvhFiles/{member}")
        return str(path)

    partial = sdist("partial.tar.gz", {"test.bvh": "test_excerpt.bvh"})
    assert main(["gesture-corpus", "--out", str(tmp_path / "c"), "--mocap", partial]) == 2
    assert "test2.bvh" in capsys.readouterr().err  # tarfile names the member it could not find
    excerpts = sdist("excerpts.tar.gz", {f"{n}.bvh": f"{n}_excerpt.bvh" for n in ("test", "test2", "test3")})
    assert main(["gesture-corpus", "--out", str(tmp_path / "c"), "--mocap", excerpts]) == 2
    assert "rest clips; need both" in capsys.readouterr().err  # 4-s excerpts cut where the arms move most
    assert not (tmp_path / "c" / "train.npz").exists()
