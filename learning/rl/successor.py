"""Q-learning (QL), successor features (SF-QL) and successor feature representations (SFR-QL) with GPI.

D6.5 section 5.1.2. All three use networks with 2 hidden layers of 20 ReLU units, a replay buffer and
a target network; SF-QL and SFR-QL have one network per action and transfer between sequential
tasks with generalised policy improvement (GPI): pi(s) = argmax_a max_i Q^{pi_i}(s, a; R_current).

- QL learns every task from scratch: Q(s, .) directly.
- SF-QL: psi(s, a) (n features); Q = psi . w with w the least-squares fit of phi . w ~ R(phi)
  (the racer's rewards are not linear in the features, so w is an approximation).
- SFR-QL: xi(s, a) with U bins per feature dimension; Q = sum_k sum_x r_k(x) xi_k(s, a, x) (eq. 5.14);
  an observed feature is encoded by the linear-interpolation rule u_kj = max(0, 1 - |x_kj - phi_k| / dphi)
  (eq. 5.15 as the text describes it; the printed formula misplaces the parenthesis), and xi is
  trained on the loss of eq. 5.16 with the target network.
Features are assumed normalised to [0, 1]; bin centres are x_j = j / (U - 1), j = 0..U-1.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from pathlib import Path
from typing import Literal, Protocol

import numpy as np
import torch
from torch import nn

from ari_twin.base.checkpoint import CheckpointError, load_checkpoint, restore_modules, save_checkpoint
from ari_twin.learning.rl.networks import PerActionMLP, built_with, mlp
from ari_twin.learning.rl.replay import ReplayBuffer

Algorithm = Literal["QL", "SF-QL", "SFR-QL"]
ALGORITHMS: tuple[str, ...] = ("QL", "SF-QL", "SFR-QL")


class RewardModel(Protocol):
    """A task's reward as a sum of per-feature components: what the transfer agents need of a task."""

    def component_rewards(self, features: np.ndarray) -> np.ndarray:
        """r_k(phi_k) for features (..., K): shape (..., K)."""
        ...

    def reward(self, features: np.ndarray) -> np.ndarray:
        """R(phi) = sum_k r_k(phi_k) for features (..., K): shape (...)."""
        ...

    def to_dict(self) -> dict:
        """A JSON-able description (kept in checkpoints)."""
        ...


@dataclass(frozen=True, kw_only=True)
class TransferConfig:
    """Hyperparameters shared by the three agents (D6.5 fixes the network size; the rest is ours)."""

    hidden: tuple[int, ...] = (20, 20)
    """Hidden layer widths of each network (D6.5: 20, 20)."""
    learning_rate: float = 1e-3
    """Adam step size."""
    discount: float = 0.95
    """gamma, in [0, 1)."""
    epsilon: float = 0.15
    """Probability of a uniformly random action (epsilon-greedy exploration)."""
    batch_size: int = 32
    """Transitions per update."""
    buffer_size: int = 10_000
    """Replay capacity, transitions (emptied at each new task)."""
    warmup_steps: int = 100
    """Transitions stored before the first update."""
    updates_per_step: int = 1
    """Gradient steps, each on a fresh replay batch, after each environment step (D6.5 does not say; ours: 1)."""
    target_update_steps: int = 200
    """Steps between copies of the network into its target."""
    bins: int = 11
    """U, SFR-QL's bins per feature dimension (>= 2)."""
    least_squares_samples: int = 2000
    """Feature samples drawn to fit SF-QL's reward weights by least squares."""
    new_network: Literal["copy", "fresh"] = "copy"
    """How SF-QL's and SFR-QL's network for a new task starts: a copy of the last task's ("copy", ours) or with
    new initial weights ("fresh", D6.5 § 5.1.2: "the initial policy for this task will be random"); GPI over the
    earlier tasks' networks gives the jumpstart either way. QL always starts fresh."""
    gpi: bool = True
    """SF-QL and SFR-QL act by GPI over every task's network (D6.5); False: with the current task's only (an
    ablation: the earlier networks still start the new one)."""

    def validate(self) -> None:
        """Raise ValueError on sizes or rates out of range."""
        if min(self.hidden, default=1) < 1 or self.batch_size < 1 or self.buffer_size < self.batch_size:
            raise ValueError(f"invalid sizes: hidden {self.hidden}, batch {self.batch_size}, buffer {self.buffer_size}")
        if self.new_network not in ("copy", "fresh"):
            raise ValueError(f"new_network must be 'copy' or 'fresh', got {self.new_network!r}")
        if self.updates_per_step < 1:
            raise ValueError(f"updates_per_step must be >= 1, got {self.updates_per_step}")
        if self.bins < 2:
            raise ValueError(f"SFR-QL needs at least 2 bins, got {self.bins}")
        if not 0 <= self.discount < 1 or not 0 <= self.epsilon <= 1 or self.learning_rate <= 0:
            raise ValueError("discount must be in [0, 1), epsilon in [0, 1], learning_rate > 0")


