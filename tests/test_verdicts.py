"""The verdicts on the paper: each flips (or not) where the book says, at converged resolution."""
import importlib
import math

import numpy as np
import pytest
import sympy as sp

from vibrocontact import transducer as tr
from vibrocontact import verdicts as V

ukp = importlib.import_module("vibrocontact.scenes.ukp")
vm = importlib.import_module("vibrocontact.scenes.vibromotor")


@pytest.fixture(scope="module")
def ukp_study():
    return V.ukp_studies(progress=False)


@pytest.fixture(scope="module")
def vm_study():
    return V.vibromotor_studies(progress=False)


@pytest.fixture(scope="module")
def records(ukp_study, vm_study):
    return {r["key"]: r for r in V.all_records(ukp_study, vm_study)}


# ---- default resolutions: within 0.2 % of a 4x refinement ----------------------------------


@pytest.mark.parametrize("elements", ukp.FIG2_ELEMENTS + (ukp.DEFAULT_ELEMENTS,))
def test_ukp_default_resolution_is_within_tolerance_of_a_4x_refinement(elements):
    tol = ukp.RESOLUTION_TOLERANCE
    coarse = ukp.ukp(elements=elements)
    fine = ukp.ukp(elements=elements, steps_per_period=4 * ukp.DEFAULT_STEPS_PER_PERIOD)
    assert coarse.psi_max == pytest.approx(fine.psi_max, rel=tol)
    assert coarse.t_max == pytest.approx(fine.t_max, rel=tol)
    if elements in ukp.FIG2_ELEMENTS:   # the models whose mean velocity the paper discusses
        peak = fine.mean_velocity.max()
        assert abs(coarse.mean_velocity.min() - fine.mean_velocity.min()) <= tol * peak


@pytest.mark.parametrize("elements", ukp.FIG2_ELEMENTS + (ukp.DEFAULT_ELEMENTS,))
def test_ukp_map_resolution_is_within_tolerance_of_a_4x_refinement_for_the_step(elements):
    coarse = ukp.ukp(elements=elements, steps_per_period=ukp.MAP_STEPS_PER_PERIOD)
    fine = ukp.ukp(elements=elements, steps_per_period=4 * ukp.MAP_STEPS_PER_PERIOD)
    assert coarse.psi_max == pytest.approx(fine.psi_max, rel=ukp.RESOLUTION_TOLERANCE)


@pytest.mark.parametrize("form", ukp.DAMPING_FORMS)
def test_ukp_map_resolution_holds_at_the_light_damping_corner(form):
    """The maps' resolution is chosen at mu~ = 0.1; it must hold where the verdict flips."""
    kw = dict(elements=20, damping=0.02, damping_form=form)
    coarse = ukp.ukp(steps_per_period=ukp.MAP_STEPS_PER_PERIOD, **kw)
    fine = ukp.ukp(steps_per_period=4 * ukp.MAP_STEPS_PER_PERIOD, **kw)
    assert coarse.psi_max == pytest.approx(fine.psi_max, rel=5 * ukp.RESOLUTION_TOLERANCE)


def test_the_default_constants_are_what_the_functions_choose(ukp_study):
    assert ukp.default_steps_per_period(ukp_study["time"]) == ukp.DEFAULT_STEPS_PER_PERIOD
    assert ukp.map_steps_per_period(ukp_study["time"]) == ukp.MAP_STEPS_PER_PERIOD
    assert ukp.default_elements(ukp_study["elements"]) == ukp.DEFAULT_ELEMENTS


def test_vibromotor_default_steps_are_within_tolerance_of_a_4x_refinement():
    coarse = vm.vibromotor()
    fine = vm.vibromotor(steps=4 * vm.DEFAULT_STEPS)
    assert coarse.link_step == pytest.approx(fine.link_step, rel=vm.RESOLUTION_TOLERANCE)


# ---- one test per verdict -------------------------------------------------------------------


def test_one_element_is_off_by_more_than_little_at_the_default(records, ukp_study):
    n = records["ukp-one-element"]["numbers"]
    assert abs(n["offset of 1 element"]) > V.LITTLE
    assert records["ukp-one-element"]["verdict"] == "reproduced"
    # it does not depend on the time step: the coarsest rung gives the same verdict
    t = ukp_study["time"]
    i = list(t["elements"]).index(1)
    assert abs(t["values"]["psi_max"][i, 0] / ukp_study["elements"]["reference_psi_max"] - 1) \
        > V.LITTLE


def test_finer_models_step_further_only_at_light_damping(ukp_study):
    dmap = ukp_study["damping"]
    mu = list(dmap["dampings"])
    for form in ukp.DAMPING_FORMS:
        flag = ukp.finer_steps_further(dmap[form]["psi_max"], dmap["elements"])
        assert flag[mu.index(0.02)] == 1 and flag[mu.index(0.03)] == 1, form
        assert flag[mu.index(0.1)] == 0 and flag[mu.index(0.2)] == 0, form
        assert np.isnan(flag[mu.index(0.01)]), form          # no step to compare


