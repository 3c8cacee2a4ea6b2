"""The planning oracle on social navigation: how far above the scripts the navigation tasks reach.

`python -m ari_twin.learning.experiments.planning_oracle --out results/planning_oracle` runs the rollout
planner (`evaluation.planner`: clairvoyant rollouts of the best fixed script on copies of the simulator)
(a) on run-policy's worlds: the task `convex-seed:0` on the 20 evaluation worlds of `--seed 7`, beside
`still` and `best-fixed`, as `ari-twin run-policy --scripted` scores them; and (b) on the family's 20 test
tasks x 5 evaluation worlds, the meta-test's, beside the headroom check's references
(results/headroom/references.json). Its score on (b) is an upper end for the normalised scores,
(R - R_random) / (R_planner - R_random), of the methods in the meta_social results listed in `compare`.
A residual family's meta-test shares these tasks and worlds (`families.reference_family`), so its methods
are listed too. Writes `results.json`: the planner's returns, the references', paired comparisons and normalised scores.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from tqdm import tqdm

from ari_twin.base.atomic import atomic_output
from ari_twin.learning.envs.reward_families import Task, parse_task_spec, task_from_dict
from ari_twin.learning.envs.social_nav import AriSocialNavEnv
from ari_twin.learning.envs.twin_env import TwinEnv
from ari_twin.learning.evaluation.episodes import Policy, run_episode, world_seeds
from ari_twin.learning.evaluation.planner import BASE_CANDIDATE, Foresight, RolloutPlanner, check_foresight
from ari_twin.learning.evaluation.policies import reference_policy
from ari_twin.learning.evaluation.statistics import normalised_score, paired_comparison
from ari_twin.learning.experiments.entry import experiment_parser, parse_config, start_run
from ari_twin.learning.experiments.families import FAMILIES
from ari_twin.learning.experiments.meta_social import load_references
from ari_twin.learning.experiments.runner import run_jobs

RUN_POLICY_REFERENCES = ("still", "best-fixed")


@dataclass(frozen=True, kw_only=True)
class PlanningSetup:
    """What the planner experiments share: the family and task, the episode length, the candidates, the
    replanning interval and the worker processes."""

    family: str = "nav-convex-robot-frame"
    """A navigation family with plain actions (families.FAMILIES)."""
    task: str = "convex-seed:0"
    """The task, as `ari-twin run-policy --task` takes it (its default)."""
    episode_steps: int | None = None
    """Steps per episode; None: the environment's (200)."""
    turns: tuple[float, ...] = (0.0, -0.5, 0.5)
    """Offsets added to the base's angular command [fraction of full turn rate]."""
    speeds: tuple[float, ...] = (1.0, 0.5, 0.0)
    """Factors on the base's linear command; every (turn, speed) pair is a candidate."""
    replan_every: int = 5
    """Steps a chosen correction is held (5: 1 s)."""
    workers: int = 1
    """Processes running planner episodes side by side."""

    def validate(self) -> None:
        """Raise ValueError on a family without plain navigation actions, a bad task, candidates or counts."""
        if self.family not in FAMILIES or FAMILIES[self.family].env != "social-nav":
            raise ValueError(f"family must be a navigation family of {', '.join(FAMILIES)}, got '{self.family}'")
        if FAMILIES[self.family].options.get("residual"):
            raise ValueError(f"family '{self.family}' has residual actions; give its plain family")
        if self.episode_steps is not None and self.episode_steps < 1:
            raise ValueError(f"episode_steps must be >= 1, got {self.episode_steps}")
        if not self.turns or not self.speeds or self.replan_every < 1 or self.workers < 1:
            raise ValueError("turns and speeds need one value each at least, replan_every and workers >= 1")
        self.parsed_task()

    def parsed_task(self) -> Task:
        """The task of `task`."""
        return parse_task_spec(self.task, len(AriSocialNavEnv.components))

    def make_env(self, task: Task | None = None) -> TwinEnv:
        """The family's environment on `task` (None: `task`'s), with `episode_steps`."""
        options = {} if self.episode_steps is None else {"episode_steps": self.episode_steps}
        return FAMILIES[self.family].make_env(task=self.parsed_task() if task is None else task, **options)

    def candidates(self) -> list[tuple[float, float]]:
        """The base's own action first, then every other (turn, speed) pair (the planner's order)."""
        pairs = [(turn, speed) for speed in self.speeds for turn in self.turns]
        return [BASE_CANDIDATE, *(c for c in pairs if c != BASE_CANDIDATE)]


@dataclass(frozen=True, kw_only=True)
class PlannerConfig(PlanningSetup):
    """The planning setup, run-policy's worlds, the meta-test's tasks and worlds, what the planner foresees."""

    seed: int = 7
    """run-policy's --seed: which evaluation worlds score the planner and the references on `task`."""
    episodes: int = 20
    """Evaluation worlds of `task`."""
    test_tasks: int = 20
    """Meta-test tasks of the family (0: skip part b)."""
    evaluation_worlds: int = 5
    """Evaluation worlds per meta-test task (meta_social's)."""
    foresight: Foresight = "clairvoyant"
    """What the planner's copies know of the people: their real future (clairvoyant), their present goals but
    not their later choices (current-goals), or constant-velocity predictions."""
    samples: int = 1
    """Sampled futures averaged per candidate without clairvoyance (1 when clairvoyant)."""
    references: str = "results/headroom/references.json"
    """The headroom check's references of the meta-test tasks (part b)."""
    compare: tuple[str, ...] = ("results/meta_social_residual_decoder/nav-convex-residual/results.json",)
    """meta_social results.json files on the same tasks and worlds, whose methods are normalised by the planner."""

    def validate(self) -> None:
        """The setup's checks, then bad counts and missing or mismatched reference files."""
        super().validate()
        if self.episodes < 2 or self.test_tasks < 0 or self.evaluation_worlds < 2:
            raise ValueError("episodes and evaluation_worlds must be >= 2, test_tasks >= 0")
        check_foresight(self.foresight, self.samples)
        needed = [self.references, *self.compare] if self.test_tasks else []
        missing = [path for path in needed if not Path(path).is_file()]
        if missing:
            raise ValueError(f"no such file: {missing[0]} (references or compare)")
        for path in self.compare if self.test_tasks else ():
            meta = compared_config(Path(path))
            if (meta["test_tasks"], meta["evaluation_worlds"]) != (self.test_tasks, self.evaluation_worlds):
                raise ValueError(f"{path} was scored on other tasks or worlds than test_tasks x evaluation_worlds")


