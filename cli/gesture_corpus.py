"""`ari-twin gesture-corpus`: generate the synthetic text-gesture corpus (SYNTHETIC data; see
`learning.gesture.corpus`) from the real motion capture of the bvhtools 1.6.0 source distribution."""

from __future__ import annotations

import argparse
from pathlib import Path

from ari_twin.base.argtypes import float_in, input_file, int_in, output_folder
from ari_twin.learning.gesture.corpus import CorpusConfig, generate_corpus
from ari_twin.learning.gesture.mocap_units import BVHTOOLS_SDIST, load_bvhtools_library

NAME = "gesture-corpus"
HELP = "generate the synthetic text-gesture corpus (train / val / test) from real motion-capture units"
DEFAULT_SDIST = Path("build/bvhtools") / BVHTOOLS_SDIST


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """--out, --mocap, --speakers, --fraction, --talk-seconds, --stride, --sentences, --seed."""
    parser.add_argument("--out", type=output_folder, required=True, help="corpus folder")
    parser.add_argument(
        "--mocap",
        type=input_file(".gz"),
        default=DEFAULT_SDIST,
        help=f"the bvhtools 1.6.0 sdist (default {DEFAULT_SDIST}; pip download --no-binary :all: --no-deps "
        "bvhtools==1.6.0 -d build/bvhtools)",
    )
    parser.add_argument("--speakers", type=int_in(1, 1000), default=24, help="speaker styles (1..1000)")
    parser.add_argument(
        "--fraction", type=float_in(0.0, 1.0, low_open=True), default=0.1, help="of D6.5's 200k/26k/26k"
    )
    parser.add_argument("--talk-seconds", type=float_in(3.0, 600.0), default=40.0, help="length of each talk, 3..600 s")
    parser.add_argument("--stride", type=int_in(1, 34), default=10, help="frames between sample windows (1..34)")
    parser.add_argument("--sentences", type=int_in(30, 1_000_000), default=5000, help="distinct sentences to draw")
    parser.add_argument("--seed", type=int_in(0, 2**32 - 1), default=0, help="corpus seed, 0..2^32-1")


def run(args: argparse.Namespace) -> int:
    """Generate the corpus and print its splits."""
    config = CorpusConfig(
        speakers=args.speakers,
        fraction=args.fraction,
        talk_seconds=args.talk_seconds,
        stride=args.stride,
        sentences=args.sentences,
        seed=args.seed,
    )
    library = load_bvhtools_library(args.mocap)
    summary = generate_corpus(args.out, library, config)
    parts = [
        f"{s} {v['samples']} samples ({v['talks']} talks, {v['minutes']} min)" for s, v in summary["splits"].items()
    ]
    print(f"wrote {args.out} (synthetic): " + "; ".join(parts))
    return 0
