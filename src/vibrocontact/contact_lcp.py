"""The contact problem of one step as a linear complementarity problem, solved by Lemke's method.

Every contact solve of the package that must not fail goes through :func:`solve_contact`: the
velocity-level step of ``method="moreau-jean"``, and in ``method="constraint"`` the fall-back of
each level of a step (position, velocity jump, acceleration) whenever the paper's active-set loop
cycles, stalls or returns an answer that breaks the step's complementarity or selection rules.

The problem, in the row space of the pairs (pair ``j`` owns row ``2j``, its normal, and ``2j+1``,
its tangent; ``g`` holds the multipliers in the paper's sign convention, force on the structure
``-rows^T g``)::

    y = y0 - W g                    (W: a Delassus matrix rows X^-1 rows^T, symmetric PSD)

    normal, unknown:     0 <= g[2j]  ⊥  -y[2j] >= 0      (no approach / no penetration)
    normal, known:       g[2j] = gn_known[j] >= 0         (a prescribed normal force)
    friction, cone:      |g[2j+1]| <= k_j g[2j],  and g[2j+1] = k_j g[2j] sign(y[2j+1]) where
                         y[2j+1] != 0 (the friction opposes the slip, maximal dissipation)
    friction, sliding:   g[2j+1] = s_j k_j g[2j]          (slip direction s_j fixed)

Planar Coulomb friction is written with two facets per pair and a slack ``sigma_j`` (the sliding
speed), the form of Stewart & Trinkle and Anitescu & Potra: unknowns ``lambda, beta+, beta-,
sigma >= 0`` with ``g_t = beta+ - beta-`` and::

    w_beta+ = sigma - y_t >= 0,   w_beta- = sigma + y_t >= 0,   w_sigma = k lambda - beta+ - beta- >= 0

each complementary to its unknown. For a positive semi-definite ``W`` this LCP always has a
solution and Lemke's complementary pivoting finds one (its matrix is copositive-plus); with the
sliding form (a fixed slip direction, a non-symmetric column) a solution may not exist (a
Painleve-type case), and Lemke then ends on a secondary ray, which is reported, not hidden.

Lemke runs on a dense tableau with lexicographic ratio tests (so degenerate steps, e.g. dependent
rows or pairs on one DOF, do not cycle). It is warm-started from a guess of the pair states (a
complementary basis): when the guess is right the solve is the few principal pivots of the guess;
else Lemke starts from that basis, and if it ends on a ray from there, from the cold start, where
the theory guarantees termination. Nothing allocates: the scratch comes from :func:`workspace`,
so the function can be called from kernels compiled without numba's reference counting.
"""
import numpy as np
from numba import njit, uint64

from .contact_states import OPEN, SLIP, STICK

#: status codes of :func:`solve_contact` and :func:`lemke`
SOLVED, RAY, PIVOT_CAP = 0, 1, 2
#: normal modes (nmode) and friction modes (tmode) of a pair in :func:`solve_contact`
N_NONE, N_UNILATERAL, N_KNOWN = 0, 1, 2
T_NONE, T_CONE, T_SLIDING = 0, 1, 2


def workspace(pairs: int):
    """Scratch of :func:`solve_contact` for up to ``pairs`` pairs: ``(Mm, T, fv, iv)``."""
    m = max(4 * pairs, 1)
    r = max(m, 2 * pairs, 1)
    return (np.zeros((m, m)), np.zeros((m, 2 * m + 1)), np.zeros((8, r)),
            np.zeros((6, r), np.int64))


@njit(cache=True, error_model="numpy", _nrt=False)
def _pivot(T, rhs, m, r, col):
    ncol = 2 * m + 1
    p = T[r, col]
    for k in range(ncol):
        T[r, k] /= p
    rhs[r] /= p
    T[r, col] = 1.0
    for i in range(m):
        if i == r:
            continue
        f = T[i, col]
        if f != 0.0:
            for k in range(ncol):
                T[i, k] -= f * T[r, k]
            rhs[i] -= f * rhs[r]
            T[i, col] = 0.0


