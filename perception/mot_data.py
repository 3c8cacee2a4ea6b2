"""Reading a twin dataset (`perception.dataset`'s layout) and serving augmented training crops.

A frame's people come from gt/gt.txt (full boxes, visibility) joined with keypoints.json (18
landmarks with COCO flags) by frame and track id. People counted by the evaluation are those with
visibility >= MIN_VISIBILITY and full-box height >= MIN_HEIGHT_PX; the others are "don't care" (the
training ignores their region). Training crops: random scale, a crop around a random person (or
anywhere), horizontal flip with left and right landmarks swapped, small colour jitter.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
import torch

from ari_twin.base.errors import ConfigError
from ari_twin.perception.network import LANDMARKS
from ari_twin.perception.targets import DEFAULT_ENCODING, LandmarkEncoding, build_targets
from ari_twin.sim.people.avatar import LANDMARK_NAMES

MIN_VISIBILITY = 0.25
MIN_HEIGHT_PX = 24.0
# Landmark j's mirror image (left <-> right) for horizontal flips.
FLIP_PERMUTATION = np.array(
    [
        LANDMARK_NAMES.index(n.replace("left", "#").replace("right", "left").replace("#", "right"))
        for n in LANDMARK_NAMES
    ]
)


@dataclass
class FrameLabels:
    """One frame: image file, full boxes (N, 4) x0 y0 x1 y1 [px], track ids (N,), visibility (N,),
    landmarks (N, 18, 3) x, y [px] and flag, distances (N,) [m] from the camera (NaN where not recorded)."""

    image: Path
    boxes: np.ndarray
    track_ids: np.ndarray
    visibility: np.ndarray
    landmarks: np.ndarray
    distances: np.ndarray | None = None

    @property
    def counted(self) -> np.ndarray:
        """(N,) bool: people the evaluation counts (not "don't care")."""
        return (self.visibility >= MIN_VISIBILITY) & (self.boxes[:, 3] - self.boxes[:, 1] >= MIN_HEIGHT_PX)


@dataclass
class SequenceLabels:
    """A sequence's name, folder, image size (W, H), frame rate and frames."""

    name: str
    folder: Path
    size: tuple[int, int]
    fps: float
    frames: list[FrameLabels]


def sequence_folders(root: Path, split: str, camera: str = "fisheye") -> list[Path]:
    """The sequence folders of a split for one camera, sorted; ConfigError when there are none."""
    folders = sorted(p for p in (Path(root) / split).glob(f"*-{camera}") if (p / "seqinfo.ini").is_file())
    if not folders:
        raise ConfigError(f"{root}: no {camera} sequences in split '{split}' (made by `ari-twin dataset`?)")
    return folders


def read_sequence(folder: Path) -> SequenceLabels:
    """A sequence's labels from seqinfo.ini, gt/gt.txt and keypoints.json."""
    info = dict(line.split("=", 1) for line in (folder / "seqinfo.ini").read_text().splitlines() if "=" in line)
    try:
        size, frames = (int(info["imWidth"]), int(info["imHeight"])), int(info["seqLength"])
        gt = folder / "gt" / "gt.txt"
        rows = np.loadtxt(gt, delimiter=",", ndmin=2).reshape(-1, 9) if gt.stat().st_size else np.zeros((0, 9))
        coco = json.loads((folder / "keypoints.json").read_text())
    except (KeyError, ValueError, OSError) as err:
        raise ConfigError(f"{folder}: not a readable sequence ({err})") from err
    marks = {
        (a["image_id"], a["track_id"]): np.asarray(a["keypoints"], np.float32).reshape(LANDMARKS, 3)
        for a in coco["annotations"]
    }
    distance = {(a["image_id"], a["track_id"]): a.get("distance_m", np.nan) for a in coco["annotations"]}
    labels = []
    for f in range(1, frames + 1):
        here = rows[rows[:, 0] == f]
        ids = here[:, 1].astype(int)
        boxes = np.column_stack([here[:, 2], here[:, 3], here[:, 2] + here[:, 4], here[:, 3] + here[:, 5]])
        landmarks = (
            np.stack([marks.get((f, i), np.zeros((LANDMARKS, 3), np.float32)) for i in ids])
            if len(ids)
            else np.zeros((0, LANDMARKS, 3), np.float32)
        )
        image = folder / "img1" / f"{f:06d}{info.get('imExt', '.jpg')}"
        distances = np.array([distance.get((f, i), np.nan) for i in ids], np.float32)
        labels.append(
            FrameLabels(image, boxes.astype(np.float32), ids, here[:, 8].astype(np.float32), landmarks, distances)
        )
    return SequenceLabels(folder.name, folder, size, float(info.get("frameRate", 30)), labels)


