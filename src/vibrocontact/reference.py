"""Reference solutions for the work-precision study: families 6 and 7 of the speed chapter.

* :func:`solve_ivp_regularised` (family 6): the arctan-regularised friction law (3') written as a
  smooth first-order ODE and handed to :func:`scipy.integrate.solve_ivp` (Radau, BDF, LSODA or any
  other of its methods). Normal constraint rows become a penalty spring-dashpot.
* :func:`event_driven` (family 7): an event-driven integration of the *same* semi-discrete
  model as :func:`vibrocontact.integrate`, with exact switching: between events the motion in a
  fixed contact mode (open / closed, stick / slip+-) is a smooth ODE with Lagrange multipliers
  at acceleration level, integrated by ``solve_ivp`` at tight tolerances; the events (slip
  velocity through zero, holding force reaching the cone, gap closing, normal force vanishing)
  are located by root finding on the dense output, and impacts are the paper's perfectly
  plastic impulses with Coulomb friction over the whole impulse. Feasible for small models
  (a few tens of DOFs, a few pairs); it is the reference the time-stepping families are
  measured against.
* :func:`richardson`: Richardson extrapolation of a quantity computed with decreasing steps,
  where no event-driven reference is feasible.

Both solvers take the same :class:`~vibrocontact.Model` and :class:`~vibrocontact.Contact`
objects and return a :class:`ReferenceResult`, a :class:`vibrocontact.Result` with the same field
names (``t, u, v, a, state, slip_sign, normal_force, tangent_force, normal_impulse,
tangent_impulse``; ``lambda0``/``lambda1`` are NaN: they have no meaning here) plus the list of
``events``. Sign conventions are those of :mod:`vibrocontact.model`.
"""
from __future__ import annotations

import itertools
import math
import numbers
import time
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np
import scipy.linalg as sla
from scipy.integrate import solve_ivp

from .contact_laws import (arctan_shape_slopes, arctan_shapes, penalty_normal_forces,
                           sliding_coefficient, sliding_coefficient_slopes, sliding_coefficients)
from .contact_states import OPEN, SLIP, STICK
from .model import Contact, Model
from .problem import check_vector
from .result import Result


@dataclass
class ReferenceResult(Result):
    """A :class:`vibrocontact.Result` from a reference solver, plus its switching events.

    ``events``: list of dicts ``{"t", "pair", "kind", "state_before", "state_after"}`` with
    ``kind`` one of ``"impact"``, ``"release"``, ``"breakaway"``, ``"stop"`` (slip velocity
    reached zero and the pair sticks), ``"reversal"`` (slip velocity through zero, the pair slips
    on the other way). ``watch``: for each name of the ``watch`` argument of
    :func:`event_driven`, the list of ``(t, u, v)`` where the watched function crossed zero.
    """

    events: list = field(default_factory=list)
    watch: dict = field(default_factory=dict)


# --------------------------------------------------------------------------- common set-up


class _Pairs:
    """Rows and coefficients of the contact pairs, and callables for loads and prescribed F_N."""

    def __init__(self, model: Model, contacts: Sequence[Contact]):
        if not isinstance(model, Model):
            raise ValueError("model must be a vibrocontact.Model")
        if isinstance(contacts, Contact):
            contacts = [contacts]
        self.contacts = list(contacts)
        for j, pair in enumerate(self.contacts):
            if not isinstance(pair, Contact):
                raise ValueError(f"contacts[{j}] is not a vibrocontact.Contact")
        n = model.n
        c = len(self.contacts)
        self.model, self.n, self.c = model, n, c
        self.M, self.C, self.K = model.M, model.C, model.K
        self.normal = np.zeros((c, n))
        self.tangent = np.zeros((c, n))
        self.is_normal = np.zeros(c, bool)
        # a tangent row with k_f > 0 (prepare()'s has_t is "has a tangent row", friction or not)
        self.has_friction = np.zeros(c, bool)
        self.kf, self.ks, self.gap, self.wsurf = (np.zeros(c) for _ in range(4))
        self.gamma, self.ca, self.cb, self.cbeta = (np.zeros(c) for _ in range(4))
        self._fn = []
        for j, p in enumerate(self.contacts):
            for name, r in (("normal", p.normal), ("tangent", p.tangent)):
                if r is not None and r.size != n:
                    raise ValueError(f"contacts[{j}].{name} has length {r.size}, "
                                     f"the model has {n} DOFs")
            if p.normal is not None:
                self.normal[j] = p.normal
                self.is_normal[j] = True
            if p.tangent is not None:
                self.tangent[j] = p.tangent
                self.has_friction[j] = p.friction > 0
            self.kf[j], self.ks[j] = p.friction, p.static_friction
            self.gap[j], self.wsurf[j] = p.gap, p.surface_velocity
            self.gamma[j] = p.friction_gamma
            self.ca[j], self.cb[j], self.cbeta[j] = p.friction_curve
            fn = p.normal_force
            if fn is None:
                self._fn.append(None)
            elif isinstance(fn, numbers.Real):
                self._fn.append(float(fn))
            elif callable(fn):
                self._fn.append(fn)
            else:
                raise ValueError(f"contacts[{j}].normal_force: a reference solver needs a "
                                 "constant or a callable F_N(t), not an array on a time grid")
        load = model.load
        self._load = load

    def load(self, t: float) -> np.ndarray:
        """External force R(t) [force]."""
        if self._load is None:
            return np.zeros(self.n)
        return np.asarray(self._load(t), dtype=float).reshape(self.n)

    def prescribed_fn(self, t: float) -> np.ndarray:
        """Prescribed F_N(t) of each pair (0 for a constraint pair) [force]."""
        out = np.zeros(self.c)
        for j, f in enumerate(self._fn):
            if f is None:
                continue
            out[j] = f if isinstance(f, float) else float(np.asarray(f(t), dtype=float))
        return out

    def kinetic_coefficient(self, j: int, slip_velocity: float) -> float:
        """Sliding coefficient with the continuous part (20): ``k_f (1 + gamma (...))``."""
        return sliding_coefficient(self.kf[j], self.gamma[j], self.ca[j], self.cb[j],
                                   self.cbeta[j], float(slip_velocity))


