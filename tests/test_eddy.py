"""Tests of vibrocontact.eddy against sympy derivations and finite-difference solutions."""
import math

import mpmath
import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from vibrocontact import eddy

# Illustrative material: a MnZn-like ferrite (order of magnitude only).
FERRITE = dict(rho=5.0, mu=2000 * eddy.MU_0, b=0.01)

positive = st.floats(min_value=1e-3, max_value=1e3, allow_nan=False, allow_infinity=False)

B, f, b, rho, V, l, n, S0, SK, Phi, PhiK, t, x, w = sp.symbols(
    "B f b rho V l n S_0 S_K Phi Phi_K t x omega", positive=True)


def derive_tube_model():
    """The paper's (17) and (18) from the current-tube model, independently of the module."""
    emf_rms = 2 * sp.pi * f * PhiK / sp.sqrt(2)        # e = -dPhi_K/dt, Phi_K sin(wt)
    resistance = rho * sp.pi * b / (l * b / 2)          # ring: length pi b, section l b/2
    tube_power = emf_rms**2 / resistance
    total = sp.simplify(n * tube_power.subs(PhiK, Phi / n))                       # (17)
    eq18 = total.subs(Phi, B * S0).subs(l, V / S0).subs(n, S0 / SK).subs(SK, sp.pi * b**2 / 4)
    return total, sp.simplify(eq18)


def derive_sheet_model():
    """Instantaneous and mean loss of a thin sheet from E = x dB/dt (low frequency)."""
    Bdot = sp.symbols("Bdot", real=True)
    s = sp.symbols("s", real=True)                       # coordinate across the sheet
    density = sp.integrate((s * Bdot) ** 2 / rho, (s, -b / 2, b / 2)) / b
    instantaneous = sp.simplify(density * V)
    rate = sp.diff(B * sp.sin(w * t), t)
    mean = sp.integrate(instantaneous.subs(Bdot, rate), (t, 0, 2 * sp.pi / w)) * w / (2 * sp.pi)
    return Bdot, instantaneous, sp.simplify(mean.subs(w, 2 * sp.pi * f))


_cache = {}  # sympy derivations are slow-ish; hypothesis calls them many times


def derive_tube_model_cached():
    if "tube" not in _cache:
        _cache["tube"] = derive_tube_model()
    return _cache["tube"]


def derive_sheet_model_cached():
    if "sheet" not in _cache:
        _cache["sheet"] = derive_sheet_model()
    return _cache["sheet"]


def sympy_loss_factor():
    return 3 / x * (sp.sinh(x) - sp.sin(x)) / (sp.cosh(x) - sp.cos(x))


def test_tube_model_gives_17_with_n_in_the_denominator():
    eq17, _ = derive_tube_model()
    assert sp.simplify(eq17 - Phi**2 * sp.pi**2 * f**2 * l / (rho * sp.pi * n)) == 0
    # the OCR's "rho pi l" has the wrong dimension: it would cancel the length l
    assert sp.simplify(eq17 - Phi**2 * sp.pi**2 * f**2 * l / (rho * sp.pi * l)) != 0


def test_tube_model_gives_18():
    _, eq18 = derive_tube_model()
    assert sp.simplify(eq18 - sp.pi**2 / 4 * B**2 * f**2 * b**2 * V / rho) == 0


def test_sheet_model_gives_15_and_ratio_three_halves():
    _, _, mean = derive_sheet_model()
    assert sp.simplify(mean - sp.pi**2 * B**2 * f**2 * b**2 * V / (6 * rho)) == 0
    _, eq18 = derive_tube_model()
    ratio = sp.simplify(eq18 / mean)
    assert ratio == sp.Rational(3, 2)
    assert sp.simplify((eq18 - mean) / eq18) == sp.Rational(1, 3)   # the paper's "33 %"
    assert sp.simplify((eq18 - mean) / mean) == sp.Rational(1, 2)   # 50 % over (15)


@settings(max_examples=50, deadline=None)
@given(positive, positive, positive, positive, positive)
def test_module_formulas_match_sympy(Bv, fv, bv, rv, Vv):
    _, eq18 = derive_tube_model_cached()
    _, _, eq15 = derive_sheet_model_cached()
    values = {B: Bv, f: fv, b: bv, rho: rv, V: Vv}
    assert eddy.tube_loss(Bv, fv, bv, rv, Vv) == pytest.approx(float(eq18.subs(values)), rel=1e-12)
    assert eddy.classical_loss(Bv, fv, bv, rv, Vv) == pytest.approx(float(eq15.subs(values)),
                                                                    rel=1e-12)


