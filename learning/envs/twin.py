"""The two fidelities of the social environments: ARI and its people, stepped one environment step at a time.

- `KinematicTwin` ("fast", for training): the crowd alone, no MuJoCo stepping and no rendering; the
  head follows rate commands within its velocity and soft position limits; the base follows twist
  commands through the diff-drive controller's clamps and acceleration limits (5 sub-steps per
  environment step) and the unicycle kinematics, kept inside the room.
- `PhysicsTwin` ("physics"): the composed MuJoCo world; the head through its trajectory controller and
  position servos, the base through the diff-drive controller on the wheel actuators.

Both build the same people from the same `WorldConfig` (looks from its seed, placement from the reset
seed) and move them with the same crowd model at `people_dt_s`, so a policy sees the same world in both.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Literal

import numpy as np

from ari_twin.base.errors import ConfigError
from ari_twin.base.geometry import advance_pose, wrap_angle
from ari_twin.controllers.ari import AriController
from ari_twin.controllers.diff_drive import DiffDriveController, Twist, wheels_to_twist
from ari_twin.controllers.limits import JointLimits
from ari_twin.learning.envs.head_view import HeadCameraKinematics
from ari_twin.models.ari_v1 import HEAD_JOINTS, HOME_POSITIONS_RAD, TRAJECTORY_VELOCITY_FRACTION
from ari_twin.sim.people.avatar import landmark_positions
from ari_twin.sim.people.crowd import Crowd
from ari_twin.sim.simulation import control_substeps
from ari_twin.sim.world import ROBOT_PREFIX, World, WorldConfig, footprint_at, make_crowd, sample_people_looks

Fidelity = Literal["fast", "physics"]
FIDELITIES = ("fast", "physics")
BASE_SUBSTEPS = 5  # kinematic base integration steps per environment step
ROOM_MARGIN_M = 0.35  # the kinematic base's reference point keeps this far from the walls


class Twin(ABC):
    """ARI and the people of a world at one fidelity. Subclasses implement reset, step and the robot's state."""

    def __init__(self, world: WorldConfig, step_s: float) -> None:
        self.config = world.resolved()
        self.step_s = step_s
        self._people_steps = control_substeps(self.config.people_dt_s, step_s)
        looks = sample_people_looks(self.config)
        self.heights_m = np.array([look.height_m for look in looks])
        self.builds = np.array([look.build for look in looks])
        self.crowd: Crowd

    @abstractmethod
    def reset(self, seed: int) -> None:
        """ARI at its start pose, head at home, base still; the people placed anew from `seed`."""

    @abstractmethod
    def step(self, head_rate_rad_s: np.ndarray, twist: Twist) -> None:
        """Advance one environment step (step_s) commanding head rates (pan, tilt) [rad/s] and a base twist."""

    @abstractmethod
    def robot_pose(self) -> np.ndarray:
        """ARI's planar pose (x [m], y [m], yaw [rad])."""

    @abstractmethod
    def base_twist(self) -> Twist:
        """ARI's forward speed [m/s] and yaw rate [rad/s] now."""

    @abstractmethod
    def head_angles(self) -> np.ndarray:
        """Pan and tilt (2,) [rad]."""

    @abstractmethod
    def head_camera(self) -> tuple[np.ndarray, np.ndarray]:
        """The head camera's optical frame in the world: position (3,) [m], rotation (3, 3)."""

    def landmarks(self) -> np.ndarray:
        """Every person's COCO-18 landmarks (N, 18, 3) [m], world frame."""
        return landmark_positions(self.heights_m, self.builds, self.crowd.pose())

    def head_yaw_world(self) -> np.ndarray:
        """Where each person's face points (N,) [rad]."""
        return self.crowd.heading + self.crowd.head_yaw


