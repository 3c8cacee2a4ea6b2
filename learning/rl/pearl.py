"""PEARL (Rakelly et al. 2019) and RBF-PEARL (D6.5 section 5.1.3), on top of SAC.

- Context encoder: an MLP (3 x 200) maps each transition (s, a, r, s'), optionally followed by the step's
  reward components (`context_features`), to a Gaussian factor (mu, sigma^2); the posterior q(z | c) is
  their product (or, with `encoder="regression"`, an MLP of the context's least-squares task weights); its
  KL to N(0, I), summed over the tasks of the meta-batch as in PEARL's code and weighted by beta, joins the
  critic loss; the encoder learns through both (and, optionally, through a reward decoder that predicts the
  context's rewards from z and the features: `reward_decoder_weight`).
- Actor and twin critic (3 x 300) take (s, z~), with z~ = z (PEARL), an RBF layer's output
  z~_(j,i) = exp(-delta_(j,i) (z_j - c_(j,i))^2), k units per latent dimension (RBF-PEARL, centres
  and scales trainable or fixed), or a linear + ReLU layer with k d outputs (the parameter-matched
  PEARL baseline of D6.5). The actor sees z detached, as in PEARL. The critics bootstrap from their own
  Polyak copies (SAC v2) or, with `value_network`, from a target state value V as PEARL's code does.
- Meta-test (D6.5): explore a test task for 200 steps with z drawn from the prior, take z as the
  mean of the posterior means of that context, record one evaluation episode.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
import torch
from torch import nn

from ari_twin.base.checkpoint import CheckpointError, read_checkpoint, restore_modules, save_checkpoint
from ari_twin.learning.rl.networks import built_with, mlp
from ari_twin.learning.rl.sac import MAX_LAYER_WIDTH, SoftActorCritic, soft_update

Conditioning = Literal["pearl", "rbf", "matched"]
Encoder = Literal["factors", "regression"]
RIDGE = 1e-3  # epsilon of the regression encoder's ridge, relative to the features' mean square per row


@dataclass(frozen=True, kw_only=True)
class PEARLConfig:
    """Sizes and weights (D6.5 / PEARL defaults where they exist)."""

    latent: int = 5
    """d, the size of the task latent z."""
    conditioning: Conditioning = "pearl"
    """How z reaches actor and critic: pearl (z itself), rbf (RBF layer), matched (linear + ReLU, k d outputs)."""
    rbf_units: int = 9
    """k, RBF units (or matched-layer outputs) per latent dimension."""
    rbf_trainable: bool = True
    """Whether the RBF centres and scales learn."""
    encoder: Encoder = "factors"
    """How the context becomes q(z | c): factors (PEARL's product of per-row Gaussian factors) or regression
    (`RegressionEncoder`: needs context_features)."""
    encoder_hidden: tuple[int, ...] = (200, 200, 200)
    """Hidden layer widths of the context encoder."""
    hidden: tuple[int, ...] = (300, 300, 300)
    """Hidden layer widths of actor and each critic."""
    kl_weight: float = 0.1
    """beta, the weight of KL(q(z | c) || N(0, I)) in the critic loss."""
    learning_rate: float = 3e-4
    """Adam step size of every network."""
    discount: float = 0.99
    """gamma, in [0, 1)."""
    polyak: float = 0.005
    """tau: the target critic's step toward the critic per update."""
    reward_scale: float = 5.0
    """Rewards are multiplied by this before the critic sees them."""
    fixed_alpha: float | None = None
    """The entropy temperature held fixed (> 0); None: learned toward the entropy -|A| (SAC's automatic
    temperature). PEARL's code holds it at 1 and sets the trade-off by reward_scale instead."""
    anchor_weight: float = 0.0
    """w of the actor's pull toward the zero action (`SoftActorCritic.policy_improvement_step`); with residual
    actions the zero action is the script's, so w > 0 is behaviour regularisation toward it. 0: PEARL's."""
    context_features: int = 0
    """F, reward features appended to every context row after (s, a, r, s'): the step's reward components,
    whose weights are the task (successor features' known features, Barreto et al. 2017). 0: PEARL's rows."""
    reward_decoder_weight: float = 0.0
    """lambda of a reward-prediction loss on the encoder (needs context_features): an MLP (2 x 64) predicts
    each context row's reward from (z, its features) with z drawn from that context's posterior, and
    lambda times its mean squared error joins the critic loss (VariBAD's reward decoder, Zintgraf et al.
    2020), so that z must hold what tells the tasks' rewards apart. 0: PEARL's encoder, trained by the critic."""
    value_network: bool = False
    """True: PEARL's critics (SAC v1, Haarnoja et al. 2018a): a state value V(s, z) (same widths) trained toward
    min Q(s, a~pi) - alpha log pi, and the twin Q toward r + gamma V_target(s'), V_target a Polyak copy of V.
    False: the twin Q toward their own Polyak copies (SAC v2, Haarnoja et al. 2018b), no V. (With V those
    copies are still built, so the networks drawn before V are the same either way, but never used.)"""

    def validate(self) -> None:
        """Raise ValueError before any training on bad values."""
        sizes = [*self.hidden, *self.encoder_hidden]
        if max(sizes, default=1) > MAX_LAYER_WIDTH:
            raise ValueError(f"layer widths must be at most {MAX_LAYER_WIDTH}, got {sizes}")
        if self.latent < 1 or self.rbf_units < 1:
            raise ValueError(f"latent size and rbf_units (k) must be >= 1, got {self.latent}, {self.rbf_units}")
        if self.conditioning not in ("pearl", "rbf", "matched"):
            raise ValueError(f"unknown conditioning '{self.conditioning}'; valid: pearl, rbf, matched")
        weights = (self.kl_weight, self.anchor_weight, self.context_features, self.reward_decoder_weight)
        if min(weights) < 0 or self.learning_rate <= 0:
            raise ValueError(
                "kl_weight, anchor_weight, context_features and reward_decoder_weight must be >= 0, learning_rate > 0"
            )
        if self.fixed_alpha is not None and not self.fixed_alpha > 0:
            raise ValueError(f"fixed_alpha must be > 0 or None (learned), got {self.fixed_alpha}")
        if self.reward_decoder_weight and not self.context_features:
            raise ValueError("reward_decoder_weight > 0 needs context_features > 0 (the decoder reads the features)")
        if self.encoder not in ("factors", "regression"):
            raise ValueError(f"unknown encoder '{self.encoder}'; valid: factors, regression")
        if self.encoder == "regression" and not self.context_features:
            raise ValueError("encoder 'regression' needs context_features > 0 (it regresses rewards on them)")


class RBFLayer(nn.Module):
    """z (B, d) -> (B, d k): k Gaussian units per latent dimension, centres spread over [-2, 2]."""

    def __init__(self, latent: int, units: int, trainable: bool = True) -> None:
        super().__init__()
        centres = torch.linspace(-2.0, 2.0, units).repeat(latent, 1)  # (d, k)
        spacing = 4.0 / max(units - 1, 1)
        log_scale = torch.full((latent, units), float(np.log(1.0 / spacing**2)))  # delta = 1 / spacing^2
        self.centres = nn.Parameter(centres, requires_grad=trainable)
        self.log_scale = nn.Parameter(log_scale, requires_grad=trainable)

    def forward(self, z: torch.Tensor) -> torch.Tensor:
        return torch.exp(-self.log_scale.exp() * (z[..., None] - self.centres) ** 2).flatten(-2)


def task_conditioning(config: PEARLConfig, generator: torch.Generator) -> tuple[nn.Module, int]:
    """The module between z and the actor/critic (initial weights from `generator`), and its output size."""
    d, k = config.latent, config.rbf_units
    if config.conditioning == "rbf":
        return RBFLayer(d, k, config.rbf_trainable), d * k
    if config.conditioning == "matched":
        return built_with(generator, lambda: nn.Sequential(nn.Linear(d, d * k), nn.ReLU())), d * k
    return nn.Identity(), d


def factor_variance(raw: torch.Tensor) -> torch.Tensor:
    """An encoder's raw variance outputs -> positive variances (softplus, floored at 1e-7)."""
    return nn.functional.softplus(raw).clamp(min=1e-7)


def rewards_and_features(context: torch.Tensor, reward_column: int, features: int) -> tuple[torch.Tensor, torch.Tensor]:
    """Context rows (..., T, C) ending in `features` reward features -> their rewards (..., T) and features
    (..., T, F)."""
    return context[..., reward_column], context[..., -features:]


class ContextEncoder(nn.Module):
    """Context rows (T, C) ((s, a, r, s'), and features) -> posterior mean and variance (d,) each, product of
    factors."""

    def __init__(self, transition: int, latent: int, hidden: tuple[int, ...]) -> None:
        super().__init__()
        self.net = mlp(transition, hidden, 2 * latent)
        self.latent = latent

    def forward(self, context: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """context (..., T, C) -> (mean (..., d), variance (..., d))."""
        mu, raw = self.net(context).split(self.latent, dim=-1)
        variance = factor_variance(raw)
        precision = (1.0 / variance).sum(dim=-2)
        posterior_variance = 1.0 / precision
        return posterior_variance * (mu / variance).sum(dim=-2), posterior_variance


class RegressionEncoder(nn.Module):
    """Context rows (T, C) ending in F reward features -> posterior mean and variance (d,) each: the ridge
    least-squares weights w^ = (Phi^T Phi / T + eps I)^-1 Phi^T r / T of the rows' rewards r (T,) on their
    features Phi (T, F) (eps = RIDGE x the features' mean square), mapped by an MLP.

    A product of diagonal Gaussian factors, one per row, cannot solve for weights that each row only
    constrains in one combination (r = w . phi): its mean is a precision-weighted average of per-row
    guesses. Pooling first, as Conditional Neural Processes do (Garnelo et al. 2018), lets the encoder
    read the task where rewards are linear in known features (successor features, Barreto et al. 2017).
    """

    def __init__(self, reward_column: int, features: int, latent: int, hidden: tuple[int, ...]) -> None:
        super().__init__()
        self.net = mlp(features, hidden, 2 * latent)
        self.reward_column, self.features, self.latent = reward_column, features, latent

    def forward(self, context: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """context (..., T, C) -> (mean (..., d), variance (..., d))."""
        mu, raw = self.net(self.task_weights(context)).split(self.latent, dim=-1)
        return mu, factor_variance(raw)

    def task_weights(self, context: torch.Tensor) -> torch.Tensor:
        """context (..., T, C) -> w^ (..., F), solved in float64."""
        reward, features = rewards_and_features(context, self.reward_column, self.features)
        phi, reward = features.double(), reward.double()
        rows = context.shape[-2]
        gram = phi.mT @ phi / rows
        ridge = RIDGE * gram.diagonal(dim1=-2, dim2=-1).mean(-1).clamp(min=1e-6)
        gram = gram + ridge[..., None, None] * torch.eye(self.features, dtype=torch.float64)
        return torch.linalg.solve(gram, (phi.mT @ reward[..., None] / rows))[..., 0].to(context.dtype)


class PEARL(SoftActorCritic):
    """PEARL / RBF-PEARL agent: encoder, task conditioning, SAC actor and critic conditioned on z."""

    def __init__(self, observations: int, actions: int, config: PEARLConfig | None = None, seed: int = 0) -> None:
        self.config = config or PEARLConfig()
        self.config.validate()
        self.generator = torch.Generator().manual_seed(seed)
        c = self.config
        self.context_width = 2 * observations + actions + 1 + c.context_features  # C of a context row
        self._reward_column = observations + actions  # where a context row holds r
        self.encoder: ContextEncoder | RegressionEncoder = built_with(
            self.generator,
            lambda: (
                RegressionEncoder(self._reward_column, c.context_features, c.latent, c.encoder_hidden)
                if c.encoder == "regression"
                else ContextEncoder(self.context_width, c.latent, c.encoder_hidden)
            ),
        )
        self.conditioning, conditioned = task_conditioning(c, self.generator)
        alpha, target_entropy = (1.0, -float(actions)) if c.fixed_alpha is None else (c.fixed_alpha, None)
        self._build_actor_critic(observations + conditioned, actions, c.hidden, alpha, target_entropy)
        self.reward_decoder: nn.Module | None = None  # (z, features) -> reward, with reward_decoder_weight > 0
        if c.reward_decoder_weight:
            self.reward_decoder = built_with(self.generator, lambda: mlp(c.latent + c.context_features, (64, 64), 1))
        self.value: nn.Module | None = None  # V(s, z~) -> (B, 1) and its Polyak copy, with value_network
        self.value_target: nn.Module | None = None
        if c.value_network:
            inputs = observations + conditioned
            self.value = built_with(self.generator, lambda: mlp(inputs, c.hidden, 1))
            self.value_target = built_with(self.generator, lambda: mlp(inputs, c.hidden, 1))
            self.value_target.load_state_dict(self.value.state_dict())
            self.value_target.requires_grad_(False)
            self.value_optimizer = torch.optim.Adam(self.value.parameters(), lr=c.learning_rate)
        critic_parameters = [*self.critic.parameters(), *self.encoder.parameters(), *self.conditioning.parameters()]
        if self.reward_decoder is not None:
            critic_parameters += list(self.reward_decoder.parameters())
        self.critic_optimizer = torch.optim.Adam(critic_parameters, lr=c.learning_rate)
        self.actor_optimizer = torch.optim.Adam(self.actor.parameters(), lr=c.learning_rate)
        self.alpha_optimizer = torch.optim.Adam([self.log_alpha], lr=c.learning_rate)
        self.latent = c.latent
        self.observations = observations  # the observation size it was built for
        self._shape = [observations, actions, c.latent, c.rbf_units]

    def prior_sample(self, rng: np.random.Generator) -> np.ndarray:
        """z ~ N(0, I), (d,)."""
        return rng.standard_normal(self.latent).astype(np.float32)

    def posterior(self, context: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Posterior mean and variance (d,) from transitions (T, C)."""
        with torch.no_grad():
            mean, variance = self.encoder(torch.as_tensor(context, dtype=torch.float32))
        return mean.numpy(), variance.numpy()

    def act(
        self, obs: np.ndarray, z: np.ndarray, deterministic: bool = False, generator: torch.Generator | None = None
    ) -> np.ndarray:
        """An action in [-1, 1]^A for observation (S,) and latent z (d,); the policy noise comes from `generator`
        (the agent's own, the training stream, if None: evaluations pass theirs)."""
        with torch.no_grad():
            features = self.conditioning(torch.as_tensor(z, dtype=torch.float32)[None])
            x = torch.cat([torch.as_tensor(obs, dtype=torch.float32)[None], features], dim=-1)
            action, _ = self.actor(x, deterministic, generator or self.generator)
        return action[0].numpy()

    def update(self, context: torch.Tensor, batch: dict[str, torch.Tensor]) -> dict[str, float]:
        """One meta-gradient step. context (M, T, C) per task; batch fields (M, B, ...) of the same tasks."""
        c = self.config
        mean, variance = self.encoder(context)  # (M, d)
        z = mean + variance.sqrt() * torch.randn(mean.shape, generator=self.generator)
        kl = 0.5 * (variance + mean**2 - 1.0 - variance.log()).sum()  # over the meta-batch's tasks, as PEARL
        m, b = batch["obs"].shape[:2]
        task = self.conditioning(z)[:, None, :].expand(m, b, -1).reshape(m * b, -1)
        obs = batch["obs"].reshape(m * b, -1)
        next_obs = batch["next_obs"].reshape(m * b, -1)
        action = batch["action"].reshape(m * b, -1)
        reward = batch["reward"].reshape(m * b) * c.reward_scale
        done = batch["done"].reshape(m * b)
        alpha = self.log_alpha.exp().detach()
        target = reward + c.discount * (1 - done) * self._next_value(torch.cat([next_obs, task.detach()], -1), alpha)
        q1, q2 = self.critic(torch.cat([obs, task], -1), action)
        critic_loss = nn.functional.mse_loss(q1, target) + nn.functional.mse_loss(q2, target) + c.kl_weight * kl
        extra = {}
        if self.reward_decoder is not None:
            prediction_loss = self._reward_prediction_loss(self.reward_decoder, context, z)
            critic_loss = critic_loss + c.reward_decoder_weight * prediction_loss
            extra["reward_prediction_loss"] = prediction_loss.item()
        self.critic_optimizer.zero_grad()
        critic_loss.backward()
        self.critic_optimizer.step()

        actor_input = torch.cat([obs, task.detach()], -1)
        if self.value is not None and self.value_target is not None:
            extra["value_loss"] = self._value_step(self.value, actor_input, alpha)
            soft_update(list(self.value_target.parameters()), list(self.value.parameters()), c.polyak)
        else:
            soft_update(list(self.critic_target.parameters()), list(self.critic.parameters()), c.polyak)
        actor_loss = self.policy_improvement_step(actor_input, c.anchor_weight)
        self.updates += 1
        return {"critic_loss": critic_loss.item(), "actor_loss": actor_loss, "kl": kl.item(), **extra}

    def _next_value(self, next_input: torch.Tensor, alpha: torch.Tensor) -> torch.Tensor:
        """The soft value (B,) of next inputs (s', z~) the critics' targets bootstrap from: V_target(s', z~)
        with value_network, else min Q_target(s', a') - alpha log pi(a' | s', z~), a' ~ pi."""
        with torch.no_grad():
            if self.value_target is not None:
                return self.value_target(next_input)[:, 0]
            next_action, next_log_prob = self.actor(next_input, generator=self.generator)
            return torch.minimum(*self.critic_target(next_input, next_action)) - alpha * next_log_prob

    def _value_step(self, value: nn.Module, actor_input: torch.Tensor, alpha: torch.Tensor) -> float:
        """One step of V(s, z~) toward min Q(s, a) - alpha log pi(a | s, z~), a ~ pi, with the critics just
        updated (PEARL's order); returns V's mean squared error."""
        with torch.no_grad():
            new_action, log_prob = self.actor(actor_input, generator=self.generator)
            target = torch.minimum(*self.critic(actor_input, new_action)) - alpha * log_prob
        loss = nn.functional.mse_loss(value(actor_input)[:, 0], target)
        self.value_optimizer.zero_grad()
        loss.backward()
        self.value_optimizer.step()
        return loss.item()

    def _reward_prediction_loss(self, decoder: nn.Module, context: torch.Tensor, z: torch.Tensor) -> torch.Tensor:
        """Mean squared error of `decoder`'s rewards for context rows (M, T, C) given each task's z (M, d)."""
        reward, features = rewards_and_features(context, self._reward_column, self.config.context_features)
        latent = z[:, None, :].expand(-1, context.shape[1], -1)
        predicted = decoder(torch.cat([latent, features], -1))[..., 0]
        return nn.functional.mse_loss(predicted, reward)

    def _modules(self) -> dict[str, Any]:
        extra: dict[str, Any] = {} if self.reward_decoder is None else {"reward_decoder": self.reward_decoder}
        if self.value is not None:
            extra.update(value=self.value, value_target=self.value_target, value_optimizer=self.value_optimizer)
        return {"encoder": self.encoder, "conditioning": self.conditioning, **extra, **super()._modules()}

    def _identity(self) -> tuple[str, list[int]]:
        critics = "/V" if self.config.value_network else ""  # a V checkpoint loads only into a V agent, and back
        return f"PEARL/{self.config.conditioning}{critics}", self._shape

    def save_policy(self, path: Path | str, metadata: dict | None = None) -> Path:
        """Write what acting needs (encoder, task conditioning, actor), the config and `metadata` (e.g. the env)."""
        state = {name: getattr(self, name).state_dict() for name in POLICY_MODULES}
        state.update(config=dataclasses.asdict(self.config), metadata=dict(metadata or {}))
        return save_checkpoint(path, "PEARL-policy", self._shape, state)

    @classmethod
    def from_policy(cls, path: Path | str) -> tuple[PEARL, dict]:
        """An agent rebuilt from save_policy(), and the metadata saved with it."""
        state = read_checkpoint(path)
        if state["kind"] != "PEARL-policy":
            raise CheckpointError(f"{path} holds a {state['kind']!r} checkpoint, not a PEARL policy")
        observations, actions, _, _ = state["shape"]
        config = dict(state["config"])
        config.update({k: tuple(config[k]) for k in ("encoder_hidden", "hidden")})
        agent = cls(int(observations), int(actions), PEARLConfig(**config))
        restore_modules(path, state, **{name: getattr(agent, name) for name in POLICY_MODULES})
        return agent, dict(state["metadata"])


POLICY_MODULES = ("encoder", "conditioning", "actor")
