"""Family 5: Moreau-Jean time stepping (the Siconos workhorse) on the same Model and Contacts.

The theta-method at velocity level with contact *impulses* ``P`` over each step ``h``::

    M (v+ - v) + h C v_theta + h K u_theta = h R_theta + rows^T p
    u+ = u + h v_theta,   v_theta = (1 - theta) v + theta v+,   u_theta = (1 - theta) u + theta u+

i.e. ``W v+ = M v - h (1-theta) C v - h K (u + h theta (1-theta) v) + h R_theta + rows^T p``
with the iteration matrix ``W = M + h theta C + h^2 theta^2 K`` (banded Cholesky, once per h).
``p`` in row space: ``p[2j] = -P_N`` (the normal impulse ``P_N >= 0`` pushes along ``-n``),
``p[2j+1] = P_T`` (friction impulse along ``+tau``).

Per pair:

* normal row: the pair is *active* in the step when the gap predicted half a step ahead,
  ``gap - n @ (u + h v / 2)``, is <= 0 (Siconos' activation with gamma = 1/2); then Newton's
  impact law at velocity level: ``0 <= -(n @ v+) - e (n @ v) ⊥ P_N >= 0`` (restitution ``e``,
  default 0, plastic; ``e`` acts only on an approaching pair). Penetration is not corrected: it
  is O(h |v|) and vanishes with h.
* prescribed normal force: ``P_N = h F_N,theta`` is known.
* Coulomb's cone (2-D: an interval): ``|P_T| <= k_f P_N``; inside, the slip velocity
  ``tau @ v+ - w_belt`` is zero; on the boundary ``P_T = -k_f P_N sign(slip)``.

The coupled problem is solved by projected Gauss-Seidel over the pairs; each pair's local 2x2
problem (open / stick / slip +- ) is solved exactly by enumeration. Iterations stop when no
impulse changes by more than ``tolerance`` relative to the largest impulse.
"""
from __future__ import annotations

import time

import numpy as np
import scipy.linalg as sla
from numba import njit

from .._kernel import band_cho_solve, band_matvec_add
from ..problem import NORMAL, Problem, band, check_scalar, reject_continuous_part
from ..result import ContactSolverError, Result, STATUS_MESSAGES
from .stability import check_energy

OPEN, STICK, SLIP = 0, 1, 2


@njit(cache=True)
def local_pair(dnn, dnt, dtn, dtt, qn, qt, yn_target, wsurf, kf, normal, pn_known, out):
    """Exact solution of one pair's cone problem given the other pairs' impulses.

    Row velocities ``yn = qn + dnn pn_row + dnt pt_row``, ``yt = qt + dtn pn_row + dtt pt_row``
    with ``pn_row = -P_N``, ``pt_row = P_T``. Writes ``out = (pn_row, pt_row, state, sign)``.
    """
    if normal:
        # open: no impulse, the pair does not approach
        if qn <= yn_target:
            out[0], out[1], out[2], out[3] = 0.0, 0.0, OPEN, 1.0
            return
        if kf > 0.0:
            det = dnn * dtt - dnt * dtn
            if det > 0.0:
                rn = ((yn_target - qn) * dtt - dnt * (wsurf - qt)) / det
                rt = (dnn * (wsurf - qt) - dtn * (yn_target - qn)) / det
                if -rn >= 0.0 and abs(rt) <= kf * (-rn):
                    out[0], out[1], out[2], out[3] = rn, rt, STICK, 1.0
                    return
        best_rn, best_rt, best_s, best_viol = 0.0, 0.0, 1.0, np.inf
        for s in (1.0, -1.0):  # slip direction s: P_T = -s k_f P_N, i.e. pt_row = s k_f pn_row
            den = dnn + s * kf * dnt
            if den <= 0.0:
                continue
            rn = (yn_target - qn) / den
            rt = s * kf * rn
            slip = qt + dtn * rn + dtt * rt - wsurf
            viol = max(0.0, -s * slip) if kf > 0.0 else 0.0
            if viol < best_viol:
                best_rn, best_rt, best_s, best_viol = rn, rt, s, viol
        out[0], out[1], out[2], out[3] = best_rn, best_rt, SLIP, best_s
        return
    # prescribed normal impulse: the 1-D cone is a clip of the sticking impulse
    if pn_known <= 0.0 or kf <= 0.0:
        out[0], out[1], out[2], out[3] = 0.0, 0.0, OPEN, 1.0
        return
    rt = (wsurf - qt) / dtt
    bound = kf * pn_known
    if abs(rt) <= bound:
        out[0], out[1], out[2], out[3] = 0.0, rt, STICK, 1.0
    else:
        s = -1.0 if rt > 0.0 else 1.0  # the friction impulse opposes the slip
        out[0], out[1], out[2], out[3] = 0.0, -s * bound, SLIP, s


