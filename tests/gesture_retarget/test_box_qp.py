"""The bound-constrained QP against known solutions and a brute-force check."""

from __future__ import annotations

import numpy as np
import pytest

from ari_twin.gesture_retarget.box_qp import solve_box_qp


def test_unconstrained_minimum_when_inside_the_box():
    h = np.array([[2.0, 0.5], [0.5, 1.0]])
    g = np.array([-1.0, 0.3])
    x, active = solve_box_qp(h, g, np.full(2, -10.0), np.full(2, 10.0))
    np.testing.assert_allclose(x, np.linalg.solve(h, -g))
    assert not active.any()


def test_known_bounded_solution():
    # min (x - 3)^2 + (y + 2)^2 on [0, 1]^2 -> (1, 0)
    x, active = solve_box_qp(2 * np.eye(2), np.array([-6.0, 4.0]), np.zeros(2), np.ones(2))
    np.testing.assert_allclose(x, [1.0, 0.0])
    assert active.all()


def test_matches_a_dense_grid_search_on_random_problems():
    rng = np.random.default_rng(0)
    for _ in range(20):
        a = rng.normal(size=(2, 2))
        h = a @ a.T + 0.1 * np.eye(2)
        g = rng.normal(size=2) * 3
        lower, upper = -rng.uniform(0.1, 1, 2), rng.uniform(0.1, 1, 2)
        x, _ = solve_box_qp(h, g, lower, upper)
        grid = np.stack(np.meshgrid(np.linspace(lower[0], upper[0], 201), np.linspace(lower[1], upper[1], 201)), -1)
        values = 0.5 * np.einsum("...i,ij,...j->...", grid, h, grid) + grid @ g
        best = values.min()
        assert 0.5 * x @ h @ x + g @ x <= best + 1e-9


def test_fixed_variables_and_bad_bounds():
    x, _ = solve_box_qp(np.eye(2), np.array([-5.0, -5.0]), np.array([0.3, -1.0]), np.array([0.3, 1.0]))
    np.testing.assert_allclose(x, [0.3, 1.0])
    with pytest.raises(ValueError, match="lower bound"):
        solve_box_qp(np.eye(1), np.zeros(1), np.ones(1), np.zeros(1))


def test_a_guessed_active_set_gives_the_same_solution():
    rng = np.random.default_rng(3)
    for _ in range(50):
        a = rng.normal(size=(6, 6))
        h = a @ a.T + 0.1 * np.eye(6)
        g = rng.normal(size=6)
        lower, upper = -rng.uniform(0, 1, 6), rng.uniform(0, 1, 6)
        x, active = solve_box_qp(h, g, lower, upper)
        for guess in (active, ~active, rng.random(6) < 0.5):
            x_guessed, active_guessed = solve_box_qp(h, g, lower, upper, guess=guess)
            np.testing.assert_allclose(x_guessed, x, atol=1e-10)
            np.testing.assert_array_equal(active_guessed, active)
