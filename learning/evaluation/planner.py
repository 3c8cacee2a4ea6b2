"""A planning oracle for social navigation: the rollout algorithm on copies of the simulator.

Every `replan_every` steps the planner copies the environment it acts in (ARI, the people and their random
streams, so that a copy's future is the real one: the planner is clairvoyant), tries each candidate
correction of the base policy's action, held for `replan_every` steps and followed by the base policy to
the episode's end, and keeps the candidate whose copy earned the most under the env's task. A candidate
(turn, speed) adds `turn` to the base's angular command and multiplies its linear one by `speed`;
(0, 1) is the base policy itself and is tried first, so ties keep it. With the base among the candidates and
a world fixed by its seed, the planner never scores below its base policy on a world: the cost-improvement
property of rollout (Bertsekas, Tsitsiklis and Wu 1997, J. Heuristics 3:245-262).
It is an upper reference for learned policies, not a controller: it reads the simulator, which ARI cannot.
Each decision's candidate returns are kept (`decisions`) as training targets for a policy that must choose
without the simulator (`experiments.rollout_policy`).
With `foresight="constant-velocity"` it forgets what the observation does not show. In each copy every
person's goal is replaced by a point 10 m ahead along their velocity (their facing while they stand), clipped
into the room: the constant-velocity prediction (Schöller et al. 2020, IEEE RA-L 5:1696). Their later goals
come from a stream of the planner's own, the same for every candidate of a decision. The guarantee above then
no longer holds. `foresight="current-goals"` keeps each person's present goal and forgets only what the crowd
will draw later (new goals, turns of speech, joining and leaving groups come from the planner's stream): the
planner knows what everyone intends now, as a perfect intention estimator would, but not what they will choose.
Without clairvoyance one copy is one draw of an uncertain future, and the argmax over candidates of one draw
each picks the luckiest, not the best (the winner's curse): `samples` copies per candidate, each with its own
stream shared by all the candidates of a decision (common random numbers), average it out, so that the
planner estimates each candidate's expected return (Monte Carlo rollout, Tesauro and Galperin 1996, NIPS).
Cost: about len(candidates) x samples x (remaining steps) simulated steps every `replan_every` steps.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Sequence
from typing import Literal, get_args

import numpy as np

from ari_twin.base.errors import ConfigError
from ari_twin.learning.envs.social_nav import AriSocialNavEnv
from ari_twin.learning.envs.twin_env import TwinEnv
from ari_twin.learning.evaluation.episodes import Policy
from ari_twin.sim.people.crowd import Crowd
from ari_twin.sim.people.vector_math import row_norms

BASE_CANDIDATE = (0.0, 1.0)  # (turn, speed) that leaves the base's action as it is
DEFAULT_CANDIDATES = tuple((turn, speed) for speed in (1.0, 0.5, 0.0) for turn in (0.0, -0.5, 0.5))
DEFAULT_REPLAN_EVERY = 5  # steps (1 s) a chosen correction is held
PREDICTION_DISTANCE_M = 10.0  # how far ahead a person's predicted goal lies (constant-velocity foresight)
ROOM_CLEARANCE_M = 0.6  # predicted goals are kept this far from the walls (the crowd's free_point clearance)
Foresight = Literal["clairvoyant", "current-goals", "constant-velocity"]
FORESIGHTS: tuple[Foresight, ...] = get_args(Foresight)


def check_foresight(foresight: str, samples: int) -> None:
    """ConfigError unless `foresight` is one of FORESIGHTS and `samples` >= 1 (1 when clairvoyant)."""
    if foresight not in FORESIGHTS:
        raise ConfigError(f"planner foresight must be one of {', '.join(FORESIGHTS)}, got {foresight!r}")
    if samples < 1 or (foresight == "clairvoyant" and samples != 1):
        raise ConfigError(
            f"planner samples must be >= 1, and 1 when clairvoyant (its copies are the real future), got {samples}"
        )


def forget_intentions(crowd: Crowd, rng: np.random.Generator) -> None:
    """Replace the people's goals (N, 2) by constant-velocity predictions and their random stream by `rng`."""
    speed = row_norms(crowd.velocity)
    facing = np.stack([np.cos(crowd.heading), np.sin(crowd.heading)], -1)
    moving = speed > 0.1
    direction = np.where(moving[:, None], crowd.velocity / np.maximum(speed, 1e-9)[:, None], facing)
    ahead = crowd.position + PREDICTION_DISTANCE_M * direction
    crowd.goal = np.clip(ahead, ROOM_CLEARANCE_M, crowd.room - ROOM_CLEARANCE_M)
    crowd.rng = rng


