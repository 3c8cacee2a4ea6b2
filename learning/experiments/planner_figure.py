"""The figure of the planner experiments: each policy's return minus the script's, world by world.

`python -m ari_twin.learning.experiments.planner_figure RESULTS_DIR ... --out FILE.png` reads the results.json of
`planning_oracle` runs (the planner on run-policy's worlds) and of `rollout_policy` runs (the learned policy on
the same worlds) and draws, per run, the paired differences from the best fixed script (one dot a world) with
their mean and bootstrap 95 % CI (`statistics.paired_comparison`).
"""

from __future__ import annotations

import argparse
import json
import textwrap
from pathlib import Path

import numpy as np

from ari_twin.base.errors import ConfigError
from ari_twin.learning.evaluation.statistics import paired_comparison
from ari_twin.learning.experiments.plotting import new_axes, save_figure


def against_script(results_dir: Path) -> tuple[np.ndarray, np.ndarray]:
    """(policy returns (W,), best fixed script's returns (W,)) on run-policy's worlds, from either experiment's
    results.json; ConfigError naming the folder if it holds neither."""
    path = results_dir / "results.json"
    if not path.is_file():
        raise ConfigError(f"{results_dir}: no results.json")
    results = json.loads(path.read_text())
    if "run_policy" in results:
        part = results["run_policy"]
        return np.array(part["planner"]), np.array(part["references"]["best-fixed"])
    if "evaluation" in results and "learned" in results["evaluation"]:
        part = results["evaluation"]
        return np.array(part["learned"]), np.array(part["best-fixed"])
    raise ConfigError(f"{path} is neither a planning_oracle nor a rollout_policy result")


def plot(runs: dict[str, tuple[np.ndarray, np.ndarray]], path: Path) -> None:
    """One column a run: the per-world differences from the script, their mean and 95 % CI."""
    fig, ax = new_axes(1.8 + 1.6 * len(runs), 4.0)
    rng = np.random.default_rng(0)  # horizontal jitter of the dots only
    for x, (policy, script) in enumerate(runs.values()):
        difference = policy - script
        comparison = paired_comparison(policy, script)
        low, high = comparison["ci95"]
        mean = comparison["mean_difference"]
        ax.scatter(x + rng.uniform(-0.15, 0.15, len(difference)), difference, s=12, color="0.6", zorder=1)
        ax.errorbar(x, mean, [[mean - low], [high - mean]], fmt="o", color="tab:red", capsize=6, zorder=2)
        ax.annotate(f"{mean:+.1f}\np {comparison['p']:.1g}", (x + 0.22, mean), fontsize=8, va="center")
    ax.axhline(0.0, color="k", lw=0.8)
    labels = [textwrap.fill(name.replace("_", " "), 16) for name in runs]  # folder names, wrapped
    ax.set_xticks(range(len(runs)), labels, fontsize=8)
    ax.set_xlim(-0.5, len(runs) - 0.2)
    ax.set_ylabel("return − best fixed script's (same world)")
    ax.set_title("run-policy's worlds: each dot a world, red: mean and 95 % CI", fontsize=9)
    save_figure(fig, path)


def main() -> None:
    """Command line: the folders in order, the figure's path."""
    parser = argparse.ArgumentParser(description=(__doc__ or "").split("\n")[0])
    parser.add_argument("results", nargs="+", type=Path, help="planning_oracle or rollout_policy results folders")
    parser.add_argument("--out", type=Path, required=True, help="the figure (.png)")
    args = parser.parse_args()
    try:
        runs = {folder.name: against_script(folder) for folder in args.results}
    except ConfigError as err:
        parser.error(str(err))
    plot(runs, args.out)


if __name__ == "__main__":
    main()
