"""The social-navigation benchmark table: every peer policy and our SAC on every scenario, paired episodes.

Run: `python -m ari_twin.learning.experiments.social_nav_bench [--out results/social_nav_bench]
[--policies orca,dwa] [--episodes 100] [--crowdnav-episodes 500] [--workers 2]`.
Policies: the peers (`learning.navigation.peers`), and "sac" and "sac+shield", the committed checkpoint
results/checkpoints/nav_crowdnav_sac.pt (trained on the circle with 5 people; it sees the nearest 5 of
any crowd) bare and behind the safety shield; the learned ones drive ARI's base only, so they skip the
holonomic settings.
Settings: CrowdNav's circle and square crossing with 5, 10 and 20 people, and D6.5's room, the corridor,
the doorway, the frontal approach and the group to join with their default people; each with the robot
invisible and visible to the people, on ARI's base (fast fidelity); and CrowdNav's own case, circle
crossing with 5 people, also with CrowdNav's holonomic robot. The CrowdNav cases (circle crossing, 5
people) run `crowdnav_episodes` episodes, the rest `episodes`. Every policy meets the same episodes
(`learning.navigation.bench`), so success is compared pairwise with McNemar's exact test, Holm-corrected
over each setting's pairs.
Each (policy, setting) job is written to `runs/` when done, and a rerun resumes (`--restart` starts over);
`results.json` (summaries, outcomes per episode, the paired tests), `table.md` and `success.png` are
remade from `runs/` at the end.
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass
from itertools import combinations
from pathlib import Path

import numpy as np
from tqdm import tqdm

from ari_twin.base.atomic import atomic_output
from ari_twin.base.jsonio import write_json
from ari_twin.learning.evaluation.statistics import holm_correct, mcnemar
from ari_twin.learning.experiments.entry import experiment_parser, parse_config, start_run
from ari_twin.learning.experiments.plotting import new_axes, save_figure
from ari_twin.learning.experiments.runner import run_jobs
from ari_twin.learning.navigation.bench import BenchSetting, bench
from ari_twin.learning.navigation.crowd_env import LearnedNavPolicy
from ari_twin.learning.navigation.peers import PEERS, NavPolicy, make_peer
from ari_twin.learning.navigation.scenarios import BUILDERS
from ari_twin.learning.navigation.shield import ShieldedPolicy

CROSSINGS = ("circle-crossing", "square-crossing")
CHECKPOINT = Path("results/checkpoints/nav_crowdnav_sac.pt")
LEARNED = ("sac", "sac+shield")  # the checkpoint, bare and shielded
KEPT_PER_EPISODE = ("outcome", "time_to_goal_s", "min_distance_m", "personal_space_intrusion")
COLUMNS = (
    ("success_rate", ".3f"),
    ("collision_rate", ".3f"),
    ("timeout_rate", ".3f"),
    ("time_to_goal_s", ".2f"),
    ("spl", ".3f"),
    ("min_distance_m", ".2f"),
    ("personal_space_intrusion", ".3f"),
    ("min_ttc_s", ".2f"),
    ("jerk_mean_m_s3", ".2f"),
    ("path_irregularity_rad_m", ".2f"),
)


@dataclass(frozen=True, kw_only=True)
class SocialNavBenchConfig:
    """Which policies, scenarios and how many episodes."""

    policies: tuple[str, ...] = (*PEERS, *LEARNED)
    """Peer policies (names of learning.navigation.peers.PEERS) and the learned ones (sac, sac+shield)."""
    scenarios: tuple[str, ...] = tuple(BUILDERS)
    """Scenarios (names of learning.navigation.scenarios.BUILDERS)."""
    crossing_humans: tuple[int, ...] = (5, 10, 20)
    """People in the circle and square crossings."""
    episodes: int = 100
    """Episodes of each setting."""
    crowdnav_episodes: int = 500
    """Episodes of circle crossing with 5 people (CrowdNav's test set size)."""
    seed: int = 0
    """Which episodes (the same for every policy)."""
    workers: int = 2
    """Parallel processes."""

    def validate(self) -> None:
        """Raise ValueError on unknown names or counts below 1."""
        for field, valid in (("policies", (*PEERS, *LEARNED)), ("scenarios", BUILDERS)):
            unknown = [name for name in getattr(self, field) if name not in valid]
            if unknown:
                raise ValueError(f"unknown {field} {unknown}; valid: {', '.join(valid)}")
        if min(self.episodes, self.crowdnav_episodes, self.workers) < 1:
            raise ValueError("episodes, crowdnav_episodes and workers must be >= 1")
        if any(n < 0 for n in self.crossing_humans):
            raise ValueError("crossing_humans must be >= 0")

    def settings(self) -> list[BenchSetting]:
        """Every setting of the table, in its order."""
        out = []
        for scenario in self.scenarios:
            for humans in self.crossing_humans if scenario in CROSSINGS else (None,):
                crowdnav = scenario == "circle-crossing" and humans == 5
                for holonomic in (False, True) if crowdnav else (False,):
                    for visible in (False, True):
                        out.append(
                            BenchSetting(
                                scenario=scenario,
                                humans=humans,
                                visible=visible,
                                holonomic=holonomic,
                                episodes=self.crowdnav_episodes if crowdnav else self.episodes,
                                seed=self.seed,
                            )
                        )
        return out


def setting_key(setting: BenchSetting) -> str:
    """A file-name-safe name of a setting, e.g. circle-crossing_h5_invisible_ari."""
    humans = "default" if setting.humans is None else str(setting.humans)
    seen = "visible" if setting.visible else "invisible"
    robot = "holonomic" if setting.holonomic else "ari"
    return f"{setting.scenario}_h{humans}_{seen}_{robot}"


def make_policy(name: str) -> NavPolicy:
    """A peer by name, or the learned checkpoint ("sac") and the same behind the shield ("sac+shield")."""
    if name not in LEARNED:
        return make_peer(name)
    learned = LearnedNavPolicy.load(CHECKPOINT)
    return ShieldedPolicy(learned) if name == "sac+shield" else learned


def runs_for(policy: str, setting: BenchSetting) -> bool:
    """Whether the table has this policy in this setting (the learned policies drive ARI's base only)."""
    return not (policy in LEARNED and setting.holonomic)


def _job(arguments: tuple[str, dict]) -> tuple[str, dict, dict]:
    policy, setting_fields = arguments
    setting = BenchSetting(**setting_fields)
    result = bench(policy, make_policy(policy), setting)
    result["per_episode"] = [{k: m[k] for k in KEPT_PER_EPISODE} for m in result["per_episode"]]
    return policy, setting_fields, result


def paired_success_tests(results: dict[str, dict]) -> dict[str, dict]:
    """McNemar on success per common episode for every pair of policies of one setting, Holm-corrected."""
    successes = {p: np.array([m["outcome"] == "success" for m in r["per_episode"]]) for p, r in results.items()}
    tests = {f"{a} vs {b}": mcnemar(successes[a], successes[b]) for a, b in combinations(sorted(successes), 2)}
    holm_correct(tests)
    return tests


def markdown_table(table: dict[str, dict[str, dict]]) -> str:
    """One row per setting and policy: outcomes, time, path, SPL, distances, smoothness."""
    lines = [
        "| setting | policy | success | collision | timeout | time to goal [s] | SPL | min distance [m] | "
        "personal space | min TTC [s] | jerk [m/s³] | path irregularity [rad/m] |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for key, results in table.items():
        for policy, r in results.items():
            cells = [_number(r[k], spec) for k, spec in COLUMNS]
            lines.append(f"| {key} | {policy} | {' | '.join(cells)} |")
    return "\n".join(lines)


def _number(value: float | None, spec: str) -> str:
    """A table cell: the number, or a dash where it is undefined (no success, no person near)."""
    return "–" if value is None or not np.isfinite(value) else format(value, spec)


def plot(table: dict[str, dict[str, dict]], path: Path) -> None:
    """Success rate of every policy in every setting."""
    keys = list(table)
    policies = sorted({p for results in table.values() for p in results})
    fig, ax = new_axes(12, 4.5)
    width = 0.8 / max(len(policies), 1)
    for k, policy in enumerate(policies):
        rates = [table[key].get(policy, {}).get("success_rate", np.nan) or 0.0 for key in keys]
        ax.bar(np.arange(len(keys)) + (k - (len(policies) - 1) / 2) * width, rates, width, label=policy)
    ax.set_xticks(np.arange(len(keys)), keys, rotation=70, fontsize=6, ha="right")
    ax.set_ylabel("success rate")
    ax.set_ylim(0, 1.05)
    ax.set_title("policies on the benchmark scenarios (paired episodes; ARI's base unless 'holonomic')")
    ax.legend(fontsize=7, ncol=len(policies))
    save_figure(fig, path)


def main() -> None:
    """Command line: run the missing jobs, then remake the table, the tests and the plot from runs/."""
    parser = experiment_parser(__doc__, Path("results/social_nav_bench"), SocialNavBenchConfig)
    parser.add_argument("--restart", action="store_true", help="run every job again (default: resume)")
    args, config = parse_config(parser, SocialNavBenchConfig)
    command = start_run(args.out, config)
    runs = args.out / "runs"
    runs.mkdir(parents=True, exist_ok=True)
    settings = config.settings()
    jobs = [
        (policy, dataclasses.asdict(setting))
        for setting in settings
        for policy in config.policies
        if runs_for(policy, setting)
        and (args.restart or not (runs / f"{policy}__{setting_key(setting)}.json").exists())
    ]
    for policy, fields, result in tqdm(run_jobs(_job, jobs, config.workers), total=len(jobs), desc="jobs"):
        write_json(runs / f"{policy}__{setting_key(BenchSetting(**fields))}.json", result, indent=None)
    table: dict[str, dict[str, dict]] = {}
    for setting in settings:
        key = setting_key(setting)
        table[key] = {
            p: json.loads((runs / f"{p}__{key}.json").read_text()) for p in config.policies if runs_for(p, setting)
        }
    summaries = {
        key: {p: {k: v for k, v in r.items() if k != "per_episode"} for p, r in results.items()}
        for key, results in table.items()
    }
    tests = {key: paired_success_tests(results) for key, results in table.items()}
    write_json(args.out / "results.json", {"command": command, "summaries": summaries, "success_tests": tests})
    markdown = markdown_table(summaries)
    with atomic_output(args.out / "table.md") as tmp:
        tmp.write_text(f"Command: `{command}`\n\n{markdown}\n")
    plot(summaries, args.out / "success.png")
    print(markdown)


if __name__ == "__main__":
    main()
