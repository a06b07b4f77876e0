"""The two inputs of :func:`vibrocontact.integrate`: a structure (:class:`Model`) and its contact pairs.

Sign conventions (used everywhere in the package):

* ``M U'' + C U' + K U = R(t) + contact forces``; all in consistent units (SI or the paper's
  dimensionless ones).
* A pair's normal row ``n`` defines the admissible set ``n @ U <= gap``. A closed pair pushes the
  structure with the generalised force ``-n * F_N``, ``F_N >= 0`` (compression positive).
* A pair's tangent row ``tau`` measures the slip velocity ``tau @ U' - surface_velocity``. The
  friction force on the structure is ``+tau * F_T``; it opposes slip, so ``F_T = -k_f F_N`` while
  slipping in the ``+tau`` direction, and ``|F_T| <= k_s F_N`` while sticking.
"""
from __future__ import annotations

import numbers
from dataclasses import dataclass, field
from typing import Callable

import numpy as np
import scipy.sparse as sp


def _as_matrix(name: str, a, n: int | None = None) -> np.ndarray:
    """Dense float copy of ``a`` (dense or scipy.sparse), checked square and finite."""
    if sp.issparse(a):
        a = a.toarray()
    a = np.array(a, dtype=float)
    if a.ndim == 0 and n == 1:
        a = a.reshape(1, 1)
    if a.ndim != 2 or a.shape[0] != a.shape[1]:
        raise ValueError(f"{name} must be a square matrix, got shape {a.shape}")
    if n is not None and a.shape[0] != n:
        raise ValueError(f"{name} must be {n}x{n} like M, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} has non-finite entries")
    return a


def _check_symmetric(name: str, a: np.ndarray) -> None:
    scale = max(np.abs(a).max(), np.finfo(float).tiny)
    if np.abs(a - a.T).max() > 1e-10 * scale:
        raise ValueError(f"{name} must be symmetric (max |{name} - {name}.T| = "
                         f"{np.abs(a - a.T).max():.3g})")


@dataclass(frozen=True)
class SeparableLoad:
    """A load ``R(t) = sum_k vectors[:, k] * functions[k](t)`` evaluated on the whole time grid.

    ``vectors``: array ``(n,)`` or ``(n, k)`` of spatial load shapes (force units).
    ``functions``: one callable or a list of ``k`` callables, each vectorised: it takes the array of
    grid times and returns an array of the same length (dimensionless factors).

    This is the fast form: the integrator evaluates each function once on the grid, so no Python
    call happens inside the time loop. Example: a harmonic end force ``P sin(w t)`` on DOF 0 is
    ``SeparableLoad(P * e0, np.sin)`` with ``e0`` the unit vector (take ``w`` inside the function).
    """

    vectors: np.ndarray
    functions: tuple

    def __init__(self, vectors, functions):
        v = np.array(vectors, dtype=float)
        if v.ndim == 1:
            v = v[:, None]
        if callable(functions):
            functions = (functions,)
        functions = tuple(functions)
        if v.ndim != 2 or v.shape[1] != len(functions):
            raise ValueError("SeparableLoad needs one time function per load vector "
                             f"(got {v.shape[1] if v.ndim == 2 else '?'} vectors, "
                             f"{len(functions)} functions)")
        if not all(callable(f) for f in functions):
            raise ValueError("SeparableLoad functions must be callables t_array -> array")
        if not np.all(np.isfinite(v)):
            raise ValueError("SeparableLoad vectors have non-finite entries")
        object.__setattr__(self, "vectors", v)
        object.__setattr__(self, "functions", functions)

    def signals(self, t: np.ndarray) -> np.ndarray:
        """Return the ``(len(t), k)`` array of time factors on the grid ``t``."""
        out = np.empty((t.size, len(self.functions)))
        for k, f in enumerate(self.functions):
            val = np.asarray(f(t), dtype=float)
            out[:, k] = np.broadcast_to(val, t.shape)
        if not np.all(np.isfinite(out)):
            raise ValueError("the load is not finite on the time grid")
        return out

    def __call__(self, t: float) -> np.ndarray:
        return self.vectors @ self.signals(np.atleast_1d(float(t)))[0]


