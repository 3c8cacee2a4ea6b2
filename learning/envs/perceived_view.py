"""The head camera's landmarks as ARI's perception network finds them (`AriGaze-v0`, observation="perceived").

In the physics fidelity the head camera (597 x 448, `sim.world.ari_camera`) is rendered at every
environment step and the perception network (`perception.inference.Perceiver`; by default the one
fine-tuned on head-camera frames, `perception.inference.HEAD_CAMERA_WEIGHTS`) finds the people and their
18 landmarks in it. Each landmark's pixel becomes the normalised image coordinates that
`head_view.view_points` gives a projected landmark (x right, y down, -1 and 1 at the edges of the field of
view), and it counts as seen when the network scores it at least `LANDMARK_SCORE`. The heatmaps are then
made as from projected landmarks.
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np

from ari_twin.base.errors import ConfigError
from ari_twin.learning.envs.head_view import CameraView, GazeScene
from ari_twin.perception.decode import Detections
from ari_twin.perception.inference import HEAD_CAMERA_WEIGHTS, Perceiver
from ari_twin.sim.cameras import PinholeCamera
from ari_twin.sim.world import ari_camera

# A detected landmark whose heatmap peak scores less is taken as not seen. Chosen on the head camera's validation
# split (`ari-twin eval-perception data/twin_head --split val --camera head`, "landmarks seen"): F1 0.490 at 0.2
# (precision 0.49, recall 0.49), 0.485 at 0.1, 0.477 at 0.3, 0.407 at 0.4.
LANDMARK_SCORE = 0.2


class PerceivedView:
    """Renders the head camera and returns what the network sees in it as a CameraView of (N, 18) landmarks."""

    def __init__(self, model: mujoco.MjModel, scene: GazeScene, weights: Path | str | None = None) -> None:
        self.perceiver = Perceiver.load(weights or HEAD_CAMERA_WEIGHTS)
        camera = ari_camera(model, "head")
        if not isinstance(camera, PinholeCamera):  # ari_camera's head view is a pinhole camera
            raise ConfigError("the head camera must be a pinhole camera")
        self.camera = camera
        self.scene = scene
        self.frame: np.ndarray | None = None  # the last rendered head-camera image (H, W, 3) uint8

    def __call__(self, data: mujoco.MjData) -> CameraView:
        """Render the head camera from `data` and find the people's landmarks in the image."""
        self.frame = self.camera.render(data)
        return self.view_of(self.perceiver.detect(self.frame))

    def view_of(self, detections: Detections) -> CameraView:
        """Detections in the head camera's pixels as normalised image coordinates (N, 18, 2) and seen flags."""
        k = self.camera.intrinsics()
        scale = k[[0, 1], [0, 1]] * np.tan([self.scene.horizontal_fov_rad / 2, self.scene.vertical_fov_rad / 2])
        image_xy = (detections.landmarks - k[:2, 2]) / scale
        return CameraView(image_xy, detections.landmark_scores >= LANDMARK_SCORE)

    def close(self) -> None:
        """Release the camera's GL context."""
        self.camera.close()
