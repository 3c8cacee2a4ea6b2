"""Pedestrians of the navigation benchmarks: disc-shaped people walking from a start to a goal.

CrowdNav's humans (Chen et al. 2019, "Crowd-robot interaction"): discs of radius 0.3 m with a preferred
speed of 1 m/s, each heading for its own goal; on arrival a person stays there, or, where the scenario
gives a goal region, walks on to a new goal drawn in it (D6.5's room). Two motion models:
- "orca": ORCA (van den Berg et al. 2011) through pyrvo's RVO2, with CrowdNav's parameters: neighbours
  within 10 m, at most 10 of them, time horizons 5 s for agents and obstacles, agent radius = body radius
  + 0.01 m; the preferred velocity points at the goal at the preferred speed, slowing inside 1 m of it
  (CrowdNav's `pref_vel`: the vector to the goal, normalised when longer than v_pref). A visible robot is
  one more agent, put where the robot is with its velocity before every step; the people expect it to
  take half of each avoidance, as ORCA assumes of everyone.
- "social-force": the Helbing-Molnar model of `social_force`, the robot (when visible) and the walls as
  obstacles, overlapping people pushed apart after each step.
An invisible robot is not seen at all: neither model reacts to it (CrowdNav's "invisible" setting).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Literal, Protocol

import numpy as np
import pyrvo

from ari_twin.base.errors import ConfigError
from ari_twin.sim.people.avatar import CrowdPose
from ari_twin.sim.people.crowd import Rectangle, RectangleSet
from ari_twin.sim.people.social_force import (
    SocialForceParameters,
    goal_forces,
    limit_speed,
    obstacle_forces,
    people_forces,
)
from ari_twin.sim.people.vector_math import row_norms

Motion = Literal["orca", "social-force"]
MOTIONS = ("orca", "social-force")
HUMAN_RADIUS_M = 0.3  # CrowdNav's human radius
HUMAN_SPEED_M_S = 1.0  # CrowdNav's preferred speed
ARRIVAL_M = 0.3  # within this of its goal a person has arrived
ORCA_NEIGHBOUR_DISTANCE_M = 10.0  # CrowdNav's ORCA parameters
ORCA_MAX_NEIGHBOURS = 10
ORCA_TIME_HORIZON_S = 5.0
ORCA_OBSTACLE_TIME_HORIZON_S = 5.0
ORCA_MARGIN_M = 0.01  # CrowdNav adds this to every ORCA agent's radius


class Body(Protocol):
    """A shape on the floor that people and the robot keep clear of."""

    def closest_points(self, points: np.ndarray) -> np.ndarray:
        """The shape's closest point (N, 2) to each of points (N, 2) [m]."""


@dataclass(frozen=True)
class Disc:
    """A disc on the floor: centre (x, y) [m], radius [m]."""

    centre: tuple[float, float]
    radius: float

    def closest_points(self, points: np.ndarray) -> np.ndarray:
        away = np.asarray(points, float) - self.centre
        distance = row_norms(away)
        scale = np.minimum(1.0, self.radius / np.maximum(distance, 1e-12))
        return self.centre + away * scale[:, None]


@dataclass(frozen=True)
class SeenRobot:
    """The robot as the people see it: its body, an ORCA disc (centre [m], radius [m]) and velocity (2,) [m/s]."""

    body: Body
    centre: np.ndarray
    radius_m: float
    velocity: np.ndarray


