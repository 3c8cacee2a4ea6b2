"""The field's navigation baselines, through one interface: `command(state, robot)` -> the robot's command.

- "go-to-goal" (CrowdNav's "linear"): straight at the goal at full speed (no further than the goal in one step).
- "orca": the robot runs ORCA itself, as CrowdNav's ORCA robot (`policy/orca.py`): one RVO2 step with the
  robot (radius + 0.01 m, preferred velocity toward the goal at full speed, the vector to the goal itself
  inside 1 m of it) and every person as agents (radius + 0.01 m,
  their velocity now as both velocity and preferred velocity), neighbours within 10 m, at most 10, time
  horizons 5 s; the robot takes the velocity RVO2 gives it.
- "social-force": the robot is a Helbing-Molnar pedestrian: goal force at full speed (relaxation 0.5 s),
  the elliptical repulsion from every person (as one of them), and the obstacle repulsion U0 exp(-gap / R)
  from the walls and from the people's discs (gap from the robot's disc to their surface: the model's
  people are points, CrowdNav's are 0.3 m discs); the velocity it reaches after one step.
- "dwa": a dynamic-window local planner (Fox, Burgard and Thrun 1997): every command reachable within one
  step (a grid of 11 x 11 for ARI's (v, w), 11 speeds x 22 directions for the holonomic robot), and the
  command straight at the goal, held for
  2 s against the people at constant velocity; commands whose disc touches a person or a wall are
  dropped; the rest scored 1.0 x progress toward the goal [m] + 0.5 x min(clearance, 1 m) + 0.1 x speed.
  If every command collides, the one that keeps the largest clearance.
Holonomic outputs reach ARI's base through `Robot.command_from_velocity` (its rule is in `robots`).
"""

from __future__ import annotations

import dataclasses
from typing import Protocol

import numpy as np

from ari_twin.base.errors import ConfigError
from ari_twin.learning.navigation.episode import NavState
from ari_twin.learning.navigation.robots import Robot
from ari_twin.sim.people.pedestrians import HUMAN_SPEED_M_S, Disc, orca_velocities
from ari_twin.sim.people.social_force import (
    SocialForceParameters,
    goal_forces,
    limit_speed,
    obstacle_forces,
    people_forces,
)
from ari_twin.sim.people.vector_math import row_norms

DWA_HORIZON_S = 2.0  # [s]
DWA_RESOLUTION = 11
DWA_WEIGHTS = {"progress": 1.0, "clearance": 0.5, "speed": 0.1}
DWA_CLEARANCE_CAP_M = 1.0


class NavPolicy(Protocol):
    """A navigation policy: the command (2,) for the robot in the state it sees."""

    def command(self, state: NavState, robot: Robot) -> np.ndarray:
        """The command now."""


def goal_velocity(state: NavState, approach_s: float) -> np.ndarray:
    """(2,) [m/s]: toward the goal at full speed, slower when the goal is nearer than approach_s [s] away."""
    to_goal = state.goal - state.robot_pose[:2]
    distance = float(np.hypot(*to_goal))
    return to_goal * min(1.0 / approach_s, state.robot_max_speed_m_s / max(distance, 1e-12))


class GoToGoal:
    """Straight at the goal, blind to the people."""

    def command(self, state: NavState, robot: Robot) -> np.ndarray:
        return robot.command_from_velocity(goal_velocity(state, state.step_s))


class Orca:
    """The robot avoids the people with ORCA (CrowdNav's ORCA robot)."""

    def command(self, state: NavState, robot: Robot) -> np.ndarray:
        n = len(state.people_position)
        positions = np.vstack([robot.disc_centre(state.robot_pose), state.people_position])
        velocities = np.vstack([state.robot_velocity, state.people_velocity])
        preferred = np.vstack([goal_velocity(state, 1.0), state.people_velocity])  # CrowdNav's rule
        radii = np.append(state.robot_radius_m, np.full(n, state.people_radius_m))
        speeds = np.append(state.robot_max_speed_m_s, np.full(n, HUMAN_SPEED_M_S))
        chosen = orca_velocities(positions, velocities, preferred, radii, speeds, state.walls, state.step_s)[0]
        return robot.command_from_velocity(chosen)


