"""Jerk-limited, synchronised joint trajectories with ruckig (community edition), that never raise.

The invariant, held at every control period: the reference (position, velocity, acceleration) can
brake to rest inside the joint's position limits within its velocity, acceleration and jerk limits.
ruckig's community edition does not enforce position limits and may overshoot when replanning, so
every plan's position extrema are checked before it is used; a command whose plan would break the
invariant is replaced by the nearest feasible one (counted in `clamped_targets`), and non-finite
entries keep the last valid value (counted in `ignored_values`). Intermediate waypoints are never
used (they call a cloud service).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numpy as np
import ruckig

from ari_twin.base.errors import ConfigError
from ari_twin.controllers.limits import JointLimits
from ari_twin.models.ari_v1 import TRAJECTORY_VELOCITY_FRACTION

_EXTREMA_TOLERANCE_RAD = 1e-9  # round-off in ruckig's planned extrema
_AT_REST_RAD_S = 1e-6  # slower than this counts as standing still
_BISECTION_STEPS = 8  # the nearest feasible target is found to 1/256 of the way to the requested one
_ACCEPTED = (ruckig.Result.Working, ruckig.Result.Finished)
MAX_SEGMENT_S = 600.0  # longest minimum duration of a segment; longer ones are shortened to this (counted)
PATH_CHECK_STEP_RAD = 0.05  # planned paths are checked for self-collision at least this finely

ConfigurationCheck = Callable[[np.ndarray], bool]  # configurations (N, J) [rad] -> all acceptable?


def _planned(otg: ruckig.Ruckig, inp: ruckig.InputParameter, trajectory: ruckig.Trajectory) -> bool:
    """ruckig's calculate; False for any failure (its errors, and result codes its Python enum lacks)."""
    try:
        return otg.calculate(inp, trajectory) in _ACCEPTED
    except (ValueError, ruckig.RuckigError):
        return False


class TrajectorySample(NamedTuple):
    """Reference at one control tick, arrays (J,): [rad], [rad/s], [rad/s^2]."""

    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    finished: bool


