"""vibrocontact.work_precision: reading the curves, one measurement on a small subset, plots."""
import math

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

from vibrocontact import work_precision as wp  # noqa: E402


def test_cost_at_error_ignores_a_lucky_cheap_point():
    """A coarse run that hits the target by luck, with a finer one above it, does not count."""
    err = np.array([5e-3, 5e-2, 1e-3])
    cpu = np.array([1e-4, 1e-3, 1e-2])
    cost = wp.cost_at_error(err, cpu, 1e-2)
    assert 1e-3 < cost < 1e-2
    w = math.log(1e-2 / 5e-2) / math.log(1e-3 / 5e-2)
    assert math.isclose(cost, 10 ** (-3 + w), rel_tol=1e-12)


def test_cost_at_error_interpolates_in_log_log():
    cpu = np.array([1e-4, 1e-3, 1e-2])
    err = np.array([1e-1, 1e-2, 1e-3])  # error ~ 1e-5 / cpu
    assert math.isclose(wp.cost_at_error(err, cpu, 1e-2), 1e-3, rel_tol=1e-12)
    assert math.isclose(wp.cost_at_error(err, cpu, math.sqrt(1e-2 * 1e-3)), math.sqrt(1e-5),
                        rel_tol=1e-9)
    assert math.isnan(wp.cost_at_error(err, cpu, 1e-4))  # never reached
    assert wp.cost_at_error(err, cpu, 1.0) == 1e-4  # the cheapest run already reaches it
    # order of the points does not matter; inf / nan points are ignored
    assert math.isclose(wp.cost_at_error(err[::-1], cpu[::-1], 1e-2), 1e-3, rel_tol=1e-12)
    assert math.isclose(wp.cost_at_error(np.r_[err, np.inf], np.r_[cpu, 1e-5], 1e-2), 1e-3,
                        rel_tol=1e-12)


def test_knob_at_error_needs_every_finer_step_to_reach_the_target():
    dts = np.array([0.1, 0.05, 0.02, 0.01])
    err = np.array([5e-2, 8e-3, 2e-2, 1e-3])  # a non-monotone curve
    assert wp.knob_at_error(err, dts, 1e-2) == 0.01
    assert wp.knob_at_error(err, dts, 6e-2) == 0.1
    assert math.isnan(wp.knob_at_error(err, dts, 1e-4))


def _curve(label, family, cpu, err):
    cpu, err = np.asarray(cpu, float), np.asarray(err, float)
    return wp.Curve("q", label, family, {}, "dt", np.geomspace(0.1, 0.001, cpu.size),
                    np.zeros(cpu.size), err, cpu)


def test_recommend_and_speedup_pick_the_cheapest():
    m = dict(quantity="q", reference=dict(value=1.0, scale=1.0), curves=[
        _curve("fast", "constraint", [1e-4, 1e-3], [1e-2, 1e-4]),
        _curve("slow", "solve_ivp", [1e-2, 1e-1], [1e-2, 1e-4]),
        _curve("coarse", "siconos", [1e-5, 1e-4], [1e-1, 5e-2]),
    ])
    rec = wp.recommend(m, targets=(1e-2, 1e-3))
    assert rec[0]["label"] == "fast" and rec[1]["label"] == "fast"
    assert math.isnan(rec[0]["costs"]["coarse"])
    assert math.isclose(wp.speedup(m, "fast", "slow", 1e-3), 100.0, rel_tol=1e-9)
    assert math.isnan(wp.speedup(m, "fast", "coarse", 1e-3))
    assert wp.cheapest_of_family(m, "solve_ivp", 1e-2) == ("slow", 1e-2)


def test_run_point_on_the_coulomb_oscillator():
    ref = wp.reference_value("coulomb_stop")
    assert ref["kind"] == "exact" and math.isclose(ref["value"], -0.05, abs_tol=1e-12)
    coarse = wp.run_point("coulomb_stop", "constraint", 0.05, repeat=1, reference=ref)
    fine = wp.run_point("coulomb_stop", "constraint", 0.005, repeat=1, reference=ref)
    assert coarse["cpu"] > 0 and fine["error"] < coarse["error"]
    ed = wp.run_point("coulomb_stop", "event-driven", 1e-10, reference=ref)
    assert ed["error"] < 1e-8
    bad = wp.run_point("coulomb_stop", "no-such-method", 0.1, reference=ref)
    assert "failed" in bad


def test_measure_small_subset_is_cached(tmp_path):
    knobs = {"constraint": [0.1, 0.01], "event-driven": [1e-6, 1e-10]}
    m = wp.measure("coulomb_stop", variants=list(knobs), knobs=knobs, repeat=1,
                   cache_dir=tmp_path, progress=False)
    labels = [c.label for c in m["curves"]]
    assert labels == ["constraint", "event-driven"]
    for c in m["curves"]:
        assert c.error.size == 2 and np.all(c.cpu > 0)
    again = wp.measure("coulomb_stop", variants=list(knobs), knobs=knobs, repeat=1,
                       cache_dir=tmp_path, progress=False)
    for a, b in zip(m["curves"], again["curves"]):
        assert np.array_equal(a.cpu, b.cpu)  # read back, not re-timed
    rows = wp.summary_table(m)
    assert rows[0]["variant"] == "constraint" and rows[0]["points"] == 2


def test_plots_return_axes():
    m = dict(quantity="coulomb_stop", curves=[_curve("fast", "constraint", [1e-4, 1e-3],
                                                     [1e-2, 0.0])])
    ax = wp.plot_work_precision(m)
    assert ax.get_xscale() == "log" and len(ax.get_lines()) >= 1
    works = np.array([[True, False], [True, True]])
    ax2 = wp.plot_stability_map([1e-3, 1e-2], [1e2, 1e3], works, line=lambda x: 1 / x)
    assert ax2.get_yscale() == "log"


def test_machine_names_the_cpu():
    info = wp.machine()
    assert info["cpu"] and info["cores"] >= 1 and info["platform"]


def test_unknown_quantity():
    with pytest.raises(ValueError):
        wp.reference_value("nope")


def test_bar_outputs_locates_impact_and_release_inside_their_steps():
    """Linear flight to the wall and away from it: the in-step estimate is exact, the samples
    alone are off by a fraction of the step."""
    t = np.arange(0.0, 2.0001, 0.1)
    t_impact, t_release = 0.33, 1.27
    gap = np.where(t < t_impact, t_impact - t, np.where(t > t_release, 0.5 * (t - t_release), 0.0))
    velocity = np.where(t < t_impact, -1.0, np.where(t > t_release, 0.5, 0.0))
    closed = (t >= t_impact) & (t <= t_release)
    duration, _ = wp.bar_outputs(t, closed, np.zeros_like(t), gap, velocity)
    assert abs(duration - (t_release - t_impact)) < 1e-12
    on_grid, _ = wp.bar_outputs(t, closed, np.zeros_like(t))
    assert abs(on_grid - (t_release - t_impact)) > 0.03
