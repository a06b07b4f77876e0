"""Notebook display helpers that work both live and in the static HTML book.

In a live Jupyter kernel :func:`interact` builds labelled sliders (:class:`Slider`,
:class:`Choice`) with ``ipywidgets``; each change runs the function once and replaces the
widget's own ``Output`` with the fully drawn figure (PNG, rendered once) and its text
(:class:`LiveControls`). A *view* object that keeps its figure and updates it in place is
drawn once and reused, so a slider move costs the simulation and one render.
When the book is built (environment variable ``VIBROCONTACT_BOOK_BUILD`` set to
a true value by ``tools/build-book.sh``) there is no kernel behind the page, so
a widget would be an empty box: :func:`interact` then calls the function once at
its default values and shows the figure and text it produced, and no widget
object is ever created (so no widget state and no widget JavaScript reach the
page). This is the pattern of the clawpack *Riemann problems* book.

:func:`animation_html` embeds a ``FuncAnimation`` as self-contained JavaScript
(``to_jshtml``: PNG frames, no ffmpeg, no CDN) and refuses, loudly, an
animation larger than the embed limit instead of dropping frames silently.

:func:`use_book_style` sets one matplotlib style for every chapter.
"""

from __future__ import annotations

import base64
import inspect
import math
import re
import struct
import zlib
from collections.abc import Callable, Mapping, Sequence
from numbers import Real
from typing import Any, NamedTuple

import matplotlib
import numpy as np

from ._paths import BOOK_BUILD_ENV, building_book

__all__ = [
    "BOOK_BUILD_ENV",
    "BOOK_STYLE",
    "Choice",
    "LiveControls",
    "Slider",
    "animation_html",
    "building_book",
    "default_values",
    "encode_png",
    "figure_png",
    "interact",
    "relayout_if_needed",
    "use_book_style",
]

#: Environment variable that marks a static book build.

#: matplotlib rcParams applied by :func:`use_book_style`.
BOOK_STYLE: dict[str, Any] = {
    "figure.figsize": (6.4, 4.0),
    "figure.dpi": 100,
    "savefig.dpi": 100,
    "figure.constrained_layout.use": True,
    "font.size": 11,
    "axes.titlesize": 12,
    "axes.labelsize": 11,
    "legend.fontsize": 10,
    "xtick.labelsize": 10,
    "ytick.labelsize": 10,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "grid.linestyle": "-",
    "axes.spines.top": False,
    "axes.spines.right": False,
    "lines.linewidth": 1.6,
    "legend.frameon": False,
    "image.cmap": "viridis",
    "animation.html": "jshtml",
}


def use_book_style() -> None:
    """Apply :data:`BOOK_STYLE` to matplotlib's rcParams (idempotent).

    pyplot is imported first so that the notebook's inline backend, which sets
    some rcParams of its own when it is activated, cannot undo the style later.
    """
    import matplotlib.pyplot  # noqa: F401  (activates the backend first)

    matplotlib.rcParams.update(BOOK_STYLE)


def display(obj: Any) -> None:
    """IPython's ``display`` (imported late: IPython comes with the book extras)."""
    from IPython.display import display as ipython_display

    ipython_display(obj)


# ---------------------------------------------------------------- controls


class Slider(NamedTuple):
    """A slider control of :func:`interact`: range, step, a label and a readout format.

    ``low`` and ``high`` are values of the parameter (also for ``log=True``); ``step`` is in
    the parameter's units, or in decades (powers of ten) when ``log`` is true. ``label`` is
    what the reader sees beside the slider: the symbol with its unit (HTML allowed, e.g.
    ``"k<sub>f</sub>F<sub>N</sub>"``); empty: the parameter's name. ``readout_format`` is a
    Python/d3 format such as ``".4f"`` or ``".3g"``; ``None``: as many decimals as the step
    has (``".3g"`` for a log slider). The readout must show the value the callback gets, so
    :func:`interact` refuses a default that the slider would display as another number.

    Integer ``low``, ``high`` and ``step`` (and no ``log``) give an integer slider. Being a
    tuple, ``spec[0]``, ``spec[1]`` and ``spec[:2]`` are the two ends of the range.
    """

    low: float
    high: float
    step: float
    label: str = ""
    readout_format: str | None = None
    log: bool = False


class Choice(list):
    """A dropdown control of :func:`interact`: a list of options with a label.

    ``Choice(["mass", "stiffness"], label="C ∝")``; it is a list, so ``spec[0]`` and
    ``spec[-1]`` are the first and the last option.
    """

    def __init__(self, options, label: str = ""):
        super().__init__(options)
        if not self:
            raise ValueError("Choice needs at least one option")
        self.label = label


def _is_int_slider(spec: Slider) -> bool:
    return not spec.log and all(
        isinstance(x, int) and not isinstance(x, bool) for x in spec[:3])


def _check_slider(name: str, spec: Slider) -> None:
    for field in ("low", "high", "step"):
        x = getattr(spec, field)
        if isinstance(x, bool) or not isinstance(x, Real) or not math.isfinite(x):
            raise TypeError(f"control {name!r}: {field} must be a finite number, got {x!r}")
    if not spec.low < spec.high:
        raise ValueError(f"control {name!r}: low must be < high, got {spec.low!r}, {spec.high!r}")
    if not spec.step > 0:
        raise ValueError(f"control {name!r}: step must be > 0, got {spec.step!r}")
    if spec.log and not spec.low > 0:
        raise ValueError(f"control {name!r}: a log slider needs low > 0, got {spec.low!r}")


def _js_round(x: float) -> float:
    """JavaScript's ``Math.round`` (halves go up)."""
    return math.floor(x + 0.5)


def _nouislider_snap(value: float, low: float, high: float, step: float) -> float:
    """Where the front end's slider (noUiSlider 15, linear range) puts ``value``.

    The arithmetic of noUiSlider's ``toStepping``, ``getStep`` and ``fromStepping``, in the
    same order (JavaScript numbers are IEEE doubles, as Python floats are). The browser
    shows this number as the slider's position and readout as soon as the slider is drawn,
    and a slider with ``continuous_update`` sends it back to the kernel: a default that is
    not its own snap makes the scene run a second time at a slightly different value.
    """
    span = high - low
    pct = 100.0 if value >= high else (100 * ((value + abs(low)) if low < 0 else (value - low))
                                       / span) / (100 / 100)
    step_pct = (100 * step / span) / (100 / 100)
    if pct != 100:
        pct = _js_round(pct / step_pct) * step_pct
    pct = max(min(pct, 100.0), 0.0)
    if pct >= 100:
        return high
    return pct * (100 / 100) * span / 100 + low


def _shown_value(spec: Slider, value: float) -> float:
    """The value the front end's slider shows for ``value`` (see :func:`_nouislider_snap`)."""
    if _is_int_slider(spec):
        return _js_round(_nouislider_snap(value, spec.low, spec.high, spec.step))
    if spec.log:  # FloatLogSlider: the handle moves on the exponent
        lo, hi = math.log10(spec.low), math.log10(spec.high)
        exponent = min(max(math.log(value) / math.log(10), lo), hi)
        return 10.0 ** _nouislider_snap(exponent, lo, hi, spec.step)
    return _nouislider_snap(value, spec.low, spec.high, spec.step)


def _step_decimals(step: float) -> int:
    text = f"{step:.10f}".rstrip("0")
    return len(text.split(".")[1]) if "." in text else 0


def readout_format(spec: Slider) -> str:
    """The readout format of a :class:`Slider` (its own, or one derived from the step)."""
    if spec.readout_format:
        return spec.readout_format
    if _is_int_slider(spec):
        return "d"
    return ".3g" if spec.log else f".{_step_decimals(spec.step)}f"


