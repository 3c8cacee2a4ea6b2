"""Fixtures for retargeting: one IK solver (building it compiles Pinocchio's model once), ARI's own poses."""

from __future__ import annotations

import numpy as np
import pytest

from ari_twin.gesture_retarget.ari_skeleton import RETARGET_JOINTS
from ari_twin.gesture_retarget.ik import RetargetIK
from ari_twin.models.ari_v1 import HOME_POSITIONS_RAD
from ari_twin.sim.robot import load_model


@pytest.fixture(scope="session")
def ik() -> RetargetIK:
    """A retargeting IK on scene.xml."""
    return RetargetIK(load_model())


def smooth_random_joint_frames(ik: RetargetIK, rng: np.random.Generator, frames: int = 90) -> np.ndarray:
    """A smooth random joint trajectory (T, 10) at 15 fps inside the soft limits, starting at home; over the
    default 6 s it stays within ARI's planned velocities and accelerations (under 1 rad/s)."""
    home = np.array([HOME_POSITIONS_RAD[n] for n in RETARGET_JOINTS])
    span = ik.upper - ik.lower
    knots = rng.uniform(ik.lower + 0.15 * span, ik.upper - 0.15 * span, size=(4, len(home)))
    knots[0] = home
    t = np.linspace(0, 1, frames)
    knot_t = np.linspace(0, 1, len(knots))
    q = np.column_stack([np.interp(t, knot_t, knots[:, j]) for j in range(len(home))])
    kernel = np.hanning(9) / np.hanning(9).sum()
    padded = np.pad(q, ((4, 4), (0, 0)), mode="edge")
    smooth = np.column_stack([np.convolve(padded[:, j], kernel, mode="valid") for j in range(len(home))])
    return np.clip(smooth, ik.lower, ik.upper)