def read_image(path: Path) -> np.ndarray:
    """An RGB uint8 image (H, W, 3); ConfigError when it cannot be read."""
    image = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if image is None:
        raise ConfigError(f"cannot read image {path}")
    return cv2.cvtColor(image, cv2.COLOR_BGR2RGB)


class TrainingCrops(torch.utils.data.Dataset):
    """Augmented crops (3, H, W) in [0, 1] with their Targets, over every frame of the given sequences.

    Identities are numbered over the sequences: (sequence, track id) -> 0..identities-1."""

    def __init__(
        self,
        sequences: list[SequenceLabels],
        crop: tuple[int, int] = (224, 384),
        seed: int = 0,
        encoding: LandmarkEncoding = DEFAULT_ENCODING,
    ) -> None:
        self.crop = crop
        self.encoding = encoding
        self.frames = [(s.name, frame) for s in sequences for frame in s.frames]
        keys = sorted({(s.name, int(i)) for s in sequences for f in s.frames for i in f.track_ids})
        self.identity = {key: k for k, key in enumerate(keys)}
        self.seed = seed
        self.epoch = 0

    @property
    def identities(self) -> int:
        """How many distinct people the training sequences hold."""
        return len(self.identity)

    def __len__(self) -> int:
        return len(self.frames)

    def __getitem__(self, item: int) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
        rng = np.random.default_rng([self.seed, self.epoch, item])
        name, frame = self.frames[item]
        image, boxes, marks = augment(
            read_image(frame.image), frame.boxes, frame.landmarks, self.crop, frame.counted, rng
        )
        ids = np.array([self.identity[(name, int(i))] for i in frame.track_ids], np.int64)
        targets = build_targets(self.crop, boxes, ids, marks, ~frame.counted, self.encoding)
        tensors = {k: torch.from_numpy(v) for k, v in targets.as_dict().items()}
        return torch.from_numpy(image).permute(2, 0, 1).float() / 255.0, tensors


def augment(
    image: np.ndarray,
    boxes: np.ndarray,
    landmarks: np.ndarray,
    crop: tuple[int, int],
    counted: np.ndarray,
    rng: np.random.Generator,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A random crop (H, W) of the image scaled by 0.8..1.25 (around a counted person 80 % of the time),
    flipped half the time, colour-jittered; boxes and landmarks moved with it (flags kept). Coordinates
    are the dataset's: pixel i's centre at i, so a scale s maps x to (x + 0.5) s - 0.5 (as cv2.resize
    samples) and a flip maps x to W - 1 - x."""
    scale = float(rng.uniform(0.8, 1.25))
    h, w = image.shape[:2]
    size = (round(w * scale), round(h * scale))
    scaled = cv2.resize(image, size, interpolation=cv2.INTER_LINEAR)
    factor = np.array([size[0] / w, size[1] / h], np.float32)  # the scale each axis got
    boxes = (boxes + 0.5) * np.tile(factor, 2) - 0.5
    landmarks = landmarks.copy()
    landmarks[..., :2] = (landmarks[..., :2] + 0.5) * factor - 0.5
    ch, cw = crop
    sh, sw = scaled.shape[:2]
    if counted.any() and rng.random() < 0.8:
        person = rng.choice(np.flatnonzero(counted))
        cx, cy = (boxes[person, 0] + boxes[person, 2]) / 2, (boxes[person, 1] + boxes[person, 3]) / 2
        x0 = int(np.clip(cx - rng.uniform(0.2, 0.8) * cw, 0, max(sw - cw, 0)))
        y0 = int(np.clip(cy - rng.uniform(0.2, 0.8) * ch, 0, max(sh - ch, 0)))
    else:
        x0, y0 = int(rng.integers(0, max(sw - cw, 0) + 1)), int(rng.integers(0, max(sh - ch, 0) + 1))
    out = np.zeros((ch, cw, 3), np.uint8)
    piece = scaled[y0 : y0 + ch, x0 : x0 + cw]
    out[: piece.shape[0], : piece.shape[1]] = piece
    boxes = boxes - np.array([x0, y0, x0, y0], np.float32)
    landmarks[..., 0] -= x0
    landmarks[..., 1] -= y0
    if rng.random() < 0.5:
        out = out[:, ::-1].copy()
        boxes = np.column_stack([cw - 1 - boxes[:, 2], boxes[:, 1], cw - 1 - boxes[:, 0], boxes[:, 3]])
        landmarks = landmarks[:, FLIP_PERMUTATION]
        landmarks[..., 0] = cw - 1 - landmarks[..., 0]
    gain = rng.uniform(0.85, 1.15, 3) * rng.uniform(0.9, 1.1)
    out = np.clip(out.astype(np.float32) * gain, 0, 255).astype(np.uint8)
    return out, boxes.astype(np.float32), landmarks
