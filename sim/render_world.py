"""`ari-twin render`: a world's views as one synchronised video, with optional ground-truth overlays.

Views: ARI's torso fisheye (800 x 448), its head camera (600 x 448: 80 deg wide at the model's
64.4 deg vertical field of view), and an external observer camera (800 x 448), side by side. With
--annotate: boxes, track ids, skeletons and a speaker marker on the cameras, and the sound map as a
fourth panel. ARI stands still and turns its head toward the strongest sound source. --export-gt
writes MOTChallenge and COCO-keypoints files per camera.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from controllers.ari import AriController
from sim.atomic import atomic_output
from sim.audio import SoundMap, SoundMapConfig, bin_centres, sound_map
from sim.cameras import FisheyeCamera, PinholeCamera
from sim.errors import ConfigError
from sim.ground_truth import (
    OCCLUDED,
    SKELETON_EDGES,
    VISIBLE,
    PeopleIndex,
    PersonTruth,
    SequenceRecorder,
    people_truth,
)
from sim.video import OffscreenRenderer, write_video
from sim.world import ROBOT_PREFIX, World, WorldConfig

VIEWS = ("fisheye", "head", "external")
PANEL_HEIGHT = 448
_COLOURS = np.array(
    [
        (230, 25, 75),
        (60, 180, 75),
        (255, 225, 25),
        (0, 130, 200),
        (245, 130, 48),
        (145, 30, 180),
        (70, 240, 240),
        (240, 50, 230),
        (210, 245, 60),
        (250, 190, 212),
    ],
    np.uint8,
)


@dataclass(frozen=True, kw_only=True)
class RenderRequest:
    """What to render: world, length [s], views, overlays, ground-truth folder, frame rate."""

    world: WorldConfig
    seconds: float
    views: tuple[str, ...] = VIEWS
    annotate: bool = False
    export_gt: Path | None = None
    fps: float = 30.0
    quality: str = "fast"

    def validate(self) -> None:
        """Raise ConfigError naming the bad value."""
        unknown = [v for v in self.views if v not in VIEWS]
        if unknown or not self.views:
            raise ConfigError(f"unknown view(s) {unknown or '(none)'}; valid: {', '.join(VIEWS)}")
        if not self.seconds > 0 or not self.fps > 0:
            raise ConfigError(f"seconds and fps must be positive, got {self.seconds} s at {self.fps} fps")


def _draw_truth(image: np.ndarray, truths: list[PersonTruth]) -> np.ndarray:
    image = image.copy()
    for t in truths:
        colour = tuple(int(c) for c in _COLOURS[(t.track_id - 1) % len(_COLOURS)])
        if t.full_box is not None:
            x0, y0, x1, y1 = (int(v) for v in t.full_box)
            cv2.rectangle(image, (x0, y0), (x1, y1), colour, 1)
        if t.visible_box is not None:
            x0, y0, x1, y1 = (int(v) for v in t.visible_box)
            cv2.rectangle(image, (x0, y0), (x1, y1), colour, 2)
            label = f"{t.track_id} {t.visibility:.2f}" + (" speaking" if t.speaking else "")
            cv2.putText(image, label, (x0, max(12, y0 - 4)), cv2.FONT_HERSHEY_SIMPLEX, 0.45, colour, 1, cv2.LINE_AA)
        for a, b in SKELETON_EDGES:
            if t.landmark_flags[a] == VISIBLE and t.landmark_flags[b] == VISIBLE:
                pa, pb = (tuple(int(v) for v in t.landmarks[i]) for i in (a, b))
                cv2.line(image, pa, pb, colour, 2, cv2.LINE_AA)
        for point, flag in zip(t.landmarks, t.landmark_flags):
            if flag in (VISIBLE, OCCLUDED):
                centre = tuple(int(v) for v in point)
                cv2.circle(image, centre, 3, colour if flag == VISIBLE else (128, 128, 128), -1, cv2.LINE_AA)
        if t.speaking and t.visible_box is not None and t.landmark_flags[0] != 0:
            cv2.circle(image, tuple(int(v) for v in t.landmarks[0]), 9, (255, 255, 255), 2, cv2.LINE_AA)
    return image


def sound_panel(sound: SoundMap, config: SoundMapConfig, width: int, height: int) -> np.ndarray:
    """The heatmap, azimuth left to right as seen from ARI (left of ARI on the left), elevation up."""
    heat = (np.flipud(sound.heatmap.T)[:, ::-1] * 255).astype(np.uint8)
    image = cv2.applyColorMap(cv2.resize(heat, (width, height), interpolation=cv2.INTER_NEAREST), cv2.COLORMAP_INFERNO)
    image = cv2.cvtColor(image, cv2.COLOR_BGR2RGB)
    (a0, a1), (e0, e1) = config.azimuth_range_rad, config.elevation_range_rad
    for track, azimuth, elevation in sound.directions:
        x = int((a1 - azimuth) / (a1 - a0) * width)
        y = int((e1 - elevation) / (e1 - e0) * height)
        cv2.drawMarker(image, (x, y), (255, 255, 255), cv2.MARKER_CROSS, 18, 2)
        cv2.putText(image, str(track), (x + 6, y - 6), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (255, 255, 255), 1, cv2.LINE_AA)
    cv2.putText(image, "sound map", (8, 20), cv2.FONT_HERSHEY_SIMPLEX, 0.6, (255, 255, 255), 1, cv2.LINE_AA)
    return image


def render_world(request: RenderRequest, out: Path) -> Path:
    """Simulate the world for request.seconds and write the mosaic video (and ground truth)."""
    request.validate()
    world = World(request.world)
    ari = AriController(world.sim)
    model, data = world.model, world.data
    index = PeopleIndex.build(model, len(world.looks))
    cameras = {}
    if "fisheye" in request.views:
        cameras["fisheye"] = FisheyeCamera(
            model, ROBOT_PREFIX + "front_fisheye_camera", 800, PANEL_HEIGHT, quality=request.quality
        )
    if "head" in request.views:
        cameras["head"] = PinholeCamera(
            model, ROBOT_PREFIX + "head_front_camera", 597, PANEL_HEIGHT, quality=request.quality
        )
    external = OffscreenRenderer(model, 800, PANEL_HEIGHT, request.quality) if "external" in request.views else None  # type: ignore[arg-type]
    recorders = {name: SequenceRecorder(name, cam.width, cam.height) for name, cam in cameras.items()}
    sound_config = SoundMapConfig()
    sound_rng = np.random.default_rng(request.world.seed + 1)
    frames = int(request.seconds * request.fps)

    def next_frame(i: int) -> np.ndarray:
        while world.sim.time_s < i / request.fps - 1e-9:
            ari.step()
        mouths = data.site_xpos[index.landmark_sites[:, 0]] if len(world.looks) else np.zeros((0, 3))
        sound = sound_map(
            sound_config,
            mouths,
            np.arange(1, len(world.looks) + 1),
            world.crowd.speaking,
            world.sim.index.base_pose(data),
            sound_rng,
        )
        if sound.directions:  # a simple attentive behaviour: face the strongest source
            a = np.unravel_index(np.argmax(sound.heatmap), sound.heatmap.shape)[0]
            ari.head.look(float(bin_centres(sound_config)[0][a]), 0.1)
        panels = []
        for name, cam in cameras.items():
            rendered = cam.render_frames(data, depth=True, segmentation=True)
            truths = people_truth(model, data, cam, rendered, index, world.crowd.speaking)
            recorders[name].add(truths)
            panels.append(_draw_truth(rendered.rgb, truths) if request.annotate else rendered.rgb)
        if external is not None:
            panels.append(external.render(data, "overview"))
        if request.annotate:
            panels.append(sound_panel(sound, sound_config, 448, PANEL_HEIGHT))
        return np.hstack(panels)

    try:
        path = write_video(out, frames, next_frame, request.fps, description=out.name)
        if request.export_gt is not None:
            for recorder in recorders.values():
                recorder.write(request.export_gt)
            with atomic_output(Path(request.export_gt) / "world.json") as tmp:
                tmp.write_text(_world_summary(world))
    finally:
        for cam in cameras.values():
            cam.close()
        if external is not None:
            external.close()
    return path


def _world_summary(world: World) -> str:
    config = world.config
    return json.dumps(
        {
            "scenario": config.scenario,
            "room_size_m": config.room_size_m,
            "seed": config.seed,
            "robot_pose": config.robot_pose,
            "people": [look.__dict__ for look in world.looks],
        },
        indent=2,
    )
