"""The two inputs of :func:`vibrocontact.integrate`: a structure (:class:`Model`) and its contact pairs.

Sign conventions (used everywhere in the package):

* ``M U'' + C U' + K U = R(t) + contact forces``; all in consistent units (SI or the paper's
  dimensionless ones).
* A pair's normal row ``n`` defines the admissible set ``n @ U <= gap``. A closed pair pushes the
  structure with the generalised force ``-n * F_N``, ``F_N >= 0`` (compression positive).
* A pair's tangent row ``tau`` measures the slip velocity ``tau @ U' - surface_velocity``. The
  friction force on the structure is ``+tau * F_T``; it opposes slip, so ``F_T = -k_f F_N`` while
  slipping in the ``+tau`` direction, and ``|F_T| <= k_s F_N`` while sticking.

:class:`Model`, :class:`Contact` and :class:`SeparableLoad` are frozen once built: their
attributes cannot be re-assigned and their arrays are read-only copies, so a checked input stays
checked. To change one, build a new one, e.g. ``dataclasses.replace(pair, friction=0.2)``.

Argument checks follow one rule throughout the package: a wrong *type* (a string, also a numeric
one, a bool where a number is wanted, ``None`` where a value is required, a list where a number is
wanted) raises :class:`TypeError`; a wrong *value* (NaN, infinity, out of range, wrong shape)
raises :class:`ValueError`; both name the argument.
"""
from __future__ import annotations

import functools
import numbers
import os
from dataclasses import dataclass, field
from typing import Callable

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp


# ---- argument checks shared by the package (TypeError for types, ValueError for values) ---------

def _type_name(x) -> str:
    return type(x).__name__


def _is_number(x) -> bool:
    """A real number that is not a bool (numpy scalars and 0-d real arrays included)."""
    if isinstance(x, (bool, np.bool_)):
        return False
    if isinstance(x, numbers.Real):
        return True
    return isinstance(x, np.ndarray) and x.ndim == 0 and x.dtype.kind in "iuf"


def _real(name: str, x, *, low: float | None = None, high: float | None = None,
          low_open: bool = False, high_open: bool = False, finite: bool = True) -> float:
    """``x`` as a float: TypeError unless a real number (not a bool or a string), ValueError if
    NaN, infinite (unless ``finite=False``) or outside ``[low, high]`` (open ends on request)."""
    if not _is_number(x):
        raise TypeError(f"{name} must be a real number, got {x!r} ({_type_name(x)})")
    v = float(x)
    if np.isnan(v) or (finite and not np.isfinite(v)):
        raise ValueError(f"{name} must be finite, got {v}")
    if low is not None and (v <= low if low_open else v < low):
        raise ValueError(f"{name} must be {'>' if low_open else '>='} {low:g}, got {v:g}")
    if high is not None and (v >= high if high_open else v > high):
        raise ValueError(f"{name} must be {'<' if high_open else '<='} {high:g}, got {v:g}")
    return v


def _integer(name: str, x, *, low: int | None = None, high: int | None = None) -> int:
    """``x`` as an int: TypeError unless an integer (not a bool, not a float such as 2.0),
    ValueError outside ``[low, high]``."""
    if isinstance(x, (bool, np.bool_)) or not isinstance(x, numbers.Integral):
        raise TypeError(f"{name} must be an integer, got {x!r} ({_type_name(x)})")
    v = int(x)
    if low is not None and v < low:
        raise ValueError(f"{name} must be >= {low}, got {v}")
    if high is not None and v > high:
        raise ValueError(f"{name} must be <= {high}, got {v}")
    return v


def _flag(name: str, x) -> bool:
    """A bool (Python or numpy); TypeError for anything else (``"False"`` is not False)."""
    if not isinstance(x, (bool, np.bool_)):
        raise TypeError(f"{name} must be True or False, got {x!r} ({_type_name(x)})")
    return bool(x)


