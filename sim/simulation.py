"""Stepping ARI's physics: a control step is a whole number of physics steps, and divergence is loud."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager

import mujoco
import numpy as np

from ari_twin.base.errors import ConfigError, SimulationDivergedError
from ari_twin.sim.robot import AriIndex, reset_to_home

Hook = Callable[[], None]

_WARNING_MEANING = {
    mujoco.mjtWarning.mjWARN_INERTIA: "a body's inertia is invalid",
    mujoco.mjtWarning.mjWARN_CONTACTFULL: "the contact buffer is full",
    mujoco.mjtWarning.mjWARN_CNSTRFULL: "the constraint buffer is full",
    mujoco.mjtWarning.mjWARN_BADQPOS: "qpos became non-finite or huge: the simulation diverged",
    mujoco.mjtWarning.mjWARN_BADQVEL: "qvel became non-finite or huge: the simulation diverged",
    mujoco.mjtWarning.mjWARN_BADQACC: "qacc became non-finite or huge: the simulation diverged",
    mujoco.mjtWarning.mjWARN_BADCTRL: "a control input was non-finite or huge",
}


def control_substeps(physics_dt_s: float, control_dt_s: float) -> int:
    """Physics steps per control step; the control period must be a whole multiple of the physics step."""
    if physics_dt_s <= 0 or control_dt_s <= 0:
        raise ConfigError(f"time steps must be positive, got physics {physics_dt_s} s and control {control_dt_s} s")
    ratio = control_dt_s / physics_dt_s
    substeps = round(ratio)
    if substeps < 1 or abs(ratio - substeps) > 1e-9 * ratio:
        raise ConfigError(
            f"control period {control_dt_s} s is not a whole multiple of the physics step {physics_dt_s} s"
        )
    return substeps


class Simulation:
    """A MuJoCo model and its data, stepped in control periods, with warnings turned into errors."""

    def __init__(
        self,
        model: mujoco.MjModel,
        *,
        control_dt_s: float = 0.01,
        prefix: str = "",
        base_pose: tuple[float, float, float] | None = None,
    ) -> None:
        self.model = model
        self.data = mujoco.MjData(model)
        self.control_dt_s = control_dt_s
        self.substeps = control_substeps(model.opt.timestep, control_dt_s)
        self.index = AriIndex.build(model, prefix)
        self.base_pose = base_pose
        # Hooks, named for when they run in each control period: before the physics steps (e.g. a world
        # moving its people), and after them, on the new state (e.g. a video recorder).
        self.before_control_period: list[Hook] = []
        self.after_control_period: list[Hook] = []
        self._warnings_seen = np.zeros(len(self.data.warning), dtype=int)
        self.reset()

    def reset(self) -> None:
        """Back to ARI's home pose (see sim.robot.reset_to_home), warning counters cleared."""
        reset_to_home(self.model, self.data, self.index, self.base_pose)
        self._warnings_seen[:] = self.data.warning.number

    @property
    def time_s(self) -> float:
        """Simulated time [s]."""
        return float(self.data.time)

    def step_control_period(self) -> None:
        """Run the before_control_period hooks, advance `substeps` physics steps with the ctrl written,
        check for divergence, then run the after_control_period hooks."""
        for hook in self.before_control_period:
            hook()
        for _ in range(self.substeps):
            mujoco.mj_step(self.model, self.data)
        self.raise_on_warning()
        for hook in self.after_control_period:
            hook()

    @contextmanager
    def attached(
        self, *, before_control_period: Hook | None = None, after_control_period: Hook | None = None
    ) -> Iterator[None]:
        """Run the given hooks every control period inside the `with` block only."""
        pairs = [(self.before_control_period, before_control_period), (self.after_control_period, after_control_period)]
        for hooks, hook in pairs:
            if hook is not None:
                hooks.append(hook)
        try:
            yield
        finally:
            for hooks, hook in pairs:
                if hook is not None:
                    hooks.remove(hook)

    def raise_on_warning(self) -> None:
        """Raise SimulationDivergedError if MuJoCo has issued any warning since the last check."""
        counts = np.array(self.data.warning.number)
        new = np.flatnonzero(counts > self._warnings_seen)
        self._warnings_seen[:] = counts
        if new.size:
            said = "; ".join(
                f"{mujoco.mjtWarning(int(i)).name}: {_WARNING_MEANING[mujoco.mjtWarning(int(i))]}"
                f" (info {self.data.warning[i].lastinfo})"
                for i in new
            )
            raise SimulationDivergedError(
                f"MuJoCo warning at t = {self.data.time:.3f} s: {said}; the state is kept for inspection, not reset"
            )
