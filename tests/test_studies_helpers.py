"""The studies layer (loops over runs moved out of the notebooks) and the chapter formatters
of ``vibrocontact.display`` that render them."""
import math

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from vibrocontact import display as D  # noqa: E402
from vibrocontact.studies import paper_step as PS  # noqa: E402
from vibrocontact.studies import speed_timing as S  # noqa: E402
from vibrocontact.studies import verification_runs as VR  # noqa: E402
from vibrocontact.scenes import vibromotor_plots  # noqa: E402


def test_local_orders_of_an_exact_power_law_and_a_zero_error():
    dts = np.array([0.4, 0.2, 0.1, 0.05])
    assert PS.local_orders(dts, 3 * dts**2) == pytest.approx([2, 2, 2])
    assert np.isnan(PS.local_orders(dts, [1e-2, 1e-3, 0.0, 0.0])[-1])


def test_oblique_impacts_are_exact_to_round_off():
    for c in VR.oblique_impacts():
        assert abs(c["v_after"] - c["exact_v_after"]) < 1e-12


def test_bar_impacts_approach_the_continuum():
    bars = VR.bar_impacts((5, 10, 20))
    assert np.all(np.diff(bars["rebounds"]) > 0) and np.all(bars["rebounds"] < 1)
    assert abs(bars["durations"][-1] - 2) < 0.05 and bars["deficit_order"] > 0.5
    text = D.bars_markdown(bars)
    assert text.count("\n| ") == 3 and "h^{" in text  # one row per mesh


def test_iteration_share_counts_from_the_histogram():
    class R:  # a result with two steps of 1 pass, one of 3 at a state change
        iterations = np.array([0, 1, 3, 1])
        state = np.array([[0], [0], [2], [2]])
        slip_sign = np.array([[0], [0], [1], [1]])
    share = PS.iteration_share({"case": R()})
    assert (share["steps"], share["iterating"], share["at events"]) == (3, 1, 1)
    assert share["share"] == pytest.approx(1 / 3)
    assert "1 of 3 (33.33 %)" in D.passes_markdown(share)


def test_event_orders_table_has_a_row_per_case_and_the_error_ratio():
    dts = np.array([0.1, 0.05])
    events = {"with": {"ramp, k_s > k_f": (dts, np.array([4e-4, 1e-4]), 2.0)},
              "without": {"ramp, k_s > k_f": (dts, np.array([2e-2, 1e-2]), 1.0)}}
    text = D.event_orders_markdown(events)
    assert "$k_s > k_f$" in text and "| 1.00 | 2.00 | 100 |" in text
    fig = D.plot_event_convergence(events, ["ramp, k_s > k_f"])
    assert len(fig.axes[0].lines) == 4  # two curves and two reference slopes
    plt.close(fig)


def test_first_call_note_says_what_numba_did():
    assert "compiled 3 kernel" in D.first_call_note(61.0, {"compiled": 3, "loaded": 0})
    loaded = D.first_call_note(0.2, {"compiled": 0, "loaded": 5})
    assert "0.20 s" in loaded and "loaded 5" in loaded and "setup-venv.sh" in loaded
    counts = D.kernel_compilations()
    assert set(counts) == {"compiled", "loaded"} and min(counts.values()) >= 0


def test_per_step_text_with_and_without_siconos():
    base = dict(dofs=np.array([21, 201]), ours=np.array([1.0, 9.0]), slope=0.95,
                siconos_reason="not installed")
    without = S.per_step_text({**base, "siconos": np.array([np.nan, np.nan])})
    assert "not available" in without and "slope 0.95" in without
    with_ = S.per_step_text({**base, "siconos": np.array([10.0, 180.0]),
                             "siconos_reason": None})
    assert "10–20x more per step" in with_


def test_stability_slopes_text_reports_each_measured_slope_and_where_the_arctan_map_starts():
    arctan = {"slope": -1.02, "dts": np.geomspace(1e-4, 0.3, 10)[1:],
              "works": np.array([[True, True, False], [True, False, False]])}
    text = S.stability_slopes_text({"arctan": arctan, "penalty": {"slope": -0.48},
                                    "explicit": {"slope": -0.99}})
    assert "-1.02" in text and "-0.48" in text and "-0.99" in text
    assert "starts at $\\Delta t$ = 2.4e-04" in text and "step below, 1e-04" in text
    arctan["works"][1, 0] = False
    text = S.stability_slopes_text({"arctan": arctan, "penalty": {"slope": -0.48},
                                    "explicit": {"slope": -0.99}})
    assert "1 of its $\\alpha$ already fail" in text and "step below" not in text