def bin_encoding(features: np.ndarray, bins: int) -> np.ndarray:
    """u (..., n, U): 1 at a feature's own bin centre, falling linearly to 0 at the neighbouring centres."""
    centres = np.linspace(0.0, 1.0, bins)
    spacing = centres[1] - centres[0]
    return np.maximum(0.0, 1.0 - np.abs(np.asarray(features)[..., None] - centres) / spacing)


class TransferAgent:
    """Common loop: epsilon-greedy on the agent's Q, replay updates after each step, target network."""

    transfers = True  # keep earlier tasks' networks for GPI

    def __init__(self, state_size: int, actions: int, features: int, config: TransferConfig, seed: int) -> None:
        config.validate()
        self.config, self.actions, self.features = config, actions, features
        self.rng = np.random.default_rng(seed)
        self.torch_rng = torch.Generator().manual_seed(seed)  # initial weights
        self.state_size = state_size
        self.networks: list[nn.Module] = []  # one per task so far (QL keeps only the current one)
        self.buffer = ReplayBuffer(
            config.buffer_size,
            {"s": (state_size,), "a": (), "phi": (features,), "r": (), "s2": (state_size,)},
            {"a": np.int64},
        )
        self.steps = 0

    # --- per task ----------------------------------------------------------------------------
    def start_task(self, task: RewardModel) -> None:
        """A new task: a new network (fresh or copied), new reward parameters, an empty buffer."""
        self.task = task
        network = self._new_network()
        if not self.transfers:
            self.networks.clear()
        self.networks.append(network)
        self.target = copy.deepcopy(self.networks[-1])
        self.optimizer = torch.optim.Adam(self.networks[-1].parameters(), lr=self.config.learning_rate)
        self.buffer.clear()
        self._set_reward(task)

    def _new_network(self) -> nn.Module:
        """The new task's network: a copy of the last task's (SF-QL and SFR-QL with new_network "copy") or fresh."""
        if self.transfers and self.networks and self.config.new_network == "copy":
            return copy.deepcopy(self.networks[-1])
        return self._fresh_network()

    def _fresh_network(self) -> nn.Module:
        """A network with new initial weights drawn from self.torch_rng."""
        raise NotImplementedError

    def _set_reward(self, task: RewardModel) -> None:
        raise NotImplementedError

    def q_values(self, states: torch.Tensor, network: nn.Module) -> torch.Tensor:
        """Q (B, A) of `network` under the current task's reward."""
        raise NotImplementedError

    def _loss(self, batch: dict[str, torch.Tensor]) -> torch.Tensor:
        raise NotImplementedError

    # --- acting and learning -------------------------------------------------------------
    def greedy_q(self, states: torch.Tensor) -> torch.Tensor:
        """The Q used to act (B, A): GPI over every task's network for SF and SFR (unless config.gpi is off), the
        current one for QL."""
        networks = self.networks if self.config.gpi else self.networks[-1:]
        return torch.stack([self.q_values(states, n) for n in networks]).amax(dim=0)

    def act(self, state: np.ndarray) -> int:
        """Epsilon-greedy action."""
        if self.rng.random() < self.config.epsilon:
            return int(self.rng.integers(self.actions))
        with torch.no_grad():
            return int(self.greedy_q(torch.as_tensor(state[None])).argmax(dim=1)[0])

    def observe(
        self, state: np.ndarray, action: int, reward: float, next_state: np.ndarray, features: np.ndarray
    ) -> float | None:
        """Store a transition and take config.updates_per_step gradient steps (after the warm-up); their mean loss,
        or None."""
        self.buffer.add(s=state, a=action, phi=features, r=reward, s2=next_state)
        self.steps += 1
        loss_value = None
        if self.buffer.size >= self.config.warmup_steps:
            losses = []
            for _ in range(self.config.updates_per_step):
                sample = self.buffer.sample(self.config.batch_size, self.rng)
                loss = self._loss({k: torch.as_tensor(v) for k, v in sample.items()})
                self.optimizer.zero_grad()
                loss.backward()
                self.optimizer.step()
                losses.append(loss.item())
            loss_value = float(np.mean(losses))
        if self.steps % self.config.target_update_steps == 0:
            self.target.load_state_dict(self.networks[-1].state_dict())
        return loss_value

    # --- checkpoints ------------------------------------------------------------------------
    def save(self, path: Path | str) -> Path:
        """Everything needed to continue exactly: networks of every task, target, optimiser, buffer, RNGs."""
        buffer = self.buffer.state_dict()
        state = {
            "networks": [n.state_dict() for n in self.networks],
            "target": self.target.state_dict(),
            "optimizer": self.optimizer.state_dict(),
            "task": self.task.to_dict(),
            "buffer": {
                "arrays": {k: torch.as_tensor(v) for k, v in buffer["arrays"].items()},
                "next": buffer["next"],
                "size": buffer["size"],
            },
            "steps": self.steps,
            "numpy_rng": self.rng.bit_generator.state,
            "torch_rng": self.torch_rng.get_state(),
        }
        return save_checkpoint(path, type(self).__name__, [self.state_size, self.actions, self.features], state)

    def load(self, path: Path | str, task: RewardModel) -> None:
        """Restore save() made while on `task`: the agent continues as if never interrupted.

        The checkpoint keeps the task's description (RewardModel.to_dict), not its type; a different
        task raises CheckpointError.
        """
        state = load_checkpoint(path, type(self).__name__, [self.state_size, self.actions, self.features])
        if state["task"] != task.to_dict():
            raise CheckpointError(f"{path} was saved on task {state['task']}, not {task.to_dict()}")
        self.networks = []
        for _ in state["networks"]:
            self.start_task(task)
        for network, weights in zip(self.networks, state["networks"]):
            network.load_state_dict(weights)
        restore_modules(path, state, target=self.target, optimizer=self.optimizer)
        arrays = {k: v.numpy() for k, v in state["buffer"]["arrays"].items()}
        self.buffer.load_state_dict(
            {"arrays": arrays, "next": state["buffer"]["next"], "size": state["buffer"]["size"]}
        )
        self.steps = int(state["steps"])
        self.rng.bit_generator.state = state["numpy_rng"]
        self.torch_rng.set_state(state["torch_rng"])


