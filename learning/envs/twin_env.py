"""What the social environments share: configuration fields, the twin, the task, and the episode clock."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, ClassVar, Literal

import gymnasium as gym
import numpy as np

from ari_twin.base.errors import ConfigError
from ari_twin.learning.envs.reward_families import Family, Task, sample_tasks, scale_components
from ari_twin.learning.envs.twin import Fidelity, PhysicsTwin, Twin, make_twin
from ari_twin.sim.world import World, WorldConfig


@dataclass(frozen=True, kw_only=True)
class TwinEnvConfig:
    """Fidelity, reward family, timing and people of an environment on the twin."""

    fidelity: Fidelity = "fast"
    family: Family = "convex"
    step_s: float = 0.2
    episode_steps: int = 200
    num_people: int = 5
    people_dt_s: float = 0.2  # the crowd's integration step, a whole divisor of step_s
    world_seed: int = 0  # who the people are (heights, builds, colours)
    normalised_components: bool = False  # the task sees each component scaled to [0, 1] by its range

    def world(self) -> WorldConfig:
        """The world both fidelities build."""
        raise NotImplementedError

    def check(self) -> None:
        """Raise ConfigError naming a bad field (environments add their own); called before the twin is built."""


class TwinEnv(gym.Env):
    """A gymnasium env on a twin whose reward is a task over named components. Actions (2,) in [-1, 1]."""

    components: tuple[str, ...] = ()
    video_camera: ClassVar[Literal["head", "fisheye"]] = "fisheye"  # which of ARI's cameras shows an episode

    def __init__(self, config: TwinEnvConfig, task: Task | None, options: dict[str, Any]) -> None:
        self.config = dataclasses.replace(config, **options)
        self.config.check()
        self.twin: Twin = make_twin(self.config.fidelity, self.config.world(), self.config.step_s)
        self.action_space = gym.spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        self.task: Task = task or sample_tasks(self.config.family, np.random.default_rng(0), len(self.components), 1)[0]
        self._steps = 0

    def set_task(self, task: Task) -> None:
        """Use `task` to combine the reward components from the next step on."""
        self.task = task

    def component_ranges(self) -> np.ndarray:
        """(C, 2): the lowest and highest value each reward component can take."""
        raise NotImplementedError

    def reward(self, components: np.ndarray) -> float:
        """The task's reward of one step's components (C,), scaled to [0, 1] first if `normalised_components`."""
        return self.task(scale_components(components, self.task_input_ranges()))

    def task_input_ranges(self) -> np.ndarray | None:
        """The ranges (C, 2) the task's inputs are scaled by, or None when it sees the raw components."""
        return self.component_ranges() if self.config.normalised_components else None

    @property
    def physics_world(self) -> World:
        """The MuJoCo world of the physics fidelity (to render, or to attach hooks to its simulation)."""
        if not isinstance(self.twin, PhysicsTwin):
            raise ConfigError(f"the {self.config.fidelity} fidelity has no MuJoCo world; use fidelity='physics'")
        return self.twin.world

    def video_panels(self, camera_image: np.ndarray) -> list[np.ndarray]:
        """Panels (H, W, 3) uint8 that show this step on video: here the camera image alone; environments
        that see more (the gaze env's landmarks and sound map) draw it."""
        return [camera_image]

    def _begin_episode(self, seed: int | None, options: dict | None) -> None:
        """Seed, switch the task if options={"task": task}, place the people anew, restart the clock."""
        super().reset(seed=seed)
        if options and "task" in options:
            self.set_task(options["task"])
        self.twin.reset(int(self.np_random.integers(2**31)))
        self._steps = 0

    def _tick(self) -> bool:
        """Count one step; True when the episode is over (truncated)."""
        self._steps += 1
        return self._steps >= self.config.episode_steps