@njit(cache=True, error_model="numpy", _nrt=False)
def _ratio_row(T, rhs, basis, m, col, cand):
    """Leaving row of the lexicographic minimum-ratio test for entering column ``col``
    (rows with ``T[i, col] > 0``); the artificial variable leaves first among ties. ``cand`` is
    int scratch of length m. Returns -1 when the column has no positive entry (a ray)."""
    colmax = 0.0
    for i in range(m):
        colmax = max(colmax, abs(T[i, col]))
    tol = 1e-12 * colmax
    best = np.inf
    for i in range(m):
        if T[i, col] > tol:
            best = min(best, max(rhs[i], 0.0) / T[i, col])
    if best == np.inf:
        return -1
    nc = 0
    for i in range(m):
        if T[i, col] > tol:
            rt = max(rhs[i], 0.0) / T[i, col]
            if rt <= best + 1e-12 * (abs(best) + 1e-300) + 1e-300:
                if basis[i] == 2 * m:
                    return i
                cand[nc] = i
                nc += 1
    # lexicographic tie-break on the rows of B^-1 (the w columns) divided by the pivot entries
    k = 0
    while nc > 1 and k < m:
        lo = np.inf
        for q in range(nc):
            i = cand[q]
            lo = min(lo, T[i, k] / T[i, col])
        keep = 0
        for q in range(nc):
            i = cand[q]
            if T[i, k] / T[i, col] <= lo + 1e-12 * (abs(lo) + 1e-300):
                cand[keep] = i
                keep += 1
        nc = keep
        k += 1
    return cand[0]


@njit(cache=True, error_model="numpy", _nrt=False)
def _load_tableau(Mm, q, m, T, rhs, basis):
    for i in range(m):
        for k in range(2 * m + 1):
            T[i, k] = 0.0
        T[i, i] = 1.0
        for k in range(m):
            T[i, m + k] = -Mm[i, k]
        T[i, 2 * m] = -1.0
        rhs[i] = q[i]
        basis[i] = i


@njit(cache=True, error_model="numpy", _nrt=False)
def _lemke_from(T, rhs, basis, m, cand, max_pivots, pivots):
    """Lemke's iteration from the tableau's current (complementary) basis with the covering
    column ``T[:, 2m]`` (all -1). Returns ``(status, pivots)``."""
    qmin = 0.0
    r = -1
    for i in range(m):
        if rhs[i] < qmin:
            qmin = rhs[i]
            r = i
    if r < 0:
        return SOLVED, pivots
    # ties of the first ratio test: lexicographic as well (the covering column is -1 everywhere)
    nc = 0
    for i in range(m):
        if rhs[i] <= qmin + 1e-12 * abs(qmin):
            cand[nc] = i
            nc += 1
    k = 0
    while nc > 1 and k < m:
        lo = np.inf
        for q in range(nc):
            lo = min(lo, T[cand[q], k])
        keep = 0
        for q in range(nc):
            if T[cand[q], k] <= lo + 1e-12 * (abs(lo) + 1e-300):
                cand[keep] = cand[q]
                keep += 1
        nc = keep
        k += 1
    r = cand[0]
    leaving = basis[r]
    _pivot(T, rhs, m, r, 2 * m)
    basis[r] = 2 * m
    pivots += 1
    # the artificial variable at (round-off) zero is a solution: degenerate steps, where the
    # path would go on along a zero-length edge and may end on a ray, stop here
    ztol = 1e-13 * (-qmin)
    while pivots < max_pivots:
        for i in range(m):
            if basis[i] == 2 * m and rhs[i] <= ztol:
                rhs[i] = 0.0
                return SOLVED, pivots
        entering = leaving + m if leaving < m else leaving - m
        r = _ratio_row(T, rhs, basis, m, entering, cand)
        if r < 0:
            return RAY, pivots
        leaving = basis[r]
        _pivot(T, rhs, m, r, entering)
        basis[r] = entering
        pivots += 1
        if leaving == 2 * m:
            return SOLVED, pivots
    return PIVOT_CAP, pivots


#: passes of :func:`_solve_guess` (complementary swaps of the guessed basis) before Lemke, and
#: the passes in a row without fewer swaps than the best so far after which it gives up. On a
#: frame landing flat with 64 pairs, where a few pairs change state at once, 8 passes sent most
#: steps to Lemke (130 pivots and 12.4 ms a step); these values: 2.6 pivots and 8.0 ms a step
GUESS_PASSES = 24
GUESS_STALL = 6


