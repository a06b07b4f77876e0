"""vibrocontact.work_precision: reading the curves, one measurement on a small subset, plots."""
import math

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

from vibrocontact import work_precision as wp  # noqa: E402


def test_cost_at_error_ignores_a_lucky_loose_point():
    """A loose run that hits the target by luck, with a tighter one above it, does not count."""
    knob = np.array([0.1, 0.05, 0.01])
    err = np.array([5e-3, 5e-2, 1e-3])
    cpu = np.array([1e-4, 1e-3, 1e-2])
    assert wp.cost_at_error(err, cpu, 1e-2, knob) == 1e-2
    assert wp.point_at_error(err, cpu, 1e-2, knob) == 2


def test_cost_at_error_takes_measured_points_only():
    knob = np.array([0.1, 0.01, 0.001])
    cpu = np.array([1e-4, 1e-3, 1e-2])
    err = np.array([1e-1, 1e-2, 1e-3])  # error ~ 1e-5 / cpu
    assert wp.cost_at_error(err, cpu, 1e-2, knob) == 1e-3
    # between two points: the dearer measured one, not an interpolated time
    assert wp.cost_at_error(err, cpu, math.sqrt(1e-2 * 1e-3), knob) == 1e-2
    assert math.isnan(wp.cost_at_error(err, cpu, 1e-4, knob))  # never reached
    assert wp.point_at_error(err, cpu, 1e-4, knob) is None
    assert wp.cost_at_error(err, cpu, 1.0, knob) == 1e-4  # the loosest run already reaches it
    # the order of the points does not matter
    assert wp.cost_at_error(err[::-1], cpu[::-1], 1e-2, knob[::-1]) == 1e-3
    # a tighter run whose error is not finite: the target is not reached reliably
    assert math.isnan(wp.cost_at_error(np.r_[err, np.inf], np.r_[cpu, 1e-1], 1e-2,
                                       np.r_[knob, 1e-4]))
    assert math.isnan(wp.cost_at_error([], [], 1e-2, []))


def test_cost_at_error_reads_the_runs_in_the_order_of_the_knob_not_of_the_cost():
    """A stiff solver can cost more at a loose tolerance than at a tight one (measured: LSODA on
    the bar, 42 ms at rtol 3e-2 with an error of 1.6e-3, 32 ms at 3e-3 with 3e-5). The loose,
    dear run that misses must not veto the tight, cheap ones; and among the runs that reach the
    target from their knob on, the cheapest counts, even if it is not the loosest of them."""
    rtol = np.array([1e-1, 3e-2, 1e-2, 3e-3, 1e-3])
    err = np.array([1.1e-3, 1.6e-3, 3.7e-4, 3.1e-5, 4.0e-5])
    cpu = np.array([25.7, 41.8, 33.7, 31.7, 37.4])
    assert wp.cost_at_error(err, cpu, 1e-3, rtol) == 31.7
    assert wp.point_at_error(err, cpu, 1e-3, rtol) == 3
    assert wp.cost_at_error(err, cpu, 1e-2, rtol) == 25.7
    assert wp.knob_at_error(err, rtol, 1e-3) == 1e-2
    assert wp.cost_at_error(err, cpu, 1e-4, rtol) == 31.7
    assert math.isnan(wp.cost_at_error(err, cpu, 3.5e-5, rtol))  # the tightest run misses it


