"""Training the FairMOT + multi-pose network from scratch on a twin dataset, resumably.

Crops of the training split (random scale, flip, colour), Adam with a linear warm-up and cosine decay,
FairMOT's uncertainty-weighted loss. Every `checkpoint_every` steps the run writes OUT/last.pt (network,
loss, optimiser, step); every `validate_every` steps it measures the loss on full-resolution validation
frames and keeps the best as OUT/best.pt. TensorBoard logs go to OUT/tensorboard. A rerun with the same
configuration continues from OUT/last.pt; another configuration in the same folder is refused.
"""

from __future__ import annotations

import dataclasses
import json
import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from tqdm import tqdm

from ari_twin.base.checkpoint import CheckpointError, read_checkpoint, restore_modules, save_checkpoint
from ari_twin.base.errors import ConfigError
from ari_twin.base.jsonio import write_json
from ari_twin.perception.dataset_plan import CAMERAS
from ari_twin.perception.losses import FairMOTLoss, detection_total
from ari_twin.perception.mot_data import TrainingCrops, read_image, read_sequence, sequence_folders
from ari_twin.perception.network import PRESETS, FairMOTNet, NetworkConfig
from ari_twin.perception.targets import (
    LANDMARK_OFFSET_REACH,
    LANDMARK_RADIUS,
    OFFSET_WEIGHTS,
    LandmarkEncoding,
    build_targets,
)

KIND = "FairMOT"
VALIDATION_FRAMES = 48  # full-resolution validation frames, spread over the validation sequences
MAX_OFFSET_REACH = 8  # cells
MAX_LANDMARK_RADIUS = 32  # cells


@dataclass(frozen=True, kw_only=True)
class TrainConfig:
    """A training run: dataset folder, camera, network preset (or a network to start from), crop (H, W) [px],
    the landmark offsets' reach [cells] and loss weights and the heatmap radius [cells] (`perception.targets`),
    batch, steps, learning rate, seed."""

    dataset: str
    camera: str = "fisheye"  # which of the dataset's cameras (perception.dataset_plan.CAMERAS)
    network: str = "light"
    initial_weights: str | None = None  # a network with the preset's encoder to start from (fine-tuning), else scratch
    embedding: int = 128
    crop: tuple[int, int] = (224, 384)
    landmark_offset_reach: int | None = None  # cells around a landmark that regress its offset (offset_reach)
    landmark_offset_weights: str = OFFSET_WEIGHTS[0]  # "gaussian": the landmark's Gaussian; "uniform"
    landmark_radius: int | None = LANDMARK_RADIUS  # landmark Gaussians' radius at most [cells]; None: the person's
    batch: int = 8
    steps: int = 5000
    learning_rate: float = 1e-3
    warmup_steps: int = 200
    seed: int = 0
    checkpoint_every: int = 100
    validate_every: int = 500
    threads: int = 2
    device: str = "cpu"

    def validate(self) -> None:
        """Raise ConfigError naming the bad field."""
        if self.camera not in CAMERAS:
            raise ConfigError(f"unknown camera '{self.camera}'; valid: {', '.join(CAMERAS)}")
        if self.network not in PRESETS:
            raise ConfigError(f"unknown network '{self.network}'; valid: {', '.join(PRESETS)}")
        if len(self.crop) != 2 or any(c < 32 or c % 32 for c in self.crop):
            raise ConfigError(f"crop must be (H, W), multiples of 32 and >= 32, got {self.crop}")
        reach = self.offset_reach()
        if not 0 <= reach <= MAX_OFFSET_REACH:
            raise ConfigError(f"landmark_offset_reach must be 0..{MAX_OFFSET_REACH} cells, got {reach}")
        if reach and not self.network_config().offset_per_landmark:
            raise ConfigError(
                f"landmark_offset_reach {reach} needs a network with an offset per landmark (light-pose): "
                f"one shared offset map cannot point at several landmarks from a cell"
            )
        if self.landmark_offset_weights not in OFFSET_WEIGHTS:
            raise ConfigError(
                f"unknown landmark_offset_weights '{self.landmark_offset_weights}'; valid: {', '.join(OFFSET_WEIGHTS)}"
            )
        radius = self.landmark_radius
        if radius is not None and not 0 <= radius <= MAX_LANDMARK_RADIUS:
            raise ConfigError(f"landmark_radius must be 0..{MAX_LANDMARK_RADIUS} cells or None, got {radius}")
        positive = {"batch": self.batch, "steps": self.steps, "embedding": self.embedding, "threads": self.threads}
        for name, value in positive.items():
            if value < 1:
                raise ConfigError(f"{name} must be >= 1, got {value}")
        if not 0 < self.learning_rate < 1:
            raise ConfigError(f"learning_rate must be in (0, 1), got {self.learning_rate}")
        if self.device != "cpu" and not (self.device.startswith("cuda") and torch.cuda.is_available()):
            raise ConfigError(f"device '{self.device}' is not available here (cpu, or cuda when a GPU is)")

    def offset_reach(self) -> int:
        """The landmark offsets' reach [cells]: as set, else LANDMARK_OFFSET_REACH for a network with an offset
        per landmark and 0 (the landmark's cell, CenterNet's) for one with a shared offset map."""
        if self.landmark_offset_reach is not None:
            return self.landmark_offset_reach
        return LANDMARK_OFFSET_REACH if self.network_config().offset_per_landmark else 0

    def landmark_encoding(self) -> LandmarkEncoding:
        """The landmark targets' offset reach and weights and heatmap radius of this run."""
        return LandmarkEncoding(self.offset_reach(), self.landmark_radius, self.landmark_offset_weights)

    def network_config(self) -> NetworkConfig:
        """The preset with this run's embedding size."""
        return dataclasses.replace(PRESETS[self.network], embedding=self.embedding)