def test_finer_larger_verdict_names_both_sides_of_the_band(records):
    verdict = records["ukp-finer-larger"]["verdict"]
    assert "reproduced at mu~ = 0.02, 0.03; not at 0.055, 0.1, 0.2" in verdict
    assert "every damping shape" in verdict
    assert records["ukp-finer-larger"]["holds"] == 0


def test_mean_velocity_verdict_flips_with_the_time_step(ukp_study):
    t = ukp_study["time"]
    fine = V.mean_velocity_signs(t, ukp.DEFAULT_STEPS_PER_PERIOD)
    coarse = V.mean_velocity_signs(t, 100)
    assert fine[20][1] and not fine[10][1]        # converged: 20 elements yes, 10 no
    assert coarse[10][1] and not coarse[20][1]    # at 100 steps per period: the other way


def test_resonance_only_for_one_element(records):
    n = records["ukp-resonance"]["numbers"]
    assert abs(n["largest step at omega~, 1 el."] - 1) <= V.LITTLE + 1e-12
    peak = n[f"largest step at omega~, {ukp.DEFAULT_ELEMENTS} el."]
    assert peak <= n[f"first elastic mode, {ukp.DEFAULT_ELEMENTS} el."]


def test_paper_friction_is_optimal_at_lighter_damping_not_at_the_default(ukp_study):
    best = {d: s["values"][np.nanargmax(s["psi_max"])] for d, s in ukp_study["optimum"].items()}
    assert best[0.055] == ukp.PAPER_KF_FN
    assert best[ukp.DEFAULT_DAMPING] > ukp.PAPER_KF_FN


def test_alpha_hardly_matters(records):
    assert records["ukp-alpha"]["numbers"]["psi_max change over alpha = 0..1"] < V.LITTLE


def test_gamma_verdict_depends_on_the_velocity_unit_of_beta(ukp_study):
    default, fast = V.VELOCITY_SCALES
    assert math.isnan(ukp_study["breakdown"][default])       # no breakdown up to gamma = 200
    assert np.isfinite(ukp_study["breakdown"][fast])          # a breakdown on the falling branch
    sw = ukp_study["gamma"][fast]
    below = sw["values"] < ukp_study["breakdown"][fast]
    assert np.nanmax(np.abs(sw["psi_max"][below] / sw["psi_max"][0] - 1)) > V.LITTLE


def test_gamma_verdict_is_decided_at_both_velocity_scales(ukp_study, records):
    """Regression: at s = 0.06 the runs from gamma = 60 on used to fail (the contact LCP
    ended on a ray), which left the verdict "undecided"; every run must now be solved."""
    for s in V.VELOCITY_SCALES:
        assert not ukp_study["gamma_failures"][s], s
    verdict = records["ukp-gamma"]["verdict"]
    assert "undecided" not in verdict and verdict.startswith(("reproduced", "not"))


def test_printed_15_is_exact_for_ferrite_supports_and_overstates_for_an_air_gap():
    n, I, l, S1, S2, h, mu_r, mu0 = sp.symbols("n I l S1 S2 h mu_r mu0", positive=True)
    printed = (mu_r * mu0 * I * n / (l * S2 / S1 + 2 * h))**2 * S2 / (2 * mu0)
    supports = tr.normal_force_on_supports(I, n, l, S1, h, S2, mu_r, mu0=mu0)
    assert sp.simplify(printed - supports) == 0
    field = tr.core_field_on_supports(I, n, l, S1, h, S2, mu_r)
    printed_19 = I * n / (mu0 * (l + 2 * h * S1 / S2))
    assert sp.simplify(printed_19 * mu0 - field) == 0         # (19) but for its 1/mu0
    readings = tr.h_readings()
    assert readings["air gap"]["printed_over_circuit"] == pytest.approx(1.434, abs=1e-3)
    assert readings["ferrite supports"]["printed_over_circuit"] == pytest.approx(1.0, rel=1e-12)


def test_eq19_verdict_names_its_unit(records):
    assert records["ukp-eq19"]["numbers"]["unit of the printed form"] == "ampere/henry"


def test_eddy_33_percent_only_relative_to_18(records):
    n = records["eddy-33"]["numbers"]
    assert n["(tube - classical)/tube"] == pytest.approx(1 / 3)
    assert n["(tube - classical)/classical"] == pytest.approx(0.5)


def test_printed_fy_pulls_the_tip_off_at_both_angles(vm_study):
    for printed, corrected in vm_study["preload"].values():
        assert printed < 0 < corrected


