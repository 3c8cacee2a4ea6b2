"""D6.5's gesture GAN (§ 5.2, Figs. 5.7-5.8): style encoder, GRU and Transformer generators and discriminators.

Shapes: B samples, T = 34 poses of 27 numbers (9 bone directions, minus the training mean), L text tokens
of 384. A generator reads the 34 inputs [pose or zeros (27), bit b (1: seed pose, 0: to generate),
style (16)] and the text; it outputs 34 poses (B, 34, 27), the first four continuing the seed poses.
- GRU generator: the masked mean of the token embeddings joins every step's input; 4 bidirectional GRU
  layers of `hidden` units (the two directions summed, as Yoon et al. 2020 do); then FC(hidden),
  FC(hidden / 2) and a linear layer to 27.
- Transformer generator: the inputs projected to 384, sinusoidal positional encoding with dropout,
  6 decoder layers (8 heads, feed-forward `feedforward`) attending to the token embeddings as memory;
  then the same FC layers (384, 192) and the linear layer to 27.
- Style: the speaker's one-hot through FC layers to mu and log sigma^2 in R^16, reparameterised.
- GRU discriminator: three 1-D convolutions (27 -> 16 -> 8 -> 8, kernel 3: T shrinks to 28), 4
  bidirectional GRU layers of `hidden` (summed), FC(hidden -> 1) at each of the 28 steps and FC(28 -> 1).
- Transformer discriminator: 5 blocks of 3-head self-attention over the 27-d poses (27 = 3 x 9; a decoder
  block with no memory is an encoder block), feed-forward `feedforward`, positional encoding; FC(27 -> 1)
  at each step and FC(34 -> 1).
Discriminators output the probability (B,) that the poses are real.
"""

from __future__ import annotations

import math

import torch
from torch import nn

from ari_twin.learning.gesture.samples import SAMPLE_POSES, SEED_POSES
from ari_twin.learning.gesture.text_encoder import EMBEDDING_DIM

POSE_DIM = 27
STYLE_DIM = 16
INPUT_DIM = POSE_DIM + 1 + STYLE_DIM


