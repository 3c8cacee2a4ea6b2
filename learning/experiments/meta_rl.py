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

import copy
import dataclasses
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import torch
from tqdm import tqdm

from ari_twin.learning.envs.task_conditioned import TaskConditionedEnv
from ari_twin.learning.evaluation.episodes import Split, kept_generator, run_episode, world_seeds
from ari_twin.learning.evaluation.policies import LatentPolicy, adapt
from ari_twin.learning.experiments.rollouts import action_scale, rollout, transition_vector
from ari_twin.learning.experiments.scripted_prior import PriorData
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
    evaluation_worlds: int = 5
    """Common evaluation worlds per test task of the final meta-test (and of SAC-200)."""
    curve_worlds: int = 1
    """Common evaluation worlds per test task of the meta-tests along the training curve."""
    validation_tasks: int = 0
    """Held-out tasks (neither training nor test) meta-tested on `curve_worlds` selection worlds at every
    curve point; > 0 keeps the policy of the best such point as the final one (early stopping)."""
    prior_worlds: int = 0
    """ARI's environments: > 0 starts every training task's replay with the scripted library's episodes on
    this many prior worlds, relabelled for the task (`scripted_prior`); 0: the agent's own data only."""
    replay_capacity: int = 10_000
    """Transitions kept per training task."""
    reward_features: bool = False
    """The encoder's context rows also hold each step's reward components, the features whose weights are the
    task (`PEARLConfig.context_features`); False: PEARL's (s, a, r, s')."""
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
        optional = ("validation_tasks", "prior_worlds")
        counts = {name: value for name, value in values.items() if type(value) is int and name not in optional}
        low = [name for name, value in counts.items() if value < 1]
        low += [f"{name} (>= 0)" for name in optional if values[name] < 0]
        if low or not self.seeds:
            raise ValueError(f"must be >= 1: {', '.join(low) or 'the number of seeds'}")
        unknown = [c for c in self.conditionings if c not in CONDITIONINGS]
        if unknown:
            raise ValueError(f"unknown conditioning(s) {unknown}; valid: {', '.join(CONDITIONINGS)}")
        if self.tasks_per_iteration > self.train_tasks:
            raise ValueError(f"tasks_per_iteration {self.tasks_per_iteration} > train_tasks {self.train_tasks}")
        if (self.pearl.reward_decoder_weight or self.pearl.encoder == "regression") and not self.reward_features:
            raise ValueError("pearl.reward_decoder_weight > 0 and pearl.encoder 'regression' need reward_features")
        features = max(self.pearl.context_features, int(self.reward_features))  # meta_train counts the env's
        dataclasses.replace(self.pearl, context_features=features).validate()


