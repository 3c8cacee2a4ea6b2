"""Ground truth for perception, per rendered frame and camera, and its export in standard formats.

For every person: track id, the full projected box (the whole body, as if nothing hid it), the
visible box (from the segmentation mask), the visibility ratio, the 18 landmarks in pixels with
flags, and the speaking flag. The visibility ratio uses the rendered radial depth: a surface sample is
seen when nothing lies more than DEPTH_TOLERANCE_M in front of it along its ray. A landmark is visible
only when the pixel it projects to (or one of its 8 neighbours) shows its own body part
(`avatar.landmark_part`: the two segments meeting at a joint, the head for the face's landmarks),
and, for the face's landmarks, what its own pixel shows lies at most SURFACE_TOLERANCE_M in front of it: the
head is about 0.2 m deep, so a nose, eye or ear on the far side of the head is occluded (by the head
itself), as is a wrist behind the torso (by the torso).

Flags follow COCO: 2 visible, 1 in the image but occluded, 0 out of view.
Sequences are written as MOTChallenge `gt.txt` and COCO-keypoints JSON (atomically).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import mujoco
import numpy as np

from ari_twin.base.atomic import atomic_output
from ari_twin.sim.cameras import Camera, CameraFrames
from ari_twin.sim.people.avatar import LANDMARK_NAMES, SEGMENTS, SURFACE_LANDMARKS, landmark_part

DEPTH_TOLERANCE_M = 0.12  # a surface sample inside the body may lie this far behind the visible surface
SURFACE_TOLERANCE_M = 0.05  # the nose capsule stands 3 cm proud of the nose landmark; the head is ~0.2 m deep
VISIBLE, OCCLUDED, OUT_OF_VIEW = 2, 1, 0
NECK = LANDMARK_NAMES.index("neck")
# (18, segments): which segments' pixels show each landmark; (18,): the face's landmarks.
_LANDMARK_PARTS = np.array([[seg in landmark_part(name) for seg in SEGMENTS] for name in LANDMARK_NAMES])
_ON_SURFACE = np.array([name in SURFACE_LANDMARKS for name in LANDMARK_NAMES])
_NEIGHBOURHOOD = [(dx, dy) for dy in (-1, 0, 1) for dx in (-1, 0, 1)]  # the landmark's pixel and its 8 neighbours
# The 18 landmarks' skeleton for drawing (OpenPose COCO-18 limbs, by landmark index).
SKELETON_EDGES = (
    (1, 2),
    (2, 3),
    (3, 4),
    (1, 5),
    (5, 6),
    (6, 7),
    (1, 8),
    (8, 9),
    (9, 10),
    (1, 11),
    (11, 12),
    (12, 13),
    (1, 0),
    (0, 14),
    (14, 16),
    (0, 15),
    (15, 17),
)


class PersonTruth(NamedTuple):
    """One person in one frame. Boxes are (x0, y0, x1, y1) [px] or None when not in view."""

    track_id: int
    full_box: tuple[float, float, float, float] | None
    visible_box: tuple[float, float, float, float] | None
    visibility: float
    landmarks: np.ndarray  # (18, 2) [px]
    landmark_flags: np.ndarray  # (18,) int
    speaking: bool
    distance_m: float = float("nan")  # from the camera to the person's neck landmark


@dataclass(frozen=True)
class PeopleIndex:
    """Which geoms, sample points and landmark sites belong to which person (and segment) of a world."""

    geom_person: np.ndarray  # (ngeom,) person index or -1
    geom_segment: np.ndarray  # (ngeom,) index into avatar.SEGMENTS or -1
    landmark_sites: np.ndarray  # (N, 18) site ids

    @classmethod
    def build(cls, model: mujoco.MjModel, people: int) -> PeopleIndex:
        """Find person k's geoms by their body names `person{k}_{segment}` and landmark sites `person{k}_{landmark}`."""
        geom_person = np.full(model.ngeom, -1, dtype=int)
        geom_segment = np.full(model.ngeom, -1, dtype=int)
        for g in range(model.ngeom):
            name = model.body(model.geom_bodyid[g]).name
            if name.startswith("person") and "_" in name:
                geom_person[g] = int(name[len("person") : name.index("_")])
                segment = name[name.index("_") + 1 :]
                geom_segment[g] = SEGMENTS.index(segment) if segment in SEGMENTS else -1
        sites = np.array(
            [[model.site(f"person{k}_{landmark}").id for landmark in LANDMARK_NAMES] for k in range(people)], dtype=int
        ).reshape(people, len(LANDMARK_NAMES))
        return cls(geom_person, geom_segment, sites)


