"""ruckig turns 15 fps joint targets into a jerk-limited trajectory at the smoothing rate.

The rate is 150 Hz: ten samples per 15 fps frame, so every frame falls on a sample. (No rate that is
a whole multiple of the 2 ms physics step divides 1/15 s; the twin plays the result at its own
control rate by interpolation.) At each frame the generator is given the frame LOOKAHEAD_FRAMES ahead as
target, with the central-difference velocity there, to be reached that many frame periods later, and
replans at the next frame; if the limits make that impossible the trajectory lags and catches up, never
exceeding a limit. Joint groups (e.g. ARI's limbs) can be planned each on its own. Frames made with
FrameMotion are ones the smoothing can follow. Position limits are enforced by the trajectory controller
(controllers.trajectory): soft-limit clamp, every plan checked at every tick, and, with a configuration
check, self-collision along the path (gesture_retarget.retarget).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ari_twin.base.errors import ConfigError
from ari_twin.controllers.joint_trajectory import JointTrajectory
from ari_twin.controllers.limits import JointLimits
from ari_twin.controllers.trajectory import ConfigurationCheck, JointTrajectoryController

SMOOTHING_RATE_HZ = 150.0
# At each frame the plan aims this many frames ahead (replanned at the next frame): aiming at the next
# frame alone, a jerk-limited plan that cannot reach its position and velocity in one frame period swings
# around the frames (measured: +-0.1 rad on a 0.3 rad, 0.5 Hz sine that the limits allow; 0.01 rad
# aiming three ahead).
LOOKAHEAD_FRAMES = 3


def frame_velocities(frames: np.ndarray, fps: float, velocity_limit: np.ndarray) -> np.ndarray:
    """Central-difference velocities (T, J) [rad/s] at the frames, zero at both ends, clamped to the limits."""
    velocities = np.zeros_like(frames)
    if len(frames) > 2:
        velocities[1:-1] = (frames[2:] - frames[:-2]) * fps / 2
    return np.clip(velocities, -velocity_limit, velocity_limit)


class FrameMotion:
    """A sequence of joint frames (J,) [rad] at fps as it is made: its last frame and velocity (a finite
    difference), and where the next frame may be for the smoothing to follow it
    (`JointLimits.trackable_bounds`). It starts at rest at `start`."""

    def __init__(self, limits: JointLimits, fps: float, start: np.ndarray) -> None:
        self.limits, self.dt_s = limits, 1.0 / fps
        self.position = np.clip(np.asarray(start, float), *limits.soft_bounds())
        self.velocity = np.zeros(len(limits.names))

    @classmethod
    def following(cls, limits: JointLimits, fps: float, last_frames: np.ndarray) -> FrameMotion:
        """The motion after its last two frames (2, J) [rad]."""
        motion = cls(limits, fps, last_frames[-1])
        motion.velocity = (last_frames[-1] - last_frames[-2]) * fps
        return motion

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Where the next frame (J,) [rad] may be."""
        return self.limits.trackable_bounds(self.position, self.velocity, self.dt_s)

    def advance(self, q: np.ndarray) -> np.ndarray:
        """Append q (J,) [rad], clipped into the bounds; returns it."""
        q = np.clip(q, *self.bounds())
        self.position, self.velocity = q, (q - self.position) / self.dt_s
        return q


def trackable_frames(frames: np.ndarray, fps: float, limits: JointLimits, start: np.ndarray) -> np.ndarray:
    """Joint targets (T, J) [rad] at fps made ones the smoothing can follow, from `start` (J,) at rest (FrameMotion)."""
    motion = FrameMotion(limits, fps, start)
    return np.array([motion.advance(frame) for frame in frames])


def smooth_frames(
    frames: np.ndarray,
    fps: float,
    limits: JointLimits,
    rate_hz: float = SMOOTHING_RATE_HZ,
    configuration_check: ConfigurationCheck | None = None,
    groups: Sequence[Sequence[str]] | None = None,
) -> JointTrajectory:
    """Jerk-limited trajectory through joint frames (T, J) [rad] at fps, sampled at rate_hz. Each of the
    `groups` of joints (default: all together) is planned on its own, time-synchronised within it, so a
    limb that cannot keep up does not hold the others back. With a configuration check (e.g. self-collision;
    one group only) its whole path passes it, frames that fail it followed as closely as it allows."""
    ticks = rate_hz / fps
    if abs(ticks - round(ticks)) > 1e-9 or round(ticks) < 1:
        raise ConfigError(f"smoothing rate {rate_hz} Hz must be a whole multiple of the frame rate {fps} fps")
    groups = [limits.names] if groups is None else [tuple(g) for g in groups]
    if sorted(n for g in groups for n in g) != sorted(limits.names):
        raise ConfigError(f"smoothing groups {groups} must hold each of {limits.names} once")
    if configuration_check is not None and len(groups) > 1:
        raise ConfigError("a configuration check needs the joints smoothed as one group")
    parts = []
    for group in groups:
        columns = [limits.names.index(n) for n in group]
        group_limits = limits.subset(columns)
        parts.append((columns, _smooth_group(frames[:, columns], fps, group_limits, round(ticks), configuration_check)))
    samples = max(len(q) for _, (q, _, _) in parts)
    q, qd, qdd = (np.zeros((samples, len(limits.names))) for _ in range(3))
    for columns, (gq, gqd, gqdd) in parts:  # a group that finished early rests at its last sample
        q[:, columns] = np.vstack([gq, np.repeat(gq[-1:], samples - len(gq), axis=0)])
        qd[: len(gqd), columns], qdd[: len(gqdd), columns] = gqd, gqdd
    return JointTrajectory(limits.names, np.arange(samples) / rate_hz, q, qd, qdd)


def _smooth_group(
    frames: np.ndarray, fps: float, limits: JointLimits, ticks: int, configuration_check: ConfigurationCheck | None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One group's positions, velocities and accelerations (N, J) at `ticks` samples a frame (smooth_frames)."""
    controller = JointTrajectoryController(limits, 1.0 / (fps * ticks), configuration_check, check_stops=False)
    controller.reset(frames[0])
    velocities = frame_velocities(frames, fps, limits.velocity)
    q, qd, qdd = [controller.state.position], [np.zeros(len(limits.names))], [np.zeros(len(limits.names))]
    total = (len(frames) - 1) * ticks
    k = 0
    while k < total or not controller.finished:
        if k < total and k % ticks == 0:
            frame = k // ticks
            ahead = min(frame + LOOKAHEAD_FRAMES, len(frames) - 1)
            controller.set_position_target(frames[ahead], velocities[ahead], min_duration_s=(ahead - frame) / fps)
        sample = controller.update()
        q.append(sample.position)
        qd.append(sample.velocity)
        qdd.append(sample.acceleration)
        k += 1
    return np.array(q), np.array(qd), np.array(qdd)