def meta_test(
    agent: PEARL,
    env: TaskConditionedEnv,
    tasks: list[Any],
    config: MetaConfig,
    seed: int,
    worlds: int,
    split: Split = "evaluation",
) -> dict:
    """D6.5's meta-test on common worlds: on each test task k adapt on exploration world k, then score the
    adapted policy and the same policy with z = 0 (the prior's mean) on the first `worlds` worlds of `split`
    ("evaluation"; "selection" for choosing among checkpoints).

    Returns returns (tasks, worlds) adapted and prior, their means, the posterior means (tasks, d) and
    per latent dimension their spread across tasks and the mean KL of the posterior to the prior. The
    env's own generator is put back afterwards: meta-tests never change the training worlds."""
    seeds = world_seeds(split, worlds)
    adapted, prior, means, kls = [], [], [], []
    unadapted = LatentPolicy(agent, np.zeros(agent.latent), action_scale(env))
    for k, task in enumerate(tasks):
        env.set_task(task)
        policy, variance = adapt(agent, env, config.exploration_steps, k, seed)
        means.append(policy.z.astype(float))
        kls.append(0.5 * (variance + policy.z**2 - 1.0 - np.log(variance)))
        adapted.append([run_episode(env, policy, s).total for s in seeds])
        prior.append([run_episode(env, unadapted, s).total for s in seeds])
    return {
        "adapted_return": float(np.mean(adapted)),
        "prior_return": float(np.mean(prior)),
        "adapted": adapted,
        "prior": prior,
        "posterior_means": np.array(means).tolist(),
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
    validation_tasks: list[Any] | None = None,
    prior: PriorData | None = None,
) -> dict:
    """Meta-train one agent; returns its meta-test curve [(iteration, env steps, metrics)], final metrics, agent.

    With `prior` (relabelled for `train_tasks`, in their order), each task's batches are drawn uniformly from
    its replay and the prior data, and a task not yet visited takes its context from the prior data.

    With `validation_tasks`, every curve point also meta-tests them on the selection worlds
    (metrics["validation_return"]); the agent of the best point is kept and scored as "final" (its
    "updates" say when it was kept), the last one's final metrics are "final_last". Validation draws from
    no training generator: the training run is the same with and without it."""
    torch.set_num_threads(1)
    rng = np.random.default_rng(seed)
    env.reset(seed=seed)
    check_spaces("PEARL", env.observation_space, env.action_space)
    obs_size, action_size = box_size(env.observation_space), box_size(env.action_space)
    features = len(getattr(env, "components", ())) if config.reward_features else 0
    if config.reward_features and not features:
        raise ValueError(f"reward_features: {type(env).__name__} names no reward components")
    pearl_config = dataclasses.replace(
        config.pearl,
        conditioning=conditioning,  # type: ignore[arg-type]
        latent=config.latent,
        context_features=features,
    )
    agent = PEARL(obs_size, action_size, pearl_config, seed=seed)
    shapes = {"obs": (obs_size,), "action": (action_size,), "reward": (), "next_obs": (obs_size,), "done": ()}
    buffers = [ReplayBuffer(config.replay_capacity, shapes) for _ in train_tasks]
    contexts = [ReplayBuffer(400, {"transition": (agent.context_width,)}) for _ in train_tasks]
    curve, env_steps, start = [], 0, time.perf_counter()
    kept, kept_score = agent, -np.inf
    for iteration in tqdm(range(config.iterations), desc=f"{conditioning} seed {seed}", leave=False):
        for task in rng.choice(len(train_tasks), config.tasks_per_iteration, replace=False):
            env.set_task(train_tasks[task])
            z_posterior = agent.prior_sample(rng)
            if contexts[task].size:
                mean, variance = agent.posterior(contexts[task].sample(config.context_size, rng)["transition"])
                z_posterior = (mean + np.sqrt(variance) * rng.standard_normal(config.latent)).astype(np.float32)
            for z in (agent.prior_sample(rng), z_posterior):
                for obs, action, reward, next_obs, done, row in rollout(agent, env, z):
                    buffers[task].add(obs=obs, action=action, reward=reward, next_obs=next_obs, done=done)
                    contexts[task].add(transition=row)
                    env_steps += 1
        prior_size = 0 if prior is None else len(prior)
        ready = [t for t in range(len(train_tasks)) if buffers[t].size + prior_size >= config.batch_size]
        losses: list[dict[str, float]] = []
        for _ in range(config.gradient_steps):
            tasks = rng.choice(ready, min(config.meta_batch, len(ready)), replace=False)
            context = torch.as_tensor(
                np.stack([_context(contexts[t], prior, t, config.context_size, rng, features) for t in tasks])
            )
            samples = [_batch(buffers[t], prior, t, config.batch_size, rng) for t in tasks]
            batch = {k: torch.as_tensor(np.stack([s[k] for s in samples])) for k in shapes}
            losses.append(agent.update(context, batch))
        training = {k: float(np.mean([step[k] for step in losses])) for k in losses[0]} if losses else {}
        training.update(alpha=agent.alpha, env_steps_per_s=env_steps / (time.perf_counter() - start))
        log_scalars(writer, "train", training, env_steps)
        if (iteration + 1) % config.eval_every == 0 or iteration + 1 == config.iterations:
            final = iteration + 1 == config.iterations
            worlds = config.evaluation_worlds if final else config.curve_worlds
            metrics = {**meta_test(agent, env, test_tasks, config, seed, worlds), "updates": agent.updates}
            if validation_tasks:
                score = meta_test(agent, env, validation_tasks, config, seed, config.curve_worlds, "selection")
                metrics["validation_return"] = score["adapted_return"]
                if score["adapted_return"] > kept_score:
                    kept, kept_score = copy.deepcopy(agent), score["adapted_return"]
            curve.append((iteration + 1, env_steps, metrics))
            returns = {
                key: metrics[key] for key in ("adapted_return", "prior_return", "validation_return") if key in metrics
            }
            log_scalars(writer, "meta_test", returns, env_steps)
    result = {"curve": curve, "final": curve[-1][2], "agent": agent}
    if validation_tasks:
        final = curve[-1][2]  # the last point's, if it is the one kept
        if kept.updates != agent.updates:
            final = {
                **meta_test(kept, env, test_tasks, config, seed, config.evaluation_worlds),
                "updates": kept.updates,
            }
        result.update(final=final, final_last=curve[-1][2], agent=kept)
    return result


