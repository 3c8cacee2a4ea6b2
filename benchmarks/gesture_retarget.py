"""Retargeting quality and speed: round trips of ARI's own poses, IK frames per second.

Run: `.venv/bin/python -m benchmarks.gesture_retarget`. Writes `results/gesture_retarget_roundtrip.json`
and prints the figures recorded in BENCHMARKS.md and the README. Reads PAL's motions from ../shared
when present.
"""

from __future__ import annotations

import ari_twin  # noqa: F401  (first: it sets the off-screen GL default before MuJoCo is imported)

# isort: split
import json
import os
import time

import numpy as np

from ari_twin.base.atomic import atomic_output
from ari_twin.controllers.play_motion import load_motions
from ari_twin.gesture_retarget.ari_skeleton import RETARGET_JOINTS
from ari_twin.gesture_retarget.ik import RetargetIK
from ari_twin.gesture_retarget.limit_check import check_trajectory, motion_trajectory
from ari_twin.gesture_retarget.pose_format import POSE_FPS, PoseSequence
from ari_twin.gesture_retarget.retarget import retarget
from ari_twin.gesture_retarget.smoothing import smooth_frames
from ari_twin.models import ari_v1
from ari_twin.sim.motion_library import pal_motions_path
from ari_twin.sim.robot import load_model

RESULTS = "results/gesture_retarget_roundtrip.json"
RANDOM_TRAJECTORIES = 10
RANDOM_SEED = 2026


def random_smooth_frames(ik: RetargetIK, rng: np.random.Generator, frames: int = 150) -> np.ndarray:
    """A smooth random 10-s joint trajectory (T, 10) at 15 fps inside the soft limits, from home."""
    home = ik.skeleton.home
    span = ik.upper - ik.lower
    knots = rng.uniform(ik.lower + 0.15 * span, ik.upper - 0.15 * span, size=(6, len(home)))
    knots[0] = home
    t = np.linspace(0, 1, frames)
    q = np.column_stack([np.interp(t, np.linspace(0, 1, len(knots)), knots[:, j]) for j in range(len(home))])
    kernel = np.hanning(15) / np.hanning(15).sum()
    padded = np.pad(q, ((7, 7), (0, 0)), mode="edge")
    return np.column_stack([np.convolve(padded[:, j], kernel, mode="valid") for j in range(len(home))])


def pal_frames(path: str) -> dict[str, np.ndarray]:
    """PAL's motions (with two points or more) as 15 fps joint frames (T, 10)."""
    out = {}
    for name, motion in load_motions(path).items():
        if len(motion.times_s) < 2:
            continue
        trajectory = motion_trajectory(motion, POSE_FPS)
        columns = {j: trajectory.joint_names.index(j) for j in trajectory.joint_names}
        out[name] = np.array(
            [
                [q[columns[j]] if j in columns else ari_v1.HOME_POSITIONS_RAD[j] for j in RETARGET_JOINTS]
                for q in trajectory.q
            ]
        )
    return out


def round_trip(ik: RetargetIK, model, frames: np.ndarray) -> dict:
    """Retarget ARI's own pose back; joint RMS [rad], bone errors [deg], limit checks."""
    frames = np.clip(frames, ik.lower, ik.upper)
    poses = PoseSequence(np.array([ik.skeleton.bone_directions(q) for q in frames]))
    result = retarget(poses, model, ik=ik, start=frames[0])
    return {
        "frames": len(frames),
        "joint_rms_rad": float(np.sqrt(np.mean((result.frames - frames) ** 2))),
        "median_bone_error_deg": float(np.median(result.residual_deg)),
        "max_bone_error_deg": float(result.residual_deg.max()),
        "limit_violations": len(check_trajectory(result.trajectory)),
    }


def ik_speed(ik: RetargetIK, frames: np.ndarray, repeats: int = 3) -> float:
    """IK frames per second (median of repeats), solving a sequence frame by frame."""
    poses = np.array([ik.skeleton.bone_directions(q) for q in frames])
    rates = []
    for _ in range(repeats):
        q = ik.skeleton.home.copy()
        start = time.perf_counter()
        for directions in poses:
            q = ik.solve(directions, q, 1 / POSE_FPS).q
        rates.append(len(poses) / (time.perf_counter() - start))
    return float(np.median(rates))


def smoothing_cycle_us(ik: RetargetIK, frames: np.ndarray, repeats: int = 3) -> float:
    """ruckig smoothing cost per 150 Hz control cycle [us], replanning at every frame boundary included."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        trajectory = smooth_frames(frames, POSE_FPS, ik.limits)
        times.append((time.perf_counter() - start) / len(trajectory.t))
    return float(np.median(times)) * 1e6


def main() -> None:
    """Run the round trips and the speed measurement; write the results file."""
    model = load_model()
    ik = RetargetIK(model)
    rng = np.random.default_rng(RANDOM_SEED)
    cases = {f"random_{k}": random_smooth_frames(ik, rng) for k in range(RANDOM_TRAJECTORIES)}
    pal = pal_motions_path()
    if pal is not None:
        cases.update({f"pal_{name}": frames for name, frames in pal_frames(str(pal)).items()})
    rows = {name: round_trip(ik, model, frames) for name, frames in cases.items()}
    speed = ik_speed(ik, cases["random_0"])
    cycle_us = smoothing_cycle_us(ik, np.clip(cases["random_0"], ik.lower, ik.upper))
    summary = {
        "command": "python -m benchmarks.gesture_retarget",
        "seed": RANDOM_SEED,
        "worst_joint_rms_rad": max(r["joint_rms_rad"] for r in rows.values()),
        "worst_median_bone_error_deg": max(r["median_bone_error_deg"] for r in rows.values()),
        "limit_violations": sum(r["limit_violations"] for r in rows.values()),
        "ik_frames_per_s": speed,
        "smoothing_us_per_cycle": cycle_us,
        "cases": rows,
    }
    os.makedirs("results", exist_ok=True)
    with atomic_output(RESULTS) as tmp:
        tmp.write_text(json.dumps(summary, indent=2) + "\n")
    header = ("case", "frames", "joint RMS [rad]", "median [deg]", "max [deg]", "violations")
    print("{:18s} {:>6s} {:>16s} {:>13s} {:>10s} {:>10s}".format(*header))
    for name, r in rows.items():
        print(
            f"{name:18s} {r['frames']:6d} {r['joint_rms_rad']:16.4f} {r['median_bone_error_deg']:13.4f} "
            f"{r['max_bone_error_deg']:10.3f} {r['limit_violations']:10d}"
        )
    print(f"IK: {speed:.0f} frames/s ({1e3 / speed:.2f} ms a frame); smoothing {cycle_us:.1f} us a cycle")
    print(f"wrote {RESULTS}")


if __name__ == "__main__":
    main()
