"""Episodes on common worlds: the world seeds every method shares, and one episode's record.

Common random numbers: an evaluation draws its worlds (people, goals, sound noise) from `world_seeds`,
the same list for every method, training seed, task and for adapted, prior and reference runs. The
seeds come from their own SeedSequence, never from a training generator, and `run_episode` puts the
env's generator back afterwards, so an evaluation leaves training exactly as it was.
A policy's reward components (T, C) do not depend on the task when the policy ignores it (scripted
references), so their episodes are run once and scored under any task (`Episode.score`).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Literal, Protocol

import numpy as np

from ari_twin.learning.envs.reward_families import Task, scale_components
from ari_twin.learning.envs.task_conditioned import TaskConditionedEnv

Split = Literal["evaluation", "selection", "exploration", "prior"]
SPLIT_ENTROPY = {"evaluation": 0xE7A1_0001, "selection": 0x5E1E_0002, "exploration": 0xE8B1_0003, "prior": 0x9A10_0004}


@contextmanager
def kept_generator(env: TaskConditionedEnv) -> Iterator[None]:
    """Run the block, then give the env back the generator it had: the block's resets leave no trace."""
    saved = env.np_random
    try:
        yield
    finally:
        env.np_random = saved


def world_seeds(split: Split, count: int, base: int = 0) -> list[int]:
    """`count` world seeds of `split` for `base`: "evaluation" scores, "selection" chooses among references,
    "exploration" is where an adaptive policy explores a task before it is scored, "prior" where scripted
    episodes are run to seed a training replay (`experiments.scripted_prior`)."""
    return [int(s) for s in np.random.SeedSequence([SPLIT_ENTROPY[split], base]).generate_state(count)]


class Policy(Protocol):
    """Observation -> action in [-1, 1]; `reset(seed)` starts an episode on world `seed`."""

    def reset(self, seed: int) -> None:
        """Start an episode."""
        ...

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        """The action (A,) for an observation."""
        ...


@dataclass(frozen=True)
class Episode:
    """One episode: its world seed, rewards (T,) under the env's task, reward components (T, C), end metrics."""

    seed: int
    rewards: np.ndarray
    components: np.ndarray
    metrics: dict[str, float]
    component_names: tuple[str, ...]

    @property
    def total(self) -> float:
        """The return under the task it was run with."""
        return float(self.rewards.sum())

    def score(self, task: Task, ranges: np.ndarray | None = None) -> float:
        """The return the same steps earn under another task (components scaled by `ranges` (C, 2) if given)."""
        return float(task.rewards(scale_components(self.components, ranges)).sum())

    def to_dict(self) -> dict:
        """{"seed", "return", "reward_components" (summed over the episode), "metrics"} for JSON."""
        sums = dict(zip(self.component_names, self.components.sum(axis=0).tolist()))
        return {"seed": self.seed, "return": self.total, "reward_components": sums, "metrics": self.metrics}


def run_episode(
    env: TaskConditionedEnv, policy: Policy | Callable[[np.ndarray], np.ndarray], seed: int, task: Task | None = None
) -> Episode:
    """One episode on world `seed` (with `task` if given); the env's generator is restored afterwards."""
    with kept_generator(env):
        if task is not None:
            env.set_task(task)
        if hasattr(policy, "reset"):
            policy.reset(seed)
        obs, _ = env.reset(seed=seed)
        rewards: list[float] = []
        components: list[list[float]] = []
        info: dict = {}
        done = False
        while not done:
            obs, reward, terminated, truncated, info = env.step(policy(obs))
            rewards.append(float(reward))
            components.append(list(info.get("reward_components", {}).values()))
            done = terminated or truncated
    names = tuple(getattr(env, "components", ()))
    return Episode(
        seed, np.array(rewards), np.array(components).reshape(len(rewards), -1), info.get("metrics", {}), names
    )
