"""Stability maps: where each method family stops working as the step grows.

A *case* is any callable ``case(dt, ...)`` returning True (works) / False (fails); a case that
raises :class:`~vibrocontact.ContactSolverError`, ``FloatingPointError`` or warns
:class:`~vibrocontact.EnergyGrowthWarning` counts as failed. :func:`largest_stable_dt`,
:func:`stability_map` and :func:`power_law_slope` are what the speed chapter draws;
:func:`sign_law_oscillator` is the plain ``sign()`` Coulomb law used as a force in an explicit
scheme, to show the chattering of the tangential force. The ``*_case`` functions are the
chapter's test problems.
"""
from __future__ import annotations

import math
import warnings

import numpy as np
import scipy.linalg as sla

from .. import exact
from ..energy import quarter_growth
from ..fe import bar_model
from ..integrate import integrate
from ..methods.arctan import creep_speed
from ..model import Contact, Model, SeparableLoad
from ..result import ContactSolverError, EnergyGrowthWarning, StabilityWarning



def works(case, *args, **kwargs) -> bool:
    """Run ``case(*args, **kwargs)``; False if it returns False (or a dict whose ``"works"`` is
    False), raises a solver failure or warns :class:`EnergyGrowthWarning`, else True."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", EnergyGrowthWarning)
        try:
            out = case(*args, **kwargs)
            return bool(out["works"]) if isinstance(out, dict) else bool(out)
        except (ContactSolverError, FloatingPointError, EnergyGrowthWarning):
            return False


def largest_stable_dt(case, dts, **kwargs) -> float:
    """Largest ``dt`` of the ascending sequence ``dts`` up to which every step works.

    ``case(dt, **kwargs)`` returns True when the run at ``dt`` works (see :func:`works`). The scan
    stops at the first failure; returns NaN if the smallest ``dt`` already fails.
    """
    best = math.nan
    for dt in sorted(dts):
        if not works(case, dt, **kwargs):
            break
        best = dt
    return best


def bisect_stable_dt(case, dt_low: float, dt_high: float, rel_tol: float = 0.02, **kwargs) -> float:
    """Stability limit by bisection in ``log dt`` between a working ``dt_low`` and a failing
    ``dt_high`` (checked). Assumes one transition in between; returns the working end."""
    if not works(case, dt_low, **kwargs):
        raise ValueError(f"dt_low = {dt_low:g} does not work")
    if works(case, dt_high, **kwargs):
        return dt_high
    while dt_high / dt_low > 1.0 + rel_tol:
        mid = math.sqrt(dt_low * dt_high)
        if works(case, mid, **kwargs):
            dt_low = mid
        else:
            dt_high = mid
    return dt_low


def stability_map(case, dts, values, key: str, **kwargs) -> np.ndarray:
    """Boolean array ``[i, k]``: does ``case(dts[k], **{key: values[i]}, **kwargs)`` work."""
    return np.array([[works(case, dt, **{key: val}, **kwargs) for dt in dts] for val in values])


def power_law_slope(x, y) -> float:
    """Least-squares slope of ``log y`` against ``log x`` (e.g. stable dt against alpha: -1)."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    keep = np.isfinite(x) & np.isfinite(y) & (x > 0) & (y > 0)
    if keep.sum() < 2:
        return math.nan
    return float(np.polyfit(np.log(x[keep]), np.log(y[keep]), 1)[0])


# ------------------------------------------------------- the plain sign() law as a force