def slider_problem(name: str, spec: Slider, value: Any) -> str | None:
    """Why ``value`` cannot be the start of the slider ``spec``, or ``None`` if it can.

    It can when it lies in the range and the front end would show it as the same number
    (formatted with the readout format) that the callback receives.
    """
    if isinstance(value, bool) or not isinstance(value, Real):
        return f"control {name!r}: the default {value!r} is not a number"
    if not spec.low <= value <= spec.high:
        return (f"control {name!r}: the default {value!r} lies outside the slider's range "
                f"[{spec.low!r}, {spec.high!r}]")
    fmt = readout_format(spec)
    shown = _shown_value(spec, value)
    if format(shown, fmt) != format(value, fmt):
        return (f"control {name!r}: the slider would show {format(shown, fmt)} for the default "
                f"{format(value, fmt)} (not on its grid of step {spec.step!r}); choose a grid "
                "through the default or a coarser readout_format")
    return None


# ---------------------------------------------------------------- interact


def _slider_default(low: Real, high: Real, step: Real | None = None) -> Real:
    """Initial value of an ipywidgets slider built from ``(low, high[, step])``.

    Mirrors ``ipywidgets.widgets.interaction._get_min_max_value``: the middle of
    the range (integer division for integer ranges), snapped down onto the step.
    """
    diff = high - low
    value = low + diff / 2
    if not isinstance(value, type(diff)):
        value = low + diff // 2
    if step is not None:
        value = low + int((value - low) / step) * step
    return value


def _abbreviation_default(name: str, abbrev: Any) -> Any:
    """Initial value of the control that ipywidgets would build from ``abbrev``."""
    if isinstance(abbrev, Slider):
        _check_slider(name, abbrev)
        if abbrev.log:
            return abbrev.low
        return _slider_default(abbrev.low, abbrev.high, abbrev.step)
    try:  # widgets passed explicitly (only possible when ipywidgets is installed)
        import ipywidgets

        if isinstance(abbrev, ipywidgets.fixed):
            return abbrev.value
        if isinstance(abbrev, ipywidgets.ValueWidget):
            return abbrev.value
    except ImportError:  # pragma: no cover - ipywidgets is a book dependency
        pass
    if isinstance(abbrev, tuple):
        if len(abbrev) in (2, 3) and all(
            isinstance(x, Real) and not isinstance(x, bool) for x in abbrev
        ):
            if len(abbrev) == 3 and abbrev[2] <= 0:
                raise ValueError(f"control {name!r}: step must be > 0, got {abbrev[2]!r}")
            return _slider_default(*abbrev)
        return abbrev[0] if abbrev else None
    if isinstance(abbrev, (str, bool, Real)):
        return abbrev
    if isinstance(abbrev, Mapping):
        return next(iter(abbrev.values()))
    if isinstance(abbrev, Sequence):
        first = abbrev[0]
        # ipywidgets Dropdown options may be (label, value) pairs
        if isinstance(first, tuple) and len(first) == 2 and isinstance(first[0], str):
            return first[1]
        return first
    raise TypeError(
        f"control {name!r}: cannot build a control from {abbrev!r}; use a Slider, a Choice, "
        "(min, max[, step]), a list or dict of options, a bool, a str, a number "
        "or an ipywidgets widget"
    )


def default_values(func: Callable, controls: Mapping[str, Any]) -> dict[str, Any]:
    """Values at which the controls of ``interact(func, **controls)`` start.

    The rules are those of ``ipywidgets.interact``: a default in ``func``'s
    signature wins if given; else a slider ``(min, max[, step])`` starts in the
    middle of its range (on a step), a list or dict at its first option, a
    bool/str/number at itself. Parameters of ``func`` with a default and no
    control keep their default.
    """
    signature = inspect.signature(func)
    unknown = set(controls) - set(signature.parameters)
    accepts_kwargs = any(
        p.kind is inspect.Parameter.VAR_KEYWORD for p in signature.parameters.values()
    )
    if unknown and not accepts_kwargs:
        raise TypeError(
            f"controls {sorted(unknown)} are not parameters of "
            f"{getattr(func, '__name__', type(func).__name__)}{signature}"
        )
    values = {}
    for name, abbrev in controls.items():
        parameter = signature.parameters.get(name)
        has_default = parameter is not None and parameter.default is not parameter.empty
        if has_default and not _is_widget_or_fixed(abbrev):
            if isinstance(abbrev, Slider):
                _check_slider(name, abbrev)
            values[name] = parameter.default
        else:
            values[name] = _abbreviation_default(name, abbrev)
    return values


def _is_widget_or_fixed(abbrev: Any) -> bool:
    try:
        import ipywidgets
    except ImportError:  # pragma: no cover
        return False
    return isinstance(abbrev, (ipywidgets.fixed, ipywidgets.ValueWidget))


def _show_result(result: Any) -> None:
    """Text goes to stdout (so nbval can compare it); anything else is displayed."""
    if result is None:
        return
    if isinstance(result, str):
        print(result)
    else:
        display(result)


