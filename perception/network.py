"""FairMOT's network (Zhang et al. 2021; D6.5 §2.1) with a CenterNet multi-pose landmark head.

An encoder of ResNet basic blocks (stem to stride 4, stages at strides 4, 8, 16, 32), DLA-style
iterative up-fusion back to stride 4 (each deeper map upsampled, projected and summed into the
shallower one, then refined), and heads on the stride-4 map, a 1x1 convolution each over one of three
3x3 trunks (detection, identity, pose; FairMOT gives every head its own trunk, which costs the CPU
model twice its encoder; the pose trunk may be wider and deeper than the others):

    heatmap (1)      person centres, sigmoid            box (4)       distances to left, top, right, bottom [px/4]
    offset (2)       sub-cell centre offset             embedding (E) re-identification, L2-normalised later
    landmarks (18)   keypoint heatmaps, sigmoid         landmark_offset (2)  cell to keypoint [px/4], shared
    joints (36)      keypoints relative to the centre             by the landmarks (CenterNet), or (36) one
                     [px/4], (x, y) per landmark                  (x, y) per landmark, set near each one

Sizes are named presets: "light" (the CPU model), "light-pose" (the same with a pose trunk of two 64-wide
layers and an offset per landmark: a small person's face puts several landmarks in one cell, where one
shared offset cannot serve them all), "resnet18" and "resnet34" (the encoders' standard widths and depths).
Inputs are RGB float in [0, 1], (B, 3, H, W) with H and W multiples of 32.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

import torch
from torch import nn

from ari_twin.base.errors import ConfigError

STRIDE = 4
LANDMARKS = 18
MEAN = (0.408, 0.447, 0.470)  # per-channel input normalisation (CenterNet's figures)
STD = (0.289, 0.274, 0.278)


@dataclass(frozen=True)
class NetworkConfig:
    """Encoder widths and blocks per stage, fused width, head width, re-ID embedding size; the pose trunk's
    width and 3x3 layers, and whether each landmark has its own sub-cell offset."""

    widths: tuple[int, int, int, int] = (24, 48, 96, 192)
    blocks: tuple[int, int, int, int] = (1, 2, 2, 1)
    fused: int = 32
    head: int = 32
    embedding: int = 128
    pose_head: int = 32
    pose_layers: int = 1
    offset_per_landmark: bool = False

    def validate(self) -> None:
        """Raise ConfigError naming the bad field."""
        if len(self.widths) != 4 or len(self.blocks) != 4 or min(*self.widths, *self.blocks) < 1:
            raise ConfigError(f"widths and blocks must be 4 positive numbers each, got {self.widths} and {self.blocks}")
        if min(self.fused, self.head, self.embedding, self.pose_head, self.pose_layers) < 1:
            raise ConfigError(
                f"fused, head, embedding, pose_head and pose_layers must be >= 1, got {self.fused}, {self.head}, "
                f"{self.embedding}, {self.pose_head}, {self.pose_layers}"
            )

    def outputs(self, trunk: str) -> dict[str, int]:
        """The heads over one trunk: name -> output channels."""
        if trunk == "identity":
            return {"embedding": self.embedding}
        if trunk == "pose":
            offset = 2 * LANDMARKS if self.offset_per_landmark else 2
            return {"landmarks": LANDMARKS, "landmark_offset": offset, "joints": 2 * LANDMARKS}
        return {"heatmap": 1, "box": 4, "offset": 2}


PRESETS = {
    "light": NetworkConfig(),
    "light-pose": NetworkConfig(pose_head=64, pose_layers=2, offset_per_landmark=True),
    "resnet18": NetworkConfig(widths=(64, 128, 256, 512), blocks=(2, 2, 2, 2), fused=64, head=256),
    "resnet34": NetworkConfig(widths=(64, 128, 256, 512), blocks=(3, 4, 6, 3), fused=64, head=256),
}
TRUNKS = ("detection", "identity", "pose")
HEATMAP_PRIOR = -2.19  # sigmoid(-2.19) = 0.1: CenterNet's bias for heatmap heads


def _conv_bn(cin: int, cout: int, stride: int = 1, kernel: int = 3) -> nn.Sequential:
    return nn.Sequential(
        nn.Conv2d(cin, cout, kernel, stride, kernel // 2, bias=False), nn.BatchNorm2d(cout), nn.ReLU(inplace=True)
    )


class BasicBlock(nn.Module):
    """ResNet's basic block: two 3x3 convolutions with a (projected) shortcut."""

    def __init__(self, cin: int, cout: int, stride: int) -> None:
        super().__init__()
        self.conv1 = _conv_bn(cin, cout, stride)
        self.conv2 = nn.Sequential(nn.Conv2d(cout, cout, 3, 1, 1, bias=False), nn.BatchNorm2d(cout))
        self.shortcut = (
            nn.Identity()
            if stride == 1 and cin == cout
            else nn.Sequential(nn.Conv2d(cin, cout, 1, stride, bias=False), nn.BatchNorm2d(cout))
        )

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return torch.relu(self.conv2(self.conv1(x)) + self.shortcut(x))


