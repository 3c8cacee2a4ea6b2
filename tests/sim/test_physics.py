"""Physics that holds: standing still, stepping every scene under noise, loud divergence."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from ari_twin.base.errors import ConfigError, ModelError, SimulationDivergedError
from ari_twin.controllers.ari import AriController
from ari_twin.models import ARI_MJCF_DIR
from ari_twin.sim.robot import load_model
from ari_twin.sim.simulation import Simulation, control_substeps


def test_idle_robot_holds_still_for_10_s(sim):
    controller = AriController(sim)
    x0, y0, yaw0 = sim.index.base_pose(sim.data)
    tilt0 = sim.data.xmat[sim.index.root_body].reshape(3, 3)[:, 2].copy()
    q0 = sim.index.arm_head.positions(sim.data)
    for _ in range(1000):
        controller.step()
    x, y, yaw = sim.index.base_pose(sim.data)
    assert np.hypot(x - x0, y - y0) < 1e-3
    assert np.degrees(abs(yaw - yaw0)) < 0.1
    tilt = sim.data.xmat[sim.index.root_body].reshape(3, 3)[:, 2]
    assert np.degrees(np.arccos(np.clip(tilt @ tilt0, -1, 1))) < 0.1
    assert np.abs(sim.index.arm_head.positions(sim.data) - q0).max() < 0.01


@pytest.mark.parametrize("scene", sorted(p.name for p in ARI_MJCF_DIR.glob("*.xml")))
def test_every_scene_steps_1_s_under_control_noise_without_warnings(scene):
    model = load_model(ARI_MJCF_DIR / scene)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    rng = np.random.default_rng(3)
    low, high = model.actuator_ctrlrange.T
    for step in range(int(1.0 / model.opt.timestep)):
        if step % 10 == 0:
            data.ctrl[:] = rng.uniform(low, high)
        mujoco.mj_step(model, data)
    assert [w.number for w in data.warning] == [0] * len(data.warning)
    assert np.isfinite(data.qpos).all()


def test_divergence_raises_naming_the_warning_and_keeps_the_state(sim):
    sim.data.qpos[sim.index.arm_head.qpos_adr[0]] = np.nan
    with pytest.raises(SimulationDivergedError, match="mjWARN_BADQPOS"):
        sim.step_control_period()
    assert np.isnan(sim.data.qpos[sim.index.arm_head.qpos_adr[0]])  # not silently reset


def test_control_period_must_be_a_whole_multiple_of_the_physics_step():
    assert control_substeps(0.002, 0.01) == 5
    with pytest.raises(ConfigError, match="whole multiple"):
        control_substeps(0.002, 0.003)
    with pytest.raises(ConfigError, match="positive"):
        control_substeps(0.002, 0.0)


def test_simulation_rejects_bad_control_period(scene_model):
    with pytest.raises(ConfigError, match=r"0\.0025"):
        Simulation(scene_model, control_dt_s=0.0025)


def test_missing_or_broken_model_files_fail_clearly(tmp_path):
    with pytest.raises(ModelError, match="not found"):
        load_model(tmp_path / "nope.xml")
    broken = tmp_path / "broken.xml"
    broken.write_text("<mujoco><worldbody><body><joint type='nonsense'/></body></worldbody></mujoco>")
    with pytest.raises(ModelError, match="does not compile"):
        load_model(broken)
