"""Kalman filter, IoU and assignment, and the tracker's ids through crossings, gaps and false alarms."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ari_twin.base.errors import ConfigError
from ari_twin.perception import kalman
from ari_twin.perception.decode import Detections
from ari_twin.perception.tracker import Tracker, TrackerConfig, assign, iou_matrix


def _detections(boxes: list, embeddings: list, scores: list | None = None) -> Detections:
    n = len(boxes)
    return Detections(
        np.array(boxes, float).reshape(n, 4),
        np.array(scores or [0.9] * n, float),
        np.array(embeddings, float).reshape(n, -1) if n else np.zeros((0, 4)),
        np.zeros((n, 18, 2)),
        np.zeros((n, 18)),
    )


def _box(cx: float, cy: float, w: float = 40.0, h: float = 100.0) -> list[float]:
    return [cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2]


def test_kalman_learns_a_constant_velocity_and_gates_far_measurements():
    mean, cov = kalman.initiate(kalman.box_to_measurement(np.array(_box(100, 200))))
    for f in range(1, 15):
        mean, cov = kalman.predict(mean, cov)
        mean, cov = kalman.update(mean, cov, kalman.box_to_measurement(np.array(_box(100 + 3 * f, 200))))
    mean, cov = kalman.predict(mean, cov)
    np.testing.assert_allclose(kalman.measurement_to_box(mean), _box(145, 200), atol=1.0)
    near, far = kalman.gating_distance(mean, cov, np.array([[145, 200, 0.4, 100], [245, 200, 0.4, 100]]))
    assert near < 1.0 < kalman.CHI2_95_4DOF < far


def test_iou_and_thresholded_assignment_known_values():
    a = np.array([[0, 0, 10, 10], [20, 20, 30, 30]], float)
    b = np.array([[5, 0, 15, 10]], float)
    np.testing.assert_allclose(iou_matrix(a, b), [[50 / 150], [0.0]])
    matches, rows, cols = assign(np.array([[0.1, 0.9], [0.8, 0.95]]), 0.5)
    assert matches == [(0, 0)] and rows == [1] and cols == [1]
    assert assign(np.zeros((0, 3)), 0.5) == ([], [], [0, 1, 2])


def test_one_walker_keeps_one_id():
    tracker = Tracker()
    ids = [
        [t.track_id for t in tracker.update(_detections([_box(50 + 4 * f, 200)], [[1, 0, 0, 0]]))] for f in range(20)
    ]
    assert ids == [[1]] * 20


def test_crossing_people_keep_their_ids_by_appearance():
    tracker = Tracker()
    red, blue = [1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]
    seen: dict[int, set] = {}
    for f in range(30):
        boxes = [_box(100 + 8 * f, 200), _box(340 - 8 * f, 205)]  # they pass each other at frame 15
        for track in tracker.update(_detections(boxes, [red, blue])):
            seen.setdefault(track.track_id, set()).add(int(np.argmax(track.embedding)))
    assert len(seen) == 2 and all(len(colours) == 1 for colours in seen.values())


@pytest.mark.parametrize("embeddings", [True, False])
def test_a_person_hidden_for_a_while_comes_back_with_the_same_id(embeddings):
    tracker = Tracker(TrackerConfig(lost_frames=10, use_embeddings=embeddings))
    ids = []
    for f in range(25):
        hidden = 8 <= f < 14
        out = tracker.update(_detections([] if hidden else [_box(50 + 4 * f, 200)], [] if hidden else [[1, 0, 0, 0]]))
        ids.append([t.track_id for t in out])
    assert all(i == [] for i in ids[8:14]) and {tuple(i) for i in ids[:8] + ids[14:]} == {(1,)}


def test_a_long_absence_gives_a_new_id_and_a_one_frame_false_alarm_none():
    tracker = Tracker(TrackerConfig(lost_frames=3))
    for f in range(5):
        tracker.update(_detections([_box(50 + 4 * f, 200)], [[1, 0, 0, 0]]))
    for _ in range(5):
        tracker.update(_detections([], []))
    assert [t.track_id for t in tracker.update(_detections([_box(90, 200)], [[1, 0, 0, 0]]))] == []  # unconfirmed
    assert [t.track_id for t in tracker.update(_detections([_box(94, 200)], [[1, 0, 0, 0]]))] == [2]
    flash = tracker.update(_detections([_box(98, 200), _box(400, 100)], [[1, 0, 0, 0], [0, 0, 1, 0]]))
    assert [t.track_id for t in flash] == [2]
    after = tracker.update(_detections([_box(102, 200)], [[1, 0, 0, 0]]))
    assert [t.track_id for t in after] == [2] and len(tracker.tracks) == 1


def test_low_scores_are_left_out_and_bad_settings_refused():
    tracker = Tracker()
    assert tracker.update(_detections([_box(50, 50)], [[1, 0, 0, 0]], [0.2])) == [] and tracker.tracks == []
    with pytest.raises(ConfigError, match="iou_threshold must be in"):
        TrackerConfig(iou_threshold=1.5).validate()


@settings(max_examples=30, deadline=None)
@given(
    st.lists(
        st.lists(st.tuples(st.floats(0, 700), st.floats(0, 400), st.floats(5, 200), st.integers(0, 3)), max_size=6),
        max_size=12,
    )
)
def test_any_detections_give_unique_ids_per_frame_without_raising(frames):
    tracker = Tracker()
    for people in frames:
        boxes = [_box(x, y, w / 2.5, w) for x, y, w, _ in people]
        embeddings = [np.eye(4)[k] for *_, k in people]
        out = tracker.update(_detections(boxes, embeddings))
        assert len({t.track_id for t in out}) == len(out) <= len(people)
