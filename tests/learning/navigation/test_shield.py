"""The safety shield: it leaves a clear command alone, keeps a policy that drives into a person off them, and
refuses a bad horizon or margin."""

from __future__ import annotations

import numpy as np
import pytest

from ari_twin.learning.navigation.episode import NavEpisode
from ari_twin.learning.navigation.peers import GoToGoal
from ari_twin.learning.navigation.robots import AriBase, HolonomicRobot
from ari_twin.learning.navigation.scenarios import Scenario
from ari_twin.learning.navigation.shield import ShieldedPolicy
from ari_twin.sim.people.pedestrians import Pedestrians


def _scene(people_xy) -> Scenario:
    xy = np.array(people_xy, float).reshape(-1, 2)
    return Scenario(
        "test",
        np.array([0.0, -4.0, np.pi / 2]),
        np.array([0.0, 4.0]),
        Pedestrians(xy, xy.copy()),
        (),
        25.0,
        ((-7, -7), (7, 7)),
    )


def _outcome(policy, robot, scene) -> str:
    episode = NavEpisode(scene, robot, visible=False)
    while not episode.done:
        episode.step(policy.command(episode.state(), robot))
    return str(episode.outcome)


@pytest.mark.parametrize("robot", [HolonomicRobot(), AriBase()], ids=["holonomic", "ari"])
def test_the_shield_keeps_a_straight_line_off_a_person_standing_in_the_way(robot):
    assert _outcome(GoToGoal(), robot, _scene([[0.0, 0.0]])) == "collision_human"
    shielded = ShieldedPolicy(GoToGoal())
    assert _outcome(shielded, robot, _scene([[0.0, 0.0]])) in ("success", "timeout")
    assert shielded.interventions > 0


def test_a_clear_command_passes_unchanged():
    robot = HolonomicRobot()
    episode = NavEpisode(_scene([[5.0, 5.0]]), robot, visible=False)
    shielded = ShieldedPolicy(GoToGoal())
    np.testing.assert_array_equal(shielded.command(episode.state(), robot), GoToGoal().command(episode.state(), robot))
    assert shielded.interventions == 0


@pytest.mark.parametrize(("horizon", "margin"), [(0.0, 0.1), (1.0, -0.1), (float("nan"), 0.1)])
def test_bad_shield_settings_are_refused(horizon, margin):
    with pytest.raises(ValueError, match="shield: horizon_s must be > 0 and margin_m >= 0"):
        ShieldedPolicy(GoToGoal(), horizon, margin)


def test_the_benchmark_table_takes_the_committed_checkpoint_bare_and_shielded():
    from ari_twin.learning.experiments.social_nav_bench import CHECKPOINT, make_policy, runs_for
    from ari_twin.learning.navigation.bench import BenchSetting
    from ari_twin.learning.navigation.crowd_env import LearnedNavPolicy

    assert CHECKPOINT.exists()
    assert isinstance(make_policy("sac"), LearnedNavPolicy)
    shielded = make_policy("sac+shield")
    assert isinstance(shielded, ShieldedPolicy) and isinstance(shielded.policy, LearnedNavPolicy)
    assert runs_for("sac", BenchSetting()) and not runs_for("sac+shield", BenchSetting(holonomic=True))
    assert runs_for("orca", BenchSetting(holonomic=True))
