"""Which action and observation spaces each algorithm accepts: checked before any training starts."""

from __future__ import annotations

import gymnasium as gym

CONTINUOUS = ("SAC", "PEARL")
DISCRETE = ("QL", "SF-QL", "SFR-QL")


def box_size(space: gym.Space) -> int:
    """The length of a flat Box space; ValueError for any other space."""
    if not isinstance(space, gym.spaces.Box) or len(space.shape) != 1:
        raise ValueError(f"expected a flat Box space, got {space}")
    return int(space.shape[0])


def check_spaces(algorithm: str, observation_space: gym.Space, action_space: gym.Space) -> None:
    """Raise ValueError naming the algorithm and the space that does not fit it."""
    if algorithm not in CONTINUOUS + DISCRETE:
        raise ValueError(f"unknown algorithm '{algorithm}'; valid: {', '.join(CONTINUOUS + DISCRETE)}")
    if not isinstance(observation_space, gym.spaces.Box) or len(observation_space.shape) != 1:
        raise ValueError(f"{algorithm} needs a flat Box observation space, got {observation_space}")
    if algorithm in CONTINUOUS and not (isinstance(action_space, gym.spaces.Box) and len(action_space.shape) == 1):
        raise ValueError(f"{algorithm} needs a flat Box action space (continuous actions), got {action_space}")
    if algorithm in DISCRETE and not isinstance(action_space, gym.spaces.Discrete):
        raise ValueError(f"{algorithm} needs a Discrete action space, got {action_space}")