def sign_law_oscillator(dt: float, x0: float = 1.0, f_over_k: float = 0.1, t_end: float = 30.0):
    """``x'' + x = -F sign(x')`` (m = k = 1, friction force F = ``f_over_k``) with the Coulomb law
    (3) used as a force, symplectic Euler: ``v+ = v + dt (-x - F sign v)``, ``x+ = x + dt v+``.

    Returns ``(t, x, v, friction)`` with ``friction[n] = -F sign(v[n])`` the force on the mass at
    step n. Once the exact motion has stopped (|x| <= F), the discrete velocity flips sign every
    step: the tangential force chatters between ``+F`` and ``-F`` instead of holding ``-x``.
    """
    steps = int(math.ceil(t_end / dt))
    x = np.empty(steps + 1)
    v = np.empty(steps + 1)
    x[0], v[0] = x0, 0.0
    fric = np.empty(steps + 1)
    for k in range(steps):
        fric[k] = -f_over_k * np.sign(v[k])
        v[k + 1] = v[k] + dt * (-x[k] + fric[k])
        x[k + 1] = x[k] + dt * v[k + 1]
    fric[-1] = -f_over_k * np.sign(v[-1])
    return np.arange(steps + 1) * dt, x, v, fric


def sign_changes_per_time(t: np.ndarray, force: np.ndarray, after: float = 0.0,
                          threshold: float = 0.0) -> float:
    """Sign changes of ``force`` per unit time for ``t >= after`` (values with ``|f| <= threshold``
    are skipped): the chattering rate of a tangential force."""
    sel = t >= after
    f = force[sel]
    f = f[np.abs(f) > threshold]
    if f.size < 2 or t[sel].size < 2:
        return 0.0
    return float(np.count_nonzero(np.sign(f[1:]) != np.sign(f[:-1])) / (t[sel][-1] - t[sel][0]))


def alternations(force: np.ndarray, threshold: float) -> int:
    """Step-to-step zig-zags of a force history: how many ``n`` have increments ``df_n`` and
    ``df_n+1`` of opposite signs, both larger than ``threshold`` (force units). A smooth history
    has none away from its few extrema; an oscillating constraint or friction force has many."""
    d = np.diff(np.asarray(force, float))
    zig = (d[1:] * d[:-1] < 0) & (np.minimum(np.abs(d[1:]), np.abs(d[:-1])) > threshold)
    return int(np.count_nonzero(zig))


# ------------------------------------------------ cases for the stability maps (the book calls
# these; each returns a dict with ``works`` and the measured quantities)


def arctan_oscillator_case(dt: float, alpha: float, x0: float = 1.0, f_over_k: float = 0.13,
                           beta1: float = 0.5, zigzag_tolerance: float = 0.01, newton_max: int = 30):
    """Coulomb oscillator ``x'' + x = F_T`` (m = k = 1, ``k_f F_N = f_over_k``) with the arctan
    law (3'), run until one period after the exact stop.

    ``works``: Newton converged in every step and the tangential force has no zig-zag larger
    than ``zigzag_tolerance * k_f F_N`` (:func:`alternations`). Also: ``error`` (max |x - exact|
    over x0), ``stop_error`` (final position minus the exact stop), Newton iterations.
    """
    _, t_stop, x_stop = exact.coulomb_oscillator(x0, 1.0, f_over_k)
    beta0 = max(1.0, beta1)
    try:
        res = integrate(Model([[1.0]], [[1.0]]),
                        [Contact(tangent=[1.0], friction=f_over_k, normal_force=1.0)],
                        [x0], [0.0], t_stop + 2 * math.pi, dt, method="arctan", alpha=alpha,
                        beta0=beta0, beta1=beta1, newton_max=newton_max)
    except ContactSolverError as err:
        return dict(works=False, newton_failed=True, message=str(err), zigzags=-1)
    x_ex = exact.coulomb_oscillator_x(res.t, x0, 1.0, f_over_k)
    zig = alternations(res.tangent_force[:, 0], zigzag_tolerance * f_over_k)
    return dict(works=zig == 0, newton_failed=False, zigzags=zig, result=res,
                error=float(np.abs(res.u[:, 0] - x_ex).max() / x0),
                stop_error=float(res.u[-1, 0] - x_stop),
                newton_per_step=res.stats["newton_iterations"] / max(res.stats["steps"], 1),
                newton_max_per_step=res.stats["newton_max_per_step"],
                us_per_step=res.stats["us_per_step"])


