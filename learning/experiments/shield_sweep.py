"""The safety shield tuned for one navigation policy (issue 15): its look-ahead and margin swept, then how it
replaces a command compared, each on episodes that neither training, validation nor the test uses, each
chosen by a rule fixed beforehand; the choices then run the benchmark's test episodes.

Run: `python -m ari_twin.learning.experiments.shield_sweep [--policy CHECKPOINT] [--horizons 0.5,1,2]
[--margins 0,0.1] [--out results/shield_sweep]`.
Every (horizon [s], margin [m]) drives the policy behind the shield (learning.navigation.shield) on
`sweep_episodes` benchmark episodes of seed `sweep_seed` at the fast fidelity (seed 2: the one the shield's
default settings were chosen on; crowdnav_sac validates on seed 1 and tests on 0); each is written to
`<out>/runs/` and a rerun skips those there. The rule: of the settings whose time to goal is within the target
(ORCA's on the test episodes, from results/social_nav_bench/runs, + 10 %), the most successful, ties broken by
fewer collisions, then by the shorter time; when none is within it, the fastest. Each of `replacements` (the
shield's ways to replace a command: nearest the policy's, or the dynamic window's best) then runs at the chosen
setting on `replacement_episodes` episodes of seed `replacement_seed`; the first is kept unless another, within
the time target and with collisions <= 0.05, is more successful (the most successful of those). Every
replacement at the chosen setting runs the test (seed 0, fast; the chosen one at the physics fidelity too, as
crowdnav_sac tests) and the chosen one is paired with the others and with the policy behind the shield's
earlier defaults (EARLIER_SHIELD) on those episodes (McNemar on success, paired t on the time where both reach
the goal) and with each peer.
`results.json` has the grid, the choices and the tests; `sweep.png` the grid's success, collisions and time.
"""

from __future__ import annotations

import dataclasses
import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from ari_twin.base.jsonio import write_json
from ari_twin.learning.evaluation.statistics import mcnemar, paired_comparison
from ari_twin.learning.experiments.crowdnav_sac import (
    PEER_RUNS,
    TEST_SEED,
    VALIDATION_SEED,
    CrowdNavSACConfig,
    paired_with_peers,
)
from ari_twin.learning.experiments.crowdnav_sac import test as crowdnav_test
from ari_twin.learning.experiments.entry import experiment_parser, parse_config, start_run
from ari_twin.learning.experiments.plotting import new_axes, save_figure
from ari_twin.learning.experiments.social_nav_bench import setting_key
from ari_twin.learning.navigation.bench import BenchSetting, bench
from ari_twin.learning.navigation.crowd_env import LearnedNavPolicy
from ari_twin.learning.navigation.peers import NavPolicy
from ari_twin.learning.navigation.shield import REPLACEMENTS, Replacement, ShieldedPolicy

TIME_ALLOWANCE = 1.10  # the target: ORCA's time to goal + 10 % (issue 15)
COLLISION_TARGET = 0.05  # the target's collision rate (issue 15)
# The shield's defaults before this sweep: look-ahead [s], margin [m], replacement.
EARLIER_SHIELD: tuple[float, float, Replacement] = (1.0, 0.1, "nearest")
SUMMARY = ("success_rate", "collision_rate", "timeout_rate", "time_to_goal_s", "personal_space_intrusion")


@dataclass(frozen=True, kw_only=True)
class ShieldSweepConfig:
    """The policy, the grid and the episodes."""

    policy: str = "results/checkpoints/nav_crowdnav_sac.pt"
    """The learned policy's checkpoint (written by crowdnav_sac)."""
    horizons: tuple[float, ...] = (0.5, 1.0, 1.5, 2.0, 3.0)
    """Shield look-aheads [s] to try."""
    margins: tuple[float, ...] = (0.0, 0.05, 0.1, 0.2, 0.3)
    """Shield margins [m] to try."""
    sweep_seed: int = 2
    """Benchmark seed of the sweep's episodes (not crowdnav_sac's validation 1 or test 0)."""
    sweep_episodes: int = 500
    """Episodes per setting in the sweep."""
    replacements: tuple[Replacement, ...] = REPLACEMENTS
    """The shield's ways to replace a command to compare at the chosen setting (the first is the default)."""
    replacement_seed: int = 3
    """Benchmark seed of the replacements' comparison (neither the sweep's nor validation's or the test's)."""
    replacement_episodes: int = 500
    """Episodes per replacement in the comparison."""
    test_episodes: int = 500
    """Test episodes of seed 0 (the peers' episodes)."""
    physics_test_episodes: int = 100
    """Of those, how many also run at the physics fidelity."""

    def validate(self) -> None:
        """Raise ValueError on a missing policy, an empty or bad grid, or bad counts."""
        if not Path(self.policy).is_file():
            raise ValueError(f"policy: {self.policy} not found")
        if not self.horizons or min(self.horizons) <= 0:
            raise ValueError(f"horizons: need one or more look-aheads > 0 s, got {self.horizons}")
        if not self.margins or min(self.margins) < 0:
            raise ValueError(f"margins: need one or more margins >= 0 m, got {self.margins}")
        if not self.replacements or not set(self.replacements) <= set(REPLACEMENTS):
            raise ValueError(f"replacements: need one or more of {', '.join(REPLACEMENTS)}, got {self.replacements}")
        counts = (self.sweep_episodes, self.replacement_episodes, self.test_episodes)
        if min(counts) < 1 or self.physics_test_episodes < 0:
            raise ValueError("sweep_, replacement_ and test_episodes must be >= 1, physics_test_episodes >= 0")
        for name in ("sweep_seed", "replacement_seed"):
            if getattr(self, name) in (TEST_SEED, VALIDATION_SEED):
                raise ValueError(f"{name}: {TEST_SEED} and {VALIDATION_SEED} are the test's and validation's seeds")


