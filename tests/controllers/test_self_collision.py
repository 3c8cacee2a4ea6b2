"""ARI's self-collision distances: their gradients, their sign, and agreement with the clear/not-clear check."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from ari_twin.controllers.self_collision import CLEARANCE_M, SelfCollision
from ari_twin.gesture_retarget.ari_skeleton import RETARGET_JOINTS
from ari_twin.models.ari_v1 import HAND_JOINTS, HOME_POSITIONS_RAD
from ari_twin.sim.robot import AriIndex, load_model, reset_to_home

JOINTS = RETARGET_JOINTS + HAND_JOINTS
ARM_COLUMNS = len(RETARGET_JOINTS)  # gradients are exact for these; the hands' fingers are held
HOME = np.array([HOME_POSITIONS_RAD[n] for n in JOINTS])


@pytest.fixture(scope="module")
def collision() -> SelfCollision:
    model = load_model()
    index = AriIndex.build(model)
    data = mujoco.MjData(model)
    reset_to_home(model, data, index)
    return SelfCollision(model, data, index, JOINTS)


def _closest(collision: SelfCollision, q: np.ndarray) -> float:
    distances, _ = collision.clearances(q, 0.3)
    return float(distances.min())


def test_home_pose_keeps_its_forearms_4_to_5_cm_clear(collision):
    assert 0.04 < _closest(collision, HOME) < 0.05
    assert collision.clear(HOME)


def test_gradients_match_finite_differences(collision):
    rng = np.random.default_rng(0)
    checked = 0
    while checked < 6:
        q = HOME + np.r_[rng.normal(0.0, 0.2, ARM_COLUMNS), 0.0, 0.0]
        distances, gradients = collision.clearances(q, 0.06)
        if len(distances) == 0:
            continue
        nearest = np.argmin(distances)
        numeric = []
        for j in range(ARM_COLUMNS):
            step = np.zeros(len(q))
            step[j] = 1e-6
            numeric.append((_closest(collision, q + step) - _closest(collision, q - step)) / 2e-6)
        np.testing.assert_allclose(gradients[nearest, :ARM_COLUMNS], numeric, atol=2e-3)
        checked += 1


def test_penetration_is_negative_and_its_gradient_points_out(collision):
    q = HOME.copy()
    q[RETARGET_JOINTS.index("arm_right_2_joint")] = -0.3  # into the torso
    distances, gradients = collision.clearances(q, CLEARANCE_M)
    nearest = np.argmin(distances)
    assert distances[nearest] < 0
    assert not collision.clear(q)
    out = q + 0.01 * gradients[nearest] / np.linalg.norm(gradients[nearest])
    assert _closest(collision, out) > distances[nearest]


def test_clearances_agree_with_the_check(collision):
    rng = np.random.default_rng(1)
    for _ in range(30):
        q = HOME + np.r_[rng.normal(0.0, 0.3, ARM_COLUMNS), rng.uniform(0.0, 1.3, 2)]
        distances, _ = collision.clearances(q, CLEARANCE_M)
        assert collision.clear(q) == (len(distances) == 0)
