"""The shield sweep: its choice rule on known grids, the paired comparison on known episodes, and a bad
config refused before any episode runs."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from ari_twin.learning.experiments.shield_sweep import ShieldSweepConfig, choose, choose_replacement, paired_with


def _row(horizon, margin, success, collision, time_s):
    return {
        "horizon_s": horizon,
        "margin_m": margin,
        "success_rate": success,
        "collision_rate": collision,
        "time_to_goal_s": time_s,
    }


def test_the_most_successful_setting_within_the_time_target_is_chosen():
    grid = [
        _row(0.5, 0.0, 0.90, 0.09, 11.5),
        _row(1.0, 0.1, 0.95, 0.04, 12.2),
        _row(2.0, 0.1, 0.99, 0.01, 12.9),  # the most successful, but over the target
        _row(1.5, 0.1, 0.95, 0.03, 12.25),  # as successful as (1, 0.1), fewer collisions
    ]
    assert (choose(grid, 12.3)["horizon_s"], choose(grid, 12.3)["margin_m"]) == (1.5, 0.1)
    assert choose(grid, 13.0)["horizon_s"] == 2.0


def test_ties_in_success_and_collisions_go_to_the_faster_and_no_setting_in_time_to_the_fastest():
    grid = [_row(1.0, 0.0, 0.95, 0.05, 12.0), _row(1.0, 0.1, 0.95, 0.05, 11.8), _row(2.0, 0.0, 1.0, 0.0, math.nan)]
    assert choose(grid, 12.3)["margin_m"] == 0.1
    assert choose(grid, 10.0)["margin_m"] == 0.1  # nothing in time: the fastest (a setting that never arrives is not)


def _replacement(name, success, collision, time_s):
    return {"replacement": name, "success_rate": success, "collision_rate": collision, "time_to_goal_s": time_s}


def test_another_replacement_is_chosen_only_when_more_successful_within_both_targets():
    first = _replacement("nearest", 0.95, 0.03, 11.8)
    assert choose_replacement([first, _replacement("dwa", 0.97, 0.03, 12.1)], 12.3) == "dwa"
    assert choose_replacement([first, _replacement("dwa", 0.97, 0.03, 12.4)], 12.3) == "nearest"  # too slow
    assert choose_replacement([first, _replacement("dwa", 0.97, 0.06, 12.1)], 12.3) == "nearest"  # collides more
    assert choose_replacement([first, _replacement("dwa", 0.95, 0.01, 11.0)], 12.3) == "nearest"  # no more successful


def _bench(outcomes, durations):
    return {"per_episode": [{"outcome": o, "duration_s": d} for o, d in zip(outcomes, durations)]}


def test_the_pairing_tests_success_on_every_episode_and_time_where_both_arrive():
    a = _bench(["success", "success", "success", "collision_human"], [10.0, 11.0, 12.0, 3.0])
    b = _bench(["success", "success", "timeout", "success"], [11.0, 13.0, 25.0, 14.0])
    paired = paired_with(a, b)
    assert paired["success"]["difference"] == pytest.approx(0.0)  # one won by each
    assert paired["time_to_goal_s"]["n"] == 2
    assert paired["time_to_goal_s"]["mean_difference"] == pytest.approx(-1.5)  # (10 - 11 + 11 - 13) / 2


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"policy": "nowhere.pt"}, "policy: nowhere.pt not found"),
        ({"horizons": ()}, "horizons"),
        ({"horizons": (1.0, 0.0)}, "horizons"),
        ({"margins": (-0.1,)}, "margins"),
        ({"sweep_episodes": 0}, "sweep_, replacement_ and test_episodes"),
        ({"sweep_seed": 0}, "sweep_seed: 0 and 1 are the test's and validation's seeds"),
        ({"replacement_seed": 1}, "replacement_seed: 0 and 1"),
        ({"replacements": ("nearest", "brake")}, "replacements"),
        ({"replacement_episodes": 0}, "replacement_"),
    ],
)
def test_a_bad_sweep_config_is_refused_with_its_field(tmp_path: Path, change, message):
    policy = tmp_path / "nav.pt"
    policy.write_bytes(b"")
    with pytest.raises(ValueError, match=message):
        ShieldSweepConfig(**{"policy": str(policy), **change}).validate()
    ShieldSweepConfig(policy=str(policy)).validate()
