"""A safety shield around any navigation policy (after Alshiekh et al. 2018, "Safe reinforcement learning via
shielding", in a predictive form): the policy's command is driven unless, held for `horizon_s` with the people
walking on at their present velocities (what the policy's observation shows), the robot's disc would come
within `margin_m` of a person or a wall. Then the robot drives, of the commands it can reach within one step
(the dynamic window) that stay clear, the one nearest the policy's (each command axis scaled by the window's
span), or, when none stays clear, the one that keeps the largest gap.
"""

from __future__ import annotations

import numpy as np

from ari_twin.learning.navigation.episode import NavState
from ari_twin.learning.navigation.peers import NavPolicy, predicted_clearances
from ari_twin.learning.navigation.robots import Robot

SHIELD_HORIZON_S = 1.0  # chosen on 200 episodes of seed 2 (neither validation's 1 nor the test's 0)
SHIELD_MARGIN_M = 0.1
SHIELD_RESOLUTION = 7  # commands per axis of the dynamic window


class ShieldedPolicy:
    """`policy` behind the shield of the module docstring; a NavPolicy itself."""

    def __init__(self, policy: NavPolicy, horizon_s: float = SHIELD_HORIZON_S, margin_m: float = SHIELD_MARGIN_M):
        if not (horizon_s > 0 and margin_m >= 0):
            raise ValueError(f"shield: horizon_s must be > 0 and margin_m >= 0, got {horizon_s}, {margin_m}")
        self.policy, self.horizon_s, self.margin_m = policy, horizon_s, margin_m
        self.interventions = 0  # commands replaced so far

    def command(self, state: NavState, robot: Robot) -> np.ndarray:
        command, replaced = shielded_command(
            self.policy.command(state, robot), state, robot, self.horizon_s, self.margin_m
        )
        self.interventions += replaced
        return command


def shielded_command(
    wanted: np.ndarray,
    state: NavState,
    robot: Robot,
    horizon_s: float = SHIELD_HORIZON_S,
    margin_m: float = SHIELD_MARGIN_M,
) -> tuple[np.ndarray, bool]:
    """The command (2,) the shield of the module docstring drives for the wanted one, and whether it replaced it."""
    wanted = np.asarray(wanted, float)
    candidates = np.vstack([wanted, robot.candidate_commands(state.step_s, SHIELD_RESOLUTION)])
    _, gaps = predicted_clearances(candidates, horizon_s, state, robot)
    if gaps[0] >= margin_m:
        return wanted, False
    clear = gaps >= margin_m
    if not clear.any():
        return candidates[int(np.argmax(gaps))], True
    span = np.maximum(np.ptp(candidates, axis=0), 1e-9)
    distance = np.linalg.norm((candidates - wanted) / span, axis=1)
    return candidates[int(np.argmin(np.where(clear, distance, np.inf)))], True
