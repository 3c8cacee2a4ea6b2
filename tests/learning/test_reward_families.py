"""Reward families: convex weights on the simplex, random MLPs of the stated shapes, round trips, specs."""

from __future__ import annotations

import json

import numpy as np
import pytest

from ari_twin.base.errors import ConfigError
from ari_twin.learning.envs.reward_families import (
    ConvexTask,
    MLPTask,
    parse_task_spec,
    sample_tasks,
    task_from_dict,
)


def test_convex_tasks_lie_on_the_simplex_and_combine_linearly():
    tasks = sample_tasks("convex", np.random.default_rng(0), 5, 200)
    weights = np.array([t.weights for t in tasks])
    np.testing.assert_allclose(weights.sum(axis=1), 1.0)
    assert (weights >= 0).all()
    assert weights.mean(axis=0) == pytest.approx(np.full(5, 0.2), abs=0.03)  # uniform on the simplex
    assert ConvexTask((0.2, 0.3, 0.5))(np.array([1.0, -2.0, 4.0])) == pytest.approx(0.2 - 0.6 + 2.0)
    with pytest.raises(ConfigError, match="sum to 1"):
        ConvexTask((0.5, 0.6))


def test_mlp_tasks_have_1_to_3_layers_of_4_to_6_neurons_mostly_sigmoid():
    tasks = sample_tasks("mlp", np.random.default_rng(1), 3, 400)
    depths = [len(t.sigmoid) for t in tasks]
    widths = [len(b) for t in tasks for b in t.biases[:-1]]
    assert set(depths) == {1, 2, 3} and set(widths) == {4, 5, 6}
    assert all(len(t.weights[0][0]) == 3 and len(t.biases[-1]) == 1 for t in tasks)
    assert np.mean([s for t in tasks for s in t.sigmoid]) == pytest.approx(0.75, abs=0.05)


def test_mlp_task_evaluates_its_layers():
    task = MLPTask(weights=(((1.0, -1.0),), ((2.0,),)), biases=((0.5,), (-1.0,)), sigmoid=(True,))
    hidden = 1.0 / (1.0 + np.exp(-(3.0 - 1.0 + 0.5)))
    assert task(np.array([3.0, 1.0])) == pytest.approx(2.0 * hidden - 1.0)
    linear = MLPTask(weights=(((1.0, -1.0),), ((2.0,),)), biases=((0.5,), (-1.0,)), sigmoid=(False,))
    assert linear(np.array([3.0, 1.0])) == pytest.approx(2.0 * 2.5 - 1.0)


@pytest.mark.parametrize("family", ["convex", "mlp"])
def test_tasks_round_trip_through_json(family, tmp_path):
    task = sample_tasks(family, np.random.default_rng(2), 3, 1)[0]
    again = task_from_dict(json.loads(json.dumps(task.to_dict())), 3)
    x = np.array([1.2, -0.5, -3.0])
    assert again(x) == pytest.approx(task(x))
    path = tmp_path / "task.json"
    path.write_text(json.dumps(task.to_dict()))
    assert parse_task_spec(str(path), 3)(x) == pytest.approx(task(x))


def test_task_specs_and_their_errors(tmp_path):
    assert parse_task_spec("convex:0.5,0.25,0.25", 3).weights == (0.5, 0.25, 0.25)
    seeded = parse_task_spec("mlp-seed:7", 3)
    assert seeded == sample_tasks("mlp", np.random.default_rng(7), 3, 1)[0]
    with pytest.raises(ConfigError, match="takes 2 reward components, the environment has 3"):
        parse_task_spec("convex:0.5,0.5", 3)
    with pytest.raises(ConfigError, match="bad task spec 'convex:a,b'"):
        parse_task_spec("convex:a,b", 2)
    with pytest.raises(ConfigError, match="valid: convex:w1"):
        parse_task_spec("linear:1", 3)
    bad = tmp_path / "bad.json"
    bad.write_text("{}")
    with pytest.raises(ConfigError, match="unknown reward family"):
        parse_task_spec(str(bad), 3)
    with pytest.raises(ConfigError, match="unknown reward family 'cubic'"):
        sample_tasks("cubic", np.random.default_rng(0), 3, 1)
