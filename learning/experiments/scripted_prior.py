"""Prior data for meta-training: scripted episodes in every training task's replay, relabelled per task.

A scripted policy ignores the task, so its episode on a world is the same under every task: each policy
of `scripted.library(env)` and the random one runs once on each of `worlds` prior worlds, and the steps'
reward components are scored under every training task (scaled as the env scales them). An off-policy
learner then sees from its first update what going to the goal, or tracking faces, is worth under each
task, which its own exploration rarely finds (prior data in an off-policy replay as in RLPD, Ball et al.
2023; here it is sampled uniformly with the task's own transitions). The prior worlds have their own seeds
(split "prior") and the env's generator is put back afterwards: training worlds are the same with and
without prior data.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from tqdm import tqdm

from ari_twin.learning.envs.reward_families import Task, scale_components
from ari_twin.learning.envs.twin_env import TwinEnv
from ari_twin.learning.evaluation.episodes import kept_generator, world_seeds
from ari_twin.learning.evaluation.scripted import library, scripted_policy


@dataclass(frozen=True)
class PriorData:
    """N transitions shared by every training task, with their rewards under each of T tasks."""

    obs: np.ndarray  # (N, S) float32
    action: np.ndarray  # (N, A) float32, in [-1, 1]
    next_obs: np.ndarray  # (N, S) float32
    done: np.ndarray  # (N,) float32, 1 where the episode terminated (not truncated)
    rewards: np.ndarray  # (T, N) float32, unscaled (the agent applies its reward scale)
    components: np.ndarray  # (N, C) float32, the raw reward components (context features)

    def __len__(self) -> int:
        return len(self.done)

    def take(self, task: int, index: np.ndarray) -> dict[str, np.ndarray]:
        """Rows `index` (B,) as a replay batch of training task `task`: obs, action, reward, next_obs, done,
        and the raw reward components."""
        return {
            "obs": self.obs[index],
            "action": self.action[index],
            "reward": self.rewards[task, index],
            "next_obs": self.next_obs[index],
            "done": self.done[index],
            "components": self.components[index],
        }


def scripted_prior(env: TwinEnv, tasks: list[Task], worlds: int) -> PriorData:
    """Every library policy and the random one on `worlds` prior worlds, relabelled for each of `tasks`."""
    if worlds < 1:
        raise ValueError(f"prior worlds must be >= 1, got {worlds}")
    rows: dict[str, list[np.ndarray]] = {"obs": [], "action": [], "next_obs": [], "done": [], "components": []}
    names = [*library(env), "random"]
    with kept_generator(env):
        for name in tqdm(names, desc="scripted prior", leave=False):
            policy = scripted_policy(env, name)
            for seed in world_seeds("prior", worlds):
                policy.reset(seed)
                obs, _ = env.reset(seed=seed)
                done = False
                while not done:
                    action = policy(obs)
                    next_obs, _, terminated, truncated, info = env.step(action)
                    step = (obs, action, next_obs, float(terminated), list(info["reward_components"].values()))
                    for key, value in zip(rows, step):
                        rows[key].append(np.asarray(value, np.float32))
                    obs, done = next_obs, terminated or truncated
    raw = np.array(rows["components"], np.float32)
    components = scale_components(raw.astype(float), env.task_input_ranges())
    rewards = np.stack([task.rewards(components) for task in tasks]).astype(np.float32)
    return PriorData(
        obs=np.array(rows["obs"]),
        action=np.array(rows["action"]),
        next_obs=np.array(rows["next_obs"]),
        done=np.array(rows["done"]),
        rewards=rewards,
        components=raw,
    )
