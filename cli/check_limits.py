"""`ari-twin check-limits TRAJ`: a trajectory (.npz, or every motion of a play_motion .yaml) against ARI's limits."""

from __future__ import annotations

import argparse
import json

from ari_twin.base.argtypes import input_file
from ari_twin.gesture_retarget.limit_check import (
    check_trajectory,
    load_any_trajectories,
    violations_json,
    violations_table,
)

NAME = "check-limits"
HELP = "check a trajectory (.npz or play_motion .yaml) against ARI's limits"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """TRAJ, --json."""
    parser.add_argument(
        "trajectory", type=input_file(".npz", ".yaml", ".yml"), help="trajectory .npz or play_motion YAML"
    )
    parser.add_argument("--json", action="store_true", help="print JSON")


def run(args: argparse.Namespace) -> int:
    """Print the violations; exit status 1 if there is any."""
    trajectories = load_any_trajectories(args.trajectory)
    results = {name: check_trajectory(trajectory) for name, trajectory in trajectories.items()}
    print(json.dumps(violations_json(results), indent=2) if args.json else violations_table(results))
    return 0 if not any(results.values()) else 1
