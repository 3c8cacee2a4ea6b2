"""TensorBoard logs of experiments: one event folder per run under `<out>/tensorboard/`."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from torch.utils.tensorboard import SummaryWriter


def run_writer(out: Path, run_name: str) -> SummaryWriter:
    """A writer for `<out>/tensorboard/<run_name>`; view with `tensorboard --logdir <out>/tensorboard`."""
    return SummaryWriter(log_dir=str(Path(out) / "tensorboard" / run_name))


def log_scalars(writer: Any, prefix: str, values: Mapping[str, float], step: int) -> None:
    """`prefix/name` = value for each entry at `step` (environment steps); nothing when writer is None."""
    if writer is not None:
        for name, value in values.items():
            writer.add_scalar(f"{prefix}/{name}", value, step)