@njit(cache=True, error_model="numpy", _nrt=False)
def _pair_swaps(m, inb, vtype, vpair):
    """Make the swaps of one pass of :func:`_solve_guess` consistent per frictional pair.

    ``inb`` as there (1 basic, 0 not, -1 basic and leaving, 2 entering); a pair's unknowns are
    contiguous, ``[lambda,] beta+, beta-, sigma``. Coulomb's stick/slip logic on the swaps:

    * sliding (sigma basic) with a negative sliding speed: a loaded pair (its lambda stays or
      enters, or its normal force is known) sticks (sigma leaves, its facet stays, the other
      facet does not enter); an unloaded one reverses its slip (one facet for the other, sigma
      stays). Reversing a loaded pair instead toggles between the two slips of a pair that
      sticks (a cycle of period two);
    * sigma basic needs exactly one basic facet, else its column is zero in the block: a facet
      that leaves with no other entering is a reversal; a sigma that would enter with no facet
      does not, and with both facets the one that was not basic does not enter;
    * a stuck pair whose facet stays does not take the other facet in too.
    """
    for s in range(2, m):
        if vtype[s] != 3:
            continue
        fp, fm = s - 2, s - 1
        lam = s - 3 if s >= 3 and vtype[s - 3] == 0 and vpair[s - 3] == vpair[s] else -1
        loaded = lam < 0 or inb[lam] >= 1
        was_p = inb[fp] == 1 or inb[fp] == -1
        was_m = inb[fm] == 1 or inb[fm] == -1
        old, other = (fp, fm) if was_p or not was_m else (fm, fp)
        if inb[s] == 1 or inb[s] == -1:  # sliding
            if inb[s] == -1 and loaded:  # it stops: sticks
                if inb[old] == -1:
                    inb[old] = 1
                if inb[other] == 2:
                    inb[other] = 0
            elif inb[s] == -1:  # free: its slip reverses
                inb[s] = 1
                if was_p or was_m:
                    inb[old] = -1
                inb[other] = 2
            elif inb[other] == 2:
                inb[other] = 0  # a non-negative sliding speed keeps its facet
            elif inb[old] == -1:
                inb[other] = 2  # sigma stays: its facet reverses
        elif inb[s] == 2:  # a stuck or free pair starts sliding
            after_p = inb[fp] >= 1
            after_m = inb[fm] >= 1
            if not after_p and not after_m:
                inb[s] = 0
            elif after_p and after_m:
                if inb[fp] == 2:
                    inb[fp] = 0
                else:
                    inb[fm] = 0
        else:  # stuck or without friction force
            if inb[fp] == 1 and inb[fm] == 2:
                inb[fm] = 0
            elif inb[fm] == 1 and inb[fp] == 2:
                inb[fp] = 0


