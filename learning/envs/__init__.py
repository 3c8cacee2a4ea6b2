"""gymnasium environments of the learning core; importing this package registers their ids.

Their task is changed by `set_task(env, task)` (through any gymnasium wrappers) or by
`env.reset(options={"task": task})`.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

import gymnasium as gym
from gymnasium.envs.registration import register

from ari_twin.base.errors import ConfigError

if TYPE_CHECKING:  # the env modules load on demand (registration must not import the twin)
    from ari_twin.learning.envs.twin_env import TwinEnv

register(id="Racer-v0", entry_point="ari_twin.learning.envs.racer:RacerEnv", max_episode_steps=200)
register(
    id="PointRobotHalfCircle-v0", entry_point="ari_twin.learning.envs.point_robot:PointRobotEnv", max_episode_steps=20
)
ARI_ENVS = {
    "gaze": "ari_twin.learning.envs.gaze:AriGazeEnv",
    "social-nav": "ari_twin.learning.envs.social_nav:AriSocialNavEnv",
}
register(id="AriGaze-v0", entry_point=ARI_ENVS["gaze"])  # the env ends its own episodes (episode_steps)
register(id="AriSocialNav-v0", entry_point=ARI_ENVS["social-nav"])
register(id="AriCrowdNav-v0", entry_point="ari_twin.learning.navigation.crowd_env:AriCrowdNavEnv")


def ari_env_class(name: str) -> type[TwinEnv]:
    """The class of ARI environment `name` ("gaze" or "social-nav"), e.g. for its `components`."""
    if name not in ARI_ENVS:
        raise ConfigError(f"unknown environment '{name}'; valid: {', '.join(ARI_ENVS)}")
    module, cls = ARI_ENVS[name].split(":")
    return getattr(importlib.import_module(module), cls)


def make_ari_env(name: str, **options: Any) -> TwinEnv:
    """The unwrapped ARI environment `name`; options override its config fields."""
    return ari_env_class(name)(**options)


def set_task(env: gym.Env, task: Any) -> None:
    """Give `task` to a task-conditioned env, however many gymnasium wrappers are around it."""
    env.get_wrapper_attr("set_task")(task)
