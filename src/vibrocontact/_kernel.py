"""Compiled time loop of the constraint method (GN22 + Lagrange multipliers + active set).

Everything here works in "row space": each pair j owns two rows of ``rows`` — ``2j`` its normal row
(zero for a prescribed-force pair) and ``2j+1`` its tangent row (zero when absent). A vector ``g`` of
length ``2c`` holds the contact multipliers in the paper's convention: the generalised contact force
on the structure is ``-rows.T @ g`` (``g[2j] = lambda``, the normal force; ``g[2j+1] = mu``, minus
the tangential force). The step's vectors of this kind carry the paper's names: ``lam0`` the
forces at t+dt that place the closed pairs (position level), ``lam1`` the impulses of the
velocity jump (plastic impact), ``f_end`` the forces at t+dt from the acceleration level (the
paper's ``lambda0 + lambda2``: its ``lambda2`` is the acceleration jump's part,
``f_end - lam0``) and ``f_prev`` those at t_n. Because the rows are fixed, every
constraint-space matrix is a slice of the two Delassus matrices ``DA = rows A^-1 rows^T`` and
``DM = rows M^-1 rows^T``, computed once per dt, and the active-set iterations cost O(c^3)
with no pass over the DOFs.

A step (:func:`run`): the free increment from one banded solve; the paper's active-set loop
(warm-started from the state at t_n) on the position level (``lambda0``, pairs placed at t+dt) and
the velocity jump (``lambda1``), judged on the impulses of the whole step, with first-order
corrections of the events inside the step (turning point, breakaway, impact, an impact that ends
in a release; a loaded pair that opens is redone with its release at t_n, so no old force pushes
after it; a slip that stops sticks while static friction can hold it). Its answer is checked
(:func:`step_is_physical`: selection of the closed pairs by the free motion, the cone, the
displacement of each DOF, the energy balance); when the loop cycles, stalls or fails a check, the
step's contact problem is solved as LCPs by Lemke's method (:func:`lcp_step`, and
:func:`impulse_step` where the position level has no solution or would raise the energy). Then
the forces at t+dt from an acceleration-level complementarity solve (the loop, else an LCP; where
none exists, a Painleve-type case, the position-level forces are kept and the step is counted).
A step that leaves pairs beyond their surfaces (placed at mid-step, or the impulse level alone)
ends with its positions projected onto the admissible set of the normal pairs (an LCP,
:func:`place_on_surfaces`), as far as that adds no energy. With ``events=False`` no event
inside a step is located or corrected.

Pair state codes: 0 open, 1 stick, 2 slip (``sign`` gives the slip direction).
Status codes returned: 0 ok, 1 stopped at rest, 2 the step's LCP unsolved (or, with the paper's
step alone, no consistent acceleration-level state), 3 the paper's loop failed (paper's step
alone), 4 singular constraint system, 5 non-finite state, 6 no consistent initial contact forces.
"""
import numpy as np
from numba import njit

from . import contact_lcp
from .contact_laws import sliding_coefficient  # law (20), its one definition (inlined)
from .contact_lcp import solve_contact
from .contact_states import OPEN, SLIP, STICK
from .linalg import band_cho_solve, band_matvec_add, small_solve
from .loop_parts import gn22_free_step, keep_step, largest_speed, load_at, rest_count

NORMAL, PRESCRIBED = 0, 1


@njit(cache=True, error_model="numpy", _nrt=False)
def solve_level(D, st, sg, kind, kf, base, target, g_known, g, wsf, wsi):
    """Multipliers of one level for a given active set.

    Unknowns: ``lambda`` of every closed normal pair and ``mu`` of every sticking pair. A slipping
    normal pair's force direction is ``P_N + k_f s P_T`` (the paper's row replacement (10)-(11)), so
    its column is ``D[:, 2j] + k_f s D[:, 2j+1]`` while its constraint row stays ``P_N``: the
    system matrix is not symmetric. Solves ``sum_r' D[r, r'] g[r'] = base[r] - target[r]`` on the
    active rows and writes the full ``g`` (known prescribed friction included).
    Returns False on an inconsistent singular system. ``wsf`` (2c + 3, 2c) and ``wsi`` (2, 2c)
    are scratch space, so that a step allocates nothing.
    """
    c = st.shape[0]
    rows_act = wsi[0]
    m = np.int64(0)  # not the literal 0 (a literal argument is one more compilation)
    for j in range(c):
        if kind[j] == NORMAL and st[j] != OPEN:
            rows_act[m] = 2 * j
            m += 1
        if st[j] == STICK:
            rows_act[m] = 2 * j + 1
            m += 1
    W = wsf[: 2 * c]
    rhs = wsf[2 * c]
    x = wsf[2 * c + 1]
    for i in range(m):
        r = rows_act[i]
        acc = base[r] - target[r]
        for rr in range(2 * c):
            acc -= D[r, rr] * g_known[rr]
        rhs[i] = acc
        for i2 in range(m):
            r2 = rows_act[i2]
            col = D[r, r2]
            j2 = r2 // 2
            if r2 % 2 == 0 and st[j2] == SLIP:
                col += kf[j2] * sg[j2] * D[r, r2 + 1]
            W[i, i2] = col
    if m > 0:
        if not small_solve(W, rhs, m, x, wsi[1], wsf[2 * c + 2]):
            return False
    for r in range(2 * c):
        g[r] = g_known[r]
    for i in range(m):
        r = rows_act[i]
        g[r] += x[i]
        j = r // 2
        if r % 2 == 0 and st[j] == SLIP:
            g[r + 1] += kf[j] * sg[j] * x[i]
    return True


@njit(cache=True, error_model="numpy", _nrt=False, inline="always")
def known_friction(st, sg, kind, kf, fn, g_known):
    """Friction of slipping prescribed-force pairs: ``mu = k_f s F_N`` (known, not an unknown)."""
    c = st.shape[0]
    for r in range(2 * c):
        g_known[r] = 0.0
    for j in range(c):
        if kind[j] == PRESCRIBED and st[j] == SLIP:
            g_known[2 * j + 1] = kf[j] * sg[j] * fn[j]


@njit(cache=True, error_model="numpy", _nrt=False, inline="always")
def same_state(a_st, a_sg, b_st, b_sg):
    for j in range(a_st.shape[0]):
        if a_st[j] != b_st[j]:
            return False
        if a_st[j] == SLIP and a_sg[j] != b_sg[j]:
            return False
    return True


@njit(cache=True, error_model="numpy", _nrt=False)
def acceleration_level(DM, st_v, vslip, kind, kf, ks, frictional, fn, acc_free_rows, tol_v,
                       max_iter, st, sg, f_end, wsf, wsi, moving, f_known, target, hist_st,
                       hist_sg, li, lf, Mm, T, fv, iv, counts):
    """Contact forces at t_{n+1} consistent with the accelerations (the paper's lambda0 + lambda2).

    Closed pairs keep ``P_N a = 0`` while ``F_N >= 0``, else they release (``F_N = 0``, separating
    acceleration): releasing here keeps a vanished contact force out of ``a_n`` of the next step.
    Pairs at zero slip velocity stick while ``|mu| <= k_s F_N``, else they slip in the direction the
    force would push; pairs moving tangentially slip against their velocity.
    The paper's active-set iteration runs first; when it cycles, stalls or meets contradictory
    constraints, the same conditions are solved as an LCP by Lemke's method
    (:func:`vibrocontact.contact_lcp.solve_contact`: sliding pairs with their fixed direction,
    pairs at zero slip speed in the cone ``k_s``). Returns the number of iterations (plus pivots),
    or -1 when no consistent state exists (Lemke ends on a ray: a Painleve-type case), -2 on a
    singular system. ``wsf`` .. ``hist_sg``, ``li``, ``lf``, ``Mm`` .. ``iv`` are scratch;
    ``counts[5]`` counts these LCPs, ``counts[1]`` their pivots.
    """
    c = st_v.shape[0]
    for j in range(c):
        moving[j] = False
        target[j] = 0.0
        target[c + j] = 0.0
        st[j] = st_v[j]
        sg[j] = 1.0
        if st_v[j] != OPEN and frictional[j]:
            if abs(vslip[j]) > tol_v[j]:
                moving[j] = True
                st[j] = SLIP
                sg[j] = 1.0 if vslip[j] > 0 else -1.0
            else:
                st[j] = STICK
        elif st_v[j] != OPEN:
            st[j] = SLIP  # frictionless: closed, never stuck
        if kind[j] == PRESCRIBED and fn[j] <= 0.0:
            st[j] = OPEN
    for it in range(max_iter):
        for j in range(c):  # element-wise: a slice assignment needs numba's runtime
            hist_st[it, j] = st[j]
            hist_sg[it, j] = sg[j]
        known_friction(st, sg, kind, kf, fn, f_known)
        consistent = solve_level(DM, st, sg, kind, kf, acc_free_rows, target, f_known, f_end,
                                 wsf, wsi)
        changed = not consistent  # contradictory constraints: reject this combination
        fscale = 1e-300
        for r in range(2 * c):
            fscale = max(fscale, abs(f_end[r]))
        tol_f = 1e-11 * fscale
        for j in range(c if consistent else 0):
            if kind[j] == NORMAL and st[j] != OPEN and f_end[2 * j] < -tol_f:
                st[j] = OPEN
                changed = True
            elif kind[j] == NORMAL and st[j] == OPEN and st_v[j] != OPEN:
                # released pair must not accelerate into the obstacle
                a_n = acc_free_rows[2 * j]
                for rr in range(2 * c):
                    a_n -= DM[2 * j, rr] * f_end[rr]
                if a_n > 1e-10 * (abs(acc_free_rows[2 * j]) + 1e-300):
                    st[j] = STICK if (frictional[j] and not moving[j]) else SLIP
                    changed = True
        if not changed:
            for j in range(c):
                if st[j] == STICK:
                    fnj = f_end[2 * j] if kind[j] == NORMAL else fn[j]
                    if abs(f_end[2 * j + 1]) > ks[j] * fnj + tol_f:
                        st[j] = SLIP
                        sg[j] = 1.0 if f_end[2 * j + 1] > 0 else -1.0
                        changed = True
                elif st[j] == SLIP and not moving[j] and frictional[j]:
                    a_t = acc_free_rows[2 * j + 1]
                    for rr in range(2 * c):
                        a_t -= DM[2 * j + 1, rr] * f_end[rr]
                    if sg[j] * a_t < -1e-12 * (abs(acc_free_rows[2 * j + 1]) + 1e-300):
                        st[j] = STICK
                        changed = True
        if not changed:
            return it + 1
        cycled = not consistent
        for k in range(it + 1):
            if same_state(hist_st[k], hist_sg[k], st, sg):
                cycled = True
        if cycled:
            break
    # the iteration cycles or stalls: the acceleration-level LCP
    lnm, ltm, lst = li[0], li[1], li[2]
    lco, lgk, lsg, lsgo = lf[0], lf[1], lf[2], lf[3]
    for j in range(c):
        lnm[j] = 0
        ltm[j] = 0
        lco[j] = 0.0
        lgk[j] = 0.0
        lsg[j] = 1.0
        if st_v[j] != OPEN:
            if kind[j] == NORMAL:
                lnm[j] = 1
            elif fn[j] > 0.0:
                lnm[j] = 2
                lgk[j] = fn[j]
        if lnm[j] != 0 and frictional[j]:
            if moving[j]:
                ltm[j] = 2
                lco[j] = kf[j]
                lsg[j] = 1.0 if vslip[j] > 0 else -1.0
            else:
                ltm[j] = 1
                lco[j] = ks[j]
    total = np.int64(0)
    for attempt in range(c + 1):
        status, piv = solve_contact(DM, acc_free_rows, lnm, ltm, lco, lgk, lsg, st, sg, f_end,
                                    lst, lsgo, Mm, T, fv, iv, 50 * (4 * c + 1))
        counts[5] += 1
        counts[1] += piv
        total += piv
        if status != 0:
            return -1
        # a pair at rest that the k_s cone cannot hold slides with k_f, not on the boundary
        # of the k_s cone: solved again with it sliding in the direction found
        again = False
        for j in range(c):
            if ltm[j] == 1 and lst[j] == SLIP and kf[j] < ks[j]:
                ltm[j] = 2
                lco[j] = kf[j]
                lsg[j] = lsgo[j]
                again = True
        if not again:
            break
    for j in range(c):
        st[j] = lst[j]
        sg[j] = lsgo[j]
    return max_iter + total


