"""Dataset plans: splits by scenario and seed, seeded worlds that resolve, ARI clear of the furniture."""

from __future__ import annotations

from collections import Counter

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ari_twin.base.errors import ConfigError
from ari_twin.models.ari_v1 import JOINT_LIMITS
from ari_twin.perception.dataset_plan import MAX_PEOPLE, SPLITS, _overlap, plan_sequence, split_of
from ari_twin.sim.people.crowd import Rectangle
from ari_twin.sim.world import SCENARIOS, footprint_at, max_people


def test_splits_cycle_within_each_scenario_seven_train_one_val_two_test():
    assert [split_of(k) for k in range(6)] == ["test"] * 3 + ["train"] * 3
    assert [split_of(k) for k in range(6, 9)] == ["val"] * 3
    counts = Counter((split_of(k), SCENARIOS[k % 3]) for k in range(300))
    for scenario in SCENARIOS:
        assert [counts[(split, scenario)] for split in SPLITS] == [70, 10, 20]


def test_world_seeds_are_distinct_and_plans_repeat_for_the_same_dataset_seed():
    plans = [plan_sequence(7, k, 5.0) for k in range(150)]
    assert len({p.world.seed for p in plans}) == 150
    assert plan_sequence(7, 42, 5.0) == plans[42]
    assert plan_sequence(8, 42, 5.0).world.seed != plans[42].world.seed
    people = [p.world.num_people for p in plans]
    assert min(people) == 0 and max(people) == MAX_PEOPLE


def test_the_people_range_narrows_the_count_and_is_checked():
    assert {plan_sequence(7, k, 5.0, people=(1, 1)).world.num_people for k in range(30)} == {1}
    counts = [plan_sequence(7, k, 5.0, people=(2, 4)).world.num_people for k in range(60)]
    assert min(counts) == 2 and max(counts) == 4
    for bad in ((2, 1), (-1, 3), (0, MAX_PEOPLE + 1)):
        with pytest.raises(ConfigError, match="people must be LOW,HIGH"):
            plan_sequence(7, 0, 5.0, people=bad)


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), index=st.integers(0, 10_000))
def test_every_plan_resolves_with_ari_and_furniture_inside_the_room_and_apart(seed, index):
    plan = plan_sequence(seed, index, 6.0)
    world = plan.world.resolved()
    assert world.scenario == SCENARIOS[index % 3] and plan.split == split_of(index)
    assert 0 <= world.num_people <= min(MAX_PEOPLE, max_people(world))
    room = np.asarray(world.room_size_m)
    pieces = list(world.furniture or ())
    for k, piece in enumerate(pieces):
        corners = piece.footprint.corners()
        assert np.all((corners > 0) & (corners < room))
        assert not any(_overlap(piece.footprint, other.footprint) for other in pieces[k + 1 :])
        assert not _overlap(footprint_at(world.robot_pose), piece.footprint, 0.3)
    x, y, _ = world.robot_pose
    assert 1.0 <= x <= room[0] - 1.0 and 1.0 <= y <= room[1] - 1.0
    times = [target.t_s for target in plan.head]
    assert times[0] == 0.0 and np.all(np.diff(times) >= 1.5) and times[-1] < 6.0
    pan, tilt = JOINT_LIMITS["head_1_joint"], JOINT_LIMITS["head_2_joint"]
    for target in plan.head:
        assert pan.lower_rad < target.pan_rad < pan.upper_rad and tilt.lower_rad < target.tilt_rad < tilt.upper_rad
    plan.effects.validate()


def test_overlap_sees_crossing_and_separate_rectangles():
    a = Rectangle((0.0, 0.0), (1.0, 0.1), 0.0)
    assert _overlap(a, Rectangle((0.0, 0.0), (1.0, 0.1), np.pi / 2))  # a cross: only the centres are inside
    assert not _overlap(a, Rectangle((0.0, 1.0), (1.0, 0.1), 0.0))
    assert _overlap(a, Rectangle((0.0, 0.5), (1.0, 0.1), 0.0), margin=0.35)


def test_bad_plan_arguments_are_refused():
    with pytest.raises(ConfigError, match="sequence index must be >= 0 and seconds > 0"):
        plan_sequence(0, -1, 5.0)
