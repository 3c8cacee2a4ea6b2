"""`ari-twin demo`: ARI performing PAL's motions (the twin's own where PAL's library is absent), on video."""

from __future__ import annotations

import argparse
from pathlib import Path

from ari_twin.base.argtypes import output_file
from ari_twin.cli.motion_video import add_video_arguments, load_named, render_motions_from
from ari_twin.sim.motion_library import PAL_DEMO_MOTIONS, TWIN_DEMO_MOTIONS, default_motions_path, pal_motions_path

NAME = "demo"
HELP = "a video of ARI performing PAL's motions"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """--out and the video options."""
    parser.add_argument("--out", type=output_file(".mp4"), default=Path("ari_demo.mp4"), help="output .mp4")
    add_video_arguments(parser)


def run(args: argparse.Namespace) -> int:
    """Play the demo motions and write the video."""
    pal = pal_motions_path()
    motions = load_named(*((pal, PAL_DEMO_MOTIONS) if pal else (default_motions_path(), TWIN_DEMO_MOTIONS)))
    print(f"wrote {render_motions_from(args, motions, args.out)}")
    return 0