@njit(cache=True, error_model="numpy", _nrt=False)
def band_energy(Ms, Ks, u, v):
    """Mechanical energy ``v M v / 2 + u K u / 2`` from the lower band storage of M and K."""
    n = u.shape[0]
    e = 0.0
    for j in range(n):
        e += Ms[0, j] * v[j] * v[j] + Ks[0, j] * u[j] * u[j]
    for d in range(1, Ms.shape[0]):
        for j in range(n - d):
            e += 2.0 * (Ms[d, j] * v[j + d] * v[j] + Ks[d, j] * u[j + d] * u[j])
    return 0.5 * e


@njit(cache=True, error_model="numpy", _nrt=False)
def energy_change(Ms, Ks, u0, v0, u1, v1):
    """``E(u1, v1) - E(u0, v0)`` (:func:`band_energy`), as ``(v1 - v0) M (v1 + v0) / 2 +
    (u1 - u0) K (u1 + u0) / 2``, each row's product ``(K (u1 + u0))_i`` formed before it is
    weighted by ``u1_i - u0_i``: equal in exact arithmetic (M, K symmetric), but without the
    cancellation of ``u K u`` in a structure that has moved far as a rigid body. That
    cancellation has a round-off of about ``n eps |u| |K| |u|``, which grows with the DOFs and
    the travel: on a 3000-DOF bar translated by 0.2 it exceeded the energy check's 1e-10 and
    made it reject correct steps (and the projection onto the surfaces stop short). Here the
    rows of a rigid translation cancel first, each to ``eps |K| |u|``, and only then meet the
    small step ``u1 - u0``."""
    n = u0.shape[0]
    p = Ms.shape[0] - 1
    e = 0.0
    for i in range(n):
        mv = Ms[0, i] * (v1[i] + v0[i])
        ku = Ks[0, i] * (u1[i] + u0[i])
        for d in range(1, p + 1):
            if i + d < n:
                mv += Ms[d, i] * (v1[i + d] + v0[i + d])
                ku += Ks[d, i] * (u1[i + d] + u0[i + d])
            if i >= d:
                mv += Ms[d, i - d] * (v1[i - d] + v0[i - d])
                ku += Ks[d, i - d] * (u1[i - d] + u0[i - d])
        e += (v1[i] - v0[i]) * mv + (u1[i] - u0[i]) * ku
    return 0.5 * e


@njit(cache=True, error_model="numpy", _nrt=False)
def step_is_physical(energy_only, c, n, kind, frictional, st, st_prev, graze, gap, rq0, rfree, b0,
                     umax, rnorm, S, ks, kfe, kfe_n, fn_prev, fn1, dt, gam, u, v, a, q0, q1, dfree,
                     Y, Z, lam0, lam1, Ms, Ks, R, R_prev, unew, vnew, ufree, vfree, dnew, passive,
                     vrow, rv):
    """The checks of a step's answer: returns 0 passed, else the failed check (1 selection,
    2 cone, 3 displacement, 4 energy; the step's LCP then decides).

    The state at t+dt is computed here once (``unew``, ``vnew`` and the increment ``dnew``) and
    reused by the step's update when the answer is taken as it is. ``energy_only``: the energy
    check alone (an LCP's answer, which meets the others by construction).

    * a pair the step closes is one the free motion (no contact force at t+dt) makes penetrate;
    * the friction impulse of the step is inside the cone ``max(k_s, k_f(v)) |S_N|``;
    * no DOF moves further than 1.5 x its velocities (before, after, free) and accelerations
      over the step allow;
    * a passive system (no belt, no continuous part (20)) gains no energy: the energy at t+dt
      minus the load's work over the step is at most the energy at t_n (the change computed as
      such, :func:`energy_change`), to 1e-10 of the energies, plus
      for frictional pairs a second-order allowance (friction impulse x change of the slip speed
      over the step / 2). ``passive``: 0 not passive (no energy check), 2 the trapezoidal rule
      (``beta0 = beta1 = 1/2``, which conserves the balance of a free step exactly), 1 another
      GN22, whose free step does not: there the bound is the larger of the balance at t_n and
      that of the step without contact forces. (With contact forces in ``a_n``, the free step's
      balance includes their work over the step, so it is no bound for the trapezoidal rule.)
    """
    for j in range(0 if energy_only else c):
        if st[j] == OPEN or graze[j]:
            continue
        if kind[j] == NORMAL:
            if st_prev[j] == OPEN:
                tol_x = 1e-10 * (abs(gap[j]) + umax * rnorm[2 * j]) + 1e-300
                if rq0[2 * j] + b0 * rfree[2 * j] - gap[j] < -tol_x:
                    return 1
            sn = S[2 * j]
        else:
            sn = dt * ((1.0 - gam) * fn_prev[j] + gam * fn1[j])
        if frictional[j]:
            # |k_f(v)|: on the falling branch of (20) below zero the friction drives the slip
            kmax = max(ks[j], max(abs(kfe[j]), abs(kfe_n[j])))
            if abs(S[2 * j + 1]) > kmax * abs(sn) * (1.0 + 1e-9) + 1e-300:
                return 2
    m2 = 2 * c
    for i in range(n):
        du = dfree[i]
        for r in range(m2):
            du -= Y[i, r] * lam0[r]
        dnew[i] = du
        unew[i] = q0[i] + b0 * du
        vv = q1[i] + (gam * dt) * du
        for r in range(m2):
            vv -= Z[i, r] * lam1[r]
        vnew[i] = vv
        ufree[i] = q0[i] + b0 * dfree[i]
        vfree[i] = q1[i] + (gam * dt) * dfree[i]
        if energy_only:
            continue
        bound = (dt * (abs(v[i]) + abs(vnew[i]) + abs(vfree[i]))
                 + dt * dt * (abs(a[i]) + abs(a[i] + dfree[i])))
        if abs(unew[i] - u[i]) > 1.5 * bound + 1e-12 * (abs(u[i]) + umax) + 1e-300:
            return 3
    if passive != 0:
        # the changes of the energy over the step, computed as changes (energy_change); the
        # energies themselves set the scale of round-off only (the free step's too: a
        # structure held at rest has e0 = e1 = 0 up to it)
        de1 = energy_change(Ms, Ks, u, v, unew, vnew)
        def_ = energy_change(Ms, Ks, u, v, ufree, vfree)
        e1 = band_energy(Ms, Ks, unew, vnew)
        e0 = e1 - de1
        ef = e0 + def_
        w = 0.0
        for i in range(n):
            w += 0.5 * (R_prev[i] + R[i]) * (unew[i] - u[i])
        ref = 0.0  # the balance E - W may not rise over the step
        if passive == 1:
            # ... or not beyond that of the free step (GN22 other than the trapezoidal rule
            # does not conserve the free energy exactly)
            wf = 0.0
            for i in range(n):
                wf += 0.5 * (R_prev[i] + R[i]) * (ufree[i] - u[i])
            ref = max(0.0, def_ - wf)
        scale = max(max(abs(e0), abs(ef)), max(abs(w), abs(e1)))
        # friction at a state change of a pair in contact (a stop, a breakaway, a reversal
        # inside the step) may move the balance by a second-order amount: the friction impulse
        # times the change of the slip speed over the step; impacts and frictionless pairs get
        # no allowance
        allow = 0.0
        for j in range(c):
            if frictional[j] and st[j] != OPEN and st_prev[j] != OPEN:
                allow += 0.5 * abs(S[2 * j + 1]) * abs(vrow[2 * j + 1] - rv[2 * j + 1])
        if de1 - w > ref + 1e-10 * scale + allow:
            # the contact forces' work carries the round-off of the motion they cancel: in a
            # thin wedge forces far above the load hold the structure, and the new state is a
            # sum of terms b0 Y lam0 (Z lam1) that cancel to their round-off, which those
            # forces (impulses) then multiply
            ucancel = 0.0
            vcancel = 0.0
            for i in range(n):
                su = abs(u[i]) + abs(unew[i])
                sv = abs(v[i]) + abs(vnew[i])
                for r in range(m2):
                    su += b0 * abs(Y[i, r] * lam0[r])
                    sv += abs(Z[i, r] * lam1[r])
                ucancel = max(ucancel, su)
                vcancel = max(vcancel, sv)
            cancel = 0.0
            for r in range(m2):
                cancel += rnorm[r] * (abs(lam0[r]) * ucancel + abs(lam1[r]) * vcancel)
            if de1 - w > ref + 1e-10 * scale + allow + 4e-15 * cancel:
                return 4
    return 0


@njit(cache=True, error_model="numpy", _nrt=False, inline="always")
def remove_force(j, n, Z, f, a):
    """Take pair ``j``'s forces ``f[2j], f[2j+1]`` out of the accelerations ``a`` (which hold
    ``-Z f``) and out of ``f``: the pair releases."""
    for i in range(n):
        a[i] += Z[i, 2 * j] * f[2 * j] + Z[i, 2 * j + 1] * f[2 * j + 1]
    f[2 * j] = 0.0
    f[2 * j + 1] = 0.0


#: the longest projection onto the surfaces, in multiples of what the penetrations need one by one
PROJECTION_REACH = 10.0


