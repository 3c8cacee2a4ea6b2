"""`ari-twin dataset`: render a perception dataset of randomised twin worlds with exact ground truth.

MOTChallenge sequences (seqinfo.ini, img1/*.jpg, gt/gt.txt) and COCO keypoints in train / val / test
folders (split by scenario and world seed); see `perception.dataset`. A rerun with the same settings
and --out resumes: sequences already written are kept.
"""

from __future__ import annotations

import argparse

from ari_twin.base.argtypes import float_in, int_in, output_folder
from ari_twin.base.errors import ConfigError
from ari_twin.perception.dataset import DatasetRequest, generate_dataset
from ari_twin.perception.dataset_plan import CAMERAS, MAX_PEOPLE, check_people_range

NAME = "dataset"
HELP = "render a perception dataset (MOTChallenge + COCO keypoints) from randomised twin worlds"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """--out, --sequences, --seconds, --seed, --fps, --cameras, --workers, --ray, --quality, --people."""
    parser.add_argument("--out", type=output_folder, required=True, help="dataset folder (new, or one to resume)")
    parser.add_argument("--sequences", type=int_in(1, 100_000), required=True, help="worlds to render (1..100000)")
    parser.add_argument("--seconds", type=float_in(0.1, 600.0), default=10.0, help="length of each, 0.1..600 s")
    parser.add_argument("--seed", type=int_in(0, 2**32 - 1), default=0, help="dataset seed, 0..2^32-1")
    parser.add_argument("--fps", type=float_in(0.0, 30.0, low_open=True), default=15.0, help="frame rate (0..30]")
    parser.add_argument("--cameras", default="fisheye", help=f"comma-separated: {', '.join(CAMERAS)}")
    parser.add_argument("--workers", type=int_in(1, 256), default=1, help="worker processes (1..256)")
    parser.add_argument("--ray", default=None, metavar="ADDRESS", help="render on a Ray cluster ('auto' or host:port)")
    parser.add_argument("--quality", choices=("fast", "full"), default="fast")
    parser.add_argument(
        "--people", type=_people, default=(0, MAX_PEOPLE), metavar="LOW,HIGH", help=f"people per world (0,{MAX_PEOPLE})"
    )


def _people(text: str) -> tuple[int, int]:
    try:
        low, high = (int(v) for v in text.split(","))
    except ValueError as err:
        raise argparse.ArgumentTypeError(f"expected LOW,HIGH such as 1,1, got '{text}'") from err
    try:
        check_people_range((low, high))
    except ConfigError as err:
        raise argparse.ArgumentTypeError(str(err)) from err
    return low, high


def run(args: argparse.Namespace) -> int:
    """Render the dataset and print where it is and how fast it went."""
    request = DatasetRequest(
        sequences=args.sequences,
        seconds=args.seconds,
        seed=args.seed,
        fps=args.fps,
        cameras=tuple(c.strip() for c in args.cameras.split(",") if c.strip()),
        quality=args.quality,
        people=args.people,
    )
    manifest = generate_dataset(request, args.out, workers=args.workers, ray_address=args.ray)
    counts = {s: sum(r["split"] == s for r in manifest["sequences"]) for s in ("train", "val", "test")}
    run_stats = manifest["last_run"]
    speed = f"{run_stats['frames']} frames in {run_stats['wall_s']} s ({run_stats['frames_per_s']} frames/s)"
    print(f"wrote {args.out}: {counts['train']} train, {counts['val']} val, {counts['test']} test sequences; {speed}")
    return 0