def _check_positive(name, value):
    value = float(value)
    if not (value > 0 and math.isfinite(value)):
        raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
    return value


def _impulses(t, force):
    """Impulse of the interval ending at each time (trapezoidal rule; row 0 is zero)."""
    out = np.zeros_like(force)
    if t.size > 1:
        out[1:] = 0.5 * (force[1:] + force[:-1]) * np.diff(t)[:, None]
    return out


# --------------------------------------------------------------------------- family 6


def default_penalty(model: Model, contacts: Sequence[Contact], factor: float = 1e3):
    """Default penalty stiffness of each normal row [force/length] and its modal mass [mass].

    ``k_p = factor * omega_max^2 * m_eff`` with ``omega_max`` the model's highest natural
    frequency and ``m_eff = 1/(n M^-1 n)`` the mass the row sees: the contact spring is
    ``factor`` times stiffer than the stiffest mode, so it penetrates little, and the penalty
    oscillator's period is ``1/sqrt(factor)`` of the shortest one (a stiff ODE: Radau/BDF).
    Returns ``(k_p, m_eff)`` arrays (0 for prescribed-force pairs).
    """
    pairs = _Pairs(model, contacts)
    w2 = float(max(sla.eigh(model.K, model.M, eigvals_only=True)[-1], 0.0))
    Minv = np.linalg.inv(model.M)
    kp, meff = np.zeros(pairs.c), np.zeros(pairs.c)
    for j in range(pairs.c):
        if pairs.is_normal[j]:
            meff[j] = 1.0 / float(pairs.normal[j] @ Minv @ pairs.normal[j])
            kp[j] = factor * max(w2, 1.0 / meff[j]) * meff[j]
    return kp, meff


def _regularised_ode(P: _Pairs, alpha: float, kp: np.ndarray, cp: np.ndarray):
    """``(rhs, jac, forces)`` of the regularised first-order ODE, vectorised over the pairs.

    Everything constant is premultiplied once: ``J0 = [[0, I], [-M^-1 K, -M^-1 C]]`` (the
    constant part of the Jacobian), ``M^-1 n_j``, ``M^-1 tau_j`` and ``M^-1`` times each shape
    of a :class:`~vibrocontact.SeparableLoad`; a right-hand side is then one matrix-vector
    product plus the contact terms, with no Python loop over pairs or DOFs.
    ``forces(t, U, V)`` takes columns of states (``U``, ``V`` of shape ``(n, k)``) and returns
    ``(F_N, F_T, slip velocity, penalty active, dF_T/d(slip velocity), F_T/F_N, sliding
    coefficient)``, each ``(c, k)``.
    """
    from .model import SeparableLoad

    n, c = P.n, P.c
    Minv = np.linalg.inv(P.M)
    J0 = np.zeros((2 * n, 2 * n))
    J0[:n, n:] = np.eye(n)
    J0[n:, :n] = -Minv @ P.K
    J0[n:, n:] = -Minv @ P.C
    Nr, Tr = P.normal, P.tangent
    MinvN, MinvT = Minv @ Nr.T, Minv @ Tr.T            # (n, c)
    is_normal, has_friction = P.is_normal[:, None], P.has_friction[:, None]
    gap, wsurf = P.gap[:, None], P.wsurf[:, None]
    kf, gamma = P.kf[:, None], P.gamma[:, None]
    ca, cb, cbeta = P.ca[:, None], P.cb[:, None], P.cbeta[:, None]
    any_gamma = bool(np.any(P.gamma != 0.0))
    kp_, cp_ = kp[:, None], cp[:, None]
    fn_const = np.array([f if isinstance(f, float) else 0.0 for f in P._fn])[:, None] \
        if c else np.zeros((0, 1))
    fn_calls = [(j, f) for j, f in enumerate(P._fn) if callable(f)]
    load = P._load
    if isinstance(load, SeparableLoad):
        shapes, functions = Minv @ load.vectors, load.functions

        def acc_load(t):
            tt = np.array([t])
            return shapes @ np.array([np.broadcast_to(np.asarray(f(tt), dtype=float), (1,))[0]
                                      for f in functions])
    elif load is None:
        def acc_load(t):
            return 0.0
    else:
        def acc_load(t):
            return Minv @ np.asarray(load(t), dtype=float).reshape(n)

    def forces(t, U, V):
        k = U.shape[1]
        fn = np.repeat(fn_const, k, axis=1)
        for j, f in fn_calls:
            fn[j] = np.asarray(f(t), dtype=float)
        g = Nr @ U - gap
        push = penalty_normal_forces(kp_, cp_, g, Nr @ V)
        active = is_normal & (push > 0)
        fn = np.where(is_normal, push, fn)
        vs = Tr @ V - wsurf
        at = arctan_shapes(alpha, vs)
        if any_gamma:
            kfe = sliding_coefficients(kf, gamma, ca, cb, cbeta, vs)
            dkfe = sliding_coefficient_slopes(kf, gamma, ca, cb, cbeta, vs) * np.sign(vs)
        else:
            kfe, dkfe = np.broadcast_to(kf, vs.shape), 0.0
        shape = np.where(has_friction, -kfe * at, 0.0)       # F_T / F_N
        ft = shape * fn
        dft_dvs = np.where(has_friction, -fn * (dkfe * at + kfe * arctan_shape_slopes(alpha, vs)),
                           0.0)
        return fn, ft, vs, active, dft_dvs, shape, kfe

    # the right-hand side proper: the fewest numpy calls for the common cases (each costs
    # about a microsecond, as much as the arithmetic at this size)
    rows = np.zeros((3 * c, 2 * n))                 # [g + gap; n @ v; tau @ v] = rows @ y
    rows[:c, :n], rows[c:2 * c, n:], rows[2 * c:, n:] = Nr, Nr, Tr
    back = np.hstack([MinvT, -MinvN])               # M^-1 (tau F_T - n F_N)
    gap1, wsurf1, kp1, cp1 = P.gap, P.wsurf, kp, cp
    normal1 = P.is_normal
    any_normal, any_friction = bool(normal1.any()), bool(P.has_friction.any())
    fric1 = np.where(P.has_friction, -P.kf, 0.0)  # F_T = fric1 F_N arctan_shape(alpha vs), gamma 0
    fn_const1 = fn_const[:, 0].copy() if c else np.zeros(0)
    load_kind = "separable" if isinstance(load, SeparableLoad) else ("none" if load is None
                                                                     else "callable")

    def rhs(t, y):
        dy = J0 @ y
        if load_kind == "separable":
            dy[n:] += shapes @ np.array([float(f(t)) for f in functions])
        elif load_kind == "callable":
            dy[n:] += acc_load(t)
        if c:
            r = rows @ y
            fn = fn_const1
            if fn_calls:
                fn = fn.copy()
                for j, f in fn_calls:
                    fn[j] = float(f(t))
            if any_normal:
                g = r[:c] - gap1
                fn = np.where(normal1, penalty_normal_forces(kp1, cp1, g, r[c:2 * c]), fn)
            if any_friction:
                if any_gamma:
                    ft = forces(t, y[:n, None], y[n:, None])[1][:, 0]
                else:
                    ft = fric1 * fn * arctan_shapes(alpha, r[2 * c:] - wsurf1)
                dy[n:] += back @ np.concatenate((ft, fn))
            else:
                dy[n:] -= MinvN @ fn
        return dy

    def jac(t, y):
        if not c:
            return J0
        fn, ft, vs, active, dft_dvs, shape, _ = forces(t, y[:n, None], y[n:, None])
        a_u = np.where(active[:, 0], kp, 0.0)      # dF_N/d(n @ u) of each pair
        a_v = np.where(active[:, 0], cp, 0.0)      # dF_N/d(n @ v)
        s = shape[:, 0]
        J = J0.copy()
        # M^-1 (-n^T dF_N + tau^T dF_T), dF_T = shape dF_N + dF_T/dvs tau dv
        J[n:, :n] += (MinvT * (s * a_u) - MinvN * a_u) @ Nr
        J[n:, n:] += (MinvT * (s * a_v) - MinvN * a_v) @ Nr + (MinvT * dft_dvs[:, 0]) @ Tr
        return J

    return rhs, jac, forces, acc_load


