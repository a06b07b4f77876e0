"""The energy ledger of a run and the growth check every method family applies.

A passive system (no moving belt, no falling branch of the continuous friction law) must not
gain mechanical energy beyond the work of its loads. :func:`energy_growth` measures the rise of
the balance ``E - W`` above its running minimum over the whole run, and :func:`check_energy`
warns :class:`~vibrocontact.EnergyGrowthWarning` when it exceeds a tolerance. Energies are in the
model's units (mass x length^2 / time^2).
"""
from __future__ import annotations

import math
import warnings

import numpy as np
from numba import njit

from .result import EnergyGrowthWarning, caller_stacklevel


def band_quadratic(S: np.ndarray, X: np.ndarray) -> np.ndarray:
    """``x^T A x`` for every row ``x`` of ``X`` with ``A`` symmetric in lower band storage ``S``
    (``S[d, i] = A[i + d, i]``)."""
    X = np.asarray(X, dtype=float)
    out = np.empty(X.shape[0])
    _band_quadratic_rows(np.asarray(S, dtype=float), X, out, row_block(X.shape[1]))
    return out


def row_block(n: int) -> np.ndarray:
    """Scratch for a block of rows of ``n`` entries, transposed (:func:`_quadratic_rows`): 64
    rows, fewer for long rows (256 KB at most, 8 rows at least)."""
    return np.empty((n, max(8, min(64, 32768 // max(n, 1)))))


@njit(cache=True, error_model="numpy", _nrt=False)
def _band_quadratic_rows(S, X, out, block):
    # one pass over the rows in compiled code: numpy's band-by-band products allocate
    # temporaries of the whole history and were a sixth of a long run's call
    _quadratic_rows(S, X, out, block)


@njit(cache=True, error_model="numpy", _nrt=False, inline="always")
def _quadratic_rows(S, X, out, block):
    """``out[k] = x^T A x`` of every row ``k`` of ``X``, each summed over the DOFs in order (a
    DOF's diagonal term, then its off-diagonal ones). A block of rows at a time is copied
    transposed into ``block`` (``(n, rows)``), and the rows are the innermost loop: their sums
    are independent and now contiguous, so they run side by side in vector registers, each
    with the additions of its own sum in its own order (row after row, each addition waits on
    the one before it: three times the time)."""
    rows, n = X.shape
    p = S.shape[0]
    size = block.shape[1]
    for first in range(0, rows, size):
        m = min(size, rows - first)
        for k in range(m):
            for i in range(n):
                block[i, k] = X[first + k, i]
        sums = out[first:first + m]
        for k in range(m):
            sums[k] = 0.0
        for i in range(n):
            diagonal = S[0, i]
            xi = block[i]
            for k in range(m):
                sums[k] += diagonal * xi[k] * xi[k]
            for d in range(1, min(p, n - i)):
                twice = 2.0 * S[d, i]
                xd = block[i + d]
                for k in range(m):
                    sums[k] += twice * xi[k] * xd[k]


def mechanical_energy(problem, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Kinetic plus strain energy ``v M v / 2 + u K u / 2`` at each saved time (energy units)."""
    return 0.5 * band_quadratic(problem.bands.Ms, v) + 0.5 * band_quadratic(problem.bands.Ks, u)


def load_work(problem, u: np.ndarray) -> np.ndarray:
    """Work of the external load from t = 0, trapezoidal in time: ``sum (R_n + R_n+1)/2 . du``.

    For the trapezoidal rule this is the exact discrete energy input of a linear system.
    """
    k = u.shape[0]
    out = np.zeros(k)
    if problem.loads.mode != 0 and k >= 2:
        _load_work_rows(problem.loads, np.asarray(u, dtype=float), out)
    return out


@njit(cache=True, error_model="numpy", _nrt=False)
def _load_work_rows(loads, u, out):
    # in compiled code: numpy formed the whole load history and its differences first
    work = 0.0
    for s in range(1, u.shape[0]):
        work += _step_load_work(loads, u, s)
        out[s] = work


@njit(cache=True, error_model="numpy", _nrt=False, inline="always")
def _step_load_work(loads, u, s):
    """The load's work over step ``s`` (from row ``s - 1`` to row ``s`` of ``u``), trapezoidal."""
    load_mode, load_grid, load_vecs, load_sig = loads.mode, loads.grid, loads.vectors, loads.signals
    dw = 0.0
    for i in range(u.shape[1]):
        if load_mode == 1:
            r0, r1 = load_grid[s - 1, i], load_grid[s, i]
        else:
            r0 = 0.0
            r1 = 0.0
            for q in range(load_vecs.shape[1]):
                r0 += load_vecs[i, q] * load_sig[s - 1, q]
                r1 += load_vecs[i, q] * load_sig[s, q]
        dw += 0.5 * (r0 + r1) * (u[s, i] - u[s - 1, i])
    return dw


@njit(cache=True, error_model="numpy", _nrt=False)
def _balance_rows(Ms, Ks, u, v, stored, loads, balance, strain, block):
    """``balance = E - W`` in compiled code, with ``E`` and ``W`` exactly as
    :func:`mechanical_energy` (plus ``stored`` when it has a row per saved time) and
    :func:`load_work` form them (``strain``: scratch of a row per saved time, ``block`` that of
    :func:`_quadratic_rows`). Returns
    ``(finite, E[0], max |E|, max |W|)``: ``finite`` is False when an ``E`` or ``W`` is not
    finite (then the rest is meaningless)."""
    _quadratic_rows(Ms, v, balance, block)  # the kinetic energy's sums, for now
    _quadratic_rows(Ks, u, strain, block)
    with_stored = stored.shape[0] > 0
    with_load = loads.mode != 0
    work = 0.0
    e_first, e_max, w_max = 0.0, 0.0, 0.0
    for k in range(u.shape[0]):
        e = 0.5 * balance[k] + 0.5 * strain[k]
        if with_stored:
            e = e + stored[k]
        if with_load and k >= 1:
            work += _step_load_work(loads, u, k)
        if not (np.isfinite(e) and np.isfinite(work)):
            return False, 0.0, 0.0, 0.0
        if k == 0:
            e_first = e
        e_max = max(e_max, abs(e))
        w_max = max(w_max, abs(work))
        balance[k] = e - work
    return True, e_first, e_max, w_max


def _trivial_growth(balance: np.ndarray, scale: float) -> float | None:
    """The growth of a history too short or without scale to judge (0), or not finite (inf);
    None when it must be measured."""
    if balance.size < 2 or (scale <= 0.0 and np.isfinite(balance).all()):
        return 0.0
    if not np.isfinite(balance).all():
        return math.inf
    return None


def balance_growth(balance: np.ndarray, scale: float, window: int | None = None) -> float:
    """Growth of an energy balance history ``E - W`` (which a passive scheme keeps from rising):
    the largest rise of its envelope (maximum over windows of ``window`` samples, by default a
    quarter of the run) above the running minimum of that envelope,
    ``max_k (B_k - min_{i<=k} B_i)``, relative to ``scale``.

    ``window = 1`` watches the balance itself: energy created at any step counts, measured from
    the lowest value reached before it (energy lost to friction or impacts is not credited
    against energy created later). That is for a scheme whose free step conserves the balance
    exactly (the trapezoidal rule). A longer window keeps the bounded oscillation of the
    measured energy of other schemes from counting, at a price: a rise inside the first window
    is not seen (the first envelope value already holds it). Negative values (no rise at all)
    are the largest fall per step, ``max_k (B_k - B_{k-1})`` when every step falls.
    """
    trivial = _trivial_growth(balance, scale)
    if trivial is not None:
        return trivial
    w = max(1, balance.size // 4) if window is None else max(1, int(window))
    rise, step_rise = _envelope_rise(balance, w, np.empty(balance.size, np.int64))
    if rise > 0.0:
        return rise / scale
    return step_rise / scale


@njit(cache=True, error_model="numpy", _nrt=False)
def _envelope_rise(balance, w, queue):
    """``(max_k (env_k - min_{i<=k} env_i), max_k (env_k - env_{k-1}))`` of the envelope
    ``env_j = max(balance[j:j + w])``, ``1 <= w <= k``, ``j = 0..k - w`` (the second 0 for a
    single window); ``balance`` finite, at least 2 rows; ``queue`` scratch of its size.

    The envelope keeps the bounded oscillation of the measured energy of GN22 near its
    stability limit or with beta0 != 1/2 (it conserves a modified energy) from counting; a
    trend or a jump after the first window shows in it, measured from the lowest envelope
    before it. The window maxima come from a monotone queue of candidate indices, O(k) (not
    O(k w): a window of a quarter of a 10^4-step run costs more than the run's other checks
    together); maxima and differences of the same numbers, so the values are those of the
    definition exactly."""
    k = balance.size
    w = min(w, k)
    # queue[head:tail]: indices of decreasing values, the window's maximum first
    head, tail = 0, 0
    rise, step_rise = 0.0, -np.inf
    lowest, previous = 0.0, 0.0
    for i in range(k):
        while tail > head and balance[queue[tail - 1]] <= balance[i]:
            tail -= 1
        queue[tail] = i
        tail += 1
        j = i - w + 1  # the window balance[j:i + 1] is full from i = w - 1 on
        if j < 0:
            continue
        if queue[head] < j:
            head += 1
        env = balance[queue[head]]
        if j == 0:
            lowest = env
        else:
            lowest = min(lowest, env)
            step_rise = max(step_rise, env - previous)
        rise = max(rise, env - lowest)
        previous = env
    return rise, (step_rise if k - w >= 1 else 0.0)


def quarter_growth(balance: np.ndarray, scale: float) -> float:
    """The largest value of ``balance`` over the last quarter of the run minus its largest value
    over the first quarter, relative to ``scale``: a measure of unbounded growth (an unstable
    step) that ignores any bounded oscillation, e.g. of the measured energy of the explicit
    central difference near its limit. Not a watch of energy created at some step (that is
    :func:`balance_growth`)."""
    trivial = _trivial_growth(balance, scale)
    if trivial is not None:
        return trivial
    k = balance.size
    w = max(1, k // 4)
    return float((balance[-w:].max() - balance[:w].max()) / scale)


def energy_growth(problem, u, v, stored=None, window: int | None = None,
                  contact_force: float = 0.0) -> float:
    """:func:`balance_growth` of ``E - W`` (with its ``window``), ``E`` = kinetic + strain +
    ``stored`` (contact-spring energy per saved time), ``W`` the load work; relative to the
    run's energy scale. ``contact_force``: the run's largest normal force, which sets a floor
    of round-off (:func:`contact_round_off`).

    Positive values are energy created by the scheme. Returns NaN for an active system (a moving
    belt can feed energy through friction).
    """
    if np.any(problem.per_pair.wsurf != 0.0) or np.any(problem.per_pair.cgamma > 0.0):
        return math.nan  # a belt, or the falling branch of (20), can feed energy in
    u, v = (np.asarray(x, dtype=float) for x in (u, v))
    rows = u.shape[0]
    stored = _NO_ROWS if stored is None else np.asarray(stored, dtype=float)[:rows]
    balance = np.empty(rows)
    bands = problem.bands
    finite, e_first, e_max, w_max = _balance_rows(bands.Ms, bands.Ks, u, v, stored,
                                                  problem.loads, balance, np.empty(rows),
                                                  row_block(u.shape[1]))
    if not finite:
        return math.inf
    scale = max(abs(e_first), e_max, w_max, 1e-9 * natural_energy(problem),
                contact_round_off(problem, contact_force))
    return balance_growth(balance, scale, window)


def contact_round_off(problem, contact_force: float) -> float:
    """The energy the round-off of contact forces of size ``contact_force`` can move in a run:
    ``1e-12 (F dt |n|)^2 / m``, ``m`` the smallest mass on M's diagonal and ``|n|`` the largest
    row entry. Where forces far above the load cancel (a structure held in a thin wedge's apex),
    the motion is their balance's round-off, and so is the energy of a structure held at rest."""
    if not (math.isfinite(contact_force) and contact_force > 0.0) or problem.rows.size == 0:
        return 0.0
    impulse = contact_force * problem.dt * float(np.abs(problem.rows).max())
    return 1e-12 * impulse * impulse / float(problem.bands.Ms[0].min(initial=1.0))


_NO_ROWS = np.zeros(0)


def natural_energy(problem) -> float:
    """An energy scale of the problem independent of its motion: the strain energy the largest load
    or prescribed normal force would store in the stiffest DOF, or give a free mass in the run's
    duration. Keeps the growth check from judging round-off of a structure at rest."""
    loads, bands = problem.loads, problem.bands
    if loads.mode == 1:
        force = float(np.abs(loads.grid).max(initial=0.0))
    elif loads.mode == 2:
        # column by column: numpy's max along axis 0 of a tall (steps, k) array with few
        # columns is ~20 times slower (2 ms for a 55000-step grid)
        signal = np.array([np.abs(column).max(initial=0.0) for column in loads.signals.T])
        force = float((signal * np.abs(loads.vectors).max(axis=0, initial=0.0))
                      .max(initial=0.0))
    else:
        force = 0.0
    force = max(force, float(np.abs(loads.normal_forces).max(initial=0.0)
                             * problem.per_pair.kf.max(initial=0.0)))
    k = float(bands.Ks[0].max(initial=0.0))
    m = float(bands.Ms[0].min(initial=1.0))
    duration = problem.t_end  # not problem.t: that allocates the whole grid
    return (force * force / k if k > 0 else 0.0) + (force * duration) ** 2 / m


def check_energy(problem, result, tolerance: float, stored=None, method: str = "",
                 window: int | None = None) -> float:
    """Warn :class:`EnergyGrowthWarning` when :func:`energy_growth` (with its ``window``)
    exceeds ``tolerance`` (the warning names the caller outside the package)."""
    forces = np.abs(result.normal_force)
    force = float(forces.max(initial=0.0, where=np.isfinite(forces)))
    growth = energy_growth(problem, result.u, result.v, stored, window, force)
    if growth > tolerance:
        warnings.warn(f"{method}: the mechanical energy of this passive system grew by "
                      f"{100 * growth:.3g} % of its scale over the run (tolerance "
                      f"{100 * tolerance:.3g} %): the step dt = {problem.dt:g} is beyond the "
                      "stable range of the scheme or of the contact law", EnergyGrowthWarning,
                      stacklevel=caller_stacklevel())
    return growth
