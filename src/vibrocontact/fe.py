"""Finite elements for rods and planar frames: element matrices, assembly, clamping, damping.

Plain functions returning dense ``numpy`` arrays, or ``scipy.sparse.csr_array`` with
``sparse=True`` (assembled entry by entry, never densified: the form for models of thousands
to millions of DOF, which :class:`vibrocontact.Model` keeps sparse). Units are whatever
consistent set the caller uses: lengths in m, ``EA`` in N, ``EI`` in N m^2, ``rhoA`` in kg/m
give K in N/m, M in kg, frequencies in rad/s. Displacements are positive along the element's axis (``u``)
and to its left (``v``, the axis turned +90 degrees); rotations ``theta`` are counter-clockwise.

The paper's units (Barauskas 1992, text after eq. 19) for the one-element free-free rod are
``m = rho A l / 3`` and ``k = 4 c A / l``. With the consistent element matrices

    K_e = (EA/l) [[1, -1], [-1, 1]],   M_e = (rhoA l/6) [[2, 1], [1, 2]],

``m`` and ``k`` are exactly the modal mass and modal stiffness of the elastic mode
``phi = [1, -1]`` (end displacements +1 and -1):

    phi^T M_e phi = rhoA l/6 (2 - 1 - 1 + 2) = rhoA l/3 = m,
    phi^T K_e phi = (EA/l) 4 = 4 EA/l       = k,

so that mode has ``omega^2 = k/m`` and ``omega~ = omega sqrt(m/k) = 1`` exactly. In the same
way the paper's damping ``mu = nu A l/3`` is the modal value of ``C = (nu/rho) M``, i.e.
``C = (mu/m) M`` (:func:`mass_damping`). In these units ``K_e = (k/4)[[1,-1],[-1,1]]`` and
``M_e = (m/2)[[2,1],[1,2]]``; :func:`paper_bar_properties` gives the ``EA``, ``rhoA`` of a rod
with prescribed ``m``, ``k``. The continuum's first elastic mode is ``omega = pi c/l``, i.e.
``omega~ = pi/(2 sqrt 3) = 0.9069``; finer meshes approach it from above (two elements
still give exactly 1: the mid node does not move in that mode). The rod's whole mass is
``rhoA l = 3 m``, so ``C = (mu/m) M`` brakes a rigid slide at speed V with ``3 mu V``.
"""
from __future__ import annotations

import math

import numpy as np
import scipy.linalg
import scipy.sparse as sp

from .model import _flag, _integer, _real, _real_array

__all__ = ["bar_element", "frame_element", "assemble_chain", "clamp", "bar_model", "frame_model",
           "paper_bar_properties", "mass_damping", "stiffness_damping", "rayleigh_coefficients",
           "rayleigh_damping", "modal_damping_ratios", "natural_modes", "natural_frequencies"]


def bar_element(length: float, EA: float, rhoA: float) -> tuple[np.ndarray, np.ndarray]:
    """Axial (rod) element with linear shape functions and consistent mass.

    Parameters: ``length`` l [m], axial stiffness ``EA`` [N], mass per length ``rhoA`` [kg/m].
    Returns ``(k, m)``, 2x2 arrays for the DOFs ``(u1, u2)`` [m], axial displacements positive
    along the rod: ``k = EA/l [[1,-1],[-1,1]]`` [N/m], ``m = rhoA l/6 [[2,1],[1,2]]`` [kg].
    Each parameter must be a finite number > 0.

    Examples
    --------
    >>> from vibrocontact import fe
    >>> k, m = fe.bar_element(length=2.0, EA=4.0, rhoA=3.0)
    >>> k
    array([[ 2., -2.],
           [-2.,  2.]])
    >>> m
    array([[2., 1.],
           [1., 2.]])
    """
    length, EA, rhoA = _check_positive(length=length, EA=EA, rhoA=rhoA)
    k = EA / length * np.array([[1.0, -1.0], [-1.0, 1.0]])
    m = rhoA * length / 6.0 * np.array([[2.0, 1.0], [1.0, 2.0]])
    return k, m


