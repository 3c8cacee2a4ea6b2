"""D6.5's meta-RL reward-family experiments on the twin: RBF-PEARL vs PEARL (parameter-matched) vs SAC-200,
beside a task-conditioned oracle and the scripted references, all on common worlds.

Run: `python -m ari_twin.learning.experiments.meta_social [--config results/meta_social/config.json]
[--experiments gaze-mlp,nav-convex] [--meta.iterations N --meta.seeds 0,1,2] [--out results/meta_social]`.
Families (`families.FAMILIES`, D6.5 section 5.1.3): meta-training and meta-test tasks from fixed seeds. Jobs
(one per family, method and seed) run in parallel processes; each finished job is written to
`<out>/<family>/runs/<method>_seed<s>.json`, and a rerun with the same config skips the jobs already there
(resume: long experiments span sessions; `--restart` runs everything again).
Evaluation (issue 12): every method, seed and reference is scored on the same test tasks and the same
evaluation worlds (`evaluation.episodes.world_seeds`); PEARL adapts on per-task exploration worlds. The
scripted references (still, random, best fixed, best per task) come from the headroom check
(`--references`, default results/headroom/references.json), on the same tasks and the first worlds of
the same list. Scores are normalised as (R - R_random) / (R_oracle - R_random); comparisons are paired by
training seed, Holm-corrected within a family; the posterior diagnostic gives the effective rank of the
posterior means across test tasks and how well they predict the task (leave-one-out R^2). With
`--meta.validation_tasks N` each PEARL run also meta-tests N validation tasks (their own seed) on the
selection worlds at every curve point and keeps the best point's policy (its test score is "final", the
last one's "final_last"; the summary compares them).
Writes per family `results.json` (summary, comparisons, runs), `meta_test.png`, every RBF-PEARL seed's policy
(`runs/policy_rbf_seed<s>.pt`, not committed), copies the best seed's to `--checkpoints` (e.g. `nav_rbf_pearl.pt`)
and adds the family's verdicts to `--verdicts`. Both default to inside `--out`, so an ablation never touches the
project's `results/checkpoints/` and `results/verdicts.json`; the project's own run names them.
"""

from __future__ import annotations

import dataclasses
import json
import shutil
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from ari_twin.base.atomic import atomic_output
from ari_twin.base.errors import ConfigError
from ari_twin.learning.evaluation.episodes import world_seeds
from ari_twin.learning.evaluation.posterior import posterior_diagnostic, task_descriptor
from ari_twin.learning.evaluation.statistics import holm_correct, normalised_score, paired_comparison
from ari_twin.learning.evaluation.verdicts import update_verdicts, verdict
from ari_twin.learning.experiments import meta_rl
from ari_twin.learning.experiments.entry import exact_command, experiment_parser, parse_config, start_run
from ari_twin.learning.experiments.families import FAMILIES, RewardFamily, published_policy, reference_family
from ari_twin.learning.experiments.meta_rl import MetaConfig
from ari_twin.learning.experiments.plotting import new_axes, save_figure
from ari_twin.learning.experiments.runner import run_jobs
from ari_twin.learning.experiments.scripted_prior import scripted_prior
from ari_twin.learning.experiments.tensorboard import run_writer

LABELS = {
    "matched": "PEARL (parameter-matched)",
    "rbf": "RBF-PEARL",
    "pearl": "PEARL",
    "sac_200": "SAC-200",
    "oracle": "oracle (SAC given the task)",
}
COLOURS = {"matched": "tab:blue", "rbf": "tab:orange", "pearl": "tab:green", "oracle": "tab:purple"}
REFERENCES = ("still", "random", "best-fixed", "best-per-task")


