"""Pinocchio on the same body as the simulation: built from the URDF exported from the compiled MJCF."""

from __future__ import annotations

import mujoco
import numpy as np
import pinocchio as pin

from ari_twin.sim.urdf_export import urdf_string


def build_pinocchio_model(model: mujoco.MjModel, *, floating_base: bool = True) -> pin.Model:
    """Pinocchio model of the robot in `model`; with floating_base, base_footprint is on a free flyer."""
    urdf = urdf_string(model)
    if floating_base:
        return pin.buildModelFromXML(urdf, pin.JointModelFreeFlyer())
    return pin.buildModelFromXML(urdf)


def pinocchio_configuration(pin_model: pin.Model, model: mujoco.MjModel, qpos: np.ndarray) -> np.ndarray:
    """Pinocchio's q (nq,) for MuJoCo's qpos, joint by joint by name.

    MuJoCo's free joint is (x y z qw qx qy qz); Pinocchio's free flyer is (x y z qx qy qz qw).
    """
    q = pin.neutral(pin_model)
    for j in range(1, pin_model.njoints):
        name = pin_model.names[j]
        idx_q = pin_model.joints[j].idx_q
        if pin_model.joints[j].shortname() == "JointModelFreeFlyer":
            free = next(i for i in range(model.njnt) if model.jnt_type[i] == mujoco.mjtJoint.mjJNT_FREE)
            a = model.jnt_qposadr[free]
            q[idx_q : idx_q + 7] = np.concatenate([qpos[a : a + 3], qpos[a + 4 : a + 7], qpos[a + 3 : a + 4]])
            continue
        adr = model.jnt_qposadr[model.joint(name).id]
        if pin_model.joints[j].nq == 2:  # continuous joint: (cos, sin)
            q[idx_q : idx_q + 2] = np.cos(qpos[adr]), np.sin(qpos[adr])
        else:
            q[idx_q] = qpos[adr]
    return q