def frame_element(length: float, EA: float, EI: float, rhoA: float) -> tuple[np.ndarray, np.ndarray]:
    """Planar frame element: rod (linear) plus Euler-Bernoulli beam (Hermite cubic), consistent mass.

    DOFs ``(u1, v1, theta1, u2, v2, theta2)``: axial displacement ``u`` [m], transverse ``v`` [m]
    (positive to the left of the axis), rotation ``theta = dv/dx`` [rad], counter-clockwise.
    Parameters: ``length`` [m], ``EA`` [N], bending stiffness ``EI`` [N m^2], ``rhoA`` [kg/m].
    The element lies along the global x axis (no rotation matrix: the chains of this project
    are straight). Rotary inertia and shear deformation are neglected.
    Returns ``(k, m)``, 6x6 arrays; entries are in N/m, N/rad or N m/rad (k) and kg, kg m or
    kg m^2 (m) according to the pair of DOFs.

    Examples
    --------
    >>> from vibrocontact import fe
    >>> k, m = fe.frame_element(length=1.0, EA=10.0, EI=2.0, rhoA=1.0)
    >>> k.shape, float(k[1, 1]), float(k[0, 0])  # 12 EI/l^3 and EA/l
    ((6, 6), 24.0, 10.0)
    >>> round(float(3 * m[0, 0]), 12), round(float(420 * m[1, 1] / 156), 12)  # rhoA l/3, 156 rhoA l/420
    (1.0, 1.0)
    """
    length, EA, EI, rhoA = _check_positive(length=length, EA=EA, EI=EI, rhoA=rhoA)
    L = length
    k = np.zeros((6, 6))
    m = np.zeros((6, 6))
    axial = [0, 3]
    bending = [1, 2, 4, 5]
    k_bar, m_bar = bar_element(L, EA, rhoA)
    k[np.ix_(axial, axial)] = k_bar
    m[np.ix_(axial, axial)] = m_bar
    k[np.ix_(bending, bending)] = EI / L**3 * np.array([
        [12.0, 6 * L, -12.0, 6 * L],
        [6 * L, 4 * L * L, -6 * L, 2 * L * L],
        [-12.0, -6 * L, 12.0, -6 * L],
        [6 * L, 2 * L * L, -6 * L, 4 * L * L],
    ])
    m[np.ix_(bending, bending)] = rhoA * L / 420.0 * np.array([
        [156.0, 22 * L, 54.0, -13 * L],
        [22 * L, 4 * L * L, 13 * L, -3 * L * L],
        [54.0, 13 * L, 156.0, -22 * L],
        [-13 * L, -3 * L * L, -22 * L, 4 * L * L],
    ])
    return k, m