def _real_array(name: str, a) -> np.ndarray:
    """A float copy of the array-like ``a`` (dense or scipy.sparse) of real numbers.

    TypeError for ``None``, strings, bools and anything that is not numbers (numeric strings
    included: ``["1.0"]`` is refused); ValueError for a ragged nesting."""
    if a is None or isinstance(a, (str, bytes)):
        raise TypeError(f"{name} must be an array of real numbers, got {a!r}")
    if sp.issparse(a):
        if a.dtype.kind not in "iuf":
            raise TypeError(f"{name} must hold real numbers, got dtype {a.dtype}")
        return np.array(a.toarray(), dtype=float)
    if isinstance(a, (dict, set)) or callable(a):
        raise TypeError(f"{name} must be an array of real numbers, got {_type_name(a)}")
    try:
        arr = np.asarray(a)
    except (ValueError, TypeError) as err:
        raise ValueError(f"{name} is not a regular array of numbers ({err})") from None
    if arr.dtype.kind == "O":
        if not all(_is_number(x) for x in arr.ravel()):
            bad = next(x for x in arr.ravel() if not _is_number(x))
            raise TypeError(f"{name} must hold real numbers, got {bad!r} ({_type_name(bad)})")
    elif arr.dtype.kind not in "iuf":
        kind = "bools" if arr.dtype.kind == "b" else f"dtype {arr.dtype}"
        raise TypeError(f"{name} must hold real numbers, got {kind}")
    return np.array(arr, dtype=float)