@njit(cache=True, error_model="numpy", _nrt=False)
def place_on_surfaces(c, n, dt, pairs, rows, rnorm, Z, DM, bands, R, R_prev, u_n, v_n, a_n, u, v,
                      a, du, Ku, Kdu, passive, st, sg, f_end, li, lf, Mm, T, fv, iv, counts):
    """Project the positions ``u`` at t+dt onto the admissible set of the normal pairs, when
    some pair penetrates: the closest admissible positions in the kinetic metric,
    ``u += s du`` with ``du = -M^-1 N^T x`` and ``0 <= x ⊥ gap - N (u + du) >= 0`` over every
    normal pair (an LCP in ``W = N M^-1 N^T``, :func:`contact_lcp.solve_contact`); velocities
    unchanged. Inequalities, not the equalities of the penetrating pairs: where two nearly
    antiparallel surfaces bound a thin channel or wedge, the equalities meet far away (at the
    wedge's apex), and projecting onto them moved the structure by 0.4 where it penetrated by
    1e-4. The accelerations follow the positions with the forces kept, ``a -= s M^-1 K du``, so
    the next step starts from a state that satisfies its equation of motion (with ``a`` left,
    the free step saw a spurious force ``K s du`` and its work fed energy in). A closed pair
    (``st``) that the projection moves clear of its surface opens: its force ``f_end`` leaves
    ``a`` and the state.

    Beyond the apex of a thin wedge the closest admissible point lies far along it: a
    projection longer than :data:`PROJECTION_REACH` times what the penetrations need one by one
    is not made unless the step's motion reaches as far (the bound of
    :func:`step_is_physical`). It is then tried once more with each pair's surface where the
    pair was at t_n if it penetrated then, and else not made (4). For a passive system ``s`` in
    [0, 1] is the largest for which the energy balance of the step
    ``E(u, v) - (R_n + R_{n+1})/2 (u - u_n)`` stays at most that of t_n (or where it already
    is): the projection adds no energy. ``passive`` as in :func:`step_is_physical`. Returns 0
    where no pair penetrates, 1 when the projection was made in full, 2 when only in part (the
    energy allowed no more) and 3 when not at all, 4 when no admissible position exists near
    (nothing moved). After 2 and 3 the step loop projects again in the next steps, as far as
    their energy balance allows.
    """
    kind, gap = pairs.kind, pairs.gap
    Ms, Ks, Lm = bands.Ms, bands.Ks, bands.Lm
    nmode, tmode, st_guess, st_out = li[0], li[1], li[2], li[3]
    coef, gn_known, sgn, sg_guess, sg_out, y0 = lf[0], lf[1], lf[2], lf[3], lf[4], lf[5]
    g = lf[7]  # not lf[6]: it holds the loop's turning points across steps
    umax = 0.0
    for i in range(n):
        umax = max(umax, abs(u[i]))
    near = False  # True only where a pass found an answer near enough (its loop breaks)
    for kept in range(2):
        # kept = 1: the surfaces moved to where the pairs were at t_n if they penetrated
        # then (a step keeps a penetration it starts with); tried when the projection onto
        # the gaps reaches too far: a round-off penetration at the apex of a thin wedge,
        # carried from step to step, would otherwise stop every other pair's projection
        penetrates = False
        for j in range(c):
            nmode[j] = 0
            tmode[j] = 0
            st_guess[j] = OPEN
            coef[j] = 0.0
            gn_known[j] = 0.0
            sgn[j] = 1.0
            sg_guess[j] = 1.0
            y0[2 * j] = 0.0
            y0[2 * j + 1] = 0.0
            if kind[j] != NORMAL:
                continue
            s = 0.0
            for i in range(n):
                s += rows[2 * j, i] * u[i]
            surface = gap[j]
            if kept == 1:
                s_n = 0.0
                for i in range(n):
                    s_n += rows[2 * j, i] * u_n[i]
                surface = max(gap[j], s_n)
            pen = s - surface
            nmode[j] = 1
            if pen > 1e-10 * (abs(gap[j]) + umax * rnorm[2 * j]) + 1e-300:
                penetrates = True
                st_guess[j] = SLIP  # closed: the warm start guesses the penetrating pairs placed
                y0[2 * j] = pen
            elif pen < 0.0:
                y0[2 * j] = pen  # clear of its surface: it may not be pushed into it
        if not penetrates:
            return 0 if kept == 0 else 4
        status, piv = solve_contact(DM, y0, nmode, tmode, coef, gn_known, sgn, st_guess,
                                    sg_guess, g, st_out, sg_out, Mm, T, fv, iv, 50 * (4 * c + 1))
        counts[0] += 1
        counts[1] += piv
        if status != 0:
            continue
        for i in range(n):
            s = 0.0
            for j in range(c):
                s -= Z[i, 2 * j] * g[2 * j]
            du[i] = s
            Kdu[i] = 0.0
        # the projection's length in the kinetic metric, sqrt(x W x), against what the
        # penetrations need one by one, sum pen_j / sqrt(W_jj): far more means the nearest
        # admissible point lies far along a thin wedge (beyond its apex), and the structure is
        # not moved there ...
        need = 0.0
        length = 0.0
        for j in range(c):
            if y0[2 * j] > 0.0:
                need += y0[2 * j] / np.sqrt(DM[2 * j, 2 * j])
            for jj in range(c):
                length += g[2 * j] * DM[2 * j, 2 * jj] * g[2 * jj]
        near = np.sqrt(max(length, 0.0)) <= PROJECTION_REACH * need
        if not near:
            # ... unless the motion over the step reaches that far (step_is_physical's bound)
            near = True
            for i in range(n):
                reach = dt * (abs(v_n[i]) + abs(v[i])) + dt * dt * (abs(a_n[i]) + abs(a[i]))
                if abs(u[i] + du[i] - u_n[i]) > 1.5 * reach:
                    near = False
        if near:
            break
    if not near:
        return 4
    band_matvec_add(Ks, du, 1.0, Kdu)
    frac = 1.0
    if passive != 0:
        rise = energy_change(Ms, Ks, u_n, v_n, u, v)  # of the balance E - W over the step
        for i in range(n):
            rise -= 0.5 * (R_prev[i] + R[i]) * (u[i] - u_n[i])
            Ku[i] = 0.0
        band_matvec_add(Ks, u, 1.0, Ku)
        lin = 0.0
        quad = 0.0
        for i in range(n):
            lin += (Ku[i] - 0.5 * (R_prev[i] + R[i])) * du[i]
            quad += 0.5 * du[i] * Kdu[i]
        room = max(-rise, 0.0)  # the balance may rise to that of t_n, not beyond
        if lin + quad > room:
            if quad > 0.0:
                frac = (-lin + np.sqrt(lin * lin + 4.0 * quad * room)) / (2.0 * quad)
            elif lin > 0.0:
                frac = room / lin
            else:
                frac = 1.0
            frac = min(max(frac, 0.0), 1.0)
    if frac <= 0.0:
        return 3
    band_cho_solve(Lm, Kdu, Ku)  # M^-1 K du, into Ku (no longer needed)
    for i in range(n):
        u[i] += frac * du[i]
        a[i] -= frac * Ku[i]
    for j in range(c):
        if kind[j] != NORMAL or st[j] == OPEN:
            continue
        s = 0.0
        for i in range(n):
            s += rows[2 * j, i] * u[i]
        if s - gap[j] < -1e-10 * (abs(gap[j]) + umax * rnorm[2 * j]) - 1e-300:
            remove_force(j, n, Z, f_end, a)
            st[j] = OPEN
            sg[j] = 1.0
    return 1 if frac >= 1.0 else 2


@njit(cache=True, error_model="numpy", _nrt=False, inline="always")
def velocity_rows(c, DA, lam0, rq1, rfree, b1, vrow):
    """The rows' velocities at t+dt before the velocity jump, with the position level's
    multipliers ``lam0``: ``vrow = rq1 + b1 (rfree - DA lam0)``."""
    for r in range(2 * c):
        s = 0.0
        for rr in range(2 * c):
            s += DA[r, rr] * lam0[rr]
        vrow[r] = rq1[r] + b1 * (rfree[r] - s)


@njit(cache=True, error_model="numpy", _nrt=False, inline="always")
def places_pairs(c, lnm, DA, lam0, rq0, rfree, b0, gap_eff, umax, rnorm):
    """Whether the position level's forces ``lam0`` leave every candidate pair (``lnm == 1``)
    outside its surface ``gap_eff`` and every pair they push on at it, to 1e-8 of the
    positions and the free motion. Lemke's answer is checked: in a jammed configuration (a
    self-locking frictional wedge hit at speed, where placing the pairs needs unbounded forces)
    its round-off made an "answer" of forces of 1e11 that left pairs up to 0.017 inside their
    surfaces."""
    for j in range(c):
        if lnm[j] != 1:
            continue
        s = 0.0
        for rr in range(2 * c):
            s += DA[2 * j, rr] * lam0[rr]
        off = rq0[2 * j] + b0 * (rfree[2 * j] - s) - gap_eff[j]
        # of the positions, and of the free motion over the step (a structure at rest at the
        # origin has no other scale)
        tol_x = 1e-8 * (abs(gap_eff[j]) + umax * rnorm[2 * j] + abs(rq0[2 * j])
                        + b0 * abs(rfree[2 * j])) + 1e-300
        if off > tol_x or (lam0[2 * j] > 0.0 and off < -tol_x):
            return False
    return True


