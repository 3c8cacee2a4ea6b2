"""A 2D point robot whose goals lie on a half circle: the small task family PEARL validates on.

As in Rakelly et al. (2019): the robot starts at the origin, moves by its action (clipped to
[-0.1, 0.1] per axis) each step, and is rewarded by minus its distance to the task's goal, a point
on the upper half of the unit circle. Episodes last 20 steps. Tasks are goal angles in [0, pi].
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

EPISODE_STEPS = 20
MAX_STEP = 0.1


def sample_goal_angles(rng: np.random.Generator, count: int) -> np.ndarray:
    """Task parameters: goal angles [rad] uniform in [0, pi]."""
    return rng.uniform(0.0, np.pi, count)


class PointRobotEnv(gym.Env):
    """Observation: position (2,); action: displacement (2,) in [-0.1, 0.1]; reward: -|goal - position|."""

    metadata = {"render_modes": []}  # noqa: RUF012  (gymnasium declares it per instance)

    def __init__(self, goal_angle: float = np.pi / 2) -> None:
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, shape=(2,), dtype=np.float32)
        self.action_space = gym.spaces.Box(-MAX_STEP, MAX_STEP, shape=(2,), dtype=np.float32)
        self.set_task(goal_angle)
        self._position = np.zeros(2)
        self._steps = 0

    def set_task(self, goal_angle: float) -> None:
        """Move the goal to the point of the unit circle at `goal_angle` [rad]."""
        if not 0.0 <= goal_angle <= np.pi:
            raise ValueError(f"goal angle must be in [0, pi], got {goal_angle}")
        self.goal = np.array([np.cos(goal_angle), np.sin(goal_angle)])

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[np.ndarray, dict]:
        """Back to the origin; options={"goal_angle": a} switches the task."""
        super().reset(seed=seed)
        if options and "goal_angle" in options:
            self.set_task(float(options["goal_angle"]))
        self._position = np.zeros(2)
        self._steps = 0
        return self._position.astype(np.float32), {}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        """Move and score; truncated after 20 steps."""
        action = np.clip(np.asarray(action, float), -MAX_STEP, MAX_STEP)
        self._position = self._position + action
        self._steps += 1
        reward = -float(np.linalg.norm(self.goal - self._position))
        return self._position.astype(np.float32), reward, False, self._steps >= EPISODE_STEPS, {}
