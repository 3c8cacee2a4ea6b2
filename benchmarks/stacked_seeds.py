"""Would stacking seeds help? S critics of PEARL's size trained in one process as one batched network
(weights (S, in, out), one baddbmm per layer) against S separate networks, one torch thread.

A gradient step here is one critic's forward, backward and Adam step on 512 transitions (meta-batch 8 x
batch 64), for the navigation input (38 observations + 25 RBF features + 2 actions) and the gaze input
(996 + 27 + 2). Run: `.venv/bin/python -m benchmarks.stacked_seeds`.
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Callable

import torch
from torch import nn

HIDDEN, LAYERS, BATCH = 300, 3, 512
INPUTS = {"navigation": 38 + 25 + 2, "gaze": 996 + 27 + 2}


class StackedMLP(nn.Module):
    """S independent MLPs (in -> 3 x 300 -> 1) computed together: x (S, B, in) -> (S, B, 1)."""

    def __init__(self, seeds: int, inputs: int, generator: torch.Generator) -> None:
        super().__init__()
        sizes = [inputs, *[HIDDEN] * LAYERS, 1]
        self.weights = nn.ParameterList(
            nn.Parameter(torch.empty(seeds, a, b).uniform_(-(a**-0.5), a**-0.5, generator=generator))
            for a, b in itertools.pairwise(sizes)
        )
        self.biases = nn.ParameterList(nn.Parameter(torch.zeros(seeds, 1, b)) for b in sizes[1:])

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        for k, (w, b) in enumerate(zip(self.weights, self.biases)):
            x = torch.baddbmm(b, x, w)
            x = torch.relu(x) if k < LAYERS else x
        return x


def critic(inputs: int) -> nn.Sequential:
    """One critic: in -> 3 x 300 (ReLU) -> 1."""
    sizes = [inputs, *[HIDDEN] * LAYERS]
    layers = itertools.chain.from_iterable((nn.Linear(a, b), nn.ReLU()) for a, b in itertools.pairwise(sizes))
    return nn.Sequential(*layers, nn.Linear(HIDDEN, 1))


def steps_per_s(step: Callable[[], None], steps: int = 20, repeats: int = 3) -> float:
    """Best of `repeats` of `steps` calls of step(), per second."""
    step()
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(steps):
            step()
        best = min(best, time.perf_counter() - start)
    return steps / best


def compare(seeds: int, inputs: int, generator: torch.Generator) -> tuple[float, float]:
    """Seed-steps/s of `seeds` separate critics and of one stacked critic of `seeds`."""
    nets = [critic(inputs) for _ in range(seeds)]
    xs = [torch.randn(BATCH, inputs, generator=generator) for _ in range(seeds)]
    optimisers = [torch.optim.Adam(n.parameters(), lr=3e-4) for n in nets]
    stacked = StackedMLP(seeds, inputs, generator)
    stacked_optimiser = torch.optim.Adam(stacked.parameters(), lr=3e-4)
    x = torch.stack(xs)

    def step_separate() -> None:
        for net, xi, optimiser in zip(nets, xs, optimisers):
            optimiser.zero_grad()
            (net(xi) ** 2).mean().backward()
            optimiser.step()

    def step_stacked() -> None:
        stacked_optimiser.zero_grad()
        (stacked(x) ** 2).mean(dim=(1, 2)).sum().backward()  # the sum of S independent losses
        stacked_optimiser.step()

    return seeds * steps_per_s(step_separate), seeds * steps_per_s(step_stacked)


def main() -> None:
    """Print the table (Markdown) for BENCHMARKS.md."""
    torch.set_num_threads(1)
    generator = torch.Generator().manual_seed(0)
    print("| input | seeds | separate networks, seed-steps/s | stacked, seed-steps/s | gain |")
    print("|---|---|---|---|---|")
    for name, inputs in INPUTS.items():
        for seeds in (1, 2, 4):
            a, b = compare(seeds, inputs, generator)
            print(f"| {name} ({inputs}) | {seeds} | {a:.0f} | {b:.0f} | {b / a:.2f}x |")


if __name__ == "__main__":
    main()
