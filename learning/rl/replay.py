"""A uniform replay buffer of fixed capacity, sampled with an explicit generator."""

from __future__ import annotations

import numpy as np


class ReplayBuffer:
    """Stores named arrays per transition, e.g. state (S,), action (), reward (), next_state (S,), done ()."""

    def __init__(
        self, capacity: int, shapes: dict[str, tuple[int, ...]], dtypes: dict[str, type] | None = None
    ) -> None:
        if capacity < 1:
            raise ValueError(f"replay capacity must be >= 1, got {capacity}")
        dtypes = dtypes or {}
        self.capacity = capacity
        self.arrays: dict[str, np.ndarray] = {
            k: np.zeros((capacity, *s), dtype=dtypes.get(k, np.float32)) for k, s in shapes.items()
        }
        self.size = 0
        self._next = 0

    def add(self, **transition: np.ndarray | float | int) -> None:
        """Append one transition (all fields), overwriting the oldest when full."""
        missing = set(self.arrays) - set(transition)
        if missing:
            raise KeyError(f"transition lacks {sorted(missing)}")
        for key, value in transition.items():
            self.arrays[key][self._next] = value
        self._next = (self._next + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)

    def clear(self) -> None:
        """Forget every transition: the next one is written at the start and sampling sees only new ones."""
        self.size = 0
        self._next = 0

    def sample(self, batch: int, rng: np.random.Generator) -> dict[str, np.ndarray]:
        """A batch drawn uniformly with replacement."""
        if self.size == 0:
            raise ValueError("cannot sample an empty replay buffer")
        return self.take(rng.integers(0, self.size, size=batch))

    def take(self, index: np.ndarray) -> dict[str, np.ndarray]:
        """The stored transitions at `index` (B,), each below `size`."""
        return {k: v[index] for k, v in self.arrays.items()}

    def state_dict(self) -> dict:
        """Contents for checkpoints."""
        return {
            "arrays": {k: v[: self.size].copy() for k, v in self.arrays.items()},
            "next": self._next,
            "size": self.size,
        }

    def load_state_dict(self, state: dict) -> None:
        """Restore from state_dict()."""
        self.size, self._next = int(state["size"]), int(state["next"])
        for k, v in state["arrays"].items():
            self.arrays[k][: self.size] = v


def random_transitions(
    rng: np.random.Generator, observations: int, actions: int, size: int, tasks: int | None = None
) -> dict[str, np.ndarray]:
    """Synthetic transitions (for tests and benchmarks), float32: obs and next_obs ~ N(0, 1), actions ~
    U(-1, 1), rewards ~ N(0, 1), none done. Shapes (size, ...), or (tasks, size, ...) when tasks is given."""
    lead = (size,) if tasks is None else (tasks, size)
    batch = {
        "obs": rng.normal(size=(*lead, observations)),
        "action": rng.uniform(-1.0, 1.0, (*lead, actions)),
        "reward": rng.normal(size=lead),
        "next_obs": rng.normal(size=(*lead, observations)),
        "done": np.zeros(lead),
    }
    return {k: v.astype(np.float32) for k, v in batch.items()}
