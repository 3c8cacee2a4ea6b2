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
    TRAJECTORY_VELOCITY_FRACTION,
    WHEEL_VELOCITY_MAX_RAD_S,
    joint_family,
)

# Frames meant to be followed (trackable_bounds) keep this fraction of what a planned trajectory may do, so
# that one that fell behind (its jerk limit makes it start late) can catch up (our choice).
TRACKING_HEADROOM = 0.8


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

    def subset(self, columns: Sequence[int]) -> JointLimits:
        """The limits of some of the joints, by their indices in `names`."""
        picked = list(columns)
        return JointLimits(
            tuple(self.names[c] for c in picked),
            self.lower[picked],
            self.upper[picked],
            self.velocity[picked],
            self.acceleration[picked],
            self.jerk[picked],
        )

    def soft_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Position bounds pulled in by each family's SOFT_LIMIT_MARGIN_RAD [rad], shapes (J,)."""
        margin = np.array([SOFT_LIMIT_MARGIN_RAD[joint_family(n)] for n in self.names])
        return self.lower + margin, self.upper - margin

    def position_bounds(self, soft: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """The position limits (J,) [rad]: the joints' own, or pulled in by the soft margins."""
        return self.soft_bounds() if soft else (self.lower, self.upper)

    def step_bounds(self, q_previous: np.ndarray, dt_s: float, soft: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """Where positions (J,) [rad] may be dt_s after q_previous: inside the position limits and within
        velocity * dt_s of q_previous. q_previous must lie inside the position bounds (the interval is then
        never empty)."""
        lower, upper = self.position_bounds(soft)
        step = self.velocity * dt_s
        return np.maximum(lower, q_previous - step), np.minimum(upper, q_previous + step)

    def trackable_bounds(
        self, q_previous: np.ndarray, qd_previous: np.ndarray, dt_s: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """Where a frame (J,) [rad] dt_s after q_previous may be for a planned trajectory to keep up with
        it, given the frames' velocity qd_previous [rad/s] there (a finite difference): inside the soft
        limits, within TRACKING_HEADROOM of the planned velocity (the limit times
        TRAJECTORY_VELOCITY_FRACTION), no faster toward a limit than can stop before it, and within
        TRACKING_HEADROOM of the acceleration limit (a bound dropped for a joint where it leaves no room)."""
        soft_lower, soft_upper = self.soft_bounds()
        speed = TRACKING_HEADROOM * TRAJECTORY_VELOCITY_FRACTION * self.velocity
        acceleration = TRACKING_HEADROOM * self.acceleration

        def braking(room: np.ndarray) -> np.ndarray:  # fastest speed [rad/s] that can stop within room [rad]
            return np.sqrt(2 * acceleration * np.maximum(room, 0.0))

        lower = np.maximum(soft_lower, q_previous - np.minimum(speed, braking(q_previous - soft_lower)) * dt_s)
        upper = np.minimum(soft_upper, q_previous + np.minimum(speed, braking(soft_upper - q_previous)) * dt_s)
        coasting = q_previous + np.asarray(qd_previous, float) * dt_s
        reach = acceleration * dt_s**2
        accelerated_lower, accelerated_upper = np.maximum(lower, coasting - reach), np.minimum(upper, coasting + reach)
        room = accelerated_lower <= accelerated_upper
        return np.where(room, accelerated_lower, lower), np.where(room, accelerated_upper, upper)

    def excess(
        self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray | None = None, jerk: np.ndarray | None = None
    ) -> dict[str, np.ndarray]:
        """How far samples (N, J) exceed each limit (> 0: over) for position, velocity and, if given,
        acceleration and jerk; the units of each quantity."""
        found = {
            "position": np.maximum(self.lower - q, q - self.upper),
            "velocity": np.abs(qd) - self.velocity,
        }
        if qdd is not None:
            found["acceleration"] = np.abs(qdd) - self.acceleration
        if jerk is not None:
            found["jerk"] = np.abs(jerk) - self.jerk
        return found

    def violations(self, q: np.ndarray, qd: np.ndarray | None = None, tol: float = 1e-9) -> list[str]:
        """Human-readable list of limit violations of positions (..., J) and velocities (..., J)."""
        q = np.atleast_2d(q)
        speeds = np.zeros_like(q) if qd is None else np.atleast_2d(qd)
        excess = self.excess(q, speeds)
        found = []
        for j, name in enumerate(self.names):
            if (excess["position"][:, j] > tol).any():
                found.append(
                    f"{name}: position {q[:, j].min():.4f}..{q[:, j].max():.4f} outside "
                    f"[{self.lower[j]:.4f}, {self.upper[j]:.4f}] rad"
                )
            if qd is not None and (excess["velocity"][:, j] > tol).any():
                found.append(f"{name}: speed {np.abs(speeds[:, j]).max():.3f} > {self.velocity[j]} rad/s")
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
        q = np.clip(q, *lim.step_bounds(self._last, self.dt_s))
        qd = np.where(np.isfinite(qd_ref), qd_ref, 0.0)
        qd = np.clip(qd, -lim.velocity, lim.velocity)
        self._last = q
        return q.copy(), qd


def safe_wheel_velocities(w: np.ndarray) -> np.ndarray:
    """Wheel velocity targets [rad/s] made finite (else 0) and clamped to the wheel limit."""
    w = np.where(np.isfinite(w), w, 0.0)
    return np.clip(w, -WHEEL_VELOCITY_MAX_RAD_S, WHEEL_VELOCITY_MAX_RAD_S)
