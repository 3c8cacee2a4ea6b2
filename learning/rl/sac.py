"""Soft actor-critic (Haarnoja et al. 2018): twin Q networks with targets, automatic entropy tuning,
a tanh-squashed Gaussian policy. Continuous actions in [-1, 1]^d (scale them in the environment wrapper).

Checkpoints hold networks, optimisers, the entropy temperature and the step count; they are written
atomically and read with `torch.load(weights_only=True)`.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import nn

from ari_twin.base.checkpoint import (
    CheckpointError,
    load_checkpoint,
    read_checkpoint,
    restore_modules,
    save_checkpoint,
)
from ari_twin.learning.rl.networks import built_with, mlp

LOG_STD_RANGE = (-20.0, 2.0)

__all__ = ["SAC", "CheckpointError", "SACConfig", "SquashedGaussianActor", "TwinCritic"]

MAX_LAYER_WIDTH = 4096  # widest hidden layer a config may ask for


@dataclass(frozen=True, kw_only=True)
class SACConfig:
    """Hyperparameters (defaults from Haarnoja et al. 2018)."""

    hidden: tuple[int, ...] = (256, 256)
    """Hidden layer widths of actor and each critic."""
    learning_rate: float = 3e-4
    """Adam step size of actor, critics and temperature."""
    discount: float = 0.99
    """gamma, in [0, 1)."""
    polyak: float = 0.005
    """tau: the target critic's step toward the critic per update, in (0, 1]."""
    batch_size: int = 256
    """Transitions per update."""
    initial_alpha: float = 1.0
    """The entropy temperature at the start (> 0)."""
    target_entropy: float | None = None
    """The entropy the temperature steers toward, nats; None: minus the action dimension."""
    fixed_alpha: float | None = None
    """The entropy temperature held fixed (> 0, no temperature steps); None: learned from initial_alpha."""

    def validate(self) -> None:
        """Raise ValueError on out-of-range values."""
        if max(self.hidden, default=1) > MAX_LAYER_WIDTH:
            raise ValueError(f"layer widths must be at most {MAX_LAYER_WIDTH}, got {self.hidden}")
        if min(self.hidden, default=1) < 1 or self.batch_size < 1:
            raise ValueError(f"network sizes and batch must be >= 1, got {self.hidden}, {self.batch_size}")
        if not 0 < self.polyak <= 1 or not 0 <= self.discount < 1 or self.learning_rate <= 0:
            raise ValueError("polyak must be in (0, 1], discount in [0, 1), learning_rate > 0")
        if self.fixed_alpha is not None and (not self.fixed_alpha > 0 or self.target_entropy is not None):
            raise ValueError(f"fixed_alpha must be > 0 and without a target_entropy, got {self.fixed_alpha}")


