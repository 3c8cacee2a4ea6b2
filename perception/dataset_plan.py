"""What a perception dataset holds: its sequences, their splits and each one's randomised world.

Sequence k of a dataset with seed K plays scenario SCENARIOS[k % 3] in a world drawn from
SeedSequence([K, k]): room look (`sim.room_look`), furniture moved, turned or left out, 0..12 people
(looks from the world's seed: clothing, skin, hair, height, build), their walking speeds, ARI's
position, yaw (towards the room, within 1 rad) and head-pose schedule, and the camera's sensor
effects (the people's count can be narrowed, e.g. to exactly one for single-person pose). Splits go by
scenario and seed: within each scenario the sequences cycle through SPLIT_CYCLE
(7 train : 1 validation : 2 test), so every split holds every scenario and no world seed is shared
between splits.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ari_twin.base.errors import ConfigError
from ari_twin.models.ari_v1 import JOINT_LIMITS
from ari_twin.perception.sensor_effects import SensorEffects, sample_sensor_effects
from ari_twin.sim.people.crowd import CrowdParameters, Rectangle
from ari_twin.sim.room_look import sample_room_look
from ari_twin.sim.world import (
    SCENARIOS,
    FurniturePiece,
    WorldConfig,
    footprint_at,
    max_people,
    scenario_furniture,
)

SPLITS = ("train", "val", "test")
# Position j of a scenario's sequences goes to SPLIT_CYCLE[j % 10]: the first of each scenario is a test one.
SPLIT_CYCLE = ("test", "train", "val", "train", "train", "train", "test", "train", "train", "train")
CAMERAS = ("fisheye", "head")
MAX_PEOPLE = 12
FACING_SPREAD_RAD = 1.0  # ARI faces the room centre within this
HEAD_HOLD_S = (1.5, 4.0)  # ARI's head holds each random target this long [s]


@dataclass(frozen=True)
class HeadTarget:
    """From time t_s [s] on, ARI's head looks at (pan, tilt) [rad]."""

    t_s: float
    pan_rad: float
    tilt_rad: float


@dataclass(frozen=True)
class SequencePlan:
    """One world of a dataset, rendered by every camera of the dataset."""

    index: int
    split: str
    world: WorldConfig
    head: tuple[HeadTarget, ...]
    effects: SensorEffects
    effects_seed: int  # the per-frame noise generator's seed

    def name(self, camera: str) -> str:
        """MOTChallenge sequence name, e.g. 'ari-0003-reception-fisheye'."""
        return f"ari-{self.index:04d}-{self.world.scenario}-{camera}"


