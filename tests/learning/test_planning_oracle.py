"""The planning-oracle experiment: run-policy's references, the planner above its base, normalising, errors."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from ari_twin.cli.policy_runs import PolicyRun, score
from ari_twin.learning.evaluation.episodes import world_seeds
from ari_twin.learning.experiments.families import FAMILIES
from ari_twin.learning.experiments.planning_oracle import PlannerConfig, meta_test_part, run_policy_part

SHORT = PlannerConfig(
    episodes=2, episode_steps=12, seed=5, test_tasks=0, turns=(0.0,), speeds=(1.0, 0.0), replan_every=6, compare=()
)


def test_run_policy_part_scores_the_references_as_run_policy_does_and_the_planner_above_its_base():
    part = run_policy_part(SHORT)
    for name in ("still", "best-fixed"):
        run = PolicyRun(env="social-nav", scripted=name, family=SHORT.family, seed=5, episode_steps=12)
        expected = [episode["return"] for episode in score(run, 2)["episodes"]]
        np.testing.assert_allclose(part["references"][name], expected)
    assert (np.array(part["planner"]) >= np.array(part["references"]["best-fixed"]) - 1e-9).all()
    difference = np.mean(part["planner"]) - np.mean(part["references"]["best-fixed"])
    assert part["comparisons"]["planner > best-fixed"]["mean_difference"] == pytest.approx(difference)


def write_meta_test_inputs(tmp_path, tasks: int, worlds: int) -> tuple[str, str]:
    """A references file with known returns and a meta_social results file scored on the same tasks and worlds."""
    family = FAMILIES[SHORT.family]
    returns = {
        name: np.full((tasks, worlds), value).tolist()
        for name, value in {"random": -50.0, "still": -30.0, "best-fixed": -20.0, "best-per-task": -10.0}.items()
    }
    references = {
        SHORT.family: {
            "world_seeds": world_seeds("evaluation", worlds),
            "tasks": [t.to_dict() for t in family.tasks(tasks, "test")],
            "returns": returns,
        }
    }
    (tmp_path / "references.json").write_text(json.dumps(references))
    run = tmp_path / "run" / "nav-convex-residual"
    run.mkdir(parents=True)
    (tmp_path / "run" / "config.json").write_text(
        json.dumps({"meta": {"test_tasks": tasks, "evaluation_worlds": worlds}})
    )
    (run / "results.json").write_text(json.dumps({"summary": {"rbf": {"return_mean": -25.0}, "references": {}}}))
    return str(tmp_path / "references.json"), str(run / "results.json")


def test_meta_test_part_normalises_references_and_methods_by_the_planner(tmp_path):
    references, compared = write_meta_test_inputs(tmp_path, tasks=2, worlds=2)
    config = dataclasses.replace(SHORT, test_tasks=2, evaluation_worlds=2, references=references, compare=(compared,))
    config.validate()
    part = meta_test_part(config)
    high = np.mean(part["planner"])
    assert np.array(part["planner"]).shape == (2, 2) and part["planner_return"] == pytest.approx(high, abs=1e-3)
    normalised = part["normalised_by_planner"]
    assert normalised["random"] == 0.0
    assert normalised["best-fixed"] == pytest.approx(30.0 / (high + 50.0), rel=1e-4)
    assert normalised["run/rbf"] == pytest.approx(25.0 / (high + 50.0), rel=1e-4)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"family": "nav-convex-residual"}, "residual actions"),
        ({"family": "gaze-mlp"}, "navigation family"),
        ({"episodes": 1}, "episodes and evaluation_worlds must be >= 2"),
        ({"speeds": ()}, "one value each"),
        ({"test_tasks": 2, "references": "nowhere.json"}, "no such file: nowhere.json"),
        ({"foresight": "psychic"}, "foresight must be one of clairvoyant, current-goals, constant-velocity"),
        ({"samples": 2}, "samples must be >= 1, and 1 when clairvoyant"),
    ],
)
def test_bad_configs_are_refused_before_any_episode(change, message):
    with pytest.raises(ValueError, match=message):
        dataclasses.replace(SHORT, **change).validate()


def test_a_compared_run_on_other_tasks_or_worlds_is_refused(tmp_path):
    references, compared = write_meta_test_inputs(tmp_path, tasks=3, worlds=2)
    config = dataclasses.replace(SHORT, test_tasks=2, evaluation_worlds=2, references=references, compare=(compared,))
    with pytest.raises(ValueError, match="scored on other tasks or worlds"):
        config.validate()
