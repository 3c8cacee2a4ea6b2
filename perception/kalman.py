"""A constant-velocity Kalman filter on image boxes (SORT / DeepSORT / JDE's formulation).

State (8,): box centre x, y [px], aspect ratio a = w / h, height h [px], and their velocities per
frame. Measurement (4,): x, y, a, h. Noise scales with the box height (DeepSORT's weights 1/20 for
position and 1/160 for velocity), so a near person may move more pixels than a far one.
"""

from __future__ import annotations

import numpy as np

CHI2_95_4DOF = 9.4877  # 95 % quantile of chi-square with 4 degrees of freedom: the Mahalanobis gate
POSITION_WEIGHT = 1.0 / 20
VELOCITY_WEIGHT = 1.0 / 160
_MOTION = np.eye(8)
_MOTION[:4, 4:] = np.eye(4)  # x += vx per frame
_OBSERVE = np.eye(4, 8)


def box_to_measurement(box: np.ndarray) -> np.ndarray:
    """(x0, y0, x1, y1) -> (cx, cy, w / h, h)."""
    w, h = box[2] - box[0], box[3] - box[1]
    return np.array([(box[0] + box[2]) / 2, (box[1] + box[3]) / 2, w / max(h, 1e-6), h])


def measurement_to_box(state: np.ndarray) -> np.ndarray:
    """(cx, cy, a, h, ...) -> (x0, y0, x1, y1)."""
    cx, cy, a, h = state[:4]
    w = a * h
    return np.array([cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2])


def _noise(h: float, position: float, velocity: float) -> np.ndarray:
    std = [position * h, position * h, 1e-2, position * h, velocity * h, velocity * h, 1e-5, velocity * h]
    return np.diag(np.square(std))


def initiate(measurement: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Mean (8,) and covariance (8, 8) of a new track from its first measurement (velocities zero)."""
    mean = np.concatenate([measurement, np.zeros(4)])
    h = measurement[3]
    std = [2 * POSITION_WEIGHT * h, 2 * POSITION_WEIGHT * h, 1e-2, 2 * POSITION_WEIGHT * h]
    std += [10 * VELOCITY_WEIGHT * h, 10 * VELOCITY_WEIGHT * h, 1e-5, 10 * VELOCITY_WEIGHT * h]
    return mean, np.diag(np.square(std))


def predict(mean: np.ndarray, covariance: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """One frame ahead."""
    mean = _MOTION @ mean
    covariance = _MOTION @ covariance @ _MOTION.T + _noise(mean[3], POSITION_WEIGHT, VELOCITY_WEIGHT)
    return mean, covariance


def project(mean: np.ndarray, covariance: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The state's distribution in measurement space: mean (4,), covariance (4, 4)."""
    h = mean[3]
    noise = np.diag(np.square([POSITION_WEIGHT * h, POSITION_WEIGHT * h, 1e-1, POSITION_WEIGHT * h]))
    return _OBSERVE @ mean, _OBSERVE @ covariance @ _OBSERVE.T + noise


def update(mean: np.ndarray, covariance: np.ndarray, measurement: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The state corrected by a measurement (4,)."""
    projected, projected_cov = project(mean, covariance)
    gain = np.linalg.solve(projected_cov, (covariance @ _OBSERVE.T).T).T  # (8, 4)
    mean = mean + gain @ (measurement - projected)
    covariance = covariance - gain @ projected_cov @ gain.T
    return mean, covariance


def gating_distance(mean: np.ndarray, covariance: np.ndarray, measurements: np.ndarray) -> np.ndarray:
    """Squared Mahalanobis distances (M,) of measurements (M, 4) from the state's projection."""
    projected, projected_cov = project(mean, covariance)
    d = measurements - projected
    cholesky = np.linalg.cholesky(projected_cov)
    z = np.linalg.solve(cholesky, d.T)
    return np.sum(z * z, axis=0)
