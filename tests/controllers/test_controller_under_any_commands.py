"""ARI's controllers on the physics twin under any command sequence (hypothesis): `step()` never raises,
measured joints stay inside their range (fingers included) and within 1.1x their velocity limits, the
wheels within 1.1x theirs, and the forearms and hands never touch the torso, the head or each other."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from ari_twin.controllers.ari import ARM_GROUP, AriController
from ari_twin.controllers.play_motion import Motion
from ari_twin.controllers.self_collision import _subtree
from ari_twin.models import ari_v1
from ari_twin.sim.robot import load_model
from ari_twin.sim.simulation import Simulation

RANGE_TOLERANCE_RAD = 5e-3  # MuJoCo's soft limit constraints give way (measured up to 2.3e-3; idle 2e-5)
VELOCITY_FACTOR = 1.1
SPECIAL = [np.nan, np.inf, -np.inf, 1e9, -1e9]

number = st.one_of(st.floats(-3.5, 3.5), st.sampled_from(SPECIAL))


def vector(size: int) -> st.SearchStrategy[np.ndarray]:
    return st.lists(number, min_size=size, max_size=size).map(np.array)


edge = st.sampled_from(["lower", "upper"])
command = st.one_of(
    st.tuples(st.just("look"), number, number),
    st.tuples(st.just("turn_head"), number, number),
    st.tuples(st.just("arms"), vector(len(ARM_GROUP)), st.none()),
    st.tuples(st.just("arms_edge"), edge, st.none()),
    st.tuples(st.just("arms_velocity"), vector(len(ARM_GROUP)), st.none()),
    st.tuples(st.just("base"), number, number),
    st.tuples(st.just("motion"), st.lists(vector(len(ARM_GROUP)), min_size=1, max_size=3), st.floats(0.0, 2.0)),
    st.tuples(st.just("none"), st.none(), st.none()),
)


@pytest.fixture(scope="module")
def twin():
    sim = Simulation(load_model(), control_dt_s=0.01)
    return sim, AriController(sim)


def _give(ari: AriController, kind: str, a, b) -> None:
    if kind == "look":
        ari.head.look(a, b)
    elif kind == "turn_head":
        ari.head.move(a, b)
    elif kind == "arms":
        ari.arms.set_position_target(a)
    elif kind == "arms_edge":
        ari.arms.set_position_target(ari.arms.soft_lower if a == "lower" else ari.arms.soft_upper)
    elif kind == "arms_velocity":
        ari.arms.set_velocity_target(a)
    elif kind == "base":
        ari.base.command(a, b)
    elif kind == "motion":
        times = b + np.arange(len(a)) * 0.5
        ari.play(Motion("random", ARM_GROUP, times, np.array(a)))


@settings(
    max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture]
)
@given(st.lists(st.tuples(command, st.integers(1, 150)), min_size=1, max_size=4))
@example([(("arms_edge", "upper", None), 200)])  # both arms across the body: hands meet each other and the torso
@example([(("arms", np.full(len(ARM_GROUP), 1e9), None), 200), (("arms_edge", "lower", None), 100)])
def test_any_command_sequence_is_safe_on_the_physics_twin(twin, sequence):
    sim, ari = twin
    sim.reset()
    ari.reset()
    m, d = sim.model, sim.data
    names = sim.index.arm_head.names
    velocity_limit = np.array([ari_v1.JOINT_LIMITS[n].velocity_rad_s for n in names])
    hand_joints = [j for j in range(m.njnt) if "hand_" in m.joint(j).name]
    ranges = m.jnt_range[hand_joints]
    robot = _subtree(m, sim.index.root_body)
    lower, upper = ari.actuators.limits.lower, ari.actuators.limits.upper
    for (kind, a, b), periods in sequence:
        for _ in range(periods):
            _give(ari, kind, a, b)
            ari.step()
            q, qd = sim.index.arm_head.positions(d), sim.index.arm_head.velocities(d)
            assert np.all(q >= lower - RANGE_TOLERANCE_RAD) and np.all(q <= upper + RANGE_TOLERANCE_RAD)
            assert np.all(np.abs(qd) <= VELOCITY_FACTOR * velocity_limit), dict(zip(names, np.abs(qd) / velocity_limit))
            fingers = d.qpos[m.jnt_qposadr[hand_joints]]
            assert np.all(fingers >= ranges[:, 0] - RANGE_TOLERANCE_RAD)
            assert np.all(fingers <= ranges[:, 1] + RANGE_TOLERANCE_RAD)
            wheels = np.abs(sim.index.wheels.velocities(d))
            assert np.all(wheels <= VELOCITY_FACTOR * ari_v1.WHEEL_VELOCITY_MAX_RAD_S)
            touching = [
                (m.body(m.geom_bodyid[c.geom1]).name, m.body(m.geom_bodyid[c.geom2]).name)
                for c in d.contact[: d.ncon]
                if m.geom_bodyid[c.geom1] in robot and m.geom_bodyid[c.geom2] in robot
            ]
            assert not touching
            assert np.all(np.isfinite(ari.reference))