@dataclass
class Model:
    """A linear structure ``M U'' + C U' + K U = R(t)``.

    Parameters
    ----------
    M, K : (n, n) arrays, dense or scipy.sparse
        Mass (symmetric positive definite) and stiffness (symmetric) matrices.
    C : (n, n) array, optional
        Damping matrix (symmetric); zero if omitted.
    load : optional
        External force ``R(t)`` (force units): a callable ``t -> (n,)`` (simple, one Python call per
        step), a :class:`SeparableLoad` (fast, evaluated on the whole grid at once), or a constant
        ``(n,)`` vector.
    """

    M: np.ndarray
    K: np.ndarray
    C: np.ndarray | None = None
    load: Callable | SeparableLoad | np.ndarray | None = None
    n: int = field(init=False)

    def __post_init__(self):
        M = _as_matrix("M", self.M)
        n = M.shape[0]
        if n == 0:
            raise ValueError("M is empty")
        _check_symmetric("M", M)
        try:
            np.linalg.cholesky(M)
        except np.linalg.LinAlgError:
            raise ValueError("M must be positive definite (a DOF with zero or negative mass? "
                             "eliminate massless DOFs by static condensation first)") from None
        K = _as_matrix("K", self.K, n)
        _check_symmetric("K", K)
        C = np.zeros((n, n)) if self.C is None else _as_matrix("C", self.C, n)
        _check_symmetric("C", C)
        self.M, self.K, self.C, self.n = M, K, C, n
        if self.load is not None and not (callable(self.load) or isinstance(self.load, SeparableLoad)):
            vec = np.array(self.load, dtype=float)
            if vec.shape != (n,):
                raise ValueError(f"a constant load must have shape ({n},), got {vec.shape}")
            if not np.all(np.isfinite(vec)):
                raise ValueError("the load has non-finite entries")
            self.load = SeparableLoad(vec, lambda t: np.ones_like(t))
        if isinstance(self.load, SeparableLoad) and self.load.vectors.shape[0] != n:
            raise ValueError(f"SeparableLoad vectors must have {n} rows like M, "
                             f"got {self.load.vectors.shape[0]}")


def _row(name: str, row, n: int | None) -> np.ndarray | None:
    if row is None:
        return None
    r = np.array(row, dtype=float).ravel()
    if n is not None and r.size != n:
        raise ValueError(f"contact row {name} has length {r.size}, the model has {n} DOFs")
    if not np.all(np.isfinite(r)):
        raise ValueError(f"contact row {name} has non-finite entries")
    if not np.any(r):
        raise ValueError(f"contact row {name} is all zeros")
    return r


