"""Tests of vibrocontact.display: live and static interact, the animation guard."""

import matplotlib

matplotlib.use("Agg")

import ipywidgets  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from IPython.display import HTML, Image  # noqa: E402
from matplotlib.animation import FuncAnimation  # noqa: E402

from vibrocontact import display as vd  # noqa: E402


@pytest.fixture
def shown(monkeypatch):
    """Everything vibrocontact.display passes to IPython's display()."""
    objects = []
    monkeypatch.setattr(vd, "display", objects.append)
    return objects


@pytest.fixture
def book_build(monkeypatch):
    monkeypatch.setenv(vd.BOOK_BUILD_ENV, "1")


@pytest.fixture
def live(monkeypatch):
    monkeypatch.delenv(vd.BOOK_BUILD_ENV, raising=False)


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def draw_sine(omega=1.0, damped=False):
    """Draws one figure and returns a line of text that depends on omega."""
    t = np.linspace(0.0, 10.0, 201)
    y = np.sin(omega * t) * (np.exp(-0.1 * t) if damped else 1.0)
    fig, ax = plt.subplots()
    ax.plot(t, y)
    return f"omega = {omega:.2f}, y(10) = {y[-1]:.4f}"


@pytest.mark.parametrize(
    "value, expected",
    [("1", True), ("yes", True), ("", False), ("0", False), ("false", False), ("off", False)],
)
def test_building_book_reads_the_environment(monkeypatch, value, expected):
    monkeypatch.setenv(vd.BOOK_BUILD_ENV, value)
    assert vd.building_book() is expected


def test_building_book_false_when_unset(live):
    assert not vd.building_book()


@pytest.mark.parametrize(
    "abbrev",
    [(0, 10), (0, 10, 3), (1, 8, 2), (0.0, 1.0), (0.5, 3.0, 0.1), (-2.0, 5.0, 0.25), 7, 2.5,
     True, "text", ["a", "b"], {"low": 1, "high": 2}, [("one", 1), ("two", 2)]],
)
def test_default_values_match_the_widgets_ipywidgets_builds(abbrev):
    """The static book shows exactly what a live notebook starts at."""

    def func(x):
        return x

    box = ipywidgets.interactive(func, x=abbrev)
    assert vd.default_values(func, {"x": abbrev}) == {"x": box.kwargs["x"]}


def test_default_values_prefer_the_signature_default():
    def func(x=2.5):
        return x

    box = ipywidgets.interactive(func, x=(0.0, 10.0, 0.5))
    assert vd.default_values(func, {"x": (0.0, 10.0, 0.5)}) == {"x": 2.5} == box.kwargs


def test_default_values_of_widget_and_fixed():
    def func(a, b):
        return a, b

    controls = {"a": ipywidgets.FloatSlider(value=0.7, min=0, max=1), "b": ipywidgets.fixed(3)}
    assert vd.default_values(func, controls) == {"a": 0.7, "b": 3}


def test_default_values_reject_unknown_controls():
    with pytest.raises(TypeError, match="not parameters"):
        vd.default_values(draw_sine, {"frequency": (0, 1)})


def test_static_mode_shows_figure_and_text_without_widgets(book_build, shown, capsys):
    assert vd.interact(draw_sine, omega=(0.5, 3.0, 0.1)) is None
    assert capsys.readouterr().out.strip() == draw_sine(1.0)
    plt.close("all")
    images = [o for o in shown if isinstance(o, Image)]
    assert len(images) == 1 and images[0].data[:8] == b"\x89PNG\r\n\x1a\n"
    assert not any(isinstance(o, ipywidgets.Widget) for o in shown)
    assert plt.get_fignums() == []  # closed, so the inline backend cannot show it twice


def test_static_mode_creates_no_widget(book_build, shown, monkeypatch):
    created = []
    monkeypatch.setattr(ipywidgets.Widget, "open", lambda self: created.append(self))
    vd.interact(draw_sine, omega=(0.5, 3.0, 0.1), damped=False)
    assert created == []


def test_static_values_override_and_sweep(book_build, shown, capsys):
    vd.interact(draw_sine, static=[{"omega": 0.5}, {"omega": 2.0, "damped": True}],
                omega=(0.5, 3.0, 0.1), damped=False, note=False)
    lines = capsys.readouterr().out.split("\n")
    assert lines[:2] == [draw_sine(0.5), draw_sine(2.0, damped=True)]
    assert sum(isinstance(o, Image) for o in shown) == 2


def test_static_note_names_the_values(book_build, shown):
    vd.interact(draw_sine, omega=(0.5, 3.0, 0.1))
    notes = [o.data for o in shown if type(o).__name__ == "Markdown"]
    assert len(notes) == 1 and "`omega` = 1" in notes[0]


