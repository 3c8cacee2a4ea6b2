"""ruckig turns 15 fps joint targets into a jerk-limited trajectory at the smoothing rate.

The rate is 150 Hz: ten samples per 15 fps frame, so every frame falls on a sample. (No rate that is
a whole multiple of the 2 ms physics step divides 1/15 s; the twin plays the result at its own
control rate by interpolation.) At each frame the generator is given the next frame as target, with
the central-difference velocity there, to be reached one frame period later; if the limits make that
impossible the trajectory lags and catches up, never exceeding a limit. Position limits are enforced
by the trajectory controller (controllers.trajectory): soft-limit clamp, every plan and stop checked at every tick,
and with self-collision checked along the path (gesture_retarget.retarget).
"""

from __future__ import annotations

import numpy as np

from ari_twin.base.errors import ConfigError
from ari_twin.controllers.joint_trajectory import JointTrajectory
from ari_twin.controllers.limits import JointLimits
from ari_twin.controllers.trajectory import ConfigurationCheck, JointTrajectoryController

SMOOTHING_RATE_HZ = 150.0


def frame_velocities(frames: np.ndarray, fps: float, velocity_limit: np.ndarray) -> np.ndarray:
    """Central-difference velocities (T, J) [rad/s] at the frames, zero at both ends, clamped to the limits."""
    velocities = np.zeros_like(frames)
    if len(frames) > 2:
        velocities[1:-1] = (frames[2:] - frames[:-2]) * fps / 2
    return np.clip(velocities, -velocity_limit, velocity_limit)


def smooth_frames(
    frames: np.ndarray,
    fps: float,
    limits: JointLimits,
    rate_hz: float = SMOOTHING_RATE_HZ,
    configuration_check: ConfigurationCheck | None = None,
) -> JointTrajectory:
    """Jerk-limited trajectory through joint frames (T, J) [rad] at fps, sampled at rate_hz; with a
    configuration check (e.g. self-collision) its whole path passes it, frames that fail it followed as
    closely as it allows."""
    ticks = rate_hz / fps
    if abs(ticks - round(ticks)) > 1e-9 or round(ticks) < 1:
        raise ConfigError(f"smoothing rate {rate_hz} Hz must be a whole multiple of the frame rate {fps} fps")
    ticks = round(ticks)
    dt = 1.0 / rate_hz
    controller = JointTrajectoryController(limits, dt, configuration_check)
    controller.reset(frames[0])
    velocities = frame_velocities(frames, fps, limits.velocity)
    q, qd, qdd = [controller.state.position], [np.zeros(len(limits.names))], [np.zeros(len(limits.names))]
    total = (len(frames) - 1) * ticks
    k = 0
    while k < total or not controller.finished:
        if k < total and k % ticks == 0:
            frame = k // ticks + 1
            controller.set_position_target(frames[frame], velocities[frame], min_duration_s=1.0 / fps)
        sample = controller.update()
        q.append(sample.position)
        qd.append(sample.velocity)
        qdd.append(sample.acceleration)
        k += 1
    t = np.arange(len(q)) * dt
    return JointTrajectory(limits.names, t, np.array(q), np.array(qd), np.array(qdd))