class QLAgent(TransferAgent):
    """Q-learning with an MLP, every task from scratch."""

    transfers = False

    def _fresh_network(self) -> nn.Module:
        return built_with(self.torch_rng, lambda: mlp(self.state_size, self.config.hidden, self.actions))

    def _set_reward(self, task: RewardModel) -> None:
        del task  # the reward comes with each transition

    def q_values(self, states: torch.Tensor, network: nn.Module) -> torch.Tensor:
        return network(states)

    def _loss(self, batch: dict[str, torch.Tensor]) -> torch.Tensor:
        with torch.no_grad():
            target = batch["r"] + self.config.discount * self.target(batch["s2"]).amax(dim=1)
        q = self.networks[-1](batch["s"]).gather(1, batch["a"][:, None])[:, 0]
        return nn.functional.mse_loss(q, target)


class SFQLAgent(TransferAgent):
    """Successor features psi(s, a) per action; Q = psi . w, w fitted by least squares to the reward."""

    def _fresh_network(self) -> nn.Module:
        return PerActionMLP(self.state_size, self.config.hidden, self.features, self.actions, self.torch_rng)

    def _set_reward(self, task: RewardModel) -> None:
        phi = self.rng.uniform(0.0, 1.0, (self.config.least_squares_samples, self.features))
        weights, *_ = np.linalg.lstsq(phi, task.reward(phi), rcond=None)
        self.weights = torch.as_tensor(weights, dtype=torch.float32)

    def q_values(self, states: torch.Tensor, network: nn.Module) -> torch.Tensor:
        return network(states) @ self.weights

    def _loss(self, batch: dict[str, torch.Tensor]) -> torch.Tensor:
        with torch.no_grad():
            psi_next = self.target(batch["s2"])  # (B, A, n)
            best = (psi_next @ self.weights).argmax(dim=1)
            target = batch["phi"] + self.config.discount * psi_next[torch.arange(len(best)), best]
        psi = self.networks[-1](batch["s"])[torch.arange(len(batch["a"])), batch["a"]]
        return nn.functional.mse_loss(psi, target)


