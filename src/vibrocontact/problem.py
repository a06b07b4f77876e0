"""The shared set-up of every method: validated inputs, contact rows, grids, banded matrices.

:func:`prepare` checks the arguments of :func:`vibrocontact.integrate` once, at the door, and
returns a :class:`Problem` that each method's runner (``vibrocontact.methods``) consumes.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from .model import Contact, Model, SeparableLoad

NORMAL, PRESCRIBED = 0, 1  # pair kinds (same codes as the compiled kernels)


def band(a: np.ndarray, p: int) -> np.ndarray:
    """Lower band storage S[d, j] = a[j + d, j] of a symmetric matrix with half-bandwidth p."""
    n = a.shape[0]
    S = np.zeros((p + 1, n))
    for d in range(p + 1):
        S[d, : n - d] = np.diagonal(a, -d)
    return S


def bandwidth(*mats) -> int:
    """Half-bandwidth of the union of the matrices' sparsity patterns."""
    p = 0
    for a in mats:
        i, j = np.nonzero(a)
        if i.size:
            p = max(p, int(np.abs(i - j).max()))
    return p


def check_vector(name: str, x, n: int) -> np.ndarray:
    x = np.array(x, dtype=float).ravel() if np.ndim(x) else np.full(n, float(x))
    if x.shape != (n,):
        raise ValueError(f"{name} must have shape ({n},), got {x.shape}")
    if not np.all(np.isfinite(x)):
        raise ValueError(f"{name} has non-finite entries")
    return x


def reject_continuous_part(problem: "Problem", method: str) -> None:
    """Methods without the continuous friction part (20) refuse pairs that have one, rather
    than integrate plain Coulomb friction in its place."""
    pairs = np.nonzero(problem.cgamma > 0.0)[0]
    if pairs.size:
        raise ValueError(f"method={method!r} has no continuous friction part (13)/(20), but "
                         f"pair(s) {pairs.tolist()} set friction_gamma > 0: use "
                         "method='coulomb-plus' (family 4)")


def check_scalar(name: str, x) -> float:
    try:
        x = float(x)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {x!r}") from None
    if not math.isfinite(x):
        raise ValueError(f"{name} must be finite, got {x}")
    return x


@dataclass
class Problem:
    """Everything a method needs, checked. Pair j owns rows ``2j`` (normal, zero for a
    prescribed-force pair) and ``2j + 1`` (tangent, zero when absent) of ``rows``."""

    model: Model
    contacts: list
    u0: np.ndarray
    v0: np.ndarray
    dt: float
    t: np.ndarray  # the grid t_k = k dt
    rows: np.ndarray  # (2c, n)
    kind: np.ndarray  # NORMAL or PRESCRIBED per pair
    has_t: np.ndarray
    kf: np.ndarray
    ks: np.ndarray
    gap: np.ndarray
    wsurf: np.ndarray
    cgamma: np.ndarray  # continuous friction part (20): gamma, a, b, beta per pair
    ca: np.ndarray
    cb: np.ndarray
    cbeta: np.ndarray
    fn_grid: np.ndarray  # (N+1, c) prescribed normal forces (zeros for constraint pairs)
    load_mode: int  # 0 none, 1 grid, 2 separable
    load_grid: np.ndarray  # (N+1, n) when load_mode == 1
    load_vecs: np.ndarray  # (n, k) when load_mode == 2
    load_sig: np.ndarray  # (N+1, k) when load_mode == 2
    p: int  # half-bandwidth of M, C, K
    Ms: np.ndarray  # band storage
    Cs: np.ndarray
    Ks: np.ndarray
    Lm: np.ndarray  # banded Cholesky factor of M
    has_damping: bool
    penetration_tolerance: float

    @property
    def n(self) -> int:
        return self.model.n

    @property
    def pairs(self) -> int:
        return len(self.contacts)

    @property
    def nsteps(self) -> int:
        return self.t.size - 1

    def load_at(self, k: int) -> np.ndarray:
        """External force R(t_k)."""
        if self.load_mode == 1:
            return self.load_grid[k].copy()
        if self.load_mode == 2:
            return self.load_vecs @ self.load_sig[k]
        return np.zeros(self.n)

    def solve_mass(self, b: np.ndarray) -> np.ndarray:
        return sla.cho_solve_banded((self.Lm, True), b)

    def initially_closed(self) -> np.ndarray:
        """Per pair: True where a constraint pair starts touching and not approaching
        (prescribed-force pairs: True). Raises on initial penetration."""
        closed = np.ones(self.pairs, bool)
        vscale = np.abs(self.v0).max() + 1e-300
        for j, pair in enumerate(self.contacts):
            if pair.normal is None:
                continue
            pen = pair.normal @ self.u0 - pair.gap
            if pen > self.penetration_tolerance:
                raise ValueError(f"contacts[{j}] starts penetrated by {pen:.3g} "
                                 f"(> penetration_tolerance = {self.penetration_tolerance:g})")
            # touching and neither approaching nor separating; an approaching pair closes in the
            # first step, a separating one is free
            closed[j] = pen >= -self.penetration_tolerance and abs(pair.normal @ self.v0) <= 1e-12 * vscale
        return closed


