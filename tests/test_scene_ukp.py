"""Scene A, the controlled contact pair (UKP): physics of one step, scaling, convergence."""
import math

import numpy as np
import pytest

import vibrocontact as vc
from vibrocontact import fe
from vibrocontact import transducer as tr
from vibrocontact.scenes.ukp import (
    DEFAULT_ELEMENTS,
    DEFAULT_STEPS_PER_PERIOD,
    ELEMENT_TOLERANCE,
    MAP_STEPS_PER_PERIOD,
    PAPER_KF_FN,
    coarsest_converged,
    default_elements,
    default_steps_per_period,
    element_convergence,
    finer_steps_further,
    map_steps_per_period,
    observed_orders,
    rod_matrices,
    sweep,
    time_convergence,
    first_elastic_frequency,
    linear_amplitude,
    smallest_within,
    statically_held,
    step_characteristics,
    ukp,
    ukp_model,
)


@pytest.fixture(scope="module")
def default_step():
    return ukp()


@pytest.mark.parametrize("elements, steps_per_period", [
    (1, 100), (4, 100), (DEFAULT_ELEMENTS, 100), (DEFAULT_ELEMENTS, 200), (1, 200), (4, 400),
    (2, 200)])  # (2, 200) once marked a stuck end slipping at step 1 (fixed: rest tolerance)
def test_without_ac_the_rod_does_not_move_at_all(elements, steps_per_period):
    run = ukp(elements=elements, periods=0, steps_per_period=steps_per_period)
    assert np.abs(run.result.u).max() < 1e-12
    assert np.all(run.left_state == 1) and np.all(run.right_state == 1)
    assert not run.started and run.psi_max == 0.0 and run.at_rest


def test_a_pull_below_one_ends_friction_is_held_without_ac():
    force = 0.9 * PAPER_KF_FN  # the right end alone holds it, even applied suddenly
    run = ukp(elements=4, periods=0, force=force)
    assert np.abs(run.result.u[:, [0, -1]]).max() < 1e-12
    total = run.result.tangent_force.sum(axis=1)
    np.testing.assert_allclose(total, -force, rtol=1e-9)


def test_a_pull_between_one_and_two_ends_friction_settles_after_a_slip():
    # F < 2 k_f F_N holds the rod statically, but the suddenly applied pull first exceeds the
    # right end's capacity, and the dynamic overshoot also breaks the left end loose; the rod
    # then settles with the two ends sharing the pull, each within its capacity
    force = 0.9 * 2 * PAPER_KF_FN
    assert statically_held(PAPER_KF_FN, force)
    run = ukp(elements=4, periods=0, force=force, rest_velocity=1e-9)
    assert run.at_rest and run.started and run.final_displacement > 0
    np.testing.assert_allclose(run.result.tangent_force[-1].sum(), -force, rtol=1e-6)
    assert np.all(np.abs(run.result.tangent_force[-1]) <= PAPER_KF_FN * (1 + 1e-9))


def test_a_pull_above_both_ends_friction_slides_the_rod_without_ac():
    force = 1.2 * 2 * PAPER_KF_FN
    assert not statically_held(PAPER_KF_FN, force)
    damping = 0.1
    run = ukp(elements=4, periods=0, force=force, damping=damping, max_time=60.0)
    assert not run.at_rest and np.all(run.right_state[1:] == 2)
    # centre of mass: 3 v' = F - 2 k_f F_N - 3 mu v (rod mass 3 m; mass-shaped damping brakes it)
    mass, _, _ = tr.dimensionless_rod(4, damping)
    v_cm = run.result.v @ mass.sum(axis=0) / 3.0
    terminal = (force - 2 * PAPER_KF_FN) / (3 * damping)
    assert v_cm[-1] == pytest.approx(terminal, rel=0.01)