def test_static_rejects_unknown_static_values(book_build, shown):
    with pytest.raises(TypeError, match="unknown controls"):
        vd.interact(draw_sine, static={"phase": 1.0}, omega=(0.5, 3.0))


def _live_box(shown):
    boxes = [o for o in shown if isinstance(o, ipywidgets.VBox)]
    assert len(boxes) == 1
    return boxes[0]


def _outputs(box):
    return box.children[-1].outputs


def _png_of(box):
    import base64

    (image,) = [r for r in _outputs(box) if r["output_type"] == "display_data"]
    return base64.b64decode(image["data"]["image/png"])


def _pixels(png):
    from PIL import Image as PILImage
    import io

    return np.asarray(PILImage.open(io.BytesIO(png)).convert("L"), dtype=float)


def test_live_mode_shows_a_working_widget(live, shown):
    expected = {omega: draw_sine(omega) + "\n" for omega in (1.0, 2.0)}
    plt.close("all")
    assert vd.interact(draw_sine, omega=(0.5, 3.0, 0.1)) is None
    box = _live_box(shown)
    assert "widget-interact" in box._dom_classes
    slider, output = box.children
    assert isinstance(slider, ipywidgets.FloatSlider) and slider.value == 1.0
    assert isinstance(output, ipywidgets.Output)
    # one draw on load: the figure (drawn, not blank) and the text, in the widget's own output
    text = [r["text"] for r in _outputs(box) if r["output_type"] == "stream"]
    assert text == [expected[1.0]]
    first = _png_of(box)
    assert first[:8] == b"\x89PNG\r\n\x1a\n" and _pixels(first).std() > 5
    assert plt.get_fignums() == []  # each call closes the figure it drew
    slider.value = 2.0  # what moving the slider does
    assert [r["text"] for r in _outputs(box) if r["output_type"] == "stream"] == [expected[2.0]]
    assert _png_of(box) != first
    assert plt.get_fignums() == []


def test_live_mode_runs_once_on_load_and_once_per_move(live, shown):
    calls = []

    def record(omega=1.0):
        calls.append(omega)
        return f"{omega}"

    vd.interact(record, omega=vd.Slider(0.5, 3.0, 0.25, "ω (rad/s)"))
    assert calls == [1.0]
    box = _live_box(shown)
    box.children[0].value = 1.25
    assert calls == [1.0, 1.25]


def test_live_mode_shows_an_error_and_stays_usable(live, shown):
    def fragile(x=1.0):
        if x > 1.5:
            raise RuntimeError("too big")
        return "ok"

    vd.interact(fragile, x=vd.Slider(0.0, 2.0, 0.5))
    box = _live_box(shown)
    box.children[0].value = 2.0
    assert "too big" in _outputs(box)[0]["text"] and _outputs(box)[0]["name"] == "stderr"
    box.children[0].value = 0.5
    assert _outputs(box)[0]["text"] == "ok\n"


class _View:
    """A view: draws once into its own figure, then moves the line's data."""

    def __init__(self):
        from matplotlib.figure import Figure

        self.figure = Figure(figsize=(3, 2), layout="constrained")
        ax = self.figure.subplots()
        (self.line,) = ax.plot([], [])
        self.ax = ax
        self.layout = None
        self.calls = 0

    def __call__(self, omega=1.0):
        self.calls += 1
        t = np.linspace(0.0, 10.0, 201)
        self.line.set_data(t, np.sin(omega * t))
        self.ax.relim()
        self.ax.autoscale_view()
        self.layout = vd.relayout_if_needed(self.figure, self.layout)
        return f"omega = {omega}"


def test_live_mode_reuses_the_figure_of_a_view(live, shown):
    view = _View()
    figure, line = view.figure, view.line
    vd.interact(view, omega=vd.Slider(0.5, 3.0, 0.25))
    box = _live_box(shown)
    first = _png_of(box)
    box.children[0].value = 2.0
    assert view.figure is figure and list(view.figure.axes[0].lines) == [line]  # not rebuilt
    assert view.calls == 2 and _png_of(box) != first
    assert _pixels(_png_of(box)).std() > 5
    assert plt.get_fignums() == []  # pyplot never knew the view's figure


def test_static_mode_renders_a_view(book_build, shown, capsys):
    vd.interact(_View(), omega=vd.Slider(0.5, 3.0, 0.25), note=False)
    images = [o for o in shown if isinstance(o, Image)]
    assert len(images) == 1 and _pixels(images[0].data).std() > 5
    assert capsys.readouterr().out == "omega = 1.0\n"


