"""play_motion files: parsing, every documented error, and playback on the twin."""

from __future__ import annotations

import numpy as np
import pytest

from ari_twin.base.errors import MotionFileError
from ari_twin.controllers.ari import AriController
from ari_twin.controllers.play_motion import load_motions, parse_motions, waypoint_velocities
from ari_twin.sim.motion_library import TWIN_MOTIONS
from tests.conftest import FIXTURES

RMS_LIMIT_RAD = 0.03
MEASURED_TOLERANCE_RAD = 1e-3  # MuJoCo's joint limits are soft: a joint resting on one sits ~0.1 mrad past it


def _motion_yaml(joints: str, points: str) -> str:
    return f"play_motion:\n  motions:\n    broken:\n      joints: {joints}\n      points:\n{points}"


def _point(t, positions) -> str:
    return f"        - time_from_start: {t}\n          positions: {positions}\n"


def test_fixture_file_parses():
    motions = load_motions(FIXTURES / "motions.yaml")
    assert set(motions) == {"tilt_and_reach", "close_hands"}
    reach = motions["tilt_and_reach"]
    assert reach.positions_rad.shape == (4, 4)
    assert reach.duration_s == 4.0
    assert reach.meta["usage"] == "Test"


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (_motion_yaml("[arm_left_5_joint]", _point(1, [0.0])), r"'broken'.*unknown joint 'arm_left_5_joint'"),
        (_motion_yaml("[head_1_joint]", _point(1, [0.0]) + _point(1, [0.1])), r"'broken'.*point 1.*not increasing"),
        (_motion_yaml("[head_1_joint, head_2_joint]", _point(1, [0.0])), r"'broken'.*point 0 has 1 positions for 2"),
        (
            _motion_yaml("[head_1_joint, head_2_joint]", _point(1, [0.0, 0.0]) + _point(2, [0.0, 0.9])),
            r"'broken'.*point 1, joint 'head_2_joint': position 0.9 outside",
        ),
        (_motion_yaml("[head_1_joint]", _point(1, "[.nan]")), r"point 0, joint 'head_1_joint'"),
        ("play_motion: [unclosed", "not valid YAML"),
        ("just: text", "expected a mapping 'play_motion: motions"),
        (_motion_yaml("[head_1_joint]", "        - positions: [0.0]\n"), "point 0 needs 'time_from_start'"),
    ],
)
def test_malformed_files_name_the_motion_point_and_joint(text, message):
    with pytest.raises(MotionFileError, match=message):
        parse_motions(text, "test.yaml")


def test_unreadable_file_is_reported(tmp_path):
    with pytest.raises(MotionFileError, match="cannot read"):
        load_motions(tmp_path / "missing.yaml")


def test_waypoint_velocities_are_mean_slopes_and_zero_at_reversals():
    times = np.array([0.0, 1.0, 2.0, 3.0])
    positions = np.array([[0.0], [1.0], [3.0], [2.0]])
    np.testing.assert_allclose(waypoint_velocities(times, positions)[:, 0], [0.0, 1.5, 0.0, 0.0])


def _play(sim, motion):
    controller = AriController(sim)
    player = controller.play(motion)
    errors, positions, velocities, reached = [], [], [], []
    limit_s = motion.duration_s + 5.0
    while not player.done:
        controller.step()
        assert sim.time_s < limit_s, f"motion '{motion.name}' did not finish"
        q = sim.index.arm_head.positions(sim.data)
        errors.append(q - controller.reference)
        positions.append(q)
        velocities.append(sim.index.arm_head.velocities(sim.data))
    names = sim.index.arm_head.names
    final = sim.index.arm_head.positions(sim.data)
    reached = [final[names.index(j)] - motion.positions_rad[-1, k] for k, j in enumerate(motion.joints)]
    return controller, np.array(errors), np.array(positions), np.array(velocities), np.array(reached)


def _check_playback(sim, motion):
    controller, errors, positions, velocities, reached = _play(sim, motion)
    rms = np.sqrt(np.mean(errors**2))
    assert rms < RMS_LIMIT_RAD, f"{motion.name}: tracking RMS {rms:.4f} rad"
    assert controller.actuators.limits.violations(positions, velocities, tol=MEASURED_TOLERANCE_RAD) == []
    assert np.abs(reached).max() < 0.01, f"{motion.name}: final pose off by {np.abs(reached).max():.4f} rad"


@pytest.mark.parametrize("name", ["tilt_and_reach", "close_hands"])
def test_fixture_motions_play_within_limits(sim, name):
    _check_playback(sim, load_motions(FIXTURES / "motions.yaml")[name])


def test_twin_motions_play_within_limits(sim):
    for motion in load_motions(TWIN_MOTIONS).values():
        sim.reset()
        _check_playback(sim, motion)


def test_every_pal_motion_plays_with_small_tracking_error(sim, pal_motions_file):
    motions = load_motions(pal_motions_file)
    assert len(motions) >= 10
    for motion in motions.values():
        sim.reset()
        _check_playback(sim, motion)
