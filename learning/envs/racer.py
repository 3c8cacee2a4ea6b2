"""The racer environment of D6.5 (section 5.1.2, after Reinke and Alameda-Pineda's SFR paper).

A car-like agent drives on a 2D map that wraps around (a unit torus), with an orientation and
momentum, and one of 3 actions: straight, left curve, right curve. Features are the distances to 3
markers, normalised to [0, 1]; a task's reward is R(phi) = sum_k r_k(phi_k), each r_k one or two
Gaussians whose number, centres and widths are drawn per task. The state is a 10 x 10 grid of 2D
Gaussian RBFs of the position plus 20 RBFs of the orientation (120 numbers). Episodes last 200 steps.

Where D6.5 is silent we chose (documented here): speed 0.02 map widths a step, turn rate 0.25
rad/step with momentum 0.6 (the turn rate relaxes toward the commanded one), markers at (0.25,
0.25), (0.75, 0.4), (0.4, 0.8), position RBF width 0.1, orientation RBF width 2 pi / 20, Gaussian
centres uniform in [0, 1] and widths (standard deviations) uniform in [0.05, 0.2], amplitude 1.
"""

from __future__ import annotations

from dataclasses import dataclass

import gymnasium as gym
import numpy as np

from ari_twin.base.geometry import wrap_angle

MARKERS = np.array([[0.25, 0.25], [0.75, 0.4], [0.4, 0.8]])
SPEED = 0.02
TURN_RATE_RAD = 0.25
MOMENTUM = 0.6
GRID = 10
ORIENTATION_RBFS = 20
POSITION_RBF_WIDTH = 0.1
EPISODE_STEPS = 200
MAX_DISTANCE = np.sqrt(0.5)  # the largest distance on the unit torus


@dataclass(frozen=True)
class RacerTask:
    """A reward function: per feature k, Gaussians with centres mu (list) and widths sigma (list)."""

    centres: tuple[tuple[float, ...], ...]
    widths: tuple[tuple[float, ...], ...]

    @classmethod
    def sample(cls, rng: np.random.Generator) -> RacerTask:
        """A random task: one or two Gaussians per feature."""
        counts = rng.integers(1, 3, size=len(MARKERS))
        centres = tuple(tuple(float(v) for v in rng.uniform(0, 1, n)) for n in counts)
        widths = tuple(tuple(float(v) for v in rng.uniform(0.05, 0.2, n)) for n in counts)
        return cls(centres, widths)

    def component_rewards(self, features: np.ndarray) -> np.ndarray:
        """r_k(phi_k) for features (..., 3): shape (..., 3)."""
        features = np.asarray(features, float)
        out = np.zeros_like(features)
        for k, (mus, sigmas) in enumerate(zip(self.centres, self.widths)):
            for mu, sigma in zip(mus, sigmas):
                out[..., k] += np.exp(-((features[..., k] - mu) ** 2) / (2 * sigma**2))
        return out

    def reward(self, features: np.ndarray) -> np.ndarray:
        """R(phi) = sum_k r_k(phi_k) for features (..., 3)."""
        return self.component_rewards(features).sum(axis=-1)

    def to_dict(self) -> dict:
        """{"centres": [[...] per feature], "widths": [[...] per feature]}."""
        return {"centres": [list(c) for c in self.centres], "widths": [list(w) for w in self.widths]}


_COMMANDS = np.array([0.0, TURN_RATE_RAD, -TURN_RATE_RAD])  # turn rate [rad/step] commanded by each action


def drive(
    position: np.ndarray, heading: np.ndarray | float, turn: np.ndarray | float, action: np.ndarray | int
) -> tuple[np.ndarray, np.ndarray | float, np.ndarray | float]:
    """One step of the car: positions (..., 2), headings [rad] (...), turn rates [rad/step] (...) and actions
    (...; 0 straight, 1 left curve, 2 right curve) to the next (position, heading, turn rate)."""
    command = _COMMANDS[action]
    turn = MOMENTUM * turn + (1 - MOMENTUM) * command
    heading = wrap_angle(heading + turn)
    position = (position + SPEED * np.stack([np.cos(heading), np.sin(heading)], axis=-1)) % 1.0
    return position, heading, turn


def torus_distance(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance on the unit torus between points (..., 2)."""
    d = np.abs(np.asarray(a) - np.asarray(b))
    d = np.minimum(d, 1.0 - d)
    return np.sqrt(np.sum(d * d, axis=-1))


def features_of(position: np.ndarray) -> np.ndarray:
    """Normalised distances (..., 3) from positions (..., 2) to the markers."""
    return torus_distance(np.asarray(position)[..., None, :], MARKERS) / MAX_DISTANCE


_CENTRES = (np.stack(np.meshgrid(np.arange(GRID), np.arange(GRID), indexing="ij"), -1).reshape(-1, 2) + 0.5) / GRID
_ANGLES = np.arange(ORIENTATION_RBFS) * 2 * np.pi / ORIENTATION_RBFS


def encode_state(position: np.ndarray, heading: float) -> np.ndarray:
    """The 120-number state: 100 position RBFs (toroidal distance) then 20 orientation RBFs."""
    position_code = np.exp(-(torus_distance(position[None, :], _CENTRES) ** 2) / (2 * POSITION_RBF_WIDTH**2))
    dtheta = wrap_angle(heading - _ANGLES)
    heading_code = np.exp(-(dtheta**2) / (2 * (2 * np.pi / ORIENTATION_RBFS) ** 2))
    return np.concatenate([position_code, heading_code]).astype(np.float32)


class RacerEnv(gym.Env):
    """gymnasium environment; `info["features"]` holds phi(s') of each step. Task via options or set_task."""

    metadata = {"render_modes": []}  # noqa: RUF012  (gymnasium declares it per instance)

    def __init__(self, task: RacerTask | None = None) -> None:
        self.observation_space = gym.spaces.Box(0.0, 1.0, shape=(GRID * GRID + ORIENTATION_RBFS,), dtype=np.float32)
        self.action_space = gym.spaces.Discrete(3)
        self.task = task or RacerTask(((0.5,),) * 3, ((0.1,),) * 3)
        self._position = np.zeros(2)
        self._heading = 0.0
        self._turn = 0.0

    @property
    def car(self) -> tuple[np.ndarray, float, float]:
        """The car's exact state: position (2,), heading [rad] and turn rate [rad/step] (a copy)."""
        return self._position.copy(), self._heading, self._turn

    def set_task(self, task: RacerTask) -> None:
        """Use another reward function from the next step on."""
        self.task = task

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[np.ndarray, dict]:
        """Start at a random position and heading; options={"task": RacerTask} switches the task."""
        super().reset(seed=seed)
        if options and "task" in options:
            self.task = options["task"]
        self._position = self.np_random.uniform(0, 1, 2)
        self._heading = float(self.np_random.uniform(-np.pi, np.pi))
        self._turn = 0.0
        return encode_state(self._position, self._heading), {"features": features_of(self._position)}

    def step(self, action: int) -> tuple[np.ndarray, float, bool, bool, dict]:
        """Drive one step: 0 straight, 1 left curve, 2 right curve."""
        if not self.action_space.contains(action):
            raise ValueError(f"racer action must be 0, 1 or 2, got {action!r}")
        self._position, heading, turn = drive(self._position, self._heading, self._turn, int(action))
        self._heading, self._turn = float(heading), float(turn)
        features = features_of(self._position)
        reward = float(self.task.reward(features))
        return encode_state(self._position, self._heading), reward, False, False, {"features": features}
