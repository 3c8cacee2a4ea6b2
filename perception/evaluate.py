"""Evaluating perception on a dataset split: the network + tracker and the references beside it.

Rows (all on the same frames, people counted as in `metrics`):
- "ours": the network's detections and embeddings with the JDE / FairMOT tracker;
- "ours, IoU only": the same detections, associated on box overlap alone (what re-ID buys);
- "ground-truth boxes + our tracker": every person's true box with the network's embedding at its
  centre (the association upper bound of this tracker and embedding).
Detection AP (boxes) and keypoint OKS AP are the network's, scored over all its detections above 0.05;
recall and precision at the tracker's 0.4 are broken down by distance and by visibility. "Landmarks seen"
scores the landmarks as a yes/no per landmark at each of LANDMARK_SCORES (what the gaze loop's perceived
heatmaps use, `learning.envs.perceived_view`): a landmark said seen is right when its person is visible there
(COCO flag 2) and it lies within LANDMARK_NEAR_FRACTION of the box height of the true one.
"""

from __future__ import annotations

import itertools
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.optimize import linear_sum_assignment
from tqdm import tqdm

from ari_twin.perception.decode import Detections
from ari_twin.perception.inference import Perceiver, embeddings_at
from ari_twin.perception.metrics import FrameTracks, coco_ap, tracking_metrics
from ari_twin.perception.mot_data import FrameLabels, read_image, read_sequence, sequence_folders
from ari_twin.perception.tracker import Tracker, TrackerConfig, iou_matrix
from ari_twin.sim.people.avatar import LANDMARK_NAMES

AP_THRESHOLD = 0.05  # detections scored for AP
DISTANCE_BINS_M = (0.0, 2.0, 4.0, 6.0, np.inf)
VISIBILITY_BINS = (0.25, 0.5, 0.75, 1.01)
LANDMARK_SCORES = (0.1, 0.2, 0.3, 0.4, 0.5)  # landmark score thresholds "landmarks seen" is scored at
LANDMARK_NEAR_FRACTION = 0.1  # of the person's box height: how near a landmark said seen must be


@dataclass
class SequenceRun:
    """A sequence's labels, the network's detections per frame and its embeddings at the true boxes."""

    name: str
    fps: float
    truth: list[FrameLabels]
    detections: list[Detections]
    truth_embeddings: list[np.ndarray]
    seconds: float  # spent in the network and decoding


def run_network(perceiver: Perceiver, folder: Path) -> SequenceRun:
    """The network over every frame of a sequence folder (detections above the perceiver's threshold)."""
    sequence = read_sequence(folder)
    detections, embeddings = [], []
    seconds = 0.0
    for frame in sequence.frames:
        image = read_image(frame.image)
        start = time.perf_counter()
        found, maps = perceiver.detect_with_maps(image)
        seconds += time.perf_counter() - start
        detections.append(found)
        embeddings.append(embeddings_at(maps, frame.boxes))
    return SequenceRun(sequence.name, sequence.fps, sequence.frames, detections, embeddings, seconds)


def track(detections: list[Detections], config: TrackerConfig) -> list[FrameTracks]:
    """Tracks per frame: each confirmed track seen in the frame, with its detection's box."""
    tracker = Tracker(config)
    frames = []
    for found in detections:
        tracks = tracker.update(found)
        frames.append(
            FrameTracks(
                np.array([t.detected_box for t in tracks]).reshape(-1, 4),
                np.array([t.track_id for t in tracks], int),
                np.array([t.score for t in tracks]),
                np.array([t.landmarks for t in tracks]).reshape(-1, 18, 2),
                np.zeros((len(tracks), 18)),
            )
        )
    return frames


def truth_detections(run: SequenceRun) -> list[Detections]:
    """Every true box of each frame as a detection (score 1) with the network's embedding at its centre."""
    return [
        Detections(f.boxes, np.ones(len(f.boxes)), e, np.zeros((len(f.boxes), 18, 2)), np.zeros((len(f.boxes), 18)))
        for f, e in zip(run.truth, run.truth_embeddings)
    ]


def as_outputs(detections: list[Detections]) -> list[FrameTracks]:
    """Detections as untracked outputs (ids 0..N-1), for AP."""
    return [FrameTracks(d.boxes, np.arange(len(d)), d.scores, d.landmarks, d.landmark_scores) for d in detections]


def breakdown(truth: list[FrameLabels], detections: list[Detections], threshold: float) -> dict:
    """Recall of counted people at IoU 0.5 by distance and by visibility bin, and overall precision."""
    matched, distance, visibility = [], [], []
    true_positives = false_positives = 0
    for frame, found in zip(truth, detections):
        keep = found.scores >= threshold
        iou = iou_matrix(frame.boxes, found.boxes[keep])
        hit = np.zeros(len(frame.boxes), bool)
        used = np.zeros(int(keep.sum()), bool)
        for k in np.argsort(-frame.visibility):  # greedy, most visible first
            if iou.shape[1] == 0:
                break
            candidates = np.where(used, -1.0, iou[k])
            j = int(np.argmax(candidates))
            if candidates[j] >= 0.5:
                hit[k], used[j] = True, True
        counted = frame.counted
        matched += list(hit[counted])
        distance += list((frame.distances if frame.distances is not None else np.full(len(hit), np.nan))[counted])
        visibility += list(frame.visibility[counted])
        true_positives += int(used.sum())
        unmatched = ~used
        if unmatched.any() and (~counted).any():  # a detection on a don't-care person is no false positive
            on_ignored = (iou[~counted][:, unmatched] >= 0.5).any(axis=0) if iou.size else np.zeros(0, bool)
            false_positives += int(unmatched.sum() - on_ignored.sum())
        else:
            false_positives += int(unmatched.sum())
    matched_a, distance_a, visibility_a = np.array(matched), np.array(distance), np.array(visibility)

    def recall_by(values: np.ndarray, bins: tuple[float, ...], unit: str) -> dict:
        out = {}
        for lo, hi in itertools.pairwise(bins):
            inside = (values >= lo) & (values < hi)
            label = f"{lo:g}-{hi:g} {unit}".replace("inf", "")
            out[label] = {
                "people": int(inside.sum()),
                "recall": float(matched_a[inside].mean()) if inside.any() else None,
            }
        return out

    return {
        "recall": float(matched_a.mean()) if len(matched_a) else None,
        "precision": true_positives / max(true_positives + false_positives, 1),
        "by_distance": recall_by(distance_a, DISTANCE_BINS_M, "m"),
        "by_visibility": recall_by(visibility_a, VISIBILITY_BINS, ""),
    }


