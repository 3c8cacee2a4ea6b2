"""`ari-twin nav-bench --policy NAME|CHECKPOINT --scenario NAME [--humans N] [--visible] [--holonomic] [--motion M]
[--fidelity fast|physics] [--shield [--shield-horizon S] [--shield-margin M] [--shield-replacement R]]
--episodes N --seed S [--json OUT.json] [--video OUT.mp4]`: a navigation policy scored on a benchmark scenario,
or its first episode on video (ARI in the MuJoCo world).

Every policy gets the same episodes for the same --seed (paired); see `learning.navigation`.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from ari_twin.base.argtypes import float_in, input_file, int_in, output_file
from ari_twin.base.errors import ConfigError
from ari_twin.base.jsonio import write_json

NAME = "nav-bench"
HELP = "score a navigation policy (orca, social-force, dwa, go-to-goal) on a crowd scenario: success, collisions, ..."
POLICIES = ("go-to-goal", "orca", "social-force", "dwa")  # learning.navigation.peers.PEERS (kept light to import)
REPLACEMENTS = ("nearest", "dwa")  # learning.navigation.shield.REPLACEMENTS
SCENARIOS = ("circle-crossing", "square-crossing", "room", "corridor", "doorway", "frontal-approach", "group-join")
TABLE = (
    ("success_rate", "success", ".3f"),
    ("human_collision_rate", "collision (person)", ".3f"),
    ("wall_collision_rate", "collision (wall)", ".3f"),
    ("timeout_rate", "timeout", ".3f"),
    ("time_to_goal_s", "time to goal [s]", ".2f"),
    ("path_length_m", "path length [m]", ".2f"),
    ("spl", "SPL", ".3f"),
    ("min_distance_m", "min distance [m]", ".3f"),
    ("personal_space_intrusion", "personal space intrusion", ".3f"),
    ("min_ttc_s", "min time to collision [s]", ".2f"),
    ("jerk_mean_m_s3", "mean jerk [m/s^3]", ".2f"),
    ("path_irregularity_rad_m", "path irregularity [rad/m]", ".3f"),
)


def policy_spec(text: str) -> str | Path:
    """A peer policy's name, or an existing .pt checkpoint."""
    if text in POLICIES:
        return text
    if text.lower().endswith(".pt"):
        return input_file(".pt")(text)
    raise argparse.ArgumentTypeError(f"unknown policy '{text}'; valid: {', '.join(POLICIES)}, or a .pt checkpoint")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The policy, the scenario and its people, the robot, the fidelity, the episodes, the outputs."""
    parser.add_argument(
        "--policy",
        required=True,
        type=policy_spec,
        help=f"{' | '.join(POLICIES)} | a .pt policy of ari_twin.learning.experiments.crowdnav_sac",
    )
    parser.add_argument("--scenario", required=True, choices=SCENARIOS)
    parser.add_argument("--humans", type=int_in(0, 40), default=None, help="people (0..40; default: the scenario's)")
    parser.add_argument("--visible", action="store_true", help="the people see the robot and avoid it")
    parser.add_argument("--holonomic", action="store_true", help="CrowdNav's holonomic disc robot, not ARI's base")
    parser.add_argument("--motion", choices=("orca", "social-force"), default=None, help="how the people move")
    parser.add_argument("--episodes", type=int_in(1, 100_000), default=100, help="episodes (1..100000)")
    parser.add_argument("--seed", type=int_in(0, 2**32 - 1), default=0, help="which episodes: 0..2^32-1")
    parser.add_argument(
        "--fidelity",
        choices=("fast", "physics"),
        default="fast",
        help="ARI's base kinematic, or on its wheels in MuJoCo",
    )
    parser.add_argument(
        "--shield",
        action="store_true",
        help="drive the policy behind the safety shield (learning.navigation.shield)",
    )
    parser.add_argument(
        "--shield-horizon",
        type=float_in(0.0, 60.0, low_open=True),
        default=None,
        help="with --shield: its look-ahead [s] (default: learning.navigation.shield.SHIELD_HORIZON_S)",
    )
    parser.add_argument(
        "--shield-margin",
        type=float_in(0.0, 5.0),
        default=None,
        help="with --shield: its margin to people and walls [m] (default: ...shield.SHIELD_MARGIN_M)",
    )
    parser.add_argument(
        "--shield-replacement",
        choices=REPLACEMENTS,
        default=None,
        help="with --shield: the clear command it drives instead, nearest the policy's or the dynamic window's best",
    )
    parser.add_argument("--json", type=output_file(".json"), default=None, help="write the scores to this .json")
    parser.add_argument(
        "--video", type=output_file(".mp4"), default=None, help="instead: the first episode, physics fidelity, as MP4"
    )


def run(args: argparse.Namespace) -> int:
    """Run the episodes, print the table, write --json."""
    from ari_twin.learning.navigation.bench import BenchSetting, bench, record_video
    from ari_twin.learning.navigation.crowd_env import LearnedNavPolicy
    from ari_twin.learning.navigation.peers import NavPolicy, make_peer
    from ari_twin.learning.navigation.shield import ShieldedPolicy

    tuning = {"horizon_s": args.shield_horizon, "margin_m": args.shield_margin, "replacement": args.shield_replacement}
    if not args.shield and any(v is not None for v in tuning.values()):
        raise ConfigError("--shield-horizon, --shield-margin and --shield-replacement set the shield: give --shield")
    policy: NavPolicy
    if isinstance(args.policy, Path):
        learned = LearnedNavPolicy.load(args.policy)
        if learned.config.holonomic != args.holonomic:
            robot = "the holonomic robot" if learned.config.holonomic else "ARI's base"
            raise ConfigError(f"{args.policy} drives {robot}; give --holonomic exactly when it does")
        policy, name = learned, args.policy.stem
    else:
        policy, name = make_peer(args.policy), args.policy
    if args.shield:
        shield = ShieldedPolicy(policy, **{k: v for k, v in tuning.items() if v is not None})
        policy, name = shield, f"{name}+shield"

    setting = BenchSetting(
        scenario=args.scenario,
        humans=args.humans,
        visible=args.visible,
        holonomic=args.holonomic,
        motion=args.motion,
        fidelity="physics" if args.video is not None else args.fidelity,
        episodes=args.episodes,
        seed=args.seed,
    )
    if args.video is not None:
        metrics = record_video(policy, setting, args.video)
        print(f"{name} on {args.scenario}: {metrics['outcome']} after {metrics['duration_s']:.2f} s")
        print(f"wrote {args.video}")
        return 0
    result = bench(name, policy, setting, progress=True)
    robot = "holonomic disc" if args.holonomic else "ARI's base"
    seen = "visible" if args.visible else "invisible"
    print(
        f"{name} on {args.scenario} ({robot}, robot {seen}, {args.fidelity} fidelity), "
        f"{args.episodes} episodes, seed {args.seed}"
    )
    for key, label, spec in TABLE:
        value = result[key]
        print(f"  {label:<28s} {'n/a' if not math.isfinite(value) else format(value, spec)}")
    if args.json is not None:
        write_json(args.json, result)
        print(f"wrote {args.json}")
    return 0
