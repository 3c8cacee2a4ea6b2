"""Does the task encoder tell tasks apart? Effective rank of the posterior means across tasks, and how
well they predict the tasks (cross-validated).

D6.5's posterior collapse shows as posterior means that vary along one axis only, whatever d is: the
per-dimension KL to the prior cannot see it (every dimension may carry KL while all move together).
- effective rank (Roy and Vetterli 2007): exp of the entropy of the normalised eigenvalues of the means'
  covariance; 1 when all variance lies on one axis, d when it is spread evenly over d axes.
- task prediction: leave-one-out ridge regression from the posterior means (T, d) to task descriptors
  (T, k); R^2 = 1 - residual / total sum of squares over all k outputs (0: no better than the mean task).
Task descriptors (`task_descriptor`, also the oracle's task input): convex tasks their weights; MLP tasks
their rewards on a 3^C grid over the component ranges, a fingerprint of the whole function.
"""

from __future__ import annotations

import numpy as np

from ari_twin.learning.envs.reward_families import ConvexTask, Task, scale_components

RIDGE = 1e-3  # ridge penalty relative to the means' variance


def principal_variances(means: np.ndarray) -> np.ndarray:
    """The variances (d,) of posterior means (T, d) along their principal axes."""
    covariance = np.atleast_2d(np.cov(np.asarray(means, float), rowvar=False))
    return np.clip(np.linalg.eigvalsh(covariance), 0.0, None)


def effective_rank(means: np.ndarray) -> float:
    """exp(entropy of the normalised eigenvalues of the covariance of `means` (T, d)); 0 if they do not vary."""
    eigenvalues = principal_variances(means)
    if eigenvalues.sum() <= 0:
        return 0.0
    p = eigenvalues / eigenvalues.sum()
    p = p[p > 0]
    return float(np.exp(-(p * np.log(p)).sum()))


def first_axis_share(means: np.ndarray) -> float:
    """The fraction of the means' variance (T, d) that lies on their first principal axis."""
    eigenvalues = principal_variances(means)
    return float(eigenvalues.max() / eigenvalues.sum()) if eigenvalues.sum() > 0 else 1.0


def task_prediction_r2(means: np.ndarray, descriptors: np.ndarray) -> float:
    """Leave-one-out R^2 of a ridge regression from posterior means (T, d) to task descriptors (T, k)."""
    x, y = np.asarray(means, float), np.asarray(descriptors, float)
    if len(x) < 3:
        raise ValueError(f"task prediction needs >= 3 tasks, got {len(x)}")
    predictions = np.empty_like(y)
    for held_out in range(len(x)):
        keep = np.arange(len(x)) != held_out
        mean_x, mean_y = x[keep].mean(axis=0), y[keep].mean(axis=0)
        xc = x[keep] - mean_x
        penalty = RIDGE * max(float(np.trace(xc.T @ xc)) / x.shape[1], 1e-12)
        coefficients = np.linalg.solve(xc.T @ xc + penalty * np.eye(x.shape[1]), xc.T @ (y[keep] - mean_y))
        predictions[held_out] = (x[held_out] - mean_x) @ coefficients + mean_y
    total = float(((y - y.mean(axis=0)) ** 2).sum())
    return 1.0 - float(((y - predictions) ** 2).sum()) / total if total > 0 else 0.0


PROBE_LEVELS = 3  # an MLP task is described by its rewards on a grid of 3 values per component


def task_descriptor(task: Task, ranges: np.ndarray, normalised: bool = False) -> np.ndarray:
    """A vector that identifies a task: a convex task's weights (C,); an MLP task's rewards (3^C,) on the
    grid of the low, middle and high value of every component (ranges (C, 2)), given to it scaled to
    [0, 1] if `normalised` (as the env does with normalised_components)."""
    if isinstance(task, ConvexTask):
        return np.asarray(task.weights, float)
    ranges = np.asarray(ranges, float)
    levels = [np.linspace(low, high, PROBE_LEVELS) for low, high in ranges]
    grid = np.stack(np.meshgrid(*levels, indexing="ij"), axis=-1).reshape(-1, len(ranges))
    return task.rewards(scale_components(grid, ranges if normalised else None))


def posterior_diagnostic(means: np.ndarray, descriptors: np.ndarray) -> dict[str, float]:
    """Effective rank, first-axis share of variance and leave-one-out task R^2 of posterior means (T, d)."""
    return {
        "effective_rank": effective_rank(means),
        "first_axis_share": first_axis_share(means),
        "task_r2": task_prediction_r2(means, descriptors),
        "latent": int(np.shape(means)[1]),
        "tasks": int(np.shape(means)[0]),
    }
