"""The shared set-up of every method: validated inputs, contact rows, grids, banded matrices.

:func:`prepare` checks the arguments of :func:`vibrocontact.integrate` once, at the door, and
returns a :class:`Problem` that each method's runner (``vibrocontact.methods``) consumes.
"""
from __future__ import annotations

import math
import weakref
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp

from .model import (Contact, Model, SeparableLoad, _coordinates, _frozen, _frozen_sparse,
                    _integer, memory_limit,
                    _pattern_bandwidth, _real, _real_array, _type_name, band_storage)
from .records import Bands, GridLoads, PairArrays
from .result import SavePlan, result_bytes

NORMAL, PRESCRIBED = 0, 1  # pair kinds (same codes as the compiled kernels)
_DPBTRS = sla.get_lapack_funcs("pbtrs", dtype=np.float64)  # what cho_solve_banded calls
DENSE_EIG_LIMIT = 500  # DOFs up to which the largest frequency comes from a dense eigh
LANCZOS_STEPS = 2000  # cap of the Lanczos iterations for it above


def band(a, p: int) -> np.ndarray:
    """Lower band storage ``S[d, j] = a[j + d, j]`` (float64, C order, ``(p + 1, n)``) of a
    symmetric matrix with half-bandwidth ``p``, dense or scipy.sparse (read without densifying).
    A problem's matrices are already in its DOF order (see :func:`prepare`)."""
    return band_storage(a, p)


def bandwidth(*mats) -> int:
    """Half-bandwidth of the union of the matrices' sparsity patterns (dense or sparse)."""
    return _pattern_bandwidth(*_coordinates(mats))


def kernel_array(x: np.ndarray, dtype=np.float64) -> np.ndarray:
    """``x`` as a writeable, aligned, C-contiguous array of ``dtype`` (copied only if needed):
    the one memory layout the compiled kernels are specialised for (a factor in Fortran order
    from LAPACK, or a read-only array, would compile a second specialisation)."""
    f = getattr(x, "flags", None)
    if (f is not None and x.dtype == dtype and f.c_contiguous and f.writeable and f.aligned):
        return x  # already so: np.require's checks cost a few microseconds an array
    if f is not None:
        return np.array(x, dtype=dtype, order="C")  # a copy: writeable and aligned
    return np.require(x, dtype=dtype, requirements=("C", "W", "A"))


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
    pairs = np.nonzero(problem.per_pair.cgamma > 0.0)[0]
    if pairs.size:
        raise ValueError(f"method={method!r} has no continuous friction part (13)/(20), but "
                         f"pair(s) {pairs.tolist()} set friction_gamma > 0: use "
                         "method='coulomb-plus' (family 4)")


def check_scalar(name: str, x) -> float:
    """``x`` as a finite float: TypeError unless a real number (strings, also numeric ones, and
    bools are refused), ValueError if NaN or infinite."""
    return _real(name, x)


# ---- what depends on the model alone, computed once per model -----------------------------------

DERIVED_ENTRIES = 16
"""Values :func:`derived` keeps per model (the oldest goes first): a sweep over ``dt`` or over
contact sets keeps its last ones, not every one."""

_DERIVED: "weakref.WeakKeyDictionary[Model, dict]" = weakref.WeakKeyDictionary()


def derived(model: Model, key: tuple, compute):
    """``compute()``, computed once per model and ``key`` and kept while the model lives: the
    factorisations and solves of a method's set-up, the scales of contact rows.

    A :class:`Model` cannot change once built (frozen, read-only arrays), and neither can a
    :class:`Contact`, so the value cannot go stale as long as ``key`` holds everything else it
    depends on: numbers by value, contact pairs as the objects themselves (compared and hashed
    by identity, and held by the key, so their ids are not reused while it is kept). The arrays
    of the value (an array, a tuple of them, a Model) are made read-only; a caller that needs
    writeable ones copies them (:func:`kernel_array` does). A repeated ``integrate`` call on
    one model then skips them (they were a third of a 2000-step call on a 21-DOF bar)."""
    cache = _DERIVED.get(model)
    if cache is None:
        cache = _DERIVED.setdefault(model, {})
    try:
        return cache[key]
    except KeyError:
        pass
    value = compute()
    for x in value if isinstance(value, tuple) else (value,):
        if isinstance(x, np.ndarray):
            x.setflags(write=False)
    while len(cache) >= DERIVED_ENTRIES:
        cache.pop(next(iter(cache)))
    cache[key] = value
    return value


