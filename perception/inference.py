"""Running the trained network on camera frames: RGB (H, W, 3) uint8 in, Detections in the frame's pixels.

Frames are zero-padded on the right and bottom to multiples of 32 (800 x 448 needs none; the head
camera's 597 x 448 gets 11 columns), so coordinates need no rescaling. The default network is the
committed "light-pose" model, `perception/weights/fairmot_light_pose.pt`, fine-tuned (twice) from the first
light model `fairmot_light.pt` (kept: the head-camera network `fairmot_light_head.pt` was fine-tuned from it);
see results/perception/README.md.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

from ari_twin.base.errors import ConfigError
from ari_twin.perception.decode import Detections, decode
from ari_twin.perception.losses import gather
from ari_twin.perception.network import STRIDE, FairMOTNet, fused_for_inference
from ari_twin.perception.train import load_network

DEFAULT_WEIGHTS = Path(__file__).resolve().parent / "weights" / "fairmot_light_pose.pt"
HEAD_CAMERA_WEIGHTS = DEFAULT_WEIGHTS.with_name("fairmot_light_head.pt")  # fine-tuned on the head camera's frames


class Perceiver:
    """The network with its decoding: `detect(frame)`; `maps(frame)` for the raw outputs."""

    def __init__(self, net: FairMOTNet, threshold: float = 0.4) -> None:
        if not 0 < threshold < 1:
            raise ConfigError(f"detection threshold must be in (0, 1), got {threshold}")
        self.net = fused_for_inference(net)
        self.threshold = threshold

    @classmethod
    def load(cls, path: Path | str | None = None, threshold: float = 0.4) -> Perceiver:
        """The network saved at `path` (default: the committed light model)."""
        return cls(load_network(path or DEFAULT_WEIGHTS), threshold)

    @torch.inference_mode()
    def maps(self, frame: np.ndarray) -> dict[str, torch.Tensor]:
        """The network's raw maps (1, C, H'/4, W'/4) of one frame (H, W, 3) uint8, padded to H', W'."""
        if frame.ndim != 3 or frame.shape[2] != 3 or frame.dtype != np.uint8:
            raise ConfigError(f"a frame must be (H, W, 3) uint8, got {frame.shape} {frame.dtype}")
        h, w = frame.shape[:2]
        padded = np.zeros((-(-h // 32) * 32, -(-w // 32) * 32, 3), np.uint8)
        padded[:h, :w] = frame
        image = torch.from_numpy(padded).permute(2, 0, 1)[None].float() / 255.0
        return self.net(image.contiguous(memory_format=torch.channels_last))

    def detect(self, frame: np.ndarray) -> Detections:
        """People in one frame, boxes clipped to it."""
        return self.detect_with_maps(frame)[0]

    def detect_with_maps(self, frame: np.ndarray) -> tuple[Detections, dict[str, torch.Tensor]]:
        """People in one frame (boxes clipped to it) and the network's maps they were decoded from."""
        maps = self.maps(frame)
        detections = decode(maps, self.threshold)[0]
        h, w = frame.shape[:2]
        detections.boxes[:, [0, 2]] = detections.boxes[:, [0, 2]].clip(0, w - 1)
        detections.boxes[:, [1, 3]] = detections.boxes[:, [1, 3]].clip(0, h - 1)
        return detections, maps


def embeddings_at(maps: dict[str, torch.Tensor], boxes: np.ndarray) -> np.ndarray:
    """Unit re-ID embeddings (N, E) read at the centres of boxes (N, 4) [px] (for given boxes, e.g. ground truth)."""
    emb = maps["embedding"]
    h, w = emb.shape[-2:]
    centres = np.column_stack([(boxes[:, 0] + boxes[:, 2]) / 2, (boxes[:, 1] + boxes[:, 3]) / 2]) / STRIDE
    cells = np.clip(np.floor(centres).astype(int), 0, [w - 1, h - 1])
    index = torch.from_numpy(cells[:, 1] * w + cells[:, 0])[None]
    return torch.nn.functional.normalize(gather(emb, index)[0], dim=1).numpy()
