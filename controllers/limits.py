"""ARI's joint limits, and the guard that sits between every command and the actuators."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np
from ari_twin.base.errors import ConfigError, ModelError
from ari_twin.models.ari_v1 import (
    ACCELERATION_LIMIT_RAD_S2,
    JERK_LIMIT_RAD_S3,
    JOINT_LIMITS,
    SOFT_LIMIT_MARGIN_RAD,
    WHEEL_VELOCITY_MAX_RAD_S,
    joint_family,
)


@dataclass(frozen=True)
class JointLimits:
    """Limits of a group of joints, arrays of shape (J,): [rad], [rad/s], [rad/s^2], [rad/s^3]."""

    names: tuple[str, ...]
    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    jerk: np.ndarray

    @classmethod
    def for_joints(cls, names: Sequence[str], model: mujoco.MjModel | None = None, prefix: str = "") -> JointLimits:
        """Limits from models.ari_v1; with a model, position limits come from its joints `prefix + name`."""
        unknown = [n for n in names if n not in JOINT_LIMITS]
        if unknown:
            raise ConfigError(f"unknown joint(s) {unknown}; valid: {sorted(JOINT_LIMITS)}")
        lower = np.array([JOINT_LIMITS[n].lower_rad for n in names])
        upper = np.array([JOINT_LIMITS[n].upper_rad for n in names])
        if model is not None:
            ranges = []
            for name in names:
                joint = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, prefix + name)
                if joint < 0:
                    raise ModelError(f"the model has no joint named '{prefix + name}'")
                ranges.append(model.jnt_range[joint])
            lower, upper = np.array(ranges).T.copy()
        families = [joint_family(n) for n in names]
        return cls(
            names=tuple(names),
            lower=lower,
            upper=upper,
            velocity=np.array([JOINT_LIMITS[n].velocity_rad_s for n in names]),
            acceleration=np.array([ACCELERATION_LIMIT_RAD_S2[f] for f in families]),
            jerk=np.array([JERK_LIMIT_RAD_S3[f] for f in families]),
        )

    def soft_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Position bounds pulled in by each family's SOFT_LIMIT_MARGIN_RAD [rad], shapes (J,)."""
        margin = np.array([SOFT_LIMIT_MARGIN_RAD[joint_family(n)] for n in self.names])
        return self.lower + margin, self.upper - margin

    def violations(self, q: np.ndarray, qd: np.ndarray | None = None, tol: float = 1e-9) -> list[str]:
        """Human-readable list of limit violations of positions (..., J) and velocities (..., J)."""
        found = []
        q = np.atleast_2d(q)
        for j, name in enumerate(self.names):
            if (q[:, j] < self.lower[j] - tol).any() or (q[:, j] > self.upper[j] + tol).any():
                found.append(
                    f"{name}: position {q[:, j].min():.4f}..{q[:, j].max():.4f} outside "
                    f"[{self.lower[j]:.4f}, {self.upper[j]:.4f}] rad"
                )
            if qd is not None and (np.abs(np.atleast_2d(qd)[:, j]) > self.velocity[j] + tol).any():
                found.append(f"{name}: speed {np.abs(np.atleast_2d(qd)[:, j]).max():.3f} > {self.velocity[j]} rad/s")
        return found


class LimitGuard:
    """Makes any joint reference safe: finite, inside the position limits, no faster than the velocity limits.

    Non-finite entries hold the last safe value; positions are clamped to the limits; each control
    period a position may move at most velocity_limit * dt; reference velocities are clamped too.
    """

    def __init__(self, limits: JointLimits, dt_s: float) -> None:
        self.limits = limits
        self.dt_s = dt_s
        self._last = np.clip(np.zeros(len(limits.names)), limits.lower, limits.upper)

    def reset(self, q: np.ndarray) -> None:
        """Start from measured positions q (J,) [rad]."""
        self._last = np.clip(np.nan_to_num(np.asarray(q, float)), self.limits.lower, self.limits.upper)

    def filter(self, q_ref: np.ndarray, qd_ref: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Safe (q, qd) from any (q_ref, qd_ref), each (J,)."""
        lim = self.limits
        q = np.where(np.isfinite(q_ref), q_ref, self._last)
        q = np.clip(q, lim.lower, lim.upper)
        step = lim.velocity * self.dt_s
        q = np.clip(q, self._last - step, self._last + step)
        qd = np.where(np.isfinite(qd_ref), qd_ref, 0.0)
        qd = np.clip(qd, -lim.velocity, lim.velocity)
        self._last = q
        return q.copy(), qd


def safe_wheel_velocities(w: np.ndarray) -> np.ndarray:
    """Wheel velocity targets [rad/s] made finite (else 0) and clamped to the wheel limit."""
    w = np.where(np.isfinite(w), w, 0.0)
    return np.clip(w, -WHEEL_VELOCITY_MAX_RAD_S, WHEEL_VELOCITY_MAX_RAD_S)
