"""Room looks: the default is the twin's standard room; sampled looks are valid, seeded and built into the model."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from ari_twin.base.errors import ConfigError
from ari_twin.sim.room_look import Light, RoomLook, sample_room_look
from ari_twin.sim.world import WorldConfig, build_world_mjcf


def _model(look: RoomLook) -> mujoco.MjModel:
    arena = build_world_mjcf(WorldConfig(look=look).resolved(), [])
    return mujoco.MjModel.from_xml_string(arena.to_xml_string(), arena.get_assets())


def test_default_room_has_a_shadow_casting_key_light_and_two_ceiling_spots():
    model = _model(RoomLook())
    assert model.nlight == 3
    assert model.light_castshadow.tolist() == [1, 0, 0]
    np.testing.assert_allclose(model.light_diffuse[:, 0], [0.5, 0.3, 0.3])
    np.testing.assert_allclose(model.light_pos[1:, :2], [[5.0, 5.0], [10.0, 5.0]])  # a third and two thirds of 15 m
    np.testing.assert_allclose(model.mat_rgba[model.material("wall").id], [0.9, 0.9, 0.86, 1.0], atol=1e-6)


def test_sampled_looks_are_seeded_valid_and_reach_the_model():
    looks = [sample_room_look(np.random.default_rng(seed)) for seed in range(20)]
    assert sample_room_look(np.random.default_rng(3)) == looks[3]
    assert len({look.wall for look in looks}) == 20 and {len(look.lights) for look in looks} == {1, 2, 3, 4}
    assert {look.floor_pattern for look in looks} == {"checker", "gradient", "flat"}
    for look in looks[:4]:
        look.validate()
        model = _model(look)
        assert model.nlight == len(look.lights)
        np.testing.assert_allclose(model.mat_rgba[model.material("wall").id, :3], look.wall, atol=1e-6)
        np.testing.assert_allclose(model.vis.headlight.ambient, [look.ambient] * 3, atol=1e-6)


@pytest.mark.parametrize(
    ("look", "message"),
    [
        (RoomLook(floor_pattern="marble"), "floor_pattern 'marble' unknown"),
        (RoomLook(wall=(1.2, 0.5, 0.5)), "wall must be RGB in"),
        (RoomLook(floor_tile_m=0.0), "floor_tile_m must be > 0"),
        (RoomLook(lights=()), "at least one light"),
        (RoomLook(lights=(Light(True, (0.0, 0.0, 1.0), 0.5),)), "light 0 must point down"),
    ],
)
def test_bad_looks_are_refused_when_the_world_is_resolved(look, message):
    with pytest.raises(ConfigError, match=message):
        WorldConfig(look=look).resolved()