@dataclass(frozen=True, kw_only=True)
class SocialMetaConfig:
    """Which families, the budget (MetaConfig), the baselines and the fidelity check."""

    experiments: tuple[str, ...] = ("nav-convex", "gaze-mlp")
    """Which reward families to run (names of families.FAMILIES)."""
    meta: MetaConfig = field(
        default_factory=lambda: MetaConfig(
            iterations=200,
            gradient_steps=100,
            train_tasks=100,
            test_tasks=20,
            tasks_per_iteration=3,
            meta_batch=8,
            eval_every=25,
            replay_capacity=2000,
            conditionings=("matched", "rbf"),
            seeds=(0, 1, 2, 3, 4),
            workers=2,
        )
    )
    """The meta-training and meta-test budget."""
    sac_200_seeds: tuple[int, ...] = (0, 1, 2, 3, 4)
    """Seeds of the SAC-200 baseline (paired with the PEARL seeds of the same number)."""
    oracle: bool = True
    """Also train the task-conditioned oracle (SAC given the true task) with PEARL's budget and seeds."""
    physics_test_tasks: int = 5
    """Meta-test tasks also run at physics fidelity, one world each (<= meta.test_tasks)."""
    reward_scale: float | None = None
    """PEARL's reward scale in every family; None: each family's own (`families.FAMILIES`), which replaces
    `meta.pearl.reward_scale`."""

    def validate(self) -> None:
        """Raise ValueError on unknown experiments or task counts that do not fit."""
        unknown = [e for e in self.experiments if e not in FAMILIES]
        if unknown:
            raise ValueError(f"unknown experiment(s) {unknown}; valid: {', '.join(FAMILIES)}")
        if self.reward_scale is not None and not self.reward_scale > 0:
            raise ValueError(f"reward_scale must be > 0 (or None for each family's), got {self.reward_scale}")
        residual = [e for e in self.experiments if FAMILIES[e].options.get("residual")]
        if self.meta.prior_worlds and residual:
            raise ValueError(f"prior_worlds needs plain actions; {residual} take residual ones (set it to 0)")
        if self.physics_test_tasks > self.meta.test_tasks:
            raise ValueError(f"physics_test_tasks {self.physics_test_tasks} > test_tasks {self.meta.test_tasks}")
        self.meta.validate()


def experiment_tasks(name: str, meta: MetaConfig) -> tuple[list, list]:
    """Meta-training and meta-test tasks of an experiment, each from its own fixed seed."""
    family = FAMILIES[name]
    return family.tasks(meta.train_tasks, "train"), family.tasks(meta.test_tasks, "test")


def _meta(config: SocialMetaConfig, name: str) -> MetaConfig:
    family = FAMILIES[name]
    scale = family.reward_scale if config.reward_scale is None else config.reward_scale
    pearl = dataclasses.replace(config.meta.pearl, rbf_units=family.rbf_units, reward_scale=scale)
    return dataclasses.replace(config.meta, latent=family.latent, pearl=pearl)


def describer(family: RewardFamily) -> Any:
    """task -> the vector that identifies it (evaluation.posterior.task_descriptor) in this family's env."""
    env = family.make_env()
    ranges, normalised = env.component_ranges(), env.task_input_ranges() is not None
    return lambda task: task_descriptor(task, ranges, normalised)


def _pearl_job(config: SocialMetaConfig, name: str, conditioning: str, seed: int, out: Path) -> dict:
    family = FAMILIES[name]
    meta = _meta(config, name)
    train, test = experiment_tasks(name, meta)
    writer = run_writer(out / name, f"{conditioning}_seed{seed}")
    validation = family.tasks(meta.validation_tasks, "validation") if meta.validation_tasks else None
    env = family.make_env()
    prior = scripted_prior(env, train, meta.prior_worlds) if meta.prior_worlds else None
    result = meta_rl.meta_train(meta, env, train, test, conditioning, seed, writer, validation, prior)
    writer.close()
    agent = result.pop("agent")
    paired = test[: config.physics_test_tasks]
    result["fidelity_gap"] = {
        fidelity: meta_rl.meta_test(agent, family.make_env(fidelity=fidelity), paired, meta, seed, 1)["adapted"]
        for fidelity in ("fast", "physics")
    }
    if conditioning == "rbf":
        metadata = {"env": family.env, "family": family.family, "experiment": name, "seed": seed}
        agent.save_policy(_policy_path(out, name, seed), metadata)
    return result


def _job(args: tuple) -> tuple[str, str, int, dict]:
    """One (family, method, seed) job; its result is written to its runs/ file before it is returned."""
    config, name, method, seed, out = args
    meta = _meta(config, name)
    if method == "sac_200":
        test = experiment_tasks(name, meta)[1]
        returns = meta_rl.sac_200(meta, FAMILIES[name].make_env(), test, seed)
        result: dict = {"final": {"returns": returns, "mean_return": float(np.mean(returns))}}
    elif method == "oracle":
        train, test = experiment_tasks(name, meta)
        writer = run_writer(out / name, f"oracle_seed{seed}")
        family = FAMILIES[name]
        result = meta_rl.oracle_train(meta, family.make_env(), train, test, describer(family), seed, writer)
        writer.close()
    else:
        result = _pearl_job(config, name, method, seed, out)
    with atomic_output(_run_path(out, name, method, seed)) as tmp:
        tmp.write_text(json.dumps(result))
    return name, method, seed, result


