"""Family 3, contact as forces: GN22 with a penalty normal law and the spring-dashpot friction (6).

This module also holds the compiled time loop shared with family 2 (``methods/arctan.py``): both
replace the paper's constraints by *forces* that are functions of the contact rows' displacement
and velocity, so the step is a small nonlinear system in row space.

Step (GN22, ``b0 = beta0 dt^2/2``, ``b1 = beta1 dt``, the acceleration increment ``d``)::

    (M + b1 C + b0 K) d = R(t+dt) - M a - C q1 - K q0 + rows^T phi
    u = q0 + b0 d,   v = q1 + b1 d,   a_{n+1} = a_n + d

with ``phi`` the contact forces in row space (pair j: ``phi[2j] = -F_N`` along its normal row,
``phi[2j+1] = F_T`` along its tangent row; sign conventions of :mod:`vibrocontact.model`). With
``Y = A^-1 rows^T`` and ``DA = rows Y`` (once per dt) the row displacements and velocities are
affine in ``phi``, and Newton's method solves ``phi = F(x(phi), w(phi))`` on ``2c`` unknowns only;
one banded solve per step, none per iteration.

Laws (per pair):

* normal row (penalty): ``F_N = max(0, k_N p + c_N p')`` while the penetration ``p = n @ u - gap``
  is positive, else 0 (it never pulls). Prescribed-force pairs take ``F_N(t)`` from the Contact.
* tangent row, spring-dashpot (6): ``trial = k_T (s - s0) + c_T (tau @ v - w_belt)`` with
  ``s = tau @ u - w_belt t`` the slip displacement and ``s0`` the anchor (the paper's ``U0``, the
  slip displacement when sticking began); ``F_T = -trial`` while ``|trial| < k_f F_N`` (stick),
  else ``F_T = -k_f F_N sign(trial)`` (slip) and the anchor is reset after the step.
* tangent row, arctan (3'): ``F_T = -k_f F_N (2/pi) arctan(alpha (tau @ v - w_belt))``.

The saturation of (6) is a return mapping: Newton uses the branch (stick or slip) of its current
iterate, a semi-smooth Newton; it converges in a few iterations or the step is reported.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from ..contact_laws import arctan_shape, arctan_shape_slope
from ..contact_states import OPEN, SLIP, STICK
from ..driver import Family, Prepared
from ..loop_parts import (add_columns, gn22_free_step, keep_step, largest_speed, load_at,
                          loop_sizes, project_rows, rest_count)
from ..problem import (NORMAL, Problem, check_scalar, kernel_array, reject_continuous_part,
                       step_response)
from ..records import StepMatrices
from ..result import ContactSolverError, allocate
from .constraint import check_newmark

LAW_SPRING, LAW_ARCTAN = 0, 1  # tangential law codes of the compiled loop
RESET_SATURATED, RESET_ZERO = 0, 1


class ForceLaws(NamedTuple):
    """The contact laws of families 2 and 3, as the compiled loop takes them."""

    law: int  #: the tangential law: LAW_SPRING (6) or LAW_ARCTAN (3')
    alpha: float  #: the arctan law's sharpness (time / length)
    kN: np.ndarray  #: (c,) penalty stiffness of the normal spring (force / length)
    cN: np.ndarray  #: (c,) its damping (force time / length)
    kT: np.ndarray  #: (c,) the spring-dashpot law's tangential stiffness k_k
    cT: np.ndarray  #: (c,) its damping
    reset: int  #: the anchor after a slip: RESET_SATURATED or RESET_ZERO
    stick_velocity: float  #: slip speed below which an arctan pair is reported as sticking


@njit(cache=True, error_model="numpy", _nrt=False)
def dense_solve(J, rhs, x, A, b):
    """Solve the small dense system ``J x = rhs`` (Gauss, partial pivoting); False if singular.
    ``A``, ``b`` are scratch of J's and rhs's shapes (no allocation inside the time loop)."""
    m = rhs.shape[0]
    for i in range(m):
        b[i] = rhs[i]
        for j in range(m):
            A[i, j] = J[i, j]
    scale = 0.0
    for i in range(m):
        for j in range(m):
            scale = max(scale, abs(A[i, j]))
    for k in range(m):
        p = k
        for i in range(k + 1, m):
            if abs(A[i, k]) > abs(A[p, k]):
                p = i
        if abs(A[p, k]) <= 1e-14 * scale:
            return False
        if p != k:
            for j in range(m):
                A[k, j], A[p, j] = A[p, j], A[k, j]
            b[k], b[p] = b[p], b[k]
        for i in range(k + 1, m):
            f = A[i, k] / A[k, k]
            for j in range(k, m):
                A[i, j] -= f * A[k, j]
            b[i] -= f * b[k]
    for k in range(m - 1, -1, -1):
        s = b[k]
        for j in range(k + 1, m):
            s -= A[k, j] * x[j]
        x[k] = s / A[k, k]
    return True


@njit(cache=True, error_model="numpy", _nrt=False)
def contact_forces(x, w, t1, kind, has_t, kf, gap, wsurf, fn1, law, alpha, kN, cN, kT, cT,
                   anchor, phi, Jx, Jw, saturated, branch, force_stick):
    """Row-space contact forces ``phi`` at row displacements ``x`` and velocities ``w``.

    Also the Jacobians ``Jx = dphi/dx``, ``Jw = dphi/dw`` (2c x 2c, 2x2 blocks per pair) and, for
    the spring-dashpot law, which pairs are saturated (slipping) and on which side (``branch``:
    -1, 0 stick, +1 for ``trial`` below, inside, above the limit). ``force_stick[j]`` evaluates
    pair j on its stick branch whatever the trial (Newton's branch guard). ``kN, cN, kT, cT`` per
    pair.
    """
    c = kind.shape[0]
    for r in range(2 * c):
        phi[r] = 0.0
        for r2 in range(2 * c):
            Jx[r, r2] = 0.0
            Jw[r, r2] = 0.0
    for j in range(c):
        rn, rt = 2 * j, 2 * j + 1
        saturated[j] = False
        branch[j] = 0
        fn, dfn_dx, dfn_dw = 0.0, 0.0, 0.0
        if kind[j] == NORMAL:
            pen = x[rn] - gap[j]
            if pen > 0.0:
                trial_n = kN[j] * pen + cN[j] * w[rn]
                if trial_n > 0.0:  # a penalty dashpot must not pull a separating pair
                    fn, dfn_dx, dfn_dw = trial_n, kN[j], cN[j]
            phi[rn] = -fn
            Jx[rn, rn] = -dfn_dx
            Jw[rn, rn] = -dfn_dw
        else:
            fn = fn1[j]
        if not has_t[j] or kf[j] <= 0.0 or fn <= 0.0:
            continue
        vs = w[rt] - wsurf[j]
        if law == LAW_ARCTAN:
            shape = arctan_shape(alpha, vs)  # (3')
            phi[rt] = -kf[j] * fn * shape
            Jw[rt, rt] = -kf[j] * fn * arctan_shape_slope(alpha, vs)
            Jx[rt, rn] = -kf[j] * shape * dfn_dx
            Jw[rt, rn] = -kf[j] * shape * dfn_dw
        else:
            s = x[rt] - wsurf[j] * t1
            trial = kT[j] * (s - anchor[j]) + cT[j] * vs  # (6): spring + dashpot from U0
            limit = kf[j] * fn
            if abs(trial) < limit or force_stick[j]:
                phi[rt] = -trial
                Jx[rt, rt] = -kT[j]
                Jw[rt, rt] = -cT[j]
            else:
                sgn = 1.0 if trial > 0.0 else -1.0
                saturated[j] = True
                branch[j] = 1 if trial > 0.0 else -1
                phi[rt] = -kf[j] * fn * sgn
                Jx[rt, rn] = -kf[j] * sgn * dfn_dx
                Jw[rt, rn] = -kf[j] * sgn * dfn_dw


def force_workspace(n: int, c: int):
    """The scratch arrays of :func:`run_force_laws` (zeros): rows of a few 2-D arrays."""
    m2 = 2 * c
    return (np.zeros((8, n)), np.zeros((11, m2)), np.zeros((4, m2, m2)), np.zeros((2, c)),
            np.zeros((3, c), np.bool_), np.zeros((2, c), np.int64))


# no reference counting (nothing in here allocates): each array argument of a call costs an
# atomic increment and decrement otherwise, as in the constraint kernel (vibrocontact._kernel)
@njit(cache=True, error_model="numpy", _nrt=False)
def run_force_laws(bands, step, pairs, loads, laws, dt, beta0, beta1, u0, v0, a0, phi0,
                   anchor0, newton_tol, newton_max, rest_from, rest_tol, saved, ANCH, work):
    """GN22 time loop with contact forces solved by Newton in row space.

    The records (:mod:`vibrocontact.records`): ``bands`` the structure's band matrices,
    ``step`` GN22's step matrix and its response to the contact rows, ``pairs``, ``loads``,
    ``laws`` the contact laws (:class:`ForceLaws`), ``saved`` the rows it stores (``ANCH`` the
    anchors of each saved row); ``work`` the scratch of :func:`force_workspace`.

    Returns ``(status, last_step)``: status 0 ok, 1 stopped at rest (after ``rest_from``, all
    speeds below ``rest_tol`` (or 1e-6 of the peak speed when ``rest_tol <= 0``) for three steps,
    no pair slipping), 3 Newton did not converge, 4 singular Newton matrix, 5 non-finite state.
    The kept steps are stored as in the constraint loop (:func:`vibrocontact.loop_parts.keep_step`;
    ``L0``, ``L1`` are not written: this family has no multipliers).
    """
    Ms, Cs, Ks, _, has_damping = bands
    Lfac, rows, Y, DA = step
    kind, has_t, kf, _, gap, wsurf, _, _, _, _ = pairs
    law, alpha, kN, cN, kT, cT, reset, stick_velocity = laws
    U, V, A, ST, SG, FN, FT, SN, STI, ITERS = (saved.U, saved.V, saved.A, saved.ST, saved.SG,
                                               saved.FN, saved.FT, saved.SN, saved.STI,
                                               saved.ITERS)
    wn, wr, wm, wc, wcb, wci = work
    fn_grid = loads.normal_forces
    nsteps, n, c, fn_last = loop_sizes(saved, loads)
    m2 = 2 * c
    resting = 0  # consecutive steps at rest
    vpeak = 0.0
    b0 = 0.5 * beta0 * dt * dt
    b1 = beta1 * dt
    # every array of the loop is a row of the workspace (zeros, from force_workspace)
    u, v, a, G, d0, q0, q1, R = wn[0], wn[1], wn[2], wn[3], wn[4], wn[5], wn[6], wn[7]
    phi, phi_prev, F, res, res_work, dphi, x, w, rfree, rq0, rq1 = (
        wr[0], wr[1], wr[2], wr[3], wr[4], wr[5], wr[6], wr[7], wr[8], wr[9], wr[10])
    Jx, Jw, J, J_work = wm[0], wm[1], wm[2], wm[3]
    anchor, fn_prev = wc[0], wc[1]
    saturated, force_stick, no_force = wcb[0], wcb[1], wcb[2]
    branch, branch_prev = wci[0], wci[1]
    for i in range(n):  # element-wise copies: a slice assignment needs numba's runtime
        u[i], v[i], a[i] = u0[i], v0[i], a0[i]
        U[0, i], V[0, i], A[0, i] = u0[i], v0[i], a0[i]
    for r in range(m2):
        phi[r] = phi_prev[r] = phi0[r]
    for j in range(c):
        anchor[j] = anchor0[j]
    for j in range(c):
        fn_prev[j] = -phi0[2 * j] if kind[j] == NORMAL else fn_grid[0, j]
        FN[0, j] = fn_prev[j]
        FT[0, j] = phi0[2 * j + 1]
        ANCH[0, j] = anchor[j]
    row = keep_step(0, 0, saved)
    for k in range(nsteps):
        fk = min(k + 1, fn_last)
        t1 = (k + 1) * dt
        if loads.mode != 0:
            load_at(k + 1, loads, R)
        gn22_free_step(dt, Lfac, Ms, Cs, Ks, has_damping, a, u, v, R, q0, q1, G, d0)
        project_rows(rows, m2, d0, q0, q1, rfree, rq0, rq1)
        # Newton on phi = F(x(phi), w(phi)), warm-started from the forces at t_n
        converged = False
        it = 0
        for j in range(c):
            branch_prev[j] = 0
        while True:
            for r in range(m2):
                s = rfree[r]
                for r2 in range(m2):
                    s += DA[r, r2] * phi[r2]
                x[r] = rq0[r] + b0 * s
                w[r] = rq1[r] + b1 * s
            contact_forces(x, w, t1, kind, has_t, kf, gap, wsurf, fn_grid[fk], law, alpha,
                           kN, cN, kT, cT, anchor, F, Jx, Jw, saturated, branch, no_force)
            rmax = 0.0
            scale = 1e-300
            for r in range(m2):
                res[r] = phi[r] - F[r]
                rmax = max(rmax, abs(res[r]))
                scale = max(scale, abs(phi[r]), abs(F[r]))
            if rmax <= newton_tol * scale:
                converged = True
                break
            if it >= newton_max:
                break
            # branch guard of the return mapping (6): an iterate that jumps from one saturated
            # side to the other skips the stick branch between them; linearise there instead
            guard = False
            for j in range(c):
                force_stick[j] = branch[j] * branch_prev[j] == -1
                guard = guard or force_stick[j]
                branch_prev[j] = branch[j]
            if guard:
                contact_forces(x, w, t1, kind, has_t, kf, gap, wsurf, fn_grid[fk], law, alpha,
                               kN, cN, kT, cT, anchor, F, Jx, Jw, saturated, branch, force_stick)
                for r in range(m2):
                    res[r] = phi[r] - F[r]
            # J = I - (b0 Jx + b1 Jw) DA
            for r in range(m2):
                for r2 in range(m2):
                    s = 0.0
                    for r3 in range(m2):
                        s += (b0 * Jx[r, r3] + b1 * Jw[r, r3]) * DA[r3, r2]
                    J[r, r2] = (1.0 if r == r2 else 0.0) - s
            if not dense_solve(J, res, dphi, J_work, res_work):
                return 4, k + 1
            for r in range(m2):
                phi[r] -= dphi[r]
            it += 1
        if not converged:
            return 3, k + 1
        ITERS[row] = it
        finite = True
        add_columns(d0, Y, phi, m2, G)  # G, free after the solve: the step's increment
        for i in range(n):
            dd = G[i]
            u[i] = q0[i] + b0 * dd
            v[i] = q1[i] + b1 * dd
            a[i] = a[i] + dd
            if not (np.isfinite(u[i]) and np.isfinite(v[i]) and np.isfinite(a[i])):
                finite = False
        if not finite:
            return 5, k + 1
        for i in range(n):
            U[row, i], V[row, i], A[row, i] = u[i], v[i], a[i]
        for j in range(c):
            rn, rt = 2 * j, 2 * j + 1
            fn = -phi[rn] if kind[j] == NORMAL else fn_grid[fk, j]
            FN[row, j] = fn
            FT[row, j] = phi[rt]
            SN[row, j] = dt * ((1.0 - beta1) * fn_prev[j] + beta1 * fn)
            STI[row, j] = dt * ((1.0 - beta1) * phi_prev[rt] + beta1 * phi[rt])
            fn_prev[j] = fn
            vs = w[rt] - wsurf[j]
            SG[row, j] = 1.0 if vs >= 0.0 else -1.0
            if fn <= 0.0:
                ST[row, j] = OPEN
            elif law == LAW_SPRING:
                ST[row, j] = SLIP if (saturated[j] or kf[j] <= 0.0 or not has_t[j]) else STICK
                if saturated[j]:
                    SG[row, j] = -1.0 if phi[rt] > 0.0 else 1.0  # slip opposes the friction
                    s = x[rt] - wsurf[j] * t1
                    if reset == RESET_ZERO:
                        anchor[j] = s  # the paper's text: the deformation is "taken equal to zero"
                    else:
                        anchor[j] = s - SG[row, j] * kf[j] * fn / kT[j]
            else:
                ST[row, j] = STICK if abs(vs) <= stick_velocity else SLIP
            ANCH[row, j] = anchor[j]
        cur = row
        row = keep_step(k + 1, row, saved)
        for r in range(m2):
            phi_prev[r] = phi[r]
        vmax = largest_speed(v)
        vpeak = max(vpeak, vmax)
        if t1 >= rest_from:
            resting = rest_count(resting, vmax, vpeak, rest_tol, ST[cur], has_t, kf, SLIP)
            if resting >= 3:
                return 1, k + 1
    return 0, nsteps


def forces_setup(problem: Problem, rest, *, method: str, law: int, beta0: float, beta1: float,
                 alpha: float, normal_stiffness, normal_damping, tangent_stiffness,
                 tangent_damping, reset: int, newton_tol: float, newton_max: int,
                 stick_velocity: float) -> Prepared:
    """Shared set-up of families 2 and 3 (validated options in, the driver's Prepared out)."""
    P = problem
    reject_continuous_part(P, method)
    beta0, beta1 = check_newmark(P, beta0, beta1)
    newton_tol = check_scalar("newton_tol", newton_tol)
    if not newton_tol > 0:
        raise ValueError(f"newton_tol must be > 0, got {newton_tol}")
    if int(newton_max) < 1:
        raise ValueError(f"newton_max must be >= 1, got {newton_max}")
    n, c, dt = P.n, P.pairs, P.dt
    kN = _per_pair("normal_stiffness", normal_stiffness, c)
    cN = _per_pair("normal_damping", normal_damping, c)
    kT = _per_pair("tangent_stiffness", tangent_stiffness, c)
    cT = _per_pair("tangent_damping", tangent_damping, c)
    pairs = P.per_pair
    normal_pairs = pairs.kind == NORMAL
    if np.any(normal_pairs & (kN <= 0)):
        raise ValueError("contacts with a normal row need normal_stiffness > 0 (the penalty "
                         "spring k_N, force/length)")
    if law == LAW_SPRING and np.any(pairs.has_t & (pairs.kf > 0) & (kT <= 0)):
        raise ValueError("the spring-dashpot law (6) needs tangent_stiffness > 0 (k_k, force/length)")
    b0, b1 = 0.5 * beta0 * dt * dt, beta1 * dt
    C, K = P.model.C, P.model.K
    Lfac, Y, DA = (kernel_array(x) for x in step_response(
        P, b0, b1, "the step matrix M + b1 C + b0 K is not positive definite"))
    rows = P.rows

    # initial forces from the laws at (u0, v0), anchors at the initial slip displacement
    x0, w0 = rows @ P.u0, rows @ P.v0
    anchor0 = x0[1::2].copy()
    phi0 = np.zeros(2 * c)
    if c:
        contact_forces(x0, w0, 0.0, pairs.kind, pairs.has_t, pairs.kf, pairs.gap, pairs.wsurf,
                       P.loads.normal_forces[0], law,
                       alpha, kN, cN, kT, cT, anchor0, phi0, np.zeros((2 * c, 2 * c)),
                       np.zeros((2 * c, 2 * c)), np.zeros(c, np.bool_), np.zeros(c, np.int64),
                       np.zeros(c, np.bool_))
    a0 = P.solve_mass(P.load_at(0) - C @ P.v0 - K @ P.u0 + rows.T @ phi0)

    store = allocate(P.plan, n, c, multipliers=False, max_iterations=int(newton_max),
                     anchors=True)
    if c:
        fn0 = np.where(normal_pairs, -phi0[0::2], P.loads.normal_forces[0])
        store.state[0] = np.where(fn0 > 0, STICK, OPEN)
    laws = ForceLaws(law, float(alpha), kN, cN, kT, cT, reset, float(stick_velocity))
    head = (P.bands, StepMatrices(Lfac, rows, Y, DA), pairs, P.loads, laws,
            dt, beta0, beta1, P.u0, P.v0, a0, phi0, anchor0, newton_tol, int(newton_max), *rest)

    def failure(status, where, more):
        if status == 3:
            return ContactSolverError(
                f"{method}: Newton did not converge in newton_max = {newton_max} iterations at "
                f"{where} (dt = {dt:g}); the contact law is too stiff for this step: reduce dt"
                + (f" or alpha (= {alpha:g})" if law == LAW_ARCTAN else
                   " or the penalty stiffness"))
        if status == 4:
            return ContactSolverError(f"{method}: singular Newton matrix at {where}")
        return FloatingPointError(f"{method}: the solution became non-finite at {where}")

    def stored_energy(res):
        # stored energy of the contact springs: penalty 1/2 k_N p^2, tangential 1/2 k_T (s - s0)^2
        stored = np.zeros(res.t.size)
        if c:
            pen = np.clip(res.u @ rows[0::2].T - pairs.gap, 0.0, None) * normal_pairs
            stored += 0.5 * (kN * pen**2).sum(axis=1)
            if law == LAW_SPRING:
                s = res.u @ rows[1::2].T - np.outer(res.t, pairs.wsurf)
                stick = res.state == STICK
                anchors = store.anchor[:res.t.size]
                stored += 0.5 * (kT * np.where(stick, s - anchors, 0.0) ** 2).sum(axis=1)
        return stored

    def report(last, more):
        newton = store.iteration_total()
        return dict(newton_iterations=newton,
                    newton_max_per_step=int(np.nonzero(store.iteration_counts)[0].max(initial=0)),
                    contact_solver_iterations=newton, lemke_pivots=0,
                    impulse_level_resolutions=0)

    return Prepared(run_force_laws, head, store, (store.anchor, force_workspace(n, c)),
                    failure, report, stored_energy)


def _per_pair(name: str, value, c: int) -> np.ndarray:
    arr = np.array(value, dtype=float).ravel() if np.ndim(value) else np.full(c, float(value))
    if arr.shape != (c,):
        raise ValueError(f"{name} must be a number or one value per contact ({c}), "
                         f"got shape {arr.shape}")
    if not np.all(np.isfinite(arr)) or np.any(arr < 0):
        raise ValueError(f"{name} must be finite and >= 0")
    return arr


def setup(problem: Problem, rest, *, beta0: float = 0.5, beta1: float = 0.5,
          normal_stiffness=None, normal_damping=0.0, tangent_stiffness=None,
          tangent_damping=0.0, reset: str = "saturated", newton_tol: float = 1e-10,
          newton_max: int = 30) -> Prepared:
    """Family 3: GN22 with penalty normal contact and the spring-dashpot friction law (6).

    Options
    -------
    beta0, beta1 : GN22 parameters (default trapezoidal ``(1/2, 1/2)``); ``beta0 = 0`` is the
        explicit central-difference treatment of the penalty spring: stable only while
        ``dt < 2 / sqrt(k_N / m)`` (m the mass the contact row sees).
    normal_stiffness, normal_damping : penalty spring ``k_N`` (force/length) and dashpot ``c_N``
        (force time/length) of pairs with a normal row (a number or one per pair). Required when
        any pair has a normal row.
    tangent_stiffness, tangent_damping : ``k_k``, ``c_k`` of law (6) (force/length, force
        time/length). Required when any pair has friction.
    reset : ``"saturated"`` (default) on slip the anchor is moved so that the spring alone holds
        the limit, ``U0 = s - sign k_f F_N / k_k`` (elasto-plastic; steady sliding transmits
        ``k_f F_N``, as Coulomb); ``"zero"`` the paper's literal text after (6), ``U0 = s``: the
        spring reloads from zero and the mean sliding force is below ``k_f F_N`` by an amount
        that depends on ``k_k dt |v|`` (see the book's chapter on the alternatives).
    newton_tol, newton_max : relative residual of the contact forces, and iteration cap.
    energy_tolerance : the driver's (:mod:`vibrocontact.driver`): relative growth of the
        mechanical energy (plus contact-spring energy, minus the work of the loads) that triggers
        :class:`EnergyGrowthWarning`.
    stop_at_rest, rest_velocity : the driver's, as for ``"constraint"``: stop (status 1) once,
        after time ``stop_at_rest``, every speed stays below ``rest_velocity`` (default 1e-6 of
        the peak speed) for three steps and no pair slips.

    Pair states: 0 open (no force), 1 stick (spring below the limit), 2 slip (saturated).
    Raises ContactSolverError when Newton fails, naming the step.
    """
    if normal_stiffness is None:
        if np.any(problem.per_pair.kind == NORMAL):
            raise ValueError("method='penalty' needs normal_stiffness (k_N, force/length) for "
                             "contacts with a normal row")
        normal_stiffness = 0.0
    if tangent_stiffness is None:
        if np.any(problem.per_pair.has_t & (problem.per_pair.kf > 0)):
            raise ValueError("method='penalty' needs tangent_stiffness (k_k of law (6), "
                             "force/length) for contacts with friction")
        tangent_stiffness = 0.0
    if reset not in ("saturated", "zero"):
        raise ValueError(f"reset must be 'saturated' or 'zero', got {reset!r}")
    return forces_setup(problem, rest, method="penalty", law=LAW_SPRING, beta0=beta0,
                        beta1=beta1, alpha=0.0, normal_stiffness=normal_stiffness,
                        normal_damping=normal_damping, tangent_stiffness=tangent_stiffness,
                        tangent_damping=tangent_damping,
                        reset=RESET_ZERO if reset == "zero" else RESET_SATURATED,
                        newton_tol=newton_tol, newton_max=newton_max, stick_velocity=0.0)


FAMILY = Family("penalty", setup)
run = FAMILY  # the family's runner: run(problem, **options) -> Result
