"""From text to a pose sequence with a trained generator: words timed, 2 s windows chained by seed poses.

The text's words are timed at the speaking rate (`sentences.time_words` with the world's 0.33 s a word,
no jitter) and cut into 2 s windows; each window's text goes through MiniLM and the generator, which
continues from the last 4 poses of the previous window (the first window starts from the training mean
pose). The style is the speaker's, drawn from its posterior with `seed` (same text, speaker and seed:
same poses). Output: unit directions (4 + 30 n, 9, 3) at 15 fps and the timed words.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

from ari_twin.base.errors import ConfigError
from ari_twin.gesture_retarget.pose_format import POSE_FPS
from ari_twin.learning.gesture.samples import SEED_POSES, TEXT_SECONDS
from ari_twin.learning.gesture.sentences import time_words
from ari_twin.learning.gesture.text_encoder import TextEncoder, shared_encoder
from ari_twin.learning.gesture.train_gan import load_generator
from ari_twin.learning.gesture.training_data import denormalise
from ari_twin.learning.gesture.words import Word, text_of, words_between

SECONDS_PER_WORD = 0.33  # the world's speaking rate (sim.people.crowd.SECONDS_PER_WORD)
MAX_WORDS = 2000
DEFAULT_GENERATOR = Path(__file__).resolve().parent / "weights" / "gesture_generator.pt"  # results/gesture_generation
CAPTION_WORDS = 6


def time_text(text: str) -> tuple[Word, ...]:
    """The words of `text` timed from 0 s at the world's speaking rate (deterministic)."""
    words = text.split()
    if not words:
        raise ConfigError("the text to gesture is empty")
    if len(words) > MAX_WORDS:
        raise ConfigError(f"the text has {len(words)} words; at most {MAX_WORDS} (about 11 minutes of speech)")
    return time_words([text], SECONDS_PER_WORD, 0.0, None)


def captions(words: tuple[Word, ...], frames: int) -> list[str]:
    """A subtitle for each pose frame: the word spoken then and up to 5 before it."""
    out = []
    for frame in range(frames):
        now = (frame - SEED_POSES) / POSE_FPS  # the first 4 poses are the seed, before the first word
        spoken = [w.text for w in words if w.start_s <= now]
        out.append(" ".join(spoken[-CAPTION_WORDS:]) if spoken and now <= words[-1].end_s + 0.5 else "")
    return out


class GestureSynthesiser:
    """A generator checkpoint with its text encoder, ready to turn text into poses."""

    def __init__(self, checkpoint: Path | str, encoder: TextEncoder | None = None) -> None:
        self.generator, self.config, self.mean = load_generator(checkpoint)
        self.speakers = self.generator.style.speakers
        self.encoder = encoder or shared_encoder()

    @torch.no_grad()
    def poses(self, text: str, speaker: int = 0, seed: int = 0) -> tuple[np.ndarray, tuple[Word, ...]]:
        """Unit directions (4 + 30 n, 9, 3) at 15 fps for `text` by `speaker`, and the timed words."""
        if not 0 <= speaker < self.speakers:
            raise ConfigError(f"speaker {speaker} is not in 0..{self.speakers - 1} (the generator's speakers)")
        words = time_text(text)
        windows = int(np.ceil(words[-1].end_s / TEXT_SECONDS))
        texts = [text_of(words_between(words, k * TEXT_SECONDS, (k + 1) * TEXT_SECONDS)) or "." for k in range(windows)]
        embeddings = self.encoder.encode(texts)
        style, _, _ = self.generator.style(torch.tensor([speaker]), torch.Generator().manual_seed(seed))
        seed_poses = torch.zeros(1, SEED_POSES, 27)  # the mean pose, normalised
        out = [seed_poses[0].numpy()]
        for tokens in embeddings:
            window = self.generator(
                seed_poses, torch.from_numpy(tokens)[None], torch.zeros(1, len(tokens), dtype=torch.bool), style
            )
            renormalised = torch.from_numpy(denormalise(window.numpy(), self.mean).reshape(1, -1, 27) - self.mean)
            out.append(renormalised[0, SEED_POSES:].numpy())
            seed_poses = renormalised[:, -SEED_POSES:].float()
        return denormalise(np.concatenate(out), self.mean), words