def test_instantaneous_loss_matches_sympy():
    Bdot, instantaneous, _ = derive_sheet_model_cached()
    rates = np.array([-3.0e3, -1.0, 0.0, 2.5, 7.0e4])
    expected = [float(instantaneous.subs({Bdot: r, b: 1e-3, rho: 4.7e-7, V: 2e-5})) for r in rates]
    assert eddy.instantaneous_loss(rates, 1e-3, 4.7e-7, 2e-5) == pytest.approx(expected, rel=1e-12)


def test_tube_instantaneous_loss_matches_sympy_and_averages_to_18():
    Bdot = sp.symbols("Bdot", real=True)
    ring_resistance = rho * sp.pi * b / (l * b / 2)
    tube_power = (SK * Bdot) ** 2 / ring_resistance                  # e = -S_K dB/dt
    total = (S0 / SK * tube_power).subs(l, V / S0).subs(SK, sp.pi * b**2 / 4)
    assert sp.simplify(total - b**2 * Bdot**2 * V / (8 * rho)) == 0
    values = {b: 2e-3, rho: 3.0, V: 1e-5}
    rates = np.array([-40.0, 0.0, 7.5e3])
    expected = [float(total.subs(values).subs(Bdot, r)) for r in rates]
    assert eddy.tube_instantaneous_loss(rates, 2e-3, 3.0, 1e-5) == pytest.approx(expected, rel=1e-12)
    freq = 1e4
    times = np.linspace(0.0, 1.0 / freq, 4001)
    _, rate = eddy.biased_sine_flux_density(times, 0.1, 0.05, freq)
    mean = np.trapezoid(eddy.tube_instantaneous_loss(rate, 2e-3, 3.0, 1e-5), times) * freq
    assert mean == pytest.approx(eddy.tube_loss(0.05, freq, 2e-3, 3.0, 1e-5), rel=1e-9)


def test_time_domain_rejects_bad_input():
    times = np.array([0.0, 1.0, 2.5, 3.0])
    with pytest.raises(ValueError, match="equally spaced"):
        eddy.sheet_loss_time_domain(np.zeros(4), times, 1e-3, 1.0, 1e-3, 1.0)
    with pytest.raises(ValueError, match="same shape"):
        eddy.sheet_loss_time_domain(np.zeros(3), np.arange(4.0), 1e-3, 1.0, 1e-3, 1.0)


def test_mean_instantaneous_loss_of_biased_sine_is_the_ac_part_only():
    freq, B_dc, B_ac = 50.0, 0.8, 0.3
    times = np.linspace(0.0, 1.0 / freq, 2001)
    flux, rate = eddy.biased_sine_flux_density(times, B_dc, B_ac, freq)
    assert flux.max() == pytest.approx(B_dc + B_ac, rel=1e-6)
    p = eddy.instantaneous_loss(rate, 0.35e-3, 4.7e-7, 1e-4)
    mean = np.trapezoid(p, times) * freq
    assert mean == pytest.approx(eddy.classical_loss(B_ac, freq, 0.35e-3, 4.7e-7, 1e-4), rel=1e-9)
    # the DC part alone dissipates nothing, and does not change the AC loss
    _, rate_dc = eddy.biased_sine_flux_density(times, B_dc, 0.0, freq)
    assert np.all(eddy.instantaneous_loss(rate_dc, 0.35e-3, 4.7e-7, 1e-4) == 0.0)
    _, rate_other_dc = eddy.biased_sine_flux_density(times, -2.0, B_ac, freq)
    np.testing.assert_array_equal(rate_other_dc, rate)


def test_loss_factor_series_and_limits_from_sympy():
    F = sympy_loss_factor()
    assert sp.limit(F, x, 0) == 1
    series = sp.series(F, x, 0, 9).removeO()
    assert series.coeff(x, 4) == sp.Rational(-1, 630)
    assert series.coeff(x, 2) == 0
    assert sp.limit(F * x / 3, x, sp.oo) == 1


def test_loss_factor_matches_high_precision_values():
    F = sp.lambdify(x, sympy_loss_factor(), modules="mpmath")
    xs = np.concatenate([np.geomspace(1e-6, 60.0, 200), [0.999999, 1.0, 1.000001]])
    with mpmath.workdps(60):
        exact = np.array([float(F(mpmath.mpf(float(v)))) for v in xs])
    assert eddy.lamination_loss_factor(xs) == pytest.approx(exact, rel=1e-13)


