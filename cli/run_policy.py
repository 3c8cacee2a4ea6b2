"""`ari-twin run-policy CHECKPOINT --env gaze|social-nav --video OUT.mp4`: a trained policy drives ARI, on video.

The work (and torch) is imported only when the command runs, so the other commands start quickly.
"""

from __future__ import annotations

import argparse
import json

from ari_twin.base.argtypes import input_file, int_in, output_file

NAME = "run-policy"
HELP = "a trained PEARL policy drives ARI in the physics twin (gaze or social-nav), as a video"
ENVS = ("gaze", "social-nav")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """CHECKPOINT, --env, --task, --seed, --video."""
    parser.add_argument(
        "checkpoint", type=input_file(".pt"), help="a policy_*.pt written by ari_twin.learning.experiments.meta_social"
    )
    parser.add_argument("--env", required=True, choices=ENVS)
    parser.add_argument(
        "--task", default=None, help="convex:w1,w2,... | convex-seed:N | mlp-seed:N | task JSON (default: seed 0)"
    )
    parser.add_argument("--seed", type=int_in(0, 2**32 - 1), default=0, help="0..2^32-1")
    parser.add_argument("--video", type=output_file(".mp4"), required=True, help="output .mp4")


def run(args: argparse.Namespace) -> int:
    """Adapt, play one recorded episode, print its summary."""
    from ari_twin.cli.policy_video import PolicyRun, run_policy

    path, summary = run_policy(
        PolicyRun(checkpoint=args.checkpoint, env=args.env, task=args.task, seed=args.seed), args.video
    )
    print(json.dumps(summary, indent=2))
    print(f"wrote {path}")
    return 0
