"""Validate our SAC on gymnasium's Pendulum-v1, and compare it with Stable-Baselines3's SAC on the same budget.

Run: `python -m ari_twin.learning.experiments.sac_pendulum [--steps 20000 --seeds 0,1,2 --out results/sac_pendulum]`.
Both agents: 2 x 256 networks, learning rate 3e-4, batch 256, 1,000 random steps first, one update per
step, automatic entropy tuning. Evaluation: 5 deterministic episodes every 2,000 steps. Writes the
config, the evaluation curves, the final returns and wall times, and a plot. SB3 is optional
(`pip install stable-baselines3`); without it only our SAC runs.
"""

from __future__ import annotations

import dataclasses
import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from tqdm import tqdm

from ari_twin.base.atomic import atomic_output
from ari_twin.learning.experiments.entry import experiment_parser, parse_config, start_run
from ari_twin.learning.experiments.plotting import new_axes, save_figure
from ari_twin.learning.experiments.runner import run_jobs
from ari_twin.learning.experiments.tensorboard import log_scalars, run_writer
from ari_twin.learning.rl.replay import ReplayBuffer
from ari_twin.learning.rl.sac import SAC, SACConfig
from ari_twin.learning.rl.spaces import check_spaces


@dataclass(frozen=True, kw_only=True)
class PendulumConfig:
    """The validation run."""

    steps: int = 20_000
    """Environment steps per seed."""
    seeds: tuple[int, ...] = (0, 1, 2)
    """Training seeds."""
    random_steps: int = 1000
    """Uniformly random actions before the first update."""
    eval_every: int = 2000
    """Environment steps between evaluations."""
    eval_episodes: int = 5
    """Deterministic episodes per evaluation."""
    workers: int = 1
    """Seeds run in parallel processes."""
    sac: SACConfig = dataclasses.field(default_factory=SACConfig)
    """The agent's hyperparameters."""

    def validate(self) -> None:
        """Raise ValueError on budgets below 1 or no seeds."""
        if min(self.steps, self.eval_every, self.eval_episodes, self.workers) < 1 or self.random_steps < 0:
            raise ValueError("steps, eval_every, eval_episodes and workers must be >= 1, random_steps >= 0")
        if not self.seeds:
            raise ValueError("give at least one seed")
        self.sac.validate()


def evaluate(policy, seed: int, episodes: int) -> float:
    """Mean return of deterministic episodes; policy maps an observation to an action in [-2, 2]."""
    env = gym.make("Pendulum-v1")
    returns = []
    for k in range(episodes):
        obs, _ = env.reset(seed=10_000 + seed * 100 + k)
        total, done = 0.0, False
        while not done:
            obs, reward, terminated, truncated, _ = env.step(policy(obs))
            total += float(reward)
            done = terminated or truncated
        returns.append(total)
    return float(np.mean(returns))


def train_ours(config: PendulumConfig, seed: int, out: Path | None = None) -> dict:
    """Our SAC on Pendulum-v1: evaluation curve, final return, wall time, updates/s; TensorBoard under out."""
    torch.set_num_threads(1)
    writer = run_writer(out, f"ours_seed{seed}") if out is not None else None
    env = gym.make("Pendulum-v1")
    check_spaces("SAC", env.observation_space, env.action_space)
    agent = SAC(3, 1, config.sac, seed=seed)
    rng = np.random.default_rng(seed)
    buffer = ReplayBuffer(config.steps, {"obs": (3,), "action": (1,), "reward": (), "next_obs": (3,), "done": ()})
    obs, _ = env.reset(seed=seed)
    curve, update_time, losses = [], 0.0, {}
    start = time.perf_counter()
    for step in tqdm(range(1, config.steps + 1), desc=f"SAC seed {seed}", unit="step", leave=False):
        action = rng.uniform(-1, 1, 1) if step <= config.random_steps else agent.act(obs)
        next_obs, reward, terminated, truncated, _ = env.step(2.0 * action)
        buffer.add(obs=obs, action=action, reward=float(reward), next_obs=next_obs, done=float(terminated))
        obs = next_obs
        if terminated or truncated:
            obs, _ = env.reset()
        if step > config.random_steps:
            t = time.perf_counter()
            losses = agent.update(buffer.sample(config.sac.batch_size, rng))
            update_time += time.perf_counter() - t
        if step % config.eval_every == 0 or step == config.steps:
            curve.append((step, evaluate(lambda o: 2.0 * agent.act(o, deterministic=True), seed, config.eval_episodes)))
            log_scalars(writer, "evaluation", {"return": curve[-1][1]}, step)
            training = {**losses, "alpha": agent.alpha, "env_steps_per_s": step / (time.perf_counter() - start)}
            log_scalars(writer, "train", training, step)
    if writer is not None:
        writer.close()
    return {
        "curve": curve,
        "final_return": curve[-1][1],
        "wall_s": time.perf_counter() - start,
        "updates_per_s": agent.updates / max(update_time, 1e-9),
    }


