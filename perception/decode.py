"""From the network's maps to detections: boxes, scores, re-ID embeddings and 18 landmarks per person.

Centres are the local maxima (3x3) of the centre heatmap above a score; a box is the centre cell plus
its offset, minus/plus the ltrb distances; the embedding is read at the centre and L2-normalised.
Landmarks follow CenterNet's multi-pose decoding: each is regressed from the centre, then snapped to
the nearest peak of its own heatmap when that peak lies inside the person's box and scores at least
LANDMARK_PEAK_SCORE (its score is then the peak's, else 0). A snapped landmark is the peak's cell plus its
offset, then refined: moved to the cell that lands in plus that cell's offset (PersonLab refines its
keypoints along the offsets the same way; the offsets are trained most closely at the landmark's own cell).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from ari_twin.perception.network import LANDMARKS, STRIDE

LANDMARK_PEAK_SCORE = 0.1
MAX_DETECTIONS = 100


@dataclass
class Detections:
    """N people in one image, in input pixels: boxes (N, 4) x0 y0 x1 y1, scores (N,), embeddings (N, E)
    unit vectors, landmarks (N, 18, 2), landmark scores (N, 18)."""

    boxes: np.ndarray
    scores: np.ndarray
    embeddings: np.ndarray
    landmarks: np.ndarray
    landmark_scores: np.ndarray

    def __len__(self) -> int:
        return len(self.scores)

    def subset(self, keep: np.ndarray) -> Detections:
        """The detections selected by a boolean mask or index array."""
        return Detections(
            self.boxes[keep], self.scores[keep], self.embeddings[keep], self.landmarks[keep], self.landmark_scores[keep]
        )


def _peaks(heat: torch.Tensor, k: int) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Top-k local maxima of heat (C, h, w) per channel: scores (C, k), xs (C, k), ys (C, k) [cells]."""
    pooled = torch.nn.functional.max_pool2d(heat.unsqueeze(0), 3, stride=1, padding=1)[0]
    heat = heat * (pooled == heat)
    c, h, w = heat.shape
    scores, index = heat.view(c, -1).topk(min(k, h * w), dim=1)
    return scores, (index % w).float(), (index // w).float()


def decode(out: dict[str, torch.Tensor], threshold: float = 0.4) -> list[Detections]:
    """Detections of every image of a batch of network outputs (the maps of `FairMOTNet.forward`)."""
    results = []
    for b in range(out["heatmap"].shape[0]):
        heat = torch.sigmoid(out["heatmap"][b])
        scores, xs, ys = (v[0] for v in _peaks(heat, MAX_DETECTIONS))
        keep = scores >= threshold
        scores, xs, ys = scores[keep], xs[keep], ys[keep]
        cells = (ys * heat.shape[-1] + xs).long()
        flat = {name: out[name][b].flatten(1)[:, cells].T for name in ("box", "offset", "embedding", "joints")}
        cx, cy = xs + flat["offset"][:, 0], ys + flat["offset"][:, 1]
        ltrb = flat["box"]
        boxes = torch.stack([cx - ltrb[:, 0], cy - ltrb[:, 1], cx + ltrb[:, 2], cy + ltrb[:, 3]], dim=1) * STRIDE
        regressed = (flat["joints"].view(-1, LANDMARKS, 2) + torch.stack([xs, ys], 1)[:, None]) * STRIDE
        landmarks, landmark_scores = _snap_landmarks(out, b, regressed, boxes)
        embeddings = torch.nn.functional.normalize(flat["embedding"], dim=1)
        results.append(
            Detections(boxes.numpy(), scores.numpy(), embeddings.numpy(), landmarks.numpy(), landmark_scores.numpy())
        )
    return results


def _snap_landmarks(
    out: dict[str, torch.Tensor], b: int, regressed: torch.Tensor, boxes: torch.Tensor
) -> tuple[torch.Tensor, torch.Tensor]:
    """Regressed landmarks (N, 18, 2) [px] moved to the nearest heatmap peak inside the box, with scores."""
    n = len(regressed)
    if n == 0:
        return regressed, torch.zeros((0, LANDMARKS))
    heat = torch.sigmoid(out["landmarks"][b])
    scores, xs, ys = _peaks(heat, 2 * n + 10)  # (18, M)
    w = heat.shape[-1]
    cells = (ys * w + xs).long()
    # (18, 2, h*w): one offset map per landmark, or the shared one for all (as the loss reads them)
    offset = out["landmark_offset"][b].flatten(1).view(-1, 2, heat[0].numel())
    offset = offset.expand(LANDMARKS, -1, -1)
    px = (xs + offset[:, 0].gather(1, cells)) * STRIDE
    py = (ys + offset[:, 1].gather(1, cells)) * STRIDE
    peaks = torch.stack([px, py], -1)  # (18, M, 2)
    distance = torch.linalg.norm(regressed[:, :, None, :] - peaks[None], dim=-1)  # (N, 18, M)
    distance = torch.where(scores[None] >= LANDMARK_PEAK_SCORE, distance, torch.full_like(distance, np.inf))
    nearest = distance.argmin(-1)  # (N, 18)
    chosen = peaks[torch.arange(LANDMARKS)[None], nearest]  # (N, 18, 2)
    chosen_score = scores[torch.arange(LANDMARKS)[None], nearest]
    inside = (
        (chosen[..., 0] >= boxes[:, None, 0])
        & (chosen[..., 0] <= boxes[:, None, 2])
        & (chosen[..., 1] >= boxes[:, None, 1])
        & (chosen[..., 1] <= boxes[:, None, 3])
        & torch.isfinite(distance.min(-1).values)
    )
    landmarks = torch.where(inside[..., None], _refined(chosen, offset, (heat.shape[-2], heat.shape[-1])), regressed)
    return landmarks, torch.where(inside, chosen_score, torch.zeros_like(chosen_score))


def _refined(points: torch.Tensor, offset: torch.Tensor, shape: tuple[int, int]) -> torch.Tensor:
    """Landmarks (N, 18, 2) [px] moved to their cell plus that cell's offset, from offset (18, 2, h*w) [cells]
    on maps of `shape` (h, w)."""
    h, w = shape
    cells = torch.floor(points / STRIDE)
    cx, cy = cells[..., 0].clamp(0, w - 1), cells[..., 1].clamp(0, h - 1)
    index = (cy * w + cx).long().T  # (18, N)
    moved = torch.stack([cx.T + offset[:, 0].gather(1, index), cy.T + offset[:, 1].gather(1, index)], -1)
    return moved.transpose(0, 1) * STRIDE
