"""Finite elements for rods and planar frames: element matrices, assembly, clamping, damping.

Plain functions returning dense ``numpy`` arrays (the models of this project have at most a
few hundred DOF; the integrator accepts dense or sparse). Units are whatever consistent set
the caller uses: lengths in m, ``EA`` in N, ``EI`` in N m^2, ``rhoA`` in kg/m give K in N/m,
M in kg, frequencies in rad/s. Displacements are positive along the element's axis (``u``)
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


def bar_element(length: float, EA: float, rhoA: float) -> tuple[np.ndarray, np.ndarray]:
    """Axial (rod) element with linear shape functions and consistent mass.

    Parameters: ``length`` l [m], axial stiffness ``EA`` [N], mass per length ``rhoA`` [kg/m].
    Returns ``(k, m)``, 2x2 arrays for the DOFs ``(u1, u2)`` [m], axial displacements positive
    along the rod: ``k = EA/l [[1,-1],[-1,1]]`` [N/m], ``m = rhoA l/6 [[2,1],[1,2]]`` [kg].
    """
    _check_positive(length=length, EA=EA, rhoA=rhoA)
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
    """
    _check_positive(length=length, EA=EA, EI=EI, rhoA=rhoA)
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


def assemble_chain(k_e: np.ndarray, m_e: np.ndarray, n_elements: int) -> tuple[np.ndarray, np.ndarray]:
    """Assemble ``n_elements`` equal two-node elements joined end to end.

    The DOFs per node are ``k_e.shape[0] // 2``; global DOFs are numbered node by node,
    left to right (node ``i`` owns ``i*d .. i*d + d-1``), so K and M are banded.
    Returns dense ``(K, M)`` of size ``(n_elements + 1) * d`` (dense is deliberate: the
    models here are small; wrap in ``scipy.sparse.csr_array`` if needed).
    """
    k_e = np.asarray(k_e, dtype=float)
    m_e = np.asarray(m_e, dtype=float)
    if k_e.shape != m_e.shape or k_e.ndim != 2 or k_e.shape[0] != k_e.shape[1] or k_e.shape[0] % 2:
        raise ValueError(f"k_e and m_e must be equal square matrices of even size, got {k_e.shape} and {m_e.shape}")
    if int(n_elements) != n_elements or n_elements < 1:
        raise ValueError(f"n_elements must be a positive integer, got {n_elements!r}")
    n_elements = int(n_elements)
    d = k_e.shape[0] // 2
    n = (n_elements + 1) * d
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
    ``kept`` holds the original index of each remaining DOF, in increasing order.
    """
    n = K.shape[0]
    clamped = np.unique(np.asarray(dofs, dtype=int).ravel())
    if clamped.size and (clamped.min() < 0 or clamped.max() >= n):
        raise ValueError(f"clamped dofs must lie in 0..{n - 1}, got {clamped.tolist()}")
    kept = np.setdiff1d(np.arange(n), clamped)
    return K[np.ix_(kept, kept)], M[np.ix_(kept, kept)], kept


def bar_model(n_elements: int, length: float = 1.0, EA: float = 1.0, rhoA: float = 1.0,
              clamped_left: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Uniform rod of ``n_elements`` equal bar elements; returns ``(M, K)`` (dense).

    DOFs are the axial node displacements [m], left to right, positive to the right.
    With ``clamped_left`` the left node is removed, so DOF 0 is the second node.
    """
    k_e, m_e = bar_element(length / n_elements, EA, rhoA)
    K, M = assemble_chain(k_e, m_e, n_elements)
    if clamped_left:
        K, M, _ = clamp(K, M, [0])
    return M, K


def frame_model(n_elements: int, length: float, EA: float, EI: float, rhoA: float,
                clamped_left: bool = True) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Straight uniform planar frame (rod + Euler-Bernoulli beam) along x; returns ``(M, K, dofs)``.

    ``dofs[i] = (iu, iv, itheta)`` are the indices of node ``i``'s ``u``, ``v``, ``theta``
    in the returned matrices (node 0 at the left end), ``-1`` for a clamped DOF; so the
    tip DOFs are ``dofs[-1]``. Sign conventions as in :func:`frame_element`.
    """
    k_e, m_e = frame_element(length / n_elements, EA, EI, rhoA)
    K, M = assemble_chain(k_e, m_e, n_elements)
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
    """
    _check_positive(m=m, k=k, length=length)
    return k * length / 4.0, 3.0 * m / length


