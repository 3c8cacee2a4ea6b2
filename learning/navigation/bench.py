"""Scoring a navigation policy on a scenario over many paired episodes.

Episode k of seed S draws its scenario from `numpy.random.default_rng([S, k])`, whatever the policy: every
policy meets the same people at the same places (common random numbers), so differences between policies
are paired by episode.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from ari_twin.base.errors import ConfigError
from ari_twin.learning.envs.twin import Fidelity
from ari_twin.learning.navigation.episode import NavEpisode
from ari_twin.learning.navigation.metrics import episode_metrics, summarise
from ari_twin.learning.navigation.peers import NavPolicy
from ari_twin.learning.navigation.physics import PhysicsAriBase
from ari_twin.learning.navigation.robots import AriBase, HolonomicRobot, Robot
from ari_twin.learning.navigation.scenarios import Scenario, make_scenario
from ari_twin.sim.people.pedestrians import Motion
from ari_twin.sim.video import OffscreenRenderer, write_video


@dataclass(frozen=True, kw_only=True)
class BenchSetting:
    """Which episodes: scenario, people (count, visibility, motion model), robot kind, how many, seed."""

    scenario: str = "circle-crossing"
    humans: int | None = None  # None: the scenario's default
    visible: bool = False
    holonomic: bool = False  # CrowdNav's holonomic disc robot instead of ARI's base
    motion: Motion | None = None  # None: the scenario's default
    fidelity: Fidelity = "fast"  # ARI's base kinematic, or on its wheels in the MuJoCo world
    episodes: int = 100
    seed: int = 0


def make_robot(setting: BenchSetting) -> Robot:
    """The setting's robot: CrowdNav's holonomic disc, or ARI's base at the setting's fidelity."""
    if setting.holonomic:
        if setting.fidelity != "fast":
            raise ConfigError("the holonomic robot has no physics model; use the fast fidelity with --holonomic")
        return HolonomicRobot()
    return PhysicsAriBase() if setting.fidelity == "physics" else AriBase()


def scenarios(setting: BenchSetting, robot_radius_m: float) -> list[Scenario]:
    """The setting's scenarios, all drawn at once (episode k from generator [seed, k]): a bad setting fails here."""
    return [
        make_scenario(
            setting.scenario,
            np.random.default_rng([setting.seed, k]),
            humans=setting.humans,
            motion=setting.motion,
            robot_radius_m=robot_radius_m,
        )
        for k in range(setting.episodes)
    ]


def episodes(setting: BenchSetting) -> Iterator[NavEpisode]:
    """The setting's episodes in order, each set up when the one before has been run (they share one robot)."""
    robot = make_robot(setting)  # one robot for every episode (the physics world is built once)
    for scenario in scenarios(setting, robot.radius_m):
        yield NavEpisode(scenario, robot, visible=setting.visible)


def run_episode(policy: NavPolicy, episode: NavEpisode) -> dict:
    """Run one episode to its end under the policy; returns its metrics."""
    while not episode.done:
        episode.step(policy.command(episode.state(), episode.robot))
    return episode_metrics(episode)


def bench(policy_name: str, policy: NavPolicy, setting: BenchSetting, progress: bool = False) -> dict:
    """{"policy", "scenario", the setting, the summary (success_rate, ...), "per_episode": [...]}."""
    robot = make_robot(setting)
    drawn: Iterable[Scenario] = scenarios(setting, robot.radius_m)
    if progress:
        from tqdm import tqdm

        drawn = tqdm(drawn, desc=f"{policy_name} on {setting.scenario}", unit="ep")
    per_episode = [
        {"episode": k, **run_episode(policy, NavEpisode(scenario, robot, visible=setting.visible))}
        for k, scenario in enumerate(drawn)
    ]
    return {
        "policy": policy_name,
        "scenario": setting.scenario,
        "setting": asdict(setting),
        **summarise([{k: v for k, v in m.items() if k != "episode"} for m in per_episode]),
        "per_episode": per_episode,
    }


def record_video(policy: NavPolicy, setting: BenchSetting, path: Path, camera: str = "wide") -> dict:
    """Run the setting's first episode at the physics fidelity and write it as an MP4 from a world camera
    ("wide": from the east wall, wide-angle; "overview"; "ari/follow"), one 640 x 480 frame per step, in real time.
    Returns the episode's metrics."""
    if setting.holonomic:
        raise ConfigError("a video needs ARI in the MuJoCo world; leave out --holonomic")
    robot = PhysicsAriBase()
    episode = NavEpisode(scenarios(setting, robot.radius_m)[0], robot, visible=setting.visible)
    world = robot.world
    renderer = OffscreenRenderer(world.model, 640, 480)
    try:
        frames = [renderer.render(world.data, camera)]
        while not episode.done:
            episode.step(policy.command(episode.state(), robot))
            world.place_people()  # the avatars where the people are after the step
            frames.append(renderer.render(world.data, camera))
    finally:
        renderer.close()
    write_video(path, len(frames), frames.__getitem__, fps=1.0 / episode.step_s, description="video")
    return episode_metrics(episode)
