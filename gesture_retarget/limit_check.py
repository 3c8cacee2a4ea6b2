"""Checking any joint trajectory against ARI's limits: position, velocity, acceleration, jerk.

Trajectories come from `.npz` files (velocities and accelerations from `qd`/`qdd` when present, else
finite differences over `t`) or from PAL play_motion YAML. A motion's waypoints are checked as the
motion asks for them: a quintic Hermite curve through its points at their times, with the
player's waypoint velocities and zero acceleration at each point, sampled at 100 Hz. This is the tool
to run before a gesture goes anywhere near the real robot.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ari_twin.base.errors import MotionFileError
from ari_twin.controllers.joint_trajectory import JointTrajectory, load_trajectory
from ari_twin.controllers.limits import JointLimits
from ari_twin.controllers.play_motion import Motion, load_motions, waypoint_velocities

QUANTITIES = ("position", "velocity", "acceleration", "jerk")
UNITS = {"position": "rad", "velocity": "rad/s", "acceleration": "rad/s^2", "jerk": "rad/s^3"}
MOTION_SAMPLE_RATE_HZ = 100.0


@dataclass(frozen=True)
class Violation:
    """Where one joint exceeds one limit: samples over it, the largest excess and when it happened."""

    joint: str
    quantity: str
    count: int
    largest_excess: float
    at_time_s: float
    limit: str


def _derivative(values: np.ndarray, t: np.ndarray) -> np.ndarray:
    if len(t) < 2:
        return np.zeros_like(values)
    return np.gradient(values, t, axis=0)


def check_trajectory(trajectory: JointTrajectory) -> list[Violation]:
    """Every limit violation of a trajectory, joint by joint (unknown joints raise ConfigError naming them)."""
    limits = JointLimits.for_joints(trajectory.joint_names)
    t = trajectory.t
    qd = trajectory.qd if trajectory.qd is not None else _derivative(trajectory.q, t)
    qdd = trajectory.qdd if trajectory.qdd is not None else _derivative(qd, t)
    jerk = _derivative(qdd, t)
    excess = limits.excess(trajectory.q, qd, qdd, jerk)
    bounds = {
        "position": [f"[{lo:.4f}, {hi:.4f}]" for lo, hi in zip(limits.lower, limits.upper)],
        "velocity": [f"{v:g}" for v in limits.velocity],
        "acceleration": [f"{a:g}" for a in limits.acceleration],
        "jerk": [f"{j:g}" for j in limits.jerk],
    }
    tolerance = 1e-9
    found = []
    for quantity in QUANTITIES:
        for j, name in enumerate(trajectory.joint_names):
            over = excess[quantity][:, j] > tolerance
            if over.any():
                worst = int(np.argmax(excess[quantity][:, j]))
                found.append(
                    Violation(
                        name,
                        quantity,
                        int(over.sum()),
                        float(excess[quantity][worst, j]),
                        float(t[worst]),
                        bounds[quantity][j],
                    )
                )
    return found


def quintic_hermite(
    p0: np.ndarray, v0: np.ndarray, p1: np.ndarray, v1: np.ndarray, duration: float, s: np.ndarray
) -> np.ndarray:
    """Positions (S, J) at normalised times s (S,) in [0, 1] of the quintic through (p0, v0) and (p1, v1).

    Both end accelerations are zero; v0 and v1 are [rad/s], duration [s].
    """
    s = s[:, None]
    h00 = 1 - 10 * s**3 + 15 * s**4 - 6 * s**5
    h10 = s - 6 * s**3 + 8 * s**4 - 3 * s**5
    h01 = 10 * s**3 - 15 * s**4 + 6 * s**5
    h11 = -4 * s**3 + 7 * s**4 - 3 * s**5
    return h00 * p0 + h10 * duration * v0 + h01 * p1 + h11 * duration * v1


def motion_trajectory(motion: Motion, rate_hz: float = MOTION_SAMPLE_RATE_HZ) -> JointTrajectory:
    """The motion as its waypoints ask for it (quintic Hermite through the points), sampled at rate_hz."""
    times, positions = motion.times_s, motion.positions_rad
    if len(times) == 1:
        return JointTrajectory(motion.joints, times.copy(), positions.copy())
    velocities = waypoint_velocities(times, positions)
    t_all, q_all = [], []
    for k in range(len(times) - 1):
        duration = times[k + 1] - times[k]
        n = max(2, int(np.ceil(duration * rate_hz)) + 1)
        s = np.linspace(0.0, 1.0, n)[: -1 if k < len(times) - 2 else None]
        t_all.append(times[k] + s * duration)
        q_all.append(quintic_hermite(positions[k], velocities[k], positions[k + 1], velocities[k + 1], duration, s))
    return JointTrajectory(motion.joints, np.concatenate(t_all), np.vstack(q_all))


def load_any_trajectories(path: Path | str) -> dict[str, JointTrajectory]:
    """Trajectories of a `.npz` file (one, named after the file) or of every motion of a play_motion YAML."""
    path = Path(path)
    if path.suffix == ".npz":
        return {path.stem: load_trajectory(path)}
    if path.suffix in (".yaml", ".yml"):
        return {name: motion_trajectory(motion) for name, motion in load_motions(path).items()}
    raise MotionFileError(f"{path}: unknown trajectory type '{path.suffix}'; valid: .npz, .yaml")


def violations_table(results: dict[str, list[Violation]]) -> str:
    """A plain-text table of violations per trajectory, with a verdict line."""
    header = ("trajectory", "joint", "quantity", "samples", "largest excess", "at [s]")
    lines = ["{:16s} {:26s} {:12s} {:>7s} {:>22s} {:>8s}  limit".format(*header)]
    for name, violations in results.items():
        if not violations:
            lines.append(f"{name:16s} {'-':26s} {'within all limits':12s}")
        for v in violations:
            excess = f"{v.largest_excess:.4g} {UNITS[v.quantity]}"
            lines.append(
                f"{name:16s} {v.joint:26s} {v.quantity:12s} {v.count:7d} {excess:>22s} {v.at_time_s:8.3f}  {v.limit}"
            )
    total = sum(len(v) for v in results.values())
    lines.append(f"{total} violation(s) in {len(results)} trajectory(ies)")
    return "\n".join(lines)


def violations_json(results: dict[str, list[Violation]]) -> dict:
    """The same as plain data: {trajectory: [violation, ...]} and a verdict."""
    return {
        "ok": not any(results.values()),
        "trajectories": {name: [dataclasses.asdict(v) for v in violations] for name, violations in results.items()},
    }
