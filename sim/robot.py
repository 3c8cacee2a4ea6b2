"""Loading ARI's MJCF and looking up its elements by name, once, at construction."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from models import SCENE_XML
from models.ari_v1 import HOME_POSITIONS_RAD, POSITION_JOINTS, WHEEL_JOINTS
from sim.errors import ModelError

ROOT_BODY = "base_footprint"
HOME_KEYFRAME = "home"


def load_model(path: Path | str = SCENE_XML) -> mujoco.MjModel:
    """Compile an MJCF file; errors name the file and MuJoCo's reason."""
    path = Path(path)
    if not path.is_file():
        raise ModelError(f"model file not found: {path}")
    try:
        return mujoco.MjModel.from_xml_path(str(path))
    except ValueError as err:
        raise ModelError(f"{path} does not compile: {err}") from err


def _require_id(model: mujoco.MjModel, kind: mujoco.mjtObj, name: str) -> int:
    index = mujoco.mj_name2id(model, kind, name)
    if index < 0:
        raise ModelError(f"the model has no {kind.name.removeprefix('mjOBJ_').lower()} named '{name}'")
    return index


@dataclass(frozen=True)
class JointIndex:
    """Where a group of hinge joints lives in qpos, qvel and ctrl. Arrays of shape (J,)."""

    names: tuple[str, ...]
    joint_ids: np.ndarray
    qpos_adr: np.ndarray
    dof_adr: np.ndarray
    actuator_ids: np.ndarray

    @classmethod
    def build(cls, model: mujoco.MjModel, names: Sequence[str]) -> JointIndex:
        """Look up joints and the actuator that drives each of them."""
        joint_ids = np.array([_require_id(model, mujoco.mjtObj.mjOBJ_JOINT, n) for n in names], dtype=int)
        actuator_of_joint = {
            int(model.actuator_trnid[a, 0]): a
            for a in range(model.nu)
            if model.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_JOINT
        }
        missing = [n for n, j in zip(names, joint_ids) if j not in actuator_of_joint]
        if missing:
            raise ModelError(f"no actuator drives joint(s) {missing}")
        return cls(
            names=tuple(names),
            joint_ids=joint_ids,
            qpos_adr=model.jnt_qposadr[joint_ids].copy(),
            dof_adr=model.jnt_dofadr[joint_ids].copy(),
            actuator_ids=np.array([actuator_of_joint[j] for j in joint_ids], dtype=int),
        )

    def positions(self, data: mujoco.MjData) -> np.ndarray:
        """Joint positions [rad], shape (J,), a copy."""
        return data.qpos[self.qpos_adr].copy()

    def velocities(self, data: mujoco.MjData) -> np.ndarray:
        """Joint velocities [rad/s], shape (J,), a copy."""
        return data.qvel[self.dof_adr].copy()


@dataclass(frozen=True)
class AriIndex:
    """Ids of ARI's elements in a compiled model that contains the robot (alone or in a world)."""

    arm_head: JointIndex  # the position-servo joints, in models.ari_v1.POSITION_JOINTS order
    wheels: JointIndex  # left, right
    root_body: int
    root_qpos_adr: int  # free joint: x y z qw qx qy qz
    root_dof_adr: int

    @classmethod
    def build(cls, model: mujoco.MjModel) -> AriIndex:
        """Look everything up by name; a missing element raises ModelError naming it."""
        root = _require_id(model, mujoco.mjtObj.mjOBJ_BODY, ROOT_BODY)
        if model.body_jntnum[root] != 1 or model.jnt_type[model.body_jntadr[root]] != mujoco.mjtJoint.mjJNT_FREE:
            raise ModelError(f"body '{ROOT_BODY}' must have exactly one free joint")
        free = model.body_jntadr[root]
        return cls(
            arm_head=JointIndex.build(model, POSITION_JOINTS),
            wheels=JointIndex.build(model, WHEEL_JOINTS),
            root_body=root,
            root_qpos_adr=int(model.jnt_qposadr[free]),
            root_dof_adr=int(model.jnt_dofadr[free]),
        )

    def base_pose(self, data: mujoco.MjData) -> tuple[float, float, float]:
        """Planar pose of base_footprint in the world: x [m], y [m], yaw [rad]."""
        x, y = data.qpos[self.root_qpos_adr : self.root_qpos_adr + 2]
        w, qx, qy, qz = data.qpos[self.root_qpos_adr + 3 : self.root_qpos_adr + 7]
        yaw = np.arctan2(2 * (w * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz))
        return float(x), float(y), float(yaw)


def reset_to_home(model: mujoco.MjModel, data: mujoco.MjData) -> None:
    """Reset to the `home` keyframe (qpos and ctrl together) and run forward kinematics."""
    key = _require_id(model, mujoco.mjtObj.mjOBJ_KEY, HOME_KEYFRAME)
    mujoco.mj_resetDataKeyframe(model, data, key)
    mujoco.mj_forward(model, data)


def home_positions() -> np.ndarray:
    """The home pose of the position joints [rad], shape (12,), in POSITION_JOINTS order."""
    return np.array([HOME_POSITIONS_RAD[name] for name in POSITION_JOINTS])