def _run_path(out: Path, name: str, method: str, seed: int) -> Path:
    return out / name / "runs" / f"{method}_seed{seed}.json"


def _policy_path(out: Path, name: str, seed: int) -> Path:
    return out / name / "runs" / f"policy_rbf_seed{seed}.pt"


def publish_best_policy(out: Path, name: str, returns: dict[int, float], folder: Path) -> Path | None:
    """Copy the RBF-PEARL policy of the seed with the best final return to `folder`/<family>_rbf_pearl.pt
    (`families.published_policy`: nav_rbf_pearl.pt for every navigation variant) and record
    its seed and return in `folder`/checkpoints.json. A committed policy whose seed file is no longer here,
    or of another family (a variant published under the same name), is kept unless a better one is found."""
    available = {s: r for s, r in returns.items() if _policy_path(out, name, s).is_file()}
    if not available:
        return None
    best = max(available, key=lambda s: available[s])
    target = folder / published_policy(name)
    index_path = folder / "checkpoints.json"
    index = json.loads(index_path.read_text()) if index_path.is_file() else {}
    kept = index.get(target.name)
    if kept and (kept["family"] != name or kept["seed"] not in available) and kept["mean_return"] >= available[best]:
        return target
    with atomic_output(target) as tmp:
        shutil.copyfile(_policy_path(out, name, best), tmp)
    index[target.name] = {"family": name, "seed": best, "mean_return": available[best]}
    with atomic_output(index_path) as tmp:
        tmp.write_text(json.dumps(index, indent=2))
    return target


def runs_done(runs: dict) -> list[tuple[str, str, int]]:
    """(family, method, seed) of every finished job in `runs`."""
    return [(name, m, s) for name, methods in runs.items() for m, seeds in methods.items() for s in seeds]


def load_references(path: Path, name: str, tasks: list, worlds: int) -> dict[str, np.ndarray]:
    """The scripted references (tasks, worlds) of family `name` on the first `worlds` common worlds;
    ConfigError if the file was made on other tasks or worlds."""
    if not path.is_file():
        raise ConfigError(f"{path}: no references; run `python -m ari_twin.learning.experiments.headroom` first")
    references = json.loads(path.read_text()).get(name)
    if references is None:
        raise ConfigError(f"{path} has no references for '{name}'; run the headroom check on it")
    same_worlds = references["world_seeds"][:worlds] == world_seeds("evaluation", worlds)
    if not same_worlds or references["tasks"][: len(tasks)] != [t.to_dict() for t in tasks]:
        raise ConfigError(f"{path}: the references of '{name}' were made on other tasks or worlds")
    return {label: np.array(r)[: len(tasks), :worlds] for label, r in references["returns"].items()}


def seed_means(runs: dict) -> dict[str, dict[int, float]]:
    """Per method and seed: the final mean return over test tasks and evaluation worlds."""
    return {
        method: {seed: float(np.mean(final_returns(r["final"]))) for seed, r in seeds.items()}
        for method, seeds in runs.items()
    }


def final_returns(final: dict) -> list:
    """The final returns (tasks, worlds) of a job: adapted for PEARL, the policy's own for SAC-200 and oracle."""
    return final["adapted"] if "adapted" in final else final["returns"]