@njit(cache=True, error_model="numpy", _nrt=False)
def lcp_step(c, kind, frictional, st_prev, sg_prev, st, sg, gap, wsurf, ru, rq0, rq1, rfree, b0,
             b1, dt, gam, umax, rnorm, ks, kf, kfe_n, fn_prev, fn1, f_prev, DA, DM, lam0, lam1,
             vrow, S, graze, li, lf, Mm, T, fv, iv, counts):
    """The step's contact problem as two LCPs (Lemke, :func:`contact_lcp.solve_contact`), the
    paper's two levels with guarantees:

    1. position level, forces ``lam0`` at t+dt (matrix ``DA``): the candidate pairs (closed at t_n,
       or made to penetrate by the free motion) are placed on their surfaces or left open,
       ``0 <= lam0_N ⊥ gap - position >= 0``; Coulomb's law between ``lam0_T`` and the slip
       velocity at t+dt (cone ``k_s`` for a pair stuck at t_n, ``k_f(v_n)`` for a sliding one;
       a slip that would reverse is solved again with ``k_s``: static friction takes over at a
       stop);
    2. velocity jump ``lam1`` of the placed pairs (matrix ``DM``): a plastic impact on the
       step's whole impulse ``S = dt ((1 - gam) f_prev + gam lam0) + lam1``,
       ``0 <= S_N ⊥ -v_N >= 0`` and ``S_T`` in the cone of ``S_N`` (maximal dissipation
       against the slip at t+dt). The jump may be negative: placing a pair by the position
       level alone reflects its normal velocity (the trapezoidal rule places it with
       ``v_N = -v_N^-``), and the jump takes that back, as the paper's loop does with its
       equality rows. A frictional pair with a prescribed normal force is in it too (the
       others' jumps move its slip): ``S_T`` in the cone of its known normal impulse
       ``dt ((1 - gam) F_n + gam F_{n+1})``.

    Returns False if Lemke fails (not expected: both matrices are positive semi-definite).
    """
    lnm, ltm, lst, lst2 = li[0], li[1], li[2], li[3]
    lco, lgk, lsg, lsgo, lsg2, ly0, gap_eff, mag, s0 = (lf[0], lf[1], lf[2], lf[3], lf[4],
                                                        lf[5], lf[7], lf[8], lf[9])
    maxpiv = 50 * (4 * c + 1)
    for j in range(c):
        graze[j] = False
        lnm[j] = 0
        ltm[j] = 0
        lco[j] = 0.0
        lgk[j] = 0.0
        lsg[j] = 1.0
        # the surface a pair is placed on: its gap, or where it is if it penetrates already (a
        # projection onto the gap would add energy; the penetration stays, O(dt v) at most)
        gap_eff[j] = max(gap[j], ru[2 * j])
        ly0[2 * j] = rfree[2 * j] - ((gap_eff[j] - rq0[2 * j]) / b0 if b0 > 0.0 else 0.0)
        ly0[2 * j + 1] = rfree[2 * j + 1] - (wsurf[j] - rq1[2 * j + 1]) / b1
        # the size of the terms that cancel in each row: what is below round-off of it is zero
        mag[2 * j] = abs(rfree[2 * j]) + ((abs(gap_eff[j]) + abs(rq0[2 * j])) / b0 if b0 > 0.0
                                          else 0.0)
        mag[2 * j + 1] = abs(rfree[2 * j + 1]) + (abs(wsurf[j]) + abs(rq1[2 * j + 1])) / b1
        if kind[j] == NORMAL:
            tol_x = 1e-10 * (abs(gap[j]) + umax * rnorm[2 * j]) + 1e-300
            if st_prev[j] != OPEN or rq0[2 * j] + b0 * rfree[2 * j] - gap[j] > -tol_x:
                lnm[j] = 1
        elif fn1[j] > 0.0:
            lnm[j] = 2
            lgk[j] = fn1[j]
        if lnm[j] != 0 and frictional[j]:
            ltm[j] = 1
            lco[j] = ks[j] if st_prev[j] == STICK else kfe_n[j]
            if st_prev[j] == SLIP and kfe_n[j] < 0.0:
                # the falling branch of (20) below zero has no cone: the pair slides on in its
                # direction at t_n with the friction along the slip, as the law says
                ltm[j] = 2
                lsg[j] = sg_prev[j]
    relaxed = False
    for attempt in range(c + 3):
        for r in range(2 * c):
            if abs(ly0[r]) <= 1e-12 * mag[r]:
                ly0[r] = 0.0
        status, piv = solve_contact(DA, ly0, lnm, ltm, lco, lgk, lsg, st, sg, lam0, lst, lsgo,
                                    Mm, T, fv, iv, maxpiv)
        counts[0] += 1
        counts[1] += piv
        if status == 0 and not places_pairs(c, lnm, DA, lam0, rq0, rfree, b0, gap_eff, umax,
                                            rnorm):
            status = 1
        if status != 0:
            if relaxed:
                return False
            # no placement is consistent with Coulomb's law at t+dt (a self-locking frictional
            # wedge hit at speed): the pairs are placed where they are at mid-step if that is
            # beyond the gap, so that the LCP's data are J x + (non-negative clearances), the
            # condition of Anitescu and Potra under which it has a solution; the penetration
            # is O(dt v), as in Moreau-Jean
            relaxed = True
            counts[10] += 1
            for j in range(c):
                gap_eff[j] = max(gap_eff[j], rq0[2 * j] - (b0 / b1) * rq1[2 * j])
                ly0[2 * j] = rfree[2 * j] - ((gap_eff[j] - rq0[2 * j]) / b0 if b0 > 0.0 else 0.0)
            continue
        again = False
        for j in range(c):
            if (ltm[j] == 1 and lco[j] < ks[j] and st_prev[j] == SLIP and lst[j] == SLIP
                    and lsgo[j] != sg_prev[j]):
                lco[j] = ks[j]
                again = True
        for j in range(c):
            # a pair the free motion left open but the others' forces push into its surface:
            # a candidate too (else it would end inside)
            if kind[j] == NORMAL and lnm[j] == 0:
                s = 0.0
                for rr in range(2 * c):
                    s += DA[2 * j, rr] * lam0[rr]
                tol_x = 1e-10 * (abs(gap[j]) + umax * rnorm[2 * j]) + 1e-300
                if rq0[2 * j] + b0 * (rfree[2 * j] - s) - gap_eff[j] > tol_x:
                    lnm[j] = 1
                    if frictional[j]:
                        ltm[j] = 1
                        lco[j] = ks[j] if st_prev[j] == STICK else max(kfe_n[j], 0.0)
                    again = True
        if not again:
            break
    velocity_rows(c, DA, lam0, rq1, rfree, b1, vrow)
    for j in range(c):
        placed = 0
        if lnm[j] == 1:
            s = 0.0
            for rr in range(2 * c):
                s += DA[2 * j, rr] * lam0[rr]
            tol_x = 1e-10 * (abs(gap[j]) + umax * rnorm[2 * j]) + 1e-300
            if lam0[2 * j] > 0.0 or rq0[2 * j] + b0 * (rfree[2 * j] - s) - gap_eff[j] > -tol_x:
                placed = 1
        elif lnm[j] == 2 and frictional[j]:
            # a prescribed force: the other pairs' jumps move its slip too, so its friction
            # is solved on the whole impulse as well, in the cone of its known normal impulse
            placed = 2
        lnm[j] = placed
        ltm[j] = (ltm[j] if ltm[j] == 2 else 1) if (placed != 0 and frictional[j]) else 0
        # the unknown of a placed pair is its whole impulse over the step: lam1 + s0
        s0[2 * j] = dt * ((1.0 - gam) * f_prev[2 * j] + gam * lam0[2 * j]) if placed else 0.0
        s0[2 * j + 1] = (dt * ((1.0 - gam) * f_prev[2 * j + 1] + gam * lam0[2 * j + 1])
                         if ltm[j] != 0 else 0.0)
        lgk[j] = 0.0
        if placed == 2:  # the known normal impulse over the step: its cone, and no jump
            lgk[j] = s0[2 * j] = dt * ((1.0 - gam) * fn_prev[j] + gam * fn1[j])
    for j in range(c):
        for r in (2 * j, 2 * j + 1):
            s = vrow[r] - (wsurf[j] if r == 2 * j + 1 else 0.0)
            size = abs(rq1[r]) + b1 * abs(rfree[r]) + abs(wsurf[j])
            for rr in range(2 * c):
                s += DM[r, rr] * s0[rr]
                size += abs(DM[r, rr] * s0[rr])
            # what is below the round-off of the sum is zero (a resting pair); a sum of
            # forces' impulses that cancel to a small row velocity keeps it (a thin wedge's
            # apex: 2e-8 left of terms 4e5)
            ly0[r] = 0.0 if abs(s) <= (8.0 * c + 8.0) * 2.2e-16 * size else s
    status, piv = solve_contact(DM, ly0, lnm, ltm, lco, lgk, lsg, lst, lsgo, lam1, lst2, lsg2,
                                Mm, T, fv, iv, maxpiv)
    counts[0] += 1
    counts[1] += piv
    if status != 0:
        return False
    for j in range(c):
        for r in (2 * j, 2 * j + 1):
            S[r] = dt * ((1.0 - gam) * f_prev[r] + gam * lam0[r]) + lam1[r] - s0[r]
            lam1[r] -= s0[r]
        if kind[j] == NORMAL and lnm[j] == 1 and S[2 * j] > 0.0:
            st[j] = lst2[j]
            sg[j] = lsg2[j]
        elif kind[j] == NORMAL and lam0[2 * j] <= 0.0:
            st[j] = OPEN
            sg[j] = 1.0
        elif kind[j] == NORMAL and lnm[j] == 1:
            # placed with no impulse over the step (its jump cancels the force's): it leaves
            st[j] = OPEN
            sg[j] = 1.0
        elif lnm[j] == 2:
            st[j] = lst2[j]
            sg[j] = lsg2[j]
        else:
            st[j] = lst[j]
            sg[j] = lsgo[j]
    return True


@njit(cache=True, error_model="numpy", _nrt=False)
def impulse_step(c, kind, frictional, st_prev, sg_prev, st, sg, gap, wsurf, rq0, rq1, rfree, b0,
                 b1, dt, gam, umax, rnorm, ks, kfe_n, fn1, f_prev, DA, DM, lam0, lam1, vrow,
                 S, graze, li, lf, Mm, T, fv, iv, counts):
    """The step on the impulse level alone, the last resort of a step whose position-level LCP
    has no solution or raises the energy: no forces at t+dt that place pairs (``lam0 = 0``), one
    LCP for the velocity jump of every candidate pair (closed at t_n, or made to penetrate by
    the free motion) with Coulomb's cone on its impulse, as in Moreau-Jean. Its data vanish
    with the free velocities, so it always has a solution, and the jump can only remove energy
    from the free step (``dE = -g W g / 2 - g_T v_T <= 0``); a penetration of O(dt v) remains.
    """
    lnm, ltm, lst = li[0], li[1], li[2]
    lco, lgk, lsg, lsgo, ly0 = lf[0], lf[1], lf[2], lf[3], lf[5]
    for r in range(2 * c):
        lam0[r] = 0.0
        vrow[r] = rq1[r] + b1 * rfree[r]
    for j in range(c):
        graze[j] = False
        lnm[j] = 0
        ltm[j] = 0
        lco[j] = 0.0
        lgk[j] = 0.0
        lsg[j] = 1.0
        if kind[j] == NORMAL:
            tol_x = 1e-10 * (abs(gap[j]) + umax * rnorm[2 * j]) + 1e-300
            if st_prev[j] != OPEN or rq0[2 * j] + b0 * rfree[2 * j] - gap[j] > -tol_x:
                lnm[j] = 1
        elif fn1[j] > 0.0:
            # a prescribed force: the impulse of its part at t+dt (the part at t_n, with its
            # friction, is in the free step already)
            lnm[j] = 2
            lgk[j] = dt * gam * fn1[j]
        if lnm[j] != 0 and frictional[j]:
            ltm[j] = 1
            lco[j] = ks[j] if st_prev[j] == STICK else kfe_n[j]
            if st_prev[j] == SLIP and kfe_n[j] < 0.0:
                # the falling branch of (20) below zero has no cone: the pair slides on in its
                # direction at t_n with the friction along the slip, as the law says
                ltm[j] = 2
                lsg[j] = sg_prev[j]
        ly0[2 * j] = vrow[2 * j]
        ly0[2 * j + 1] = vrow[2 * j + 1] - wsurf[j]
        for r in (2 * j, 2 * j + 1):
            if abs(ly0[r]) <= 1e-12 * (abs(rq1[r]) + b1 * abs(rfree[r]) + abs(wsurf[j])):
                ly0[r] = 0.0
    status, piv = solve_contact(DM, ly0, lnm, ltm, lco, lgk, lsg, st, sg, lam1, lst, lsgo,
                                Mm, T, fv, iv, 50 * (4 * c + 1))
    counts[0] += 1
    counts[1] += piv
    if status != 0:
        return False
    for j in range(c):
        if kind[j] == NORMAL:
            st[j] = lst[j] if lam1[2 * j] > 0.0 else OPEN
            sg[j] = lsgo[j]
        else:
            st[j] = lst[j]
            sg[j] = lsgo[j]
            lam1[2 * j] = 0.0  # the prescribed normal impulse is not a jump: it is in S below
        S[2 * j] = dt * (1.0 - gam) * f_prev[2 * j] + lam1[2 * j]
        if kind[j] != NORMAL:
            S[2 * j] = dt * ((1.0 - gam) * f_prev[2 * j] + gam * fn1[j])
        S[2 * j + 1] = dt * (1.0 - gam) * f_prev[2 * j + 1] + lam1[2 * j + 1]
    return True


