"""Saving less: ``save_every`` and ``t_eval``, the running reductions, the memory stated before a
run, and the fields every family's ``Result`` shares."""
import math
import warnings

import numpy as np
import pytest

import vibrocontact as vc
from vibrocontact import problem as vproblem
from vibrocontact.result import COMMON_STATS, SAVED_FIELDS, result_bytes

SERIES = ("u", "v", "a", "state", "slip_sign", "normal_force", "tangent_force", "normal_impulse",
          "tangent_impulse", "lambda0", "lambda1", "iterations")

FAMILIES = {
    "constraint": {},
    "penalty": dict(normal_stiffness=1e4, tangent_stiffness=1e3),
    "arctan": dict(normal_stiffness=1e4),
    "moreau-jean": {},
}


def _scene():
    """Three DOF, a wall with friction (impacts, stick and slip) and a prescribed-force pair."""
    model = vc.Model(np.diag([1.0, 2.0, 3.0]), np.eye(3))
    pairs = [vc.Contact(normal=[1.0, 0, 0], tangent=[0, 1.0, 0], gap=0.1, friction=0.2),
             vc.Contact(tangent=[0, 0, 1.0], friction=0.1, normal_force=1.0)]
    return model, pairs, np.zeros(3), np.ones(3)


def _run(method, **kwargs):
    model, pairs, u0, v0 = _scene()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", vc.EnergyGrowthWarning)
        return vc.integrate(model, pairs, u0, v0, 3.0, 0.01, method=method,
                            **FAMILIES[method], **kwargs)


@pytest.fixture(scope="module")
def full_runs():
    return {method: _run(method) for method in FAMILIES}


def _same_rows(part, full):
    for name in SERIES:
        got, want = getattr(part, name), getattr(full, name)[part.steps]
        assert got.dtype == want.dtype and got.shape == want.shape, name
        # bit for bit (NaN multipliers included)
        assert np.array_equal(got.view(np.uint8), want.view(np.uint8)), name
    assert np.array_equal(part.t, full.t[part.steps])


@pytest.mark.parametrize("method", FAMILIES)
@pytest.mark.parametrize("k", [1, 2, 7, 300, 301, 1000])
def test_every_kth_row_is_the_full_runs_row_bit_for_bit(full_runs, method, k):
    full = full_runs[method]
    part = _run(method, save_every=k)
    expected = np.union1d(np.arange(0, 301, k), [300])
    assert np.array_equal(part.steps, expected)
    _same_rows(part, full)
    assert part.stats["saved_rows"] == expected.size


@pytest.mark.parametrize("method", FAMILIES)
def test_t_eval_rows_are_the_full_runs_rows_at_the_nearest_steps(full_runs, method):
    full = full_runs[method]
    part = _run(method, t_eval=[0.004, 0.0151, 1.2345, 2.999])  # round(t / dt)
    assert np.array_equal(part.steps, [0, 2, 123, 300])
    assert np.array_equal(part.t, np.array([0, 2, 123, 300]) * 0.01)
    _same_rows(part, full)
    # a t_eval that ends before t_end: the steps after it are computed, not saved
    early = _run(method, t_eval=[0.5, 1.0])
    assert np.array_equal(early.steps, [50, 100]) and early.status == 0
    _same_rows(early, full)


@pytest.mark.parametrize("method", FAMILIES)
def test_the_reductions_cover_every_step(full_runs, method):
    full = full_runs[method]
    for part in (full, _run(method, save_every=13), _run(method, t_eval=[1.0])):
        assert np.array_equal(part.u_min, full.u.min(axis=0))
        assert np.array_equal(part.u_max, full.u.max(axis=0))
        assert np.array_equal(part.u_min_step, full.u.argmin(axis=0))  # first occurrence
        assert np.array_equal(part.u_max_step, full.u.argmax(axis=0))
        # summed step by step in the loop: equal to the sequential sum of the full run's rows
        assert np.array_equal(part.total_normal_impulse, np.cumsum(full.normal_impulse, 0)[-1])
        assert np.array_equal(part.total_tangent_impulse, np.cumsum(full.tangent_impulse, 0)[-1])
        was_open = full.state[:-1] == 0
        onset = (full.state[1:] != 0) | (full.normal_impulse[1:] > 0)
        assert np.array_equal(part.impacts, (was_open & onset).sum(axis=0))
        assert math.isnan(part.rest_time) and part.status == 0
        assert part.stats["iterations"] == int(full.iterations[1:].sum())
    assert full.impacts[0] >= 1  # the wall is hit


