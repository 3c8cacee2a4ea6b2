"""The robots of the navigation benchmarks, stepped by commands (2,), with the geometry that scoring needs.

- `HolonomicRobot`: CrowdNav's robot (Chen et al. 2019): a disc of radius 0.3 m that takes any velocity
  up to v_pref = 1 m/s at once; command (vx, vy) [m/s] in the world frame.
- `AriBase`: ARI's differential base at the fast fidelity: command (v [m/s], w [rad/s]) through the
  diff-drive controller's clamps (v in [-0.2, 1.0] m/s, |w| <= 120 deg/s) and acceleration limits
  (1 m/s^2, 120 deg/s^2), unicycle kinematics integrated over sub-steps. Its body is ARI's footprint
  rectangle (0.76 x 0.54 m, centred 0.22 m behind base_footprint); for ORCA and time-to-collision it is the
  footprint's circumscribed disc (radius 0.467 m).
Holonomic planners (ORCA, social force, go-to-goal) drive ARI through `AriBase.command_from_velocity`:
turn toward the wanted velocity u at w = clip(dtheta / 0.5 s, +-w_max) and drive the part of u along the
heading, v = clip(|u| cos dtheta, 0, v_max); at |dtheta| >= 90 deg ARI turns on the spot (it never backs
up to follow a velocity). The pose of either robot is its reference point and heading (x, y, yaw);
ARI's reference point is base_footprint, the holonomic robot's its centre (its yaw follows its motion).
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from ari_twin.base.geometry import advance_pose, local_to_world, wrap_angle
from ari_twin.controllers.diff_drive import DiffDriveController, Twist, wheels_to_twist
from ari_twin.learning.navigation.scenarios import Scenario
from ari_twin.models.ari_v1 import (
    BASE_ANGULAR_ACCELERATION_MAX_RAD_S2,
    BASE_ANGULAR_VELOCITY_MAX_RAD_S,
    BASE_LINEAR_ACCELERATION_MAX_M_S2,
    BASE_LINEAR_VELOCITY_MAX_M_S,
    BASE_LINEAR_VELOCITY_MIN_M_S,
    FOOTPRINT_CENTRE_M,
    FOOTPRINT_HALF_M,
)
from ari_twin.sim.people.crowd import Rectangle
from ari_twin.sim.people.pedestrians import Disc

SUBSTEPS = 10  # integration and collision-check sub-steps per environment step
HOLONOMIC_RADIUS_M = 0.3  # CrowdNav's robot
HOLONOMIC_SPEED_M_S = 1.0
TURN_TIME_CONSTANT_S = 0.5  # command_from_velocity: how fast ARI turns toward a wanted velocity


class Robot(ABC):
    """A robot on the floor: its state, how commands move it, and its shape."""

    radius_m: float  # of the disc that ORCA and time-to-collision see
    max_speed_m_s: float

    def __init__(self) -> None:
        self.pose = np.zeros(3)
        self.velocity = np.zeros(2)  # world frame [m/s]

    def reset(self, pose: np.ndarray) -> None:
        """Stand still at pose (x [m], y [m], yaw [rad])."""
        self.pose = np.asarray(pose, float).copy()
        self.velocity = np.zeros(2)

    def begin(self, scenario: Scenario) -> None:
        """Stand still at the scenario's start, ready for its episode."""
        self.reset(scenario.robot_start)

    @abstractmethod
    def apply(self, command: np.ndarray, dt_s: float) -> np.ndarray:
        """Move for dt_s under a command (2,); returns the poses (K + 1, 3) from now to then, K sub-steps."""

    @abstractmethod
    def body(self, pose: np.ndarray) -> Rectangle | Disc:
        """The robot's footprint at a pose."""

    @abstractmethod
    def disc_centre(self, pose: np.ndarray) -> np.ndarray:
        """Centre (2,) [m] of the robot's disc at a pose."""

    @abstractmethod
    def command_from_velocity(self, velocity: np.ndarray) -> np.ndarray:
        """The command that best follows a wanted world velocity (2,) [m/s]."""

    @abstractmethod
    def candidate_commands(self, dt_s: float, resolution: int) -> np.ndarray:
        """Commands (K, 2) reachable within dt_s from the present motion (a dynamic window)."""

    @abstractmethod
    def predict(self, commands: np.ndarray, horizon_s: float, dt_s: float) -> np.ndarray:
        """Disc centres (K, T, 2) [m] if each of commands (K, 2) were held from now on, every dt_s up to horizon_s."""

    @abstractmethod
    def action_to_command(self, action: np.ndarray) -> np.ndarray:
        """A normalised action in [-1, 1]^2 onto the robot's command range."""