def target_time_s(policy: LearnedNavPolicy) -> float:
    """ORCA's time to goal [s] on the test episodes of the policy's setting, + 10 %."""
    setting = dataclasses.replace(policy.config.setting(), fidelity="fast")
    path = PEER_RUNS / f"orca__{setting_key(setting)}.json"
    if not path.is_file():
        raise FileNotFoundError(f"{path} not found: run the social_nav_bench experiment first")
    return TIME_ALLOWANCE * float(json.loads(path.read_text())["time_to_goal_s"])


def choose(grid: list[dict[str, Any]], target_s: float) -> dict[str, Any]:
    """The module docstring's rule over grid rows {"horizon_s", "margin_m", "success_rate", "collision_rate",
    "time_to_goal_s"}: the most successful within the time target (fewer collisions, then faster, on ties),
    else the fastest."""
    timed = [row for row in grid if np.isfinite(row["time_to_goal_s"])]
    within = [row for row in timed if row["time_to_goal_s"] <= target_s]
    if within:
        return max(within, key=lambda r: (r["success_rate"], -r["collision_rate"], -r["time_to_goal_s"]))
    return min(timed or grid, key=lambda r: r["time_to_goal_s"] if np.isfinite(r["time_to_goal_s"]) else np.inf)


def _cached_bench(policy: NavPolicy, setting: BenchSetting, path: Path) -> dict[str, Any]:
    """The policy on the setting's episodes, read from `path` when a run wrote it there, else run and written."""
    if path.is_file():
        return json.loads(path.read_text())
    start = time.perf_counter()
    result = bench("sac+shield", policy, setting)
    result["wall_s"] = time.perf_counter() - start
    write_json(path, result)
    return result


def _episodes(policy: LearnedNavPolicy, seed: int, episodes: int) -> BenchSetting:
    return dataclasses.replace(policy.config.setting(), fidelity="fast", seed=seed, episodes=episodes)


def sweep(config: ShieldSweepConfig, policy: LearnedNavPolicy, runs: Path) -> list[dict[str, Any]]:
    """Every grid setting on the sweep episodes (each cached in `runs`); the grid's rows."""
    runs.mkdir(parents=True, exist_ok=True)
    setting = _episodes(policy, config.sweep_seed, config.sweep_episodes)
    cells = [(h, m) for h in config.horizons for m in config.margins]
    rows = []
    for horizon, margin in tqdm(cells, desc="shield settings", unit="setting"):
        path = runs / f"h{horizon:g}_m{margin:g}_seed{config.sweep_seed}_n{config.sweep_episodes}.json"
        result = _cached_bench(ShieldedPolicy(policy, horizon, margin), setting, path)
        rows.append({"horizon_s": horizon, "margin_m": margin, **{k: result[k] for k in SUMMARY}})
    return rows


def compare_replacements(
    config: ShieldSweepConfig, policy: LearnedNavPolicy, chosen: dict[str, Any], runs: Path
) -> list[dict[str, Any]]:
    """Each replacement at the chosen setting on the comparison's episodes (cached in `runs`); their rows."""
    setting = _episodes(policy, config.replacement_seed, config.replacement_episodes)
    horizon, margin = chosen["horizon_s"], chosen["margin_m"]
    rows = []
    for replacement in config.replacements:
        name = f"h{horizon:g}_m{margin:g}_{replacement}_seed{config.replacement_seed}_n{config.replacement_episodes}"
        result = _cached_bench(ShieldedPolicy(policy, horizon, margin, replacement), setting, runs / f"{name}.json")
        rows.append({"replacement": replacement, **{k: result[k] for k in SUMMARY}})
    return rows


def choose_replacement(rows: list[dict[str, Any]], target_s: float) -> Replacement:
    """The module docstring's rule: the first row's replacement unless another within the time and collision
    targets is more successful (then the most successful of those)."""
    best = rows[0]
    for row in rows[1:]:
        meets = row["time_to_goal_s"] <= target_s and row["collision_rate"] <= COLLISION_TARGET
        if meets and row["success_rate"] > best["success_rate"]:
            best = row
    chosen: Replacement = best["replacement"]
    return chosen