def solve_ivp_regularised(model: Model, contacts: Sequence[Contact], u0, v0, t_end: float, *,
                          alpha: float, method: str = "Radau", rtol: float = 1e-6,
                          atol=1e-9, t_eval=None, penalty_stiffness=None,
                          penalty_damping_ratio: float = 1.0, stick_fraction: float = 0.9,
                          max_step: float = math.inf, first_step=None,
                          jacobian: bool = True) -> ReferenceResult:
    """Family 6: the regularised friction law (3') as an ODE for :func:`scipy.integrate.solve_ivp`.

    The state ``y = [u, v]`` obeys ``u' = v``, ``M v' = R(t) - C v - K u + sum_j (-n_j F_Nj +
    tau_j F_Tj)`` with the friction (3')

        ``F_T = -k_f F_N (2/pi) arctan(alpha (tau @ v - surface_velocity))``

    (times the continuous part (20) when ``friction_gamma > 0``). Prescribed-force pairs use their
    ``F_N(t)``. A normal row ``n @ u <= gap`` becomes a penalty spring-dashpot
    ``F_N = max(0, k_p g + c_p n @ v)`` while the penetration ``g = n @ u - gap > 0`` (else 0),
    with ``k_p`` from :func:`default_penalty` unless ``penalty_stiffness`` [force/length] is given
    and ``c_p = 2 zeta sqrt(k_p m_eff)``, ``zeta = penalty_damping_ratio`` (1: critically damped,
    the closest a penalty gets to the plastic impact; its restitution is not exactly zero).

    The right-hand side is lean and vectorised (see :func:`_regularised_ode`: one product with
    the constant matrix ``[[0, I], [-M^-1 K, -M^-1 C]]`` plus the contact terms) and the
    implicit methods (Radau, BDF, LSODA) get the analytic Jacobian: that matrix plus a rank-one
    term per contact row. It is dense: ``M^-1`` of a consistent mass matrix is full, so the
    first-order system has no band to exploit (at a few tens of DOFs a dense LU costs
    microseconds).

    Parameters
    ----------
    alpha : regularisation slope [1/velocity] of (3'); larger is closer to Coulomb and stiffer.
    method, rtol, atol, max_step, first_step : passed to ``solve_ivp`` (``atol`` a scalar or one
        value per state ``[u, v]``).
    jacobian : give the implicit methods the analytic Jacobian (default); False lets them
        difference the right-hand side, as a user who passes no ``jac`` gets.
    t_eval : output times (default: the solver's own steps).
    stick_fraction : the regularised law has no true stick; ``state`` reports 1 (stick) where
        ``|F_T| <= stick_fraction * k_f F_N``, i.e. ``|alpha v| <= tan(pi stick_fraction/2)``.

    Returns
    -------
    ReferenceResult with ``stats``: ``method`` ("solve_ivp:<method>"), ``nfev``, ``njev``,
    ``nlu``, ``steps``, ``wall_time`` (s, the ``solve_ivp`` call only), ``alpha``, ``rtol``,
    ``atol``, ``jacobian``, ``penalty_stiffness``; ``status`` 0 on success (``solve_ivp``'s
    failures raise ``RuntimeError`` with its message).
    """
    alpha = _check_positive("alpha", alpha)
    t_end = float(t_end)
    if not t_end > 0:
        raise ValueError(f"t_end must be > 0, got {t_end!r}")
    P = _Pairs(model, contacts)
    n, c = P.n, P.c
    u0, v0 = check_vector("u0", u0, n), check_vector("v0", v0, n)
    if not 0 < stick_fraction < 1:
        raise ValueError(f"stick_fraction must lie in (0, 1), got {stick_fraction!r}")
    kp_default, meff = default_penalty(model, P.contacts) if c else (np.zeros(0), np.zeros(0))
    if penalty_stiffness is None:
        kp = kp_default
    else:
        kp = np.where(P.is_normal, np.broadcast_to(np.asarray(penalty_stiffness, float), (c,)), 0.0)
    cp = 2.0 * penalty_damping_ratio * np.sqrt(kp * meff)
    rhs, jac, forces, acc_load = _regularised_ode(P, alpha, kp, cp)

    kwargs = dict(method=method, rtol=rtol, atol=atol, max_step=max_step)
    if first_step is not None:
        kwargs["first_step"] = first_step
    if jacobian and method in ("Radau", "BDF", "LSODA"):
        kwargs["jac"] = jac
    if t_eval is not None:
        kwargs["t_eval"] = np.asarray(t_eval, dtype=float)
    start = time.perf_counter()
    sol = solve_ivp(rhs, (0.0, t_end), np.concatenate([u0, v0]), **kwargs)
    wall = time.perf_counter() - start
    if sol.status < 0:
        raise RuntimeError(f"solve_ivp ({method}) failed: {sol.message}")
    t = sol.t
    U, V = sol.y[:n], sol.y[n:]
    FN, FT = np.zeros((t.size, c)), np.zeros((t.size, c))
    ST, SG = np.zeros((t.size, c), np.int64), np.ones((t.size, c))
    A = np.empty((t.size, n))
    for k in range(t.size):
        A[k] = rhs(t[k], sol.y[:, k])[n:]
    if c:
        cap = np.zeros((t.size, c))
        # a prescribed F_N(t) is a scalar callable: one time at a time; else all at once
        chunks = [slice(k, k + 1) for k in range(t.size)] if any(callable(f) for f in P._fn) \
            else [slice(0, t.size)]
        for sl in chunks:
            fn, ft, vs, *_, kfe = forces(float(t[sl][0]), U[:, sl], V[:, sl])
            FN[sl], FT[sl], cap[sl] = fn.T, ft.T, (kfe * fn).T
            SG[sl] = np.where(vs.T >= 0, 1.0, -1.0)
        ST = np.where(FN <= 0, OPEN, np.where(np.abs(FT) <= stick_fraction * cap + 1e-300,
                                              STICK, SLIP)).astype(np.int64)
    nan = np.full((t.size, c, 2), np.nan)
    res = ReferenceResult(t=t, u=U.T.copy(), v=V.T.copy(), a=A, state=ST, slip_sign=SG,
                          normal_force=FN, tangent_force=FT, normal_impulse=_impulses(t, FN),
                          tangent_impulse=_impulses(t, FT), lambda0=nan, lambda1=nan.copy(),
                          iterations=np.zeros(t.size, np.int64), status=0, message=sol.message)
    res.stats = dict(method=f"solve_ivp:{method}", nfev=int(sol.nfev), njev=int(sol.njev),
                     nlu=int(sol.nlu), steps=int(t.size - 1) if t_eval is None else None,
                     wall_time=wall, alpha=alpha, rtol=rtol,
                     atol=np.asarray(atol, float).tolist(), jacobian=bool(jacobian),
                     penalty_stiffness=kp.tolist())
    return res


