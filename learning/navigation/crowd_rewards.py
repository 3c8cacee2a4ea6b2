"""The rewards `AriCrowdNav-v0` can train on, one step at a time.

- "crowdnav" (the default; Chen et al. 2019): +1 on reaching the goal, -0.25 on a collision (with a person
  or a wall), and (d_min - 0.2) x 0.5 x dt while a person's surface is within 0.2 m of the footprint.
- "d65": D6.5's social-navigation task, eq. 5.36, a convex combination of R_g, R_c, R_s, R_a, R_v
  (eqs. 5.28-5.35, `envs.social_rewards`; the printed signs by default, the text's with `corrected`),
  each evaluated after the step; D = the distance from the start to the goal, so R_g starts at 0.
  D6.5's episodes run to the time limit, ours end at the goal or a collision: the state that ended the
  episode is then paid once more for each step left to the time limit, as if it were absorbing (the robot
  standing there, the people as they are), so that ending early is neither a refuge nor a loss of what
  staying would earn.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from ari_twin.learning.envs.social_rewards import (
    COMPONENTS,
    SocialRewardParameters,
    distances_to_robot,
    social_reward_components,
)
from ari_twin.learning.navigation.episode import NavEpisode, Outcome
from ari_twin.learning.navigation.robots import AriBase
from ari_twin.learning.navigation.scenarios import DISCOMFORT_M

RewardKind = Literal["crowdnav", "d65"]
SUCCESS_REWARD = 1.0  # CrowdNav's rewards
COLLISION_REWARD = -0.25
DISCOMFORT_FACTOR = 0.5
COLLISIONS = ("collision_human", "collision_wall")


def crowdnav_reward(episode: NavEpisode, outcome: Outcome | None) -> float:
    """CrowdNav's reward for the step that just ended."""
    if outcome == "success":
        return SUCCESS_REWARD
    if outcome in COLLISIONS:
        return COLLISION_REWARD
    clearance = episode.trace.clearances[-1]
    return (clearance - DISCOMFORT_M) * DISCOMFORT_FACTOR * episode.step_s if clearance < DISCOMFORT_M else 0.0


def check_weights(weights: tuple[float, ...]) -> None:
    """Raise ValueError unless `weights` are eq. 5.36's: one per component, each >= 0, summing to 1."""
    w = np.asarray(weights, float)
    if w.shape != (len(COMPONENTS),) or (w < 0).any() or not np.isclose(w.sum(), 1.0):
        raise ValueError(
            f"d65_weights: {len(COMPONENTS)} weights >= 0 summing to 1 ({', '.join(COMPONENTS)}), got {weights}"
        )


def d65_components(episode: NavEpisode, corrected: bool) -> np.ndarray:
    """(R_g, R_c, R_s, R_a, R_v) now; distances from the people's centres to ARI's footprint (the disc of
    the holonomic robot), the people facing where they walk."""
    scenario, robot = episode.scenario, episode.robot
    start_to_goal = float(np.hypot(*(scenario.robot_goal - scenario.robot_start[:2])))
    parameters = SocialRewardParameters(goal_normaliser_m=max(start_to_goal, 1e-6), corrected=corrected)
    people = scenario.people
    speed = float(robot.twist[0]) if isinstance(robot, AriBase) else float(np.hypot(*robot.velocity))
    distances = distances_to_robot(robot.body(robot.pose), people.position)
    return social_reward_components(
        robot.pose, speed, scenario.robot_goal, people.position, distances, people.heading, parameters
    )


def d65_reward(episode: NavEpisode, outcome: Outcome | None, weights: tuple[float, ...], corrected: bool) -> float:
    """Eq. 5.36 for the step that just ended; at a success or collision, once more per step left."""
    reward = float(np.dot(weights, d65_components(episode, corrected)))
    if outcome == "success" or outcome in COLLISIONS:
        reward *= 1 + max(0, round((episode.scenario.time_limit_s - episode.time_s) / episode.step_s))
    return reward
