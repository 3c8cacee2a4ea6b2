"""Word timings: what a speaker says and when, read from Praat TextGrid, JSON or GENEA-style TSV files.

A transcript is a tuple of `Word` in time order. The readers accept:
- Praat TextGrid (long or short text format): the interval tier named `words` (or the only interval
  tier), empty intervals skipped (BEAT ships its word alignments this way);
- JSON: `{"words": [{"word": str, "start": s, "end": s}, ...]}` or the bare list;
- TSV: one word a line, `start<TAB>end<TAB>word` (the GENEA challenge transcripts).
Times are seconds from the start of the recording.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from pathlib import Path

from ari_twin.base.errors import MotionFileError

WORD_SUFFIXES = (".TextGrid", ".textgrid", ".json", ".tsv")
MAX_TRANSCRIPT_BYTES = 64 << 20


@dataclass(frozen=True)
class Word:
    """One spoken word: its text and its start and end times [s]."""

    text: str
    start_s: float
    end_s: float


def check_words(words: list[Word] | tuple[Word, ...], source: str) -> tuple[Word, ...]:
    """The words in time order, or a MotionFileError naming the first bad one (index, text, times)."""
    previous = float("-inf")
    for k, word in enumerate(words):
        if not word.text.strip():
            raise MotionFileError(f"{source}: word {k} is empty")
        if not (word.start_s == word.start_s and word.end_s == word.end_s) or word.end_s < word.start_s:
            raise MotionFileError(
                f"{source}: word {k} '{word.text}' ends ({word.end_s}) before it starts ({word.start_s})"
            )
        if word.start_s < previous - 1e-6:
            raise MotionFileError(f"{source}: word {k} '{word.text}' starts at {word.start_s} s, before word {k - 1}")
        previous = word.start_s
    return tuple(words)


def words_between(words: tuple[Word, ...], start_s: float, end_s: float) -> tuple[Word, ...]:
    """The words that overlap [start_s, end_s) (as Yoon et al. cut their samples)."""
    return tuple(w for w in words if w.start_s < end_s and w.end_s > start_s)


def text_of(words: tuple[Word, ...]) -> str:
    """The words joined by spaces."""
    return " ".join(w.text for w in words)


def parse_json_words(text: str, source: str = "<string>") -> tuple[Word, ...]:
    """Words from JSON: `{"words": [{"word", "start", "end"}, ...]}` or the bare list."""
    try:
        data = json.loads(text)
    except json.JSONDecodeError as error:
        raise MotionFileError(f"{source}: not JSON ({error.msg}, line {error.lineno})") from None
    items = data.get("words") if isinstance(data, dict) else data
    if not isinstance(items, list):
        raise MotionFileError(f"{source}: expected a list of words or an object with a 'words' list")
    words = []
    for k, item in enumerate(items):
        try:
            words.append(Word(str(item["word"]), float(item["start"]), float(item["end"])))
        except (KeyError, TypeError, ValueError):
            raise MotionFileError(f"{source}: word {k} needs 'word', 'start' and 'end' (seconds)") from None
    return check_words(words, source)


def parse_tsv_words(text: str, source: str = "<string>") -> tuple[Word, ...]:
    """Words from `start<TAB>end<TAB>word` lines (blank lines skipped)."""
    words = []
    for line_number, line in enumerate(text.splitlines(), start=1):
        if not line.strip():
            continue
        fields = line.split("\t")
        try:
            words.append(Word(fields[2].strip(), float(fields[0]), float(fields[1])))
        except (IndexError, ValueError):
            raise MotionFileError(f"{source}, line {line_number}: expected start<TAB>end<TAB>word") from None
    return check_words(words, source)


_TEXTGRID_TOKEN = re.compile(r'"((?:[^"]|"")*)"|(\[\s*\d*\s*\])|([^\s=\[\]:]+)')


def parse_textgrid_words(text: str, source: str = "<string>", tier: str = "words") -> tuple[Word, ...]:
    """The non-empty intervals of the interval tier `tier` (or the only interval tier) of a Praat TextGrid.

    Reads the long and the short text formats alike: both list, per tier, its class, name, xmin, xmax,
    the interval count, then xmin, xmax, text per interval; the long format adds `name =` labels.
    """
    tokens = []
    for match in _TEXTGRID_TOKEN.finditer(text):
        quoted, _index, bare = match.groups()  # an index, as in `item [1]:`, carries no data
        if quoted is not None:
            tokens.append(("s", quoted.replace('""', '"')))
        elif bare is not None and re.fullmatch(r"-?\d+(\.\d*)?([eE][-+]?\d+)?", bare):
            tokens.append(("n", bare))
        # labels (xmin, intervals, size, item, ...) and the <exists> flag carry no data
    strings = [k for k, (kind, _) in enumerate(tokens) if kind == "s"]
    if not strings or tokens[strings[0]][1] != "ooTextFile":
        raise MotionFileError(f"{source}: not a Praat TextGrid (no 'ooTextFile' header)")
    tiers: dict[str, list[Word]] = {}
    k = 0
    while k < len(tokens):
        kind, value = tokens[k]
        if kind == "s" and value in ("IntervalTier", "TextTier") and k + 4 < len(tokens) and tokens[k + 1][0] == "s":
            name = tokens[k + 1][1]
            try:
                count = int(tokens[k + 4][1])
                k += 5
                items = []
                width = 3 if value == "IntervalTier" else 2
                for _ in range(count):
                    fields = tokens[k : k + width]
                    if value == "IntervalTier":
                        items.append(Word(fields[2][1].strip(), float(fields[0][1]), float(fields[1][1])))
                    k += width
            except (IndexError, ValueError):
                raise MotionFileError(f"{source}: tier '{name}' is truncated or malformed") from None
            if value == "IntervalTier":
                tiers[name] = [w for w in items if w.text]
            continue
        k += 1
    if tier in tiers:
        return check_words(tiers[tier], f"{source}, tier '{tier}'")
    if len(tiers) == 1:
        name, words = next(iter(tiers.items()))
        return check_words(words, f"{source}, tier '{name}'")
    raise MotionFileError(f"{source}: no interval tier named '{tier}'; tiers: {', '.join(tiers) or 'none'}")


def read_words(path: Path | str) -> tuple[Word, ...]:
    """A transcript file (.TextGrid, .json or .tsv) as words in time order."""
    path = Path(path)
    if not path.is_file():
        raise MotionFileError(f"{path}: no such word-timing file")
    if path.suffix not in WORD_SUFFIXES:
        raise MotionFileError(f"{path}: unknown word-timing format; expected one of {', '.join(WORD_SUFFIXES)}")
    if path.stat().st_size > MAX_TRANSCRIPT_BYTES:
        raise MotionFileError(f"{path}: larger than {MAX_TRANSCRIPT_BYTES >> 20} MiB; not a transcript")
    raw = path.read_bytes()
    for encoding in ("utf-8-sig", "utf-16"):  # Praat writes UTF-16 when a label is not ASCII
        try:
            text = raw.decode(encoding)
            break
        except UnicodeDecodeError:
            continue
    else:
        raise MotionFileError(f"{path}: not a text file (neither UTF-8 nor UTF-16)")
    if path.suffix == ".json":
        return parse_json_words(text, str(path))
    if path.suffix == ".tsv":
        return parse_tsv_words(text, str(path))
    return parse_textgrid_words(text, str(path))