def figure_png(fig) -> bytes:
    """The figure as PNG bytes, drawn and rendered once.

    ``fig.savefig`` draws a figure that has a layout engine twice (once to lay it out, once
    to render; ``bbox_inches="tight"`` adds a third pass to measure), so this draws the
    figure once on its Agg canvas (which runs the layout engine in the same pass) and
    encodes the pixels (:func:`encode_png`: RGB if the figure is opaque, else RGBA). A
    figure without an Agg canvas (one made with ``matplotlib.figure.Figure``) gets one.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = fig.canvas if isinstance(fig.canvas, FigureCanvasAgg) else FigureCanvasAgg(fig)
    canvas.draw()
    rgba = np.asarray(canvas.buffer_rgba())
    # an opaque figure (the usual case) loses nothing without its alpha channel, and a
    # quarter fewer bytes to compress
    return encode_png(rgba[..., :3] if rgba[..., 3].min() == 255 else rgba)


#: zlib level of :func:`encode_png` (1: fast; line plots compress well at any level).
PNG_COMPRESS_LEVEL = 1


def _png_chunk(kind: bytes, data: bytes) -> bytes:
    return (struct.pack(">I", len(data)) + kind + data
            + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))


def encode_png(pixels) -> bytes:
    """PNG bytes of ``pixels``, an ``(height, width, 3 or 4)`` array of 8-bit RGB(A).

    Every row is stored unfiltered (PNG filter type 0) and the whole compressed at zlib level
    :data:`PNG_COMPRESS_LEVEL`. A general encoder (Pillow's) tries the five PNG filters on
    every row and keeps the best, which costs about three times the rest of the encoding;
    on a plot (flat colours, thin lines) the unfiltered rows compress to about the same size
    (within ~15 %), so a live view's move saves several ms per image for a few kB more.
    """
    pixels = np.asarray(pixels)
    if pixels.dtype != np.uint8 or pixels.ndim != 3 or pixels.shape[2] not in (3, 4):
        raise ValueError("pixels must be an (height, width, 3 or 4) array of uint8, got "
                         f"{pixels.dtype} of shape {pixels.shape}")
    height, width, channels = pixels.shape
    rows = np.empty((height, 1 + width * channels), np.uint8)
    rows[:, 0] = 0  # filter type 0
    target = rows[:, 1:]
    target.shape = (height, width, channels)  # a view (no copy), or an error
    for channel in range(channels):
        # one copy per channel, also of a strided array (RGB out of the RGBA buffer): numpy
        # copies a whole (height, width, 3) block pixel by pixel, three bytes at a time,
        # about eight times slower (4 ms for 800 x 460)
        target[..., channel] = pixels[..., channel]
    header = struct.pack(">IIBBBBB", width, height, 8, 2 if channels == 3 else 6, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + _png_chunk(b"IHDR", header)
            + _png_chunk(b"IDAT", zlib.compress(rows, PNG_COMPRESS_LEVEL))
            + _png_chunk(b"IEND", b""))


def layout_signature(fig) -> tuple:
    """What a data update can change of ``fig``'s constrained layout.

    Per axes: the length (characters) of its longest y tick label, which sets the left
    margin, and its title. A view that moves data in place compares this before each render
    and lays the figure out again only when it changed (:func:`relayout_if_needed`); the
    layout solve is about a third of a draw.
    """
    key = []
    for ax in fig.axes:
        axis = ax.yaxis
        locs = [x for x in axis.get_majorticklocs()
                if min(ax.get_ylim()) <= x <= max(ax.get_ylim())]
        labels = axis.get_major_formatter().format_ticks(locs) if locs else []
        key.append((max((len(t) for t in labels), default=0), ax.get_title()))
    return tuple(key)


def relayout_if_needed(fig, previous: tuple | None) -> tuple:
    """Turn ``fig``'s constrained layout on for its next draw only if it would change.

    ``previous`` is the signature returned last time (``None`` at first). Returns the
    current :func:`layout_signature`, to pass next time. In between, the axes keep the
    positions of the last layout.
    """
    signature = layout_signature(fig)
    fig.set_layout_engine("constrained" if signature != previous else "none")
    return signature


def _view_figure(func: Callable):
    """The figure a view object draws into (``func.figure``), or ``None`` for a function."""
    from matplotlib.figure import Figure

    figure = getattr(func, "figure", None)
    return figure if isinstance(figure, Figure) else None


def _call_and_render(func: Callable, values: Mapping[str, Any]) -> tuple[Any, list[bytes]]:
    """Call ``func(**values)`` and render what it drew: ``(result, [PNG bytes, ...])``.

    A view (an object with a ``figure`` attribute, see :func:`interact`) updates its own
    figure, which is rendered once. A plain function draws new pyplot figures: each is
    rendered once and closed, so the inline backend never shows it a second time.
    """
    import matplotlib.pyplot as plt

    figure = _view_figure(func)
    if figure is not None:
        result = func(**values)
        return result, [figure_png(figure)]
    before = set(plt.get_fignums())
    try:
        result = func(**values)
    finally:
        new = [n for n in plt.get_fignums() if n not in before]
        images = []
        for number in new:
            fig = plt.figure(number)
            try:
                images.append(figure_png(fig))
            finally:
                plt.close(fig)
    return result, images


def _render_static(func: Callable, values: Mapping[str, Any]) -> list[Any]:
    """Call ``func(**values)``; display its text and its figures as PNG.

    Returns what was shown (strings and ``IPython.display.Image`` objects), in
    order, so tests can inspect it.
    """
    from IPython.display import Image

    result, pngs = _call_and_render(func, values)
    shown: list[Any] = []
    if result is not None:
        shown.append(result)
        _show_result(result)
    for png in pngs:
        image = Image(data=png, format="png")
        display(image)
        shown.append(image)
    return shown


def _format_values(values: Mapping[str, Any]) -> str:
    def fmt(v):
        if isinstance(v, float):
            return f"{v:.4g}"
        return repr(v) if isinstance(v, str) else str(v)

    return ", ".join(f"`{k}` = {fmt(v)}" for k, v in values.items())


def _plain(label: str) -> str:
    return re.sub(r"<[^>]+>", "", label)


def _build_control(name: str, abbrev: Any, value: Any, continuous_update: bool):
    """The ipywidgets control for one parameter, starting at ``value``."""
    import ipywidgets

    if _is_widget_or_fixed(abbrev):
        return abbrev
    common = dict(description_allow_html=True)
    if isinstance(abbrev, Slider):
        problem = slider_problem(name, abbrev, value)
        if problem:
            raise ValueError(problem)
        # a slider sends its drawn position back when it updates continuously: only where
        # that is the default itself, or the scene would run twice on load
        continuous = continuous_update and _shown_value(abbrev, value) == value
        label = abbrev.label or name
        options = dict(description=label, readout_format=readout_format(abbrev),
                       continuous_update=continuous, **common)
        if _is_int_slider(abbrev):
            return ipywidgets.IntSlider(value=int(value), min=abbrev.low, max=abbrev.high,
                                        step=abbrev.step, **options)
        if abbrev.log:
            return ipywidgets.FloatLogSlider(value=value, base=10.0,
                                             min=math.log10(abbrev.low),
                                             max=math.log10(abbrev.high), step=abbrev.step,
                                             **options)
        return ipywidgets.FloatSlider(value=value, min=abbrev.low, max=abbrev.high,
                                      step=abbrev.step, **options)
    if isinstance(abbrev, Choice):
        return ipywidgets.Dropdown(options=list(abbrev), value=value,
                                   description=abbrev.label or name, **common)
    # a plain ipywidgets abbreviation
    widget = ipywidgets.interactive.widget_from_abbrev(abbrev, value)
    widget.description = name
    if isinstance(widget, ipywidgets.FloatSlider):  # continuous only if drawn where it is
        continuous_update = continuous_update and _nouislider_snap(
            widget.value, widget.min, widget.max, widget.step) == widget.value
    if hasattr(widget, "continuous_update"):
        widget.continuous_update = continuous_update
    return widget


def _output_records(result: Any, pngs: Sequence[bytes]) -> tuple[dict, ...]:
    """Jupyter output records (as in a notebook file) of the figures and the result."""
    records = [{"output_type": "display_data", "metadata": {},
                "data": {"image/png": base64.b64encode(png).decode("ascii"),
                         "text/plain": "<figure>"}} for png in pngs]
    if isinstance(result, str):
        records.append({"output_type": "stream", "name": "stdout", "text": result + "\n"})
    elif result is not None:
        try:
            from IPython import get_ipython

            data, metadata = get_ipython().display_formatter.format(result)
        except AttributeError:  # no IPython shell (a plain interpreter, a test)
            data, metadata = {"text/plain": repr(result)}, {}
        records.append({"output_type": "display_data", "data": data, "metadata": metadata})
    return tuple(records)


class LiveControls:
    """The live widget of :func:`interact`: the controls and one ``ipywidgets.Output``.

    Each change of a control calls ``func`` once with the current values and replaces the
    output's content in one message: the figure as PNG (rendered once, after it is fully
    drawn) and the text. ``box`` is the widget displayed; ``calls`` counts the calls.
    """

    def __init__(self, func: Callable, controls: Mapping[str, Any],
                 values: Mapping[str, Any], continuous_update: bool):
        import ipywidgets

        self.func = func
        self.controls = {name: _build_control(name, abbrev, values[name], continuous_update)
                         for name, abbrev in controls.items()}
        self.output = ipywidgets.Output()
        labelled = [w for w in self.controls.values()
                    if isinstance(w, ipywidgets.DOMWidget) and hasattr(w, "description")]
        width = max([len(_plain(w.description)) for w in labelled] or [0])
        for widget in labelled:
                # room for the whole label: the default width cuts long labels off
                widget.style.description_width = f"{0.62 * width + 1:.1f}em"
                widget.layout.width = f"{0.62 * width + 26:.1f}em"
        shown = [w for w in self.controls.values() if isinstance(w, ipywidgets.Widget)]
        self.box = ipywidgets.VBox([*shown, self.output])
        self.box.add_class("widget-interact")
        self.calls = 0
        self.update()  # the one draw on load
        for widget in shown:
            if isinstance(widget, ipywidgets.ValueWidget):
                widget.observe(self.update, names="value")

    def values(self) -> dict[str, Any]:
        return {name: w.value for name, w in self.controls.items()}

    def update(self, change=None) -> None:
        """Run ``func`` at the controls' values and show its figure and text."""
        self.calls += 1
        try:
            result, pngs = _call_and_render(self.func, self.values())
            records = _output_records(result, pngs)
        except Exception:  # noqa: BLE001 - a widget shows the error and stays usable
            import traceback

            records = ({"output_type": "stream", "name": "stderr",
                        "text": traceback.format_exc()},)
        self.output.outputs = records


