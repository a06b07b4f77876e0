"""The parts of the UKP replay's slider move that were made cheaper give what they gave before:
the burst's drive signal, the stick/slip bars (one collection for all four kinds), and the
live canvas' tick-label measure (kept while only data move)."""

import math
import sys

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from vibrocontact import SeparableLoad  # noqa: E402
from vibrocontact import display as vd  # noqa: E402
from vibrocontact.scenes import live_canvas, ukp_plots  # noqa: E402
from vibrocontact.scenes.ukp import DEFAULT_STEPS_PER_PERIOD, ukp, ukp_model  # noqa: E402


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


@pytest.mark.parametrize("omega, periods", [(1.0, 5), (0.73, 3), (1.5, 20), (1.0, 0)])
def test_the_burst_signal_is_bit_for_bit_the_sine_inside_the_burst_and_zero_after(omega,
                                                                                  periods):
    _, _, burst = ukp_model(omega=omega, periods=periods)
    load = ukp_model(omega=omega, periods=periods)[0].load
    assert isinstance(load, SeparableLoad)
    dt = 2 * math.pi / omega / DEFAULT_STEPS_PER_PERIOD
    t = np.arange(int((burst + 400.0) / dt) + 1) * dt
    expected = np.where(t < burst, np.sin(omega * t), 0.0)
    drive = load.signals(t)[:, 1]
    assert np.array_equal(drive.view(np.int64), expected.view(np.int64))
    # a single time too (the load's own call)
    inside = min(0.3 * burst, t[-1]) if burst else 0.0
    assert float(load.functions[1](inside)) == (math.sin(omega * inside) if burst else 0.0)


def _timeline_pixels(run, merged: bool) -> np.ndarray:
    fig = Figure(figsize=(6.0, 2.0))
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    bars = ukp_plots._timeline_axes(ax, merged=merged)
    if merged:
        ukp_plots._set_merged_timeline(bars, ukp_plots._timeline_verts(run))
    else:
        ukp_plots._set_timeline(bars, run)
    ax.set_xlim(run.t[0], run.t[-1])
    fig.canvas.draw()
    return np.asarray(fig.canvas.buffer_rgba()).copy()


@pytest.mark.parametrize("parameters", [{}, {"periods": 0, "force": 0.0}, {"elements": 3}])
def test_one_collection_of_bars_draws_the_pixels_of_four(parameters):
    run = ukp(**parameters)
    merged, four = _timeline_pixels(run, True), _timeline_pixels(run, False)
    assert np.array_equal(merged, four)
    bars = ukp_plots._timeline_verts(run)
    if any(len(v) for v in bars.values()):
        assert (merged[..., :3] != 255).any()  # some bars drawn, not an empty frame


def test_state_bars_span_each_run_of_a_state_at_least_one_step_wide():
    t = np.arange(8) * 0.5
    run = type("Run", (), {"t": t, "dt": 0.5})()
    states = np.array([1, 1, 2, 1, 1, 1, 2, 2])
    bars = ukp_plots._state_bars(run, states, 1, 1.0)
    assert bars.shape == (2, 4, 2)
    # from the first to the last time of each run; a one-sample run is dt wide
    assert bars[:, 0, 0].tolist() == [0.0, 1.5] and bars[:, 1, 0].tolist() == [0.5, 2.5]
    single = ukp_plots._state_bars(run, states, 2, 0.0)
    assert single[:, 1, 0].tolist() == [1.5, 3.5]  # [1.0, 1.0 + dt], [3.0, 3.5]
    assert np.all(single[:, :2, 1] == -0.3) and np.all(single[:, 2:, 1] == 0.3)
    assert ukp_plots._state_bars(run, states, 0, 0.0).shape == (0, 4, 2)


def test_the_tick_label_reach_is_measured_again_only_when_an_axis_changed(monkeypatch):
    calls = []
    measure = live_canvas.tick_label_reach

    def counted(*args, **kwargs):
        calls.append(1)
        return measure(*args, **kwargs)

    monkeypatch.setattr(live_canvas, "tick_label_reach", counted)
    with matplotlib.rc_context():  # the book's style here only, not in the next tests
        vd.use_book_style()
        view = ukp_plots.ReplayView()
        defaults = vd.default_values(view, ukp_plots.REPLAY_CONTROLS)
        view(**defaults)
        vd.figure_png(view.figure)
        first = len(calls)
        assert first >= 1
        # data only (the same run drawn again, its lines marked changed): nothing measured
        for line in view.axes[0].lines:
            line.set_data(*line.get_data())
        vd.figure_png(view.figure)
        assert len(calls) == first
        # new limits of the value axis: measured again
        low, high = view.axes[0].get_ylim()
        view.axes[0].set_ylim(low, 2 * high - low)
        vd.figure_png(view.figure)
        assert len(calls) > first  # (more than once if the layout is solved again)
        again = len(calls)
        wide = np.asarray(view.figure.canvas.buffer_rgba()).copy()
        # a formatter set on an axis (its limits unchanged) marks it stale: measured again, and
        # the new tick labels drawn
        view.axes[0].yaxis.set_major_formatter(matplotlib.ticker.FormatStrFormatter("%.3f"))
        vd.figure_png(view.figure)
        assert len(calls) > again
        assert not np.array_equal(np.asarray(view.figure.canvas.buffer_rgba()), wide)


