"""A safety shield around any navigation policy (after Alshiekh et al. 2018, "Safe reinforcement learning via
shielding", in a predictive form): the policy's command is driven unless, held for `horizon_s` with the people
walking on at their present velocities (what the policy's observation shows), the robot's disc would come
within `margin_m` of a person or a wall. Then the robot drives, of the commands it can reach within one step
(the dynamic window) that stay clear, the one nearest the policy's (each command axis scaled by the window's
span; `replacement="nearest"`), or the one the dynamic-window planner scores best (progress to the goal, gap,
speed: `peers.dwa_scores`; `replacement="dwa"`, a simplex-style fallback controller, after Sha 2001, "Using
simplicity to control complexity"), or, when none stays clear, the one that keeps the largest gap.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from ari_twin.learning.navigation.episode import NavState
from ari_twin.learning.navigation.peers import NavPolicy, dwa_scores, predicted_clearances
from ari_twin.learning.navigation.robots import Robot

# Chosen for the published CrowdNav policy by learning.experiments.shield_sweep (results/shield_sweep): the
# look-ahead and margin on 500 episodes of seed 2, the replacement on 500 of seed 3 (neither validation's 1 nor
# the test's 0). Until 2026-12-21: 1 s, 0.1 m, nearest (chosen on 200 episodes of seed 2 for the earlier policy).
Replacement = Literal["nearest", "dwa"]
REPLACEMENTS: tuple[Replacement, ...] = ("nearest", "dwa")
SHIELD_HORIZON_S = 2.0
SHIELD_MARGIN_M = 0.1
SHIELD_REPLACEMENT: Replacement = "dwa"
SHIELD_RESOLUTION = 7  # commands per axis of the dynamic window


class ShieldedPolicy:
    """`policy` behind the shield of the module docstring; a NavPolicy itself."""

    def __init__(
        self,
        policy: NavPolicy,
        horizon_s: float = SHIELD_HORIZON_S,
        margin_m: float = SHIELD_MARGIN_M,
        replacement: Replacement = SHIELD_REPLACEMENT,
    ):
        if not (horizon_s > 0 and margin_m >= 0):
            raise ValueError(f"shield: horizon_s must be > 0 and margin_m >= 0, got {horizon_s}, {margin_m}")
        if replacement not in REPLACEMENTS:
            raise ValueError(f"shield: replacement must be one of {', '.join(REPLACEMENTS)}, got '{replacement}'")
        self.policy, self.horizon_s, self.margin_m, self.replacement = policy, horizon_s, margin_m, replacement
        self.interventions = 0  # commands replaced so far

    def command(self, state: NavState, robot: Robot) -> np.ndarray:
        command, replaced = shielded_command(
            self.policy.command(state, robot), state, robot, self.horizon_s, self.margin_m, self.replacement
        )
        self.interventions += replaced
        return command


def shielded_command(
    wanted: np.ndarray,
    state: NavState,
    robot: Robot,
    horizon_s: float = SHIELD_HORIZON_S,
    margin_m: float = SHIELD_MARGIN_M,
    replacement: Replacement = SHIELD_REPLACEMENT,
) -> tuple[np.ndarray, bool]:
    """The command (2,) the shield of the module docstring drives for the wanted one, and whether it replaced it."""
    wanted = np.asarray(wanted, float)
    candidates = np.vstack([wanted, robot.candidate_commands(state.step_s, SHIELD_RESOLUTION)])
    paths, gaps = predicted_clearances(candidates, horizon_s, state, robot)
    if gaps[0] >= margin_m:
        return wanted, False
    clear = gaps >= margin_m
    if not clear.any():
        return candidates[int(np.argmax(gaps))], True
    if replacement == "dwa":
        return candidates[int(np.argmax(np.where(clear, dwa_scores(paths, gaps, state, robot), -np.inf)))], True
    span = np.maximum(np.ptp(candidates, axis=0), 1e-9)
    distance = np.linalg.norm((candidates - wanted) / span, axis=1)
    return candidates[int(np.argmin(np.where(clear, distance, np.inf)))], True