def interact(
    func: Callable,
    *,
    static: Mapping[str, Any] | Sequence[Mapping[str, Any]] | None = None,
    note: bool = True,
    continuous_update: bool = False,
    **controls: Any,
):
    """Show ``func`` with controls: live sliders in Jupyter, a snapshot in the book.

    Parameters
    ----------
    func
        Called as ``func(**values)``; it may return text (printed) or any displayable
        object. Either a plain function that draws new matplotlib figures (each is
        rendered to PNG once and closed), or a *view*: an object with a ``figure``
        attribute (a ``matplotlib.figure.Figure``) that ``func(**values)`` updates in
        place, which is rendered once per call (drawn once, reused: fast).
    static
        What the static book shows. ``None``: one call at the default values
        (see :func:`default_values`). A mapping: those values override the
        defaults. A sequence of mappings: one snapshot per mapping, in order.
    note
        In the static book, precede the output with a one-line note saying
        that the controls are live in Jupyter and which values are shown.
    continuous_update
        ``False`` (default): the scene runs when the slider is released, once per move.
        ``True``: also while it is dragged (for fast functions); only sliders whose
        default is exactly a slider position get it, so that drawing the slider in the
        browser never sends a changed value back and runs ``func`` again on load.
    **controls
        :class:`Slider` (range, step, label with unit, readout format, log scale),
        :class:`Choice` (a labelled dropdown), or ``ipywidgets.interact`` abbreviations:
        ``(min, max[, step])``, a list or dict for a dropdown, a bool for a checkbox, a
        widget, or ``ipywidgets.fixed(value)``. Only these parameters get a control; the
        others keep their defaults.

    Returns
    -------
    None. Everything is displayed, as by ``ipywidgets.interact``.

    Notes
    -----
    The mode is chosen by :func:`building_book`, i.e. the environment variable
    ``VIBROCONTACT_BOOK_BUILD``; without it a kernel shows live widgets
    (:class:`LiveControls`): ``func`` runs once on load, then once per change, and each
    call replaces the widget's own output with the fully drawn figure and the text.
    The book shows PNG snapshots and creates no widget (no widget state in the pages).
    """
    defaults = default_values(func, controls)
    if building_book():
        from IPython.display import Markdown

        if static is None:
            snapshots = [defaults]
        elif isinstance(static, Mapping):
            snapshots = [{**defaults, **static}]
        else:
            snapshots = [{**defaults, **dict(s)} for s in static]
        for values in snapshots:
            unknown = set(values) - set(defaults)
            if unknown:
                raise TypeError(f"static values for unknown controls: {sorted(unknown)}")
            if note:
                display(
                    Markdown(
                        "*Static view of an interactive figure, at "
                        f"{_format_values(values)}; run the notebook to move the controls.*"
                    )
                )
            _render_static(func, values)
        return None

    live = LiveControls(func, controls, defaults, continuous_update)
    display(live.box)
    return None


# ---------------------------------------------------------------- animation


def animation_html(anim, *, max_mb: float | None = None, fps: float | None = None,
                   default_mode: str = "once"):
    """Embed a matplotlib animation as self-contained JavaScript, never truncated.

    Parameters
    ----------
    anim
        A ``matplotlib.animation.Animation`` (e.g. ``FuncAnimation``). Its
        figure is closed first, so no stray static frame appears below it.
    max_mb
        Largest allowed size of the embedded frames in MB (2**20 bytes).
        Default: ``matplotlib.rcParams['animation.embed_limit']`` (20 MB).
    fps, default_mode
        Passed to ``anim.to_jshtml`` (``default_mode``: ``"once"``, ``"loop"``
        or ``"reflect"``).

    Returns
    -------
    IPython.display.HTML
        Displays as the animation with its player controls.

    Raises
    ------
    ValueError
        If the frames exceed ``max_mb``. matplotlib itself would drop the
        remaining frames and only log a warning; reduce the number of frames,
        the figure size or dpi, or raise ``max_mb`` deliberately.
    """
    import matplotlib.pyplot as plt
    from IPython.display import HTML

    limit_mb = float(matplotlib.rcParams["animation.embed_limit"] if max_mb is None else max_mb)
    if not limit_mb > 0:
        raise ValueError(f"max_mb must be positive, got {limit_mb!r}")
    fig = getattr(anim, "_fig", None)
    if fig is not None:
        plt.close(fig)
    limit_bytes = limit_mb * 1024 * 1024
    # matplotlib drops frames only once the base64 frames reach its limit; give
    # it a little more than ours so truncation always shows up as "too big".
    with matplotlib.rc_context({"animation.embed_limit": limit_mb * 1.01 + 0.01}):
        html = anim.to_jshtml(fps=fps, default_mode=default_mode)
    frames_bytes = _embedded_frame_bytes(html)
    if frames_bytes > limit_bytes:
        raise ValueError(
            f"animation frames take {frames_bytes / 2**20:.1f} MB, more than the "
            f"{limit_mb:g} MB allowed (max_mb / rcParams['animation.embed_limit']); "
            "use fewer frames, a smaller figure or dpi, or raise max_mb on purpose"
        )
    if html.count("data:image/") == 0:
        raise ValueError("the animation has no frames (empty frames= or save_count=0?)")
    return HTML(_without_cdn_icons(html))


#: to_jshtml's Font Awesome 4 button icons, as plain Unicode (the icon font
#: would come from a CDN, which the offline book and an offline Jupyter lack).
_BUTTON_GLYPHS = {
    "fa fa-minus": "\u2212",
    "fa fa-fast-backward": "|\u25c0\u25c0",
    "fa fa-step-backward": "|\u25c0",
    "fa fa-play fa-flip-horizontal": "\u25c0",
    "fa fa-pause": "\u2016",
    "fa fa-play": "\u25b6",
    "fa fa-step-forward": "\u25b6|",
    "fa fa-fast-forward": "\u25b6\u25b6|",
    "fa fa-plus": "+",
}

_CDN_STYLESHEET = re.compile(r'<link\s+rel="stylesheet"\s+href="https?://[^"]*"\s*/?>')


def _without_cdn_icons(html: str) -> str:
    """Drop to_jshtml's CDN stylesheet link and put Unicode glyphs on its buttons."""
    html = _CDN_STYLESHEET.sub("", html)
    for css_class, glyph in _BUTTON_GLYPHS.items():
        html = html.replace(f'<i class="{css_class}"></i>', f"<span>{glyph}</span>")
    return html


def _embedded_frame_bytes(html: str) -> int:
    """Size of the base64 frame data in a ``to_jshtml`` page (as matplotlib counts it)."""
    total = 0
    marker = "base64,"
    start = html.find(marker)
    while start != -1:
        start += len(marker)
        end = html.find('"', start)
        # base64 line breaks are written as backslash-newline; matplotlib counts
        # only the newline
        total += end - start - html.count("\\\n", start, end)
        start = html.find(marker, end)
    return total


