"""The UKP's magnetic circuit, drive and the paper's units."""
import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from vibrocontact import fe
from vibrocontact import transducer as tr

CIRCUIT = dict(turns=200, length_m=0.05, core_area_m2=25e-6, gap_m=50e-6, gap_area_m2=30e-6,
               relative_permeability=150.0)


def coenergy_pull(current, turns, length_m, core_area_m2, gap_m, gap_area_m2, relative_permeability):
    """Pull per end from the virtual work of the circuit's magnetic co-energy.

    W'(I, h) = (n I)^2 / (2 R(h)), R = l/(mu S1) + 2 h/(mu0 S2); both gaps close together,
    so -dW'/dh at constant current (> 0: the force pulls the gaps shut) is the total pull
    of the two ends.
    """
    mu = relative_permeability * tr.MU0

    def coenergy(h):
        reluctance = length_m / (mu * core_area_m2) + 2 * h / (tr.MU0 * gap_area_m2)
        return (turns * current) ** 2 / (2 * reluctance)

    step = 1e-4 * gap_m
    total = -(coenergy(gap_m + step) - coenergy(gap_m - step)) / (2 * step)
    return total / 2


def test_normal_force_matches_the_coenergy_of_the_reluctance_network():
    for current in (0.1, 0.7, 2.0):
        expected = coenergy_pull(current, **CIRCUIT)
        assert tr.normal_force(current, **CIRCUIT) == pytest.approx(expected, rel=1e-7)


def test_core_field_obeys_ampere_and_flux_continuity():
    current = 0.8
    H_core = tr.core_field(current, **CIRCUIT)
    pull = tr.normal_force(current, **CIRCUIT)
    B_gap = math.sqrt(2 * tr.MU0 * pull / CIRCUIT["gap_area_m2"])  # Maxwell stress B^2/(2 mu0)
    B_core = CIRCUIT["relative_permeability"] * tr.MU0 * H_core
    # the same flux crosses the core and each gap
    assert B_core * CIRCUIT["core_area_m2"] == pytest.approx(B_gap * CIRCUIT["gap_area_m2"], rel=1e-12)
    # Ampere: the field integrated round the loop equals the ampere-turns
    loop = H_core * CIRCUIT["length_m"] + 2 * B_gap / tr.MU0 * CIRCUIT["gap_m"]
    assert loop == pytest.approx(CIRCUIT["turns"] * current, rel=1e-12)


def test_printed_forms_agree_only_without_a_gap():
    no_gap = dict(CIRCUIT, gap_m=0.0)
    assert tr.normal_force(1.0, **no_gap, printed=True) == pytest.approx(tr.normal_force(1.0, **no_gap), rel=1e-14)
    assert tr.core_field(1.0, **no_gap, printed=True) == pytest.approx(tr.core_field(1.0, **no_gap), rel=1e-14)
    printed = tr.normal_force(1.0, **CIRCUIT, printed=True)
    derived = tr.normal_force(1.0, **CIRCUIT)
    c = CIRCUIT
    core = c["length_m"] * c["gap_area_m2"] / c["core_area_m2"]
    factor = ((core + 2 * c["relative_permeability"] * c["gap_m"]) / (core + 2 * c["gap_m"])) ** 2
    assert printed / derived == pytest.approx(factor, rel=1e-12)
    assert factor > 1.3  # not a small correction for a ferrite with a 50 um gap
    # with mu_r = 1 the printed gap term is right
    air = dict(CIRCUIT, relative_permeability=1.0)
    assert tr.normal_force(1.0, **air, printed=True) == pytest.approx(tr.normal_force(1.0, **air), rel=1e-14)


