"""The single-task specialist: its references are run-policy's, its training and summary, its config errors."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from ari_twin.cli.policy_runs import PolicyRun, score
from ari_twin.learning.experiments.task_specialist import (
    SpecialistConfig,
    reference_returns,
    summarise,
    train_specialist,
)

SHORT = SpecialistConfig(episodes=2, episode_steps=8, seed=5)


def test_the_references_are_scored_as_run_policy_scores_them():
    references = reference_returns(SHORT)
    for name in ("still", "best-fixed"):
        run = PolicyRun(env="social-nav", scripted=name, family=SHORT.family, seed=5, episode_steps=8)
        expected = [episode["return"] for episode in score(run, 2)["episodes"]]
        np.testing.assert_allclose(references[name], expected)


def test_a_specialist_trains_on_its_task_and_is_scored_on_the_worlds_of_its_seed():
    meta = dataclasses.replace(SHORT.meta, iterations=2, gradient_steps=2, eval_every=1, batch_size=4, meta_batch=2)
    config = dataclasses.replace(SHORT, meta=meta)
    config.validate()
    run = train_specialist(config, seed=0)
    assert len(run["returns"]) == 2 and np.isfinite(run["returns"]).all()
    assert [point[0] for point in run["curve"]] == [1, 2] and run["curve"][-1][1] == 2 * 3 * 2 * 8  # steps
    assert run["curve"][-1][2]["updates"] == 4
    assert train_specialist(config, seed=0)["returns"] == run["returns"]  # same seed, same result


def test_the_summary_pairs_the_specialist_with_each_reference_world_by_world():
    runs = {0: {"returns": [1.0, 3.0, 5.0]}, 1: {"returns": [3.0, 5.0, 7.0]}}  # per world: 2, 4, 6
    summary = summarise(runs, {"still": [0.0, 1.0, 2.0], "best-fixed": [2.0, 4.0, 6.0]})
    assert summary["specialist_return"] == 4.0 and summary["specialist_by_seed"] == {"0": 3.0, "1": 5.0}
    assert summary["comparisons"]["specialist > still"]["mean_difference"] == pytest.approx(3.0)
    assert summary["comparisons"]["specialist > best-fixed"]["mean_difference"] == 0.0


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"family": "nav-round"}, "unknown family 'nav-round'"),
        ({"episodes": 1}, "episodes must be >= 2"),
        ({"task": "convex:0.5"}, "convex"),
    ],
)
def test_bad_configs_are_refused_before_training(change, message):
    with pytest.raises(ValueError, match=message):
        dataclasses.replace(SHORT, **change).validate()