def prepare(model, contacts, u0, v0, t_end, dt, penetration_tolerance=1e-9) -> Problem:
    """Validate the common arguments of :func:`vibrocontact.integrate` and set them up."""
    if not isinstance(model, Model):
        raise ValueError("model must be a vibrocontact.Model")
    if isinstance(contacts, Contact):
        contacts = [contacts]
    contacts = list(contacts)
    for j, pair in enumerate(contacts):
        if not isinstance(pair, Contact):
            raise ValueError(f"contacts[{j}] is not a vibrocontact.Contact")
    n = model.n
    u0 = check_vector("u0", u0, n)
    v0 = check_vector("v0", v0, n)
    dt = check_scalar("dt", dt)
    t_end = check_scalar("t_end", t_end)
    if dt <= 0:
        raise ValueError(f"dt must be > 0, got {dt}")
    if t_end < 0:
        raise ValueError(f"t_end must be >= 0, got {t_end}")
    penetration_tolerance = check_scalar("penetration_tolerance", penetration_tolerance)

    c = len(contacts)
    rows = np.zeros((2 * c, n))
    kind = np.zeros(c, np.int64)
    has_t = np.zeros(c, np.bool_)
    kf, ks, gap, wsurf = (np.zeros(c) for _ in range(4))
    cgamma, ca, cb, cbeta = (np.zeros(c) for _ in range(4))
    for j, pair in enumerate(contacts):
        for name, r, k in (("normal", pair.normal, 0), ("tangent", pair.tangent, 1)):
            if r is not None:
                if r.size != n:
                    raise ValueError(f"contacts[{j}].{name} has length {r.size}, "
                                     f"the model has {n} DOFs")
                rows[2 * j + k] = r
        kind[j] = NORMAL if pair.normal is not None else PRESCRIBED
        has_t[j] = pair.tangent is not None
        kf[j], ks[j] = pair.friction, pair.static_friction
        gap[j], wsurf[j] = pair.gap, pair.surface_velocity
        cgamma[j] = pair.friction_gamma
        ca[j], cb[j], cbeta[j] = pair.friction_curve

    nsteps = int(math.ceil(t_end / dt - 1e-9)) if t_end > 0 else 0
    t = np.arange(nsteps + 1) * dt
    fn_grid = np.zeros((nsteps + 1, c))
    for j, pair in enumerate(contacts):
        fn_grid[:, j] = pair.normal_force_on(t)

    load = model.load
    load_grid, load_vecs, load_sig, load_mode = np.zeros((1, n)), np.zeros((n, 1)), np.zeros((1, 1)), 0
    if isinstance(load, SeparableLoad):
        load_vecs, load_sig, load_mode = load.vectors, load.signals(t), 2
    elif callable(load):
        load_grid = np.empty((nsteps + 1, n))
        for k, tk in enumerate(t):
            load_grid[k] = check_vector(f"load({tk:g})", load(tk), n)
        load_mode = 1

    M, C, K = model.M, model.C, model.K
    p = bandwidth(M, C, K)
    Ms, Cs, Ks = band(M, p), band(C, p), band(K, p)
    Lm = sla.cholesky_banded(Ms, lower=True)
    problem = Problem(model, contacts, u0, v0, dt, t, rows, kind, has_t, kf, ks, gap, wsurf,
                      cgamma, ca, cb, cbeta, fn_grid, load_mode, load_grid, load_vecs, load_sig,
                      p, Ms, Cs, Ks, Lm, bool(np.any(C)), penetration_tolerance)
    problem.initially_closed()  # raises on initial penetration
    return problem
