"""Differential drive: kinematics, limits, and runs on the simulated robot."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ari_twin.controllers.ari import AriController
from ari_twin.controllers.diff_drive import DiffDriveController, Twist, WheelOdometry, twist_to_wheels, wheels_to_twist
from ari_twin.models import ari_v1


def test_twist_wheel_round_trip():
    for twist in [Twist(0.3, 0.0), Twist(0.0, 1.0), Twist(-0.1, -0.5), Twist(0.4, 0.7)]:
        back = wheels_to_twist(twist_to_wheels(twist))
        assert back.linear_m_s == pytest.approx(twist.linear_m_s)
        assert back.angular_rad_s == pytest.approx(twist.angular_rad_s)


def test_known_wheel_speeds():
    np.testing.assert_allclose(twist_to_wheels(Twist(0.5, 0.0)), [4.0, 4.0])  # 0.5 m/s / 0.125 m
    np.testing.assert_allclose(twist_to_wheels(Twist(0.0, 1.0)), [-1.76, 1.76])  # 0.22 m / 0.125 m


def test_saturating_wheel_keeps_the_curvature():
    wheels = twist_to_wheels(Twist(1.0, 2.0))
    assert np.abs(wheels).max() == pytest.approx(ari_v1.WHEEL_VELOCITY_MAX_RAD_S)
    twist = wheels_to_twist(wheels)
    assert twist.angular_rad_s / twist.linear_m_s == pytest.approx(2.0)


def test_commands_are_clamped_and_acceleration_limited():
    dt = 0.01
    drive = DiffDriveController(dt)
    drive.command(5.0, np.nan)
    drive.update()
    assert drive.current.linear_m_s == pytest.approx(ari_v1.BASE_LINEAR_ACCELERATION_MAX_M_S2 * dt)
    assert drive.current.angular_rad_s == 0.0
    for _ in range(120):  # 120 deg/s at 120 deg/s^2 takes 1 s
        drive.command(5.0, -10.0)
        drive.update()
    assert drive.current.angular_rad_s == pytest.approx(-ari_v1.BASE_ANGULAR_VELOCITY_MAX_RAD_S)
    for _ in range(200):
        drive.command(5.0, 0.0)
        drive.update()
    assert drive.current.linear_m_s == pytest.approx(ari_v1.BASE_LINEAR_VELOCITY_MAX_M_S)
    drive.reset()
    for _ in range(100):
        drive.command(-5.0, 0.0)
        drive.update()
    assert drive.current.linear_m_s == pytest.approx(ari_v1.BASE_LINEAR_VELOCITY_MIN_M_S)


def test_stale_command_times_out_to_a_stop():
    drive = DiffDriveController(0.01)
    drive.command(0.5, 0.0)
    for _ in range(200):
        drive.update()
    assert drive.current.linear_m_s == 0.0


def test_odometry_integrates_a_known_arc():
    odometry = WheelOdometry()
    odometry.reset(np.zeros(2))
    wheels = np.zeros(2)
    steps = 2000
    step = twist_to_wheels(Twist(0.5, 0.5)) * (np.pi / 0.5) / steps  # half a circle of radius 1 m
    for _ in range(steps):
        wheels += step
        odometry.update(wheels)
    np.testing.assert_allclose(odometry.pose, [0.0, 2.0, np.pi], atol=1e-5)


def _drive(sim, controller, v, w, seconds):
    for _ in range(round(seconds / sim.control_dt_s)):
        controller.base.command(v, w)
        controller.step()


def test_4_s_at_half_a_metre_per_second_ends_at_2_m(sim):
    controller = AriController(sim)
    _drive(sim, controller, 0.5, 0.0, 4.0)
    _drive(sim, controller, 0.0, 0.0, 2.0)
    x, y, _ = sim.index.base_pose(sim.data)
    assert abs(x - 2.0) < 0.03 and abs(y) < 0.03
    assert np.hypot(*(controller.odometry.pose[:2] - [x, y])) < 0.02


def test_a_commanded_90_degree_turn_ends_within_2_degrees(sim):
    controller = AriController(sim)
    _drive(sim, controller, 0.0, np.radians(45.0), 2.0)
    _drive(sim, controller, 0.0, 0.0, 2.0)
    x, y, yaw = sim.index.base_pose(sim.data)
    assert abs(np.degrees(yaw) - 90.0) < 2.0
    assert np.hypot(*(controller.odometry.pose[:2] - [x, y])) < 0.02
    assert abs(np.degrees(controller.odometry.pose[2] - yaw)) < 2.0


@settings(max_examples=60, deadline=None)
@given(
    st.lists(
        st.tuples(
            st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.sampled_from([1e9, -1e9])),
            st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.sampled_from([1e9, -1e9])),
            st.integers(1, 40),
        ),
        min_size=1,
        max_size=8,
    )
)
def test_any_twist_sequence_stays_within_the_base_limits(commands):
    dt = 0.01
    base = DiffDriveController(dt)
    previous = Twist(0.0, 0.0)
    for v, w, periods in commands:
        for _ in range(periods):
            base.command(v, w)
            wheels = base.update()
            now = base.current
            assert np.all(np.isfinite(wheels)) and np.all(np.abs(wheels) <= ari_v1.WHEEL_VELOCITY_MAX_RAD_S + 1e-9)
            assert ari_v1.BASE_LINEAR_VELOCITY_MIN_M_S - 1e-12 <= now.linear_m_s <= ari_v1.BASE_LINEAR_VELOCITY_MAX_M_S
            assert abs(now.angular_rad_s) <= ari_v1.BASE_ANGULAR_VELOCITY_MAX_RAD_S + 1e-12
            assert abs(now.linear_m_s - previous.linear_m_s) <= ari_v1.BASE_LINEAR_ACCELERATION_MAX_M_S2 * dt + 1e-12
            assert (
                abs(now.angular_rad_s - previous.angular_rad_s)
                <= ari_v1.BASE_ANGULAR_ACCELERATION_MAX_RAD_S2 * dt + 1e-12
            )
            previous = now
