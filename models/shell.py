"""ARI's body shell, lofted through the measured horizontal sections of its base and torso.

The visual mesh `ari_mjcf/assets/body_shell.obj` is our own: a superellipse ring at every section of
`ari_v1.BODY_SECTIONS_M`, stitched into a closed surface. The collision boxes in `ari.xml` are the
bounding boxes of pairs of consecutive sections (`collision_boxes`). Regenerate with
`python -m ari_twin.models.shell`; a test checks that the committed files agree with these functions.
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from ari_twin.base.atomic import atomic_output
from ari_twin.models import ARI_MJCF_DIR
from ari_twin.models.ari_v1 import BODY_SECTIONS_M

SHELL_OBJ = ARI_MJCF_DIR / "assets" / "body_shell.obj"
RING_POINTS = 48
# Superellipse exponent of a section: 2 is an ellipse, larger is squarer. 3 gives the soft,
# rounded-rectangle sections of ARI's shell (estimate from photographs).
SUPERELLIPSE_EXPONENT = 3.0


def section_ring(section: tuple[float, ...], n: int = RING_POINTS) -> np.ndarray:
    """Points of one section's superellipse ring in base_link [m], shape (n, 3)."""
    z, x0, x1, y0, y1 = section
    angle = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    power = 2.0 / SUPERELLIPSE_EXPONENT
    cos, sin = np.cos(angle), np.sin(angle)
    x = (x0 + x1) / 2 + (x1 - x0) / 2 * np.sign(cos) * np.abs(cos) ** power
    y = (y0 + y1) / 2 + (y1 - y0) / 2 * np.sign(sin) * np.abs(sin) ** power
    return np.column_stack([x, y, np.full(n, z)])


def shell_mesh() -> tuple[np.ndarray, np.ndarray]:
    """The closed shell: vertices (V, 3) [m] and triangles (F, 3), counter-clockwise from outside."""
    rings = [section_ring(s) for s in BODY_SECTIONS_M]
    n = RING_POINTS
    vertices = np.vstack([*rings, rings[0].mean(axis=0, keepdims=True), rings[-1].mean(axis=0, keepdims=True)])
    bottom, top = len(rings) * n, len(rings) * n + 1
    faces = []
    for k in range(len(rings) - 1):
        for i in range(n):
            a, b = k * n + i, k * n + (i + 1) % n
            faces += [(a, b, b + n), (a, b + n, a + n)]
    for i in range(n):
        faces.append((bottom, (i + 1) % n, i))
        last = (len(rings) - 1) * n
        faces.append((top, last + i, last + (i + 1) % n))
    return vertices, np.asarray(faces)


def shell_obj_text() -> str:
    """The shell as Wavefront OBJ text (1-based indices)."""
    vertices, faces = shell_mesh()
    out = io.StringIO()
    out.write("# ARI twin body shell, lofted from ARI v1 body sections (models/shell.py)\n")
    for v in vertices:
        out.write(f"v {v[0]:.5f} {v[1]:.5f} {v[2]:.5f}\n")
    for f in faces + 1:
        out.write(f"f {f[0]} {f[1]} {f[2]}\n")
    return out.getvalue()


def collision_boxes() -> list[tuple[np.ndarray, np.ndarray]]:
    """Boxes covering each pair of consecutive sections: (centre (3,), half sizes (3,)) [m]."""
    boxes = []
    sections = np.asarray(BODY_SECTIONS_M)
    for k in range(0, len(sections) - 1, 2):
        pair = sections[k : k + 3]
        lo = np.array([pair[:, 1].min(), pair[:, 3].min(), pair[0, 0]])
        hi = np.array([pair[:, 2].max(), pair[:, 4].max(), pair[-1, 0]])
        boxes.append(((lo + hi) / 2, (hi - lo) / 2))
    return boxes


def write_shell(path: Path = SHELL_OBJ) -> None:
    """Write the shell OBJ atomically (temporary file, then rename)."""
    with atomic_output(path) as tmp:
        tmp.write_text(shell_obj_text())


if __name__ == "__main__":
    write_shell()
    for centre, half in collision_boxes():
        c = " ".join(f"{v:.4f}" for v in centre)
        h = " ".join(f"{v:.4f}" for v in half)
        print(f'<geom class="torso_collision" type="box" pos="{c}" size="{h}"/>')
