"""`integrate`: one entry point, methods chosen by a string, a plain result object."""
from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla

from . import _kernel
from .model import Contact, Model, SeparableLoad
from .newmark import is_unconditionally_stable, stability_limit

_STATUS = {
    0: "reached t_end",
    1: "stopped: the structure came to rest",
}


class ContactSolverError(RuntimeError):
    """The contact problem of a step could not be solved (cycling, iteration cap, singular)."""


class StabilityWarning(UserWarning):
    """The chosen GN22 parameters are only conditionally stable for this model."""


@dataclass
class Result:
    """What :func:`integrate` returns. Arrays have one row per saved time.

    Attributes
    ----------
    t : (N+1,) grid times. u, v, a : (N+1, n) displacements, velocities, accelerations.
    state : (N+1, pairs) int: 0 open, 1 stick, 2 slip (state at each time, after the step).
    slip_sign : (N+1, pairs) +1/-1: slip direction along the tangent row (where state == 2).
    normal_force : (N+1, pairs) ``F_N >= 0`` at each time (compression positive).
    tangent_force : (N+1, pairs) friction on the structure along ``+tangent`` (opposes slip).
    normal_impulse, tangent_impulse : (N+1, pairs) impulses transmitted during the step that ends
        at each time (row 0 is zero); they include the velocity jumps of impacts.
    lambda0, lambda1 : (N+1, pairs, 2) the paper's multipliers of each step, ``[..., 0]`` normal,
        ``[..., 1]`` tangential (paper convention: force on the structure ``-P^T lambda``):
        ``lambda0`` the forces at ``t + dt`` that place closed pairs exactly (position level),
        ``lambda1`` the impulses of the velocity jump (plastic impact).
    iterations : (N+1,) active-set iterations of each step.
    stats : dict with ``steps``, ``active_set_iterations``, ``wall_time`` (s), ``setup_time`` (s),
        ``us_per_step``, ``bandwidth``.
    status : 0 reached ``t_end``, 1 stopped at rest (see ``stop_at_rest``).
    message : str
    """

    t: np.ndarray
    u: np.ndarray
    v: np.ndarray
    a: np.ndarray
    state: np.ndarray
    slip_sign: np.ndarray
    normal_force: np.ndarray
    tangent_force: np.ndarray
    normal_impulse: np.ndarray
    tangent_impulse: np.ndarray
    lambda0: np.ndarray
    lambda1: np.ndarray
    iterations: np.ndarray
    stats: dict = field(default_factory=dict)
    status: int = 0
    message: str = ""


def _band(a: np.ndarray, p: int) -> np.ndarray:
    """Lower band storage S[d, j] = a[j + d, j] of a symmetric matrix with half-bandwidth p."""
    n = a.shape[0]
    S = np.zeros((p + 1, n))
    for d in range(p + 1):
        S[d, : n - d] = np.diagonal(a, -d)
    return S


def _bandwidth(*mats) -> int:
    p = 0
    for a in mats:
        i, j = np.nonzero(a)
        if i.size:
            p = max(p, int(np.abs(i - j).max()))
    return p


def _check_vector(name: str, x, n: int) -> np.ndarray:
    x = np.array(x, dtype=float).ravel() if np.ndim(x) else np.full(n, float(x))
    if x.shape != (n,):
        raise ValueError(f"{name} must have shape ({n},), got {x.shape}")
    if not np.all(np.isfinite(x)):
        raise ValueError(f"{name} has non-finite entries")
    return x


def _check_scalar(name: str, x) -> float:
    try:
        x = float(x)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {x!r}") from None
    if not math.isfinite(x):
        raise ValueError(f"{name} must be finite, got {x}")
    return x