def test_a_burst_gives_a_positive_step_and_the_rod_comes_to_rest(default_step):
    run = default_step
    assert run.started and run.at_rest
    assert run.psi_max > 0.5  # in units P sqrt(m/k)/mu; about 1.18 for the default scene
    assert run.burst_duration < run.t_max <= run.rest_time
    assert run.final_displacement == pytest.approx(run.psi_max, abs=1e-3)
    # after the final rest nothing moves: both ends stick
    after = run.t >= run.rest_time
    assert np.all(run.left_state[after] == 1) and np.all(run.right_state[after] == 1)


def test_friction_never_exceeds_kf_fn_at_either_end():
    alpha = 0.8
    run = ukp(elements=8, alpha=alpha)
    t = run.t
    burst_sine = np.where(t < run.burst_duration, np.sin(t), 0.0)
    capacity = PAPER_KF_FN * (1 + alpha * burst_sine)
    for j in (0, 1):
        assert np.all(np.abs(run.result.tangent_force[:, j]) <= capacity * (1 + 1e-9) + 1e-15)
    # and the ends do use it all while they slip
    slipping = run.right_state == 2
    np.testing.assert_allclose(np.abs(run.result.tangent_force[slipping, 1]), capacity[slipping],
                               rtol=1e-9)


def test_mean_velocity_integrates_to_the_displacement(default_step):
    run = default_step
    v = run.mean_velocity
    integral = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1])
                                                 * np.diff(run.t))])
    # not exact: the stick/slip projections jump the velocity (paper's lambda1) within a step
    np.testing.assert_allclose(integral, run.displacement, atol=1e-3 * abs(run.psi_max))


def test_step_converges_with_the_time_step():
    steps = {spp: ukp(elements=1, steps_per_period=spp).psi_max for spp in (50, 100, 200)}
    assert abs(steps[100] - steps[200]) < abs(steps[50] - steps[100])
    assert steps[100] == pytest.approx(steps[200], rel=1e-3)
    fine = ukp(steps_per_period=400).psi_max
    assert ukp().psi_max == pytest.approx(fine, rel=0.01)


def test_default_model_is_the_smallest_within_one_percent_of_the_fine_mesh_reference():
    study = element_convergence()
    assert default_elements(study) == DEFAULT_ELEMENTS
    assert study["reference_spread"] < 0.005                # the reference models agree
    assert np.all(np.diff(study["envelope"]) <= 0)          # the envelope is monotone
    i = list(study["elements"]).index(DEFAULT_ELEMENTS)
    assert study["envelope"][i] <= ELEMENT_TOLERANCE < study["envelope"][i - 1]
    # the raw curve is not monotone: 2 elements are further off than 1
    assert study["relative_error"][1, -1] > study["relative_error"][0, -1]


def test_default_time_steps_are_what_the_convergence_study_chooses():
    study = time_convergence()
    assert default_steps_per_period(study) == DEFAULT_STEPS_PER_PERIOD
    assert map_steps_per_period(study) == MAP_STEPS_PER_PERIOD
    # psi_max converges at about second order once the step resolves the stick/slip events
    i = list(study["elements"]).index(10)
    assert 1.5 < np.nanmedian(study["order"]["psi_max"][i]) < 3.5


def test_observed_orders_and_coarsest_converged_on_known_sequences():
    ladder = [100, 200, 400, 800]
    x = 1.0 + 3.0 * np.asarray(ladder, float) ** -2
    np.testing.assert_allclose(observed_orders(ladder, x), [2.0, 2.0])
    assert coarsest_converged([0.5, 0.001, 0.003, 0.001], 0.002) == 3   # must stay within
    assert coarsest_converged([0.5, 0.3], 0.002) is None


def test_finer_steps_further_marks_rows_without_a_step():
    psi = np.array([[0.001, 0.5, 0.4], [1.0, 0.9, 1.1], [0.2, 0.3, 0.25]])
    flag = finer_steps_further(psi, [1, 10, 20])
    assert np.isnan(flag[0]) and flag[1] == 0 and flag[2] == 1