def _decode_first_frame(html: str) -> bytes:
    """First embedded frame of a ``to_jshtml`` page (for tests)."""
    marker = "base64,"
    start = html.index(marker) + len(marker)
    end = html.index('"', start)
    return base64.b64decode(html[start:end].replace("\\n", ""))


# ------------------------------------------------------------------ chapter tables and figures
# Small formatters the chapters call in one line: results in, Markdown text or a figure out.


def kernel_compilations() -> dict[str, int]:
    """How many kernel specialisations this process compiled (``"compiled"``) and loaded
    from numba's on-disk cache (``"loaded"``) so far, over the compiled functions of
    :mod:`vibrocontact._kernel` and :mod:`vibrocontact.contact_lcp`."""
    from . import _kernel, contact_lcp

    out = {"compiled": 0, "loaded": 0}
    for module in (_kernel, contact_lcp):
        for obj in vars(module).values():
            stats = getattr(obj, "stats", None)
            if stats is not None and hasattr(stats, "cache_misses"):
                out["compiled"] += sum(stats.cache_misses.values())
                out["loaded"] += sum(stats.cache_hits.values())
    return out


def first_call_note(seconds: float, counts: Mapping[str, int]) -> str:
    """The sentence a chapter shows after its first :func:`~vibrocontact.integrate` call:
    its measured wall time ``seconds`` and what numba did (``counts`` from
    :func:`kernel_compilations`)."""
    what = (f"it compiled {counts['compiled']} kernel specialisation(s)"
            if counts["compiled"] else
            f"it loaded {counts['loaded']} compiled kernel(s) from numba's cache")
    return (f"**The first call compiles.** The solver's kernels are compiled by numba the "
            f"first time a fresh environment runs them (`benchmarks/cold_start.py` measures "
            f"how long that takes); the compiled code is cached on disk, and the README's "
            f"set-up (`tools/setup-venv.sh`, which runs `python -m vibrocontact.warmup`) "
            f"compiles it once, so that later runs start at once. In this build the call "
            f"above took {seconds:.2f} s: {what}.")


def case_label(name: str) -> str:
    """A verification case's name with its friction coefficients typeset."""
    return name.replace("k_s = k_f", "$k_s = k_f$").replace("k_s > k_f", "$k_s > k_f$")


def impacts_markdown(impacts: Sequence[Mapping], slide: Mapping) -> str:
    """Table of :func:`vibrocontact.studies.verification_runs.oblique_impacts` and the stop
    of the sliding case ``slide`` (an ``oblique_impact_case`` with gravity)."""
    rows = ["| $v_t$ | $v_n$ | $k_f$ | computed $v_t'$ | exact $v_t'$ |",
            "|---|---|---|---|---|"]
    rows += [f"| {c['v_t']:+.2f} | {c['v_n']:.2f} | {c['k_f']:.1f} | {c['v_after']:+.15f} "
             f"| {c['exact_v_after']:+.15f} |" for c in impacts]
    return ("\n".join(rows) + f"\n\nWith gravity: stop at $x$ = {slide['stop_position']:.6f}"
            f" (exact {slide['exact_stop_position']:.6f}).")


def bars_markdown(bars: Mapping) -> str:
    """Table of :func:`vibrocontact.studies.verification_runs.bar_impacts`."""
    rows = ["| elements | contact time ($2L/c = 2$) | rebound speed ($v_0 = 1$) |",
            "|---|---|---|"]
    rows += [f"| {n} | {d:.4f} | {r:.4f} |"
             for n, d, r in zip(bars["sizes"], bars["durations"], bars["rebounds"])]
    return ("\n".join(rows) + "\n\nThe rebound deficit $1 - v_r$ falls like "
            f"$h^{{{bars['deficit_order']:.2f}}}$ with the element length $h$.")


def event_orders_markdown(events: Mapping) -> str:
    """Table of :func:`vibrocontact.studies.paper_step.event_correction_orders`: the observed
    order of each case as printed and with the event corrections, and the ratio of their
    errors at the finest step."""
    rows = ["| case | order, as printed | order, with corrections "
            "| error ratio at the finest $\\Delta t$ |", "|---|---:|---:|---:|"]
    for name, (_, errors, order) in events["without"].items():
        _, errors_c, order_c = events["with"][name]
        rows.append(f"| {case_label(name)} | {order:.2f} | {order_c:.2f} "
                    f"| {errors[-1] / errors_c[-1]:.3g} |")
    return "\n".join(rows)


def event_instants_markdown(instants: Mapping) -> str:
    """Table of :func:`vibrocontact.studies.verification_runs.event_instants`: each located
    instant's observed order and its error at the finest step, then the breakaway's."""
    rows = ["| event | observed order | error at the finest $\\Delta t$ | finest $\\Delta t$ |",
            "|---|---:|---:|---:|"]
    for name, (dts, errors, order) in instants["curves"].items():
        rows.append(f"| {name} | {order:.2f} | {errors[-1]:.2e} | {dts[-1]:.2e} |")
    return ("\n".join(rows) + "\n\nThe breakaway under the rising push: largest error "
            f"{instants['breakaway']:.1e} over the same steps.")


