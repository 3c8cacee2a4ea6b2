"""Forward kinematics computed straight from the fact table's joint transforms, independent of the MJCF."""

from __future__ import annotations

import numpy as np


def rpy_matrix(rpy: list[float]) -> np.ndarray:
    """URDF roll-pitch-yaw (fixed X, Y, Z axes) as a rotation matrix: Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def axis_angle_matrix(axis: list[float], angle: float) -> np.ndarray:
    """Rotation by `angle` [rad] about a unit axis (Rodrigues)."""
    k = np.asarray(axis, float) / np.linalg.norm(axis)
    skew = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * skew + (1 - np.cos(angle)) * skew @ skew


def link_pose(facts: dict, link: str, q: dict[str, float]) -> tuple[np.ndarray, np.ndarray]:
    """(position (3,), rotation (3, 3)) of a link in base_footprint, for joint angles q [rad] by name."""
    by_child = {j["child"]: j for j in facts["joints"]}
    chain = []
    while link in by_child:
        chain.append(by_child[link])
        link = by_child[link]["parent"]
    position, rotation = np.zeros(3), np.eye(3)
    for joint in reversed(chain):
        position = position + rotation @ np.asarray(joint["xyz"], float)
        rotation = rotation @ rpy_matrix(joint["rpy"])
        if joint["type"] in ("revolute", "continuous"):
            rotation = rotation @ axis_angle_matrix(joint["axis"], q.get(joint["name"], 0.0))
    return position, rotation