class HolonomicRobot(Robot):
    """CrowdNav's holonomic disc robot; command (vx, vy) [m/s], its speed capped at max_speed_m_s."""

    def __init__(self, radius_m: float = HOLONOMIC_RADIUS_M, max_speed_m_s: float = HOLONOMIC_SPEED_M_S) -> None:
        super().__init__()
        self.radius_m = radius_m
        self.max_speed_m_s = max_speed_m_s

    def _limit(self, command: np.ndarray) -> np.ndarray:
        command = np.where(np.isfinite(command), command, 0.0)
        speed = float(np.hypot(*command))
        return command * min(1.0, self.max_speed_m_s / max(speed, 1e-12))

    def apply(self, command: np.ndarray, dt_s: float) -> np.ndarray:
        self.velocity = self._limit(np.asarray(command, float))
        fractions = np.linspace(0.0, 1.0, SUBSTEPS + 1)[:, None]
        poses = np.repeat(self.pose[None], SUBSTEPS + 1, axis=0)
        poses[:, :2] += fractions * self.velocity * dt_s
        if np.hypot(*self.velocity) > 1e-6:
            poses[1:, 2] = np.arctan2(self.velocity[1], self.velocity[0])
        self.pose = poses[-1].copy()
        return poses

    def body(self, pose: np.ndarray) -> Disc:
        return Disc((float(pose[0]), float(pose[1])), self.radius_m)

    def disc_centre(self, pose: np.ndarray) -> np.ndarray:
        return np.asarray(pose[:2], float)

    def command_from_velocity(self, velocity: np.ndarray) -> np.ndarray:
        return self._limit(np.asarray(velocity, float))

    def candidate_commands(self, dt_s: float, resolution: int) -> np.ndarray:
        speeds = np.linspace(0.0, self.max_speed_m_s, resolution)
        angles = np.linspace(-np.pi, np.pi, 2 * resolution, endpoint=False)
        grid = speeds[:, None, None] * np.stack([np.cos(angles), np.sin(angles)], -1)[None]
        return np.vstack([np.zeros((1, 2)), grid[1:].reshape(-1, 2)])

    def predict(self, commands: np.ndarray, horizon_s: float, dt_s: float) -> np.ndarray:
        times = np.arange(1, round(horizon_s / dt_s) + 1) * dt_s
        velocities = np.array([self._limit(c) for c in np.asarray(commands, float)]).reshape(-1, 1, 2)
        return self.pose[:2] + times[None, :, None] * velocities

    def action_to_command(self, action: np.ndarray) -> np.ndarray:
        return self._limit(np.clip(np.asarray(action, float), -1.0, 1.0) * self.max_speed_m_s)