class JointTrajectoryController:
    """Online ruckig generator for a group of joints, sampled once per control period.

    Position mode moves all joints to a target together (time-synchronised); velocity mode follows
    target velocities, and each tick a joint whose jerk-limited stop (planned by ruckig) would leave
    the soft limits is made to stop instead. A position target reached at speed is followed by a
    stop if no new target comes. No command makes `update()` raise (see the module docstring).

    With `configuration_check` (e.g. controllers.self_collision.SelfCollision.clear) every planned path,
    stops included, is sampled every PATH_CHECK_STEP_RAD of the largest joint's travel and must pass it
    (unless the reference already fails it where the path starts).
    """

    def __init__(self, limits: JointLimits, dt_s: float, configuration_check: ConfigurationCheck | None = None) -> None:
        n = len(limits.names)
        self.limits = limits
        self.dt_s = dt_s
        self.configuration_check = configuration_check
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
        self.clamped_targets = 0  # position targets replaced by a nearer feasible one
        self.ignored_values = 0  # non-finite command entries, replaced by the last valid value
        self.planning_failures = 0  # ticks where ruckig failed and the reference braked or held instead
        self.reset(np.clip(np.zeros(n), self.soft_lower, self.soft_upper))

    @property
    def names(self) -> tuple[str, ...]:
        """Joint names of the group."""
        return self.limits.names

    def reset(self, q: np.ndarray) -> None:
        """Hold still at q (J,) [rad] (non-finite entries: the current reference; clamped into the soft limits)."""
        q = self._finite(q, np.asarray(self._input.current_position, float))
        q = np.clip(q, self.soft_lower, self.soft_upper)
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
        """Plan to reach q (J,) [rad] with velocity qd (J,) [rad/s]; returns the target actually planned.

        With min_duration_s the motion takes at least that long (for timed waypoints). Non-finite
        positions keep the last target's value; targets are clamped into the soft limits; a target
        velocity whose planned path would leave the position limits is replaced by zero; a target that
        cannot be reached inside the limits from the current motion is replaced by the feasible point
        nearest to it on the way from where the reference would come to rest, or by braking.
        """
        finite = self._finite(q, self.target)
        requested = np.clip(finite, self.soft_lower, self.soft_upper)
        zero = np.zeros_like(requested)
        velocity = zero if qd is None else self._finite(qd, zero)
        vmax = np.asarray(self._input.max_velocity)
        velocity = np.clip(velocity, -vmax, vmax)
        duration = None if min_duration_s is None or not np.isfinite(min_duration_s) else max(0.0, min_duration_s)
        if duration is not None and duration > MAX_SEGMENT_S:
            duration = MAX_SEGMENT_S
            self.clamped_targets += 1
        inp = self._input
        inp.control_interface = ruckig.ControlInterface.Position
        inp.synchronization = ruckig.Synchronization.Time
        inp.target_acceleration = zero
        inp.minimum_duration = duration
        self._velocity_mode = False
        self.finished = False
        if not np.array_equal(requested, finite):
            self.clamped_targets += 1
        passing_inside = self._stops_inside(requested, velocity, zero, self.limits.lower, self.limits.upper).all()
        if (passing_inside and self._plan_reaches(requested, velocity)) or self._plan_reaches(requested, zero):
            return requested
        self.clamped_targets += 1
        rest, stops_inside = self._rest_positions()
        if stops_inside.all():
            nearest = self._nearest_feasible(rest, requested)
            if nearest is not None:
                return nearest
        self._brake()
        return self.target

    def set_velocity_target(self, qd: np.ndarray) -> None:
        """Follow velocities qd (J,) [rad/s], clamped to the limits; non-finite entries mean stop."""
        qd = np.asarray(qd, float)
        if qd.shape != (len(self.names),):
            raise ConfigError(f"velocity target for {self.names} must have shape ({len(self.names)},), got {qd.shape}")
        vmax = np.asarray(self._input.max_velocity)
        self._velocity_target = np.clip(self._finite(qd, np.zeros_like(qd)), -vmax, vmax)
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

    def _finite(self, values: np.ndarray, fallback: np.ndarray) -> np.ndarray:
        """values (J,) with non-finite entries replaced by fallback's (each one counted)."""
        values = np.asarray(values, float)
        if values.shape != fallback.shape:
            raise ConfigError(f"command for {self.names} must have shape {fallback.shape}, got {values.shape}")
        bad = ~np.isfinite(values)
        self.ignored_values += int(bad.sum())
        return np.where(bad, fallback, values)

    def _plan_reaches(self, target: np.ndarray, velocity: np.ndarray) -> bool:
        """Set the position target (J,) and its velocity; True if ruckig's plan stays inside the limits."""
        self._input.target_position = target
        self._input.target_velocity = velocity
        trajectory = ruckig.Trajectory(len(self.names))
        if not _planned(self._otg, self._input, trajectory):
            return False
        return bool(self._inside(trajectory, self.limits.lower, self.limits.upper).all()) and self._path_passes(
            trajectory
        )

    def _path_passes(self, trajectory: ruckig.Trajectory) -> bool:
        """Whether the configuration check accepts the trajectory's sampled positions (True without a check)."""
        if self.configuration_check is None:
            return True
        start = np.array(trajectory.at_time(0.0)[0])
        if not self.configuration_check(start):
            return True  # already failing: any path is no worse than standing
        extrema = trajectory.position_extrema
        travel = max(max(e.max - e.min for e in extrema), 0.0)
        samples = max(2, int(np.ceil(travel / PATH_CHECK_STEP_RAD)) + 1)
        times = np.linspace(0.0, trajectory.duration, samples)[1:]
        return self.configuration_check(np.array([trajectory.at_time(t)[0] for t in times]))

    def _nearest_feasible(self, rest: np.ndarray, requested: np.ndarray) -> np.ndarray | None:
        """The feasible target on the segment rest -> requested nearest to requested (bisection), or None."""
        rest = np.clip(rest, self.soft_lower, self.soft_upper)
        zero = np.zeros_like(rest)
        feasible, low, high = None, 0.0, 1.0
        if self._plan_reaches(rest, zero):
            feasible = rest
        for _ in range(_BISECTION_STEPS):
            middle = (low + high) / 2
            candidate = rest + middle * (requested - rest)
            if self._plan_reaches(candidate, zero):
                feasible, low = candidate, middle
            else:
                high = middle
        if feasible is not None:
            self._plan_reaches(feasible, zero)  # leave the accepted plan in the input
        return feasible

    def _brake(self) -> None:
        """Come to rest (velocity mode, target 0): by the invariant the stop stays inside the limits."""
        rest, _ = self._rest_positions()
        self.set_velocity_target(np.zeros(len(self.names)))
        self._input.target_position = np.clip(rest, self.limits.lower, self.limits.upper)

    def _step(self) -> None:
        """One ruckig step; should ruckig fail, brake instead, and failing that hold the reference still."""
        if self._stepped():
            return
        self.planning_failures += 1
        self.set_velocity_target(np.zeros(len(self.names)))
        self._input.target_velocity = self._velocity_target
        if not self._stepped():
            out, held = self._output, np.array(self._input.current_position)
            out.new_position, out.new_velocity, out.new_acceleration = held, np.zeros_like(held), np.zeros_like(held)
            self._result = ruckig.Result.Finished

    def _stepped(self) -> bool:
        """ruckig's update into the output; False if it failed (the result is kept in `_result`)."""
        try:
            self._result = self._otg.update(self._input, self._output)
        except (ValueError, ruckig.RuckigError):
            self._result = ruckig.Result.Error
        return self._result in _ACCEPTED

    def _rest_positions(self) -> tuple[np.ndarray, np.ndarray]:
        """Where a jerk-limited stop from the current reference comes to rest (J,) [rad], and per joint
        whether that stop stays inside the position limits (all False if ruckig cannot plan it)."""
        inp = self._input
        q = np.array(inp.current_position)
        trajectory = self._stop_trajectory(q, np.array(inp.current_velocity), np.array(inp.current_acceleration))
        if trajectory is None:
            return q, np.zeros(len(self.names), dtype=bool)
        rest = np.array(trajectory.at_time(trajectory.duration)[0])
        return rest, self._inside(trajectory, self.limits.lower, self.limits.upper)

    def _stops_inside(
        self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, lower: np.ndarray, upper: np.ndarray
    ) -> np.ndarray:
        """Per joint (J,): does a jerk-limited stop from state (q, qd, qdd) stay inside [lower, upper]?"""
        trajectory = self._stop_trajectory(q, qd, qdd)
        if trajectory is None:
            return np.zeros(len(self.names), dtype=bool)
        inside = self._inside(trajectory, lower, upper)
        return inside if self._path_passes(trajectory) else np.zeros_like(inside)

    @staticmethod
    def _inside(trajectory: ruckig.Trajectory, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
        """Per joint (J,): do the trajectory's position extrema lie inside [lower, upper]?"""
        tol = _EXTREMA_TOLERANCE_RAD
        extrema = trajectory.position_extrema
        return np.array([e.min >= lo - tol and e.max <= hi + tol for e, lo, hi in zip(extrema, lower, upper)])

    def _stop_trajectory(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> ruckig.Trajectory | None:
        """ruckig's time-optimal jerk-limited stop from (q, qd, qdd), or None if it cannot plan one."""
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
        if not _planned(self._brake_otg, stop, trajectory):
            return None
        return trajectory
