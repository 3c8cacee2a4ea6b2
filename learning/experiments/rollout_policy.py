"""A policy learned from the planner's rollouts: one step of approximate policy iteration on the script.

`python -m ari_twin.learning.experiments.rollout_policy --out results/rollout_policy` asks whether the headroom
the planning oracle finds above the best fixed script (`planning_oracle`) can be had without the simulator.
The planner (`evaluation.planner`) runs on `train_worlds` training worlds of the task (seeds drawn from a
generator of `seed`, apart from every evaluation split); at each of its decisions the return of every candidate
correction is known. A network maps ARI's observation and the fraction of the episode gone to each candidate's
advantage over the script (K - 1,), fitted by least squares (rollout-based policy iteration: Lagoudakis and
Parr 2003, ICML; Bertsekas 2019, Reinforcement Learning and Optimal Control, ch. 5). The learned policy holds,
every `replan_every` steps, the candidate of highest predicted advantage if it exceeds a margin, else the
script's own action. The margin is chosen on the selection worlds; the policy is then scored on run-policy's
worlds of `eval_seed` beside still and the best fixed script, paired by world.
The rollouts are kept per world in `rollouts/` (a rerun resumes); writes results.json.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from tqdm import tqdm

from ari_twin.base.atomic import atomic_output
from ari_twin.learning.evaluation.episodes import Policy, run_episode, world_seeds
from ari_twin.learning.evaluation.planner import BASE_CANDIDATE, RolloutPlanner, corrected
from ari_twin.learning.evaluation.policies import reference_policy
from ari_twin.learning.evaluation.statistics import paired_comparison
from ari_twin.learning.experiments.entry import experiment_parser, parse_config, start_run
from ari_twin.learning.experiments.planning_oracle import RUN_POLICY_REFERENCES, PlanningSetup, returns_of
from ari_twin.learning.experiments.runner import run_jobs
from ari_twin.learning.rl.networks import built_with, mlp

TRAINING_WORLDS_ENTROPY = 0x7A11_0005  # the training worlds' own stream, beside episodes.SPLIT_ENTROPY's
Decisions = tuple[np.ndarray, np.ndarray]  # one episode's features (D, S + 1) and advantages (D, K - 1)


@dataclass(frozen=True, kw_only=True)
class RolloutPolicyConfig(PlanningSetup):
    """The planning setup, the data, the network and its fit, the worlds that choose and score."""

    seed: int = 0
    """Seed of the training worlds and of the network's initialisation and batches."""
    train_worlds: int = 200
    """Planner episodes whose decisions are the training data."""
    held_out: float = 0.1
    """Fraction of the training worlds kept out of the fit to choose its epoch and report its error."""
    hidden: tuple[int, ...] = (256, 256)
    """Hidden layers of the advantage network."""
    epochs: int = 200
    """Passes over the training decisions."""
    batch_size: int = 256
    """Decisions per gradient step."""
    learning_rate: float = 1e-3
    """Adam's step size."""
    weight_decay: float = 1e-4
    """Adam's L2 penalty on the weights."""
    margins: tuple[float, ...] = (0.0, 0.25, 0.5, 1.0, 2.0)
    """Predicted advantages a correction must exceed to replace the script's action; the best on the
    selection worlds is kept."""
    selection_worlds: int = 20
    """Selection worlds on which the margin is chosen."""
    eval_seed: int = 7
    """run-policy's --seed: the worlds of the final score."""
    episodes: int = 20
    """Evaluation worlds of the final score."""

    def validate(self) -> None:
        """The setup's checks, then the data, fit and worlds; ValueError naming the first bad field."""
        super().validate()
        if self.train_worlds < 2 or not 0.0 < self.held_out < 1.0 or round(self.train_worlds * self.held_out) < 1:
            raise ValueError("train_worlds must be >= 2 and held_out in (0, 1) must keep at least one world out")
        if self.selection_worlds < 2 or self.episodes < 2:
            raise ValueError("selection_worlds and episodes must be >= 2")
        if not self.margins or len(self.candidates()) < 2:
            raise ValueError("margins need a value, and candidates one besides the script")
        if self.epochs < 1 or self.batch_size < 1 or self.learning_rate <= 0 or self.weight_decay < 0:
            raise ValueError("epochs and batch_size must be >= 1, learning_rate > 0, weight_decay >= 0")

    def training_worlds(self) -> list[int]:
        """The world seeds of the planner's training episodes."""
        state = np.random.SeedSequence([TRAINING_WORLDS_ENTROPY, self.seed]).generate_state(self.train_worlds)
        return [int(s) for s in state]


