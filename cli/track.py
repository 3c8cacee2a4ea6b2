"""`ari-twin track`: detect and track people in a fisheye video with the perception network.

Writes MOTChallenge result rows (`frame, id, x, y, w, h, score, -1, -1, -1`, 1-based frames, pixels of
the input video); optionally the tracks' 18 landmarks as JSON and an annotated video. Every output
appears whole when the run ends (temporary files, then renamed); an interrupted run leaves none.
"""

from __future__ import annotations

import argparse
from contextlib import ExitStack
from pathlib import Path
from typing import Any

import imageio.v2 as imageio
from tqdm import tqdm

from ari_twin.base.argtypes import float_in, input_file, output_file
from ari_twin.base.atomic import atomic_output
from ari_twin.base.errors import ConfigError
from ari_twin.base.jsonio import write_json
from ari_twin.perception.inference import Perceiver
from ari_twin.perception.tracker import TrackerConfig
from ari_twin.perception.video_tracking import TrackedFrame, annotate, keypoint_records, mot_rows, track_frames
from ari_twin.sim.video import write_video

NAME = "track"
HELP = "detect and track people (boxes, ids, 18 landmarks) in a fisheye video"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """VIDEO, --out, --video, --keypoints, --weights, --threshold."""
    parser.add_argument("input", type=input_file(".mp4"), metavar="VIDEO.mp4", help="the video to track people in")
    parser.add_argument("--out", type=output_file(".txt"), required=True, help="MOTChallenge rows (.txt)")
    parser.add_argument("--video", type=output_file(".mp4"), default=None, help="annotated video (.mp4)")
    parser.add_argument("--keypoints", type=output_file(".json"), default=None, help="landmarks per track (.json)")
    parser.add_argument("--weights", type=input_file(".pt"), default=None, help="network (default: the committed one)")
    parser.add_argument(
        "--threshold", type=float_in(0.0, 1.0, low_open=True), default=0.4, help="detection score to track (0, 1]"
    )


def _open(path: Path) -> tuple[Any, int, float]:
    try:
        reader: Any = imageio.get_reader(path)  # the ffmpeg plugin's reader (count_frames is its own)
        count, fps = reader.count_frames(), float(reader.get_meta_data().get("fps", 30.0))
    except (OSError, RuntimeError, ValueError, IndexError) as err:
        first_line = (str(err).strip().splitlines() or [type(err).__name__])[0]
        raise ConfigError(f"cannot read video {path}: {first_line}") from err
    if count < 1:
        raise ConfigError(f"video {path} has no frames")
    return reader, count, fps


def run(args: argparse.Namespace) -> int:
    """Track and write the outputs."""
    reader, count, fps = _open(args.input)
    perceiver = Perceiver.load(args.weights, args.threshold)
    rows: list[str] = []
    records: list[dict] = []
    tracked = track_frames((frame[..., :3] for frame in reader), perceiver, TrackerConfig(birth_score=args.threshold))

    def next_frame(i: int) -> TrackedFrame:
        try:
            frame = next(tracked)
        except StopIteration:
            raise ConfigError(f"video {args.input} ended after {i} frames; its header says {count}") from None
        rows.extend(mot_rows(frame))
        records.extend(keypoint_records(frame))
        return frame

    with ExitStack() as stack:
        stack.callback(reader.close)
        if args.video is not None:
            write_video(args.video, count, lambda i: annotate(next_frame(i)), fps, description="tracking")
        else:
            for i in tqdm(range(count), desc="tracking", unit="frame"):
                next_frame(i)
        with atomic_output(args.out) as tmp:
            tmp.write_text("".join(row + "\n" for row in rows))
        if args.keypoints is not None:
            write_json(args.keypoints, records, indent=None)
    people = len({row.split(",")[1] for row in rows})
    print(f"wrote {args.out}: {len(rows)} boxes of {people} tracks over {count} frames")
    return 0