@njit(cache=True)
def run_moreau_jean(Lw, Ms, Cs, Ks, has_damping, rows, Yw, D, kind, has_t, kf, gap, wsurf,
                    fn_grid, load_grid, load_vecs, load_sig, load_mode, h, theta, restitution,
                    u0, v0, tolerance, max_sweeps, rest_from, rest_tol,
                    U, V, A, ST, SG, FN, FT, SN, STI, ITERS):
    """Moreau-Jean loop. Returns ``(status, last_step)``: 0 ok, 1 stopped at rest (as in the
    force loop of ``penalty.py``), 3 sweep cap, 5 non-finite."""
    rest_count = 0
    vpeak = 0.0
    nsteps = U.shape[0] - 1
    n = U.shape[1]
    c = kind.shape[0]
    m2 = 2 * c
    u = u0.copy()
    v = v0.copy()
    U[0] = u
    V[0] = v
    rhs = np.zeros(n)
    vfree = np.zeros(n)
    tmp = np.zeros(n)
    Rn = np.zeros(n)
    R1 = np.zeros(n)
    yfree = np.zeros(m2)
    yold = np.zeros(m2)
    ru = np.zeros(m2)
    p = np.zeros(m2)
    y = np.zeros(m2)
    active = np.zeros(c, np.bool_)
    out = np.zeros(4)
    st = np.zeros(c, np.int64)
    sg = np.ones(c)
    for k in range(nsteps):
        # rhs = M v - h (1-theta) C v - h K (u + h theta (1-theta) v) + h R_theta
        for i in range(n):
            rhs[i] = 0.0
            tmp[i] = u[i] + h * theta * (1.0 - theta) * v[i]
        band_matvec_add(Ms, v, 1.0, rhs)
        if has_damping:
            band_matvec_add(Cs, v, -h * (1.0 - theta), rhs)
        band_matvec_add(Ks, tmp, -h, rhs)
        if load_mode != 0:
            for i in range(n):
                if load_mode == 1:
                    Rn[i] = load_grid[k, i]
                    R1[i] = load_grid[k + 1, i]
                else:
                    s0 = 0.0
                    s1 = 0.0
                    for q in range(load_vecs.shape[1]):
                        s0 += load_vecs[i, q] * load_sig[k, q]
                        s1 += load_vecs[i, q] * load_sig[k + 1, q]
                    Rn[i] = s0
                    R1[i] = s1
                rhs[i] += h * ((1.0 - theta) * Rn[i] + theta * R1[i])
        band_cho_solve(Lw, rhs, vfree)
        for r in range(m2):
            s0 = 0.0
            s1 = 0.0
            s2 = 0.0
            for i in range(n):
                wr = rows[r, i]
                if wr != 0.0:
                    s0 += wr * vfree[i]
                    s1 += wr * v[i]
                    s2 += wr * u[i]
            yfree[r] = s0
            yold[r] = s1
            ru[r] = s2
        for j in range(c):
            if kind[j] == NORMAL:
                active[j] = gap[j] - (ru[2 * j] + 0.5 * h * yold[2 * j]) <= 0.0
            else:
                active[j] = True
        # projected Gauss-Seidel, warm-started from the previous step's impulses
        for r in range(m2):
            y[r] = yfree[r]
            for r2 in range(m2):
                y[r] += D[r, r2] * p[r2]
        for j in range(c):
            if not active[j] and (p[2 * j] != 0.0 or p[2 * j + 1] != 0.0):
                for r2 in range(m2):
                    y[r2] -= D[r2, 2 * j] * p[2 * j] + D[r2, 2 * j + 1] * p[2 * j + 1]
                p[2 * j] = 0.0
                p[2 * j + 1] = 0.0
        sweeps = 0
        converged = c == 0
        while not converged and sweeps < max_sweeps:
            sweeps += 1
            change = 0.0
            pscale = 1e-300
            for j in range(c):
                if not active[j]:
                    st[j] = OPEN
                    continue
                rn, rt = 2 * j, 2 * j + 1
                qn = y[rn] - D[rn, rn] * p[rn] - D[rn, rt] * p[rt]
                qt = y[rt] - D[rt, rn] * p[rn] - D[rt, rt] * p[rt]
                target = -restitution * yold[rn] if yold[rn] > 0.0 else 0.0
                pn_known = 0.0
                if kind[j] != NORMAL:
                    pn_known = h * ((1.0 - theta) * fn_grid[k, j] + theta * fn_grid[k + 1, j])
                kfj = kf[j] if has_t[j] else 0.0
                local_pair(D[rn, rn], D[rn, rt], D[rt, rn], D[rt, rt], qn, qt, target,
                           wsurf[j], kfj, kind[j] == NORMAL, pn_known, out)
                dn = out[0] - p[rn]
                dtg = out[1] - p[rt]
                if dn != 0.0 or dtg != 0.0:
                    for r2 in range(m2):
                        y[r2] += D[r2, rn] * dn + D[r2, rt] * dtg
                p[rn] = out[0]
                p[rt] = out[1]
                st[j] = np.int64(out[2])
                sg[j] = out[3]
                change = max(change, abs(dn), abs(dtg))
                pscale = max(pscale, abs(p[rn]), abs(p[rt]), pn_known)
            if change <= tolerance * pscale:
                converged = True
        if not converged:
            return 3, k + 1
        ITERS[k + 1] = sweeps
        finite = True
        for i in range(n):
            vn = vfree[i]
            for r in range(m2):
                vn += Yw[i, r] * p[r]
            A[k + 1, i] = (vn - v[i]) / h  # mean acceleration over the step
            u[i] += h * ((1.0 - theta) * v[i] + theta * vn)
            v[i] = vn
            if not (np.isfinite(u[i]) and np.isfinite(vn)):
                finite = False
        if not finite:
            return 5, k + 1
        U[k + 1] = u
        V[k + 1] = v
        for j in range(c):
            pn = -p[2 * j] if kind[j] == NORMAL else (
                h * ((1.0 - theta) * fn_grid[k, j] + theta * fn_grid[k + 1, j]) if active[j] else 0.0)
            SN[k + 1, j] = pn
            STI[k + 1, j] = p[2 * j + 1]
            FN[k + 1, j] = pn / h if kind[j] == NORMAL else fn_grid[k + 1, j]
            FT[k + 1, j] = p[2 * j + 1] / h
            if kind[j] == NORMAL and pn <= 0.0:
                ST[k + 1, j] = OPEN
            elif kind[j] != NORMAL and fn_grid[k + 1, j] <= 0.0 and pn <= 0.0:
                ST[k + 1, j] = OPEN
            elif has_t[j] and kf[j] > 0.0:
                ST[k + 1, j] = st[j] if st[j] != OPEN else STICK
            else:
                ST[k + 1, j] = SLIP
            SG[k + 1, j] = sg[j]
        if k == 0:
            for i in range(n):
                A[0, i] = A[1, i]
        vmax = 0.0
        for i in range(n):
            vmax = max(vmax, abs(v[i]))
        vpeak = max(vpeak, vmax)
        if (k + 1) * h >= rest_from:
            resting = vmax <= (rest_tol if rest_tol > 0.0 else 1e-6 * vpeak)
            for j in range(c):
                if ST[k + 1, j] == SLIP and has_t[j] and kf[j] > 0.0:
                    resting = False
            rest_count = rest_count + 1 if resting else 0
            if rest_count >= 3:
                return 1, k + 1
    return 0, nsteps


