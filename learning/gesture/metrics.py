"""D6.5's gesture metrics (eqs. 5.39-5.41) and the pose autoencoder whose features FGD and FD use.

- FGD: the Fréchet distance between Gaussians fitted to the autoencoder features of real and generated
  samples, |mu_r - mu_g|^2 + Tr(S_r + S_g - 2 (S_r S_g)^(1/2)) (Heusel et al.'s FID, as Yoon et al. 2020
  compute it; eq. 5.39 prints the first term as |mu_r - mu_g|^(1/2), a typo for the square).
- FD: the mean over samples of the summed absolute difference between the features of a real sample and
  of the sample generated for it (Yoon et al.'s feature distance; eq. 5.40 prints |mu_r - mu_g|).
- MAEJ: mean absolute error of the joint coordinates [m] (pose-format bone lengths, spine at the origin)
  over the 30 generated poses of every sample.
The autoencoder (`PoseAutoencoder`) is ours, trained on the corpus's training split: its feature scale is
not that of Yoon et al.'s autoencoder, which D6.5 used, so FGD values here are not comparable to Table 5.1.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg
import torch
from torch import nn

from ari_twin.gesture_retarget.pose_format import BONES
from ari_twin.learning.gesture.samples import SAMPLE_POSES, SEED_POSES

FEATURE_DIM = 32


class PoseAutoencoder(nn.Module):
    """34 poses (B, 34, 27) -> 32 features -> 34 poses: 1-D convolutions over time, as Yoon et al.'s."""

    def __init__(self) -> None:
        super().__init__()
        self.encoder = nn.Sequential(
            nn.Conv1d(27, 64, 3, padding=1),
            nn.BatchNorm1d(64),
            nn.LeakyReLU(0.2),
            nn.Conv1d(64, 64, 4, stride=2, padding=1),  # 34 -> 17
            nn.BatchNorm1d(64),
            nn.LeakyReLU(0.2),
            nn.Conv1d(64, 64, 3, stride=2, padding=1),  # 17 -> 9
            nn.BatchNorm1d(64),
            nn.LeakyReLU(0.2),
            nn.Flatten(),
            nn.Linear(64 * 9, 256),
            nn.LeakyReLU(0.2),
            nn.Linear(256, FEATURE_DIM),
        )
        self.decoder = nn.Sequential(
            nn.Linear(FEATURE_DIM, 256), nn.LeakyReLU(0.2), nn.Linear(256, 64 * 9), nn.Unflatten(1, (64, 9))
        )
        self.upsample = nn.Sequential(
            nn.ConvTranspose1d(64, 64, 3, stride=2, padding=1),  # 9 -> 17
            nn.BatchNorm1d(64),
            nn.LeakyReLU(0.2),
            nn.ConvTranspose1d(64, 64, 4, stride=2, padding=1),  # 17 -> 34
            nn.BatchNorm1d(64),
            nn.LeakyReLU(0.2),
            nn.Conv1d(64, 27, 3, padding=1),
        )

    def features(self, poses: torch.Tensor) -> torch.Tensor:
        """(B, 32) features of poses (B, 34, 27)."""
        return self.encoder(poses.transpose(1, 2))

    def forward(self, poses: torch.Tensor) -> torch.Tensor:
        """Reconstructed poses (B, 34, 27)."""
        return self.upsample(self.decoder(self.features(poses))).transpose(1, 2)


@torch.no_grad()
def autoencoder_features(model: PoseAutoencoder, poses: np.ndarray, batch: int = 1024) -> np.ndarray:
    """(N, 32) float64 features of normalised poses (N, 34, 27)."""
    model.eval()
    out = [
        model.features(torch.from_numpy(np.asarray(poses[k : k + batch], np.float32)))
        for k in range(0, len(poses), batch)
    ]
    return torch.cat(out).double().numpy()


def frechet_distance(real: np.ndarray, generated: np.ndarray) -> float:
    """Fréchet distance between Gaussians fitted to feature sets (N, F) and (M, F)."""
    mu_r, mu_g = real.mean(axis=0), generated.mean(axis=0)
    cov_r, cov_g = np.cov(real, rowvar=False), np.cov(generated, rowvar=False)
    root = scipy.linalg.sqrtm(cov_r @ cov_g)
    if not np.isfinite(root).all():  # near-singular product: regularise both, as FID implementations do
        offset = 1e-6 * np.eye(len(cov_r))
        root = scipy.linalg.sqrtm((cov_r + offset) @ (cov_g + offset))
    return float(np.sum((mu_r - mu_g) ** 2) + np.trace(cov_r + cov_g - 2 * np.real(root)))


def feature_distance(real: np.ndarray, generated: np.ndarray) -> float:
    """Mean over paired samples of the summed absolute feature difference (Yoon et al.'s FD)."""
    return float(np.abs(real - generated).sum(axis=1).mean())


def joint_positions(directions: np.ndarray) -> np.ndarray:
    """(..., 10, 3) joint positions [m] of unit directions (..., 9, 3), spine at the origin."""
    positions = np.zeros((*directions.shape[:-2], 10, 3))
    for b, (parent, child, length) in enumerate(BONES):
        positions[..., child, :] = positions[..., parent, :] + length * directions[..., b, :]
    return positions


def maej(real: np.ndarray, generated: np.ndarray) -> float:
    """Mean absolute joint-coordinate error [m] over the generated poses of unit directions (N, 34, 9, 3)."""
    window = slice(SEED_POSES, SAMPLE_POSES)
    return float(np.abs(joint_positions(real[:, window]) - joint_positions(generated[:, window])).mean())
