"""PEARL's episodes: context rows, one episode with a fixed task latent, and task inference by exploration.

An environment here is a TaskConditionedEnv; actions are the agent's [-1, 1] scaled by the action
space's bound. An agent built with `context_features` F > 0 also sees each step's raw reward components
(`info["reward_components"]`, F of them) at the end of its context rows.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import torch

from ari_twin.learning.envs.task_conditioned import TaskConditionedEnv
from ari_twin.learning.rl.pearl import PEARL


def transition_vector(
    obs: np.ndarray,
    action: np.ndarray,
    reward: float | np.ndarray,
    next_obs: np.ndarray,
    features: np.ndarray | None = None,
) -> np.ndarray:
    """Context rows (s, a, r, s'[, features]), (..., 2 S + A + 1 [+ F]) float32, from obs (..., S), action
    (..., A), reward (...) and optionally features (..., F)."""
    parts = [obs, action, np.asarray(reward)[..., None], next_obs, *([] if features is None else [features])]
    return np.concatenate(parts, axis=-1).astype(np.float32)


def step_features(info: dict, count: int) -> np.ndarray:
    """The step's reward components (count,) from `info` ((0,) if count is 0); ValueError if it has not that many."""
    if not count:
        return np.zeros(0, np.float32)
    components = list(info.get("reward_components", {}).values())
    if len(components) != count:
        raise ValueError(f"context_features {count}: the env reports {len(components)} reward components")
    return np.asarray(components, np.float32)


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
    """One episode with a fixed z: list of (obs, action in [-1, 1], reward, next_obs, done, context row);
    policy noise from `generator` (None: the agent's training stream)."""
    obs, _ = env.reset()
    steps = []
    scale = action_scale(env)
    while True:
        action = agent.act(obs, z, deterministic, generator)
        next_obs, step_reward, terminated, truncated, info = env.step(scale * action)
        reward, features = float(step_reward), step_features(info, agent.config.context_features)
        row = transition_vector(obs, action, reward, next_obs, features)
        steps.append((obs, action, reward, next_obs, float(terminated), row))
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
        context += [step[-1] for step in rollout(agent, env, agent.prior_sample(rng), generator=generator)]
    return agent.posterior(np.array(context[:steps]))