def test_rayleigh_damping_gives_the_one_element_mode_mu_and_brakes_rigid_motion_half():
    for form in ("mass", "stiffness", "rayleigh"):
        M, K, C = rod_matrices(1, 0.1, form)
        mode = np.array([1.0, -1.0])
        assert (mode @ C @ mode) / (mode @ M @ mode) == pytest.approx(0.1), form
    ones = np.ones(2)
    braking = {f: ones @ rod_matrices(1, 0.1, f)[2] @ ones for f in ("mass", "rayleigh")}
    assert braking["rayleigh"] == pytest.approx(braking["mass"] / 2)
    with pytest.raises(ValueError, match="damping_shape"):
        rod_matrices(1, 0.1, "modal")


def test_sweep_reads_back_what_it_computed(tmp_path, monkeypatch):
    monkeypatch.setenv("VIBROCONTACT_CACHE", str(tmp_path))
    first = sweep("omega", [0.9, 1.0], elements=2, steps_per_period=200)
    again = sweep("omega", [0.9, 1.0], elements=2, steps_per_period=200)
    for key in ("psi_max", "t_max", "at_rest"):
        np.testing.assert_array_equal(first[key], again[key])
    assert first["psi_max"][1] == ukp(elements=2, steps_per_period=200).psi_max


def test_stiffness_shaped_damping_does_not_brake_the_slide_and_steps_further():
    mass = ukp(elements=4, damping_form="mass").psi_max
    stiffness = ukp(elements=4, damping_form="stiffness").psi_max
    assert stiffness > 2 * mass


def test_dimensionless_run_matches_the_physical_ferrite_in_si_units():
    """The scaling P = mu~ (module docstring): the SI model divided by the paper's units."""
    case = tr.example_ferrite_ukp()
    units, groups = tr.to_dimensionless(case)
    length, EA, rhoA = tr.rod_properties(case)
    elements = 2
    M, K = fe.bar_model(elements, length, EA, rhoA)
    C = fe.mass_damping(M, case.damping_nu_kg_per_m3_s / case.density_kg_per_m3)
    n = elements + 1
    left, right = np.eye(n)[0], np.eye(n)[-1]
    w = case.omega_rad_per_s
    burst = 5 * 2 * math.pi / w
    P = units.drive_amplitude_N
    load = vc.SeparableLoad(np.column_stack([case.pull_force_N * right, P * (left - right)]),
                            [np.ones_like, lambda t: np.where(t < burst, np.sin(w * t), 0.0)])
    kf_fn = case.friction_coefficient * tr.normal_force_of(case)
    contacts = [vc.Contact(tangent=r, friction=1.0, normal_force=kf_fn) for r in (left, right)]
    spp = 100
    t_end = burst + 40 * units.time_s
    physical = vc.integrate(vc.Model(M, K, C, load), contacts, np.zeros(n), np.zeros(n),
                            t_end, 2 * math.pi / w / spp)
    scaled = ukp(elements=elements, kf_fn=groups.friction_force, force=groups.pull_force,
                 damping=groups.damping, omega=groups.omega, steps_per_period=spp,
                 max_time=t_end / units.time_s, rest_velocity=1e-12)
    k = min(len(scaled.t), len(physical.t))
    # Equal up to round-off in the stick/slip decisions at breakaway (the two unit systems round
    # differently there): 1e-4 of the step. A scaling error would be of order one.
    np.testing.assert_allclose(physical.u[:k] / units.displacement_m, scaled.result.u[:k],
                               atol=1e-4 * np.abs(scaled.result.u).max())
    np.testing.assert_allclose(physical.v[:k] / units.velocity_m_per_s, scaled.result.v[:k],
                               atol=1e-3 * np.abs(scaled.result.v).max())


