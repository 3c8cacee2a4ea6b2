"""Small-array numpy helpers for the per-step crowd and avatar code, where call overhead dominates."""

from __future__ import annotations

import numpy as np


def row_norms(vectors: np.ndarray) -> np.ndarray:
    """Euclidean norms over the last axis (...,) of vectors (..., D); faster than np.linalg.norm on small arrays."""
    if vectors.shape[-1] == 2:
        return np.hypot(vectors[..., 0], vectors[..., 1])
    return np.sqrt(np.einsum("...i,...i->...", vectors, vectors))


def clamp(values: np.ndarray | float, low: np.ndarray | float, high: np.ndarray | float) -> np.ndarray:
    """np.clip without its Python-level overhead (about 3 us a call on small arrays)."""
    return np.minimum(np.maximum(values, low), high)
