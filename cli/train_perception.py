"""`ari-twin train-perception`: train the FairMOT + landmark network on a dataset made by `ari-twin dataset`.

Resumable: the same --out with the same settings continues from its last checkpoint (a larger --steps
trains on). OUT/best.pt is the network with the lowest validation loss, loadable by `ari-twin track`.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from ari_twin.base.argtypes import float_in, input_file, int_in, output_folder
from ari_twin.perception.dataset_plan import CAMERAS
from ari_twin.perception.network import PRESETS
from ari_twin.perception.targets import LANDMARK_OFFSET_REACH, LANDMARK_RADIUS, OFFSET_WEIGHTS
from ari_twin.perception.train import MAX_LANDMARK_RADIUS, MAX_OFFSET_REACH, TrainConfig, train

NAME = "train-perception"
HELP = "train the perception network (detection, re-ID, 18 landmarks) on a twin dataset"


def _crop(text: str) -> tuple[int, int]:
    try:
        h, w = (int(v) for v in text.lower().split("x"))
    except ValueError as err:
        raise argparse.ArgumentTypeError(f"expected HxW such as 224x384, got '{text}'") from err
    return h, w


def _landmark_radius(text: str) -> int | None:
    if text == "person":
        return None
    try:
        return int_in(0, MAX_LANDMARK_RADIUS)(text)
    except argparse.ArgumentTypeError as err:
        raise argparse.ArgumentTypeError(f"{err}, or 'person'") from None


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """--dataset, --camera, --out, --network, --init, --steps, --batch, --crop, --offset-reach, --offset-weights,
    --landmark-radius, --lr, --seed, --threads, --device."""
    parser.add_argument("--dataset", type=Path, required=True, help="a folder made by `ari-twin dataset`")
    parser.add_argument("--camera", choices=CAMERAS, default="fisheye", help="which camera's sequences")
    parser.add_argument("--out", type=output_folder, required=True, help="run folder (new, or one to resume)")
    parser.add_argument("--network", choices=tuple(PRESETS), default="light")
    parser.add_argument(
        "--init",
        type=input_file(".pt"),
        default=None,
        help="start from this network (e.g. the committed one); its encoder must be --network's, heads of another "
        "shape start afresh",
    )
    parser.add_argument("--embedding", type=int_in(8, 1024), default=128, help="re-ID embedding size (128; 512)")
    parser.add_argument("--steps", type=int_in(1, 10_000_000), default=5000)
    parser.add_argument("--batch", type=int_in(1, 1024), default=8)
    parser.add_argument("--crop", type=_crop, default=(224, 384), help="training crop HxW [px], multiples of 32")
    parser.add_argument(
        "--offset-reach",
        type=int_in(0, MAX_OFFSET_REACH),
        default=None,
        help=f"cells around a landmark whose offsets point at it (0: its own cell, as CenterNet; default "
        f"{LANDMARK_OFFSET_REACH} with an offset per landmark, 0 with a shared one)",
    )
    parser.add_argument(
        "--offset-weights",
        choices=OFFSET_WEIGHTS,
        default=OFFSET_WEIGHTS[0],
        help="how the landmark offset loss weighs the cells within reach: by the landmark's heatmap Gaussian "
        "(default; 1 at its own cell) or uniformly",
    )
    parser.add_argument(
        "--landmark-radius",
        type=_landmark_radius,
        default=LANDMARK_RADIUS,
        help=f"the landmark heatmaps' Gaussian radius at most [cells] (default {LANDMARK_RADIUS}), or 'person': the "
        "person's own radius, as CenterNet",
    )
    parser.add_argument("--lr", type=float_in(0.0, 1.0, low_open=True), default=1e-3, help="peak learning rate")
    parser.add_argument("--seed", type=int_in(0, 2**32 - 1), default=0)
    parser.add_argument("--threads", type=int_in(1, 256), default=2, help="torch threads")
    parser.add_argument("--device", default="cpu", help="cpu, or cuda[:N] when a GPU is there")


def run(args: argparse.Namespace) -> int:
    """Train and print the validation history's last point."""
    config = TrainConfig(
        dataset=str(args.dataset),
        camera=args.camera,
        network=args.network,
        initial_weights=None if args.init is None else str(args.init),
        embedding=args.embedding,
        crop=args.crop,
        landmark_offset_reach=args.offset_reach,
        landmark_offset_weights=args.offset_weights,
        landmark_radius=args.landmark_radius,
        batch=args.batch,
        steps=args.steps,
        learning_rate=args.lr,
        seed=args.seed,
        threads=args.threads,
        device=args.device,
    )
    summary = train(config, args.out)
    last = summary["history"][-1] if summary["history"] else {}
    print(f"trained {args.out} to step {last.get('step')}: validation loss {last.get('val_detection_loss')}")
    return 0