def test_linear_response_peaks_at_the_first_elastic_mode():
    omegas = np.linspace(0.8, 1.1, 3001)
    one = linear_amplitude(omegas, elements=1)
    # paper: resonance at w~ = 1; the damped displacement peak is at sqrt(1 - 2 zeta^2),
    # zeta = mu~/2 for the one-element mode
    zeta = 0.1 / 2
    assert omegas[np.argmax(one)] == pytest.approx(math.sqrt(1 - 2 * zeta**2), abs=2e-4)
    # mode phi = [1, -1]: modal force phi.f = 2 P = 2 mu~, resonant modal amplitude 2, stretch 4
    assert one.max() == pytest.approx(4.0 / math.sqrt(1 - zeta**2), rel=1e-3)
    assert first_elastic_frequency(1) == pytest.approx(1.0, rel=1e-12)
    assert first_elastic_frequency(40) == pytest.approx(math.pi / (2 * math.sqrt(3)), rel=1e-3)
    fine = linear_amplitude(omegas, elements=DEFAULT_ELEMENTS)
    w1 = first_elastic_frequency(DEFAULT_ELEMENTS)
    zeta1 = 0.1 / (2 * w1)  # mass-shaped damping: zeta_i = mu~/(2 w_i)
    assert omegas[np.argmax(fine)] == pytest.approx(w1 * math.sqrt(1 - 2 * zeta1**2), abs=2e-3)


def test_step_characteristics_ignore_short_simultaneous_sticks():
    t = np.arange(0, 20.0, 0.5)
    left = np.full(t.size, 2)
    right = np.full(t.size, 2)
    left[:2] = right[:2] = 1          # at rest before the motion starts
    left[8:10] = right[8:10] = 1      # a short stick (0.5 long) inside the motion
    left[20:] = right[20:] = 1        # the stop, lasting 9.5
    displacement = np.minimum(t, 10.0)
    started, psi, t_stop, rest, intervals = step_characteristics(
        t, displacement, left, right, hold=2.0, ended_at_rest=True)
    assert started and t_stop == 10.0 and psi == 10.0 and rest == 10.0
    assert len(intervals) == 3


def test_smallest_within_needs_every_larger_size_to_agree():
    assert smallest_within([1, 2, 4, 8], [0.2, 0.005, 0.02, 0.0]) == 8
    assert smallest_within([1, 2, 4, 8], [0.2, 0.005, 0.009, 0.0]) == 2
    assert smallest_within([1, 2], [0.2, 0.3]) is None


def test_bad_inputs_are_refused_with_the_argument_named():
    with pytest.raises(ValueError, match="damping"):
        ukp_model(damping=0.0)
    with pytest.raises(ValueError, match="alpha"):
        ukp_model(alpha=1.5)
    with pytest.raises(ValueError, match="elements"):
        ukp_model(elements=0)


def test_breakdown_gamma_brackets_the_loss_of_rest():
    from vibrocontact.studies.ukp_breakdown import breakdown_gamma
    scale = 0.1  # a velocity scale at which the falling branch of (20) is reached
    gamma, _tried = breakdown_gamma((0.0, 20.0, 40.0), 2.0, progress=False, elements=4,
                                   velocity_scale=scale, max_time=31.5 + 120)
    assert 0 < gamma < 40
    assert ukp(elements=4, gamma=gamma - 2.0, velocity_scale=scale, max_time=31.5 + 120).at_rest
    assert not ukp(elements=4, gamma=gamma, velocity_scale=scale, max_time=31.5 + 120).at_rest


def test_gamma_zero_is_plain_coulomb_and_small_gamma_changes_the_step_smoothly():
    base = ukp(elements=4)
    assert ukp(elements=4, gamma=0.0, velocity_scale=0.5).psi_max == base.psi_max
    small = ukp(elements=4, gamma=1.0)
    assert small.at_rest and small.psi_max == pytest.approx(base.psi_max, rel=0.02)
    assert small.psi_max != base.psi_max


