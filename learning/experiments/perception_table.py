"""The perception table (issue 13): our network + tracker beside every reference, on a dataset's test split.

Run: `python -m ari_twin.learning.experiments.perception_table --dataset data/twin_fisheye
[--weights W] [--earlier-weights W0] [--out results/perception]`. Rows, all on the same frames:
- ours (detection + re-ID + landmarks, JDE / FairMOT tracker); ours with IoU-only association;
  ground-truth boxes with our tracker (association upper bound); with --earlier-weights, another network of
  ours (e.g. the one committed before) with the same tracker, its keypoint OKS AP paired with ours per sequence
  (and ours paired with itself, poses ranked by detection score instead of pose score);
- COCO SSD-MobileNetV2 trained on real photographs, on the raw fisheye and on a 120-degree pinhole view
  undistorted from it, with the IoU-only tracker (it has no embeddings);
- MoveNet Lightning against ours on the frames with exactly one counted person (keypoint OKS AP).
The references need the `perception-baselines` extra; without it their rows are left out and said so.
Per-sequence HOTA, MOTA and IDF1 of ours are compared with each other row's, paired over the sequences
with someone to count (mean difference, bootstrap 95 % CI, paired t-test Holm-corrected over the rows, and
Wilcoxon's signed-rank p). Writes
metrics.json and table.md; frames per second are measured on this machine while nothing else runs.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
from tqdm import tqdm

from ari_twin.base.atomic import atomic_output
from ari_twin.base.errors import ConfigError
from ari_twin.base.jsonio import write_json
from ari_twin.learning.evaluation.statistics import holm_correct, paired_comparison
from ari_twin.perception.decode import Detections
from ari_twin.perception.evaluate import (
    SequenceRun,
    as_outputs,
    detection_report,
    network_runs,
    report_from_runs,
    track,
    truth_detections,
)
from ari_twin.perception.metrics import coco_ap, tracking_metrics
from ari_twin.perception.mot_data import read_image
from ari_twin.perception.tracker import TrackerConfig
from ari_twin.sim.people.avatar import LANDMARK_NAMES

IOU_ONLY = TrackerConfig(use_embeddings=False)
PAIRED_METRICS = ("HOTA", "MOTA", "IDF1")


def per_sequence(runs: list[SequenceRun], frames_of: dict[str, list], config: TrackerConfig) -> dict[str, list[float]]:
    """HOTA, MOTA, IDF1 of each sequence (in run order) for per-frame detections `frames_of[name]`."""
    values: dict[str, list[float]] = {m: [] for m in PAIRED_METRICS}
    for run in runs:
        metrics = tracking_metrics({run.name: (run.truth, track(frames_of[run.name], config))})
        for m in PAIRED_METRICS:
            values[m].append(metrics[m])
    return values


def detector_rows(runs: list[SequenceRun], name: str, detector) -> tuple[dict, dict[str, list]]:
    """A detector's tracking (IoU-only), detection report and speed on the runs' frames."""
    frames_of: dict[str, list[Detections]] = {}
    seconds = 0.0
    for run in tqdm(runs, desc=name, unit="sequence"):
        found = []
        for frame in run.truth:
            image = read_image(frame.image)
            start = time.perf_counter()
            found.append(detector.detect(image))
            seconds += time.perf_counter() - start
        frames_of[run.name] = found
    truth = [f for r in runs for f in r.truth]
    detections = [d for r in runs for d in frames_of[r.name]]
    row = {
        "tracking": tracking_metrics({r.name: (r.truth, track(frames_of[r.name], IOU_ONLY)) for r in runs}),
        **detection_report(truth, detections, keypoints=False),
        "frames_per_s": len(truth) / seconds,
    }
    return row, frames_of


def single_person_frames(runs: list[SequenceRun]) -> list[tuple[int, int]]:
    """(run, frame) indices of frames with exactly one counted person (others, if any, "don't care")."""
    return [(i, j) for i, run in enumerate(runs) for j, frame in enumerate(run.truth) if frame.counted.sum() == 1]


def movenet_rows(runs: list[SequenceRun], detector) -> dict:
    """Keypoint OKS AP of MoveNet and of ours on the single-person frames."""
    picks = single_person_frames(runs)
    truth = [runs[i].truth[j] for i, j in picks]
    ours = [runs[i].detections[j] for i, j in picks]
    theirs = [detector.detect(read_image(frame.image)) for frame in tqdm(truth, desc="MoveNet", unit="frame")]
    return {
        "frames": len(picks),
        "ours": coco_ap(truth, as_outputs(ours), LANDMARK_NAMES, keypoints=True),
        "MoveNet Lightning": coco_ap(truth, as_outputs(theirs), LANDMARK_NAMES, keypoints=True),
    }


def network_row(report: dict) -> dict:
    """A network's table row from its `report_from_runs`: tracking with our tracker, detection, keypoints, speed."""
    return {
        "tracking": report["tracking"]["ours"],
        **{k: report[k] for k in ("detection", "keypoints", "breakdown", "frames_per_s")},
    }


def keypoint_ap_per_sequence(runs: list[SequenceRun], pose_scored: bool = True) -> list[float]:
    """Keypoint OKS AP of each sequence with someone to count (poses ranked as `coco_ap` ranks them)."""
    return [
        coco_ap(run.truth, as_outputs(run.detections), LANDMARK_NAMES, keypoints=True, pose_scored=pose_scored)["AP"]
        for run in runs
        if any(f.counted.any() for f in run.truth)
    ]