class StyleEncoder(nn.Module):
    """Speaker id -> style (B, 16): one-hot, FC, then mu and log sigma^2, reparameterised."""

    speakers: int

    def __init__(self, speakers: int) -> None:
        super().__init__()
        self.speakers = speakers
        self.hidden = nn.Linear(speakers, STYLE_DIM)
        self.mu = nn.Linear(STYLE_DIM, STYLE_DIM)
        self.log_var = nn.Linear(STYLE_DIM, STYLE_DIM)

    def forward(
        self, speaker: torch.Tensor, generator: torch.Generator | None = None, sample: bool = True
    ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """(style, mu, log_var), each (B, 16); `sample=False` gives style = mu."""
        hidden = self.hidden(nn.functional.one_hot(speaker, self.speakers).float())
        mu, log_var = self.mu(hidden), self.log_var(hidden)
        if not sample:
            return mu, mu, log_var
        noise = torch.randn(mu.shape, generator=generator, dtype=mu.dtype, device=mu.device)
        return mu + noise * torch.exp(0.5 * log_var), mu, log_var


def seed_inputs(seed_poses: torch.Tensor, style: torch.Tensor) -> torch.Tensor:
    """The generators' 34 inputs (B, 34, 44): seed poses with b = 1, then zeros with b = 0, style at every step."""
    batch = seed_poses.shape[0]
    inputs = seed_poses.new_zeros((batch, SAMPLE_POSES, POSE_DIM + 1))
    inputs[:, :SEED_POSES, :POSE_DIM] = seed_poses
    inputs[:, :SEED_POSES, POSE_DIM] = 1.0
    return torch.cat([inputs, style[:, None].expand(batch, SAMPLE_POSES, STYLE_DIM)], dim=2)


def _head(width: int) -> nn.Sequential:
    """FC(width), FC(width / 2), then linear to the 27 pose numbers."""
    return nn.Sequential(
        nn.Linear(width, width),
        nn.LeakyReLU(0.2),
        nn.Linear(width, width // 2),
        nn.LeakyReLU(0.2),
        nn.Linear(width // 2, POSE_DIM),
    )


class PositionalEncoding(nn.Module):
    """Sinusoidal positional encoding (Vaswani et al. 2017) added to (B, T, D), then dropout."""

    table: torch.Tensor

    def __init__(self, width: int, length: int = SAMPLE_POSES, dropout: float = 0.1) -> None:
        super().__init__()
        position = torch.arange(length)[:, None]
        rate = torch.exp(torch.arange(0, width, 2) * (-math.log(10000.0) / width))
        table = torch.zeros(length, width)
        table[:, 0::2] = torch.sin(position * rate)
        table[:, 1::2] = torch.cos(position * rate[: width // 2])
        self.register_buffer("table", table)
        self.dropout = nn.Dropout(dropout)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.dropout(x + self.table[: x.shape[1]])


def _masked_mean(tokens: torch.Tensor, padding: torch.Tensor) -> torch.Tensor:
    keep = (~padding).float()[..., None]
    return (tokens * keep).sum(dim=1) / keep.sum(dim=1).clamp(min=1.0)


class GestureGenerator(nn.Module):
    """What both generators share: the speaker's style encoder. Called as
    `generator(seed_poses (B, 4, 27), tokens (B, L, 384), padding (B, L), style (B, 16))` -> poses (B, 34, 27)."""

    style: StyleEncoder


class GruGenerator(GestureGenerator):
    """D6.5's gru generator (module docstring); `hidden` is Table 5.1's Gen Dim."""

    def __init__(self, hidden: int, speakers: int, layers: int = 4, dropout: float = 0.2) -> None:
        super().__init__()
        self.style = StyleEncoder(speakers)
        self.hidden = hidden
        self.gru = nn.GRU(
            INPUT_DIM + EMBEDDING_DIM, hidden, layers, batch_first=True, bidirectional=True, dropout=dropout
        )
        self.head = _head(hidden)

    def forward(
        self, seed_poses: torch.Tensor, tokens: torch.Tensor, padding: torch.Tensor, style: torch.Tensor
    ) -> torch.Tensor:
        """Poses (B, 34, 27) from seed poses (B, 4, 27), tokens (B, L, 384), padding (B, L), style (B, 16)."""
        inputs = seed_inputs(seed_poses, style)
        sentence = _masked_mean(tokens, padding)[:, None].expand(-1, SAMPLE_POSES, -1)
        output, _ = self.gru(torch.cat([inputs, sentence], dim=2))
        return self.head(output[..., : self.hidden] + output[..., self.hidden :])


class TransformerGenerator(GestureGenerator):
    """D6.5's trans generator (module docstring); `feedforward` is Table 5.1's Gen Dim."""

    def __init__(self, feedforward: int, speakers: int, layers: int = 6, heads: int = 8, dropout: float = 0.1) -> None:
        super().__init__()
        self.style = StyleEncoder(speakers)
        self.project = nn.Linear(INPUT_DIM, EMBEDDING_DIM)
        self.position = PositionalEncoding(EMBEDDING_DIM, dropout=dropout)
        layer = nn.TransformerDecoderLayer(EMBEDDING_DIM, heads, feedforward, dropout, batch_first=True)
        self.decoder = nn.TransformerDecoder(layer, layers)
        self.head = _head(EMBEDDING_DIM)

    def forward(
        self, seed_poses: torch.Tensor, tokens: torch.Tensor, padding: torch.Tensor, style: torch.Tensor
    ) -> torch.Tensor:
        """Poses (B, 34, 27); arguments as GruGenerator's."""
        queries = self.position(self.project(seed_inputs(seed_poses, style)))
        return self.head(self.decoder(queries, tokens, memory_key_padding_mask=padding))


class GruDiscriminator(nn.Module):
    """D6.5's gru discriminator (module docstring); `hidden` is Table 5.1's Dis Dim."""

    def __init__(self, hidden: int, layers: int = 4, dropout: float = 0.3) -> None:
        super().__init__()
        self.hidden = hidden
        self.convolutions = nn.Sequential(
            nn.Conv1d(POSE_DIM, 16, 3),
            nn.BatchNorm1d(16),
            nn.LeakyReLU(0.2),
            nn.Conv1d(16, 8, 3),
            nn.BatchNorm1d(8),
            nn.LeakyReLU(0.2),
            nn.Conv1d(8, 8, 3),
        )
        self.gru = nn.GRU(8, hidden, layers, batch_first=True, bidirectional=True, dropout=dropout)
        self.per_step = nn.Linear(hidden, 1)
        self.over_time = nn.Linear(SAMPLE_POSES - 6, 1)

    def forward(self, poses: torch.Tensor) -> torch.Tensor:
        """P(real) (B,) of poses (B, 34, 27)."""
        features = self.convolutions(poses.transpose(1, 2)).transpose(1, 2)  # (B, 28, 8)
        output, _ = self.gru(features)
        steps = self.per_step(output[..., : self.hidden] + output[..., self.hidden :])[..., 0]
        return torch.sigmoid(self.over_time(steps)[:, 0])


class TransformerDiscriminator(nn.Module):
    """D6.5's trans discriminator (module docstring); `feedforward` is Table 5.1's Dis Dim."""

    def __init__(self, feedforward: int, layers: int = 5, heads: int = 3, dropout: float = 0.1) -> None:
        super().__init__()
        self.position = PositionalEncoding(POSE_DIM, dropout=dropout)
        layer = nn.TransformerEncoderLayer(POSE_DIM, heads, feedforward, dropout, batch_first=True)
        self.blocks = nn.TransformerEncoder(layer, layers, enable_nested_tensor=False)
        self.per_step = nn.Linear(POSE_DIM, 1)
        self.over_time = nn.Linear(SAMPLE_POSES, 1)

    def forward(self, poses: torch.Tensor) -> torch.Tensor:
        """P(real) (B,) of poses (B, 34, 27)."""
        steps = self.per_step(self.blocks(self.position(poses)))[..., 0]
        return torch.sigmoid(self.over_time(steps)[:, 0])