def test_the_build_subset_suggested_from_a_sweep_gives_the_sweeps_answer():
    """Also where the sweep never reaches a target: LSODA on the UKP reaches 1.9e-4 at rtol 1e-2
    by luck, while every tighter tolerance stays at its regularisation's 4.3e-3; a subset of
    that one run would count it at 1e-3 (the built book once said 19x at 1e-3 so)."""
    rtol = np.array([1e-1, 3e-2, 1e-2, 3e-3, 1e-3])
    err = np.array([1.1e-3, 1.6e-3, 3.7e-4, 3.1e-5, 4.0e-5])
    cpu = np.array([25.7, 41.8, 33.7, 31.7, 37.4])
    ukp_err = np.array([3e-2, 1.7e-2, 1.9e-4, 4.8e-3, 4.3e-3])
    ukp_cpu = np.array([453.0, 469.0, 326.0, 300.0, 293.0])
    m = dict(quantity="q", curves=[
        wp.Curve("q", "bar", "solve_ivp", {}, "rtol", rtol, np.zeros(5), err, cpu),
        wp.Curve("q", "ukp", "solve_ivp", {}, "rtol", rtol, np.zeros(5), ukp_err, ukp_cpu)])
    # 1e-1 is picked at 1e-2 and misses 1e-3 itself: no other run is needed
    assert wp.suggest_build_knobs(m, targets=(1e-2, 1e-3), slack=1.0)["bar"] == [1e-1, 3e-3]
    targets = (1e-2, 1e-3, 1e-4, 3.5e-5)
    knobs = wp.suggest_build_knobs(m, targets=targets, slack=1.0)
    assert knobs["ukp"] == [1e-3]  # picked at 1e-2; it misses 1e-3 itself
    # with the default slack, runs near the picked one's cost join (the build's timings differ)
    wide = wp.suggest_build_knobs(m, targets=targets)
    assert wide["ukp"] == [1e-2, 3e-3, 1e-3]  # 1e-2 reaches 1e-3 by luck; 3e-3 shows it
    for c in m["curves"]:
        for subset in (knobs, wide):
            keep = np.isin(rtol, subset[c.label])
            for target in targets:
                full = wp.cost_at_error(c.error, c.cpu, target, rtol)
                sub = wp.cost_at_error(c.error[keep], c.cpu[keep], target, rtol[keep])
                assert full == sub or (math.isnan(full) and math.isnan(sub)), (c.label, target)
    assert math.isnan(wp.cost_at_error(ukp_err, ukp_cpu, 1e-3, rtol))
    # the full sweep of LSODA alpha=1000 on the UKP: reached at 1e-2 only; the lucky 1.9e-4 of
    # rtol 1e-2 needs the miss just tighter than it in the subset, not the sweep's tightest run
    rtol = np.geomspace(1e-1, 1e-7, 7)
    err = np.array([3.0e-2, 1.9e-4, 4.8e-3, 4.4e-3, 4.3e-3, 4.3e-3, 4.3e-3])
    cpu = np.array([465.0, 311.0, 315.0, 395.0, 510.0, 640.0, 924.0])
    m = dict(quantity="q", curves=[wp.Curve("q", "lsoda", "solve_ivp", {}, "rtol", rtol,
                                            np.zeros(7), err, cpu)])
    knobs = wp.suggest_build_knobs(m, targets=(1e-2, 1e-3, 1e-4), slack=1.0)["lsoda"]
    assert np.allclose(knobs, [1e-2, 1e-3])
    keep = np.isin(rtol, knobs)
    for target in (1e-2, 1e-3, 1e-4):
        full = wp.cost_at_error(err, cpu, target, rtol)
        sub = wp.cost_at_error(err[keep], cpu[keep], target, rtol[keep])
        assert full == sub or (math.isnan(full) and math.isnan(sub)), target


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
        _curve("constraint", "constraint", [1e-4, 1e-3], [1e-2, 1e-4]),
        _curve("slow", "solve_ivp", [1e-2, 1e-1], [1e-2, 1e-4]),
        _curve("coarse", "siconos", [1e-5, 1e-4], [1e-1, 5e-2]),
    ])
    rec = wp.recommend(m, targets=(1e-2, 1e-3))
    assert rec[0]["label"] == "constraint" and rec[1]["label"] == "constraint"
    assert rec[1]["error"] == 1e-4 and rec[1]["cpu"] == 1e-3  # the measured point that wins
    assert math.isnan(rec[0]["costs"]["coarse"])
    assert math.isclose(wp.speedup(m, "constraint", "slow", 1e-3), 100.0, rel_tol=1e-9)
    assert math.isnan(wp.speedup(m, "constraint", "coarse", 1e-3))
    assert wp.cheapest_of_family(m, "solve_ivp", 1e-2) == ("slow", 1e-2)
    rows = wp.peer_ratios(m, targets=(1e-2, 1e-4))
    assert rows[0]["solve_ivp"] == "slow" and math.isclose(rows[0]["solve_ivp_ratio"], 100.0)
    assert rows[0]["siconos"] is None and math.isnan(rows[0]["siconos_ratio"])
    assert math.isclose(rows[1]["solve_ivp_ratio"], 100.0)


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
    lsoda = wp.run_point("coulomb_stop", "solve_ivp", 1e-5, dict(alpha=1e5, method="LSODA"),
                         reference=ref)
    assert lsoda["error"] < 1e-3 and lsoda["cpu"] > 0


