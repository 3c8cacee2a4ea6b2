"""Jerk-limited, synchronised joint trajectories with ruckig (community edition).

ruckig's community edition does not enforce position limits and may overshoot when replanning, so
targets are clamped into the soft limits and every planned trajectory's position extrema are
checked before it is used. Intermediate waypoints are never used (they call a cloud service).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import ruckig

from ari_twin.base.errors import AriTwinError
from ari_twin.controllers.limits import JointLimits
from ari_twin.models.ari_v1 import TRAJECTORY_VELOCITY_FRACTION

_EXTREMA_TOLERANCE_RAD = 1e-9  # round-off in ruckig's planned extrema
_AT_REST_RAD_S = 1e-6  # slower than this counts as standing still


class TrajectorySample(NamedTuple):
    """Reference at one control tick, arrays (J,): [rad], [rad/s], [rad/s^2]."""

    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    finished: bool


class TrajectoryError(AriTwinError):
    """ruckig could not plan a trajectory that stays inside the joint limits."""


class JointTrajectoryController:
    """Online ruckig generator for a group of joints, sampled once per control period.

    Position mode moves all joints to a target together (time-synchronised); velocity mode follows
    target velocities, and each tick a joint whose jerk-limited stop (planned by ruckig) would leave
    the soft limits is made to stop instead. A position target reached at speed is followed by a
    stop if no new target comes.
    """

    def __init__(self, limits: JointLimits, dt_s: float) -> None:
        n = len(limits.names)
        self.limits = limits
        self.dt_s = dt_s
        self.soft_lower, self.soft_upper = limits.soft_bounds()
        self._otg = ruckig.Ruckig(n, dt_s)
        self._brake_otg = ruckig.Ruckig(n)  # plans trial stops, never steps
        self._result = ruckig.Result.Finished
        self._input = ruckig.InputParameter(n)
        self._output = ruckig.OutputParameter(n)
        self._input.max_velocity = limits.velocity * TRAJECTORY_VELOCITY_FRACTION
        self._input.max_acceleration = limits.acceleration
        self._input.max_jerk = limits.jerk
        self._velocity_target = np.zeros(n)
        self._velocity_mode = False
        self.finished = True  # the last sample reached the position target
        self.reset(np.clip(np.zeros(n), self.soft_lower, self.soft_upper))

    @property
    def names(self) -> tuple[str, ...]:
        """Joint names of the group."""
        return self.limits.names

    def reset(self, q: np.ndarray) -> None:
        """Hold still at q (J,) [rad] (clamped into the soft limits)."""
        q = np.clip(np.asarray(q, float), self.soft_lower, self.soft_upper)
        self._input.current_position = q
        self._input.current_velocity = np.zeros_like(q)
        self._input.current_acceleration = np.zeros_like(q)
        self.set_position_target(q)

    @property
    def target(self) -> np.ndarray:
        """The current position target (J,) [rad], a copy."""
        return np.array(self._input.target_position)

    @property
    def state(self) -> TrajectorySample:
        """The reference the next sample starts from."""
        inp = self._input
        return TrajectorySample(
            np.array(inp.current_position), np.array(inp.current_velocity), np.array(inp.current_acceleration), False
        )

    def set_position_target(
        self, q: np.ndarray, qd: np.ndarray | None = None, min_duration_s: float | None = None
    ) -> np.ndarray:
        """Plan to reach q (J,) [rad] with velocity qd (J,) [rad/s]; returns the clamped target.

        With min_duration_s the motion takes at least that long (for timed waypoints). A target
        velocity whose planned path would leave the soft limits is replaced by zero.
        """
        target = np.clip(np.asarray(q, float), self.soft_lower, self.soft_upper)
        target_velocity = np.zeros_like(target) if qd is None else np.asarray(qd, float)
        vmax = np.asarray(self._input.max_velocity)
        target_velocity = np.where(np.isfinite(target_velocity), np.clip(target_velocity, -vmax, vmax), 0.0)
        inp = self._input
        inp.control_interface = ruckig.ControlInterface.Position
        inp.synchronization = ruckig.Synchronization.Time
        inp.target_position = target
        inp.target_acceleration = np.zeros_like(target)
        inp.minimum_duration = min_duration_s
        self._velocity_mode = False
        self.finished = False
        for velocity in (target_velocity, np.zeros_like(target)):
            inp.target_velocity = velocity
            stops_inside = self._stops_inside(
                target, velocity, np.zeros_like(target), self.limits.lower, self.limits.upper
            )
            if stops_inside.all() and self._plan_is_inside_limits():
                return target
        raise TrajectoryError(
            f"no trajectory to {np.round(target, 4).tolist()} stays inside the limits of {self.names}"
        )

    def set_velocity_target(self, qd: np.ndarray) -> None:
        """Follow velocities qd (J,) [rad/s]; non-finite entries mean stop."""
        qd = np.asarray(qd, float)
        vmax = np.asarray(self._input.max_velocity)
        self._velocity_target = np.where(np.isfinite(qd), np.clip(qd, -vmax, vmax), 0.0)
        self._velocity_mode = True
        self._input.control_interface = ruckig.ControlInterface.Velocity
        self._input.synchronization = ruckig.Synchronization.No
        self._input.minimum_duration = None
        self._input.target_acceleration = np.zeros_like(qd)

    def update(self) -> TrajectorySample:
        """Advance one control period and return the new reference."""
        moving = np.abs(np.asarray(self._input.current_velocity)).max() > _AT_REST_RAD_S
        if self.finished and not self._velocity_mode and moving:
            self.set_velocity_target(np.zeros(len(self.names)))  # arrived at speed and nothing followed
        if self._velocity_mode:
            self._input.target_velocity = self._velocity_target
            self._step()
            out = self._output
            inside = self._stops_inside(
                np.array(out.new_position),
                np.array(out.new_velocity),
                np.array(out.new_acceleration),
                self.soft_lower,
                self.soft_upper,
            )
            if not inside.all():  # stop those joints now: the stop from here was checked last tick
                self._input.target_velocity = np.where(inside, self._velocity_target, 0.0)
                self._step()
        else:
            self._step()
        out = self._output
        sample = TrajectorySample(
            np.array(out.new_position),
            np.array(out.new_velocity),
            np.array(out.new_acceleration),
            self._result == ruckig.Result.Finished and not self._velocity_mode,
        )
        out.pass_to_input(self._input)
        self.finished = sample.finished
        return sample

    def _plan_is_inside_limits(self) -> bool:
        trajectory = ruckig.Trajectory(len(self.names))
        result = self._otg.calculate(self._input, trajectory)
        if result not in (ruckig.Result.Working, ruckig.Result.Finished):
            return False
        extrema = trajectory.position_extrema
        low = np.array([e.min for e in extrema])
        high = np.array([e.max for e in extrema])
        return bool(
            np.all(low >= self.limits.lower - _EXTREMA_TOLERANCE_RAD)
            and np.all(high <= self.limits.upper + _EXTREMA_TOLERANCE_RAD)
        )

    def _step(self) -> None:
        self._result = self._otg.update(self._input, self._output)
        if self._result not in (ruckig.Result.Working, ruckig.Result.Finished):
            raise TrajectoryError(f"ruckig failed with {self._result} for joints {self.names}")

    def _stops_inside(
        self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, lower: np.ndarray, upper: np.ndarray
    ) -> np.ndarray:
        """Per joint (J,): does a jerk-limited stop from state (q, qd, qdd) stay inside [lower, upper]?"""
        stop = ruckig.InputParameter(len(self.names))
        stop.control_interface = ruckig.ControlInterface.Velocity
        stop.synchronization = ruckig.Synchronization.No
        stop.current_position, stop.current_velocity, stop.current_acceleration = q, qd, qdd
        stop.target_velocity = np.zeros_like(q)
        stop.target_acceleration = np.zeros_like(q)
        stop.max_velocity = self._input.max_velocity
        stop.max_acceleration = self._input.max_acceleration
        stop.max_jerk = self._input.max_jerk
        trajectory = ruckig.Trajectory(len(self.names))
        if self._brake_otg.calculate(stop, trajectory) not in (ruckig.Result.Working, ruckig.Result.Finished):
            return np.zeros(len(self.names), dtype=bool)
        extrema = trajectory.position_extrema
        tol = _EXTREMA_TOLERANCE_RAD
        return np.array([e.min >= lo - tol and e.max <= hi + tol for e, lo, hi in zip(extrema, lower, upper)])