def workspace(n, c, max_iter):
    """The scratch arrays of :func:`run` (zeros): rows of a few 2-D arrays, see its start."""
    h = max_iter + 1
    return (np.zeros((8, n)), np.zeros((22, 2 * c)), np.zeros((11, c)),
            np.zeros((7, c), np.int64), np.zeros((3, c), np.bool_),
            np.zeros((2 * c + 3, 2 * c)), np.zeros((2, 2 * c), np.int64),
            np.zeros((2, h, c), np.int64), np.zeros((2, h, c)),
            np.zeros((8, c), np.int64), np.zeros((10, max(2 * c, 1))), np.zeros((6, n)),
            np.zeros(14, np.int64)) + contact_lcp.workspace(c)


# The phases of a step (:func:`run`'s loop calls them in this order). They are inlined into
# run by numba, so a step pays no call for them: as compiled functions of their own, with
# their dozens of arrays passed in a few tuples, the calls doubled the cost of a step (2.8
# against 1.4 us on 3 DOF) and saved no compile time (LLVM optimises every callee again in
# the module of each caller, and the typing of run's loop is a small part of it). An
# inlined call takes at most 30 arguments (beyond that Python passes them as *args, which
# numba's inliner rejects), so the arrays past the first 28 come in one tuple, ``rest``.


@njit(cache=True, error_model="numpy", _nrt=False, inline="always")
def step_loads(k, loads, R, R_prev, fn1, c):
    """The load at t_{n+1} (``R``) and at t_n (``R_prev``, for the work of the step in the
    energy check), and the prescribed normal forces at t_{n+1} (``fn1``), of step ``k``."""
    fn_grid = loads.normal_forces
    fn_last = fn_grid.shape[0] - 1  # one row when no pair has a prescribed force
    load_at(k + 1, loads, R)
    if loads.mode != 0:
        load_at(k, loads, R_prev)
    for j in range(c):
        fn1[j] = fn_grid[min(k + 1, fn_last), j]


@njit(cache=True, error_model="numpy", _nrt=False, inline="always")
def predict(n, c, dt, b0, b1, events, bands, step, pairs, a, u, v, G, dfree, R, q0, rest):
    """The start of a step: predictors ``q0``, ``q1``, the free acceleration increment
    ``dfree``, their projections on the rows, the targets of the rows, an impact's
    tangential travel, and the warm start of the active set from the state at t_n.
    Returns ``umax``, the size of the displacements (length) for the position tolerances."""
    Ms, Cs, Ks, _, has_damping = bands
    Lfac, rows, _, _ = step
    kind, has_t, kf, _, gap, wsurf, cgamma, ca, cb, cbeta = pairs
    (q1, rfree, rq0, rq1, ra, rv, ru, lam1_known, target, vtarget, sg_prev, fn_prev, sg, fn1,
     kfe, kfe_n, tol_v, st_prev, st, graze) = rest
    # predictors and the free acceleration increment: A' dfree = R - M a - C q1 - K q0
    gn22_free_step(dt, Lfac, Ms, Cs, Ks, has_damping, a, u, v, R, q0, q1, G, dfree)
    umax = 0.0
    for i in range(n):
        umax = max(umax, abs(u[i]), abs(q0[i] - u[i]))
    for r in range(2 * c):
        s0 = 0.0
        s1 = 0.0
        s2 = 0.0
        s3 = 0.0
        s4 = 0.0
        s5 = 0.0
        for i in range(n):
            w_ri = rows[r, i]
            if w_ri != 0.0:
                s0 += w_ri * dfree[i]
                s1 += w_ri * q0[i]
                s2 += w_ri * q1[i]
                s3 += w_ri * a[i]
                s4 += w_ri * v[i]
                s5 += w_ri * u[i]
        rfree[r] = s0
        rq0[r] = s1
        rq1[r] = s2
        ra[r] = s3
        rv[r] = s4
        ru[r] = s5
    # targets of the constraint rows (in acceleration-increment units)
    for j in range(c):
        target[2 * j] = (gap[j] - rq0[2 * j]) / b0 if b0 > 0.0 else 0.0
        target[2 * j + 1] = (wsurf[j] - rq1[2 * j + 1]) / b1
        vtarget[2 * j] = 0.0
        vtarget[2 * j + 1] = wsurf[j]
        tol_v[j] = 1e-10 * (abs(wsurf[j]) + abs(rq1[2 * j + 1]) + 1e-300)
    # a pair open at t_n that closes in this step, at theta*dt (free-flight gap linear in
    # time): if it sticks, it keeps the tangential travel of the flight before the impact
    for j in range(c):
        if events and kind[j] == NORMAL and st_prev[j] == OPEN and b0 > 0.0:
            free = rq0[2 * j] + b0 * rfree[2 * j]
            gap_n = gap[j] - ru[2 * j]
            theta = gap_n / (free - ru[2 * j]) if free > ru[2 * j] else 0.0
            theta = min(max(theta, 0.0), 1.0)
            target[2 * j + 1] = (ru[2 * j + 1] + theta * dt * rv[2 * j + 1]
                                 + (1.0 - theta) * dt * wsurf[j] - rq0[2 * j + 1]) / b0
    # warm start from the state at t_n; open pairs that would penetrate are closed
    for j in range(c):
        st[j] = st_prev[j]
        sg[j] = sg_prev[j]
        if kind[j] == PRESCRIBED:
            if fn1[j] <= 0.0 and fn_prev[j] <= 0.0:
                st[j] = OPEN
            elif st[j] == OPEN:
                st[j] = STICK if kf[j] > 0.0 else SLIP
        elif st[j] != OPEN and not (has_t[j] and kf[j] > 0.0):
            st[j] = SLIP
    for r in range(2 * c):
        lam1_known[r] = 0.0
    for j in range(c):
        graze[j] = False
        kfe[j] = sliding_coefficient(kf[j], cgamma[j], ca[j], cb[j], cbeta[j],
                                     rv[2 * j + 1] - wsurf[j])
        kfe_n[j] = kfe[j]
    return umax