# Network options added after the first checkpoints were written, with the values those checkpoints have.
LATER_OPTIONS = {"pose_head": 32, "pose_layers": 1, "offset_per_landmark": False}


def checkpoint_shape(config: NetworkConfig) -> list[int]:
    """The sizes a network checkpoint is checked against."""
    later = [int(getattr(config, name)) for name in LATER_OPTIONS]
    return [*config.widths, *config.blocks, config.fused, config.head, config.embedding, *later]


def save_network(path: Path, net: FairMOTNet, extra: dict | None = None) -> Path:
    """The network alone (float16 weights: a few MB), loadable with `load_network`."""
    weights = {k: v.detach().cpu().half() if v.is_floating_point() else v.cpu() for k, v in net.state_dict().items()}
    config = dataclasses.asdict(net.config)
    return save_checkpoint(
        path, KIND, checkpoint_shape(net.config), {"network": weights, "config": config, **(extra or {})}
    )


def load_network(path: Path | str) -> FairMOTNet:
    """A network saved by `save_network` (or a training checkpoint), in eval mode on the CPU."""
    state = read_checkpoint(path)
    if state.get("kind") != KIND or not isinstance(state.get("config"), dict):
        raise CheckpointError(f"{path} is not a {KIND} network checkpoint")
    saved = state["config"]
    try:
        config = NetworkConfig(
            widths=tuple(saved["widths"]),  # type: ignore[arg-type]
            blocks=tuple(saved["blocks"]),  # type: ignore[arg-type]
            fused=int(saved["fused"]),
            head=int(saved["head"]),
            embedding=int(saved["embedding"]),
            pose_head=int(saved.get("pose_head", LATER_OPTIONS["pose_head"])),
            pose_layers=int(saved.get("pose_layers", LATER_OPTIONS["pose_layers"])),
            offset_per_landmark=bool(saved.get("offset_per_landmark", LATER_OPTIONS["offset_per_landmark"])),
        )
    except (KeyError, TypeError, ValueError) as err:
        raise CheckpointError(f"{path}: bad network configuration ({err})") from err
    shape = list(state["shape"])
    if len(shape) == len(checkpoint_shape(config)) - len(LATER_OPTIONS):  # written before those options
        shape += [int(v) for v in LATER_OPTIONS.values()]
    if checkpoint_shape(config) != shape:
        raise CheckpointError(f"{path}: its shape {state['shape']} does not match its configuration")
    net = FairMOTNet(config)
    weights = {k: v.float() if v.is_floating_point() else v for k, v in state["network"].items()}
    restore_modules(path, {"network": weights}, network=net)
    return net.eval()


