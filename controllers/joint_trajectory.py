"""Joint trajectory files: `.npz` with `joint_names` (J,), `t` (N,) [s], `q` (N, J) [rad], optional `qd`, `qdd`."""

from __future__ import annotations

import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ari_twin.base.atomic import atomic_output
from ari_twin.base.errors import MotionFileError

MAX_SAMPLES = 10_000_000  # longest trajectory a file may hold
MAX_DURATION_S = 3600.0


@dataclass(frozen=True)
class JointTrajectory:
    """Sampled joint trajectory: times (N,) [s], positions (N, J) [rad], optional velocities and accelerations."""

    joint_names: tuple[str, ...]
    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray | None = None
    qdd: np.ndarray | None = None

    def __post_init__(self) -> None:
        twice = sorted({name for name in self.joint_names if self.joint_names.count(name) > 1})
        if twice:
            raise MotionFileError(f"trajectory names joint(s) {twice} more than once")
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
        if self.t[-1] - self.t[0] > MAX_DURATION_S or n > MAX_SAMPLES:
            raise MotionFileError(
                f"trajectory of {n} samples over {self.t[-1] - self.t[0]:g} s is longer than "
                f"{MAX_SAMPLES} samples or {MAX_DURATION_S:g} s"
            )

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
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as err:
        if isinstance(err, MotionFileError):
            raise
        raise MotionFileError(f"{path}: cannot read trajectory ({err})") from err
    try:
        names = arrays["joint_names"]
        if names.ndim != 1 or names.dtype.kind not in "US":
            raise MotionFileError(f"'joint_names' must be a list of names, got {names.dtype} of shape {names.shape}")
        return JointTrajectory(
            tuple(str(n) for n in names),
            _numbers(arrays, "t"),
            _numbers(arrays, "q"),
            _numbers(arrays, "qd") if "qd" in arrays else None,
            _numbers(arrays, "qdd") if "qdd" in arrays else None,
        )
    except MotionFileError as err:
        raise MotionFileError(f"{path}: {err}") from err


def _numbers(arrays: dict[str, np.ndarray], name: str) -> np.ndarray:
    """Array `name` as floats; MotionFileError if it holds anything else."""
    if arrays[name].dtype.kind not in "biuf":
        raise MotionFileError(f"'{name}' must hold numbers, got {arrays[name].dtype}")
    return np.asarray(arrays[name], float)