@njit(cache=True, error_model="numpy", _nrt=False)
def _solve_guess(Mm, q, m, warm, z, A, b, idx, inb, typed, vtype, vpair):
    """The complementary basis of the guess solved directly, with a few block swaps.

    Each pass solves ``z_B = -Mm_BB^-1 q_B`` (B the basic unknowns, LU with partial pivoting
    of the k x k principal block in the scratch ``A``) and checks ``z_B >= 0`` and ``w_N =
    q_N + Mm_NB z_B >= 0`` to round-off of the terms of each row; every violating index is
    swapped (z_i < 0 leaves the basis, w_i < 0 enters it: the block principal pivoting of
    Judice and Pires) and the next pass solves again, at most :data:`GUESS_PASSES` passes, and
    no more once :data:`GUESS_STALL` passes in a row have not swapped fewer than the best.
    With the contact LCP's unknowns (``typed``; ``vtype[i]`` 0 a pair's ``lambda``, 1 and 2
    its facets ``beta+-``, 3 its slack ``sigma``, contiguous per pair ``vpair[i]``) the swaps of
    each pair follow Coulomb's stick/slip logic (:func:`_pair_swaps`): a loaded slip whose
    sliding speed comes out negative sticks, a free one reverses, a stick beyond the cone
    slides, and no pass leaves a pair's ``sigma`` basic without a facet (a singular block).
    ``warm`` is not changed (``inb``, int scratch, holds the working basis). Writes ``z``
    (zeros off the basis); returns True for a solution, False (z then meaningless) for a
    singular block whose equations are inconsistent or no solution within the passes: then
    Lemke decides. A dependent column of a consistent block (the same wall twice) gets a zero
    unknown: the other unknowns carry the force, and its row holds with equality.

    Why: on a resting or steadily sliding structure the pair states, hence the basis, rarely
    change from one solve to the next, and one O(k^3 / 3) factorisation replaces pivoting
    the guess into the tableau (k pivots of O(2 m^2) each) and Lemke's path after it; where a
    few pairs change state (a node lifts off, a slip stops) the swaps find the new basis.
    Block pivoting alone has no guarantee for these matrices (not P-matrices); Lemke has.
    """
    qmax = 0.0
    for i in range(m):
        qmax = max(qmax, abs(q[i]))
        inb[i] = 1 if warm[i] != 0 else 0
    fewest = m + 1
    stalled = 0
    for sweep in range(GUESS_PASSES):
        k = 0
        for i in range(m):
            z[i] = 0.0
            if inb[i] != 0:
                idx[k] = i
                k += 1
        uk = uint64(k)  # unsigned column indices: no wraparound, the row updates vectorise
        amax = 0.0
        for r in range(k):
            b[r] = -q[idx[r]]
            for c in range(uk):
                A[r, c] = Mm[idx[r], idx[c]]
                amax = max(amax, abs(A[r, c]))
        # a pivot below the round-off of elimination (a few eps of the block's entries per
        # row) marks a dependent column; a small pivot above it (nearly dependent rows, a thin
        # wedge) is solved: Lemke would pivot on the same numbers
        tol = 4.0 * np.finfo(np.float64).eps * amax * k
        bmax = 0.0
        for r in range(k):
            bmax = max(bmax, abs(b[r]))
        prow = 0  # the next pivot row; A[r, m] keeps the column of pivot row r
        for col in range(k):
            if prow == k:
                break
            p = prow
            for r in range(prow + 1, k):
                if abs(A[r, col]) > abs(A[p, col]):
                    p = r
            if not abs(A[p, col]) > tol:
                # a dependent column (a redundant wall: the same row twice): its unknown is
                # zero if the system is consistent (checked below), the others carry the force
                continue
            if p != prow:
                for c in range(uk):
                    A[prow, c], A[p, c] = A[p, c], A[prow, c]
                b[prow], b[p] = b[p], b[prow]
            piv = A[prow, col]
            for r in range(prow + 1, k):
                f = A[r, col] / piv
                if f != 0.0:
                    for c in range(uint64(col + 1), uk):
                        A[r, c] -= f * A[prow, c]
                    b[r] -= f * b[prow]
            A[prow, m] = col
            prow += 1
        for r in range(prow, k):
            if abs(b[r]) > 1e-11 * bmax + 1e-300:
                return False  # singular and inconsistent (a zero cone): Lemke decides
        zmax = 0.0
        for r in range(prow - 1, -1, -1):
            col = int(A[r, m])
            acc = b[r]
            for c in range(col + 1, k):
                acc -= A[r, c] * z[idx[c]]
            z[idx[col]] = acc / A[r, col]
            zmax = max(zmax, abs(z[idx[col]]))
        # round-off of z_B and of w: relative to their own size and to the data's (degenerate
        # problems, e.g. the velocity jump of resting pairs, have z and q at round-off of zero)
        ztol = 1e-11 * max(zmax, qmax / amax) if amax > 0.0 else 0.0
        # inb: 1 basic, 0 not; during the pass -1 (basic, leaves) and 2 (not, enters)
        for i in range(m):
            if inb[i] == 1:
                if z[i] < -ztol:
                    inb[i] = -1
                continue
            w = q[i]
            size = abs(q[i])
            for r in range(k):
                t = Mm[i, idx[r]] * z[idx[r]]
                w += t
                size += abs(t)
            if w < -1e-11 * size - 1e-13 * qmax:
                inb[i] = 2
        if typed:
            _pair_swaps(m, inb, vtype, vpair)
        swaps = 0
        for i in range(m):
            if inb[i] == -1 or inb[i] == 2:
                swaps += 1
        for i in range(m):
            inb[i] = 1 if inb[i] >= 1 else 0
        if swaps == 0:
            for i in range(m):
                z[i] = max(z[i], 0.0)
            return True
        # block pivoting may cycle (no guarantee for these matrices): give up when the
        # swaps stop falling, before the passes cost more than Lemke's path
        if swaps < fewest:
            fewest = swaps
            stalled = 0
        else:
            stalled += 1
            if stalled >= GUESS_STALL:
                return False
    return False


