"""Network building blocks: MLPs, one small MLP per discrete action evaluated together, and seeded
initialisation from an explicit torch.Generator (the global RNG is neither read nor changed)."""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from typing import TypeVar

import torch
from torch import nn

M = TypeVar("M", bound=nn.Module)


def built_with(generator: torch.Generator, factory: Callable[[], M]) -> M:
    """`factory()` with every nn.Linear inside drawn from `generator`, in registration order, with torch's
    default initialisation (weights Kaiming-uniform, a = sqrt(5); biases U(+-1/sqrt(fan_in))).

    The global RNG, which nn.Linear's constructor draws from, is restored afterwards.
    """
    with torch.random.fork_rng(devices=[]):
        module = factory()
    for layer in module.modules():
        if isinstance(layer, nn.Linear):
            nn.init.kaiming_uniform_(layer.weight, a=math.sqrt(5), generator=generator)
            if layer.bias is not None:
                bound = 1 / math.sqrt(layer.in_features)
                nn.init.uniform_(layer.bias, -bound, bound, generator=generator)
    return module


def mlp(inputs: int, hidden: tuple[int, ...], outputs: int) -> nn.Sequential:
    """Fully connected network with biases and ReLU between layers; no activation on the output."""
    layers: list[nn.Module] = []
    sizes = (inputs, *hidden)
    for a, b in itertools.pairwise(sizes):
        layers += [nn.Linear(a, b), nn.ReLU()]
    layers.append(nn.Linear(sizes[-1], outputs))
    return nn.Sequential(*layers)


class PerActionMLP(nn.Module):
    """A separate MLP for each of A actions, computed in one batched pass: (B, in) -> (B, A, out)."""

    def __init__(
        self, inputs: int, hidden: tuple[int, ...], outputs: int, actions: int, generator: torch.Generator
    ) -> None:
        super().__init__()
        sizes = (inputs, *hidden, outputs)
        self.weights = nn.ParameterList()
        self.biases = nn.ParameterList()
        for a, b in itertools.pairwise(sizes):
            bound = 1 / math.sqrt(a)  # torch.nn.Linear's default initialisation
            self.weights.append(nn.Parameter(torch.empty(actions, a, b).uniform_(-bound, bound, generator=generator)))
            self.biases.append(nn.Parameter(torch.empty(actions, 1, b).uniform_(-bound, bound, generator=generator)))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """x (B, in) -> (B, A, out)."""
        h = x.unsqueeze(0).expand(self.weights[0].shape[0], -1, -1)  # (A, B, in)
        for k, (w, b) in enumerate(zip(self.weights, self.biases)):
            h = torch.baddbmm(b, h, w)
            if k < len(self.weights) - 1:
                h = torch.relu(h)
        return h.transpose(0, 1)