class SquashedGaussianActor(nn.Module):
    """pi(a | s) = tanh(N(mu(s), sigma(s))); returns actions in [-1, 1] and their log-probabilities."""

    def __init__(self, observations: int, actions: int, hidden: tuple[int, ...]) -> None:
        super().__init__()
        self.body = (
            mlp(observations, hidden[:-1], hidden[-1]) if len(hidden) > 1 else nn.Linear(observations, hidden[0])
        )
        self.head = nn.Linear(hidden[-1], 2 * actions)

    def forward(
        self, obs: torch.Tensor, deterministic: bool = False, generator: torch.Generator | None = None
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """(action (B, d), log pi (B,)); the Gaussian noise is drawn from `generator` (global RNG if None)."""
        mean, log_std = self.head(torch.relu(self.body(obs))).chunk(2, dim=-1)
        std = log_std.clamp(*LOG_STD_RANGE).exp()
        u = mean if deterministic else mean + std * torch.randn(mean.shape, generator=generator)
        log_prob = torch.distributions.Normal(mean, std).log_prob(u).sum(-1)
        # tanh change of variables, in the numerically stable form log(1 - tanh(u)^2) = 2 (log 2 - u - softplus(-2u))
        log_prob = log_prob - (2 * (np.log(2.0) - u - nn.functional.softplus(-2 * u))).sum(-1)
        return torch.tanh(u), log_prob


class TwinCritic(nn.Module):
    """Two Q networks Q_i(s, a), (B,) each. (Batching them into one bmm pass measured slower on CPU.)"""

    def __init__(self, observations: int, actions: int, hidden: tuple[int, ...]) -> None:
        super().__init__()
        self.q1 = mlp(observations + actions, hidden, 1)
        self.q2 = mlp(observations + actions, hidden, 1)

    def forward(self, obs: torch.Tensor, action: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        x = torch.cat([obs, action], dim=-1)
        return self.q1(x)[:, 0], self.q2(x)[:, 0]


def soft_update(target: Sequence[torch.Tensor], source: Sequence[torch.Tensor], polyak: float) -> None:
    """target <- (1 - polyak) target + polyak source, for lists of parameters."""
    with torch.no_grad():
        torch._foreach_lerp_(list(target), list(source), polyak)


class SoftActorCritic(ABC):
    """What SAC and PEARL share: a tanh-squashed Gaussian actor, twin critics with a frozen Polyak target,
    the entropy temperature and its step (or a fixed temperature), and atomic checkpoints of every module and optimiser.

    Subclasses build their networks with `_build_actor_critic`, create `actor_optimizer`,
    `critic_optimizer` and `alpha_optimizer`, and name themselves in `_identity`. Every random draw
    (initial weights, policy noise) comes from `self.generator`, seeded by the agent's seed; checkpoints
    keep its state, so a resumed run continues the same stream.
    """

    generator: torch.Generator

    actor_optimizer: torch.optim.Optimizer
    critic_optimizer: torch.optim.Optimizer
    alpha_optimizer: torch.optim.Optimizer

    def _build_actor_critic(
        self, inputs: int, actions: int, hidden: tuple[int, ...], initial_alpha: float, target_entropy: float | None
    ) -> None:
        """Actor and critics on inputs (S,) -> actions (A,), the target a frozen copy; log alpha; no updates yet.
        `target_entropy` None holds the temperature at `initial_alpha` (no temperature steps)."""
        self.actor = built_with(self.generator, lambda: SquashedGaussianActor(inputs, actions, hidden))
        self.critic = built_with(self.generator, lambda: TwinCritic(inputs, actions, hidden))
        self.critic_target = built_with(self.generator, lambda: TwinCritic(inputs, actions, hidden))
        self.critic_target.load_state_dict(self.critic.state_dict())
        self.critic_target.requires_grad_(False)
        self.log_alpha = torch.tensor(np.log(initial_alpha), dtype=torch.float32, requires_grad=True)
        self.target_entropy = target_entropy
        self.updates = 0

    @property
    def alpha(self) -> float:
        """The entropy temperature."""
        return float(self.log_alpha.detach().exp())

    def policy_improvement_step(self, actor_input: torch.Tensor, anchor_weight: float = 0.0) -> float:
        """SAC's actor and temperature steps on actor inputs (B, S); the critic is frozen meanwhile, so no
        weight gradients are computed for it. With `anchor_weight` w > 0 the actor also minimises
        w mean|Q| |a|^2, a pull toward the zero action in TD3+BC's scale-free form (Fujimoto & Gu 2021;
        their alpha 2.5 is w 0.4). Returns the actor loss."""
        alpha = self.log_alpha.exp().detach()
        new_action, log_prob = self.actor(actor_input, generator=self.generator)
        self.critic.requires_grad_(False)
        q = torch.minimum(*self.critic(actor_input, new_action))
        actor_loss = (alpha * log_prob - q).mean()
        if anchor_weight:
            actor_loss = actor_loss + anchor_weight * q.abs().mean().detach() * new_action.pow(2).sum(-1).mean()
        self.critic.requires_grad_(True)
        self.actor_optimizer.zero_grad()
        actor_loss.backward()
        self.actor_optimizer.step()
        if self.target_entropy is not None:
            alpha_loss = -(self.log_alpha * (log_prob.detach() + self.target_entropy)).mean()
            self.alpha_optimizer.zero_grad()
            alpha_loss.backward()
            self.alpha_optimizer.step()
        return actor_loss.item()

    def _modules(self) -> dict[str, Any]:
        """Every module and optimiser a checkpoint holds, by name."""
        return {
            "actor": self.actor,
            "critic": self.critic,
            "critic_target": self.critic_target,
            "actor_optimizer": self.actor_optimizer,
            "critic_optimizer": self.critic_optimizer,
            "alpha_optimizer": self.alpha_optimizer,
        }

    @abstractmethod
    def _identity(self) -> tuple[str, list[int]]:
        """The checkpoint's kind and shape (checked on load)."""

    def save(self, path: Path | str) -> Path:
        """Checkpoint every module, optimiser, log alpha, the update count and the RNG state, atomically."""
        state = {name: m.state_dict() for name, m in self._modules().items()}
        state.update(log_alpha=self.log_alpha.detach().clone(), updates=self.updates, rng=self.generator.get_state())
        return save_checkpoint(path, *self._identity(), state)

    def load(self, path: Path | str) -> None:
        """Restore save(); a missing, corrupt or mismatched checkpoint raises CheckpointError."""
        state = load_checkpoint(path, *self._identity())
        restore_modules(path, state, **self._modules())
        with torch.no_grad():
            self.log_alpha.copy_(state["log_alpha"])
        self.updates = int(state["updates"])
        self.generator.set_state(state["rng"])


class SAC(SoftActorCritic):
    """The agent: act(), update(batch), save()/load()."""

    def __init__(self, observations: int, actions: int, config: SACConfig | None = None, seed: int = 0) -> None:
        self.config = config or SACConfig()
        self.config.validate()
        self.generator = torch.Generator().manual_seed(seed)
        c = self.config
        if c.fixed_alpha is not None:
            alpha, target_entropy = c.fixed_alpha, None
        else:
            alpha, target_entropy = c.initial_alpha, -float(actions) if c.target_entropy is None else c.target_entropy
        self._build_actor_critic(observations, actions, c.hidden, alpha, target_entropy)
        # fused: one kernel per optimiser step instead of one per parameter tensor
        self.actor_optimizer = torch.optim.Adam(self.actor.parameters(), lr=c.learning_rate, fused=True)
        self.critic_optimizer = torch.optim.Adam(self.critic.parameters(), lr=c.learning_rate, fused=True)
        self.alpha_optimizer = torch.optim.Adam([self.log_alpha], lr=c.learning_rate)
        self._target_parameters = list(self.critic_target.parameters())
        self._critic_parameters = list(self.critic.parameters())
        self.shape = (observations, actions)

    def act(self, obs: np.ndarray, deterministic: bool = False) -> np.ndarray:
        """An action (d,) in [-1, 1] for one observation."""
        with torch.no_grad():
            action, _ = self.actor(torch.as_tensor(obs, dtype=torch.float32)[None], deterministic, self.generator)
        return action[0].numpy()

    def update(self, batch: dict[str, np.ndarray]) -> dict[str, float]:
        """One gradient step of critics, actor and temperature on a batch (obs, action, reward, next_obs, done)."""
        obs, action, reward, next_obs, done = (
            torch.as_tensor(batch[k], dtype=torch.float32) for k in ("obs", "action", "reward", "next_obs", "done")
        )
        c = self.config
        alpha = self.log_alpha.exp().detach()
        with torch.no_grad():
            next_action, next_log_prob = self.actor(next_obs, generator=self.generator)
            target_q = torch.minimum(*self.critic_target(next_obs, next_action)) - alpha * next_log_prob
            target = reward + c.discount * (1.0 - done) * target_q
        q1, q2 = self.critic(obs, action)
        critic_loss = nn.functional.mse_loss(q1, target) + nn.functional.mse_loss(q2, target)
        self.critic_optimizer.zero_grad()
        critic_loss.backward()
        self.critic_optimizer.step()

        actor_loss = self.policy_improvement_step(obs)
        soft_update(self._target_parameters, self._critic_parameters, c.polyak)
        self.updates += 1
        return {"critic_loss": critic_loss.item(), "actor_loss": actor_loss, "alpha": self.alpha}

    def _identity(self) -> tuple[str, list[int]]:
        return "SAC", list(self.shape)

    def save_policy(self, path: Path | str, metadata: dict | None = None) -> Path:
        """Write what acting needs (the actor), the config and `metadata` (e.g. the env's config): a small file."""
        state = {"actor": self.actor.state_dict(), "config": asdict(self.config), "metadata": dict(metadata or {})}
        return save_checkpoint(path, "SAC-policy", list(self.shape), state)

    @classmethod
    def from_policy(cls, path: Path | str) -> tuple[SAC, dict]:
        """An agent rebuilt from save_policy() (its critics untrained), and the metadata saved with it."""
        state = read_checkpoint(path)
        if state["kind"] != "SAC-policy":
            raise CheckpointError(f"{path} holds a {state['kind']!r} checkpoint, not a SAC policy")
        observations, actions = state["shape"]
        config = dict(state["config"])
        config["hidden"] = tuple(config["hidden"])
        agent = cls(int(observations), int(actions), SACConfig(**config))
        restore_modules(path, state, actor=agent.actor)
        return agent, dict(state["metadata"])