def arctan_creep_case(alpha: float, push_ratio: float = 0.5, kf_fn: float = 0.5,
                      mass: float = 1.0, dt: float | None = None, t_end: float | None = None):
    """Block (no spring) under a constant push ``push_ratio * k_f F_N < k_f F_N`` with (3').

    A Coulomb block would not move; the regularised one creeps at
    ``tan(pi push_ratio / 2) / alpha``. Returns ``speed`` (mean over the second half of the run)
    and ``predicted``. Default step and duration: 20 relaxation times
    ``m / (2 k_f F_N alpha / pi)``, 20 steps each.
    """
    relax = mass * math.pi / (2.0 * kf_fn * alpha)
    dt = relax / 20.0 if dt is None else dt
    t_end = 400.0 * relax if t_end is None else t_end
    push = push_ratio * kf_fn
    model = Model([[mass]], [[0.0]], load=SeparableLoad([push], lambda t: np.ones_like(t)))
    res = integrate(model, [Contact(tangent=[1.0], friction=kf_fn, normal_force=1.0)], [0.0],
                    [0.0], t_end, dt, method="arctan", alpha=alpha)
    half = res.t >= 0.5 * t_end
    speed = float((res.u[half][-1, 0] - res.u[half][0, 0]) / (res.t[half][-1] - res.t[half][0]))
    return dict(works=True, speed=speed, predicted=creep_speed(push, kf_fn, alpha), result=res)


def penalty_bounce_case(dt: float, stiffness: float, beta0: float = 0.5, beta1: float = 0.5,
                        mass: float = 1.0, speed: float = 1.0, bounces_time: float = 3.0,
                        energy_tolerance: float = 1e-2):
    """A mass hits a wall through an undamped penalty spring ``k_N`` (``normal_stiffness``).

    Exact: elastic bounce, contact time ``pi sqrt(m/k_N)``, rebound speed = impact speed. The
    mass starts at the wall moving into it and runs ``bounces_time`` contact durations (it
    leaves after one). ``works``: no :class:`EnergyGrowthWarning` and a finite rebound within
    ``energy_tolerance`` in energy. ``energy_ratio`` = final / initial kinetic energy.
    """
    contact_time = math.pi * math.sqrt(mass / stiffness)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", EnergyGrowthWarning)
        try:
            res = integrate(Model([[mass]], [[0.0]]), [Contact(normal=[-1.0], gap=0.0)], [0.0],
                            [-speed], bounces_time * contact_time, dt, method="penalty",
                            normal_stiffness=stiffness, beta0=beta0, beta1=beta1,
                            energy_tolerance=energy_tolerance)
        except (ContactSolverError, FloatingPointError) as err:
            return dict(works=False, message=str(err), energy_ratio=math.inf)
    grew = any(issubclass(w.category, EnergyGrowthWarning) for w in caught)
    ratio = float((res.v[-1, 0] / speed) ** 2)
    return dict(works=(not grew) and abs(ratio - 1.0) <= energy_tolerance and res.v[-1, 0] > 0,
                energy_ratio=ratio, energy_growth=res.stats["energy_growth"],
                omega_dt=dt * math.sqrt(stiffness / mass), result=res)


def explicit_bar_case(dt: float, n_elements: int, periods: float = 200.0, seed: int = 0):
    """Free-free bar (L = EA = rhoA = 1) with the explicit central difference (GN22, beta0 = 0)
    through ``method="constraint"`` without contacts, from a small random displacement.

    ``works``: no energy growth beyond 1 % (:func:`quarter_growth`: an instability, not the
    bounded oscillation of the measured energy) over ``periods`` steps.
    ``limit_dt`` = ``2 / omega_max`` of the model (the theory).
    """
    M, K = bar_model(n_elements)
    n = M.shape[0]
    w_max = math.sqrt(max(sla.eigh(K, M, eigvals_only=True)[-1], 0.0))
    u0 = np.random.default_rng(seed).normal(size=n) * 1e-3
    u0 -= u0.mean()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", StabilityWarning)
        # the case judges growth itself (quarter_growth); the run's own watch would count the
        # bounded oscillation of the measured energy near the limit
        res = integrate(Model(M, K), [], u0, np.zeros(n), periods * dt, dt, beta0=0.0, beta1=0.5,
                        energy_tolerance=1e300)
    with np.errstate(all="ignore"):
        E = (0.5 * np.einsum("ij,jk,ik->i", res.v, M, res.v)
             + 0.5 * np.einsum("ij,jk,ik->i", res.u, K, res.u))
    growth = quarter_growth(E, E[0])
    return dict(works=growth < 0.01, energy_growth=growth, limit_dt=2.0 / w_max,
                omega_max=w_max)