class Pedestrians:
    """N disc people with starts and goals (N, 2) [m], moved by ORCA or the social force model.

    `walls` are rectangles nobody walks through; `goal_region` (lower corner, upper corner) [m], when
    given, is where an arrived person's next goal is drawn, with `rng`.
    """

    def __init__(
        self,
        starts: np.ndarray,
        goals: np.ndarray,
        *,
        motion: Motion = "orca",
        walls: tuple[Rectangle, ...] = (),
        radius_m: float = HUMAN_RADIUS_M,
        speed_m_s: np.ndarray | float = HUMAN_SPEED_M_S,
        goal_region: tuple[tuple[float, float], tuple[float, float]] | None = None,
        heights_m: np.ndarray | None = None,
        rng: np.random.Generator | None = None,
    ) -> None:
        if motion not in MOTIONS:
            raise ConfigError(f"unknown pedestrian motion '{motion}'; valid: {', '.join(MOTIONS)}")
        self.position = np.array(starts, float).reshape(-1, 2)
        n = len(self.position)
        self.goal = np.array(goals, float).reshape(n, 2)
        self.velocity = np.zeros((n, 2))
        self.motion = motion
        self.walls = tuple(walls)
        self.radius_m = radius_m
        self.speed = np.broadcast_to(np.asarray(speed_m_s, float), (n,)).copy()
        if goal_region is not None and rng is None:
            raise ConfigError("pedestrians with a goal_region need the generator (rng) their new goals are drawn with")
        self.goal_region = goal_region
        self.rng = rng
        self.heights = np.full(n, 1.7) if heights_m is None else np.asarray(heights_m, float)
        to_goal = self.goal - self.position
        self.heading = np.arctan2(to_goal[:, 1], to_goal[:, 0])
        self.gait_phase = np.zeros(n)
        self.time_s = 0.0
        self._forces = dataclasses.replace(SocialForceParameters(), body_radius_m=radius_m)
        self._wall_set = RectangleSet(list(self.walls))

    def __len__(self) -> int:
        return len(self.position)

    def preferred_velocity(self) -> np.ndarray:
        """(N, 2) [m/s]: toward the goal at the preferred speed, the vector to the goal itself inside 1 s of it."""
        to_goal = self.goal - self.position
        distance = row_norms(to_goal)
        return to_goal * np.minimum(1.0, self.speed / np.maximum(distance, 1e-12))[:, None]

    def step(self, dt_s: float, robot: SeenRobot | None) -> None:
        """Advance dt_s [s]; `robot` is None when the people cannot see it."""
        self.time_s += dt_s
        self._new_goals()
        if self.motion == "orca":
            self.velocity = self._orca_velocities(dt_s, robot)
            self.position = self.position + self.velocity * dt_s
        else:
            self._social_force_step(dt_s, robot)
        speed = row_norms(self.velocity)
        moving = speed > 0.05
        self.heading[moving] = np.arctan2(self.velocity[moving, 1], self.velocity[moving, 0])
        self.gait_phase = (self.gait_phase + 2 * np.pi * speed / (0.82 * self.heights) * dt_s) % (2 * np.pi)

    def _new_goals(self) -> None:
        if self.goal_region is None or self.rng is None:  # both or neither (checked at construction)
            return
        arrived = np.flatnonzero(row_norms(self.goal - self.position) < ARRIVAL_M)
        low, high = self.goal_region
        for person in arrived:
            self.goal[person] = self.rng.uniform(low, high)

    def _orca_velocities(self, dt_s: float, robot: SeenRobot | None) -> np.ndarray:
        """One RVO2 step of every person (and the seen robot); returns the people's new velocities (N, 2)."""
        n = len(self)
        positions, velocities, preferred = self.position, self.velocity, self.preferred_velocity()
        radii, speeds = np.full(n, self.radius_m), self.speed
        if robot is not None:  # one more agent, expected to keep on at its velocity now
            positions, velocities = np.vstack([positions, robot.centre]), np.vstack([velocities, robot.velocity])
            preferred = np.vstack([preferred, robot.velocity])
            radii = np.append(radii, robot.radius_m)
            speeds = np.append(speeds, max(float(np.hypot(*robot.velocity)), 1e-3))
        return orca_velocities(positions, velocities, preferred, radii, speeds, self.walls, dt_s)[:n]

    def _social_force_step(self, dt_s: float, robot: SeenRobot | None) -> None:
        p = self._forces
        obstacles = list(self.walls) + ([robot.body] if robot is not None else [])
        force = goal_forces(self.position, self.velocity, self.goal, self.speed, p) + people_forces(
            self.position, self.velocity, p
        )
        if obstacles:
            closest = np.stack([o.closest_points(self.position) for o in obstacles], axis=1)  # (N, M, 2)
            force = force + obstacle_forces(self.position, closest, self.velocity, p)
        self.velocity = limit_speed(self.velocity + force * dt_s, self.speed, p)
        position = self.position + self.velocity * dt_s
        away = position[:, None] - position[None]
        distance = row_norms(away)
        np.fill_diagonal(distance, np.inf)
        overlap = np.maximum(2 * self.radius_m - distance, 0.0)  # each of a pair moves half the overlap apart
        position = position + np.sum((overlap / 2 / np.maximum(distance, 1e-9))[..., None] * away, axis=1)
        self.position = self._wall_set.push_out(position, self.radius_m)

    def pose(self) -> CrowdPose:
        """What drives avatars of these people: positions, headings, speeds, gait; nobody speaks."""
        n = len(self)
        return CrowdPose(
            x=self.position[:, 0],
            y=self.position[:, 1],
            heading=self.heading,
            speed=row_norms(self.velocity),
            gait_phase=self.gait_phase,
            speaking=np.zeros(n, dtype=bool),
            head_yaw=np.zeros(n),
            gesture_phase=np.zeros(n),
            time_s=self.time_s,
        )


def orca_velocities(
    positions: np.ndarray,
    velocities: np.ndarray,
    preferred: np.ndarray,
    radii_m: np.ndarray,
    max_speeds_m_s: np.ndarray,
    walls: tuple[Rectangle, ...],
    dt_s: float,
) -> np.ndarray:
    """One RVO2 step with CrowdNav's parameters: the new velocity (K, 2) [m/s] each of K disc agents takes,
    given their positions, velocities and preferred velocities (K, 2), radii and top speeds (K,)."""
    sim = pyrvo.RVOSimulator()
    sim.set_time_step(dt_s)
    sim.set_agent_defaults(
        ORCA_NEIGHBOUR_DISTANCE_M, ORCA_MAX_NEIGHBOURS, ORCA_TIME_HORIZON_S, ORCA_OBSTACLE_TIME_HORIZON_S, 0.3, 1.0
    )
    for wall in walls:
        sim.add_obstacle([_pair(corner) for corner in wall.corners()])
    if walls:
        sim.process_obstacles()
    for k in range(len(positions)):
        agent = sim.add_agent(_pair(positions[k]))
        sim.set_agent_radius(agent, float(radii_m[k]) + ORCA_MARGIN_M)
        sim.set_agent_max_speed(agent, float(max_speeds_m_s[k]))
        sim.set_agent_velocity(agent, _pair(velocities[k]))
        sim.set_agent_pref_velocity(agent, _pair(preferred[k]))
    sim.do_step()
    chosen = [sim.get_agent_velocity(k) for k in range(len(positions))]
    return np.array([(v.x, v.y) for v in chosen], float).reshape(-1, 2)


def _pair(vector: np.ndarray) -> tuple[float, float]:
    """A 2-vector as the tuple pyrvo takes."""
    return float(vector[0]), float(vector[1])
