"""The base scheme's claims, computed: order, stability and energy of GN22 (p = m = 2).

Every run here is :func:`vibrocontact.integrate` (the package's step, constraint family) on
the unit oscillator ``x'' + x = 0`` (``m = k = 1``, period ``T = 2 pi``, ``x(0) = 1``,
``v(0) = 0``) or, for the impact, on the free bar of :func:`vibrocontact.verification.
bar_impact_case`; the stability limit is also found from the amplification matrix
(:func:`vibrocontact.newmark.amplification_matrix`, state ``(x, dt v)``). Time is in units
of ``1/omega``; energies are relative to the initial energy.
"""
from __future__ import annotations

import importlib
import math
import warnings

import numpy as np

from .. import newmark
from ..fe import bar_model
from ..integrate import integrate
from ..model import Contact, Model
from ..problem import prepare
from ..result import EnergyGrowthWarning, StabilityWarning
from ..scenes import frame_landing
from ..work_precision import markdown_table

#: Steps per period of the order study (each a halving of the step).
ORDER_LADDER = (32, 64, 128, 256, 512, 1024)
#: Two successive local orders within this of each other: the order is converged.
ORDER_AGREEMENT = 0.05
#: (beta0, beta1) settings checked for stability: the trapezoidal default, Fox-Goodwin,
#: a dissipative one, a conditionally stable one with beta1 > 1/2, and beta1 < 1/2.
STABILITY_SETTINGS = ((0.5, 0.5), (1 / 6, 0.5), (1.21 / 2, 0.6), (0.3, 0.7), (0.0, 0.5),
                      (0.5, 0.45))
#: Largest omega dt searched for instability (beyond it a setting counts as unconditional;
#: the round-off of the eigenvalues grows like (omega dt)^2 eps, 1e-11 here).
OMEGA_SEARCH = 1e3


def _oscillator(steps_per_period: int, periods: float, beta0: float, beta1: float):
    model = Model([[1.0]], [[1.0]])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a conditional setting warns of its limit
        return integrate(model, [], [1.0], [0.0], periods * 2 * math.pi,
                         2 * math.pi / steps_per_period, beta0=beta0, beta1=beta1)


def order_study(beta0: float, beta1: float, ladder=ORDER_LADDER, periods: float = 4.0):
    """Largest ``|x - cos t|`` over ``periods`` periods at each rung of ``ladder`` (steps per
    period). Returns dict(steps, errors, local_orders (between rungs), order (the last local
    order), converged (the last two local orders agree within :data:`ORDER_AGREEMENT`))."""
    errors = []
    for n in ladder:
        res = _oscillator(n, periods, beta0, beta1)
        errors.append(float(np.abs(res.u[:, 0] - np.cos(res.t)).max()))
    errors = np.asarray(errors)
    local = np.log2(errors[:-1] / errors[1:])
    return dict(steps=np.asarray(ladder), errors=errors, local_orders=local,
                order=float(local[-1]),
                converged=bool(abs(local[-1] - local[-2]) < ORDER_AGREEMENT))


def spectral_radius(omega_dt: float, beta0: float, beta1: float, zeta: float = 0.0) -> float:
    """Largest ``|eigenvalue|`` of the one-step map at ``omega dt`` (undamped by default)."""
    return float(max(abs(np.linalg.eigvals(
        newmark.amplification_matrix(omega_dt, beta0, beta1, zeta)))))


def numerical_limit(beta0: float, beta1: float, tol: float = 1e-9) -> float:
    """Largest ``omega dt`` up to which the spectral radius stays ``<= 1 + tol`` (``tol``
    above the round-off of the eigenvalues on the unit circle), found by a
    scan (``geomspace(1e-3, OMEGA_SEARCH, 400)``) and bisection to ``1e-10`` relative.
    ``inf``: stable over the whole scan; ``0``: unstable at the smallest ``omega dt``."""
    grid = np.geomspace(1e-3, OMEGA_SEARCH, 400)
    unstable = [spectral_radius(w, beta0, beta1) > 1 + tol for w in grid]
    if not any(unstable):
        return math.inf
    k = unstable.index(True)
    if k == 0:
        return 0.0
    lo, hi = grid[k - 1], grid[k]
    while hi - lo > 1e-10 * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if spectral_radius(mid, beta0, beta1) <= 1 + tol else (lo, mid)
    return float(lo)


