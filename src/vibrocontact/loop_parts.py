"""Compiled pieces shared by the method families' time loops: the load at a grid step, and
the values of vectors along the contact rows.

Each is a plain compiled function (not inlined at numba's level, which re-types every copy
and costs compile time); the loops call it once per step.
"""
from __future__ import annotations

from numba import njit


@njit(cache=True, error_model="numpy", _nrt=False)
def load_at(k, load_mode, load_grid, load_vecs, load_sig, out):
    """The load ``R(t_k)`` (force units) into ``out``: ``load_mode`` 0 no load (zeros),
    1 a grid ``load_grid[k]``, 2 a separable load ``sum_q load_vecs[:, q] load_sig[k, q]``."""
    n = out.shape[0]
    if load_mode == 1:
        for i in range(n):
            out[i] = load_grid[k, i]
    elif load_mode == 2:
        for i in range(n):
            s = 0.0
            for q in range(load_vecs.shape[1]):
                s += load_vecs[i, q] * load_sig[k, q]
            out[i] = s
    else:
        for i in range(n):
            out[i] = 0.0


@njit(cache=True, error_model="numpy", _nrt=False)
def project_rows(rows, m, x, y, z, rx, ry, rz):
    """``rx[r] = rows[r] @ x`` (and the same for ``y``, ``z``) for the first ``m`` rows, in one
    pass that skips the zeros of the (sparse) rows."""
    n = x.shape[0]
    for r in range(m):
        sx = 0.0
        sy = 0.0
        sz = 0.0
        for i in range(n):
            w = rows[r, i]
            if w != 0.0:
                sx += w * x[i]
                sy += w * y[i]
                sz += w * z[i]
        rx[r] = sx
        ry[r] = sy
        rz[r] = sz


@njit(cache=True, error_model="numpy", _nrt=False)
def largest_speed(v):
    """``max |v_i|`` (velocity units)."""
    vmax = 0.0
    for i in range(v.shape[0]):
        vmax = max(vmax, abs(v[i]))
    return vmax


@njit(cache=True, error_model="numpy", _nrt=False)
def rest_count(count, vmax, vpeak, rest_tol, states, has_t, kf, slip):
    """The number of consecutive steps at rest, this one included: ``count + 1`` when every
    speed is at most ``rest_tol`` (or, for ``rest_tol <= 0``, ``1e-6`` of the run's peak speed
    ``vpeak``) and no frictional pair is in state ``slip``; else 0."""
    if vmax > (rest_tol if rest_tol > 0.0 else 1e-6 * vpeak):
        return 0
    for j in range(states.shape[0]):
        if states[j] == slip and has_t[j] and kf[j] > 0.0:
            return 0
    return count + 1


@njit(cache=True, error_model="numpy", _nrt=False)
def loop_sizes(plan, U, kind, fn_grid):
    """``(steps, dofs, pairs, last fn row)`` of a loop: the number of steps to run
    (``plan[0]``), the DOF count (columns of the kept rows ``U``), the pair count, and the last
    row of the prescribed normal forces (0 when no pair has one: the grid has one row)."""
    return plan[0], U.shape[1], kind.shape[0], fn_grid.shape[0] - 1


@njit(cache=True, error_model="numpy", _nrt=False)
def add_columns(base, Y, coef, m, out):
    """``out = base + Y[:, :m] @ coef[:m]``: a free solution plus the responses ``Y`` to the
    contact rows, weighted by the step's forces or impulses ``coef``."""
    for i in range(base.shape[0]):
        s = base[i]
        for r in range(m):
            s += Y[i, r] * coef[r]
        out[i] = s
