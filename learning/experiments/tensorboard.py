"""TensorBoard logs of experiments: one event folder per run under `<out>/tensorboard/`."""

from __future__ import annotations

from pathlib import Path

from torch.utils.tensorboard import SummaryWriter


def run_writer(out: Path, run_name: str) -> SummaryWriter:
    """A writer for `<out>/tensorboard/<run_name>`; view with `tensorboard --logdir <out>/tensorboard`."""
    return SummaryWriter(log_dir=str(Path(out) / "tensorboard" / run_name))
