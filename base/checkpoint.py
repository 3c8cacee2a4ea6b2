"""Checkpoints: written atomically with torch.save, read with torch.load(weights_only=True).

A checkpoint is a dict with a `kind` (the agent's class) and a `shape` (its sizes) that must match
the agent loading it; everything else is tensors, numbers and nested dicts of them. On disk it is
wrapped with the SHA-256 of its serialised bytes, checked before they are unpickled, so a damaged
file is refused instead of loading altered weights; sizes are checked against MAX_SIZE before any
network is built from them.
"""

from __future__ import annotations

import hashlib
import io
import pickle
from pathlib import Path

import torch

from ari_twin.base.atomic import atomic_output
from ari_twin.base.errors import AriTwinError


class CheckpointError(AriTwinError):
    """A checkpoint is missing, corrupt, or does not fit the agent."""


FORMAT = "ari-twin-checkpoint/2"
MAX_SIZE = 1 << 16  # largest size in a checkpoint's shape (observations, actions, latent, units)
_READ_ERRORS = (OSError, RuntimeError, EOFError, ValueError, TypeError, pickle.UnpicklingError)


def save_checkpoint(path: Path | str, kind: str, shape: list[int], state: dict) -> Path:
    """Write {kind, shape, **state} atomically, wrapped with its SHA-256."""
    buffer = io.BytesIO()
    torch.save({"kind": kind, "shape": list(shape), **state}, buffer)
    payload = buffer.getvalue()
    wrapper = {
        "format": FORMAT,
        "sha256": hashlib.sha256(payload).hexdigest(),
        "payload": torch.frombuffer(bytearray(payload), dtype=torch.uint8),
    }
    with atomic_output(path) as tmp:
        torch.save(wrapper, tmp)
    return Path(path)


def read_checkpoint(path: Path | str) -> dict:
    """The contents of a checkpoint file, its hash and shape checked; CheckpointError naming the problem."""
    try:
        wrapper = torch.load(path, weights_only=True)
    except _READ_ERRORS as err:
        raise CheckpointError(f"cannot read checkpoint {path}: {err}") from err
    if not isinstance(wrapper, dict) or wrapper.get("format") != FORMAT or not torch.is_tensor(wrapper.get("payload")):
        raise CheckpointError(f"{path} is not an ari-twin checkpoint ({FORMAT})")
    payload = wrapper["payload"].numpy().tobytes()
    if hashlib.sha256(payload).hexdigest() != wrapper.get("sha256"):
        raise CheckpointError(f"{path} is damaged: its contents do not match their SHA-256")
    try:
        state = torch.load(io.BytesIO(payload), weights_only=True)
    except _READ_ERRORS as err:
        raise CheckpointError(f"cannot read checkpoint {path}: {err}") from err
    shape = state.get("shape") if isinstance(state, dict) else None
    if not isinstance(shape, list) or not all(isinstance(n, int) and 0 <= n <= MAX_SIZE for n in shape):
        raise CheckpointError(f"{path}: shape {shape!r} is not a list of sizes in 0..{MAX_SIZE}")
    if "kind" not in state:
        raise CheckpointError(f"{path} is not an ari-twin checkpoint (no kind)")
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
