"""Sentences of the synthetic corpus and their word timings.

Sentences come from templates with slots (a reception / hospital / everyday-talk domain, so the
grammar's deictic, iconic and emblem words occur often) filled from word lists; every distinct sentence
is assigned to one split by a hash of its text, so the test split's sentences never occur in training.
Word durations follow the speaker's seconds per word (the world's speaking rate, 0.33 s a word, scaled
by the speaker), longer words lasting longer; a comma adds a short pause, a sentence end a longer one.
"""

from __future__ import annotations

import hashlib
import re

import numpy as np

from ari_twin.learning.gesture.words import Word

TEMPLATES = (
    "hello, I am {name} and I will show you the {place} today.",
    "the {place} is over there, on the {side} side of the {area}.",
    "you can take the {transport} up to the {ordinal} floor.",
    "this {thing} is much {size} than the one over there.",
    "I think we should go together to the {place} after the {event}.",
    "no, the {place} is not on this floor, it is downstairs.",
    "yes, you are right, it is a {size} {thing} for everyone.",
    "thank you for waiting, the {person} will see you {time}.",
    "please go down the {path} and turn {side} at the {landmark}.",
    "we have a {size} {thing} here, so there is room for all of you.",
    "my {relative} told me about this {place} a long time ago.",
    "goodbye, and have a {adjective} {daypart}.",
    "I never said that the {thing} was {size}, I said it was {adjective}.",
    "do you know where the {place} is, I cannot find it anywhere.",
    "okay, so first you go {side}, then straight ahead to the {landmark}.",
    "it was a really {size} {event}, with people from everywhere.",
    "sorry, I did not hear you, could you say that again.",
    "the {person} is waiting for you near the {landmark}.",
    "look at this, the {thing} is {adjective} and very {size}.",
    "we usually meet here every {weekday} before the {event}.",
    "if you need help, just ask me or the {person} at the {place}.",
    "the {path} is very long, so take your time and walk slowly.",
    "hi, is this your first time at the {place}?",
    "I want to tell you about a {adjective} idea we had last {weekday}.",
    "there are only a few {things} left, so please be quick.",
    "no, no, that is not what I meant at all.",
    "yes, exactly, the {place} opens at {hour} every {weekday}.",
    "you will find the {thing} right here, on the {ordinal} shelf.",
    "it goes up and down all day, like a {size} wave.",
    "we built this {thing} together with the {person} and the {relative}.",
    "the {place} is far away, so I would take the {transport}.",
    "please wait here, I will be back in {minutes} minutes.",
    "thank you so much, that is very {adjective} of you.",
    "welcome to the {place}, my name is {name}.",
    "between the {landmark} and the {place} there is a small {thing}.",
    "I really think that this {event} will be {adjective} for all of us.",
    "you see, the whole {area} is much {size} than it looks.",
    "sure, I can take you there, it is just on the {side}.",
    "my {relative} and I always sit over there by the {landmark}.",
    "it is a tiny {thing}, but it makes a {size} difference.",
)
FILLERS = {
    "name": ["anna", "marco", "lucia", "tomas", "sara", "david", "elena", "paul", "maria", "jon"],
    "place": [
        "cafeteria",
        "pharmacy",
        "reception",
        "radiology",
        "cardiology",
        "library",
        "museum",
        "garden",
        "waiting-room",
        "lobby",
        "gift-shop",
        "registration-desk",
        "laboratory",
        "chapel",
        "exhibition",
    ],
    "side": ["left", "right"],
    "area": ["building", "corridor", "hall", "room", "entrance", "courtyard"],
    "transport": ["lift", "elevator", "stairs", "escalator", "shuttle", "bus"],
    "ordinal": ["first", "second", "third", "fourth", "fifth", "top"],
    "thing": [
        "table",
        "screen",
        "painting",
        "window",
        "statue",
        "machine",
        "sign",
        "chair",
        "bench",
        "map",
        "poster",
        "model",
    ],
    "things": ["tickets", "seats", "chairs", "leaflets", "appointments", "rooms"],
    "size": ["bigger", "smaller", "larger", "wider", "longer", "taller", "bigger", "higher"],
    "event": ["meeting", "lecture", "concert", "visit", "break", "lunch", "appointment", "tour"],
    "person": ["doctor", "nurse", "guide", "receptionist", "volunteer", "manager"],
    "time": ["in a minute", "shortly", "soon", "now", "in ten minutes", "after lunch"],
    "path": ["corridor", "hallway", "stairs", "ramp", "passage"],
    "landmark": ["lift", "fountain", "entrance", "plant", "clock", "desk", "stairs", "door"],
    "relative": ["daughter", "son", "mother", "father", "sister", "brother", "friend", "neighbour"],
    "adjective": ["wonderful", "nice", "strange", "good", "quiet", "beautiful", "kind", "lovely", "busy"],
    "daypart": ["day", "morning", "afternoon", "evening", "weekend"],
    "weekday": ["monday", "tuesday", "wednesday", "thursday", "friday"],
    "hour": ["eight", "nine", "ten", "noon", "two"],
    "minutes": ["two", "five", "ten", "fifteen"],
}
SPLIT_SHARES = {"test": 1, "val": 1, "train": 8}  # tenths of the distinct sentences
COMMA_PAUSE_S = (0.15, 0.35)
SENTENCE_PAUSE_S = (0.35, 0.9)