def test_scaling_laws():
    pull = tr.normal_force(np.array([0.5, 1.0, -1.0, 2.0]), **CIRCUIT)
    assert pull[1] / pull[0] == pytest.approx(4.0) and pull[3] / pull[1] == pytest.approx(4.0)
    assert pull[2] == pytest.approx(pull[1])  # attraction whatever the current's sign
    case = tr.example_ferrite_ukp()
    P = tr.drive_amplitude(case)
    doubled = dataclasses.replace(case, ac_current_A=2 * case.ac_current_A)
    assert tr.drive_amplitude(doubled) == pytest.approx(2 * P)
    # (k_f F_N)~ = k_f F_N mu~/P goes as I_c^2/I_a
    base = tr.to_dimensionless(case)[1].friction_force
    assert tr.to_dimensionless(doubled)[1].friction_force == pytest.approx(base / 2)
    tripled_bias = dataclasses.replace(case, bias_current_A=3 * case.bias_current_A)
    assert tr.to_dimensionless(tripled_bias)[1].friction_force == pytest.approx(9 * base)


def test_magnetostrictive_force_is_linear_in_field_area_and_coefficient():
    assert tr.magnetostrictive_force(100.0, 2e-5, 300.0) == pytest.approx(0.6)
    Hc, Ha = tr.field_amplitudes(1.0, 0.25, **CIRCUIT)
    assert Ha / Hc == pytest.approx(0.25)


def test_modulation_depth_matches_the_first_harmonic_of_the_pull():
    bias, ac, n = 0.6, 0.2, 256
    phase = 2 * math.pi * np.arange(n) / n
    pull = tr.normal_force(bias + ac * np.sin(phase), **CIRCUIT)
    spectrum = np.fft.rfft(pull) / n
    mean, sine_amplitude = spectrum[0].real, -2 * spectrum[1].imag
    assert tr.modulation_depth(bias, ac) == pytest.approx(sine_amplitude / mean, rel=1e-12)


def test_round_trip_physical_to_dimensionless_and_back():
    case = dataclasses.replace(tr.example_ferrite_ukp(), omega_rad_per_s=3.1e5, pull_force_N=0.03)
    units, groups = tr.to_dimensionless(case)
    back = tr.from_dimensionless(groups, units)
    assert back.omega_rad_per_s == pytest.approx(case.omega_rad_per_s, rel=1e-14)
    assert back.damping_kg_per_s == pytest.approx(units.damping_kg_per_s, rel=1e-14)
    assert back.pull_force_N == pytest.approx(case.pull_force_N, rel=1e-14)
    assert back.friction_force_N == pytest.approx(case.friction_coefficient * tr.normal_force_of(case), rel=1e-14)
    assert back.drive_amplitude_N == pytest.approx(units.drive_amplitude_N, rel=1e-14)


@settings(max_examples=50, deadline=None)
@given(m=st.floats(1e-4, 1e2), k=st.floats(1e2, 1e10), P=st.floats(1e-3, 1e3),
       omega=st.floats(0.1, 3.0), damping=st.floats(1e-3, 1.0), friction=st.floats(1e-3, 0.1),
       pull=st.floats(0.0, 0.1))
def test_dimensionless_back_to_physical_follows_the_papers_definitions(m, k, P, omega, damping, friction, pull):
    units = tr.PaperUnits(mass_kg=m, stiffness_N_per_m=k, damping_kg_per_s=damping * math.sqrt(m * k),
                          drive_amplitude_N=P)
    groups = tr.DimensionlessUKP(omega=omega, damping=damping, friction_force=friction,
                                 pull_force=pull, modulation_depth=0.0)
    loads = tr.from_dimensionless(groups, units)
    mu = loads.damping_kg_per_s
    mu_bar = mu / math.sqrt(m * k)  # the paper's definitions, written out
    assert loads.omega_rad_per_s * math.sqrt(m / k) == pytest.approx(omega, rel=1e-12)
    assert mu_bar == pytest.approx(damping, rel=1e-12)
    assert loads.friction_force_N * mu_bar / P == pytest.approx(friction, rel=1e-12)
    assert loads.pull_force_N * mu_bar / P == pytest.approx(pull, rel=1e-12, abs=1e-300)
    # the signal scales: U~ = U mu sqrt(k/m)/P, U'~ = U' mu/P, t~ = t sqrt(k/m)
    assert 1 / units.displacement_m == pytest.approx(mu * math.sqrt(k / m) / P, rel=1e-12)
    assert 1 / units.velocity_m_per_s == pytest.approx(mu / P, rel=1e-12)
    assert 1 / units.time_s == pytest.approx(math.sqrt(k / m), rel=1e-12)


