"""The racer environment: the gymnasium contract, the torus, features, rewards and the state code."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import ari_twin.learning.envs  # noqa: F401  (registers Racer-v0)
from ari_twin.learning.envs.racer import MARKERS, RacerEnv, RacerTask, encode_state, features_of, torus_distance


def test_contract_and_check_env():
    env = gym.make("Racer-v0")
    check_env(env.unwrapped)
    obs, info = env.reset(seed=0)
    assert env.observation_space.contains(obs) and info["features"].shape == (3,)
    steps = 0
    truncated = False
    while not truncated:
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        assert np.isfinite(reward) and not terminated and np.all((info["features"] >= 0) & (info["features"] <= 1))
        steps += 1
    assert steps == 200


def test_same_seed_same_trajectory_and_reset_randomises():
    def rollout(seed: int) -> np.ndarray:
        env = RacerEnv()
        obs, _ = env.reset(seed=seed)
        states = [obs]
        for action in [0, 1, 1, 2, 0] * 10:
            states.append(env.step(action)[0])
        return np.array(states)

    np.testing.assert_array_equal(rollout(3), rollout(3))
    assert not np.allclose(rollout(3), rollout(4))


def test_observations_do_not_share_memory_with_the_environment():
    reference, scribbled = RacerEnv(), RacerEnv()
    expected = [reference.reset(seed=3)[0], reference.step(1)[0]]
    obs, _ = scribbled.reset(seed=3)
    obs[:] = -1.0  # a caller writing into an observation must not change the environment
    np.testing.assert_array_equal(scribbled.step(1)[0], expected[1])


def test_torus_wraps_and_features_are_normalised_distances():
    assert torus_distance(np.array([0.05, 0.5]), np.array([0.95, 0.5])) == pytest.approx(0.1)
    np.testing.assert_allclose(
        features_of(MARKERS[0]), [0.0, *(torus_distance(MARKERS[0], MARKERS[1:]) / np.sqrt(0.5))]
    )


def test_reward_is_a_sum_of_gaussians_per_feature():
    task = RacerTask(((0.3,), (0.5, 0.9), (0.1,)), ((0.1,), (0.05, 0.2), (0.1,)))
    phi = np.array([0.3, 0.5, 0.4])
    expected = 1.0 + (1.0 + np.exp(-(0.4**2) / (2 * 0.2**2))) + np.exp(-(0.3**2) / (2 * 0.1**2))
    assert task.reward(phi) == pytest.approx(expected)


def test_state_code_peaks_at_the_nearest_centres():
    code = encode_state(np.array([0.05, 0.05]), 0.0)
    assert code.shape == (120,) and code.dtype == np.float32
    assert np.argmax(code[:100]) == 0 and np.argmax(code[100:]) == 0


def test_actions_turn_the_way_they_say():
    env = RacerEnv()
    env.reset(seed=0)
    heading = env._heading
    for _ in range(5):
        env.step(1)
    assert np.angle(np.exp(1j * (env._heading - heading))) > 0  # left curve: counter-clockwise
    with pytest.raises(ValueError, match="0, 1 or 2"):
        env.step(3)


def test_episode_seeds_are_distinct_across_runs_and_episodes():
    from ari_twin.learning.experiments.racer_transfer import episode_seed

    seeds = {episode_seed(0, run, episode) for run in range(10) for episode in range(37 * 40)}
    assert len(seeds) == 10 * 37 * 40  # D6.5's 37 tasks of 40 episodes, 10 runs
    assert episode_seed(0, 1, 2) == episode_seed(0, 1, 2) != episode_seed(1, 1, 2)


def test_the_vectorised_car_model_drives_as_the_env_does():
    from ari_twin.learning.envs.racer import drive, features_of

    actions = np.random.default_rng(1).integers(3, size=(4, 60))
    envs = [RacerEnv() for _ in range(4)]
    for k, env in enumerate(envs):
        env.reset(seed=k)
    position = np.stack([env.car[0] for env in envs])
    heading, turn = np.array([env.car[1] for env in envs]), np.array([env.car[2] for env in envs])
    for t in range(actions.shape[1]):
        position, heading, turn = drive(position, heading, turn, actions[:, t])
        features = [env.step(int(a))[4]["features"] for env, a in zip(envs, actions[:, t])]
    np.testing.assert_allclose(position, [env.car[0] for env in envs], atol=1e-9)
    np.testing.assert_allclose(features_of(position), features, atol=1e-9)  # (4, 3) at once
    assert env.car[0] is not env._position  # a copy: the car cannot be moved from outside