def test_loss_factor_edges():
    assert eddy.lamination_loss_factor(0.0) == 1.0
    big = eddy.lamination_loss_factor(np.array([800.0, 1e6]))
    assert np.all(np.isfinite(big))
    assert big == pytest.approx(3.0 / np.array([800.0, 1e6]), rel=1e-12)
    grid = np.linspace(0.0, 30.0, 3001)
    values = eddy.lamination_loss_factor(grid)
    assert np.all(np.diff(values) < 0) and values.max() <= 1.0   # so (18) is never within 50 %
    with pytest.raises(ValueError):
        eddy.lamination_loss_factor(-0.1)


def test_skin_depth_definition():
    delta = eddy.skin_depth(4.7e-7, 50.0, 4000 * eddy.MU_0)
    omega = 2 * math.pi * 50.0
    assert delta == pytest.approx(math.sqrt(2 * 4.7e-7 / (omega * 4000 * eddy.MU_0)), rel=1e-14)
    assert 1e-4 < delta < 1e-3       # steel at mains frequency: a fraction of a millimetre


def frequency_for(x_value, rho, mu, b):
    """Frequency at which b/skin_depth = x_value."""
    return rho * x_value**2 / (math.pi * mu * b**2)


@pytest.mark.parametrize("x_value", np.geomspace(0.1, 10.0, 13))
def test_loss_factor_against_phasor_finite_differences(x_value):
    fv = frequency_for(x_value, **FERRITE)
    assert FERRITE["b"] / eddy.skin_depth(FERRITE["rho"], fv, FERRITE["mu"]) == pytest.approx(x_value)
    fd = eddy.lamination_loss_fd(0.2, fv, V=1e-6, **FERRITE)
    classical = eddy.classical_loss(0.2, fv, FERRITE["b"], FERRITE["rho"], 1e-6)
    assert abs(fd / classical - eddy.lamination_loss_factor(x_value)) < 1e-4
    assert eddy.lamination_loss(0.2, fv, V=1e-6, **FERRITE) == pytest.approx(fd, rel=1e-4)


def test_phasor_finite_differences_converge_at_second_order():
    fv = frequency_for(3.0, **FERRITE)
    exact = eddy.lamination_loss(1.0, fv, V=1.0, **FERRITE)
    errors = [abs(eddy.lamination_loss_fd(1.0, fv, V=1.0, n_cells=nc, **FERRITE) / exact - 1)
              for nc in (50, 100, 200)]
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all((orders > 1.8) & (orders < 2.2))


def periodic_loss(x_value, B_dc, B_ac, periods=6, steps_per_period=1000):
    """Time-domain loss over the last period, with its times and the drive's rate."""
    fv = frequency_for(x_value, **FERRITE)
    times = np.arange(periods * steps_per_period + 1) / (steps_per_period * fv)
    flux, rate = eddy.biased_sine_flux_density(times, B_dc, B_ac, fv)
    p = eddy.sheet_loss_time_domain(flux, times, V=1.0, **FERRITE)
    last = slice(-steps_per_period - 1, None)
    return fv, times[last], p[last], rate[last]


@pytest.mark.parametrize("x_value", [0.5, 2.0, 6.0])
def test_time_domain_mean_loss_matches_loss_factor(x_value):
    fv, times, p, _ = periodic_loss(x_value, 0.0, 0.1)
    mean = np.trapezoid(p, times) * fv
    exact = eddy.lamination_loss(0.1, fv, V=1.0, **FERRITE)
    assert mean == pytest.approx(exact, rel=1e-3)


def test_time_domain_instantaneous_loss_tends_to_low_frequency_law():
    errors = []
    for x_value in (0.2, 0.4):
        fv, _, p, rate = periodic_loss(x_value, 0.3, 0.1, periods=4)
        law = eddy.instantaneous_loss(rate, FERRITE["b"], FERRITE["rho"], 1.0)
        errors.append(np.max(np.abs(p - law)) / law.max())
    assert errors[0] < 2e-3
    # the lag of the field behind the flux makes the error O(x^2): halving x quarters it
    assert 3.0 < errors[1] / errors[0] < 5.0


