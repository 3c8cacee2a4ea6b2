"""PAL play_motion files: reading and validating them, and playing a motion through the trajectory controllers.

The format (PAL's play_motion): `play_motion: motions: NAME: {joints: [...], points: [{time_from_start,
positions}, ...], meta: {...}}`. Every problem is reported with the file, the motion, the point and the joint.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from ari_twin.base.errors import MotionFileError
from ari_twin.controllers.limits import JointLimits
from ari_twin.controllers.trajectory import JointTrajectoryController
from ari_twin.models.ari_v1 import JOINT_LIMITS

MAX_MOTION_S = 3600.0  # longest motion a file may describe


@dataclass(frozen=True)
class Motion:
    """One play_motion motion: times (N,) [s] from start, positions (N, J) [rad] of `joints`."""

    name: str
    joints: tuple[str, ...]
    times_s: np.ndarray
    positions_rad: np.ndarray
    meta: dict = field(default_factory=dict)

    @property
    def duration_s(self) -> float:
        """Time of the last point [s]."""
        return float(self.times_s[-1])


def _motion_error(source: str, motion: str, message: str) -> MotionFileError:
    return MotionFileError(f"{source}: motion '{motion}': {message}")


def _parse_motion(source: str, name: str, body: object) -> Motion:
    if not isinstance(body, dict):
        raise _motion_error(source, name, "must be a mapping with 'joints' and 'points'")
    joints = body.get("joints")
    points = body.get("points")
    if not isinstance(joints, list) or not joints or not all(isinstance(j, str) for j in joints):
        raise _motion_error(source, name, "'joints' must be a non-empty list of joint names")
    unknown = [j for j in joints if j not in JOINT_LIMITS]
    if unknown:
        raise _motion_error(source, name, f"unknown joint '{unknown[0]}'; valid: {sorted(JOINT_LIMITS)}")
    if len(set(joints)) != len(joints):
        raise _motion_error(source, name, "a joint is listed twice")
    if not isinstance(points, list) or not points:
        raise _motion_error(source, name, "'points' must be a non-empty list")
    limits = JointLimits.for_joints(joints)
    times: list[float] = []
    positions: list[np.ndarray] = []
    for k, point in enumerate(points):
        where = f"point {k}"
        if not isinstance(point, dict) or "time_from_start" not in point or "positions" not in point:
            raise _motion_error(source, name, f"{where} needs 'time_from_start' and 'positions'")
        try:
            t = float(point["time_from_start"])
            q = np.array(point["positions"], dtype=float)
        except (TypeError, ValueError) as err:
            raise _motion_error(source, name, f"{where} has a non-numeric value ({err})") from err
        if q.ndim != 1 or len(q) != len(joints):
            raise _motion_error(source, name, f"{where} has {q.size} positions for {len(joints)} joints")
        if not np.isfinite(t) or t > MAX_MOTION_S:
            raise _motion_error(source, name, f"{where}: time_from_start {t} is not in 0..{MAX_MOTION_S:g} s")
        if t < 0 or (times and t <= times[-1]):
            previous = f" after {times[-1]}" if times else ""
            raise _motion_error(source, name, f"{where}: time_from_start {t} is not increasing{previous}")
        bad = np.flatnonzero(~np.isfinite(q) | (q < limits.lower) | (q > limits.upper))
        if bad.size:
            j = bad[0]
            raise _motion_error(
                source,
                name,
                f"{where}, joint '{joints[j]}': position {q[j]} outside [{limits.lower[j]:.4f}, "
                f"{limits.upper[j]:.4f}] rad",
            )
        times.append(t)
        positions.append(q)
    meta = body.get("meta") or {}
    return Motion(name, tuple(joints), np.array(times), np.array(positions), dict(meta))


def parse_motions(text: str, source: str = "<string>") -> dict[str, Motion]:
    """Parse play_motion YAML text into motions by name."""
    try:
        document = yaml.safe_load(text)
    except yaml.YAMLError as err:
        raise MotionFileError(f"{source}: not valid YAML ({err})") from err
    motions = document.get("play_motion", {}).get("motions") if isinstance(document, dict) else None
    if not isinstance(motions, dict) or not motions:
        raise MotionFileError(f"{source}: expected a mapping 'play_motion: motions: NAME: ...'")
    return {str(name): _parse_motion(source, str(name), body) for name, body in motions.items()}


def load_motions(path: Path | str) -> dict[str, Motion]:
    """Read a play_motion YAML file."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as err:
        raise MotionFileError(f"{path}: not UTF-8 text ({err.reason} at byte {err.start})") from err
    except OSError as err:
        raise MotionFileError(f"cannot read motion file {path}: {err.strerror or err}") from err
    return parse_motions(text, str(path))


def waypoint_velocities(times_s: np.ndarray, positions: np.ndarray) -> np.ndarray:
    """Velocities (N, J) [rad/s] to pass through waypoints: the mean of the neighbouring segments' slopes.

    Zero at the first and last point, and wherever the motion reverses or pauses (a monotone
    cubic-Hermite rule), so that the path does not overshoot a waypoint.
    """
    velocities = np.zeros_like(positions)
    if len(times_s) < 3:
        return velocities
    slopes = np.diff(positions, axis=0) / np.diff(times_s)[:, None]
    before, after = slopes[:-1], slopes[1:]
    same_direction = np.sign(before) * np.sign(after) > 0
    velocities[1:-1] = np.where(same_direction, (before + after) / 2, 0.0)
    return velocities


class MotionPlayer:
    """Plays a Motion through one or more joint trajectory controllers, waypoint by waypoint.

    Each segment is planned with ruckig, lasting at least the time between the motion's points; a
    segment that cannot be done in time within the limits takes longer (the motion is stretched,
    never sped past a limit). If the first point is at t = 0, the robot first moves there as fast as
    the limits allow. Joints a motion does not name hold their position.
    """

    def __init__(self, motion: Motion, controllers: list[JointTrajectoryController]) -> None:
        owned = {name for c in controllers for name in c.names}
        missing = [j for j in motion.joints if j not in owned]
        if missing:
            raise MotionFileError(f"motion '{motion.name}': no controller drives joint(s) {missing}")
        self.motion = motion
        self._controllers = [c for c in controllers if set(c.names) & set(motion.joints)]
        self._velocities = waypoint_velocities(motion.times_s, motion.positions_rad)
        self._next_point = 0

    @property
    def done(self) -> bool:
        """True once the last point has been reached."""
        return self._next_point >= len(self.motion.times_s) and self._segment_finished()

    def _segment_finished(self) -> bool:
        return all(c.finished for c in self._controllers)

    def before_control_step(self) -> None:
        """Start the next segment once every controller has finished the current one."""
        if self._next_point >= len(self.motion.times_s) or (self._next_point > 0 and not self._segment_finished()):
            return
        k = self._next_point
        times = self.motion.times_s
        duration = times[k] - times[k - 1] if k > 0 else times[0]
        for controller in self._controllers:
            q = controller.target.copy()
            qd = np.zeros_like(q)
            for j, name in enumerate(controller.names):
                if name in self.motion.joints:
                    column = self.motion.joints.index(name)
                    q[j] = self.motion.positions_rad[k, column]
                    qd[j] = self._velocities[k, column]
            controller.set_position_target(q, qd, min_duration_s=duration if duration > 0 else None)
        self._next_point += 1