def test_measure_times_every_point_and_caches_only_the_reference(tmp_path):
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
        assert np.array_equal(a.value, b.value)  # deterministic methods
    # only the reference went to disk: no timing is ever stored
    stored = [p.name for p in tmp_path.rglob("*.json")]
    assert stored and all("run" not in p for p in stored)
    folders = {p.parent.name for p in tmp_path.rglob("*.json")}
    assert folders == {"reference_value"}
    rows = wp.summary_table(m)
    assert rows[0]["variant"] == "constraint" and rows[0]["points"] == 2


def test_the_two_bar_quantities_share_their_runs():
    wp._RUNS.clear()
    ref_d, ref_r = wp.reference_value("bar_duration"), wp.reference_value("bar_rebound")
    d = wp.run_point("bar_duration", "constraint", 1e-3, repeat=1, reference=ref_d, memo=True)
    r = wp.run_point("bar_rebound", "constraint", 1e-3, repeat=1, reference=ref_r, memo=True)
    assert d["cpu"] == r["cpu"] and len(wp._RUNS) == 1
    assert d["error"] < 1e-2 and r["error"] < 1e-1


def test_build_subset_names_known_variants_and_measures_few_points():
    for q in wp.QUANTITIES:
        labels, knobs = wp.build_variants(q)
        known = {label for label, _, _ in wp.family_variants(q)}
        assert labels and set(labels) <= known
        assert set(wp.BUILD_KNOBS[q]) <= known  # no stale label in the table
        family = {label: f for label, f, _ in wp.family_variants(q)}
        for label, k in knobs.items():  # the dear peers: a few points; the steppers: <= 10
            assert 1 <= np.size(k) <= (4 if family[label] in ("solve_ivp", "event-driven",
                                                              "siconos") else 10)
        families = {family[label] for label in labels}
        assert {"solve_ivp", "moreau-jean"} <= families
    with pytest.raises(ValueError, match="subset"):
        wp.measure("coulomb_stop", subset="everything")


def test_markdown_table_and_failures():
    text = wp.markdown_table(["a", "b"], [["1", "2"], ["3", "4"]])
    assert text.splitlines()[1] == "|---|---|" and text.count("\n") == 3
    c = _curve("x", "arctan", [1e-3], [1e-2])
    c.failed = [(0.1, "EnergyGrowthWarning: energy grew")]
    rows = wp.failures({"q": dict(curves=[c])})
    assert rows[0]["failed"] == 1 and rows[0]["runs"] == 2 and rows[0]["first_knob"] == 0.1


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
    """Linear flight to the wall and a force that falls linearly to zero: the in-step estimate
    is exact, the samples alone are off by a fraction of the step; step means (a lag of half a
    step) are read at their midpoints."""
    t = np.arange(0.0, 2.0001, 0.1)
    t_impact, t_release = 0.33, 1.27
    gap = np.where(t < t_impact, t_impact - t, np.where(t > t_release, 0.5 * (t - t_release), 0.0))
    velocity = np.where(t < t_impact, -1.0, np.where(t > t_release, 0.5, 0.0))
    closed = (t >= t_impact) & (t <= t_release)
    force = np.where(closed, 3.0 * (t_release - t), 0.0)
    duration, _ = wp.bar_outputs(t, closed, np.zeros_like(t), gap, velocity, force)
    assert abs(duration - (t_release - t_impact)) < 1e-12
    on_grid, _ = wp.bar_outputs(t, closed, np.zeros_like(t))
    assert abs(on_grid - (t_release - t_impact)) > 0.03
    means = np.where(closed, 3.0 * (t_release - (t - 0.05)), 0.0)
    late, _ = wp.bar_outputs(t, closed, np.zeros_like(t), gap, velocity, means, lag=0.05)
    assert abs(late - (t_release - t_impact)) < 1e-12


