"""The rollout planner: corrections, never below its base on a world, leaves the real world alone, errors."""

from __future__ import annotations

import numpy as np
import pytest

from ari_twin.base.errors import ConfigError
from ari_twin.cli.policy_runs import PolicyRun, score
from ari_twin.learning.envs.reward_families import parse_task_spec
from ari_twin.learning.evaluation.episodes import run_episode, world_seeds
from ari_twin.learning.evaluation.planner import (
    BASE_CANDIDATE,
    RolloutPlanner,
    corrected,
    forget_intentions,
    forget_later_choices,
)
from ari_twin.learning.evaluation.policies import reference_policy
from ari_twin.learning.experiments.families import FAMILIES

FAMILY = "nav-convex-robot-frame"
STEPS = 24


def short_env(family: str = FAMILY):
    return FAMILIES[family].make_env(task=parse_task_spec("convex-seed:0", 5), episode_steps=STEPS)


def go_to_goal(env):
    return reference_policy(env, "go-to-goal-stop:1", FAMILY)


def test_a_candidate_turns_and_scales_the_base_action_within_the_action_box():
    np.testing.assert_allclose(corrected(np.array([0.2, 0.8]), (0.5, 0.5)), [0.7, 0.4])
    np.testing.assert_allclose(corrected(np.array([0.8, -0.6]), (0.5, 2.0)), [1.0, -1.0])
    np.testing.assert_array_equal(corrected(np.array([0.3, 0.9]), BASE_CANDIDATE), [0.3, 0.9])


def test_with_the_base_alone_the_planner_is_the_base_and_its_copies_leave_the_world_as_it_was():
    env = short_env()
    world = world_seeds("evaluation", 1, base=3)[0]
    planned = run_episode(env, RolloutPlanner(env, go_to_goal(env), [BASE_CANDIDATE], replan_every=4), world)
    plain = run_episode(env, go_to_goal(env), world)
    np.testing.assert_array_equal(planned.rewards, plain.rewards)


def test_the_planner_never_scores_below_its_base_and_is_deterministic():
    env = short_env()
    gains = []
    for world in world_seeds("evaluation", 2, base=3):
        planner = RolloutPlanner(env, go_to_goal(env), [(0.0, 0.0), (0.5, 1.0)], replan_every=6)
        planned = run_episode(env, planner, world).total
        assert run_episode(env, planner, world).total == planned  # same world, same plan
        gains.append(planned - run_episode(env, go_to_goal(env), world).total)
    assert min(gains) >= -1e-9, gains
    assert max(gains) > 0, "two candidates beside the base should find something better in one of two worlds"


def test_the_planner_refuses_other_envs_and_bad_candidates():
    with pytest.raises(ConfigError, match="not residual actions"):
        RolloutPlanner(short_env("nav-convex-residual"), lambda obs: np.zeros(2))
    with pytest.raises(ConfigError, match="not AriGazeEnv"):
        RolloutPlanner(FAMILIES["gaze-convex"].make_env(), lambda obs: np.zeros(2))
    env = short_env()
    with pytest.raises(ConfigError, match="finite"):
        RolloutPlanner(env, go_to_goal(env), [(0.0, float("nan"))])
    with pytest.raises(ConfigError, match="replan_every must be >= 1"):
        RolloutPlanner(env, go_to_goal(env), replan_every=0)


def test_run_policy_scores_the_planner_on_its_worlds_above_the_best_fixed_script():
    runs = {
        name: PolicyRun(env="social-nav", scripted=name, family=FAMILY, seed=5, episode_steps=12)
        for name in ("planner", "best-fixed")
    }
    returns = {name: [e["return"] for e in score(run, 2)["episodes"]] for name, run in runs.items()}
    assert (np.array(returns["planner"]) >= np.array(returns["best-fixed"]) - 1e-9).all()
    with pytest.raises(ConfigError, match="not AriGazeEnv"):
        score(PolicyRun(env="gaze", scripted="planner", episode_steps=4), 1)


def test_constant_velocity_foresight_puts_each_goal_ahead_of_the_person_inside_the_room():
    env = short_env()
    env.reset(seed=3)
    crowd = env.twin.crowd
    crowd.position[:2] = [[5.0, 5.0], [3.0, 3.0]]
    crowd.velocity[:2] = [[1.0, 0.0], [0.0, 0.0]]  # walking along +x; standing, facing +y
    crowd.heading[:2] = [0.0, np.pi / 2]
    rng = np.random.default_rng(1)
    forget_intentions(crowd, rng)
    np.testing.assert_allclose(crowd.goal[:2], [[15.0 - 0.6, 5.0], [3.0, 10.0 - 0.6]])
    assert crowd.rng is rng


def test_current_goals_foresight_keeps_the_goals_and_forgets_only_the_crowds_later_draws():
    env = short_env()
    env.reset(seed=3)
    crowd = env.twin.crowd
    goals, rng = crowd.goal.copy(), np.random.default_rng(1)
    forget_later_choices(crowd, rng)
    np.testing.assert_array_equal(crowd.goal, goals)
    assert crowd.rng is rng


@pytest.mark.parametrize("foresight", ["constant-velocity", "current-goals"])
def test_a_planner_without_foresight_plans_only_on_its_copies_and_the_same_way_each_time(foresight):
    env = short_env()
    world = world_seeds("evaluation", 1, base=3)[0]
    alone = RolloutPlanner(env, go_to_goal(env), [BASE_CANDIDATE], replan_every=4, foresight=foresight)
    np.testing.assert_array_equal(
        run_episode(env, alone, world).rewards, run_episode(env, go_to_goal(env), world).rewards
    )
    planner = RolloutPlanner(env, go_to_goal(env), [(0.0, 0.0)], replan_every=6, foresight=foresight)
    assert run_episode(env, planner, world).total == run_episode(env, planner, world).total
    with pytest.raises(ConfigError, match="foresight must be"):
        RolloutPlanner(env, go_to_goal(env), foresight="psychic")  # type: ignore[arg-type]


def test_sampled_futures_are_averaged_with_one_stream_per_sample_shared_by_the_candidates():
    env = short_env()
    obs, _ = env.reset(seed=world_seeds("evaluation", 1, base=3)[0])
    one = RolloutPlanner(env, go_to_goal(env), replan_every=4, foresight="current-goals")
    three = RolloutPlanner(env, go_to_goal(env), replan_every=4, foresight="current-goals", samples=3)
    draws = [three.sampled_return(obs, (0.5, 1.0), k) for k in range(3)]
    assert three.rollout_return(obs, (0.5, 1.0)) == pytest.approx(np.mean(draws))
    assert draws[0] == one.rollout_return(obs, (0.5, 1.0))  # sample 0 is the one-sample planner's future
    assert len(set(draws)) > 1, "three streams of later choices should not all give the same return"
    with pytest.raises(ConfigError, match="samples must be >= 1, and 1 when clairvoyant"):
        RolloutPlanner(env, go_to_goal(env), samples=2)
    with pytest.raises(ConfigError, match="samples must be >= 1"):
        RolloutPlanner(env, go_to_goal(env), foresight="current-goals", samples=0)
