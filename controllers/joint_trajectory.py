"""Joint trajectory files: `.npz` with `joint_names` (J,), `t` (N,) [s], `q` (N, J) [rad], optional `qd`, `qdd`."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ari_twin.base.atomic import atomic_output
from ari_twin.base.errors import MotionFileError


@dataclass(frozen=True)
class JointTrajectory:
    """Sampled joint trajectory: times (N,) [s], positions (N, J) [rad], optional velocities and accelerations."""

    joint_names: tuple[str, ...]
    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray | None = None
    qdd: np.ndarray | None = None

    def __post_init__(self) -> None:
        n, j = len(self.t), len(self.joint_names)
        if self.t.ndim != 1 or n == 0:
            raise MotionFileError(f"trajectory times must be a non-empty (N,) array, got shape {self.t.shape}")
        for name in ("q", "qd", "qdd"):
            value = getattr(self, name)
            if value is not None and value.shape != (n, j):
                raise MotionFileError(f"trajectory '{name}' must have shape ({n}, {j}), got {value.shape}")
            if value is not None and not np.isfinite(value).all():
                row, col = np.argwhere(~np.isfinite(value))[0]
                raise MotionFileError(
                    f"trajectory '{name}' is not finite at sample {row}, joint '{self.joint_names[col]}'"
                )
        if not np.isfinite(self.t).all() or np.any(np.diff(self.t) <= 0):
            k = int(np.argmax(~(np.diff(self.t) > 0))) + 1 if n > 1 else 0
            raise MotionFileError(f"trajectory times must be finite and increasing (sample {k})")

    @property
    def duration_s(self) -> float:
        """Last time minus first [s]."""
        return float(self.t[-1] - self.t[0])

    def sample(self, time_s: float) -> tuple[np.ndarray, np.ndarray]:
        """Position and velocity (J,) at a time, interpolated linearly between samples.

        Without `qd` the velocity is the segment's slope. Times outside the trajectory give its
        first or last sample.
        """
        if len(self.t) == 1:
            return self.q[0].copy(), np.zeros(len(self.joint_names))
        k = int(np.clip(np.searchsorted(self.t, time_s, side="right") - 1, 0, len(self.t) - 2))
        a = float(np.clip((time_s - self.t[k]) / (self.t[k + 1] - self.t[k]), 0.0, 1.0))

        def blend(values: np.ndarray) -> np.ndarray:
            return (1 - a) * values[k] + a * values[k + 1]

        qd = blend(self.qd) if self.qd is not None else (self.q[k + 1] - self.q[k]) / (self.t[k + 1] - self.t[k])
        return blend(self.q), qd


def save_trajectory(path: Path | str, trajectory: JointTrajectory) -> Path:
    """Write a trajectory `.npz` atomically."""
    path = Path(path)
    if path.suffix != ".npz":
        raise MotionFileError(f"trajectory files are .npz, got '{path}'")
    arrays: dict[str, Any] = {"joint_names": np.array(trajectory.joint_names), "t": trajectory.t, "q": trajectory.q}
    arrays.update({k: v for k in ("qd", "qdd") if (v := getattr(trajectory, k)) is not None})
    with atomic_output(path) as tmp, tmp.open("wb") as f:
        np.savez(f, **arrays)
    return path


def load_trajectory(path: Path | str) -> JointTrajectory:
    """Read a trajectory `.npz`; errors name the file and what is wrong."""
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as archive:
            missing = [k for k in ("joint_names", "t", "q") if k not in archive]
            if missing:
                raise MotionFileError(f"{path}: missing array(s) {missing}; found {list(archive)}")
            arrays = {k: archive[k] for k in archive.files}
    except (OSError, ValueError) as err:
        if isinstance(err, MotionFileError):
            raise
        raise MotionFileError(f"{path}: cannot read trajectory ({err})") from err
    try:
        return JointTrajectory(
            tuple(str(n) for n in arrays["joint_names"]),
            np.asarray(arrays["t"], float),
            np.asarray(arrays["q"], float),
            np.asarray(arrays["qd"], float) if "qd" in arrays else None,
            np.asarray(arrays["qdd"], float) if "qdd" in arrays else None,
        )
    except MotionFileError as err:
        raise MotionFileError(f"{path}: {err}") from err
