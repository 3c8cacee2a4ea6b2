"""The `ari-twin` command line: info, play-motion, export-urdf, retarget, check-limits, render, run-policy, demo."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path

import mujoco
import numpy as np

from controllers.ari import AriController
from controllers.joint_trajectory import save_trajectory
from controllers.play_motion import Motion, load_motions
from gesture_retarget.limit_check import check_trajectory, load_any_trajectories, violations_json, violations_table
from gesture_retarget.pose_format import load_poses
from gesture_retarget.retarget import retarget
from gesture_retarget.video import render_retarget_video
from models import SCENE_XML
from models.ari_v1 import CAMERA_RATE_HZ, JOINT_LIMITS
from sim.errors import AriTwinError
from sim.motion_library import PAL_DEMO_MOTIONS, TWIN_DEMO_MOTIONS, default_motions_path, pal_motions_path
from sim.render_world import RenderRequest, render_world
from sim.robot import load_model
from sim.simulation import Simulation
from sim.urdf_export import write_urdf
from sim.video import OffscreenRenderer, write_video
from sim.world import SCENARIOS, WorldConfig

SETTLE_S = 0.5  # still frames before and after a motion in a video [s]


def model_info(model: mujoco.MjModel) -> dict:
    """Joints, limits, actuators, sensors, cameras and sites of a model, as plain data."""
    joints = []
    for j in range(model.njnt):
        name = model.joint(j).name
        entry = {"name": name, "type": mujoco.mjtJoint(model.jnt_type[j]).name.removeprefix("mjJNT_").lower()}
        if model.jnt_limited[j]:
            entry["range_rad"] = [float(v) for v in model.jnt_range[j]]
        if name in JOINT_LIMITS:
            entry["velocity_rad_s"] = JOINT_LIMITS[name].velocity_rad_s
            entry["effort_nm"] = JOINT_LIMITS[name].effort_nm
        joints.append(entry)
    actuators = [
        {
            "name": model.actuator(a).name,
            "joint": model.joint(model.actuator_trnid[a, 0]).name,
            "ctrl_range": [float(v) for v in model.actuator_ctrlrange[a]],
            "kp": float(model.actuator_gainprm[a, 0]),
        }
        for a in range(model.nu)
    ]
    return {
        "model": model.names.split(b"\0", 1)[0].decode(),
        "timestep_s": float(model.opt.timestep),
        "mass_kg": float(model.body_subtreemass[1]) if model.nbody > 1 else 0.0,
        "joints": joints,
        "actuators": actuators,
        "sensors": [model.sensor(s).name for s in range(model.nsensor)],
        "cameras": [model.camera(c).name for c in range(model.ncam)],
        "sites": [model.site(s).name for s in range(model.nsite)],
    }


def _print_info(info: dict) -> None:
    print(f"model {info['model']}: {info['mass_kg']:.2f} kg, physics step {info['timestep_s'] * 1000:g} ms")
    print(f"{'joint':28s} {'type':6s} {'range [rad]':>20s} {'vel [rad/s]':>11s} {'effort [Nm]':>11s}")
    for j in info["joints"]:
        rng = "{:+.3f} .. {:+.3f}".format(*j["range_rad"]) if "range_rad" in j else "-"
        velocity, effort = j.get("velocity_rad_s", "-"), j.get("effort_nm", "-")
        print(f"{j['name']:28s} {j['type']:6s} {rng:>20s} {velocity:>11} {effort:>11}")
    print("actuators:", ", ".join(a["name"] for a in info["actuators"]))
    print("sensors:", ", ".join(info["sensors"]))
    print("cameras:", ", ".join(info["cameras"]))
    print("sites:", ", ".join(info["sites"]))


def render_motions(
    motions: Sequence[Motion], out: Path, *, camera: str, width: int, height: int, fps: float, quality: str
) -> Path:
    """Play motions one after another in scene.xml and record them from `camera`."""
    sim = Simulation(load_model(SCENE_XML))
    controller = AriController(sim)
    renderer = OffscreenRenderer(sim.model, width, height, quality)  # type: ignore[arg-type]
    frames_per_motion = [int((m.duration_s + 2 * SETTLE_S) * fps) + 1 for m in motions]
    schedule = [(k, i) for k, n in enumerate(frames_per_motion) for i in range(n)]
    renderer.render(sim.data, camera)  # validates the camera name before any file is opened
    start_s = sim.time_s

    def next_frame(i: int) -> np.ndarray:
        motion_index, frame_in_motion = schedule[i]
        if frame_in_motion == int(SETTLE_S * fps):
            controller.play(motions[motion_index])
        while sim.time_s < start_s + i / fps - 1e-9:  # frame i shows simulated time i / fps
            controller.step()
        return renderer.render(sim.data, camera)

    try:
        return write_video(out, len(schedule), next_frame, fps, description=out.name)
    finally:
        renderer.close()


def _retarget(args: argparse.Namespace) -> int:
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


def _check_limits(args: argparse.Namespace) -> int:
    trajectories = load_any_trajectories(args.trajectory)
    results = {name: check_trajectory(trajectory) for name, trajectory in trajectories.items()}
    print(json.dumps(violations_json(results), indent=2) if args.json else violations_table(results))
    return 0 if not any(results.values()) else 1


def _load_named(path: Path, names: Sequence[str]) -> list[Motion]:
    library = load_motions(path)
    unknown = [n for n in names if n not in library]
    if unknown:
        raise AriTwinError(f"{path}: no motion named {unknown}; valid: {sorted(library)}")
    return [library[n] for n in names]


def _video_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--camera", default="front_three_quarter", help="camera of scene.xml to record from")
    parser.add_argument("--width", type=int, default=640)
    parser.add_argument("--height", type=int, default=480)
    parser.add_argument("--fps", type=float, default=CAMERA_RATE_HZ)
    parser.add_argument("--quality", choices=("fast", "full"), default="fast")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of `ari-twin`."""
    parser = argparse.ArgumentParser(prog="ari-twin", description="MuJoCo digital twin of PAL Robotics' ARI")
    commands = parser.add_subparsers(dest="command", required=True)
    info = commands.add_parser("info", help="joints, limits, actuators, sensors, cameras, sites")
    info.add_argument("--json", action="store_true", help="print JSON")
    play = commands.add_parser("play-motion", help="play a play_motion motion and record a video")
    play.add_argument("name")
    play.add_argument("--motions", type=Path, default=None, help="play_motion YAML (default: PAL's ARI v1 library)")
    play.add_argument("--video", type=Path, required=True, help="output .mp4")
    _video_arguments(play)
    urdf = commands.add_parser("export-urdf", help="write ARI as URDF (primitive geometry)")
    urdf.add_argument("out", type=Path)
    retarget = commands.add_parser("retarget", help="retarget a pose sequence (T, 9, 3) onto ARI's arms and head")
    retarget.add_argument("poses", type=Path, help=".npy, .npz or .json pose sequence")
    retarget.add_argument("--out", type=Path, required=True, help="output joint trajectory .npz")
    retarget.add_argument("--video", type=Path, default=None, help="side-by-side .mp4 of the input and ARI")
    retarget.add_argument("--fps", type=float, default=None, help="frame rate of the poses (default: file's, or 15)")
    check = commands.add_parser(
        "check-limits", help="check a trajectory (.npz or play_motion .yaml) against ARI's limits"
    )
    check.add_argument("trajectory", type=Path)
    check.add_argument("--json", action="store_true", help="print JSON")
    world = commands.add_parser("render", help="a world with people: ARI's cameras and an observer, as one video")
    world.add_argument("--scenario", default="reception", help=f"one of: {', '.join(SCENARIOS)}")
    world.add_argument("--seconds", type=float, default=10.0)
    world.add_argument("--out", type=Path, required=True, help="output .mp4")
    world.add_argument("--views", default="fisheye,head,external", help="comma-separated: fisheye, head, external")
    world.add_argument("--annotate", action="store_true", help="boxes, ids, skeletons, speakers, the sound map")
    world.add_argument("--export-gt", type=Path, default=None, help="folder for MOTChallenge and COCO ground truth")
    world.add_argument("--people", type=int, default=5)
    world.add_argument("--seed", type=int, default=0)
    world.add_argument("--quality", choices=("fast", "full"), default="fast")
    policy = commands.add_parser(
        "run-policy", help="a trained PEARL policy drives ARI in the physics twin (gaze or social-nav), as a video"
    )
    policy.add_argument("checkpoint", type=Path, help="a policy_*.pt written by learning.experiments.meta_social")
    policy.add_argument("--env", required=True, choices=("gaze", "social-nav"))
    policy.add_argument(
        "--task", default=None, help="convex:w1,w2,... | convex-seed:N | mlp-seed:N | task JSON (default: seed 0)"
    )
    policy.add_argument("--seed", type=int, default=0)
    policy.add_argument("--video", type=Path, required=True, help="output .mp4")
    demo = commands.add_parser("demo", help="a video of ARI performing PAL's motions")
    demo.add_argument("--out", type=Path, default=Path("ari_demo.mp4"))
    _video_arguments(demo)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the exit status: 0 ok, 1 limits violated (check-limits), 2 bad input (one-line message)."""
    args = build_parser().parse_args(argv)
    try:
        if args.command == "info":
            info = model_info(load_model(SCENE_XML))
            print(json.dumps(info, indent=2)) if args.json else _print_info(info)
        elif args.command == "export-urdf":
            print(f"wrote {write_urdf(load_model(SCENE_XML), args.out)}")
        elif args.command == "retarget":
            return _retarget(args)
        elif args.command == "check-limits":
            return _check_limits(args)
        elif args.command == "run-policy":
            from learning.policy_video import PolicyRun, run_policy

            run = PolicyRun(checkpoint=args.checkpoint, env=args.env, task=args.task, seed=args.seed)
            path, summary = run_policy(run, args.video)
            print(json.dumps(summary, indent=2))
            print(f"wrote {path}")
        elif args.command == "render":
            config = WorldConfig(scenario=args.scenario, num_people=args.people, seed=args.seed)
            request = RenderRequest(
                world=config,
                seconds=args.seconds,
                views=tuple(v.strip() for v in args.views.split(",") if v.strip()),
                annotate=args.annotate,
                export_gt=args.export_gt,
                quality=args.quality,
            )
            print(f"wrote {render_world(request, args.out)}")
        else:
            if args.command == "play-motion":
                motions = _load_named(args.motions or default_motions_path(), [args.name])
                out = args.video
            else:
                pal = pal_motions_path()
                motions = _load_named(
                    *((pal, PAL_DEMO_MOTIONS) if pal else (default_motions_path(), TWIN_DEMO_MOTIONS))
                )
                out = args.out
            video = render_motions(
                motions,
                out,
                camera=args.camera,
                width=args.width,
                height=args.height,
                fps=args.fps,
                quality=args.quality,
            )
            print(f"wrote {video}")
    except AriTwinError as err:
        print(f"ari-twin: error: {err}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