def test_figure_png_renders_once_without_a_second_layout_pass(monkeypatch):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(3, 2), layout="constrained")
    fig.subplots().plot([0, 1], [0, 1])
    draws = []
    original = Figure.draw

    def counting(self, renderer):
        draws.append(1)
        return original(self, renderer)

    monkeypatch.setattr(Figure, "draw", counting)
    png = vd.figure_png(fig)
    assert len(draws) == 1
    assert _pixels(png).shape == (200, 300)


@pytest.mark.parametrize("facecolor, mode", [("white", "RGB"), ((1.0, 1.0, 1.0, 0.0), "RGBA")])
def test_figure_png_drops_the_alpha_channel_only_of_an_opaque_figure(facecolor, mode):
    import io

    from matplotlib.figure import Figure
    from PIL import Image as PILImage

    fig = Figure(figsize=(2.0, 1.5), facecolor=facecolor)
    fig.subplots().plot([0, 1], [1, 0])
    image = PILImage.open(io.BytesIO(vd.figure_png(fig)))
    assert image.mode == mode
    # the same pixels as the canvas drew
    drawn = np.asarray(fig.canvas.buffer_rgba())
    assert np.array_equal(np.asarray(image.convert("RGBA")), drawn)


def test_encode_png_round_trips_rgb_and_rgba_and_refuses_other_arrays():
    import io

    from PIL import Image as PILImage

    rng = np.random.default_rng(3)
    for channels, mode in ((3, "RGB"), (4, "RGBA")):
        pixels = rng.integers(0, 256, size=(7, 5, channels), dtype=np.uint8)
        image = PILImage.open(io.BytesIO(vd.encode_png(pixels)))
        assert image.mode == mode and image.size == (5, 7)
        assert np.array_equal(np.asarray(image), pixels)
    for bad in (np.zeros((4, 4, 3)), np.zeros((4, 4), np.uint8), np.zeros((4, 4, 2), np.uint8)):
        with pytest.raises(ValueError, match="pixels must be"):
            vd.encode_png(bad)


def test_encode_png_of_a_plot_is_about_as_small_as_a_filtering_encoders():
    import io

    from matplotlib.figure import Figure
    from PIL import Image as PILImage

    fig = Figure(figsize=(6.0, 3.0))
    fig.subplots().plot(np.linspace(0, 10, 2000), np.sin(np.linspace(0, 10, 2000) ** 1.5))
    png = vd.figure_png(fig)
    rgb = np.asarray(fig.canvas.buffer_rgba())[..., :3]
    filtered = io.BytesIO()
    PILImage.fromarray(np.ascontiguousarray(rgb)).save(filtered, format="png", compress_level=1)
    # unfiltered rows cost a little size (kB), not a multiple
    assert len(png) < 1.5 * len(filtered.getvalue())


def test_slider_labels_formats_and_continuous_update(live, shown):
    def func(a=0.0059478868928860805, n=3, phi=0.0, mode="x"):
        return "ok"

    vd.interact(func, continuous_update=True,
                a=vd.Slider(0.001, 0.1, 0.01, "s (m/s)", ".2g", log=True),
                n=vd.Slider(1, 10, 1, "N"), phi=vd.Slider(-10.0, 20.0, 0.5, "φ (deg)"),
                mode=vd.Choice(["x", "y"], "mode"))
    a, n, phi, mode = _live_box(shown).children[:4]
    assert isinstance(a, ipywidgets.FloatLogSlider) and a.value == func.__defaults__[0]
    assert a.description == "s (m/s)" and a.readout_format == ".2g"
    assert isinstance(n, ipywidgets.IntSlider) and n.continuous_update
    # 0 is not a position of this slider in the browser's arithmetic (it would show
    # 1.8e-15 and send it back): such a slider updates on release only
    assert vd._nouislider_snap(0.0, -10.0, 20.0, 0.5) != 0.0
    assert phi.description == "φ (deg)" and not phi.continuous_update
    assert not a.continuous_update  # log sliders are never exact
    assert isinstance(mode, ipywidgets.Dropdown) and mode.description == "mode"


def test_a_default_off_the_slider_grid_is_refused(live, shown):
    def func(x=0.0059478868928860805):
        return "ok"

    with pytest.raises(ValueError, match="would show 0.0060 for the default 0.0059"):
        vd.interact(func, x=vd.Slider(0.001, 0.1, 0.0005, "x", ".4f"))
    with pytest.raises(ValueError, match="outside the slider's range"):
        vd.interact(func, x=vd.Slider(0.01, 0.1, 0.01))