def split_of(index: int) -> str:
    """The split of sequence `index` (scenario index % 3, position index // 3 within the scenario)."""
    return SPLIT_CYCLE[(index // len(SCENARIOS)) % len(SPLIT_CYCLE)]


def plan_sequence(
    dataset_seed: int, index: int, seconds: float, people: tuple[int, int] = (0, MAX_PEOPLE)
) -> SequencePlan:
    """Sequence `index` of the dataset with seed `dataset_seed`: its split and randomised world, with a number of
    people drawn from `people` (lowest, highest; at most what the room holds)."""
    if index < 0 or seconds <= 0:
        raise ConfigError(f"sequence index must be >= 0 and seconds > 0, got {index} and {seconds}")
    check_people_range(people)
    rng = np.random.default_rng(np.random.SeedSequence([dataset_seed, index]))
    scenario = SCENARIOS[index % len(SCENARIOS)]
    base = WorldConfig(scenario=scenario).resolved()  # type: ignore[arg-type]
    room = base.room_size_m
    assert room is not None
    furniture = _moved_furniture(scenario_furniture(scenario, room), room, rng)
    robot = _robot_pose(room, furniture, rng)
    slow = float(rng.uniform(0.5, 1.1))
    behaviour = CrowdParameters(desired_speed_m_s=(slow, slow + float(rng.uniform(0.1, 0.6))))
    world = WorldConfig(
        scenario=scenario,  # type: ignore[arg-type]
        room_size_m=room,
        robot_pose=robot,
        furniture=furniture,
        behaviour=behaviour,
        look=sample_room_look(rng),
        seed=int(rng.integers(2**32)),
        groups=int(rng.integers(0, 3)),
    )
    capacity = min(people[1], max_people(world.resolved()))
    if capacity < people[0]:
        raise ConfigError(f"sequence {index}: its {scenario} room holds {capacity} people, fewer than {people[0]}")
    world = WorldConfig(**{**world.__dict__, "num_people": int(rng.integers(people[0], capacity + 1))})
    return SequencePlan(
        index=index,
        split=split_of(index),
        world=world,
        head=_head_schedule(seconds, rng),
        effects=sample_sensor_effects(rng),
        effects_seed=int(rng.integers(2**32)),
    )


def check_people_range(people: tuple[int, int]) -> None:
    """ConfigError unless 0 <= lowest <= highest <= MAX_PEOPLE."""
    if len(people) != 2 or not 0 <= people[0] <= people[1] <= MAX_PEOPLE:
        raise ConfigError(f"people must be LOW,HIGH with 0 <= LOW <= HIGH <= {MAX_PEOPLE}, got {tuple(people)}")


def _moved_furniture(
    pieces: tuple[FurniturePiece, ...], room: tuple[float, float], rng: np.random.Generator
) -> tuple[FurniturePiece, ...]:
    """Each piece kept with probability 0.8, shifted up to 0.6 m and turned up to 0.3 rad, inside the room
    and clear of the pieces already kept."""
    kept: list[FurniturePiece] = []
    for piece in pieces:
        if rng.random() < 0.2:
            continue
        moved = FurniturePiece(
            piece.kind,
            (float(piece.centre[0] + rng.uniform(-0.6, 0.6)), float(piece.centre[1] + rng.uniform(-0.6, 0.6))),
            float(piece.yaw + rng.uniform(-0.3, 0.3)),
        )
        corners = moved.footprint.corners()
        inside = np.all((corners > 0.05) & (corners < np.asarray(room) - 0.05))
        if inside and not any(_overlap(moved.footprint, other.footprint) for other in kept):
            kept.append(moved)
    return tuple(kept)


def _overlap(a: Rectangle, b: Rectangle, margin: float = 0.0) -> bool:
    """Whether two rectangles (nearly) overlap: a corner or the centre of one inside the other."""
    return bool(
        np.any(a.contains(np.vstack([b.corners(), b.centre]), margin))
        or np.any(b.contains(np.vstack([a.corners(), a.centre]), margin))
    )


def _robot_pose(
    room: tuple[float, float], furniture: tuple[FurniturePiece, ...], rng: np.random.Generator
) -> tuple[float, float, float]:
    """ARI 1 m or more from the walls, facing the room's centre within +-FACING_SPREAD_RAD (a robot
    facing a wall sees nobody), its footprint 0.3 m clear of the furniture."""
    centre = np.asarray(room) / 2
    for _ in range(200):
        x, y = rng.uniform(1.0, room[0] - 1.0), rng.uniform(1.0, room[1] - 1.0)
        yaw = np.arctan2(centre[1] - y, centre[0] - x) + rng.uniform(-FACING_SPREAD_RAD, FACING_SPREAD_RAD)
        pose = (float(x), float(y), float(np.angle(np.exp(1j * yaw))))
        if not any(_overlap(footprint_at(pose), piece.footprint, 0.3) for piece in furniture):
            return pose
    raise ConfigError(f"no free place for ARI in a {room[0]:g} x {room[1]:g} m room with {len(furniture)} pieces")


def _head_schedule(seconds: float, rng: np.random.Generator) -> tuple[HeadTarget, ...]:
    """Random head targets within 90 % of the pan and tilt limits, each held 1.5..4 s."""
    pan, tilt = JOINT_LIMITS["head_1_joint"], JOINT_LIMITS["head_2_joint"]
    targets, t = [], 0.0
    while t < seconds:
        pan_rad = float(rng.uniform(0.9 * pan.lower_rad, 0.9 * pan.upper_rad))
        targets.append(HeadTarget(t, pan_rad, float(rng.uniform(0.9 * tilt.lower_rad, 0.9 * tilt.upper_rad))))
        t += float(rng.uniform(*HEAD_HOLD_S))
    return tuple(targets)
