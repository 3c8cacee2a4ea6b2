"""Synthetic motion for the gesture tests (SYNTHETIC: made here, not recorded): an upright body whose arms
swing between rests."""

from __future__ import annotations

import numpy as np

FPS = 15.0
REST = np.array(
    [[0, -1, 0], [0, -0.9, 0.44], [0, -1, 0.1], [-1, 0, 0], [0, 1, 0], [0, 1, 0], [1, 0, 0], [0, 1, 0], [0, 1, 0]],
    float,
)


def recording(
    seconds_still: float = 2.0, seconds_moving: float = 4.0, period_s: float = 1.0, swing_rad: float = 0.6
) -> np.ndarray:
    """Still, then the right arm swinging forward and back (period `period_s`, up to 2 `swing_rad`) with the left
    mirroring it."""
    still, moving = int(seconds_still * FPS), int(seconds_moving * FPS)
    motion = np.repeat(REST[None], 2 * still + moving, axis=0)
    t = np.arange(moving) / FPS
    angle = swing_rad * (1 - np.cos(2 * np.pi * t / period_s))  # the wrist stops at each end of the swing
    for bones in ((7, 8), (4, 5)):
        for b in bones:
            motion[still : still + moving, b] = np.stack([np.zeros_like(t), np.cos(angle), np.sin(angle)], axis=1)
    return motion / np.linalg.norm(motion, axis=2, keepdims=True)


def synthetic_library():
    """A motion library from two synthetic recordings: large swings and beat-sized ones."""
    from ari_twin.learning.gesture.mocap_units import library_from_directions

    return library_from_directions({"a": recording(), "b": recording(period_s=0.8, swing_rad=0.12)})
