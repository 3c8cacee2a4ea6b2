"""Tracking and detection metrics on the twin's ground truth, through the field's own tools.

Tracking: `trackeval`'s HOTA, CLEAR (MOTA, MOTP, IDSW, ...) and Identity (IDF1) on each sequence, then
combined over sequences as trackeval combines them. Before scoring, as trackeval does for MOT17's
distractors: a track box matched (Hungarian on IoU >= 0.5) to a "don't care" person (visibility <
0.25 or box height < 24 px) is dropped, then the don't-care people are dropped.
Detection AP50 and keypoint OKS AP: `pycocotools`' COCOeval with the don't-care people as `iscrowd`
regions (detections on them count neither way), full boxes, and OKS sigmas for the 18 landmarks: COCO's
17 (Ruggero Ronchi and Perona 2017) in our order, and the neck at the shoulders' 0.079. A box result is
ranked by its detection score, a pose result by its pose score (`pose_scores`).
"""

from __future__ import annotations

import contextlib
import io
from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment

from ari_twin.perception.mot_data import FrameLabels
from ari_twin.perception.tracker import iou_matrix

# COCO's keypoint sigmas by name; "neck" (not in COCO) takes the shoulders'.
_COCO_SIGMAS = {
    "nose": 0.026,
    "eye": 0.025,
    "ear": 0.035,
    "shoulder": 0.079,
    "elbow": 0.072,
    "wrist": 0.062,
    "hip": 0.107,
    "knee": 0.087,
    "ankle": 0.089,
    "neck": 0.079,
}


# Landmarks scored at least this count towards their person's pose score (HRNet's rescoring, Sun et al.
# 2019, uses 0.2; 0.3 scored best on the validation worlds: OKS AP 0.426 unrescored, 0.436 at 0.2, 0.439 at 0.3).
CONFIDENT_LANDMARK_SCORE = 0.3


def pose_scores(scores: np.ndarray, landmark_scores: np.ndarray) -> np.ndarray:
    """Pose scores (N,) of N people: the detection score (N,) times the mean of the landmark scores (N, 18)
    at or above CONFIDENT_LANDMARK_SCORE (0 where none is), as top-down pose estimators rescore a person."""
    confident = landmark_scores >= CONFIDENT_LANDMARK_SCORE
    mean = (landmark_scores * confident).sum(axis=1) / np.maximum(confident.sum(axis=1), 1)
    return scores * mean


def oks_sigmas(names: tuple[str, ...]) -> np.ndarray:
    """OKS sigma of each landmark name (e.g. 'left_wrist' -> wrist's 0.062)."""
    return np.array([_COCO_SIGMAS[name.split("_")[-1]] for name in names])


@dataclass
class FrameTracks:
    """One frame's output: boxes (N, 4) x0 y0 x1 y1 [px], track ids (N,), scores (N,), landmarks (N, 18, 2),
    landmark scores (N, 18)."""

    boxes: np.ndarray
    ids: np.ndarray
    scores: np.ndarray
    landmarks: np.ndarray
    landmark_scores: np.ndarray


def _relabel(ids_per_frame: list[np.ndarray]) -> tuple[list[np.ndarray], int]:
    unique = np.unique(np.concatenate(ids_per_frame)) if any(len(i) for i in ids_per_frame) else np.zeros(0, int)
    lookup = {int(v): k for k, v in enumerate(unique)}
    return [np.array([lookup[int(i)] for i in ids], int) for ids in ids_per_frame], len(unique)


def trackeval_data(truth: list[FrameLabels], tracks: list[FrameTracks]) -> dict:
    """trackeval's per-sequence data dict, after the don't-care preprocessing (module docstring)."""
    gt_ids, tracker_ids, similarities = [], [], []
    for frame, out in zip(truth, tracks, strict=True):
        similarity = iou_matrix(frame.boxes, out.boxes)
        counted = frame.counted
        if len(out.ids) and (~counted).any():
            scores = np.where(similarity >= 0.5 - np.finfo(float).eps, similarity, 0.0)
            rows, cols = linear_sum_assignment(-scores)
            matched = scores[rows, cols] > 0
            drop = cols[matched & ~counted[rows]]
        else:
            drop = np.zeros(0, int)
        keep = np.setdiff1d(np.arange(len(out.ids)), drop)
        gt_ids.append(frame.track_ids[counted])
        tracker_ids.append(out.ids[keep])
        similarities.append(similarity[counted][:, keep])
    gt_ids, n_gt = _relabel(gt_ids)
    tracker_ids, n_tracker = _relabel(tracker_ids)
    return {
        "num_timesteps": len(truth),
        "num_gt_ids": n_gt,
        "num_tracker_ids": n_tracker,
        "num_gt_dets": int(sum(len(i) for i in gt_ids)),
        "num_tracker_dets": int(sum(len(i) for i in tracker_ids)),
        "gt_ids": gt_ids,
        "tracker_ids": tracker_ids,
        "similarity_scores": similarities,
    }


