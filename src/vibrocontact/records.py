"""The records that the compiled time loops take: a few named groups instead of ~70 arrays.

Each is a ``NamedTuple`` of arrays (and a flag or two), which numba passes and unpacks at no
cost. :func:`vibrocontact.problem.prepare` builds :class:`PairArrays`, :class:`GridLoads` and
:class:`Bands` once per problem; a family's set-up builds its :class:`StepMatrices` (and the
constraint family its :class:`MassRows`); the driver hands every loop the :class:`SavedRows` of
its :class:`~vibrocontact.result.RunArrays`. Shapes: ``n`` DOFs, ``c`` pairs, ``N`` steps,
``p`` the half-bandwidth, ``K`` the load's signals, ``R`` the saved rows.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np


class PairArrays(NamedTuple):
    """The contact pairs, one entry per pair j (all ``(c,)``). Pair j owns rows ``2j`` (normal)
    and ``2j + 1`` (tangent) of the problem's contact rows."""

    kind: np.ndarray  #: int64: NORMAL (a constraint pair) or PRESCRIBED (a given normal force)
    has_t: np.ndarray  #: bool: the pair has a tangent row
    kf: np.ndarray  #: Coulomb's sliding coefficient k_f (dimensionless)
    ks: np.ndarray  #: static coefficient k_s >= k_f
    gap: np.ndarray  #: the gap g: the pair closes where ``normal @ u = gap`` (length)
    wsurf: np.ndarray  #: the surface's velocity along the tangent row (length / time)
    cgamma: np.ndarray  #: the continuous friction part (20): gamma, then its curve a, b, beta
    ca: np.ndarray
    cb: np.ndarray
    cbeta: np.ndarray


class GridLoads(NamedTuple):
    """What is given on the time grid ``t_k = k dt``: the external load and the prescribed
    normal forces."""

    mode: int  #: 0 no load, 1 tabulated (``grid``), 2 separable (``vectors @ signals[k]``)
    grid: np.ndarray  #: (N + 1, n) ``R(t_k)`` when mode 1, else (1, n) zeros (force)
    vectors: np.ndarray  #: (n, K) the spatial vectors of a separable load when mode 2
    signals: np.ndarray  #: (N + 1, K) their signals on the grid when mode 2
    normal_forces: np.ndarray  #: (N + 1, c) prescribed F_N (force); (1, c) zeros when none


class Bands(NamedTuple):
    """The structure's matrices in lower band storage ``S[d, j] = a[j + d, j]``,
    ``(p + 1, n)``, in the problem's DOF order."""

    Ms: np.ndarray  #: mass M
    Cs: np.ndarray  #: damping C
    Ks: np.ndarray  #: stiffness K
    Lm: np.ndarray  #: the banded Cholesky factor of M
    has_damping: bool  #: C has a non-zero entry


class StepMatrices(NamedTuple):
    """A family's step: the factor of its step matrix and the matrix's response to the contact
    rows."""

    factor: np.ndarray  #: banded Cholesky factor of the step matrix (GN22: M + b1 C + b0 K)
    rows: np.ndarray  #: (2c, n) the contact rows
    Y: np.ndarray  #: (n, 2c) the step matrix's solve of ``rows.T``
    D: np.ndarray  #: (2c, 2c) ``rows @ Y``, the step's Delassus matrix


class MassRows(NamedTuple):
    """The mass matrix's responses to the contact rows (the constraint family's velocity and
    acceleration jumps)."""

    Z: np.ndarray  #: (n, 2c) ``M^-1 rows.T``
    CZ: np.ndarray  #: (n, 2c) ``M^-1 C Z``
    DM: np.ndarray  #: (2c, 2c) ``rows @ Z``
    DCZ: np.ndarray  #: (2c, 2c) ``rows @ CZ``


class SavedRows(NamedTuple):
    """Where a loop stores: the saved rows (``R`` of them), which steps are kept, and the
    running reductions over every step (:func:`vibrocontact.loop_parts.keep_step`)."""

    U: np.ndarray  #: (R, n) displacements
    V: np.ndarray  #: (R, n) velocities
    A: np.ndarray  #: (R, n) accelerations
    ST: np.ndarray  #: (R, c) state: 0 open, 1 stick, 2 slip
    SG: np.ndarray  #: (R, c) slip sign
    FN: np.ndarray  #: (R, c) normal force
    FT: np.ndarray  #: (R, c) tangent force
    SN: np.ndarray  #: (R, c) normal impulse of the step
    STI: np.ndarray  #: (R, c) tangent impulse of the step
    L0: np.ndarray  #: (R, 2c) the multipliers lambda0 (constraint family only)
    L1: np.ndarray  #: (R, 2c) the multipliers lambda1
    ITERS: np.ndarray  #: (R,) iterations of each step
    plan: np.ndarray  #: ``[nsteps, stride]`` (:class:`vibrocontact.result.SavePlan`)
    keep: np.ndarray  #: the kept steps when ``stride == 0``
    ext: np.ndarray  #: (2, n) min and max of each DOF over every step
    ext_step: np.ndarray  #: (2, n) their first steps
    pair_tot: np.ndarray  #: (2, c) sums of the normal and tangent step impulses
    pair_cnt: np.ndarray  #: (2, c) impacts, and the last state
    iter_hist: np.ndarray  #: steps by iteration count