# 26 directions (cube faces, edges and corners) to sample each geom's surface.
_DIRECTIONS = np.array(
    [(x, y, z) for x in (-1, 0, 1) for y in (-1, 0, 1) for z in (-1, 0, 1) if (x, y, z) != (0, 0, 0)], float
)
_UNIT_DIRECTIONS = _DIRECTIONS / np.linalg.norm(_DIRECTIONS, axis=1, keepdims=True)


def _surface_points(model: mujoco.MjModel, data: mujoco.MjData, geoms: np.ndarray) -> np.ndarray:
    """Points on each geom's surface in 26 directions (world frame), shape (P, 3).

    Ellipsoids and spheres: the semi-axes times unit directions; boxes: faces, edges and corners;
    capsules: both end caps.
    """
    points = []
    for g in geoms:
        centre, axes, size = data.geom_xpos[g], data.geom_xmat[g].reshape(3, 3), model.geom_size[g]
        kind = model.geom_type[g]
        if kind == mujoco.mjtGeom.mjGEOM_CAPSULE:
            ends = [np.array([0.0, 0.0, size[1]]), np.array([0.0, 0.0, -size[1]])]
            local = np.concatenate([end + size[0] * _UNIT_DIRECTIONS for end in ends])
        elif kind == mujoco.mjtGeom.mjGEOM_BOX:
            local = _DIRECTIONS * size
        elif kind == mujoco.mjtGeom.mjGEOM_SPHERE:
            local = _UNIT_DIRECTIONS * size[0]
        else:
            local = _UNIT_DIRECTIONS * size
        points.append(centre + local @ axes.T)
    return np.concatenate(points) if points else np.zeros((0, 3))


def _in_image(camera: Camera, pixels: np.ndarray) -> np.ndarray:
    return (
        np.isfinite(pixels).all(axis=1)
        & (pixels[:, 0] >= 0)
        & (pixels[:, 0] < camera.width)
        & (pixels[:, 1] >= 0)
        & (pixels[:, 1] < camera.height)
    )


def _seen(camera: Camera, depth: np.ndarray, pixels: np.ndarray, distance: np.ndarray) -> np.ndarray:
    """Whether points at `distance` [m] behind `pixels` are not hidden by anything nearer in `depth`."""
    ix = np.clip(pixels[:, 0].astype(int), 0, camera.width - 1)
    iy = np.clip(pixels[:, 1].astype(int), 0, camera.height - 1)
    return depth[iy, ix] >= distance - DEPTH_TOLERANCE_M


def _in_front(camera: Camera, optical: np.ndarray) -> np.ndarray:
    """Points within the camera's max_view_angle_rad of its optical axis, which it can image at all."""
    theta = np.arctan2(np.hypot(optical[:, 0], optical[:, 1]), optical[:, 2])
    return theta < camera.max_view_angle_rad