def _measurement(q, curves):
    return dict(quantity=q, reference=dict(value=1.0, scale=1.0), curves=curves)


def test_cheapest_summary_counts_ties_and_clear_wins():
    ms = {
        "bar_duration": _measurement("bar_duration", [
            _curve("constraint", "constraint", [1e-4, 1e-3], [5e-3, 5e-4]),
            _curve("moreau-jean", "moreau-jean", [1.1e-4, 1e-3], [5e-3, 5e-4]),
            _curve("solve_ivp LSODA alpha=1000", "solve_ivp", [1e-1], [1e-5])]),
        "ukp_psi_max": _measurement("ukp_psi_max", [
            _curve("constraint", "constraint", [1e-2, 1e-1], [5e-3, 5e-4]),
            _curve("moreau-jean", "moreau-jean", [1e-3, 2e-3], [5e-3, 5e-2])]),
    }
    out = wp.cheapest_summary(ms, targets=(1e-2, 1e-3))
    assert out["cases"] == 4 and out["ties"] == 2  # the bar: 1.1x apart at both targets
    # ukp: Moreau-Jean's cheap point is followed by a dearer miss, so it never counts
    assert out["winners"] == {"constraint": 4} and out["clear"] == {"constraint": 2}
    assert len(out["rows"]) == 4 and out["rows"][0][2] == "constraint"
    phrases = wp.family_comparison(ms, "moreau-jean", targets=(1e-2, 1e-3))
    assert phrases[0].endswith("about as cheap (within 25%)")
    assert "does not reach it" in phrases[3]


def test_peer_ratio_rows_say_why_a_cell_is_empty():
    ms = {"ukp_psi_max": _measurement("ukp_psi_max", [
        _curve("constraint", "constraint", [1e-3, 1e-2], [5e-3, 5e-5]),
        _curve("solve_ivp LSODA alpha=1000", "solve_ivp", [1e-1], [5e-3])])}
    rows = wp.peer_ratio_rows(ms, quantities=("ukp_psi_max",), targets=(1e-2, 1e-4))
    assert rows[0][3].startswith("100.0x") and rows[0][4] == "no case for this scene"
    assert rows[1][3] == "not reached"
    rows = wp.peer_ratio_rows({"bar_duration": ms["ukp_psi_max"]},
                              quantities=("bar_duration",), siconos_ok=False)
    assert rows[0][4] == "Siconos not available"


def test_same_scheme_agreement_compares_common_steps():
    a = _curve("moreau-jean", "moreau-jean", [1e-3, 1e-2, 1e-1], [1e-2, 1e-3, 1e-4])
    b = _curve("siconos", "siconos", [1e-2], [1e-2])
    b.knob = a.knob[:1].copy()
    a.value, b.value = np.array([0.5, 0.6, 0.7]), np.array([0.5 + 1e-12])
    diff, n = wp.same_scheme_agreement(_measurement("coulomb_stop", [a, b]))
    assert n == 1 and math.isclose(diff, 1e-12, rel_tol=1e-3)
    assert wp.same_scheme_agreement(_measurement("q", [a]))[1] == 0
