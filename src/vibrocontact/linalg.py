"""Small compiled linear algebra of the time loops: banded symmetric products and solves (the
step matrices, lower band storage) and dense solves of the constraint-space systems.

Band storage: a symmetric matrix ``A`` with half-bandwidth ``p`` is ``S[d, j] = A[j + d, j]``
(``d = 0..p``), as ``scipy.linalg.cholesky_banded(..., lower=True)`` takes and returns it.
"""
from __future__ import annotations

from numba import njit, uint64


@njit(cache=True, error_model="numpy", _nrt=False)
def band_matvec_add(S, x, coef, out):
    """out += coef * A @ x for symmetric A in lower band storage S[d, j] = A[j + d, j]."""
    p = S.shape[0] - 1
    n = x.shape[0]
    for j in range(n):
        out[j] += coef * S[0, j] * x[j]
    for d in range(1, p + 1):
        for j in range(n - d):
            a = coef * S[d, j]
            out[j + d] += a * x[j]
            out[j] += a * x[j + d]


@njit(cache=True, error_model="numpy", _nrt=False)
def band_cho_solve(L, b, out):
    """Solve L L^T x = b with L lower-banded (LAPACK storage L[i - j, j])."""
    p = L.shape[0] - 1
    n = b.shape[0]
    for i in range(n):
        s = b[i]
        for k in range(max(0, i - p), i):
            s -= L[i - k, k] * out[k]
        out[i] = s / L[0, i]
    for i in range(n - 1, -1, -1):
        s = out[i]
        for k in range(i + 1, min(n - 1, i + p) + 1):
            s -= L[k - i, i] * out[k]
        out[i] = s / L[0, i]


@njit(cache=True, error_model="numpy", _nrt=False, fastmath={"nnan", "ninf"})
def _abs_max(A, i, lo, hi):
    """max |A[i, lo:hi]| (no NaN or inf expected: fastmath only lets the reduction vectorise)."""
    r = 0.0
    for j in range(lo, hi):
        r = max(r, abs(A[i, j]))
    return r


@njit(cache=True, error_model="numpy", _nrt=False, fastmath={"nnan", "ninf"})
def _eliminate(A, i, k, f, lo, hi):
    """A[i, lo:hi] -= f A[k, lo:hi]; returns the new max |A[i, lo:hi]|."""
    r = 0.0
    for j in range(lo, hi):
        a = A[i, j] - f * A[k, j]
        A[i, j] = a
        r = max(r, abs(a))
    return r


@njit(cache=True, error_model="numpy", _nrt=False)
def small_solve(A, b, m, x, perm, y):
    """Solve the m x m system A x = b in place by Gaussian elimination with complete pivoting.

    ``A`` and ``b`` are overwritten; ``perm`` (int) and ``y`` are scratch of length >= m.
    Dependent rows (redundant constraints, e.g. two pairs on one DOF) get a zero multiplier when
    their equation is consistent; returns False when the system is singular and inconsistent.
    """
    # Unsigned indices: numba then drops its negative-index wraparound and the row updates
    # vectorise; the pivot search reads each row's maximum, kept as the row is eliminated, instead
    # of every entry. The same pivots and arithmetic as the plain loops, bit for bit, 2-3x faster
    # at m = 128 (the active-set loop of a landing on 64 pairs).
    mu = uint64(m)
    one = uint64(1)
    rmax = y  # the row maxima of |A| over the columns left; y is free until the substitution
    for i in range(mu):
        perm[i] = i
    bscale = 0.0
    for i in range(mu):
        bscale = max(bscale, abs(b[i]))
    scale = 0.0
    for i in range(mu):
        rmax[i] = _abs_max(A, i, uint64(0), mu)
        scale = max(scale, rmax[i])
    tol = 1e-12 * scale
    rank = mu
    for k in range(mu):
        best, bi = -1.0, k
        for i in range(k, mu):
            if rmax[i] > best:
                best, bi = rmax[i], i
        if best <= tol:
            rank = k
            break
        bj = k
        for j in range(k, mu):
            if abs(A[bi, j]) == best:
                bj = j
                break
        if bi != k:
            for j in range(mu):
                A[k, j], A[bi, j] = A[bi, j], A[k, j]
            b[k], b[bi] = b[bi], b[k]
            rmax[k], rmax[bi] = rmax[bi], rmax[k]
        if bj != k:
            for i in range(mu):
                A[i, k], A[i, bj] = A[i, bj], A[i, k]
            perm[k], perm[bj] = perm[bj], perm[k]
        for i in range(k + one, mu):
            f = A[i, k] / A[k, k]
            if f != 0.0:
                A[i, k] -= f * A[k, k]
                rmax[i] = _eliminate(A, i, k, f, k + one, mu)
                b[i] -= f * b[k]
            else:
                rmax[i] = _abs_max(A, i, k + one, mu)
    for i in range(rank, mu):
        if abs(b[i]) > 1e-9 * max(bscale, 1e-300) + 1e-300:
            return False
    for k in range(mu):
        y[k] = 0.0
    for kr in range(rank):
        k = rank - one - kr
        s = b[k]
        for j in range(k + one, rank):
            s -= A[k, j] * y[j]
        y[k] = s / A[k, k]
    for k in range(mu):
        x[perm[k]] = y[k]
    return True
