"""All of ARI's controllers together, updated once per control period."""

from __future__ import annotations

import numpy as np

from ari_twin.base.errors import ConfigError
from ari_twin.controllers.actuators import AriActuators
from ari_twin.controllers.diff_drive import DiffDriveController, WheelOdometry
from ari_twin.controllers.head import HeadController
from ari_twin.controllers.joint_trajectory import JointTrajectory
from ari_twin.controllers.limits import JointLimits
from ari_twin.controllers.play_motion import Motion, MotionPlayer
from ari_twin.controllers.self_collision import SelfCollision
from ari_twin.controllers.trajectory import JointTrajectoryController
from ari_twin.models.ari_v1 import ARM_LEFT_JOINTS, ARM_RIGHT_JOINTS, HAND_JOINTS, HEAD_JOINTS
from ari_twin.sim.simulation import Simulation

ARM_GROUP = ARM_LEFT_JOINTS + ARM_RIGHT_JOINTS + HAND_JOINTS


class TrajectoryFollower:
    """Plays a sampled joint trajectory (already smooth and within the limits, e.g. a retargeted gesture).

    Each control period it gives the trajectory's position and velocity one period ahead as the joint
    references of the joints it names; they pass the limit guard like every other reference. When it
    is done, the trajectory controllers take over from its last sample and hold it.
    """

    def __init__(self, trajectory: JointTrajectory, joint_names: tuple[str, ...], dt_s: float) -> None:
        unknown = [n for n in trajectory.joint_names if n not in joint_names]
        if unknown:
            raise ConfigError(f"no controller drives joint(s) {unknown}; valid: {joint_names}")
        self.trajectory = trajectory
        self.columns = np.array([joint_names.index(n) for n in trajectory.joint_names])
        self.dt_s = dt_s
        self.elapsed_s = 0.0

    @property
    def done(self) -> bool:
        """True once the whole trajectory has been played."""
        return self.elapsed_s >= self.trajectory.duration_s - 1e-9

    def reference(self) -> np.ndarray:
        """The trajectory's position (J,) [rad] at the elapsed time."""
        return self.trajectory.sample(self.trajectory.t[0] + self.elapsed_s)[0]

    def next_reference(self) -> tuple[np.ndarray, np.ndarray]:
        """Position and velocity (J,) one control period ahead; advances the clock."""
        self.elapsed_s += self.dt_s
        return self.trajectory.sample(self.trajectory.t[0] + self.elapsed_s)


class AriController:
    """Base (diff drive + odometry), arms and hands, head, and an optional play_motion motion.

    `step()` runs one control period: controllers compute references, the actuators write them
    through the limit guard, the simulation advances `substeps` physics steps, odometry integrates.
    """

    def __init__(self, sim: Simulation) -> None:
        self.sim = sim
        model, dt = sim.model, sim.control_dt_s
        self.actuators = AriActuators(model, sim.index, dt)
        prefix = sim.index.prefix
        self.self_collision = SelfCollision(model, sim.data, sim.index, ARM_GROUP)
        arm_limits = JointLimits.for_joints(ARM_GROUP, model, prefix)
        self.arms = JointTrajectoryController(arm_limits, dt, self.self_collision.clear)
        self.head = HeadController(JointTrajectoryController(JointLimits.for_joints(HEAD_JOINTS, model, prefix), dt))
        self.base = DiffDriveController(dt)
        self.odometry = WheelOdometry()
        names = sim.index.arm_head.names
        self._arm_columns = np.array([names.index(n) for n in ARM_GROUP])
        self._head_columns = np.array([names.index(n) for n in HEAD_JOINTS])
        self.player: MotionPlayer | TrajectoryFollower | None = None
        self.reference = np.zeros(len(names))  # last safe joint reference written [rad]
        self.reset()

    def reset(self) -> None:
        """Hold the current pose, base still, odometry at the robot's planar pose."""
        data = self.sim.data
        q = self.sim.index.arm_head.positions(data)
        self.actuators.reset(data)
        self.arms.reset(q[self._arm_columns])
        self.head.trajectory.reset(q[self._head_columns])
        self.base.reset()
        self.odometry.reset(self.sim.index.wheels.positions(data), np.array(self.sim.index.base_pose(data)))
        self.player = None
        self.reference = q

    def play(self, motion: Motion) -> MotionPlayer:
        """Start playing a motion on the arms, hands and head."""
        self.player = MotionPlayer(motion, [self.arms, self.head.trajectory])
        return self.player

    def follow(self, trajectory: JointTrajectory) -> TrajectoryFollower:
        """Start following a sampled joint trajectory (e.g. a retargeted gesture) on the arms and head."""
        self.player = TrajectoryFollower(trajectory, self.sim.index.arm_head.names, self.sim.control_dt_s)
        return self.player

    def step(self) -> None:
        """One control period."""
        if isinstance(self.player, MotionPlayer):
            self.player.before_control_step()
        arms = self.arms.update()
        head = self.head.trajectory.update()
        q_ref = np.empty(len(self.reference))
        qd_ref = np.empty(len(self.reference))
        q_ref[self._arm_columns], qd_ref[self._arm_columns] = arms.position, arms.velocity
        q_ref[self._head_columns], qd_ref[self._head_columns] = head.position, head.velocity
        if isinstance(self.player, TrajectoryFollower):
            follower = self.player
            q_ref[follower.columns], qd_ref[follower.columns] = follower.next_reference()
            if follower.done:  # the trajectory controllers hold the last sample from here on
                self.arms.reset(q_ref[self._arm_columns])
                self.head.trajectory.reset(q_ref[self._head_columns])
        data = self.sim.data
        self.reference = self.actuators.command_joints(data, q_ref, qd_ref)
        self.actuators.command_wheels(data, self.base.update())
        self.sim.step_control_period()
        self.odometry.update(self.sim.index.wheels.positions(data))
