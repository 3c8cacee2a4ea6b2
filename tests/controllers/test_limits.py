"""The limit guard: nothing outside the position limits, nothing too fast, nothing non-finite."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ari_twin.base.errors import ConfigError
from ari_twin.controllers.actuators import AriActuators
from ari_twin.controllers.limits import TRACKING_HEADROOM, JointLimits, LimitGuard, safe_wheel_velocities
from ari_twin.models import ari_v1
from ari_twin.sim.robot import load_model
from ari_twin.sim.simulation import Simulation

LIMITS = JointLimits.for_joints(ari_v1.POSITION_JOINTS)
DT = 0.01
hostile = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(min_value=-1e6, max_value=1e6),
    st.sampled_from([np.nan, np.inf, -np.inf, 1e300, -1e300, 0.0]),
)
hostile_vectors = st.lists(hostile, min_size=len(LIMITS.names), max_size=len(LIMITS.names))


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(hostile_vectors, hostile_vectors), min_size=1, max_size=20))
def test_guard_output_is_always_safe(commands):
    guard = LimitGuard(LIMITS, DT)
    guard.reset(ari_v1_home())
    previous = ari_v1_home()
    for q_ref, qd_ref in commands:
        q, qd = guard.filter(np.array(q_ref), np.array(qd_ref))
        assert np.isfinite(q).all() and np.isfinite(qd).all()
        assert np.all(q >= LIMITS.lower) and np.all(q <= LIMITS.upper)
        assert np.all(np.abs(q - previous) <= LIMITS.velocity * DT + 1e-12)
        assert np.all(np.abs(qd) <= LIMITS.velocity)
        previous = q


_SIM = Simulation(load_model(), control_dt_s=DT)
_ACTUATORS = AriActuators(_SIM.model, _SIM.index, DT)


@settings(max_examples=100, deadline=None)
@given(hostile_vectors, hostile_vectors, st.lists(hostile, min_size=2, max_size=2))
def test_controls_written_to_mujoco_stay_inside_the_ranges(q_ref, qd_ref, wheels):
    data = _SIM.data
    _ACTUATORS.reset(data)
    _ACTUATORS.command_joints(data, np.array(q_ref), np.array(qd_ref))
    _ACTUATORS.command_wheels(data, np.array(wheels))
    ctrl = data.ctrl
    assert np.isfinite(ctrl).all()
    low, high = _SIM.model.actuator_ctrlrange.T
    assert np.all(ctrl >= low) and np.all(ctrl <= high)


def test_non_finite_entries_hold_the_last_safe_value():
    guard = LimitGuard(LIMITS, DT)
    guard.reset(ari_v1_home())
    q, qd = guard.filter(np.full(len(LIMITS.names), np.nan), np.full(len(LIMITS.names), np.inf))
    np.testing.assert_allclose(q, ari_v1_home())
    np.testing.assert_allclose(qd, 0.0)


def test_huge_jump_is_rate_limited():
    guard = LimitGuard(LIMITS, DT)
    guard.reset(ari_v1_home())
    q, _ = guard.filter(LIMITS.upper + 10.0, np.zeros(len(LIMITS.names)))
    np.testing.assert_allclose(q, np.minimum(ari_v1_home() + LIMITS.velocity * DT, LIMITS.upper))


def test_wheel_velocities_are_finite_and_clamped():
    np.testing.assert_allclose(safe_wheel_velocities(np.array([np.nan, 100.0])), [0.0, 8.0])


def test_soft_bounds_and_violations():
    lower, _ = LIMITS.soft_bounds()
    head = LIMITS.names.index("head_1_joint")
    hand = LIMITS.names.index("hand_left_fingers_joint")
    assert lower[head] == pytest.approx(LIMITS.lower[head] + 0.07)
    assert lower[hand] == LIMITS.lower[hand]  # hands close fully
    q = ari_v1_home()
    q[head] = 2.0
    found = LIMITS.violations(q)
    assert len(found) == 1 and "head_1_joint" in found[0]


def test_a_subset_is_the_named_joints_own_limits():
    names = ("head_1_joint", "arm_left_2_joint", "arm_right_4_joint")
    picked = JointLimits.for_joints(names).subset([2, 0])
    alone = JointLimits.for_joints((names[2], names[0]))
    assert picked.names == alone.names
    for field in ("lower", "upper", "velocity", "acceleration", "jerk"):
        np.testing.assert_array_equal(getattr(picked, field), getattr(alone, field))


def test_unknown_joint_is_named():
    with pytest.raises(ConfigError, match="arm_left_5_joint"):
        JointLimits.for_joints(["arm_left_5_joint"])


def ari_v1_home() -> np.ndarray:
    return np.array([ari_v1.HOME_POSITIONS_RAD[n] for n in ari_v1.POSITION_JOINTS])


def test_trackable_bounds_from_rest_allow_one_frame_of_full_acceleration():
    limits = JointLimits.for_joints(ari_v1.ARM_LEFT_JOINTS)
    q = (limits.lower + limits.upper) / 2
    lower, upper = limits.trackable_bounds(q, np.zeros_like(q), 1 / 15)
    np.testing.assert_allclose(upper, q + TRACKING_HEADROOM * limits.acceleration / 15**2)
    np.testing.assert_allclose(lower, q - TRACKING_HEADROOM * limits.acceleration / 15**2)


def test_trackable_bounds_keep_a_moving_joint_within_acceleration_and_velocity():
    limits = JointLimits.for_joints(ari_v1.ARM_LEFT_JOINTS)
    q, dt = (limits.lower + limits.upper) / 2, 1 / 15
    planned = TRACKING_HEADROOM * ari_v1.TRAJECTORY_VELOCITY_FRACTION * limits.velocity
    lower, upper = limits.trackable_bounds(q, planned, dt)  # at the fastest it may go: it may only slow down
    np.testing.assert_allclose(upper, q + planned * dt)
    np.testing.assert_allclose(lower, q + planned * dt - TRACKING_HEADROOM * limits.acceleration * dt**2)


def test_trackable_bounds_drop_the_acceleration_bound_at_a_limit():
    limits = JointLimits.for_joints(ari_v1.ARM_LEFT_JOINTS)
    _, soft_upper = limits.soft_bounds()
    dt = 1 / 15
    fast = TRACKING_HEADROOM * ari_v1.TRAJECTORY_VELOCITY_FRACTION * limits.velocity
    lower, upper = limits.trackable_bounds(soft_upper, fast, dt)  # arriving at the limit at full speed
    np.testing.assert_allclose(upper, soft_upper)
    np.testing.assert_allclose(lower, soft_upper - fast * dt)


@settings(max_examples=100, deadline=None)
@given(st.lists(st.floats(0, 1), min_size=4, max_size=4), st.lists(st.floats(-1, 1), min_size=4, max_size=4))
def test_trackable_bounds_are_never_empty_and_stay_inside(where, speed):
    limits = JointLimits.for_joints(ari_v1.ARM_LEFT_JOINTS)
    soft_lower, soft_upper = limits.soft_bounds()
    q = soft_lower + np.array(where) * (soft_upper - soft_lower)
    qd = np.array(speed) * ari_v1.TRAJECTORY_VELOCITY_FRACTION * limits.velocity
    lower, upper = limits.trackable_bounds(q, qd, 1 / 15)
    assert np.all(lower <= upper)
    assert np.all(lower >= soft_lower - 1e-12) and np.all(upper <= soft_upper + 1e-12)
    assert np.all(upper - q <= ari_v1.TRAJECTORY_VELOCITY_FRACTION * limits.velocity / 15 + 1e-12)
    assert np.all(q - lower <= ari_v1.TRAJECTORY_VELOCITY_FRACTION * limits.velocity / 15 + 1e-12)
