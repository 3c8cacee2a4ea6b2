"""The headroom check: choice on selection worlds, scoring on evaluation worlds, and offline task scoring."""

from __future__ import annotations

import ari_twin  # noqa: F401

# isort: split

import numpy as np
import pytest

from ari_twin.learning.evaluation.episodes import run_episode
from ari_twin.learning.evaluation.scripted import scripted_policy
from ari_twin.learning.experiments.families import FAMILIES, reference_family
from ari_twin.learning.experiments.headroom import _episodes_job, headroom, score, trajectory_key


def test_best_fixed_and_per_task_are_chosen_on_selection_and_scored_on_evaluation():
    # tasks 0, 1; policy a is good on task 0, b on task 1, c a compromise that is best on average
    selection = {
        "a": np.array([[10.0, 10.0], [0.0, 0.0]]),
        "b": np.array([[0.0, 0.0], [10.0, 10.0]]),
        "c": np.array([[6.0, 6.0], [6.0, 6.0]]),
        "random": np.zeros((2, 2)),
        "still": np.zeros((2, 2)),
    }
    evaluation = {k: v + 1.0 for k, v in selection.items()}  # other worlds: one point more everywhere
    evaluation["a"][0] = [100.0, 100.0]  # evaluation luck must not change the choice
    result = headroom(selection, evaluation, ["a", "b", "c"])
    assert result["best_fixed"] == "c" and result["best_per_task"] == ["a", "b"]
    assert result["returns"]["best_fixed"] == 7.0
    assert result["returns"]["best_per_task"] == pytest.approx((100 + 11) / 2)
    assert result["headroom"]["mean_difference"] == pytest.approx((100 - 7 + 11 - 7) / 2)
    assert result["world_noise_per_episode"] == 0.0


def test_offline_scores_equal_the_returns_the_env_gives_and_scoring_options_share_trajectories():
    family = FAMILIES["gaze-mlp-normalised"]
    assert trajectory_key(family) == trajectory_key(FAMILIES["gaze-mlp"])
    assert trajectory_key(family) != trajectory_key(FAMILIES["gaze-convex-d6.5"])
    tasks = family.tasks(2, "test")
    _, _, components = _episodes_job((trajectory_key(family), "sweep:1", [11, 12]))
    env = family.make_env(episode_steps=40)
    offline = score(components[:, :40], tasks, env.task_input_ranges())  # the first 40 steps
    for k, task in enumerate(tasks):
        for w, seed in enumerate((11, 12)):
            assert offline[k, w] == pytest.approx(run_episode(env, scripted_policy(env, "sweep:1"), seed, task).total)


def test_the_best_fixed_policies_named_in_the_code_are_those_the_committed_headroom_check_chose():
    import json
    from pathlib import Path

    from ari_twin.learning.evaluation.scripted import BEST_FIXED

    table = json.loads((Path(__file__).parents[2] / "results" / "headroom" / "headroom.json").read_text())
    assert {name: row["best_fixed"] for name, row in table["families"].items()} == BEST_FIXED
    assert set(BEST_FIXED) == {name for name in FAMILIES if reference_family(name) == name}
