"""Eddy-current losses in a magnetic core (the tail of the first paper in Vibrotechnika 67).

Units are SI throughout: flux density in T, frequency in Hz, lengths in m, resistivity
in ohm m, absolute permeability in H/m, volume in m^3, power in W.

Conventions used by every function here:

- ``B`` is the *peak* (amplitude) flux density of a sinusoidal flux, averaged over the
  cross-section, i.e. flux / area. It is not the r.m.s. value.
- ``b`` (the paper's ``b``; ``d`` in the skin-effect literature) is the *full* thickness of
  the sheet, or the full diameter ``d_K`` of one current tube in the paper's tube model.
- ``mu`` is the absolute permeability ``mu_r * mu_0`` (linear material).
- Losses are time averages over a period unless the name says ``instantaneous``.

Formulas:

- (15), classical thin-sheet formula: ``P = pi^2 B^2 f^2 b^2 V / (6 rho)``.
- (17)-(18), the paper's current-tube model: ``P = pi^2 B^2 f^2 b^2 V / (4 rho)``,
  exactly 3/2 of (15); instantaneously ``p(t) = b^2 (dB/dt)^2 V / (8 rho)``.
- Exact 1-D diffusion (skin effect) in a sheet: ``P = F(x) * P_(15)`` with
  ``F(x) = (3/x)(sinh x - sin x)/(cosh x - cos x)``, ``x = b/delta``,
  ``delta = sqrt(2 rho/(omega mu))``, at the same mean peak flux density ``B``.
- Low-frequency instantaneous loss of a sheet: ``p(t) = b^2 (dB/dt)^2 V / (12 rho)``,
  valid for any flux waveform whose time scale is long against ``mu b^2 / rho``.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.linalg import solve_banded
from scipy.optimize import brentq

MU_0 = 4e-7 * math.pi
"""Permeability of free space, H/m (the pre-2019 defined value; CODATA 2018 differs by 5e-10 relative)."""

# Below this x the hyperbolic-minus-trigonometric differences cancel; the power series of
# sinh x - sin x and cosh x - cos x have only positive terms there, so nothing cancels.
_SERIES_BELOW = 1.0
_SERIES_TERMS = 8  # at x = 1 the first omitted terms are below 1e-38 of the leading ones


def classical_loss(B, f, b, rho, V):
    """Classical low-frequency eddy loss of a thin sheet, the paper's (15), in W.

    ``P = pi^2 B^2 f^2 b^2 V / (6 rho)``.

    Parameters
    ----------
    B : peak flux density averaged over the sheet cross-section, T.
    f : frequency of the sinusoidal flux, Hz.
    b : full sheet thickness, m.
    rho : resistivity, ohm m.
    V : volume of magnetic material, m^3.

    Valid when the sheet is thin against the skin depth (``b / skin_depth << 1``); the
    exact loss is ``lamination_loss_factor(b / skin_depth) * classical_loss(...)``.
    """
    return math.pi**2 * np.square(B) * np.square(f) * np.square(b) * V / (6.0 * rho)


def tube_loss(B, f, b, rho, V):
    """Eddy loss of the paper's current-tube model, eq. (18), in W.

    ``P = (pi^2/4) B^2 f^2 b^2 V / rho``.

    The core (cross-section ``S0``, length ``l``, ``V = S0 l``) is split into
    ``n = S0/S_K`` parallel tubes of diameter ``b`` (``S_K = pi b^2/4``); each tube is one
    ring of circumference ``pi b`` and section ``l b/2`` around its own flux ``B S_K``.
    Parameters and units as in :func:`classical_loss` (``b`` here is the tube diameter).
    The result is exactly 3/2 of (15).
    """
    return math.pi**2 * np.square(B) * np.square(f) * np.square(b) * V / (4.0 * rho)


def tube_instantaneous_loss(dB_dt, b, rho, V):
    """Instantaneous loss of the paper's current-tube model, in W.

    ``p(t) = b^2 (dB/dt)^2 V / (8 rho)``: each tube's EMF ``-S_K dB/dt`` across its ring
    resistance ``2 pi rho / l`` (see :func:`tube_loss`), summed over ``n = S0/S_K`` tubes.
    Its mean for a sine of peak ``B`` is (18); it is 3/2 of :func:`instantaneous_loss` at
    every instant. ``dB_dt`` in T/s, ``b`` the tube diameter (m), ``rho`` in ohm m,
    ``V`` in m^3.
    """
    return np.square(b) * np.square(dB_dt) * V / (8.0 * rho)


def skin_depth(rho, f, mu):
    """Skin depth ``delta = sqrt(2 rho / (omega mu)) = sqrt(rho / (pi f mu))``, in m.

    ``rho`` in ohm m, ``f`` in Hz (> 0), ``mu`` the absolute permeability in H/m.
    """
    return np.sqrt(rho / (math.pi * np.asarray(f, dtype=float) * mu))


def _series_parts(x):
    """``(sinh x - sin x)/x^3`` and ``(cosh x - cos x)/x^2`` by their all-positive series."""
    x4 = x**4
    num = np.zeros_like(x)
    den = np.zeros_like(x)
    power = np.ones_like(x)
    for k in range(_SERIES_TERMS):
        # sinh x - sin x = 2 sum x^(4k+3)/(4k+3)!,  cosh x - cos x = 2 sum x^(4k+2)/(4k+2)!
        num += power / math.factorial(4 * k + 3)
        den += power / math.factorial(4 * k + 2)
        power = power * x4
    return 2.0 * num, 2.0 * den


def lamination_loss_factor(x):
    """Skin-effect factor ``F(x)`` of the eddy loss in a sheet, dimensionless.

    ``F(x) = (3/x) (sinh x - sin x) / (cosh x - cos x)``, ``x = b / delta``, with ``b`` the
    full sheet thickness and ``delta`` the skin depth (:func:`skin_depth`).

    ``F`` is the ratio of the exact (1-D diffusion) time-averaged eddy loss to the
    classical formula (15) at the same peak *mean* flux density. ``F(0) = 1``,
    ``F = 1 - x^4/630 + O(x^8)`` for small ``x``, ``F -> 3/x`` for large ``x``.

    Numerically stable for all ``x >= 0``: all-positive power series below ``x = 1``, the
    form with ``exp(-x)`` above (no overflow at large ``x``). Accepts scalars or arrays.
    """
    x = np.asarray(x, dtype=float)
    if np.any(x < 0) or np.any(np.isnan(x)):
        raise ValueError("lamination_loss_factor: x = b/skin_depth must be >= 0")
    scalar = x.ndim == 0
    x = np.atleast_1d(x)
    out = np.empty_like(x)
    small = x < _SERIES_BELOW
    if np.any(small):
        num, den = _series_parts(x[small])
        out[small] = 3.0 * num / den  # (3/x) * x^3 num / (x^2 den)
    large = ~small
    if np.any(large):
        xl = x[large]
        e = np.exp(-xl)
        # multiply numerator and denominator by 2 exp(-x)
        num = 1.0 - e * e - 2.0 * e * np.sin(xl)
        den = 1.0 + e * e - 2.0 * e * np.cos(xl)
        out[large] = 3.0 / xl * num / den
    return out[0] if scalar else out


def lamination_loss(B, f, b, rho, mu, V):
    """Exact time-averaged eddy loss of a sheet with skin effect, in W.

    ``P = F(b/delta) * classical_loss(B, f, b, rho, V)``. ``B`` is the peak flux density
    averaged over the thickness (flux / area), ``b`` the full thickness, ``mu`` the absolute
    permeability (H/m, linear material); the other units as in :func:`classical_loss`.
    """
    x = np.asarray(b, dtype=float) / skin_depth(rho, f, mu)
    return lamination_loss_factor(x) * classical_loss(B, f, b, rho, V)


def lamination_loss_fd(B, f, b, rho, mu, V, n_cells=2000):
    """Time-averaged sheet eddy loss by a finite-difference phasor solve, in W.

    An independent check of :func:`lamination_loss`. Solves the 1-D diffusion equation
    for the complex amplitude ``H(x)`` of the field along the sheet,
    ``H'' = i omega mu / rho * H`` on ``0 <= x <= b/2`` (``x`` from the mid-plane),
    with ``H'(0) = 0`` (symmetry) and ``H(b/2) = 1``, by second-order central differences
    on ``n_cells`` equal cells (ghost node at the mid-plane). The eddy current density is
    ``J = -dH/dx``; the loss per unit volume is the thickness mean of ``rho |J|^2 / 2``,
    the mean peak flux density is ``mu |mean(H)|``; both integrals by the trapezoidal rule.
    The result is scaled linearly to the requested mean peak flux density ``B``.

    Parameters as in :func:`lamination_loss`. Discretisation error is ``O(n_cells^-2)``.
    """
    half = 0.5 * b
    h = half / n_cells
    k2 = 1j * 2.0 * math.pi * f * mu / rho  # H'' = k2 H
    n = n_cells  # unknowns at nodes 0..n-1, node n is the surface (H = 1)
    main = np.full(n, -2.0 - k2 * h * h, dtype=complex)
    upper = np.ones(n, dtype=complex)
    lower = np.ones(n, dtype=complex)
    upper[1] = 2.0  # ghost node H_{-1} = H_1 at the mid-plane: row 0 is (2 H_1 - (2+k2h^2) H_0)
    rhs = np.zeros(n, dtype=complex)
    rhs[-1] = -1.0  # surface value moved to the right-hand side
    banded = np.vstack([upper, main, lower])
    banded[0, 0] = 0.0
    banded[2, -1] = 0.0
    H = np.append(solve_banded((1, 1), banded, rhs), 1.0 + 0j)
    J = np.gradient(H, h, edge_order=2)
    loss_density = rho * np.trapezoid(np.abs(J) ** 2, dx=h) / (2.0 * half)
    mean_B = mu * abs(np.trapezoid(H, dx=h) / half)
    return loss_density * V * (B / mean_B) ** 2


def one_percent_frequency(b, rho, mu, tolerance=0.01):
    """Frequency (Hz) above which the classical formula (15) overestimates the exact loss
    of a sheet by more than ``tolerance`` (relative to the exact loss).

    Solves ``1/F(x) - 1 = tolerance`` for ``x = b/delta`` and returns
    ``f = rho x^2 / (pi mu b^2)``. ``b`` full thickness (m), ``rho`` (ohm m), ``mu``
    absolute permeability (H/m). For small tolerances ``x ~ (630 tolerance)^(1/4)``.

    The tube formula (18) is 3/2 of (15) and ``F <= 1``, so (18) overestimates the exact
    sheet loss by at least 50 % at every frequency; it has no such frequency.
    """
    if not 0.0 < tolerance < 1.0:
        raise ValueError("one_percent_frequency: tolerance must lie in (0, 1)")
    target = 1.0 / (1.0 + tolerance)
    x_guess = (630.0 * tolerance) ** 0.25
    x = brentq(lambda s: lamination_loss_factor(s) - target, 1e-6, 10.0 * x_guess + 10.0,
               xtol=1e-14, rtol=1e-14)
    return rho * x * x / (math.pi * mu * b * b)


def biased_sine_flux_density(t, B_dc, B_ac, f):
    """Flux density of the UKP's drive and its rate: ``B = B_dc + B_ac sin(2 pi f t)``.

    In a linear magnetic circuit the flux follows the coil current
    ``I(t) = I_c + I_a sin(omega t)``, so ``B_dc``/``B_ac`` (T) are the DC and peak AC
    parts of the mean flux density. ``t`` in s, ``f`` in Hz. Returns ``(B, dB/dt)``
    in T and T/s.
    """
    omega = 2.0 * math.pi * f
    t = np.asarray(t, dtype=float)
    return B_dc + B_ac * np.sin(omega * t), B_ac * omega * np.cos(omega * t)


def instantaneous_loss(dB_dt, b, rho, V):
    """Instantaneous low-frequency eddy loss of a sheet, in W.

    ``p(t) = b^2 (dB/dt)^2 V / (12 rho)``: the mid-plane-symmetric eddy field
    ``E = x dB/dt`` of a sheet of full thickness ``b`` (m), dissipating ``E^2/rho``,
    averaged over the thickness. ``dB_dt`` (T/s, scalar or array) is the rate of the mean
    flux density; ``rho`` in ohm m, ``V`` in m^3. For a sine of peak ``B`` its mean over a
    period is :func:`classical_loss`. A constant flux (``dB/dt = 0``) loses nothing.
    Valid while the flux changes slowly against the diffusion time ``mu b^2 / rho``.
    """
    return np.square(b) * np.square(dB_dt) * V / (12.0 * rho)


def sheet_loss_time_domain(mean_B, t, b, rho, mu, V, n_cells=100):
    """Instantaneous eddy loss of a sheet driven by a given mean flux density, in W.

    An independent, time-domain check of :func:`instantaneous_loss` and
    :func:`lamination_loss` that keeps the skin effect. Solves the diffusion equation
    ``dH/dt = (rho/mu) d^2H/dx^2`` for the field ``H(x, t)`` (A/m) along the sheet on
    ``0 <= x <= b/2`` (``dH/dx = 0`` at the mid-plane), with central differences on
    ``n_cells`` equal cells in space and the second-order backward difference (BDF2,
    first step backward Euler) in time. BDF2 rather than Crank-Nicolson: at low
    frequency the step is long against the diffusion time ``mu h^2/rho`` of a cell, and
    there Crank-Nicolson keeps a step-to-step oscillation of the fast modes alive, which
    shows in ``J^2``; BDF2 damps them. The surface field is not given: at every step it
    is chosen so that the thickness mean of ``mu H`` equals ``mean_B`` (the flux is what
    the magnetic circuit imposes). The loss is ``V`` times the thickness mean of
    ``rho J^2``, ``J = -dH/dx``.

    Parameters
    ----------
    mean_B : mean flux density (T) at the times ``t``, an array like ``t``.
    t : equally spaced times, s; the field starts uniform at ``mean_B[0]/mu``.
    b, rho, mu, V : full thickness (m), resistivity (ohm m), absolute permeability (H/m),
        volume (m^3).

    Returns the loss ``p`` (W) at the times ``t``. Run several periods and use the last:
    the start-up transient decays like ``exp(-80.8 rho t / (mu b^2))``. Errors are
    ``O(n_cells^-2)`` and ``O(dt^2)``.
    """
    t = np.asarray(t, dtype=float)
    mean_B = np.asarray(mean_B, dtype=float)
    if mean_B.shape != t.shape or t.size < 3:
        raise ValueError("sheet_loss_time_domain: mean_B and t need the same shape, >= 3 samples")
    dt = t[1] - t[0]
    if dt <= 0 or not np.allclose(np.diff(t), dt, rtol=1e-9, atol=0.0):
        raise ValueError("sheet_loss_time_domain: t must be increasing and equally spaced")
    half = 0.5 * b
    h = half / n_cells
    r = rho / mu * dt / (h * h)
    m = n_cells  # unknown nodes 0 (mid-plane) .. n_cells - 1; node n_cells is the surface
    weights = np.full(m + 1, h)  # trapezoidal thickness mean over the half sheet
    weights[[0, -1]] = 0.5 * h
    weights /= half

    def implicit_system(a):
        """Banded ``a I - r L`` on the unknown nodes, its response to a unit surface value."""
        banded = np.zeros((3, m))
        banded[0, 1:] = -r
        banded[0, 1] = -2.0 * r  # ghost node H_{-1} = H_1 at the mid-plane
        banded[1, :] = a + 2.0 * r
        banded[2, :-1] = -r
        unit_rhs = np.zeros(m)
        unit_rhs[-1] = r
        unit = solve_banded((1, 1), banded, unit_rhs)
        return banded, unit, weights[:m] @ unit + weights[-1]

    euler = implicit_system(1.0)
    bdf2 = implicit_system(1.5)

    def advance(system, rhs, target_mean_H):
        banded, unit, unit_mean = system
        base = solve_banded((1, 1), banded, rhs)
        g = (target_mean_H - weights[:m] @ base) / unit_mean
        return np.append(base + g * unit, g)

    def loss_of(field):
        J = np.gradient(field, h, edge_order=2)
        return rho * (weights @ (J * J)) * V

    previous = np.full(m + 1, mean_B[0] / mu)
    current = advance(euler, previous[:m], mean_B[1] / mu)
    loss = np.empty_like(t)
    loss[0], loss[1] = loss_of(previous), loss_of(current)
    for step in range(2, t.size):
        rhs = 2.0 * current[:m] - 0.5 * previous[:m]
        previous, current = current, advance(bdf2, rhs, mean_B[step] / mu)
        loss[step] = loss_of(current)
    return loss


def bar_loss_coefficient(width, height, terms=200):
    """``c`` of the low-frequency eddy loss of a rectangular bar, ``p = c (dB/dt)^2 V/rho``.

    A bar of cross-section ``width x height`` (m, any order) with the flux density ``B(t)``
    along its axis, uniform over the section (low frequency). The eddy field is the curl of a
    stream function ``psi`` with ``laplacian(psi) = -dB/dt`` and ``psi = 0`` on the surface,
    the same problem as Prandtl's torsion of the bar, so the loss per volume is
    ``(dB/dt)^2 J/(4 rho A)`` with the torsion constant
    ``J = a^3 c [1/3 - (64 a/(pi^5 c)) sum_{n odd} tanh(n pi c/(2a))/n^5]`` (``a <= c`` the
    sides, ``A = a c``). Returns ``c = J/(4A)`` in m^2: ``a^2/12`` for a sheet (``c >> a``,
    the factor of :func:`instantaneous_loss`) and ``0.03515 a^2`` for a square.
    """
    a, c = sorted((float(width), float(height)))
    if not a > 0:
        raise ValueError(f"width and height must be > 0 m, got {width!r}, {height!r}")
    n = np.arange(1, 2 * terms, 2, dtype=float)
    series = np.sum(np.tanh(n * math.pi * c / (2 * a)) / n**5)
    torsion = a**3 * c * (1 / 3 - 64 * a / (math.pi**5 * c) * series)
    return torsion / (4 * a * c)


def bar_instantaneous_loss(dB_dt, width, height, rho, V):
    """Instantaneous low-frequency eddy loss [W] of a rectangular bar (a rod of the UKP).

    ``p(t) = c (dB/dt)^2 V/rho`` with ``c`` from :func:`bar_loss_coefficient`; ``dB_dt``
    in T/s (scalar or array), ``width``, ``height`` in m, ``rho`` in ohm m, ``V`` in m^3.
    Valid while the skin depth stays large against the section (see :func:`skin_depth`).
    """
    if not rho > 0 or not V > 0:
        raise ValueError(f"rho and V must be > 0, got rho={rho!r}, V={V!r}")
    return bar_loss_coefficient(width, height) * np.square(dB_dt) * V / rho


def ukp_core_flux_density(case):
    """``(B_c, B_a)`` [T]: the DC part and the AC amplitude of the flux density in the rod of a
    UKP (:class:`vibrocontact.transducer.UKPCase`), ``B = mu_r mu0 H`` with ``H`` from the
    reluctance network of :func:`vibrocontact.transducer.field_amplitudes`."""
    from . import transducer

    H_c, H_a = transducer.field_amplitudes(
        case.bias_current_A, case.ac_current_A, case.turns, case.length_m, case.core_area_m2,
        case.gap_m, case.gap_area_m2, case.relative_permeability)
    mu = case.relative_permeability * transducer.MU0
    return mu * H_c, mu * H_a


def ukp_drive_budget(case, run, rho):
    """Eddy loss of a UKP's own drive against the mechanical work of one step.

    ``case``: the physical :class:`~vibrocontact.transducer.UKPCase` whose dimensionless
    groups the scene ``run`` (a :class:`~vibrocontact.scenes.ukp.UKPRun`) simulates; ``rho``
    the core's resistivity [ohm m] (a ferrite's is not in the case: pass it). Over the
    burst of ``periods`` drive periods the function returns a dict (SI units):

    ``frequency_Hz``, ``B_dc_T``, ``B_ac_T``; ``skin_depth_m`` (at the drive frequency);
    ``eddy_loss_W`` (mean of :func:`bar_instantaneous_loss` over a period, B_dc does not
    dissipate) and ``eddy_energy_J`` over the burst; ``drive_work_J``, the work of the
    end-force pair ``[P, 0, ..., -P] sin(omega t)`` on the rod over the burst (from the
    run's end velocities), and ``drive_power_W`` (over the burst); ``step_work_J``, the pull
    ``F`` times the step ``psi_max``; and ``eddy_over_drive``, ``eddy_energy_J/drive_work_J``.
    """
    from . import transducer

    units = transducer.paper_units(case)
    frequency = case.omega_rad_per_s / (2 * math.pi)
    B_dc, B_ac = ukp_core_flux_density(case)
    volume = case.core_area_m2 * case.length_m
    coefficient = bar_loss_coefficient(case.width_m, case.height_m)
    omega = case.omega_rad_per_s
    eddy_loss = coefficient * (omega * B_ac) ** 2 / 2 * volume / rho   # mean of cos^2 = 1/2
    burst = run.burst_duration * units.time_s
    p = run.parameters
    t = run.t
    drive = p["drive_sign"] * p["damping"] * np.where(t < run.burst_duration,
                                                       np.sin(p["omega"] * t), 0.0)
    power = drive * (run.left_velocity - run.right_velocity)        # +P left, -P right
    work = float(np.trapezoid(power, t)) * units.force_N * units.displacement_m
    step_work = (p["force"] * units.force_N) * (run.psi_max * units.displacement_m)
    mu = case.relative_permeability * transducer.MU0
    return dict(frequency_Hz=frequency, B_dc_T=B_dc, B_ac_T=B_ac,
                skin_depth_m=skin_depth(rho, frequency, mu), eddy_loss_W=eddy_loss,
                eddy_energy_J=eddy_loss * burst, burst_s=burst, drive_work_J=work,
                drive_power_W=work / burst, step_work_J=step_work,
                eddy_over_drive=eddy_loss * burst / work)


def format_frequency(value):
    """A frequency [Hz] with an SI prefix, for tables and labels (``"60.6 kHz"``)."""
    for scale, unit in ((1e9, "GHz"), (1e6, "MHz"), (1e3, "kHz"), (1.0, "Hz")):
        if value >= scale:
            return f"{value / scale:.3g} {unit}"
    return f"{value:.3g} Hz"


def biased_sine_sheet_losses(x_value, b, rho, mu, B_dc, B_ac, periods=4, steps=400):
    """The instantaneous loss of a sheet under ``B = B_dc + B_ac sin(wt)``, two ways.

    The drive frequency is the one at which the sheet (full thickness ``b`` m, resistivity
    ``rho`` ohm m, permeability ``mu`` H/m) is ``x_value`` skin depths thick. Runs
    :func:`sheet_loss_time_domain` over ``periods`` periods of ``steps`` steps and returns,
    over the last period, ``(phase t/T, B, p_law, p_diffusion)``: the flux density [T] and
    the low-frequency law :func:`instantaneous_loss` and the diffusion solution, both over
    the mean of :func:`classical_loss` for the AC amplitude alone.
    """
    f_drive = rho * x_value**2 / (math.pi * mu * b**2)
    times = np.arange(periods * steps + 1) / (steps * f_drive)
    flux, flux_rate = biased_sine_flux_density(times, B_dc, B_ac, f_drive)
    law = instantaneous_loss(flux_rate, b, rho, 1.0)
    diffusion = sheet_loss_time_domain(flux, times, b=b, rho=rho, mu=mu, V=1.0)
    mean_classical = classical_loss(B_ac, f_drive, b, rho, 1.0)
    last = slice(-steps - 1, None)
    phase = times[last] * f_drive - (periods - 1)
    return phase, flux[last], law[last] / mean_classical, diffusion[last] / mean_classical