def plot_event_convergence(events: Mapping, names: Sequence[str]):
    """Log-log error against the step for ``names``, as printed (squares, dashed) and with
    the event corrections (circles), with slopes 1 and 2 for reference."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.4))
    for colour, name in zip(("C0", "C1", "C2", "C3", "C4"), names):
        for key, style, text in (("with", "o-", "corrected"), ("without", "s--", "as printed")):
            dts, errs, order = events[key][name]
            ax.loglog(dts, errs, style, color=colour,
                      label=f"{name}, {text} ({order:.2f})")
    dts = np.asarray(events["with"][names[0]][0])
    for slope, scale in ((1, 1.5e-1), (2, 3e-2)):
        ax.loglog(dts, scale * (dts / dts[0]) ** slope, "k:", lw=1)
        ax.annotate(f"slope {slope}", (dts[0], scale), xytext=(4, 0),
                    textcoords="offset points", fontsize=9, va="center")
    ax.set_xlabel(r"time step $\Delta t$")
    ax.set_ylabel("error")
    ax.legend(fontsize=9, loc="upper center", bbox_to_anchor=(0.5, -0.18), ncol=2)
    return fig


def passes_markdown(share: Mapping) -> str:
    """Table of :func:`vibrocontact.studies.paper_step.iteration_share`: passes of the loop
    per step, per case, and the share of steps that took more than one."""
    rows = ["| case | steps | 1 pass | 2 | 3 | ≥ 4 | state changes "
            "| of which > 1 pass |", "|---|---|---|---|---|---|---|---|"]
    for name, c in share["per case"].items():
        steps = sum(c[k] for k in (1, 2, 3, 4))
        rows.append(f"| {case_label(name)} | {steps} | {c[1]} | {c[2]} | {c[3]} | {c[4]} "
                    f"| {c['state changes']} | {c['extra at a change']} |")
    return ("\n".join(rows) + f"\n\nSteps with more than one pass: {share['iterating']} of "
            f"{share['steps']} ({100 * share['share']:.2f} %), {share['at events']} of them "
            f"at a change of the pair's state.")


def plot_stability_maps(maps: Mapping):
    """The speed chapter's three stability maps (from :func:`vibrocontact.work_precision.
    stability_map_data`), each with its theoretical limit dashed: ``dt ~ 1/alpha`` fitted
    through the measured point nearest ``alpha = 1e3``, ``dt = 2/sqrt(k_N/m)`` and
    ``dt = 2/omega_max`` of the free bar (consistent mass: ``2 sqrt(3)`` per element)."""
    import matplotlib.pyplot as plt

    from .plotting import stability_map_axes

    arc, pen, expl = maps["arctan"], maps["penalty"], maps["explicit"]
    i = np.nanargmin(np.abs(np.log(arc["values"] / 1e3)))
    c_line = arc["largest_stable_dt"][i] * arc["values"][i]
    w_per_element = 2 * np.sqrt(3)
    lines = [(lambda dt: c_line / dt, r"$\Delta t \propto 1/\alpha$",
              "arctan law (paper, eq. 3'), Coulomb oscillator"),
             (lambda dt: (2 / dt) ** 2, r"$\Delta t = 2/\sqrt{k_N/m}$",
              "penalty normal spring, bounce"),
             (lambda dt: 2 / (w_per_element * dt), r"$\Delta t = 2/\omega_{\max}$",
              "explicit central difference, free bar")]
    fig, axes = plt.subplots(3, 1, figsize=(8.5, 16), layout="constrained")
    for ax, d, (line, label, title) in zip(axes, (arc, pen, expl), lines):
        stability_map_axes(d["dts"], d["values"], d["works"], ax=ax,
                           xlabel=r"time step $\Delta t$", ylabel=d["ylabel"], line=line,
                           line_label=label)
        ax.set_title(title)
    return fig


def phi_checks_markdown(checks: Sequence[Mapping]) -> str:
    """Table of the checks behind the vibromotor's default angle
    (:func:`vibrocontact.scenes.vibromotor.default_phi_deg`)."""
    rows = ["| $\\varphi$ | opens | first re-closing $t/T$ | impulse at "
            "$N$ / $2N$ / $4N$ | ratio $4N/2N$ | smooth $S_N$ | impact |",
            "|---:|---|---:|---:|---:|---:|---|"]
    for c in checks:
        imp = " / ".join("–" if not np.isfinite(x) else f"{x:.2e}" for x in c["impulse"])
        rows.append(f"| {c['phi_deg']:g}° | {'yes' if c['opens'] else 'no'} | "
                    f"{c['t_close']:.3f} | {imp} | {c['impulse_ratio']:.2f} | "
                    f"{c['smooth_impulse']:.1e} | {'**yes**' if c['impacts'] else 'no'} |")
    return "\n".join(rows).replace("nan", "–")


def integrator_map_markdown(label: str, m: Mapping) -> str:
    """Table of one :func:`vibrocontact.scenes.vibromotor.integrator_map`: a row per angle,
    a column per model size, each cell ``ok``, ``stick xN``, ``energy``, ... ."""
    from .scenes.vibromotor import map_cell

    rows = [f"| {label}: $\\varphi$ | " + " | ".join(f"{n} el." for n in m["elements"])
            + " |", "|---:|" + "---|" * len(m["elements"])]
    for phi, status, forced in zip(m["phis_deg"], m["status"], m["forced"]):
        rows.append(f"| {phi:g}° | " + " | ".join(map_cell(s, f)
                                                 for s, f in zip(status, forced)) + " |")
    return "\n".join(rows)


def plot_wedge(study: Mapping):
    """The wedge: path against the exact one (left) and the convergence of both families
    (right). Returns ``(figure, {family: observed order})``."""
    import matplotlib.pyplot as plt

    from . import multi_contact as mc

    fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(9, 3.6))
    s = np.linspace(-0.6, 0.6, 3)
    ax0.plot(s, np.abs(s) * math.tan(mc.WEDGE["angle"]), "k-", lw=2)
    ax0.plot(*study["history"]["exact"]["u"].T, "k--", lw=1, label="exact")
    ax0.plot(*study["history"]["result"].u[::10].T, "o", ms=3, label="integrate")
    ax0.set_xlabel("$x$")
    ax0.set_ylabel("$y$")
    ax0.set_aspect("equal")
    ax0.set_ylim(-0.05, 1.05)
    ax0.legend()
    orders = mc.convergence_plot(ax1, {f: (study["dts"], [c["error"] for c in study[f]])
                                       for f in ("constraint", "moreau-jean")},
                                 reference_order=1)
    ax1.set_ylabel("max |u - u_exact|")
    return fig, orders


def plot_frame(study: Mapping):
    """The frame landing: the centre of mass over time (left) and the convergence of ours
    and Siconos (right). Returns ``(figure, {name: observed order})``."""
    import matplotlib.pyplot as plt

    from . import multi_contact as mc

    ref, runs, sic = study["reference"], study["runs"], study["siconos"]
    fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(9, 3.6))
    ax0.plot(ref["result"].t, 1e3 * (ref["com_y"] + 0.05), "k-", lw=1,
             label="ours, reference")
    ax0.plot(runs[0]["result"].t, 1e3 * (runs[0]["com_y"] + 0.05), "--",
             label=f"ours, dt = {1e3 * study['dts'][0]:g} ms")
    studies = {"constraint": (study["dts"], study["errors"])}
    if sic is not None:
        ax0.plot(sic[0]["t"], 1e3 * (sic[0]["com_y"] + 0.05), ":",
                 label=f"Siconos, dt = {1e3 * study['dts'][0]:g} ms")
        studies["Siconos Moreau-Jean"] = (study["siconos_dts"], study["siconos_errors"])
    ax0.set_ylim(-1, 12)
    ax0.set_xlabel("time (s)")
    ax0.set_ylabel("centre of mass above rest (mm)")
    ax0.legend()
    orders = mc.convergence_plot(ax1, studies, reference_order=2)
    ax1.set_ylabel("error of rebound and final position")
    return fig, orders


def frame_markdown(study: Mapping, orders: Mapping) -> str:
    """Table of the frame study's references and orders, and a note on Siconos."""
    from . import multi_contact as mc

    ref, sic_ref = study["reference"], study["siconos_reference"]
    lines = ["| | rebound (mm) | final position (mm) | observed order |",
             "|---|---|---|---|",
             f"| ours, reference | {1e3 * ref['rebound']:.4f} | "
             f"{1e3 * ref['final_position']:.3f} | {orders['constraint']:.2f} |"]
    if sic_ref is None:
        note = ("Siconos is not installed on this machine (Debian's `python3-siconos` under "
                "`/usr/bin/python3`), so its curve is missing here.")
    else:
        lines.append(f"| Siconos, reference | {1e3 * sic_ref['rebound']:.4f} | "
                     f"{1e3 * sic_ref['final_position']:.3f} | "
                     f"{orders['Siconos Moreau-Jean']:.2f} |")
        note = (f"The two references differ by {mc.frame_error(sic_ref, ref):.1e} "
                f"(relative); the errors at the finest step measured are "
                f"{study['errors'][-1]:.1e} (ours, {1e3 * study['dts'][-1]:g} ms) and "
                f"{study['siconos_errors'][-1]:.1e} (Siconos, "
                f"{1e3 * study['siconos_dts'][-1]:g} ms).")
        same = study.get("moreau_jean")
        if same:
            apart = max(m["apart"] for m in same)
            ratios = [s["us_per_step"] / m["us_per_step"]
                      for m, s in zip(same, study["siconos"])]
            note += (f" The package's own `method=\"moreau-jean\"` is Siconos' scheme: at "
                     f"each of Siconos' steps its outputs are {apart:.1e} (relative) from "
                     f"Siconos', so both reach any accuracy at the same step, and it costs "
                     f"{min(ratios):.0f} to {max(ratios):.0f} times less CPU per step "
                     f"(`benchmarks/frame_landing.py` measures the same up to 128 pairs).")
    errors = np.asarray(study["errors"], float)
    if errors.size > 2 and np.any(np.diff(errors) >= 0):
        listed = ", ".join(f"{e:.1e} at {1e3 * dt:g} ms" for e, dt in zip(errors, study["dts"]))
        note += (f" Our error does not fall monotonically ({listed}): the landing's "
                 "events (pairs closing, sticking, opening) fall in other steps as the step "
                 "shrinks, so the observed order is a fit over a range that is not yet "
                 "asymptotic, not a measured rate.")
    return "\n".join(lines) + "\n\n" + note


