"""ARI's head: pan/tilt position and velocity commands within the head's limits."""

from __future__ import annotations

import numpy as np

from ari_twin.controllers.trajectory import JointTrajectoryController


class HeadController:
    """Pan (`head_1_joint`) and tilt (`head_2_joint`) through a 2-joint trajectory controller.

    Positions are clamped into the soft limits; velocities are followed with braking that stops the
    head inside them. Tilt is positive looking down (the vendor's axis sign).
    """

    def __init__(self, trajectory: JointTrajectoryController) -> None:
        if trajectory.names != ("head_1_joint", "head_2_joint"):
            raise ValueError(f"HeadController needs ('head_1_joint', 'head_2_joint'), got {trajectory.names}")
        self.trajectory = trajectory

    def look(self, pan_rad: float, tilt_rad: float) -> np.ndarray:
        """Move to (pan, tilt) [rad]; returns the target after clamping into the limits."""
        return self.trajectory.set_position_target(np.array([pan_rad, tilt_rad], float))

    def move(self, pan_rate_rad_s: float, tilt_rate_rad_s: float) -> None:
        """Turn at (pan, tilt) rates [rad/s], clamped to the velocity limits."""
        self.trajectory.set_velocity_target(np.array([pan_rate_rad_s, tilt_rate_rad_s], float))
