"""The racer's references: fixed actions, random actions, and the model-predictive oracle."""

from __future__ import annotations

import numpy as np
import pytest

from ari_twin.learning.envs.racer import EPISODE_STEPS, RacerEnv, RacerTask
from ari_twin.learning.evaluation.racer_references import (
    FIXED_ACTIONS,
    RacerOracle,
    ReferenceAgent,
    make_reference,
)
from ari_twin.learning.experiments.racer_transfer import RacerTransferConfig

TASK = RacerTask(((0.3,), (0.5, 0.9), (0.1,)), ((0.1,), (0.05, 0.2), (0.1,)))
STATE = np.zeros(120, np.float32)


def episode_return(env: RacerEnv, agent: ReferenceAgent, seed: int) -> float:
    agent.start_task(TASK)
    env.reset(seed=seed, options={"task": TASK})
    return sum(env.step(agent.act(STATE))[1] for _ in range(EPISODE_STEPS))


def test_fixed_references_hold_their_action_and_random_draws_uniformly_from_its_seed():
    env = RacerEnv()
    for name, action in FIXED_ACTIONS.items():
        agent = make_reference(name, env, seed=0)
        agent.start_task(TASK)
        assert {agent.act(STATE) for _ in range(50)} == {action}
        assert agent.observe(STATE, 0, 1.0, STATE, np.zeros(3)) is None
    first = [make_reference("random", env, seed=5).act(STATE) for _ in range(3)]
    assert len(set(first)) == 1  # the same seed, the same draw
    random = make_reference("random", env, seed=5)
    counts = np.bincount([random.act(STATE) for _ in range(3000)], minlength=3)
    assert counts.min() > 900  # uniform over the 3 actions


def test_the_oracle_beats_every_task_blind_reference_on_the_same_worlds():
    env = RacerEnv()
    for seed in (0, 1, 2):
        oracle = episode_return(env, make_reference("oracle", env, seed=0), seed)
        blind = [episode_return(env, make_reference(name, env, seed=0), seed) for name in (*FIXED_ACTIONS, "random")]
        assert oracle > max(blind) + 50.0


def test_the_oracle_replans_when_the_car_is_not_where_its_plan_expected():
    env = RacerEnv(TASK)
    oracle = RacerOracle(env)
    env.reset(seed=3)
    for _ in range(7):  # midway through its second plan
        env.step(oracle.act(STATE))
    env.reset(seed=4)  # a new episode: a fresh oracle and the old one act alike from here
    fresh = RacerOracle(env)
    twin = RacerEnv(TASK)
    twin.reset(seed=4)
    for _ in range(30):
        action = oracle.act(STATE)
        assert action == fresh.act(STATE)
        env.step(action)
    assert env.car[0].tolist() != twin.car[0].tolist()  # the twin env did not move: fresh read `env`, not it


def test_the_oracle_plans_under_the_task_it_is_given():
    near = RacerTask(((0.0,), (0.5,), (0.5,)), ((0.1,), (0.01,), (0.01,)))  # pays close to marker 0
    far = RacerTask(((0.9,), (0.5,), (0.5,)), ((0.1,), (0.01,), (0.01,)))  # pays far from it
    env = RacerEnv(near)
    scores = {}
    for name, told in (("told near", near), ("told far", far)):
        oracle = RacerOracle(env)
        oracle.start_task(told)
        env.reset(seed=0, options={"task": near})  # scored under "near" either way
        scores[name] = sum(env.step(oracle.act(STATE))[1] for _ in range(EPISODE_STEPS))
    assert scores["told near"] > 1.5 * scores["told far"]  # 100.0 against 55.6


def test_bad_references_fail_before_any_episode():
    with pytest.raises(ValueError, match="unknown racer reference 'still'"):
        make_reference("still", RacerEnv(), seed=0)
    with pytest.raises(ValueError, match=r"depth and hold >= 1, got 0 and 5"):
        RacerOracle(RacerEnv(), depth=0)
    with pytest.raises(ValueError, match=r"unknown reference\(s\) \['still'\]"):
        RacerTransferConfig(references=("still",)).validate()
