"""`ari-twin info`: joints, limits, actuators, sensors, cameras and sites of ARI's scene."""

from __future__ import annotations

import argparse
import json

import mujoco

from ari_twin.models import SCENE_XML
from ari_twin.models.ari_v1 import JOINT_LIMITS
from ari_twin.sim.robot import load_model

NAME = "info"
HELP = "joints, limits, actuators, sensors, cameras, sites"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """--json."""
    parser.add_argument("--json", action="store_true", help="print JSON")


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


def info_table(info: dict) -> str:
    """The human-readable form of model_info's output."""
    lines = [
        f"model {info['model']}: {info['mass_kg']:.2f} kg, physics step {info['timestep_s'] * 1000:g} ms",
        f"{'joint':28s} {'type':6s} {'range [rad]':>20s} {'vel [rad/s]':>11s} {'effort [Nm]':>11s}",
    ]
    for j in info["joints"]:
        rng = "{:+.3f} .. {:+.3f}".format(*j["range_rad"]) if "range_rad" in j else "-"
        velocity, effort = j.get("velocity_rad_s", "-"), j.get("effort_nm", "-")
        lines.append(f"{j['name']:28s} {j['type']:6s} {rng:>20s} {velocity:>11} {effort:>11}")
    for key in ("actuators", "sensors", "cameras", "sites"):
        names = [a["name"] for a in info[key]] if key == "actuators" else info[key]
        lines.append(f"{key}: {', '.join(names)}")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    """Print the scene's model facts."""
    info = model_info(load_model(SCENE_XML))
    print(json.dumps(info, indent=2) if args.json else info_table(info))
    return 0
