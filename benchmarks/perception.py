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
from ari_twin.perception.inference import Perceiver
from ari_twin.perception.losses import FairMOTLoss
from ari_twin.perception.mot_data import read_image
from ari_twin.perception.network import PRESETS, FairMOTNet, fused_for_inference
from ari_twin.perception.targets import build_targets
from ari_twin.perception.tracker import Tracker


def generation_rate(sequences: int, seconds: float, workers: int) -> float:
    """Frames per second of `generate_dataset` (fisheye at 10 fps), world building included."""
    request = DatasetRequest(sequences=sequences, seconds=seconds, seed=11, fps=10)
    with tempfile.TemporaryDirectory() as folder:
        start = time.perf_counter()
        manifest = generate_dataset(request, Path(folder), workers=workers, progress=False)
        return manifest["last_run"]["frames"] / (time.perf_counter() - start)


def forward_ms(preset: str, threads: int, fused: bool, repeats: int = 10) -> float:
    """Median milliseconds of one inference-mode forward pass at 800 x 448 (fused: BatchNorm folded, channels-last)."""
    torch.set_num_threads(threads)
    net = FairMOTNet(PRESETS[preset]).eval()
    image = torch.rand(1, 3, 448, 800)
    if fused:
        net, image = fused_for_inference(net), image.contiguous(memory_format=torch.channels_last)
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


def detect_and_track_rate(seconds: float = 6.0, threads: int = 2) -> float:
    """Frames per second of the committed network + tracker on a rendered fisheye sequence (frames in memory)."""
    torch.set_num_threads(threads)
    with tempfile.TemporaryDirectory() as folder:
        generate_dataset(DatasetRequest(sequences=2, seconds=seconds, seed=11, fps=10), Path(folder), progress=False)
        frames = [read_image(p) for p in sorted(Path(folder).glob("*/ari-0001-*/img1/*.jpg"))]
    perceiver, tracker = Perceiver.load(), Tracker()
    perceiver.detect(frames[0])
    start = time.perf_counter()
    for frame in frames:
        tracker.update(perceiver.detect(frame))
    return len(frames) / (time.perf_counter() - start)


def main() -> None:
    """Print the rows for BENCHMARKS.md."""
    parser = argparse.ArgumentParser()
    parser.add_argument("--sequences", type=int, default=4)
    parser.add_argument("--seconds", type=float, default=6.0)
    args = parser.parse_args([])
    for workers in (1, 2):
        rate = generation_rate(args.sequences, args.seconds, workers)
        print(f"| dataset generation, fisheye, {workers} worker(s) | {rate:.1f} frames/s |")
    for preset in ("light", "light-pose"):
        for threads in (1, 2):
            for fused in (False, True):
                kind = "BatchNorm folded, channels-last" if fused else "as trained"
                milliseconds = forward_ms(preset, threads, fused)
                print(f"| {preset} network forward 800x448, {kind}, {threads} thread(s) | {milliseconds:.0f} ms |")
        step = training_step_ms(preset, 8, (224, 384), 2)
        print(f"| {preset} network training step, batch 8 of 224x384, 2 threads | {step:.0f} ms |")
    print(
        f"| committed network + tracker, 800x448 fisheye frames, 2 threads | {detect_and_track_rate():.1f} frames/s |"
    )


if __name__ == "__main__":
    main()
