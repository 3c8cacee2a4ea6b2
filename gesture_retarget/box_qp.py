"""A small bound-constrained quadratic program solver (active set), for per-frame IK steps."""

from __future__ import annotations

import numpy as np


def solve_box_qp(
    hessian: np.ndarray,
    gradient: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    max_iterations: int = 50,
    guess: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Minimise 1/2 x^T H x + g^T x subject to lower <= x <= upper.

    H (n, n) symmetric positive definite; g, lower, upper (n,), lower <= upper. Returns (x (n,),
    active (n,) bool: the bound that holds x). A primal active-set method: fix the variables that
    leave their box, release those whose multiplier has the wrong sign, until neither happens. `guess`
    (n,) bool, e.g. the active set of a similar problem, starts it: those variables at the bound their
    gradient points to.
    """
    n = len(gradient)
    if np.any(lower > upper):
        raise ValueError("every lower bound must be <= its upper bound")
    x = np.clip(np.zeros(n), lower, upper)
    active = (x == lower) | (x == upper)
    if guess is not None:
        active |= guess
        x[guess] = np.where(gradient[guess] > 0, lower[guess], upper[guess])
    active &= lower < upper  # a variable with lower == upper is simply fixed
    fixed = lower == upper
    active |= fixed
    for _ in range(max_iterations):
        free = np.flatnonzero(~active)
        if len(free):
            held = np.flatnonzero(active)
            rhs = -(gradient[free] + hessian[free[:, None], held] @ x[held])
            x[free] = np.linalg.solve(hessian[free[:, None], free], rhs)
        outside = ~active & ((x < lower) | (x > upper))
        if outside.any():
            x[outside] = np.clip(x[outside], lower[outside], upper[outside])
            active |= outside
            continue
        multiplier = hessian @ x + gradient  # gradient of the objective at x
        at_lower = active & ~fixed & (x <= lower) & (multiplier < 0)
        at_upper = active & ~fixed & (x >= upper) & (multiplier > 0)
        release = at_lower | at_upper
        if not release.any():
            break
        active &= ~release
    return x, active
