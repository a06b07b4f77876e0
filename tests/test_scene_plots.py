"""The scenes' live views: sliders that start on their grid, figures drawn once and updated."""

import base64
import io
import math

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from PIL import Image  # noqa: E402

from vibrocontact import display as vd  # noqa: E402
from vibrocontact.scenes import ukp_plots, vibromotor_plots  # noqa: E402

VIEWS = [
    pytest.param(ukp_plots.ReplayView, ukp_plots.REPLAY_CONTROLS, ukp_plots.replay,
                 "force_ratio", id="ukp"),
    pytest.param(vibromotor_plots.SceneView, vibromotor_plots.VIEW_CONTROLS,
                 vibromotor_plots.scene_view, "fy_ratio", id="vibromotor"),
]


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def _grey(png: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(png)).convert("L"), dtype=float)


@pytest.mark.parametrize("view_class, controls, func, slider", VIEWS)
def test_every_slider_starts_exactly_on_its_grid(view_class, controls, func, slider):
    """The browser draws each slider at its default without moving it, and shows that very
    number: nothing is sent back on load, so the scene runs once."""
    defaults = vd.default_values(func, controls)
    assert defaults == vd.default_values(view_class(), controls)
    for name, spec in controls.items():
        value = defaults[name]
        if isinstance(spec, vd.Choice):
            assert value in spec, name
            continue
        assert vd.slider_problem(name, spec, value) is None, name
        if not spec.log:  # a log slider's position is an exponent: never exact, on release
            assert vd._shown_value(spec, value) == value, (name, value)
        assert spec.label and spec.label != name, f"{name}: a symbol, not the code name"


def test_velocity_scale_readout_shows_the_value_set():
    spec = ukp_plots.REPLAY_CONTROLS["velocity_scale"]
    value = vd.default_values(ukp_plots.replay, ukp_plots.REPLAY_CONTROLS)["velocity_scale"]
    assert format(value, vd.readout_format(spec)) == "0.0059"
    assert format(vd._shown_value(spec, value), vd.readout_format(spec)) == "0.0059"


@pytest.mark.parametrize("view_class, controls, func, slider", VIEWS)
def test_view_draws_once_and_updates_its_artists(view_class, controls, func, slider):
    view = view_class()
    figure = view.figure
    artists = [list(ax.get_children()) for ax in figure.axes]
    defaults = vd.default_values(view, controls)
    text = view(**defaults)
    first = _grey(vd.figure_png(figure))
    assert first.std() > 8  # drawn, not blank
    moved = {**defaults, slider: defaults[slider] + controls[slider].step}
    other = view(**moved)
    second = _grey(vd.figure_png(figure))
    assert other != text and np.abs(first - second).mean() > 0.01
    # the same figure and the same artists, with new data
    assert view.figure is figure
    assert [list(ax.get_children()) for ax in figure.axes] == artists
    assert plt.get_fignums() == []  # pyplot never saw the view's figure
    # the plain callback says the same (it draws a new pyplot figure instead)
    plain = func(**moved)
    assert plain.split(";")[0].split(" run in")[0] == other.split(";")[0].split(" run in")[0]
    assert len(plt.get_fignums()) == 1


def test_replay_view_shows_a_refused_combination_as_text():
    view = ukp_plots.ReplayView()
    view()
    text = view(damping=0.0)
    assert text.startswith("no result for these values")
    assert view.message.get_text() == text
    assert all(len(line.get_xdata()) == 0 for line in view.axes[0].lines)
    assert _grey(vd.figure_png(view.figure)).std() > 8
    assert view().startswith("psi_max = ") and view.message.get_text() == ""


def test_scene_view_shows_values_outside_the_model_as_text():
    view = vibromotor_plots.SceneView()
    text = view(phi_deg=89.0)
    assert text.startswith("outside the model's range")
    assert view.message.get_text() == text
    assert view().startswith(("link step", "the link has not stopped"))


def _full_draw(figure) -> np.ndarray:
    """The figure drawn in full (every artist, as ``savefig`` does), as RGBA pixels."""
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=figure.dpi)
    return np.asarray(Image.open(buffer).convert("RGBA"))


