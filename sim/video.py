"""Off-screen rendering and H.264 MP4 videos, written atomically, with a progress bar."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import imageio.v2 as imageio
import mujoco
import numpy as np
from tqdm import tqdm

from ari_twin.base.atomic import atomic_output
from ari_twin.base.errors import ConfigError
from ari_twin.sim.render_quality import RenderQuality, named, prepare_model, set_scene_quality


class OffscreenRenderer:
    """Renders a named camera of a model to (H, W, 3) uint8 images, in the "fast" or "full" profile."""

    def __init__(
        self, model: mujoco.MjModel, width: int = 640, height: int = 480, quality: RenderQuality = "fast"
    ) -> None:
        prepare_model(model, width, height, quality)
        self.model = model
        self._renderer = mujoco.Renderer(model, height, width)
        set_scene_quality(self._renderer.scene.flags, quality)

    def render(self, data: mujoco.MjData, camera: str) -> np.ndarray:
        """One frame from `camera` (a camera name in the model)."""
        self._renderer.update_scene(data, named(self.model, mujoco.mjtObj.mjOBJ_CAMERA, camera))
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