def run(problem: Problem, *, theta: float = 0.5, restitution: float = 0.0,
        tolerance: float = 1e-12, max_sweeps: int = 200, energy_tolerance: float = 1e-2,
        stop_at_rest: float | None = None, rest_velocity: float | None = None) -> Result:
    """Family 5: Moreau-Jean time stepping (velocity-level theta method with impulses).

    Options
    -------
    theta : weight of the theta-method, ``1/2 <= theta <= 1`` (default 1/2, energy-conserving for
        the free structure; ``theta = 1`` is implicit Euler, dissipative).
    restitution : Newton's coefficient ``e`` in ``[0, 1]`` (default 0: perfectly plastic, the
        paper's assumption).
    tolerance, max_sweeps : projected Gauss-Seidel stop criterion (relative impulse change) and
        sweep cap per step; the cap raises ContactSolverError naming the step.
    energy_tolerance : see :func:`vibrocontact.methods.stability.check_energy`.
    stop_at_rest, rest_velocity : as for ``"constraint"``.

    Result: ``normal_impulse``/``tangent_impulse`` are the step impulses ``P_N``, ``P_T`` (the
    unknowns of the method); ``normal_force``/``tangent_force`` are their means ``P/h`` over the
    step (prescribed ``F_N`` at the grid time for prescribed-force pairs); ``a`` is the mean
    acceleration ``(v+ - v)/h`` of the step ending at each time (row 0 copies row 1);
    ``iterations`` the Gauss-Seidel sweeps. ``lambda0``, ``lambda1`` are zeros.
    """
    t_setup = time.perf_counter()
    P = problem
    reject_continuous_part(P, "moreau-jean")
    theta = check_scalar("theta", theta)
    if not 0.5 <= theta <= 1.0:
        raise ValueError(f"theta must be in [1/2, 1] (theta < 1/2 is unstable), got {theta}")
    restitution = check_scalar("restitution", restitution)
    if not 0.0 <= restitution <= 1.0:
        raise ValueError(f"restitution must be in [0, 1], got {restitution}")
    tolerance = check_scalar("tolerance", tolerance)
    if int(max_sweeps) < 1:
        raise ValueError("max_sweeps must be >= 1")
    n, c, h = P.n, P.pairs, P.dt
    M, C, K = P.model.M, P.model.C, P.model.K
    try:
        Lw = sla.cholesky_banded(band(M + h * theta * C + (h * theta) ** 2 * K, P.p), lower=True)
    except np.linalg.LinAlgError:
        raise ValueError("the iteration matrix M + h theta C + (h theta)^2 K is not positive "
                         "definite") from None
    rows = P.rows
    Yw = np.ascontiguousarray(sla.cho_solve_banded((Lw, True), rows.T)) if c else np.zeros((n, 0))
    D = rows @ Yw
    N1 = P.nsteps + 1
    U, V, A = np.zeros((N1, n)), np.zeros((N1, n)), np.zeros((N1, n))
    ST, SG = np.zeros((N1, c), np.int64), np.ones((N1, c))
    FN, FT, SN, STI = (np.zeros((N1, c)) for _ in range(4))
    ITERS = np.zeros(N1, np.int64)
    if c:
        closed = P.initially_closed()
        ST[0] = np.where(closed & ((P.kind == NORMAL) | (P.fn_grid[0] > 0)), STICK, OPEN)
        FN[0] = P.fn_grid[0]
    if N1 == 1:
        A[0] = P.solve_mass(P.load_at(0) - C @ P.v0 - K @ P.u0)
    rest_from = np.inf if stop_at_rest is None else check_scalar("stop_at_rest", stop_at_rest)
    rest_tol = -1.0 if rest_velocity is None else check_scalar("rest_velocity", rest_velocity)
    setup_time = time.perf_counter() - t_setup
    t_run = time.perf_counter()
    status, last = run_moreau_jean(
        Lw, P.Ms, P.Cs, P.Ks, P.has_damping, rows, Yw, D, P.kind, P.has_t, P.kf, P.gap, P.wsurf,
        P.fn_grid, P.load_grid, P.load_vecs, P.load_sig, P.load_mode, h, theta, restitution,
        P.u0, P.v0, tolerance, int(max_sweeps), rest_from, rest_tol, U, V, A, ST, SG, FN, FT, SN, STI, ITERS)
    wall = time.perf_counter() - t_run
    where = f"step {last} (t = {last * h:.6g})"
    if status == 3:
        raise ContactSolverError(f"moreau-jean: projected Gauss-Seidel did not converge in "
                                 f"max_sweeps = {max_sweeps} sweeps at {where}")
    if status == 5:
        raise FloatingPointError(f"moreau-jean: the solution became non-finite at {where}")
    N1 = last + 1
    U, V, A, ST, SG, FN, FT, SN, STI, ITERS = (x[:N1] for x in (
        U, V, A, ST, SG, FN, FT, SN, STI, ITERS))
    res = Result(t=P.t[:N1], u=U, v=V, a=A, state=ST, slip_sign=SG, normal_force=FN,
                 tangent_force=FT, normal_impulse=SN, tangent_impulse=STI,
                 lambda0=np.zeros((N1, c, 2)), lambda1=np.zeros((N1, c, 2)), iterations=ITERS,
                 status=int(status), message=STATUS_MESSAGES[int(status)])
    growth = check_energy(P, res, energy_tolerance, method="moreau-jean")
    res.stats = dict(method="moreau-jean", steps=int(last), iterations=int(ITERS.sum()),
                     gauss_seidel_sweeps=int(ITERS.sum()), wall_time=wall, setup_time=setup_time,
                     us_per_step=1e6 * wall / max(last, 1), bandwidth=P.p, energy_growth=growth)
    return res