# --------------------------------------------------------------------------- family 7


class _Modes:
    """Accelerations and contact forces of one contact mode (the smooth piece between events)."""

    def __init__(self, P: _Pairs):
        self.P = P
        self._cache = {}

    def _matrix(self, state, sign, kfe):
        """KKT matrix ``[[M, -B], [G, 0]]`` and the multiplier bookkeeping of a mode."""
        P = self.P
        cols, rows, what = [], [], []
        for j in range(P.c):
            if P.is_normal[j] and state[j] != OPEN:
                col = -P.normal[j].copy()
                if state[j] == SLIP and P.has_friction[j]:
                    col -= sign[j] * kfe[j] * P.tangent[j]  # F_T = -s k_f F_N
                cols.append(col)
                rows.append(P.normal[j])
                what.append((j, 0))
            if state[j] == STICK and P.has_friction[j]:
                cols.append(P.tangent[j].copy())
                rows.append(P.tangent[j])
                what.append((j, 1))
        m = len(cols)
        n = P.n
        A = np.zeros((n + m, n + m))
        A[:n, :n] = P.M
        if m:
            A[:n, n:] = -np.array(cols).T
            A[n:, :n] = np.array(rows)
        return sla.lu_factor(A), what

    def solve(self, t, u, v, state, sign, fn_prescribed=None):
        """``(a, F_N, F_T, vslip)`` in the mode ``(state, sign)`` at ``(t, u, v)``.

        Closed normal pairs keep ``n @ a = 0``; sticking pairs ``tau @ a = 0``; slipping pairs
        carry ``F_T = -s k_f F_N`` (``k_f`` with the continuous part (20) at the current slip
        speed)."""
        P = self.P
        c, n = P.c, P.n
        vs = P.tangent @ v - P.wsurf
        kfe = np.array([P.kinetic_coefficient(j, vs[j]) for j in range(c)])
        fnp = P.prescribed_fn(t) if fn_prescribed is None else fn_prescribed
        f = P.load(t) - P.C @ v - P.K @ u
        FN = np.where(P.is_normal, 0.0, fnp)
        FT = np.zeros(c)
        for j in range(c):
            if not P.is_normal[j] and state[j] == SLIP and P.has_friction[j]:
                FT[j] = -sign[j] * kfe[j] * fnp[j]
                f = f + P.tangent[j] * FT[j]
        depends_on_v = any(P.is_normal[j] and state[j] == SLIP and P.gamma[j] > 0
                           for j in range(c))
        key = (tuple(state), tuple(sign))
        if depends_on_v:
            lu, what = self._matrix(state, sign, kfe)
        else:
            if key not in self._cache:
                self._cache[key] = self._matrix(state, sign, kfe)
            lu, what = self._cache[key]
        x = sla.lu_solve(lu, np.concatenate([f, np.zeros(len(what))]))
        a = x[:n]
        for i, (j, kind) in enumerate(what):
            if kind == 0:
                FN[j] = x[n + i]
                if state[j] == SLIP and P.has_friction[j]:
                    FT[j] = -sign[j] * kfe[j] * FN[j]
            else:
                FT[j] = x[n + i]
        return a, FN, FT, vs


