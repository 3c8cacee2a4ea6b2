"""Loading ARI's MJCF and looking up its elements by name, once, at construction."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from ari_twin.base.errors import ModelError
from ari_twin.base.geometry import yaw_quat
from ari_twin.models import SCENE_XML
from ari_twin.models.ari_v1 import HOME_POSITIONS_RAD, POSITION_JOINTS, WHEEL_JOINTS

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
    def build(cls, model: mujoco.MjModel, names: Sequence[str], prefix: str = "") -> JointIndex:
        """Look up joints (named `prefix + name` in the model) and the actuator that drives each of them."""
        joint_ids = np.array([_require_id(model, mujoco.mjtObj.mjOBJ_JOINT, prefix + n) for n in names], dtype=int)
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
    """Ids of ARI's elements in a compiled model that contains the robot (alone, or in a world under `prefix`)."""

    arm_head: JointIndex  # the position-servo joints, in models.ari_v1.POSITION_JOINTS order
    wheels: JointIndex  # left, right
    root_body: int
    root_qpos_adr: int  # free joint: x y z qw qx qy qz
    root_dof_adr: int
    prefix: str = ""

    @classmethod
    def build(cls, model: mujoco.MjModel, prefix: str = "") -> AriIndex:
        """Look everything up by name; a missing element raises ModelError naming it.

        The free joint is on `base_footprint` itself or, in a composed world, on the body it is attached to.
        """
        root = _require_id(model, mujoco.mjtObj.mjOBJ_BODY, prefix + ROOT_BODY)
        free = _free_joint_of(model, root)
        return cls(
            arm_head=JointIndex.build(model, POSITION_JOINTS, prefix),
            wheels=JointIndex.build(model, WHEEL_JOINTS, prefix),
            root_body=root,
            root_qpos_adr=int(model.jnt_qposadr[free]),
            root_dof_adr=int(model.jnt_dofadr[free]),
            prefix=prefix,
        )

    def base_pose(self, data: mujoco.MjData) -> tuple[float, float, float]:
        """Planar pose of base_footprint in the world: x [m], y [m], yaw [rad]."""
        x, y = data.qpos[self.root_qpos_adr : self.root_qpos_adr + 2]
        w, qx, qy, qz = data.qpos[self.root_qpos_adr + 3 : self.root_qpos_adr + 7]
        yaw = np.arctan2(2 * (w * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz))
        return float(x), float(y), float(yaw)


def _free_joint_of(model: mujoco.MjModel, body: int) -> int:
    """The free joint that moves `body`: its own, or that of the nearest ancestor with one."""
    start = body
    while body > 0:
        joints = range(model.body_jntadr[body], model.body_jntadr[body] + model.body_jntnum[body])
        free = [j for j in joints if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE]
        if free:
            return free[0]
        if model.body_jntnum[body]:
            break
        body = model.body_parentid[body]
    raise ModelError(f"body '{model.body(start).name}' must be moved by a free joint")


def reset_to_home(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    index: AriIndex | None = None,
    base_pose: tuple[float, float, float] | None = None,
) -> None:
    """Reset to ARI's home pose (qpos and ctrl together) and run forward kinematics.

    A model with a `home` keyframe (scene.xml) resets to it. A composed world has none: its joints
    are set by name from models.ari_v1's home pose, the base at `base_pose` (x [m], y [m], yaw [rad]).
    """
    key = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, HOME_KEYFRAME)
    if key >= 0:
        mujoco.mj_resetDataKeyframe(model, data, key)
    else:
        index = index or AriIndex.build(model)
        mujoco.mj_resetData(model, data)
        home = home_positions()
        data.qpos[index.arm_head.qpos_adr] = home
        data.ctrl[index.arm_head.actuator_ids] = home
        x, y, yaw = base_pose or (0.0, 0.0, 0.0)
        a = index.root_qpos_adr
        data.qpos[a : a + 7] = [x, y, 0.0, *yaw_quat(yaw)]
    mujoco.mj_forward(model, data)


def home_positions() -> np.ndarray:
    """The home pose of the position joints [rad], shape (12,), in POSITION_JOINTS order."""
    return np.array([HOME_POSITIONS_RAD[name] for name in POSITION_JOINTS])
