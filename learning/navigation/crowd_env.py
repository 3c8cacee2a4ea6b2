"""`AriCrowdNav-v0`: a benchmark scenario as a gymnasium environment, for learning to cross a crowd.

- Action (2,) in [-1, 1]: ARI's base in D6.5's order, as `AriSocialNav-v0` (a_0 turns at up to 120 deg/s,
  a_1 drives at up to 1.0 m/s ahead, 0.2 m/s back), through the base's acceleration limits; for CrowdNav's
  holonomic robot, a velocity (up to 1 m/s) in the observation's frame.
- Observation (7 + 5 N,) float32, robot-centric as CrowdNav's (Chen et al. 2019) rotated joint state, in a
  frame with x along ARI's heading (for the holonomic robot: toward the goal): distance to the goal [m],
  the goal's direction (cos, sin), the robot's velocity (2,) [m/s] and yaw rate [rad/s] in that frame,
  its disc radius [m]; then for each of the N people, nearest first: position (2,) [m] and velocity (2,)
  [m/s] in that frame and the gap between the robot's disc and theirs [m] (people beyond N are left out;
  missing people are padded as far away and still).
- Reward (`crowd_rewards`): CrowdNav's (+1 at the goal, -0.25 on a collision, a discomfort penalty within
  0.2 m) or, with reward="d65", D6.5's eq. 5.36 over its five components; plus, by default, a progress
  term k (d - gamma_s d') on the distance d to the goal before and after the step: shaping by the
  potential -k d (Ng, Harada and Russell 1999), with gamma_s = `discount` = 1 by default as CrowdNav++ (Liu
  et al. 2021) uses it. (With gamma_s = 0.99, the learner's discount, standing still far from the goal
  earns k d (1 - gamma_s) every step: a first run learned to stand still.) k = `progress_weight`.
  Collisions and success end the episode (terminated); the scenario's time limit truncates it.
- With shield=True the safety shield (`navigation.shield`) stands between the action and the base, as part of
  the environment: the agent learns what its actions do behind it (`info["shielded"]`: whether this step's
  command was replaced).
At the end of an episode `info["metrics"]` holds the benchmark's metrics (`navigation.metrics`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from ari_twin.base.checkpoint import CheckpointError
from ari_twin.base.geometry import rot2d
from ari_twin.learning.envs.twin import Fidelity
from ari_twin.learning.navigation.bench import BenchSetting, make_robot
from ari_twin.learning.navigation.crowd_rewards import (
    COLLISIONS,
    RewardKind,
    check_weights,
    crowdnav_reward,
    d65_reward,
)
from ari_twin.learning.navigation.episode import NavEpisode, NavState
from ari_twin.learning.navigation.metrics import episode_metrics
from ari_twin.learning.navigation.robots import AriBase, HolonomicRobot, Robot
from ari_twin.learning.navigation.scenarios import make_scenario
from ari_twin.learning.navigation.shield import shielded_command
from ari_twin.learning.rl.sac import SAC
from ari_twin.sim.people.pedestrians import Motion

FAR_M = 10.0  # where a missing person is put in the observation
ROBOT_FEATURES, PERSON_FEATURES = 7, 5


@dataclass(frozen=True, kw_only=True)
class CrowdNavConfig:
    """Which scenario and robot, and the reward's shaping."""

    scenario: str = "circle-crossing"
    """Benchmark scenario (learning.navigation.scenarios.BUILDERS)."""
    humans: int = 5
    """People in it (and in the observation)."""
    visible: bool = False
    """Whether the people see the robot and avoid it."""
    holonomic: bool = False
    """CrowdNav's holonomic disc robot instead of ARI's base."""
    motion: Motion | None = None
    """How the people move (orca, social-force); None: the scenario's default."""
    fidelity: Fidelity = "fast"
    """ARI's base kinematic (fast) or on its wheels in the MuJoCo world (physics)."""
    progress_weight: float = 0.25
    """k of the shaping potential -k x distance to the goal [1/m]; 0: CrowdNav's reward alone."""
    discount: float = 1.0
    """gamma_s of the progress shaping k (d - gamma_s d'); 1: progress alone (standing still earns nothing)."""
    reward: RewardKind = "crowdnav"
    """CrowdNav's reward or D6.5's eq. 5.36 (crowd_rewards)."""
    d65_weights: tuple[float, ...] = (0.2, 0.2, 0.2, 0.2, 0.2)
    """Eq. 5.36's weights of R_g, R_c, R_s, R_a, R_v (the centre of D6.5's task family by default)."""
    d65_corrected: bool = False
    """D6.5's R_a and R_v with the text's signs instead of the printed ones (envs.social_rewards)."""
    shield: bool = False
    """Drive every command through the safety shield (navigation.shield), e.g. to train behind it."""

    def setting(self) -> BenchSetting:
        """The benchmark setting of these episodes."""
        return BenchSetting(
            scenario=self.scenario,
            humans=self.humans,
            visible=self.visible,
            holonomic=self.holonomic,
            motion=self.motion,
            fidelity=self.fidelity,
        )