def _impact(P: _Pairs, v_minus, closed, vs_minus, tol_v):
    """Perfectly plastic impact of the closed pairs ``closed`` (a set of indices), paper's rule.

    Every pair in ``closed`` either stays closed (``n @ v+ = 0``, normal impulse ``S_N >= 0``) or
    releases (``S_N = 0``, ``n @ v+ <= 0``); a closed pair with friction either sticks
    (``tau @ v+ = w``, ``|S_T| <= k_s S_N``) or slips (``S_T = -s k_f S_N`` with ``s`` the sign of
    the slip after the impact): friction acts over the whole impact impulse. The modes are
    enumerated (closed before open, stick before slip) and the first consistent one is taken.
    Returns ``(v_plus, {pair: (state, sign)})``.
    """
    n = P.n
    closed = sorted(closed)
    options = []
    for j in closed:
        opts = [(STICK, 1.0), (SLIP, 1.0), (SLIP, -1.0)] if P.has_friction[j] else [(SLIP, 1.0)]
        s0 = 1.0 if vs_minus[j] >= 0 else -1.0
        opts.sort(key=lambda o: (o[0] != STICK, o[1] != s0))
        options.append(opts + [(OPEN, 1.0)])
    scale = np.abs(v_minus).max() + 1e-300
    M = P.M
    for combo in itertools.product(*options):
        cols, rows, target, what = [], [], [], []
        for j, (st, s) in zip(closed, combo):
            if st == OPEN:
                continue
            col = -P.normal[j].copy()
            if st == SLIP and P.has_friction[j]:
                col -= s * P.kf[j] * P.tangent[j]
            cols.append(col)
            rows.append(P.normal[j])
            target.append(0.0)
            what.append((j, 0))
            if st == STICK:
                cols.append(P.tangent[j].copy())
                rows.append(P.tangent[j])
                target.append(P.wsurf[j])
                what.append((j, 1))
        m = len(cols)
        A = np.zeros((n + m, n + m))
        A[:n, :n] = M
        if m:
            A[:n, n:] = -np.array(cols).T
            A[n:, :n] = np.array(rows)
        try:
            x = np.linalg.solve(A, np.concatenate([M @ v_minus, target]))
        except np.linalg.LinAlgError:
            continue
        vp = x[:n]
        SN, STn = {}, {}
        for i, (j, kind) in enumerate(what):
            (SN if kind == 0 else STn)[j] = x[n + i]
        ok = True
        imp_scale = np.abs(M @ v_minus).max() + 1e-300
        for j, (st, s) in zip(closed, combo):
            if st == OPEN:
                ok &= P.normal[j] @ vp <= 1e-12 * scale
                continue
            ok &= SN[j] >= -1e-12 * imp_scale
            if st == STICK:
                ok &= abs(STn[j]) <= P.ks[j] * SN[j] + 1e-12 * imp_scale
            elif P.has_friction[j]:
                ok &= s * (P.tangent[j] @ vp - P.wsurf[j]) >= -tol_v
        if ok:
            return vp, {j: cs for j, cs in zip(closed, combo)}
    raise RuntimeError("no consistent plastic impact found (inconsistent constraints?)")


