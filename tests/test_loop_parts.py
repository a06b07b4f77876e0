"""The compiled pieces that the families' time loops share, against numpy."""
from __future__ import annotations

import numpy as np

from vibrocontact.contact_states import SLIP, STICK
from vibrocontact.loop_parts import (add_columns, largest_speed, load_at, loop_sizes,
                                     project_rows, rest_count)
from vibrocontact.problem import save_plan
from vibrocontact.records import GridLoads
from vibrocontact.result import allocate

RNG = np.random.default_rng(7)


def test_load_at_reads_the_grid_the_separable_sum_or_nothing():
    grid, vecs, sig = RNG.normal(size=(5, 4)), RNG.normal(size=(4, 2)), RNG.normal(size=(5, 2))
    out = np.full(4, np.nan)
    fn = np.zeros((1, 0))
    load_at(3, GridLoads(1, grid, vecs, sig, fn), out)
    assert np.array_equal(out, grid[3])
    load_at(2, GridLoads(2, grid, vecs, sig, fn), out)
    assert np.allclose(out, vecs @ sig[2], rtol=1e-15, atol=1e-15)
    load_at(2, GridLoads(0, grid, vecs, sig, fn), out)
    assert not out.any()


def test_project_rows_and_add_columns_are_the_matrix_products():
    rows = RNG.normal(size=(4, 6)) * (RNG.random((4, 6)) < 0.5)  # sparse rows, some zeros
    x, y, z = RNG.normal(size=(3, 6))
    rx, ry, rz = np.full((3, 4), np.nan)
    project_rows(rows, 3, x, y, z, rx, ry, rz)
    for vec, got in ((x, rx), (y, ry), (z, rz)):
        assert np.allclose(got[:3], rows[:3] @ vec, rtol=1e-14, atol=1e-14)
        assert np.isnan(got[3])  # rows beyond m are left alone
    Y, coef, base, out = RNG.normal(size=(6, 4)), RNG.normal(size=4), RNG.normal(size=6), np.zeros(6)
    add_columns(base, Y, coef, 3, out)
    assert np.allclose(out, base + Y[:, :3] @ coef[:3], rtol=1e-14, atol=1e-14)


def test_rest_count_needs_every_speed_small_and_no_frictional_pair_slipping():
    states = np.array([STICK, SLIP])
    has_t, kf = np.array([True, True]), np.array([0.3, 0.0])  # pair 1 slips without friction
    v = np.array([1e-8, -2e-7])
    assert largest_speed(v) == 2e-7
    assert rest_count(2, largest_speed(v), 1.0, 0.0, states, has_t, kf, SLIP) == 3
    assert rest_count(2, 2e-6, 1.0, 0.0, states, has_t, kf, SLIP) == 0  # above 1e-6 of the peak
    assert rest_count(2, 2e-6, 1.0, 1e-5, states, has_t, kf, SLIP) == 3  # a given threshold
    slipping = np.array([SLIP, STICK])
    assert rest_count(2, 0.0, 1.0, 0.0, slipping, has_t, kf, SLIP) == 0


def test_loop_sizes():
    plan = save_plan(12, 0.1, 1.2, save_every=5)
    saved = allocate(plan, 5, 2, multipliers=False, max_iterations=3).saved_rows(plan)
    assert saved.U.shape == (4, 5)  # steps 0, 5, 10 and the last
    no_forces = GridLoads(0, np.zeros((1, 5)), np.zeros((5, 1)), np.zeros((1, 1)), np.zeros((1, 2)))
    assert loop_sizes(saved, no_forces) == (12, 5, 2, 0)
    forces = no_forces._replace(normal_forces=np.zeros((13, 2)))
    assert loop_sizes(saved, forces) == (12, 5, 2, 12)
