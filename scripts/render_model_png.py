"""Render models/ari_mjcf/ari.png: ARI at home from the two observer cameras of scene.xml (full quality)."""

import ari_twin  # noqa: F401  (first: it sets the off-screen GL default before MuJoCo is imported)

# isort: split
import imageio.v2 as imageio
import mujoco
import numpy as np

from ari_twin.base.atomic import atomic_output
from ari_twin.models import ARI_MJCF_DIR
from ari_twin.sim.robot import load_model, reset_to_home
from ari_twin.sim.video import OffscreenRenderer

model = load_model()
data = mujoco.MjData(model)
reset_to_home(model, data)
renderer = OffscreenRenderer(model, 640, 480, "full")
image = np.hstack([renderer.render(data, "front_three_quarter"), renderer.render(data, "side")])
with atomic_output(ARI_MJCF_DIR / "ari.png") as tmp:
    imageio.imwrite(tmp, image)