class KinematicTwin(Twin):
    """The fast fidelity: kinematic head and base, the crowd stepped on its own."""

    def __init__(self, world: WorldConfig, step_s: float) -> None:
        super().__init__(world, step_s)
        self._head_limits = JointLimits.for_joints(HEAD_JOINTS)
        self._camera = HeadCameraKinematics()
        self._base = DiffDriveController(step_s / BASE_SUBSTEPS)
        self.reset(self.config.seed)

    def reset(self, seed: int) -> None:
        self._pose = np.array(self.config.robot_pose, float)
        self._head = np.array([HOME_POSITIONS_RAD[n] for n in HEAD_JOINTS])
        self._twist = Twist(0.0, 0.0)
        self._base.reset()
        self.crowd = make_crowd(self.config, self.heights_m, tuple(self._pose), seed)

    def step(self, head_rate_rad_s: np.ndarray, twist: Twist) -> None:
        limits = self._head_limits
        rate = np.clip(head_rate_rad_s, -limits.velocity, limits.velocity) * TRAJECTORY_VELOCITY_FRACTION
        self._head = np.clip(self._head + rate * self.step_s, *limits.soft_bounds())
        self._base.command(twist.linear_m_s, twist.angular_rad_s)
        if twist != (0.0, 0.0) or self._twist != (0.0, 0.0):
            self._drive()
        for _ in range(self._people_steps):
            self.crowd.step(self.config.people_dt_s, footprint_at(tuple(self._pose)), self._pose[:2])

    def _drive(self) -> None:
        """Integrate the base over one environment step."""
        dt = self.step_s / BASE_SUBSTEPS
        room = np.asarray(self.config.room_size_m)
        for _ in range(BASE_SUBSTEPS):
            self._twist = wheels_to_twist(self._base.update())
            self._pose = advance_pose(self._pose, self._twist.linear_m_s * dt, self._twist.angular_rad_s * dt)
            self._pose[:2] = np.clip(self._pose[:2], ROOM_MARGIN_M, room - ROOM_MARGIN_M)
        self._pose[2] = wrap_angle(self._pose[2])

    def robot_pose(self) -> np.ndarray:
        return self._pose.copy()

    def base_twist(self) -> Twist:
        return self._twist

    def head_angles(self) -> np.ndarray:
        return self._head.copy()

    def head_camera(self) -> tuple[np.ndarray, np.ndarray]:
        return self._camera.optical_in_world(self._pose, *self._head)


class PhysicsTwin(Twin):
    """The physics fidelity: the MuJoCo world with ARI's controllers on its actuators."""

    def __init__(self, world: WorldConfig, step_s: float) -> None:
        super().__init__(world, step_s)
        self.world = World(self.config)
        self.controller = AriController(self.world.sim)
        self._periods = control_substeps(self.config.control_dt_s, step_s)
        self._site = self.world.model.site(f"{ROBOT_PREFIX}head_front_camera").id
        self._free_dof = self.world.sim.index.root_dof_adr
        self.reset(self.config.seed)

    @property
    def crowd(self) -> Crowd:  # type: ignore[override]
        """The world's crowd."""
        return self.world.crowd

    def reset(self, seed: int) -> None:
        self.world.reset(seed)
        self.controller.reset()

    def step(self, head_rate_rad_s: np.ndarray, twist: Twist) -> None:
        for _ in range(self._periods):
            self.controller.head.move(*np.asarray(head_rate_rad_s, float))
            self.controller.base.command(twist.linear_m_s, twist.angular_rad_s)
            self.controller.step()

    def robot_pose(self) -> np.ndarray:
        return np.array(self.world.sim.index.base_pose(self.world.data))

    def base_twist(self) -> Twist:
        velocity = self.world.data.qvel[self._free_dof : self._free_dof + 6]
        yaw = self.robot_pose()[2]
        return Twist(float(np.cos(yaw) * velocity[0] + np.sin(yaw) * velocity[1]), float(velocity[5]))

    def head_angles(self) -> np.ndarray:
        q = self.world.sim.index.arm_head.positions(self.world.data)
        names = self.world.sim.index.arm_head.names
        return np.array([q[names.index(n)] for n in HEAD_JOINTS])

    def head_camera(self) -> tuple[np.ndarray, np.ndarray]:
        data = self.world.data
        return data.site_xpos[self._site].copy(), data.site_xmat[self._site].reshape(3, 3).copy()


def make_twin(fidelity: str, world: WorldConfig, step_s: float) -> Twin:
    """The twin of a fidelity ("fast" or "physics")."""
    if fidelity == "fast":
        return KinematicTwin(world, step_s)
    if fidelity == "physics":
        return PhysicsTwin(world, step_s)
    raise ConfigError(f"unknown fidelity '{fidelity}'; valid: {', '.join(FIDELITIES)}")