def people_truth(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    camera: Camera,
    frames: CameraFrames,
    index: PeopleIndex,
    speaking: np.ndarray,
) -> list[PersonTruth]:
    """Ground truth of every person for one rendered frame (frames must carry depth and segmentation)."""
    if frames.depth is None or frames.segmentation is None:
        raise ValueError("ground truth needs the frame's depth and segmentation")
    seen_person = np.where(frames.segmentation >= 0, index.geom_person[np.maximum(frames.segmentation, 0)], -1)
    truths = []
    for k in range(len(index.landmark_sites)):
        geoms = np.flatnonzero(index.geom_person == k)
        points = camera.world_to_optical(data, _surface_points(model, data, geoms))
        front = _in_front(camera, points)
        pixels = camera.project(points[front]) if front.any() else np.zeros((0, 2))
        inside = _in_image(camera, pixels)
        full_box = None
        if inside.any():  # the box of all projected points, clipped to the image
            finite = pixels[np.isfinite(pixels).all(axis=1)]
            limit = [camera.width - 1, camera.height - 1]
            lo, hi = np.clip(finite.min(axis=0), 0, limit), np.clip(finite.max(axis=0), 0, limit)
            full_box = (float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1]))
        mask_y, mask_x = np.nonzero(seen_person == k)
        visible_box = None
        if len(mask_x):
            visible_box = (float(mask_x.min()), float(mask_y.min()), float(mask_x.max()), float(mask_y.max()))
            if full_box is None:
                full_box = visible_box
            else:  # the whole body's box holds every pixel seen of it (samples can miss a silhouette's edge)
                full_box = (
                    min(full_box[0], visible_box[0]),
                    min(full_box[1], visible_box[1]),
                    max(full_box[2], visible_box[2]),
                    max(full_box[3], visible_box[3]),
                )
        visibility = 0.0
        if inside.any():
            distance = np.linalg.norm(points[front][inside], axis=1)
            visibility = float(_seen(camera, frames.depth, pixels[inside], distance).mean())
        landmarks, flags = _landmarks(camera, data, frames.depth, frames.segmentation, index, k)
        neck = camera.world_to_optical(data, data.site_xpos[index.landmark_sites[k, NECK]][None])[0]
        truths.append(
            PersonTruth(
                k + 1,
                full_box,
                visible_box,
                visibility,
                landmarks,
                flags,
                bool(speaking[k]),
                float(np.linalg.norm(neck)),
            )
        )
    return truths


def _landmarks(
    camera: Camera,
    data: mujoco.MjData,
    depth: np.ndarray,
    segmentation: np.ndarray,
    index: PeopleIndex,
    person: int,
) -> tuple[np.ndarray, np.ndarray]:
    """Person `person`'s 18 landmarks in pixels (NaN behind the lens) and their flags (module docstring), from
    the frame's radial depth and geom ids (H, W)."""
    optical = camera.world_to_optical(data, data.site_xpos[index.landmark_sites[person]])
    front = _in_front(camera, optical)
    pixels = np.full((len(optical), 2), np.nan)
    if front.any():
        pixels[front] = camera.project(optical[front])
    flags = np.full(len(optical), OUT_OF_VIEW)
    inside = front & _in_image(camera, np.nan_to_num(pixels, nan=-1.0))
    if inside.any():
        rows = np.flatnonzero(inside)
        x, y = pixels[inside, 0].astype(int), pixels[inside, 1].astype(int)
        on_part = np.zeros(len(rows), bool)
        for dx, dy in _NEIGHBOURHOOD:  # within a pixel: a far head is a few pixels wide
            geom = segmentation[np.clip(y + dy, 0, camera.height - 1), np.clip(x + dx, 0, camera.width - 1)]
            owner = np.where(geom >= 0, index.geom_person[np.maximum(geom, 0)], -1)
            segment = np.where(geom >= 0, index.geom_segment[np.maximum(geom, 0)], -1)
            on_part |= (owner == person) & (segment >= 0) & _LANDMARK_PARTS[rows, np.maximum(segment, 0)]
        near_side = (  # what the landmark's own pixel shows lies at most the tolerance in front of it
            depth[np.clip(y, 0, camera.height - 1), np.clip(x, 0, camera.width - 1)]
            >= np.linalg.norm(optical[inside], axis=1) - SURFACE_TOLERANCE_M
        )  # at its own pixel
        seen = on_part & (near_side | ~_ON_SURFACE[rows])
        flags[inside] = np.where(seen, VISIBLE, OCCLUDED)
    return pixels, flags