def assemble_chain(k_e: np.ndarray, m_e: np.ndarray, n_elements: int,
                   sparse: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Assemble ``n_elements`` equal two-node elements joined end to end.

    The DOFs per node are ``k_e.shape[0] // 2``; global DOFs are numbered node by node,
    left to right (node ``i`` owns ``i*d .. i*d + d-1``), so K and M are banded (half-bandwidth
    ``2 d - 1``). Returns ``(K, M)`` of size ``(n_elements + 1) * d``: dense arrays, or
    ``scipy.sparse.csr_array`` with ``sparse=True`` (memory and time linear in the size).

    Examples
    --------
    >>> from vibrocontact import fe
    >>> K, M = fe.assemble_chain(*fe.bar_element(1.0, 1.0, 6.0), n_elements=2)
    >>> K
    array([[ 1., -1.,  0.],
           [-1.,  2., -1.],
           [ 0., -1.,  1.]])
    >>> M
    array([[2., 1., 0.],
           [1., 4., 1.],
           [0., 1., 2.]])
    """
    k_e, m_e = _finite_matrix("k_e", k_e), _finite_matrix("m_e", m_e)
    if k_e.shape != m_e.shape or k_e.shape[0] % 2:
        raise ValueError(f"k_e and m_e must be equal square matrices of even size, got {k_e.shape} and {m_e.shape}")
    n_elements = _integer("n_elements", n_elements, low=1)
    d = k_e.shape[0] // 2
    n = (n_elements + 1) * d
    if _flag("sparse", sparse):
        local = np.arange(2 * d)
        dofs = np.arange(n_elements)[:, None] * d + local[None, :]  # (elements, 2d)
        i = np.broadcast_to(dofs[:, :, None], (n_elements, 2 * d, 2 * d)).ravel()
        j = np.broadcast_to(dofs[:, None, :], (n_elements, 2 * d, 2 * d)).ravel()
        return tuple(sp.csr_array((np.broadcast_to(a, (n_elements, 2 * d, 2 * d)).ravel(),
                                   (i, j)), shape=(n, n)) for a in (k_e, m_e))
    K = np.zeros((n, n))
    M = np.zeros((n, n))
    for e in range(n_elements):
        span = slice(e * d, e * d + 2 * d)
        K[span, span] += k_e
        M[span, span] += m_e
    return K, M


def clamp(K: np.ndarray, M: np.ndarray, dofs) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Remove clamped (zero-displacement) DOFs.

    ``dofs``: indices of the clamped DOFs. Returns ``(K_reduced, M_reduced, kept)`` where
    ``kept`` holds the original index of each remaining DOF, in increasing order. Sparse
    ``K`` and ``M`` give sparse results (``csr_array``).

    Examples
    --------
    >>> from vibrocontact import fe
    >>> K, M = fe.assemble_chain(*fe.bar_element(1.0, 1.0, 6.0), n_elements=2)
    >>> K_r, M_r, kept = fe.clamp(K, M, [0])
    >>> kept
    array([1, 2])
    >>> K_r
    array([[ 2., -1.],
           [-1.,  1.]])
    """
    K, M = _finite_matrix("K", K, keep_sparse=True), _finite_matrix("M", M, keep_sparse=True)
    if K.shape != M.shape:
        raise ValueError(f"K and M must have the same shape, got {K.shape} and {M.shape}")
    n = K.shape[0]
    clamped = _dof_indices("dofs", dofs)
    if clamped.size and (clamped.min() < 0 or clamped.max() >= n):
        raise ValueError(f"clamped dofs must lie in 0..{n - 1}, got {clamped.tolist()}")
    kept = np.setdiff1d(np.arange(n), clamped)
    return (*(sp.csr_array(A[kept][:, kept]) if sp.issparse(A) else A[np.ix_(kept, kept)]
              for A in (K, M)), kept)


def bar_model(n_elements: int, length: float = 1.0, EA: float = 1.0, rhoA: float = 1.0,
              clamped_left: bool = False, sparse: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Uniform rod of ``n_elements`` equal bar elements; returns ``(M, K)``, dense, or
    ``scipy.sparse.csr_array`` (tridiagonal) with ``sparse=True``.

    DOFs are the axial node displacements [m], left to right, positive to the right.
    With ``clamped_left`` the left node is removed, so DOF 0 is the second node.

    Examples
    --------
    >>> from vibrocontact import fe
    >>> M, K = fe.bar_model(4, length=1.0, EA=1.0, rhoA=1.0)
    >>> M.shape, float(M.sum())  # the rod's whole mass rhoA l
    ((5, 5), 1.0)
    >>> fe.bar_model(4, clamped_left=True)[0].shape
    (4, 4)
    >>> M, K = fe.bar_model(100_000, sparse=True)  # 100,001 DOF in a few MB
    >>> type(K).__name__, K.nnz
    ('csr_array', 300001)
    """
    n_elements = _integer("n_elements", n_elements, low=1)
    clamped_left = _flag("clamped_left", clamped_left)
    length, EA, rhoA = _check_positive(length=length, EA=EA, rhoA=rhoA)
    k_e, m_e = bar_element(length / n_elements, EA, rhoA)
    K, M = assemble_chain(k_e, m_e, n_elements, sparse=sparse)
    if clamped_left:
        K, M, _ = clamp(K, M, [0])
    return M, K


def frame_model(n_elements: int, length: float, EA: float, EI: float, rhoA: float,
                clamped_left: bool = True, sparse: bool = False
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Straight uniform planar frame (rod + Euler-Bernoulli beam) along x; returns ``(M, K, dofs)``
    (``M``, ``K`` dense, or ``scipy.sparse.csr_array`` with ``sparse=True``).

    ``dofs[i] = (iu, iv, itheta)`` are the indices of node ``i``'s ``u``, ``v``, ``theta``
    in the returned matrices (node 0 at the left end), ``-1`` for a clamped DOF; so the
    tip DOFs are ``dofs[-1]``. Sign conventions as in :func:`frame_element`.

    Examples
    --------
    >>> from vibrocontact import fe
    >>> M, K, dofs = fe.frame_model(2, length=1.0, EA=10.0, EI=1.0, rhoA=1.0)
    >>> M.shape
    (6, 6)
    >>> dofs
    array([[-1, -1, -1],
           [ 0,  1,  2],
           [ 3,  4,  5]])
    """
    n_elements = _integer("n_elements", n_elements, low=1)
    clamped_left = _flag("clamped_left", clamped_left)
    length, EA, EI, rhoA = _check_positive(length=length, EA=EA, EI=EI, rhoA=rhoA)
    k_e, m_e = frame_element(length / n_elements, EA, EI, rhoA)
    K, M = assemble_chain(k_e, m_e, n_elements, sparse=sparse)
    index = np.arange(K.shape[0])
    if clamped_left:
        K, M, kept = clamp(K, M, [0, 1, 2])
        index = np.full(index.size, -1)
        index[kept] = np.arange(kept.size)
    return M, K, index.reshape(n_elements + 1, 3)


def paper_bar_properties(m: float = 1.0, k: float = 1.0, length: float = 1.0) -> tuple[float, float]:
    """``(EA, rhoA)`` of a rod of ``length`` whose paper's units are ``m`` and ``k``.

    Inverts ``m = rhoA l/3`` [kg], ``k = 4 EA/l`` [N/m] (paper, after eq. 19):
    ``EA = k l/4``, ``rhoA = 3 m/l``. With ``m = k = 1`` the one-element rod's elastic mode
    is at ``omega = 1`` rad per unit time.

    Examples
    --------
    >>> from vibrocontact import fe
    >>> EA, rhoA = fe.paper_bar_properties(m=1.0, k=1.0, length=1.0)
    >>> EA, rhoA
    (0.25, 3.0)
    >>> M, K = fe.bar_model(1, 1.0, EA, rhoA)
    >>> fe.natural_frequencies(M, K).round(12) + 0.0  # the rigid mode and omega = 1
    array([0., 1.])
    """
    m, k, length = _check_positive(m=m, k=k, length=length)
    return k * length / 4.0, 3.0 * m / length


def mass_damping(M, mu_over_m: float):
    """Mass-proportional damping ``C = (mu/m) M`` [N s/m], the paper's choice (mu/m in 1/s).

    It damps mode ``i`` with ratio ``zeta_i = (mu/m) / (2 omega_i)`` and also brakes rigid
    motion (a free rod sliding at speed V feels the force ``(mu/m) m_total V``).
    ``mu_over_m`` must be a finite number >= 0.

    Examples
    --------
    >>> import numpy as np
    >>> from vibrocontact import fe
    >>> fe.mass_damping(np.diag([1.0, 2.0]), 0.1)
    array([[0.1, 0. ],
           [0. , 0.2]])
    """
    M = _finite_matrix("M", M, keep_sparse=True)
    return _real("mu_over_m", mu_over_m, low=0.0) * M


def stiffness_damping(K, c: float):
    """Stiffness-proportional damping ``C = c K`` (``c`` in s): ``zeta_i = c omega_i / 2``.

    Leaves rigid-body motion undamped. ``c`` must be a finite number >= 0.

    Examples
    --------
    >>> from vibrocontact import fe
    >>> M, K = fe.bar_model(1)
    >>> fe.stiffness_damping(K, 0.01)
    array([[ 0.01, -0.01],
           [-0.01,  0.01]])
    """
    K = _finite_matrix("K", K, keep_sparse=True)
    return _real("c", c, low=0.0) * K


def rayleigh_coefficients(mode1: tuple[float, float], mode2: tuple[float, float]) -> tuple[float, float]:
    """``(alpha, beta)`` of ``C = alpha M + beta K`` giving two modes prescribed damping ratios.

    ``mode1 = (omega1, zeta1)``, ``mode2 = (omega2, zeta2)``, omega in rad/s (distinct, > 0).
    Solves ``zeta_i = alpha/(2 omega_i) + beta omega_i / 2``; alpha in 1/s, beta in s.
    The ratios must be finite and >= 0.

    Examples
    --------
    >>> from vibrocontact import fe
    >>> alpha, beta = fe.rayleigh_coefficients((1.0, 0.05), (10.0, 0.05))
    >>> round(alpha, 12), round(beta, 12)
    (0.090909090909, 0.009090909091)
    """
    (w1, z1), (w2, z2) = _mode("mode1", mode1), _mode("mode2", mode2)
    if math.isclose(w1, w2):
        raise ValueError(f"mode1 and mode2 need two distinct frequencies, got {w1} and {w2}")
    A = np.array([[1.0 / (2 * w1), w1 / 2], [1.0 / (2 * w2), w2 / 2]])
    alpha, beta = np.linalg.solve(A, [z1, z2])
    return float(alpha), float(beta)


def rayleigh_damping(M, K, mode1: tuple[float, float], mode2: tuple[float, float]):
    """Rayleigh damping ``C = alpha M + beta K`` with ``mode1 = (omega1, zeta1)`` and
    ``mode2 = (omega2, zeta2)`` damped at exactly those ratios (see :func:`rayleigh_coefficients`).

    Examples
    --------
    >>> from vibrocontact import fe
    >>> M, K = fe.bar_model(6, clamped_left=True)
    >>> w = fe.natural_frequencies(M, K, 2)
    >>> C = fe.rayleigh_damping(M, K, (w[0], 0.02), (w[1], 0.02))
    >>> fe.modal_damping_ratios(M, K, C, 2).round(12)
    array([0.02, 0.02])
    """
    mats = _same_square(keep_sparse=True, M=M, K=K)
    alpha, beta = rayleigh_coefficients(mode1, mode2)
    return alpha * mats["M"] + beta * mats["K"]


def modal_damping_ratios(M, K, C, count: int | None = None) -> np.ndarray:
    """Damping ratios ``zeta_i = phi_i^T C phi_i / (2 omega_i)`` of the lowest undamped modes.

    ``phi_i`` are M-orthonormal; exact for classical (e.g. Rayleigh) damping, the diagonal
    approximation otherwise. Rigid-body modes (``omega ~ 0``) get ``nan``.

    Examples
    --------
    >>> from vibrocontact import fe
    >>> M, K = fe.bar_model(2)
    >>> fe.modal_damping_ratios(M, K, fe.mass_damping(M, 0.1))  # rigid, then 0.1/(2 omega_i)
    array([       nan, 0.01443376, 0.00721688])
    """
    mats = _same_square(M=M, K=K, C=C)
    M, K, C = mats["M"], mats["K"], mats["C"]
    omega, shapes = natural_modes(M, K, count)
    modal_C = np.einsum("ji,jk,ki->i", shapes, C, shapes)
    # a rigid mode's omega is the root of a round-off eigenvalue, ~ sqrt(eps) of the scale
    scale = max(omega.max(), math.sqrt(np.abs(K).max() / np.abs(M).max()), 1e-300)
    rigid = omega <= 1e-6 * scale
    return np.where(rigid, np.nan, modal_C / (2 * np.where(rigid, 1.0, omega)))


def natural_modes(M, K, count: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Lowest ``count`` (all if None) undamped modes: ``(omega, shapes)``.

    ``omega`` [rad/s] ascending; rigid-body modes come out as ~0 (negative round-off
    eigenvalues are clipped to 0). ``shapes[:, i]`` is M-orthonormal. Dense ``eigh``.
    ``M`` must be symmetric positive definite, ``count`` an integer in ``1..n`` or None.

    Examples
    --------
    >>> import numpy as np
    >>> from vibrocontact import fe
    >>> omega, shapes = fe.natural_modes(np.eye(2), np.diag([4.0, 1.0]))
    >>> omega
    array([1., 2.])
    >>> np.abs(shapes)
    array([[0., 1.],
           [1., 0.]])
    """
    arrays = _same_square(M=M, K=K)
    M, K = arrays["M"], arrays["K"]
    n = K.shape[0]
    count = n if count is None else _integer("count", count)
    if not 1 <= count <= n:
        raise ValueError(f"count must lie in 1..{n}, got {count}")
    try:
        w2, shapes = scipy.linalg.eigh(K, M, subset_by_index=[0, count - 1])
    except np.linalg.LinAlgError:
        raise ValueError("M must be symmetric positive definite") from None
    return np.sqrt(np.clip(w2, 0.0, None)), shapes


def natural_frequencies(M, K, count: int | None = None) -> np.ndarray:
    """Lowest ``count`` natural frequencies [rad/s], ascending, rigid-body modes as ~0.

    Examples
    --------
    >>> from vibrocontact import fe
    >>> M, K = fe.bar_model(40, length=1.0, EA=1.0, rhoA=1.0, clamped_left=True)
    >>> fe.natural_frequencies(M, K, 2).round(4)  # continuum: (2k - 1) pi/2 = 1.5708, 4.7124
    array([1.5709, 4.7151])
    """
    return natural_modes(M, K, count)[0]


def _finite_matrix(name: str, A, keep_sparse: bool = False) -> np.ndarray:
    """Float copy of a square matrix of finite real numbers: dense, or with ``keep_sparse`` a
    scipy.sparse input stays sparse (``csr_array``, checked without densifying)."""
    if keep_sparse and sp.issparse(A):
        if A.dtype.kind not in "iuf":
            raise TypeError(f"{name} must hold real numbers, got dtype {A.dtype}")
        A = sp.csr_array(A, dtype=float, copy=True)
        if A.ndim != 2 or A.shape[0] != A.shape[1] or A.shape[0] == 0:
            raise ValueError(f"{name} must be a non-empty square matrix, got shape {A.shape}")
        if not np.all(np.isfinite(A.data)):
            raise ValueError(f"{name} has non-finite entries")
        return A
    A = _real_array(name, A)
    if A.ndim != 2 or A.shape[0] != A.shape[1] or A.shape[0] == 0:
        raise ValueError(f"{name} must be a non-empty square matrix, got shape {A.shape}")
    if not np.all(np.isfinite(A)):
        raise ValueError(f"{name} has non-finite entries")
    return A


def _same_square(keep_sparse: bool = False, **mats) -> dict:
    out = {name: _finite_matrix(name, A, keep_sparse) for name, A in mats.items()}
    shapes = {A.shape for A in out.values()}
    if len(shapes) > 1:
        raise ValueError(f"{', '.join(out)} must have the same shape, got "
                         f"{', '.join(str(A.shape) for A in out.values())}")
    return out


def _dof_indices(name: str, dofs) -> np.ndarray:
    """Sorted unique integer indices from an int or a sequence of ints."""
    if dofs is None or isinstance(dofs, (str, bytes)):
        raise TypeError(f"{name} must be integer DOF indices, got {dofs!r}")
    arr = np.asarray(dofs)
    if arr.size == 0:
        return np.zeros(0, dtype=int)
    if arr.dtype.kind not in "iu":
        raise TypeError(f"{name} must be integer DOF indices, got {arr.ravel().tolist()!r}")
    return np.unique(arr.astype(int).ravel())


def _mode(name: str, mode) -> tuple[float, float]:
    if isinstance(mode, (str, bytes)) or not hasattr(mode, "__len__") or len(mode) != 2:
        raise TypeError(f"{name} must be a pair (omega, zeta) of numbers, got {mode!r}")
    return (_real(f"{name} omega", mode[0], low=0.0, low_open=True),
            _real(f"{name} zeta", mode[1], low=0.0))


def _check_positive(**values: float) -> list[float]:
    """Each value as a float, checked to be a finite number > 0."""
    return [_real(name, value, low=0.0, low_open=True) for name, value in values.items()]
