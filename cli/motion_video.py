"""Videos of ARI playing play_motion motions in scene.xml: shared by `play-motion` and `demo`."""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ari_twin.base.argtypes import float_in, int_in
from ari_twin.base.errors import AriTwinError
from ari_twin.controllers.ari import AriController
from ari_twin.controllers.play_motion import Motion, load_motions
from ari_twin.models import SCENE_XML
from ari_twin.models.ari_v1 import CAMERA_RATE_HZ
from ari_twin.sim.robot import load_model
from ari_twin.sim.simulation import Simulation
from ari_twin.sim.video import OffscreenRenderer, write_video

MAX_VIDEO_SIDE = 3840  # pixels; MuJoCo's off-screen buffer is sized to the request
SETTLE_S = 0.5  # still frames before and after a motion in a video [s]


def add_video_arguments(parser: argparse.ArgumentParser) -> None:
    """--camera, --width, --height, --fps, --quality."""
    parser.add_argument("--camera", default="front_three_quarter", help="camera of scene.xml to record from")
    parser.add_argument("--width", type=int_in(16, MAX_VIDEO_SIDE), default=640, help=f"pixels, 16..{MAX_VIDEO_SIDE}")
    parser.add_argument("--height", type=int_in(16, MAX_VIDEO_SIDE), default=480, help=f"pixels, 16..{MAX_VIDEO_SIDE}")
    parser.add_argument(
        "--fps", type=float_in(1.0, 120.0), default=CAMERA_RATE_HZ, help="video frames per second, 1..120"
    )
    parser.add_argument("--quality", choices=("fast", "full"), default="fast")


def load_named(path: Path, names: Sequence[str]) -> list[Motion]:
    """The motions `names` of a play_motion file, in order; AriTwinError naming the unknown ones."""
    library = load_motions(path)
    unknown = [n for n in names if n not in library]
    if unknown:
        raise AriTwinError(f"{path}: no motion named {unknown}; valid: {sorted(library)}")
    return [library[n] for n in names]


def render_motions(
    motions: Sequence[Motion], out: Path, *, camera: str, width: int, height: int, fps: float, quality: str
) -> Path:
    """Play motions one after another in scene.xml and record them from `camera`."""
    sim = Simulation(load_model(SCENE_XML))
    controller = AriController(sim)
    renderer = OffscreenRenderer(sim.model, width, height, quality)  # type: ignore[arg-type]
    frames_per_motion = [int((m.duration_s + 2 * SETTLE_S) * fps) + 1 for m in motions]
    schedule = [(k, i) for k, n in enumerate(frames_per_motion) for i in range(n)]
    renderer.render(sim.data, camera)  # validates the camera name before any file is opened
    start_s = sim.time_s

    def next_frame(i: int) -> np.ndarray:
        motion_index, frame_in_motion = schedule[i]
        if frame_in_motion == int(SETTLE_S * fps):
            controller.play(motions[motion_index])
        while sim.time_s < start_s + i / fps - 1e-9:  # frame i shows simulated time i / fps
            controller.step()
        return renderer.render(sim.data, camera)

    try:
        return write_video(out, len(schedule), next_frame, fps, description=out.name)
    finally:
        renderer.close()


def render_motions_from(args: argparse.Namespace, motions: Sequence[Motion], out: Path) -> Path:
    """render_motions with the video options of add_video_arguments."""
    return render_motions(
        motions, out, camera=args.camera, width=args.width, height=args.height, fps=args.fps, quality=args.quality
    )