def event_driven(model: Model, contacts: Sequence[Contact], u0, v0, t_end: float, *,
                 method: str = "DOP853", rtol: float = 1e-11, atol: float | None = None,
                 t_eval=None, max_step: float = math.inf, breakpoints: Sequence[float] = (),
                 watch: dict | None = None, max_events: int = 100_000,
                 stop_at_rest: float | None = None, rest_velocity: float | None = None
                 ) -> ReferenceResult:
    """Family 7: event-driven reference with exact stick/slip/impact switching.

    The model and contact pairs are those of :func:`vibrocontact.integrate` (same semi-discrete
    problem). In a fixed mode each pair is open, closed-sticking or closed-slipping with sign
    ``s`` (prescribed-force pairs: sticking or slipping). The accelerations and the unknown
    contact forces come from the KKT system ``M a = f(t, u, v) + B lambda``, ``G a = 0`` (closed
    normal rows ``n @ a = 0``, stick rows ``tau @ a = 0``; a slipping pair's force is
    ``F_T = -s k_f F_N``, with the continuous part (20) when ``friction_gamma > 0``), integrated
    with ``solve_ivp(method, rtol, atol)``. Events, located on the dense output:

    * an open pair's gap closes (``n @ u - gap`` rises through 0): plastic impact with friction
      over the whole impulse (:func:`_impact`, the paper's rule);
    * a closed pair's normal force falls through 0: it opens;
    * a sticking pair's holding force reaches the cone (``|F_T| = k_s F_N``): breakaway, it slips
      against the force it needed (``s = -sign F_T``);
    * a slipping pair's slip velocity reaches 0: it sticks if the force needed to hold it is
      inside the cone, else it slips on in the other direction.

    After every switch all pairs are checked again (a change in one pair can change the forces of
    the others) until the mode is consistent.

    Parameters
    ----------
    method, rtol, atol, max_step : ``solve_ivp`` settings for the smooth pieces (default DOP853,
        ``rtol = 1e-11``; ``atol`` default ``rtol`` times the scale of ``u0``, ``v0``, ``t_end``).
        Use ``"Radau"`` for stiff (strongly damped) models.
    t_eval : extra output times; the output always holds every step of the solver and every event
        time (twice: before and after the switch).
    breakpoints : times where the load or ``F_N(t)`` is not smooth (the end of a burst): the
        integration restarts there instead of stepping over the kink.
    watch : optional ``{name: g(t, u, v)}``: non-terminal events; the crossings are returned in
        ``result.watch[name]`` as ``(t, u, v)`` tuples.
    max_events : cap of switching events (Zeno behaviour raises ``RuntimeError``).
    stop_at_rest, rest_velocity : after ``stop_at_rest`` the run stops when every pair sticks or
        is open and no event is pending while all speeds are below ``rest_velocity``... (checked
        at events): used to mirror ``integrate(..., stop_at_rest=...)``.

    Returns
    -------
    ReferenceResult; ``stats`` has ``nfev``, ``events``, ``segments``, ``wall_time`` (s).
    """
    t_end = float(t_end)
    if not t_end > 0:
        raise ValueError(f"t_end must be > 0, got {t_end!r}")
    P = _Pairs(model, contacts)
    n, c = P.n, P.c
    u, v = check_vector("u0", u0, n).copy(), check_vector("v0", v0, n).copy()
    modes = _Modes(P)
    watch = dict(watch or {})
    start = time.perf_counter()
    atol_vec, tol_v, tol_f, gap_tol, tol_a = _tolerances(P, u, v, t_end, rtol, atol)
    events: list = []
    t = 0.0

    def log(t, j, kind, before, after):
        events.append(dict(t=t, pair=j, kind=kind, state_before=before, state_after=after))

    state, sign, v = _initial_mode(P, modes, u, v, tol_v, tol_f, tol_a, log)

    out_t, out_y, out_state, out_sign = [], [], [], []

    def record(tt, yy, st, sg):
        out_t.append(tt)
        out_y.append(yy)
        out_state.append(np.broadcast_to(st, (np.size(tt), c)).copy())
        out_sign.append(np.broadcast_to(sg, (np.size(tt), c)).copy())

    record(np.array([t]), np.concatenate([u, v])[:, None], state, sign)
    t_eval = np.unique(np.asarray(t_eval, float)) if t_eval is not None else None
    bps = sorted(b for b in map(float, breakpoints) if 0 < b < t_end)
    watch_hits = {name: [] for name in watch}
    nfev, segments = 0, 0
    rest_from = math.inf if stop_at_rest is None else float(stop_at_rest)
    v_rest = rest_velocity
    status, message = 0, "reached t_end"

    while t < t_end:
        if len(events) > max_events:
            raise RuntimeError(f"more than max_events = {max_events} switching events by "
                               f"t = {t:.6g} (Zeno behaviour?)")
        t_stop = next((b for b in bps if b > t * (1 + 1e-15) + 1e-300), t_end)
        st, sg = state.copy(), sign.copy()
        memo = {}

        def solved(tt, y, st=st, sg=sg, memo=memo):
            key = (tt, y.tobytes())
            r = memo.get(key)
            if r is None:
                if len(memo) > 64:
                    memo.clear()
                r = modes.solve(tt, y[:n], y[n:], st, sg)
                memo[key] = r
            return r

        def rhs(tt, y):
            return np.concatenate([y[n:], solved(tt, y)[0]])

        ev_funcs, ev_info = _switching_events(P, st, sg, solved, gap_tol)
        n_switch = len(ev_funcs)
        names = list(watch)
        for name in names:
            g = watch[name]
            ev_funcs.append(lambda tt, y, g=g: float(g(tt, y[:n], y[n:])))
        for f in ev_funcs[:n_switch]:
            f.terminal = True
        teval_seg = None
        if t_eval is not None:
            teval_seg = t_eval[(t_eval > t) & (t_eval < t_stop)]
        sol = solve_ivp(rhs, (t, t_stop), np.concatenate([u, v]), method=method, rtol=rtol,
                        atol=atol_vec, events=ev_funcs or None, dense_output=True,
                        max_step=max_step)
        segments += 1
        nfev += sol.nfev
        if sol.status < 0:
            raise RuntimeError(f"solve_ivp failed at t = {t:.6g}: {sol.message}")
        t_new = float(sol.t[-1])
        y_new = sol.y[:, -1].copy()
        inner = sol.t[1:-1]
        if teval_seg is not None and teval_seg.size:
            teval_seg = teval_seg[teval_seg < t_new]
            inner = np.union1d(inner, teval_seg)
        if inner.size:
            record(inner, sol.sol(inner), st, sg)
        record(np.array([t_new]), y_new[:, None], st, sg)
        for k, name in enumerate(names):
            for tw, yw in zip(sol.t_events[n_switch + k], sol.y_events[n_switch + k]):
                watch_hits[name].append((float(tw), yw[:n].copy(), yw[n:].copy()))
        t = t_new
        u, v = y_new[:n].copy(), y_new[n:].copy()
        fired = [i for i in range(n_switch) if sol.t_events[i].size]
        if sol.status == 1 and fired:
            # simultaneous events: handle every one found at this instant
            done = set()
            for i in fired:
                j, kind = ev_info[i]
                state, sign, v = _switch(P, modes, t, u, v, state, sign, j, kind, tol_f, tol_v,
                                         log)
                done.add((j, kind))
            state, sign = _settle(P, modes, t, u, v, state, sign, tol_f, tol_v, log, tol_a,
                                  done=done)
            record(np.array([t]), np.concatenate([u, v])[:, None], state, sign)
        if t >= rest_from and np.abs(v).max() <= (v_rest if v_rest is not None else 0.0) \
                and not np.any(state == SLIP):
            status, message = 1, "stopped: the structure came to rest"
            break

    res = _reference_result(P, modes, np.concatenate(out_t), np.concatenate(out_y, axis=1),
                            np.concatenate(out_state).astype(np.int64),
                            np.concatenate(out_sign), status, message, events, watch_hits)
    res.stats = dict(method=f"event-driven:{method}", nfev=int(nfev), events=len(events),
                     segments=segments, wall_time=time.perf_counter() - start, rtol=rtol)
    return res


