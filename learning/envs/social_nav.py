"""`AriSocialNav-v0`: ARI crosses a room among walking people (D6.5 section 5.1.3, social navigation).

An empty 15 x 10 m room with 5 people placed at random, each walking by the social force model to a
random goal and given a new one on arrival (no conversation groups). ARI starts at (14, 5) facing the
far wall (yaw pi); its goal is drawn x ~ U(0, 2), y ~ U(0, 10) at every reset.
- Action (2,) in [-1, 1]: angular and linear velocity, in D6.5's order. D6.5 used [-15, 15] x [-2, 2]
  so that its robot could match the people's speed; ARI's real base limits are used instead:
  w = 120 deg/s * a_0, and v = 1.0 m/s * a_1 forward, 0.2 m/s * a_1 backward (ARI backs up at most
  0.2 m/s), executed through the diff-drive controller (acceleration limits 1 m/s^2, 120 deg/s^2).
  People walk at 0.9-1.4 m/s, so ARI cannot outrun them. A step lasts 0.2 s; an episode 200 steps (40 s).
- Observation (38,) float32, SI units: people positions (5, 2) [m], velocities (5, 2) [m/s],
  orientations (5, 2) as (cos, sin); ARI's forward speed [m/s] and yaw rate [rad/s], position (2,) [m],
  heading (cos, sin), goal (2,) [m]. With `frame="robot"` the people's positions, velocities and
  orientations and the goal are given in ARI's frame (x ahead, y left) instead; ARI's own pose stays.
- With `residual=True` an action is a correction added to `go_to_goal`'s at full speed (the best fixed
  scripted policy of the ARI-frame family, results/headroom), the sum clipped to [-1, 1]: residual RL
  (Silver et al. 2018, arXiv:1812.06298; Johannink et al. 2019, ICRA), so that the zero action drives to
  the goal and stops there, and -go_to_goal's action stands still.
- Reward components (eqs. 5.28-5.35, `social_rewards`), in `info["reward_components"]`; the task is a
  convex combination. At the end of an episode `info["metrics"]` holds the navigation metrics.
Episodes are not cut short at the goal (the task may reward staying there); success is reaching it
(within 0.5 m) at any time.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Literal

import gymnasium as gym
import numpy as np

from ari_twin.base.geometry import rot2d, world_to_local, wrap_angle
from ari_twin.controllers.diff_drive import Twist
from ari_twin.learning.envs.reward_families import Task
from ari_twin.learning.envs.social_rewards import (
    COMPONENTS,
    NavigationRecorder,
    SocialRewardParameters,
    distances_to_robot,
    social_reward_components,
)
from ari_twin.learning.envs.twin_env import TwinEnv, TwinEnvConfig
from ari_twin.models.ari_v1 import (
    BASE_ANGULAR_VELOCITY_MAX_RAD_S,
    BASE_LINEAR_VELOCITY_MAX_M_S,
    BASE_LINEAR_VELOCITY_MIN_M_S,
)
from ari_twin.sim.people.crowd import CrowdParameters
from ari_twin.sim.world import WorldConfig, footprint_at

GOAL_RADIUS_M = 0.5
GOAL_X_RANGE_M = (0.0, 2.0)
GOAL_Y_RANGE_M = (0.0, 10.0)
STOP_RADIUS_M = 0.6 * GOAL_RADIUS_M  # go_to_goal stops this near the goal


@dataclass(frozen=True, kw_only=True)
class SocialNavConfig(TwinEnvConfig):
    """The navigation environment: TwinEnvConfig's fields and the reward thresholds."""

    rewards: SocialRewardParameters = field(default_factory=SocialRewardParameters)
    frame: Literal["world", "robot"] = "world"  # people and goal in room coordinates (D6.5) or in ARI's frame
    residual: bool = False  # actions are corrections to go_to_goal's (module docstring)

    def world(self) -> WorldConfig:
        """An empty 15 x 10 m room, people who only walk, ARI at (14, 5) facing -x."""
        return WorldConfig(
            scenario="reception",
            room_size_m=(15.0, 10.0),
            furniture=(),
            num_people=self.num_people,
            groups=0,
            robot_pose=(14.0, 5.0, np.pi),
            people_dt_s=self.people_dt_s,
            seed=self.world_seed,
            behaviour=CrowdParameters(join_probability=0.0),
        )


def action_to_twist(action: np.ndarray) -> Twist:
    """(angular, linear) in [-1, 1] onto ARI's base limits (see the module docstring)."""
    a = np.clip(np.asarray(action, float), -1.0, 1.0)
    linear = a[1] * (BASE_LINEAR_VELOCITY_MAX_M_S if a[1] >= 0 else -BASE_LINEAR_VELOCITY_MIN_M_S)
    return Twist(float(linear), float(a[0] * BASE_ANGULAR_VELOCITY_MAX_RAD_S))