def bar_wall_case(n_elements: int, dt: float, method: str = "constraint", speed: float = 1.0,
                  t_end: float = 4.0, **options):
    """Free bar (L = EA = rhoA = 1) hitting a rigid wall at its left end (exact: contact ``2 L/c``
    = 2, elastic rebound at the impact speed).

    Returns the contact-force history's zig-zag count during contact (:func:`alternations`,
    threshold 5 % of the continuum force ``EA speed / c`` = ``speed``), the contact duration,
    the rebound speed and ``energy_ratio`` (final / initial mechanical energy).
    """
    M, K = bar_model(n_elements)
    n = M.shape[0]
    wall = np.zeros(n)
    wall[0] = -1.0
    res = integrate(Model(M, K), [Contact(normal=wall, gap=0.0)], np.zeros(n), np.full(n, -speed),
                    t_end, dt, method=method, **options)
    closed = np.nonzero(res.state[:, 0] != 0)[0]
    duration = float(res.t[closed[-1] + 1] - res.t[closed[0]]) if closed.size and \
        closed[-1] + 1 < res.t.size else math.inf
    fn = res.normal_force[:, 0]
    E = 0.5 * np.einsum("ij,jk,ik->i", res.v, M, res.v) + 0.5 * np.einsum("ij,jk,ik->i", res.u, K,
                                                                           res.u)
    contact = slice(closed[0], closed[-1] + 1) if closed.size else slice(0, 0)
    return dict(zigzags=alternations(fn[contact], 0.05 * speed), duration=duration,
                rebound=float((M @ res.v[-1]).sum() / M.sum()), energy_ratio=float(E[-1] / E[0]),
                force_rms_deviation=float(np.std(fn[contact]) / speed) if closed.size else 0.0,
                result=res)


def penalty_resting_case(dt: float, stiffness: float, beta0: float = 0.0, beta1: float = 0.5,
                         mass: float = 1.0, weight: float = 1.0, periods: float = 50.0,
                         energy_tolerance: float = 1e-2):
    """A mass resting on a penalty spring ``k_N`` under its weight, released 10 % above its
    static penetration: the contact stays closed and the mass oscillates at
    ``omega = sqrt(k_N/m)``. Run ``periods`` periods with GN22 ``(beta0, beta1)``.

    ``works``: no :class:`EnergyGrowthWarning` (energy incl. penalty and load work). For the
    explicit ``beta0 = 0`` the theory is ``omega dt <= 2``; ``limit_dt = 2/omega``.
    """
    omega = math.sqrt(stiffness / mass)
    static = weight / stiffness
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", EnergyGrowthWarning)
        warnings.simplefilter("ignore", StabilityWarning)  # K = 0: GN22's own limit is moot
        try:
            res = integrate(Model([[mass]], [[0.0]], load=[-weight]),
                            [Contact(normal=[-1.0], gap=0.0)], [-0.9 * static], [0.0],
                            periods * 2 * math.pi / omega, dt, method="penalty",
                            normal_stiffness=stiffness, beta0=beta0, beta1=beta1,
                            energy_tolerance=energy_tolerance, penetration_tolerance=2 * static)
        except (ContactSolverError, FloatingPointError) as err:
            return dict(works=False, message=str(err), limit_dt=2.0 / omega)
    grew = any(issubclass(w.category, EnergyGrowthWarning) for w in caught)
    return dict(works=not grew, energy_growth=res.stats["energy_growth"], limit_dt=2.0 / omega,
                omega_dt=omega * dt, result=res)
