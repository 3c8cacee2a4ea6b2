"""Two racer_transfer runs on the same tasks and worlds, paired by run: an ablation against its baseline.

Run: `python -m ari_twin.learning.experiments.racer_compare A B` with A and B two racer_transfer output folders
made with the same tasks, steps per task and seed, so that run r of both has the same task sequence and episode
worlds (e.g. A with `--agent.gpi false`, B the run it ablates). For every learning agent of A against every one
of B (references left out), over the runs both hold: A - B of the mean return, the jumpstart and the final
return (transfer_measures), with bootstrap 95 % CIs and paired t-tests, Holm-corrected over the pairs of each
measure. Prints JSON; `--plot FILE.png` also draws both runs' agents within a task.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from ari_twin.base.errors import ConfigError
from ari_twin.learning.envs.racer import EPISODE_STEPS
from ari_twin.learning.evaluation.racer_references import REFERENCES
from ari_twin.learning.evaluation.statistics import holm_correct, paired_comparison
from ari_twin.learning.experiments.configs import load_config
from ari_twin.learning.experiments.plotting import new_axes, save_figure
from ari_twin.learning.experiments.racer_transfer import RacerTransferConfig, transfer_measures, within_task_returns

SHARED_FIELDS = ("tasks", "steps_per_task", "seed")
"""Config fields that fix the task sequences and episode worlds: both runs must agree on them."""


def load_run(folder: Path) -> tuple[RacerTransferConfig, dict[str, np.ndarray]]:
    """A finished run's config and its learning agents' per-episode returns {agent: (runs, tasks * episodes)};
    ConfigError if the folder lacks config.json or returns.json."""
    missing = [name for name in ("config.json", "returns.json") if not (folder / name).is_file()]
    if missing:
        raise ConfigError(f"{folder}: no {' or '.join(missing)} (not a finished racer_transfer run)")
    config = load_config(RacerTransferConfig, folder / "config.json")
    returns = json.loads((folder / "returns.json").read_text())
    return config, {name: np.array(r, float) for name, r in returns.items() if name not in REFERENCES}


def compare(
    config_a: RacerTransferConfig,
    returns_a: dict[str, np.ndarray],
    config_b: RacerTransferConfig,
    returns_b: dict[str, np.ndarray],
) -> dict:
    """{"runs": n, measure: {"A_agent - B_agent": paired_comparison + p_holm}} over the first n runs both hold;
    ConfigError if the runs differ in tasks, steps per task or seed."""
    differing = [f for f in SHARED_FIELDS if getattr(config_a, f) != getattr(config_b, f)]
    if differing:
        raise ConfigError(f"the runs differ in {', '.join(differing)}, so their tasks and worlds are not the same")
    runs = min(len(r) for r in (*returns_a.values(), *returns_b.values()))
    if runs < 2:
        raise ConfigError(f"a paired comparison needs at least 2 runs in both, got {runs}")
    shape = (runs, config_a.tasks, config_a.steps_per_task // EPISODE_STEPS)
    measures_a = {name: transfer_measures(r[:runs].reshape(shape)) for name, r in returns_a.items()}
    measures_b = {name: transfer_measures(r[:runs].reshape(shape)) for name, r in returns_b.items()}
    result: dict = {"runs": runs}
    for key in ("mean_return", "jumpstart", "final_return"):
        tests = {
            f"{a} - {b}": {
                "a_mean": float(ma[key].mean()),
                "b_mean": float(mb[key].mean()),
                **paired_comparison(ma[key], mb[key]),
            }
            for a, ma in measures_a.items()
            for b, mb in measures_b.items()
        }
        holm_correct(tests)
        result[key] = tests
    return result


def plot_within_task(config: RacerTransferConfig, runs: dict[str, dict[str, np.ndarray]], path: Path) -> None:
    """Return per episode of a task (tasks 2 on, averaged), mean +- s.e. over the runs, of every agent of each
    run in `runs` ({label: returns}); one colour an agent, the first run's solid, the others' dashed."""
    fig, ax = new_axes(7, 4)
    episodes = config.steps_per_task // EPISODE_STEPS
    x = np.arange(1, episodes + 1)
    names = list(dict.fromkeys(name for returns in runs.values() for name in returns))
    for index, (label, returns) in enumerate(runs.items()):
        for name, r in returns.items():
            y = within_task_returns(config, r)
            mean, error = y.mean(axis=0), y.std(axis=0, ddof=1) / np.sqrt(len(y))
            colour = f"C{names.index(name)}"
            ax.plot(x, mean, color=colour, ls="-" if index == 0 else "--", label=f"{name} ({label})")
            ax.fill_between(x, mean - error, mean + error, color=colour, alpha=0.15)
    ax.set_xlabel("episode of a task (tasks 2 on, averaged)")
    ax.set_ylabel("return per episode")
    ax.set_title(f"Racer, {config.tasks} tasks: within a task (mean ± s.e. over runs)", fontsize=10)
    ax.legend(fontsize=8)
    save_figure(fig, path)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("a", type=Path, help="racer_transfer output folder of variant A")
    parser.add_argument("b", type=Path, help="racer_transfer output folder of variant B (the baseline)")
    parser.add_argument("--plot", type=Path, default=None, help="also draw both within a task into this .png")
    args = parser.parse_args()
    try:
        (config_a, returns_a), (config_b, returns_b) = load_run(args.a), load_run(args.b)
        result = compare(config_a, returns_a, config_b, returns_b)
    except (ConfigError, ValueError) as error:
        parser.exit(2, f"racer_compare: {error}\n")
    if args.plot:
        runs = result["runs"]
        cut = {args.a.name: returns_a, args.b.name: returns_b}
        plot_within_task(config_a, {k: {n: r[:runs] for n, r in v.items()} for k, v in cut.items()}, args.plot)
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