def landmarks_seen(truth: list[FrameLabels], detections: list[Detections], threshold: float) -> dict[str, dict]:
    """Precision, recall and F1 of "landmark seen here" at each of LANDMARK_SCORES, the detections at or above
    `threshold` matched to the counted people one to one by box IoU >= 0.5 (unmatched ones: every landmark said
    seen is wrong; unmatched people: every visible landmark missed)."""
    counts = np.zeros((len(LANDMARK_SCORES), 3))  # right, wrong, missed
    levels = np.array(LANDMARK_SCORES)[:, None]
    for frame, found in zip(truth, detections):
        found = found.subset(found.scores >= threshold)
        people = frame.counted
        boxes, marks = frame.boxes[people], frame.landmarks[people]
        visible = marks[..., 2] == 2  # (P, 18)
        iou = iou_matrix(found.boxes, boxes)
        rows, cols = linear_sum_assignment(-iou) if iou.size else (np.zeros(0, int), np.zeros(0, int))
        keep = iou[rows, cols] >= 0.5
        rows, cols = rows[keep], cols[keep]
        said = found.landmark_scores[:, None, :] >= levels[None]  # (D, S, 18)
        height = (boxes[cols, 3] - boxes[cols, 1])[:, None]
        near = (
            np.hypot(*(found.landmarks[rows] - marks[cols, :, :2]).transpose(2, 0, 1)) < LANDMARK_NEAR_FRACTION * height
        )
        right = (said[rows] & (near & visible[cols])[:, None]).sum(axis=(0, 2))
        counts[:, 0] += right
        counts[:, 1] += said.sum(axis=(0, 2)) - right
        counts[:, 2] += visible.sum() - right
    report = {}
    for level, (right, wrong, missed) in zip(LANDMARK_SCORES, counts):
        precision, recall = right / max(right + wrong, 1), right / max(right + missed, 1)
        f1 = 2 * precision * recall / max(precision + recall, 1e-12)
        report[f"{level:g}"] = {"precision": float(precision), "recall": float(recall), "f1": float(f1)}
    return report


def network_runs(
    dataset: Path, split: str, weights: Path | None = None, progress: bool = True, camera: str = "fisheye"
) -> list[SequenceRun]:
    """The network over every sequence of a split seen by `camera`."""
    folders = sequence_folders(dataset, split, camera)
    perceiver = Perceiver.load(weights, threshold=AP_THRESHOLD)
    return [run_network(perceiver, f) for f in tqdm(folders, unit="sequence", disable=not progress)]


def detection_report(truth: list[FrameLabels], detections: list[Detections], keypoints: bool) -> dict:
    """Box AP (and keypoint OKS AP) over all detections, and the breakdown at the tracker's threshold."""
    outputs = as_outputs(detections)
    report = {"detection": coco_ap(truth, outputs, LANDMARK_NAMES, keypoints=False)}
    if keypoints:
        report["keypoints"] = coco_ap(truth, outputs, LANDMARK_NAMES, keypoints=True)
    report["breakdown"] = breakdown(truth, detections, TrackerConfig().birth_score)
    if keypoints:
        report["landmarks_seen"] = landmarks_seen(truth, detections, TrackerConfig().birth_score)
    return report


def report_from_runs(runs: list[SequenceRun]) -> dict:
    """Every row of the module docstring from the network's runs."""
    configs = {"ours": TrackerConfig(), "ours, IoU only": TrackerConfig(use_embeddings=False)}
    table = {
        name: tracking_metrics({r.name: (r.truth, track(r.detections, config)) for r in runs})
        for name, config in configs.items()
    }
    table["ground-truth boxes + our tracker"] = tracking_metrics(
        {r.name: (r.truth, track(truth_detections(r), TrackerConfig())) for r in runs}
    )
    truth = [frame for run in runs for frame in run.truth]
    detections = [d for run in runs for d in run.detections]
    return {
        "sequences": len(runs),
        "frames": len(truth),
        "frames_per_s": len(truth) / max(sum(r.seconds for r in runs), 1e-9),
        "tracking": table,
        **detection_report(truth, detections, keypoints=True),
    }


def evaluate_network(
    dataset: Path, split: str = "test", weights: Path | None = None, progress: bool = True, camera: str = "fisheye"
) -> dict:
    """The network and tracker on one split's sequences of `camera` (module docstring)."""
    runs = network_runs(dataset, split, weights, progress, camera)
    return {"split": split, "camera": camera, **report_from_runs(runs)}
