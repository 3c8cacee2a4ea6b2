"""One navigation episode: a robot among a scenario's people, stepped every dt until it ends.

The clock follows CrowdNav: a step of 0.25 s, in which the robot moves under its command and then the
people move at once for the same 0.25 s, having seen the robot where it was (when it is visible).
The episode ends at the first of
- collision with a person: the robot's footprint comes within r_person of a person's centre at any of
  the step's sub-instants (people move in straight lines within a step; the robot's poses are its own
  sub-steps), or with a wall: the footprint overlaps a wall;
- success: the robot's reference point within 0.3 m of the goal (CrowdNav: the robot's radius);
- timeout: the scenario's time limit.
Every step is recorded (`trace`) for the metrics; the state a policy sees is a `NavState`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from ari_twin.learning.navigation.robots import Robot, bodies_touch
from ari_twin.learning.navigation.scenarios import Scenario
from ari_twin.sim.people.crowd import Rectangle
from ari_twin.sim.people.pedestrians import SeenRobot
from ari_twin.sim.people.vector_math import row_norms

STEP_S = 0.25  # CrowdNav's time step
GOAL_RADIUS_M = 0.3  # CrowdNav: success within the robot's radius (0.3 m) of the goal
Outcome = Literal["success", "collision_human", "collision_wall", "timeout"]


@dataclass(frozen=True)
class NavState:
    """What a navigation policy sees at one step (world frame, SI units)."""

    robot_pose: np.ndarray  # (3,) x [m], y [m], yaw [rad]
    robot_velocity: np.ndarray  # (2,) [m/s]
    robot_radius_m: float
    robot_max_speed_m_s: float
    goal: np.ndarray  # (2,) [m]
    people_position: np.ndarray  # (N, 2) [m]
    people_velocity: np.ndarray  # (N, 2) [m/s]
    people_radius_m: float
    walls: tuple[Rectangle, ...]
    step_s: float


@dataclass
class Trace:
    """Per step of an episode (the first row at t = 0): robot poses (T, 3), velocities (T, 2) [m/s], the
    distance from the robot's footprint to the nearest person's surface (T,) [m] (the least over the step's
    sub-instants), the time to collision (T,) [s] and the people's positions (T, N, 2) [m]."""

    poses: list[np.ndarray] = field(default_factory=list)
    velocities: list[np.ndarray] = field(default_factory=list)
    clearances: list[float] = field(default_factory=list)
    times_to_collision: list[float] = field(default_factory=list)
    people: list[np.ndarray] = field(default_factory=list)


class NavEpisode:
    """A scenario run with a robot; `visible`: whether the people see (and avoid) the robot."""

    def __init__(self, scenario: Scenario, robot: Robot, *, visible: bool, step_s: float = STEP_S) -> None:
        self.scenario = scenario
        self.robot = robot
        self.visible = visible
        self.step_s = step_s
        self.time_s = 0.0
        self.outcome: Outcome | None = None
        robot.begin(scenario)
        self.trace = Trace()
        self._record(self._clearance(robot.pose, scenario.people.position))

    @property
    def done(self) -> bool:
        """Whether the episode has ended."""
        return self.outcome is not None

    def state(self) -> NavState:
        """What a policy sees now."""
        people = self.scenario.people
        return NavState(
            robot_pose=self.robot.pose.copy(),
            robot_velocity=self.robot.velocity.copy(),
            robot_radius_m=self.robot.radius_m,
            robot_max_speed_m_s=self.robot.max_speed_m_s,
            goal=self.scenario.robot_goal.copy(),
            people_position=people.position.copy(),
            people_velocity=people.velocity.copy(),
            people_radius_m=people.radius_m,
            walls=self.scenario.walls,
            step_s=self.step_s,
        )

    def step(self, command: np.ndarray) -> Outcome | None:
        """Move the robot under a command (2,) and the people for one step; returns the outcome once it ends."""
        if self.done:
            raise RuntimeError("navigation episode: step() after the episode ended; start a new one")
        people = self.scenario.people
        seen = self._seen_robot() if self.visible else None
        robot_poses = self.robot.apply(np.asarray(command, float), self.step_s)  # (K + 1, 3)
        before = people.position.copy()
        people.step(self.step_s, seen)
        self.time_s += self.step_s
        fractions = np.linspace(0.0, 1.0, len(robot_poses))[:, None, None]
        people_at = before[None] + fractions * (people.position - before)[None]  # (K + 1, N, 2)
        clearances = [self._clearance(pose, positions) for pose, positions in zip(robot_poses, people_at)]
        self._record(min(clearances[1:], default=np.inf))
        if min(clearances[1:], default=np.inf) < 0.0:
            self.outcome = "collision_human"
        elif any(bodies_touch(self.robot.body(pose), wall) for pose in robot_poses[1:] for wall in self.scenario.walls):
            self.outcome = "collision_wall"
        elif np.hypot(*(self.robot.pose[:2] - self.scenario.robot_goal)) < GOAL_RADIUS_M:
            self.outcome = "success"
        elif self.time_s >= self.scenario.time_limit_s - 1e-9:
            self.outcome = "timeout"
        return self.outcome

    def _seen_robot(self) -> SeenRobot:
        pose = self.robot.pose
        return SeenRobot(self.robot.body(pose), self.robot.disc_centre(pose), self.robot.radius_m, self.robot.velocity)

    def _clearance(self, pose: np.ndarray, people_xy: np.ndarray) -> float:
        """Distance [m] from the robot's footprint at `pose` to the nearest person's surface (inf if nobody)."""
        if len(people_xy) == 0:
            return float("inf")
        gaps = row_norms(people_xy - self.robot.body(pose).closest_points(people_xy))
        return float(gaps.min() - self.scenario.people.radius_m)

    def _record(self, clearance: float) -> None:
        trace, people = self.trace, self.scenario.people
        trace.poses.append(self.robot.pose.copy())
        trace.velocities.append(self.robot.velocity.copy())
        trace.clearances.append(clearance)
        centre = self.robot.disc_centre(self.robot.pose)
        ttc = time_to_collision(
            centre, self.robot.velocity, people.position, people.velocity, self.robot.radius_m + people.radius_m
        )
        trace.times_to_collision.append(ttc)
        trace.people.append(people.position.copy())


def time_to_collision(
    centre: np.ndarray, velocity: np.ndarray, people_xy: np.ndarray, people_velocity: np.ndarray, reach_m: float
) -> float:
    """Seconds until a disc at centre (2,) moving at velocity (2,) first comes within reach_m of any person
    (N, 2) moving at theirs, all velocities held; 0 if already within, inf if never."""
    if len(people_xy) == 0:
        return float("inf")
    p = people_xy - centre  # (N, 2) relative positions
    v = people_velocity - velocity
    a, b, c = (v * v).sum(-1), 2 * (p * v).sum(-1), (p * p).sum(-1) - reach_m**2
    if (c <= 0).any():
        return 0.0
    disc = b * b - 4 * a * c
    hit = (a > 1e-12) & (disc >= 0) & (b < 0)
    if not hit.any():
        return float("inf")
    return float(((-b[hit] - np.sqrt(disc[hit])) / (2 * a[hit])).min())
