"""Training targets of the FairMOT + multi-pose network at stride 4 (CenterNet's encoding).

For each person of a crop (image pixels): a Gaussian peak at the box centre on the centre heatmap
(radius from the box size, CenterNet's `gaussian_radius` at overlap 0.7), the distances to the four
box sides (ltrb, output cells), the sub-cell offset of the centre, the identity class, the 18
landmarks relative to the centre cell (output cells), and a Gaussian per landmark on its heatmap, of the
person's radius or `radius` cells if less (CenterNet paints it at the person's radius, which for a person
of 100 x 240 px spreads a landmark over 19 cells with a flat top; a narrow one is a sharp peak, as
HigherHRNet's one sigma of 2 cells at every size). Each landmark's offset is set at every cell within
`reach` cells of its own (at most the person's Gaussian radius): the vector from the cell to the landmark,
the nearest landmark of that kind winning where two reach the same cell (PersonLab's short-range offsets;
CenterNet sets it at the landmark's cell alone, reach 0). A heatmap peak one or two cells off then still
decodes to the landmark itself. The offset loss weighs each cell by the landmark's Gaussian there (1 at its
own cell, 0.69 / 0.23 / 0.04 one / two / three cells off at radius 3), or uniformly: uniform weights over 49
cells left the own cell 1/49 of the loss and its offset less precise than the cell's centre. People to
ignore (too hidden or too small) get no positive and mask their region out of the centre heatmap's loss.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ari_twin.base.errors import ConfigError
from ari_twin.perception.network import LANDMARKS, STRIDE

MAX_PEOPLE = 32  # people per crop with targets (more are ignored)
LANDMARK_OFFSET_REACH = 3  # cells around a landmark's cell whose offsets point at it (capped by the Gaussian radius)
LANDMARK_RADIUS = 3  # cells: the landmark heatmaps' Gaussian radius at most (sigma 7/6 cells, 4.7 px)
OFFSET_WEIGHTS = ("gaussian", "uniform")  # how the landmark offset loss weighs the cells within reach


@dataclass(frozen=True)
class LandmarkEncoding:
    """How landmarks become targets: offsets set up to `reach` cells around each landmark's cell, weighted in
    the loss by the landmark's heatmap Gaussian ("gaussian") or not ("uniform"), and heatmap Gaussians of the
    person's radius or `radius` cells if less (None: the person's radius, CenterNet's)."""

    reach: int = LANDMARK_OFFSET_REACH
    radius: int | None = LANDMARK_RADIUS
    offset_weights: str = OFFSET_WEIGHTS[0]

    def __post_init__(self) -> None:
        if self.offset_weights not in OFFSET_WEIGHTS:
            raise ConfigError(f"unknown offset_weights '{self.offset_weights}'; valid: {', '.join(OFFSET_WEIGHTS)}")

    def heatmap_radius(self, person_radius: int) -> int:
        """The Gaussian radius [cells] of a landmark of a person whose centre has `person_radius`."""
        return person_radius if self.radius is None else min(person_radius, self.radius)


DEFAULT_ENCODING = LandmarkEncoding()


@dataclass
class Targets:
    """Arrays of one crop: maps (C, h, w) or (18, C, h, w) float32 and per-person slots (MAX_PEOPLE, ...)."""

    heatmap: np.ndarray  # (1, h, w)
    ignore: np.ndarray  # (1, h, w) 1 where the centre loss is not counted
    landmark_heatmap: np.ndarray  # (18, h, w)
    index: np.ndarray  # (K,) int64 flat cell index of each centre
    mask: np.ndarray  # (K,) float32 1 for a filled slot
    box: np.ndarray  # (K, 4) ltrb [cells]
    offset: np.ndarray  # (K, 2)
    identity: np.ndarray  # (K,) int64, -1 for none
    joints: np.ndarray  # (K, 36) landmark - centre cell [cells]
    joints_mask: np.ndarray  # (K, 36)
    landmark_offset: np.ndarray  # (18, 2, h, w) landmark - cell [cells], near each landmark
    landmark_offset_mask: np.ndarray  # (18, 1, h, w) the offset loss's weight where landmark_offset is set, else 0

    def as_dict(self) -> dict[str, np.ndarray]:
        """The arrays by name (for collation)."""
        return dict(self.__dict__)


