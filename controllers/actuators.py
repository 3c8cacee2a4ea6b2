"""The only place that writes ARI's actuator controls; everything passes the limit guard first."""

from __future__ import annotations

import mujoco
import numpy as np

from ari_twin.controllers.limits import JointLimits, LimitGuard, safe_wheel_velocities
from ari_twin.sim.robot import AriIndex


class AriActuators:
    """Writes position-servo and wheel-velocity controls through the limit guard.

    A position servo's torque is kp (ctrl - q) - kv qd. Writing ctrl = q_ref + (kv / kp) qd_ref turns
    it into kp (q_ref - q) + kv (qd_ref - qd): velocity feed-forward, so a moving reference is tracked
    without lag. The result is clamped to the joint range, so ctrl never leaves the position limits.
    """

    def __init__(self, model: mujoco.MjModel, index: AriIndex, control_dt_s: float) -> None:
        self.index = index
        self.limits = JointLimits.for_joints(index.arm_head.names, model, index.prefix)
        self.guard = LimitGuard(self.limits, control_dt_s)
        ids = index.arm_head.actuator_ids
        kp = model.actuator_gainprm[ids, 0]
        kv = -model.actuator_biasprm[ids, 2]
        self._feedforward_s = kv / kp  # (J,) [s]

    def reset(self, data: mujoco.MjData) -> None:
        """Hold the measured pose: the guard starts from the current joint positions."""
        self.guard.reset(self.index.arm_head.positions(data))

    def command_joints(self, data: mujoco.MjData, q_ref: np.ndarray, qd_ref: np.ndarray) -> np.ndarray:
        """Write position-servo controls for references (12,) [rad], [rad/s]; returns the safe q (12,)."""
        q, qd = self.guard.filter(q_ref, qd_ref)
        ctrl = np.clip(q + self._feedforward_s * qd, self.limits.lower, self.limits.upper)
        data.ctrl[self.index.arm_head.actuator_ids] = ctrl
        return q

    def command_wheels(self, data: mujoco.MjData, wheel_rad_s: np.ndarray) -> None:
        """Write wheel velocity targets (left, right) [rad/s], made finite and clamped."""
        data.ctrl[self.index.wheels.actuator_ids] = safe_wheel_velocities(np.asarray(wheel_rad_s, float))
