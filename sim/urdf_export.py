"""Export ARI's compiled MJCF as a URDF (primitive geometry), so ROS tools can load the twin's body.

Links and joints carry the vendor's names. The free joint of `base_footprint` is left out (URDF's
root link floats); welded MJCF bodies become fixed joints. URDF has no capsule or ellipsoid:
a capsule becomes a cylinder with a sphere at each end, an ellipsoid its bounding box.
Mesh visuals (the body shell) are replaced by the link's collision boxes.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco
import numpy as np

from ari_twin.base.atomic import atomic_output
from ari_twin.models.ari_v1 import JOINT_LIMITS, WHEEL_VELOCITY_MAX_RAD_S
from ari_twin.sim.robot import ROOT_BODY

# The fact table's velocity limit of the unactuated finger joints (hand_*_virtual_*_joint).
_FINGER_VELOCITY_RAD_S = 2.0

# Fixed joints whose vendor name is not "<child without _link/_frame>_joint".
_FIXED_JOINT_NAMES = {"base_link": "base_footprint_joint"}


def quat_to_rpy(quat_wxyz: np.ndarray) -> np.ndarray:
    """URDF roll-pitch-yaw (fixed X, Y, Z axes) [rad] of a wxyz quaternion."""
    mat = np.zeros(9)
    mujoco.mju_quat2Mat(mat, np.asarray(quat_wxyz, float))
    r = mat.reshape(3, 3)
    pitch = np.arctan2(-r[2, 0], np.hypot(r[0, 0], r[1, 0]))
    if np.hypot(r[0, 0], r[1, 0]) < 1e-12:  # gimbal lock: put all of the yaw into roll
        return np.array([np.arctan2(-r[1, 2], r[1, 1]), pitch, 0.0])
    return np.array([np.arctan2(r[2, 1], r[2, 2]), pitch, np.arctan2(r[1, 0], r[0, 0])])


def _fmt(values: np.ndarray) -> str:
    return " ".join(repr(float(v)) for v in values)


def _origin(parent: ET.Element, pos: np.ndarray, quat: np.ndarray) -> None:
    ET.SubElement(parent, "origin", xyz=_fmt(pos), rpy=_fmt(quat_to_rpy(quat)))


def fixed_joint_name(child: str) -> str:
    """The vendor's name of the fixed joint above a link."""
    if child in _FIXED_JOINT_NAMES:
        return _FIXED_JOINT_NAMES[child]
    for suffix in ("_link", "_frame"):
        if child.endswith(suffix):
            return child.removesuffix(suffix) + "_joint"
    return child + "_joint"


def _primitive_shapes(model: mujoco.MjModel, g: int) -> list[tuple[np.ndarray, np.ndarray, str, dict]]:
    """URDF shapes for one geom: (pos, quat, tag, attributes) in the body frame."""
    size, pos, quat = model.geom_size[g], model.geom_pos[g], model.geom_quat[g]
    kind = model.geom_type[g]
    if kind == mujoco.mjtGeom.mjGEOM_BOX:
        return [(pos, quat, "box", {"size": _fmt(2 * size)})]
    if kind == mujoco.mjtGeom.mjGEOM_SPHERE:
        return [(pos, quat, "sphere", {"radius": repr(float(size[0]))})]
    if kind == mujoco.mjtGeom.mjGEOM_ELLIPSOID:
        return [(pos, quat, "box", {"size": _fmt(2 * size)})]
    if kind in (mujoco.mjtGeom.mjGEOM_CYLINDER, mujoco.mjtGeom.mjGEOM_CAPSULE):
        shapes = [(pos, quat, "cylinder", {"radius": repr(float(size[0])), "length": repr(float(2 * size[1]))})]
        if kind == mujoco.mjtGeom.mjGEOM_CAPSULE:
            axis = np.zeros(3)
            mujoco.mju_rotVecQuat(axis, np.array([0.0, 0.0, size[1]]), quat)
            for end in (pos + axis, pos - axis):
                shapes.append((end, quat, "sphere", {"radius": repr(float(size[0]))}))
        return shapes
    return []  # meshes and planes have no URDF primitive