def growth_over(beta0: float, beta1: float, omega_dt: float, steps: int = 400) -> float:
    """``max |x| / x(0)`` of :func:`~vibrocontact.integrate` on the unit oscillator at the
    step ``omega dt`` (``steps`` steps): above 1 by orders of magnitude when unstable."""
    res = _oscillator(2 * math.pi / omega_dt, steps * omega_dt / (2 * math.pi), beta0, beta1)
    return float(np.abs(res.u[:, 0]).max())


def stability_study(settings=STABILITY_SETTINGS) -> list[dict]:
    """For each ``(beta0, beta1)``: the numerical limit, the closed form
    (:func:`vibrocontact.newmark.stability_limit`; 0 where ``beta1 < 1/2``) and, for a
    finite limit, the growth of an integrate run at 0.98 and 1.02 times it."""
    out = []
    for b0, b1 in settings:
        found = numerical_limit(b0, b1)
        closed = newmark.stability_limit(b0, b1) if b1 >= 0.5 else 0.0
        row = dict(beta0=b0, beta1=b1, limit=found, closed_form=closed,
                   growth_below=math.nan, growth_above=math.nan)
        if b1 >= 0.5 and math.isfinite(found):
            row["growth_below"] = growth_over(b0, b1, 0.98 * found)
            row["growth_above"] = growth_over(b0, b1, 1.02 * found)
        out.append(row)
    return out


def energy_drift(beta0: float, beta1: float, steps_per_period: int = 64,
                 periods: int = 100) -> float:
    """Relative change of ``(x^2 + v^2)/2`` of the unit oscillator after ``periods`` periods
    (negative: the scheme removed energy)."""
    res = _oscillator(steps_per_period, periods, beta0, beta1)
    energy = 0.5 * (res.u[:, 0] ** 2 + res.v[:, 0] ** 2)
    return float(energy[-1] / energy[0] - 1)


def impact_energy(n_elements: int = 10, steps_per_element: int = 4) -> dict:
    """A free bar (``L = EA = rho A = 1``) hits a rigid wall at speed 1 with the trapezoidal
    rule: the largest rise of ``E = (v'Mv + u'Ku)/2`` from one step to the next, relative to
    ``E(0)`` (positive: energy created), and the share of ``E(0)`` lost by the end."""
    M, K = bar_model(n_elements)
    n = M.shape[0]
    wall = np.zeros(n)
    wall[0] = -1.0
    res = integrate(Model(M, K), [Contact(normal=wall, gap=0.0)], np.zeros(n),
                    np.full(n, -1.0), 4.0, 1.0 / (steps_per_element * n_elements))
    energy = 0.5 * (np.einsum("ti,ij,tj->t", res.v, M, res.v)
                    + np.einsum("ti,ij,tj->t", res.u, K, res.u))
    return dict(largest_rise=float(np.diff(energy).max() / energy[0]),
                lost=float(1 - energy[-1] / energy[0]))


#: (beta0, beta1) settings of the damped landing: beta0 = beta1 (trapezoidal, gamma = 0.6) and
#: three with beta0 > beta1
LANDING_SETTINGS = ((0.5, 0.5), (0.6, 0.6), (0.605, 0.6), (0.51, 0.5), (0.62, 0.6))


