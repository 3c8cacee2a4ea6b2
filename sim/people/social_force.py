"""The social force model of Helbing and Molnar (1995), "Social force model for pedestrian dynamics".

dv/dt = (v0 e - v) / tau + sum_j f_ij + sum_B f_iB, with the repulsion between people from the
elliptical potential V(b) = V0 exp(-b / sigma), where 2b = sqrt((|r| + |r - v_j dt e_j|)^2 - (v_j dt)^2),
and from walls, furniture and the robot from U(d) = U0 exp(-d / R) of the distance d to their
boundary. Forces from behind (outside the 200 deg field of view) are weighted by c = 0.5.
Speeds are capped at 1.3 v0. Every parameter is in `SocialForceParameters`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ari_twin.sim.people.vector_math import clamp, row_norms


@dataclass(frozen=True, kw_only=True)
class SocialForceParameters:
    """Parameters of the model; defaults from Helbing and Molnar (1995) unless noted."""

    relaxation_time_s: float = 0.5  # tau
    people_strength_m2_s2: float = 2.1  # V0
    people_range_m: float = 0.3  # sigma
    step_time_s: float = 2.0  # dt of the ellipse: how far ahead another person's step counts
    obstacle_strength_m2_s2: float = 10.0  # U0 (walls, furniture, the robot)
    obstacle_range_m: float = 0.2  # R
    field_of_view_rad: float = np.radians(200.0)
    behind_weight: float = 0.5  # c
    max_speed_factor: float = 1.3
    body_radius_m: float = 0.2  # a person's footprint, for keeping clear of obstacles (our choice)


def _fov_weight(direction: np.ndarray, force: np.ndarray, p: SocialForceParameters) -> np.ndarray:
    """c where the force comes from behind the walking direction (..., 2), else 1."""
    cos_limit = np.cos(p.field_of_view_rad / 2)
    cos = np.sum(direction * -force, axis=-1) / np.maximum(row_norms(force), 1e-12)
    return np.where(cos >= cos_limit, 1.0, p.behind_weight)


def people_forces(positions: np.ndarray, velocities: np.ndarray, p: SocialForceParameters) -> np.ndarray:
    """Repulsion (N, 2) [m/s^2] each person feels from all others; positions and velocities (N, 2)."""
    n = len(positions)
    if n < 2:
        return np.zeros_like(positions)
    r = positions[:, None, :] - positions[None, :, :]  # r_ij = x_i - x_j, (N, N, 2)
    speed = row_norms(velocities)
    heading = velocities / np.maximum(speed, 1e-9)[:, None]
    step = (speed * p.step_time_s)[None, :, None] * heading[None, :, :]  # v_j dt e_j
    # -grad V(b(r)) = V0 / sigma exp(-b / sigma) grad b, with grad b = A / (4 b) (r / |r| + (r - s) / |r - s|)
    # from b^2 = (A^2 - |s|^2) / 4 and A = |r| + |r - s|.
    behind = r - step
    u, w = np.maximum(row_norms(r), 1e-9), np.maximum(row_norms(behind), 1e-9)
    a = u + w
    b = 0.5 * np.sqrt(np.maximum(a**2 - np.sum(step**2, axis=-1), 1e-12))
    grad_b = (a / (4 * b))[..., None] * (r / u[..., None] + behind / w[..., None])
    magnitude = p.people_strength_m2_s2 / p.people_range_m * np.exp(-b / p.people_range_m)
    force = magnitude[..., None] * grad_b
    force[np.arange(n), np.arange(n)] = 0.0
    weight = _fov_weight(heading[:, None, :], force, p)
    return np.sum(weight[..., None] * force, axis=1)


def obstacle_forces(
    positions: np.ndarray, closest_points: np.ndarray, velocities: np.ndarray, p: SocialForceParameters
) -> np.ndarray:
    """Repulsion (N, 2) from obstacles, given each person's closest point on each obstacle (N, M, 2)."""
    away = positions[:, None, :] - closest_points
    distance = row_norms(away)
    gap = np.maximum(distance - p.body_radius_m, 1e-3)
    magnitude = p.obstacle_strength_m2_s2 / p.obstacle_range_m * np.exp(-gap / p.obstacle_range_m)
    force = (magnitude / np.maximum(distance, 1e-9))[..., None] * away
    speed = row_norms(velocities)
    heading = velocities / np.maximum(speed, 1e-9)[:, None]
    weight = _fov_weight(heading[:, None, :], force, p)
    return np.sum(weight[..., None] * force, axis=1)


def goal_forces(
    positions: np.ndarray,
    velocities: np.ndarray,
    goals: np.ndarray,
    desired_speed: np.ndarray,
    p: SocialForceParameters,
) -> np.ndarray:
    """(v0 e - v) / tau toward each goal (N, 2); a person within 0.5 m of the goal slows down to it."""
    to_goal = goals - positions
    distance = row_norms(to_goal)
    speed = desired_speed * clamp(distance / 0.5, 0.0, 1.0)
    desired = to_goal / np.maximum(distance, 1e-9)[:, None] * speed[:, None]
    return (desired - velocities) / p.relaxation_time_s


def limit_speed(velocities: np.ndarray, desired_speed: np.ndarray, p: SocialForceParameters) -> np.ndarray:
    """Velocities (N, 2) capped at max_speed_factor times each person's desired speed."""
    cap = p.max_speed_factor * desired_speed
    speed = row_norms(velocities)
    return velocities * np.minimum(1.0, cap / np.maximum(speed, 1e-9))[:, None]