def _add_geometry(link: ET.Element, model: mujoco.MjModel, body: int) -> None:
    geoms = range(model.body_geomadr[body], model.body_geomadr[body] + model.body_geomnum[body])
    collision = [g for g in geoms if model.geom_contype[g] or model.geom_conaffinity[g]]
    has_mesh_visual = any(model.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH for g in geoms)
    for g in geoms:
        tags = ["collision"] if g in collision else ["visual"]
        if g in collision and has_mesh_visual:
            tags.append("visual")
        for pos, quat, shape, attributes in _primitive_shapes(model, g):
            for tag in tags:
                element = ET.SubElement(link, tag)
                _origin(element, pos, quat)
                ET.SubElement(ET.SubElement(element, "geometry"), shape, attributes)


def _add_inertial(link: ET.Element, model: mujoco.MjModel, body: int) -> None:
    if model.body_mass[body] <= 0:
        return
    inertial = ET.SubElement(link, "inertial")
    _origin(inertial, model.body_ipos[body], model.body_iquat[body])
    ET.SubElement(inertial, "mass", value=repr(float(model.body_mass[body])))
    ixx, iyy, izz = model.body_inertia[body]
    ET.SubElement(
        inertial, "inertia", ixx=repr(float(ixx)), iyy=repr(float(iyy)), izz=repr(float(izz)), ixy="0", ixz="0", iyz="0"
    )


def _add_joint(robot: ET.Element, model: mujoco.MjModel, body: int) -> None:
    parent = model.body(model.body_parentid[body]).name
    child = model.body(body).name
    hinges = [
        j
        for j in range(model.body_jntadr[body], model.body_jntadr[body] + model.body_jntnum[body])
        if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE
    ]
    if model.body_jntnum[body] > len(hinges) or len(hinges) > 1 or (hinges and np.any(model.jnt_pos[hinges[0]])):
        raise ValueError(f"body '{child}': only one hinge at the body origin, or none, can be exported")
    if hinges:
        j = hinges[0]
        kind = "revolute" if model.jnt_limited[j] else "continuous"
        joint = ET.SubElement(robot, "joint", name=model.joint(j).name, type=kind)
    else:
        joint = ET.SubElement(robot, "joint", name=fixed_joint_name(child), type="fixed")
    ET.SubElement(joint, "parent", link=parent)
    ET.SubElement(joint, "child", link=child)
    _origin(joint, model.body_pos[body], model.body_quat[body])
    if hinges:
        j = hinges[0]
        ET.SubElement(joint, "axis", xyz=_fmt(model.jnt_axis[j]))
        if model.jnt_limited[j]:
            actuators = [a for a in range(model.nu) if model.actuator_trnid[a, 0] == j]
            effort = model.jnt_actfrcrange[j][1] if model.jnt_actfrclimited[j] else 0.0
            if actuators and model.actuator_forcelimited[actuators[0]]:
                effort = model.actuator_forcerange[actuators[0]][1]
            lower, upper = model.jnt_range[j]
            ET.SubElement(
                joint,
                "limit",
                lower=repr(float(lower)),
                upper=repr(float(upper)),
                effort=repr(float(effort)),
                velocity=repr(float(_velocity_limit(model.joint(j).name))),
            )


def _velocity_limit(joint: str) -> float:
    if joint in JOINT_LIMITS:
        return JOINT_LIMITS[joint].velocity_rad_s
    return WHEEL_VELOCITY_MAX_RAD_S if joint.startswith("wheel") else _FINGER_VELOCITY_RAD_S


def urdf_string(model: mujoco.MjModel) -> str:
    """The URDF of the robot below `base_footprint` in a compiled model."""
    root = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, ROOT_BODY)
    if root < 0:
        raise ValueError(f"the model has no body '{ROOT_BODY}'")
    robot = ET.Element("robot", name="ari")
    robot.append(ET.Comment(" ARI v1, exported from the ARI twin's MJCF (sim/urdf_export.py) "))
    for body in range(root, model.nbody):
        if body != root and model.body_rootid[body] != root:
            continue
        link = ET.SubElement(robot, "link", name=model.body(body).name)
        _add_inertial(link, model, body)
        _add_geometry(link, model, body)
        if body != root:
            _add_joint(robot, model, body)
    ET.indent(robot)
    return '<?xml version="1.0"?>\n' + ET.tostring(robot, encoding="unicode") + "\n"


def write_urdf(model: mujoco.MjModel, path: Path | str) -> Path:
    """Write the URDF atomically (temporary file in the same folder, then rename)."""
    text = urdf_string(model)
    with atomic_output(path) as tmp:
        tmp.write_text(text)
    return Path(path)