def test_dimensionless_groups_do_not_depend_on_the_unit_system():
    # the same case in grams, millimetres and milliseconds
    si = tr.paper_units(tr.example_ferrite_ukp())
    gram, mm, ms = 1e3, 1e3, 1e3  # per kg, per m, per s
    newton = gram * mm / ms**2
    other = tr.PaperUnits(mass_kg=si.mass_kg * gram, stiffness_N_per_m=si.stiffness_N_per_m * newton / mm,
                          damping_kg_per_s=si.damping_kg_per_s * gram / ms,
                          drive_amplitude_N=si.drive_amplitude_N * newton)
    assert other.damping == pytest.approx(si.damping, rel=1e-12)
    assert other.displacement_m == pytest.approx(si.displacement_m * mm, rel=1e-12)
    assert other.velocity_m_per_s == pytest.approx(si.velocity_m_per_s * mm / ms, rel=1e-12)
    assert other.time_s == pytest.approx(si.time_s * ms, rel=1e-12)
    assert other.force_N == pytest.approx(si.force_N * newton, rel=1e-12)


def test_physical_formulas_have_the_right_dimensions():
    units = pytest.importorskip("sympy.physics.units")
    A, m, T = units.ampere, units.meter, units.tesla
    base = [units.kilogram, m, units.second, A]

    def is_pure_number(expr):
        return not units.convert_to(expr, base).has(units.Quantity)

    circuit = dict(turns=200, length_m=0.05 * m, core_area_m2=25e-6 * m**2, gap_m=5e-5 * m,
                   gap_area_m2=25e-6 * m**2, relative_permeability=100)
    pull = tr.normal_force(0.5 * A, **circuit, mu0=units.magnetic_constant)
    assert is_pure_number(pull / units.newton)
    assert not is_pure_number(pull / units.joule)  # the check can fail
    H = tr.core_field(0.5 * A, **circuit)
    assert is_pure_number(H / (A / m))
    P = tr.magnetostrictive_force(H, circuit["core_area_m2"], 300 * T)
    assert is_pure_number(P / units.newton)


def test_one_element_rod_of_the_case_resonates_at_the_papers_frequency_unit():
    case = tr.example_ferrite_ukp()
    units = tr.paper_units(case)
    length, EA, rhoA = tr.rod_properties(case)
    M, K = fe.bar_model(1, length, EA, rhoA)
    omega = fe.natural_frequencies(M, K)
    assert omega[1] == pytest.approx(units.frequency_rad_per_s, rel=1e-12)
    C = fe.mass_damping(M, case.damping_nu_kg_per_m3_s / case.density_kg_per_m3)
    phi = np.array([1.0, -1.0])  # the paper's mu is the modal damping of this mode
    assert phi @ C @ phi == pytest.approx(units.damping_kg_per_s, rel=1e-12)
    # finer meshes: the rod's first elastic mode at omega~ -> pi/(2 sqrt 3)
    fine = fe.natural_frequencies(*fe.bar_model(40, length, EA, rhoA), 2)[1]
    assert fine / units.frequency_rad_per_s == pytest.approx(math.pi / (2 * math.sqrt(3)), rel=1e-3)


def test_example_case_has_the_papers_groups_and_is_physically_plausible():
    case = tr.example_ferrite_ukp()
    units, groups = tr.to_dimensionless(case)
    assert groups.friction_force == pytest.approx(0.019, rel=1e-12)
    assert groups.pull_force == pytest.approx(0.019 / 2, rel=1e-12)
    assert groups.damping == pytest.approx(0.1, rel=1e-12)
    assert groups.omega == pytest.approx(1.0, rel=1e-12)
    # without vibration the pull cannot overcome static friction at the two supports
    assert case.pull_force_N < 2 * case.friction_coefficient * tr.normal_force_of(case)
    # the bias keeps the ferrite on the linear part of its curve (well below ~0.3-0.4 T)
    H_c, _ = tr.field_amplitudes(case.bias_current_A, case.ac_current_A, *case._circuit())
    assert case.relative_permeability * tr.MU0 * H_c < 0.3
    assert 0 < groups.modulation_depth < 0.2
    other = tr.to_dimensionless(tr.example_ferrite_ukp(friction_force=0.03, damping=0.05))[1]
    assert (other.friction_force, other.damping) == pytest.approx((0.03, 0.05), rel=1e-12)


