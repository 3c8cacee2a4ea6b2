"""Tracking metrics through trackeval and AP through pycocotools, on hand-made truths with known answers."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from ari_twin.perception.decode import Detections
from ari_twin.perception.evaluate import breakdown, evaluate_network, landmarks_seen
from ari_twin.perception.metrics import FrameTracks, coco_ap, oks_sigmas, pose_scores, tracking_metrics
from ari_twin.perception.mot_data import FrameLabels
from ari_twin.perception.network import FairMOTNet, NetworkConfig
from ari_twin.perception.train import save_network
from ari_twin.sim.people.avatar import LANDMARK_NAMES
from tests.perception.synthetic_mot import write_dataset


def _frame(boxes, ids, visibility=None) -> FrameLabels:
    n = len(ids)
    marks = np.zeros((n, 18, 3), np.float32)
    for k, (x0, y0, x1, y1) in enumerate(boxes):
        marks[k, :, 0] = np.linspace(x0 + 2, x1 - 2, 18)
        marks[k, :, 1] = np.linspace(y0 + 2, y1 - 2, 18)
        marks[k, :, 2] = 2
    return FrameLabels(
        image=None,  # type: ignore[arg-type]
        boxes=np.array(boxes, np.float32).reshape(n, 4),
        track_ids=np.array(ids),
        visibility=np.array(visibility or [1.0] * n, np.float32),
        landmarks=marks,
        distances=np.array([1.5, 5.0][:n], np.float32),
    )


def _tracks(boxes, ids) -> FrameTracks:
    n = len(ids)
    return FrameTracks(
        np.array(boxes, float).reshape(n, 4), np.array(ids), np.ones(n), np.zeros((n, 18, 2)), np.zeros((n, 18))
    )


A, B = [10, 10, 50, 110], [200, 20, 240, 120]


def test_perfect_tracks_score_one_and_an_id_switch_is_counted():
    truth = [_frame([A, B], [1, 2]) for _ in range(10)]
    perfect = tracking_metrics({"s": (truth, [_tracks([A, B], [7, 9]) for _ in range(10)])})
    assert perfect["MOTA"] == 1.0 and perfect["IDF1"] == 1.0 and perfect["HOTA"] == pytest.approx(1.0)
    switched = [_tracks([A, B], [7, 9]) for _ in range(5)] + [_tracks([A, B], [9, 7]) for _ in range(5)]
    result = tracking_metrics({"s": (truth, switched)})
    assert result["IDSW"] == 2 and result["MOTA"] == pytest.approx(1 - 2 / 20) and result["IDF1"] == pytest.approx(0.5)


def test_dont_care_people_are_neither_missed_nor_false_positives():
    truth = [_frame([A, B], [1, 2], visibility=[1.0, 0.1]) for _ in range(4)]
    only_a = tracking_metrics({"s": (truth, [_tracks([A], [1]) for _ in range(4)])})
    both = tracking_metrics({"s": (truth, [_tracks([A, B], [1, 2]) for _ in range(4)])})
    assert only_a["MOTA"] == both["MOTA"] == 1.0 and both["FP"] == 0 and only_a["FN"] == 0
    false_alarm = tracking_metrics({"s": (truth, [_tracks([A, [400, 10, 440, 110]], [1, 3]) for _ in range(4)])})
    assert false_alarm["FP"] == 4


def test_box_and_keypoint_ap_known_values():
    truth = [_frame([A, B], [1, 2])]
    right = FrameTracks(
        np.array([A, B], float), np.array([1, 2]), np.array([0.9, 0.8]), truth[0].landmarks[..., :2], np.ones((2, 18))
    )
    assert coco_ap(truth, [right], LANDMARK_NAMES, keypoints=False)["AP50"] == pytest.approx(1.0)
    keypoint_ap = coco_ap(truth, [right], LANDMARK_NAMES, keypoints=True)
    assert keypoint_ap["AP"] == pytest.approx(1.0)
    assert keypoint_ap["AP_medium"] == pytest.approx(1.0) and keypoint_ap["AP_large"] is None  # 40 x 100 px boxes
    half = FrameTracks(
        np.array([A], float), np.array([1]), np.array([0.9]), truth[0].landmarks[:1, :, :2], np.ones((1, 18))
    )
    assert coco_ap(truth, [half], LANDMARK_NAMES, keypoints=False)["AP50"] == pytest.approx(0.5, abs=0.01)
    assert oks_sigmas(("left_wrist", "neck", "nose")).tolist() == [0.062, 0.079, 0.026]


def test_pose_scores_weigh_the_detection_by_its_confident_landmarks():
    landmark_scores = np.zeros((3, 18))
    landmark_scores[0, :2] = [0.9, 0.5]  # the rest below 0.3: left out of the mean
    landmark_scores[0, 2:] = 0.29
    landmark_scores[1] = 0.3
    scores = pose_scores(np.array([0.8, 0.5, 0.9]), landmark_scores)
    np.testing.assert_allclose(scores, [0.8 * 0.7, 0.5 * 0.3, 0.0])


def test_poses_are_ranked_by_pose_score_and_boxes_by_detection_score():
    truth = [_frame([A], [1])]
    marks = truth[0].landmarks[0, :, :2].astype(float)
    # the surer box holds a wrong pose with unsure landmarks; the less sure box the right pose, surely
    found = FrameTracks(
        np.array([A, A], float),
        np.array([1, 2]),
        np.array([0.9, 0.5]),
        np.stack([marks + 30.0, marks]),
        np.stack([np.full(18, 0.1), np.full(18, 0.8)]),
    )
    assert coco_ap(truth, [found], LANDMARK_NAMES, keypoints=True)["AP"] == pytest.approx(1.0)
    assert coco_ap(truth, [found], LANDMARK_NAMES, keypoints=False)["AP50"] == pytest.approx(1.0)
    by_detection = coco_ap(truth, [found], LANDMARK_NAMES, keypoints=True, pose_scored=False)
    assert by_detection["AP"] == pytest.approx(0.5, abs=0.01)


def test_breakdown_counts_recall_by_distance_and_precision():
    truth = [_frame([A, B], [1, 2])]
    found = Detections(
        np.array([A, [400, 10, 440, 110]], float),
        np.array([0.9, 0.9]),
        np.zeros((2, 4)),
        np.zeros((2, 18, 2)),
        np.zeros((2, 18)),
    )
    result = breakdown(truth, [found], 0.4)
    assert result["recall"] == 0.5 and result["precision"] == 0.5
    assert result["by_distance"]["0-2 m"] == {"people": 1, "recall": 1.0}
    assert result["by_distance"]["4-6 m"] == {"people": 1, "recall": 0.0}


def test_landmarks_seen_known_values():
    truth = [_frame([A, B], [1, 2])]  # A is 100 px tall: landmarks said seen must lie within 10 px
    marks = truth[0].landmarks[0, :, :2].astype(float)
    found_marks = marks.copy()
    found_marks[9:] += 30.0  # the second half said where they are not
    scores = np.array([0.9] * 9 + [0.25] * 9)
    found = Detections(
        np.array([A, [400, 10, 440, 110]], float),  # A found; B missed; a false detection elsewhere
        np.array([0.9, 0.9]),
        np.zeros((2, 4)),
        np.stack([found_marks, marks]),
        np.stack([scores, np.full(18, 0.15)]),
    )
    seen = landmarks_seen(truth, [found], 0.4)
    # at 0.1: 36 said seen, 9 right; 36 visible in all (B's 18 missed)
    assert seen["0.1"]["precision"] == pytest.approx(9 / 36) and seen["0.1"]["recall"] == pytest.approx(9 / 36)
    # at 0.2: the false detection's landmarks drop out; at 0.3 the misplaced ones too
    assert seen["0.2"]["precision"] == pytest.approx(9 / 18) and seen["0.3"]["precision"] == 1.0
    assert seen["0.3"]["recall"] == pytest.approx(9 / 36) and seen["0.3"]["f1"] == pytest.approx(0.4)
    assert seen["0.5"] == seen["0.3"]


def test_the_whole_evaluation_runs_on_a_dataset(tmp_path):
    root = write_dataset(tmp_path / "data")
    torch.manual_seed(0)
    net = FairMOTNet(NetworkConfig(widths=(8, 8, 8, 8), blocks=(1, 1, 1, 1), fused=8, head=8, embedding=8))
    report = evaluate_network(root, "test", save_network(tmp_path / "net.pt", net), progress=False)
    assert report["frames"] == 3 and set(report["tracking"]) == {
        "ours",
        "ours, IoU only",
        "ground-truth boxes + our tracker",
    }
    upper = report["tracking"]["ground-truth boxes + our tracker"]
    assert upper["MOTA"] == pytest.approx(1.0) and upper["IDF1"] == pytest.approx(1.0)
    assert 0 <= report["detection"]["AP50"] <= 1 and 0 <= report["keypoints"]["AP"] <= 1