def keypoint_ap_paired(ours: list[float], other: list[float], other_name: str) -> dict:
    """Per-sequence keypoint OKS AP of ours and of another reading, paired."""
    return {
        "ours": ours,
        other_name: other,
        f"ours vs {other_name}": paired_comparison(np.array(ours), np.array(other)),
    }


def paired_tests(runs: list[SequenceRun], rows_frames: dict[str, tuple[dict, TrackerConfig]]) -> dict:
    """Ours minus each other row, per sequence with someone to count (MOTA and HOTA are undefined or
    degenerate on a sequence without), for each paired metric; Holm over rows per metric."""
    runs = [r for r in runs if any(f.counted.any() for f in r.truth)]
    ours = per_sequence(runs, {r.name: r.detections for r in runs}, TrackerConfig())
    tests: dict[str, dict] = {m: {} for m in PAIRED_METRICS}
    for name, (frames_of, config) in rows_frames.items():
        other = per_sequence(runs, frames_of, config)
        for m in PAIRED_METRICS:
            tests[m][f"ours vs {name}"] = paired_comparison(np.array(ours[m]), np.array(other[m]))
    for family in tests.values():
        holm_correct(family)
    return tests


def table_markdown(report: dict) -> str:
    """The tracking and detection table as Markdown."""
    lines = [
        "| method | HOTA | MOTA | IDF1 | IDSW | detection AP50 | keypoint OKS AP | recall / prec. @0.4 | frames/s |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for name, row in report["rows"].items():
        t = row["tracking"]
        ap = row.get("detection", {}).get("AP50")
        kp = row.get("keypoints", {}).get("AP")
        b = row.get("breakdown", {})
        fps = row.get("frames_per_s")
        cells = [
            name,
            f"{t['HOTA']:.3f}",
            f"{t['MOTA']:.3f}",
            f"{t['IDF1']:.3f}",
            str(t["IDSW"]),
            "" if ap is None else f"{ap:.3f}",
            "" if kp is None else f"{kp:.3f}",
            "" if not b else f"{b['recall']:.3f} / {b['precision']:.3f}",
            "" if fps is None else f"{fps:.1f}",
        ]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> None:
    """Evaluate every row and write OUT/metrics.json and OUT/table.md."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dataset", type=Path, required=True)
    parser.add_argument("--split", default="test")
    parser.add_argument("--weights", type=Path, default=None)
    parser.add_argument("--earlier-weights", type=Path, default=None, help="another network of ours to compare with")
    parser.add_argument("--out", type=Path, default=Path("results/perception"))
    args = parser.parse_args(argv)
    start = time.perf_counter()
    runs = network_runs(args.dataset, args.split, args.weights)
    ours = report_from_runs(runs)
    rows: dict[str, dict] = {
        "ours": network_row(ours),
        "ours, IoU only": {"tracking": ours["tracking"]["ours, IoU only"]},
        "ground-truth boxes + our tracker": {"tracking": ours["tracking"]["ground-truth boxes + our tracker"]},
    }
    compared: dict[str, tuple[dict, TrackerConfig]] = {
        "ours, IoU only": ({r.name: r.detections for r in runs}, IOU_ONLY),
        "ground-truth boxes + our tracker": ({r.name: truth_detections(r) for r in runs}, TrackerConfig()),
    }
    keypoint_ap = keypoint_ap_per_sequence(runs)
    by_pose_score = keypoint_ap_paired(
        keypoint_ap, keypoint_ap_per_sequence(runs, pose_scored=False), "by detection score"
    )
    keypoints_paired = None
    if args.earlier_weights is not None:
        earlier_runs = network_runs(args.dataset, args.split, args.earlier_weights)
        earlier = report_from_runs(earlier_runs)
        name = f"ours, earlier network ({args.earlier_weights.name})"
        rows[name] = network_row(earlier)
        compared[name] = ({r.name: r.detections for r in earlier_runs}, TrackerConfig())
        keypoints_paired = keypoint_ap_paired(keypoint_ap, keypoint_ap_per_sequence(earlier_runs), "earlier")
    notes = []
    try:
        from ari_twin.perception.baselines import MoveNetLightning, SSDMobileNet

        for view, label in (("raw", "raw fisheye"), ("pinhole", "120-degree pinhole view")):
            name = f"SSD-MobileNetV2 (COCO photographs), {label}, IoU tracker"
            rows[name], frames_of = detector_rows(runs, name, SSDMobileNet(view))
            compared[name] = (frames_of, IOU_ONLY)
        pose = movenet_rows(runs, MoveNetLightning())
    except (ConfigError, ImportError) as err:
        notes.append(f"references left out: {err}")
        pose = None
    report = {
        "dataset": str(args.dataset),
        "split": args.split,
        "sequences": ours["sequences"],
        "frames": ours["frames"],
        "rows": rows,
        "single_person_keypoints": pose,
        "paired_over_sequences": paired_tests(runs, compared),
        "keypoint_ap_paired_with_earlier": keypoints_paired,
        "keypoint_ap_pose_vs_detection_score": by_pose_score,
        "notes": notes,
        "wall_s": round(time.perf_counter() - start, 1),
    }
    args.out.mkdir(parents=True, exist_ok=True)
    write_json(args.out / "metrics.json", report)
    with atomic_output(args.out / "table.md") as tmp:
        tmp.write_text(table_markdown(report))
    print(table_markdown(report))


if __name__ == "__main__":
    main()
