"""Planar geometry shared by the layers: angle wrapping, yaw quaternions, 2-D rotations, pose integration.

Angles in radians, positions in metres, planar poses (x [m], y [m], yaw [rad]) in the world frame
(x forward of the room's origin, z up). Quaternions are wxyz, MuJoCo's order.
"""

from __future__ import annotations

import math
from typing import TypeVar

import numpy as np

_Angle = TypeVar("_Angle", float, np.ndarray)


def wrap_angle(angle_rad: _Angle) -> _Angle:
    """The same angle in (-pi, pi] [rad]; floats stay floats, arrays keep their shape."""
    if isinstance(angle_rad, np.ndarray):
        return np.angle(np.exp(1j * angle_rad))
    return math.atan2(math.sin(angle_rad), math.cos(angle_rad))  # the same as np.angle, for one number


def yaw_quat(yaw_rad: float) -> np.ndarray:
    """Unit quaternion wxyz (4,) of a rotation by yaw_rad about z."""
    return np.array([np.cos(yaw_rad / 2), 0.0, 0.0, np.sin(yaw_rad / 2)])


def rot2d(yaw_rad: float | np.ndarray) -> np.ndarray:
    """Rotation matrices (..., 2, 2) that turn planar vectors by yaw_rad counter-clockwise."""
    if not isinstance(yaw_rad, np.ndarray) or yaw_rad.ndim == 0:  # one angle, kept cheap (the crowd's loop)
        c, s = math.cos(yaw_rad), math.sin(yaw_rad)
        return np.array([[c, -s], [s, c]])
    c, s = np.cos(yaw_rad), np.sin(yaw_rad)
    return np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)


def local_to_world(pose: tuple[float, float, float] | np.ndarray, point_local: np.ndarray) -> np.ndarray:
    """Points (..., 2) given in the frame of planar `pose`, expressed in the world [m]."""
    return np.asarray(point_local, float) @ rot2d(float(pose[2])).T + (pose[0], pose[1])


def world_to_local(pose: tuple[float, float, float] | np.ndarray, point_world: np.ndarray) -> np.ndarray:
    """Points (..., 2) in the world, expressed in the frame of planar `pose` [m]."""
    return (np.asarray(point_world, float) - (pose[0], pose[1])) @ rot2d(float(pose[2]))


def advance_pose(pose: np.ndarray, distance_m: float, turn_rad: float) -> np.ndarray:
    """A unicycle pose (3,) after moving distance_m along and turning turn_rad (midpoint rule); yaw unwrapped."""
    heading = pose[2] + turn_rad / 2
    step = np.array([distance_m * np.cos(heading), distance_m * np.sin(heading), turn_rad])
    return np.asarray(pose, float) + step