def _learning_rate(config: TrainConfig, step: int) -> float:
    if step < config.warmup_steps:
        return config.learning_rate * (step + 1) / config.warmup_steps
    progress = (step - config.warmup_steps) / max(1, config.steps - config.warmup_steps)
    return config.learning_rate * 0.5 * (1 + math.cos(math.pi * min(progress, 1.0)))


def _claim(out: Path, config: TrainConfig) -> None:
    path = out / "config.json"
    settings = dataclasses.asdict(config)
    settings["crop"] = list(config.crop)
    if path.exists():
        existing = json.loads(path.read_text())
        resumable = {k: v for k, v in existing.items() if k not in ("steps", "device", "threads")}
        if resumable != {k: v for k, v in settings.items() if k not in ("steps", "device", "threads")}:
            raise ConfigError(f"{out} holds a run with another configuration; use another folder")
    out.mkdir(parents=True, exist_ok=True)
    write_json(path, settings)


def _initial_weights(config: TrainConfig) -> dict[str, torch.Tensor] | None:
    """The tensors of `initial_weights` that the run's network has under the same name and shape (a head of
    another shape starts afresh); ConfigError unless its encoder and fusion match. None: from scratch."""
    if config.initial_weights is None:
        return None
    start, wanted = load_network(config.initial_weights), config.network_config()
    encoder = ("widths", "blocks", "fused")
    if any(getattr(start.config, name) != getattr(wanted, name) for name in encoder):
        raise ConfigError(
            f"initial_weights: {config.initial_weights} does not have the encoder of a '{config.network}' network "
            f"(widths, blocks, fused: {start.config.widths}, {start.config.blocks}, {start.config.fused})"
        )
    shapes = {name: value.shape for name, value in FairMOTNet(wanted).state_dict().items()}
    return {name: value for name, value in start.state_dict().items() if shapes.get(name) == value.shape}


