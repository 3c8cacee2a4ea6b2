"""FairMOT's losses with the multi-pose terms, balanced by learned uncertainty (Kendall et al. 2018).

Detection: CenterNet focal loss on the centre heatmap, L1 on the ltrb box (weight 0.1) and centre
offset; pose (CenterNet multi-pose): L1 on the landmarks relative to the centre, focal loss on the
landmark heatmaps, L1 on their offsets at the cells near each landmark, a mean weighted by the targets'
offset mask (the landmark's Gaussian, or 1: `perception.targets`) (each landmark's own offset map, when the
network has one per landmark, else the shared one against every landmark's target).
Identity: the embedding at each centre, L2-normalised and scaled by sqrt(2) log(nID - 1), classified over
the training identities with cross-entropy.
Total (FairMOT eq. 7): 0.5 (exp(-s_det) L_det + exp(-s_id) L_id + s_det + s_id), s learned,
initialised at FairMOT's -1.85 and -1.05.
"""

from __future__ import annotations

import math

import torch
from torch import nn

BOX_WEIGHT = 0.1  # FairMOT's wh_weight


def focal_loss(logits: torch.Tensor, target: torch.Tensor, ignore: torch.Tensor | None = None) -> torch.Tensor:
    """CenterNet's penalty-reduced focal loss (alpha 2, beta 4) over heatmap logits; mean over positives."""
    prediction = torch.sigmoid(logits).clamp(1e-4, 1 - 1e-4)
    positive = target.eq(1).float()
    negative = 1.0 - positive
    if ignore is not None:
        negative = negative * (1.0 - ignore)
    positive_loss = torch.log(prediction) * (1 - prediction) ** 2 * positive
    negative_loss = torch.log(1 - prediction) * prediction**2 * (1 - target) ** 4 * negative
    count = positive.sum()
    return -(positive_loss.sum() + negative_loss.sum()) / count.clamp(min=1.0)


def gather(feature: torch.Tensor, index: torch.Tensor) -> torch.Tensor:
    """feature (B, C, h, w) at flat cell indices (B, K) -> (B, K, C)."""
    b, c = feature.shape[:2]
    flat = feature.view(b, c, -1).permute(0, 2, 1)
    return flat.gather(1, index.unsqueeze(-1).expand(-1, -1, c))


def landmark_offset_loss(prediction: torch.Tensor, target: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
    """Masked L1 of a landmark offset map, shared (B, 2, h, w) or one per landmark (B, 36, h, w), against the
    targets (B, 18, 2, h, w) where mask (B, 18, 1, h, w) is set."""
    b, _, h, w = prediction.shape
    return masked_l1(prediction.view(b, -1, 2, h, w).expand_as(target), target, mask)


def masked_l1(prediction: torch.Tensor, target: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
    """The mean of |prediction - target| weighted by mask (0 where unset; 0/1 or weights), which broadcasts."""
    mask = mask.expand_as(target) if mask.shape != target.shape else mask
    return (torch.abs(prediction - target) * mask).sum() / mask.sum().clamp(min=1e-4)


def detection_total(parts: dict) -> torch.Tensor:
    """L_det: the detection and pose terms of a loss's parts, weighted (box 0.1, the others 1)."""
    return (
        parts["heatmap"]
        + BOX_WEIGHT * parts["box"]
        + parts["offset"]
        + parts["joints"]
        + parts["landmarks"]
        + parts["landmark_offset"]
    )


class FairMOTLoss(nn.Module):
    """The weighted sum of every head's loss; `identities` is the number of training identities."""

    def __init__(self, identities: int, embedding: int) -> None:
        super().__init__()
        self.classifier = nn.Linear(embedding, max(identities, 2))
        self.embedding_scale = math.sqrt(2) * math.log(max(identities - 1, 2))
        self.s_det = nn.Parameter(torch.tensor(-1.85))
        self.s_id = nn.Parameter(torch.tensor(-1.05))

    def forward(self, out: dict[str, torch.Tensor], t: dict[str, torch.Tensor]) -> tuple[torch.Tensor, dict]:
        """Total loss and its parts (floats) from the network's outputs and a batch of Targets."""
        mask = t["mask"].unsqueeze(-1)
        parts = {
            "heatmap": focal_loss(out["heatmap"], t["heatmap"], t["ignore"]),
            "box": masked_l1(gather(out["box"], t["index"]), t["box"], mask),
            "offset": masked_l1(gather(out["offset"], t["index"]), t["offset"], mask),
            "joints": masked_l1(gather(out["joints"], t["index"]), t["joints"], t["joints_mask"]),
            "landmarks": focal_loss(out["landmarks"], t["landmark_heatmap"]),
            "landmark_offset": landmark_offset_loss(
                out["landmark_offset"], t["landmark_offset"], t["landmark_offset_mask"]
            ),
        }
        detection = detection_total(parts)
        embeddings = gather(out["embedding"], t["index"])[t["mask"] > 0]
        labels = t["identity"][t["mask"] > 0]
        if len(labels):
            logits = self.classifier(self.embedding_scale * nn.functional.normalize(embeddings, dim=1))
            identity = nn.functional.cross_entropy(logits, labels)
        else:
            identity = embeddings.sum() * 0.0
        parts["identity"] = identity
        total = 0.5 * (torch.exp(-self.s_det) * detection + torch.exp(-self.s_id) * identity + self.s_det + self.s_id)
        return total, {name: float(value.detach()) for name, value in parts.items()}