def paired_with(a: dict, b: dict) -> dict[str, Any]:
    """Two bench results on the same episodes: McNemar on success, a paired comparison of the time [s] on the
    episodes both reach the goal."""
    won_a = np.array([m["outcome"] == "success" for m in a["per_episode"]])
    won_b = np.array([m["outcome"] == "success" for m in b["per_episode"]])
    both = won_a & won_b
    times = [np.array([m["duration_s"] for m in r["per_episode"]])[both] for r in (a, b)]
    return {"success": mcnemar(won_a, won_b), "time_to_goal_s": paired_comparison(*times)}


def plot(grid: list[dict[str, Any]], config: ShieldSweepConfig, chosen: dict[str, Any], path: Path) -> None:
    """Success, collision rate and time to goal over the grid (look-ahead × margin), the chosen cell outlined."""
    fig, axes = new_axes(13, 3.8, columns=3)
    panels = (
        ("success_rate", "success", "{:.3f}"),
        ("collision_rate", "collision", "{:.3f}"),
        ("time_to_goal_s", "time to goal [s]", "{:.2f}"),
    )
    for ax, (key, title, spec) in zip(axes, panels):
        values = np.array([[r[key] for r in grid if r["horizon_s"] == h] for h in config.horizons])
        image = ax.imshow(values, cmap="viridis", aspect="auto")
        middle = (np.nanmin(values) + np.nanmax(values)) / 2
        for (i, j), value in np.ndenumerate(values):
            shade = "k" if value > middle else "w"  # readable on viridis' light and dark ends
            ax.text(j, i, spec.format(value), ha="center", va="center", color=shade, fontsize=8)
        ax.set_xticks(range(len(config.margins)), [f"{m:g}" for m in config.margins])
        ax.set_yticks(range(len(config.horizons)), [f"{h:g}" for h in config.horizons])
        i, j = config.horizons.index(chosen["horizon_s"]), config.margins.index(chosen["margin_m"])
        ax.add_patch(_outline(j, i))
        ax.set_xlabel("margin [m]")
        ax.set_ylabel("look-ahead [s]")
        ax.set_title(title)
        fig.colorbar(image, ax=ax)
    save_figure(fig, path)


def _outline(column: int, row: int) -> Any:
    from matplotlib.patches import Rectangle

    return Rectangle((column - 0.5, row - 0.5), 1, 1, fill=False, edgecolor="red", linewidth=2)


def main() -> None:
    """Command line: sweep, choose, test, write the results."""
    parser = experiment_parser(__doc__, Path("results/shield_sweep"), ShieldSweepConfig)
    args, config = parse_config(parser, ShieldSweepConfig)
    command = start_run(args.out, config)
    start = time.perf_counter()
    policy = LearnedNavPolicy.load(Path(config.policy))
    target_s = target_time_s(policy)
    grid = sweep(config, policy, args.out / "runs")
    chosen = choose(grid, target_s)
    horizon, margin = chosen["horizon_s"], chosen["margin_m"]
    replacements = compare_replacements(config, policy, chosen, args.out / "runs")
    replacement = choose_replacement(replacements, target_s)
    tests = CrowdNavSACConfig(
        env=policy.config, test_episodes=config.test_episodes, physics_test_episodes=config.physics_test_episodes
    )
    tested = crowdnav_test(tests, ShieldedPolicy(policy, horizon, margin, replacement), "sac+tuned-shield")
    test_episodes = _episodes(policy, TEST_SEED, config.test_episodes)
    others = {
        name: bench(f"sac+shield ({name})", ShieldedPolicy(policy, horizon, margin, name), test_episodes)
        for name in config.replacements
        if name != replacement
    }
    earlier = bench("sac+shield", ShieldedPolicy(policy, *EARLIER_SHIELD), test_episodes)
    reproduce = (
        f"ari-twin nav-bench --policy {config.policy} --scenario {policy.config.scenario} --episodes "
        f"{config.test_episodes} --seed {TEST_SEED} --shield --shield-horizon {horizon:g} --shield-margin "
        f"{margin:g} --shield-replacement {replacement}"
    )
    results = {
        "command": command,
        "wall_s": time.perf_counter() - start,
        "target_time_s": target_s,
        "grid": grid,
        "chosen": chosen,
        "replacements": replacements,
        "chosen_replacement": replacement,
        "test": tested,
        "test_other_replacements": {name: {k: r[k] for k in SUMMARY} for name, r in others.items()},
        "test_earlier_shield": {k: earlier[k] for k in SUMMARY},
        "vs_other_replacements": {name: paired_with(tested["fast"], r) for name, r in others.items()},
        "vs_earlier_shield": paired_with(tested["fast"], earlier),
        "paired": paired_with_peers(tested["fast"], PEER_RUNS),
        "reproduce_test": reproduce,
    }
    write_json(args.out / "results.json", results)
    plot(grid, config, chosen, args.out / "sweep.png")
    fast = tested["fast"]
    print(
        f"chosen: look-ahead {horizon:g} s, margin {margin:g} m, replacement {replacement}; test (fast): success "
        f"{fast['success_rate']:.3f} collision {fast['collision_rate']:.3f} time {fast['time_to_goal_s']:.2f} s "
        f"(target {target_s:.2f} s)"
    )


if __name__ == "__main__":
    main()
