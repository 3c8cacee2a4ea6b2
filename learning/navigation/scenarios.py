"""The navigation benchmark's scenarios: where the robot starts and goes, where the people walk, the walls.

CrowdNav's two (Chen et al. 2019, `crowd_sim.py`'s generators, re-implemented from their description):
- "circle-crossing": the robot from (0, -4) to (0, 4), facing it; each person starts on the 4 m circle
  (grown to 0.3 N m for N > 13 people, with the robot's start and goal on it: 20 do not fit on 4 m)
  at a uniform angle plus a uniform offset of +-0.5 m in x and y, and walks to the point opposite
  (goal = -start); a start or goal within r_person + r_other + 0.2 m of anyone's start or goal is drawn again.
- "square-crossing": each person starts in one half of a 10 m square (a random side) and walks to a
  random point of the other half; the same rejection, starts against starts and goals against goals.
Our own, with the same people:
- "room": D6.5's navigation room, 15 x 10 m, ARI from (14, 5) facing -x to a goal x ~ U(0.5, 2),
  y ~ U(0.5, 9.5); walkers placed at random, walking to random goals and on to new ones on arrival.
- "corridor": a 12 x 2.4 m corridor; the robot walks its length, the people come the other way.
- "doorway": a 10 x 6 m room halved by a wall with a 1.2 m door; the robot goes through it while the
  people come through from the other side.
- "frontal-approach": a person walks head-on at the robot along its line (+-0.25 m), further people behind.
- "group-join": an F-formation (o-space radius 0.9 m, N + 1 places around it, people standing on N of
  them, facing its centre); the robot's goal is the free place.
Everything is drawn from one generator, so an episode seed fixes the scenario for every policy.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ari_twin.base.errors import ConfigError
from ari_twin.sim.people.crowd import Rectangle
from ari_twin.sim.people.pedestrians import HUMAN_RADIUS_M, HUMAN_SPEED_M_S, Motion, Pedestrians

DISCOMFORT_M = 0.2  # CrowdNav's discomfort distance
CIRCLE_RADIUS_M = 4.0
CIRCLE_GROWTH_M = 0.3  # circle radius per person beyond 13 (see circle_radius)
SQUARE_WIDTH_M = 10.0
WALL_THICKNESS_M = 0.2
CROWDNAV_TIME_LIMIT_S = 25.0
OPEN_FLOOR_M = 14.0  # the physics world's square room around the open scenarios (people stay within +-5.7 m)


@dataclass(frozen=True)
class Scenario:
    """One episode's set-up: the robot's start pose (3,) and goal (2,) [m], the people, walls, time limit [s] and
    the floor (lower corner, upper corner) [m] that a physics world builds (walled; far from an open scenario)."""

    name: str
    robot_start: np.ndarray
    robot_goal: np.ndarray
    people: Pedestrians
    walls: tuple[Rectangle, ...]
    time_limit_s: float
    floor: tuple[tuple[float, float], tuple[float, float]]


@dataclass(frozen=True)
class _Layout:
    """What a scenario builder returns before the people are made."""

    robot_start: tuple[float, float, float]
    robot_goal: tuple[float, float]
    starts: np.ndarray
    goals: np.ndarray
    walls: tuple[Rectangle, ...] = ()
    time_limit_s: float = CROWDNAV_TIME_LIMIT_S
    goal_region: tuple[tuple[float, float], tuple[float, float]] | None = None
    floor: tuple[tuple[float, float], tuple[float, float]] = ((-OPEN_FLOOR_M / 2,) * 2, (OPEN_FLOOR_M / 2,) * 2)


_Sampler = Callable[[np.random.Generator], np.ndarray]
_Taken = list[tuple[np.ndarray, float]]  # points (2,) [m] a new person keeps clear of, with their radius [m]


def _draw(rng: np.random.Generator, sample: _Sampler, taken: _Taken, where: str) -> np.ndarray:
    """A point from `sample` at least r_person + r + 0.2 m (CrowdNav's rule) from every (point, r) in `taken`."""
    for _ in range(1000):
        point = sample(rng)
        if all(np.hypot(*(point - q)) >= HUMAN_RADIUS_M + r + DISCOMFORT_M for q, r in taken):
            return point
    raise ConfigError(f"scenario '{where}': no free place left for another person; use fewer humans")


def _placed(rng: np.random.Generator, n: int, sample: _Sampler, taken: _Taken, where: str) -> np.ndarray:
    """n points (n, 2) drawn one by one, each kept clear of `taken` and of those before it."""
    points = []
    for _ in range(n):
        points.append(_draw(rng, sample, taken, where))
        taken.append((points[-1], HUMAN_RADIUS_M))
    return np.array(points).reshape(n, 2)


def _box_walls(low: tuple[float, float], high: tuple[float, float]) -> tuple[Rectangle, ...]:
    """Four walls enclosing the rectangle low..high [m] from outside."""
    (x0, y0), (x1, y1), t = low, high, WALL_THICKNESS_M
    cx, cy, hx, hy = (x0 + x1) / 2, (y0 + y1) / 2, (x1 - x0) / 2 + t, (y1 - y0) / 2
    return (
        Rectangle((cx, y0 - t / 2), (hx, t / 2)),
        Rectangle((cx, y1 + t / 2), (hx, t / 2)),
        Rectangle((x0 - t / 2, cy), (t / 2, hy)),
        Rectangle((x1 + t / 2, cy), (t / 2, hy)),
    )


def circle_radius(n: int) -> float:
    """The crossing circle [m]: CrowdNav's 4 m, grown to 0.3 n m past 13 people so that their 2n starts and
    goals, 0.8 m apart, fit on it."""
    return max(CIRCLE_RADIUS_M, CIRCLE_GROWTH_M * n)


def circle_crossing(n: int, rng: np.random.Generator, robot_radius_m: float) -> _Layout:
    radius = circle_radius(n)
    start, goal = (0.0, -radius), (0.0, radius)
    taken: _Taken = [(np.array(start), robot_radius_m), (np.array(goal), robot_radius_m)]

    def on_circle(r: np.random.Generator) -> np.ndarray:
        angle = r.random() * 2 * np.pi
        noise = (r.random(2) - 0.5) * HUMAN_SPEED_M_S
        return radius * np.array([np.cos(angle), np.sin(angle)]) + noise

    starts = []
    for _ in range(n):
        starts.append(_draw(rng, on_circle, taken, "circle-crossing"))
        taken += [(starts[-1], HUMAN_RADIUS_M), (-starts[-1], HUMAN_RADIUS_M)]
    positions = np.array(starts).reshape(n, 2)
    return _Layout((*start, np.pi / 2), goal, positions, -positions)


def _half_square(rng: np.random.Generator, side: float) -> np.ndarray:
    return np.array([rng.random() * SQUARE_WIDTH_M * 0.5 * side, (rng.random() - 0.5) * SQUARE_WIDTH_M])


def square_crossing(n: int, rng: np.random.Generator, robot_radius_m: float) -> _Layout:
    start, goal = (0.0, -CIRCLE_RADIUS_M), (0.0, CIRCLE_RADIUS_M)
    starts: _Taken = [(np.array(start), robot_radius_m)]
    goals: _Taken = [(np.array(goal), robot_radius_m)]
    for _ in range(n):
        side = -1.0 if rng.random() > 0.5 else 1.0
        for taken, towards in ((starts, side), (goals, -side)):
            point = _draw(rng, functools.partial(_half_square, side=towards), taken, "square-crossing")
            taken.append((point, HUMAN_RADIUS_M))
    points = [np.array([p for p, _ in taken[1:]]).reshape(n, 2) for taken in (starts, goals)]
    return _Layout((*start, np.pi / 2), goal, points[0], points[1])


def room(n: int, rng: np.random.Generator, robot_radius_m: float) -> _Layout:
    size = (15.0, 10.0)
    goal = (float(rng.uniform(0.5, 2.0)), float(rng.uniform(0.5, 9.5)))
    margin = 0.6
    inside = (margin, margin), (size[0] - margin, size[1] - margin)
    taken: _Taken = [(np.array([14.0, 5.0]), robot_radius_m + 0.25)]  # ARI's body reaches 0.6 m behind its base
    starts = _placed(rng, n, lambda r: r.uniform(*inside), taken, "room")
    goals = rng.uniform(*inside, size=(n, 2))
    return _Layout(
        (14.0, 5.0, np.pi),
        goal,
        starts,
        goals,
        walls=_box_walls((0.0, 0.0), size),
        time_limit_s=40.0,
        goal_region=inside,
        floor=((0.0, 0.0), size),
    )


def corridor(n: int, rng: np.random.Generator, robot_radius_m: float) -> _Layout:
    length, width = 12.0, 2.4
    band = (HUMAN_RADIUS_M + 0.1, width - HUMAN_RADIUS_M - 0.1)
    starts = _placed(rng, n, lambda r: np.array([r.uniform(7.0, 11.5), r.uniform(*band)]), [], "corridor")
    goals = np.stack([rng.uniform(0.3, 1.0, size=n), rng.uniform(*band, size=n)], -1)
    return _Layout(
        (1.0, width / 2, 0.0),
        (11.0, width / 2),
        starts,
        goals,
        walls=_box_walls((0.0, 0.0), (length, width)),
        floor=((0.0, 0.0), (length, width)),
    )


def doorway(n: int, rng: np.random.Generator, robot_radius_m: float) -> _Layout:
    size, door_y, door_m, t = (10.0, 6.0), 3.0, 1.2, WALL_THICKNESS_M
    lower = door_y - door_m / 2
    upper = size[1] - (door_y + door_m / 2)
    divider = (
        Rectangle((5.0, lower / 2), (t / 2, lower / 2)),
        Rectangle((5.0, size[1] - upper / 2), (t / 2, upper / 2)),
    )
    starts = _placed(rng, n, lambda r: r.uniform((6.5, 1.0), (9.0, 5.0)), [], "doorway")
    goals = rng.uniform((1.0, 1.0), (3.5, 5.0), size=(n, 2))
    return _Layout(
        (2.0, door_y, 0.0),
        (8.0, door_y),
        starts,
        goals,
        walls=_box_walls((0.0, 0.0), size) + divider,
        floor=((0.0, 0.0), size),
    )


def frontal_approach(n: int, rng: np.random.Generator, robot_radius_m: float) -> _Layout:
    offsets = rng.uniform(-0.25, 0.25, size=(n, 1))
    behind = 1.5 * np.arange(n)[:, None]
    starts = np.hstack([offsets, CIRCLE_RADIUS_M + behind])
    goals = np.hstack([offsets, -CIRCLE_RADIUS_M - behind])
    return _Layout((0.0, -CIRCLE_RADIUS_M, np.pi / 2), (0.0, CIRCLE_RADIUS_M), starts, goals)


def group_join(n: int, rng: np.random.Generator, robot_radius_m: float) -> _Layout:
    centre, radius = np.array([0.0, 2.0]), 0.9
    angles = -np.pi / 2 + 2 * np.pi * np.arange(n + 1) / (n + 1) + rng.uniform(-0.1, 0.1)
    places = centre + radius * np.stack([np.cos(angles), np.sin(angles)], -1)
    return _Layout((0.0, -CIRCLE_RADIUS_M, np.pi / 2), tuple(places[0]), places[1:], places[1:].copy())


BUILDERS: dict[str, Callable[[int, np.random.Generator, float], _Layout]] = {
    "circle-crossing": circle_crossing,
    "square-crossing": square_crossing,
    "room": room,
    "corridor": corridor,
    "doorway": doorway,
    "frontal-approach": frontal_approach,
    "group-join": group_join,
}
DEFAULT_HUMANS = {
    "circle-crossing": 5,
    "square-crossing": 5,
    "room": 5,
    "corridor": 2,
    "doorway": 2,
    "frontal-approach": 1,
    "group-join": 3,
}
DEFAULT_MOTION: dict[str, Motion] = {"room": "social-force"}  # D6.5's room; everything else: ORCA, as CrowdNav


def make_scenario(
    name: str,
    rng: np.random.Generator,
    *,
    humans: int | None = None,
    motion: Motion | None = None,
    robot_radius_m: float = HUMAN_RADIUS_M,
) -> Scenario:
    """Scenario `name` drawn with `rng`: `humans` people (the scenario's default if None), moved by `motion`."""
    if name not in BUILDERS:
        raise ConfigError(f"unknown scenario '{name}'; valid: {', '.join(BUILDERS)}")
    n = DEFAULT_HUMANS[name] if humans is None else humans
    if n < 0:
        raise ConfigError(f"scenario '{name}': the number of humans must be >= 0, got {n}")
    layout = BUILDERS[name](n, rng, robot_radius_m)
    people = Pedestrians(
        layout.starts,
        layout.goals,
        motion=motion or DEFAULT_MOTION.get(name, "orca"),
        walls=layout.walls,
        goal_region=layout.goal_region,
        rng=rng,
    )
    return Scenario(
        name,
        np.array(layout.robot_start, float),
        np.array(layout.robot_goal, float),
        people,
        layout.walls,
        layout.time_limit_s,
        layout.floor,
    )