@njit(cache=True, error_model="numpy", _nrt=False)
def lemke(Mm, q, m, warm, z, T, rhs, basis, cand, max_pivots):
    """Solve the LCP ``w = Mm z + q >= 0, z >= 0, w.z = 0`` (the leading ``m x m`` of ``Mm``).

    ``warm[i]`` (int) is 1 where ``z_i`` is guessed basic (positive); the guess is solved
    directly first (:func:`_solve_guess`, with a few block swaps) and kept if that gives a
    solution; else it is pivoted into the tableau and Lemke runs from it, and from the cold
    start (basis ``w``, covering vector 1) if that ends on a ray. Writes ``z``; returns
    ``(status, pivots)`` with status 0 solved, 1 ray (no solution found: for a
    copositive-plus ``Mm`` the LCP is then infeasible), 2 pivot cap; ``pivots`` counts the
    tableau pivots, and 1 for a guess solved directly. ``T`` (m, 2m+1), ``rhs``, ``basis``,
    ``cand`` (int) are scratch.
    """
    return _lemke(Mm, q, m, warm, z, T, rhs, basis, cand, max_pivots, False, warm, warm)


@njit(cache=True, error_model="numpy", _nrt=False)
def _lemke(Mm, q, m, warm, z, T, rhs, basis, cand, max_pivots, typed, vtype, vpair):
    """:func:`lemke`; ``typed``: ``vtype`` gives the contact LCP's unknowns (see
    :func:`_solve_guess`)."""
    pivots = np.int64(0)  # not the literal 0: a literal argument is one more compilation
    status = RAY
    nwarm = 0
    for i in range(m):
        if warm[i] != 0:
            nwarm += 1
    if nwarm > 0 and _solve_guess(Mm, q, m, warm, z, T, rhs, cand, basis, typed, vtype,
                                  vpair):
        return SOLVED, 1
    for attempt in range(2):
        if attempt == 1 and nwarm == 0:
            break
        _load_tableau(Mm, q, m, T, rhs, basis)
        if attempt == 0 and nwarm > 0:
            for i in range(m):
                if warm[i] == 0:
                    continue
                rowmax = 0.0
                for k in range(2 * m):
                    rowmax = max(rowmax, abs(T[i, k]))
                if abs(T[i, m + i]) > 1e-9 * rowmax and basis[i] == i:
                    _pivot(T, rhs, m, i, m + i)
                    basis[i] = m + i
                    pivots += 1
            for i in range(m):
                T[i, 2 * m] = -1.0  # the covering vector of the warm basis
        status, pivots = _lemke_from(T, rhs, basis, m, cand, max_pivots, pivots)
        if status == SOLVED:
            break
    for i in range(m):
        z[i] = 0.0
    if status == SOLVED:
        for i in range(m):
            b = basis[i]
            if m <= b < 2 * m:
                z[b - m] = max(rhs[i], 0.0)
    return status, pivots


#: Pairs whose Delassus diagonal lies within ``4 ** +-SCALE_LIMIT`` of 1 are solved as they are
SCALE_LIMIT = 8


@njit(cache=True, error_model="numpy", _nrt=False, inline="always")
def _scale_unknowns(W, Mm, q, m, vpair, vtype, scale):
    """Scale the LCP ``(Mm, q)`` to the equivalent ``(S Mm S, S q)`` (``z = S z_scaled``) where a
    pair's rows are far from the model's units. Lemke's tolerances are relative to a column's
    largest entry, and the cone rows (entries ``k`` and 1) do not scale with the rows: with rows
    times 1e7 (Delassus entries 1e14) they fell below the tolerance and Lemke ended on a ray.
    Per pair, ``e = round(log2(W_jj) / 2)``; where ``|e| > SCALE_LIMIT`` its impulses are scaled by
    ``2^-e`` and its sliding-speed slack by ``2^e``, so its entries are of size 1 (the cone rows
    unchanged). Powers of two scale exactly, and pairs within the limit are left as they are.
    Writes ``S`` into ``scale``; returns True when some pair was scaled."""
    scaled = False
    for a in range(m):
        ja = vpair[a]
        w = max(W[2 * ja, 2 * ja], W[2 * ja + 1, 2 * ja + 1])
        e = 0
        if w > 0.0:
            e = int(np.round(0.5 * np.log2(w)))
        if abs(e) <= SCALE_LIMIT:
            e = 0
        scale[a] = 2.0 ** e if vtype[a] == 3 else 2.0 ** (-e)
        scaled = scaled or e != 0
    if scaled:
        for a in range(m):
            q[a] *= scale[a]
            for b in range(m):
                Mm[a, b] *= scale[a] * scale[b]
    return scaled