def _frozen(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a


def _ones(t):
    """Time factor 1 of a constant load (vectorised)."""
    return np.ones_like(np.asarray(t, dtype=float))


def _as_matrix(name: str, a, n: int | None = None) -> np.ndarray:
    """Dense float copy of ``a`` (dense or scipy.sparse), checked square and finite."""
    a = _real_array(name, a)
    if a.ndim == 0 and n == 1:
        a = a.reshape(1, 1)
    if a.ndim != 2 or a.shape[0] != a.shape[1]:
        raise ValueError(f"{name} must be a square matrix, got shape {a.shape}")
    if n is not None and a.shape[0] != n:
        raise ValueError(f"{name} must be {n}x{n} like M, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} has non-finite entries")
    return a


def _check_symmetric(name: str, a) -> None:
    """ValueError unless ``a`` (dense or scipy.sparse) equals its transpose to 1e-10 of its
    largest entry; a sparse matrix is checked in its sparse form."""
    if sp.issparse(a):
        scale = abs(a).max() if a.nnz else 0.0
        diff = abs(a - a.T)
        asym = diff.max() if diff.nnz else 0.0
    else:
        scale = np.abs(a).max(initial=0.0)
        asym = np.abs(a - a.T).max(initial=0.0)
    if asym > 1e-10 * max(float(scale), np.finfo(float).tiny):
        raise ValueError(f"{name} must be symmetric (max |{name} - {name}.T| = {float(asym):.3g})")


def _as_sparse_matrix(name: str, a, n: int | None = None) -> sp.csr_array:
    """``a`` (dense or scipy.sparse) as a float CSR array without duplicate or explicit zero
    entries, checked square and finite; never densified."""
    if sp.issparse(a):
        if a.dtype.kind not in "iuf":
            raise TypeError(f"{name} must hold real numbers, got dtype {a.dtype}")
        a = sp.csr_array(a, dtype=float, copy=True)
    else:
        a = sp.csr_array(_as_matrix(name, a, n))
    if a.ndim != 2 or a.shape[0] != a.shape[1]:
        raise ValueError(f"{name} must be a square matrix, got shape {a.shape}")
    if n is not None and a.shape[0] != n:
        raise ValueError(f"{name} must be {n}x{n} like M, got shape {a.shape}")
    a.sum_duplicates()
    if not np.all(np.isfinite(a.data)):
        raise ValueError(f"{name} has non-finite entries")
    a.eliminate_zeros()
    return a


def _frozen_sparse(a: sp.csr_array) -> sp.csr_array:
    """Make the arrays behind a CSR matrix read-only (writing an entry raises ValueError)."""
    for arr in (a.data, a.indices, a.indptr):
        arr.setflags(write=False)
    return a


MEMORY_FRACTION = 0.5  # of the machine's physical memory that one run's arrays may take


def memory_limit() -> int:
    """Largest number of bytes :func:`prepare` lets a run allocate: ``MEMORY_FRACTION`` (one
    half) of the machine's physical memory (8 GiB where the platform does not tell)."""
    return int(MEMORY_FRACTION * _physical_memory())


@functools.lru_cache(maxsize=1)
def _physical_memory() -> int:
    """Bytes of the machine's physical memory (16 GiB where the platform does not tell); read
    once: two system calls that every ``integrate`` call paid otherwise."""
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (AttributeError, ValueError, OSError):
        return 16 * 2**30


BAND_MEMORY_FRACTION = 0.25
"""Share of :func:`memory_limit` the band forms of a model may take (the
band storage of M, K, C, the factor of M and, at run time, the step matrix and its factor)."""


def _pattern_bandwidth(rows: np.ndarray, cols: np.ndarray) -> int:
    return int(np.abs(rows - cols).max()) if rows.size else 0


def _coordinates(mats) -> tuple[np.ndarray, np.ndarray]:
    """Row and column indices of the union of the matrices' nonzero entries."""
    rows, cols = [], []
    for a in mats:
        if sp.issparse(a):
            coo = a.tocoo()
            rows.append(coo.row)
            cols.append(coo.col)
        else:
            i, j = np.nonzero(a)
            rows.append(i)
            cols.append(j)
    return np.concatenate(rows).astype(np.int64), np.concatenate(cols).astype(np.int64)


def band_order(mats, n: int) -> tuple[np.ndarray | None, int]:
    """DOF order for the band form of the matrices (dense or sparse) and its half-bandwidth.

    The natural order is kept unless its half-bandwidth ``p`` exceeds twice the most entries of
    a row (a sign of a numbering that is not along the structure): then the reverse
    Cuthill-McKee order of the union pattern is taken if it narrows the band. Returns
    ``(order, p)``: ``order`` the permutation (new DOF ``i`` is old DOF ``order[i]``) or
    ``None`` for the natural order."""
    rows, cols = _coordinates(mats)
    p = _pattern_bandwidth(rows, cols)
    if p == 0:
        return None, 0
    pattern = sp.csr_array((np.ones(rows.size), (rows, cols)), shape=(n, n))  # duplicates summed
    if p <= 2 * int(np.diff(pattern.indptr).max()):
        return None, p
    from scipy.sparse.csgraph import reverse_cuthill_mckee
    order = np.asarray(reverse_cuthill_mckee(pattern, symmetric_mode=True), dtype=np.int64)
    position = np.empty(n, np.int64)
    position[order] = np.arange(n)
    p_rcm = _pattern_bandwidth(position[rows], position[cols])
    return (order, p_rcm) if p_rcm < p else (None, p)


def band_storage(a, p: int, order: np.ndarray | None = None) -> np.ndarray:
    """Lower band storage ``S[d, j] = A[j + d, j]`` (C order, ``(p + 1, n)``) of the symmetric
    matrix ``a`` (dense or scipy.sparse), after the DOF permutation ``order`` if given; a sparse
    matrix is read entry by entry (never densified). Entries outside the band raise ValueError."""
    n = a.shape[0]
    S = np.zeros((p + 1, n))
    if sp.issparse(a) or order is not None:
        coo = sp.coo_array(a)
        i, j, x = coo.row.astype(np.int64), coo.col.astype(np.int64), coo.data
        if order is not None:
            position = np.empty(n, np.int64)
            position[order] = np.arange(n)
            i, j = position[i], position[j]
        lower = i >= j
        i, j, x = i[lower], j[lower], x[lower]
        if i.size and int((i - j).max()) > p:
            raise ValueError(f"the matrix has entries outside the half-bandwidth {p}")
        np.add.at(S, (i - j, j), x)  # duplicates (if any) add up, as in the sparse matrix
        return S
    for d in range(p + 1):
        S[d, : n - d] = np.diagonal(a, -d)
    return S


@dataclass(frozen=True, eq=False)
class SeparableLoad:
    """A load ``R(t) = sum_k vectors[:, k] * functions[k](t)`` evaluated on the whole time grid.

    Parameters
    ----------
    vectors : (n,) or (n, k) array
        Spatial load shapes (force units), one column per time function.
    functions : callable or sequence of k callables
        Each is vectorised: it takes the array of grid times and returns an array of the same
        length (dimensionless factors).

    This is the fast form: the integrator evaluates each function once on the grid, so no Python
    call happens inside the time loop. A harmonic end force ``P sin(w t)`` on DOF 0 is
    ``SeparableLoad(P * e0, np.sin)`` with ``e0`` the unit vector (take ``w`` inside the function).
    The vectors are stored as a read-only ``(n, k)`` float array.

    Examples
    --------
    >>> import numpy as np
    >>> import vibrocontact as vc
    >>> load = vc.SeparableLoad([[2.0], [0.0]], np.cos)  # 2 cos(t) on DOF 0 of a 2-DOF model
    >>> load.vectors.shape
    (2, 1)
    >>> load(0.0)
    array([2., 0.])
    >>> load.signals(np.array([0.0, np.pi]))[:, 0]
    array([ 1., -1.])
    """

    vectors: np.ndarray
    functions: tuple

    def __init__(self, vectors, functions):
        v = _real_array("SeparableLoad vectors", vectors)
        if v.ndim == 1:
            v = v[:, None]
        if callable(functions):
            functions = (functions,)
        if isinstance(functions, (str, bytes)) or not hasattr(functions, "__iter__"):
            raise TypeError("SeparableLoad functions must be a callable or a sequence of "
                            f"callables t_array -> array, got {functions!r}")
        functions = tuple(functions)
        bad = [f for f in functions if not callable(f)]
        if bad:
            raise TypeError("SeparableLoad functions must be callables t_array -> array, got "
                            f"{bad[0]!r} ({_type_name(bad[0])})")
        if v.ndim != 2 or v.shape[1] != len(functions) or v.shape[0] == 0:
            raise ValueError("SeparableLoad needs one time function per load vector "
                             f"(got vectors of shape {v.shape}, {len(functions)} functions)")
        if not np.all(np.isfinite(v)):
            raise ValueError("SeparableLoad vectors have non-finite entries")
        object.__setattr__(self, "vectors", _frozen(v))
        object.__setattr__(self, "functions", functions)

    def signals(self, t: np.ndarray) -> np.ndarray:
        """Return the ``(len(t), k)`` array of time factors on the grid ``t``."""
        t = np.asarray(t, dtype=float)
        out = np.empty((t.size, len(self.functions)))
        for k, f in enumerate(self.functions):
            try:
                val = np.asarray(f(t), dtype=float)
                out[:, k] = np.broadcast_to(val, t.shape)
            except (TypeError, ValueError) as err:
                raise ValueError(f"the load's time function {k} ({f!r}) must return one real "
                                 f"number per grid time ({err})") from None
        if not np.all(np.isfinite(out)):
            raise ValueError("the load is not finite on the time grid")
        return out

    def __call__(self, t: float) -> np.ndarray:
        return self.vectors @ self.signals(np.atleast_1d(_real("t", t)))[0]


@dataclass(frozen=True, eq=False)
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
        ``(n,)`` vector (stored as a :class:`SeparableLoad`).

    Attributes
    ----------
    n : int
        Number of DOFs.
    M, K, C
        Read-only float copies: dense arrays when every given matrix is dense, else
        ``scipy.sparse.csr_array`` (a dense one given beside a sparse one is made sparse). A
        sparse model stays sparse: its checks and its band form are computed from the sparse
        entries, so memory and set-up time grow with ``n`` times the bandwidth, not ``n**2``.
    bandwidth : int
        Half-bandwidth ``p`` of the union of the patterns of M, C and K in ``dof_order``.
    dof_order : (n,) int array or None
        ``None`` when the band form uses the given DOF numbering. When that numbering gives a
        band wider than twice the longest row of the pattern, the reverse Cuthill-McKee order
        is used if it is narrower: DOF ``i`` of the band form is given DOF ``dof_order[i]``
        (:func:`vibrocontact.integrate` takes and returns everything in the given numbering).

    The band form, lower band storage ``S[d, j] = A[j + d, j]`` of shape ``(p + 1, n)`` in C
    order, is built once here, with the banded Cholesky factor of M that proves M positive
    definite. A model whose band forms would need more than ``BAND_MEMORY_FRACTION`` of the
    memory a run may use is refused (ValueError naming the bandwidth).

    The model is frozen: ``model.K = ...`` raises ``dataclasses.FrozenInstanceError`` and
    ``model.K[0, 0] = ...`` raises ``ValueError`` (read-only array). Build a changed copy with
    ``dataclasses.replace(model, K=new_K)``; it is checked like a new model.

    Examples
    --------
    >>> import dataclasses
    >>> import vibrocontact as vc
    >>> model = vc.Model(M=[[1.0]], K=[[4.0]], C=[[0.1]], load=[0.5])
    >>> model.n
    1
    >>> model.K
    array([[4.]])
    >>> model.K[0, 0] = 5.0
    Traceback (most recent call last):
    ...
    ValueError: assignment destination is read-only
    >>> stiffer = dataclasses.replace(model, K=[[5.0]])
    >>> float(stiffer.K[0, 0])
    5.0

    A sparse model stays sparse (a tridiagonal one has half-bandwidth 1):

    >>> import scipy.sparse as sp
    >>> bar = vc.Model(M=sp.eye_array(3), K=sp.diags_array([-1.0, 2.0, -1.0], offsets=[-1, 0, 1],
    ...                                                     shape=(3, 3)))
    >>> type(bar.K).__name__, bar.bandwidth, bar.dof_order is None
    ('csr_array', 1, True)
    """

    M: np.ndarray
    K: np.ndarray
    C: np.ndarray | None = None
    load: Callable | SeparableLoad | np.ndarray | None = None
    n: int = field(init=False)
    bandwidth: int = field(init=False, repr=False)
    dof_order: np.ndarray | None = field(init=False, repr=False)
    _band: tuple = field(init=False, repr=False)  # (Ms, Cs, Ks, Lm) in dof_order

    def __post_init__(self):
        sparse = any(sp.issparse(x) for x in (self.M, self.K, self.C))
        if sparse:
            M = _as_sparse_matrix("M", self.M)
        else:
            M = _as_matrix("M", self.M)
        n = M.shape[0]
        if n == 0:
            raise ValueError("M is empty")
        _check_symmetric("M", M)
        if sparse:
            K = _as_sparse_matrix("K", self.K, n)
            C = (sp.csr_array((n, n)) if self.C is None else _as_sparse_matrix("C", self.C, n))
        else:
            K = _as_matrix("K", self.K, n)
            C = np.zeros((n, n)) if self.C is None else _as_matrix("C", self.C, n)
        _check_symmetric("K", K)
        _check_symmetric("C", C)
        order, p = band_order((M, C, K), n)
        _check_band_size(n, p)
        Ms, Cs, Ks = (band_storage(a, p, order) for a in (M, C, K))
        try:
            Lm = sla.cholesky_banded(Ms, lower=True)
        except np.linalg.LinAlgError:
            raise ValueError("M must be positive definite (a DOF with zero or negative mass? "
                             "eliminate massless DOFs by static condensation first)") from None
        Lm = np.ascontiguousarray(Lm)  # LAPACK returns F order; the kernels take C order
        load = self.load
        if load is not None and not (callable(load) or isinstance(load, SeparableLoad)):
            vec = _real_array("load", load)
            if vec.shape != (n,):
                raise ValueError(f"a constant load must have shape ({n},), got {vec.shape}")
            if not np.all(np.isfinite(vec)):
                raise ValueError("the load has non-finite entries")
            load = SeparableLoad(vec, _ones)
        if isinstance(load, SeparableLoad) and load.vectors.shape[0] != n:
            raise ValueError(f"load: SeparableLoad vectors must have {n} rows like M, "
                             f"got {load.vectors.shape[0]}")
        freeze = _frozen_sparse if sparse else _frozen
        band = tuple(_frozen(x) for x in (Ms, Cs, Ks, Lm))
        for name, value in (("M", freeze(M)), ("K", freeze(K)), ("C", freeze(C)),
                            ("load", load), ("n", n), ("bandwidth", p),
                            ("dof_order", None if order is None else _frozen(order)),
                            ("_band", band)):
            object.__setattr__(self, name, value)


def _check_band_size(n: int, p: int) -> None:
    """ValueError when the band forms of an ``n``-DOF model of half-bandwidth ``p`` (six arrays
    of ``(p + 1) n`` floats) exceed ``BAND_MEMORY_FRACTION`` of the run memory limit."""
    need = 6 * 8 * (p + 1) * n
    limit = BAND_MEMORY_FRACTION * memory_limit()
    if need > limit:
        raise ValueError(
            f"M, C, K have half-bandwidth {p} for {n} DOFs (after reordering): their band "
            f"forms would need {need / 1e9:.3g} GB, more than the {limit / 1e9:.3g} GB allowed "
            "(a quarter of the run memory limit); number the DOFs along the structure or "
            "reduce the model (e.g. by substructuring)")


def _row(name: str, row) -> np.ndarray | None:
    if row is None:
        return None
    r = _real_array(f"contact row {name}", row)
    if r.ndim > 2 or (r.ndim == 2 and 1 not in r.shape):
        raise ValueError(f"contact row {name} must be a vector, got shape {r.shape}")
    r = r.ravel()
    if r.size == 0:
        raise ValueError(f"contact row {name} is empty")
    if not np.all(np.isfinite(r)):
        raise ValueError(f"contact row {name} has non-finite entries")
    if not np.any(r):
        raise ValueError(f"contact row {name} is all zeros")
    norm = float(np.linalg.norm(r))
    if not 1e-150 < norm < 1e150:  # its square must be a normal float (see problem.ROW_SCALE)
        raise ValueError(f"contact row {name} has norm {norm:.3g}: scale it to the model's "
                         "units (with the pair's gap, normal_force and surface_velocity)")
    return _frozen(r)


@dataclass(frozen=True, eq=False)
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

    Exactly one of ``normal`` and ``normal_force`` must be given. Rows are stored as read-only
    float vectors; their length is checked against the model, and their size against the
    model's scale, by :func:`vibrocontact.integrate` (rows scaled far from the model's units are
    refused there, never ignored). The pair is frozen: build a changed copy with
    ``dataclasses.replace(pair, friction=0.2)`` (pass ``static_friction=None`` too to let it
    follow the new ``friction``).

    Examples
    --------
    >>> import vibrocontact as vc
    >>> wall = vc.Contact(normal=[1.0], gap=0.5)  # the admissible set u <= 0.5
    >>> floor = vc.Contact(tangent=[1.0], friction=0.3, normal_force=2.0)
    >>> floor.static_friction
    0.3
    >>> floor.friction = -0.3
    Traceback (most recent call last):
    ...
    dataclasses.FrozenInstanceError: cannot assign to field 'friction'
    >>> vc.Contact(normal=[1.0], gap=float("nan"))
    Traceback (most recent call last):
    ...
    ValueError: gap must be finite, got nan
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
        tangent, normal = _row("tangent", self.tangent), _row("normal", self.normal)
        gap = _real("gap", self.gap)
        friction = _real("friction", self.friction, low=0.0)
        surface_velocity = _real("surface_velocity", self.surface_velocity)
        friction_gamma = _real("friction_gamma", self.friction_gamma, low=0.0)
        curve = self.friction_curve
        if isinstance(curve, (str, bytes)) or not hasattr(curve, "__len__") or len(curve) != 3:
            raise TypeError(f"friction_curve must be a triple (a, b, beta) of numbers, "
                            f"got {curve!r}")
        curve = tuple(_real(f"friction_curve {name}", x, low=0.0)
                      for name, x in zip(("a", "b", "beta"), curve))
        if self.static_friction is None:
            static = friction
        else:
            static = _real("static_friction", self.static_friction)
            if static < friction:
                raise ValueError(f"static_friction ({static}) must be >= friction ({friction})")
        if (normal is None) == (self.normal_force is None):
            raise ValueError("a Contact needs exactly one of `normal` (a unilateral constraint row) "
                             "and `normal_force` (a prescribed F_N(t))")
        if self.normal_force is not None and tangent is None:
            raise ValueError("a Contact with a prescribed normal_force needs a `tangent` row "
                             "(its only effect is friction)")
        if friction > 0 and tangent is None:
            raise ValueError("friction > 0 needs a `tangent` row")
        if tangent is not None and normal is not None and tangent.size != normal.size:
            raise ValueError(f"contact rows normal and tangent differ in length "
                             f"({normal.size} and {tangent.size})")
        fn = self.normal_force
        if fn is not None and not callable(fn):
            if _is_number(fn):
                fn = _real("normal_force", fn, low=0.0)
            else:
                fn = _real_array("normal_force", fn)
                if fn.ndim != 1:
                    raise ValueError(f"a normal_force array must be 1-D (one value per grid "
                                     f"time), got shape {fn.shape}")
                if not np.all(np.isfinite(fn)) or np.any(fn < 0):
                    raise ValueError("normal_force must be finite and >= 0 at every grid time")
                fn = _frozen(fn)
        for name, value in (("tangent", tangent), ("normal", normal), ("gap", gap),
                            ("friction", friction), ("static_friction", static),
                            ("normal_force", fn), ("surface_velocity", surface_velocity),
                            ("friction_gamma", friction_gamma), ("friction_curve", curve)):
            object.__setattr__(self, name, value)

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
