"""Perception benchmarks: dataset generation (1 and 2 workers), the network's forward pass at 800 x 448,
a training step on crops, decoding and tracking.

Run: `.venv/bin/python -m benchmarks.perception [--sequences 4 --seconds 6]`. Prints the rows of BENCHMARKS.md.
"""

from __future__ import annotations

import ari_twin  # noqa: F401  (first: it sets the off-screen GL default before MuJoCo is imported)

# isort: split
import argparse
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np
import torch

from ari_twin.perception.dataset import DatasetRequest, generate_dataset
from ari_twin.perception.decode import decode
from ari_twin.perception.losses import FairMOTLoss
from ari_twin.perception.network import PRESETS, FairMOTNet
from ari_twin.perception.targets import build_targets
from ari_twin.perception.tracker import Tracker


def generation_rate(sequences: int, seconds: float, workers: int) -> float:
    """Frames per second of `generate_dataset` (fisheye at 10 fps), world building included."""
    request = DatasetRequest(sequences=sequences, seconds=seconds, seed=11, fps=10)
    with tempfile.TemporaryDirectory() as folder:
        start = time.perf_counter()
        manifest = generate_dataset(request, Path(folder), workers=workers, progress=False)
        return manifest["last_run"]["frames"] / (time.perf_counter() - start)


def forward_ms(preset: str, threads: int, repeats: int = 10) -> float:
    """Median milliseconds of one inference-mode forward pass at 800 x 448."""
    torch.set_num_threads(threads)
    net = FairMOTNet(PRESETS[preset]).eval()
    image = torch.rand(1, 3, 448, 800)
    times = []
    with torch.inference_mode():
        net(image)
        for _ in range(repeats):
            start = time.perf_counter()
            net(image)
            times.append(time.perf_counter() - start)
    return 1e3 * statistics.median(times)


def training_step_ms(preset: str, batch: int, crop: tuple[int, int], threads: int, repeats: int = 5) -> float:
    """Median milliseconds of one training step (forward, loss, backward, Adam) on a batch of crops."""
    torch.set_num_threads(threads)
    net = FairMOTNet(PRESETS[preset])
    loss_fn = FairMOTLoss(300, net.config.embedding)
    optimiser = torch.optim.Adam([*net.parameters(), *loss_fn.parameters()])
    boxes = np.array([[40, 20, 80, 200], [200, 30, 250, 180]], np.float32)
    marks = np.zeros((2, 18, 3), np.float32)
    targets = build_targets(crop, boxes, np.array([1, 2]), marks, np.zeros(2, bool)).as_dict()
    batch_targets = {k: torch.from_numpy(np.stack([v] * batch)) for k, v in targets.items()}
    images = torch.rand(batch, 3, *crop)
    times = []
    for _ in range(repeats + 1):
        start = time.perf_counter()
        loss, _ = loss_fn(net(images), batch_targets)
        optimiser.zero_grad()
        loss.backward()
        optimiser.step()
        times.append(time.perf_counter() - start)
    return 1e3 * statistics.median(times[1:])


def decode_and_track_ms(frames: int = 50) -> float:
    """Median milliseconds to decode an untrained network's maps and track them, per frame."""
    net = FairMOTNet().eval()
    with torch.inference_mode():
        out = net(torch.rand(1, 3, 448, 800))
    tracker = Tracker()
    times = []
    for _ in range(frames):
        start = time.perf_counter()
        tracker.update(decode(out, threshold=0.1)[0])
        times.append(time.perf_counter() - start)
    return 1e3 * statistics.median(times)


def main() -> None:
    """Print the rows for BENCHMARKS.md."""
    parser = argparse.ArgumentParser()
    parser.add_argument("--sequences", type=int, default=4)
    parser.add_argument("--seconds", type=float, default=6.0)
    args = parser.parse_args([])
    for workers in (1, 2):
        rate = generation_rate(args.sequences, args.seconds, workers)
        print(f"| dataset generation, fisheye, {workers} worker(s) | {rate:.1f} frames/s |")
    for threads in (1, 2):
        print(f"| light network forward 800x448, {threads} thread(s) | {forward_ms('light', threads):.0f} ms |")
    step = training_step_ms("light", 8, (224, 384), 2)
    print(f"| light network training step, batch 8 of 224x384, 2 threads | {step:.0f} ms |")
    print(f"| decode + track per frame | {decode_and_track_ms():.1f} ms |")


if __name__ == "__main__":
    main()
