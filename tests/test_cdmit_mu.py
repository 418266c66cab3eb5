"""Structured robustness of the finger loop: the D-scaled μ upper bound (issue #17 item 3)."""

from __future__ import annotations

import numpy as np
import pytest

from limbsim.control.robust.mu import d_scaled_bound


def test_d_scaling_bound_matches_a_brute_force_search_and_the_rank_one_closed_form():
    """References: (1) min over a dense grid of d of σ̄(D·M·D⁻¹), NumPy's SVD, written in the test;
    (2) for a rank-one M = a·bᵀ complex μ is Σ|a_i·b_i| and the D-scaling bound attains it;
    (3) spectral radius ≤ bound ≤ σ̄(M) (D = I)."""
    rng = np.random.default_rng(3)
    M = rng.normal(size=(20, 2, 2)) + 1j * rng.normal(size=(20, 2, 2))
    bound, d = d_scaled_bound(M)
    grid = np.exp(np.linspace(-8, 8, 8001))
    for k in range(M.shape[0]):
        brute = min(np.linalg.norm(np.diag([1, g]) @ M[k] @ np.diag([1, 1 / g]), 2) for g in grid[::10])
        assert bound[k] <= brute + 1e-9 and bound[k] == pytest.approx(brute, rel=2e-3)
        assert max(abs(np.linalg.eigvals(M[k]))) <= bound[k] + 1e-12 <= np.linalg.norm(M[k], 2) + 2e-12
    a, b = rng.normal(size=(5, 2)) + 1j * rng.normal(size=(5, 2)), rng.normal(size=(5, 2))
    rank_one = np.einsum("ki,kj->kij", a, b)
    assert d_scaled_bound(rank_one)[0] == pytest.approx(np.sum(np.abs(a * b), axis=1), rel=1e-9)
