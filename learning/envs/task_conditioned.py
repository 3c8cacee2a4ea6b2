"""What meta-RL needs of an environment: a gymnasium env over Box spaces whose reward is a task it is given.

`set_task` changes the reward (and whatever else a task defines) from the next step on; episodes end
by truncation. The racer, the point robot and both ARI environments fit.
"""

from __future__ import annotations

from typing import Any, Protocol, SupportsFloat

import gymnasium as gym
import numpy as np


class TaskConditionedEnv(Protocol):
    """A gymnasium env (Box observations (S,), Box actions (A,)) that takes its task from set_task."""

    @property
    def observation_space(self) -> gym.Space[Any]:
        """A flat Box (S,) (checked by learning.rl.spaces.check_spaces before training)."""
        ...

    @property
    def action_space(self) -> gym.Space[Any]:
        """A flat Box (A,)."""
        ...

    np_random: np.random.Generator  # gymnasium's: every world the env draws comes from it

    def set_task(self, task: Any) -> None:
        """Use `task` from the next step on."""
        ...

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[np.ndarray, dict]:
        """gymnasium's reset."""
        ...

    def step(self, action: np.ndarray) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict]:
        """gymnasium's step."""
        ...
