"""Scene B, the vibromotor's free motion (eqs. 21-22): geometry, preload and the physics of a run."""
import math
import warnings

import numpy as np
import pytest

from vibrocontact import ContactWarning, StabilityWarning
from vibrocontact.geometry import plane_rows
from vibrocontact.scenes.vibromotor import (
    DEFAULT_ELEMENTS,
    DEFAULT_PHI_DEG,
    DEFAULT_STEPS,
    ENERGY_TOLERANCE,
    RESOLUTION_TOLERANCE,
    default_phi_deg,
    default_steps,
    steps_convergence,
    contact_rows,
    extrapolate,
    integrator_map,
    link_first_stop,
    map_cell,
    mechanical_energy,
    model_size_study,
    quiet_run,
    run_checks,
    setup,
    static_preload,
    step_characteristics,
    transducer_matrices,
    vibromotor,
)


@pytest.fixture(scope="module")
def default_run():
    return vibromotor(phi=0.0, span=10.0, steps=500)


@pytest.fixture(scope="module")
def default_scene_run():
    """The scene at its defaults (an inclined plane on which the pair opens and strikes)."""
    return vibromotor()


@pytest.fixture(scope="module")
def striking_run():
    """Mass on springs on an inclined plane: the contact opens and the tip strikes the link."""
    return vibromotor(elements=0, phi=math.radians(10), span=10.0, steps=500)


@pytest.fixture(scope="module")
def inclined_frame_run():
    """The paper's six-element frame on a plane at +10 deg, fine step (dt = T/200)."""
    return vibromotor(elements=6, phi=math.radians(10), steps=4000, span=20)


@pytest.fixture(scope="module")
def inclined_frame_run_paper_dt():
    """The six-element frame at -5 deg with the paper's step T/50 (1000 steps over 20 T, to rest)."""
    return vibromotor(elements=6, phi=math.radians(-5), steps=1000, span=20)


RUNS = ["default_run", "striking_run", "inclined_frame_run", "inclined_frame_run_paper_dt"]


# ---- geometry, eq. (22) -------------------------------------------------------------------------

@pytest.mark.parametrize("phi", [-0.4, 0.0, 0.2])
def test_rows_are_the_geometry_modules_rows_22(phi):
    for got, want in zip(contact_rows(phi, 7, 3, 4, 6), plane_rows(7, (3, 4), phi, link=6)):
        assert np.array_equal(got, want)


def test_rows_at_phi_zero_pick_the_transverse_and_longitudinal_dofs():
    normal, tangent = contact_rows(0.0, 5, tip_u=1, tip_v=2, link=4)
    assert normal.tolist() == [0, 0, -1, 0, 0]     # P_N U = -v <= d0: the link is below the tip
    assert tangent.tolist() == [0, -1, 0, 0, -1]   # slip = -u' - u0'


@pytest.mark.parametrize("phi", [-1.2, -0.3, 0.1, 0.7, 1.4])
def test_rows_are_orthonormal_on_the_tip(phi):
    normal, tangent = contact_rows(phi, 4, 0, 1, 3)
    tip = slice(0, 2)
    assert normal[tip] @ tangent[tip] == pytest.approx(0, abs=1e-15)
    assert np.linalg.norm(normal[tip]) == pytest.approx(1)
    assert np.linalg.norm(tangent[tip]) == pytest.approx(1)
    assert normal[3] == 0 and tangent[3] == -1


def test_pressing_force_of_the_paper_sign_would_open_the_contact():
    """(21) prints +F_y in the v row; with (2a) and (22) that pulls the tip off the link."""
    sc = setup(elements=0, phi=0.0)
    literal = sc.preload.copy()
    literal[sc.tip_v] *= -1
    with pytest.raises(ValueError, match="does not press"):
        static_preload(sc.model.K, sc.contact.normal, sc.contact.tangent, literal, 0.0, sc.link)


# ---- transducer and preload ---------------------------------------------------------------------

