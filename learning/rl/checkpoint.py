"""Checkpoints: written atomically with torch.save, read with torch.load(weights_only=True).

A checkpoint is a dict with a `kind` (the agent's class) and a `shape` (its sizes) that must match
the agent loading it; everything else is tensors, numbers and nested dicts of them.
"""

from __future__ import annotations

import pickle
from pathlib import Path

import torch

from ari_twin.base.atomic import atomic_output
from ari_twin.base.errors import AriTwinError


class CheckpointError(AriTwinError):
    """A checkpoint is missing, corrupt, or does not fit the agent."""


def save_checkpoint(path: Path | str, kind: str, shape: list[int], state: dict) -> Path:
    """Write {kind, shape, **state} atomically."""
    with atomic_output(path) as tmp:
        torch.save({"kind": kind, "shape": list(shape), **state}, tmp)
    return Path(path)


def read_checkpoint(path: Path | str) -> dict:
    """The raw contents of a checkpoint file; CheckpointError if it cannot be read."""
    try:
        state = torch.load(path, weights_only=True)
    except (OSError, RuntimeError, EOFError, ValueError, pickle.UnpicklingError) as err:
        raise CheckpointError(f"cannot read checkpoint {path}: {err}") from err
    if not isinstance(state, dict) or "kind" not in state:
        raise CheckpointError(f"{path} is not an ari-twin checkpoint")
    return state


def load_checkpoint(path: Path | str, kind: str, shape: list[int]) -> dict:
    """Read a checkpoint made by save_checkpoint for the same kind and shape of agent."""
    state = read_checkpoint(path)
    if not isinstance(state, dict) or state.get("kind") != kind or list(state.get("shape", [])) != list(shape):
        found = (state.get("kind"), state.get("shape")) if isinstance(state, dict) else "not a checkpoint"
        raise CheckpointError(f"checkpoint {path} is for {found}, this agent is ({kind!r}, {list(shape)})")
    return state


def restore_modules(path: Path | str, state: dict, **targets: torch.nn.Module | torch.optim.Optimizer) -> None:
    """load_state_dict of each named module or optimiser from state[name]; errors name the checkpoint."""
    try:
        for name, target in targets.items():
            target.load_state_dict(state[name])
    except (KeyError, RuntimeError, ValueError) as err:
        raise CheckpointError(f"checkpoint {path} does not fit this agent: {err}") from err