class UpFusion(nn.Module):
    """DLA-style iterative deep aggregation: from the deepest map up, project to `fused` channels,
    upsample x2, add to the next shallower (projected) map, refine with a 3x3 convolution."""

    def __init__(self, widths: tuple[int, ...], fused: int) -> None:
        super().__init__()
        self.project = nn.ModuleList(_conv_bn(w, fused, kernel=1) for w in widths)
        self.refine = nn.ModuleList(_conv_bn(fused, fused) for _ in widths[:-1])

    def forward(self, features: list[torch.Tensor]) -> torch.Tensor:
        x = self.project[-1](features[-1])
        for level in range(len(features) - 2, -1, -1):
            up = nn.functional.interpolate(x, size=features[level].shape[-2:], mode="bilinear", align_corners=False)
            x = self.refine[level](self.project[level](features[level]) + up)
        return x


class FairMOTNet(nn.Module):
    """Encoder, up-fusion to stride 4, and the detection, re-ID and landmark heads (see the module docstring)."""

    mean: torch.Tensor
    std: torch.Tensor

    def __init__(self, config: NetworkConfig | None = None) -> None:
        super().__init__()
        self.config = config or NetworkConfig()
        self.config.validate()
        w, b = self.config.widths, self.config.blocks
        self.stem = nn.Sequential(_conv_bn(3, w[0] // 2, stride=2), _conv_bn(w[0] // 2, w[0], stride=2))
        stages, cin = [], w[0]
        for k, (width, count) in enumerate(zip(w, b)):
            layers = [BasicBlock(cin, width, 1 if k == 0 else 2)] + [
                BasicBlock(width, width, 1) for _ in range(count - 1)
            ]
            stages.append(nn.Sequential(*layers))
            cin = width
        self.stages = nn.ModuleList(stages)
        self.fusion = UpFusion(w, self.config.fused)
        c = self.config
        shape = {"detection": (c.head, 1), "identity": (c.head, 1), "pose": (c.pose_head, c.pose_layers)}
        self.trunks = nn.ModuleDict(
            {
                trunk: nn.Sequential(
                    *(
                        layer
                        for k in range(layers)
                        for layer in (nn.Conv2d(c.fused if k == 0 else width, width, 3, padding=1), nn.ReLU(True))
                    )
                )
                for trunk, (width, layers) in shape.items()
            }
        )
        self.heads = nn.ModuleDict(
            {
                name: nn.Conv2d(shape[trunk][0], channels, 1)
                for trunk in TRUNKS
                for name, channels in c.outputs(trunk).items()
            }
        )
        for name in ("heatmap", "landmarks"):
            nn.init.constant_(self.heads[name].bias, HEATMAP_PRIOR)  # type: ignore[arg-type]
        self.register_buffer("mean", torch.tensor(MEAN).view(1, 3, 1, 1), persistent=False)
        self.register_buffer("std", torch.tensor(STD).view(1, 3, 1, 1), persistent=False)

    def forward(self, images: torch.Tensor) -> dict[str, torch.Tensor]:
        """images (B, 3, H, W) in [0, 1] -> each head's raw map (B, C, H/4, W/4); heatmaps as logits."""
        if images.ndim != 4 or images.shape[1] != 3 or images.shape[2] % 32 or images.shape[3] % 32:
            raise ConfigError(f"images must be (B, 3, H, W) with H and W multiples of 32, got {tuple(images.shape)}")
        x = self.stem((images - self.mean) / self.std)
        features = []
        for stage in self.stages:
            x = stage(x)
            features.append(x)
        fused = self.fusion(features)
        out = {}
        for trunk in TRUNKS:
            shared = self.trunks[trunk](fused)
            out.update({name: self.heads[name](shared) for name in self.config.outputs(trunk)})
        return out


def fused_for_inference(net: FairMOTNet) -> FairMOTNet:
    """A copy of the network in eval mode with every BatchNorm folded into the convolution before it
    (w' = w g / sqrt(v + e), b' = beta + (b - m) g / sqrt(v + e)) and channels-last weights: the same
    outputs (to float rounding), fewer passes over memory on the CPU."""
    fused = copy.deepcopy(net).eval()
    for module in fused.modules():
        if not isinstance(module, nn.Sequential):
            continue
        layers = list(module)
        for k in range(len(layers) - 1):
            conv, norm = layers[k], layers[k + 1]
            if isinstance(conv, nn.Conv2d) and isinstance(norm, nn.BatchNorm2d):
                mean, var = norm.running_mean, norm.running_var
                assert mean is not None and var is not None  # eval-mode BatchNorm keeps running statistics
                scale = norm.weight.detach() / torch.sqrt(var + norm.eps)
                bias = conv.bias.detach() if conv.bias is not None else torch.zeros_like(mean)
                folded = copy.deepcopy(conv)
                folded.weight = nn.Parameter(conv.weight.detach() * scale.view(-1, 1, 1, 1))
                folded.bias = nn.Parameter(norm.bias.detach() + (bias - mean) * scale)
                module[k], module[k + 1] = folded, nn.Identity()
                layers[k], layers[k + 1] = folded, module[k + 1]
    return fused.to(memory_format=torch.channels_last)  # type: ignore[call-overload]
