"""Two variants of a meta_social experiment on the same test tasks and worlds, paired by (seed, task).

Run: `python -m ari_twin.learning.experiments.compare_runs A B [--method rbf]` with A and B two run folders
(`<out>/<family>/runs`) of the same family, test tasks and evaluation worlds, e.g. residual actions with and
without reward features in the context. The seeds both hold are paired: per (seed, task) the mean return
over the common evaluation worlds of A minus B, and per seed the mean over tasks; for the kept policies
("final") and, where both runs have them, the last ones ("final_last"). Prints JSON.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from ari_twin.base.errors import ConfigError
from ari_twin.learning.experiments.meta_social import final_returns, paired_by_seed_and_task


def load_runs(folder: Path, method: str) -> dict[int, dict]:
    """{seed: run} of `method`'s jobs in a runs/ folder (`<method>_seed<s>.json`); ConfigError if it holds none."""
    runs = {
        int(path.stem.rpartition("seed")[2]): json.loads(path.read_text())
        for path in folder.glob(f"{method}_seed*.json")
    }
    if not runs:
        raise ConfigError(f"{folder}: no {method}_seed*.json runs")
    return runs


def per_task(run: dict, key: str) -> np.ndarray:
    """A run's mean return per test task (tasks,) over the evaluation worlds, of its "final" or "final_last"."""
    return np.mean(final_returns(run[key]), axis=1)


def compare_runs(a: dict[int, dict], b: dict[int, dict]) -> dict:
    """A - B paired by (seed, task) and by seed over the seeds both hold, for the kept and the last policies."""
    seeds = sorted(set(a) & set(b))
    if not seeds:
        raise ConfigError(f"no seed in both: {sorted(a)} against {sorted(b)}")
    result: dict = {"seeds": seeds}
    for label, key in (("kept", "final"), ("last", "final_last")):
        if not all(key in a[s] and key in b[s] for s in seeds):
            continue
        ours, theirs = [per_task(a[s], key) for s in seeds], [per_task(b[s], key) for s in seeds]
        if any(x.shape != y.shape for x, y in zip(ours, theirs)):
            raise ConfigError(
                f"the runs hold different numbers of test tasks: {ours[0].shape} against {theirs[0].shape}"
            )
        result[label] = {
            "a_mean": float(np.mean(ours)),
            "b_mean": float(np.mean(theirs)),
            **paired_by_seed_and_task(ours, theirs),
        }
    return result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("a", type=Path, help="runs/ folder of variant A")
    parser.add_argument("b", type=Path, help="runs/ folder of variant B (the baseline)")
    parser.add_argument("--method", default="rbf", help="rbf | matched | pearl | sac_200 | oracle (default rbf)")
    args = parser.parse_args()
    try:
        print(json.dumps(compare_runs(load_runs(args.a, args.method), load_runs(args.b, args.method)), indent=2))
    except ConfigError as error:
        parser.exit(2, f"compare_runs: {error}\n")


if __name__ == "__main__":
    main()
