"""Accuracy figures of the robot and its controllers (the README's 'Measured' table): drift, driving, turning, tracking.

Run: `.venv/bin/python -m benchmarks.foundation_accuracy`. Reads PAL's motions from ../shared when present.
"""

from __future__ import annotations

import ari_twin  # noqa: F401  (first: it sets the off-screen GL default before MuJoCo is imported)

# isort: split
import numpy as np

from ari_twin.controllers.ari import AriController
from ari_twin.controllers.play_motion import load_motions
from ari_twin.sim.motion_library import default_motions_path
from ari_twin.sim.robot import load_model
from ari_twin.sim.simulation import Simulation


def run(controller: AriController, seconds: float, v: float = 0.0, w: float = 0.0) -> None:
    """Command (v, w) for `seconds` of control periods."""
    for _ in range(round(seconds / controller.sim.control_dt_s)):
        controller.base.command(v, w)
        controller.step()


def main() -> None:
    """Print the measurements."""
    sim = Simulation(load_model())
    ari = AriController(sim)
    x0, q0 = np.array(sim.index.base_pose(sim.data)), sim.index.arm_head.positions(sim.data)
    run(ari, 10.0)
    drift = np.array(sim.index.base_pose(sim.data)) - x0
    hold = np.abs(sim.index.arm_head.positions(sim.data) - q0).max()
    print(
        f"idle 10 s: drift {np.hypot(*drift[:2]) * 1e3:.4f} mm, yaw {np.degrees(drift[2]):.5f} deg, arms {hold:.5f} rad"
    )
    for label, v, w, seconds in (
        ("drive 4 s at 0.5 m/s", 0.5, 0.0, 4.0),
        ("turn 2 s at 45 deg/s", 0.0, np.pi / 4, 2.0),
    ):
        sim.reset()
        ari.reset()
        run(ari, seconds, v, w)
        run(ari, 2.0)
        pose = np.array(sim.index.base_pose(sim.data))
        odometry_error = np.hypot(*(ari.odometry.pose[:2] - pose[:2]))
        print(
            f"{label}: x {pose[0]:.4f} m, yaw {np.degrees(pose[2]):.3f} deg; odometry off by "
            f"{odometry_error * 1e3:.2f} mm, {np.degrees(ari.odometry.pose[2] - pose[2]):.3f} deg"
        )
    for name, motion in load_motions(default_motions_path()).items():
        sim.reset()
        ari.reset()
        player = ari.play(motion)
        errors = []
        while not player.done:
            ari.step()
            errors.append(sim.index.arm_head.positions(sim.data) - ari.reference)
        print(f"motion {name:12s}: tracking RMS {np.sqrt(np.mean(np.square(errors))):.4f} rad")


if __name__ == "__main__":
    main()