def gaussian_radius(height: float, width: float, min_overlap: float = 0.7) -> float:
    """CenterNet's radius [cells]: the largest corner shift that keeps IoU >= min_overlap (three cases)."""
    a1, b1 = 1.0, height + width
    c1 = width * height * (1 - min_overlap) / (1 + min_overlap)
    r1 = (b1 + np.sqrt(b1**2 - 4 * a1 * c1)) / 2
    a2, b2 = 4.0, 2 * (height + width)
    c2 = (1 - min_overlap) * width * height
    r2 = (b2 + np.sqrt(b2**2 - 4 * a2 * c2)) / 2
    a3, b3 = 4 * min_overlap, -2 * min_overlap * (height + width)
    c3 = (min_overlap - 1) * width * height
    r3 = (b3 + np.sqrt(b3**2 - 4 * a3 * c3)) / 2
    return float(min(r1, r2, r3))


def gaussian_sigma(radius: int) -> float:
    """CenterNet's sigma [cells] of a Gaussian of `radius` cells: the diameter / 6."""
    return (2 * radius + 1) / 6


def draw_gaussian(heatmap: np.ndarray, centre: tuple[int, int], radius: int) -> None:
    """Max-paint a Gaussian (sigma = diameter / 6) of the given radius at integer centre (x, y), in place."""
    sigma = gaussian_sigma(radius)
    y, x = np.ogrid[-radius : radius + 1, -radius : radius + 1]
    gaussian = np.exp(-(x * x + y * y) / (2 * sigma * sigma))
    cx, cy = centre
    h, w = heatmap.shape
    left, right = min(cx, radius), min(w - cx, radius + 1)
    top, bottom = min(cy, radius), min(h - cy, radius + 1)
    if left + right <= 0 or top + bottom <= 0:
        return
    region = heatmap[cy - top : cy + bottom, cx - left : cx + right]
    patch = gaussian[radius - top : radius + bottom, radius - left : radius + right]
    np.maximum(region, patch, out=region)


def paint_offsets(
    offset: np.ndarray, mask: np.ndarray, nearest: np.ndarray, point: np.ndarray, reach: int, sigma: float | None = None
) -> None:
    """Set, in place, the offset (2, h, w) [cells] from each cell within `reach` cells of the cell of `point`
    (x, y) [cells] to the point, where the point is nearer the cell's centre than any painted before (squared
    distances in `nearest` (h, w)); `mask` (1, h, w) gets the cells' loss weights: a Gaussian of `sigma` [cells]
    around the point's cell, or 1 if sigma is None."""
    h, w = nearest.shape
    cx, cy = (int(v) for v in np.floor(point))
    x0, x1, y0, y1 = max(cx - reach, 0), min(cx + reach + 1, w), max(cy - reach, 0), min(cy + reach + 1, h)
    if x0 >= x1 or y0 >= y1:
        return
    ys, xs = np.mgrid[y0:y1, x0:x1]
    dx, dy = point[0] - xs, point[1] - ys
    squared = (dx - 0.5) ** 2 + (dy - 0.5) ** 2
    closer = squared < nearest[y0:y1, x0:x1]
    nearest[y0:y1, x0:x1][closer] = squared[closer]
    offset[0, y0:y1, x0:x1][closer] = dx[closer]
    offset[1, y0:y1, x0:x1][closer] = dy[closer]
    weight = np.ones_like(squared) if sigma is None else np.exp(-((xs - cx) ** 2 + (ys - cy) ** 2) / (2 * sigma**2))
    mask[0, y0:y1, x0:x1][closer] = weight[closer]


