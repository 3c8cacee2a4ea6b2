"""Families of reward functions over an environment's reward components (D6.5 eqs. 5.26, 5.27, 5.36).

A task maps the component vector (C,) of a step to one scalar reward:
- `ConvexTask`: weights on the simplex, R = w . components; weights are drawn uniform on the simplex
  (a flat Dirichlet).
- `MLPTask`: a random multi-layer perceptron of the components, 1 to 3 hidden layers of 4 to 6
  neurons, each layer sigmoid-activated with probability 0.75 (else linear), weights and biases
  N(0, 1), a linear output neuron.
Tasks round-trip through plain dicts (JSON) and are parsed from short command-line specs.
"""

from __future__ import annotations

import itertools
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np

from ari_twin.base.errors import ConfigError

Family = Literal["convex", "mlp"]
FAMILIES = ("convex", "mlp")


@dataclass(frozen=True)
class ConvexTask:
    """R = sum_c weights[c] components[c]; weights (C,) >= 0, summing to 1."""

    weights: tuple[float, ...]

    def __post_init__(self) -> None:
        w = np.asarray(self.weights, float)
        if w.ndim != 1 or (w < -1e-9).any() or abs(w.sum() - 1.0) > 1e-6:
            raise ConfigError(f"convex task weights must be >= 0 and sum to 1, got {self.weights}")

    def __call__(self, components: np.ndarray) -> float:
        """The reward of one step's components (C,)."""
        return float(np.dot(self.weights, components))

    def rewards(self, components: np.ndarray) -> np.ndarray:
        """The rewards (T,) of many steps' components (T, C)."""
        return np.asarray(components, float) @ np.asarray(self.weights)

    def to_dict(self) -> dict:
        """A JSON-ready description."""
        return {"family": "convex", "weights": list(self.weights)}


@dataclass(frozen=True)
class MLPTask:
    """A random MLP of the components: per layer a weight matrix, bias and whether it is sigmoid-activated."""

    weights: tuple[tuple[tuple[float, ...], ...], ...]  # per layer (out, in)
    biases: tuple[tuple[float, ...], ...]
    sigmoid: tuple[bool, ...]  # per hidden layer; the output layer is linear

    def __call__(self, components: np.ndarray) -> float:
        """The reward of one step's components (C,)."""
        return float(self.rewards(np.asarray(components, float)[None])[0])

    def rewards(self, components: np.ndarray) -> np.ndarray:
        """The rewards (T,) of many steps' components (T, C)."""
        x = np.asarray(components, float)
        for layer, (w, b) in enumerate(zip(self.weights, self.biases)):
            x = x @ np.asarray(w).T + np.asarray(b)
            if layer < len(self.sigmoid) and self.sigmoid[layer]:
                x = 1.0 / (1.0 + np.exp(-x))
        return x[:, 0]

    def to_dict(self) -> dict:
        return {
            "family": "mlp",
            "weights": [[list(row) for row in w] for w in self.weights],
            "biases": [list(b) for b in self.biases],
            "sigmoid": list(self.sigmoid),
        }


Task = ConvexTask | MLPTask


def scale_components(components: np.ndarray, ranges: np.ndarray | None) -> np.ndarray:
    """Components (..., C) scaled to [0, 1] by their ranges (C, 2) (low, high); unchanged if ranges is None."""
    if ranges is None:
        return np.asarray(components, float)
    low, high = np.asarray(ranges, float).T
    return (np.asarray(components, float) - low) / (high - low)


def sample_convex_task(rng: np.random.Generator, components: int) -> ConvexTask:
    """Weights uniform on the simplex of `components` dimensions."""
    return ConvexTask(tuple(float(w) for w in rng.dirichlet(np.ones(components))))


def sample_mlp_task(rng: np.random.Generator, components: int) -> MLPTask:
    """1-3 hidden layers of 4-6 neurons, each sigmoid with probability 0.75; N(0, 1) weights; linear output."""
    widths = [int(rng.integers(4, 7)) for _ in range(int(rng.integers(1, 4)))]
    sizes = [components, *widths, 1]
    weights = tuple(
        tuple(tuple(float(v) for v in row) for row in rng.standard_normal((o, i))) for i, o in itertools.pairwise(sizes)
    )
    biases = tuple(tuple(float(v) for v in rng.standard_normal(o)) for o in sizes[1:])
    return MLPTask(weights, biases, tuple(bool(rng.random() < 0.75) for _ in widths))


def sample_tasks(family: str, rng: np.random.Generator, components: int, count: int) -> list[Task]:
    """`count` tasks of a family ("convex" or "mlp")."""
    if family == "convex":
        return [sample_convex_task(rng, components) for _ in range(count)]
    if family == "mlp":
        return [sample_mlp_task(rng, components) for _ in range(count)]
    raise ConfigError(f"unknown reward family '{family}'; valid: {', '.join(FAMILIES)}")


def task_from_dict(description: dict, components: int) -> Task:
    """The task a `to_dict()` description names; checks it takes `components` inputs."""
    family = description.get("family")
    if family == "convex":
        task: Task = ConvexTask(tuple(float(w) for w in description["weights"]))
        inputs = len(task.weights)
    elif family == "mlp":
        task = MLPTask(
            tuple(tuple(tuple(float(v) for v in row) for row in w) for w in description["weights"]),
            tuple(tuple(float(v) for v in b) for b in description["biases"]),
            tuple(bool(s) for s in description["sigmoid"]),
        )
        inputs = len(task.weights[0][0])
    else:
        raise ConfigError(f"unknown reward family {family!r}; valid: {', '.join(FAMILIES)}")
    if inputs != components:
        raise ConfigError(f"the task takes {inputs} reward components, the environment has {components}")
    if not _all_finite(task.to_dict()):
        raise ConfigError(f"the {family} task has a non-finite number: {description}")
    return task


def _all_finite(value: object) -> bool:
    """Whether every number in nested dicts, lists and tuples is finite."""
    if isinstance(value, dict):
        return all(_all_finite(v) for v in value.values())
    if isinstance(value, list | tuple):
        return all(_all_finite(v) for v in value)
    return not isinstance(value, float) or bool(np.isfinite(value))


def parse_task_spec(spec: str, components: int) -> Task:
    """A task from the command line: "convex:w1,w2,...", "convex-seed:N", "mlp-seed:N" or a JSON file path."""
    kind, _, value = spec.partition(":")
    try:
        if kind == "convex" and value:
            return task_from_dict({"family": "convex", "weights": [float(v) for v in value.split(",")]}, components)
        if kind in ("convex-seed", "mlp-seed") and value:
            family = kind.removesuffix("-seed")
            return sample_tasks(family, np.random.default_rng(int(value)), components, 1)[0]
    except ValueError as error:
        raise ConfigError(f"bad task spec '{spec}': {error}") from None
    path = Path(spec)
    if path.is_file():
        try:
            return task_from_dict(json.loads(path.read_text()), components)
        except (json.JSONDecodeError, UnicodeDecodeError, KeyError, TypeError, ValueError) as error:
            raise ConfigError(f"{path}: not a task description ({error})") from None
    raise ConfigError(
        f"bad task spec '{spec}'; valid: convex:w1,...,w{components} | convex-seed:N | mlp-seed:N | a JSON file"
    )