@pytest.mark.parametrize("elements", [1, 3, 6])
def test_frame_tip_stiffnesses_are_k_l_and_k_s(elements):
    M, K, iu, iv = transducer_matrices(elements, ks_over_kl=0.02)
    compliance = np.linalg.inv(K)
    assert 1 / compliance[iu, iu] == pytest.approx(1.0)    # k_l = EA/L
    assert 1 / compliance[iv, iv] == pytest.approx(0.02)   # k_s = 3 EI/L^3


def test_period_is_that_of_the_model_in_use():
    assert setup(elements=0, phi=0.0).period == pytest.approx(2 * math.pi)      # mass m on spring k_l
    # clamped-free rod: omega_1 = (pi/2) sqrt(k_l/m), T = 4; the FE value approaches from below
    periods = [setup(elements=n, phi=0.0).period for n in (2, 6, 24)]
    assert periods[0] < periods[1] < periods[2] < 4.0
    assert periods[2] == pytest.approx(4.0, rel=1e-3)


@pytest.mark.parametrize("elements,phi", [(0, 0.0), (0, 0.3), (6, 0.0), (6, 0.2)])
def test_static_preload_solves_the_kkt_system(elements, phi):
    sc = setup(elements=elements, phi=phi)
    u, K, n = sc.u_static, sc.model.K, sc.contact.normal
    assert np.allclose(K @ u, sc.preload - n * sc.normal_force0, atol=1e-12)
    assert n @ u == pytest.approx(0.0, abs=1e-12)
    assert sc.normal_force0 > 0
    if phi == 0:
        assert sc.normal_force0 == pytest.approx(0.075)   # F_N = F_y at phi = 0
        assert sc.u_p == pytest.approx(1.0)                # u_p = F_x/k_l


# ---- the run ------------------------------------------------------------------------------------

def _link_momentum_balance(run):
    res, sc = run.result, run.setup
    m0 = sc.model.M[sc.link, sc.link]
    momentum = m0 * res.v[:, sc.link]
    received = sc.contact.tangent[sc.link] * np.cumsum(res.tangent_impulse[:, 0])
    return momentum, received


@pytest.mark.parametrize("which", RUNS)
def test_link_momentum_equals_the_tangential_impulse_it_received(which, request):
    momentum, received = _link_momentum_balance(request.getfixturevalue(which))
    assert np.abs(momentum).max() > 0.01
    assert np.allclose(momentum, received, atol=1e-10)


@pytest.mark.parametrize("which", RUNS)
def test_no_penetration(which, request):
    run = request.getfixturevalue(which)
    gap_use = run.result.u @ run.setup.contact.normal
    assert gap_use.max() <= 1e-9


@pytest.mark.parametrize("which", RUNS)
def test_energy_never_rises_above_the_initial_energy(which, request):
    run = request.getfixturevalue(which)
    energy = mechanical_energy(run)
    assert energy[0] > 0
    assert (energy - energy[0]).max() <= 1e-9 * energy[0]
    assert energy[-1] < 0.01 * energy[0]


@pytest.mark.parametrize("which", RUNS)
def test_run_checks_agree_and_the_link_ends_at_rest(which, request):
    run = request.getfixturevalue(which)
    checks = run_checks(run)
    assert checks["momentum_error"] < 1e-10 and checks["penetration"] <= 1e-9
    assert checks["energy_rise"] <= ENERGY_TOLERANCE
    assert run.at_rest and run.first_stop is not None and run.link_step < 0


def test_inclined_frame_stays_closed_once_the_step_resolves_it(inclined_frame_run):
    """At dt = T/200 the frame's tip never leaves the plane at +10 deg; it slips, then sticks."""
    state = inclined_frame_run.result.state[:, 0]
    assert np.mean(state == 0) < 0.01 and np.any(state == 2) and state[-1] == 1


def test_paper_step_count_is_within_one_percent_from_minus_5_to_20_deg():
    """500 steps over 10 T: within 1 % of 8000 steps at -5..+20 deg, no energy rise (the pair
    stays closed there; on the planes where it opens the chapter shows they are not)."""
    for phi in (-5, 5, 10, 15, 20):
        coarse, _ = quiet_run(phi=math.radians(phi), steps=500, span=10.0)
        fine, texts = quiet_run(phi=math.radians(phi), steps=8000, span=10.0)
        assert not texts and run_checks(coarse)["energy_rise"] <= ENERGY_TOLERANCE
        off = abs(coarse.link_step / fine.link_step - 1)
        assert off < 0.01, (phi, off)