def mass_damping(M, mu_over_m: float):
    """Mass-proportional damping ``C = (mu/m) M`` [N s/m], the paper's choice (mu/m in 1/s).

    It damps mode ``i`` with ratio ``zeta_i = (mu/m) / (2 omega_i)`` and also brakes rigid
    motion (a free rod sliding at speed V feels the force ``(mu/m) m_total V``).
    """
    return mu_over_m * M


def stiffness_damping(K, c: float):
    """Stiffness-proportional damping ``C = c K`` (``c`` in s): ``zeta_i = c omega_i / 2``.

    Leaves rigid-body motion undamped.
    """
    return c * K


def rayleigh_coefficients(mode1: tuple[float, float], mode2: tuple[float, float]) -> tuple[float, float]:
    """``(alpha, beta)`` of ``C = alpha M + beta K`` giving two modes prescribed damping ratios.

    ``mode1 = (omega1, zeta1)``, ``mode2 = (omega2, zeta2)``, omega in rad/s (distinct, > 0).
    Solves ``zeta_i = alpha/(2 omega_i) + beta omega_i / 2``; alpha in 1/s, beta in s.
    """
    (w1, z1), (w2, z2) = mode1, mode2
    if w1 <= 0 or w2 <= 0 or math.isclose(w1, w2):
        raise ValueError(f"need two distinct positive frequencies, got {w1} and {w2}")
    A = np.array([[1.0 / (2 * w1), w1 / 2], [1.0 / (2 * w2), w2 / 2]])
    alpha, beta = np.linalg.solve(A, [z1, z2])
    return float(alpha), float(beta)


def rayleigh_damping(M, K, mode1: tuple[float, float], mode2: tuple[float, float]):
    """Rayleigh damping ``C = alpha M + beta K`` with ``mode1 = (omega1, zeta1)`` and
    ``mode2 = (omega2, zeta2)`` damped at exactly those ratios (see :func:`rayleigh_coefficients`)."""
    alpha, beta = rayleigh_coefficients(mode1, mode2)
    return alpha * M + beta * K


def modal_damping_ratios(M, K, C, count: int | None = None) -> np.ndarray:
    """Damping ratios ``zeta_i = phi_i^T C phi_i / (2 omega_i)`` of the lowest undamped modes.

    ``phi_i`` are M-orthonormal; exact for classical (e.g. Rayleigh) damping, the diagonal
    approximation otherwise. Rigid-body modes (``omega ~ 0``) get ``nan``.
    """
    omega, shapes = natural_modes(M, K, count)
    modal_C = np.einsum("ji,jk,ki->i", shapes, _dense(C), shapes)
    rigid = omega <= 1e-8 * max(omega.max(), 1e-300)
    return np.where(rigid, np.nan, modal_C / (2 * np.where(rigid, 1.0, omega)))


def natural_modes(M, K, count: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Lowest ``count`` (all if None) undamped modes: ``(omega, shapes)``.

    ``omega`` [rad/s] ascending; rigid-body modes come out as ~0 (negative round-off
    eigenvalues are clipped to 0). ``shapes[:, i]`` is M-orthonormal. Dense ``eigh``.
    """
    M = _dense(M)
    K = _dense(K)
    n = K.shape[0]
    count = n if count is None else int(count)
    if not 1 <= count <= n:
        raise ValueError(f"count must lie in 1..{n}, got {count}")
    w2, shapes = scipy.linalg.eigh(K, M, subset_by_index=[0, count - 1])
    return np.sqrt(np.clip(w2, 0.0, None)), shapes


def natural_frequencies(M, K, count: int | None = None) -> np.ndarray:
    """Lowest ``count`` natural frequencies [rad/s], ascending, rigid-body modes as ~0."""
    return natural_modes(M, K, count)[0]


def _dense(A) -> np.ndarray:
    return A.toarray() if hasattr(A, "toarray") else np.asarray(A, dtype=float)


def _check_positive(**values: float) -> None:
    for name, value in values.items():
        if not value > 0:
            raise ValueError(f"{name} must be positive, got {value!r}")