@pytest.mark.parametrize("low, high, step", [(0.0, 1.0, 0.1), (0.005, 0.05, 0.001),
                                             (-10.0, 20.0, 0.5), (0.25, 4.0, 0.25)])
def test_nouislider_snap_keeps_grid_points_in_range_and_near(low, high, step):
    for k in range(int(round((high - low) / step)) + 1):
        value = low + k * step
        snapped = vd._nouislider_snap(value, low, high, step)
        assert low <= snapped <= high and snapped == pytest.approx(value, abs=1e-9)
    assert vd._nouislider_snap(low, low, high, step) == low
    assert vd._nouislider_snap(high, low, high, step) == high


def test_slider_spec_is_checked():
    with pytest.raises(ValueError, match="'x': step must be > 0"):
        vd.default_values(lambda x=1.0: x, {"x": vd.Slider(0.0, 2.0, 0.0)})
    with pytest.raises(ValueError, match="'x': low must be < high"):
        vd.default_values(lambda x=1.0: x, {"x": vd.Slider(2.0, 1.0, 0.1)})
    with pytest.raises(ValueError, match="log slider needs low > 0"):
        vd.default_values(lambda x=1.0: x, {"x": vd.Slider(0.0, 2.0, 0.1, log=True)})
    with pytest.raises(TypeError, match="'x': step must be a finite number"):
        vd.default_values(lambda x=1.0: x, {"x": vd.Slider(0.0, 2.0, "0.1")})


def test_live_and_static_call_func_with_the_same_values(monkeypatch, shown):
    calls = []

    def record(omega=1.25, mode="a"):
        calls.append({"omega": omega, "mode": mode})

    monkeypatch.delenv(vd.BOOK_BUILD_ENV, raising=False)
    vd.interact(record, omega=(0.5, 3.0, 0.25), mode=["a", "b"])
    monkeypatch.setenv(vd.BOOK_BUILD_ENV, "1")
    vd.interact(record, omega=(0.5, 3.0, 0.25), mode=["a", "b"])
    assert calls == [{"omega": 1.25, "mode": "a"}] * 2


def test_use_book_style_sets_the_rcparams():
    with matplotlib.rc_context():
        vd.use_book_style()
        for key, value in vd.BOOK_STYLE.items():
            got = matplotlib.rcParams[key]
            assert (list(got) if isinstance(got, (list, tuple)) else got) == (
                list(value) if isinstance(value, tuple) else value), key


def _animation(n_frames, size=(3, 2), dpi=50):
    fig, ax = plt.subplots(figsize=size, dpi=dpi)
    rng = np.random.default_rng(0)
    image = ax.imshow(rng.random((40, 40)))

    def update(i):
        # noise so PNG frames do not compress to nothing
        image.set_data(rng.random((40, 40)))
        return (image,)

    return fig, FuncAnimation(fig, update, frames=n_frames)


def test_animation_html_is_self_contained_and_closes_the_figure():
    fig, anim = _animation(4)
    html = vd.animation_html(anim)
    assert isinstance(html, HTML)
    assert not plt.fignum_exists(fig.number)
    assert html.data.count("data:image/png;base64,") == 4
    assert "http://" not in html.data and "https://" not in html.data
    assert 'class="fa' not in html.data
    assert vd._decode_first_frame(html.data)[:8] == b"\x89PNG\r\n\x1a\n"


def test_animation_html_refuses_to_truncate():
    """matplotlib would keep the first frames and drop the rest with a log line."""
    _, anim = _animation(30)
    with pytest.raises(ValueError, match="more than the 0.02 MB allowed"):
        vd.animation_html(anim, max_mb=0.02)


def test_animation_html_limit_defaults_to_rcparams():
    _, anim = _animation(30)
    with matplotlib.rc_context({"animation.embed_limit": 0.02}):
        with pytest.raises(ValueError, match="allowed"):
            vd.animation_html(anim)


def test_animation_html_keeps_every_frame_under_a_raised_limit():
    _, anim = _animation(30)
    with matplotlib.rc_context({"animation.embed_limit": 0.02}):
        html = vd.animation_html(anim, max_mb=5)
    assert html.data.count("data:image/png;base64,") == 30


def test_embedded_frame_bytes_counts_what_matplotlib_counts(tmp_path):
    from matplotlib.animation import HTMLWriter

    _, anim = _animation(3)
    writer = HTMLWriter(embed_frames=True)
    page = tmp_path / "anim.html"
    anim.save(page, writer=writer)
    assert writer._total_bytes > 0
    assert vd._embedded_frame_bytes(page.read_text()) == writer._total_bytes