class SequenceRecorder:
    """Collects per-frame ground truth and writes MOTChallenge gt.txt and COCO-keypoints JSON."""

    def __init__(
        self, camera_name: str, width: int, height: int, image_pattern: str = "{camera}/{frame:06d}.png"
    ) -> None:
        """`image_pattern` names frame f's image file (1-based) in the COCO document, with {camera} and {frame}."""
        self.camera_name, self.width, self.height = camera_name, width, height
        self.image_pattern = image_pattern
        self.frames: list[list[PersonTruth]] = []

    def add(self, truths: list[PersonTruth]) -> None:
        """Append one frame's ground truth."""
        self.frames.append(truths)

    def mot_lines(self) -> list[str]:
        """MOTChallenge rows: frame, id, left, top, width, height, conf, class (1 pedestrian), visibility."""
        lines = []
        for f, truths in enumerate(self.frames, start=1):
            for t in truths:
                if t.full_box is None:
                    continue
                x0, y0, x1, y1 = t.full_box
                lines.append(f"{f},{t.track_id},{x0:.2f},{y0:.2f},{x1 - x0:.2f},{y1 - y0:.2f},1,1,{t.visibility:.3f}")
        return lines

    def coco(self) -> dict:
        """COCO-keypoints document: images, annotations (visible boxes, 18 keypoints), one 'person' category."""
        images: list[dict] = []
        annotations: list[dict] = []
        for f, truths in enumerate(self.frames, start=1):
            images.append(
                {
                    "id": f,
                    "file_name": self.image_pattern.format(camera=self.camera_name, frame=f),
                    "width": self.width,
                    "height": self.height,
                    "frame_id": f,
                }
            )
            for t in truths:
                if t.visible_box is None:
                    continue
                x0, y0, x1, y1 = t.visible_box
                keypoints = []
                for (x, y), flag in zip(t.landmarks, t.landmark_flags):
                    keypoints += (
                        [0.0, 0.0, 0] if flag == OUT_OF_VIEW else [round(float(x), 2), round(float(y), 2), int(flag)]
                    )
                annotations.append(
                    {
                        "id": len(annotations) + 1,
                        "image_id": f,
                        "category_id": 1,
                        "track_id": t.track_id,
                        "bbox": [x0, y0, x1 - x0 + 1, y1 - y0 + 1],
                        "area": (x1 - x0 + 1) * (y1 - y0 + 1),
                        "iscrowd": 0,
                        "keypoints": keypoints,
                        "num_keypoints": int(np.sum(t.landmark_flags > 0)),
                        "visibility": t.visibility,
                        "speaking": t.speaking,
                        "distance_m": round(t.distance_m, 3),
                    }
                )
        category = {
            "id": 1,
            "name": "person",
            "supercategory": "person",
            "keypoints": list(LANDMARK_NAMES),
            "skeleton": [[a + 1, b + 1] for a, b in SKELETON_EDGES],
        }
        return {"images": images, "annotations": annotations, "categories": [category]}

    def write(self, folder: Path | str) -> list[Path]:
        """Write `<folder>/<camera>/gt/gt.txt` and `<folder>/<camera>/keypoints.json`; returns the paths."""
        root = Path(folder) / self.camera_name
        mot, coco = root / "gt" / "gt.txt", root / "keypoints.json"
        with atomic_output(mot) as tmp:
            tmp.write_text("".join(line + "\n" for line in self.mot_lines()))
        with atomic_output(coco) as tmp:
            tmp.write_text(json.dumps(self.coco()))
        return [mot, coco]