def build_targets(
    shape: tuple[int, int],
    boxes: np.ndarray,
    identities: np.ndarray,
    landmarks: np.ndarray,
    ignored: np.ndarray,
    encoding: LandmarkEncoding = DEFAULT_ENCODING,
) -> Targets:
    """Targets of a crop of `shape` (H, W) [px] from boxes (N, 4) x0 y0 x1 y1 [px], identities (N,),
    landmarks (N, 18, 3) x, y [px] and COCO flag, and ignored (N,) bool; the landmarks encoded as `encoding`
    says."""
    h, w = shape[0] // STRIDE, shape[1] // STRIDE
    k = MAX_PEOPLE
    t = Targets(
        heatmap=np.zeros((1, h, w), np.float32),
        ignore=np.zeros((1, h, w), np.float32),
        landmark_heatmap=np.zeros((LANDMARKS, h, w), np.float32),
        index=np.zeros(k, np.int64),
        mask=np.zeros(k, np.float32),
        box=np.zeros((k, 4), np.float32),
        offset=np.zeros((k, 2), np.float32),
        identity=np.full(k, -1, np.int64),
        joints=np.zeros((k, 2 * LANDMARKS), np.float32),
        joints_mask=np.zeros((k, 2 * LANDMARKS), np.float32),
        landmark_offset=np.zeros((LANDMARKS, 2, h, w), np.float32),
        landmark_offset_mask=np.zeros((LANDMARKS, 1, h, w), np.float32),
    )
    nearest = np.full((LANDMARKS, h, w), np.inf)
    slot = 0
    for box, identity, marks, ignore in zip(boxes / STRIDE, identities, landmarks, ignored):
        x0, y0, x1, y1 = box
        centre = np.array([(x0 + x1) / 2, (y0 + y1) / 2])
        cell = np.floor(centre).astype(int)
        if x1 - x0 <= 0 or y1 - y0 <= 0:
            continue
        if ignore or not (0 <= cell[0] < w and 0 <= cell[1] < h):  # a centre outside the crop: no positive
            cx0, cy0 = max(int(np.floor(x0)), 0), max(int(np.floor(y0)), 0)
            t.ignore[0, cy0 : max(int(np.ceil(y1)) + 1, 0), cx0 : max(int(np.ceil(x1)) + 1, 0)] = 1.0
            continue
        if slot == k:
            continue
        radius = max(0, int(gaussian_radius(np.ceil(y1 - y0), np.ceil(x1 - x0))))
        landmark_radius, reach = encoding.heatmap_radius(radius), min(radius, encoding.reach)
        weight_sigma = gaussian_sigma(landmark_radius) if encoding.offset_weights == "gaussian" else None
        draw_gaussian(t.heatmap[0], (int(cell[0]), int(cell[1])), radius)
        t.index[slot] = cell[1] * w + cell[0]
        t.mask[slot] = 1.0
        t.box[slot] = (centre[0] - x0, centre[1] - y0, x1 - centre[0], y1 - centre[1])
        t.offset[slot] = centre - cell
        t.identity[slot] = identity
        for j, (mx, my, flag) in enumerate(marks):
            if flag <= 0:
                continue
            point = np.array([mx, my]) / STRIDE
            t.joints[slot, 2 * j : 2 * j + 2] = point - cell
            t.joints_mask[slot, 2 * j : 2 * j + 2] = 1.0
            mark_cell = np.floor(point).astype(int)
            if 0 <= mark_cell[0] < w and 0 <= mark_cell[1] < h:
                paint_offsets(t.landmark_offset[j], t.landmark_offset_mask[j], nearest[j], point, reach, weight_sigma)
                draw_gaussian(t.landmark_heatmap[j], (int(mark_cell[0]), int(mark_cell[1])), landmark_radius)
        slot += 1
    t.ignore[0][t.heatmap[0] > 0] = 0.0  # a person's own peak is always counted
    return t
