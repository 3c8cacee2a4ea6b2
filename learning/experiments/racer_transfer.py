"""D6.5's racer comparison: QL, SF-QL and SFR-QL over sequential tasks with GPI transfer.

Run: `python -m ari_twin.learning.experiments.racer_transfer [--tasks 8 --steps-per-task 8000 --runs 5
--workers 2 --ray-address ADDRESS --out DIR]`. Every run draws its own task sequence (the same for all agents
of that run) from the seed; runs and agents are independent jobs, run in parallel local processes
(one torch thread each) or on a Ray cluster; the same seeds give the same results either way.
References run on the same tasks and worlds (`learning.evaluation.racer_references`): random actions, one
fixed action (straight, left or right), and an oracle told the task. Writes the resolved config, per-episode
returns, a summary with mean +- standard error, the transfer measures, normalised scores and paired t-tests
(between the agents, and of each agent against random, the oracle, the best fixed action and the best action
per task), a plot, TensorBoard logs, and the verdicts on D6.5's orderings (`--verdicts`, default
OUT/verdicts.json: an ablation never touches the project's results/verdicts.json unless told). Each finished
(agent, run) job is written to `runs/<agent>_run<r>.json` at once, and a rerun with the same config resumes
from them (`--restart` runs every job again), so a run at D6.5's budget (37 tasks, 10 runs) can span sessions.
"""

from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
import torch
from tqdm import tqdm

from ari_twin.base.atomic import atomic_output
from ari_twin.base.errors import ConfigError
from ari_twin.base.jsonio import write_json
from ari_twin.learning.envs.racer import EPISODE_STEPS, RacerEnv, RacerTask
from ari_twin.learning.evaluation.racer_references import FIXED_ACTIONS, REFERENCES, ReferenceAgent, make_reference
from ari_twin.learning.evaluation.statistics import holm_correct, normalised_score, paired_comparison
from ari_twin.learning.evaluation.verdicts import update_verdicts, verdict
from ari_twin.learning.experiments.configs import from_dict
from ari_twin.learning.experiments.entry import experiment_parser, parse_config, start_run
from ari_twin.learning.experiments.plotting import new_axes, save_figure
from ari_twin.learning.experiments.runner import run_jobs
from ari_twin.learning.experiments.tensorboard import log_scalars, run_writer
from ari_twin.learning.rl.spaces import check_spaces
from ari_twin.learning.rl.successor import ALGORITHMS, TransferAgent, TransferConfig, make_agent


@dataclass(frozen=True, kw_only=True)
class RacerTransferConfig:
    """The experiment: which agents, how many tasks, steps per task, runs, seed, workers."""

    agents: tuple[str, ...] = ALGORITHMS
    """Which agents: QL, SF-QL, SFR-QL."""
    references: tuple[str, ...] = tuple(REFERENCES)
    """References run on the same tasks and worlds: random, straight, left, right (they ignore the task) and
    oracle (model-predictive control told the task and the car's state)."""
    tasks: int = 8
    """Tasks in each run's sequence (D6.5: 37)."""
    steps_per_task: int = 8000
    """Environment steps per task, a multiple of the episode length."""
    runs: int = 5
    """Independent runs per agent (D6.5: 10)."""
    seed: int = 0
    """Base seed of tasks, agents and episodes."""
    workers: int = 2
    """Jobs run in parallel processes."""
    ray_address: str | None = None
    """Run the jobs on a Ray cluster at this address ('local' starts one here) instead of local processes."""
    agent: TransferConfig = field(default_factory=TransferConfig)
    """The agents' hyperparameters."""

    def validate(self) -> None:
        """Raise ValueError before any training on bad values."""
        unknown = [a for a in self.agents if a not in ALGORITHMS]
        if unknown:
            raise ValueError(f"unknown algorithm(s) {unknown}; valid: {', '.join(ALGORITHMS)}")
        unknown = [r for r in self.references if r not in REFERENCES]
        if unknown:
            raise ValueError(f"unknown reference(s) {unknown}; valid: {', '.join(REFERENCES)}")
        if self.tasks < 1 or self.runs < 1 or self.workers < 1:
            raise ValueError(f"tasks, runs and workers must be >= 1, got {self.tasks}, {self.runs}, {self.workers}")
        if self.steps_per_task < EPISODE_STEPS or self.steps_per_task % EPISODE_STEPS:
            raise ValueError(
                f"steps_per_task must be a positive multiple of {EPISODE_STEPS}, got {self.steps_per_task}"
            )
        self.agent.validate()
        env = RacerEnv()
        for name in self.agents:
            check_spaces(name, env.observation_space, env.action_space)


