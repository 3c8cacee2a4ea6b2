"""`ari-twin eval-perception`: the perception network and tracker on a dataset split, beside the references.

HOTA / MOTA / IDF1 (trackeval), detection AP and keypoint OKS AP (pycocotools), recall by distance and by
visibility; rows: ours, ours with IoU-only association, ground-truth boxes with our tracker. Writes JSON.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from ari_twin.base.argtypes import input_file, output_file
from ari_twin.base.jsonio import write_json
from ari_twin.perception.dataset_plan import CAMERAS, SPLITS
from ari_twin.perception.evaluate import evaluate_network

NAME = "eval-perception"
HELP = "evaluate detection, tracking and landmarks on a dataset split (HOTA, MOTA, IDF1, AP, OKS AP)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """DATASET, --split, --camera, --weights, --out."""
    parser.add_argument("dataset", type=Path, metavar="DATASET", help="a folder made by `ari-twin dataset`")
    parser.add_argument("--split", choices=SPLITS, default="test")
    parser.add_argument("--camera", choices=CAMERAS, default="fisheye", help="which camera's sequences")
    parser.add_argument("--weights", type=input_file(".pt"), default=None, help="network (default: the committed one)")
    parser.add_argument("--out", type=output_file(".json"), default=None, help="write the report here as JSON")


def run(args: argparse.Namespace) -> int:
    """Evaluate and print the tracking table."""
    report = evaluate_network(args.dataset, args.split, args.weights, camera=args.camera)
    if args.out is not None:
        write_json(args.out, report)
    print(f"{report['split']} ({report['camera']}): {report['sequences']} sequences, {report['frames']} frames")
    for name, row in report["tracking"].items():
        print(
            f"  {name:34s} HOTA {row['HOTA']:.3f}  MOTA {row['MOTA']:.3f}  IDF1 {row['IDF1']:.3f}  IDSW {row['IDSW']}"
        )
    print(f"  detection AP50 {report['detection']['AP50']:.3f}, keypoint OKS AP {report['keypoints']['AP']:.3f}")
    seen = report["landmarks_seen"]
    best = max(seen, key=lambda level: seen[level]["f1"])
    print(
        f"  landmarks seen: F1 {seen[best]['f1']:.3f} at landmark score {best} (precision / recall by score in --out)"
    )
    return 0
