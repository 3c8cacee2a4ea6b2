"""Sensor effects: line blur kernels, noise of the asked sigma, JPEG round trips, valid ranges."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from ari_twin.base.errors import ConfigError
from ari_twin.perception.sensor_effects import (
    SensorEffects,
    apply_blur_and_noise,
    blur_kernel,
    decode_jpeg,
    encode_jpeg,
    sample_sensor_effects,
)


def test_a_horizontal_blur_kernel_is_one_normalised_row():
    kernel = blur_kernel(5.0, 0.0)
    assert kernel.shape == (5, 5) and kernel.sum() == pytest.approx(1.0)
    np.testing.assert_allclose(kernel[2], 0.2)
    assert kernel[[0, 1, 3, 4]].sum() == 0
    vertical = blur_kernel(5.0, np.pi / 2)
    np.testing.assert_allclose(vertical[:, 2], 0.2, atol=1e-7)
    assert blur_kernel(0.5, 1.0).tolist() == [[1.0]]


def test_blur_spreads_a_bright_pixel_along_its_direction_and_keeps_its_energy():
    image = np.zeros((21, 21, 3), np.uint8)
    image[10, 10] = 250
    blurred = apply_blur_and_noise(image, SensorEffects(blur_px=5.0, blur_angle_rad=0.0), np.random.default_rng(0))
    np.testing.assert_array_equal(blurred[10, 8:13, 0], [50] * 5)
    assert blurred[:, :, 0].sum() == 250 and blurred[9].sum() == 0


def test_noise_has_the_asked_sigma_and_no_effects_change_nothing():
    image = np.full((200, 200, 3), 128, np.uint8)
    rng = np.random.default_rng(0)
    assert apply_blur_and_noise(image, SensorEffects(), rng) is image
    noisy = apply_blur_and_noise(image, SensorEffects(noise_sigma=5.0), rng)
    assert noisy.dtype == np.uint8 and abs(noisy.astype(float).std() - 5.0) < 0.1
    again = apply_blur_and_noise(image, SensorEffects(noise_sigma=5.0), np.random.default_rng(0))
    np.testing.assert_array_equal(noisy, again)


def test_jpeg_round_trip_loses_more_at_lower_quality():
    y, x = np.mgrid[0:64, 0:96]
    smooth = np.stack([2 * x, 3 * y, 100 + 60 * np.sin(x / 9.0) * np.cos(y / 7.0)], axis=-1).astype(np.uint8)
    errors = []
    for quality in (95, 30):
        back = decode_jpeg(encode_jpeg(smooth, quality))
        assert back.shape == smooth.shape
        errors.append(np.abs(back.astype(float) - smooth).mean())
    assert errors[0] < 3.0 and errors[1] > errors[0]
    with pytest.raises(ConfigError, match="not a readable JPEG"):
        decode_jpeg(b"not a jpeg")


def test_sampled_effects_are_valid_and_seeded():
    drawn = [sample_sensor_effects(np.random.default_rng(seed)) for seed in range(50)]
    for effects in drawn:
        effects.validate()
    assert 10 < sum(e.blur_px > 0 for e in drawn) < 40
    assert drawn[7] == sample_sensor_effects(np.random.default_rng(7))


@pytest.mark.parametrize(
    ("effects", "message"),
    [
        (SensorEffects(blur_px=-1.0), "blur_px"),
        (SensorEffects(noise_sigma=100.0), "noise_sigma"),
        (SensorEffects(jpeg_quality=0), "jpeg_quality"),
    ],
)
def test_out_of_range_effects_are_refused(effects, message):
    with pytest.raises(ConfigError, match=message):
        effects.validate()


@given(
    blur=st.floats(0.0, 12.0),
    angle=st.floats(0.0, 2 * np.pi),
    sigma=st.floats(0.0, 20.0),
    seed=st.integers(0, 1000),
)
def test_any_effects_keep_shape_and_dtype(blur, angle, sigma, seed):
    image = np.random.default_rng(seed).integers(0, 256, (9, 13, 3), dtype=np.uint8)
    out = apply_blur_and_noise(image, SensorEffects(blur, angle, sigma), np.random.default_rng(seed))
    assert out.shape == image.shape and out.dtype == np.uint8