class SocialForce:
    """The robot walks like a person of the social force model."""

    def command(self, state: NavState, robot: Robot) -> np.ndarray:
        p = dataclasses.replace(SocialForceParameters(), body_radius_m=state.robot_radius_m)
        centre = robot.disc_centre(state.robot_pose)[None]
        velocity = state.robot_velocity[None]
        speed = np.array([state.robot_max_speed_m_s])
        force = goal_forces(centre, velocity, state.goal[None], speed, p)
        bodies = [Disc(tuple(x), state.people_radius_m) for x in state.people_position] + list(state.walls)
        if len(state.people_position):
            everyone = np.vstack([centre, state.people_position])
            force = force + people_forces(everyone, np.vstack([velocity, state.people_velocity]), p)[:1]
        if bodies:  # the people's discs and the walls as obstacles: repulsion from their surfaces
            closest = np.stack([b.closest_points(centre) for b in bodies], axis=1)  # (1, M, 2)
            force = force + obstacle_forces(centre, closest, velocity, p)
        wanted = limit_speed(velocity + force * state.step_s, speed / p.max_speed_factor, p)
        return robot.command_from_velocity(wanted[0])


class DynamicWindow:
    """A DWA-style local planner over the robot's reachable commands."""

    def command(self, state: NavState, robot: Robot) -> np.ndarray:
        window = robot.candidate_commands(state.step_s, DWA_RESOLUTION)
        straight = robot.command_from_velocity(goal_velocity(state, state.step_s))
        candidates = np.vstack([window, straight])  # (K, 2)
        paths, clearance = predicted_clearances(candidates, DWA_HORIZON_S, state, robot)
        safe = clearance >= 0.0
        if not safe.any():
            return candidates[int(np.argmax(clearance))]
        score = dwa_scores(paths, clearance, state, robot)
        return candidates[int(np.argmax(np.where(safe, score, -np.inf)))]


def dwa_scores(paths: np.ndarray, clearance: np.ndarray, state: NavState, robot: Robot) -> np.ndarray:
    """The dynamic window's score (K,) of candidate paths (K, T, 2) with their least gaps (K,) [m]: progress
    toward the goal by the path's end [m], the gap (capped) and the first step's speed [m/s], weighted."""
    here = robot.disc_centre(state.robot_pose)
    progress = row_norms(state.goal - here) - row_norms(state.goal - paths[:, -1])
    speed = row_norms(paths[:, 0] - here) / state.step_s
    return (
        DWA_WEIGHTS["progress"] * progress
        + DWA_WEIGHTS["clearance"] * np.minimum(clearance, DWA_CLEARANCE_CAP_M)
        + DWA_WEIGHTS["speed"] * speed
    )


def predicted_clearances(
    commands: np.ndarray, horizon_s: float, state: NavState, robot: Robot
) -> tuple[np.ndarray, np.ndarray]:
    """Each of commands (K, 2) held for horizon_s, the people walking on at their present velocities: the
    robot's disc centres (K, T, 2) every step and the least gap (K,) [m] to a person or a wall on the way."""
    paths = robot.predict(commands, horizon_s, state.step_s)
    times = np.arange(1, paths.shape[1] + 1)[:, None, None] * state.step_s
    people = state.people_position[None] + times * state.people_velocity[None]  # (T, N, 2)
    return paths, _clearances(paths, people, state)


def _clearances(paths: np.ndarray, people: np.ndarray, state: NavState) -> np.ndarray:
    """Least gap (K,) [m] between the robot's disc along each path (K, T, 2) and the people (T, N, 2) or walls."""
    gap = np.full(len(paths), np.inf)
    if people.shape[1]:
        gap = (row_norms(paths[:, :, None] - people[None]) - state.people_radius_m).min(axis=(1, 2))
    points = paths.reshape(-1, 2)
    for wall in state.walls:
        gap = np.minimum(gap, row_norms(points - wall.closest_points(points)).reshape(paths.shape[:2]).min(axis=1))
    return gap - state.robot_radius_m


PEERS: dict[str, type[GoToGoal | Orca | SocialForce | DynamicWindow]] = {
    "go-to-goal": GoToGoal,
    "orca": Orca,
    "social-force": SocialForce,
    "dwa": DynamicWindow,
}


def make_peer(name: str) -> NavPolicy:
    """A peer policy by name (see PEERS)."""
    if name not in PEERS:
        raise ConfigError(f"unknown navigation policy '{name}'; valid: {', '.join(PEERS)}")
    return PEERS[name]()