@dataclass
class Contact:
    """One contact pair: a unilateral normal constraint or a prescribed normal force, with friction.

    Parameters
    ----------
    tangent : (n,) array, optional
        Tangent row ``tau``; the slip velocity is ``tau @ U' - surface_velocity``. Needed when
        ``friction > 0``.
    normal : (n,) array, optional
        Normal row ``n`` of the unilateral constraint ``n @ U <= gap`` (plastic impact).
    gap : float
        Right-hand side ``d0`` of the normal constraint (length units).
    friction : float
        Kinetic Coulomb coefficient ``k_f >= 0``.
    static_friction : float, optional
        Static coefficient ``k_s >= k_f`` (default ``k_f``): a sticking pair holds while
        ``|F_T| <= k_s F_N``.
    normal_force : float, callable or array, optional
        Prescribed normal force ``F_N(t) >= 0`` (force units) for a pair without a normal row (the
        paper's UKP case): a constant, a callable ``t -> F_N`` (called on the whole time array if it
        accepts one, else per step), or an array on the time grid.
    surface_velocity : float
        Tangential velocity of the counter-surface (a belt), in the ``+tau`` direction.
    friction_gamma, friction_curve : float, (a, b, beta)
        The continuous part of the paper's friction family (20), added to Coulomb while slipping:
        ``|F_T| = k_f F_N [1 + gamma (1 - a e^{beta |v|} - b e^{-beta |v|})]`` with ``v`` the slip
        velocity (``beta`` in 1/velocity units: the paper does not give its velocity scale).
        Default ``gamma = 0``: plain Coulomb. ``(a, b, beta) = (3/7, 4/7, 10)`` as in Fig. 3.
        Sticking is still decided by the Coulomb coefficients (the constraint part, eq. 13).

    Exactly one of ``normal`` and ``normal_force`` must be given.
    """

    tangent: np.ndarray | None = None
    normal: np.ndarray | None = None
    gap: float = 0.0
    friction: float = 0.0
    static_friction: float | None = None
    normal_force: float | Callable | np.ndarray | None = None
    surface_velocity: float = 0.0
    friction_gamma: float = 0.0
    friction_curve: tuple = (3 / 7, 4 / 7, 10.0)

    def __post_init__(self):
        self.tangent = _row("tangent", self.tangent, None)
        self.normal = _row("normal", self.normal, None)
        for name in ("gap", "friction", "surface_velocity", "friction_gamma"):
            val = getattr(self, name)
            if not isinstance(val, numbers.Real) or not np.isfinite(val):
                raise ValueError(f"Contact {name} must be a finite number, got {val!r}")
        if self.friction < 0:
            raise ValueError(f"friction must be >= 0, got {self.friction}")
        if self.friction_gamma < 0:
            raise ValueError(f"friction_gamma must be >= 0, got {self.friction_gamma}")
        curve = tuple(float(x) for x in self.friction_curve)
        if len(curve) != 3 or not all(np.isfinite(curve)) or curve[0] < 0 or curve[1] < 0 \
                or curve[2] < 0:
            raise ValueError(f"friction_curve must be (a, b, beta) with a, b, beta >= 0, "
                             f"got {self.friction_curve!r}")
        self.friction_curve = curve
        if self.static_friction is None:
            self.static_friction = self.friction
        elif not np.isfinite(self.static_friction) or self.static_friction < self.friction:
            raise ValueError(f"static_friction ({self.static_friction}) must be >= friction "
                             f"({self.friction})")
        if (self.normal is None) == (self.normal_force is None):
            raise ValueError("a Contact needs exactly one of `normal` (a unilateral constraint row) "
                             "and `normal_force` (a prescribed F_N(t))")
        if self.normal_force is not None and self.tangent is None:
            raise ValueError("a Contact with a prescribed normal_force needs a `tangent` row "
                             "(its only effect is friction)")
        if self.friction > 0 and self.tangent is None:
            raise ValueError("friction > 0 needs a `tangent` row")
        if self.normal_force is not None and isinstance(self.normal_force, numbers.Real):
            if not np.isfinite(self.normal_force) or self.normal_force < 0:
                raise ValueError(f"normal_force must be finite and >= 0, got {self.normal_force}")

    def normal_force_on(self, t: np.ndarray) -> np.ndarray:
        """Prescribed ``F_N`` on the time grid ``t`` (zeros for a constraint pair)."""
        if self.normal_force is None:
            return np.zeros(t.size)
        f = self.normal_force
        if callable(f):
            values = None
            try:  # vectorised call first; verified against scalar calls at three points
                v = np.asarray(f(t), dtype=float)
                v = np.broadcast_to(v, t.shape).copy()
                probe = [0, t.size // 2, t.size - 1]
                if all(np.isclose(v[i], float(f(float(t[i]))), rtol=1e-12, atol=0) for i in probe):
                    values = v
            except Exception:
                values = None
            if values is None:
                values = np.array([float(f(float(ti))) for ti in t])
        else:
            arr = np.asarray(f, dtype=float)
            values = np.broadcast_to(arr, t.shape).copy() if arr.ndim == 0 else arr.copy()
            if values.shape != t.shape:
                raise ValueError(f"normal_force array must have one value per grid time "
                                 f"({t.size}), got shape {values.shape}")
        if not np.all(np.isfinite(values)):
            raise ValueError("normal_force is not finite on the time grid")
        if np.any(values < 0):
            i = int(np.argmax(values < 0))
            raise ValueError(f"normal_force must be >= 0; it is {values[i]:.6g} at t = {t[i]:.6g}")
        return values
