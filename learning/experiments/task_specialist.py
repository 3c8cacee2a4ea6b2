"""A single-task specialist: the oracle's SAC with a whole meta-training budget spent on one task.

`python -m ari_twin.learning.experiments.task_specialist --out results/task_specialist` (defaults:
nav-convex-residual, run-policy's default task `convex-seed:0`, the 20 evaluation worlds of `--seed 7`,
training seeds 0-1). `ari-twin run-policy CHECKPOINT --seed S` is judged against `--scripted still` and
`--scripted best-fixed` on one task; a meta-policy must serve every task of its family with the same
budget. A SAC that sees the task (`meta_rl.oracle_train`) and trains on that task alone, for as many
episodes (240,000 steps) and updates (20,000) as a meta-training run, is the ceiling a meta-policy's score
there can be held to at this budget. Its evaluation episodes and the references' are on the same worlds
as run-policy's. Writes `results.json`: per training seed the curve and the final returns, the
references' returns, and paired comparisons over the worlds (the specialist's mean over its seeds per world).
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ari_twin.base.atomic import atomic_output
from ari_twin.learning.envs import ari_env_class
from ari_twin.learning.envs.reward_families import Task, parse_task_spec
from ari_twin.learning.envs.twin_env import TwinEnv
from ari_twin.learning.evaluation.episodes import run_episode, world_seeds
from ari_twin.learning.evaluation.policies import reference_policy
from ari_twin.learning.evaluation.statistics import paired_comparison
from ari_twin.learning.experiments import meta_rl
from ari_twin.learning.experiments.entry import experiment_parser, parse_config, start_run
from ari_twin.learning.experiments.families import FAMILIES, reference_family
from ari_twin.learning.experiments.meta_social import SocialMetaConfig, describer
from ari_twin.learning.experiments.runner import run_jobs

REFERENCES = ("still", "best-fixed")
COPIES = 3  # the task is listed this many times, so each iteration runs PEARL's 3 tasks x 2 episodes on it


def _budget() -> meta_rl.MetaConfig:
    """meta_social's budget, every transition kept (COPIES x 80,000 >= 240,000 steps)."""
    return dataclasses.replace(SocialMetaConfig().meta, replay_capacity=80_000, seeds=(0, 1))


@dataclass(frozen=True, kw_only=True)
class SpecialistConfig:
    """The family, the task, the worlds and the budget."""

    family: str = "nav-convex-residual"
    """The reward family (families.FAMILIES) whose env the specialist acts in."""
    task: str = "convex-seed:0"
    """The task, as `ari-twin run-policy --task` takes it (its default: the family's first seeded task)."""
    seed: int = 7
    """run-policy's --seed: which evaluation worlds score the specialist and the references."""
    episodes: int = 20
    """Evaluation worlds (episodes) of the final score."""
    episode_steps: int | None = None
    """Steps per episode; None: the environment's (200)."""
    meta: meta_rl.MetaConfig = field(default_factory=_budget)
    """The budget (iterations, gradient_steps, tasks_per_iteration, batch sizes, replay) and the training seeds."""

    def validate(self) -> None:
        """Raise ValueError on an unknown family, a bad task spec or too few episodes, before any training."""
        if self.family not in FAMILIES:
            raise ValueError(f"unknown family '{self.family}'; valid: {', '.join(FAMILIES)}")
        if self.episodes < 2 or (self.episode_steps is not None and self.episode_steps < 1):
            raise ValueError(f"episodes must be >= 2 and episode_steps >= 1, got {self.episodes}, {self.episode_steps}")
        self.parsed_task()
        self.meta.validate()

    def parsed_task(self) -> Task:
        """The task of `task` for the family's environment."""
        return parse_task_spec(self.task, len(ari_env_class(FAMILIES[self.family].env).components))

    def make_env(self, family: str) -> TwinEnv:
        """`family`'s environment on the task, with `episode_steps`."""
        options = {} if self.episode_steps is None else {"episode_steps": self.episode_steps}
        return FAMILIES[family].make_env(task=self.parsed_task(), **options)


def train_specialist(config: SpecialistConfig, seed: int) -> dict:
    """One training seed: the oracle trained on COPIES copies of the task and tested on it; its result."""
    family = FAMILIES[config.family]
    meta = dataclasses.replace(
        config.meta,
        train_tasks=COPIES,
        test_tasks=1,
        tasks_per_iteration=min(config.meta.tasks_per_iteration, COPIES),
        evaluation_worlds=config.episodes,
        pearl=dataclasses.replace(config.meta.pearl, reward_scale=family.reward_scale),
    )
    task = config.parsed_task()
    env = config.make_env(config.family)
    result = meta_rl.oracle_train(meta, env, [task] * COPIES, [task], describer(family), seed, None, config.seed)
    return {"curve": result["curve"], "returns": result["final"]["returns"][0]}


def reference_returns(config: SpecialistConfig) -> dict[str, list[float]]:
    """Returns of the scripted references on the evaluation worlds, as `run-policy --scripted NAME` scores them."""
    plain = reference_family(config.family)
    env = config.make_env(plain)
    seeds = world_seeds("evaluation", config.episodes, base=config.seed)
    return {name: [run_episode(env, reference_policy(env, name, plain), s).total for s in seeds] for name in REFERENCES}


def summarise(runs: dict[int, dict], references: dict[str, list[float]]) -> dict:
    """Means, and paired comparisons over the worlds of the specialist (mean over seeds) against each reference."""
    per_world = np.mean([run["returns"] for run in runs.values()], axis=0)
    return {
        "specialist_return": float(per_world.mean()),
        "specialist_by_seed": {str(s): float(np.mean(run["returns"])) for s, run in runs.items()},
        **{f"{name}_return": float(np.mean(returns)) for name, returns in references.items()},
        "comparisons": {
            f"specialist > {name}": paired_comparison(per_world, np.asarray(returns))
            for name, returns in references.items()
        },
    }


def _job(args: tuple[SpecialistConfig, int]) -> tuple[int, dict]:
    config, seed = args
    return seed, train_specialist(config, seed)


def main() -> None:
    """Command line: train the seeds in parallel, score the references, write results.json."""
    parser = experiment_parser(__doc__, Path("results/task_specialist"), SpecialistConfig)
    args, config = parse_config(parser, SpecialistConfig)
    command = start_run(args.out, config)
    references = reference_returns(config)
    jobs = [(config, seed) for seed in config.meta.seeds]
    runs = dict(sorted(run_jobs(_job, jobs, config.meta.workers, config.meta.ray_address)))
    results = {"command": command, "summary": summarise(runs, references), "references": references, "runs": runs}
    with atomic_output(args.out / "results.json") as tmp:
        tmp.write_text(json.dumps(results, indent=1))
    print(json.dumps(results["summary"], indent=1))


if __name__ == "__main__":
    main()