def test_500_steps_are_accurate_at_phi_zero_but_not_converged_on_the_default_plane(
        records, vm_study):
    n = records["vm-500-steps"]["numbers"]
    assert n["link step error, 500 steps, phi = 0 deg"] < vm.RESOLUTION_TOLERANCE
    default_error = n[f"link step error, 500 steps, phi = {vm.DEFAULT_PHI_DEG:g} deg"]
    assert default_error > vm.RESOLUTION_TOLERANCE
    # the verdict's accuracy clause follows the numbers
    verdict = records["vm-500-steps"]["verdict"]
    assert ("not at" in verdict) == (default_error > 0.01)
    at_zero = vm_study["paper_steps"][0.0]                 # stable at phi = 0
    assert at_zero["energy_rise"] <= vm.ENERGY_TOLERANCE
    assert at_zero["penetration"] <= vm.PENETRATION_TOLERANCE


def test_records_are_plain_and_render(records):
    for r in records.values():
        assert set(r) == {"key", "claim", "reference", "verdict", "conditions", "numbers",
                          "holds"}
        assert r["reference"].startswith("paper")
        for value in r["numbers"].values():
            assert isinstance(value, (int, float, str))
    table = V.table_markdown(list(records.values()))
    assert table.count("\n") == len(records) + 1


# ---- the integrator: the base scheme's claims and the step as printed ----------------------

from vibrocontact.studies import gn22_claims as G  # noqa: E402
from vibrocontact.studies import paper_step as PS  # noqa: E402


def test_gn22_order_is_two_at_beta1_half_and_one_above():
    trapezoidal, dissipative = G.order_study(0.5, 0.5), G.order_study(0.5, 0.6)
    assert trapezoidal["converged"] and dissipative["converged"]
    assert trapezoidal["order"] > 1.95
    assert 0.9 < dissipative["order"] < 1.1


@pytest.mark.parametrize("beta0, beta1", [(0.0, 0.5), (1 / 6, 0.5), (0.3, 0.7)])
def test_stability_limit_is_the_closed_form_and_integrate_blows_up_past_it(beta0, beta1):
    found = G.numerical_limit(beta0, beta1)
    assert found == pytest.approx(math.sqrt(2 / (beta1 - beta0)), rel=1e-8)
    assert G.growth_over(beta0, beta1, 0.98 * found) < 1 + 1e-9
    assert G.growth_over(beta0, beta1, 1.02 * found) > 1e6


def test_unconditional_and_unstable_settings():
    assert math.isinf(G.numerical_limit(0.5, 0.5))
    assert math.isinf(G.numerical_limit(0.605, 0.6))
    assert G.numerical_limit(0.5, 0.45) == 0.0


def test_energy_conserved_at_beta1_half_and_lost_above_and_at_impacts():
    assert abs(G.energy_drift(0.5, 0.5, 32)) < 1e-12
    assert G.energy_drift(0.6, 0.6, 64) < -0.5
    impact = G.impact_energy(10, 4)
    assert impact["largest_rise"] < 1e-12 and impact["lost"] > 0.01


def test_paper_step_as_printed_is_first_order_and_the_corrections_restore_two():
    names = ("Coulomb oscillator", "Den Hartog", "ramp, k_s = k_f")
    ev = PS.event_correction_orders(names)
    for name in ("Coulomb oscillator", "Den Hartog"):
        assert ev["with"][name][2] > 1.9, name
        assert 0.8 < ev["without"][name][2] < 1.2, name
        assert ev["without"][name][1][-1] > 10 * ev["with"][name][1][-1], name
    # a breakaway without a force jump: nothing to correct, second order either way
    assert ev["without"]["ramp, k_s = k_f"][2] > 1.8


def test_one_pair_takes_a_second_pass_only_at_state_changes():
    """The remark "with one pair no iteration is needed" fails literally: some steps take a
    second (or third) pass, but only steps at which the pair changes state."""
    share = PS.iteration_share(PS.single_pair_runs(**PS.PAPER))
    assert 0 < share["iterating"] == share["at events"]
    assert share["share"] < 0.01
    assert all(c[4] == 0 for c in share["per case"].values())


def test_integrator_records_follow_their_numbers():
    recs = {r["key"]: r for r in V.integrator_records()}
    assert recs["gn22-order"]["holds"] == 1 and "not for beta1 = 0.6" in \
        recs["gn22-order"]["verdict"]
    assert recs["gn22-stability"]["holds"] == 1
    assert recs["gn22-stability"]["numbers"]["numerical limits equal the closed form"] == "yes"
    assert recs["gn22-energy"]["holds"] == 1
    assert recs["paper-step-order"]["holds"] == 0
    assert "Coulomb oscillator" in recs["paper-step-order"]["verdict"]
    assert recs["paper-one-pair"]["holds"] == 0