def summarise(runs: dict, references: dict[str, np.ndarray], descriptors: np.ndarray) -> dict:
    """Per method: mean return over seeds (each seed: mean over tasks and worlds), normalised scores,
    the posterior diagnostic and the adaptation gain; the paired comparisons of D6.5's claims."""
    per_seed = seed_means(runs)
    low = float(references["random"].mean())
    high = float(np.mean(list(per_seed["oracle"].values()))) if "oracle" in per_seed else float("nan")
    per_task_best = float(references["best-per-task"].mean())
    means = {k: float(v.mean()) for k, v in references.items()}
    summary: dict = {
        "references": means,
        "oracle_return": high,
        "references_normalised": {k: float(normalised_score(v, low, high)) for k, v in means.items()},
        "references_normalised_by_best_per_task": {
            k: float(normalised_score(v, low, per_task_best)) for k, v in means.items()
        },
    }
    for method, values in per_seed.items():
        mean = float(np.mean(list(values.values())))
        entry: dict = {
            "return_mean": mean,
            "return_std": float(np.std(list(values.values()))),
            "seeds": len(values),
            "normalised": float(normalised_score(mean, low, high)),
            "normalised_by_best_per_task": float(normalised_score(mean, low, per_task_best)),
        }
        if method in ("rbf", "matched", "pearl"):
            finals = [runs[method][s]["final"] for s in values]
            entry["prior_return_mean"] = float(np.mean([f["prior_return"] for f in finals]))
            entry["posterior"] = [posterior_diagnostic(np.array(f["posterior_means"]), descriptors) for f in finals]
            gain = [np.mean(f["adapted"]) - np.mean(f["prior"]) for f in finals]
            entry["adaptation_gain"] = paired_comparison(np.array(gain), np.zeros(len(gain))) if len(gain) > 1 else None
            lasts = [runs[method][s].get("final_last") for s in values]
            if all(lasts):
                entry["kept"] = kept_against_last(finals, lasts)
        summary[method] = entry
    return summary


def kept_against_last(kept: list[dict], last: list[dict]) -> dict:
    """The policies kept by validation against the last ones of the same runs (one final each a seed):
    when they were kept (updates), the last ones' mean return, and kept - last paired by seed and by
    (seed, task) on the common worlds (None where there are fewer than two pairs)."""
    ours, theirs = [np.mean(f["adapted"], axis=1) for f in kept], [np.mean(f["adapted"], axis=1) for f in last]
    return {
        "updates": [f["updates"] for f in kept],
        "last_return_mean": float(np.mean(theirs)),
        **paired_by_seed_and_task(ours, theirs),
    }


def paired_by_seed_and_task(ours: list[np.ndarray], theirs: list[np.ndarray]) -> dict:
    """ours - theirs from per-task returns (tasks,) of the same seeds, in the same order: paired by (seed, task)
    ("by_task") and by seed over the task means ("by_seed", None for a single seed)."""
    by_seed = None
    if len(ours) > 1:
        by_seed = paired_comparison(np.array([x.mean() for x in ours]), np.array([y.mean() for y in theirs]))
    return {"by_seed": by_seed, "by_task": paired_comparison(np.concatenate(ours), np.concatenate(theirs))}


def claims(runs: dict, references: dict[str, np.ndarray], name: str) -> dict[str, dict]:
    """D6.5's comparisons in this family, paired by seed, Holm-corrected together."""
    per_seed = seed_means(runs)
    tests: dict[str, dict] = {}

    def compare(a: str, b: str) -> None:
        shared = sorted(set(per_seed.get(a, {})) & set(per_seed.get(b, {})))
        if len(shared) > 1:
            tests[f"{name}: {LABELS[a]} > {LABELS[b]}"] = paired_comparison(
                np.array([per_seed[a][s] for s in shared]), np.array([per_seed[b][s] for s in shared])
            )

    compare("rbf", "matched")
    compare("matched", "sac_200")
    compare("rbf", "sac_200")
    for reference in ("best-fixed", "still"):
        values = per_seed.get("rbf", {})
        if len(values) > 1:
            r = np.array(list(values.values()))
            level = np.full(len(r), references[reference].mean())  # the same worlds for every seed
            tests[f"{name}: RBF-PEARL > {reference}"] = paired_comparison(r, level)
    holm_correct(tests)
    return tests


