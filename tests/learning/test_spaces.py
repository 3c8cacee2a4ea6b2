"""Spaces that do not fit an algorithm are refused before training."""

from __future__ import annotations

import gymnasium as gym
import pytest

from ari_twin.learning.rl.spaces import check_spaces

BOX = gym.spaces.Box(-1, 1, shape=(3,))
DISCRETE = gym.spaces.Discrete(3)


@pytest.mark.parametrize(
    ("algorithm", "observations", "actions", "message"),
    [
        ("SAC", BOX, DISCRETE, "SAC needs a flat Box action space"),
        ("SFR-QL", BOX, BOX, "SFR-QL needs a Discrete action space"),
        ("QL", DISCRETE, DISCRETE, "flat Box observation space"),
        ("PPO", BOX, BOX, "unknown algorithm 'PPO'"),
    ],
)
def test_mismatched_spaces_are_named(algorithm, observations, actions, message):
    with pytest.raises(ValueError, match=message):
        check_spaces(algorithm, observations, actions)


def test_fitting_spaces_pass():
    check_spaces("PEARL", BOX, BOX)
    check_spaces("QL", BOX, DISCRETE)
