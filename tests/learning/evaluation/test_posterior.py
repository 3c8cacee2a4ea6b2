"""The posterior diagnostic: effective rank and task prediction on constructed posterior means."""

from __future__ import annotations

import ari_twin  # noqa: F401

# isort: split

import numpy as np
import pytest

from ari_twin.learning.envs.reward_families import ConvexTask, MLPTask
from ari_twin.learning.evaluation.posterior import (
    effective_rank,
    first_axis_share,
    posterior_diagnostic,
    task_descriptor,
    task_prediction_r2,
)


def test_effective_rank_is_1_on_a_line_and_d_when_isotropic():
    rng = np.random.default_rng(0)
    line = np.outer(rng.normal(size=200), [1.0, 2.0, -1.0])
    assert effective_rank(line) == pytest.approx(1.0, abs=1e-6)
    assert first_axis_share(line) == pytest.approx(1.0)
    assert effective_rank(rng.normal(size=(20_000, 3))) == pytest.approx(3.0, abs=0.01)
    assert effective_rank(np.ones((5, 3))) == 0.0


def test_task_prediction_sees_a_linear_code_and_not_noise():
    rng = np.random.default_rng(1)
    weights = rng.dirichlet(np.ones(3), 30)
    means = weights @ rng.normal(size=(3, 5)) + 0.01 * rng.normal(size=(30, 5))
    assert task_prediction_r2(means, weights) > 0.95
    assert task_prediction_r2(rng.normal(size=(30, 5)), weights) < 0.1
    collapsed = np.outer(weights[:, 0], np.ones(5))  # one axis: only the first weight is coded
    result = posterior_diagnostic(collapsed + 1e-6 * rng.normal(size=(30, 5)), weights)
    assert result["effective_rank"] < 1.01 and 0.2 < result["task_r2"] < 0.9
    with pytest.raises(ValueError, match=">= 3 tasks"):
        task_prediction_r2(means[:2], weights[:2])


def test_task_descriptors_are_convex_weights_and_mlp_rewards_on_the_probe_grid():
    ranges = np.array([[0.0, 10.0], [-0.5, 10.0], [-22.6, 0.0]])
    assert task_descriptor(ConvexTask((0.2, 0.3, 0.5)), ranges).tolist() == [0.2, 0.3, 0.5]
    linear = MLPTask((((1.0, -2.0, 0.5),),), ((3.0,),), ())  # one linear output layer: 3 + w . x
    raw = task_descriptor(linear, ranges)
    assert raw.shape == (27,)
    assert raw[0] == pytest.approx(3 + 0.0 + 1.0 - 11.3)  # all components at their lows
    assert raw[-1] == pytest.approx(3 + 10.0 - 20.0 + 0.0)  # all at their highs
    scaled = task_descriptor(linear, ranges, normalised=True)
    assert scaled[0] == pytest.approx(3.0) and scaled[-1] == pytest.approx(3 + 1 - 2 + 0.5)
    other = MLPTask((((1.0, -2.0, 0.6),),), ((3.0,),), ())
    assert not np.allclose(task_descriptor(other, ranges), raw)