def test_cheapest_text_names_the_winners_and_the_papers_share():
    text = S.cheapest_text({"cases": 4, "ties": 1, "winners": {"moreau-jean": 3,
                                                               "constraint": 1},
                            "clear": {"moreau-jean": 2}})
    assert "in 1 of the 4" in text and "not the fastest" in text


def test_update_times_counts_only_the_updates():
    calls = []

    class View:
        figure = plt.figure(figsize=(1, 1))

        def __call__(self):
            calls.append(1)
    times = vibromotor_plots.update_times(View(), repeats=3)
    assert times.shape == (3,) and np.all(times > 0) and len(calls) == 4
    plt.close(View.figure)


def test_gn22_figures_and_friction_figures_draw():
    settings = {"trapezoidal": (0.5, 0.5), "central difference": (0.0, 0.5)}
    for fig in (D.plot_stability_region(settings),
                D.plot_spectral_radius(settings, np.geomspace(0.1, 10, 20), 1.0),
                D.plot_friction_sets()):
        assert fig.axes and any(ax.lines or ax.collections for ax in fig.axes)
        plt.close(fig)


def test_phi_checks_table_marks_missing_values():
    text = D.phi_checks_markdown([dict(phi_deg=-15, opens=True, t_close=0.4,
                                       impulse=[1e-3, math.nan, 2e-3], impulse_ratio=1.0,
                                       smooth_impulse=1e-6, impacts=True)])
    assert "–" in text and "**yes**" in text and "nan" not in text


def test_wall_times_times_each_call():
    from vibrocontact.studies import ukp_runs

    calls = []
    times = ukp_runs.wall_times(lambda: calls.append(1), repeats=4)
    assert times.shape == (4,) and len(calls) == 4 and np.all(times >= 0)


def test_wedge_convergence_and_its_figure():
    from vibrocontact.studies import multi_contact_runs as MR

    wedge = MR.wedge_convergence(dts=(0.01, 0.005), history_dt=0.01)
    assert max(c["error"] for c in wedge["constraint"]) < 1e-9      # placed exactly
    assert wedge["moreau-jean"][1]["error"] < wedge["moreau-jean"][0]["error"]
    fig, orders = D.plot_wedge(wedge)
    assert set(orders) == {"constraint", "moreau-jean"}
    plt.close(fig)


def test_frame_markdown_without_siconos_says_so():
    study = dict(reference=dict(rebound=1e-3, final_position=0.2), siconos_reference=None,
                 errors=[0.1, 0.02], dts=[1e-3, 5e-4])
    text = D.frame_markdown(study, {"constraint": 2.1})
    assert "not installed" in text and "| 2.10 |" in text


def test_frame_markdown_states_the_same_scheme_comparison():
    ref = dict(rebound=1e-3, final_position=0.2)
    study = dict(reference=ref, siconos_reference=dict(rebound=1.1e-3, final_position=0.21),
                 errors=[0.1, 0.02], dts=[1e-3, 5e-4], siconos_errors=[0.2, 0.1],
                 siconos_dts=[1e-3, 5e-4],
                 siconos=[dict(us_per_step=500.0), dict(us_per_step=450.0)],
                 moreau_jean=[dict(dt=1e-3, us_per_step=5.0, apart=7e-9),
                              dict(dt=5e-4, us_per_step=9.0, apart=3e-9)])
    text = D.frame_markdown(study, {"constraint": 2.1, "Siconos Moreau-Jean": 1.0})
    assert "7.0e-09 (relative)" in text and "50 to 100 times less CPU" in text


def test_frame_markdown_says_when_the_error_is_not_monotone():
    study = dict(reference=dict(rebound=1e-3, final_position=0.2), siconos_reference=None,
                 dts=[1e-3, 5e-4, 2.5e-4])
    falling = D.frame_markdown({**study, "errors": [0.1, 0.03, 0.01]}, {"constraint": 1.6})
    bumpy = D.frame_markdown({**study, "errors": [0.1, 0.12, 0.01]}, {"constraint": 1.6})
    assert "monotonically" not in falling
    assert "does not fall monotonically" in bumpy and "1.2e-01 at 0.5 ms" in bumpy
