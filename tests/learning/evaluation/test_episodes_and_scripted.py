"""Common worlds, episode records and the scripted references: determinism, scoring, behaviour, bad names."""

from __future__ import annotations

import ari_twin  # noqa: F401

# isort: split

import numpy as np
import pytest

from ari_twin.base.errors import ConfigError
from ari_twin.learning.envs import make_ari_env
from ari_twin.learning.envs.reward_families import ConvexTask, sample_mlp_task
from ari_twin.learning.envs.social_nav import go_to_goal
from ari_twin.learning.evaluation.episodes import run_episode, world_seeds
from ari_twin.learning.evaluation.scripted import library, scripted_policy


def test_world_seeds_are_fixed_per_split_and_distinct_across_splits():
    assert world_seeds("evaluation", 5) == world_seeds("evaluation", 5)
    assert world_seeds("evaluation", 3) == world_seeds("evaluation", 5)[:3]
    assert not set(world_seeds("evaluation", 50)) & set(world_seeds("selection", 50))
    assert world_seeds("evaluation", 5, base=1) != world_seeds("evaluation", 5)


def test_an_episode_is_the_same_for_the_same_world_and_leaves_the_training_generator_alone():
    env = make_ari_env("social-nav", episode_steps=30)
    env.reset(seed=123)
    training_state = env.np_random.bit_generator.state
    policy = scripted_policy(env, "random")
    first = run_episode(env, policy, 77)
    assert env.np_random.bit_generator.state == training_state
    second = run_episode(make_ari_env("social-nav", episode_steps=30), policy, 77)
    np.testing.assert_array_equal(first.components, second.components)
    assert first.total == second.total and first.metrics["path_length_m"] == second.metrics["path_length_m"]
    assert not np.array_equal(run_episode(env, policy, 78).components, first.components)


@pytest.mark.parametrize("name", ["gaze", "social-nav"])
def test_an_episode_scored_under_its_own_task_gives_its_return(name):
    env = make_ari_env(name, episode_steps=25, normalised_components=True)
    task = sample_mlp_task(np.random.default_rng(2), len(env.components))
    episode = run_episode(env, scripted_policy(env, "random"), 5, task)
    assert episode.rewards.shape == (25,) and episode.components.shape == (25, len(env.components))
    assert episode.score(task, env.task_input_ranges()) == pytest.approx(episode.total)
    record = episode.to_dict()
    assert record["seed"] == 5 and record["return"] == pytest.approx(episode.total)
    assert set(record["reward_components"]) == set(env.components)


@pytest.mark.parametrize("name", ["gaze", "social-nav"])
def test_every_library_policy_acts_inside_the_action_box(name):
    env = make_ari_env(name, episode_steps=15)
    for policy_name in [*library(env), "random"]:
        policy = scripted_policy(env, policy_name)
        policy.reset(0)
        obs, _ = env.reset(seed=0)
        for _ in range(15):
            action = policy(obs)
            assert action.shape == (2,) and np.isfinite(action).all() and (np.abs(action) <= 1).all(), policy_name
            obs, *_ = env.step(action)


def test_go_to_goal_stop_reaches_the_goal_and_stays():
    env = make_ari_env("social-nav", num_people=0, task=ConvexTask((1.0, 0, 0, 0, 0)))
    episode = run_episode(env, scripted_policy(env, "go-to-goal-stop"), 3)
    assert episode.metrics["success"] == 1.0
    x, y, _ = env.twin.robot_pose()
    assert np.hypot(x - env.goal[0], y - env.goal[1]) < 0.5
    assert abs(env.twin.base_twist().linear_m_s) < 0.05


def test_look_at_goes_to_the_pose_and_holds_still():
    env = make_ari_env("gaze", episode_steps=40)
    episode = run_episode(env, scripted_policy(env, "look-at:0.5,0.1"), 3)
    np.testing.assert_allclose(env.twin.head_angles(), [0.5, 0.1], atol=1e-3)
    assert (episode.components[-10:, 2] == 0.0).all()  # no movement cost once there


def test_track_faces_brings_the_faces_toward_the_image_centre():
    env = make_ari_env("gaze", episode_steps=60)
    policy = scripted_policy(env, "track-faces:1")
    obs, _ = env.reset(seed=4)
    offsets = []
    for _ in range(60):
        obs, *_ = env.step(policy(obs))
        seen = env.view.visible[:, 0]  # noses in view
        if seen.any():
            offsets.append(np.abs(env.view.image_xy[seen, 0]).mean())
    assert len(offsets) > 30 and np.mean(offsets) < 0.5


def test_bad_policy_names_fail_with_one_line():
    env = make_ari_env("gaze")
    for name, message in [("dance", "unknown scripted policy"), ("sweep:x", "numbers"), ("look-at:1", "2 finite")]:
        with pytest.raises(ConfigError, match=message):
            scripted_policy(env, name)
    with pytest.raises(ConfigError, match="unknown"):
        scripted_policy(make_ari_env("social-nav"), "sweep")


def test_navigation_scripts_act_the_same_whichever_frame_the_observation_is_in():
    world, robot = (
        make_ari_env("social-nav", episode_steps=30),
        make_ari_env("social-nav", episode_steps=30, frame="robot"),
    )
    a = run_episode(world, scripted_policy(world, "social-go-to-goal:1"), 9)
    b = run_episode(robot, scripted_policy(robot, "social-go-to-goal:1"), 9)
    np.testing.assert_allclose(a.components, b.components, atol=1e-4)


class _Constant:
    """A policy that always gives the same action (2,)."""

    def __init__(self, action: tuple[float, float]) -> None:
        self.action = np.array(action)

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        return self.action


def test_the_zero_residual_action_drives_as_the_go_to_goal_script():
    plain = make_ari_env("social-nav", episode_steps=40, frame="robot")
    residual = make_ari_env("social-nav", episode_steps=40, frame="robot", residual=True)
    scripted = run_episode(plain, scripted_policy(plain, "go-to-goal-stop:1"), 5)
    corrected = run_episode(residual, _Constant((0.0, 0.0)), 5)
    np.testing.assert_allclose(corrected.components, scripted.components, atol=1e-4)
    assert np.hypot(*(residual.twin.robot_pose()[:2] - (14.0, 5.0))) > 2.0  # it drove off toward the goal


def test_a_residual_that_cancels_the_script_stands_still_and_one_past_the_box_is_clipped():
    env = make_ari_env("social-nav", episode_steps=10, residual=True)
    env.reset(seed=2)
    start = env.twin.robot_pose()
    for _ in range(10):
        env.step(-go_to_goal(env.twin.robot_pose(), env.goal, 1.0))
    np.testing.assert_allclose(env.twin.robot_pose(), start, atol=1e-6)
    plain = make_ari_env("social-nav", episode_steps=10)
    clipped = run_episode(env, _Constant((50.0, 2.0)), 6)  # whatever the script says, the sum clips to (1, 1)
    np.testing.assert_allclose(clipped.components, run_episode(plain, _Constant((1.0, 1.0)), 6).components)


def test_scripted_policies_refuse_a_residual_env():
    with pytest.raises(ConfigError, match="plain actions"):
        scripted_policy(make_ari_env("social-nav", residual=True), "go-to-goal")
