"""Training the pose autoencoder that FGD and FD use, on the corpus's training split.

Smooth-L1 reconstruction of normalised 34-pose samples, Adam; the checkpoint keeps the weights, the mean
pose and the validation reconstruction error. `python -m ari_twin.learning.gesture.train_autoencoder
--corpus data/gesture_corpus --out runs/gesture_autoencoder.pt`.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
import torch

from ari_twin.base.checkpoint import CheckpointError, read_checkpoint, restore_modules, save_checkpoint
from ari_twin.learning.gesture.metrics import FEATURE_DIM, PoseAutoencoder
from ari_twin.learning.gesture.training_data import load_split

KIND = "gesture-autoencoder"


def train_autoencoder(
    corpus: Path, out: Path, epochs: int = 20, batch: int = 128, seed: int = 0, threads: int = 1
) -> dict:
    """Train, write the checkpoint to `out`, return {"epochs", "val_error", "wall_s"}."""
    torch.manual_seed(seed)
    torch.set_num_threads(threads)
    train = load_split(corpus, "train")
    mean = train.mean
    val = load_split(corpus, "val", mean)
    model = PoseAutoencoder()
    optimiser = torch.optim.Adam(model.parameters(), lr=1e-3)
    rng = np.random.default_rng(seed)
    poses = torch.from_numpy(train.poses)
    started = time.perf_counter()
    for _ in range(epochs):
        model.train()
        order = torch.from_numpy(rng.permutation(len(poses)))
        for k in range(0, len(order) - batch + 1, batch):
            x = poses[order[k : k + batch]]
            loss = torch.nn.functional.smooth_l1_loss(model(x), x, beta=0.1)
            optimiser.zero_grad(set_to_none=True)
            loss.backward()
            optimiser.step()
    error = reconstruction_error(model, val.poses)
    wall = time.perf_counter() - started
    state = {"model": model.state_dict(), "mean_pose": torch.from_numpy(mean), "val_error": error, "epochs": epochs}
    save_checkpoint(out, KIND, [FEATURE_DIM], state)
    return {"epochs": epochs, "val_error": error, "wall_s": round(wall, 1)}


@torch.no_grad()
def reconstruction_error(model: PoseAutoencoder, poses: np.ndarray) -> float:
    """Mean absolute reconstruction error of normalised poses (N, 34, 27)."""
    model.eval()
    x = torch.from_numpy(poses)
    return float((model(x) - x).abs().mean())


def load_autoencoder(path: Path | str) -> tuple[PoseAutoencoder, np.ndarray]:
    """The autoencoder of a checkpoint (eval mode) and the mean pose (27,) it was trained with."""
    state = read_checkpoint(path)
    if state.get("kind") != KIND:
        raise CheckpointError(f"{path} is not a {KIND} checkpoint")
    model = PoseAutoencoder()
    restore_modules(path, state, model=model)
    return model.eval(), state["mean_pose"].numpy()


def main() -> None:
    """Command line: --corpus, --out, --epochs."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--corpus", type=Path, required=True)
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--epochs", type=int, default=20)
    args = parser.parse_args()
    print(train_autoencoder(args.corpus, args.out, args.epochs))


if __name__ == "__main__":
    main()
