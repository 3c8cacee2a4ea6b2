"""Prior data from the scripted library: relabelled rewards, untouched training worlds, mixed batches."""

from __future__ import annotations

import numpy as np
import pytest

from ari_twin.learning.envs.reward_families import ConvexTask
from ari_twin.learning.evaluation.episodes import run_episode, world_seeds
from ari_twin.learning.evaluation.scripted import library, scripted_policy
from ari_twin.learning.experiments.families import FAMILIES
from ari_twin.learning.experiments.meta_rl import MetaConfig, _batch, _context
from ari_twin.learning.experiments.scripted_prior import PriorData, scripted_prior
from ari_twin.learning.rl.replay import ReplayBuffer

STEPS = 6
TASKS = [ConvexTask((1.0, 0.0, 0.0, 0.0, 0.0)), ConvexTask((0.1, 0.2, 0.3, 0.2, 0.2))]


@pytest.mark.parametrize("normalised", [False, True])
def test_prior_rewards_are_what_each_scripted_episode_earns_under_each_task(normalised):
    env = FAMILIES["nav-convex-robot-frame"].make_env(episode_steps=STEPS, normalised_components=normalised)
    prior = scripted_prior(env, TASKS, worlds=1)
    names = [*library(env), "random"]
    assert len(prior) == len(names) * STEPS and prior.rewards.shape == (len(TASKS), len(prior))
    seed = world_seeds("prior", 1)[0]
    for i, name in enumerate(names):
        rows = slice(i * STEPS, (i + 1) * STEPS)
        for t, task in enumerate(TASKS):
            episode = run_episode(env, scripted_policy(env, name), seed, task)
            np.testing.assert_allclose(prior.rewards[t, rows], episode.rewards, rtol=1e-5, atol=1e-5)
        np.testing.assert_allclose(prior.components[rows], episode.components, rtol=1e-6)  # raw, as the env says
        first_obs, _ = env.reset(seed=seed)
        np.testing.assert_array_equal(prior.obs[rows][0], first_obs)
        np.testing.assert_array_equal(prior.obs[rows][1:], prior.next_obs[rows][:-1])  # one episode, in order
    assert np.abs(prior.action).max() <= 1.0 and not prior.done.any()


def test_collecting_the_prior_leaves_the_training_worlds_alone():
    env = FAMILIES["nav-convex"].make_env(episode_steps=STEPS)
    env.reset(seed=3)
    before = env.np_random.bit_generator.state
    scripted_prior(env, TASKS, worlds=1)
    assert env.np_random.bit_generator.state == before
    with pytest.raises(ValueError, match="prior worlds"):
        scripted_prior(env, TASKS, worlds=0)
    with pytest.raises(ValueError, match="prior_worlds"):
        MetaConfig(prior_worlds=-1).validate()


def _prior(rows: int) -> PriorData:
    index = np.arange(rows, dtype=np.float32)
    return PriorData(
        obs=np.repeat(index[:, None], 3, 1),
        action=np.zeros((rows, 2), np.float32),
        next_obs=np.repeat(index[:, None], 3, 1) + 1,
        done=np.zeros(rows, np.float32),
        rewards=np.stack([index, -index]),  # task 1's reward is minus task 0's
        components=np.stack([index, 2 * index], axis=1),
    )


def _buffer(rows: int) -> ReplayBuffer:
    shapes = {"obs": (3,), "action": (2,), "reward": (), "next_obs": (3,), "done": ()}
    buffer = ReplayBuffer(100, shapes)
    for _ in range(rows):
        buffer.add(obs=np.full(3, -7.0), action=np.zeros(2), reward=99.0, next_obs=np.zeros(3), done=0.0)
    return buffer


def test_batches_mix_the_tasks_replay_and_its_relabelled_prior_in_proportion():
    rng, again = np.random.default_rng(0), np.random.default_rng(0)
    buffer, prior = _buffer(20), _prior(60)
    np.testing.assert_array_equal(_batch(buffer, None, 0, 16, rng)["reward"], buffer.sample(16, again)["reward"])
    only_prior = _batch(_buffer(0), prior, 1, 50, rng)
    np.testing.assert_array_equal(only_prior["reward"], -only_prior["obs"][:, 0])  # task 1's relabelling
    mixed = _batch(buffer, prior, 0, 20_000, rng)
    own = mixed["reward"] == 99.0
    assert own.mean() == pytest.approx(20 / 80, abs=0.01)
    np.testing.assert_array_equal(mixed["reward"][~own], mixed["obs"][~own, 0])
    assert (mixed["obs"][own] == -7.0).all()


def test_a_task_without_context_takes_it_from_the_prior_until_it_has_its_own():
    rng = np.random.default_rng(1)
    contexts = ReplayBuffer(10, {"transition": (3 + 2 + 1 + 3,)})
    rows = _context(contexts, _prior(5), 1, 4, rng, 0)  # (s, a, r, s') with task 1's reward
    np.testing.assert_array_equal(rows[:, 5], -rows[:, 0])
    np.testing.assert_array_equal(rows[:, 6], rows[:, 0] + 1)
    with_features = _context(contexts, _prior(5), 1, 4, rng, 2)  # and the step's components after them
    assert with_features.shape == (4, 9 + 2)
    np.testing.assert_array_equal(with_features[:, -2:], with_features[:, [0, 0]] * [1, 2])
    contexts.add(transition=np.full(9, 5.0))
    assert (_context(contexts, _prior(5), 1, 4, rng, 0) == 5.0).all()
