"""Validate PEARL, RBF-PEARL and the parameter-matched PEARL on the point robot's half-circle goals.

Run: `python -m ari_twin.learning.experiments.pearl_point_robot [--iterations 40 --seeds 0,1
--out results/pearl_point_robot]`. Meta-training and meta-test as in `ari_twin.learning.experiments.meta_rl`:
each iteration collects, for 5 training tasks,
with z from the posterior of that task's recent transitions, then takes 50 gradient steps on
meta-batches of 10 tasks (64 context transitions, 64 RL transitions each). Meta-test on held-out goals, as D6.5
describes: explore 200 steps with z drawn from the prior, take z as the mean of the posterior means of
that context, record one evaluation episode; compare with the same policy given z from the prior.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from ari_twin.base.atomic import atomic_output
from ari_twin.learning.envs.point_robot import PointRobotEnv, sample_goal_angles
from ari_twin.learning.experiments import meta_rl
from ari_twin.learning.experiments.entry import exact_command, experiment_parser, parse_config, start_run
from ari_twin.learning.experiments.meta_rl import MetaConfig
from ari_twin.learning.experiments.plotting import new_axes, save_figure
from ari_twin.learning.experiments.runner import run_jobs
from ari_twin.learning.experiments.tensorboard import run_writer


def _tasks(config: MetaConfig) -> tuple[list[float], list[float]]:
    """Training and test goal angles, fixed by their own seeds."""
    train = sample_goal_angles(np.random.default_rng(1000), config.train_tasks)
    test = sample_goal_angles(np.random.default_rng(2000), config.test_tasks)
    return [float(a) for a in train], [float(a) for a in test]


def meta_train(config: MetaConfig, conditioning: str, seed: int, out: Path | None = None) -> dict:
    """Meta-train one agent on the point robot; its meta-test curve and final meta-test (TensorBoard under out)."""
    writer = run_writer(out, f"{conditioning}_seed{seed}") if out is not None else None
    train, test = _tasks(config)
    result = meta_rl.meta_train(config, PointRobotEnv(), train, test, conditioning, seed, writer)
    if writer is not None:
        writer.close()
    return {"curve": [(iteration, metrics) for iteration, _, metrics in result["curve"]], "final": result["final"]}


def sac_200(config: MetaConfig, seed: int) -> float:
    """D6.5's SAC-200 baseline on the test goals: mean return of one episode per task."""
    return float(np.mean(meta_rl.sac_200(config, PointRobotEnv(), _tasks(config)[1], seed)))


def _job(args: tuple[MetaConfig, str, int, Path]) -> tuple[str, int, dict]:
    config, conditioning, seed, out = args
    return conditioning, seed, meta_train(config, conditioning, seed, out)


def main() -> None:
    """Command line: meta-train every conditioning and seed in parallel processes; write results and a plot."""
    parser = experiment_parser(__doc__, Path("results/pearl_point_robot"), MetaConfig)
    parser.add_argument("--sac-200-only", action="store_true", help="run only the SAC-200 baseline")
    args, config = parse_config(parser, MetaConfig)
    if args.sac_200_only:
        baseline = {"sac_200_return": {s: sac_200(config, s) for s in config.seeds}, "command": exact_command()}
        with atomic_output(args.out / "sac_200.json") as tmp:
            tmp.write_text(json.dumps(baseline, indent=2))
        print(f"SAC-200: {baseline['sac_200_return']}")
        return
    command = start_run(args.out, config)
    jobs = [(config, c, s, args.out) for c in config.conditionings for s in config.seeds]
    runs_done = run_jobs(_job, jobs, config.workers, config.ray_address)
    results = list(tqdm(runs_done, total=len(jobs), desc="meta-training", unit="run"))
    runs = {c: {s: r for cc, s, r in results if cc == c} for c in config.conditionings}
    summary: dict[str, Any] = {
        c: {
            "adapted_return": float(np.mean([r["final"]["adapted_return"] for r in runs[c].values()])),
            "prior_return": float(np.mean([r["final"]["prior_return"] for r in runs[c].values()])),
        }
        for c in config.conditionings
    }
    summary["command"] = command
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