def _batch(buffer: ReplayBuffer, prior: PriorData | None, task: int, size: int, rng: np.random.Generator) -> dict:
    """`size` transitions of training task `task`, uniform over its replay and the prior data relabelled for it."""
    if prior is None:
        return buffer.sample(size, rng)
    index = rng.integers(0, buffer.size + len(prior), size=size)
    own, prior_rows = (
        buffer.take(index[index < buffer.size]),
        prior.take(task, index[index >= buffer.size] - buffer.size),
    )
    return {k: np.concatenate([own[k], prior_rows[k]]) for k in own}


def _context(
    contexts: ReplayBuffer, prior: PriorData | None, task: int, size: int, rng: np.random.Generator, features: int
) -> np.ndarray:
    """`size` context rows (size, 2 S + A + 1 + features) of task `task`: its recent transitions, or before it
    has any the prior data relabelled for it."""
    if contexts.size or prior is None:
        return contexts.sample(size, rng)["transition"]
    rows = prior.take(task, rng.integers(0, len(prior), size=size))
    extra = rows["components"] if features else None
    return transition_vector(rows["obs"], rows["action"], rows["reward"], rows["next_obs"], extra)


class SACPolicy:
    """A SAC agent acting deterministically on observations (S,), optionally extended by a fixed task input."""

    def __init__(self, agent: SAC, scale: np.ndarray, task_input: np.ndarray | None = None) -> None:
        self.agent, self.scale = agent, scale
        self.task_input = np.zeros(0, np.float32) if task_input is None else np.asarray(task_input, np.float32)

    def reset(self, seed: int) -> None:
        """Nothing to reset."""

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        return self.scale * self.agent.act(np.concatenate([obs, self.task_input]), deterministic=True)


def _transitions(obs_size: int, action_size: int, capacity: int) -> ReplayBuffer:
    shapes = {"obs": (obs_size,), "action": (action_size,), "reward": (), "next_obs": (obs_size,), "done": ()}
    return ReplayBuffer(capacity, shapes)


def reference_sac(pearl: PEARLConfig, batch_size: int) -> SACConfig:
    """The SAC of the references (SAC-200, the oracle): PEARL's network widths, learning rate, discount,
    Polyak step and temperature (learned, or held at `fixed_alpha`), so a comparison differs only in what it
    names. Their critics are SAC's twin Q with Polyak targets, also where PEARL's `value_network` is on."""
    return SACConfig(
        hidden=pearl.hidden,
        batch_size=batch_size,
        learning_rate=pearl.learning_rate,
        discount=pearl.discount,
        polyak=pearl.polyak,
        fixed_alpha=pearl.fixed_alpha,
    )


def sac_200(config: MetaConfig, env: TaskConditionedEnv, tasks: list[Any], seed: int) -> list[list[float]]:
    """D6.5's SAC-200 baseline: per test task k a fresh SAC trained only on `exploration_steps` transitions
    (random actions, on exploration world k, as PEARL explores), with many gradient steps per observation;
    returns (tasks, evaluation_worlds) on the common evaluation worlds."""
    torch.set_num_threads(1)
    rng = np.random.default_rng([seed, 200])
    obs_size, action_size = box_size(env.observation_space), box_size(env.action_space)
    scale = action_scale(env)
    reward_scale = config.pearl.reward_scale
    seeds = world_seeds("evaluation", config.evaluation_worlds)
    returns = []
    for k, task in enumerate(tasks):
        env.set_task(task)
        sac_config = reference_sac(config.pearl, config.batch_size)
        agent = SAC(obs_size, action_size, sac_config, seed=seed)
        buffer = _transitions(obs_size, action_size, config.exploration_steps)
        with kept_generator(env):
            obs, _ = env.reset(seed=world_seeds("exploration", 1, base=k)[0])
            for _ in range(config.exploration_steps):
                action = rng.uniform(-1, 1, action_size)
                next_obs, reward, terminated, truncated, _ = env.step(scale * action)
                reward = reward_scale * float(reward)
                buffer.add(obs=obs, action=action, reward=reward, next_obs=next_obs, done=float(terminated))
                obs = env.reset()[0] if terminated or truncated else next_obs
        for _ in range(config.exploration_steps * config.sac_200_updates_per_observation):
            agent.update(buffer.sample(config.batch_size, rng))
        returns.append([run_episode(env, SACPolicy(agent, scale), s).total for s in seeds])
    return returns


