"""Word-timing readers: Praat TextGrid (long and short), JSON, TSV; known values and every error path."""

from __future__ import annotations

import json

import pytest

from ari_twin.base.errors import MotionFileError
from ari_twin.learning.gesture.words import Word, parse_textgrid_words, read_words, text_of, words_between

LONG = '''File type = "ooTextFile"
Object class = "TextGrid"

xmin = 0
xmax = 2.5
tiers? <exists>
size = 2
item []:
    item [1]:
        class = "IntervalTier"
        name = "phones"
        xmin = 0
        xmax = 2.5
        intervals: size = 1
        intervals [1]:
            xmin = 0
            xmax = 2.5
            text = "x"
    item [2]:
        class = "IntervalTier"
        name = "words"
        xmin = 0
        xmax = 2.5
        intervals: size = 4
        intervals [1]:
            xmin = 0
            xmax = 0.4
            text = ""
        intervals [2]:
            xmin = 0.4
            xmax = 0.9
            text = "hello"
        intervals [3]:
            xmin = 0.9
            xmax = 1.6
            text = "say ""hi"""
        intervals [4]:
            xmin = 1.6
            xmax = 2.5
            text = "there"
'''
SHORT = """File type = "ooTextFile"
Object class = "TextGrid"

0
2.5
<exists>
1
"IntervalTier"
"transcript"
0
2.5
2
0
1.25
"good"
1.25
2.5
"morning"
"""
EXPECTED = (Word("hello", 0.4, 0.9), Word('say "hi"', 0.9, 1.6), Word("there", 1.6, 2.5))


def test_long_textgrid_reads_the_words_tier_and_skips_silences():
    assert parse_textgrid_words(LONG) == EXPECTED


def test_short_textgrid_with_its_only_interval_tier():
    assert parse_textgrid_words(SHORT) == (Word("good", 0.0, 1.25), Word("morning", 1.25, 2.5))


def test_files_of_each_format_read_the_same_words(tmp_path):
    (tmp_path / "a.TextGrid").write_text(LONG, encoding="utf-16")  # Praat's encoding for non-ASCII labels
    items = [{"word": w.text, "start": w.start_s, "end": w.end_s} for w in EXPECTED]
    (tmp_path / "a.json").write_text(json.dumps({"words": items}))
    (tmp_path / "a.tsv").write_text("".join(f"{w.start_s}\t{w.end_s}\t{w.text}\n" for w in EXPECTED) + "\n")
    for suffix in ("TextGrid", "json", "tsv"):
        assert read_words(tmp_path / f"a.{suffix}") == EXPECTED


def test_window_selection_and_text():
    assert words_between(EXPECTED, 0.9, 1.6) == EXPECTED[1:2]  # touching intervals are not overlaps
    assert text_of(words_between(EXPECTED, 0.0, 1.0)) == 'hello say "hi"'


@pytest.mark.parametrize(
    ("name", "content", "message"),
    [
        ("a.json", '[{"word": "a", "start": 1, "end": 0.5}]', "ends (0.5) before it starts"),
        ("a.json", '[{"word": "a", "start": 1, "end": 2}, {"word": "b", "start": 0, "end": 1}]', "before word 0"),
        ("a.json", '[{"word": "  ", "start": 0, "end": 1}]', "word 0 is empty"),
        ("a.json", '[{"text": "a"}]', "needs 'word', 'start' and 'end'"),
        ("a.json", "{", "not JSON"),
        ("a.tsv", "0.0 1.0 hello\n", "line 1: expected start<TAB>end<TAB>word"),
        ("a.TextGrid", "hello", "not a Praat TextGrid"),
        ("a.TextGrid", LONG.replace('"words"', '"tokens"'), "no interval tier named 'words'; tiers: phones, tokens"),
        ("a.TextGrid", LONG[: LONG.index("intervals [4]")], "tier 'words' is truncated"),
        ("a.txt", "x", "unknown word-timing format"),
    ],
)
def test_bad_transcripts_name_the_problem(tmp_path, name, content, message):
    path = tmp_path / name
    path.write_text(content)
    with pytest.raises(MotionFileError, match=message.replace("(", r"\(").replace(")", r"\)")):
        read_words(path)


def test_missing_and_binary_files(tmp_path):
    with pytest.raises(MotionFileError, match="no such word-timing file"):
        read_words(tmp_path / "none.json")
    (tmp_path / "b.json").write_bytes(b"\xff\xfe\x00\xd8")
    with pytest.raises(MotionFileError, match="not a text file"):
        read_words(tmp_path / "b.json")
