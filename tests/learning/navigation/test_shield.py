"""The safety shield: it leaves a clear command alone, keeps a policy that drives into a person off them, gets
ARI's base out of a deadlock between standing people when it replaces commands by the dynamic window's best,
and refuses a bad horizon, margin or replacement."""

from __future__ import annotations

import numpy as np
import pytest

from ari_twin.learning.navigation.episode import NavEpisode
from ari_twin.learning.navigation.peers import GoToGoal, dwa_scores, predicted_clearances
from ari_twin.learning.navigation.robots import AriBase, HolonomicRobot
from ari_twin.learning.navigation.scenarios import Scenario
from ari_twin.learning.navigation.shield import SHIELD_RESOLUTION, ShieldedPolicy, shielded_command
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


def test_replacing_by_the_dynamic_windows_best_gets_the_base_past_two_standing_people():
    people = [[0.0, 0.0], [0.4, 1.5]]  # one on the straight line, one just beyond it on the side ARI turns to
    nearest = ShieldedPolicy(GoToGoal(), 2.0, 0.1, "nearest")
    assert _outcome(nearest, AriBase(), _scene(people)) == "timeout"  # the command nearest the policy's: stuck
    assert _outcome(ShieldedPolicy(GoToGoal(), 2.0, 0.1, "dwa"), AriBase(), _scene(people)) == "success"


def test_the_dynamic_window_replacement_is_the_best_scored_clear_command():
    robot = AriBase()
    episode = NavEpisode(_scene([[0.0, 0.0]]), robot, visible=False)  # a person on the straight line
    checked = 0
    while not episode.done:
        state = episode.state()
        command, replaced = shielded_command(GoToGoal().command(state, robot), state, robot, 2.0, 0.1, "dwa")
        window = robot.candidate_commands(state.step_s, SHIELD_RESOLUTION)
        paths, gaps = predicted_clearances(window, 2.0, state, robot)
        if replaced and (gaps >= 0.1).any():
            scores = np.where(gaps >= 0.1, dwa_scores(paths, gaps, state, robot), -np.inf)
            np.testing.assert_allclose(command, window[int(np.argmax(scores))])
            checked += 1
        episode.step(command)
    assert checked > 0 and episode.outcome == "success"


def test_an_unknown_replacement_is_refused():
    with pytest.raises(ValueError, match="shield: replacement must be one of nearest, dwa, got 'brake'"):
        ShieldedPolicy(GoToGoal(), replacement="brake")  # type: ignore[arg-type]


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
