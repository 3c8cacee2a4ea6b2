"""`ari-twin run-policy [CHECKPOINT | --scripted NAME] --env gaze|social-nav [--task SPEC] [--episodes N --json |
--video OUT.mp4] [--perceived]`: a trained policy or a scripted reference drives ARI, scored over episodes or on video.

The work (and torch) is imported only when the command runs, so the other commands start quickly.
"""

from __future__ import annotations

import argparse
import json

from ari_twin.base.argtypes import input_file, int_in, output_file

NAME = "run-policy"
HELP = "a trained PEARL policy or a scripted reference drives ARI (gaze or social-nav): scored, or as a video"
ENVS = ("gaze", "social-nav")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """CHECKPOINT or --scripted, --env, --family, --task, --seed, --episodes, --json, --video, --perceived."""
    parser.add_argument(
        "checkpoint",
        nargs="?",
        type=input_file(".pt"),
        help="a policy_*.pt written by ari_twin.learning.experiments.meta_social",
    )
    parser.add_argument(
        "--scripted",
        default=None,
        help="a scripted reference instead of a checkpoint: still | random | best-fixed | go-to-goal | sweep | "
        "any name of evaluation.scripted (e.g. look-at:0.5,0) | planner (social-nav: the clairvoyant rollout "
        "planner over best-fixed, an upper reference, about 12 s an episode)",
    )
    parser.add_argument("--env", required=True, choices=ENVS)
    parser.add_argument(
        "--family",
        default=None,
        help="reward family (default: the checkpoint's, else gaze-convex, gaze-mlp, nav-convex)",
    )
    parser.add_argument(
        "--task", default=None, help="convex:w1,w2,... | convex-seed:N | mlp-seed:N | task JSON (default: seed 0)"
    )
    parser.add_argument("--seed", type=int_in(0, 2**32 - 1), default=0, help="which common worlds: 0..2^32-1")
    parser.add_argument("--episodes", type=int_in(1, 10_000), default=20, help="episodes scored (1..10000)")
    parser.add_argument("--json", action="store_true", help="print the scores as JSON only")
    parser.add_argument("--video", type=output_file(".mp4"), default=None, help="render one episode to this .mp4")
    parser.add_argument(
        "--perceived",
        action="store_true",
        help="gaze: landmark heatmaps from the perception network on the rendered head camera (physics fidelity)",
    )


def run(args: argparse.Namespace) -> int:
    """Score the policy over --episodes worlds (or render one episode with --video) and print the summary."""
    from ari_twin.cli.policy_runs import PolicyRun, record_video, score

    scripted = {"go-to-goal": "go-to-goal:1", "sweep": "sweep:1"}.get(args.scripted, args.scripted)
    run_spec = PolicyRun(
        env=args.env,
        checkpoint=args.checkpoint,
        scripted=scripted,
        task=args.task,
        family=args.family,
        seed=args.seed,
        perceived=args.perceived,
    )
    if args.video is not None:
        path, summary = record_video(run_spec, args.video)
        print(json.dumps(summary, indent=2))
        print(f"wrote {path}")
        return 0
    result = score(run_spec, args.episodes)
    if args.json:
        print(json.dumps(result))
        return 0
    for episode in result["episodes"]:
        print(f"world {episode['seed']:>10d}  return {episode['return']:9.2f}")
    print(f"{result['policy']} on {result['family']}: mean return {result['mean_return']:.2f} over {args.episodes}")
    return 0