def features(obs: np.ndarray, step: int, episode_steps: int) -> np.ndarray:
    """The network's input (S + 1,): the observation and the fraction of the episode gone."""
    return np.append(np.asarray(obs, np.float32), np.float32(step / episode_steps))


def load_decisions(path: Path) -> Decisions:
    """The features and advantages `collect_world` wrote."""
    with np.load(path) as data:
        return data["x"], data["y"]


def collect_world(args: tuple[RolloutPolicyConfig, int, Path]) -> Path:
    """One planner episode on training world `world`: its decisions' features (D, S + 1) and advantages over
    the script (D, K - 1) in `folder`/world_SEED.npz, written once."""
    config, world, folder = args
    path = folder / f"world_{world}.npz"
    if path.is_file():
        return path
    env = config.make_env()
    base = reference_policy(env, "best-fixed", config.family)
    planner = RolloutPlanner(env, base, config.candidates(), config.replan_every)
    run_episode(env, planner, world)
    steps = env.config.episode_steps
    x = np.array([features(obs, step, steps) for step, obs, _ in planner.decisions])
    y = np.array([values[1:] - values[0] for _, _, values in planner.decisions], np.float32)
    with atomic_output(path) as tmp, tmp.open("wb") as handle:
        np.savez(handle, x=x, y=y)
    return path


@dataclass
class AdvantageModel:
    """The fitted network and its input and output scaling: features (N, F) -> advantages (N, K - 1)."""

    network: torch.nn.Module
    mean: np.ndarray
    std: np.ndarray
    scale: float

    def __call__(self, x: np.ndarray) -> np.ndarray:
        inputs = torch.as_tensor((np.atleast_2d(x) - self.mean) / self.std, dtype=torch.float32)
        with torch.no_grad():
            return self.network(inputs).numpy() * self.scale


def fit(config: RolloutPolicyConfig, train: list[Decisions], held_out: list[Decisions]) -> tuple[AdvantageModel, dict]:
    """Least squares of the advantages on the features (Adam, minibatches); the epoch with the lowest held-out
    error is kept. Returns the model and {"held_out_mse", "held_out_r2" (K - 1,), "choice_agreement", "epoch"}."""
    x, y = (np.concatenate(parts) for parts in zip(*train, strict=True))
    xv, yv = (np.concatenate(parts) for parts in zip(*held_out, strict=True))
    mean, std = x.mean(0), x.std(0)
    std = np.where(std > 1e-3, std, 1.0)  # a feature constant in the data is left unscaled
    scale = float(y.std()) + 1e-6
    generator = torch.Generator().manual_seed(config.seed)
    network = built_with(generator, lambda: mlp(x.shape[1], config.hidden, y.shape[1]))
    model = AdvantageModel(network, mean, std, scale)
    optimiser = torch.optim.Adam(network.parameters(), config.learning_rate, weight_decay=config.weight_decay)
    inputs = torch.as_tensor((x - mean) / std, dtype=torch.float32)
    targets = torch.as_tensor(y / scale, dtype=torch.float32)
    best = (np.inf, 0, {k: v.clone() for k, v in network.state_dict().items()})
    for epoch in tqdm(range(1, config.epochs + 1), desc="fit"):
        order = torch.randperm(len(inputs), generator=generator)
        for start in range(0, len(order), config.batch_size):
            batch = order[start : start + config.batch_size]
            loss = torch.mean((network(inputs[batch]) - targets[batch]) ** 2)
            optimiser.zero_grad()
            loss.backward()
            optimiser.step()
        error = float(np.mean((model(xv) - yv) ** 2))
        if error < best[0]:
            best = (error, epoch, {k: v.clone() for k, v in network.state_dict().items()})
    network.load_state_dict(best[2])
    predicted = model(xv)
    r2 = 1.0 - ((predicted - yv) ** 2).sum(0) / np.maximum(((yv - yv.mean(0)) ** 2).sum(0), 1e-12)
    chosen = np.argmax(np.c_[np.zeros(len(yv)), predicted], 1) == np.argmax(np.c_[np.zeros(len(yv)), yv], 1)
    report = {
        "decisions": [len(x), len(xv)],
        "held_out_mse": best[0],
        "held_out_r2": r2.tolist(),
        "choice_agreement": float(chosen.mean()),
        "epoch": best[1],
    }
    return model, report


