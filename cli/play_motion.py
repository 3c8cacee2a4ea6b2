"""`ari-twin play-motion NAME --video OUT.mp4`: any play_motion motion on the twin, recorded."""

from __future__ import annotations

import argparse

from ari_twin.base.argtypes import input_file, output_file
from ari_twin.cli.motion_video import add_video_arguments, load_named, render_motions_from
from ari_twin.sim.motion_library import default_motions_path

NAME = "play-motion"
HELP = "play a play_motion motion and record a video"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """NAME, --motions, --video and the video options."""
    parser.add_argument("name")
    parser.add_argument(
        "--motions", type=input_file(".yaml", ".yml"), default=None, help="play_motion YAML (default: PAL's library)"
    )
    parser.add_argument("--video", type=output_file(".mp4"), required=True, help="output .mp4")
    add_video_arguments(parser)


def run(args: argparse.Namespace) -> int:
    """Play the motion and write the video."""
    motions = load_named(args.motions or default_motions_path(), [args.name])
    print(f"wrote {render_motions_from(args, motions, args.video)}")
    return 0