@pytest.mark.parametrize("method", FAMILIES)
def test_a_run_stopped_at_rest_keeps_its_last_step(method):
    model = vc.Model([[1.0]], [[1.0]], C=[[0.8]])
    wall = vc.Contact(normal=[1.0], gap=0.05)
    opts = dict(FAMILIES[method])
    opts.pop("tangent_stiffness", None)
    run = lambda **kw: vc.integrate(model, [wall], [0.0], [1.0], 60.0, 0.01, method=method,
                                    stop_at_rest=1.0, rest_velocity=1e-4, **opts, **kw)
    full = run()
    assert full.status == 1
    last = full.t.size - 1
    for part in (run(save_every=1000), run(t_eval=[0.5, 59.0])):
        assert part.status == 1 and part.steps[-1] == last
        assert part.rest_time == full.t[-1] == part.t[-1]
        _same_rows(part, full)
        assert np.array_equal(part.u_max, full.u.max(axis=0))
    assert run(t_eval=[0.5]).steps[-1] == last  # a t_eval before the stop, and the stop


def test_lambdas_are_nan_where_a_family_has_none_and_stats_share_keys(full_runs):
    for method, res in full_runs.items():
        assert set(COMMON_STATS) <= set(res.stats), method
        assert res.lambda0.shape == res.lambda1.shape == (res.t.size, 2, 2)
        if method == "constraint":
            assert np.isfinite(res.lambda0).all() and not res.lambda0[0].any()
        else:
            assert np.isnan(res.lambda0).all() and np.isnan(res.lambda1).all(), method


@pytest.mark.parametrize("method", FAMILIES)
def test_the_stated_memory_is_the_results_nbytes(method):
    for kw, rows in (({}, 301), (dict(save_every=10), 31), (dict(save_every=7), 44),
                     (dict(t_eval=[0.5, 1.0]), 3)):  # t_eval before t_end: one spare row
        res = _run(method, **kw)
        # the arrays behind the result's rows (a spare row included) and the times of the rows
        allocated = sum(getattr(res, f).base.nbytes for f in SAVED_FIELDS if f != "t")
        assert allocated + 8 * rows == result_bytes(3, 2, rows), kw
        assert res.nbytes == res.stats["result_bytes"] == result_bytes(3, 2, res.t.size)
        # what the size check states: the result, the anchors of the force laws, the prescribed
        # forces on the whole grid
        stated = vproblem.run_bytes(3, 2, 300, rows=rows)
        assert result_bytes(3, 2, rows) + 8 * 301 * 2 <= stated <= allocated + 8 * rows \
            + 8 * rows * 2 + 8 * 301 * 2


