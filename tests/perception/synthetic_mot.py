"""A tiny synthetic dataset in the twin's MOTChallenge + COCO layout, for tests: coloured rectangles
("people") moving across a grey image, with boxes, visibility and 18 landmarks on a grid inside them."""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np

SIZE = (192, 128)  # (W, H) [px]


def write_sequence(folder: Path, frames: int, people: int, seed: int) -> None:
    """One sequence of `frames` frames with `people` rectangles moving 2 px a frame."""
    rng = np.random.default_rng(seed)
    (folder / "img1").mkdir(parents=True)
    (folder / "gt").mkdir()
    start = rng.uniform([10, 10], [120, 50], (people, 2))
    sizes = rng.uniform([16, 40], [28, 70], (people, 2))
    colours = rng.integers(60, 255, (people, 3))
    rows, images, annotations = [], [], []
    for f in range(1, frames + 1):
        image = np.full((SIZE[1], SIZE[0], 3), 110, np.uint8)
        for k in range(people):
            x0, y0 = start[k] + [2.0 * f, 0.0]
            x1, y1 = x0 + sizes[k, 0], y0 + sizes[k, 1]
            image[int(y0) : int(y1), int(x0) : int(x1)] = colours[k]
            visibility = 0.1 if k == people - 1 else 1.0  # the last person is "don't care"
            rows.append(f"{f},{k + 1},{x0:.2f},{y0:.2f},{x1 - x0:.2f},{y1 - y0:.2f},1,1,{visibility}")
            j = np.arange(18)
            marks = np.column_stack(
                [x0 + 3 + (j % 3) * (x1 - x0 - 6) / 2, y0 + 3 + (j // 3) * (y1 - y0 - 6) / 5, np.full(18, 2)]
            )
            annotations.append(
                {"id": len(annotations) + 1, "image_id": f, "track_id": k + 1, "keypoints": marks.ravel().tolist()}
            )
        cv2.imwrite(str(folder / "img1" / f"{f:06d}.jpg"), image)
        images.append({"id": f, "file_name": f"img1/{f:06d}.jpg"})
    (folder / "gt" / "gt.txt").write_text("".join(r + "\n" for r in rows))
    (folder / "keypoints.json").write_text(json.dumps({"images": images, "annotations": annotations}))
    (folder / "seqinfo.ini").write_text(
        f"[Sequence]\nname={folder.name}\nimDir=img1\nframeRate=10\nseqLength={frames}\n"
        f"imWidth={SIZE[0]}\nimHeight={SIZE[1]}\nimExt=.jpg\n"
    )


def write_dataset(
    root: Path, frames: int = 3, people: int = 3, splits: tuple[str, ...] = ("train", "train", "val", "test")
) -> Path:
    """One sequence per entry of `splits` (default: two training, one validation, one test), fisheye names."""
    for k, split in enumerate(splits):
        write_sequence(root / split / f"syn-{k:04d}-fisheye", frames, people, seed=k)
    return root
