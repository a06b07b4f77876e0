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

The coupled problem of a step is a linear complementarity problem (planar friction as two facets
and a sliding-speed slack per pair, Stewart-Trinkle / Anitescu-Potra); it always has a solution
and :func:`vibrocontact.contact_lcp.solve_contact` finds one by Lemke's complementary pivoting,
warm-started from the pair states of the previous step (the same solver the constraint method
falls back on). Static friction: a pair that was sticking holds with ``k_s``; a sliding pair uses
``k_f``, and where its slip would reverse within the step (a turning point) the step is solved
again with ``k_s`` for it, so a slip that stops sticks while the holding force stays within
``k_s P_N`` (the end of a slide on a slope, the last turning point of a Coulomb oscillator).
"""
from __future__ import annotations


import numpy as np
from numba import njit

from ..contact_lcp import solve_contact, workspace as lcp_workspace
from ..contact_states import OPEN, SLIP, STICK
from ..driver import Family, Prepared
from ..linalg import band_cho_solve, band_matvec_add
from ..loop_parts import (add_columns, keep_step, largest_speed, load_at, loop_sizes,
                          project_rows, rest_count)
from ..problem import (NORMAL, Problem, check_scalar, kernel_array, reject_continuous_part,
                       step_response)
from ..records import StepMatrices
from ..result import ContactSolverError, allocate


@njit(cache=True)
def run_moreau_jean(bands, step, pairs, loads, h, theta, restitution, u0, v0, st_start,
                    max_pivots, rest_from, rest_tol, saved, counts, lcp_work):
    """Moreau-Jean loop. Returns ``(status, last_step)``: 0 ok, 1 stopped at rest (as in the
    force loop of ``penalty.py``), 3 contact problem unsolved (Lemke's ray or pivot cap),
    5 non-finite. The records (:mod:`vibrocontact.records`): ``bands``, ``step`` (the factor
    of the iteration matrix ``M + h theta C + (h theta)^2 K``, its solve ``Yw`` of the rows and
    ``D = rows Yw``), ``pairs``, ``loads``, ``saved``; ``lcp_work`` the scratch of
    :func:`vibrocontact.contact_lcp.workspace`. ``counts``: [contact solves, Lemke pivots,
    re-solves with k_s at a stop]. The kept steps are stored as in the constraint loop
    (:func:`vibrocontact.loop_parts.keep_step`; ``L0``, ``L1`` are not written: this method has
    no multipliers)."""
    Ms, Cs, Ks, _, has_damping = bands
    Lw, rows, Yw, D = step
    kind, has_t, kf, ks, gap, wsurf, _, _, _, _ = pairs
    U, V, A, ST, SG, FN, FT, SN, STI, ITERS = (saved.U, saved.V, saved.A, saved.ST, saved.SG,
                                               saved.FN, saved.FT, saved.SN, saved.STI,
                                               saved.ITERS)
    Mm, T, fv, iv = lcp_work
    fn_grid = loads.normal_forces
    nsteps, n, c, fn_last = loop_sizes(saved, loads)
    m2 = 2 * c
    resting = 0  # consecutive steps at rest
    vpeak = 0.0
    u = u0.copy()
    v = v0.copy()
    U[0] = u
    V[0] = v
    row = keep_step(0, 0, saved)
    row0 = 0 if row == 1 else -1  # the row of step 0 while it is kept (its A copies step 1's)
    rhs = np.zeros(n)
    vfree = np.zeros(n)
    tmp = np.zeros(n)
    Rn = np.zeros(n)
    R1 = np.zeros(n)
    yfree = np.zeros(m2)
    vnew = np.zeros(n)
    yold = np.zeros(m2)
    ru = np.zeros(m2)
    p = np.zeros(m2)
    g = np.zeros(m2)
    y0 = np.zeros(m2)
    active = np.zeros(c, np.bool_)
    nmode = np.zeros(c, np.int64)
    tmode = np.zeros(c, np.int64)
    coef = np.zeros(c)
    gn_known = np.zeros(c)
    sgn = np.ones(c)
    st = np.zeros(c, np.int64)
    sg = np.ones(c)
    st_prev = st_start.copy()
    sg_prev = np.ones(c)
    for k in range(nsteps):
        f0 = min(k, fn_last)
        f1 = min(k + 1, fn_last)
        # rhs = M v - h (1-theta) C v - h K (u + h theta (1-theta) v) + h R_theta
        for i in range(n):
            rhs[i] = 0.0
            tmp[i] = u[i] + h * theta * (1.0 - theta) * v[i]
        band_matvec_add(Ms, v, 1.0, rhs)
        if has_damping:
            band_matvec_add(Cs, v, -h * (1.0 - theta), rhs)
        band_matvec_add(Ks, tmp, -h, rhs)
        if loads.mode != 0:
            load_at(k, loads, Rn)
            load_at(k + 1, loads, R1)
            for i in range(n):
                rhs[i] += h * ((1.0 - theta) * Rn[i] + theta * R1[i])
        band_cho_solve(Lw, rhs, vfree)
        project_rows(rows, m2, vfree, v, u, yfree, yold, ru)
        for j in range(c):
            if kind[j] == NORMAL:
                active[j] = gap[j] - (ru[2 * j] + 0.5 * h * yold[2 * j]) <= 0.0
            else:
                active[j] = True
        # the step's contact problem (Stewart-Trinkle LCP, Lemke), warm-started from the states
        # of the previous step. Static friction k_s for pairs that were sticking, k_f for sliding
        # ones; a sliding pair whose slip would reverse in the step (a turning point) is solved
        # again with k_s: it sticks if the force that holds it stays within k_s F_N.
        for j in range(c):
            target = -restitution * yold[2 * j] if yold[2 * j] > 0.0 else 0.0
            y0[2 * j] = yfree[2 * j] - target
            y0[2 * j + 1] = yfree[2 * j + 1] - wsurf[j]
            gn_known[j] = 0.0
            if kind[j] == NORMAL:
                nmode[j] = 1 if active[j] else 0
            else:
                gn_known[j] = h * ((1.0 - theta) * fn_grid[f0, j] + theta * fn_grid[f1, j])
                nmode[j] = 2 if gn_known[j] > 0.0 else 0
            tmode[j] = 1 if (has_t[j] and kf[j] > 0.0 and nmode[j] != 0) else 0
            coef[j] = ks[j] if st_prev[j] == STICK else kf[j]
        sweeps = 0
        for attempt in range(2):
            status, piv = solve_contact(D, y0, nmode, tmode, coef, gn_known, sgn, st_prev,
                                        sg_prev, g, st, sg, Mm, T, fv, iv, max_pivots)
            counts[0] += 1
            counts[1] += piv
            sweeps += piv
            if status != 0:
                return 3, k + 1
            again = False
            for j in range(c):
                if (tmode[j] == 1 and coef[j] < ks[j] and st_prev[j] == SLIP and st[j] == SLIP
                        and sg[j] != sg_prev[j]):
                    coef[j] = ks[j]
                    again = True
            if not again:
                break
            counts[2] += 1
        for r in range(m2):
            p[r] = -g[r]
        for j in range(c):
            st_prev[j] = st[j]
            sg_prev[j] = sg[j]
        ITERS[row] = sweeps
        finite = True
        add_columns(vfree, Yw, p, m2, vnew)
        for i in range(n):
            vn = vnew[i]
            A[row, i] = (vn - v[i]) / h  # mean acceleration over the step
            u[i] += h * ((1.0 - theta) * v[i] + theta * vn)
            v[i] = vn
            if not (np.isfinite(u[i]) and np.isfinite(vn)):
                finite = False
        if not finite:
            return 5, k + 1
        for i in range(n):
            U[row, i] = u[i]
            V[row, i] = v[i]
        for j in range(c):
            pn = -p[2 * j] if kind[j] == NORMAL else (
                h * ((1.0 - theta) * fn_grid[f0, j] + theta * fn_grid[f1, j]) if active[j] else 0.0)
            SN[row, j] = pn
            STI[row, j] = p[2 * j + 1]
            FN[row, j] = pn / h if kind[j] == NORMAL else fn_grid[f1, j]
            FT[row, j] = p[2 * j + 1] / h
            if kind[j] == NORMAL and pn <= 0.0:
                ST[row, j] = OPEN
            elif kind[j] != NORMAL and fn_grid[f1, j] <= 0.0 and pn <= 0.0:
                ST[row, j] = OPEN
            elif has_t[j] and kf[j] > 0.0:
                ST[row, j] = st[j] if st[j] != OPEN else STICK
            else:
                ST[row, j] = SLIP
            SG[row, j] = sg[j]
        if k == 0 and row0 == 0:
            for i in range(n):
                A[0, i] = A[row, i]
        cur = row
        row = keep_step(k + 1, row, saved)
        vmax = largest_speed(v)
        vpeak = max(vpeak, vmax)
        if (k + 1) * h >= rest_from:
            resting = rest_count(resting, vmax, vpeak, rest_tol, ST[cur], has_t, kf, SLIP)
            if resting >= 3:
                return 1, k + 1
    return 0, nsteps


def setup(problem: Problem, rest, *, theta: float = 0.5, restitution: float = 0.0,
          tolerance: float = 1e-12, max_sweeps: int = 200) -> Prepared:
    """Family 5: Moreau-Jean time stepping (velocity-level theta method with impulses).

    Options
    -------
    theta : weight of the theta-method, ``1/2 <= theta <= 1`` (default 1/2, energy-conserving for
        the free structure; ``theta = 1`` is implicit Euler, dissipative).
    restitution : Newton's coefficient ``e`` in ``[0, 1]`` (default 0: perfectly plastic, the
        paper's assumption).
    tolerance, max_sweeps : kept for compatibility (the contact problem is solved exactly by
        Lemke's method now; ``tolerance`` is checked and unused). ``max_sweeps`` caps the Lemke
        pivots per step at ``max(max_sweeps, 50 (4 pairs + 1))``; the cap, or a problem Lemke
        cannot solve, raises ContactSolverError naming the step.
    energy_tolerance, stop_at_rest, rest_velocity : the driver's (:mod:`vibrocontact.driver`),
        as for ``"constraint"``.

    Result: ``normal_impulse``/``tangent_impulse`` are the step impulses ``P_N``, ``P_T`` (the
    unknowns of the method); ``normal_force``/``tangent_force`` are their means ``P/h`` over the
    step (prescribed ``F_N`` at the grid time for prescribed-force pairs); ``a`` is the mean
    acceleration ``(v+ - v)/h`` of the step ending at each time (row 0 copies row 1);
    ``iterations`` the Lemke pivots of each step. ``lambda0``, ``lambda1`` are NaN (no
    multipliers here).
    ``stats``: ``contact_solves`` (LCPs solved), ``lemke_pivots``, ``contact_solver_iterations``
    (= pivots), ``static_resolves`` (steps solved again with ``k_s`` at a stop),
    ``impulse_level_resolutions`` (always 0 here: the method works with impulses only).
    """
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
    C, K = P.model.C, P.model.K
    Lw, Yw, D = (kernel_array(x) for x in step_response(
        P, (h * theta) ** 2, h * theta, "the iteration matrix M + h theta C + (h theta)^2 K "
        "is not positive definite"))
    rows = P.rows
    max_pivots = max(int(max_sweeps), 50 * (4 * c + 1))
    store = allocate(P.plan, n, c, multipliers=False, max_iterations=2 * max_pivots)
    if c:
        closed = P.initially_closed()
        fn0 = P.loads.normal_forces[0]
        store.state[0] = np.where(closed & ((P.per_pair.kind == NORMAL) | (fn0 > 0)), STICK, OPEN)
        store.normal_force[0] = fn0
    if P.nsteps == 0:
        store.a[0] = P.solve_mass(P.load_at(0) - C @ P.v0 - K @ P.u0)
    counts = np.zeros(4, np.int64)
    st_start = np.ascontiguousarray(store.state[0]) if c else np.zeros(0, np.int64)
    step = StepMatrices(Lw, np.ascontiguousarray(rows), Yw, D)
    head = (P.bands, step, P.per_pair, P.loads, h, theta, restitution, P.u0, P.v0, st_start,
            max_pivots, *rest)

    def failure(status, where, more):
        if status == 3:
            return ContactSolverError(f"moreau-jean: the contact problem was not solved at "
                                      f"{where} (Lemke's method ended on a ray or hit "
                                      f"{max_pivots} pivots)")
        return FloatingPointError(f"moreau-jean: the solution became non-finite at {where}")

    def report(last, more):
        return dict(contact_solver_iterations=store.iteration_total(),
                    lemke_pivots=int(counts[1]), contact_solves=int(counts[0]),
                    static_resolves=int(counts[2]), impulse_level_resolutions=0)

    return Prepared(run_moreau_jean, head, store, (counts, lcp_workspace(c)), failure, report)


FAMILY = Family("moreau-jean", setup)
run = FAMILY  # the family's runner: run(problem, **options) -> Result