def _rgba(png: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGBA"))


def _draw_at(view, values):
    result = view.simulate(**values)
    if isinstance(result, tuple):
        view.draw(*result)
    else:
        view.draw(result)


#: Moves of each view that change the data, the axes' ranges, the tick labels' widths, the
#: background (the model's name in the vibromotor legend) and show a refused combination.
MOVES = {
    "ukp": [{}, {"force_ratio": 0.55}, {"elements": 1, "periods": 20}, {"damping": 0.0},
            {"omega": 0.8, "gamma": 40.0}, {}],
    "vibromotor": [{}, {"fy_ratio": 0.06}, {"elements": 0}, {"phi_deg": 89.0},
                   {"elements": 2, "kf": 0.9, "mass_ratio": 4.0}, {}],
}


def _scene(view_class) -> str:
    return "ukp" if view_class is ukp_plots.ReplayView else "vibromotor"


@pytest.mark.parametrize("style", ["book", "matplotlib"])
@pytest.mark.parametrize("view_class, controls, func, slider", VIEWS)
def test_redrawing_only_the_moving_artists_gives_the_full_drawing(view_class, controls, func,
                                                                  slider, style):
    """After every move (data, ranges, tick widths, a message, a new legend title) the image
    the widget sends equals the figure drawn in full, pixel for pixel, and is not blank; in
    the book's style (grid, no legend frame) and in matplotlib's (legend frame, all spines)."""
    scene = _scene(view_class)
    with matplotlib.rc_context(vd.BOOK_STYLE if style == "book" else {}):
        _check_redraws(view_class, controls, scene)


def _check_redraws(view_class, controls, scene):
    view = view_class()
    defaults = vd.default_values(view, controls)
    previous = None
    for move in MOVES[scene]:
        _draw_at(view, {**defaults, **move})
        sent = _rgba(vd.figure_png(view.figure))
        full = _full_draw(view.figure)
        assert sent.shape == full.shape
        assert np.array_equal(sent, full), (move, int((sent != full).any(axis=2).sum()))
        grey = sent[..., :3].mean(axis=2)
        assert grey.std() > 8, move
        if previous is not None:
            assert np.abs(grey - previous).mean() > 0.01, move
        previous = grey
    assert view.canvas.moving_draws == len(MOVES[scene])
    # tick labels that need more room than the layout gave them: laid out again
    kept = view.canvas.background_draws
    view.axes[0].set_ylim(-123456.0, 123456.0)
    sent = _rgba(vd.figure_png(view.figure))
    assert view.canvas.background_draws == kept + 1
    assert np.array_equal(sent, _full_draw(view.figure))
    _assert_labels_clear(view)


@pytest.mark.parametrize("view_class, controls, func, slider", VIEWS)
def test_a_moved_view_shows_what_a_fresh_one_shows(view_class, controls, func, slider):
    """The figure updated in place holds the same data, ranges, ticks and texts as one built
    at those values from scratch."""
    view = view_class()
    defaults = vd.default_values(view, controls)
    moved = {**defaults, slider: defaults[slider] + 2 * controls[slider].step}
    for values in (defaults, {**defaults, "elements": 1}, moved):
        _draw_at(view, values)
    vd.figure_png(view.figure)
    fresh = view_class()
    _draw_at(fresh, moved)
    vd.figure_png(fresh.figure)
    for ax, ax_fresh in zip(view.figure.axes, fresh.figure.axes):
        assert ax.get_xlim() == pytest.approx(ax_fresh.get_xlim())
        assert ax.get_ylim() == pytest.approx(ax_fresh.get_ylim())
        assert [t.get_text() for t in ax.get_yticklabels()] == \
            [t.get_text() for t in ax_fresh.get_yticklabels()]
        for line, line_fresh in zip(ax.lines, ax_fresh.lines):
            assert np.array_equal(line.get_xydata(), line_fresh.get_xydata())
        for col, col_fresh in zip(ax.collections, ax_fresh.collections):
            assert len(col.get_paths()) == len(col_fresh.get_paths())
            for p, q in zip(col.get_paths(), col_fresh.get_paths()):
                assert np.array_equal(p.vertices, q.vertices)
        assert [t.get_text() for t in ax.texts] == [t.get_text() for t in ax_fresh.texts]
        legend, legend_fresh = ax.get_legend(), ax_fresh.get_legend()
        assert legend.get_title().get_text() == legend_fresh.get_title().get_text()


def _extent(artist, renderer):
    return artist.get_window_extent(renderer)


@pytest.mark.parametrize("t_end, end", [(105.0, 120.0), (101.0, 120.0), (58.0, 60.0),
                                        (400.0, 400.0), (0.3, 0.3), (9.99, 10.0)])
def test_the_replay_time_axis_ends_at_a_round_time_after_the_run(t_end, end):
    start, stop = ukp_plots.time_range(t_end)
    assert start == 0.0 and stop == end
    assert t_end <= stop <= 1.2 * t_end + 1e-12


@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan"), float("inf")])
def test_the_replay_time_axis_refuses_a_run_without_duration(bad):
    with pytest.raises(ValueError, match="t_end"):
        ukp_plots.time_range(bad)


def _assert_labels_clear(view, note=None):
    """The y tick labels (as drawn) lie between the axis label and the axes, the x tick
    labels between the axes and the label below, and every text inside the figure."""
    renderer = view.canvas.get_renderer()
    figure_box = view.figure.bbox
    for label in view.labels:
        box = _extent(label, renderer)
        assert figure_box.x0 <= box.x0 and box.x1 <= figure_box.x1, note
        assert figure_box.y0 <= box.y0 and box.y1 <= figure_box.y1, note
        ax = label.axes
        axis = ax.yaxis if label.axis_name == "y" else ax.xaxis
        axis.get_ticklabels()  # the ticks as the last draw made them
        locs = axis.get_majorticklocs()
        lo, hi = sorted(axis.get_view_interval())
        shown = [_extent(tick.label1, renderer)
                 for tick, loc in zip(axis.get_major_ticks(len(locs)), locs)
                 if lo <= loc <= hi and tick.label1.get_visible() and tick.label1.get_text()]
        assert shown, note
        if label.axis_name == "y":
            assert all(box.x1 <= b.x0 + 0.5 for b in shown), note
        else:
            assert all(box.y1 <= b.y0 + 0.5 for b in shown), note
        assert all(figure_box.x0 <= b.x0 and b.x1 <= figure_box.x1 for b in shown), note


@pytest.mark.parametrize("view_class, controls, func, slider", VIEWS)
def test_axis_labels_stay_clear_of_the_tick_labels(view_class, controls, func, slider):
    view = view_class()
    defaults = vd.default_values(view, controls)
    for move in MOVES[_scene(view_class)]:
        _draw_at(view, {**defaults, **move})
        vd.figure_png(view.figure)
        _assert_labels_clear(view, move)


@pytest.mark.parametrize("view_class, controls, func, slider", VIEWS)
def test_the_background_is_kept_while_nothing_in_it_changes(view_class, controls, func,
                                                            slider):
    view = view_class()
    defaults = vd.default_values(view, controls)
    _draw_at(view, defaults)
    vd.figure_png(view.figure)
    kept = view.canvas.background_draws
    for _ in range(2):
        _draw_at(view, defaults)
        vd.figure_png(view.figure)
    assert view.canvas.background_draws == kept
    # a change of a background artist (here a legend's title) is seen and drawn
    legend = view.axes[0].get_legend()
    legend.set_title("changed")
    png = vd.figure_png(view.figure)
    assert view.canvas.background_draws == kept + 1
    assert np.array_equal(_rgba(png), _full_draw(view.figure))


@pytest.mark.parametrize("view_class, controls, func, slider", VIEWS)
def test_new_limits_of_an_axis_redraw_only_the_axes_over_the_kept_base(view_class, controls,
                                                                       func, slider):
    """An axis of the background set to new limits whose tick labels fit the layout's room
    is drawn again over the kept base (no new layout, legends and labels not drawn again);
    a patch inside the axes draws the whole background; a legend that changes lays the
    figure out. Each time the image equals the full drawing."""
    view = view_class()
    view()
    vd.figure_png(view.figure)
    canvas = view.canvas
    draws, axes, layouts = canvas.background_draws, canvas.axes_draws, canvas.layouts
    redrawn = canvas.axes_redrawn
    for ax in view.axes:
        lo, hi = ax.get_ylim()
        ax.set_ylim(lo, hi + 0.25 * (hi - lo))  # the same tick label widths, more ticks
        png = vd.figure_png(view.figure)
        assert np.array_equal(_rgba(png), _full_draw(view.figure))
        # the panels lie apart: only the two axes (x and y) of the one that changed
        assert canvas.axes_redrawn == redrawn + 2
        redrawn = canvas.axes_redrawn
    assert (canvas.background_draws, canvas.axes_draws, canvas.layouts) == \
        (draws, axes + 2, layouts)
    view.axes[0].patch.set_facecolor("0.97")
    png = vd.figure_png(view.figure)
    assert (canvas.background_draws, canvas.layouts) == (draws + 1, layouts)
    assert np.array_equal(_rgba(png), _full_draw(view.figure))
    view.axes[0].get_legend().set_title("changed")
    png = vd.figure_png(view.figure)
    assert (canvas.background_draws, canvas.layouts) == (draws + 2, layouts + 1)
    assert np.array_equal(_rgba(png), _full_draw(view.figure))


def test_a_live_canvas_with_overlapping_panels_draws_its_background_in_one_pass():
    """Twin axes share a frame: what the later one draws in the background must keep its
    place in the full order (after the earlier one's axes), not go under them; so the
    background is drawn in one pass when an axis gets new limits."""
    from matplotlib.figure import Figure

    from vibrocontact.scenes.live_canvas import LiveCanvas

    figure = Figure(figsize=(4.0, 3.0))
    ax = figure.subplots()
    twin = ax.twinx()
    ax.plot([0, 1], [0, 1])
    twin.plot([0, 1], [1, 0], color="tab:red")
    for axes in (ax, twin):
        axes.set_autoscale_on(False)
    canvas = LiveCanvas(figure, static=[ax.xaxis, ax.yaxis, twin.yaxis])
    vd.figure_png(figure)
    twin.set_ylim(0.0, 2.0)
    png = vd.figure_png(figure)
    assert (canvas.axes_draws, canvas.background_draws) == (0, 2)
    assert [t.get_text() for t in twin.get_yticklabels()][-1] == "2.00"
    assert _grey(png).std() > 8


@pytest.mark.parametrize("lo, hi", [(-0.57, 1.29), (0.0, 1.0), (-3e-4, 2e-4), (5.0, 5.0),
                                    (-1234.5, -17.0)])
def test_round_limits_are_ticks_around_the_data_with_a_margin(lo, hi):
    from matplotlib.ticker import MaxNLocator

    from vibrocontact.scenes.live_canvas import TICK_BINS, round_limits

    a, b = round_limits(lo, hi)
    ticks = MaxNLocator(TICK_BINS).tick_values(a, b)
    assert np.isclose(ticks, a).any() and np.isclose(ticks, b).any()
    pad = 0.05 * (hi - lo)
    assert a <= lo - pad and b >= hi + pad and a < b
    # a small move of the data keeps the limits
    assert round_limits(lo + 1e-3 * pad, hi - 1e-3 * pad) == (a, b)


@pytest.mark.parametrize("lo, hi", [(1.0, 0.0), (float("nan"), 1.0), (0.0, float("inf"))])
def test_round_limits_refuse_an_empty_or_infinite_range(lo, hi):
    from vibrocontact.scenes.live_canvas import round_limits

    with pytest.raises(ValueError, match="lo and hi"):
        round_limits(lo, hi)


def test_a_slider_moved_back_draws_the_kept_run_without_simulating(monkeypatch):
    view = ukp_plots.ReplayView()
    first = view(elements=2)
    image = _rgba(vd.figure_png(view.figure))
    view(elements=3)
    monkeypatch.setattr(ukp_plots, "_simulate_replay", _no_simulation)
    again = view(elements=2)
    assert view.kept_runs_used == 1
    assert again == first + ", kept from an earlier move"
    assert np.array_equal(_rgba(vd.figure_png(view.figure)), image)
    # a refused combination is kept as its message
    monkeypatch.undo()
    message = view(elements=2, damping=0.0)
    monkeypatch.setattr(ukp_plots, "_simulate_replay", _no_simulation)
    assert view(elements=2, damping=0.0) == message and view.kept_runs_used == 2


def test_the_replay_keeps_only_its_most_recent_runs(monkeypatch):
    monkeypatch.setattr(ukp_plots, "REPLAY_KEPT_RUNS", 2)
    view = ukp_plots.ReplayView()
    for elements in (1, 2, 3):
        view(elements=elements, periods=1)
    view(elements=3, periods=1)
    view(elements=2, periods=1)
    assert view.kept_runs_used == 2
    monkeypatch.setattr(ukp_plots, "_simulate_replay", _no_simulation)
    with pytest.raises(AssertionError, match="simulated"):
        view(elements=1, periods=1)  # forgotten: the oldest of three


def _no_simulation(*args, **kwargs):
    raise AssertionError("simulated again")


@pytest.mark.parametrize("view_class, controls, func, slider", VIEWS)
def test_the_book_snapshot_of_a_view_is_drawn(monkeypatch, view_class, controls, func,
                                              slider):
    """The static book (no kernel) shows the view once, at its defaults, as a drawn PNG."""
    monkeypatch.setenv(vd.BOOK_BUILD_ENV, "1")
    shown = []
    monkeypatch.setattr(vd, "display", shown.append)
    vd.interact(view_class(), **controls)
    images = [s for s in shown if type(s).__name__ == "Image"]
    assert len(images) == 1
    assert _grey(images[0].data).std() > 8


def test_animation_resolves_the_drive_period_and_stays_small():
    from vibrocontact.scenes.ukp import ukp

    run = ukp()
    anim = ukp_plots.animate_step(run, frames=60, dpi=50)
    period = 2 * math.pi / run.parameters["omega"]
    draw = anim._func
    anim._init_draw()
    times = []
    for k in range(60):
        draw(k)
        times.append(float(anim._fig.axes[1].lines[-1].get_xdata()[-1]))
    steps = np.diff(times)
    assert np.allclose(steps, period / 8, atol=run.dt)  # 8 frames per drive period
    # by default: until the rod is at rest, in a page of modest size (the size of ten
    # frames, scaled to the frame count: rendering them all takes minutes)
    default = ukp_plots.animate_step(run, dpi=50)
    frames = len(list(default.new_frame_seq()))
    default._init_draw()  # drawn once, so matplotlib does not warn about an unused animation
    plt.close("all")
    assert frames * period / 8 >= run.rest_time and frames <= 200
    html = vd.animation_html(ukp_plots.animate_step(run, frames=10, dpi=50), max_mb=5)
    assert len(html.data.encode()) / 10 * frames < 4 * 2**20
    with pytest.raises(ValueError, match="frames_per_period"):
        ukp_plots.animate_step(run, frames_per_period=1)


def _ukp_animation():
    from vibrocontact.scenes.ukp import ukp

    anim = ukp_plots.animate_step(ukp(elements=2), frames=6, dpi=40)
    return anim, anim._fig.axes[0].texts[-1]  # the time and displacement line


def _vibromotor_animation():
    from vibrocontact.scenes.vibromotor import vibromotor

    run = vibromotor(elements=0, steps=200, phi=0.0, span=10.0)
    anim = vibromotor_plots.animate(run, t_max=2.0, frames=6, dpi=40)
    return anim, anim._fig.axes[0].title  # the time and state of the pair


@pytest.mark.parametrize("make", [_ukp_animation, _vibromotor_animation],
                         ids=["ukp", "vibromotor"])
def test_saved_animation_draws_the_static_parts_once_and_shows_the_same_frames(monkeypatch,
                                                                               make):
    """A saved frame is the full figure redrawn (up to a few pixels where a moving line
    crosses a spine) although only the moving artists are drawn per frame; afterwards
    the figure is as it was."""
    from matplotlib.text import Text

    anim, label = make()  # label: the one moving text
    fig = anim._fig
    visible = [a.get_visible() for ax in fig.axes for a in ax.get_children()]
    engine = fig.get_layout_engine()
    drawn = []  # the visible texts drawn, and "frame" where a frame's artists were updated
    draw_text, draw_frame = Text.draw, anim._func
    monkeypatch.setattr(Text, "draw", lambda self, r: (
        self.get_visible() and self.get_text() and drawn.append(self), draw_text(self, r))[1])
    anim._func = lambda k: (drawn.append("frame"), draw_frame(k))[1]
    html = anim.to_jshtml()
    monkeypatch.undo()
    anim._func = draw_frame
    first_frame = drawn.index("frame")
    assert len(drawn[:first_frame]) > 3  # ticks and labels: drawn before the frames
    in_frames = [t for t in drawn[first_frame:] if t != "frame"]
    assert set(in_frames) == {label} and len(in_frames) >= 6
    assert [a.get_visible() for ax in fig.axes for a in ax.get_children()] == visible
    assert fig.get_layout_engine() is engine
    saved = [np.asarray(Image.open(io.BytesIO(base64.b64decode(
        chunk.split('"')[0].replace("\\\n", ""))))) for chunk in
        html.split("data:image/png;base64,")[1:]]
    assert len(saved) == 6
    for k, frame in enumerate(saved):  # the same frame by matplotlib's full redraw
        anim._func(k)
        buffer = io.BytesIO()
        fig.savefig(buffer, format="png", dpi=fig.dpi)
        full = np.asarray(Image.open(buffer))
        assert frame.shape == full.shape
        differ = np.abs(frame.astype(int) - full.astype(int)).max(axis=-1) > 0
        assert differ.sum() < 1e-3 * differ.size, k