def forget_later_choices(crowd: Crowd, rng: np.random.Generator) -> None:
    """Keep the people's present goals; what the crowd draws from now on comes from `rng`."""
    crowd.rng = rng


def corrected(action: np.ndarray, candidate: tuple[float, float]) -> np.ndarray:
    """The base's action (angular, linear) (2,) with candidate (turn, speed) applied, clipped to [-1, 1]."""
    turn, speed = candidate
    return np.clip([action[0] + turn, action[1] * speed], -1.0, 1.0)


class RolloutPlanner:
    """A policy of `env` (social navigation, plain actions) that chooses among corrections of `base` by
    rollouts on copies of `env` (module docstring). `base` must act on the observation alone, or on its own
    state that `copy.deepcopy` carries."""

    def __init__(
        self,
        env: TwinEnv,
        base: Policy,
        candidates: Sequence[tuple[float, float]] = DEFAULT_CANDIDATES,
        replan_every: int = DEFAULT_REPLAN_EVERY,
        foresight: Foresight = "clairvoyant",
        samples: int = 1,
    ) -> None:
        if not isinstance(env, AriSocialNavEnv) or env.config.residual:
            what = "residual actions" if isinstance(env, AriSocialNavEnv) else type(env).__name__
            raise ConfigError(f"the rollout planner drives AriSocialNav-v0 with plain actions, not {what}")
        if any(len(c) != 2 or not all(math.isfinite(v) for v in c) for c in candidates):
            raise ConfigError(f"planner candidates must be finite (turn, speed) pairs, got {list(candidates)}")
        pairs = [(float(turn), float(speed)) for turn, speed in candidates]
        if replan_every < 1:
            raise ConfigError(f"planner replan_every must be >= 1 step, got {replan_every}")
        check_foresight(foresight, samples)
        self.env, self.base, self.replan_every, self.foresight = env, base, replan_every, foresight
        self.samples = samples
        self.world = 0
        self.candidates = [BASE_CANDIDATE, *(c for c in pairs if c != BASE_CANDIDATE)]
        self.choice, self.steps = BASE_CANDIDATE, 0
        self.decisions: list[tuple[int, np.ndarray, np.ndarray]] = []  # this episode's (step, obs, values (K,))

    def reset(self, seed: int) -> None:
        """Start an episode on world `seed`: the base starts too, the first step plans."""
        self.base.reset(seed)
        self.choice, self.steps, self.decisions, self.world = BASE_CANDIDATE, 0, [], seed

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        if self.steps % self.replan_every == 0:
            values = np.array([self.rollout_return(obs, c) for c in self.candidates])
            self.choice = self.candidates[int(np.argmax(values))]
            self.decisions.append((self.steps, np.array(obs, copy=True), values))
        self.steps += 1
        return corrected(self.base(obs), self.choice)

    def rollout_return(self, obs: np.ndarray, candidate: tuple[float, float]) -> float:
        """The mean over `samples` copies of the env in its present state of the return to the episode's end of
        holding `candidate` for `replan_every` steps and then following the base policy."""
        return float(np.mean([self.sampled_return(obs, candidate, sample) for sample in range(self.samples)]))

    def sampled_return(self, obs: np.ndarray, candidate: tuple[float, float], sample: int) -> float:
        """`rollout_return` on one copy; without clairvoyance its future is the stream of (world, step, sample)."""
        env, base = copy.deepcopy(self.env), copy.deepcopy(self.base)
        if self.foresight != "clairvoyant" and isinstance(env, AriSocialNavEnv):
            forget = forget_intentions if self.foresight == "constant-velocity" else forget_later_choices
            stream = [self.world, self.steps, *([sample] if sample else [])]  # sample 0: the one-sample planner's
            forget(env.twin.crowd, np.random.default_rng(stream))
        total, steps, done = 0.0, 0, False
        while not done:
            action = base(obs)
            obs, reward, terminated, truncated, _ = env.step(
                corrected(action, candidate) if steps < self.replan_every else action
            )
            total, steps, done = total + float(reward), steps + 1, terminated or truncated
        return total