def main() -> None:
    """Command line: run (or resume) every job in parallel processes; write results, plots and verdicts."""
    parser = experiment_parser(__doc__, Path("results/meta_social"), SocialMetaConfig)
    parser.add_argument("--references", type=Path, default=Path("results/headroom/references.json"))
    parser.add_argument("--verdicts", type=Path, default=None, help="default: OUT/verdicts.json")
    parser.add_argument("--checkpoints", type=Path, default=None, help="best policies (default: OUT/checkpoints)")
    parser.add_argument("--restart", action="store_true", help="run every job again (default: resume)")
    parser.add_argument("--analyse-only", action="store_true", help="summarise the finished jobs; train nothing")
    args, config = parse_config(parser, SocialMetaConfig)
    args.verdicts = args.verdicts or args.out / "verdicts.json"
    args.checkpoints = args.checkpoints or args.out / "checkpoints"
    meta = config.meta
    references = {
        name: load_references(
            args.references, reference_family(name), experiment_tasks(name, meta)[1], meta.evaluation_worlds
        )
        for name in config.experiments
    }  # before any training: a missing reference file fails now
    command = exact_command() if args.analyse_only else start_run(args.out, config)
    methods = [*meta.conditionings, *(["oracle"] if config.oracle else [])]
    seeds = sorted({*meta.seeds, *config.sac_200_seeds})  # seed by seed: an interrupted run has whole seeds
    jobs = [
        (name, m, s)
        for name in config.experiments
        for s in seeds
        for m in [*(methods if s in meta.seeds else []), *(["sac_200"] if s in config.sac_200_seeds else [])]
    ]
    runs: dict = {name: {} for name in config.experiments}
    pending = []
    for name, method, seed in jobs:
        path = _run_path(args.out, name, method, seed)
        if path.is_file() and not args.restart:
            runs[name].setdefault(method, {})[seed] = json.loads(path.read_text())
        else:
            pending.append((config, name, method, seed, args.out))
    if args.analyse_only:
        pending = []  # the summary of what is there
    print(f"{len(runs_done(runs))} of {len(jobs)} jobs already done; running {len(pending)}")
    for name, method, seed, result in tqdm(
        run_jobs(_job, pending, meta.workers, meta.ray_address), total=len(pending), desc="jobs", unit="job"
    ):
        runs[name].setdefault(method, {})[seed] = result
    verdicts = []
    for name in [n for n in config.experiments if runs[n]]:
        folder = args.out / name
        test = experiment_tasks(name, meta)[1]
        describe = describer(FAMILIES[name])
        descriptors = np.array([describe(t) for t in test])
        summary = summarise(runs[name], references[name], descriptors)
        tests = claims(runs[name], references[name], name)
        verdicts += [verdict(test_result, claim) for claim, test_result in tests.items()]
        with atomic_output(folder / "results.json") as tmp:
            payload = {"summary": summary, "comparisons": tests, "command": command, "runs": runs[name]}
            tmp.write_text(json.dumps(payload, indent=2))
        plot_curves(name, runs[name], summary["references"], folder / "meta_test.png")
        if "rbf" in runs[name]:
            publish_best_policy(args.out, name, seed_means(runs[name])["rbf"], args.checkpoints)
        for method, values in summary.items():
            if isinstance(values, dict) and "return_mean" in values:
                mean, score = values["return_mean"], values["normalised"]
                print(f"{name:20s} {method:8s} return {mean:9.2f} normalised {score:.2f}")
    update_verdicts(args.verdicts, verdicts)


def plot_curves(name: str, runs: dict, references: dict[str, float], path: Path) -> None:
    """Test-task return (after 200 exploration steps, 1 world a task) against gradient updates: mean and std
    over seeds, dashed the validation tasks' where there are any; SAC-200 and the scripted references (all
    evaluation worlds) as horizontal lines."""
    fig, ax = new_axes(7, 4)
    for (label, value), colour in zip(references.items(), ("0.3", "0.55", "tab:brown", "tab:pink")):
        ax.axhline(value, color=colour, ls=":", label=f"{label} ({value:.1f})")
    for method, seeds in runs.items():
        if method == "sac_200":
            value = np.mean([r["final"]["mean_return"] for r in seeds.values()])
            ax.axhline(value, color="tab:red", ls="--", label=f"SAC-200 ({value:.1f})")
            continue
        key = "mean_return" if method == "oracle" else "adapted_return"
        updates = np.array([[m["updates"] for _, _, m in r["curve"]] for r in seeds.values()]).mean(axis=0)
        returns = np.array([[m[key] for _, _, m in r["curve"]] for r in seeds.values()])
        mean, std = returns.mean(axis=0), returns.std(axis=0)
        ax.plot(updates, mean, color=COLOURS[method], label=f"{LABELS[method]} ({len(seeds)} seeds)")
        ax.fill_between(updates, mean - std, mean + std, color=COLOURS[method], alpha=0.2)
        if all("validation_return" in r["curve"][0][2] for r in seeds.values()):
            validation = np.array([[m["validation_return"] for _, _, m in r["curve"]] for r in seeds.values()])
            ax.plot(updates, validation.mean(axis=0), color=COLOURS[method], ls="--", label="  on validation tasks")
    ax.set_xlabel("gradient updates")
    ax.set_ylabel("meta-test return (held-out tasks)")
    ax.set_title(f"{name}: return on common worlds")
    ax.legend(fontsize=7)
    save_figure(fig, path)


if __name__ == "__main__":
    main()
