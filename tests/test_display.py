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


def test_live_mode_returns_a_working_interactive(live, shown, capsys):
    assert vd.interact(draw_sine, omega=(0.5, 3.0, 0.1)) is None
    assert len(shown) == 1
    box = shown[0]
    assert isinstance(box, ipywidgets.interactive)
    slider = box.children[0]
    assert isinstance(slider, ipywidgets.FloatSlider) and slider.value == 1.0
    slider.value = 2.0  # what moving the slider does
    # only the named controls: damped keeps its default and gets no checkbox
    assert box.kwargs == {"omega": 2.0}
    assert sum(isinstance(c, ipywidgets.ValueWidget) for c in box.children) == 1
    # func ran at creation and again on the change; its text was printed
    printed = capsys.readouterr().out
    assert draw_sine(1.0) in printed and draw_sine(2.0) in printed
    assert box.result is None  # so ipywidgets does not display a repr as well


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
