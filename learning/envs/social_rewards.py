"""Reward components and episode metrics of social navigation (D6.5 eqs. 5.28-5.35).

Distances d(robot, person) [m] are from the person's centre to ARI's footprint rectangle (0 inside it).
Angles, in [0, pi]: theta_(i,r) between person i's facing direction (their direction of motion when
walking, the crowd model turns them to it) and the direction from them to the robot; theta_(r,i)
between the robot's direction of motion (its heading, reversed while it backs up) and the direction
to person i.
Parameter choices (D6.5 names them, leaves their values open): d_c = 0.3 m (a person's 0.2 m body
within 0.1 m of the footprint); d_s = 1.2 m (the edge of personal space); theta_th = 100 deg, half
the 200 deg field of view of the crowd's social force model; D = half the room's diagonal, so that
R_g = 1 - d/D stays in [-1, 1]. R_s is capped at 1 (eq. 5.30 grows without bound far from everyone).
As printed, eqs. 5.31-5.33 reward the awareness they mean to minimise (R_a is largest in front of a
person, heading at them) and eq. 5.34 penalises being seen standing still (-e^0 = -1). With
`corrected=True` (printed is the default): R_a = min_i -(R_visible,i x R_direction,i), low awareness
rewarded as the text says, and R_v,i = -(e^|v| - 1)(1 - theta_(i,r)/theta_th), zero at rest.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ari_twin.sim.people.crowd import Rectangle
from ari_twin.sim.people.pedestrians import Disc
from ari_twin.sim.people.social_force import SocialForceParameters
from ari_twin.sim.people.vector_math import row_norms

COMPONENTS = ("goal", "collision", "social", "approach", "velocity")
PROXEMIC_ZONES_M = {"intimate": 0.45, "personal": 1.2, "social": 3.6}  # Hall's proxemic distances [m]


@dataclass(frozen=True, kw_only=True)
class SocialRewardParameters:
    """Thresholds of the components; see the module docstring for where each value comes from."""

    collision_m: float = 0.3  # d_c
    social_m: float = 1.2  # d_s
    visibility_rad: float = SocialForceParameters().field_of_view_rad / 2  # theta_th
    goal_normaliser_m: float = float(np.hypot(15.0, 10.0) / 2)  # D
    corrected: bool = False  # R_a and R_v with the signs of the text (module docstring), not as printed


def angle_between(directions: np.ndarray, vectors: np.ndarray) -> np.ndarray:
    """Unsigned angles [rad] in [0, pi] between unit directions (N, 2) and vectors (N, 2)."""
    cos = (directions * vectors).sum(-1) / np.maximum(row_norms(vectors), 1e-12)
    return np.arccos(np.clip(cos, -1.0, 1.0))


def distances_to_robot(footprint: Rectangle | Disc, people_xy: np.ndarray) -> np.ndarray:
    """Distance (N,) [m] from each person's centre (N, 2) to the robot's footprint (0 inside it)."""
    return row_norms(people_xy - footprint.closest_points(people_xy))


def social_reward_components(
    robot_pose: np.ndarray,
    robot_speed_m_s: float,
    goal_xy: np.ndarray,
    people_xy: np.ndarray,
    distances_m: np.ndarray,
    people_heading_rad: np.ndarray,
    p: SocialRewardParameters,
) -> np.ndarray:
    """(R_g, R_c, R_s, R_a, R_v) for one instant; robot pose (x, y, yaw), people (N, 2), their distances to
    ARI's footprint (N,) [m] (`distances_to_robot`) and headings (N,)."""
    r_g = 1.0 - float(np.hypot(*(robot_pose[:2] - goal_xy))) / p.goal_normaliser_m
    if len(people_xy) == 0:
        return np.array([r_g, 0.0, 1.0, 1.0, 0.0])
    d = distances_m
    r_c = -1.0 if (d < p.collision_m).any() else 0.0
    r_s = min(1.0, float(np.min(d / p.social_m - 1.0)))
    facing = np.stack([np.cos(people_heading_rad), np.sin(people_heading_rad)], -1)
    theta_ir = angle_between(facing, robot_pose[:2] - people_xy)
    yaw = robot_pose[2] + (np.pi if robot_speed_m_s < 0 else 0.0)
    moving = np.broadcast_to([np.cos(yaw), np.sin(yaw)], people_xy.shape)
    theta_ri = angle_between(moving, people_xy - robot_pose[:2])
    th = p.visibility_rad
    seen = theta_ir < th
    visible = np.where(seen, 1.0 - theta_ir / th, -(theta_ir - th) / (np.pi - th))
    direction = np.where(seen, 1.0 - theta_ri / (np.pi / 2), 1.0)
    awareness = visible * direction
    r_a = float(np.min(-awareness if p.corrected else awareness))
    speed_cost = np.exp(abs(robot_speed_m_s)) - (1.0 if p.corrected else 0.0)
    r_v = float(np.min(np.where(seen, -speed_cost * (1.0 - theta_ir / th), 0.0)))
    return np.array([r_g, r_c, r_s, r_a, r_v])


class NavigationRecorder:
    """Collects one episode's robot positions and distances to people, and sums it up as metrics."""

    def __init__(self, goal_xy: np.ndarray, goal_radius_m: float, step_s: float, collision_m: float) -> None:
        self.goal_xy = np.asarray(goal_xy, float)
        self.goal_radius_m = goal_radius_m
        self.step_s = step_s
        self.collision_m = collision_m
        self.positions: list[np.ndarray] = []
        self.min_distances: list[float] = []

    def add(self, robot_xy: np.ndarray, distances_m: np.ndarray) -> None:
        """One instant (the first at reset, t = 0): robot position (2,) [m], distances to every person (N,) [m]."""
        self.positions.append(np.asarray(robot_xy, float).copy())
        self.min_distances.append(float(np.min(distances_m)) if len(distances_m) else np.inf)

    def metrics(self) -> dict[str, float]:
        """success, collision_rate (fraction of steps), time_to_goal_s (NaN if never), path_length_m (to the
        goal or the end), min_distance_m, and for each proxemic zone the fraction of steps intruding it."""
        positions = np.array(self.positions).reshape(-1, 2)
        d = np.array(self.min_distances)
        reached = np.flatnonzero(row_norms(positions - self.goal_xy) < self.goal_radius_m)
        end = int(reached[0]) if reached.size else len(positions) - 1
        path = float(row_norms(np.diff(positions[: end + 1], axis=0)).sum()) if len(positions) > 1 else 0.0
        metrics = {
            "success": float(reached.size > 0),
            "collision_rate": float(np.mean(d < self.collision_m)) if d.size else 0.0,
            "time_to_goal_s": float(end * self.step_s) if reached.size else float("nan"),
            "path_length_m": path,
            "min_distance_m": float(d.min()) if d.size else float("inf"),
        }
        for zone, radius in PROXEMIC_ZONES_M.items():
            metrics[f"{zone}_intrusion_rate"] = float(np.mean(d < radius)) if d.size else 0.0
        return metrics