@njit(cache=True, error_model="numpy", _nrt=False, inline="always")
def _slips(W, y0, g, r, gt):
    """Whether row ``r``'s value ``y0 - W g`` is beyond the round-off of its terms, with the
    sign of the multiplier ``gt`` (the force on it opposes it)."""
    y = y0[r]
    size = abs(y0[r])
    for rr in range(g.shape[0]):
        y -= W[r, rr] * g[rr]
        size += abs(W[r, rr] * g[rr])
    return abs(y) > 1e-9 * size and (y > 0.0) == (gt > 0.0)


@njit(cache=True, error_model="numpy", _nrt=False)
def solve_contact(W, y0, nmode, tmode, coef, gn_known, sgn, st_guess, sg_guess, g, st_out,
                  sg_out, Mm, T, fv, iv, max_pivots):
    """The step's contact problem (see the module docstring) by Lemke's method.

    Parameters (pair ``j`` owns rows ``2j``, ``2j+1``; ``c`` pairs, arrays of length c or 2c)
    ----------
    W : (2c, 2c) Delassus matrix of the level (row response ``y = y0 - W g``).
    y0 : (2c,) row values without contact (normal: gap violation measure, > 0 penetrates or
        approaches; tangent: slip velocity relative to the surface, or its acceleration).
    nmode : int, 0 no normal unknown (open), 1 unilateral unknown, 2 known ``gn_known[j]``.
    tmode : int, 0 no friction, 1 Coulomb cone of coefficient ``coef[j]``, 2 sliding in the
        fixed direction ``sgn[j]`` with ``g_t = sgn coef g_n``.
    st_guess, sg_guess : warm start, the guessed pair states (0 open, 1 stick, 2 slip; sign).
    g : (2c,) out, the multipliers. st_out, sg_out : out, the pair states of the solution.
    Mm, T, fv, iv : scratch from :func:`workspace`. max_pivots : pivot cap.

    Returns ``(status, pivots)``: 0 solved, 1 no solution found (ray), 2 pivot cap.
    """
    c = nmode.shape[0]
    q, rhs, z, gfix, yfix = fv[0], fv[1], fv[2], fv[3], fv[4]
    basis, vpair, vtype, warm, cand, first = iv[0], iv[1], iv[2], iv[3], iv[4], iv[5]
    # unknowns: 0 lambda, 1 beta+, 2 beta-, 3 sigma
    m = np.int64(0)  # not the literal 0: a literal argument is one more compilation
    for j in range(c):
        first[j] = m
        if nmode[j] == N_UNILATERAL:
            vpair[m] = j
            vtype[m] = 0
            m += 1
        if tmode[j] == T_CONE and nmode[j] != N_NONE:
            for t in range(1, 4):
                vpair[m] = j
                vtype[m] = t
                m += 1
    for r in range(2 * c):
        gfix[r] = 0.0
    for j in range(c):
        if nmode[j] == N_KNOWN:
            gfix[2 * j] = gn_known[j]
            if tmode[j] == T_SLIDING:
                gfix[2 * j + 1] = sgn[j] * coef[j] * gn_known[j]
    for r in range(2 * c):
        s = y0[r]
        for rr in range(2 * c):
            s -= W[r, rr] * gfix[rr]
        yfix[r] = s
    for a in range(m):
        ja = vpair[a]
        ta = vtype[a]
        if ta == 3:
            q[a] = coef[ja] * gn_known[ja] if nmode[ja] == N_KNOWN else 0.0
        elif ta == 0:
            q[a] = -yfix[2 * ja]
        elif ta == 1:
            q[a] = -yfix[2 * ja + 1]
        else:
            q[a] = yfix[2 * ja + 1]
        for b in range(m):
            jb = vpair[b]
            tb = vtype[b]
            val = 0.0
            if ta == 3:
                if jb == ja:
                    if tb == 0:
                        val = coef[ja]
                    elif tb == 1 or tb == 2:
                        val = -1.0
            else:
                ra = 2 * ja if ta == 0 else 2 * ja + 1
                sa = -1.0 if ta == 2 else 1.0
                if tb == 0:
                    val = W[ra, 2 * jb]
                    if tmode[jb] == T_SLIDING:
                        val += sgn[jb] * coef[jb] * W[ra, 2 * jb + 1]
                elif tb == 1:
                    val = W[ra, 2 * jb + 1]
                elif tb == 2:
                    val = -W[ra, 2 * jb + 1]
                val *= sa
                if tb == 3 and jb == ja and ta != 0:
                    val += 1.0
            Mm[a, b] = val
        # warm start from the guessed pair state
        st = st_guess[ja]
        pos = sg_guess[ja] >= 0.0
        if st == OPEN and ta != 0:
            # an open pair's sliding-speed slack is basic, sigma = |y_t| >= 0 (sigma = 0 would
            # need y_t = 0), with the facet of the slip's sign at a zero multiplier: the slip
            # guessed from the row without the unknown forces
            pos = yfix[2 * ja + 1] >= 0.0
            warm[a] = 1 if ta == 3 or (ta == 1) == pos else 0
        elif ta == 0:
            warm[a] = 1 if st != OPEN else 0
        elif ta == 1:
            warm[a] = 1 if (st != OPEN and pos) or nmode[ja] == N_KNOWN and st != OPEN and pos else 0
        elif ta == 2:
            warm[a] = 1 if st != OPEN and not pos else 0
        else:
            warm[a] = 1 if st == SLIP else 0
    scaled = _scale_unknowns(W, Mm, q, m, vpair, vtype, fv[5])
    status, pivots = _lemke(Mm, q, m, warm, z, T, rhs, basis, cand, max_pivots, True, vtype,
                            vpair)
    if status != SOLVED:
        # Lemke's termination holds in exact arithmetic; with nearly dependent rows (redundant
        # walls, a channel whose walls are nearly antiparallel, more pairs than DOFs) the
        # round-off of W can send it onto a ray of a problem that has a solution. Solved again
        # with W + eps I (eps = 1e-10 of W's largest diagonal: a compliance that changes the
        # rows' values by eps g): positive definite, so Lemke terminates on a solution.
        wmax = 0.0
        for a in range(m):
            if vtype[a] != 3:
                wmax = max(wmax, Mm[a, a])
        for a in range(m):
            if vtype[a] != 3:
                Mm[a, a] += 1e-10 * wmax + 1e-300
        status, more = _lemke(Mm, q, m, warm, z, T, rhs, basis, cand, max_pivots, True, vtype,
                              vpair)
        pivots += more
    if scaled:
        for a in range(m):
            z[a] *= fv[5, a]
    for r in range(2 * c):
        g[r] = gfix[r]
    for a in range(m):
        j = vpair[a]
        if vtype[a] == 0:
            g[2 * j] += z[a]
            if tmode[j] == T_SLIDING:
                g[2 * j + 1] += sgn[j] * coef[j] * z[a]
        elif vtype[a] == 1:
            g[2 * j + 1] += z[a]
        elif vtype[a] == 2:
            g[2 * j + 1] -= z[a]
    for j in range(c):
        gn = g[2 * j]
        sg_out[j] = 1.0
        if nmode[j] == N_NONE or gn <= 0.0:
            st_out[j] = OPEN
        elif tmode[j] == T_NONE:
            st_out[j] = SLIP
        elif tmode[j] == T_SLIDING:
            st_out[j] = SLIP
            sg_out[j] = sgn[j]
        else:
            sigma = z[first[j] + (3 if nmode[j] == N_UNILATERAL else 2)]
            gt = g[2 * j + 1]
            # sliding: a slack (slip speed) and the force on the cone's edge; where nearly
            # dependent rows (a channel squeezed by 1e6) leave the force 1e-7 inside the edge
            # by round-off, a slip beyond the round-off of its row decides
            if sigma > 0.0 and (abs(gt) >= coef[j] * gn * (1.0 - 1e-12)
                                or _slips(W, y0, g, 2 * j + 1, gt)):
                st_out[j] = SLIP
                sg_out[j] = 1.0 if gt > 0.0 else -1.0
            else:
                st_out[j] = STICK
                sg_out[j] = 1.0 if gt >= 0.0 else -1.0
    return status, pivots