def drive_toward(pose: np.ndarray, direction: np.ndarray, speed: float) -> np.ndarray:
    """The action (angular, linear) that turns ARI at pose (x, y, yaw) toward `direction` (2,) in the room's
    frame, at fraction `speed` of full forward speed when facing it (slower the more it must turn)."""
    bearing = wrap_angle(float(np.arctan2(direction[1], direction[0])) - pose[2])
    return np.array([np.clip(2.0 * bearing, -1, 1), speed * max(0.0, np.cos(bearing)) ** 4])


def go_to_goal(pose: np.ndarray, goal: np.ndarray, speed: float) -> np.ndarray:
    """The action that drives ARI at pose (x, y, yaw) straight to `goal` (2,) [m] and stops within STOP_RADIUS_M."""
    to_goal = np.asarray(goal, float) - pose[:2]
    if np.hypot(*to_goal) < STOP_RADIUS_M:
        return np.zeros(2)
    return drive_toward(pose, to_goal, speed)


class AriSocialNavEnv(TwinEnv):
    """Social navigation on the twin; keyword options override SocialNavConfig fields."""

    metadata = {"render_modes": []}  # noqa: RUF012  (gymnasium declares it per instance)
    components = COMPONENTS
    config: SocialNavConfig

    def __init__(self, config: SocialNavConfig | None = None, task: Task | None = None, **options: Any) -> None:
        super().__init__(config or SocialNavConfig(), task, options)
        n = self.config.num_people
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, shape=(6 * n + 8,), dtype=np.float32)
        self.goal = np.array([1.0, 5.0])
        self.recorder: NavigationRecorder | None = None

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[np.ndarray, dict]:
        """People placed anew, a new goal; options={"task": task} switches the task, {"goal": (x, y)} fixes the goal."""
        self._begin_episode(seed, options)
        goal = self.np_random.uniform([GOAL_X_RANGE_M[0], GOAL_Y_RANGE_M[0]], [GOAL_X_RANGE_M[1], GOAL_Y_RANGE_M[1]])
        self.goal = np.asarray(options["goal"], float) if options and "goal" in options else goal
        rewards = self.config.rewards
        self.recorder = NavigationRecorder(self.goal, GOAL_RADIUS_M, self.config.step_s, rewards.collision_m)
        pose = self.twin.robot_pose()
        self.recorder.add(pose[:2], distances_to_robot(footprint_at(tuple(pose)), self.twin.crowd.position))
        return self._observe(), {"goal": self.goal.copy()}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        """Drive for one step, move the people, score the new situation."""
        a = np.asarray(action, float)
        if a.shape != (2,) or not np.isfinite(a).all():
            raise ValueError(f"AriSocialNav-v0 action must be 2 finite numbers (angular, linear), got {action!r}")
        if self.config.residual:
            a = np.clip(a + go_to_goal(self.twin.robot_pose(), self.goal, 1.0), -1.0, 1.0)
        self.twin.step(np.zeros(2), action_to_twist(a))
        truncated = self._tick()
        pose = self.twin.robot_pose()
        crowd = self.twin.crowd
        if self.recorder is None:
            raise RuntimeError("AriSocialNav-v0: call reset() before step()")
        distances = distances_to_robot(footprint_at(tuple(pose)), crowd.position)
        components = social_reward_components(
            pose,
            self.twin.base_twist().linear_m_s,
            self.goal,
            crowd.position,
            distances,
            crowd.heading,
            self.config.rewards,
        )
        self.recorder.add(pose[:2], distances)
        info: dict = {"reward_components": dict(zip(COMPONENTS, components.tolist()))}
        if truncated:
            info["metrics"] = self.recorder.metrics()
        return self._observe(), self.reward(components), False, truncated, info

    def component_ranges(self) -> np.ndarray:
        """(5, 2): R_g, R_c, R_s, R_a in [-1, 1] ([-1, 0] for R_c), R_v in [-exp(v_max), 0] (corrected:
        [-(exp(v_max) - 1), 0])."""
        r_v_low = -np.exp(BASE_LINEAR_VELOCITY_MAX_M_S) + (1.0 if self.config.rewards.corrected else 0.0)
        return np.array([[-1.0, 1.0], [-1.0, 0.0], [-1.0, 1.0], [-1.0, 1.0], [r_v_low, 0.0]])

    def _observe(self) -> np.ndarray:
        crowd, twin = self.twin.crowd, self.twin
        pose, twist = twin.robot_pose(), twin.base_twist()
        robot = np.array([twist.linear_m_s, twist.angular_rad_s, pose[0], pose[1], np.cos(pose[2]), np.sin(pose[2])])
        positions, velocities, headings, goal = crowd.position, crowd.velocity, crowd.heading, self.goal
        if self.config.frame == "robot":  # people, their motion and the goal as ARI sees them (x ahead, y left)
            positions, goal = world_to_local(pose, positions), world_to_local(pose, goal)
            velocities, headings = velocities @ rot2d(float(pose[2])), headings - pose[2]
        orientation = np.stack([np.cos(headings), np.sin(headings)], -1)
        parts = [positions.ravel(), velocities.ravel(), orientation.ravel(), robot, goal]
        return np.concatenate(parts).astype(np.float32)
