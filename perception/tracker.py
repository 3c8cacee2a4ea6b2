"""JDE / FairMOT association: detections with re-ID embeddings into tracks with stable ids.

Per frame (Wang et al. 2020; Zhang et al. 2021):
1. every tracked and lost track is predicted one frame ahead (Kalman filter on the box);
2. tracks and detections are matched on the cosine distance of their embeddings, fused with the
   Mahalanobis distance of the box (cost = lambda * cosine + (1 - lambda) * Mahalanobis, infinite past
   the chi-square 95 % gate), accepted below `embedding_threshold`; a lost track matched here is
   re-activated with its old id;
3. the tracked tracks still unmatched are matched to the remaining detections on IoU distance
   (below `iou_threshold`), then unconfirmed tracks (born last frame) on IoU (`new_track_iou_threshold`);
4. tracks unmatched become lost, and are removed after `lost_frames`; unconfirmed ones unmatched are
   dropped; detections still unmatched start new tracks (confirmed at once in the first frame, else
   when matched in the next). Detections scoring below `birth_score` are left out from the start.
Assignments come from `scipy.optimize.linear_sum_assignment`. A track's embedding is a running mean
(momentum 0.9) of its detections' embeddings.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import linear_sum_assignment

from ari_twin.base.errors import ConfigError
from ari_twin.perception import kalman
from ari_twin.perception.decode import Detections


@dataclass(frozen=True)
class TrackerConfig:
    """FairMOT's association settings (frame counts at the video's rate)."""

    embedding_threshold: float = 0.4
    iou_threshold: float = 0.5
    new_track_iou_threshold: float = 0.7
    motion_weight: float = 0.02  # 1 - lambda: the Mahalanobis share of the first cost
    birth_score: float = 0.4  # FairMOT's conf_thres
    lost_frames: int = 30
    embedding_momentum: float = 0.9
    use_embeddings: bool = True  # False: IoU only (the "no re-ID" baseline)

    def validate(self) -> None:
        """Raise ConfigError naming the bad field."""
        for name in ("embedding_threshold", "iou_threshold", "new_track_iou_threshold", "motion_weight", "birth_score"):
            if not 0 <= getattr(self, name) <= 1:
                raise ConfigError(f"tracker {name} must be in [0, 1], got {getattr(self, name)}")
        if self.lost_frames < 0 or not 0 <= self.embedding_momentum < 1:
            raise ConfigError(f"lost_frames must be >= 0 and embedding_momentum in [0, 1), got {self}")


@dataclass(eq=False)
class Track:
    """One person's track: id, Kalman state, smoothed embedding, state flags, last frame seen."""

    track_id: int
    mean: np.ndarray
    covariance: np.ndarray
    embedding: np.ndarray
    score: float
    last_frame: int
    confirmed: bool = False
    lost: bool = False
    landmarks: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    landmark_scores: np.ndarray = field(default_factory=lambda: np.zeros(0))
    detected_box: np.ndarray = field(default_factory=lambda: np.zeros(4))  # the last matched detection's box

    @property
    def box(self) -> np.ndarray:
        """(x0, y0, x1, y1) [px] of the current (predicted or corrected) state."""
        return kalman.measurement_to_box(self.mean)