def _validation_batches(
    dataset: Path, camera: str, frames: int, encoding: LandmarkEncoding
) -> list[tuple[torch.Tensor, dict[str, torch.Tensor]]]:
    """Full-resolution validation frames with their targets (one frame a batch, landmarks as `encoding`),
    spread over the sequences."""
    sequences = [read_sequence(f) for f in sequence_folders(dataset, "val", camera)]
    every = [f for s in sequences for f in s.frames]
    picks = np.linspace(0, len(every) - 1, min(frames, len(every))).round().astype(int)
    batches = []
    for k in picks:
        frame = every[k]
        image = read_image(frame.image)
        h, w = (image.shape[0] // 32) * 32, (image.shape[1] // 32) * 32
        targets = build_targets(
            (h, w), frame.boxes, np.zeros(len(frame.boxes), np.int64), frame.landmarks, ~frame.counted, encoding
        )
        tensor = torch.from_numpy(image[:h, :w].copy()).permute(2, 0, 1).float()[None] / 255.0
        batches.append((tensor, {k: torch.from_numpy(v)[None] for k, v in targets.as_dict().items()}))
    return batches


def train(config: TrainConfig, out: Path, progress: bool = True) -> dict:
    """Train (or continue) the run in `out`; returns the summary written to OUT/summary.json."""
    config.validate()
    dataset = Path(config.dataset)
    train_sequences = [read_sequence(f) for f in sequence_folders(dataset, "train", config.camera)]
    validation = _validation_batches(dataset, config.camera, VALIDATION_FRAMES, config.landmark_encoding())
    initial = _initial_weights(config)
    _claim(out, config)
    torch.manual_seed(config.seed)
    torch.set_num_threads(config.threads)
    device = torch.device(config.device)
    crops = TrainingCrops(train_sequences, config.crop, config.seed, config.landmark_encoding())
    net = FairMOTNet(config.network_config()).to(device)
    fresh = []
    if initial is not None:
        fresh = sorted({name.rsplit(".", 1)[0] for name in net.state_dict() if name not in initial})
        net.load_state_dict(initial, strict=False)
    loss_fn = FairMOTLoss(crops.identities, config.embedding).to(device)
    optimiser = torch.optim.Adam([*net.parameters(), *loss_fn.parameters()], lr=config.learning_rate)
    step, best, history = 0, math.inf, []
    started = time.perf_counter()
    if (out / "last.pt").exists():
        state = read_checkpoint(out / "last.pt")
        restore_modules(out / "last.pt", state, network=net, loss=loss_fn, optimiser=optimiser)
        step, best, history = int(state["step"]), float(state["best"]), list(json.loads(state["history"]))
    from torch.utils.tensorboard import SummaryWriter

    writer = SummaryWriter(str(out / "tensorboard"))
    wall_before = history[-1]["wall_s"] if history else 0.0  # the earlier sessions' training time
    bar = tqdm(total=config.steps, initial=step, unit="step", disable=not progress)
    try:
        while step < config.steps:
            crops.epoch = step  # a new draw of augmentations at every pass
            loader = torch.utils.data.DataLoader(
                crops,
                batch_size=config.batch,
                shuffle=True,
                drop_last=True,
                generator=torch.Generator().manual_seed(config.seed + step),
            )
            for images, targets in loader:
                if step >= config.steps:
                    break
                for group in optimiser.param_groups:
                    group["lr"] = _learning_rate(config, step)
                net.train()
                loss, parts = loss_fn(net(images.to(device)), {k: v.to(device) for k, v in targets.items()})
                optimiser.zero_grad(set_to_none=True)
                loss.backward()
                torch.nn.utils.clip_grad_norm_(net.parameters(), 35.0)
                optimiser.step()
                step += 1
                bar.update(1)
                for name, value in {"loss": float(loss.detach()), **parts}.items():
                    writer.add_scalar(f"train/{name}", value, step)
                if step % config.validate_every == 0 or step == config.steps:
                    score = validation_loss(net, loss_fn, validation, device)
                    writer.add_scalar("val/detection_loss", score, step)
                    wall = wall_before + time.perf_counter() - started
                    history.append({"step": step, "val_detection_loss": round(score, 4), "wall_s": round(wall, 1)})
                    if score < best:
                        best = score
                        save_network(out / "best.pt", net, {"step": step, "val_detection_loss": score})
                if step % config.checkpoint_every == 0 or step == config.steps:
                    save_checkpoint(
                        out / "last.pt",
                        f"{KIND}-training",
                        checkpoint_shape(net.config),
                        {
                            "network": net.state_dict(),
                            "loss": loss_fn.state_dict(),
                            "optimiser": optimiser.state_dict(),
                            "step": step,
                            "best": best,
                            "history": json.dumps(history),
                        },
                    )
    finally:
        bar.close()
        writer.close()
    summary = {
        "config": dataclasses.asdict(config),
        "landmark_offset_reach": config.offset_reach(),  # [cells], as trained
        "identities": crops.identities,
        "fresh_from_initial_weights": fresh,  # layers that `initial_weights` had in another shape
        "frames": len(crops),
        "history": history,
    }
    write_json(out / "summary.json", summary)
    return summary


@torch.no_grad()
def validation_loss(
    net: FairMOTNet, loss_fn: FairMOTLoss, batches: list[tuple[torch.Tensor, dict]], device: torch.device
) -> float:
    """Mean detection and pose loss (the identity term left out) over full-resolution validation frames."""
    net.eval()
    total = 0.0
    for image, targets in batches:
        _, parts = loss_fn(net(image.to(device)), {k: v.to(device) for k, v in targets.items()})
        total += float(detection_total(parts))
    return total / max(len(batches), 1)