def plot_friction_sets(kf_fn: float = 1.0, alphas=(20.0, 100.0, 1000.0)):
    """Coulomb's set-valued law (thick) and its arctan regularisations (paper, eq. (3')),
    ``F_T/(k_f F_N)`` against the slip velocity."""
    import matplotlib.pyplot as plt

    from . import friction_laws as fl

    v = np.linspace(-0.2, 0.2, 2001)
    lower, upper = fl.coulomb_friction_set(v, kf_fn)
    fig, ax = plt.subplots(figsize=(6.0, 3.6))
    ax.plot(v[v < 0], upper[v < 0], "k", lw=2.5, label="Coulomb, set-valued")
    ax.plot(v[v > 0], lower[v > 0], "k", lw=2.5)
    ax.plot([0, 0], [-kf_fn, kf_fn], "k", lw=2.5)
    for alpha_T, style in zip(alphas, ("C0--", "C1-.", "C2:")):
        ax.plot(v, fl.arctan_friction(v, kf_fn, alpha_T), style,
                label=rf"arctan, $\alpha_T = {alpha_T:g}$")
    ax.set_xlabel(r"slip velocity $v = P_T\dot U$")
    ax.set_ylabel(r"$F_T / (k_f F_N)$")
    ax.legend(fontsize=9)
    return fig


def creep_markdown(study: Mapping) -> str:
    """Table of the friction chapter's explicit/implicit creep study (final slip velocity
    over the creep velocity, Newton iterations), with the explicit step limit."""
    creep, dt_limit = study["creep"], study["dt_limit"]
    rows = ["| run | $\\Delta t/\\Delta t_\\mathrm{explicit}$ | final $v/v_\\mathrm{creep}$ "
            "| Newton iterations per step |", "|---|---|---|---|"]
    for factor, velocity in study["explicit"].items():
        rows.append(f"| explicit | {factor:g} | {velocity[-1] / creep:+.4f} | – |")
    rows.append(f"| implicit + Newton | {study['implicit_factor']:g} "
                f"| {study['implicit'][-1] / creep:+.4f} "
                f"| ≤ {study['newton_iterations'].max()} |")
    return (f"Explicit limit {{eq}}`fl-explicit-limit`: $2m/c$ = {dt_limit:.5f}; creep "
            f"velocity $\\tan(\\pi f/2k_fF_N)/\\alpha_T$ = {creep:.5f} ($m = k_fF_N = 1$, "
            f"$\\alpha_T = 200$).\n\n" + "\n".join(rows))


def plot_creep(study: Mapping):
    """Slip velocity over the creep velocity against time for the explicit and implicit runs
    of the creep study."""
    import matplotlib.pyplot as plt

    creep, dt_limit = study["creep"], study["dt_limit"]
    fig, ax = plt.subplots(figsize=(6.4, 3.8))
    curves = [(rf"explicit, $\Delta t = {f:g}\,\Delta t_\mathrm{{explicit}}$", vel, f)
              for f, vel in study["explicit"].items()]
    curves.append((rf"implicit + Newton, $\Delta t = {study['implicit_factor']:g}\,"
                   r"\Delta t_\mathrm{explicit}$", study["implicit"], study["implicit_factor"]))
    for (label, velocity, factor), style in zip(curves, ("C0o-", "C3s-", "C2^-")):
        ax.plot(np.arange(velocity.size) * factor * dt_limit, velocity / creep, style,
                ms=3, lw=0.8, label=label)
    ax.axhline(1.0, color="0.4", lw=0.8, ls=":")
    ax.set_xlabel(r"time $t$ (units of $m = k_fF_N = 1$)")
    ax.set_ylabel(r"$v\,/\,v_\mathrm{creep}$")
    ax.set_xlim(0, 60 * 1.2 * dt_limit)
    ax.legend(fontsize=9, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=1)
    return fig


def plot_family20(v_reversal: Mapping, v_star: float, v_zero: float,
                  gammas=(0, 20, 40, 60, 80)):
    """The paper's friction family (its eq. (20)) for ``gammas``, ``-F_T/(k_f F_N)`` against
    the slip velocity, with the bracket's peak ``v_star`` and second zero ``v_zero``."""
    import matplotlib.pyplot as plt

    from . import friction_laws as fl

    v = np.linspace(0.0, 1.3 * max(v_reversal.values()), 1500)[1:]
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    for number, (g, style) in enumerate(zip(gammas, ("k-", "C0-", "C1-", "C2-", "C3-")),
                                        start=1):
        ax.plot(v, -fl.family20(v, 1.0, g), style, label=rf"{number}: $\gamma_V = {g}$")
    ax.axvline(v_star, color="0.4", lw=0.8, ls="--")
    ax.axvline(v_zero, color="0.4", lw=0.8, ls=":")
    ax.annotate(r"$v^*$", (v_star, 0.1), xytext=(3, 0), textcoords="offset points")
    ax.annotate(r"$\ln(b/a)/\beta_V$", (v_zero, 0.1), xytext=(3, 0),
                textcoords="offset points")
    ax.axhline(0, color="k", lw=0.5)
    ax.set_ylim(-0.5, 2.0)
    ax.set_xlabel(r"slip velocity $v$ (units in which $\beta_V = 10$)")
    ax.set_ylabel(r"$-F_T\,/\,(k_f F_N)$, $v > 0$")
    ax.legend(fontsize=9)
    return fig


def plot_stability_region(settings: Mapping):
    """GN22's stability region in the ``(beta1, beta0)`` plane: the conditional limit
    ``Omega_crit`` (contours), the unconditionally stable and the unstable regions, and the
    named ``settings`` (``{name: (beta0, beta1)}``) as markers."""
    import matplotlib.pyplot as plt

    from . import newmark

    grid1, grid0 = np.meshgrid(np.linspace(0.0, 1.2, 241), np.linspace(0.0, 1.2, 241))
    limit = np.vectorize(newmark.stability_limit)(grid0, grid1)
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    finite = np.where(np.isfinite(limit) & (limit > 0), limit, np.nan)
    contours = ax.contourf(grid1, grid0, finite, levels=[0, 2, 3, 4, 6, 10, 20],
                           cmap="Blues_r")
    fig.colorbar(contours, ax=ax, label=r"conditional limit $\Omega_\mathrm{crit}$")
    ax.fill_between([0.5, 1.2], [0.5, 1.2], 1.2, color="C2", alpha=0.35,
                    label=r"unconditionally stable")
    ax.fill_betweenx([0, 1.2], 0, 0.5, color="C3", alpha=0.25,
                     label=r"unstable, $\beta_1 < 1/2$")
    for (name, (beta0, beta1)), marker in zip(settings.items(), "osD^"):
        ax.plot(beta1, beta0, marker, color="k", label=name)
    ax.set_xlabel(r"$\beta_1 = \gamma$")
    ax.set_ylabel(r"$\beta_0 = 2\beta$")
    ax.set_xlim(0, 1.2)
    ax.set_ylim(0, 1.2)
    ax.legend(fontsize=9, loc="upper left")
    return fig


