"""The policy learned from the planner's rollouts: its data, its fit, how it acts, its config errors."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import torch

from ari_twin.learning.evaluation.episodes import run_episode, world_seeds
from ari_twin.learning.evaluation.planner import corrected
from ari_twin.learning.evaluation.policies import reference_policy
from ari_twin.learning.experiments.rollout_policy import (
    AdvantageModel,
    AdvantagePolicy,
    RolloutPolicyConfig,
    collect_world,
    features,
    fit,
    load_decisions,
)

SHORT = RolloutPolicyConfig(
    train_worlds=4, held_out=0.25, episode_steps=12, turns=(0.0,), speeds=(1.0, 0.0), replan_every=5, epochs=3
)


def test_training_worlds_are_seeded_and_apart_from_the_scored_worlds():
    worlds = RolloutPolicyConfig(train_worlds=50).training_worlds()
    assert worlds == RolloutPolicyConfig(train_worlds=50).training_worlds() and len(set(worlds)) == 50
    assert worlds != RolloutPolicyConfig(train_worlds=50, seed=1).training_worlds()
    scored = set(world_seeds("evaluation", 20, base=7)) | set(world_seeds("selection", 20))
    assert not scored & set(worlds)


def test_a_planner_episode_gives_one_row_of_advantages_a_decision_and_is_collected_once(tmp_path):
    world = SHORT.training_worlds()[0]
    path = collect_world((SHORT, world, tmp_path))
    x, y = load_decisions(path)
    assert x.shape == (3, 38 + 1) and y.shape == (3, 1)  # decisions at steps 0, 5, 10; one candidate beside the script
    np.testing.assert_allclose(x[:, -1], [0.0, 5 / 12, 10 / 12], rtol=1e-6)
    stamp = path.stat().st_mtime_ns
    assert collect_world((SHORT, world, tmp_path)) == path and path.stat().st_mtime_ns == stamp


def test_the_fit_recovers_a_known_advantage_function():
    rng = np.random.default_rng(0)  # synthetic decisions: advantages linear in the features
    weights = rng.normal(size=(5, 2))
    episodes = [(x, (x @ weights).astype(np.float32)) for x in rng.normal(size=(40, 25, 5)).astype(np.float32)]
    config = dataclasses.replace(SHORT, epochs=60, hidden=(64,), learning_rate=3e-3)
    model, report = fit(config, episodes[:32], episodes[32:])
    assert report["decisions"] == [800, 200] and min(report["held_out_r2"]) > 0.9
    assert report["choice_agreement"] > 0.8
    probe = np.eye(5, dtype=np.float32)  # one unit feature at a time: the rows of the weights
    np.testing.assert_allclose(model(probe), weights, atol=0.25)
    assert fit(config, episodes[:32], episodes[32:])[1] == report  # same seed, same fit


class ConstantModel(AdvantageModel):
    """Predicts the same advantages everywhere and counts its calls."""

    def __init__(self, advantages: list[float]) -> None:
        super().__init__(torch.nn.Identity(), np.zeros(1), np.ones(1), 1.0)
        self.advantages, self.calls = np.array([advantages]), 0

    def __call__(self, x: np.ndarray) -> np.ndarray:
        self.calls += 1
        return self.advantages


def test_the_learned_policy_keeps_the_script_below_the_margin_and_holds_a_correction_above_it():
    env = SHORT.make_env()
    base = reference_policy(env, "best-fixed", SHORT.family)
    world = world_seeds("evaluation", 1, base=7)[0]
    below = ConstantModel([0.4])
    kept = run_episode(env, AdvantagePolicy(below, base, SHORT, 12, margin=0.5), world)
    np.testing.assert_array_equal(kept.rewards, run_episode(env, base, world).rewards)
    assert below.calls == 3  # steps 0, 5 and 10 choose, the others hold
    policy = AdvantagePolicy(ConstantModel([0.6]), base, SHORT, 12, margin=0.5)
    policy.reset(world)
    obs, _ = env.reset(seed=world)
    np.testing.assert_array_equal(policy(obs), corrected(base(obs), (0.0, 0.0)))  # stands still: speed factor 0


def test_the_features_are_the_observation_and_the_fraction_of_the_episode_gone():
    np.testing.assert_allclose(features(np.array([1.0, 2.0]), 50, 200), [1.0, 2.0, 0.25])


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"family": "nav-convex-residual"}, "residual actions"),
        ({"family": "gaze-mlp"}, "navigation family"),
        ({"held_out": 0.01}, "keep at least one world out"),
        ({"speeds": (1.0,), "turns": (0.0,)}, "one besides the script"),
        ({"learning_rate": 0.0}, "learning_rate > 0"),
        ({"task": "convex:0.5"}, "convex"),
    ],
)
def test_bad_configs_are_refused_before_any_episode(change, message):
    with pytest.raises(ValueError, match=message):
        dataclasses.replace(SHORT, **change).validate()
