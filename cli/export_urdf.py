"""`ari-twin export-urdf OUT`: ARI as URDF (primitive geometry), with the vendor's link and joint names."""

from __future__ import annotations

import argparse

from ari_twin.base.argtypes import output_file
from ari_twin.models import SCENE_XML
from ari_twin.sim.robot import load_model
from ari_twin.sim.urdf_export import write_urdf

NAME = "export-urdf"
HELP = "write ARI as URDF (primitive geometry)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """OUT."""
    parser.add_argument("out", type=output_file(".urdf"), help="output .urdf")


def run(args: argparse.Namespace) -> int:
    """Write the URDF."""
    print(f"wrote {write_urdf(load_model(SCENE_XML), args.out)}")
    return 0
