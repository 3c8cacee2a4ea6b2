"""The synthetic text-gesture corpus: generated talks of >= 20 speakers, split train / val / test.

SYNTHETIC DATA. No TED, BEAT or GENEA recording can be had here, so the corpus is made: sentences
(`sentences`) timed at each speaker's rate, gestures planned by the grammar (`grammar`) and composed from
motion units of real motion capture (`mocap_units`, `compose`) in each speaker's style (`speakers`).
Splits follow D6.5's proportions (200k / 26k / 26k samples) scaled by `fraction`; every speaker talks
in every split, and the test split's sentences never occur in training. Output folder:
`train.npz`, `val.npz`, `test.npz` (see `samples.save_talks`) and `corpus.json` (configuration,
speaker styles, sample counts, sources).
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from tqdm import tqdm

from ari_twin.base.atomic import atomic_output
from ari_twin.base.errors import ConfigError
from ari_twin.gesture_retarget.pose_format import POSE_FPS
from ari_twin.learning.gesture.compose import Composer
from ari_twin.learning.gesture.mocap_units import BVHTOOLS_RECORDINGS, MocapLibrary
from ari_twin.learning.gesture.samples import SPLITS, Talk, cut_samples, save_talks
from ari_twin.learning.gesture.sentences import SENTENCE_PAUSE_S, sentence_pool, time_words
from ari_twin.learning.gesture.speakers import SpeakerStyle, sample_speakers

D65_SAMPLES = {"train": 200_000, "val": 26_000, "test": 26_000}  # D6.5 § 5.2, Experimental procedure
LEAD_IN_S, TAIL_S = 0.6, 0.8  # rest before the first word and after the last


@dataclass(frozen=True, kw_only=True)
class CorpusConfig:
    """What to generate: speakers, the fraction of D6.5's sample counts, talk length [s], window stride
    [frames], distinct sentences, seed."""

    speakers: int = 24
    fraction: float = 0.1
    talk_seconds: float = 40.0
    stride: int = 10
    sentences: int = 5000
    seed: int = 0

    def __post_init__(self) -> None:
        if self.speakers < 1:
            raise ConfigError(f"speakers must be >= 1, got {self.speakers}")
        if not 0 < self.fraction <= 1:
            raise ConfigError(f"fraction must be in (0, 1], got {self.fraction}")
        if self.talk_seconds < 3:
            raise ConfigError(f"talk_seconds must be >= 3 s (a sample is 2.3 s), got {self.talk_seconds}")
        if self.stride < 1:
            raise ConfigError(f"stride must be >= 1 frame, got {self.stride}")

    def target(self, split: str) -> int:
        """Samples wanted in `split`."""
        return max(1, round(D65_SAMPLES[split] * self.fraction))


def make_talk(
    composer: Composer,
    config: CorpusConfig,
    sentences: list[str],
    split: str,
    index: int,
    speaker: int,
    style: SpeakerStyle,
) -> Talk:
    """Talk `index` of `split`: sentences drawn from the split's pool for `talk_seconds`, composed in `style`."""
    rng = np.random.default_rng(np.random.SeedSequence([config.seed, SPLITS.index(split), index]))
    chosen: list[str] = []
    spoken = 0.0
    while spoken < config.talk_seconds - LEAD_IN_S - TAIL_S:
        chosen.append(sentences[int(rng.integers(len(sentences)))])
        spoken += len(chosen[-1].split()) * style.seconds_per_word + SENTENCE_PAUSE_S[1]
    words = time_words(chosen, style.seconds_per_word, LEAD_IN_S, rng)
    frames = int(np.ceil((words[-1].end_s + TAIL_S) * POSE_FPS))
    motion = composer.compose(words, frames, style, rng)
    return Talk(f"{split}/{index:05d}", speaker, motion.astype(np.float32), words)


def generate_corpus(out: Path, library: MocapLibrary, config: CorpusConfig, progress: bool = True) -> dict:
    """Write the three splits and corpus.json to `out`; return the summary written."""
    out.mkdir(parents=True, exist_ok=True)
    composer = Composer(library)
    styles = sample_speakers(config.speakers, len(library.units), config.seed)
    pool = sentence_pool(config.sentences, config.seed)
    counts = {}
    for split in SPLITS:
        if not pool[split]:
            raise ConfigError(f"no sentences fell in the {split} split; raise sentences ({config.sentences})")
        talks: list[Talk] = []
        samples = 0
        bar = tqdm(total=config.target(split), desc=f"{split} samples", unit="sample", disable=not progress)
        while samples < config.target(split):
            speaker = len(talks) % config.speakers
            talk = make_talk(composer, config, pool[split], split, len(talks), speaker, styles[speaker])
            talks.append(talk)
            new = len(cut_samples([talk], config.stride))
            samples += new
            bar.update(new)
        bar.close()
        save_talks(out / f"{split}.npz", talks)
        counts[split] = {
            "talks": len(talks),
            "samples": samples,
            "minutes": round(sum(t.duration_s for t in talks) / 60, 1),
            "distinct_sentences": len(pool[split]),
        }
    summary = {
        "synthetic": True,
        "description": "synthetic text-gesture corpus: templated sentences, grammar-planned gestures composed from "
        "real motion-capture units (bvhtools 1.6.0 recordings, MIT licence)",
        "config": dataclasses.asdict(config),
        "d65_fraction": config.fraction,
        "splits": counts,
        "speakers": [dataclasses.asdict(s) for s in styles],
        "mocap": {
            "recordings": list(BVHTOOLS_RECORDINGS),
            "units": len(library.units),
            "rest_clips": len(library.rests),
        },
    }
    with atomic_output(out / "corpus.json") as tmp:
        tmp.write_text(json.dumps(summary, indent=1))
    return summary