def train_sb3(config: PendulumConfig, seed: int) -> dict | None:
    """Stable-Baselines3's SAC with the same budget and sizes, or None if SB3 is not installed."""
    try:
        from stable_baselines3 import SAC as SB3SAC
        from stable_baselines3.common.callbacks import BaseCallback
    except ImportError:
        return None
    torch.set_num_threads(1)
    curve: list[tuple[int, float]] = []

    class Evaluate(BaseCallback):
        def _on_step(self) -> bool:
            if self.num_timesteps % config.eval_every == 0 or self.num_timesteps == config.steps:
                policy = lambda o: model.predict(o, deterministic=True)[0]  # noqa: E731
                curve.append((self.num_timesteps, evaluate(policy, seed, config.eval_episodes)))
            return True

    c = config.sac
    model = SB3SAC(
        "MlpPolicy",
        gym.make("Pendulum-v1"),
        learning_rate=c.learning_rate,
        buffer_size=config.steps,
        learning_starts=config.random_steps,
        batch_size=c.batch_size,
        tau=c.polyak,
        gamma=c.discount,
        train_freq=1,
        gradient_steps=1,
        ent_coef="auto",
        policy_kwargs={"net_arch": list(c.hidden)},
        seed=seed,
        device="cpu",
        verbose=0,
    )
    start = time.perf_counter()
    model.learn(total_timesteps=config.steps, callback=Evaluate())
    wall = time.perf_counter() - start
    return {"curve": curve, "final_return": curve[-1][1], "wall_s": wall}


def _ours_job(args: tuple[PendulumConfig, int, Path]) -> tuple[int, dict]:
    config, seed, out = args
    return seed, train_ours(config, seed, out)


def _sb3_job(args: tuple[PendulumConfig, int, Path]) -> tuple[int, dict | None]:
    config, seed, _ = args
    return seed, train_sb3(config, seed)


def main() -> None:
    """Command line: train both, write results."""
    parser = experiment_parser(__doc__, Path("results/sac_pendulum"), PendulumConfig)
    args, config = parse_config(parser, PendulumConfig)
    command = start_run(args.out, config)
    jobs = [(config, s, args.out) for s in config.seeds]
    results = {"ours": dict(run_jobs(_ours_job, jobs, config.workers))}
    sb3 = dict(run_jobs(_sb3_job, jobs, config.workers))
    if all(v is not None for v in sb3.values()):
        results["sb3"] = sb3
    summary: dict[str, Any] = {
        name: {
            "final_returns": [r["final_return"] for r in runs.values()],
            "mean_final_return": float(np.mean([r["final_return"] for r in runs.values()])),
            "mean_wall_s": float(np.mean([r["wall_s"] for r in runs.values()])),
        }
        for name, runs in results.items()
    }
    summary["ours"]["updates_per_s"] = float(np.mean([r["updates_per_s"] for r in results["ours"].values()]))
    summary["command"] = command
    with atomic_output(args.out / "results.json") as tmp:
        tmp.write_text(json.dumps({"summary": summary, "runs": results}, indent=2))
    _plot(results, args.out / "curves.png")
    for name in results:
        print(f"{name}: final returns {summary[name]['final_returns']}, mean {summary[name]['mean_final_return']:.1f}")


def _plot(results: dict, path: Path) -> None:
    fig, ax = new_axes(7, 4)
    for (name, runs), colour in zip(results.items(), ("tab:blue", "tab:orange")):
        for k, run in enumerate(runs.values()):
            steps, returns = zip(*run["curve"])
            ax.plot(steps, returns, color=colour, alpha=0.8, label=name if k == 0 else None)
    ax.axhline(-250, color="grey", ls=":", label="target -250")
    ax.set_xlabel("environment steps")
    ax.set_ylabel("evaluation return (5 episodes)")
    ax.set_title("SAC on Pendulum-v1 (one line per seed)")
    ax.legend()
    save_figure(fig, path)


if __name__ == "__main__":
    main()