def test_the_size_check_takes_the_saving_into_account(monkeypatch):
    model = vc.Model([[1.0]], [[1.0]])
    wall = vc.Contact(normal=[1.0], gap=0.5)
    need = vproblem.run_bytes(1, 1, 100_000, grid_pairs=0)
    monkeypatch.setattr(vproblem, "memory_limit", lambda: need // 3)
    with pytest.raises(ValueError) as info:
        vc.integrate(model, [wall], [0.0], [1.0], 100.0, 1e-3)
    for word in ("saving every step", "save_every", "t_eval", "dt = 0.001", "t_end = 100"):
        assert word in str(info.value)
    res = vc.integrate(model, [wall], [0.0], [1.0], 100.0, 1e-3, save_every=100)
    assert res.t.size == 1001
    with pytest.raises(ValueError, match="saving 50001 of the 100001 steps"):
        vc.integrate(model, [wall], [0.0], [1.0], 100.0, 1e-3, save_every=2)


@pytest.mark.parametrize("kw, error, words", [
    (dict(save_every=0), ValueError, "save_every must be >= 1"),
    (dict(save_every=-3), ValueError, "save_every must be >= 1"),
    (dict(save_every=2.0), TypeError, "save_every must be an integer"),
    (dict(save_every="2"), TypeError, "save_every must be an integer"),
    (dict(save_every=2, t_eval=[0.5]), ValueError, "save_every and t_eval"),
    (dict(t_eval=[0.5, 0.5]), ValueError, "t_eval must be strictly increasing"),
    (dict(t_eval=[0.7, 0.5]), ValueError, r"t_eval\[1\] = 0.5 follows t_eval\[0\] = 0.7"),
    (dict(t_eval=[-0.1, 0.5]), ValueError, r"t_eval must lie in \[0, t_end\]"),
    (dict(t_eval=[0.5, 1.5]), ValueError, r"t_eval must lie in \[0, t_end\] = \[0, 1\]"),
    (dict(t_eval=[0.5, np.nan]), ValueError, "t_eval has non-finite"),
    (dict(t_eval=[]), ValueError, "t_eval must be a non-empty 1-D"),
    (dict(t_eval=0.5), ValueError, "t_eval must be a non-empty 1-D"),
    (dict(t_eval=[[0.5]]), ValueError, "t_eval must be a non-empty 1-D"),
    (dict(t_eval="0.5"), TypeError, "t_eval must be an array of real numbers"),
    (dict(t_eval=[0.501, 0.504]), ValueError, "round to the same grid step t = 0.5"),
])
def test_bad_saving_options_are_refused_naming_the_argument(kw, error, words):
    model = vc.Model([[1.0]], [[1.0]])
    with pytest.raises(error, match=words):
        vc.integrate(model, [], [1.0], [0.0], 1.0, 0.01, **kw)


def test_t_eval_edges():
    model = vc.Model([[1.0]], [[1.0]])
    full = vc.integrate(model, [], [1.0], [0.0], 1.0, 0.01)
    # both ends, a time half a step below t_end, the grid's own times
    for times, steps in (([0.0, 1.0], [0, 100]), ([0.996], [100]), ([0.994], [99]),
                         ([0.0], [0]), (full.t, np.arange(101))):
        res = vc.integrate(model, [], [1.0], [0.0], 1.0, 0.01, t_eval=times)
        assert np.array_equal(res.steps, steps)
        _same_rows(res, full)
    # a grid whose last step overshoots t_end (t_end / dt not an integer): t_end is kept
    res = vc.integrate(model, [], [1.0], [0.0], 1.005, 0.01, t_eval=[1.005])
    assert np.array_equal(res.steps, [101]) or np.array_equal(res.steps, [100])
    # an empty run
    res = vc.integrate(model, [], [1.0], [0.0], 0.0, 0.01, t_eval=[0.0])
    assert np.array_equal(res.steps, [0]) and res.u_max[0] == 1.0


def test_the_energy_check_with_saving_less():
    """Without a load the saved rows are judged; with a load saved in part nothing is judged
    (the work of the load needs every step): NaN rather than a wrong number."""
    model = vc.Model([[1.0]], [[1.0]])
    free = vc.integrate(model, [], [1.0], [0.0], 10.0, 0.01, save_every=10)
    assert abs(free.stats["energy_growth"]) < 1e-12
    loaded = vc.Model([[1.0]], [[1.0]], load=lambda t: [math.sin(t)])
    assert math.isfinite(vc.integrate(loaded, [], [1.0], [0.0], 10.0, 0.01).stats["energy_growth"])
    assert math.isnan(vc.integrate(loaded, [], [1.0], [0.0], 10.0, 0.01,
                                   save_every=10).stats["energy_growth"])
