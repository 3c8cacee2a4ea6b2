"""The control invariant under any command sequence (hypothesis): the trajectory controllers never raise,
their reference stays inside the position limits and within the velocity, acceleration and jerk limits,
and from every reference a jerk-limited stop comes to rest inside the position limits."""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ari_twin.controllers.limits import JointLimits
from ari_twin.controllers.trajectory import JointTrajectoryController
from ari_twin.models import ari_v1

DT = 0.01  # the twin's control period
ARMS = ari_v1.ARM_LEFT_JOINTS + ari_v1.ARM_RIGHT_JOINTS + ari_v1.HAND_JOINTS
TOL = 1e-6  # relative round-off allowed in finite differences

SPECIAL = [np.nan, np.inf, -np.inf, 1e9, -1e9]


def values(size: int) -> st.SearchStrategy[np.ndarray]:
    """Command vectors: in range, out of range, special values, or mixtures."""
    element = st.one_of(st.floats(-3.5, 3.5), st.sampled_from(SPECIAL), st.floats(allow_nan=True, allow_infinity=True))
    return st.lists(element, min_size=size, max_size=size).map(np.array)


def commands(size: int, limits: JointLimits) -> st.SearchStrategy[tuple]:
    """One control period's command and for how many periods it repeats."""
    soft_lower, soft_upper = limits.soft_bounds()
    edge = st.sampled_from([soft_lower, soft_upper, limits.lower, limits.upper])
    position = st.tuples(
        st.just("position"),
        st.one_of(values(size), edge),
        st.one_of(st.none(), values(size)),
        st.one_of(st.none(), st.floats(allow_nan=True, allow_infinity=True)),
    )
    velocity = st.tuples(st.just("velocity"), values(size), st.none(), st.none())
    alternate = st.tuples(st.just("alternate"), st.none(), st.none(), st.none())
    hold = st.tuples(st.just("hold"), st.none(), st.none(), st.none())
    return st.tuples(st.one_of(position, velocity, alternate, hold), st.integers(1, 25))


def check_invariant(joints: tuple[str, ...], sequence: list[tuple]) -> None:
    limits = JointLimits.for_joints(joints)
    controller = JointTrajectoryController(limits, DT)
    controller.reset(np.array([ari_v1.HOME_POSITIONS_RAD[n] for n in joints]))
    soft_lower, soft_upper = limits.soft_bounds()
    previous = controller.state
    tick = 0
    for (kind, q, qd, duration), repeats in sequence:
        for _ in range(repeats):
            if kind == "position":
                controller.set_position_target(q, qd, duration)
            elif kind == "velocity":
                controller.set_velocity_target(q)
            elif kind == "alternate":
                controller.set_position_target(soft_upper if tick % 2 else soft_lower)
            sample = controller.update()
            tick += 1
            assert np.all(np.isfinite(sample.position))
            assert np.all(sample.position >= limits.lower - 1e-9) and np.all(sample.position <= limits.upper + 1e-9)
            assert np.all(np.abs(sample.velocity) <= limits.velocity * (1 + TOL))
            assert np.all(np.abs(sample.acceleration) <= limits.acceleration * (1 + TOL))
            jerk = (sample.acceleration - previous.acceleration) / DT
            assert np.all(np.abs(jerk) <= limits.jerk * (1 + TOL) + TOL)
            stops_inside = controller._stops_safe(controller.state, limits.lower, limits.upper)
            assert stops_inside.all(), f"tick {tick}: the stop from {sample} leaves the limits"
            previous = sample


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.data())
def test_arm_reference_keeps_the_invariant_under_any_commands(data):
    limits = JointLimits.for_joints(ARMS)
    check_invariant(ARMS, data.draw(st.lists(commands(len(ARMS), limits), min_size=1, max_size=12)))


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.data())
def test_head_reference_keeps_the_invariant_under_any_commands(data):
    limits = JointLimits.for_joints(ari_v1.HEAD_JOINTS)
    check_invariant(ari_v1.HEAD_JOINTS, data.draw(st.lists(commands(2, limits), min_size=1, max_size=12)))


def test_alternating_extremes_every_period_are_clamped_and_counted():
    limits = JointLimits.for_joints(ARMS)
    controller = JointTrajectoryController(limits, DT)
    soft_lower, soft_upper = limits.soft_bounds()
    for k in range(100):
        controller.set_position_target(soft_upper if k % 2 else soft_lower)
        controller.update()
    assert controller.clamped_targets > 0 and controller.planning_failures == 0


def test_non_finite_entries_keep_the_last_target_and_are_counted():
    controller = JointTrajectoryController(JointLimits.for_joints(ari_v1.HEAD_JOINTS), DT)
    controller.set_position_target(np.array([0.3, 0.1]))
    kept = controller.set_position_target(np.array([np.nan, 0.2]))
    np.testing.assert_allclose(kept, [0.3, 0.2])
    assert controller.ignored_values == 1
    for _ in range(300):
        sample = controller.update()
    np.testing.assert_allclose(sample.position, [0.3, 0.2], atol=1e-9)


def test_self_collision_pairs_leave_out_excluded_and_adjacent_bodies(sim):
    from ari_twin.controllers.ari import ARM_GROUP
    from ari_twin.controllers.self_collision import SelfCollision

    check = SelfCollision(sim.model, sim.data, sim.index, ARM_GROUP)
    pairs = {tuple(sorted(sim.model.body(sim.model.geom_bodyid[g]).name for g in pair)) for pair in check._pairs}
    assert ("arm_left_4_link", "hand_left_2_link") not in pairs  # ari.xml <exclude>
    assert ("arm_left_4_link", "hand_left_1_link") not in pairs  # parent and child
    assert ("arm_left_4_link", "base_link") in pairs and ("hand_left_1_link", "hand_right_1_link") in pairs
