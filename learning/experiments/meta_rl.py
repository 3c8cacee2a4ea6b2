"""Meta-training and meta-testing PEARL agents on any task family, and D6.5's SAC-200 baseline.

An environment here is a TaskConditionedEnv (`set_task(task)`, episodes end by truncation); actions
are the agent's [-1, 1] scaled by the action space's bound.
Meta-training: each iteration collects, for `tasks_per_iteration` training tasks, one episode with z
from the prior and one with z from the posterior of that task's recent transitions, then takes
`gradient_steps` steps on meta-batches of `meta_batch` tasks (context and RL batches per task).
Meta-test (D6.5): on each test task explore `exploration_steps` steps with z drawn from the prior,
take z as the posterior mean of that context, record one deterministic episode; the same policy with
z from the prior is the unadapted reference. The posterior-collapse diagnostic is taken from the same
contexts: per latent dimension, the spread (standard deviation) of the posterior means across test
tasks and the mean KL divergence of the posterior to the prior N(0, 1).
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from tqdm import tqdm

from ari_twin.learning.envs.task_conditioned import TaskConditionedEnv
from ari_twin.learning.experiments.tensorboard import log_scalars
from ari_twin.learning.rl.pearl import PEARL, PEARLConfig
from ari_twin.learning.rl.replay import ReplayBuffer
from ari_twin.learning.rl.sac import SAC, SACConfig
from ari_twin.learning.rl.spaces import box_size, check_spaces

CONDITIONINGS = ("pearl", "rbf", "matched")


@dataclass(frozen=True, kw_only=True)
class MetaConfig:
    """The meta-training and meta-test budget."""

    iterations: int = 40
    """Meta-training iterations."""
    gradient_steps: int = 50
    """Meta-gradient steps per iteration."""
    train_tasks: int = 40
    """Meta-training tasks."""
    test_tasks: int = 10
    """Meta-test tasks."""
    tasks_per_iteration: int = 5
    """Training tasks whose data are collected each iteration."""
    meta_batch: int = 10
    """Tasks per meta-gradient step."""
    context_size: int = 64
    """Transitions per context the encoder sees."""
    batch_size: int = 64
    """Transitions per task in each meta-gradient step."""
    exploration_steps: int = 200
    """Meta-test exploration steps with z from the prior (D6.5: 200)."""
    eval_every: int = 10
    """Iterations between meta-tests."""
    replay_capacity: int = 10_000
    """Transitions kept per training task."""
    latent: int = 5
    """d, the size of the task latent z."""
    seeds: tuple[int, ...] = (0, 1)
    """Training seeds (one agent each)."""
    conditionings: tuple[str, ...] = CONDITIONINGS
    """Which task conditionings to train: pearl, rbf, matched."""
    sac_200_updates_per_observation: int = 10
    """SAC-200 baseline: gradient steps per exploration transition."""
    workers: int = 2
    """Jobs run in parallel processes."""
    ray_address: str | None = None
    """Run the jobs on a Ray cluster at this address ('local' starts one here) instead of local processes."""
    pearl: PEARLConfig = field(default_factory=PEARLConfig)
    """The agent's sizes and weights."""

    def validate(self) -> None:
        """Raise ValueError on counts below 1, unknown conditionings, more tasks per draw than tasks."""
        values = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        low = [name for name, value in values.items() if type(value) is int and value < 1]
        if low or not self.seeds:
            raise ValueError(f"must be >= 1: {', '.join(low) or 'the number of seeds'}")
        unknown = [c for c in self.conditionings if c not in CONDITIONINGS]
        if unknown:
            raise ValueError(f"unknown conditioning(s) {unknown}; valid: {', '.join(CONDITIONINGS)}")
        if self.tasks_per_iteration > self.train_tasks:
            raise ValueError(f"tasks_per_iteration {self.tasks_per_iteration} > train_tasks {self.train_tasks}")
        self.pearl.validate()


def transition_vector(obs: np.ndarray, action: np.ndarray, reward: float, next_obs: np.ndarray) -> np.ndarray:
    """One context row (s, a, r, s'), (2 S + A + 1,) float32."""
    return np.concatenate([obs, action, [reward], next_obs]).astype(np.float32)