def _tolerances(P, u, v, t_end, rtol, atol):
    """``(atol_vec, tol_v, tol_f, gap_tol, tol_a)`` of :func:`event_driven`: the absolute
    tolerance of ``solve_ivp`` and the switching tolerances (velocity, force, gap,
    acceleration), scaled from the initial state and the forces at t = 0."""
    n = P.n
    a_free = np.linalg.solve(P.M, P.load(0.0) - P.C @ v - P.K @ u)
    force_scale = max(np.abs(P.M @ a_free).max(), np.abs(P.prescribed_fn(0.0)).max(initial=0.0),
                      np.abs(P.K @ u).max(), np.abs(P.load(0.0)).max(), 1e-300)
    acc_scale = max(np.abs(a_free).max(), force_scale / np.abs(np.diag(P.M)).max(),
                    np.abs(v).max() / t_end)
    force_scale = max(force_scale, acc_scale * np.abs(np.diag(P.M)).max())
    u_scale = max(np.abs(u).max(), np.abs(v).max() * t_end, acc_scale * t_end ** 2, 1e-300)
    vscale = max(np.abs(v).max(), acc_scale * t_end, u_scale / t_end, 1e-300)
    if atol is None:
        atol_vec = rtol * np.concatenate([np.full(n, u_scale), np.full(n, vscale)])
    else:
        atol_vec = atol
    return atol_vec, 1e-9 * vscale, 1e-9 * force_scale, 1e-13 * u_scale, 1e-9 * acc_scale


def _initial_mode(P, modes, u, v, tol_v, tol_f, tol_a, log):
    """``(state, sign, v)`` at t = 0: touching pairs closed, touching and approaching pairs
    impact (``v`` after the impact), then the mode made consistent (:func:`_settle`)."""
    c = P.c
    state = np.zeros(c, np.int64)
    sign = np.ones(c)
    vs = P.tangent @ v - P.wsurf
    impacting = []
    for j in range(c):
        if P.is_normal[j]:
            g = P.normal[j] @ u - P.gap[j]
            if g > 1e-9 * max(np.abs(u).max(), 1.0):
                raise ValueError(f"contacts[{j}] starts penetrated by {g:.3g}")
            if g >= -1e-12 * max(np.abs(u).max(), 1.0):
                if P.normal[j] @ v > tol_v:
                    impacting.append(j)
                else:
                    state[j] = STICK
        else:
            state[j] = STICK
        if state[j] != OPEN and P.has_friction[j] and abs(vs[j]) > tol_v:
            state[j], sign[j] = SLIP, (1.0 if vs[j] > 0 else -1.0)
        if state[j] != OPEN and not P.has_friction[j]:
            state[j] = SLIP
    if impacting:
        v = _apply_impact(P, 0.0, v, state, sign, impacting, tol_v, log)
    state, sign = _settle(P, modes, 0.0, u, v, state, sign, tol_f, tol_v, log, tol_a)
    return state, sign, v


def _switching_events(P, st, sg, solved, gap_tol):
    """``(functions, info)``: the terminal events of a smooth piece in mode ``st``/``sg`` for
    ``solve_ivp``, with ``(pair, kind)`` of each; ``solved(t, y)`` gives the mode's
    ``(a, F_N, F_T, ...)``."""
    n = P.n
    ev_funcs, ev_info = [], []
    for j in range(P.c):
        if P.is_normal[j] and st[j] == OPEN:
            # offset by a round-off length: a pair that has just released (n @ a = 0 there)
            # must not "hit" the obstacle again through round-off
            f = (lambda tt, y, j=j: P.normal[j] @ y[:n] - P.gap[j] - gap_tol)
            f.direction = 1.0
            ev_funcs.append(f)
            ev_info.append((j, "impact"))
        if P.is_normal[j] and st[j] != OPEN:
            f = (lambda tt, y, j=j: solved(tt, y)[1][j])
            f.direction = -1.0
            ev_funcs.append(f)
            ev_info.append((j, "release"))
        if st[j] == STICK and P.has_friction[j]:
            f = (lambda tt, y, j=j: P.ks[j] * solved(tt, y)[1][j] - abs(solved(tt, y)[2][j]))
            f.direction = -1.0
            ev_funcs.append(f)
            ev_info.append((j, "breakaway"))
        if st[j] == SLIP and P.has_friction[j]:
            f = (lambda tt, y, j=j: sg[j] * (P.tangent[j] @ y[n:] - P.wsurf[j]))
            f.direction = -1.0
            ev_funcs.append(f)
            ev_info.append((j, "slip-zero"))
    return ev_funcs, ev_info


def _reference_result(P, modes, T, Y, ST, SG, status, message, events, watch_hits):
    """The :class:`ReferenceResult` of the recorded times ``T`` and states ``Y`` (u over v), with
    accelerations and forces of each recorded mode and the impulses of the impacts."""
    n, c = P.n, P.c
    U, V = Y[:n].T.copy(), Y[n:].T.copy()
    A = np.zeros_like(U)
    FN, FT = np.zeros((T.size, c)), np.zeros((T.size, c))
    for k in range(T.size):
        A[k], FN[k], FT[k], _ = modes.solve(T[k], U[k], V[k], ST[k], SG[k])
    nan = np.full((T.size, c, 2), np.nan)
    res = ReferenceResult(t=T, u=U, v=V, a=A, state=ST, slip_sign=SG, normal_force=FN,
                          tangent_force=FT, normal_impulse=_impulses(T, FN),
                          tangent_impulse=_impulses(T, FT), lambda0=nan, lambda1=nan.copy(),
                          iterations=np.zeros(T.size, np.int64), status=status,
                          message=message, events=events, watch=watch_hits)
    # impacts: add the impulse of each velocity jump to the interval ending at the event
    for k in range(1, T.size):
        if T[k] == T[k - 1] and np.any(V[k] != V[k - 1]):
            jump = P.M @ (V[k] - V[k - 1])
            for j in range(c):
                if P.is_normal[j]:
                    # generalised impulse on the structure -n S_N + tau S_T: split by least squares
                    B = np.column_stack([-P.normal[j], P.tangent[j]]) if P.has_friction[j] else \
                        -P.normal[j][:, None]
                    s = np.linalg.lstsq(B, jump, rcond=None)[0]
                    res.normal_impulse[k, j] += s[0]
                    if P.has_friction[j]:
                        res.tangent_impulse[k, j] += s[1]
    return res


