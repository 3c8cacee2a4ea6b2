"""The racer's references, run on the same tasks and worlds as the learning agents: policies that ignore the
task (uniform random actions; one action held for ever) and an oracle told the task and the car's exact state.

The oracle is model-predictive control on the true car model: every `hold` steps it tries all 3^depth
sequences of `depth` actions, each held `hold` steps, and keeps the first action of the sequence that earns
most under the task over that horizon (depth 4, hold 5: 81 sequences, 20 steps, 0.4 map widths ahead). It
reads the simulator, which no agent can: an upper reference that normalises scores, not a learner. It
replans at once when the car is not where its plan expected (a new episode).
"""

from __future__ import annotations

import itertools

import numpy as np

from ari_twin.learning.envs.racer import RacerEnv, RacerTask, drive, features_of

FIXED_ACTIONS = {"straight": 0, "left": 1, "right": 2}
"""The racer's actions by name, each a reference that holds it for ever."""
REFERENCES = ("random", *FIXED_ACTIONS, "oracle")


class ReferenceAgent:
    """A policy that ignores the task and never learns: uniform random actions (action None), or one action."""

    def __init__(self, action: int | None, actions: int, seed: int) -> None:
        self.action, self.actions, self.rng = action, actions, np.random.default_rng(seed)

    def start_task(self, task: RacerTask) -> None:
        """Nothing to learn."""

    def act(self, state: np.ndarray) -> int:
        return int(self.rng.integers(self.actions)) if self.action is None else self.action

    def observe(
        self, state: np.ndarray, action: int, reward: float, next_state: np.ndarray, features: np.ndarray
    ) -> None:
        """Nothing to learn."""


class RacerOracle(ReferenceAgent):
    """Model-predictive control on `env`'s exact car state under the task given to start_task (module doc)."""

    def __init__(self, env: RacerEnv, depth: int = 4, hold: int = 5) -> None:
        super().__init__(None, 3, seed=0)
        if depth < 1 or hold < 1:
            raise ValueError(f"the racer oracle needs depth and hold >= 1, got {depth} and {hold}")
        self.env, self.hold = env, hold
        self.sequences = np.repeat(np.array(list(itertools.product(range(3), repeat=depth))), hold, axis=1)
        self.task = env.task
        self._plan: list[tuple[int, tuple[np.ndarray, float, float]]] = []  # (action, the car state it expects)

    def start_task(self, task: RacerTask) -> None:
        """Plan under `task` from now on."""
        self.task, self._plan = task, []

    def act(self, state: np.ndarray) -> int:
        car = self.env.car
        if not self._plan or not _same_car(car, self._plan[0][1]):
            self._plan = self._replan(car)
        return self._plan.pop(0)[0]

    def _replan(self, car: tuple[np.ndarray, float, float]) -> list[tuple[int, tuple[np.ndarray, float, float]]]:
        """The first `hold` actions of the best sequence from `car`, each with the car state it starts from."""
        n = len(self.sequences)
        position, heading, turn = np.repeat(car[0][None], n, axis=0), np.full(n, car[1]), np.full(n, car[2])
        total, path = np.zeros(n), []
        for t in range(self.sequences.shape[1]):
            if t < self.hold:
                path.append((position, heading, turn))
            position, heading, turn = map(np.asarray, drive(position, heading, turn, self.sequences[:, t]))
            total += self.task.reward(features_of(position))
        best = int(np.argmax(total))
        return [
            (int(self.sequences[best, t]), (p[best], float(h[best]), float(w[best])))
            for t, (p, h, w) in enumerate(path)
        ]


def _same_car(a: tuple[np.ndarray, float, float], b: tuple[np.ndarray, float, float]) -> bool:
    """Whether two car states agree to rounding (the plan's model and the env round angles differently)."""
    return bool(np.allclose(a[0], b[0], atol=1e-9) and abs(a[1] - b[1]) < 1e-9 and abs(a[2] - b[2]) < 1e-9)


def make_reference(name: str, env: RacerEnv, seed: int) -> ReferenceAgent:
    """A racer reference by name (REFERENCES) acting in `env`; ValueError lists the valid names."""
    if name == "oracle":
        return RacerOracle(env)
    if name == "random":
        return ReferenceAgent(None, 3, seed)
    if name in FIXED_ACTIONS:
        return ReferenceAgent(FIXED_ACTIONS[name], 3, seed)
    raise ValueError(f"unknown racer reference '{name}'; valid: {', '.join(REFERENCES)}")