class AdvantagePolicy:
    """The script, with the correction of highest predicted advantage over it held every `replan_every` steps
    where that advantage exceeds `margin` (module docstring)."""

    def __init__(
        self, model: AdvantageModel, base: Policy, config: RolloutPolicyConfig, episode_steps: int, margin: float
    ) -> None:
        self.model, self.base, self.margin, self.episode_steps = model, base, margin, episode_steps
        self.candidates, self.replan_every = config.candidates(), config.replan_every
        self.choice, self.steps = BASE_CANDIDATE, 0

    def reset(self, seed: int) -> None:
        """Start an episode: the base starts too, the first step chooses."""
        self.base.reset(seed)
        self.choice, self.steps = BASE_CANDIDATE, 0

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        if self.steps % self.replan_every == 0:
            advantages = self.model(features(obs, self.steps, self.episode_steps))[0]
            best = int(np.argmax(advantages))
            self.choice = self.candidates[best + 1] if advantages[best] > self.margin else BASE_CANDIDATE
        self.steps += 1
        return corrected(self.base(obs), self.choice)


def main() -> None:
    """Command line: collect (resuming), fit, choose the margin, score; results.json."""
    parser = experiment_parser(__doc__, Path("results/rollout_policy"), RolloutPolicyConfig)
    args, config = parse_config(parser, RolloutPolicyConfig)
    command = start_run(args.out, config)
    folder = args.out / "rollouts"
    folder.mkdir(parents=True, exist_ok=True)
    jobs = [(config, world, folder) for world in config.training_worlds()]
    list(tqdm(run_jobs(collect_world, jobs, config.workers), total=len(jobs), desc="planner episodes"))
    data = [load_decisions(folder / f"world_{world}.npz") for world in config.training_worlds()]
    cut = len(data) - round(len(data) * config.held_out)
    torch.set_num_threads(1)
    model, report = fit(config, data[:cut], data[cut:])
    env = config.make_env()
    base = reference_policy(env, "best-fixed", config.family)
    steps = env.config.episode_steps
    selection = world_seeds("selection", config.selection_worlds)
    script_selection = returns_of(env, base, selection)
    by_margin = {
        margin: float(returns_of(env, AdvantagePolicy(model, base, config, steps, margin), selection).mean())
        for margin in tqdm(config.margins, desc="margins")
    }
    margin = max(by_margin, key=lambda m: by_margin[m])
    worlds = world_seeds("evaluation", config.episodes, base=config.eval_seed)
    learned = returns_of(env, AdvantagePolicy(model, base, config, steps, margin), worlds)
    references = {
        name: returns_of(env, reference_policy(env, name, config.family), worlds) for name in RUN_POLICY_REFERENCES
    }
    results = {
        "command": command,
        "fit": report,
        "selection": {"script": float(script_selection.mean()), "by_margin": {str(m): v for m, v in by_margin.items()}},
        "margin": margin,
        "evaluation": {
            "learned": learned.tolist(),
            **{name: r.tolist() for name, r in references.items()},
            "learned_return": float(learned.mean()),
            **{f"{name}_return": float(r.mean()) for name, r in references.items()},
            "comparisons": {f"learned > {name}": paired_comparison(learned, r) for name, r in references.items()},
        },
    }
    with atomic_output(args.out / "results.json") as tmp:
        tmp.write_text(json.dumps(results, indent=1))
    script = float(references["best-fixed"].mean())
    print(f"margin {margin}: learned {learned.mean():.2f}, best fixed script {script:.2f}; fit {json.dumps(report)}")


if __name__ == "__main__":
    main()
