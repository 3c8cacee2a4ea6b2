"""How a room looks: floor, wall and ceiling materials and the lights, fixed or drawn for domain randomisation.

`RoomLook()` is the twin's default room (a beige checker floor, off-white walls, a key light and two
ceiling lights). `sample_room_look(rng)` draws a new one for perception data: floor pattern and colours,
wall and ceiling colours, 1..4 lights with random direction and intensity. Colours are RGB in [0, 1].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ari_twin.base.errors import ConfigError

FLOOR_PATTERNS = ("checker", "gradient", "flat")  # MuJoCo's builtin 2-D textures
Rgb = tuple[float, float, float]


@dataclass(frozen=True)
class Light:
    """One light: directional (at infinity) or a spot under the ceiling at (x, y) as fractions of the room."""

    directional: bool
    direction: tuple[float, float, float]  # unnormalised, pointing down (z < 0)
    diffuse: float  # intensity, grey level in [0, 1]
    at: tuple[float, float] = (0.5, 0.5)  # fractions of (Lx, Ly); spots only
    shadows: bool = False


@dataclass(frozen=True)
class RoomLook:
    """Materials and lights of a room (defaults: the twin's standard room)."""

    floor_pattern: str = "checker"
    floor_colours: tuple[Rgb, Rgb] = ((0.72, 0.66, 0.58), (0.66, 0.6, 0.52))
    floor_mark: Rgb = (0.5, 0.46, 0.4)  # the checker's edge lines
    floor_tile_m: float = 1.0  # one texture repeat per this many metres
    wall: Rgb = (0.9, 0.9, 0.86)
    ceiling: Rgb = (0.95, 0.95, 0.95)
    ambient: float = 0.3  # the headlight's ambient grey level
    lights: tuple[Light, ...] = (
        Light(True, (0.3, 0.2, -1.0), 0.5, shadows=True),
        Light(False, (0.0, 0.0, -1.0), 0.3, at=(1 / 3, 0.5)),
        Light(False, (0.0, 0.0, -1.0), 0.3, at=(2 / 3, 0.5)),
    )

    def validate(self) -> None:
        """Raise ConfigError naming the first bad field."""
        if self.floor_pattern not in FLOOR_PATTERNS:
            raise ConfigError(f"floor_pattern '{self.floor_pattern}' unknown; valid: {', '.join(FLOOR_PATTERNS)}")
        colours = {
            "floor_colours": np.array(self.floor_colours),
            "floor_mark": self.floor_mark,
            "wall": self.wall,
            "ceiling": self.ceiling,
        }
        for name, value in colours.items():
            if not np.all((np.asarray(value) >= 0) & (np.asarray(value) <= 1)):
                raise ConfigError(f"room look {name} must be RGB in [0, 1], got {value}")
        if not self.floor_tile_m > 0:
            raise ConfigError(f"floor_tile_m must be > 0, got {self.floor_tile_m}")
        if not self.lights:
            raise ConfigError("a room look needs at least one light")
        for k, light in enumerate(self.lights):
            if not light.direction[2] < 0 or not 0 <= light.diffuse <= 1:
                raise ConfigError(f"light {k} must point down (z < 0) with diffuse in [0, 1], got {light}")


def sample_room_look(rng: np.random.Generator) -> RoomLook:
    """A random room: floor pattern and colours, wall and ceiling colours, ambient light, 1..4 lights
    (the first directional and shadow-casting, the others spots), each with its own direction and intensity."""
    base = rng.uniform(0.15, 0.85, 3)
    contrast = rng.uniform(0.02, 0.25)
    second = np.clip(base - contrast * rng.choice([-1.0, 1.0]), 0.0, 1.0)
    count = int(rng.integers(1, 5))
    lights = [
        Light(
            directional=k == 0,
            direction=(float(rng.uniform(-0.6, 0.6)), float(rng.uniform(-0.6, 0.6)), -1.0),
            diffuse=float(rng.uniform(0.2, 0.7) if k == 0 else rng.uniform(0.1, 0.45)),
            at=(float(rng.uniform(0.15, 0.85)), float(rng.uniform(0.15, 0.85))),
            shadows=k == 0,
        )
        for k in range(count)
    ]
    return RoomLook(
        floor_pattern=str(rng.choice(FLOOR_PATTERNS)),
        floor_colours=(_rgb(base), _rgb(second)),
        floor_mark=_rgb(0.75 * second),
        floor_tile_m=float(rng.uniform(0.4, 2.0)),
        wall=_rgb(rng.uniform(0.45, 0.95, 3)),
        ceiling=_rgb(rng.uniform(0.7, 1.0, 3)),
        ambient=float(rng.uniform(0.15, 0.4)),
        lights=tuple(lights),
    )


def _rgb(values: np.ndarray) -> Rgb:
    return (round(float(values[0]), 4), round(float(values[1]), 4), round(float(values[2]), 4))
