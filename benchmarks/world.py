"""World benchmarks: stepping speed, fisheye rendering (faces, remap, ground truth), video memory.

Run: `.venv/bin/python -m benchmarks.world [--video-seconds 60]`. Prints the rows of BENCHMARKS.md.
"""

from __future__ import annotations

import ari_twin  # noqa: F401  (first: it sets the off-screen GL default before MuJoCo is imported)

# isort: split
import argparse
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import cv2

from ari_twin.controllers.ari import AriController
from ari_twin.sim.cameras import _FACES, FisheyeCamera
from ari_twin.sim.ground_truth import PeopleIndex, people_truth
from ari_twin.sim.world import ROBOT_PREFIX, World, WorldConfig


def real_time_factor(world: World, step, seconds: float = 10.0, repeats: int = 3) -> float:
    """Simulated seconds per wall second of `step()` calls (one control period each), median of repeats."""
    periods = round(seconds / world.sim.control_dt_s)
    factors = []
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(periods):
            step()
        factors.append(seconds / (time.perf_counter() - start))
    return statistics.median(factors)


def fisheye_timings(world: World, frames: int = 30) -> dict[str, float]:
    """Milliseconds per frame at 800 x 448 (fast profile): faces, remap, colour total, ground truth."""
    camera = FisheyeCamera(world.model, ROBOT_PREFIX + "front_fisheye_camera", 800, 448)
    index = PeopleIndex.build(world.model, len(world.looks))
    data = world.data
    rotation = data.site_xmat[camera.site_id].reshape(3, 3)
    face_frames = [rotation @ _FACES[name] for name in camera.faces]
    position = data.site_xpos[camera.site_id].copy()
    timings: dict[str, list[float]] = {"faces": [], "remap": [], "colour": [], "all_views": [], "ground_truth": []}
    for _ in range(frames):
        world.sim.step_control_period()
        t0 = time.perf_counter()
        rgb, _, _ = camera._atlas.render(data, position, face_frames, False, False)
        t1 = time.perf_counter()
        cv2.remap(rgb, camera._map_x, camera._map_y, cv2.INTER_LINEAR)
        t2 = time.perf_counter()
        camera.render(data)
        t3 = time.perf_counter()
        views = camera.render_frames(data)
        t4 = time.perf_counter()
        people_truth(world.model, data, camera, views, index, world.crowd.speaking)
        t5 = time.perf_counter()
        for key, value in zip(timings, (t1 - t0, t2 - t1, t3 - t2, t4 - t3, t5 - t4)):
            value_ms = value * 1e3
            timings[key].append(value_ms)
    camera.close()
    return {key: statistics.median(values) for key, values in timings.items()}


def video_memory_mb(seconds: float) -> tuple[float, float]:
    """Peak resident memory [MB] and wall time [s] of `ari-twin render` for a video of `seconds`."""
    with tempfile.TemporaryDirectory() as folder:
        start = time.perf_counter()
        subprocess.run(
            [
                sys.executable,
                "-m",
                "ari_twin.cli.main",
                "render",
                "--seconds",
                str(seconds),
                "--out",
                str(Path(folder) / "v.mp4"),
            ],
            check=True,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        wall = time.perf_counter() - start
    return resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024, wall


def main() -> None:
    """Run the world benchmarks and print a Markdown table."""
    parser = argparse.ArgumentParser()
    parser.add_argument("--video-seconds", type=float, default=60.0)
    args = parser.parse_args()
    world = World(WorldConfig(num_people=5, seed=0))
    ari = AriController(world.sim)
    physics_people = real_time_factor(world, world.sim.step_control_period)
    with_controller = real_time_factor(world, ari.step)
    timings = fisheye_timings(world)
    memory, wall = video_memory_mb(args.video_seconds)
    print("| measurement | result | target |")
    print("|---|---|---|")
    print(f"| world, 5 people, physics + people, no rendering | {physics_people:.1f}x real time | >= 20x |")
    print(f"| the same with ARI's controllers at 100 Hz | {with_controller:.1f}x real time | |")
    colour = timings["colour"]
    print(f"| fisheye 800x448 colour, fast profile | {1e3 / colour:.1f} frames/s ({colour:.1f} ms) | >= 15 |")
    print(f"| of which: 5 cube faces rendered | {timings['faces']:.1f} ms | |")
    print(f"| of which: remap | {timings['remap']:.1f} ms | |")
    print(f"| colour + radial depth + segmentation | {timings['all_views']:.1f} ms | |")
    print(f"| ground truth (5 people) | {timings['ground_truth']:.1f} ms | |")
    print(
        f"| `ari-twin render`, {args.video_seconds:g} s, 3 views | peak {memory:.0f} MB, {wall:.0f} s wall | < 2 GB |"
    )


if __name__ == "__main__":
    main()