class SFRQLAgent(TransferAgent):
    """Successor feature representations xi(s, a) with U bins per feature; Q = xi . r (eq. 5.14)."""

    def _fresh_network(self) -> nn.Module:
        return PerActionMLP(
            self.state_size, self.config.hidden, self.features * self.config.bins, self.actions, self.torch_rng
        )

    def _set_reward(self, task: RewardModel) -> None:
        centres = np.linspace(0.0, 1.0, self.config.bins)
        grid = np.repeat(centres[:, None], self.features, axis=1)  # (U, n): every centre in every dimension
        self.reward_bins = torch.as_tensor(task.component_rewards(grid).T.reshape(-1), dtype=torch.float32)  # (n U,)

    def q_values(self, states: torch.Tensor, network: nn.Module) -> torch.Tensor:
        return network(states) @ self.reward_bins

    def _loss(self, batch: dict[str, torch.Tensor]) -> torch.Tensor:
        u = torch.as_tensor(bin_encoding(batch["phi"].numpy(), self.config.bins), dtype=torch.float32)
        u = u.reshape(len(u), -1)  # (B, n U)
        with torch.no_grad():
            xi_next = self.target(batch["s2"])  # (B, A, n U)
            best = (xi_next @ self.reward_bins).argmax(dim=1)
            target = u + self.config.discount * xi_next[torch.arange(len(best)), best]
        xi = self.networks[-1](batch["s"])[torch.arange(len(batch["a"])), batch["a"]]
        return ((xi - target) ** 2).reshape(len(u), self.features, -1).sum(dim=2).mean()


AGENTS: dict[str, type[TransferAgent]] = {"QL": QLAgent, "SF-QL": SFQLAgent, "SFR-QL": SFRQLAgent}


def make_agent(
    algorithm: str, state_size: int, actions: int, features: int, config: TransferConfig, seed: int
) -> TransferAgent:
    """An agent by name; unknown names raise ValueError listing the valid ones."""
    if algorithm not in AGENTS:
        raise ValueError(f"unknown algorithm '{algorithm}'; valid: {', '.join(ALGORITHMS)}")
    return AGENTS[algorithm](state_size, actions, features, config, seed)
