"""Figures for experiment results: off-screen (Agg) matplotlib, written atomically."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from ari_twin.base.atomic import atomic_output


def new_axes(width_in: float = 7.0, height_in: float = 4.0, columns: int = 1) -> tuple[plt.Figure, Any]:
    """A figure of the given size [inches] with one set of axes, or an array of `columns` side by side (Any:
    matplotlib types the two alike)."""
    return plt.subplots(1, columns, figsize=(width_in, height_in))


def save_figure(fig: plt.Figure, path: Path, dpi: int = 120) -> None:
    """Lay out, write to `path` atomically, and close the figure."""
    fig.tight_layout()
    with atomic_output(path) as tmp:
        fig.savefig(tmp, dpi=dpi)
    plt.close(fig)
