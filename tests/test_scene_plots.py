"""The scenes' live views: sliders that start on their grid, figures drawn once and updated."""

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


def test_layout_is_solved_again_only_when_the_tick_labels_change():
    view = ukp_plots.ReplayView()
    view()
    vd.figure_png(view.figure)
    positions = [ax.get_position().bounds for ax in view.figure.axes]
    assert view.figure.get_layout_engine() is not None
    view(force_ratio=0.55)  # same ranges of the axes: the layout is kept
    if view.figure.get_layout_engine().__class__.__name__ == "PlaceHolderLayoutEngine":
        vd.figure_png(view.figure)
        assert [ax.get_position().bounds for ax in view.figure.axes] == positions
    view(elements=1, periods=20)  # other ranges: laid out again
    assert type(view.figure.get_layout_engine()).__name__ == "ConstrainedLayoutEngine"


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