_TIMINGS = ("wall_time", "setup_time", "us_per_step")


def _equal(x, y) -> bool:
    return x == y or (isinstance(x, float) and math.isnan(x) and math.isnan(y))


def _same_run(a, b) -> None:
    """Bit-for-bit the same run (all but the timings)."""
    for name in ("t", "u", "v", "a", "state", "slip_sign", "normal_force", "tangent_force",
                 "normal_impulse", "tangent_impulse", "iterations", "u_min", "u_max"):
        x, y = np.asarray(getattr(a.result, name)), np.asarray(getattr(b.result, name))
        assert x.shape == y.shape and np.array_equal(x.view(np.uint8), y.view(np.uint8)), name
    assert a.result.status == b.result.status
    assert a.result.stats.keys() == b.result.stats.keys()
    for key in a.result.stats.keys() - set(_TIMINGS):
        assert _equal(a.result.stats[key], b.result.stats[key]), key
    for name in ("psi_max", "t_max", "rest_time", "final_displacement", "at_rest", "started",
                 "forced_stick_steps", "stick_intervals"):
        assert _equal(getattr(a, name), getattr(b, name)), name
    assert a.parameters == b.parameters


@pytest.mark.parametrize("parameters, rest_by, used", [
    ({}, 150.0, True),                       # at rest by the guess: the shorter grid is kept
    ({}, 60.0, False),                       # not yet at rest: run again to the cap
    ({"force": 0.0, "periods": 1}, 80.0, True),
    ({"gamma": 100.0}, 150.0, True),         # the falling branch of (20), warnings recorded
    ({"gamma": 60.0, "velocity_scale": 0.1}, 150.0, None),  # a runaway slide overflows
    ({"elements": 3, "alpha": 0.5}, 1e4, False),  # beyond the cap: the one run to the cap
])
def test_a_guess_of_the_rest_time_gives_the_same_run(parameters, rest_by, used, monkeypatch):
    module = sys.modules["vibrocontact.scenes.ukp"]
    ends = []
    integrate = module.integrate

    def recorded(model, contacts, u0, v0, t_end, dt, **options):
        ends.append(t_end)
        return integrate(model, contacts, u0, v0, t_end, dt, **options)

    plain = ukp(**parameters)
    monkeypatch.setattr(module, "integrate", recorded)
    guessed = ukp(**parameters, rest_by=rest_by)
    _same_run(plain, guessed)
    cap = plain.parameters["max_time"]
    if used is None:  # the overflow, found by halving the cap, is the same
        assert plain.parameters["overflowed"] and ends[0] == rest_by
    elif used:
        assert ends == [rest_by] and guessed.result.t.size == plain.result.t.size
    elif rest_by < cap:
        assert ends == [rest_by, cap]
    else:
        assert ends == [cap]


def test_the_replay_view_guesses_the_rest_time_from_its_last_run(monkeypatch):
    guesses = []
    simulate = ukp_plots._simulate_replay

    def recorded(**values):
        guesses.append(values["rest_by"])
        return simulate(**values)

    monkeypatch.setattr(ukp_plots, "_simulate_replay", recorded)
    view = ukp_plots.ReplayView()
    first = view.simulate()
    assert guesses == [None]
    view.simulate(force_ratio=0.55)
    assert guesses[1] == ukp_plots.REPLAY_REST_GUESS * first.t_end
    # what a fresh view (no guess) shows at the same values
    again = ukp_plots.ReplayView().simulate(force_ratio=0.55)
    assert guesses[2] is None
    moved = view.simulate(force_ratio=0.55)  # the guessed run, kept
    for name in ("t", "end_displacement", "end_velocity", "mean_velocity"):
        assert np.array_equal(getattr(again, name), getattr(moved, name))
    # a pull beyond both ends' friction slides the rod to the cap: no guess after it
    view.simulate(force_ratio=2.5)
    view.simulate(force_ratio=2.45)
    assert guesses[-2] is not None and guesses[-1] is None


def test_the_kept_rod_matrices_are_those_of_their_arguments_and_bounded():
    module = sys.modules["vibrocontact.scenes.ukp"]
    kept = module._kept_rod_matrices
    first = kept(4, 0.1, "mass")
    assert kept(4, 0.1, "mass") is first  # unchanged arguments: the same, kept matrices
    for a, b in zip(first, module.rod_matrices(4, 0.1, "mass")):
        assert np.array_equal(a.view(np.uint8), b.view(np.uint8))
        assert not a.flags.writeable  # no caller can change what the next model gets
    # each argument changes the matrices
    for other in (kept(5, 0.1, "mass"), kept(4, 0.2, "mass"), kept(4, 0.1, "stiffness")):
        assert any(a.shape != b.shape or not np.array_equal(a, b) for a, b in zip(first, other))
    for elements in range(1, 3 * module.ROD_MATRICES_KEPT):
        kept(elements, 0.1, "mass")
    assert kept.cache_info().currsize <= module.ROD_MATRICES_KEPT
    # a model built from them is the one built from new matrices
    model = ukp_model(elements=4)[0]
    M, K, C = module.rod_matrices(4)
    assert np.array_equal(model.M, M) and np.array_equal(model.K, K) and np.array_equal(model.C, C)
