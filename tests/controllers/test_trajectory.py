"""ruckig trajectories: reach the target, synchronised, within every limit, inside the soft bounds."""

from __future__ import annotations

import numpy as np
import pytest

from ari_twin.controllers.head import HeadController
from ari_twin.controllers.limits import JointLimits
from ari_twin.controllers.trajectory import JointTrajectoryController
from ari_twin.models import ari_v1

DT = 0.002
ARM = ari_v1.ARM_LEFT_JOINTS + ari_v1.ARM_RIGHT_JOINTS + ari_v1.HEAD_JOINTS


def _run(controller, seconds):
    samples = []
    for _ in range(round(seconds / DT)):
        samples.append(controller.update())
    q = np.array([s.position for s in samples])
    return samples, q


def test_reaches_target_synchronised_within_limits():
    limits = JointLimits.for_joints(ARM)
    controller = JointTrajectoryController(limits, DT)
    start = np.array([ari_v1.HOME_POSITIONS_RAD[n] for n in ARM])
    controller.reset(start)
    target = start + np.linspace(-0.5, 0.8, len(ARM))
    target = controller.set_position_target(target)
    samples, q = _run(controller, 4.0)
    np.testing.assert_allclose(q[-1], target, atol=1e-9)
    finished = next(i for i, s in enumerate(samples) if s.finished)
    moved = np.abs(q - target) > 1e-6
    last_motion = [np.flatnonzero(moved[:, j]).max() for j in range(len(ARM)) if moved[:, j].any()]
    assert max(last_motion) - min(last_motion) <= 1  # every joint arrives in the same tick
    assert finished >= max(last_motion)
    velocity = np.diff(q, axis=0) / DT
    acceleration = np.diff(velocity, axis=0) / DT
    jerk = np.diff(acceleration, axis=0) / DT
    assert np.all(np.abs(velocity) <= limits.velocity * ari_v1.TRAJECTORY_VELOCITY_FRACTION + 1e-6)
    assert np.all(np.abs(acceleration) <= limits.acceleration * 1.01)
    assert np.all(np.abs(jerk) <= limits.jerk * 1.01)


def test_targets_are_clamped_into_the_soft_limits():
    limits = JointLimits.for_joints(ari_v1.HEAD_JOINTS)
    controller = JointTrajectoryController(limits, DT)
    controller.reset(np.zeros(2))
    target = controller.set_position_target(np.array([5.0, -5.0]))
    np.testing.assert_allclose(target, [limits.upper[0] - 0.07, limits.lower[1] + 0.07])
    _, q = _run(controller, 3.0)
    assert np.all(q >= limits.lower) and np.all(q <= limits.upper)


def test_target_velocity_that_would_overshoot_a_limit_is_dropped():
    limits = JointLimits.for_joints(ari_v1.HEAD_JOINTS)
    controller = JointTrajectoryController(limits, DT)
    controller.reset(np.zeros(2))
    soft_upper = controller.soft_upper[0]
    controller.set_position_target(np.array([soft_upper, 0.0]), np.array([2.5, 0.0]))
    _, q = _run(controller, 2.0)
    assert q[:, 0].max() <= limits.upper[0]


def test_minimum_duration_stretches_the_motion():
    controller = JointTrajectoryController(JointLimits.for_joints(ari_v1.HEAD_JOINTS), DT)
    controller.reset(np.zeros(2))
    controller.set_position_target(np.array([0.1, 0.0]), min_duration_s=1.5)
    samples, _ = _run(controller, 2.0)
    finished = next(i for i, s in enumerate(samples) if s.finished)
    assert abs((finished + 1) * DT - 1.5) <= DT


def test_head_velocity_commands_stop_inside_the_limits():
    limits = JointLimits.for_joints(ari_v1.HEAD_JOINTS)
    head = HeadController(JointTrajectoryController(limits, DT))
    head.trajectory.reset(np.zeros(2))
    head.move(10.0, -10.0)  # clamped to the velocity limits
    _, q = _run(head.trajectory, 3.0)
    assert np.all(q >= limits.lower) and np.all(q <= limits.upper)
    assert q[-1, 0] > limits.upper[0] - 0.1 and q[-1, 1] < limits.lower[1] + 0.1  # got there
    speed = np.abs(np.diff(q, axis=0) / DT)
    assert np.all(speed <= limits.velocity + 1e-6)
    head.look(0.0, 0.0)
    _, q = _run(head.trajectory, 3.0)
    np.testing.assert_allclose(q[-1], [0.0, 0.0], atol=1e-9)


def test_head_look_moves_the_simulated_head(sim):
    from ari_twin.controllers.ari import AriController

    ari = AriController(sim)
    target = ari.head.look(0.5, 0.2)
    for _ in range(200):
        ari.step()
    head = [sim.index.arm_head.names.index(n) for n in ari_v1.HEAD_JOINTS]
    np.testing.assert_allclose(sim.index.arm_head.positions(sim.data)[head], target, atol=0.005)


def test_stops_are_held_to_the_configuration_check_unless_told_not_to():
    limits = JointLimits.for_joints(ari_v1.HEAD_JOINTS[:1])
    below_half = lambda q: bool(np.all(np.atleast_2d(q)[:, 0] < 0.5))  # noqa: E731  (a wall at 0.5 rad)
    arrival = {}
    for check_stops in (True, False):
        controller = JointTrajectoryController(limits, DT, below_half, check_stops=check_stops)
        controller.reset(np.zeros(1))
        controller.set_position_target(np.array([0.45]), np.array([1.0]), min_duration_s=0.5)
        samples, q = _run(controller, 1.0)
        arrived = next(k for k, s in enumerate(samples) if s.position[0] >= 0.45 - 1e-9)
        assert np.all(q[: arrived + 1, 0] < 0.5)  # the plan's own path is clear either way
        arrival[check_stops] = samples[arrived]
        if check_stops:
            assert np.all(q[:, 0] < 0.5)  # and so is all that follows
    # at 0.45 rad and 1 rad/s a stop would cross the wall: with stops checked it arrives at rest instead;
    # without (offline use, where the next target always comes), as asked
    assert arrival[True].velocity[0] == pytest.approx(0.0, abs=1e-6)
    assert arrival[False].velocity[0] == pytest.approx(1.0, abs=0.01)