class AriCrowdNavEnv(gym.Env):
    """A benchmark scenario, one episode per reset (drawn from the reset's seed); options override config fields."""

    metadata = {"render_modes": []}  # noqa: RUF012  (gymnasium declares it per instance)

    def __init__(self, config: CrowdNavConfig | None = None, **options: Any) -> None:
        self.config = dataclasses.replace(config or CrowdNavConfig(), **options)
        check_weights(self.config.d65_weights)
        self.robot = make_robot(self.config.setting())
        n = self.config.humans
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, shape=(ROBOT_FEATURES + PERSON_FEATURES * n,))
        self.action_space = gym.spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        self.episode: NavEpisode | None = None

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[np.ndarray, dict]:
        """A new scenario drawn from the env's generator (seeded by `seed`)."""
        super().reset(seed=seed)
        c = self.config
        scenario = make_scenario(
            c.scenario, self.np_random, humans=c.humans, motion=c.motion, robot_radius_m=self.robot.radius_m
        )
        self.episode = NavEpisode(scenario, self.robot, visible=c.visible)
        return self._observe(), {}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        """Drive for one step (0.25 s); the reward and the end of the episode as the module docstring says."""
        episode = self._require_episode()
        a = np.asarray(action, float)
        if a.shape != (2,):
            raise ValueError(f"AriCrowdNav-v0 action must be 2 numbers, got shape {a.shape}")
        a = np.where(np.isfinite(a), a, 0.0)
        before = self._goal_distance()
        c = self.config
        state = episode.state()
        command = action_to_command(a, state, self.robot)
        shielded = False
        if c.shield:
            command, shielded = shielded_command(command, state, self.robot)
        outcome = episode.step(command)
        reward = c.progress_weight * (before - c.discount * self._goal_distance())  # gamma_s Phi(s') - Phi(s)
        if c.reward == "d65":
            reward += d65_reward(episode, outcome, c.d65_weights, c.d65_corrected)
        else:
            reward += crowdnav_reward(episode, outcome)
        terminated = outcome == "success" or outcome in COLLISIONS
        truncated = outcome == "timeout"
        info: dict = {"shielded": shielded}
        if outcome is not None:
            info["outcome"] = outcome
            info["metrics"] = episode_metrics(episode)
        return self._observe(), float(reward), terminated, truncated, info

    def _require_episode(self) -> NavEpisode:
        if self.episode is None:
            raise RuntimeError("AriCrowdNav-v0: call reset() before step()")
        return self.episode

    def _goal_distance(self) -> float:
        episode = self._require_episode()
        return float(np.hypot(*(episode.scenario.robot_goal - self.robot.pose[:2])))

    def _observe(self) -> np.ndarray:
        return observation(self._require_episode().state(), self.robot, self.config.humans)


def frame_yaw(state: NavState, robot: Robot) -> float:
    """The observation frame's heading [rad]: ARI's, or toward the goal for the holonomic robot."""
    if isinstance(robot, HolonomicRobot):
        to_goal = state.goal - state.robot_pose[:2]
        return float(np.arctan2(to_goal[1], to_goal[0]))
    return float(state.robot_pose[2])


def action_to_command(action: np.ndarray, state: NavState, robot: Robot) -> np.ndarray:
    """A normalised action (2,) onto the robot's command; the holonomic robot's velocity is in the frame."""
    a = np.where(np.isfinite(action), action, 0.0)
    if isinstance(robot, HolonomicRobot):
        return robot.action_to_command(rot2d(frame_yaw(state, robot)) @ a)
    return robot.action_to_command(a)


def observation(state: NavState, robot: Robot, humans: int) -> np.ndarray:
    """The robot-centric observation (7 + 5 humans,) of the module docstring."""
    to_world = rot2d(frame_yaw(state, robot))  # frame -> world; row vectors @ to_world go world -> frame
    centre = robot.disc_centre(state.robot_pose)
    goal = (state.goal - state.robot_pose[:2]) @ to_world
    distance = float(np.hypot(*goal))
    yaw_rate = float(robot.twist[1]) if isinstance(robot, AriBase) else 0.0
    features = [distance, *(goal / max(distance, 1e-9)), *(state.robot_velocity @ to_world), yaw_rate]
    features.append(state.robot_radius_m)
    people = np.zeros((humans, PERSON_FEATURES))
    people[:, 0] = people[:, 4] = FAR_M
    if len(state.people_position) and humans:
        relative = state.people_position - centre
        gaps = np.hypot(*relative.T) - state.robot_radius_m - state.people_radius_m
        order = np.argsort(gaps)[:humans]
        k = len(order)
        people[:k, 0:2] = relative[order] @ to_world
        people[:k, 2:4] = state.people_velocity[order] @ to_world
        people[:k, 4] = gaps[order]
    return np.concatenate([features, people.ravel()]).astype(np.float32)


class LearnedNavPolicy:
    """A trained SAC actor as a benchmark policy (deterministic: the mean action)."""

    def __init__(self, agent: SAC, config: CrowdNavConfig) -> None:
        self.agent = agent
        self.config = config

    @classmethod
    def load(cls, path: Path) -> LearnedNavPolicy:
        """A policy written by `SAC.save_policy` with the env config as its metadata."""
        agent, metadata = SAC.from_policy(path)
        fields = {f.name for f in dataclasses.fields(CrowdNavConfig)}
        saved: dict[str, Any] = {k: tuple(v) if isinstance(v, list) else v for k, v in metadata.get("env", {}).items()}
        config = CrowdNavConfig(**{k: v for k, v in saved.items() if k in fields})
        expected = ROBOT_FEATURES + PERSON_FEATURES * config.humans
        if agent.shape[0] != expected:
            raise CheckpointError(f"{path}: the policy takes {agent.shape[0]} observations, its env gives {expected}")
        return cls(agent, config)

    def command(self, state: NavState, robot: Robot) -> np.ndarray:
        action = self.agent.act(observation(state, robot, self.config.humans), deterministic=True)
        return action_to_command(action, state, robot)
