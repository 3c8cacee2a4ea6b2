"""Off-screen rendering and H.264 MP4 videos, written atomically, with a progress bar."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Literal

import imageio.v2 as imageio
import mujoco
import numpy as np
from tqdm import tqdm

from sim.atomic import atomic_output
from sim.errors import ConfigError

RenderQuality = Literal["fast", "full"]


class OffscreenRenderer:
    """Renders a named camera of a model to (H, W, 3) uint8 images.

    The "fast" profile (the default on CPUs) turns off shadows, reflections and multisampling,
    which dominate software rendering time; "full" keeps them.
    """

    def __init__(
        self, model: mujoco.MjModel, width: int = 640, height: int = 480, quality: RenderQuality = "fast"
    ) -> None:
        if width <= 0 or height <= 0:
            raise ConfigError(f"image size must be positive, got {width}x{height}")
        if quality not in ("fast", "full"):
            raise ConfigError(f"unknown render quality '{quality}'; valid: fast, full")
        self.model = model
        if quality == "fast":
            model.vis.quality.offsamples = 0
        model.vis.global_.offwidth = max(model.vis.global_.offwidth, width)
        model.vis.global_.offheight = max(model.vis.global_.offheight, height)
        self._renderer = mujoco.Renderer(model, height, width)
        flags = self._renderer.scene.flags
        flags[mujoco.mjtRndFlag.mjRND_SHADOW] = quality == "full"
        flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = quality == "full"

    def render(self, data: mujoco.MjData, camera: str) -> np.ndarray:
        """One frame from `camera` (a camera name in the model)."""
        if mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_CAMERA, camera) < 0:
            names = [self.model.camera(i).name for i in range(self.model.ncam)]
            raise ConfigError(f"unknown camera '{camera}'; valid: {names}")
        self._renderer.update_scene(data, camera)
        return self._renderer.render()

    def close(self) -> None:
        """Release the GL context."""
        self._renderer.close()


def write_video(
    path: Path | str, frames: int, next_frame: Callable[[int], np.ndarray], fps: float, description: str = "video"
) -> Path:
    """Write `frames` frames from next_frame(i) as H.264 MP4; the file appears only when complete."""
    path = Path(path)
    if path.suffix.lower() != ".mp4":
        raise ConfigError(f"video path must end in .mp4, got '{path}'")
    with atomic_output(path) as tmp:
        writer = imageio.get_writer(tmp, fps=fps, codec="libx264", quality=7, macro_block_size=8, pixelformat="yuv420p")
        try:
            for i in tqdm(range(frames), desc=description, unit="frame"):
                writer.append_data(next_frame(i))
        finally:
            writer.close()
    return path
