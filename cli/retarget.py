"""`ari-twin retarget POSES --out TRAJ.npz [--video V.mp4]`: a pose sequence onto ARI's arms and head."""

from __future__ import annotations

import argparse
from pathlib import Path

from ari_twin.controllers.joint_trajectory import save_trajectory
from ari_twin.gesture_retarget.pose_format import load_poses
from ari_twin.gesture_retarget.retarget import retarget
from ari_twin.gesture_retarget.video import render_retarget_video
from ari_twin.models import SCENE_XML
from ari_twin.sim.robot import load_model

NAME = "retarget"
HELP = "retarget a pose sequence (T, 9, 3) onto ARI's arms and head"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """POSES, --out, --video, --fps."""
    parser.add_argument("poses", type=Path, help=".npy, .npz or .json pose sequence")
    parser.add_argument("--out", type=Path, required=True, help="output joint trajectory .npz")
    parser.add_argument("--video", type=Path, default=None, help="side-by-side .mp4 of the input and ARI")
    parser.add_argument("--fps", type=float, default=None, help="frame rate of the poses (default: file's, or 15)")


def run(args: argparse.Namespace) -> int:
    """Retarget, write the trajectory, report the errors; optionally render the side-by-side video."""
    poses = load_poses(args.poses, args.fps)
    result = retarget(poses, load_model(SCENE_XML), progress=True)
    save_trajectory(args.out, result.trajectory)
    summary = result.summary()
    print(
        f"wrote {args.out}: {summary['frames']} frames, {summary['duration_s']:.2f} s; bone direction error median "
        f"{summary['median_bone_error_deg']:.2f} deg, max {summary['max_bone_error_deg']:.2f} deg; a limit was active "
        f"in {100 * summary['frames_with_limit_active']:.1f} % of frames"
    )
    if args.video:
        video, rms = render_retarget_video(poses, result.trajectory, args.video)
        print(f"wrote {video}: ARI tracked the trajectory with RMS error {rms:.4f} rad")
    return 0
