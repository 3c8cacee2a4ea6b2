"""Speaker styles of the synthetic corpus: how one person gestures, drawn from a seed.

A style sets stroke amplitude, handedness, how often both hands beat, tempo (how fast strokes run),
speaking rate, how often content words get a beat, the rest pose, where in front of the body beats
happen, an idiosyncratic gesture (one motion unit the speaker repeats) and its rate, and body sway.
The ranges are our choices, wide enough that speakers differ visibly; they are not measured.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

RestPose = Literal["hanging", "clasped", "low_front"]
REST_TARGETS_M = {  # right-arm shoulder-to-wrist vectors in the torso frame [m]; None: the recorded rest
    "hanging": None,
    "clasped": (-0.13, 0.45, 0.25),
    "low_front": (-0.02, 0.56, 0.22),
}


@dataclass(frozen=True)
class SpeakerStyle:
    """How one speaker gestures (see the module docstring); times and lengths in s and m."""

    amplitude: float
    right_handed: float
    both_hands: float
    tempo: float
    seconds_per_word: float
    gesture_rate: float
    rest_pose: RestPose
    beat_home_m: tuple[float, float, float]
    signature_unit: int
    signature_rate: float
    sway_rad: float


def sample_speakers(count: int, unit_count: int, seed: int) -> tuple[SpeakerStyle, ...]:
    """`count` speaker styles from `seed`; signature units index a library of `unit_count` units."""
    if count < 1 or unit_count < 1:
        raise ValueError(f"need at least one speaker and one unit; got {count} speakers, {unit_count} units")
    rng = np.random.default_rng(np.random.SeedSequence([seed, 0x5BEA]))
    rests: tuple[RestPose, ...] = ("hanging", "clasped", "low_front")
    styles = []
    for k in range(count):
        styles.append(
            SpeakerStyle(
                amplitude=float(rng.uniform(0.6, 1.5)),
                right_handed=float(rng.choice([0.15, 0.5, 0.8, 0.95])),
                both_hands=float(rng.uniform(0.05, 0.4)),
                tempo=float(rng.uniform(0.8, 1.25)),
                seconds_per_word=float(0.33 * rng.uniform(0.85, 1.2)),  # around the world's 0.33 s a word
                gesture_rate=float(rng.uniform(0.25, 0.75)),
                rest_pose=rests[k % len(rests)],
                beat_home_m=(
                    float(rng.uniform(-0.1, 0.15)),
                    float(rng.uniform(0.3, 0.48)),
                    float(rng.uniform(0.22, 0.4)),
                ),
                signature_unit=int(rng.integers(unit_count)),
                signature_rate=float(rng.uniform(0.05, 0.3)),
                sway_rad=float(rng.uniform(0.01, 0.05)),
            )
        )
    return tuple(styles)