def test_integrator_map_classifies_runs():
    grid = integrator_map([0, 5], [0, 6], steps=500, span=10.0)
    assert (grid["status"] == "ok").all() and not grid["messages"]
    assert (grid["forced"] == 0).all() and (grid["warned"] == 0).all()
    assert np.isfinite(grid["link_step"]).all()


@pytest.fixture(scope="module")
def paper_step_map():
    """The book's map: 500 steps, the angles and sizes of its "Limits" section."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", ContactWarning)   # the map must catch every one
        return integrator_map([-10, -5, 0, 5, 10, 15, 20], [0, 1, 2, 4, 6, 8, 12, 16], span=10.0)


def test_map_nothing_fails_or_gains_energy_at_the_paper_step(paper_step_map):
    grid = paper_step_map
    assert set(grid["status"].ravel()) <= {"ok", "forced"}
    assert np.nanmax(grid["energy_rise"]) <= ENERGY_TOLERANCE
    assert np.nanmax(grid["penetration"]) <= 1e-9
    assert np.nanmax(grid["momentum_error"]) < 1e-12


def test_map_forced_steps_come_with_exactly_one_warning(paper_step_map):
    grid = paper_step_map
    forced = grid["forced"] > 0
    assert np.array_equal(grid["warned"], forced.astype(int))
    assert np.array_equal(grid["status"] == "forced", forced)
    for (phi, n), text in grid["messages"].items():
        i, j = list(grid["phis_deg"]).index(phi), list(grid["elements"]).index(n)
        assert grid["forced"][i, j] > 0 and f"at {grid['forced'][i, j]} step(s)" in text
    assert map_cell("forced", 3) == "stick x3" and map_cell("ok", 0) == "ok"


def test_map_forced_steps_only_on_inclined_planes_with_six_or_more_elements(paper_step_map):
    grid = paper_step_map
    forced = grid["forced"] > 0
    assert not forced[:, grid["elements"] < 6].any()
    assert not forced[grid["phis_deg"] == 0].any()


@pytest.mark.parametrize("elements,phi_deg,count", [(6, -10, 1), (6, 20, 1), (12, 5, 2),
                                                    (16, -10, 3), (16, 10, 3)])
def test_former_forced_stick_reproducers_stay_dissipative(elements, phi_deg, count):
    """Runs at 500 steps in which the active-set step once had to force a stick (``count``
    steps): the step may need no more of them, warns once if it needs any, and stays
    dissipative and without penetration."""
    run, texts = quiet_run(elements=elements, phi=math.radians(phi_deg), span=10.0, steps=500)
    forced = run.stats["forced_stick_steps"]
    assert forced <= count and len(texts) == (forced > 0)
    checks = run_checks(run)
    assert checks["energy_rise"] <= ENERGY_TOLERANCE and checks["penetration"] <= 1e-9


@pytest.mark.parametrize("elements,phi_deg", [(6, 10), (12, 5)])
def test_release_reproducers_no_longer_inject_energy(elements, phi_deg):
    """Once: a loaded pair that opened in a step threw the tip off with more than E(0)."""
    run, _ = quiet_run(elements=elements, phi=math.radians(phi_deg), span=10.0, steps=500)
    assert np.any(run.result.state[:, 0] == 0)     # the pair is released during the run
    energy = mechanical_energy(run)
    assert (energy - energy[0]).max() <= ENERGY_TOLERANCE * energy[0]


def test_quiet_run_catches_only_the_contact_warning():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        run, texts = quiet_run(elements=6, phi=math.radians(-10), span=10.0, steps=500)
    forced = run.stats["forced_stick_steps"]
    assert len(texts) == (forced > 0) and all("Coulomb" in t for t in texts)


@pytest.mark.parametrize("phi_deg", [-10, -5, 5, 10, 15, 20])
def test_default_model_needs_no_forced_stick_from_1000_steps(phi_deg):
    for steps in (1000, 2000):
        with warnings.catch_warnings():
            warnings.simplefilter("error", ContactWarning)
            vibromotor(phi=math.radians(phi_deg), steps=steps, span=10.0)


def test_striking_run_opens_and_recloses():
    state = vibromotor(elements=0, phi=math.radians(10), span=10.0, steps=500).result.state[:, 0]
    opened = np.nonzero(state == 0)[0]
    assert opened.size > 0 and state[opened[-1] + 1:].size > 0
    assert np.any(state[opened[0]:] != 0)


def test_link_ends_at_rest_after_one_step(default_run):
    run = default_run
    assert run.at_rest
    assert run.first_stop is not None
    assert 0 < run.first_stop_time < 2
    assert run.link_step < 0                   # forward is -u0 in (22)'s sign
    assert run.psi_p == pytest.approx(run.final_position - run.link_step)


def test_link_first_slides_with_the_friction_deceleration():
    """At release the tip's acceleration far exceeds k_f F_N/m0: the link slips from t = 0 and
    gains speed at exactly k_f F_y/m0 (along the tip's motion), i.e. v0 = -k_f F_y t/m0."""
    run = vibromotor(elements=0, steps=2000, mass_ratio=2.0, phi=0.0, span=10.0)
    res = run.result
    same_slip = (res.state[1:, 0] == 2) & (res.slip_sign[1:, 0] == res.slip_sign[1, 0])
    slipping = np.argmax(~same_slip) + 1     # end of the first slip phase
    assert slipping > 10
    k = np.arange(1, slipping)
    assert np.allclose(res.v[k, -1], -0.5 * 0.075 * res.t[k] / 2.0, rtol=1e-9)


def test_default_steps_are_the_coarsest_converged_rung():
    study = steps_convergence()
    assert default_steps(study) == DEFAULT_STEPS == study["converged"]
    k = list(study["steps"]).index(DEFAULT_STEPS)
    assert (study["error"][k:] <= RESOLUTION_TOLERANCE).all()
    assert study["error"][k - 1] > RESOLUTION_TOLERANCE        # one rung coarser is not enough
    assert (study["energy_rise"] <= ENERGY_TOLERANCE).all()


def test_default_steps_are_within_tolerance_of_a_4x_refinement(default_scene_run):
    fine = vibromotor(steps=4 * DEFAULT_STEPS)
    assert default_scene_run.link_step == pytest.approx(fine.link_step, rel=RESOLUTION_TOLERANCE)


def test_paper_steps_at_phi_zero_are_not_monotone_but_converge():
    """At phi = 0 the error against 32000 steps over 20 T is not monotone in the step count
    (the reason the default is chosen from the envelope, not from one rung)."""
    study = steps_convergence(phi=0.0)
    err = study["error"][:-1]
    assert np.any(np.diff(err) > 0)
    assert study["converged"] > 0


def test_default_angle_is_the_first_candidate_at_which_the_pair_opens_and_impacts():
    phi, checks = default_phi_deg()
    assert phi == DEFAULT_PHI_DEG
    assert all(not c["impacts"] for c in checks[:-1]) and checks[-1]["impacts"]
    assert not checks[0]["opens"]                              # phi = 0: the pair never opens
    last = checks[-1]
    assert 0.8 <= last["impulse_ratio"] <= 1.25                 # a finite impulse: an impact
    assert last["impulse"][-1] >= 3 * last["smooth_impulse"]


def test_default_scene_opens_strikes_and_comes_to_rest(default_scene_run):
    run = default_scene_run
    state = run.result.state[:, 0]
    closing = np.nonzero((state[:-1] == 0) & (state[1:] != 0))[0]
    assert closing.size > 0 and run.at_rest
    checks = run_checks(run)
    assert checks["energy_rise"] <= ENERGY_TOLERANCE and checks["penetration"] < 1e-9


def test_paper_model_size_on_the_default_plane_is_within_two_percent():
    """On the default plane the paper's six elements are 1-2 % off the extrapolated step; the
    smallest model within 1 % is larger (the chapter says so)."""
    study = model_size_study(elements=(4, 5, 6, 8, 10, 12, 16), cost_steps=50)
    six = list(study["elements"]).index(DEFAULT_ELEMENTS)
    assert 0.005 < study["relative_error"][six] < 0.02
    assert study["smallest"] > DEFAULT_ELEMENTS


def test_at_phi_zero_six_elements_are_the_smallest_model_within_one_percent():
    study = model_size_study(elements=(4, 5, 6, 8, 12, 16), cost_steps=50, phi=0.0, span=10.0)
    assert 1.5 < study["order"] < 2.5            # second order in the element size
    assert study["smallest"] == DEFAULT_ELEMENTS
    assert study["relative_error"][1] >= 0.01    # one element fewer is not enough


def test_extrapolate_recovers_a_known_limit():
    n = np.array([4.0, 8.0, 16.0])
    limit, order = extrapolate(n, 2.0 + 3.0 * n**-1.5)
    assert limit == pytest.approx(2.0, abs=1e-9) and order == pytest.approx(1.5, abs=1e-6)


def test_step_characteristics_grow_with_the_pressing_force():
    c = step_characteristics([0.05, 0.1, 0.2], elements=0, steps=1000, phi=0.0, span=10.0)
    assert not c["failures"] and c["at_rest"].all()
    assert np.all(np.diff(np.abs(c["link_step"])) > 0)


def test_first_stop_interpolates_to_zero_velocity():
    t = np.linspace(0, 1, 11)
    v = np.array([0, -1, -2, -1, -0.5, 0.5, 1, 0, 0, 0, 0.0])
    u = np.cumsum(v)
    k, t_stop, x_stop = link_first_stop(t, u, v)
    assert k == 5 and t_stop == pytest.approx(0.45) and x_stop == pytest.approx((u[4] + u[5]) / 2)
    assert link_first_stop(t, np.zeros(11), np.zeros(11))[0] is None


# ---- figures, widget view, animation ------------------------------------------------------------

def test_plots_build_and_widget_view_reports(default_run):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from vibrocontact.scenes import vibromotor_plots as plots

    fig = plots.plot_time_histories([default_run], t_max=3)
    assert len(fig.axes) == 2 and fig.axes[-1].get_xlabel() == r"$\bar t = t/T$"
    text = plots.scene_view(phi_deg=0.0)
    first, _ = quiet_run(phi=0.0, steps=plots.WIDGET_STEPS[0], span=plots.WIDGET_SPAN)
    assert f"{first.link_step:+.4f}" in text
    assert plots.scene_view(elements=2, phi_deg=-5).startswith("link step")  # once a failure: now runs
    with warnings.catch_warnings():
        warnings.simplefilter("error", ContactWarning)   # reported in the text, not warned
        plots.scene_view(phi_deg=-10)
    from vibrocontact.display import animation_html
    anim = plots.animate(vibromotor(elements=0, steps=200, phi=0.0, span=10.0), t_max=2.0, frames=10)
    assert animation_html(anim).data.count("data:image/png") == 10
    plt.close("all")


SLIDERS = dict(fy_ratio=(0.01, 0.3), phi_deg=(-10.0, 20.0), kf=(0.1, 1.0), elements=(0, 12),
               mass_ratio=(0.25, 4.0), ks_over_kl=(0.002, 0.1))


@pytest.mark.parametrize("name,value", [(k, v) for k, lims in SLIDERS.items() for v in lims])
def test_widget_runs_at_slider_extremes(name, value):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from vibrocontact.scenes import vibromotor_plots as plots
    text = plots.scene_view(**{name: value})
    plt.close("all")
    assert text.startswith(("link step", "the link has not stopped")), text


@pytest.mark.parametrize("phi_deg", [-10.0, 20.0])
@pytest.mark.parametrize("elements", [0, 12])
def test_widget_runs_at_the_corners_of_the_sliders(phi_deg, elements):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from vibrocontact.scenes import vibromotor_plots as plots
    for corner in (dict(fy_ratio=0.01, kf=1.0, mass_ratio=0.25, ks_over_kl=0.002),
                   dict(fy_ratio=0.3, kf=0.1, mass_ratio=4.0, ks_over_kl=0.1)):
        text = plots.scene_view(phi_deg=phi_deg, elements=elements, **corner)
        plt.close("all")
        assert text.startswith(("link step", "the link has not stopped")), text


def test_widget_names_values_outside_the_model_range():
    from vibrocontact.scenes import vibromotor_plots as plots
    assert plots.scene_view(fy_ratio=0.0).startswith("outside the model's range")
    assert plots.scene_view(phi_deg=90.0).startswith("outside the model's range")


def test_every_corner_of_the_view_sliders_runs():
    """All 2^6 combinations of slider extremes of the chapter's view run through the widget's own
    callback without an exception and return a plain summary (or a clear out-of-range message)."""
    import itertools

    from vibrocontact.scenes import vibromotor_plots as plots

    names = list(plots.VIEW_CONTROLS)
    ends = [plots.VIEW_CONTROLS[k][:2] for k in names]
    outcomes = []
    for corner in itertools.product(*ends):
        text = plots.scene_view(**dict(zip(names, corner)), draw=False)
        assert text.startswith(("link step", "the link has not stopped", "outside the model's range",
                                "no trustworthy result")), (corner, text)
        outcomes.append(text.split(" ")[0])
    assert len(outcomes) == 2 ** len(names)


def test_the_transducer_is_assembled_once_for_moves_of_the_load_and_the_link():
    """A move of F_y, k_f or the link's mass reuses the transducer's matrices (read-only), and
    the model is the one assembled from scratch."""
    from vibrocontact.scenes.vibromotor import _damping_matrix, _first_modes, _transducer, setup

    first, second = setup(fy_ratio=0.05), setup(fy_ratio=0.1, kf=0.8, mass_ratio=2.0)
    n = first.model.M.shape[0] - 1
    assert np.array_equal(first.model.K[:n, :n], second.model.K[:n, :n])
    M, K, _, _ = transducer_matrices(first.params["elements"], first.params["ks_over_kl"])
    omega_l, omega_b = _first_modes(M, K, first.params["elements"])
    C = _damping_matrix(M, K, first.params["damping"], omega_l, omega_b)
    assert np.array_equal(second.model.M[:n, :n], M) and np.array_equal(second.model.C[:n, :n], C)
    assert second.model.M[n, n] == 2.0 * first.model.M[n, n]
    assert (second.omega_longitudinal, second.omega_bending) == (omega_l, omega_b)
    hits = _transducer.cache_info().hits
    setup(fy_ratio=0.2)
    assert _transducer.cache_info().hits == hits + 1
    with pytest.raises(ValueError, match="read-only"):
        _transducer(first.params["elements"], first.params["ks_over_kl"], 0.2)[0][0, 0] = 1.0


@pytest.mark.xfail(strict=True, raises=FloatingPointError,
                   reason="KNOWN DEFECT: GN22 with beta0 != beta1 at impacts, stiff damping")
def test_vibromotor_with_beta0_above_one_half_runs():
    """beta0 = 0.6 (beta1 = 1/2) at the default angle: non-finite state (a damped mode of c/m dt
    = 69 moved 6.8 times its velocity's reach in a step, newmark.damper_travel)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", StabilityWarning)
        assert np.isfinite(vibromotor(beta0=0.6).link_step)


def test_vibromotor_with_beta0_just_above_one_half_runs_without_the_warning():
    """beta0 = 0.51: the travel is 0.70 (below the warning's 2); the link's first step is that
    of the trapezoidal rule to 1e-3."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", StabilityWarning)
        run = vibromotor(beta0=0.51)
    assert run.link_step == pytest.approx(vibromotor().link_step, rel=1e-3)


def test_vibromotor_gn22_rows():
    """The GN22 chapter's vibromotor table: the rate and travel of each beta0, and the runs."""
    from vibrocontact.studies import gn22_claims
    rows, table = gn22_claims.vibromotor_gn22((0.5, 0.6))
    assert [r["finite"] for r in rows] == [True, False]
    assert rows[0]["travel"] < 2.0 < rows[1]["travel"]
    assert rows[0]["link_step"] == vibromotor().link_step and math.isnan(rows[1]["link_step"])
    assert len(table.splitlines()) == 4 and table.splitlines()[3].endswith("| non-finite state |")
