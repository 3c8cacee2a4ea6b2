"""Differential drive: (v, w) commands to wheel velocities within ARI's limits, and wheel odometry."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ari_twin.base.geometry import advance_pose
from ari_twin.models.ari_v1 import (
    BASE_ANGULAR_ACCELERATION_MAX_RAD_S2,
    BASE_ANGULAR_VELOCITY_MAX_RAD_S,
    BASE_LINEAR_ACCELERATION_MAX_M_S2,
    BASE_LINEAR_VELOCITY_MAX_M_S,
    BASE_LINEAR_VELOCITY_MIN_M_S,
    CMD_VEL_TIMEOUT_S,
    WHEEL_RADIUS_M,
    WHEEL_SEPARATION_M,
    WHEEL_VELOCITY_MAX_RAD_S,
)


class Twist(NamedTuple):
    """Planar base velocity: forward v [m/s], yaw rate w [rad/s]."""

    linear_m_s: float
    angular_rad_s: float


def twist_to_wheels(twist: Twist) -> np.ndarray:
    """Wheel velocities (left, right) [rad/s] for a twist, scaled down together if a wheel would saturate."""
    half_track = WHEEL_SEPARATION_M / 2
    wheels = np.array(
        [
            (twist.linear_m_s - twist.angular_rad_s * half_track) / WHEEL_RADIUS_M,
            (twist.linear_m_s + twist.angular_rad_s * half_track) / WHEEL_RADIUS_M,
        ]
    )
    peak = np.abs(wheels).max()
    return wheels * (WHEEL_VELOCITY_MAX_RAD_S / peak) if peak > WHEEL_VELOCITY_MAX_RAD_S else wheels


def wheels_to_twist(wheels_rad_s: np.ndarray) -> Twist:
    """The twist that wheel velocities (left, right) [rad/s] produce when rolling without slip."""
    left, right = np.asarray(wheels_rad_s, float) * WHEEL_RADIUS_M
    return Twist(float((left + right) / 2), float((right - left) / WHEEL_SEPARATION_M))


class DiffDriveController:
    """Turns velocity commands into wheel velocities, within ARI's speed and acceleration limits.

    Commands are clamped (v in [-0.2, 1.0] m/s, |w| <= 120 deg/s), then approached at no more than
    1.0 m/s^2 and 120 deg/s^2. A command older than the vendor's 0.25 s timeout is replaced by a stop.
    """

    def __init__(self, dt_s: float) -> None:
        self.dt_s = dt_s
        self._command = Twist(0.0, 0.0)
        self._command_age_s = 0.0
        self.current = Twist(0.0, 0.0)

    def command(self, linear_m_s: float, angular_rad_s: float) -> None:
        """Set the desired twist (non-finite values mean stop)."""
        v = linear_m_s if np.isfinite(linear_m_s) else 0.0
        w = angular_rad_s if np.isfinite(angular_rad_s) else 0.0
        self._command = Twist(
            float(np.clip(v, BASE_LINEAR_VELOCITY_MIN_M_S, BASE_LINEAR_VELOCITY_MAX_M_S)),
            float(np.clip(w, -BASE_ANGULAR_VELOCITY_MAX_RAD_S, BASE_ANGULAR_VELOCITY_MAX_RAD_S)),
        )
        self._command_age_s = 0.0

    def reset(self) -> None:
        """Stand still with no command."""
        self._command = self.current = Twist(0.0, 0.0)
        self._command_age_s = 0.0

    def update(self) -> np.ndarray:
        """Advance one control period; returns wheel velocity targets (left, right) [rad/s]."""
        self._command_age_s += self.dt_s
        goal = self._command if self._command_age_s <= CMD_VEL_TIMEOUT_S else Twist(0.0, 0.0)
        dv = BASE_LINEAR_ACCELERATION_MAX_M_S2 * self.dt_s
        dw = BASE_ANGULAR_ACCELERATION_MAX_RAD_S2 * self.dt_s
        v, w = self.current
        self.current = Twist(
            min(max(goal.linear_m_s, v - dv), v + dv),
            min(max(goal.angular_rad_s, w - dw), w + dw),
        )
        return twist_to_wheels(self.current)


class WheelOdometry:
    """Planar pose (x [m], y [m], yaw [rad]) integrated from wheel angles (left, right) [rad]."""

    def __init__(self) -> None:
        self.pose = np.zeros(3)
        self._last_wheels: np.ndarray | None = None

    def reset(self, wheel_angles_rad: np.ndarray, pose: np.ndarray | None = None) -> None:
        """Start from the given wheel angles and pose (default: the origin)."""
        self._last_wheels = np.asarray(wheel_angles_rad, float).copy()
        self.pose = np.zeros(3) if pose is None else np.asarray(pose, float).copy()

    def update(self, wheel_angles_rad: np.ndarray) -> np.ndarray:
        """Integrate the wheel rotation since the last call (midpoint rule); returns the pose (3,)."""
        wheels = np.asarray(wheel_angles_rad, float)
        if self._last_wheels is None:
            self.reset(wheels)
        step = wheels_to_twist(wheels - self._last_wheels)  # distance [m] and heading change [rad]
        self._last_wheels = wheels.copy()
        self.pose = advance_pose(self.pose, step.linear_m_s, step.angular_rad_s)
        return self.pose.copy()
