"""What a real camera adds to a clean render: motion blur, sensor noise and JPEG compression.

One `SensorEffects` holds for a whole sequence (one camera, one exposure setting); the noise is drawn
anew every frame from the sequence's generator. Motion blur is a linear kernel (length [px], angle [rad]),
an approximation of the exposure's smear, not a time integral of the scene. Images are uint8 RGB (H, W, 3).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from ari_twin.base.errors import ConfigError


@dataclass(frozen=True)
class SensorEffects:
    """Blur length [px] and angle [rad], Gaussian noise sigma [grey levels of 255], JPEG quality (1..100)."""

    blur_px: float = 0.0
    blur_angle_rad: float = 0.0
    noise_sigma: float = 0.0
    jpeg_quality: int = 95

    def validate(self) -> None:
        """Raise ConfigError naming the bad field."""
        if not 0 <= self.blur_px <= 50:
            raise ConfigError(f"blur_px must be in 0..50, got {self.blur_px}")
        if not 0 <= self.noise_sigma <= 64:
            raise ConfigError(f"noise_sigma must be in 0..64, got {self.noise_sigma}")
        if not 1 <= self.jpeg_quality <= 100:
            raise ConfigError(f"jpeg_quality must be in 1..100, got {self.jpeg_quality}")


def sample_sensor_effects(rng: np.random.Generator) -> SensorEffects:
    """A random sequence's camera: no blur half the time, else 2..9 px at any angle; noise 0..6 grey
    levels; JPEG quality 55..95."""
    blurred = rng.random() < 0.5
    return SensorEffects(
        blur_px=float(rng.uniform(2.0, 9.0)) if blurred else 0.0,
        blur_angle_rad=float(rng.uniform(0.0, np.pi)),
        noise_sigma=float(rng.uniform(0.0, 6.0)),
        jpeg_quality=int(rng.integers(55, 96)),
    )


def blur_kernel(length_px: float, angle_rad: float) -> np.ndarray:
    """A normalised line kernel (k, k), k odd, of the given length and direction; (1, 1) for length < 1."""
    if length_px < 1.0:
        return np.ones((1, 1), np.float32)
    size = int(np.ceil(length_px)) | 1
    kernel = np.zeros((size, size), np.float32)
    centre = size // 2
    half = 0.5 * (length_px - 1.0)
    for s in np.linspace(-half, half, 4 * size):
        x = round(centre + s * np.cos(angle_rad))
        y = round(centre + s * np.sin(angle_rad))
        kernel[y, x] = 1.0
    return kernel / kernel.sum()


def apply_blur_and_noise(image: np.ndarray, effects: SensorEffects, rng: np.random.Generator) -> np.ndarray:
    """The image (H, W, 3) uint8 blurred and with noise added, still uint8."""
    out = image
    if effects.blur_px >= 1.0:
        out = cv2.filter2D(out, -1, blur_kernel(effects.blur_px, effects.blur_angle_rad), borderType=cv2.BORDER_REFLECT)
    if effects.noise_sigma > 0:
        noisy = out.astype(np.float32) + rng.normal(0.0, effects.noise_sigma, out.shape).astype(np.float32)
        out = np.clip(np.rint(noisy), 0, 255).astype(np.uint8)
    return out


def encode_jpeg(image: np.ndarray, quality: int) -> bytes:
    """RGB uint8 (H, W, 3) as JPEG bytes at the given quality."""
    ok, buffer = cv2.imencode(".jpg", cv2.cvtColor(image, cv2.COLOR_RGB2BGR), [cv2.IMWRITE_JPEG_QUALITY, int(quality)])
    if not ok:
        raise ConfigError(f"JPEG encoding failed for an image of shape {image.shape}")
    return buffer.tobytes()


def decode_jpeg(data: bytes) -> np.ndarray:
    """JPEG bytes as RGB uint8 (H, W, 3)."""
    image = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_COLOR)
    if image is None:
        raise ConfigError("not a readable JPEG image")
    return cv2.cvtColor(image, cv2.COLOR_BGR2RGB)