@njit(cache=True, error_model="numpy", _nrt=False, inline="always")
def active_set(umax, c, dt, b0, b1, gam, max_iter, paper_step, events, step, mass, pairs, wsf, wsi,
               f_prev, lam0, lam1, lam0_known, rfree, rest):
    """The paper's active-set loop of a step (position level ``lam0``, velocity jump ``lam1``,
    stick/slip judged on the step's impulses ``S``, with the event corrections). Returns
    ``(passes, use_lcp)``: the passes made, and True when the loop cycled, stalled or met
    contradictory constraints (the step's LCP then decides)."""
    DA, DM = step.D, mass.DM
    kind, has_t, kf, ks, gap, wsurf, cgamma, ca, cb, cbeta = pairs
    (rq0, rq1, rv, lam1_known, target, vrow, vtarget, S, rnorm, sg_prev, fn_prev, sg, fn1, kfe,
     kfe_n, tol_v, st_prev, st, st_vel, frictional, graze, hist_st, hist_sg, turned,
     theta_turn) = rest
    it = 0
    converged = False
    use_lcp = paper_step == 2  # 2: the LCP alone (a check of the fall-back)
    if paper_step != 1 and events:
        for jj in range(c):
            turned[jj] = 0
    while it < max_iter and not use_lcp:
        for jj in range(c):
            hist_st[it, jj] = st[jj]
            hist_sg[it, jj] = sg[jj]
        known_friction(st, sg, kind, kfe, fn1, lam0_known)
        ok = solve_level(DA, st, sg, kind, kfe, rfree, target, lam0_known, lam0, wsf, wsi)
        if ok:
            # velocity jump (plastic impact): V = V^- - M^-1 rows^T lam1, rows V = vtarget on
            # the active rows
            velocity_rows(c, DA, lam0, rq1, rfree, b1, vrow)
            # a grazing pair (placed on its surface, yet the step's impulse would pull) is free at
            # the velocity level, with the jump that makes its net impulse zero: it leaves
            for j in range(c):
                st_vel[j] = st[j]
                if graze[j]:
                    st_vel[j] = OPEN
                    for r in (2 * j, 2 * j + 1):
                        lam1_known[r] = -dt * ((1.0 - gam) * f_prev[r] + gam * lam0[r])
            ok = solve_level(DM, st_vel, sg, kind, kfe, vrow, vtarget, lam1_known, lam1, wsf, wsi)
        if not ok:
            # contradictory constraints for this state (e.g. a stick row and a closed
            # normal row on one DOF): the step's LCP decides
            use_lcp = True
            break
        for r in range(2 * c):
            S[r] = dt * ((1.0 - gam) * f_prev[r] + gam * lam0[r]) + lam1[r]
        it += 1
        # continuous friction part (13)/(20): fixed point on the end-of-step slip speed,
        # settled for the current active set before that set is judged
        moved = False
        for j in range(c):
            if st[j] != SLIP or cgamma[j] == 0.0 or graze[j]:
                continue
            s = 0.0
            for rr in range(2 * c):
                s += DM[2 * j + 1, rr] * lam1[rr]
            k_new = sliding_coefficient(kf[j], cgamma[j], ca[j], cb[j], cbeta[j],
                                        vrow[2 * j + 1] - s - wsurf[j])
            if abs(k_new - kfe[j]) > 1e-12 * (abs(kf[j]) + abs(k_new)):
                kfe[j] = k_new
                moved = True
        if moved:
            continue
        changed = False
        # normal set: release pulled pairs (lambda0 < 0 or S_N < 0), close penetrating ones
        fscale = 1e-300
        for r in range(2 * c):
            fscale = max(fscale, abs(lam0[r]), abs(f_prev[r]))
        for j in range(c):
            if kind[j] != NORMAL:
                continue
            if st[j] != OPEN:
                if lam0[2 * j] < -1e-11 * fscale:
                    st[j] = OPEN
                    graze[j] = False
                    changed = True
                elif S[2 * j] < -1e-11 * fscale * dt and not graze[j]:
                    # placed on the surface but pulled over the step (an impact followed
                    # by a release inside the step): keep the position, zero the impulse
                    graze[j] = True
                    st[j] = SLIP
                    sg[j] = 1.0
                    kfe[j] = 0.0
                    changed = True
            else:
                s = 0.0
                for rr in range(2 * c):
                    s += DA[2 * j, rr] * lam0[rr]
                pos = rq0[2 * j] + b0 * (rfree[2 * j] - s)
                tol_x = 1e-10 * (abs(gap[j]) + umax * rnorm[2 * j]) + 1e-300
                if pos - gap[j] > tol_x:
                    st[j] = STICK if (has_t[j] and kf[j] > 0.0) else SLIP
                    sg[j] = 1.0
                    changed = True
        if not changed:
            # friction: stick while the impulse over the step stays in the cone k |S_N|
            for j in range(c):
                if st[j] == OPEN or graze[j] or not frictional[j]:
                    continue
                if kind[j] == NORMAL:
                    sn = S[2 * j]
                else:
                    sn = dt * ((1.0 - gam) * fn_prev[j] + gam * fn1[j])
                if st[j] == STICK:
                    # a pair stuck at t_n holds up to k_s; a moving one can be stopped by the
                    # friction impulse of the step: k_f at the stop, k_f(v_n) (eq. 20) before
                    st_imp = S[2 * j + 1]
                    if st_prev[j] == STICK:
                        kt = ks[j]
                    elif turned[j] == 1:
                        # the slip stopped at theta dt: the kinetic friction of the old
                        # direction up to the stop (its impulse known), and after it what holds
                        # the pair, within k_s over the rest of the step. (A bound on the whole
                        # impulse would let the kinetic part, which opposes the holding force
                        # here, pay for a hold that static friction cannot give.)
                        th = theta_turn[j]
                        st_imp -= kf[j] * th * sg_prev[j] * abs(sn)
                        kt = (1.0 - th) * ks[j]
                    else:
                        kt = max(kf[j], (1.0 - gam) * kfe_n[j] + gam * kf[j])
                    if abs(st_imp) > kt * abs(sn) + 1e-12 * (abs(S[2 * j + 1]) + 1e-300):
                        changed = True
                        if turned[j] == 1:
                            # static friction cannot hold it after the stop: the slip
                            # reverses at theta dt (the turning-point impulse below)
                            turned[j] = 2
                            st[j] = SLIP
                            sg[j] = -sg_prev[j]
                            lam1_known[2 * j + 1] = (kf[j] * fn_prev[j] * dt * 2.0
                                                   * sg_prev[j]
                                                   * (theta_turn[j] - (1.0 - gam)))
                            continue
                        st[j] = SLIP
                        sg[j] = 1.0 if st_imp > 0 else -1.0
                        lam1_known[2 * j + 1] = 0.0
                        fn_end = lam0[2 * j] if kind[j] == NORMAL else fn1[j]
                        h0 = abs(f_prev[2 * j + 1]) - ks[j] * fn_prev[j]
                        h1 = abs(lam0[2 * j + 1]) - ks[j] * fn_end
                        if (events and st_prev[j] == STICK
                                and h0 <= 1e-12 * ks[j] * fn_prev[j] and h1 > 0.0):
                            # breakaway at theta*dt (holding force linear in time): the
                            # friction impulse is the holding force's up to theta*dt and the
                            # kinetic one after it, not the trapezoidal end-point average
                            theta = min(max(-h0 / (h1 - h0), 0.0), 1.0)
                            mu_n = f_prev[2 * j + 1]
                            exact_imp = (0.5 * theta * (mu_n + ks[j] * fn_end * sg[j])
                                         + (1.0 - theta) * kf[j] * fn_end * sg[j])
                            trap_imp = (1.0 - gam) * mu_n + gam * kf[j] * fn_end * sg[j]
                            lam1_known[2 * j + 1] = dt * (exact_imp - trap_imp)
                else:
                    s = 0.0
                    for rr in range(2 * c):
                        s += DM[2 * j + 1, rr] * lam1[rr]
                    vs = vrow[2 * j + 1] - s - wsurf[j]
                    if sg[j] * vs < -tol_v[j]:
                        if st_prev[j] == SLIP and sg[j] == sg_prev[j]:
                            # the slip reverses within the step (a turning point): slip the
                            # other way, with the friction impulse of the old direction up to
                            # the zero crossing theta*dt (linear in time) and of the new one
                            # after it; the trapezoidal end-point average is corrected by a
                            # tangential impulse, which keeps turning points second order.
                            vs0 = rv[2 * j + 1] - wsurf[j]
                            theta = vs0 / (vs0 - vs) if vs0 != vs else 0.5
                            theta = min(max(theta, 0.0), 1.0)
                            if ks[j] > kf[j] and turned[j] == 0:
                                # static friction may hold it after the stop: try
                                # sticking first (bound kinetic-then-static above)
                                turned[j] = 1
                                theta_turn[j] = theta
                                st[j] = STICK
                                lam1_known[2 * j + 1] = 0.0
                            else:
                                lam1_known[2 * j + 1] = (kf[j] * fn_prev[j] * dt * 2.0
                                                       * sg[j] * (theta - (1.0 - gam))
                                                       if events else 0.0)
                                sg[j] = -sg[j]
                        else:
                            st[j] = STICK
                            lam1_known[2 * j + 1] = 0.0
                        changed = True
        if not changed:
            converged = True
            break
        cycled = False
        for kk in range(it):
            if same_state(hist_st[kk], hist_sg[kk], st, sg):
                cycled = True
        if cycled:
            use_lcp = True  # the active-set iteration cycles: the step's LCP decides
    if not converged:
        use_lcp = True
    return it, use_lcp


@njit(cache=True, error_model="numpy", _nrt=False, inline="always")
def resolve_step(counts, umax, use_lcp, attempt, n, c, dt, b0, b1, gam, paper_step, events,
                 passive, bands, step, mass, pairs, li, rest):
    """The loop's answer checked (:func:`step_is_physical`), else the step's LCPs
    (:func:`lcp_step`, then :func:`impulse_step`), and a loaded pair that opens released at
    t_n for a redo. Returns ``(status, released, lcp_used, end_known)``: status 0 or
    the run's status code (2, 3, 5), released True when the step must be redone, end_known
    True when the check computed the state at t+dt."""
    (lf, Mm, T, fv, iv, a, u, v, dfree, R, q0, q1, f_prev, lam0, lam1, rfree, rq0, rq1, rv, ru,
     vrow, S, rnorm, sg_prev, fn_prev, sg, fn1, kfe, kfe_n, st_prev, st, frictional, graze,
     u_end, v_end, u_fr, v_fr, R_prev, d_end) = rest
    Ms, Ks = bands.Ms, bands.Ks
    _, _, Y, DA = step
    Z, DM = mass.Z, mass.DM
    kind, kf, ks, gap, wsurf = pairs.kind, pairs.kf, pairs.ks, pairs.gap, pairs.wsurf
    end_known = False  # the checked state at t+dt (u_end, v_end, d_end) is the step's
    if use_lcp and paper_step == 1:
        return 3, False, use_lcp, False  # the paper's loop alone: its failure ends the run
    # a loaded pair that opens: the step is redone below with its release at t_n, and
    # the redone step is the one checked
    releasing = False
    if events and attempt < c and not use_lcp:
        for j in range(c):
            if (kind[j] == NORMAL and st[j] == OPEN and st_prev[j] != OPEN
                    and f_prev[2 * j] > 0.0):
                releasing = True
    if use_lcp:
        counts[4] += int(paper_step == 0)
    elif paper_step == 0 and c > 0 and not releasing:
        # the loop's answer must be physical: a pair it closes is one the free motion
        # makes penetrate, friction inside the cone, no energy created, no DOF moved
        # further than its motion over the step allows; else the step's LCP decides
        failed = step_is_physical(
            use_lcp, c, n, kind, frictional, st, st_prev, graze, gap, rq0, rfree, b0, umax,
            rnorm, S, ks, kfe, kfe_n, fn_prev, fn1, dt, gam, u, v, a, q0, q1, dfree, Y, Z,
            lam0, lam1, Ms, Ks, R, R_prev, u_end, v_end, u_fr, v_fr, d_end, passive, vrow, rv)
        end_known = failed == 0
        if failed != 0:
            use_lcp = True
            counts[3] += 1
            counts[5 + failed] += 1
    lcp_used = use_lcp
    if use_lcp:
        end_known = False
        ok = lcp_step(c, kind, frictional, st_prev, sg_prev, st, sg, gap, wsurf, ru, rq0,
                      rq1, rfree, b0, b1, dt, gam, umax, rnorm, ks, kf, kfe_n, fn_prev, fn1,
                      f_prev, DA, DM, lam0, lam1, vrow, S, graze, li, lf, Mm, T, fv, iv,
                      counts)
        releasing = False
        for j in range(c):
            if (ok and events and attempt < c and kind[j] == NORMAL and st[j] == OPEN
                    and st_prev[j] != OPEN and f_prev[2 * j] > 0.0):
                releasing = True
        if paper_step == 0 and ok and not releasing:
            # the energy check alone: the LCP meets the others by construction (and a
            # failed earlier check must not hide an energy rise)
            failed = step_is_physical(
                use_lcp, c, n, kind, frictional, st, st_prev, graze, gap, rq0, rfree, b0,
                umax, rnorm, S, ks, kfe, kfe_n, fn_prev, fn1, dt, gam, u, v, a, q0, q1,
                dfree, Y, Z, lam0, lam1, Ms, Ks, R, R_prev, u_end, v_end, u_fr, v_fr, d_end,
                passive, vrow, rv)
            end_known = failed == 0
            if failed == 4 and passive == 2:
                # the trapezoidal rule's bound is exact: the LCP's answer raised the energy.
                # (Another GN22 has no exact bound: there a stuck pair's force does work as
                # its DOF alternates by dt^2 a / 2, so its LCP answer is taken as it is)
                ok = False
        if not ok:
            # the position-level LCP has no solution (even placed at mid-step) or its
            # answer raises the energy: the step on the impulse level alone
            end_known = False
            counts[11] += 1
            if not impulse_step(c, kind, frictional, st_prev, sg_prev, st, sg, gap,
                                wsurf, rq0, rq1, rfree, b0, b1, dt, gam, umax, rnorm, ks,
                                kfe_n, fn1, f_prev, DA, DM, lam0, lam1, vrow, S, graze, li,
                                lf, Mm, T, fv, iv, counts):
                for j in range(c):
                    if frictional[j] and not (kfe_n[j] >= 0.0 and kfe[j] >= 0.0):
                        # the falling branch of (20) below zero: the paper's breakdown
                        return 5, False, use_lcp, False
                return 2, False, use_lcp, False
    # a pair that carried force at t_n and opens in this step: its force, still in a_n,
    # would push for half a step after the release and feed energy in.
    # Redo the step with the release at t_n: that force removed from a_n.
    released = False
    if events and attempt < c:
        for j in range(c):
            if (kind[j] == NORMAL and st[j] == OPEN and st_prev[j] != OPEN
                    and f_prev[2 * j] > 0.0):
                remove_force(j, n, Z, f_prev, a)
                fn_prev[j] = 0.0
                st_prev[j] = OPEN
                released = True
    return 0, released, lcp_used, end_known


