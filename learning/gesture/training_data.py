"""A corpus split ready for the networks: normalised pose windows, their text's token embeddings, speakers.

Poses are normalised as Yoon et al. 2020 do: each sample's 27 numbers minus the training split's mean
pose (the training split's `GestureData.mean`, stored in every checkpoint; `denormalise` adds it back and
renormalises each bone).
Token embeddings are computed once per split and kept beside the corpus as `<split>_text.npz`.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ari_twin.base.errors import ConfigError
from ari_twin.learning.gesture.samples import Samples, cut_samples, load_talks
from ari_twin.learning.gesture.text_encoder import (
    TextEncoder,
    TextFeatures,
    compute_features,
    load_features,
    save_features,
    shared_encoder,
)


@dataclass(frozen=True)
class GestureData:
    """`poses` (N, 34, 27) float32 normalised by `mean` (27,), `text_rows` (N,) into `features`, `speakers`
    (N,), `samples`."""

    poses: np.ndarray
    text_rows: np.ndarray
    speakers: np.ndarray
    features: TextFeatures
    samples: Samples
    mean: np.ndarray

    def __len__(self) -> int:
        return len(self.poses)


def corpus_settings(corpus: Path) -> dict:
    """The corpus's corpus.json; a ConfigError when the folder is not a corpus."""
    path = corpus / "corpus.json"
    if not path.is_file():
        raise ConfigError(f"{corpus} is not a gesture corpus (no corpus.json); make one with ari-twin gesture-corpus")
    return json.loads(path.read_text())


def denormalise(poses: np.ndarray, mean: np.ndarray) -> np.ndarray:
    """Unit directions (..., 9, 3) from normalised poses (..., 27): the mean added, each bone renormalised."""
    directions = (np.asarray(poses) + mean).reshape(*np.shape(poses)[:-1], 9, 3)
    return directions / np.maximum(np.linalg.norm(directions, axis=-1, keepdims=True), 1e-9)


def load_split(
    corpus: Path, split: str, mean: np.ndarray | None = None, encoder: TextEncoder | None = None
) -> GestureData:
    """Split `split` of the corpus, normalised by `mean` (27,) or, when None, by the split's own mean of every
    frame (for the training split: the mean pose); token embeddings computed (and stored) on first use."""
    settings = corpus_settings(corpus)
    samples = cut_samples(load_talks(corpus / f"{split}.npz"), settings["config"]["stride"])
    cache = corpus / f"{split}_text.npz"
    if cache.is_file():
        features = load_features(cache)
    else:
        features = compute_features(encoder or shared_encoder(), list(samples.texts))
        save_features(cache, features)
    index = features.index()
    missing = [t for t in samples.texts if t not in index]
    if missing:
        raise ConfigError(f"{cache} lacks the text '{missing[0]}'; delete it to compute it again")
    rows = np.array([index[t] for t in samples.texts], np.int64)
    mean = samples.directions.mean(axis=0).astype(np.float32) if mean is None else mean
    poses = samples.poses() - mean
    return GestureData(poses.astype(np.float32), rows, samples.speakers, features, samples, mean)