def step_response(problem: "Problem", b0: float, b1: float,
                  refusal: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(L, Y, D)`` of a step matrix ``M + b1 C + b0 K`` (GN22's, Moreau-Jean's with
    ``b1 = h theta``, ``b0 = (h theta)**2``): its banded Cholesky factor ``L``, its solve
    ``Y = (L L^T)^-1 P^T`` of the contact rows ``P`` and ``D = P Y`` (C order, read-only:
    computed once per model, pairs and ``b0, b1`` by :func:`derived`). ValueError ``refusal``
    when the matrix is not positive definite."""
    def compute():
        P = problem
        L = P.step_factor(b0, b1, refusal)
        rows = P.rows
        Y = (np.ascontiguousarray(sla.cho_solve_banded((L, True), rows.T)) if P.pairs
             else np.zeros((P.n, 0)))
        return L, Y, rows @ Y

    return derived(problem.model, ("step response", b0, b1, *problem.contacts), compute)


# ---- the size of a run, checked before anything is allocated -----------------------------------

def run_bytes(n: int, pairs: int, nsteps: int, load_columns: int = 0, rows: int | None = None,
              grid_pairs: int | None = None) -> int:
    """Bytes of the arrays a run of ``nsteps`` steps allocates, stated before it starts.

    ``rows`` saved times (default ``nsteps + 1``: every step; see :func:`save_plan`): the
    result's arrays (:func:`vibrocontact.result.result_bytes`: ``3 n + 2`` numbers and ten per
    pair per row) and one more number per pair per row (the anchors of the spring-dashpot law,
    allocated by the force-law family only). Tabulated on the whole grid, whatever is saved:
    ``load_columns`` numbers per step for the load (``n`` for a callable load, the signal count
    of a :class:`~vibrocontact.SeparableLoad`) and the prescribed normal forces of ``grid_pairs``
    pairs (default ``pairs``; 0 when no pair has a prescribed force, one row then). The running
    reductions (``O(n + pairs)``) are not counted."""
    rows = nsteps + 1 if rows is None else int(rows)
    grid_pairs = pairs if grid_pairs is None else int(grid_pairs)
    grid_rows = nsteps + 1 if grid_pairs else 1
    return (result_bytes(n, pairs, rows) + 8 * rows * pairs
            + 8 * (nsteps + 1) * load_columns + 8 * grid_rows * pairs)


def step_count(t_end: float, dt: float) -> int:
    """Number of steps of the grid ``t_k = k dt`` up to ``t_end`` (the last one may overshoot)."""
    ratio = t_end / dt
    if not math.isfinite(ratio):
        raise ValueError(f"t_end / dt = {t_end:g} / {dt:g} is not a finite number of steps: "
                         "use a larger dt or a shorter t_end")
    return int(math.ceil(ratio - 1e-9)) if t_end > 0 else 0


def save_plan(nsteps: int, dt: float, t_end: float, save_every=None, t_eval=None) -> SavePlan:
    """Which steps a run keeps (see :class:`vibrocontact.result.SavePlan`).

    ``save_every=k`` (integer >= 1): the steps ``0, k, 2k, ...`` and the last one.
    ``t_eval``: strictly increasing finite times in ``[0, t_end]``; each is rounded to the
    nearest grid step ``round(t / dt)`` (the result's ``t`` holds the grid times ``k dt`` of the
    steps kept, which differ from the requested ones by at most ``dt / 2``; interpolating with
    the step's polynomial would add an error of the scheme's order to the saved states, so we
    keep the computed ones). Two times that round to one step are refused (use a smaller
    ``dt``). Neither: every step. Both: refused. Errors name the argument."""
    if save_every is not None and t_eval is not None:
        raise ValueError("save_every and t_eval were both given: choose one way of saving less")
    if t_eval is not None:
        times = _real_array("t_eval", t_eval)
        if times.ndim != 1 or times.size == 0:
            raise ValueError(f"t_eval must be a non-empty 1-D array of times, got shape "
                             f"{times.shape}")
        if not np.all(np.isfinite(times)):
            raise ValueError("t_eval has non-finite entries")
        if times.size > 1 and not np.all(np.diff(times) > 0):
            i = int(np.nonzero(np.diff(times) <= 0)[0][0])
            raise ValueError(f"t_eval must be strictly increasing: t_eval[{i + 1}] = "
                             f"{times[i + 1]:g} follows t_eval[{i}] = {times[i]:g}")
        if times[0] < 0 or times[-1] > t_end * (1 + 1e-12):
            bad = times[0] if times[0] < 0 else times[-1]
            raise ValueError(f"t_eval must lie in [0, t_end] = [0, {t_end:g}], got {bad:g}")
        keep = np.minimum(np.rint(times / dt), nsteps).astype(np.int64)
        if keep.size > 1 and not np.all(np.diff(keep) > 0):
            i = int(np.nonzero(np.diff(keep) <= 0)[0][0])
            raise ValueError(f"t_eval[{i}] = {times[i]:g} and t_eval[{i + 1}] = {times[i + 1]:g} "
                             f"round to the same grid step t = {keep[i] * dt:g} (dt = {dt:g}): "
                             "give times at least dt apart, or a smaller dt")
        return SavePlan(nsteps, dt, 0, keep)
    stride = 1 if save_every is None else _integer("save_every", save_every, low=1)
    return SavePlan(nsteps, dt, stride)


def check_run_size(n: int, pairs: int, t_end: float, dt: float, load_columns: int = 0,
                   plan: SavePlan | None = None, grid_pairs: int | None = None) -> int:
    """Number of steps, after checking that the run's arrays (:func:`run_bytes` for the saved
    rows of ``plan``, default every step) fit in :func:`memory_limit`; ValueError naming
    ``dt``, ``t_end`` and the saving options otherwise (nothing allocated)."""
    nsteps = step_count(t_end, dt)
    rows = nsteps + 1 if plan is None else plan.rows
    need, limit = run_bytes(n, pairs, nsteps, load_columns, rows, grid_pairs), memory_limit()
    if need > limit:
        per_step = need / (nsteps + 1)
        saving = ("saving every step" if rows == nsteps + 1 else f"saving {rows} of the "
                  f"{nsteps + 1} steps")
        grid = (f"; {8 * (nsteps + 1) * load_columns / 1e9:.3g} GB of it is the load "
                "tabulated on every step" if load_columns else "")
        raise ValueError(
            f"t_end = {t_end:g} with dt = {dt:g} is {nsteps:.4g} steps; {saving} "
            f"({per_step:.0f} bytes per step for {n} DOF and {pairs} pair(s)) needs "
            f"{need / 1e9:.3g} GB, more than the limit of {limit / 1e9:.3g} GB (half of this "
            f"machine's memory){grid}: save less (save_every=k or t_eval), or use a larger dt "
            f"(at least {dt * need / limit:.3g}) or a shorter t_end "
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
    return np.sqrt(np.clip(w, 0.0, None) * float(np.mean(model.M.diagonal())))


@dataclass
class Problem:
    """Everything a method needs, checked. Pair j owns rows ``2j`` (normal, zero for a
    prescribed-force pair) and ``2j + 1`` (tangent, zero when absent) of ``rows``."""

    model: Model
    contacts: list
    u0: np.ndarray
    v0: np.ndarray
    dt: float
    steps: int  # the grid t_k = k dt, k = 0..steps (see the property t)
    rows: np.ndarray  # (2c, n)
    per_pair: PairArrays  # kinds, friction, gaps, surface speeds, continuous parts (20)
    loads: GridLoads  # the external load and the prescribed normal forces on the grid
    p: int  # half-bandwidth of M, C, K
    bands: Bands  # M, C, K in band storage and the factor of M
    penetration_tolerance: float
    order: np.ndarray | None = None  # model.dof_order: problem DOF i is model DOF order[i]
    plan: SavePlan | None = None  # which steps are saved (default: every step)

    @property
    def t(self) -> np.ndarray:
        """The whole grid ``t_k = k dt`` (allocated at each call: ``8 (steps + 1)`` bytes)."""
        t = np.arange(self.steps + 1, dtype=np.float64)
        t *= self.dt
        return t

    @property
    def t_end(self) -> float:
        """The last grid time ``steps * dt``."""
        return self.steps * self.dt

    @property
    def energy_judged(self) -> bool:
        """Whether the energy check can judge the saved rows: every step saved, or no load
        (the load's work needs every step)."""
        return self.plan is None or self.plan.every_step or self.loads.mode == 0

    @property
    def n(self) -> int:
        return self.model.n

    @property
    def pairs(self) -> int:
        return len(self.contacts)

    @property
    def nsteps(self) -> int:
        return self.steps

    def load_at(self, k: int) -> np.ndarray:
        """External force R(t_k)."""
        loads = self.loads
        if loads.mode == 1:
            return loads.grid[k].copy()
        if loads.mode == 2:
            return loads.vectors @ loads.signals[k]
        return np.zeros(self.n)

    def solve_mass(self, b: np.ndarray) -> np.ndarray:
        """``M^-1 b`` by the banded factor of M: LAPACK's ``dpbtrs``, called as
        ``scipy.linalg.cho_solve_banded`` calls it (the same numbers) without the ten
        microseconds of its wrapper for a float vector or matrix; anything else goes through
        it, and so do its errors (a non-finite ``b`` is refused as there)."""
        L = self.bands.Lm
        if (isinstance(b, np.ndarray) and b.dtype == np.float64 and b.ndim in (1, 2)
                and b.size and b.shape[0] == L.shape[1] and np.isfinite(b).all()):
            x, info = _DPBTRS(L, b, lower=1)
            if info == 0:
                return x
        return sla.cho_solve_banded((L, True), b)

    def step_factor(self, b0: float, b1: float,
                    refusal: str = "the step matrix M + b1 C + b0 K is not positive definite "
                                   "(K strongly indefinite for this dt?)") -> np.ndarray:
        """Banded Cholesky factor (C order) of the step matrix ``M + b1 C + b0 K``, from the
        band forms (no matrix of size ``n x n`` is formed); ValueError ``refusal`` if not
        positive definite."""
        try:
            B = self.bands
            L = sla.cholesky_banded(B.Ms + b1 * B.Cs + b0 * B.Ks, lower=True)
        except np.linalg.LinAlgError:
            raise ValueError(refusal) from None
        return kernel_array(L)

    def largest_frequency(self) -> float:
        """Largest undamped natural frequency ``omega_max`` of the model (rad per time unit),
        for the stability limit of conditionally stable schemes: ``sqrt`` of the largest
        eigenvalue of ``M^-1 K`` (:meth:`largest_mass_eigenvalue`)."""
        return float(np.sqrt(max(self.largest_mass_eigenvalue(self.model.K), 0.0)))

    def largest_damping_rate(self) -> float:
        """Largest eigenvalue of ``M^-1 C`` (per time unit; 0 undamped): the decay rate
        ``2 zeta omega`` of the most strongly damped mode."""
        C = self.model.C
        if C is None or not np.any(self.model._band[1]):
            return 0.0
        return max(self.largest_mass_eigenvalue(C), 0.0)

    def largest_mass_eigenvalue(self, A) -> float:
        """Largest eigenvalue of ``M^-1 A`` (A symmetric, K or C). Dense ``eigh`` up to
        ``DENSE_EIG_LIMIT`` DOF; above, the largest Ritz value of Lanczos on ``M^-1 A`` in the
        M inner product (an A product and a banded M solve per iteration, no ``n x n`` matrix),
        which approaches it from below: iterated until it changes by less than 1e-6 relative
        over ten iterations (at most ``LANCZOS_STEPS``; for ``omega_max**2`` of a bar of 10^5
        DOF that is 6e-6 below the exact value)."""
        model, n = self.model, self.n
        if n <= DENSE_EIG_LIMIT:
            A, M = (a.toarray() if sp.issparse(a) else a for a in (A, model.M))
            return float(sla.eigh(A, M, eigvals_only=True)[-1])
        q = np.random.default_rng(0).standard_normal(n)
        q /= math.sqrt(q @ (model.M @ q))
        q_prev, beta = np.zeros(n), 0.0
        alphas, betas, top = [], [], -math.inf
        for k in range(1, min(n, LANCZOS_STEPS) + 1):
            Aq = A @ q
            alpha = float(q @ Aq)
            w = self.solve_mass(Aq) - alpha * q - beta * q_prev
            alphas.append(alpha)
            beta = math.sqrt(max(float(w @ (model.M @ w)), 0.0))
            if k % 10 == 0 or beta <= 1e-14 * abs(alpha):
                new = float(sla.eigvalsh_tridiagonal(np.array(alphas), np.array(betas),
                                                     select="i", select_range=(k - 1, k - 1))[0])
                if beta <= 1e-14 * abs(alpha) or abs(new - top) <= 1e-6 * abs(new):
                    top = new
                    break
                top = new
            betas.append(beta)
            q_prev, q = q, w / beta
        return top

    def restore_order(self, result):
        """Give a result of this problem's runner the model's DOF numbering back: the columns
        of ``u``, ``v``, ``a`` follow the band form's order when the model was reordered
        (``model.dof_order``); unchanged otherwise."""
        if self.order is None:
            return result
        position = np.empty(self.n, np.int64)
        position[self.order] = np.arange(self.n)
        for name in ("u", "v", "a"):
            setattr(result, name, getattr(result, name)[:, position])
        return result

    def initially_closed(self) -> np.ndarray:
        """Per pair: True where a constraint pair starts touching and not approaching
        (prescribed-force pairs: True). Raises on initial penetration."""
        closed = np.ones(self.pairs, bool)
        vscale = np.abs(self.v0).max() + 1e-300
        for j, pair in enumerate(self.contacts):
            if pair.normal is None:
                continue
            normal = self.rows[2 * j]
            pen = normal @ self.u0 - pair.gap
            if pen > self.penetration_tolerance:
                raise ValueError(f"contacts[{j}] starts penetrated by {pen:.3g} "
                                 f"(> penetration_tolerance = {self.penetration_tolerance:g})")
            # touching and neither approaching nor separating; an approaching pair closes in the
            # first step, a separating one is free
            closed[j] = pen >= -self.penetration_tolerance and abs(normal @ self.v0) <= 1e-12 * vscale
        return closed


def prepare(model, contacts, u0, v0, t_end, dt, penetration_tolerance=1e-9, save_every=None,
            t_eval=None) -> Problem:
    """Validate the common arguments of :func:`vibrocontact.integrate` and set them up.

    Checks, before anything of the run's size is allocated: the types (TypeError) and values
    (ValueError) of every argument, the length of each contact row, the size of each row
    against the model's scale (:func:`row_scales` within ``ROW_SCALE``, else refused: far
    outside it the contact would be lost to round-off), the saving options (:func:`save_plan`)
    and the memory of the run (:func:`check_run_size`)."""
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
    plan = save_plan(step_count(t_end, dt), dt, t_end, save_every, t_eval)
    prescribed = any(pair.normal is None for pair in contacts)
    nsteps = check_run_size(n, len(contacts), t_end, dt, load_columns, plan,
                            len(contacts) if prescribed else 0)

    # the band forms and the factor of M were built (and checked) with the model
    order = model.dof_order
    p = model.bandwidth
    Ms, Cs, Ks, Lm = (kernel_array(x) for x in model._band)
    if order is not None:
        model = derived(model, ("reordered",), lambda: _reordered(model))

    c = len(contacts)
    # the rows and the pairs' numbers depend on the (immutable) pairs and model alone
    kept = derived(model, ("pair arrays", *contacts),
                   lambda: pair_arrays(contacts, model, order, Lm))
    rows, kind, has_t, kf, ks, gap, wsurf, cgamma, ca, cb, cbeta = (kernel_array(x, x.dtype)
                                                                    for x in kept)

    # the grid's times only where something is tabulated on it
    tabulated = prescribed or isinstance(load, SeparableLoad) or callable(load)
    t = np.arange(nsteps + 1) * dt if tabulated else None
    fn_grid = np.zeros((nsteps + 1 if prescribed else 1, c))
    if prescribed:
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
    if order is not None:
        u0, v0 = u0[order], v0[order]
        load_vecs = load_vecs[order] if load_mode == 2 else load_vecs
        load_grid = load_grid[:, order] if load_mode == 1 else load_grid

    per_pair = PairArrays(kind, has_t, kf, ks, gap, wsurf, cgamma, ca, cb, cbeta)
    loads = GridLoads(load_mode, *(kernel_array(x) for x in (load_grid, load_vecs, load_sig,
                                                              fn_grid)))
    problem = Problem(model, contacts, *(kernel_array(x) for x in (u0, v0)), dt, nsteps,
                      rows, per_pair, loads, p,
                      Bands(Ms, Cs, Ks, Lm, bool(np.any(Cs))), penetration_tolerance, order, plan)
    problem.initially_closed()  # raises on initial penetration
    return problem


def pair_arrays(contacts: list, model: Model, order: np.ndarray | None,
                Lm: np.ndarray) -> tuple[np.ndarray, ...]:
    """The contact rows ``(2c, n)`` in the model's band order (``order``; ``model`` is in it)
    and the pairs' numbers, one per pair: ``kind, has_t, kf, ks, gap, wsurf, cgamma, ca, cb,
    cbeta`` (see :class:`~vibrocontact.records.PairArrays`). ValueError for a row of the wrong
    length or of a size outside ``ROW_SCALE`` in the model's units (:func:`row_scales`, with
    ``Lm`` the factor of M)."""
    n, c = model.n, len(contacts)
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
                rows[2 * j + k] = r if order is None else r[order]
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
    return rows, kind, has_t, kf, ks, gap, wsurf, cgamma, ca, cb, cbeta


def _reordered(model: Model) -> Model:
    """The model in its ``dof_order`` (band form shared, nothing re-checked): what the runners
    work with; :meth:`Problem.restore_order` maps their results back."""
    order = model.dof_order
    out = object.__new__(Model)
    for name in ("M", "K", "C"):
        a = getattr(model, name)
        if sp.issparse(a):
            a = _frozen_sparse(sp.csr_array(a[order][:, order]))
        else:
            a = _frozen(np.ascontiguousarray(a[np.ix_(order, order)]))
        object.__setattr__(out, name, a)  # read-only like the model's own: it is cached
    load = model.load
    if isinstance(load, SeparableLoad):
        load = SeparableLoad(load.vectors[order], load.functions)
    elif callable(load):
        load = (lambda f: (lambda t: np.asarray(f(t), dtype=float)[order]))(load)
    for name, value in (("load", load), ("n", model.n), ("bandwidth", model.bandwidth),
                        ("dof_order", None), ("_band", model._band)):
        object.__setattr__(out, name, value)
    return out
