"""The shared set-up of every method: validated inputs, contact rows, grids, banded matrices.

:func:`prepare` checks the arguments of :func:`vibrocontact.integrate` once, at the door, and
returns a :class:`Problem` that each method's runner (``vibrocontact.methods``) consumes.
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from .model import Contact, Model, SeparableLoad, _real, _real_array, _type_name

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
    """``x`` as a float ``(n,)`` vector; a single number is repeated ``n`` times and an ``(n, 1)``
    or ``(1, n)`` array is flattened. TypeError for ``None``, strings and bools, ValueError for a
    wrong size or non-finite entries."""
    x = _real_array(name, x)
    x = x.ravel() if x.ndim else np.full(n, float(x))
    if x.shape != (n,):
        raise ValueError(f"{name} must have shape ({n},), got {x.size} entries")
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
    """``x`` as a finite float: TypeError unless a real number (strings, also numeric ones, and
    bools are refused), ValueError if NaN or infinite."""
    return _real(name, x)


# ---- the size of a run, checked before anything is allocated -----------------------------------

MEMORY_FRACTION = 0.5  # of the machine's physical memory that one run's arrays may take


def memory_limit() -> int:
    """Largest number of bytes :func:`prepare` lets a run allocate: ``MEMORY_FRACTION`` (one
    half) of the machine's physical memory (8 GiB where the platform does not tell)."""
    try:
        total = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (AttributeError, ValueError, OSError):
        total = 16 * 2**30
    return int(MEMORY_FRACTION * total)


def run_bytes(n: int, pairs: int, nsteps: int, load_columns: int = 0) -> int:
    """Bytes of the arrays a run of ``nsteps`` steps allocates when every step is saved: per
    saved time ``u, v, a`` (``3 n`` floats), the time and the iteration count (2), twelve numbers
    per pair (state, slip sign, forces, impulses, multipliers, prescribed ``F_N``, anchor) and
    ``load_columns`` numbers of a load tabulated on the grid."""
    return 8 * (nsteps + 1) * (3 * n + 2 + 12 * pairs + load_columns)


def step_count(t_end: float, dt: float) -> int:
    """Number of steps of the grid ``t_k = k dt`` up to ``t_end`` (the last one may overshoot)."""
    ratio = t_end / dt
    if not math.isfinite(ratio):
        raise ValueError(f"t_end / dt = {t_end:g} / {dt:g} is not a finite number of steps: "
                         "use a larger dt or a shorter t_end")
    return int(math.ceil(ratio - 1e-9)) if t_end > 0 else 0


def check_run_size(n: int, pairs: int, t_end: float, dt: float, load_columns: int = 0) -> int:
    """Number of steps, after checking that the run's arrays (:func:`run_bytes`) fit in
    :func:`memory_limit`; ValueError naming ``dt`` and ``t_end`` otherwise (nothing allocated)."""
    nsteps = step_count(t_end, dt)
    need, limit = run_bytes(n, pairs, nsteps, load_columns), memory_limit()
    if need > limit:
        per_step = need / (nsteps + 1)
        raise ValueError(
            f"t_end = {t_end:g} with dt = {dt:g} is {nsteps:.4g} steps; saving every step "
            f"({per_step:.0f} bytes each for {n} DOF and {pairs} pair(s)) needs {need / 1e9:.3g} "
            f"GB, more than the limit of {limit / 1e9:.3g} GB (half of this machine's memory): "
            f"save less with a larger dt (at least {dt * need / limit:.3g}) or a shorter t_end "
            f"(at most {t_end * limit / need:.3g})")
    return nsteps


# ---- contact rows against the model's scale ----------------------------------------------------

ROW_SCALE = (1e-8, 1e8)


