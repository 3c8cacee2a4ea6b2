"""Validate PEARL, RBF-PEARL and the parameter-matched PEARL on the point robot's half-circle goals.

Run: `python -m learning.experiments.pearl_point_robot [--iterations 40 --seeds 0,1 --out results/pearl_point_robot]`.
Meta-training: each iteration collects, for 5 training tasks, one episode with z from the prior and one
with z from the posterior of that task's recent transitions, then takes 50 gradient steps on
meta-batches of 10 tasks (64 context transitions, 64 RL transitions each). Meta-test on held-out goals, as D6.5
describes: explore 200 steps with z drawn from the prior, take z as the mean of the posterior means of
that context, record one evaluation episode; compare with the same policy given z from the prior.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch
from tqdm import tqdm

from learning.envs.point_robot import EPISODE_STEPS, MAX_STEP, PointRobotEnv, sample_goal_angles
from learning.experiments.configs import resolve_config
from learning.experiments.plotting import new_axes, save_figure
from learning.experiments.runner import run_jobs
from learning.experiments.tensorboard import run_writer
from learning.rl.pearl import PEARL, PEARLConfig
from learning.rl.replay import ReplayBuffer
from learning.rl.sac import SAC, SACConfig
from learning.rl.spaces import check_spaces
from sim.atomic import atomic_output

CONDITIONINGS = ("pearl", "rbf", "matched")


@dataclass(frozen=True, kw_only=True)
class MetaConfig:
    """The meta-training and meta-test budget."""

    iterations: int = 40
    gradient_steps: int = 50
    train_tasks: int = 40
    test_tasks: int = 10
    tasks_per_iteration: int = 5
    meta_batch: int = 10
    context_size: int = 64
    batch_size: int = 64
    exploration_steps: int = 200  # meta-test exploration with z from the prior
    latent: int = 5
    seeds: tuple[int, ...] = (0, 1)
    conditionings: tuple[str, ...] = CONDITIONINGS
    workers: int = 2
    ray_address: str | None = None  # run the jobs on a Ray cluster ("local" starts one here) instead
    pearl: PEARLConfig = field(default_factory=PEARLConfig)


def _transition(obs, action, reward, next_obs) -> np.ndarray:
    return np.concatenate([obs, action, [reward], next_obs]).astype(np.float32)


def rollout(agent: PEARL, env: PointRobotEnv, z: np.ndarray, deterministic: bool = False) -> list[tuple]:
    """One episode with a fixed z: list of (obs, action in [-1, 1], reward, next_obs, done)."""
    obs, _ = env.reset()
    steps = []
    for _ in range(EPISODE_STEPS):
        action = agent.act(obs, z, deterministic)
        next_obs, reward, _, truncated, _ = env.step(MAX_STEP * action)
        steps.append((obs, action, reward, next_obs, 0.0))
        obs = next_obs
        if truncated:
            break
    return steps


def meta_test(agent: PEARL, angles: np.ndarray, config: MetaConfig, rng: np.random.Generator) -> dict[str, float]:
    """Mean final-step return over test tasks: adapted (posterior) and from the prior."""
    env = PointRobotEnv()
    adapted, prior = [], []
    for angle in angles:
        env.set_task(float(angle))
        context = []
        while len(context) < config.exploration_steps:
            for obs, action, reward, next_obs, _ in rollout(agent, env, agent.prior_sample(rng)):
                context.append(_transition(obs, action, reward, next_obs))
        mean, _ = agent.posterior(np.array(context[: config.exploration_steps]))
        adapted.append(sum(step[2] for step in rollout(agent, env, mean, deterministic=True)))
        prior.append(sum(step[2] for step in rollout(agent, env, agent.prior_sample(rng), deterministic=True)))
    return {"adapted_return": float(np.mean(adapted)), "prior_return": float(np.mean(prior))}


def meta_train(config: MetaConfig, conditioning: str, seed: int, out: Path | None = None) -> dict:
    """Meta-train one agent; returns its meta-test curve and final meta-test (TensorBoard under out)."""
    torch.set_num_threads(1)
    writer = run_writer(out, f"{conditioning}_seed{seed}") if out is not None else None
    rng = np.random.default_rng(seed)
    train_angles = sample_goal_angles(np.random.default_rng(1000), config.train_tasks)
    test_angles = sample_goal_angles(np.random.default_rng(2000), config.test_tasks)
    pearl_config = dataclasses.replace(config.pearl, conditioning=conditioning, latent=config.latent)  # type: ignore[arg-type]
    agent = PEARL(2, 2, pearl_config, seed=seed)
    env = PointRobotEnv()
    check_spaces("PEARL", env.observation_space, env.action_space)
    shapes = {"obs": (2,), "action": (2,), "reward": (), "next_obs": (2,), "done": ()}
    buffers = [ReplayBuffer(10_000, shapes) for _ in train_angles]
    contexts = [ReplayBuffer(400, {"transition": (7,)}) for _ in train_angles]  # recent data, for the encoder
    curve = []
    for iteration in tqdm(range(config.iterations), desc=f"{conditioning} seed {seed}", leave=False):
        for task in rng.choice(len(train_angles), config.tasks_per_iteration, replace=False):
            env.set_task(float(train_angles[task]))
            z_posterior = agent.prior_sample(rng)
            if contexts[task].size:
                mean, variance = agent.posterior(contexts[task].sample(config.context_size, rng)["transition"])
                z_posterior = (mean + np.sqrt(variance) * rng.standard_normal(config.latent)).astype(np.float32)
            for z in (agent.prior_sample(rng), z_posterior):
                for obs, action, reward, next_obs, done in rollout(agent, env, z):
                    buffers[task].add(obs=obs, action=action, reward=reward, next_obs=next_obs, done=done)
                    contexts[task].add(transition=_transition(obs, action, reward, next_obs))
        ready = [t for t in range(len(train_angles)) if buffers[t].size >= EPISODE_STEPS]
        for _ in range(config.gradient_steps):
            tasks = rng.choice(ready, min(config.meta_batch, len(ready)), replace=False)
            context = torch.as_tensor(
                np.stack([contexts[t].sample(config.context_size, rng)["transition"] for t in tasks])
            )
            samples = [buffers[t].sample(config.batch_size, rng) for t in tasks]
            batch = {k: torch.as_tensor(np.stack([s[k] for s in samples])) for k in shapes}
            agent.update(context, batch)
        if (iteration + 1) % 10 == 0 or iteration + 1 == config.iterations:
            curve.append((iteration + 1, meta_test(agent, test_angles, config, np.random.default_rng(seed + 7))))
            if writer is not None:
                for key, value in curve[-1][1].items():
                    writer.add_scalar(f"meta_test/{key}", value, iteration + 1)
    if writer is not None:
        writer.close()
    return {"curve": curve, "final": curve[-1][1]}


def sac_200(config: MetaConfig, seed: int, updates_per_observation: int = 10) -> float:
    """D6.5's SAC-200 baseline: per test task a fresh SAC trained only on 200 exploration steps
    (random actions), with many gradient steps per observation; mean return of one episode per task."""
    torch.set_num_threads(1)
    rng = np.random.default_rng(seed)
    env = PointRobotEnv()
    returns = []
    for angle in sample_goal_angles(np.random.default_rng(2000), config.test_tasks):
        env.set_task(float(angle))
        agent = SAC(2, 2, SACConfig(hidden=config.pearl.hidden, batch_size=config.batch_size), seed=seed)
        buffer = ReplayBuffer(
            config.exploration_steps, {"obs": (2,), "action": (2,), "reward": (), "next_obs": (2,), "done": ()}
        )
        obs, _ = env.reset()
        for _ in range(config.exploration_steps):
            action = rng.uniform(-1, 1, 2)
            next_obs, reward, _, truncated, _ = env.step(MAX_STEP * action)
            buffer.add(obs=obs, action=action, reward=config.pearl.reward_scale * reward, next_obs=next_obs, done=0.0)
            obs = env.reset()[0] if truncated else next_obs
        for _ in range(config.exploration_steps * updates_per_observation):
            agent.update(buffer.sample(config.batch_size, rng))
        obs, _ = env.reset()
        total = 0.0
        for _ in range(EPISODE_STEPS):
            obs, reward, _, _, _ = env.step(MAX_STEP * agent.act(obs, deterministic=True))
            total += reward
        returns.append(total)
    return float(np.mean(returns))


def _job(args: tuple[MetaConfig, str, int, Path]) -> tuple[str, int, dict]:
    config, conditioning, seed, out = args
    return conditioning, seed, meta_train(config, conditioning, seed, out)


def main() -> None:
    """Command line: meta-train every conditioning and seed in parallel processes; write results and a plot."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--config", type=Path, default=None, help="JSON config file (flags override it)")
    parser.add_argument("--iterations", type=int)
    parser.add_argument("--seeds", help="comma-separated seeds")
    parser.add_argument("--workers", type=int)
    parser.add_argument("--ray", default=None, metavar="ADDRESS", help='run on a Ray cluster ("local": start one)')
    parser.add_argument("--out", type=Path, default=Path("results/pearl_point_robot"))
    parser.add_argument("--sac-200-only", action="store_true", help="run only the SAC-200 baseline")
    args = parser.parse_args()
    overrides = {
        "iterations": args.iterations,
        "workers": args.workers,
        "ray_address": args.ray,
        "seeds": tuple(int(s) for s in args.seeds.split(",")) if args.seeds else None,
    }
    config = resolve_config(MetaConfig, args.config, overrides)
    seeds = ",".join(str(s) for s in config.seeds)
    if args.sac_200_only:
        baseline = {
            "sac_200_return": {s: sac_200(config, s) for s in config.seeds},
            "command": f"python -m learning.experiments.pearl_point_robot --sac-200-only --seeds {seeds}",
        }
        with atomic_output(args.out / "sac_200.json") as tmp:
            tmp.write_text(json.dumps(baseline, indent=2))
        print(f"SAC-200: {baseline['sac_200_return']}")
        return
    args.out.mkdir(parents=True, exist_ok=True)
    with atomic_output(args.out / "config.json") as tmp:
        tmp.write_text(json.dumps(dataclasses.asdict(config), indent=2))
    jobs = [(config, c, s, args.out) for c in config.conditionings for s in config.seeds]
    runs_done = run_jobs(_job, jobs, config.workers, config.ray_address)
    results = list(tqdm(runs_done, total=len(jobs), desc="meta-training", unit="run"))
    runs = {c: {s: r for cc, s, r in results if cc == c} for c in config.conditionings}
    summary = {
        c: {
            "adapted_return": float(np.mean([r["final"]["adapted_return"] for r in runs[c].values()])),
            "prior_return": float(np.mean([r["final"]["prior_return"] for r in runs[c].values()])),
        }
        for c in config.conditionings
    }
    summary["command"] = (
        f"python -m learning.experiments.pearl_point_robot --iterations {config.iterations} --seeds {seeds}"
    )
    with atomic_output(args.out / "results.json") as tmp:
        tmp.write_text(json.dumps({"summary": summary, "runs": runs}, indent=2))
    _plot(runs, args.out / "meta_test.png")
    for c in config.conditionings:
        print(f"{c:8s} adapted {summary[c]['adapted_return']:.2f}  prior {summary[c]['prior_return']:.2f}")


def _plot(runs: dict, path: Path) -> None:
    fig, ax = new_axes(7, 4)
    for (name, seeds), colour in zip(runs.items(), ("tab:blue", "tab:green", "tab:orange")):
        for k, run in enumerate(seeds.values()):
            iterations = [i for i, _ in run["curve"]]
            ax.plot(
                iterations,
                [m["adapted_return"] for _, m in run["curve"]],
                color=colour,
                label=f"{name} adapted" if k == 0 else None,
            )
            ax.plot(
                iterations,
                [m["prior_return"] for _, m in run["curve"]],
                color=colour,
                ls=":",
                label=f"{name} prior z" if k == 0 else None,
            )
    ax.set_xlabel("meta-training iteration")
    ax.set_ylabel("meta-test return (held-out goals)")
    ax.set_title("Point robot, half-circle goals: after 200 exploration steps vs z from the prior")
    ax.legend(fontsize=8)
    save_figure(fig, path)


if __name__ == "__main__":
    main()