def tracking_metrics(sequences: dict[str, tuple[list[FrameLabels], list[FrameTracks]]]) -> dict[str, float]:
    """HOTA, DetA, AssA, MOTA, MOTP, IDF1, IDSW, FP, FN, MT, ML over sequences {name: (truth, tracks)}."""
    import trackeval  # here, not at the top: it takes 0.7 s (matplotlib), and only evaluation needs it

    with contextlib.redirect_stdout(io.StringIO()):  # trackeval prints its configuration
        metrics = {
            "HOTA": trackeval.metrics.HOTA(),
            "CLEAR": trackeval.metrics.CLEAR(),
            "Identity": trackeval.metrics.Identity(),
        }
        per_sequence: dict[str, dict] = {name: {} for name in metrics}
        for seq, (truth, tracks) in sequences.items():
            data = trackeval_data(truth, tracks)
            for name, metric in metrics.items():
                per_sequence[name][seq] = metric.eval_sequence(data)
        combined = {name: metric.combine_sequences(per_sequence[name]) for name, metric in metrics.items()}
    hota, clear, identity = combined["HOTA"], combined["CLEAR"], combined["Identity"]
    return {
        "HOTA": float(np.mean(hota["HOTA"])),
        "DetA": float(np.mean(hota["DetA"])),
        "AssA": float(np.mean(hota["AssA"])),
        "MOTA": float(clear["MOTA"]),
        "MOTP": float(clear["MOTP"]),
        "IDF1": float(identity["IDF1"]),
        "IDSW": int(clear["IDSW"]),
        "FP": int(clear["CLR_FP"]),
        "FN": int(clear["CLR_FN"]),
        "MT": int(clear["MT"]),
        "ML": int(clear["ML"]),
    }


def coco_documents(
    truth: list[FrameLabels],
    outputs: list[FrameTracks],
    names: tuple[str, ...],
    keypoints: bool,
    pose_scored: bool = True,
) -> tuple[dict, list[dict]]:
    """COCO ground truth (full boxes; don't-care people as iscrowd) and results for a list of frames: boxes
    with their scores, or with keypoints=True poses with their pose scores (pose_scored=False: their
    detection scores, the ranking before session 19)."""
    images: list[dict] = []
    annotations: list[dict] = []
    results: list[dict] = []
    for image_id, (frame, out) in enumerate(zip(truth, outputs, strict=True), start=1):
        images.append({"id": image_id})
        for k in range(len(frame.track_ids)):
            x0, y0, x1, y1 = (float(v) for v in frame.boxes[k])
            marks = frame.landmarks[k]
            annotations.append(
                {
                    "id": len(annotations) + 1,
                    "image_id": image_id,
                    "category_id": 1,
                    "bbox": [x0, y0, x1 - x0, y1 - y0],
                    "area": (x1 - x0) * (y1 - y0),
                    "iscrowd": int(not frame.counted[k]),
                    "keypoints": marks.ravel().tolist(),
                    "num_keypoints": int((marks[:, 2] > 0).sum()),
                }
            )
        scores = pose_scores(out.scores, out.landmark_scores) if keypoints and pose_scored else out.scores
        for k in range(len(out.scores)):
            x0, y0, x1, y1 = (float(v) for v in out.boxes[k])
            result = {
                "image_id": image_id,
                "category_id": 1,
                "bbox": [x0, y0, x1 - x0, y1 - y0],
                "score": float(scores[k]),
            }
            if keypoints:
                result["keypoints"] = np.column_stack([out.landmarks[k], out.landmark_scores[k]]).ravel().tolist()
            results.append(result)
    category = {"id": 1, "name": "person", "keypoints": list(names), "skeleton": []}
    return {"images": images, "annotations": annotations, "categories": [category]}, results


def coco_ap(
    truth: list[FrameLabels],
    outputs: list[FrameTracks],
    names: tuple[str, ...],
    keypoints: bool,
    pose_scored: bool = True,
) -> dict:
    """AP, AP50, AP75 and AR (max 100) of boxes, or with keypoints=True of OKS on the 18 landmarks (poses ranked
    by pose score, or by detection score with pose_scored=False); and COCO's AP by the person's box area [px^2]:
    "AP_small" (< 32^2, boxes only: COCO labels no keypoints on small people), "AP_medium" (32^2 to 96^2),
    "AP_large" (> 96^2), None where the range holds nobody."""
    from pycocotools.coco import COCO  # here, as trackeval above
    from pycocotools.cocoeval import COCOeval

    gt_doc, results = coco_documents(truth, outputs, names, keypoints, pose_scored)
    by_area = ("AP_medium", "AP_large") if keypoints else ("AP_small", "AP_medium", "AP_large")
    if not results:
        return {"AP": 0.0, "AP50": 0.0, "AP75": 0.0, "AR": 0.0, **dict.fromkeys(by_area, 0.0)}
    with contextlib.redirect_stdout(io.StringIO()):
        gt = COCO()
        gt.dataset = gt_doc
        gt.createIndex()
        dt = gt.loadRes(results)
        evaluation = COCOeval(gt, dt, "keypoints" if keypoints else "bbox")
        if keypoints:
            evaluation.params.kpt_oks_sigmas = oks_sigmas(names)
        evaluation.evaluate()
        evaluation.accumulate()
        evaluation.summarize()
    stats = evaluation.stats
    recall_index = 5 if keypoints else 8  # AR at maxDets 20 (keypoints) / 100 (boxes)
    areas = {name: float(stats[3 + k]) for k, name in enumerate(by_area)}  # COCOeval's -1: nobody in the range
    return {
        "AP": float(stats[0]),
        "AP50": float(stats[1]),
        "AP75": float(stats[2]),
        "AR": float(stats[recall_index]),
        **{name: (value if value >= 0 else None) for name, value in areas.items()},
    }
