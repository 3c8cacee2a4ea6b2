"""The headroom check: how much could knowing the task gain over the best task-blind scripted policy?

Run before any training: `python -m ari_twin.learning.experiments.headroom [--families gaze-convex,nav-convex]
[--test-tasks 20 --selection-worlds 20 --evaluation-worlds 30] [--out results/headroom]`.
For every reward family (`families.FAMILIES`) the scripted library (`evaluation.scripted.library`) runs on
common worlds: `selection` worlds choose the best fixed policy (highest mean over all test tasks) and the
best policy per task; fresh `evaluation` worlds score them, so the choice does not flatter itself. A
scripted policy ignores the task, so each of its episodes is run once and scored under every task.
Headroom = mean over tasks of (best per task - best fixed), paired by task, with a bootstrap 95 % CI; it
is *detectable* when that CI excludes 0 (p < 0.05) at this budget. World noise is the per-episode spread
(standard deviation over worlds) of the best fixed policy's return, averaged over tasks.
Writes `headroom.json` (the table), `references.json` (per family the evaluation returns (tasks, worlds) of
still, random, best fixed, best per task and the named defaults, for paired comparisons with learned
policies) and `headroom.png`.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from tqdm import tqdm

from ari_twin.base.atomic import atomic_output
from ari_twin.learning.envs import make_ari_env
from ari_twin.learning.envs.reward_families import scale_components
from ari_twin.learning.evaluation.episodes import run_episode, world_seeds
from ari_twin.learning.evaluation.scripted import library, scripted_policy
from ari_twin.learning.evaluation.statistics import paired_comparison
from ari_twin.learning.experiments.entry import experiment_parser, parse_config, start_run
from ari_twin.learning.experiments.families import FAMILIES, RewardFamily, reference_family
from ari_twin.learning.experiments.plotting import new_axes, save_figure
from ari_twin.learning.experiments.runner import run_jobs

NAMED_DEFAULTS = {"gaze": ("sweep:1",), "social-nav": ("go-to-goal:1",)}  # the classic scripts, always reported
SCORING_ONLY = ("normalised_components",)  # options that change how steps are scored, not the steps


@dataclass(frozen=True, kw_only=True)
class HeadroomConfig:
    """Which families, how many tasks and worlds."""

    families: tuple[str, ...] = tuple(name for name in FAMILIES if reference_family(name) == name)
    """Reward families to check (names of families.FAMILIES; a residual family shares its plain family's)."""
    test_tasks: int = 20
    """Meta-test tasks of each family (the first of its fixed test seed)."""
    selection_worlds: int = 20
    """Worlds on which the best fixed and the best per-task policy are chosen."""
    evaluation_worlds: int = 30
    """Fresh worlds on which every reference is scored (common to every method)."""
    workers: int = 2
    """Parallel processes."""

    def validate(self) -> None:
        """Raise ValueError on unknown families or counts below 2."""
        unknown = [f for f in self.families if f not in FAMILIES]
        if unknown:
            raise ValueError(f"unknown families {unknown}; valid: {', '.join(FAMILIES)}")
        shared = [f for f in self.families if reference_family(f) != f]
        if shared:
            raise ValueError(f"families {shared} share the references of {[reference_family(f) for f in shared]}")
        counts = {k: getattr(self, k) for k in ("test_tasks", "selection_worlds", "evaluation_worlds")}
        low = [k for k, v in counts.items() if v < 2]
        if low or self.workers < 1:
            raise ValueError(f"must be >= 2: {', '.join(low)}" if low else "workers must be >= 1")


def trajectory_key(family: RewardFamily) -> tuple:
    """What determines a scripted policy's steps: the environment and its options, less the scoring ones."""
    return (family.env, tuple(sorted((k, v) for k, v in family.options.items() if k not in SCORING_ONLY)))


def _episodes_job(args: tuple) -> tuple[tuple, str, np.ndarray]:
    """Reward components (worlds, T, C) of one scripted policy on every world."""
    key, name, seeds = args
    env = make_ari_env(key[0], **dict(key[1]))
    policy = scripted_policy(env, name)
    return key, name, np.stack([run_episode(env, policy, seed).components for seed in seeds])


def score(components: np.ndarray, tasks: list, ranges: np.ndarray | None) -> np.ndarray:
    """Returns (tasks, worlds) of episodes' components (worlds, T, C) under every task, the components scaled
    by `ranges` (C, 2) first when the family's env does (`task_input_ranges()`)."""
    flat = components.reshape(-1, components.shape[-1])
    inputs = scale_components(flat, ranges)
    return np.stack([task.rewards(inputs).reshape(components.shape[:2]).sum(axis=1) for task in tasks])


def headroom(selection: dict[str, np.ndarray], evaluation: dict[str, np.ndarray], names: list[str]) -> dict:
    """Best fixed and best per-task policy among `names`, chosen on selection returns (tasks, worlds) and
    scored on evaluation returns; their paired difference over tasks and the world noise."""
    fixed = max(names, key=lambda n: selection[n].mean())
    per_task = [max(names, key=lambda n: selection[n][k].mean()) for k in range(len(selection[fixed]))]
    fixed_eval = evaluation[fixed]
    per_task_eval = np.stack([evaluation[n][k] for k, n in enumerate(per_task)])
    comparison = paired_comparison(per_task_eval.mean(axis=1), fixed_eval.mean(axis=1))
    noise = float(fixed_eval.std(axis=1, ddof=1).mean())
    random_eval = evaluation["random"].mean()
    return {
        "best_fixed": fixed,
        "best_per_task": per_task,
        "returns": {
            "still": float(evaluation["still"].mean()),
            "random": float(random_eval),
            "best_fixed": float(fixed_eval.mean()),
            "best_per_task": float(per_task_eval.mean()),
        },
        "headroom": comparison,
        "headroom_fraction_of_per_task_over_random": float(
            comparison["mean_difference"] / (per_task_eval.mean() - random_eval)
        ),
        "world_noise_per_episode": noise,
        "detectable": bool(comparison["p"] < 0.05 and comparison["ci95"][0] > 0),
        "per_task_eval": per_task_eval,
        "fixed_eval": fixed_eval,
    }


def main() -> None:
    """Command line: run the scripted libraries on common worlds, score every family, write the table."""
    parser = experiment_parser(__doc__, Path("results/headroom"), HeadroomConfig)
    args, config = parse_config(parser, HeadroomConfig)
    command = start_run(args.out, config)
    families = {name: FAMILIES[name] for name in config.families}
    seeds = {
        "selection": world_seeds("selection", config.selection_worlds),
        "evaluation": world_seeds("evaluation", config.evaluation_worlds),
    }
    all_seeds = seeds["selection"] + seeds["evaluation"]
    keys = {trajectory_key(f) for f in families.values()}
    names = {key: [*library(make_ari_env(key[0], **dict(key[1]))), "random"] for key in keys}
    jobs = [(key, name, all_seeds) for key in sorted(keys) for name in names[key]]
    components: dict[tuple, dict[str, np.ndarray]] = {key: {} for key in keys}
    for key, name, c in tqdm(run_jobs(_episodes_job, jobs, config.workers), total=len(jobs), desc="policies"):
        components[key][name] = c
    table, references = {}, {}
    for family_name, family in families.items():
        key = trajectory_key(family)
        tasks = family.tasks(config.test_tasks, "test")
        ranges = family.make_env().task_input_ranges()
        scored = {name: score(c, tasks, ranges) for name, c in components[key].items()}
        split = config.selection_worlds
        result = headroom(
            {n: r[:, :split] for n, r in scored.items()},
            {n: r[:, split:] for n, r in scored.items()},
            [n for n in names[key] if n != "random"],
        )
        returns = {
            "still": scored["still"][:, split:],
            "random": scored["random"][:, split:],
            "best-fixed": result.pop("fixed_eval"),
            "best-per-task": result.pop("per_task_eval"),
            **{n: scored[n][:, split:] for n in NAMED_DEFAULTS[family.env]},
        }
        references[family_name] = {
            "world_seeds": seeds["evaluation"],
            "tasks": [t.to_dict() for t in tasks],
            "returns": {label: r.round(4).tolist() for label, r in returns.items()},
        }
        table[family_name] = result
    with atomic_output(args.out / "headroom.json") as tmp:
        tmp.write_text(json.dumps({"command": command, "world_seeds": seeds, "families": table}, indent=2))
    with atomic_output(args.out / "references.json") as tmp:
        tmp.write_text(json.dumps(references))
    plot(table, args.out / "headroom.png")
    print(markdown_table(table))


def markdown_table(table: dict) -> str:
    """The headroom table in Markdown."""
    lines = [
        "| family | still | random | best fixed | best per task | headroom [95 % CI] | p | world noise | detectable |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for name, r in table.items():
        h, ret = r["headroom"], r["returns"]
        lines.append(
            f"| {name} | {ret['still']:.1f} | {ret['random']:.1f} | {ret['best_fixed']:.1f} (`{r['best_fixed']}`) | "
            f"{ret['best_per_task']:.1f} | {h['mean_difference']:+.1f} [{h['ci95'][0]:+.1f}, {h['ci95'][1]:+.1f}] | "
            f"{h['p']:.2g} | {r['world_noise_per_episode']:.1f} | {'yes' if r['detectable'] else 'no'} |"
        )
    return "\n".join(lines)


def plot(table: dict, path: Path) -> None:
    """Per family: headroom with its 95 % CI beside the world noise of one episode."""
    fig, ax = new_axes(8, 3.6)
    x = np.arange(len(table))
    headroom_values = np.array([r["headroom"]["mean_difference"] for r in table.values()])
    ci = np.array([r["headroom"]["ci95"] for r in table.values()])
    errors = np.stack([headroom_values - ci[:, 0], ci[:, 1] - headroom_values])
    noise = [r["world_noise_per_episode"] for r in table.values()]
    ax.bar(x - 0.2, headroom_values, 0.4, yerr=errors, capsize=4, color="tab:blue", label="headroom (95 % CI)")
    ax.bar(x + 0.2, noise, 0.4, color="0.7", label="world noise, 1 episode (std)")
    ax.set_xticks(x, list(table), rotation=15, fontsize=8)
    ax.set_ylabel("return")
    ax.set_title("best scripted policy per task minus the best fixed one (evaluation worlds)")
    ax.legend(fontsize=8)
    save_figure(fig, path)


if __name__ == "__main__":
    main()
