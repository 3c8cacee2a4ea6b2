"""Tracking people through a video: frames in, tracks out as MOTChallenge rows, COCO-style keypoints
and annotated frames.

MOTChallenge result rows: `frame, id, x, y, w, h, score, -1, -1, -1` with 1-based frames and boxes in
the input's pixels. Keypoints: one record per track and frame, `{"frame", "track_id", "score",
"keypoints": [x, y, s] * 18}` with s the landmark's heatmap score (0 where it was only regressed).
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass

import cv2
import numpy as np

from ari_twin.perception.inference import Perceiver
from ari_twin.perception.tracker import Track, Tracker, TrackerConfig
from ari_twin.sim.overlays import draw_skeleton, track_colour

SHOWN_LANDMARK_SCORE = 0.1  # landmarks drawn from this heatmap score up


@dataclass
class TrackedFrame:
    """One frame (1-based index), its image and the confirmed tracks seen in it."""

    index: int
    image: np.ndarray
    tracks: list[Track]


def track_frames(
    frames: Iterable[np.ndarray], perceiver: Perceiver, config: TrackerConfig | None = None
) -> Iterator[TrackedFrame]:
    """Detect and track frame by frame (RGB uint8 frames)."""
    tracker = Tracker(config)
    for index, image in enumerate(frames, start=1):
        yield TrackedFrame(index, image, tracker.update(perceiver.detect(image)))


def mot_rows(frame: TrackedFrame) -> list[str]:
    """The frame's MOTChallenge result rows."""
    rows = []
    for track in frame.tracks:
        x0, y0, x1, y1 = track.detected_box
        rows.append(
            f"{frame.index},{track.track_id},{x0:.2f},{y0:.2f},{x1 - x0:.2f},{y1 - y0:.2f},{track.score:.3f},-1,-1,-1"
        )
    return rows


def keypoint_records(frame: TrackedFrame) -> list[dict]:
    """The frame's keypoint records (module docstring)."""
    return [
        {
            "frame": frame.index,
            "track_id": track.track_id,
            "score": round(track.score, 4),
            "keypoints": np.column_stack([track.landmarks, track.landmark_scores]).round(2).ravel().tolist(),
        }
        for track in frame.tracks
    ]


def annotate(frame: TrackedFrame) -> np.ndarray:
    """A copy of the frame with each track's box, id and skeleton."""
    image = frame.image.copy()
    for track in frame.tracks:
        colour = track_colour(track.track_id)
        x0, y0, x1, y1 = (int(v) for v in track.detected_box)
        cv2.rectangle(image, (x0, y0), (x1, y1), colour, 2)
        label = f"{track.track_id} {track.score:.2f}"
        cv2.putText(image, label, (x0, max(12, y0 - 4)), cv2.FONT_HERSHEY_SIMPLEX, 0.45, colour, 1, cv2.LINE_AA)
        shown = track.landmark_scores >= SHOWN_LANDMARK_SCORE
        draw_skeleton(image, track.landmarks, shown, colour)
        for point in track.landmarks[shown]:
            cv2.circle(image, (int(point[0]), int(point[1])), 3, colour, -1, cv2.LINE_AA)
    return image
