"""The gesture grammar of the synthetic corpus: which words get which gesture, aimed where, and when.

Categories (after McNeill's typology, as co-speech gesture corpora annotate them):
- **deictic**: pointing for I / you / this / there / left / right (and their kin): an arm stroke whose
  apex the composer turns onto a target in the speaker's space;
- **iconic**: size, shape and direction words (big, small, long, together, up, down): one or both arms
  to a target that depicts the word;
- **emblem**: yes / no (head nod / shake), hello / goodbye (wave), thanks / sorry (a small bow);
- **beat**: a small stroke on a stressed content word (any word not in `FUNCTION_WORDS`), drawn with
  the speaker's gesture rate;
- **rest** between phrases: the arms return to the speaker's rest pose when no stroke is due within
  `REST_GAP_S`.
The apex of each stroke falls `APEX_LEAD_S` after its word's onset (the stroke coincides with the
stressed syllable). Targets are shoulder-to-wrist vectors [m] of the right arm in the torso frame
(x the person's right, y down, z forward); "both" mirrors the target onto the left arm.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Literal

import numpy as np

from ari_twin.learning.gesture.words import Word

Kind = Literal["deictic", "iconic", "emblem", "beat"]
Arms = Literal["left", "right", "both", "dominant"]
APEX_LEAD_S = 0.08
REST_GAP_S = 1.2
MIN_STROKE_GAP_S = 0.4  # one arm does not stroke again within this time


@dataclass(frozen=True)
class Lexeme:
    """A gesture the grammar gives some words: kind, arms, target wrist offset [m] (None for head emblems)."""

    name: str
    kind: Kind
    arms: Arms
    target_m: tuple[float, float, float] | None
    words: frozenset[str]


def _lexeme(name: str, kind: Kind, arms: Arms, target: tuple[float, float, float] | None, words: str) -> Lexeme:
    return Lexeme(name, kind, arms, target, frozenset(words.split()))


LEXICON = (
    _lexeme("self", "deictic", "dominant", (-0.17, 0.30, 0.22), "i me my mine myself we us our ours"),
    _lexeme("addressee", "deictic", "dominant", (0.05, 0.18, 0.58), "you your yours yourself"),
    _lexeme("proximal", "deictic", "dominant", (0.05, 0.42, 0.40), "this these here"),
    _lexeme("distal", "deictic", "dominant", (0.30, 0.02, 0.55), "there that those over"),
    _lexeme("left", "deictic", "left", (0.62, 0.08, 0.15), "left"),
    _lexeme("right", "deictic", "right", (0.62, 0.08, 0.15), "right"),
    _lexeme("up", "iconic", "dominant", (0.08, -0.30, 0.35), "up high above top rise upstairs"),
    _lexeme("down", "iconic", "dominant", (0.12, 0.58, 0.25), "down low below floor downstairs"),
    _lexeme("big", "iconic", "both", (0.45, 0.20, 0.38), "big large huge wide whole everyone everything all"),
    _lexeme("small", "iconic", "both", (-0.10, 0.32, 0.38), "small little tiny bit few short"),
    _lexeme("long", "iconic", "both", (0.58, 0.12, 0.22), "long far away"),
    _lexeme("together", "iconic", "both", (-0.20, 0.30, 0.42), "together meet join between"),
    _lexeme("nod", "emblem", "both", None, "yes yeah okay ok sure agree exactly"),
    _lexeme("shake", "emblem", "both", None, "no not never nothing nobody dont cannot cant wont"),
    _lexeme("wave", "emblem", "dominant", (0.22, -0.20, 0.20), "hello hi goodbye bye welcome"),
    _lexeme("bow", "emblem", "both", None, "thanks thank sorry please"),
)
BEAT = Lexeme("beat", "beat", "dominant", None, frozenset())
FUNCTION_WORDS = frozenset(
    [
        "a",
        "an",
        "the",
        "and",
        "or",
        "but",
        "so",
        "if",
        "of",
        "to",
        "in",
        "on",
        "at",
        "by",
        "for",
        "from",
        "as",
        "is",
        "are",
        "was",
        "were",
        "be",
        "been",
        "am",
        "do",
        "does",
        "did",
        "has",
        "have",
        "had",
        "will",
        "would",
        "can",
        "could",
        "shall",
        "should",
        "may",
        "might",
        "must",
        "it",
        "its",
        "it's",
        "he",
        "she",
        "him",
        "her",
        "his",
        "they",
        "them",
        "their",
        "what",
        "which",
        "who",
        "whom",
        "when",
        "where",
        "why",
        "how",
        "than",
        "then",
        "just",
        "also",
        "very",
        "too",
        "some",
        "any",
        "each",
        "every",
        "there's",
    ]
)
_BY_WORD = {word: lexeme for lexeme in LEXICON for word in lexeme.words}


def normalise(word: str) -> str:
    """Lower case, apostrophes dropped, other punctuation removed ("Don't," -> "dont")."""
    return re.sub(r"[^a-z]", "", word.lower().replace("'", ""))


def lexeme_of(word: str) -> Lexeme | None:
    """The grammar's gesture for a word (deictic, iconic or emblem), or None."""
    return _BY_WORD.get(normalise(word))


def is_content_word(word: str) -> bool:
    """A word that can carry a beat: not a function word, at least three letters."""
    w = normalise(word)
    return len(w) >= 3 and w not in FUNCTION_WORDS


@dataclass(frozen=True)
class PlannedGesture:
    """A gesture due at `apex_s` [s] on word `word_index`, by `arms` ("left", "right" or "both")."""

    lexeme: Lexeme
    word_index: int
    apex_s: float
    arms: Literal["left", "right", "both"]


def plan_gestures(
    words: tuple[Word, ...], gesture_rate: float, right_handed: float, both_hands: float, rng: np.random.Generator
) -> list[PlannedGesture]:
    """The gestures of a transcript: every lexicon word, beats on content words with probability
    `gesture_rate`; dominant-hand gestures by the right hand with probability `right_handed`, beats by both
    hands with probability `both_hands`; strokes of one arm at least `MIN_STROKE_GAP_S` apart."""
    plans: list[PlannedGesture] = []
    last_stroke = {"left": -np.inf, "right": -np.inf}
    for k, word in enumerate(words):
        lexeme = lexeme_of(word.text)
        if lexeme is None:
            if not is_content_word(word.text) or rng.random() >= gesture_rate:
                continue
            lexeme = BEAT
        apex = word.start_s + APEX_LEAD_S
        arms: Literal["left", "right", "both"]
        if lexeme.arms == "dominant":
            arms = (
                "both"
                if lexeme is BEAT and rng.random() < both_hands
                else ("right" if rng.random() < right_handed else "left")
            )
        else:
            arms = lexeme.arms
        used = ("left", "right") if arms == "both" else (arms,)
        if lexeme.target_m is not None or lexeme is BEAT:  # arm gestures keep the stroke gap
            if any(apex - last_stroke[a] < MIN_STROKE_GAP_S for a in used):
                continue
            for a in used:
                last_stroke[a] = apex
        plans.append(PlannedGesture(lexeme, k, apex, arms))
    return plans
