"""Compiled pieces shared by the method families' time loops: the load at a grid step, GN22's
free step, the values of vectors along the contact rows, the rest count and the storage of a
kept step.

Each is a plain compiled function called once or twice per step (not inlined at numba's
level, which re-types every copy and costs compile time), except :func:`keep_step`, inlined
(it writes into a dozen of the loop's arrays).
"""
from __future__ import annotations

from numba import njit

from .contact_states import OPEN
from .linalg import band_cho_solve, band_matvec_add


@njit(cache=True, error_model="numpy", _nrt=False)
def load_at(k, loads, out):
    """The load ``R(t_k)`` (force units) into ``out``, from the
    :class:`~vibrocontact.records.GridLoads` ``loads``: mode 0 no load (zeros), 1 the tabulated
    ``grid[k]``, 2 a separable load ``sum_q vectors[:, q] signals[k, q]``."""
    n = out.shape[0]
    if loads.mode == 1:
        grid = loads.grid
        for i in range(n):
            out[i] = grid[k, i]
    elif loads.mode == 2:
        vectors, signals = loads.vectors, loads.signals
        for i in range(n):
            s = 0.0
            for q in range(vectors.shape[1]):
                s += vectors[i, q] * signals[k, q]
            out[i] = s
    else:
        for i in range(n):
            out[i] = 0.0


@njit(cache=True, error_model="numpy", _nrt=False)
def gn22_free_step(dt, Lfac, Ms, Cs, Ks, has_damping, a, u, v, R, q0, q1, G, d):
    """GN22's predictors ``q0 = u + dt v + dt^2/2 a``, ``q1 = v + dt a`` and the free
    acceleration increment ``d``: ``(M + b1 C + b0 K) d = R - M a - C q1 - K q0`` with the
    step matrix's banded Cholesky factor ``Lfac`` (``G`` is scratch, left holding the right-hand
    side)."""
    for i in range(u.shape[0]):
        q0[i] = u[i] + dt * v[i] + 0.5 * dt * dt * a[i]
        q1[i] = v[i] + dt * a[i]
        G[i] = R[i]
    band_matvec_add(Ms, a, -1.0, G)
    if has_damping:
        band_matvec_add(Cs, q1, -1.0, G)
    band_matvec_add(Ks, q0, -1.0, G)
    band_cho_solve(Lfac, G, d)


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
def loop_sizes(saved, loads):
    """``(steps, dofs, pairs, last fn row)`` of a loop: the number of steps to run
    (``saved.plan[0]``), the DOF count (columns of the kept rows ``saved.U``), the pair count,
    and the last row of the prescribed normal forces (0 when no pair has one: the grid has one
    row)."""
    fn_grid = loads.normal_forces
    return saved.plan[0], saved.U.shape[1], fn_grid.shape[1], fn_grid.shape[0] - 1


@njit(cache=True, error_model="numpy", _nrt=False)
def add_columns(base, Y, coef, m, out):
    """``out = base + Y[:, :m] @ coef[:m]``: a free solution plus the responses ``Y`` to the
    contact rows, weighted by the step's forces or impulses ``coef``."""
    for i in range(base.shape[0]):
        s = base[i]
        for r in range(m):
            s += Y[i, r] * coef[r]
        out[i] = s


@njit(cache=True, error_model="numpy", _nrt=False, inline="always")
def keep_step(step, row, saved):
    """After a loop has written step ``step`` into row ``row`` of the
    :class:`~vibrocontact.records.SavedRows` ``saved``: update the
    running reductions over every step (``ext``: min and max of each DOF of U, ``ext_step``
    their first steps; ``pair_tot``: sums of the normal and tangential step impulses;
    ``pair_cnt``: impacts (steps of a pair open at their start that transmit a positive
    normal impulse or end closed) and the last state; ``iter_hist[m]``: steps after
    step 0 with m iterations, the last bin counting the larger ones) and return the row of the next
    step: ``row + 1`` when this step is kept, else ``row`` (the next step overwrites it).

    ``plan = [nsteps, stride]``: with ``stride >= 1`` every stride-th step and the last are
    kept; with ``stride == 0`` the steps listed in ``keep`` (sorted). Shared by every family's
    compiled loop (:class:`vibrocontact.result.SavePlan`); inlined, so it costs no call."""
    U, ST, SN, STI, ITERS = saved.U, saved.ST, saved.SN, saved.STI, saved.ITERS
    plan, keep, ext, ext_step = saved.plan, saved.keep, saved.ext, saved.ext_step
    pair_tot, pair_cnt, iter_hist = saved.pair_tot, saved.pair_cnt, saved.iter_hist
    for i in range(U.shape[1]):
        x = U[row, i]
        if x < ext[0, i]:
            ext[0, i] = x
            ext_step[0, i] = step
        if x > ext[1, i]:
            ext[1, i] = x
            ext_step[1, i] = step
    for j in range(ST.shape[1]):
        pair_tot[0, j] += SN[row, j]
        pair_tot[1, j] += STI[row, j]
        if step > 0 and pair_cnt[1, j] == OPEN and (ST[row, j] != OPEN or SN[row, j] > 0.0):
            pair_cnt[0, j] += 1  # open at t_n, and a normal impulse or closed at t_n+1
        pair_cnt[1, j] = ST[row, j]
    if step > 0:
        iter_hist[min(ITERS[row], iter_hist.shape[0] - 1)] += 1
    if plan[1] > 0:
        kept = step % plan[1] == 0 or step == plan[0]
    else:
        kept = row < keep.shape[0] and keep[row] == step
    return row + 1 if kept else row