def test_one_percent_frequency():
    steel = dict(b=0.35e-3, rho=4.7e-7, mu=4000 * eddy.MU_0)
    for material in (steel, FERRITE):
        fv = eddy.one_percent_frequency(material["b"], material["rho"], material["mu"])
        x_value = material["b"] / eddy.skin_depth(material["rho"], fv, material["mu"])
        assert 1.0 / eddy.lamination_loss_factor(x_value) - 1.0 == pytest.approx(0.01, rel=1e-9)
        # the first term of the series, 1/F - 1 ~ x^4/630, already gives x to 0.3 %
        assert x_value == pytest.approx(6.3**0.25, rel=3e-3)
    with pytest.raises(ValueError):
        eddy.one_percent_frequency(1e-3, 1.0, 1e-3, tolerance=0.0)


# ---- rectangular bar and the UKP's own drive -------------------------------------------------

def test_bar_loss_coefficient_limits_and_symmetry():
    # a wide bar is a sheet: c -> a^2/12 (the factor of instantaneous_loss)
    assert np.isclose(eddy.bar_loss_coefficient(1e-3, 1.0), 1e-6 / 12, rtol=1e-3)
    # square of side a: Prandtl's torsion constant J = 0.140577 a^4, c = J/(4 a^2)
    assert np.isclose(eddy.bar_loss_coefficient(2.0, 2.0), 0.140577 * 2.0**2 / 4, rtol=1e-5)
    assert eddy.bar_loss_coefficient(1.0, 3.0) == eddy.bar_loss_coefficient(3.0, 1.0)
    # below the sheet value and above the round rod's b^2/32 for the inscribed circle
    assert 1 / 32 < eddy.bar_loss_coefficient(1.0, 1.0) < 1 / 12
    with pytest.raises(ValueError, match="width"):
        eddy.bar_loss_coefficient(0.0, 1.0)


def test_bar_instantaneous_loss_against_finite_differences():
    # solve laplacian(psi) = -1 on the 1 x 2 rectangle, psi = 0 on the edge, 5-point stencil
    nx, ny = 40, 80
    h = 1.0 / nx
    N = (nx - 1) * (ny - 1)
    import scipy.sparse as sparse
    import scipy.sparse.linalg as spla
    lap1 = lambda m: sparse.diags([1.0, -2.0, 1.0], [-1, 0, 1], shape=(m - 1, m - 1)) / h**2
    L = sparse.kronsum(lap1(nx), lap1(ny))
    psi = spla.spsolve(L.tocsc(), -np.ones(N))
    # E = curl(psi z) with laplacian(psi) = dB/dt: (1/A) int |E|^2 = (dB/dt)^2 int psi1/A
    coefficient_fd = psi.sum() * h * h / (1.0 * 2.0)
    assert np.isclose(eddy.bar_loss_coefficient(1.0, 2.0), coefficient_fd, rtol=2e-3)
    assert np.isclose(eddy.bar_instantaneous_loss(3.0, 1.0, 2.0, 0.5, 2.0),
                      coefficient_fd * 9.0 * 2.0 / 0.5, rtol=2e-3)


def test_ukp_core_flux_density_reproduces_the_normal_force():
    from vibrocontact import transducer
    case = transducer.example_ferrite_ukp()
    B_dc, B_ac = eddy.ukp_core_flux_density(case)
    # the flux Phi = B S1 crosses each gap of area S2: F_N = (Phi/S2)^2 S2/(2 mu0)
    gap_B = B_dc * case.core_area_m2 / case.gap_area_m2
    assert np.isclose(transducer.normal_force_of(case),
                      gap_B**2 * case.gap_area_m2 / (2 * transducer.MU0), rtol=1e-12)
    assert np.isclose(B_ac / B_dc, case.ac_current_A / case.bias_current_A, rtol=1e-12)


def test_ukp_drive_budget_scales_with_resistivity_and_the_drive_does_work():
    from vibrocontact import transducer
    from vibrocontact.scenes import ukp
    case = transducer.example_ferrite_ukp()
    run = ukp(elements=2, steps_per_period=60)
    low, high = (eddy.ukp_drive_budget(case, run, rho) for rho in (1.0, 100.0))
    assert low["drive_work_J"] > 0 and low["drive_work_J"] == high["drive_work_J"]
    assert np.isclose(low["eddy_loss_W"] / high["eddy_loss_W"], 100.0, rtol=1e-12)
    assert np.isclose(low["frequency_Hz"], case.omega_rad_per_s / (2 * np.pi))
    assert low["skin_depth_m"] > 10 * case.width_m        # low-frequency law applies
