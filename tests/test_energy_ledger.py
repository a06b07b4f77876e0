"""The energy ledger's compiled pieces against their numpy definitions."""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from vibrocontact.energy import band_quadratic, load_work
from vibrocontact.records import GridLoads

RNG = np.random.default_rng(11)


@pytest.mark.parametrize("n, p", [(1, 1), (5, 1), (5, 3), (21, 2), (7, 7)])
def test_band_quadratic_is_x_a_x_for_every_row(n, p):
    A = RNG.normal(size=(n, n))
    A = (A + A.T) * (np.abs(np.subtract.outer(range(n), range(n))) < p)
    S = np.zeros((p, n))
    for d in range(p):
        S[d, :n - d] = np.diagonal(A, -d)
    X = RNG.normal(size=(9, n))
    expected = np.einsum("ki,ij,kj->k", X, A, X)
    assert np.allclose(band_quadratic(S, X), expected, rtol=1e-13, atol=1e-13)
    assert np.allclose(band_quadratic(S, X[:, ::-1].copy()[:, ::-1]), expected)  # any layout


def test_load_work_is_the_trapezoidal_sum_for_each_load_kind():
    k, n, q = 40, 4, 2
    u = RNG.normal(size=(k, n))
    grid, vecs, sig = RNG.normal(size=(k, n)), RNG.normal(size=(n, q)), RNG.normal(size=(k, q))

    def trapezoid(R):
        dw = (0.5 * (R[1:] + R[:-1]) * np.diff(u, axis=0)).sum(axis=1)
        return np.concatenate(([0.0], np.cumsum(dw)))

    fn = np.zeros((1, 0))
    on_grid = SimpleNamespace(loads=GridLoads(1, grid, np.zeros((n, 1)), np.zeros((1, 1)), fn))
    separable = SimpleNamespace(loads=GridLoads(2, np.zeros((1, n)), vecs, sig, fn))
    unloaded = SimpleNamespace(loads=GridLoads(0, grid, vecs, sig, fn))
    assert np.allclose(load_work(on_grid, u), trapezoid(grid), rtol=1e-13, atol=1e-13)
    assert np.allclose(load_work(separable, u), trapezoid(sig @ vecs.T), rtol=1e-13, atol=1e-13)
    assert not load_work(unloaded, u).any()
    assert load_work(on_grid, u[:1]).tolist() == [0.0]