def damped_landing(settings=LANDING_SETTINGS, dt: float = 2e-3, pairs: int = 1,
                   nodes: int = 8, friction: float = 0.0, damping: float = 0.05) -> list[dict]:
    """GN22 settings on a damped landing: the free frame of
    :func:`vibrocontact.scenes.frame_landing.frame_landing` (``nodes`` nodes, stiffness-
    proportional damping, ratio ``damping`` on its first mode) landing on its first ``pairs``
    pairs (Coulomb ``friction``), step ``dt`` (s), to t = 0.6 s.

    Rows ``{"beta0", "beta1", "rate_dt", "travel", "rise", "finite"}``: ``rate_dt`` the decay
    of the most strongly damped mode in a step (largest eigenvalue of ``M^-1 C`` times dt),
    ``travel`` how far one step moves that mode over its velocity's reach
    (:func:`vibrocontact.newmark.damper_travel`), ``rise`` the largest rise of the mechanical
    energy over the energy lost (:func:`~vibrocontact.scenes.frame_landing.energy_rise`; inf
    when the run became non-finite, ``finite`` False).
    """
    scene = frame_landing.frame_landing(nodes, friction=friction, damping=damping)
    contacts = scene.contacts[:pairs]
    rate = prepare(scene.model, contacts, scene.u0, scene.v0, 0.6, dt).largest_damping_rate()
    rows = []
    for beta0, beta1 in settings:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", EnergyGrowthWarning)
            warnings.simplefilter("ignore", StabilityWarning)
            try:
                res = integrate(scene.model, contacts, scene.u0, scene.v0, 0.6, dt,
                                beta0=beta0, beta1=beta1)
                rise, finite = frame_landing.energy_rise(scene, res.u, res.v), True
            except FloatingPointError:
                rise, finite = math.inf, False
        rows.append(dict(beta0=beta0, beta1=beta1, rate_dt=rate * dt,
                         travel=newmark.damper_travel(rate * dt, beta0, beta1), rise=rise,
                         finite=finite))
    return rows


#: the GN22 chapter's landings: ``(nodes, pairs, dt, settings)``
LANDING_CASES = ((8, 1, 2e-3, LANDING_SETTINGS), (16, 16, 1e-3, ((0.5, 0.5), (0.605, 0.6))))


def damped_landing_table(cases=LANDING_CASES) -> tuple[list[dict], str]:
    """:func:`damped_landing` of every case: the rows (with ``elements``, ``pairs``, ``dt``
    added) and a Markdown table of them."""
    rows = [dict(row, elements=nodes - 1, pairs=pairs, dt=dt)
            for nodes, pairs, dt, settings in cases
            for row in damped_landing(settings, dt=dt, pairs=pairs, nodes=nodes)]
    header = ["elements", "pairs", "$\\Delta t$ (s)", "$\\beta_0$", "$\\beta_1$", "$R$", "travel",
              "energy rise / energy lost"]
    return rows, markdown_table(header, [
        [r["elements"], r["pairs"], f"{r['dt']:g}", f"{r['beta0']:g}", f"{r['beta1']:g}",
         f"{r['rate_dt']:.3g}", f"{r['travel']:.3g}",
         f"{r['rise']:.2g}" if r["finite"] else "non-finite state"] for r in rows])


#: beta0 of the vibromotor runs (its scene fixes beta1 = 1/2)
VIBROMOTOR_BETA0S = (0.5, 0.51, 0.55, 0.6, 1.0)


def vibromotor_gn22(beta0s=VIBROMOTOR_BETA0S) -> tuple[list[dict], str]:
    """The paper's vibromotor scene (:func:`vibrocontact.scenes.vibromotor.vibromotor`, its
    defaults: Rayleigh damping 0.2, ``beta1 = 1/2``) at each ``beta0``: rows ``{"beta0",
    "rate_dt", "travel", "finite", "link_step"}`` (as :func:`damped_landing`; ``link_step`` the
    link's first step over ``u_p``, NaN when the run became non-finite) and a Markdown table."""
    VM = importlib.import_module("vibrocontact.scenes.vibromotor")
    sc = VM.setup()
    dt = VM.DEFAULT_SPAN * sc.period / VM.DEFAULT_STEPS
    rate_dt = prepare(sc.model, [sc.contact], sc.u_static, np.zeros(sc.model.n),
                      VM.DEFAULT_SPAN * sc.period, dt).largest_damping_rate() * dt
    rows = []
    for beta0 in beta0s:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", StabilityWarning)
            try:
                step, finite = VM.vibromotor(beta0=beta0).link_step, True
            except FloatingPointError:
                step, finite = math.nan, False
        rows.append(dict(beta0=beta0, rate_dt=rate_dt, finite=finite, link_step=step,
                         travel=newmark.damper_travel(rate_dt, beta0, 0.5)))
    header = ["$\\beta_0$", "$\\beta_1$", "$R$", "travel", "link's first step / $u_p$"]
    return rows, markdown_table(header, [
        [f"{r['beta0']:g}", "0.5", f"{r['rate_dt']:.3g}", f"{r['travel']:.3g}",
         f"{r['link_step']:.4g}" if r["finite"] else "non-finite state"] for r in rows])