def integrate(model: Model, contacts, u0, v0, t_end, dt, *, beta0: float = 1.0,
              beta1: float = 0.5, method: str = "constraint", stop_at_rest: float | None = None,
              rest_velocity: float | None = None, max_iterations: int = 50,
              penetration_tolerance: float = 1e-9) -> Result:
    """Integrate ``M U'' + C U' + K U = R(t)`` with contact pairs from ``t = 0`` to ``t_end``.

    The constraint method of the paper: the generalised Newmark scheme GN22 with Lagrange
    multipliers for closed normal pairs (positions placed exactly, plastic impact) and sticking
    tangent pairs, the slip-row replacement ``P_N + k_f s P_T`` for sliding pairs, and the paper's
    active-set loop (release pairs pulled by ``lambda0 < 0`` or ``S_N < 0``; slide pairs whose
    tangential impulse over the step leaves the cone ``k |S_N|``). Contact forces at each time are
    the ones consistent with the accelerations (the paper's ``lambda0 + lambda2``).

    Parameters
    ----------
    model : Model
    contacts : sequence of Contact (may be empty)
    u0, v0 : (n,) initial displacement and velocity. The initial acceleration is computed from
        the equation of motion with the contact forces that the initial state needs.
    t_end : final time (>= 0). The grid is ``t_k = k dt``, ``k = 0..ceil(t_end/dt)``.
    dt : time step (> 0).
    beta0, beta1 : GN22 parameters (``beta0 = 2 beta``, ``beta1 = gamma`` of classical Newmark).
        Default ``(1, 1/2)``: the trapezoidal rule (average acceleration), second-order accurate
        and unconditionally stable, with no numerical damping of the structure's modes; the
        contact treatment (plastic impact, acceleration-level forces) needs no numerical damping.
        Unconditionally stable iff ``beta0 >= beta1 >= 1/2``; otherwise a
        :class:`StabilityWarning` gives the limit ``omega_max dt <= sqrt(2/(beta1 - beta0))``.
    method : ``"constraint"`` (the paper's method; the only one in this version).
    stop_at_rest : time after which the run stops once the structure is at rest (all velocities
        below ``rest_velocity`` for three steps and no pair slipping).
    rest_velocity : velocity threshold for ``stop_at_rest`` (default ``1e-6`` of the peak speed).
    max_iterations : cap of active-set iterations per step.
    penetration_tolerance : allowed initial penetration ``n @ u0 - gap`` (length units).

    Returns
    -------
    Result
    """
    t_setup = time.perf_counter()
    if method != "constraint":
        raise ValueError(f"unknown method {method!r}; available: 'constraint'")
    if not isinstance(model, Model):
        raise ValueError("model must be a vibrocontact.Model")
    if isinstance(contacts, Contact):
        contacts = [contacts]
    contacts = list(contacts)
    for j, pair in enumerate(contacts):
        if not isinstance(pair, Contact):
            raise ValueError(f"contacts[{j}] is not a vibrocontact.Contact")
    n = model.n
    u0 = _check_vector("u0", u0, n)
    v0 = _check_vector("v0", v0, n)
    dt = _check_scalar("dt", dt)
    t_end = _check_scalar("t_end", t_end)
    beta0 = _check_scalar("beta0", beta0)
    beta1 = _check_scalar("beta1", beta1)
    if dt <= 0:
        raise ValueError(f"dt must be > 0, got {dt}")
    if t_end < 0:
        raise ValueError(f"t_end must be >= 0, got {t_end}")
    if int(max_iterations) < 1:
        raise ValueError("max_iterations must be >= 1")
    if beta1 < 0.5:
        raise ValueError(f"beta1 = {beta1} < 1/2 amplifies every mode (GN22 needs beta1 >= 1/2)")
    if beta0 < 0:
        raise ValueError(f"beta0 must be >= 0, got {beta0}")
    has_normal = any(p.normal is not None for p in contacts)
    if beta0 == 0 and has_normal:
        raise ValueError("beta0 = 0 (explicit) cannot place closed normal pairs at t + dt; "
                         "use beta0 > 0")
    if not is_unconditionally_stable(beta0, beta1):
        limit = stability_limit(beta0, beta1)
        w_max = float(np.sqrt(max(sla.eigh(model.K, model.M, eigvals_only=True)[-1], 0.0)))
        where = "within" if w_max * dt <= limit else "BEYOND"
        warnings.warn(
            f"GN22 with beta0={beta0:g}, beta1={beta1:g} is only conditionally stable: "
            f"omega_max*dt <= {limit:.4g}, i.e. dt <= {limit / w_max if w_max > 0 else math.inf:.4g} "
            f"for this model (omega_max = {w_max:.4g}); dt = {dt:.4g} is {where} the limit",
            StabilityWarning, stacklevel=2)

    c = len(contacts)
    rows = np.zeros((2 * c, n))
    kind = np.zeros(c, np.int64)
    has_t = np.zeros(c, np.bool_)
    kf = np.zeros(c)
    ks = np.zeros(c)
    gap = np.zeros(c)
    wsurf = np.zeros(c)
    cgamma, ca, cb, cbeta = (np.zeros(c) for _ in range(4))
    for j, pair in enumerate(contacts):
        cgamma[j] = pair.friction_gamma
        ca[j], cb[j], cbeta[j] = pair.friction_curve
        for name, r, k in (("normal", pair.normal, 0), ("tangent", pair.tangent, 1)):
            if r is not None:
                if r.size != n:
                    raise ValueError(f"contacts[{j}].{name} has length {r.size}, "
                                     f"the model has {n} DOFs")
                rows[2 * j + k] = r
        kind[j] = _kernel.NORMAL if pair.normal is not None else _kernel.PRESCRIBED
        has_t[j] = pair.tangent is not None
        kf[j], ks[j] = pair.friction, pair.static_friction
        gap[j], wsurf[j] = pair.gap, pair.surface_velocity

    nsteps = int(math.ceil(t_end / dt - 1e-9)) if t_end > 0 else 0
    t = np.arange(nsteps + 1) * dt
    fn_grid = np.zeros((nsteps + 1, c))
    for j, pair in enumerate(contacts):
        fn_grid[:, j] = pair.normal_force_on(t)

    load = model.load
    load_grid = np.zeros((1, n))
    load_vecs = np.zeros((n, 1))
    load_sig = np.zeros((1, 1))
    load_mode = 0
    if isinstance(load, SeparableLoad):
        load_vecs, load_sig, load_mode = load.vectors, load.signals(t), 2
    elif callable(load):
        load_grid = np.empty((nsteps + 1, n))
        for k, tk in enumerate(t):
            load_grid[k] = _check_vector(f"load({tk:g})", load(tk), n)
        load_mode = 1

    # banded matrices and factorisations, once per dt
    M, C, K = model.M, model.C, model.K
    has_damping = bool(np.any(C))
    p = _bandwidth(M, C, K)
    b0, b1 = 0.5 * beta0 * dt * dt, beta1 * dt
    A_eff = M + b1 * C + b0 * K
    try:
        Lfac = sla.cholesky_banded(_band(A_eff, p), lower=True)
    except np.linalg.LinAlgError:
        raise ValueError("the step matrix M + b1 C + b0 K is not positive definite "
                         "(K strongly indefinite for this dt?)") from None
    Lm = sla.cholesky_banded(_band(M, p), lower=True)
    Ms, Cs, Ks = _band(M, p), _band(C, p), _band(K, p)
    if c:
        Y = sla.cho_solve_banded((Lfac, True), rows.T)
        Z = sla.cho_solve_banded((Lm, True), rows.T)
        CZ = sla.cho_solve_banded((Lm, True), C @ Z)
    else:
        Y = Z = CZ = np.zeros((n, 0))
    Y, Z, CZ = (np.ascontiguousarray(x) for x in (Y, Z, CZ))
    DA, DM, DCZ = rows @ Y, rows @ Z, rows @ CZ

    # initial state: consistent accelerations and contact forces
    R0 = np.zeros(n)
    if load_mode == 1:
        R0 = load_grid[0]
    elif load_mode == 2:
        R0 = load_vecs @ load_sig[0]
    a_free = sla.cho_solve_banded((Lm, True), R0 - C @ v0 - K @ u0)
    st_v = np.zeros(c, np.int64)
    vslip = np.zeros(c)
    tol_v = np.zeros(c)
    for j, pair in enumerate(contacts):
        if pair.normal is not None:
            pen = pair.normal @ u0 - pair.gap
            if pen > penetration_tolerance:
                raise ValueError(f"contacts[{j}] starts penetrated by {pen:.3g} "
                                 f"(> penetration_tolerance = {penetration_tolerance:g})")
            vn = pair.normal @ v0
            closed = pen >= -penetration_tolerance and vn <= 1e-12 * (np.abs(v0).max() + 1e-300)
            st_v[j] = _kernel.STICK if closed else _kernel.OPEN
        else:
            st_v[j] = _kernel.STICK
        if pair.tangent is not None:
            vslip[j] = pair.tangent @ v0 - pair.surface_velocity
            tol_v[j] = 1e-10 * (abs(pair.surface_velocity) + abs(pair.tangent @ v0) + 1e-300)
    st0 = np.zeros(c, np.int64)
    sg0 = np.ones(c)
    g2_0 = np.zeros(2 * c)
    if c:
        kfe0 = np.array([_kernel.sliding_coefficient(kf[j], cgamma[j], ca[j], cb[j], cbeta[j],
                                                     vslip[j]) for j in range(c)])
        na = _kernel.acceleration_level(DM, st_v, vslip, kind, kfe0, ks, has_t, fn_grid[0],
                                        rows @ a_free, tol_v, int(max_iterations), st0, sg0, g2_0)
        if na < 0:
            raise ContactSolverError("the initial contact forces could not be found "
                                     "(redundant or inconsistent constraints at t = 0)")
    a0 = a_free - Z @ g2_0

    N1 = nsteps + 1
    U, V, A = np.zeros((N1, n)), np.zeros((N1, n)), np.zeros((N1, n))
    ST = np.zeros((N1, c), np.int64)
    SG = np.ones((N1, c))
    FN, FT, SN, STI = (np.zeros((N1, c)) for _ in range(4))
    L0, L1 = np.zeros((N1, 2 * c)), np.zeros((N1, 2 * c))
    ITERS = np.zeros(N1, np.int64)
    rest_from = math.inf if stop_at_rest is None else _check_scalar("stop_at_rest", stop_at_rest)
    rest_tol = -1.0 if rest_velocity is None else _check_scalar("rest_velocity", rest_velocity)
    setup_time = time.perf_counter() - t_setup

    t_run = time.perf_counter()
    status, last, culprit = _kernel.run(
        Lfac, Lm, Ms, Cs, Ks, has_damping, rows, Y, Z, CZ, DA, DM, DCZ,
        kind, has_t, kf, ks, gap, wsurf, cgamma, ca, cb, cbeta, fn_grid, load_grid, load_vecs,
        load_sig, load_mode, dt, beta0, beta1, u0, v0, a0, g2_0, st0, sg0, rest_from, rest_tol, int(max_iterations),
        U, V, A, ST, SG, FN, FT, SN, STI, L0, L1, ITERS)
    wall = time.perf_counter() - t_run
    if status >= 2:
        where = f"step {last} (t = {last * dt:.6g})"
        who = f", pair {culprit}" if culprit >= 0 else ""
        if status == 2:
            raise ContactSolverError(f"active-set loop cycled at {where}{who}: the stick/slip or "
                                     "open/closed decision alternates; try a smaller dt")
        if status == 3:
            raise ContactSolverError(f"active-set loop hit max_iterations = {max_iterations} at "
                                     f"{where}{who}")
        if status == 4:
            raise ContactSolverError(f"singular, inconsistent constraint system at {where}: "
                                     "contradictory constraints")
        raise FloatingPointError(f"the solution became non-finite at {where}")
    sl = slice(0, last + 1)
    res = Result(
        t=t[sl], u=U[sl], v=V[sl], a=A[sl], state=ST[sl], slip_sign=SG[sl],
        normal_force=FN[sl], tangent_force=FT[sl], normal_impulse=SN[sl],
        tangent_impulse=STI[sl], lambda0=L0[sl].reshape(last + 1, c, 2), lambda1=L1[sl].reshape(last + 1, c, 2),
        iterations=ITERS[sl], status=int(status), message=_STATUS[int(status)])
    res.stats = dict(steps=int(last), active_set_iterations=int(ITERS[sl].sum()),
                     wall_time=wall, setup_time=setup_time,
                     us_per_step=1e6 * wall / max(last, 1), bandwidth=p)
    return res