def compared_config(results: Path) -> dict:
    """The meta config of the meta_social run whose FAMILY/results.json is `results`."""
    return json.loads((results.parent.parent / "config.json").read_text())["meta"]


def returns_of(env: TwinEnv, policy: Policy, worlds: list[int]) -> np.ndarray:
    """The policy's returns (W,) on `worlds`."""
    return np.array([run_episode(env, policy, w).total for w in worlds])


def planner_return(args: tuple[PlannerConfig, dict, int]) -> float:
    """The planner's return on one (task, world), its base the family's best fixed script."""
    config, task, world = args
    env = config.make_env(task_from_dict(task, len(AriSocialNavEnv.components)))
    base = reference_policy(env, "best-fixed", config.family)
    planner = RolloutPlanner(env, base, config.candidates(), config.replan_every, config.foresight, config.samples)
    return run_episode(env, planner, world).total


def planner_returns(config: PlannerConfig, tasks: list[Task], worlds: list[int], label: str) -> np.ndarray:
    """(tasks, worlds) planner returns, the episodes spread over `config.workers` processes."""
    jobs = [(config, task.to_dict(), world) for task in tasks for world in worlds]
    returns = list(tqdm(run_jobs(_indexed, list(enumerate(jobs)), config.workers), total=len(jobs), desc=label))
    ordered = [value for _, value in sorted(returns)]
    return np.array(ordered).reshape(len(tasks), len(worlds))


def _indexed(item: tuple[int, tuple[PlannerConfig, dict, int]]) -> tuple[int, float]:
    index, args = item
    return index, planner_return(args)


def run_policy_part(config: PlannerConfig) -> dict:
    """Part (a): the planner and run-policy's references on `task`, the worlds of `seed`."""
    task = config.parsed_task()
    worlds = world_seeds("evaluation", config.episodes, base=config.seed)
    planner = planner_returns(config, [task], worlds, "run-policy worlds")[0]
    env = config.make_env(task)
    references = {
        name: returns_of(env, reference_policy(env, name, config.family), worlds) for name in RUN_POLICY_REFERENCES
    }
    return {
        "task": task.to_dict(),
        "planner": planner.tolist(),
        "references": {name: r.tolist() for name, r in references.items()},
        "planner_return": float(planner.mean()),
        **{f"{name}_return": float(r.mean()) for name, r in references.items()},
        "comparisons": {f"planner > {name}": paired_comparison(planner, r) for name, r in references.items()},
    }


def meta_test_part(config: PlannerConfig) -> dict:
    """Part (b): the planner on the meta-test tasks and worlds; the references and the listed methods
    normalised by it."""
    tasks = FAMILIES[config.family].tasks(config.test_tasks, "test")
    references = load_references(Path(config.references), config.family, tasks, config.evaluation_worlds)
    planner = planner_returns(config, tasks, world_seeds("evaluation", config.evaluation_worlds), "meta-test")
    low, high = float(references["random"].mean()), float(planner.mean())
    methods = {}
    for path in config.compare:
        summary = json.loads(Path(path).read_text())["summary"]
        for method, entry in summary.items():
            if isinstance(entry, dict) and "return_mean" in entry:
                methods[f"{Path(path).parent.parent.name}/{method}"] = entry["return_mean"]
    per_task = planner.mean(axis=1)
    return {
        "planner": planner.round(4).tolist(),
        "planner_return": high,
        "references": {name: float(r.mean()) for name, r in references.items()},
        "normalised_by_planner": {
            **{name: float(normalised_score(r.mean(), low, high)) for name, r in references.items()},
            **{name: float(normalised_score(value, low, high)) for name, value in methods.items()},
        },
        "comparisons": {
            f"planner > {name} (by task)": paired_comparison(per_task, references[name].mean(axis=1))
            for name in ("best-fixed", "best-per-task")
        },
    }


def main() -> None:
    """Command line: both parts, results.json."""
    parser = experiment_parser(__doc__, Path("results/planning_oracle"), PlannerConfig)
    args, config = parse_config(parser, PlannerConfig)
    command = start_run(args.out, config)
    run_policy = run_policy_part(config)
    meta_test = meta_test_part(config) if config.test_tasks else None
    results = {"command": command, "run_policy": run_policy, **({"meta_test": meta_test} if meta_test else {})}
    with atomic_output(args.out / "results.json") as tmp:
        tmp.write_text(json.dumps(results, indent=1))
    planner, script = run_policy["planner_return"], run_policy["best-fixed_return"]
    print(f"run-policy worlds: planner {planner:.2f}, best fixed script {script:.2f}")
    if meta_test:
        print(json.dumps(meta_test["normalised_by_planner"], indent=1))


if __name__ == "__main__":
    main()