class AriBase(Robot):
    """ARI's diff-drive base, kinematic; command (v [m/s], w [rad/s])."""

    radius_m = float(np.hypot(*FOOTPRINT_HALF_M))
    max_speed_m_s = BASE_LINEAR_VELOCITY_MAX_M_S

    def __init__(self) -> None:
        super().__init__()
        self.twist = np.zeros(2)  # (v [m/s], w [rad/s]) now
        self._controller: DiffDriveController | None = None

    def reset(self, pose: np.ndarray) -> None:
        super().reset(pose)
        self.twist = np.zeros(2)
        self._controller = None

    def apply(self, command: np.ndarray, dt_s: float) -> np.ndarray:
        if self._controller is None or self._controller.dt_s != dt_s / SUBSTEPS:
            self._controller = DiffDriveController(dt_s / SUBSTEPS)
            self._controller.current = Twist(float(self.twist[0]), float(self.twist[1]))
        self._controller.command(float(command[0]), float(command[1]))
        poses = [self.pose.copy()]
        h = dt_s / SUBSTEPS
        for _ in range(SUBSTEPS):
            v, w = wheels_to_twist(self._controller.update())
            poses.append(advance_pose(poses[-1], v * h, w * h))
        self.twist = np.array([v, w])
        self.pose = poses[-1].copy()
        self.pose[2] = wrap_angle(self.pose[2])
        self.velocity = v * np.array([np.cos(self.pose[2]), np.sin(self.pose[2])])
        return np.array(poses)

    def body(self, pose: np.ndarray) -> Rectangle:
        centre = local_to_world(pose, np.asarray(FOOTPRINT_CENTRE_M))
        return Rectangle((float(centre[0]), float(centre[1])), FOOTPRINT_HALF_M, float(pose[2]))

    def disc_centre(self, pose: np.ndarray) -> np.ndarray:
        return local_to_world(pose, np.asarray(FOOTPRINT_CENTRE_M))

    def command_from_velocity(self, velocity: np.ndarray) -> np.ndarray:
        speed = float(np.hypot(*velocity))
        if speed < 1e-6:
            return np.zeros(2)
        error = float(wrap_angle(np.arctan2(velocity[1], velocity[0]) - self.pose[2]))
        w = np.clip(error / TURN_TIME_CONSTANT_S, -BASE_ANGULAR_VELOCITY_MAX_RAD_S, BASE_ANGULAR_VELOCITY_MAX_RAD_S)
        v = np.clip(speed * np.cos(error), 0.0, BASE_LINEAR_VELOCITY_MAX_M_S)
        return np.array([v, w])

    def candidate_commands(self, dt_s: float, resolution: int) -> np.ndarray:
        v0, w0 = self.twist
        dv, dw = BASE_LINEAR_ACCELERATION_MAX_M_S2 * dt_s, BASE_ANGULAR_ACCELERATION_MAX_RAD_S2 * dt_s
        v = np.linspace(
            max(v0 - dv, BASE_LINEAR_VELOCITY_MIN_M_S), min(v0 + dv, BASE_LINEAR_VELOCITY_MAX_M_S), resolution
        )
        w_max = BASE_ANGULAR_VELOCITY_MAX_RAD_S
        w = np.linspace(max(w0 - dw, -w_max), min(w0 + dw, w_max), resolution)
        return np.stack(np.meshgrid(v, w, indexing="ij"), -1).reshape(-1, 2)

    def predict(self, commands: np.ndarray, horizon_s: float, dt_s: float) -> np.ndarray:
        commands = np.asarray(commands, float).reshape(-1, 2)
        x, y, yaw = (np.full(len(commands), value) for value in self.pose)
        offset = np.asarray(FOOTPRINT_CENTRE_M)
        centres = []
        for _ in range(round(horizon_s / dt_s)):  # advance_pose's midpoint rule, for all commands at once
            heading = yaw + commands[:, 1] * dt_s / 2
            x, y = x + commands[:, 0] * dt_s * np.cos(heading), y + commands[:, 0] * dt_s * np.sin(heading)
            yaw = yaw + commands[:, 1] * dt_s
            c, s = np.cos(yaw), np.sin(yaw)
            centres.append(np.stack([x + c * offset[0] - s * offset[1], y + s * offset[0] + c * offset[1]], -1))
        return np.stack(centres, axis=1)

    def action_to_command(self, action: np.ndarray) -> np.ndarray:
        """D6.5's order, as `AriSocialNav-v0`: a_0 turns (120 deg/s), a_1 drives (1.0 m/s ahead, 0.2 m/s back)."""
        a = np.clip(np.where(np.isfinite(action), action, 0.0), -1.0, 1.0)
        v = a[1] * (BASE_LINEAR_VELOCITY_MAX_M_S if a[1] >= 0 else -BASE_LINEAR_VELOCITY_MIN_M_S)
        return np.array([v, a[0] * BASE_ANGULAR_VELOCITY_MAX_RAD_S])


def bodies_touch(robot_body: Rectangle | Disc, wall: Rectangle) -> bool:
    """Whether a robot footprint overlaps a wall rectangle (separating-axis test for two rectangles)."""
    if isinstance(robot_body, Disc):
        centre = np.asarray(robot_body.centre)[None]
        return bool(np.hypot(*(wall.closest_points(centre)[0] - centre[0])) < robot_body.radius)
    a, b = robot_body.corners(), wall.corners()
    for yaw in (robot_body.yaw, wall.yaw):
        for axis in (np.array([np.cos(yaw), np.sin(yaw)]), np.array([-np.sin(yaw), np.cos(yaw)])):
            pa, pb = a @ axis, b @ axis
            if pa.max() < pb.min() or pb.max() < pa.min():
                return False
    return True