def row_scales(rows: np.ndarray, model: Model, solve_mass) -> np.ndarray:
    """Size of each contact row in the model's units: ``sqrt(r M^-1 r^T mean(diag M))``.

    Dimensionless; for a lumped mass it is the row's Euclidean norm, so the unit rows of a
    point contact give 1 and a lever arm ``l`` gives about ``l``. Zero for absent rows."""
    if rows.shape[0] == 0:
        return np.zeros(0)
    Z = solve_mass(rows.T)
    w = np.einsum("ij,ji->i", rows, Z)
    return np.sqrt(np.clip(w, 0.0, None) * float(np.mean(np.diag(model.M))))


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
    """Validate the common arguments of :func:`vibrocontact.integrate` and set them up.

    Checks, before anything of the run's size is allocated: the types (TypeError) and values
    (ValueError) of every argument, the length of each contact row, the size of each row
    against the model's scale (:func:`row_scales` within ``ROW_SCALE``, else refused: far
    outside it the contact would be lost to round-off), and the memory of the run
    (:func:`check_run_size`)."""
    if not isinstance(model, Model):
        raise TypeError(f"model must be a vibrocontact.Model, got {_type_name(model)}")
    if isinstance(contacts, Contact):
        contacts = [contacts]
    if contacts is None or isinstance(contacts, (str, bytes, dict)) \
            or not hasattr(contacts, "__iter__"):
        raise TypeError("contacts must be a sequence of vibrocontact.Contact (use [] for none), "
                        f"got {contacts!r}")
    contacts = list(contacts)
    for j, pair in enumerate(contacts):
        if not isinstance(pair, Contact):
            raise TypeError(f"contacts[{j}] must be a vibrocontact.Contact, got {_type_name(pair)}")
    n = model.n
    u0 = check_vector("u0", u0, n)
    v0 = check_vector("v0", v0, n)
    dt = _real("dt", dt, low=0.0, low_open=True)
    t_end = _real("t_end", t_end, low=0.0)
    penetration_tolerance = _real("penetration_tolerance", penetration_tolerance, low=0.0)
    load = model.load
    load_columns = (n if callable(load) and not isinstance(load, SeparableLoad)
                    else load.vectors.shape[1] if isinstance(load, SeparableLoad) else 0)
    nsteps = check_run_size(n, len(contacts), t_end, dt, load_columns)

    M, C, K = model.M, model.C, model.K
    p = bandwidth(M, C, K)
    Ms, Cs, Ks = band(M, p), band(C, p), band(K, p)
    Lm = sla.cholesky_banded(Ms, lower=True)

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

    scales = row_scales(rows, model, lambda b: sla.cho_solve_banded((Lm, True), b))
    for i in np.nonzero(rows.any(axis=1))[0]:
        if not ROW_SCALE[0] <= scales[i] <= ROW_SCALE[1]:
            name = ("normal", "tangent")[i % 2]
            raise ValueError(
                f"contacts[{i // 2}].{name} has size {scales[i]:.3g} in the model's units "
                f"(sqrt(r M^-1 r^T mean(diag M)), accepted {ROW_SCALE[0]:g}..{ROW_SCALE[1]:g}): "
                "scale the row, and the pair's gap, normal_force and surface_velocity with it")

    t = np.arange(nsteps + 1) * dt
    fn_grid = np.zeros((nsteps + 1, c))
    for j, pair in enumerate(contacts):
        fn_grid[:, j] = pair.normal_force_on(t)

    load_grid, load_vecs, load_sig, load_mode = np.zeros((1, n)), np.zeros((n, 1)), np.zeros((1, 1)), 0
    if isinstance(load, SeparableLoad):
        # a writeable copy: the compiled kernels are specialised for writeable arrays
        load_vecs, load_sig, load_mode = np.array(load.vectors), load.signals(t), 2
    elif callable(load):
        load_grid = np.empty((nsteps + 1, n))
        for k, tk in enumerate(t):
            load_grid[k] = check_vector(f"load({tk:g})", load(tk), n)
        load_mode = 1

    problem = Problem(model, contacts, u0, v0, dt, t, rows, kind, has_t, kf, ks, gap, wsurf,
                      cgamma, ca, cb, cbeta, fn_grid, load_mode, load_grid, load_vecs, load_sig,
                      p, Ms, Cs, Ks, Lm, bool(np.any(C)), penetration_tolerance)
    problem.initially_closed()  # raises on initial penetration
    return problem
