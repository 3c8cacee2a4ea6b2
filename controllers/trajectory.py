"""Jerk-limited, synchronised joint trajectories with ruckig (community edition), that never raise.

The invariant, held at every control period: the reference (position, velocity, acceleration) can
brake to rest inside the joint's position limits within its velocity, acceleration and jerk limits.
ruckig's community edition does not enforce position limits and may overshoot when replanning, so
every plan is sampled at the control ticks and checked before it is used (its `position_extrema` can be
wrong: ruckig issue #215); a command whose plan would break the invariant is replaced by the nearest
feasible one, or ignored while the motion under way goes on (counted in `clamped_targets`), and
non-finite entries keep the last valid value (counted in `ignored_values`). Intermediate waypoints are
never used (they call a cloud service).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numpy as np
import ruckig

from ari_twin.base.errors import ConfigError
from ari_twin.controllers.limits import JointLimits
from ari_twin.models.ari_v1 import TRAJECTORY_VELOCITY_FRACTION

_ROUND_OFF_RAD = 1e-9  # allowed past a limit in ruckig's sampled positions
_AT_REST_RAD_S = 1e-6  # slower than this counts as standing still
_BISECTION_STEPS = 8  # the nearest feasible target is found to 1/256 of the way to the requested one
_ACCEPTED = (ruckig.Result.Working, ruckig.Result.Finished)
MAX_SEGMENT_S = 600.0  # longest minimum duration of a segment; longer ones are shortened to this (counted)
MAX_CHECKED_TICKS = 1000  # a longer plan is checked at this many samples, conservatively (see _tick_positions)
PATH_CHECK_STEP_RAD = 0.03  # planned paths are checked for self-collision at least this finely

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
    finished: bool  # at the position target, or (velocity mode) told to stop and at rest


class JointTrajectoryController:
    """Online ruckig generator for a group of joints, sampled once per control period.

    Position mode moves all joints to a target together (time-synchronised) along a plan that was
    checked, tick by tick, before it was adopted; the reference is that plan sampled at the control
    ticks. Velocity mode follows target velocities, and each tick a joint whose jerk-limited stop would
    leave the soft limits is made to stop instead. A position target reached at speed is followed by a
    stop if no new target comes. A command that cannot be planned inside the limits is replaced by the
    feasible target nearest to it, or, failing that, ignored: the adopted plan goes on (`clamped_targets`).

    With `configuration_check` (e.g. controllers.self_collision.SelfCollision.clear) every plan, and
    every stop, is also sampled every PATH_CHECK_STEP_RAD of the largest joint's travel and must pass it
    (a reference that fails it where it stands may only take paths that get out and stay out). With
    check_stops=False (offline trajectories, where the next target always comes) only the plans' own paths
    are held to the check; the stops after them to the position limits only.
    """

    def __init__(
        self,
        limits: JointLimits,
        dt_s: float,
        configuration_check: ConfigurationCheck | None = None,
        check_stops: bool = True,
    ) -> None:
        n = len(limits.names)
        self.limits = limits
        self.dt_s = dt_s
        self.configuration_check = configuration_check
        self.check_stops = check_stops  # False: the stops after plans are held to the limits only (offline use)
        self.soft_lower, self.soft_upper = limits.soft_bounds()
        self._otg = ruckig.Ruckig(n)  # plans only; the reference samples the adopted plan itself
        self._max_velocity = limits.velocity * TRAJECTORY_VELOCITY_FRACTION
        self._velocity_target = np.zeros(n)
        self._velocity_mode = False
        self.clamped_targets = 0  # commands replaced by a nearer feasible one, or ignored
        self.ignored_values = 0  # non-finite command entries, replaced by the last valid value
        self.planning_failures = 0  # ticks where ruckig could not plan a velocity-mode step (the reference held)
        zero = np.zeros(n)
        self._state = TrajectorySample(np.clip(zero, self.soft_lower, self.soft_upper), zero, zero, True)
        self.reset(self._state.position)

    @property
    def names(self) -> tuple[str, ...]:
        """Joint names of the group."""
        return self.limits.names

    def reset(self, q: np.ndarray) -> None:
        """Hold still at q (J,) [rad] (non-finite entries: the current reference; clamped into the soft limits)."""
        q = np.clip(self._finite(q, self._state.position), self.soft_lower, self.soft_upper)
        zero = np.zeros_like(q)
        self._state = TrajectorySample(q, zero, zero, True)
        self._target = q.copy()
        self._plan: ruckig.Trajectory | None = None
        self._plan_time_s = 0.0
        self._velocity_mode = False
        self.finished = True

    @property
    def target(self) -> np.ndarray:
        """The current position target (J,) [rad], a copy."""
        return self._target.copy()

    @property
    def state(self) -> TrajectorySample:
        """The reference the next sample starts from."""
        return self._state._replace(finished=False)

    def set_position_target(
        self, q: np.ndarray, qd: np.ndarray | None = None, min_duration_s: float | None = None
    ) -> np.ndarray:
        """Plan to reach q (J,) [rad] with velocity qd (J,) [rad/s]; returns the target actually planned.

        With min_duration_s the motion takes at least that long (for timed waypoints, at most
        MAX_SEGMENT_S). Non-finite positions keep the last target's value; targets are clamped into the
        soft limits; a target velocity whose plan would leave the limits is replaced by zero; a target
        that cannot be reached inside the limits from the current motion is replaced by the feasible
        point nearest to it on the way from where the reference would come to rest; if there is none,
        the motion under way goes on.
        """
        finite = self._finite(q, self._target)
        requested = np.clip(finite, self.soft_lower, self.soft_upper)
        zero = np.zeros_like(requested)
        velocity = np.clip(zero if qd is None else self._finite(qd, zero), -self._max_velocity, self._max_velocity)
        duration = None if min_duration_s is None or not np.isfinite(min_duration_s) else max(0.0, min_duration_s)
        if duration is not None and duration > MAX_SEGMENT_S:
            duration = MAX_SEGMENT_S
            self.clamped_targets += 1
        if not np.array_equal(requested, finite):
            self.clamped_targets += 1
        for target_velocity in (velocity, zero) if velocity.any() else (zero,):
            plan = self._checked_plan(requested, target_velocity, duration)
            if plan is not None:
                return self._adopt(plan, requested)
        self.clamped_targets += 1
        rest = self._rest_position()
        feasible = None
        low, high = 0.0, 1.0
        for _ in range(_BISECTION_STEPS):
            middle = (low + high) / 2
            candidate = rest + middle * (requested - rest)
            plan = self._checked_plan(candidate, zero, duration)
            if plan is not None:
                feasible, low = (plan, candidate), middle
            else:
                high = middle
        if feasible is None:
            plan = self._checked_plan(rest, zero, None)
            feasible = None if plan is None else (plan, rest)
        if feasible is not None:
            return self._adopt(*feasible)
        return self.target  # nothing feasible: the adopted plan (or velocity mode) goes on

    def set_velocity_target(self, qd: np.ndarray) -> None:
        """Follow velocities qd (J,) [rad/s], clamped to the limits; non-finite entries mean stop."""
        qd = np.asarray(qd, float)
        if qd.shape != (len(self.names),):
            raise ConfigError(f"velocity target for {self.names} must have shape ({len(self.names)},), got {qd.shape}")
        self._velocity_target = np.clip(self._finite(qd, np.zeros_like(qd)), -self._max_velocity, self._max_velocity)
        self._velocity_mode = True
        self._plan = None

    def update(self) -> TrajectorySample:
        """Advance one control period and return the new reference."""
        if self._velocity_mode:
            sample = self._velocity_step()
        elif self._plan is None:
            sample = self._state._replace(finished=True)
        else:
            self._plan_time_s += self.dt_s
            end = self._plan_time_s >= self._plan.duration - 1e-12
            position, velocity, acceleration = self._plan.at_time(min(self._plan_time_s, self._plan.duration))
            sample = TrajectorySample(np.array(position), np.array(velocity), np.array(acceleration), end)
            if end:
                self._plan = None
                if np.abs(sample.velocity).max() > _AT_REST_RAD_S:  # arrived at speed and nothing followed
                    self.set_velocity_target(np.zeros(len(self.names)))
        self._state = sample
        self.finished = sample.finished
        return sample

    # --- planning -------------------------------------------------------------------------
    def _finite(self, values: np.ndarray, fallback: np.ndarray) -> np.ndarray:
        """values (J,) with non-finite entries replaced by fallback's (each one counted)."""
        values = np.asarray(values, float)
        if values.shape != fallback.shape:
            raise ConfigError(f"command for {self.names} must have shape {fallback.shape}, got {values.shape}")
        bad = ~np.isfinite(values)
        self.ignored_values += int(bad.sum())
        return np.where(bad, fallback, values)

    def _adopt(self, plan: ruckig.Trajectory, target: np.ndarray) -> np.ndarray:
        """Follow `plan` from now; returns its target."""
        self._plan, self._plan_time_s = plan, 0.0
        self._target = np.array(target, float)
        self._velocity_mode = False
        self.finished = False
        return self.target

    def _input(self, interface: ruckig.ControlInterface) -> ruckig.InputParameter:
        """ruckig input starting from the current reference, with the group's limits."""
        inp = ruckig.InputParameter(len(self.names))
        inp.control_interface = interface
        inp.current_position = self._state.position
        inp.current_velocity = self._state.velocity
        inp.current_acceleration = self._state.acceleration
        inp.max_velocity = self._max_velocity
        inp.max_acceleration = self.limits.acceleration
        inp.max_jerk = self.limits.jerk
        inp.target_acceleration = np.zeros(len(self.names))
        return inp

    def _checked_plan(
        self, target: np.ndarray, velocity: np.ndarray, min_duration_s: float | None
    ) -> ruckig.Trajectory | None:
        """A time-synchronised plan to (target, velocity) whose ticks stay inside the limits and pass the
        configuration check, and from whose end a stop does too; None if there is none."""
        inp = self._input(ruckig.ControlInterface.Position)
        inp.synchronization = ruckig.Synchronization.Time
        inp.target_position, inp.target_velocity = target, velocity
        inp.minimum_duration = min_duration_s
        trajectory = ruckig.Trajectory(len(self.names))
        if not _planned(self._otg, inp, trajectory):
            return None
        if not self._safe(trajectory, self.limits.lower, self.limits.upper).all():
            return None
        if velocity.any():  # it ends moving: the stop that follows must be safe too
            end = trajectory.at_time(trajectory.duration)
            stop = self._stop_trajectory(np.array(end[0]), np.array(end[1]), np.array(end[2]))
            if stop is None or not self._safe(stop, self.limits.lower, self.limits.upper, self.check_stops).all():
                return None
        return trajectory

    def _velocity_step(self) -> TrajectorySample:
        """One tick of velocity mode: toward the target velocities, with every joint whose stop from the
        next state would leave the soft limits (or fail the configuration check) stopping instead."""
        target = self._velocity_target
        for _ in range(2):
            sample = self._velocity_sample(target)
            if sample is None:
                break
            safe = self._stops_safe(sample, self.soft_lower, self.soft_upper)
            if safe.all() or not target.any():
                return self._finish_velocity(sample, target)
            target = np.where(safe, target, 0.0)  # the stop from here was checked last tick
        stop = self._velocity_sample(np.zeros(len(self.names)))
        if stop is not None:
            return self._finish_velocity(stop, np.zeros(len(self.names)))
        self.planning_failures += 1
        zero = np.zeros(len(self.names))
        return TrajectorySample(self._state.position.copy(), zero, zero, True)

    def _velocity_sample(self, target: np.ndarray) -> TrajectorySample | None:
        """The reference one tick ahead on ruckig's way to target velocities (J,), or None."""
        inp = self._input(ruckig.ControlInterface.Velocity)
        inp.synchronization = ruckig.Synchronization.No
        inp.target_velocity = target
        trajectory = ruckig.Trajectory(len(self.names))
        if not _planned(self._otg, inp, trajectory):
            return None
        position, velocity, acceleration = (
            np.array(v) for v in trajectory.at_time(min(self.dt_s, trajectory.duration))
        )
        position += velocity * max(0.0, self.dt_s - trajectory.duration)  # at the target velocity: it goes on
        return TrajectorySample(position, velocity, acceleration, False)

    def _finish_velocity(self, sample: TrajectorySample, target: np.ndarray) -> TrajectorySample:
        """The velocity-mode sample, finished once told to stop and at rest."""
        at_rest = max(np.abs(sample.velocity).max(), np.abs(sample.acceleration).max()) <= _AT_REST_RAD_S
        self._target = sample.position.copy() if at_rest else self._target
        return sample._replace(finished=bool(at_rest and not target.any()))

    def _rest_position(self) -> np.ndarray:
        """Where a jerk-limited stop from the current reference comes to rest (J,) [rad], inside the soft limits."""
        s = self._state
        stop = self._stop_trajectory(s.position, s.velocity, s.acceleration)
        rest = s.position if stop is None else np.array(stop.at_time(stop.duration)[0])
        return np.clip(rest, self.soft_lower, self.soft_upper)

    def _stops_safe(self, state: TrajectorySample, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
        """Per joint (J,): does a jerk-limited stop from `state` stay inside [lower, upper] (and, for all
        joints together, pass the configuration check)?"""
        stop = self._stop_trajectory(state.position, state.velocity, state.acceleration)
        if stop is None:
            return np.zeros(len(self.names), dtype=bool)
        return self._safe(stop, lower, upper)

    def _safe(
        self, trajectory: ruckig.Trajectory, lower: np.ndarray, upper: np.ndarray, checked: bool = True
    ) -> np.ndarray:
        """Per joint (J,): the trajectory's reference stays inside [lower, upper]; all False if its path fails
        the configuration check (when `checked`)."""
        positions, reach = self._tick_positions(trajectory)
        inside = self._inside(positions, lower + reach, upper - reach)
        return inside if not checked or self._path_passes(positions) else np.zeros_like(inside)

    def _tick_positions(self, trajectory: ruckig.Trajectory) -> tuple[np.ndarray, np.ndarray]:
        """The trajectory's positions (K, J) at every control tick from its start (k dt) and at its end (what
        the reference will be), and how far (J,) [rad] the reference may stray from them: 0. (ruckig's
        community `position_extrema` can be wrong, ruckig issue #215.)

        A plan longer than MAX_CHECKED_TICKS ticks is sampled MAX_CHECKED_TICKS times evenly instead; the
        reference then strays at most half a sampling interval at full speed from the samples.
        """
        duration = trajectory.duration
        if duration <= MAX_CHECKED_TICKS * self.dt_s:
            times = np.append(np.arange(0.0, duration, self.dt_s), duration)
            reach = np.zeros(len(self.names))
        else:
            times = np.linspace(0.0, duration, MAX_CHECKED_TICKS + 1)
            reach = self._max_velocity * (times[1] - times[0]) / 2
        return np.array([trajectory.at_time(t)[0] for t in times]), reach

    def _path_passes(self, positions: np.ndarray) -> bool:
        """Whether the configuration check accepts a path (K, J), checked at its start, its end and one
        sample every PATH_CHECK_STEP_RAD of the largest joint's travel between: every sample must pass, or, for a
        path that starts where the check fails (e.g. after a reset into contact), every sample from the first
        that passes, which must exist (the path gets out and stays out). True without a check."""
        check = self.configuration_check
        if check is None:
            return True
        travel = np.concatenate([[0.0], np.cumsum(np.abs(np.diff(positions, axis=0)).max(axis=1))])
        step = np.floor(travel / PATH_CHECK_STEP_RAD)
        picked = np.flatnonzero(np.diff(step, prepend=-1.0, append=step[-1] + 1) > 0)  # first of each step, the end
        picked = np.unique(np.append(picked[picked < len(positions)], len(positions) - 1))
        out = False
        for k in picked:
            passes = check(positions[k])
            if out and not passes:
                return False
            out = out or passes
        return out

    @staticmethod
    def _inside(positions: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
        """Per joint (J,): do positions (K, J) stay inside [lower, upper] (to round-off)?"""
        tol = _ROUND_OFF_RAD
        return np.all((positions >= lower - tol) & (positions <= upper + tol), axis=0)

    def _stop_trajectory(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> ruckig.Trajectory | None:
        """ruckig's time-optimal jerk-limited stop from (q, qd, qdd), each joint on its own, or None."""
        stop = ruckig.InputParameter(len(self.names))
        stop.control_interface = ruckig.ControlInterface.Velocity
        stop.synchronization = ruckig.Synchronization.No
        stop.current_position, stop.current_velocity, stop.current_acceleration = q, qd, qdd
        stop.target_velocity = np.zeros_like(q)
        stop.target_acceleration = np.zeros_like(q)
        stop.max_velocity = self._max_velocity
        stop.max_acceleration = self.limits.acceleration
        stop.max_jerk = self.limits.jerk
        trajectory = ruckig.Trajectory(len(self.names))
        if not _planned(self._otg, stop, trajectory):
            return None
        return trajectory
