"""Small compiled linear algebra of the time loops: banded symmetric products and solves (the
step matrices, lower band storage) and dense solves of the constraint-space systems.

Band storage: a symmetric matrix ``A`` with half-bandwidth ``p`` is ``S[d, j] = A[j + d, j]``
(``d = 0..p``), as ``scipy.linalg.cholesky_banded(..., lower=True)`` takes and returns it.
"""
from __future__ import annotations

from numba import njit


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


@njit(cache=True, error_model="numpy", _nrt=False)
def small_solve(A, b, m, x, perm, y):
    """Solve the m x m system A x = b in place by Gaussian elimination with complete pivoting.

    ``A`` and ``b`` are overwritten; ``perm`` (int) and ``y`` are scratch of length >= m.
    Dependent rows (redundant constraints, e.g. two pairs on one DOF) get a zero multiplier when
    their equation is consistent; returns False when the system is singular and inconsistent.
    """
    for i in range(m):
        perm[i] = i
    bscale = 0.0
    for i in range(m):
        bscale = max(bscale, abs(b[i]))
    scale = 0.0
    for i in range(m):
        for j in range(m):
            scale = max(scale, abs(A[i, j]))
    tol = 1e-12 * scale
    rank = m
    for k in range(m):
        # complete pivoting
        best, bi, bj = -1.0, k, k
        for i in range(k, m):
            for j in range(k, m):
                if abs(A[i, j]) > best:
                    best, bi, bj = abs(A[i, j]), i, j
        if best <= tol:
            rank = k
            break
        if bi != k:
            for j in range(m):
                A[k, j], A[bi, j] = A[bi, j], A[k, j]
            b[k], b[bi] = b[bi], b[k]
        if bj != k:
            for i in range(m):
                A[i, k], A[i, bj] = A[i, bj], A[i, k]
            perm[k], perm[bj] = perm[bj], perm[k]
        for i in range(k + 1, m):
            f = A[i, k] / A[k, k]
            if f != 0.0:
                for j in range(k, m):
                    A[i, j] -= f * A[k, j]
                b[i] -= f * b[k]
    for i in range(rank, m):
        if abs(b[i]) > 1e-9 * max(bscale, 1e-300) + 1e-300:
            return False
    for k in range(m):
        y[k] = 0.0
    for k in range(rank - 1, -1, -1):
        s = b[k]
        for j in range(k + 1, rank):
            s -= A[k, j] * y[j]
        y[k] = s / A[k, k]
    for k in range(m):
        x[perm[k]] = y[k]
    return True
