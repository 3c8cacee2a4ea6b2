"""Social-navigation metrics of one episode and of many, after Francis et al. 2023 ("Principles and
Guidelines for Evaluating Social Robot Navigation Algorithms", their Table of metrics).

Per episode, from the episode's `Trace` (steps of dt [s]):
- outcome: success, collision (with a person or a wall) or timeout, one of them;
- time_to_goal_s (successes only, NaN otherwise); path_length_m of the reference point;
- spl: success x l / max(p, l), l = the straight start-goal distance less the goal radius (Anderson et
  al. 2018's SPL with the straight line as the shortest path: exact in the open scenarios, a lower
  bound where walls are in the way);
- min_distance_m: least gap between ARI's footprint and a person's surface;
- intimate / personal / social space intrusion: fraction of steps with a person's centre within
  0.45 / 1.2 / 3.6 m of the footprint (Hall's proxemic zones);
- min_ttc_s: least time to collision (the robot's disc and the people at constant velocity);
- speed, acceleration and jerk of the reference point by finite differences: mean and max of |v| [m/s],
  |a| [m/s^2], mean |j| [m/s^3];
- path_irregularity_rad_m: total turning less the turn needed to face the goal at the start, per metre
  of path (Guzzi et al. 2013).
Over episodes (`summarise`): the rates of the outcomes, and each metric's mean over the episodes where it
is finite (time to goal and path length over successes, as CrowdNav reports them; SPL over all).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ari_twin.base.geometry import wrap_angle
from ari_twin.learning.envs.social_rewards import PROXEMIC_ZONES_M
from ari_twin.learning.navigation.episode import GOAL_RADIUS_M, NavEpisode

OUTCOMES = ("success", "collision_human", "collision_wall", "timeout")


def episode_metrics(episode: NavEpisode) -> dict[str, Any]:
    """The metrics of a finished episode (see the module docstring)."""
    if episode.outcome is None:
        raise RuntimeError("navigation metrics: the episode has not ended")
    trace, dt = episode.trace, episode.step_s
    poses = np.array(trace.poses)  # (T, 3)
    velocities = np.array(trace.velocities)  # (T, 2)
    steps = np.diff(poses[:, :2], axis=0)
    path = float(np.hypot(steps[:, 0], steps[:, 1]).sum())
    success = episode.outcome == "success"
    start, goal = episode.scenario.robot_start, episode.scenario.robot_goal
    shortest = max(float(np.hypot(*(goal - start[:2]))) - GOAL_RADIUS_M, 0.0)
    gaps = np.array(trace.clearances)
    to_centres = gaps + episode.scenario.people.radius_m
    accelerations = np.diff(velocities, axis=0) / dt
    jerks = np.diff(accelerations, axis=0) / dt
    turning = float(np.abs(wrap_angle(np.diff(poses[:, 2]))).sum())
    facing_goal = abs(float(wrap_angle(np.arctan2(*(goal - start[:2])[::-1]) - start[2])))
    metrics: dict[str, Any] = {
        "outcome": episode.outcome,
        "success": success,
        "time_to_goal_s": episode.time_s if success else float("nan"),
        "duration_s": episode.time_s,
        "path_length_m": path,
        "spl": float(success) * shortest / max(path, shortest, 1e-9),
        "min_distance_m": float(gaps.min()),
        "min_ttc_s": float(np.min(trace.times_to_collision)),
        "speed_mean_m_s": float(np.hypot(*velocities.T).mean()),
        "speed_max_m_s": float(np.hypot(*velocities.T).max()),
        "acceleration_mean_m_s2": _mean_norm(accelerations),
        "acceleration_max_m_s2": float(np.hypot(*accelerations.T).max(initial=0.0)),
        "jerk_mean_m_s3": _mean_norm(jerks),
        "path_irregularity_rad_m": max(turning - facing_goal, 0.0) / path if path > 1e-9 else 0.0,
    }
    for zone, radius in PROXEMIC_ZONES_M.items():
        metrics[f"{zone}_space_intrusion"] = float(np.mean(to_centres < radius))
    return metrics


def _mean_norm(vectors: np.ndarray) -> float:
    return float(np.hypot(*vectors.T).mean()) if len(vectors) else 0.0


def summarise(per_episode: list[dict[str, Any]]) -> dict[str, Any]:
    """Rates of the outcomes and the means of the metrics over episodes (NaN where no episode defines one)."""
    if not per_episode:
        raise ValueError("navigation metrics: no episodes to summarise")
    outcomes = [m["outcome"] for m in per_episode]
    summary: dict[str, Any] = {"episodes": len(per_episode)}
    summary["success_rate"] = outcomes.count("success") / len(outcomes)
    summary["collision_rate"] = (outcomes.count("collision_human") + outcomes.count("collision_wall")) / len(outcomes)
    summary["human_collision_rate"] = outcomes.count("collision_human") / len(outcomes)
    summary["wall_collision_rate"] = outcomes.count("collision_wall") / len(outcomes)
    summary["timeout_rate"] = outcomes.count("timeout") / len(outcomes)
    successes = [m for m in per_episode if m["success"]]
    for key in ("time_to_goal_s", "path_length_m"):
        summary[key] = float(np.mean([m[key] for m in successes])) if successes else float("nan")
    for key in per_episode[0]:
        if key in summary or key in ("outcome", "success"):
            continue
        values = np.array([m[key] for m in per_episode], float)
        finite = values[np.isfinite(values)]
        summary[key] = float(finite.mean()) if finite.size else float("nan")
    return summary