def task_sequence(config: RacerTransferConfig, run: int) -> list[RacerTask]:
    """The tasks of one run, drawn from (seed, run) only."""
    rng = np.random.default_rng([config.seed, run])
    return [RacerTask.sample(rng) for _ in range(config.tasks)]


def episode_seed(seed: int, run: int, episode: int) -> int:
    """The world seed of one episode: distinct for every (seed, run, episode), shared by every agent."""
    return int(np.random.SeedSequence([seed, run, episode]).generate_state(1)[0])


def run_agent(config: RacerTransferConfig, algorithm: str, run: int, out: Path | None = None) -> list[float]:
    """Episode returns (tasks * episodes per task,) of one agent or reference in one run; logged to TensorBoard
    under out."""
    torch.set_num_threads(1)
    writer = run_writer(out, f"{algorithm}_run{run}") if out is not None else None
    env = RacerEnv()
    seed = config.seed * 1000 + run
    agent: TransferAgent | ReferenceAgent = (
        make_reference(algorithm, env, seed)
        if algorithm in REFERENCES
        else make_agent(algorithm, 120, 3, 3, config.agent, seed)
    )
    returns = []
    episode, start = 0, time.perf_counter()
    for task in task_sequence(config, run):
        agent.start_task(task)
        for _ in range(config.steps_per_task // EPISODE_STEPS):
            state, _ = env.reset(seed=episode_seed(config.seed, run, episode), options={"task": task})
            total, losses = 0.0, []
            for _ in range(EPISODE_STEPS):
                action = agent.act(state)
                next_state, reward, _, _, info = env.step(action)
                loss = agent.observe(state, action, reward, next_state, info["features"])
                losses += [] if loss is None else [loss]
                state = next_state
                total += reward
            returns.append(total)
            episode += 1
            steps = episode * EPISODE_STEPS
            log_scalars(writer, "evaluation", {"return_per_episode": total}, steps)
            training = {"env_steps_per_s": steps / (time.perf_counter() - start)}
            if losses:
                training["loss"] = float(np.mean(losses))
            log_scalars(writer, "train", training, steps)
    if writer is not None:
        writer.close()
    return returns


def _job(args: tuple[RacerTransferConfig, str, int, Path]) -> tuple[str, int, list[float]]:
    config, algorithm, run, out = args
    return algorithm, run, run_agent(config, algorithm, run, out)


def summarise(config: RacerTransferConfig, returns: dict[str, np.ndarray]) -> dict:
    """Mean +- standard error over runs of the average return per episode, per task and overall, and of the
    transfer measures (transfer_measures); paired t-tests between the learning agents over runs (one
    Holm-corrected family per measure); and each agent against the references."""
    episodes = config.steps_per_task // EPISODE_STEPS
    summary: dict = {"agents": {}, "tests": {}, "transfer_tests": {}}
    measures = {name: transfer_measures(r.reshape(len(r), config.tasks, episodes)) for name, r in returns.items()}
    for name, r in returns.items():  # r: (runs, tasks * episodes)
        per_task = r.reshape(len(r), config.tasks, episodes).mean(axis=2)
        mean = mean_and_error(measures[name]["mean_return"])
        summary["agents"][name] = {
            "mean_return": mean["mean"],
            "standard_error": mean["standard_error"],
            "jumpstart": mean_and_error(measures[name]["jumpstart"]),
            "final_return": mean_and_error(measures[name]["final_return"]),
            "per_task_mean": per_task.mean(axis=0).round(2).tolist(),
        }
    learners = [name for name in returns if name not in REFERENCES]
    pairs = [(a, b) for i, a in enumerate(learners) for b in learners[i + 1 :] if len(returns[a]) > 1]
    for a, b in pairs:  # the agents of a run share its tasks and episode worlds: paired by run
        summary["tests"][f"{a} vs {b}"] = paired_comparison(returns[a].mean(axis=1), returns[b].mean(axis=1))
    holm_correct(summary["tests"])
    for key in ("jumpstart", "final_return"):
        tests = {f"{a} vs {b}": paired_comparison(measures[a][key], measures[b][key]) for a, b in pairs}
        holm_correct(tests)
        summary["transfer_tests"][key] = tests
    references = reference_returns(config, returns)
    if references:
        summary["references"] = {name: float(r.mean()) for name, r in references.items()}
        summary["references"]["best_fixed_action"] = best_fixed_action(returns)
        tests = {
            f"{a} vs {ref}": paired_comparison(returns[a].mean(axis=1), r)
            for a in learners
            for ref, r in references.items()
            if len(returns[a]) > 1
        }
        holm_correct(tests)
        summary["tests_against_references"] = tests
    if "random" in returns and "oracle" in returns:  # (R - R_random) / (R_oracle - R_random) over all episodes
        low, high = float(returns["random"].mean()), float(returns["oracle"].mean())
        for entry in summary["agents"].values():
            entry["normalised_score"] = float(normalised_score(entry["mean_return"], low, high))
    return summary


FINAL_EPISODES = 10
"""Episodes at the end of each task whose mean is the final return (a quarter of D6.5's 40)."""


def transfer_measures(returns: np.ndarray) -> dict[str, np.ndarray]:
    """Per-run measures (runs,) from episode returns (runs, tasks, episodes): the mean return ("mean_return"),
    the first episode of every task after the first ("jumpstart": what transfer brings before any learning)
    and the last FINAL_EPISODES of every task ("final_return"), after Taylor and Stone (2009, JMLR 10:1633)."""
    jumpstart = returns[:, 1:, 0] if returns.shape[1] > 1 else returns[:, :, 0]
    return {
        "mean_return": returns.mean(axis=(1, 2)),
        "jumpstart": jumpstart.mean(axis=1),
        "final_return": returns[:, :, -FINAL_EPISODES:].mean(axis=(1, 2)),
    }


def mean_and_error(values: np.ndarray) -> dict[str, float]:
    """{"mean", "standard_error"} over runs (values (runs,)); the error is 0 for one run."""
    error = float(values.std(ddof=1) / np.sqrt(len(values))) if len(values) > 1 else 0.0
    return {"mean": float(values.mean()), "standard_error": error}


def best_fixed_action(returns: dict[str, np.ndarray]) -> str | None:
    """The fixed-action reference of highest mean return over all tasks and runs (None if none ran)."""
    fixed = [name for name in returns if name in FIXED_ACTIONS]
    return max(fixed, key=lambda name: float(returns[name].mean())) if fixed else None


def reference_returns(config: RacerTransferConfig, returns: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Per-run mean returns (runs,) of the references that ran: random, the best fixed action over all tasks,
    the best fixed action chosen per task of each run, and the oracle. Both choices are made on the scored
    episodes themselves (optimistic for the references); a fixed action ignores the task, so nothing else
    could choose it."""
    episodes = config.steps_per_task // EPISODE_STEPS
    references: dict[str, np.ndarray] = {n: returns[n].mean(axis=1) for n in ("random", "oracle") if n in returns}
    best = best_fixed_action(returns)
    if best is not None:
        references["best fixed action"] = returns[best].mean(axis=1)
        fixed = [name for name in returns if name in FIXED_ACTIONS]
        per_task = np.stack([returns[name].reshape(-1, config.tasks, episodes).mean(axis=2) for name in fixed])
        references["best action per task"] = per_task.max(axis=0).mean(axis=1)  # (actions, runs, tasks) -> (runs,)
    return references


def within_task_returns(config: RacerTransferConfig, returns: np.ndarray) -> np.ndarray:
    """Return per episode of a task (runs, episodes) from (runs, tasks * episodes): the tasks after the first
    averaged (they start from a transfer), or the only task."""
    per_task = returns.reshape(len(returns), config.tasks, config.steps_per_task // EPISODE_STEPS)
    return per_task[:, 1:].mean(axis=1) if config.tasks > 1 else per_task[:, 0]


def plot(config: RacerTransferConfig, returns: dict[str, np.ndarray], path: Path) -> None:
    """Left: return per episode over environment steps; right: over the episodes of a task, averaged over the
    tasks after the first (the transfer's jumpstart at episode 1); mean +- standard error over runs; random,
    the best fixed action and the oracle dashed."""
    fig, (over_steps, within_task) = new_axes(13, 4, columns=2)
    episodes = config.steps_per_task // EPISODE_STEPS
    shown = [n for n in returns if n not in REFERENCES or n in ("random", "oracle", best_fixed_action(returns))]
    for name in shown:
        r = returns[name]
        style = {"ls": "--", "lw": 0.8} if name in REFERENCES else {}
        curves = (
            (over_steps, (np.arange(r.shape[1]) + 1) * EPISODE_STEPS, r),
            (within_task, np.arange(1, episodes + 1), within_task_returns(config, r)),
        )
        for ax, x, y in curves:
            mean = y.mean(axis=0)
            error = y.std(axis=0, ddof=1) / np.sqrt(len(y)) if len(y) > 1 else np.zeros_like(mean)
            ax.plot(x, mean, label=name, **style)
            ax.fill_between(x, mean - error, mean + error, alpha=0.25)
    for k in range(1, config.tasks):
        over_steps.axvline(k * config.steps_per_task, color="grey", lw=0.5, ls=":")
    over_steps.set_xlabel("environment steps (dotted: a new task)")
    over_steps.set_ylabel("return per episode")
    over_steps.set_title(f"Racer: {config.tasks} sequential tasks, {config.runs} runs (mean ± s.e.)")
    within_task.set_xlabel("episode of a task (tasks 2 on, averaged)")
    within_task.set_ylabel("return per episode")
    within_task.set_title("Within a task: jumpstart and learning")
    within_task.legend(fontsize=8)
    save_figure(fig, path)


D65_ORDERING = (("SFR-QL", "QL"), ("QL", "SF-QL"), ("SFR-QL", "SF-QL"))  # D6.5 Fig. 5.2: SFR-QL > QL > SF-QL


def ordering_verdicts(returns: dict[str, np.ndarray]) -> list[dict]:
    """Verdicts on D6.5's racer ordering: each "A > B" paired by run, Holm-corrected over the three."""
    tests = {
        f"racer: {a} > {b}": paired_comparison(returns[a].mean(axis=1), returns[b].mean(axis=1))
        for a, b in D65_ORDERING
        if a in returns and b in returns and len(returns[a]) > 1
    }
    holm_correct(tests)
    return [verdict(test, claim) for claim, test in tests.items()]


JOB_INDEPENDENT_FIELDS = ("agents", "references", "runs", "workers", "ray_address")
"""Config fields a finished job's returns do not depend on: a resumed run may change them."""


def _run_path(out: Path, algorithm: str, run: int) -> Path:
    return out / "runs" / f"{algorithm}_run{run}.json"


def check_resumable(config: RacerTransferConfig, out: Path) -> None:
    """ConfigError if `out` holds finished jobs made with a config that differs in a field their returns
    depend on (tasks, steps per task, seed, the agents' hyperparameters); fields added since keep their
    defaults in the saved config."""
    saved_path = out / "config.json"
    if not saved_path.is_file() or not any((out / "runs").glob("*_run*.json")):
        return
    saved = asdict(from_dict(RacerTransferConfig, json.loads(saved_path.read_text()), str(saved_path)))
    current = asdict(config)
    changed = [k for k in current if k not in JOB_INDEPENDENT_FIELDS and saved[k] != current[k]]
    if changed:
        raise ConfigError(
            f"{out}: its finished jobs were made with other {', '.join(changed)}; use another --out or --restart"
        )


def run_experiment(config: RacerTransferConfig, out: Path, restart: bool = False) -> dict:
    """Run every (agent, run) job not yet in out/runs/ (all of them if `restart`) and write config.json,
    returns.json, summary.json and returns.png into out."""
    config.validate()
    if not restart:
        check_resumable(config, out)
    command = start_run(out, config)
    names = (*config.agents, *config.references)
    results: dict[str, dict[int, list[float]]] = {name: {} for name in names}
    jobs = []
    for run in range(config.runs):
        for name in names:
            path = _run_path(out, name, run)
            if path.is_file() and not restart:
                results[name][run] = json.loads(path.read_text())
            else:
                jobs.append((config, name, run, out))
    print(f"{config.runs * len(names) - len(jobs)} racer jobs already done; running {len(jobs)}")
    for name, run, returns in tqdm(
        run_jobs(_job, jobs, config.workers, config.ray_address), total=len(jobs), desc="racer jobs", unit="job"
    ):
        write_json(_run_path(out, name, run), returns, indent=None)
        results[name][run] = returns
    arrays = {name: np.array([runs[r] for r in sorted(runs)]) for name, runs in results.items()}
    with atomic_output(out / "returns.json") as tmp:
        tmp.write_text(json.dumps({name: a.round(3).tolist() for name, a in arrays.items()}))
    summary = summarise(config, arrays)
    summary["command"] = command
    with atomic_output(out / "summary.json") as tmp:
        tmp.write_text(json.dumps(summary, indent=2))
    plot(config, arrays, out / "returns.png")
    return summary


def analyse(config: RacerTransferConfig, out: Path, verdicts: Path) -> dict:
    """Summary, plot and verdicts from the returns.json of a finished run in `out` (no training)."""
    arrays = {name: np.array(r) for name, r in json.loads((out / "returns.json").read_text()).items()}
    summary = {**summarise(config, arrays), "command": json.loads((out / "summary.json").read_text())["command"]}
    with atomic_output(out / "summary.json") as tmp:
        tmp.write_text(json.dumps(summary, indent=2))
    plot(config, arrays, out / "returns.png")
    update_verdicts(verdicts, ordering_verdicts(arrays))
    return summary


def main() -> None:
    """Command line: a config file (e.g. a run's saved config.json) and/or flags overriding its fields."""
    parser = experiment_parser(__doc__, Path("results/racer_transfer"), RacerTransferConfig)
    parser.add_argument("--verdicts", type=Path, default=None, help="default: OUT/verdicts.json")
    parser.add_argument("--analyse-only", action="store_true", help="redo summary, plot and verdicts from returns.json")
    parser.add_argument("--restart", action="store_true", help="run every job again (default: resume from runs/)")
    args, config = parse_config(parser, RacerTransferConfig)
    args.verdicts = args.verdicts or args.out / "verdicts.json"
    if args.analyse_only:
        summary = analyse(config, args.out, args.verdicts)
    else:
        run_experiment(config, args.out, args.restart)
        summary = analyse(config, args.out, args.verdicts)
    for name, s in summary["agents"].items():
        print(
            f"{name:8s} mean return per episode {s['mean_return']:.1f} ± {s['standard_error']:.1f}, jumpstart "
            f"{s['jumpstart']['mean']:.1f}, final {s['final_return']['mean']:.1f}"
        )
    for pair, test in {**summary["tests"], **summary.get("tests_against_references", {})}.items():
        print(
            f"{pair}: difference {test['mean_difference']:+.1f}, paired t = {test['t']:.2f}, p = {test['p']:.3g}, "
            f"Holm {test['p_holm']:.3g}"
        )


if __name__ == "__main__":
    main()