@njit(cache=True, error_model="numpy", _nrt=False, inline="always")
def end_forces(counts, lcp_used, end_known, c, dt, gam, max_iter, paper_step, events, step, mass,
               pairs, wsf, wsi, li, lf, Mm, T, fv, iv, rest):
    """The forces at t+dt from the acceleration level (:func:`acceleration_level`), with a
    breakaway inside the step corrected and the velocity jump solved again. Returns
    ``(status, end_known)``: status 0, or 4 (singular system), 2 (no consistent state with
    the paper's step alone)."""
    (f_prev, lam0, lam1, f_end, rfree, rq1, ra, lam1_known, vrow, vtarget, S, accrow, acc_known,
     acc_target, fn_prev, sg, sg_acc, fn1, kfe, vslip, tol_v, st_prev, st, st_acc,
     frictional, moving, graze, acc_hist_st, acc_hist_sg) = rest
    DA, DM, DCZ = step.D, mass.DM, mass.DCZ
    kind, _, kf, ks, _, wsurf, cgamma, ca, cb, cbeta = pairs
    # new state: U = q0 + b0 d, V = V^- - Z lam1, a from the acceleration level
    for j in range(c):
        if graze[j]:
            st[j] = OPEN  # it leaves the surface: no force at t_{n+1}
    for sweep in range(2):
        for r in range(2 * c):
            s = 0.0
            for rr in range(2 * c):
                s += DM[r, rr] * lam0[rr] + DCZ[r, rr] * lam1[rr] - DA[r, rr] * lam0[rr]
            accrow[r] = ra[r] + rfree[r] + s  # rows @ a_free
        for j in range(c):
            s = 0.0
            for rr in range(2 * c):
                s += DM[2 * j + 1, rr] * lam1[rr]
            vslip[j] = vrow[2 * j + 1] - s - wsurf[j]
        # "moving" is judged against the velocities and the velocity one step of the
        # accelerations gives, so a structure at rest (round-off slip speeds) is not moving
        ascale = 0.0
        for r in range(2 * c):
            ascale = max(ascale, abs(accrow[r]))
        for j in range(c):
            tol_v[j] = 1e-10 * (abs(wsurf[j]) + abs(rq1[2 * j + 1])) + 1e-12 * dt * ascale + 1e-300
            kfe[j] = sliding_coefficient(kf[j], cgamma[j], ca[j], cb[j], cbeta[j], vslip[j])
        na = acceleration_level(DM, st, vslip, kind, kfe, ks, frictional, fn1, accrow, tol_v,
                                max_iter, st_acc, sg_acc, f_end, wsf, wsi, moving, acc_known,
                                acc_target, acc_hist_st, acc_hist_sg, li, lf, Mm, T, fv, iv,
                                counts)
        if na == -2:
            return 4, end_known
        if na < 0:
            if paper_step == 1:
                return 2, end_known
            # no acceleration-level state satisfies Coulomb's law (a Painleve-type case): the
            # forces at t+dt are those of the impulse level, the position-level solve of the
            # step (inside the cone), and the case is counted
            counts[2] += 1
            for r in range(2 * c):
                f_end[r] = lam0[r]
            for j in range(c):
                st_acc[j] = st[j]
                sg_acc[j] = sg[j]
                if kind[j] == NORMAL and st[j] == OPEN and lam0[2 * j] > 0.0:
                    # placed with no impulse over the step (its velocity jump cancels its
                    # force's) but with a force at t+dt: the force it carries holds it closed
                    sg_acc[j] = 1.0 if lam0[2 * j + 1] >= 0.0 else -1.0
                    st_acc[j] = (STICK if frictional[j]
                                 and abs(lam0[2 * j + 1]) < ks[j] * lam0[2 * j] else SLIP)
        if sweep == 1 or lcp_used or not events:
            break
        # breakaway inside the step: the holding force left the static cone at theta*dt
        # (linear in time); from there the pair slid under kinetic friction. The missing
        # impulse is applied as a tangential velocity jump, so the slip starts with the
        # speed it has gained since theta*dt (second order instead of first).
        broke = False
        for j in range(c):
            if st[j] == STICK and st_acc[j] == SLIP and abs(vslip[j]) <= tol_v[j]:
                fn_end = lam0[2 * j] if kind[j] == NORMAL else fn1[j]
                h0 = abs(f_prev[2 * j + 1]) - ks[j] * fn_prev[j]
                h1 = abs(lam0[2 * j + 1]) - ks[j] * fn_end
                if h1 <= 0.0 or h0 > 1e-12 * ks[j] * fn_prev[j] or st_prev[j] != STICK:
                    continue
                theta = min(max(-h0 / (h1 - h0), 0.0), 1.0)
                sgn = sg_acc[j]
                lam1_known[2 * j + 1] = (1.0 - theta) * dt * (
                    kf[j] * fn_end * sgn - 0.5 * (ks[j] * fn_end * sgn + lam0[2 * j + 1]))
                st[j] = SLIP
                sg[j] = sgn
                broke = True
        if not broke:
            break
        end_known = False
        ok = solve_level(DM, st, sg, kind, kfe, vrow, vtarget, lam1_known, lam1, wsf, wsi)
        if not ok:
            return 4, end_known
        for r in range(2 * c):
            S[r] = dt * ((1.0 - gam) * f_prev[r] + gam * lam0[r]) + lam1[r]
    return 0, end_known


@njit(cache=True, error_model="numpy", _nrt=False, inline="always")
def new_state(end_known, n, c, b0, b1, step, mass, a, u, v, dfree, q0, q1, lam0, lam1, f_end,
              u_end, v_end, d_end):
    """The state at t+dt: ``u = q0 + b0 d``, ``v = q1 + b1 d - Z lam1``, ``a`` with the forces
    at t+dt (or the state the check computed, when ``end_known``). Returns False when it is
    not finite."""
    Y, Z, CZ = step.Y, mass.Z, mass.CZ
    finite = True
    for i in range(n):
        if end_known:
            # the state the check computed (the same operations, so the same numbers)
            dd = d_end[i]
            unew = u_end[i]
            vnew = v_end[i]
            anew = a[i] + dd
            for r in range(2 * c):
                anew += Z[i, r] * (lam0[r] - f_end[r]) + CZ[i, r] * lam1[r]
        else:
            dd = dfree[i]
            for r in range(2 * c):
                dd -= Y[i, r] * lam0[r]
            unew = q0[i] + b0 * dd
            vnew = q1[i] + b1 * dd
            anew = a[i] + dd
            for r in range(2 * c):
                vnew -= Z[i, r] * lam1[r]
                anew += Z[i, r] * (lam0[r] - f_end[r]) + CZ[i, r] * lam1[r]
        u[i] = unew
        v[i] = vnew
        a[i] = anew
        if not (np.isfinite(unew) and np.isfinite(vnew) and np.isfinite(anew)):
            finite = False
    return finite


@njit(cache=True, error_model="numpy", _nrt=False, inline="always")
def store_step(counts, row, prev, inside_before, carried, vpeak, n, c, dt, gam,
               passive, bands, step, mass, pairs, saved, rest):
    """Pairs placed beyond their surfaces projected onto them (:func:`place_on_surfaces`),
    the step written to row ``row`` of the result arrays, the state at t+dt made the state
    at t_n of the next step. Returns ``(carried, vpeak)``: a penetration left for the next
    steps, the peak speed so far."""
    (li, lf, Mm, T, fv, iv, a, u, v, G, R, q0, q1, f_prev, lam0, lam1, f_end, S, rnorm, sg_prev,
     fn_prev, sg_acc, fn1, st_prev, st_acc, R_prev) = rest
    rows, Z, DM = step.rows, mass.Z, mass.DM
    kind = pairs.kind
    U, V, A, ST, SG, FN, FT, SN, STI, L0, L1 = (saved.U, saved.V, saved.A, saved.ST, saved.SG,
                                               saved.FN, saved.FT, saved.SN, saved.STI,
                                               saved.L0, saved.L1)
    if counts[10] + counts[11] != inside_before or carried:
        # pairs placed beyond their gap (mid-step placement, or the impulse level alone):
        # projected onto it in the step that put them there, the positions alone, as far
        # as that adds no energy; what the energy did not allow then is projected in the
        # next steps, each as far as its own balance allows (a step keeps a penetration it
        # starts with, so without this it would stay as long as the pair is closed)
        placed = place_on_surfaces(c, n, dt, pairs, rows, rnorm, Z, DM, bands, R, R_prev,
                                   U[prev], V[prev], A[prev], u, v, a, G, q0, q1, passive,
                                   st_acc, sg_acc, f_end, li, lf, Mm, T, fv, iv, counts)
        if placed == 1 or placed == 2:
            counts[13] += 1
        carried = placed == 2 or placed == 3
    for i in range(n):
        U[row, i] = u[i]
        V[row, i] = v[i]
        A[row, i] = a[i]
        vpeak = max(vpeak, abs(v[i]))
    for j in range(c):
        ST[row, j] = st_acc[j]
        SG[row, j] = sg_acc[j]
        if kind[j] == NORMAL:
            FN[row, j] = f_end[2 * j]
            SN[row, j] = S[2 * j]
        else:
            FN[row, j] = fn1[j]
            SN[row, j] = dt * ((1.0 - gam) * fn_prev[j] + gam * fn1[j])
        FT[row, j] = -f_end[2 * j + 1]
        STI[row, j] = -S[2 * j + 1]
        fn_prev[j] = FN[row, j]
    for r in range(2 * c):
        L0[row, r] = lam0[r]
        L1[row, r] = lam1[r]
        f_prev[r] = f_end[r]
    for j in range(c):
        st_prev[j] = st_acc[j]
        sg_prev[j] = sg_acc[j]
    return carried, vpeak


