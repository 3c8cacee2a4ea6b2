"""The reward-family experiments on the ARI environments (D6.5 section 5.1.3) and their fixed tasks.

Each family names an environment with its options, a task family, and D6.5's latent size d and RBF
units k. Meta-training, meta-test and validation tasks come from fixed seeds (1000, 2000 and 3000), the same
for every method and experiment. Variants beside D6.5's three: gaze convex with D6.5's own camera ("d6.5" scene:
0.4 x 0.3 of the scene, t_p in frames), gaze MLP fed components scaled to [0, 1] by their ranges, and
navigation observed in ARI's frame (people and goal relative to the robot, x ahead, y left), and the same
with residual actions (corrections to the go-to-goal script, `social_nav`). A residual family shares the
scripted references of its plain family (`reference_family`): the same tasks and worlds, plain actions.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ari_twin.base.errors import ConfigError
from ari_twin.learning.envs import ari_env_class, make_ari_env
from ari_twin.learning.envs.reward_families import Task, sample_tasks
from ari_twin.learning.envs.twin_env import TwinEnv

TRAIN_TASK_SEED, TEST_TASK_SEED, VALIDATION_TASK_SEED = 1000, 2000, 3000


@dataclass(frozen=True)
class RewardFamily:
    """An environment, its options, the task family, latent d, RBF units k and the reward scale of PEARL
    (gaze returns are about 100 times the point robot's, for which PEARL's reward scale 5 was set)."""

    env: str
    family: str
    latent: int
    rbf_units: int
    reward_scale: float
    options: dict[str, Any] = field(default_factory=dict)
    references: str | None = None  # the family whose scripted references this one shares (None: its own)
    policy_name: str | None = None  # the published policy's file stem, shared by variants with the same tasks,
    # rewards and worlds (they compete for one file); None: from the family's name

    def make_env(self, **options: Any) -> TwinEnv:
        """A fresh environment of this family; `options` override its config fields (e.g. fidelity)."""
        return make_ari_env(self.env, family=self.family, **{**self.options, **options})

    def tasks(self, count: int, split: str) -> list[Task]:
        """The first `count` meta-training ("train"), meta-test ("test") or checkpoint-choosing ("validation") tasks."""
        seed = {"train": TRAIN_TASK_SEED, "test": TEST_TASK_SEED, "validation": VALIDATION_TASK_SEED}[split]
        components = len(ari_env_class(self.env).components)
        return sample_tasks(self.family, np.random.default_rng(seed), components, count)


FAMILIES = {
    "gaze-convex": RewardFamily("gaze", "convex", 3, 9, 1.0),
    "gaze-convex-d6.5": RewardFamily("gaze", "convex", 3, 9, 1.0, {"scene": "d6.5"}),
    "gaze-mlp": RewardFamily("gaze", "mlp", 3, 9, 1.0),
    "gaze-mlp-normalised": RewardFamily("gaze", "mlp", 3, 9, 1.0, {"normalised_components": True}),
    "nav-convex": RewardFamily("social-nav", "convex", 5, 5, 5.0),
    "nav-convex-robot-frame": RewardFamily("social-nav", "convex", 5, 5, 5.0, {"frame": "robot"}, policy_name="nav"),
    "nav-convex-residual": RewardFamily(
        "social-nav",
        "convex",
        5,
        5,
        5.0,
        {"frame": "robot", "residual": True},
        references="nav-convex-robot-frame",
        policy_name="nav",
    ),
}


def reward_family(name: str) -> RewardFamily:
    """The family called `name`; ConfigError lists the valid ones."""
    if name not in FAMILIES:
        raise ConfigError(f"unknown reward family experiment '{name}'; valid: {', '.join(FAMILIES)}")
    return FAMILIES[name]


def reference_family(name: str) -> str:
    """The family whose scripted references (headroom check, `--scripted`) family `name` uses: its own, or
    for a residual family its plain one."""
    return reward_family(name).references or name


def published_policy(name: str) -> str:
    """The file name of family `name`'s published RBF-PEARL policy: nav_rbf_pearl.pt for every navigation
    variant (they share tasks, rewards and worlds), gaze_mlp_rbf_pearl.pt for gaze-mlp."""
    stem = reward_family(name).policy_name or name.removesuffix("-convex").replace("-", "_")
    return f"{stem}_rbf_pearl.pt"