def _scale(env: TaskConditionedEnv) -> np.ndarray:
    """The action bound (A,) that maps the agent's [-1, 1] onto the env's Box."""
    space = env.action_space
    if not isinstance(space, gym.spaces.Box):
        raise TypeError(f"meta-RL needs a Box action space, got {space}")
    return np.asarray(space.high, float)


def rollout(agent: PEARL, env: TaskConditionedEnv, z: np.ndarray, deterministic: bool = False) -> list[tuple]:
    """One episode with a fixed z: list of (obs, action in [-1, 1], reward, next_obs, done)."""
    obs, _ = env.reset()
    steps = []
    scale = _scale(env)
    while True:
        action = agent.act(obs, z, deterministic)
        next_obs, reward, terminated, truncated, _ = env.step(scale * action)
        steps.append((obs, action, float(reward), next_obs, float(terminated)))
        obs = next_obs
        if terminated or truncated:
            return steps


def infer_task(
    agent: PEARL, env: TaskConditionedEnv, steps: int, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """Explore `steps` steps with z from the prior (a new z each episode); the posterior (mean, variance) (d,)."""
    context: list[np.ndarray] = []
    while len(context) < steps:
        for obs, action, reward, next_obs, _ in rollout(agent, env, agent.prior_sample(rng)):
            context.append(transition_vector(obs, action, reward, next_obs))
    return agent.posterior(np.array(context[:steps]))


def meta_test(
    agent: PEARL, env: TaskConditionedEnv, tasks: list[Any], config: MetaConfig, rng: np.random.Generator
) -> dict:
    """Mean return over test tasks adapted (posterior mean) and from the prior, and the collapse diagnostic.

    The env's own generator is put back afterwards: meta-tests never change the training worlds."""
    training_worlds = env.np_random
    try:
        return _meta_test(agent, env, tasks, config, rng)
    finally:
        env.np_random = training_worlds


def _meta_test(
    agent: PEARL, env: TaskConditionedEnv, tasks: list[Any], config: MetaConfig, rng: np.random.Generator
) -> dict:
    adapted, prior, means, kls = [], [], [], []
    env.reset(seed=int(rng.integers(2**31)))  # the same worlds at every meta-test
    for task in tasks:
        env.set_task(task)
        mean, variance = infer_task(agent, env, config.exploration_steps, rng)
        means.append(mean)
        kls.append(0.5 * (variance + mean**2 - 1.0 - np.log(variance)))
        adapted.append(sum(step[2] for step in rollout(agent, env, mean, deterministic=True)))
        prior.append(sum(step[2] for step in rollout(agent, env, agent.prior_sample(rng), deterministic=True)))
    return {
        "adapted_return": float(np.mean(adapted)),
        "prior_return": float(np.mean(prior)),
        "posterior_mean_spread": np.std(means, axis=0).tolist(),  # per latent dimension
        "kl_to_prior": np.mean(kls, axis=0).tolist(),
    }


def meta_train(
    config: MetaConfig,
    env: TaskConditionedEnv,
    train_tasks: list[Any],
    test_tasks: list[Any],
    conditioning: str,
    seed: int,
    writer: Any = None,
) -> dict:
    """Meta-train one agent; returns its meta-test curve [(iteration, env steps, metrics)], final metrics, agent."""
    torch.set_num_threads(1)
    rng = np.random.default_rng(seed)
    env.reset(seed=seed)
    check_spaces("PEARL", env.observation_space, env.action_space)
    obs_size, action_size = box_size(env.observation_space), box_size(env.action_space)
    pearl_config = dataclasses.replace(config.pearl, conditioning=conditioning, latent=config.latent)  # type: ignore[arg-type]
    agent = PEARL(obs_size, action_size, pearl_config, seed=seed)
    shapes = {"obs": (obs_size,), "action": (action_size,), "reward": (), "next_obs": (obs_size,), "done": ()}
    buffers = [ReplayBuffer(config.replay_capacity, shapes) for _ in train_tasks]
    contexts = [ReplayBuffer(400, {"transition": (2 * obs_size + action_size + 1,)}) for _ in train_tasks]
    curve, env_steps, start = [], 0, time.perf_counter()
    for iteration in tqdm(range(config.iterations), desc=f"{conditioning} seed {seed}", leave=False):
        for task in rng.choice(len(train_tasks), config.tasks_per_iteration, replace=False):
            env.set_task(train_tasks[task])
            z_posterior = agent.prior_sample(rng)
            if contexts[task].size:
                mean, variance = agent.posterior(contexts[task].sample(config.context_size, rng)["transition"])
                z_posterior = (mean + np.sqrt(variance) * rng.standard_normal(config.latent)).astype(np.float32)
            for z in (agent.prior_sample(rng), z_posterior):
                for obs, action, reward, next_obs, done in rollout(agent, env, z):
                    buffers[task].add(obs=obs, action=action, reward=reward, next_obs=next_obs, done=done)
                    contexts[task].add(transition=transition_vector(obs, action, reward, next_obs))
                    env_steps += 1
        ready = [t for t in range(len(train_tasks)) if buffers[t].size >= config.batch_size]
        losses: list[dict[str, float]] = []
        for _ in range(config.gradient_steps):
            tasks = rng.choice(ready, min(config.meta_batch, len(ready)), replace=False)
            context = torch.as_tensor(
                np.stack([contexts[t].sample(config.context_size, rng)["transition"] for t in tasks])
            )
            samples = [buffers[t].sample(config.batch_size, rng) for t in tasks]
            batch = {k: torch.as_tensor(np.stack([s[k] for s in samples])) for k in shapes}
            losses.append(agent.update(context, batch))
        training = {k: float(np.mean([step[k] for step in losses])) for k in losses[0]} if losses else {}
        training.update(alpha=agent.alpha, env_steps_per_s=env_steps / (time.perf_counter() - start))
        log_scalars(writer, "train", training, env_steps)
        if (iteration + 1) % config.eval_every == 0 or iteration + 1 == config.iterations:
            metrics = meta_test(agent, env, test_tasks, config, np.random.default_rng(seed + 7))
            curve.append((iteration + 1, env_steps, metrics))
            returns = {key: metrics[key] for key in ("adapted_return", "prior_return")}
            log_scalars(writer, "meta_test", returns, env_steps)
    return {"curve": curve, "final": curve[-1][2], "agent": agent}


def sac_200(config: MetaConfig, env: TaskConditionedEnv, tasks: list[Any], seed: int) -> list[float]:
    """D6.5's SAC-200 baseline: per task a fresh SAC trained only on `exploration_steps` transitions
    (random actions), with many gradient steps per observation; the return of one episode per task."""
    torch.set_num_threads(1)
    rng = np.random.default_rng(seed)
    env.reset(seed=seed)
    obs_size, action_size = box_size(env.observation_space), box_size(env.action_space)
    scale = _scale(env)
    reward_scale = config.pearl.reward_scale
    returns = []
    for task in tasks:
        env.set_task(task)
        sac_config = SACConfig(hidden=config.pearl.hidden, batch_size=config.batch_size)
        agent = SAC(obs_size, action_size, sac_config, seed=seed)
        buffer = ReplayBuffer(
            config.exploration_steps,
            {"obs": (obs_size,), "action": (action_size,), "reward": (), "next_obs": (obs_size,), "done": ()},
        )
        obs, _ = env.reset()
        for _ in range(config.exploration_steps):
            action = rng.uniform(-1, 1, action_size)
            next_obs, reward, terminated, truncated, _ = env.step(scale * action)
            buffer.add(
                obs=obs, action=action, reward=reward_scale * float(reward), next_obs=next_obs, done=float(terminated)
            )
            obs = env.reset()[0] if terminated or truncated else next_obs
        for _ in range(config.exploration_steps * config.sac_200_updates_per_observation):
            agent.update(buffer.sample(config.batch_size, rng))
        obs, _ = env.reset()
        total, done = 0.0, False
        while not done:
            obs, reward, terminated, truncated, _ = env.step(scale * agent.act(obs, deterministic=True))
            total += float(reward)
            done = terminated or truncated
        returns.append(total)
    return returns
