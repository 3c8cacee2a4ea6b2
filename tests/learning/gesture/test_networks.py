"""The gesture GAN's networks, losses and metrics: shapes, D6.5's wiring, known values, determinism."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from ari_twin.base.errors import ConfigError
from ari_twin.learning.gesture.metrics import PoseAutoencoder, feature_distance, frechet_distance, joint_positions, maej
from ari_twin.learning.gesture.networks import (
    GruDiscriminator,
    GruGenerator,
    StyleEncoder,
    TransformerDiscriminator,
    TransformerGenerator,
    seed_inputs,
)
from ari_twin.learning.gesture.train_gan import NAMED_CONFIGS, GanConfig, build_networks
from ari_twin.learning.gesture.training_data import denormalise

B, L = 3, 7


def _inputs(seed: int = 0):
    g = torch.Generator().manual_seed(seed)
    padding = torch.zeros(B, L, dtype=torch.bool)
    padding[0, 5:] = True
    return torch.randn(B, 4, 27, generator=g), torch.randn(B, L, 384, generator=g), padding


def test_seed_inputs_carry_the_bit_and_the_style():
    seed, style = torch.randn(2, 4, 27), torch.randn(2, 16)
    inputs = seed_inputs(seed, style)
    assert inputs.shape == (2, 34, 44)
    torch.testing.assert_close(inputs[:, :4, :27], seed)
    assert (inputs[:, :4, 27] == 1).all() and (inputs[:, 4:, :28] == 0).all()
    torch.testing.assert_close(inputs[:, 20, 28:], style)


@pytest.mark.parametrize("make", [lambda: GruGenerator(16, 5), lambda: TransformerGenerator(32, 5, layers=2)])
def test_generators_map_34_inputs_to_34_poses_and_ignore_padding(make):
    torch.manual_seed(0)
    generator = make().eval()
    seed, tokens, padding = _inputs()
    style, _, _ = generator.style(torch.tensor([0, 1, 4]), sample=False)
    out = generator(seed, tokens, padding, style)
    assert out.shape == (B, 34, 27) and torch.isfinite(out).all()
    changed = tokens.clone()
    changed[0, 5:] += 100.0  # padded tokens of sample 0 must not matter
    torch.testing.assert_close(generator(seed, changed, padding, style), out)
    other = tokens.clone()
    other[1, 0] += 1.0  # a real token of sample 1 does
    assert not torch.allclose(generator(seed, other, padding, style)[1], out[1])


def test_style_is_reparameterised_from_the_speaker_one_hot():
    encoder = StyleEncoder(4)
    speakers = torch.tensor([2, 2])
    style, mu, _ = encoder(speakers, torch.Generator().manual_seed(1))
    torch.testing.assert_close(mu[0], mu[1])
    assert not torch.allclose(style[0], style[1])  # two draws for the same speaker
    again, _, _ = encoder(speakers, torch.Generator().manual_seed(1))
    torch.testing.assert_close(style, again)
    mean_only, _, _ = encoder(speakers, sample=False)
    torch.testing.assert_close(mean_only, mu)


@pytest.mark.parametrize("make", [lambda: GruDiscriminator(8), lambda: TransformerDiscriminator(16)])
def test_discriminators_give_a_probability_per_sample(make):
    probability = make()(torch.randn(5, 34, 27))
    assert probability.shape == (5,) and ((probability > 0) & (probability < 1)).all()


def test_d65_table_configs_build_with_their_sizes():
    g, d = build_networks(NAMED_CONFIGS["gru3"], speakers=24)
    assert g.gru.num_layers == 4 and g.gru.bidirectional and g.gru.hidden_size == 300
    assert [m.out_features for m in g.head if isinstance(m, torch.nn.Linear)] == [300, 150, 27]
    assert d.gru.num_layers == 4 and d.over_time.in_features == 28
    g, d = build_networks(NAMED_CONFIGS["trans1"], speakers=24)
    assert len(g.decoder.layers) == 6 and g.decoder.layers[0].self_attn.num_heads == 8
    assert g.decoder.layers[0].linear1.out_features == 1024
    assert (
        len(d.blocks.layers) == 5
        and d.blocks.layers[0].self_attn.num_heads == 3
        and d.blocks.layers[0].linear1.out_features == 128
    )
    assert NAMED_CONFIGS["trans2"].lam == 0.5 and NAMED_CONFIGS["yoon2020"].alpha == 500
    with pytest.raises(ConfigError, match="architecture"):
        GanConfig(architecture="lstm", generator_dim=8, discriminator_dim=8, alpha=1, beta=1, gamma=1, lam=1)  # type: ignore[arg-type]
    with pytest.raises(ConfigError, match="even"):
        GanConfig(architecture="gru", generator_dim=9, discriminator_dim=8, alpha=1, beta=1, gamma=1, lam=1)


def test_frechet_distance_known_values():
    rng = np.random.default_rng(0)
    real = rng.normal(size=(4000, 3))
    assert frechet_distance(real, real) == pytest.approx(0.0, abs=1e-9)
    shifted = real + np.array([1.0, 2.0, 0.0])
    assert frechet_distance(real, shifted) == pytest.approx(5.0, abs=1e-6)  # covariances equal: |mu_r - mu_g|^2
    scaled = real * 2.0  # Tr(S + 4S - 2 * 2S) = Tr(S) = 3 for S = I
    assert frechet_distance(real, scaled) == pytest.approx(3.0, rel=0.05)


def test_feature_distance_and_maej_known_values():
    assert feature_distance(np.zeros((2, 4)), np.ones((2, 4))) == 4.0
    rest = np.tile(
        np.array(
            [[0, -1, 0], [0, -1, 0], [0, -1, 0], [-1, 0, 0], [0, 1, 0], [0, 1, 0], [1, 0, 0], [0, 1, 0], [0, 1, 0]],
            float,
        ),
        (1, 34, 1, 1),
    )
    np.testing.assert_allclose(
        joint_positions(rest[0, 0])[6], [-0.22, 0.43, 0.0], atol=1e-12
    )  # 0.69 m below the thorax
    raised = rest.copy()
    raised[:, :, 5] = [0, -1, 0]  # left forearm up: the wrist moves 0.66 m
    assert maej(rest, rest) == 0.0
    assert maej(rest, raised) == pytest.approx(0.66 / 30)  # one of 10 joints, one of 3 coordinates, x 10 / 3


def test_denormalise_restores_unit_bones_and_the_autoencoder_round_trips_shapes():
    mean = np.full(27, 0.1, np.float32)
    directions = denormalise(np.random.default_rng(0).normal(size=(2, 34, 27)), mean)
    np.testing.assert_allclose(np.linalg.norm(directions, axis=-1), 1.0, atol=1e-9)
    model = PoseAutoencoder().eval()
    poses = torch.randn(3, 34, 27)
    assert model(poses).shape == (3, 34, 27) and model.features(poses).shape == (3, 32)
