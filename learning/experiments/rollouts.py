"""PEARL's episodes: context rows, one episode with a fixed task latent, and task inference by exploration.

An environment here is a TaskConditionedEnv; actions are the agent's [-1, 1] scaled by the action
space's bound.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import torch

from ari_twin.learning.envs.task_conditioned import TaskConditionedEnv
from ari_twin.learning.rl.pearl import PEARL


def transition_vector(
    obs: np.ndarray, action: np.ndarray, reward: float | np.ndarray, next_obs: np.ndarray
) -> np.ndarray:
    """Context rows (s, a, r, s'), (..., 2 S + A + 1) float32, from obs (..., S), action (..., A), reward (...)."""
    return np.concatenate([obs, action, np.asarray(reward)[..., None], next_obs], axis=-1).astype(np.float32)


def action_scale(env: TaskConditionedEnv) -> np.ndarray:
    """The action bound (A,) that maps the agent's [-1, 1] onto the env's Box."""
    space = env.action_space
    if not isinstance(space, gym.spaces.Box):
        raise TypeError(f"meta-RL needs a Box action space, got {space}")
    return np.asarray(space.high, float)


def rollout(
    agent: PEARL,
    env: TaskConditionedEnv,
    z: np.ndarray,
    deterministic: bool = False,
    generator: torch.Generator | None = None,
) -> list[tuple]:
    """One episode with a fixed z: list of (obs, action in [-1, 1], reward, next_obs, done); policy noise
    from `generator` (None: the agent's training stream)."""
    obs, _ = env.reset()
    steps = []
    scale = action_scale(env)
    while True:
        action = agent.act(obs, z, deterministic, generator)
        next_obs, reward, terminated, truncated, _ = env.step(scale * action)
        steps.append((obs, action, float(reward), next_obs, float(terminated)))
        obs = next_obs
        if terminated or truncated:
            return steps


def infer_task(
    agent: PEARL, env: TaskConditionedEnv, steps: int, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """Explore `steps` steps with z from the prior (a new z each episode); the posterior (mean, variance) (d,).
    Every draw (z, policy noise) comes from `rng`: the agent's training generator is not touched."""
    generator = torch.Generator().manual_seed(int(rng.integers(2**63)))
    context: list[np.ndarray] = []
    while len(context) < steps:
        for obs, action, reward, next_obs, _ in rollout(agent, env, agent.prior_sample(rng), generator=generator):
            context.append(transition_vector(obs, action, reward, next_obs))
    return agent.posterior(np.array(context[:steps]))