def test_plots_animation_and_widget_callback_draw():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from vibrocontact.scenes import ukp_plots as up
    from vibrocontact.scenes.ukp import sweep

    runs = [ukp(elements=e) for e in (1, 4)]
    fig = up.plot_fig2(runs)
    assert len(fig.axes) == 4
    assert up.plot_timeline(runs[1]).axes[0].get_xlabel()
    assert up.plot_friction_family(velocity_scale=0.1).axes[0].get_lines()
    s = sweep("alpha", [0.0, 0.5], progress=False, elements=2)
    g = sweep("gamma", [0.0, 40.0], progress=False, elements=2, velocity_scale=0.1,
              max_time=31.5 + 60)
    assert g["at_rest"][0] and not g["at_rest"][1]
    assert len(up.plot_fig4(s, {"scale 0.1": g}, {"scale 0.1": 20.0}).axes) == 4
    anim = up.animate_step(runs[1], frames=5)
    anim._init_draw()
    for k in range(5):
        anim._func(k)
    text = up.replay(elements=2)
    assert text.startswith("psi_max = ")
    assert "did not move" in up.replay(elements=2, periods=0)
    plt.close("all")


def test_widget_callback_reports_a_breakdown_without_failing():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from vibrocontact.scenes import ukp_plots as up

    text = up.replay(elements=4, gamma=60.0, velocity_scale=0.1)
    assert "breakdown" in text
    assert "no result" in up.replay(elements=4, damping=0.0)
    plt.close("all")


def _extremes(control):
    """The two ends of an ipywidgets abbreviation: (min, max[, step]) or a list of options."""
    return [control[0], control[-1]] if isinstance(control, list) else [control[0], control[1]]


def test_every_corner_of_the_replay_sliders_runs():
    """Every combination of slider extremes of the chapter's replay (2^10 corners) runs through
    the widget's own callback without an exception, and says plainly what happened."""
    import itertools
    import warnings

    from vibrocontact.scenes import ukp_plots as up

    names = list(up.REPLAY_CONTROLS)
    messages = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # e.g. the energy check of a breakdown run
        for corner in itertools.product(*(_extremes(up.REPLAY_CONTROLS[k]) for k in names)):
            text = up.replay(**dict(zip(names, corner)), draw=False)
            assert isinstance(text, str) and text, corner
            kind = text.split(";")[0].split(",")[0].split(":")[0]
            messages.setdefault(kind, 0)
            messages[kind] += 1
    assert sum(messages.values()) == 2 ** len(names)
    # the outcomes are named: a step, no motion, a breakdown, or a refused combination
    allowed = ("psi_max = ", "the rod did not move", "the rod did not come to rest",
               "no result for these values")
    assert all(kind.startswith(allowed) for kind in messages), messages


def test_a_cycling_loop_is_retried_with_a_slightly_shorter_step(monkeypatch):
    """The work-around of ukp(): a ContactSolverError reruns the scene with dt shortened by
    0.1 %, 0.2 %, ... (counted in parameters["retries"]); after max_retries it is raised."""
    import importlib
    ukp_module = importlib.import_module("vibrocontact.scenes.ukp")  # (scenes.ukp is also a function)
    real = ukp_module.integrate
    seen = []

    def failing_twice(*args, **kwargs):
        seen.append(args[5])  # dt
        if len(seen) <= 2:
            raise vc.ContactSolverError("cycling (planted by the test)")
        return real(*args, **kwargs)

    monkeypatch.setattr(ukp_module, "integrate", failing_twice)
    run = ukp(periods=1, steps_per_period=100)
    dt0 = 2 * math.pi / 100
    assert run.parameters["retries"] == 2
    assert seen == pytest.approx([dt0, dt0 * (1 - 1e-3), dt0 * (1 - 1e-3) * (1 - 2e-3)])
    assert run.dt == pytest.approx(seen[-1])

    def always_failing(*args, **kwargs):
        seen.append(args[5])
        raise vc.ContactSolverError("cycling (planted by the test)")

    seen.clear()
    monkeypatch.setattr(ukp_module, "integrate", always_failing)
    with pytest.raises(vc.ContactSolverError):
        ukp(periods=1, steps_per_period=100, max_retries=3)
    assert len(seen) == 4  # the first try and three retries