def _apply_impact(P, t, v, state, sign, impacting, tol_v, log):
    closed = set(int(j) for j in np.nonzero((state != OPEN) & P.is_normal)[0]) | set(impacting)
    vs = P.tangent @ v - P.wsurf
    vp, new = _impact(P, v, closed, vs, tol_v)
    for j, (st, s) in new.items():
        before = int(state[j])
        state[j], sign[j] = st, s
        if j in impacting:
            log(t, j, "impact", before, int(st))
    # prescribed-force pairs cannot transmit an impulse: a jump in their slip velocity makes
    # them slip
    vs = P.tangent @ vp - P.wsurf
    for j in range(P.c):
        if not P.is_normal[j] and P.has_friction[j] and state[j] == STICK and abs(vs[j]) > tol_v:
            state[j], sign[j] = SLIP, (1.0 if vs[j] > 0 else -1.0)
        if state[j] == SLIP and P.has_friction[j] and abs(vs[j]) > tol_v:
            sign[j] = 1.0 if vs[j] > 0 else -1.0
    return vp


def _switch(P, modes, t, u, v, state, sign, j, kind, tol_f, tol_v, log):
    """Apply the transition of pair ``j`` after its event ``kind``."""
    state, sign = state.copy(), sign.copy()
    before = int(state[j])
    if kind == "impact":
        v = _apply_impact(P, t, v, state, sign, [j], tol_v, log)
    elif kind == "release":
        state[j] = OPEN
        log(t, j, "release", before, OPEN)
    elif kind == "breakaway":
        _, FN, FT, _ = modes.solve(t, u, v, state, sign)
        state[j], sign[j] = SLIP, (-1.0 if FT[j] > 0 else 1.0)
        log(t, j, "breakaway", before, SLIP)
    elif kind == "slip-zero":
        trial = state.copy()
        trial[j] = STICK
        _, FN, FT, _ = modes.solve(t, u, v, trial, sign)
        if abs(FT[j]) <= P.ks[j] * FN[j] + tol_f:
            state = trial
            log(t, j, "stop", before, STICK)
        else:
            sign[j] = -sign[j]
            log(t, j, "reversal", before, SLIP)
    return state, sign, v


def _settle(P, modes, t, u, v, state, sign, tol_f, tol_v, log, tol_a=0.0, max_changes: int = 50,
            done=None):
    """Change the most violated pair until the mode is consistent at ``(t, u, v)``.

    A pair changed once at this instant is not changed back the same way (no cycling at a
    borderline instant, e.g. breakaway with ``k_s = k_f`` where the slip acceleration starts at 0).
    """
    state, sign = state.copy(), sign.copy()
    done = set() if done is None else set(done)
    for _ in range(max_changes):
        a, FN, FT, vs = modes.solve(t, u, v, state, sign)
        worst, fix = 0.0, None
        for j in range(P.c):
            if P.is_normal[j] and state[j] != OPEN and -FN[j] > max(worst, tol_f):
                worst, fix = -FN[j], (j, "release")
            if P.is_normal[j] and state[j] == OPEN:
                g = P.normal[j] @ u - P.gap[j]
                if abs(g) <= 1e-12 * (np.abs(u).max() + 1e-300) and abs(P.normal[j] @ v) <= tol_v \
                        and P.normal[j] @ a > tol_a and (j, "release") not in done:
                    # touching, not moving apart, and accelerating into the obstacle: closes
                    fix = fix or (j, "close")
            if state[j] == STICK and P.has_friction[j] and (j, "breakaway") not in done:
                excess = abs(FT[j]) - P.ks[j] * FN[j]
                if excess > max(worst, tol_f):
                    worst, fix = excess, (j, "breakaway")
            if state[j] == SLIP and P.has_friction[j] and abs(vs[j]) <= tol_v \
                    and (j, "slip-zero") not in done:
                slip_acc = P.tangent[j] @ a
                if sign[j] * slip_acc < -tol_a:
                    fix = fix or (j, "slip-zero")
        if fix is None:
            return state, sign
        j, kind = fix
        done.add((j, kind))
        if kind == "close":
            before = int(state[j])
            state[j] = STICK if P.has_friction[j] else SLIP
            log(t, j, "close", before, int(state[j]))
            continue
        state, sign, v = _switch(P, modes, t, u, v, state, sign, j, kind, tol_f, tol_v, log)
    raise RuntimeError(f"no consistent contact mode found at t = {t:.6g} "
                       f"after {max_changes} changes")


# --------------------------------------------------------------------------- Richardson


def richardson(quantity_fn: Callable[[float], float], dts: Sequence[float],
               order: float | None = None) -> dict:
    """Richardson extrapolation of ``quantity_fn(dt)`` to ``dt -> 0``.

    ``dts``: at least two steps, any order (sorted descending internally). With ``order`` given
    (e.g. 2 for the trapezoidal rule) the last two values give
    ``q* = q(h2) + (q(h2) - q(h1)) / ((h1/h2)^p - 1)``; with ``order=None`` and three or more
    steps the order is observed from the last three (``p = log(|q1 - q2| / |q2 - q3|) /
    log(h1/h2)`` for a constant ratio), falling back to 2 if that is not finite.

    Returns dict with ``value`` (extrapolated), ``error_estimate`` (``|q* - q(h_min)|``, the
    error of the finest run), ``order`` (used), ``dts`` and ``values``.
    """
    dts = np.sort(np.asarray(dts, dtype=float))[::-1]
    if dts.size < 2 or np.any(dts <= 0):
        raise ValueError("richardson needs at least two positive steps")
    values = np.array([float(quantity_fn(float(h))) for h in dts])
    p = order
    if p is None:
        p = 2.0
        if dts.size >= 3:
            q1, q2, q3 = values[-3:]
            h1, h2, h3 = dts[-3:]
            d12, d23 = abs(q1 - q2), abs(q2 - q3)
            if d23 > 0 and d12 > 0:
                r = h1 / h2
                p_obs = math.log(d12 / d23) / math.log(r)
                if math.isfinite(p_obs) and p_obs > 0.2:
                    p = p_obs
    h1, h2 = dts[-2:]
    q1, q2 = values[-2:]
    value = q2 + (q2 - q1) / ((h1 / h2) ** p - 1.0)
    return dict(value=float(value), error_estimate=float(abs(value - q2)), order=float(p),
                dts=dts, values=values)