def plot_spectral_radius(settings: Mapping, omega_dt, rho_infinity: float):
    """Spectral radius of GN22's one-step map against ``omega dt`` for the named
    ``settings``, with each conditional limit (dotted) and ``rho_infinity`` of the last."""
    import matplotlib.pyplot as plt

    from . import newmark
    from .studies.gn22_claims import spectral_radius

    fig, ax = plt.subplots(figsize=(6.4, 3.8))
    for (name, (beta0, beta1)), style in zip(settings.items(), ("C0-", "C1--", "C3-.", "C2-")):
        ax.semilogx(omega_dt, [spectral_radius(w, beta0, beta1) for w in omega_dt], style,
                    label=name)
        if np.isfinite(newmark.stability_limit(beta0, beta1)):
            ax.axvline(newmark.stability_limit(beta0, beta1), color=style[:2], lw=0.7,
                       ls=":")
    ax.axhline(rho_infinity, color="C2", lw=0.7, ls=":")
    ax.set_ylim(0.0, 1.6)
    ax.set_xlabel(r"$\Omega = \omega\,\Delta t$")
    ax.set_ylabel(r"spectral radius $\rho(\mathbf{A})$")
    ax.legend(fontsize=9)
    return fig


def wall_step_markdown(step: Mapping) -> str:
    """Table of :func:`vibrocontact.derived.wall_impact_step`."""
    return (
        "| quantity | value |\n|---|---|\n"
        f"| end position $U_3$ (wall at 0.01) | {step['U'][2]:.6f} |\n"
        f"| $\\lambda_0$ (force) | {step['lambda0']:.4f} |\n"
        f"| $\\lambda_1$ (impulse of the jump) | {step['lambda1']:+.4f} |\n"
        f"| $S_N$ by {{eq}}`gn22-impulse` | {step['impulse']:.4f} |\n"
        f"| arrival momentum $m\\dot u_3$ | {step['arrival_momentum']:.4f} |\n"
        f"| $(F_N(t) + F_N(t+\\Delta t))\\Delta t/2 + \\lambda_1$ "
        f"| {step['end_force_reading']:+.4f} |\n"
        f"| largest difference from a direct KKT solve | {step['kkt_error']:.1e} |\n"
        f"| momentum balance residual with $S_N$ | {step['momentum_error']:.1e} |")


def plot_lamination_loss(tube_ratio: float, x_check, F_fd, x_one_percent: float,
                         f_one_percent: Mapping):
    """Eddy loss of a sheet over the classical formula against ``x = b/delta``: the exact
    factor, the two low-frequency formulas (the tube model at ``tube_ratio``), the
    high-frequency limit and the finite-difference check points; the 1 % point marked with
    each material's frequency (``{name: Hz}``)."""
    import matplotlib.pyplot as plt

    from . import eddy

    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    x = np.geomspace(0.05, 100.0, 400)
    ax.loglog(x, eddy.lamination_loss_factor(x), "k", label="exact sheet, $F(x)$")
    ax.loglog(x, np.ones_like(x), "C0--", label="classical sheet, eq. (15)")
    ax.loglog(x, np.full_like(x, tube_ratio), "C1--", label="tube model, eq. (18)")
    ax.loglog(x, 3 / x, "C2:", label="high-frequency limit $3/x$")
    ax.loglog(x_check, F_fd, "ko", mfc="none", label="finite differences (phasor)")
    ax.axvline(x_one_percent, color="0.5", lw=0.8)
    note = "\n".join(f"{name}: {eddy.format_frequency(f1)}" for name, f1 in f_one_percent.items())
    ax.annotate("eq. (15) 1 % high\n" + note, (x_one_percent, 2.4), xytext=(4, 0),
                textcoords="offset points", fontsize=9, va="bottom")
    ax.set_xlabel(r"$x = b/\delta$ (sheet thickness over skin depth)")
    ax.set_ylabel(r"loss / eq. (15) at equal mean $\hat B$")
    ax.set_ylim(0.02, 8)
    ax.legend(fontsize=9, loc="lower left")
    return fig


def plot_biased_losses(results: Mapping, B_dc: float, shown=(0.5, 1.6)):
    """A biased sine flux (top) and its instantaneous loss (bottom): the low-frequency law
    and the diffusion solution at the ``shown`` values of ``x = b/delta`` (``results`` from
    :func:`vibrocontact.eddy.biased_sine_sheet_losses` keyed by ``x``; the thinnest sheet's
    flux and law are drawn)."""
    import matplotlib.pyplot as plt

    fig, (ax_b, ax_p) = plt.subplots(2, 1, figsize=(6.4, 5.0), sharex=True)
    phase, flux, law, _ = results[min(results)]
    ax_b.plot(phase, flux, "k")
    ax_b.axhline(B_dc, color="0.5", lw=0.8, ls="--")
    ax_b.set_ylabel(r"$B(t)$ (T)")
    ax_p.plot(phase, law, "k", lw=2, label=r"low-frequency law $b^2\dot B^2V/(12\rho)$")
    for x_value, style in zip(shown, ("C0--", "C1-.")):
        ax_p.plot(phase, results[x_value][3], style,
                  label=f"diffusion in the sheet, $x = {x_value}$")
    ax_p.set_xlabel(r"time $t/T$ (last computed period)")
    ax_p.set_ylabel(r"$p(t)\,/\,P_{(15)}(B_a)$")
    # below the axes: inside, the legend would hide the peaks it labels
    ax_p.legend(fontsize=9, loc="upper center", bbox_to_anchor=(0.5, -0.22), ncol=2,
                frameon=False)
    return fig


def resolution_markdown(study: Mapping, spp_default: int, spp_map: int) -> str:
    """The UKP's coarsest converged steps per period per model and quantity (from
    :func:`vibrocontact.scenes.ukp.time_convergence`), and the defaults chosen from them."""
    names = {"psi_max": "$\\psi_{max}$", "t_max": "$T_{max}$",
             "mean_velocity_min": "min mean velocity"}
    finest = int(study["ladder"][-1])
    rows = ["| model | " + " | ".join(names.values()) + " |", "|---|---:|---:|---:|"]
    for i, e in enumerate(study["elements"]):
        rows.append(f"| {e} elements | " + " | ".join(
            str(study["converged"][q][i]) if study["converged"][q][i] else f"> {finest}"
            for q in names) + " |")
    return ("Coarsest converged steps per period (0.2 %):\n\n" + "\n".join(rows)
            + f"\n\nDefault: **{spp_default}** steps per period; the maps of "
            f"$\\psi_{{max}}$ alone: **{spp_map}**.")


def element_markdown(ec: Mapping) -> str:
    """The UKP's element convergence (from :func:`vibrocontact.scenes.ukp.
    element_convergence`): error and envelope per model size, the reference, the choice."""
    sizes = list(ec["elements"])
    return ("| elements | " + " | ".join(str(e) for e in sizes) + " |\n"
            "|---|" + "---:|" * len(sizes) + "\n"
            "| error [%] | " + " | ".join(f"{100 * x:.2f}" for x in ec["relative_error"][:, -1])
            + " |\n| envelope [%] | " + " | ".join(f"{100 * x:.2f}" for x in ec["envelope"])
            + f" |\n\nReference $\\psi_{{max}}$ = {ec['reference_psi_max']:.4f} (spread of "
            f"the three reference models {100 * ec['reference_spread']:.2f} %); smallest "
            f"model within {100 * ec['tolerance']:g} %: **{ec['smallest']} elements**.")


def mode_markdown(first_mode: Mapping, continuum: float) -> str:
    """Table of the first elastic frequency per model size and the continuum's."""
    return ("| elements | " + " | ".join(str(e) for e in first_mode) + " | continuum |\n"
            "|---|" + "---:|" * (len(first_mode) + 1) + "\n"
            "| first elastic $\\tilde\\omega$ | "
            + " | ".join(f"{w:.4f}" for w in first_mode.values()) + f" | {continuum:.4f} |")
