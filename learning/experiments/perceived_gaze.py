"""Perception in the gaze loop (issue 13, item 7): the committed gaze policy with perceived and with projected
landmark heatmaps, on the same tasks and worlds, at the physics fidelity.

Run: `python -m ari_twin.learning.experiments.perceived_gaze [--policy results/checkpoints/gaze_mlp_rbf_pearl.pt]
[--tasks 10 --worlds 2] [--out results/perceived_gaze]`.
`AriGaze-v0` with observation="projected" makes the 18 landmark heatmaps from the people's landmarks projected
into the head camera; with "perceived" from what the perception network finds in the rendered head-camera
frame (`learning.envs.perceived_view`). Both score the reward on the true landmarks. On each of the reward
family's first `tasks` meta-test tasks the policy adapts as in meta-testing (200 exploration steps on the
task's exploration world, in the same observation mode) and plays the first `worlds` evaluation worlds;
`meta_rl.meta_test` does exactly this in meta_social. The scripted references run each world once and are
scored under every task: still and the family's best fixed policy (they never look at the heatmaps: projected
only), and the two that do, in both modes (track-faces; attend: the loudest speaker, else the faces). The policy
also plays with observation="blind" (no landmarks at all): how much it uses them in the first place. Each
(method, mode) is written to `<out>/runs/` when done; a rerun with the same policy, tasks and worlds skips
those there. `results.json` has every return and, per method, the paired differences perceived - projected
and blind - projected over (task, world) pairs with bootstrap CIs and tests, Holm-corrected together.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import torch
from tqdm import tqdm

from ari_twin.base.argtypes import input_file, int_in, output_folder
from ari_twin.base.atomic import atomic_output
from ari_twin.base.jsonio import write_json
from ari_twin.learning.envs.gaze import OBSERVATIONS
from ari_twin.learning.evaluation.episodes import run_episode, world_seeds
from ari_twin.learning.evaluation.policies import check_fits, load_pearl, reference_policy
from ari_twin.learning.evaluation.statistics import holm_correct, paired_comparison
from ari_twin.learning.experiments import meta_rl
from ari_twin.learning.experiments.entry import exact_command
from ari_twin.learning.experiments.families import FAMILIES
from ari_twin.learning.experiments.meta_rl import MetaConfig

POLICY = Path("results/checkpoints/gaze_mlp_rbf_pearl.pt")
FIXED = ("still", "best-fixed")  # scripted references that never read the heatmaps
SEEING = ("track-faces", "attend")  # scripted references that steer by them
POLICY_NAME = "RBF-PEARL"


def policy_returns(policy: Path, mode: str, tasks: int, worlds: int) -> list[list[float]]:
    """The adapted policy's returns (tasks, worlds) with observation `mode`, physics fidelity."""
    agent, metadata = load_pearl(policy, "gaze")
    family = FAMILIES[metadata["experiment"]]
    env = family.make_env(fidelity="physics", observation=mode)
    check_fits(agent, env, "gaze", policy)
    meta = MetaConfig(test_tasks=tasks)
    test = family.tasks(tasks, "test")
    try:
        return meta_rl.meta_test(agent, env, test, meta, int(metadata.get("seed", 0)), worlds)["adapted"]
    finally:
        env.close()


def scripted_returns(family_name: str, name: str, mode: str, tasks: int, worlds: int) -> list[list[float]]:
    """A scripted policy's returns (tasks, worlds): each evaluation world run once, scored under every task."""
    family = FAMILIES[family_name]
    env = family.make_env(fidelity="physics", observation=mode)
    try:
        policy = reference_policy(env, name, family_name)
        episodes = [run_episode(env, policy, s) for s in world_seeds("evaluation", worlds)]
        ranges = env.task_input_ranges()
        return [[e.score(task, ranges) for e in episodes] for task in family.tasks(tasks, "test")]
    finally:
        env.close()


def analyse(runs: dict[str, dict[str, list[list[float]]]]) -> dict:
    """Per method: mean return per mode and, for each other mode it ran, the paired difference mode - projected
    over (task, world) pairs (Holm over all of them)."""
    methods = {}
    tests = {}
    for method, modes in runs.items():
        entry: dict = {f"{mode}_mean": float(np.mean(values)) for mode, values in modes.items()}
        for mode in [m for m in modes if m != "projected" and "projected" in modes]:
            test = paired_comparison(np.ravel(modes[mode]), np.ravel(modes["projected"]))
            entry[f"{mode}_minus_projected"] = tests[f"{method}: {mode}"] = test
        methods[method] = entry
    if tests:
        holm_correct(tests)
    return methods


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--policy", type=input_file(".pt"), default=POLICY, help="a gaze RBF-PEARL checkpoint (meta_social's)"
    )
    parser.add_argument("--tasks", type=int_in(1, 1000), default=10, help="the family's first meta-test tasks")
    parser.add_argument("--worlds", type=int_in(1, 1000), default=2, help="evaluation worlds per task")
    parser.add_argument("--out", type=output_folder, default=Path("results/perceived_gaze"))
    args = parser.parse_args()
    _, metadata = load_pearl(args.policy, "gaze")  # a bad checkpoint fails before any work
    family_name = str(metadata["experiment"])
    torch.set_num_threads(1)
    runs_folder = args.out / "runs"
    runs_folder.mkdir(parents=True, exist_ok=True)
    seeing = [m for m in OBSERVATIONS if m != "blind"]
    jobs = [(s, "projected") for s in FIXED] + [(m, o) for m in (POLICY_NAME, *SEEING) for o in seeing]
    jobs.append((POLICY_NAME, "blind"))
    setting = {"policy": str(args.policy), "tasks": args.tasks, "worlds": args.worlds}
    runs: dict[str, dict[str, list[list[float]]]] = {}
    for method, mode in tqdm(jobs, desc="jobs", unit="job"):
        path = runs_folder / f"{method}_{mode}.json"
        if path.is_file() and json.loads(path.read_text())["setting"] != setting:
            parser.error(f"{path} was run with another --policy, --tasks or --worlds; use another --out")
        if not path.is_file():
            if method == POLICY_NAME:
                returns = policy_returns(args.policy, mode, args.tasks, args.worlds)
            else:
                returns = scripted_returns(family_name, method, mode, args.tasks, args.worlds)
            with atomic_output(path) as tmp:
                tmp.write_text(json.dumps({"setting": setting, "returns": returns}))
        runs.setdefault(method, {})[mode] = json.loads(path.read_text())["returns"]
    summary = {
        "command": exact_command(),
        **setting,
        "family": family_name,
        "methods": analyse(runs),
        "runs": runs,
    }
    write_json(args.out / "results.json", summary)
    for method, entry in summary["methods"].items():
        line = f"{method:12s} projected {entry['projected_mean']:8.1f}"
        for mode in ("perceived", "blind"):
            if f"{mode}_mean" in entry:
                test = entry[f"{mode}_minus_projected"]
                difference = f"{test['mean_difference']:+.1f}, p_Holm {test['p_holm']:.2g}"
                line += f"  {mode} {entry[f'{mode}_mean']:8.1f} ({difference})"
        print(line)


if __name__ == "__main__":
    main()
