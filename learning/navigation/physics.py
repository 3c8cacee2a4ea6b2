"""ARI's base at the physics fidelity of the navigation benchmark: the MuJoCo world, ARI on its wheels.

The scenario's floor becomes the world's room (walls along its edges), shifted so that the floor's lower
corner is the room's origin; inner walls (the doorway's two halves) become "partition" pieces. The people's
avatars follow the scenario's pedestrians (`World.people_source`); avatars have no contacts, so a
collision is scored from the geometry exactly as at the fast fidelity. ARI is driven by its diff-drive
controller on the wheel actuators (`PhysicsTwin`), in sub-steps of 0.05 s; its pose and twist are read
back from the simulation. Planning (dynamic window, prediction, the holonomic-to-unicycle rule) uses the
kinematic model of `AriBase`, as a planner on the real robot would.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ari_twin.base.errors import ConfigError
from ari_twin.controllers.diff_drive import Twist
from ari_twin.learning.envs.twin import PhysicsTwin
from ari_twin.learning.navigation.robots import AriBase
from ari_twin.learning.navigation.scenarios import Scenario
from ari_twin.sim.people.avatar import CrowdPose
from ari_twin.sim.world import FURNITURE, FurniturePiece, World, WorldConfig

SUBSTEP_S = 0.05  # five control periods of 0.01 s
WORLD_SEED = 0  # the avatars' looks


def physics_world(scenario: Scenario) -> tuple[WorldConfig, np.ndarray]:
    """The world config of a scenario and the offset (2,) [m] from scenario to world coordinates."""
    low, high = (np.asarray(corner, float) for corner in scenario.floor)
    size = high - low
    inner = [w for w in scenario.walls if np.all(np.abs(np.asarray(w.centre) - (low + high) / 2) < size / 2)]
    partition = FURNITURE["partition"][0]
    pieces = []
    for wall in inner:
        along_y = wall.half_size[1] > wall.half_size[0]
        if not np.allclose(sorted(wall.half_size), sorted(partition)):
            raise ConfigError(f"scenario '{scenario.name}': an inner wall of {wall.half_size} m is not a partition")
        yaw = 0.0 if along_y else np.pi / 2
        pieces.append(FurniturePiece("partition", tuple(np.asarray(wall.centre) - low), yaw))
    start = scenario.robot_start
    config = WorldConfig(
        scenario="reception",
        room_size_m=(float(size[0]), float(size[1])),
        num_people=len(scenario.people),
        groups=0,
        robot_pose=(float(start[0] - low[0]), float(start[1] - low[1]), float(start[2])),
        people_dt_s=SUBSTEP_S,  # the avatars are placed from the pedestrians once a sub-step
        seed=WORLD_SEED,
        furniture=tuple(pieces),
    )
    return config, -low


class PhysicsAriBase(AriBase):
    """ARI's base in the MuJoCo world of the current scenario (rebuilt when the scenario's world changes)."""

    def __init__(self) -> None:
        super().__init__()
        self.twin: PhysicsTwin | None = None
        self._world_config: WorldConfig | None = None
        self._offset = np.zeros(2)

    def begin(self, scenario: Scenario) -> None:
        config, offset = physics_world(scenario)
        if config != self._world_config:
            self.twin = PhysicsTwin(config, SUBSTEP_S)
            self._world_config = config
        self._offset = offset
        twin = self._require_twin()
        people = scenario.people
        twin.world.people_source = lambda: _shifted(people.pose(), offset)
        twin.reset(WORLD_SEED)
        self._read_state()
        if not np.allclose(self.pose[:2], scenario.robot_start[:2], atol=1e-6):
            raise RuntimeError(f"physics world placed ARI at {self.pose}, not at {scenario.robot_start}")

    def apply(self, command: np.ndarray, dt_s: float) -> np.ndarray:
        twin = self._require_twin()
        substeps = round(dt_s / SUBSTEP_S)
        if substeps < 1 or abs(substeps * SUBSTEP_S - dt_s) > 1e-9:
            raise ConfigError(f"the physics base steps in multiples of {SUBSTEP_S} s, got {dt_s} s")
        command = np.where(np.isfinite(command), command, 0.0)
        poses = [self.pose.copy()]
        for _ in range(substeps):
            twin.step(np.zeros(2), Twist(float(command[0]), float(command[1])))
            self._read_state()
            poses.append(self.pose.copy())
        return np.array(poses)

    def _read_state(self) -> None:
        twin = self._require_twin()
        pose = twin.robot_pose()
        pose[:2] -= self._offset
        self.pose = pose
        twist = twin.base_twist()
        self.twist = np.array([twist.linear_m_s, twist.angular_rad_s])
        self.velocity = twist.linear_m_s * np.array([np.cos(pose[2]), np.sin(pose[2])])

    @property
    def world(self) -> World:
        """The MuJoCo world ARI drives in (after begin)."""
        return self._require_twin().world

    def _require_twin(self) -> PhysicsTwin:
        if self.twin is None:
            raise RuntimeError("physics base: begin(scenario) before stepping")
        return self.twin


def _shifted(pose: CrowdPose, offset: np.ndarray) -> CrowdPose:
    return dataclasses.replace(pose, x=pose.x + offset[0], y=pose.y + offset[1])
