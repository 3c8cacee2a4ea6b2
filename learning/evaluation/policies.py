"""The policies an evaluation runs: a PEARL checkpoint adapted to the task, or a scripted reference.

Adaptation is D6.5's meta-test: explore `exploration_steps` steps with z drawn from the prior (on
exploration worlds, never the scored ones), take z = the posterior mean, then act deterministically.
The same agent with z = 0 (the prior's mean) is the unadapted reference on the same worlds.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ari_twin.base.checkpoint import CheckpointError
from ari_twin.base.errors import ConfigError
from ari_twin.learning.envs import ARI_ENVS
from ari_twin.learning.envs.task_conditioned import TaskConditionedEnv
from ari_twin.learning.envs.twin_env import TwinEnv
from ari_twin.learning.evaluation.episodes import Policy, kept_generator, world_seeds
from ari_twin.learning.evaluation.planner import RolloutPlanner
from ari_twin.learning.evaluation.scripted import BEST_FIXED, scripted_policy
from ari_twin.learning.experiments.families import FAMILIES, reference_family
from ari_twin.learning.experiments.rollouts import action_scale, infer_task
from ari_twin.learning.rl.pearl import PEARL
from ari_twin.learning.rl.spaces import box_size

DEFAULT_FAMILY = {
    ("gaze", "convex"): "gaze-convex",
    ("gaze", "mlp"): "gaze-mlp",
    ("social-nav", "convex"): "nav-convex",
}


class LatentPolicy:
    """A PEARL policy with a fixed task latent z (d,), acting deterministically; actions scaled (A,) onto the env."""

    def __init__(self, agent: PEARL, z: np.ndarray, scale: np.ndarray | float = 1.0) -> None:
        self.agent, self.z, self.scale = agent, np.asarray(z, np.float32), scale

    def reset(self, seed: int) -> None:
        """Nothing to reset: z stays fixed across episodes."""

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        return self.scale * self.agent.act(obs, self.z, deterministic=True)


def adapt(
    agent: PEARL, env: TaskConditionedEnv, exploration_steps: int, world: int, seed: int
) -> tuple[LatentPolicy, np.ndarray]:
    """The agent adapted to env's current task: it explores exploration world number `world` (common to every
    method) with prior draws from (seed, world); returns the policy and the posterior variance (d,).
    The env's generator is restored afterwards."""
    with kept_generator(env):
        env.reset(seed=world_seeds("exploration", 1, base=world)[0])
        mean, variance = infer_task(agent, env, exploration_steps, np.random.default_rng([seed, world]))
    return LatentPolicy(agent, mean, action_scale(env)), variance


def load_pearl(checkpoint: Path, env_name: str) -> tuple[PEARL, dict]:
    """The agent and its metadata; CheckpointError if it was trained on another environment."""
    if env_name not in ARI_ENVS:
        raise ConfigError(f"unknown environment '{env_name}'; valid: {', '.join(ARI_ENVS)}")
    agent, metadata = PEARL.from_policy(checkpoint)
    if metadata.get("env") != env_name:
        raise CheckpointError(
            f"checkpoint {checkpoint} was trained on '{metadata.get('env')}', not '{env_name}'; "
            f"pass --env {metadata.get('env')}"
        )
    return agent, metadata


def check_fits(agent: PEARL, env: TwinEnv, env_name: str, checkpoint: Path) -> None:
    """CheckpointError if the agent was built for another observation size than env's."""
    if box_size(env.observation_space) != agent.observations:
        raise CheckpointError(
            f"checkpoint {checkpoint} expects {agent.observations} observations, {env_name} gives "
            f"{box_size(env.observation_space)}"
        )


def family_name(env_name: str, task_family: str, given: str | None, metadata: dict | None = None) -> str:
    """The reward family an evaluation uses: the one given, the checkpoint's experiment, or the default
    of the environment and the task's family; ConfigError if it does not fit the environment."""
    name = str(given or (metadata or {}).get("experiment") or DEFAULT_FAMILY.get((env_name, task_family)))
    if name not in FAMILIES or FAMILIES[name].env != env_name:
        valid = [n for n, f in FAMILIES.items() if f.env == env_name]
        raise ConfigError(f"no reward family '{name}' for {env_name}; valid: {', '.join(valid)}")
    return name


def reference_policy(env: TwinEnv, name: str, family: str) -> Policy:
    """A reference by name: a scripted policy; "best-fixed", the family's best fixed scripted policy (headroom
    check; a residual family's is its plain family's); "planner", the rollout planner over it (navigation)."""
    best_fixed = BEST_FIXED[reference_family(family)]
    if name == "planner":
        return RolloutPlanner(env, scripted_policy(env, best_fixed))
    return scripted_policy(env, best_fixed if name == "best-fixed" else name)