@njit(cache=True, error_model="numpy", _nrt=False)
def run(bands, step, mass, pairs, loads, dt, beta0, beta1, u0, v0, a_free0, st_v0, vslip0, kfe0,
        tol_v0, rest_from, rest_tol, max_iter, paper_step, events, saved, work):
    """Integrate from step 0 to step ``saved.plan[0]``, storing the kept steps into ``saved``
    (:func:`~vibrocontact.loop_parts.keep_step`).

    The records (:mod:`vibrocontact.records`): ``bands`` the structure's band matrices,
    ``step`` GN22's step matrix and its response to the contact rows, ``mass`` the mass
    matrix's responses, ``pairs`` the pairs, ``loads`` the load and prescribed forces on the
    grid, ``saved`` the rows it stores; ``work`` the scratch of :func:`workspace`.
    The initial contact forces come from the acceleration level with the free accelerations
    ``a_free0`` and the closed pairs ``st_v0``. Returns (status, last_step, info_pair,
    impulse_level_resolutions). ``paper_step``: 0 the loop checked, with the LCP fall-back;
    1 the paper's loop alone (its failures end the run, no checks, no static stick at stops);
    2 the LCP alone. ``events``: True for the in-step event corrections (an impact's tangential
    travel before theta*dt, the turning-point and breakaway impulses, static friction tried at a
    stop inside the step, a loaded pair that opens redone with its release at t_n); False for
    the step without them (every state change at the end of its step: first order).
    ``counts`` (int, 13): [0] LCPs of the step, [1] Lemke pivots, [2] impulse-level
    (Painleve) resolutions, [3] loop answers rejected by the checks, [4] loop failures (cycle,
    cap, contradictory constraints), [5] acceleration-level LCPs, [6..9] rejections by check,
    [10] mid-step placements, [11] impulse-only steps, [12] steps redone with a release at t_n,
    [13] steps whose positions were projected onto the surfaces (:func:`place_on_surfaces`).

    Compiled without numba's reference counting (``_nrt=False``), like its helpers: each array
    argument of a call, each view, costs an atomic increment and decrement that numba's pruning
    pass did not remove here, and those were most of the cost of a step (0.8 of 0.9 us on one
    DOF, found with perf). So nothing in here allocates; the scratch comes from :func:`workspace`.
    """
    rows, Z, DM = step.rows, mass.Z, mass.DM
    kind, has_t, kf, ks, wsurf, cgamma = (pairs.kind, pairs.has_t, pairs.kf, pairs.ks,
                                          pairs.wsurf, pairs.cgamma)
    U, V, A, ST, SG, FN, FT, ITERS = (saved.U, saved.V, saved.A, saved.ST, saved.SG, saved.FN,
                                      saved.FT, saved.ITERS)
    wn, wr, wc, wci, wcb, wsf, wsi, whi, whf, li, lf, wn2, counts, Mm, T, fv, iv = work
    fn_grid = loads.normal_forces
    nsteps = saved.plan[0]
    n = U.shape[1]
    c = kind.shape[0]
    b0 = 0.5 * beta0 * dt * dt
    b1 = beta1 * dt
    gam = beta1
    # every array of the loop is a row of the workspace (zeros, from :func:`workspace`): this
    # function allocates nothing, so it is compiled without numba's reference counting
    u, v, a, G, dfree, R, q0, q1 = wn[0], wn[1], wn[2], wn[3], wn[4], wn[5], wn[6], wn[7]
    (f_start, acc_rows0, f_prev, lam0, lam1, f_end, lam0_known, rfree, rq0, rq1, ra, rv, ru,
     lam1_known, target, vrow, vtarget, S, accrow, acc_known, acc_target, rnorm) = (
        wr[0], wr[1], wr[2], wr[3], wr[4], wr[5], wr[6], wr[7], wr[8], wr[9], wr[10], wr[11],
        wr[12], wr[13], wr[14], wr[15], wr[16], wr[17], wr[18], wr[19], wr[20], wr[21])
    sg0, fn0, sg_prev, fn_prev, sg, sg_acc, fn1, kfe, kfe_n, vslip, tol_v = (
        wc[0], wc[1], wc[2], wc[3], wc[4], wc[5], wc[6], wc[7], wc[8], wc[9], wc[10])
    st0, st_prev, st, st_acc, st_vel = wci[0], wci[1], wci[2], wci[3], wci[6]
    frictional, moving, graze = wcb[0], wcb[1], wcb[2]
    hist_st, acc_hist_st, hist_sg, acc_hist_sg = whi[0], whi[1], whf[0], whf[1]
    turned, theta_turn = li[4], lf[6]
    u_end, v_end, u_fr, v_fr, R_prev, d_end = wn2[0], wn2[1], wn2[2], wn2[3], wn2[4], wn2[5]
    carried = False  # a penetration that the last projection could not remove (energy)
    end_known = False
    # 2: passive, trapezoidal rule; 1: passive, another GN22; 0: not passive
    passive = 2 if (beta0 == 0.5 and beta1 == 0.5) else 1
    for j in range(c):
        frictional[j] = has_t[j] and kf[j] > 0.0  # by the Coulomb coefficient, not the sliding one
        sg0[j] = sg[j] = sg_acc[j] = 1.0
        kfe[j] = kfe_n[j] = kf[j]  # sliding coefficients with the continuous part (now, at t_n)
        fn0[j] = fn_grid[0, j]
        if wsurf[j] != 0.0 or cgamma[j] > 0.0:
            passive = 0  # a belt or the falling branch of (20) can feed energy in
    if paper_step == 1 or not events:
        for j in range(c):
            turned[j] = 3  # the paper's turning point: the slip reverses, no static stick
    # initial state: the contact forces the initial state needs, and consistent accelerations
    for r in range(2 * c):
        for i in range(n):
            acc_rows0[r] += rows[r, i] * a_free0[i]
    if acceleration_level(DM, st_v0, vslip0, kind, kfe0, ks, frictional, fn0, acc_rows0, tol_v0,
                          max_iter, st0, sg0, f_start, wsf, wsi, moving, acc_known, acc_target,
                          acc_hist_st, acc_hist_sg, li, lf, Mm, T, fv, iv, counts) < 0:
        return 6, 0, -1, 0
    for i in range(n):
        u[i] = u0[i]
        v[i] = v0[i]
        a[i] = a_free0[i]
        for r in range(2 * c):
            a[i] -= Z[i, r] * f_start[r]
        U[0, i] = u[i]
        V[0, i] = v[i]
        A[0, i] = a[i]
    for r in range(2 * c):
        f_prev[r] = f_start[r]
    for j in range(c):
        st_prev[j] = st0[j]
        sg_prev[j] = sg0[j]
        ST[0, j] = st0[j]
        SG[0, j] = sg0[j]
        fn_prev[j] = f_start[2 * j] if kind[j] == NORMAL else fn_grid[0, j]
        FN[0, j] = fn_prev[j]
        FT[0, j] = -f_start[2 * j + 1]
    prev = 0  # the row of step k, and the row of step k + 1
    row = keep_step(0, 0, saved)
    resting = 0  # consecutive steps at rest
    vpeak = 0.0
    for r in range(2 * c):
        for i in range(n):
            rnorm[r] += abs(rows[r, i])
    for k in range(nsteps):
        t1 = (k + 1) * dt
        step_loads(k, loads, R, R_prev, fn1, c)
        inside_before = counts[10] + counts[11]
        for attempt in range(c + 1):  # each redo releases one pair or more at t_n
            umax = predict(n, c, dt, b0, b1, events, bands, step, pairs, a, u, v, G, dfree, R, q0,
                (q1, rfree, rq0, rq1, ra, rv, ru, lam1_known, target, vtarget, sg_prev, fn_prev,
                 sg, fn1, kfe, kfe_n, tol_v, st_prev, st, graze))
            it, use_lcp = active_set(umax, c, dt, b0, b1, gam, max_iter, paper_step, events, step,
                mass, pairs, wsf, wsi, f_prev, lam0, lam1, lam0_known, rfree, (rq0, rq1, rv,
                lam1_known, target, vrow, vtarget, S, rnorm, sg_prev, fn_prev, sg, fn1, kfe,
                kfe_n, tol_v, st_prev, st, st_vel, frictional, graze, hist_st, hist_sg, turned,
                theta_turn))
            status, released, lcp_used, end_known = resolve_step(counts, umax, use_lcp,
                attempt, n, c, dt, b0, b1, gam, paper_step, events, passive, bands, step, mass,
                pairs, li, (lf, Mm, T, fv, iv, a, u, v, dfree, R, q0,
                q1, f_prev, lam0, lam1, rfree, rq0, rq1, rv, ru, vrow, S, rnorm, sg_prev, fn_prev,
                sg, fn1, kfe, kfe_n, st_prev, st, frictional, graze, u_end, v_end, u_fr, v_fr,
                R_prev, d_end))
            if status != 0:
                return status, k + 1, -1, counts[2]
            if not released:
                break
            counts[12] += 1
        ITERS[row] = it
        status, end_known = end_forces(counts, lcp_used, end_known, c, dt, gam, max_iter,
            paper_step, events, step, mass, pairs, wsf, wsi, li, lf, Mm, T, fv, iv, (f_prev,
            lam0, lam1, f_end, rfree, rq1, ra, lam1_known, vrow, vtarget, S, accrow, acc_known,
            acc_target, fn_prev, sg, sg_acc, fn1, kfe, vslip, tol_v, st_prev, st, st_acc,
            frictional, moving, graze, acc_hist_st, acc_hist_sg))
        if status != 0:
            return status, k + 1, -1, counts[2]
        if not new_state(end_known, n, c, b0, b1, step, mass, a, u, v, dfree, q0, q1, lam0, lam1,
                         f_end, u_end, v_end, d_end):
            return 5, k + 1, -1, counts[2]
        carried, vpeak = store_step(counts, row, prev, inside_before, carried, vpeak, n, c, dt,
            gam, passive, bands, step, mass, pairs, saved, (li, lf, Mm, T, fv, iv, a, u, v, G,
            R, q0, q1, f_prev, lam0, lam1, f_end, S, rnorm, sg_prev, fn_prev, sg_acc, fn1,
            st_prev, st_acc, R_prev))
        prev = row
        row = keep_step(k + 1, row, saved)
        if t1 >= rest_from:
            resting = rest_count(resting, largest_speed(v), vpeak, rest_tol, st_acc, has_t, kf,
                                 SLIP)
            if resting >= 3:
                return 1, k + 1, -1, counts[2]
    return 0, nsteps, -1, counts[2]