def oracle_train(
    config: MetaConfig,
    env: TaskConditionedEnv,
    train_tasks: list[Any],
    test_tasks: list[Any],
    describe: Callable[[Any], np.ndarray],
    seed: int,
    writer: Any = None,
    evaluation_base: int = 0,
) -> dict:
    """The task-conditioned oracle: one SAC that sees the true task (`describe(task)`, (D,)) beside the
    observation, trained on the meta-training tasks with PEARL's budget (episodes per iteration, gradient
    steps, transitions per step = meta_batch x batch_size); scored on the test tasks on the common
    evaluation worlds of `evaluation_base` (run-policy's `--seed`). Returns its curve [(iteration, env steps,
    metrics)] and final metrics."""
    torch.set_num_threads(1)
    rng = np.random.default_rng([seed, 0x0AC1E])
    env.reset(seed=seed)
    check_spaces("SAC", env.observation_space, env.action_space)
    obs_size, action_size = box_size(env.observation_space), box_size(env.action_space)
    train_inputs = [describe(t).astype(np.float32) for t in train_tasks]
    test_inputs = [describe(t).astype(np.float32) for t in test_tasks]
    size = obs_size + len(train_inputs[0])
    sac_config = reference_sac(config.pearl, config.batch_size * config.meta_batch)
    agent = SAC(size, action_size, sac_config, seed=seed)
    buffer = _transitions(size, action_size, config.replay_capacity * len(train_tasks))
    scale = action_scale(env)
    curve, env_steps = [], 0
    for iteration in tqdm(range(config.iterations), desc=f"oracle seed {seed}", leave=False):
        for task in rng.choice(len(train_tasks), config.tasks_per_iteration, replace=False):
            env.set_task(train_tasks[task])
            task_input = train_inputs[task]
            for _ in range(2):  # as many episodes as PEARL collects per task (prior z, posterior z)
                obs, _ = env.reset()
                done = False
                while not done:
                    x = np.concatenate([obs, task_input])
                    action = agent.act(x)
                    obs, reward, terminated, truncated, _ = env.step(scale * action)
                    x_next = np.concatenate([obs, task_input])
                    reward = config.pearl.reward_scale * float(reward)
                    buffer.add(obs=x, action=action, reward=reward, next_obs=x_next, done=float(terminated))
                    done, env_steps = terminated or truncated, env_steps + 1
        losses = [agent.update(buffer.sample(sac_config.batch_size, rng)) for _ in range(config.gradient_steps)]
        log_scalars(writer, "train", {k: float(np.mean([step[k] for step in losses])) for k in losses[0]}, env_steps)
        if (iteration + 1) % config.eval_every == 0 or iteration + 1 == config.iterations:
            final = iteration + 1 == config.iterations
            count = config.evaluation_worlds if final else config.curve_worlds
            seeds, returns = world_seeds("evaluation", count, base=evaluation_base), []
            for task, task_input in zip(test_tasks, test_inputs):
                env.set_task(task)
                policy = SACPolicy(agent, scale, task_input)
                returns.append([run_episode(env, policy, s).total for s in seeds])
            mean_return = float(np.mean(returns))
            curve.append(
                (iteration + 1, env_steps, {"returns": returns, "mean_return": mean_return, "updates": agent.updates})
            )
            log_scalars(writer, "meta_test", {"oracle_return": mean_return}, env_steps)
    return {"curve": curve, "final": curve[-1][2]}