def test_dimensionless_rod_damping_shapes():
    for shape in ("mass", "stiffness"):
        M, K, C = tr.dimensionless_rod(1, damping=0.1, damping_shape=shape)
        phi = np.array([1.0, -1.0])
        assert phi @ M @ phi == pytest.approx(1.0) and phi @ K @ phi == pytest.approx(1.0)
        assert phi @ C @ phi == pytest.approx(0.1)
    M, K, C_mass = tr.dimensionless_rod(10, 0.1, "mass")
    _, _, C_stiff = tr.dimensionless_rod(10, 0.1, "stiffness")
    slide = np.ones(11)
    assert slide @ C_mass @ slide == pytest.approx(3 * 0.1)
    assert np.allclose(C_stiff @ slide, 0.0)
    with pytest.raises(ValueError, match="damping_shape"):
        tr.dimensionless_rod(2, damping_shape="modal")


def test_ferrite_support_reading_is_the_printed_15_and_obeys_the_coenergy():
    """h as the height of ferrite supports on the plate: the printed (15) is exact, and it is
    the virtual work of the all-ferrite circuit's co-energy (supports of height h shortening)."""
    args = dict(turns=200, length_m=0.05, core_area_m2=25e-6, support_height_m=1e-3,
                support_area_m2=30e-6, relative_permeability=150.0)
    printed = tr.normal_force(0.7, 200, 0.05, 25e-6, 1e-3, 30e-6, 150.0, printed=True)
    assert tr.normal_force_on_supports(0.7, **args) == pytest.approx(printed, rel=1e-12)
    # Maxwell pull on the contact face: B^2 S2/(2 mu0) with B the support's flux density
    mu = 150.0 * tr.MU0
    flux = 200 * 0.7 / (0.05 / (mu * 25e-6) + 2e-3 / (mu * 30e-6))
    assert tr.normal_force_on_supports(0.7, **args) == pytest.approx(
        (flux / 30e-6) ** 2 * 30e-6 / (2 * tr.MU0), rel=1e-12)
    field = tr.core_field_on_supports(0.7, **{k: v for k, v in args.items()})
    assert field == pytest.approx(flux / (mu * 25e-6), rel=1e-12)
    assert field == pytest.approx(tr.core_field(0.7, 200, 0.05, 25e-6, 1e-3, 30e-6, 150.0,
                                                printed=True), rel=1e-12)


def test_h_readings_numbers():
    readings = tr.h_readings()
    gap, sup = readings["air gap"], readings["ferrite supports"]
    case = tr.example_ferrite_ukp()
    ratio = ((case.length_m + 2 * case.relative_permeability * case.gap_m)
             / (case.length_m + 2 * case.gap_m)) ** 2          # S2 = S1 in the example
    assert gap["printed_over_circuit"] == pytest.approx(ratio, rel=1e-12)
    assert sup["printed_over_circuit"] == pytest.approx(1.0, rel=1e-12)
    assert gap["bias_current_A"] == pytest.approx(case.bias_current_A, rel=1e-12)
    # the supports' circuit is less reluctant: a smaller bias current reaches the same case
    assert sup["bias_current_A"] < gap["bias_current_A"]


def test_rayleigh_shape_is_half_mass_half_stiffness():
    M, K, C = tr.dimensionless_rod(3, 0.2, "rayleigh")
    np.testing.assert_allclose(C, 0.1 * M + 0.1 * K)
    with pytest.raises(ValueError, match="rayleigh"):
        tr.dimensionless_rod(3, 0.2, "modal")