def fill(template: str, rng: np.random.Generator) -> str:
    """The template with each slot replaced by a word drawn from its list."""
    return re.sub(r"\{(\w+)\}", lambda m: str(rng.choice(FILLERS[m.group(1)])).replace("-", " "), template)


def split_of(sentence: str) -> str:
    """The split a sentence belongs to (by a hash of its text: a fixed, seed-independent assignment)."""
    bucket = int(hashlib.sha1(sentence.encode("utf-8")).hexdigest(), 16) % sum(SPLIT_SHARES.values())
    for split, share in SPLIT_SHARES.items():
        if bucket < share:
            return split
        bucket -= share
    raise AssertionError("unreachable")


def sentence_pool(count: int, seed: int) -> dict[str, list[str]]:
    """Up to `count` distinct sentences from `seed`, grouped by split."""
    rng = np.random.default_rng(np.random.SeedSequence([seed, 0x7E47]))
    seen: dict[str, None] = {}
    attempts = 0
    while len(seen) < count and attempts < 5 * count:  # the templates give fewer when count is large
        seen.setdefault(fill(TEMPLATES[int(rng.integers(len(TEMPLATES)))], rng), None)
        attempts += 1
    pool: dict[str, list[str]] = {"train": [], "val": [], "test": []}
    for sentence in seen:
        pool[split_of(sentence)].append(sentence)
    return pool


def time_words(
    sentences: list[str], seconds_per_word: float, start_s: float, rng: np.random.Generator | None
) -> tuple[Word, ...]:
    """Words of the sentences spoken one after another from `start_s` [s]: durations in proportion to
    (letters + 3), scaled so that the mean is `seconds_per_word`; pauses after commas and sentences.
    `rng` stretches each word by 0.85-1.15 and draws the pauses; None gives no stretch and the shortest pauses."""

    def pause(low: float, high: float) -> float:
        return float(rng.uniform(low, high)) if rng is not None else low

    words: list[Word] = []
    now = start_s
    for sentence in sentences:
        tokens = sentence.split()
        weights = np.array([len(re.sub(r"\W", "", t)) + 3.0 for t in tokens])
        stretch = rng.uniform(0.85, 1.15, len(tokens)) if rng is not None else np.ones(len(tokens))
        durations = seconds_per_word * weights / 7.5 * stretch
        for token, duration in zip(tokens, durations, strict=True):
            words.append(Word(re.sub(r"[^\w'-]", "", token) or token, now, now + float(duration)))
            now += float(duration)
            if token.endswith(","):
                now += pause(*COMMA_PAUSE_S)
        now += pause(*SENTENCE_PAUSE_S)
    return tuple(words)