def iou_matrix(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """IoU (N, M) of boxes a (N, 4) and b (M, 4), x0 y0 x1 y1."""
    if len(a) == 0 or len(b) == 0:
        return np.zeros((len(a), len(b)))
    lt = np.maximum(a[:, None, :2], b[None, :, :2])
    rb = np.minimum(a[:, None, 2:], b[None, :, 2:])
    inter = np.prod(np.clip(rb - lt, 0, None), axis=2)
    area_a = np.prod(np.clip(a[:, 2:] - a[:, :2], 0, None), axis=1)
    area_b = np.prod(np.clip(b[:, 2:] - b[:, :2], 0, None), axis=1)
    return inter / np.maximum(area_a[:, None] + area_b[None] - inter, 1e-9)


def assign(cost: np.ndarray, threshold: float) -> tuple[list[tuple[int, int]], list[int], list[int]]:
    """Minimum-cost matching keeping pairs with cost <= threshold; returns matches, unmatched rows, columns."""
    if cost.size == 0:
        return [], list(range(cost.shape[0])), list(range(cost.shape[1]))
    bounded = np.where(np.isfinite(cost), cost, 1e6)
    rows, cols = linear_sum_assignment(bounded)
    matches = [(int(r), int(c)) for r, c in zip(rows, cols) if bounded[r, c] <= threshold]
    matched_rows, matched_cols = {r for r, _ in matches}, {c for _, c in matches}
    return (
        matches,
        [r for r in range(cost.shape[0]) if r not in matched_rows],
        [c for c in range(cost.shape[1]) if c not in matched_cols],
    )


class Tracker:
    """Online multi-person tracker over a video's detections, frame by frame (`update`)."""

    def __init__(self, config: TrackerConfig | None = None) -> None:
        self.config = config or TrackerConfig()
        self.config.validate()
        self.tracks: list[Track] = []
        self.frame = 0
        self._next_id = 1

    def update(self, detections: Detections) -> list[Track]:
        """Associate one frame's detections; returns the confirmed tracks seen in this frame."""
        self.frame += 1
        c = self.config
        detections = detections.subset(detections.scores >= c.birth_score)
        for track in self.tracks:
            track.mean, track.covariance = kalman.predict(track.mean, track.covariance)
        confirmed = [t for t in self.tracks if t.confirmed]
        unconfirmed = [t for t in self.tracks if not t.confirmed]
        remaining = list(range(len(detections)))
        # 1. embeddings (with motion gating) over tracked and lost tracks; IoU only without re-ID
        if c.use_embeddings:
            cost = self._embedding_cost(confirmed, detections)
            matches, left_tracks, left_dets = assign(cost, c.embedding_threshold)
            self._apply(confirmed, detections, matches)
            pool = [confirmed[i] for i in left_tracks if not confirmed[i].lost]
            remaining = left_dets
        else:
            pool = confirmed
        # 2. IoU over the tracks still unmatched (lost ones too when there is no re-ID)
        cost = 1.0 - iou_matrix(np.array([t.box for t in pool]).reshape(-1, 4), detections.boxes[remaining])
        matches, left_tracks, left = assign(cost, c.iou_threshold)
        self._apply(pool, detections, [(i, remaining[j]) for i, j in matches])
        unmatched_tracks = [pool[i] for i in left_tracks]
        remaining = [remaining[j] for j in left]
        # 3. unconfirmed tracks on IoU
        cost = 1.0 - iou_matrix(np.array([t.box for t in unconfirmed]).reshape(-1, 4), detections.boxes[remaining])
        matches, left_unconfirmed, left = assign(cost, c.new_track_iou_threshold)
        self._apply(unconfirmed, detections, [(i, remaining[j]) for i, j in matches])
        for i, _ in matches:
            unconfirmed[i].confirmed = True
        dropped = {id(unconfirmed[i]) for i in left_unconfirmed}
        remaining = [remaining[j] for j in left]
        # 4. lost, removed, born
        for track in unmatched_tracks:
            track.lost = True
        self.tracks = [
            t
            for t in self.tracks
            if id(t) not in dropped and not (t.lost and self.frame - t.last_frame > c.lost_frames)
        ]
        for j in remaining:
            self._birth(detections, j)
        return [t for t in self.tracks if t.confirmed and not t.lost and t.last_frame == self.frame]

    def _embedding_cost(self, tracks: list[Track], detections: Detections) -> np.ndarray:
        if not tracks or not len(detections):
            return np.zeros((len(tracks), len(detections)))
        embeddings = np.array([t.embedding for t in tracks])
        cost = np.clip(1.0 - embeddings @ detections.embeddings.T, 0.0, 2.0)
        measurements = np.array([kalman.box_to_measurement(b) for b in detections.boxes])
        w = self.config.motion_weight
        for i, track in enumerate(tracks):
            gate = kalman.gating_distance(track.mean, track.covariance, measurements)
            cost[i] = np.where(gate > kalman.CHI2_95_4DOF, np.inf, (1 - w) * cost[i] + w * gate)
        return cost

    def _apply(self, tracks: list[Track], detections: Detections, matches: list[tuple[int, int]]) -> None:
        m = self.config.embedding_momentum
        for i, j in matches:
            track = tracks[i]
            track.mean, track.covariance = kalman.update(
                track.mean, track.covariance, kalman.box_to_measurement(detections.boxes[j])
            )
            blended = m * track.embedding + (1 - m) * detections.embeddings[j]
            track.embedding = blended / max(np.linalg.norm(blended), 1e-12)
            track.score, track.last_frame, track.lost = float(detections.scores[j]), self.frame, False
            track.landmarks, track.detected_box = detections.landmarks[j], detections.boxes[j]
            track.landmark_scores = detections.landmark_scores[j]

    def _birth(self, detections: Detections, j: int) -> None:
        mean, covariance = kalman.initiate(kalman.box_to_measurement(detections.boxes[j]))
        track = Track(
            self._next_id,
            mean,
            covariance,
            detections.embeddings[j].copy(),
            float(detections.scores[j]),
            self.frame,
            confirmed=self.frame == 1,
            landmarks=detections.landmarks[j],
            landmark_scores=detections.landmark_scores[j],
            detected_box=detections.boxes[j],
        )
        self._next_id += 1
        self.tracks.append(track)
