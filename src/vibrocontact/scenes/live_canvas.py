"""The canvas of the scenes' live views: laid out once, and only what a slider moves is redrawn.

A live view (:class:`~vibrocontact.scenes.ukp_plots.ReplayView`,
:class:`~vibrocontact.scenes.vibromotor_plots.SceneView`) keeps one figure and moves the data of
its artists at every slider move; :mod:`vibrocontact.display` then renders it with
``figure.canvas.draw()``. A full Agg draw of such a figure costs several times the data update:
matplotlib renders every glyph of every text again, measures the tick labels of every axis to
place the axis labels, and solves the constrained layout again. :class:`LiveCanvas` splits the
figure in two layers:

* the *background*: what a data update leaves alone (figure and axes faces, legends, titles,
  axis labels, and artists the view names, such as an axis with fixed ticks). It is drawn into
  a pixel buffer after the layout is solved, and then kept;
* the *moving* artists: every other child of each axes (lines, collections, patches, ticks with
  their labels and grid lines, spines, texts), marked ``animated`` so that the background
  leaves them out, and drawn over a copy of the background in the order ``Axes.draw`` uses.

Background artists are drawn first, so none may lie over a moving artist (the views put their
legends above the axes, clear of the spines). The background is drawn again only when it is
out of date, and the layout solved again before only when it must be: the layout when the
figure's size or dpi changed, an artist the layout makes room for (a legend, a title, an axis
label) changed (matplotlib marks it ``stale``), or the tick labels reach out of the axes
further than the layout made room for (or, at the y axis, a digit less far, which would leave
a gap before the axis label); the pixels alone when another background artist changed (a
patch inside the axes).

The background is kept in two layers: the *base* (all of it but the axes named in ``static``:
their ticks, tick labels and grid) and those axes drawn over it. An axis set to new limits
draws again only the axes of its panel, over the base restored in a box around what they drew
before and draw now (legends, axis labels, faces and the other panels are not drawn again:
about a quarter of the whole background's cost). So no other background artist may lie over
the tick labels of such an axis (the axis labels sit beside them), and the panels' frames must
not overlap (else, e.g. for twin axes, the background is drawn in one pass). A saved figure
(``savefig``) is always drawn in full. The image equals a full draw of the same figure
(tests/test_scene_plots.py compares the pixels).

Axis labels are texts of the background, not matplotlib's axis labels (whose position is
measured from the tick labels at every draw): :func:`axis_label` makes one, and
:func:`fit_layout` places it beside the tick labels when the layout is solved.
"""
from __future__ import annotations

import math

import matplotlib as mpl
import numpy as np
from matplotlib import cbook, rcParams
from matplotlib.animation import FuncAnimation
from matplotlib.artist import Artist
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.layout_engine import ConstrainedLayoutEngine
from matplotlib.ticker import MaxNLocator, NullLocator

__all__ = ["LiveCanvas", "axis_label", "fit_layout", "fit_caller_figure", "round_limits",
           "tick_label_reach", "TICK_BINS"]

#: Intervals at most between the y ticks of a live view (``MaxNLocator(nbins)``): each tick
#: label is rendered again at every move, so the views keep them few.
TICK_BINS = 5

#: Passes of label placement and layout solve at most (the tick count follows the axes' size,
#: so the tick labels can change once more after the axes are placed).
LAYOUT_PASSES = 3


def round_limits(lo: float, hi: float, bins: int = TICK_BINS, margin: float = 0.05):
    """Axis limits ``(a, b)`` for data in ``[lo, hi]``: the range widened by ``margin`` of its
    length on each side, then out to the nearest ticks of ``MaxNLocator(bins)``.

    Such limits (each a tick) stay the same while the data move a little, so an axis set to
    them can stay in a :class:`LiveCanvas`' background (its ticks, labels and grid are then
    not drawn again at every move: set the limits only when they change).
    """
    lo, hi = float(lo), float(hi)
    if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
        raise ValueError(f"lo and hi must be finite with lo <= hi, got {lo!r}, {hi!r}")
    pad = margin * (hi - lo) if hi > lo else max(abs(lo), 1.0) * margin
    a, b = lo - pad, hi + pad
    locator = MaxNLocator(bins)
    # the ticks of the widened range can have another spacing than those of the range out
    # to them: widen until the limits are ticks of themselves (two or three passes)
    for _ in range(8):
        ticks = locator.tick_values(a, b)
        tol = 1e-9 * (ticks[-1] - ticks[0])
        if np.abs(ticks - a).min() <= tol and np.abs(ticks - b).min() <= tol:
            break
        a, b = ticks[ticks <= a + tol].max(), ticks[ticks >= b - tol].min()
    return float(a), float(b)


def axis_label(ax, which: str, text: str):
    """A label of ``ax``'s x (below) or y (left) axis, placed by :func:`fit_layout`.

    It is an annotation in the axes' frame, offset in points from the axes' edge, with the
    style of matplotlib's axis labels; it belongs to the background of a :class:`LiveCanvas`.
    """
    if which not in ("x", "y"):
        raise ValueError(f"which must be 'x' or 'y', got {which!r}")
    style = dict(fontsize=mpl.rcParams["axes.labelsize"], color=mpl.rcParams["axes.labelcolor"],
                 fontweight=mpl.rcParams["axes.labelweight"], textcoords="offset points",
                 xycoords="axes fraction", annotation_clip=False)
    if which == "y":
        label = ax.annotate(text, xy=(0.0, 0.5), xytext=(-30.0, 0.0), rotation=90,
                            ha="right", va="center", **style)
    else:
        label = ax.annotate(text, xy=(0.5, 0.0), xytext=(0.0, -20.0), ha="center", va="top",
                            **style)
    label.axis_name = which
    return label


def _tick_labels(axis):
    """In-view tick locations and label strings of ``axis``, as ``Axis.draw`` makes them."""
    locs = np.asarray(axis.get_majorticklocs(), dtype=float)
    labels = axis.get_major_formatter().format_ticks(locs)
    lo, hi = sorted(axis.get_view_interval())
    tol = 1e-10 * max(abs(hi - lo), 1e-300)
    keep = (locs >= lo - tol) & (locs <= hi + tol)
    return locs[keep], [s for s, k in zip(labels, keep) if k]


def _labels_shown(axis) -> bool:
    return axis.get_visible() and axis.get_major_ticks(1)[0].label1.get_visible()


def _text_size(renderer, text: str, prop, cache: dict | None):
    """Width and height (pixels) of ``text`` in font ``prop``, as the renderer measures it."""
    key = (text, prop, renderer.dpi)
    if cache is not None and key in cache:
        return cache[key]
    size = renderer.get_text_width_height_descent(text, prop, ismath=cbook.is_math_text(text))[:2]
    if cache is not None:
        if len(cache) > 4096:  # tick strings of a long session: bounded
            cache.clear()
        cache[key] = size
    return size


def tick_label_reach(fig, renderer, cache: dict | None = None) -> dict:
    """How far the tick labels of each axis reach out of its axes, in pixels.

    ``{(axes index, "x" | "y"): (left, right, bottom, top)}``, each the distance from the axes'
    edge on that side to the farthest tick label (negative: inside). Only axes whose tick
    labels are shown count. Computed from the formatter's strings and the font's metrics, as
    :meth:`LiveCanvas.draw` does before every redraw (no text is rendered; ``cache``, a dict,
    keeps the metrics of strings measured before).
    """
    reach = {}
    points = fig.dpi / 72.0
    for index, ax in enumerate(fig.axes):
        box = ax.get_window_extent()
        for name, axis in (("x", ax.xaxis), ("y", ax.yaxis)):
            if not _labels_shown(axis):
                continue
            tick = axis.get_major_ticks(1)[0]
            prop = tick.label1.get_fontproperties()
            locs, labels = _tick_labels(axis)
            sizes = np.array([_text_size(renderer, s, prop, cache) for s in labels]
                             or [[0.0, 0.0]])
            w, h = sizes[:, 0], sizes[:, 1]
            pad = (tick.get_tick_padding() + tick.get_pad()) * points
            if name == "x":
                x = ax.transData.transform(np.column_stack([locs, np.zeros_like(locs)]))[:, 0] \
                    if locs.size else np.array([box.x0])
                reach[index, name] = (float(np.max(box.x0 - (x - w / 2))),
                                      float(np.max(x + w / 2 - box.x1)),
                                      float(pad + h.max()), float(-box.height))
            else:
                y = ax.transData.transform(np.column_stack([np.zeros_like(locs), locs]))[:, 1] \
                    if locs.size else np.array([box.y0])
                reach[index, name] = (float(pad + w.max()), float(-box.width),
                                      float(np.max(box.y0 - (y - h / 2))),
                                      float(np.max(y + h / 2 - box.y1)))
    return reach


def _place_labels(fig, labels, reach) -> None:
    """Put each axis label beside the tick labels of its axis (one distance for all y labels,
    so that they line up)."""
    to_points = 72.0 / fig.dpi
    ys = [r[0] for (i, name), r in reach.items() if name == "y"]
    y_offset = (max(ys, default=0.0)) * to_points
    for label in labels:
        index = fig.axes.index(label.axes)
        axis = label.axes.xaxis if label.axis_name == "x" else label.axes.yaxis
        gap = axis.labelpad
        if label.axis_name == "y":
            label.xyann = (-(y_offset + gap), 0.0)
        else:
            down = reach.get((index, "x"), (0.0, 0.0, 0.0, 0.0))[2] * to_points
            label.xyann = (0.0, -(down + gap))


def fit_layout(fig, labels=(), renderer=None) -> dict:
    """Solve ``fig``'s constrained layout once, with the axis labels (:func:`axis_label`)
    beside the tick labels; then leave the layout fixed (no layout engine). Returns the tick
    labels' reach (:func:`tick_label_reach`) at that layout."""
    renderer = fig.canvas.get_renderer() if renderer is None else renderer
    engine = ConstrainedLayoutEngine()
    fig.set_layout_engine("none")
    reach = tick_label_reach(fig, renderer)
    for _ in range(LAYOUT_PASSES):
        _place_labels(fig, labels, reach)
        engine.execute(fig)
        new = tick_label_reach(fig, renderer)
        if new == reach:
            break
        reach = new
    return reach


def fit_caller_figure(fig, labels=()) -> None:
    """Lay out a view's figure that is not on a :class:`LiveCanvas` (one the caller gave, e.g.
    a pyplot figure) for its next draw: :func:`fit_layout` with the canvas' renderer, if the
    canvas has one (a :class:`LiveCanvas` lays itself out when it draws)."""
    renderer = getattr(fig.canvas, "get_renderer", None)
    if renderer is not None:
        fit_layout(fig, labels, renderer())


def _overlap(a, b) -> bool:
    """Whether the boxes ``(x0, y0, x1, y1)`` ``a`` and ``b`` overlap."""
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


def _needs_new_layout(room: dict, reach: dict, slack: float) -> bool:
    if room.keys() != reach.keys():
        return True
    for key, now in reach.items():
        # a label may move freely inside the axes' extent, and out of it as far as the
        # layout made room
        if any(n > max(r, 0.0) + 0.5 for n, r in zip(now, room[key])):
            return True
        if key[1] == "y" and now[0] < room[key][0] - slack:
            return True
    return False


class LiveCanvas(FigureCanvasAgg):
    """Agg canvas of a live view's figure: background drawn once, moving artists redrawn.

    ``static`` are artists of the background besides the figure and axes faces, legends and
    titles (e.g. the axis labels of :func:`axis_label`, or an axis whose ticks change only
    with its limits); ``labels`` are the axis labels that :func:`fit_layout` places.
    ``background_draws`` and ``moving_draws`` count the two kinds of draw, ``axes_draws`` the
    times only the background's axes were drawn again over the base, ``layouts`` the
    background draws that solved the layout first (for tests and the benchmark).
    """

    def __init__(self, figure, static=(), labels=()):
        super().__init__(figure)
        self.labels = list(labels)
        self.static = list(static) + self.labels
        self._background = None
        self._base = None  # pixels of the background without its axes (see _tick_layers)
        self._layer_boxes = {}  # id(axis) -> (x0, y0, x1, y1): where its last draw drew
        self._reach = {}  # tick_label_reach at the last check
        self._reach_key = None  # what that reach was measured at (see _tick_reach)
        self._key = None
        self._room = None
        self._metrics = {}
        self._labels_pinned = set()
        self.background_draws = 0
        self.axes_draws = 0
        self.axes_redrawn = 0
        self.layouts = 0
        self.moving_draws = 0

    def _background_artists(self):
        fig = self.figure
        out = [fig.patch, *fig.texts, *fig.legends, *self.static]
        for ax in fig.axes:
            out += [ax.patch, ax.title]
            if ax.get_legend() is not None:
                out.append(ax.get_legend())
        return out

    def _tick_layers(self):
        """The axes (``XAxis``, ``YAxis``) of the background, in the order a full draw draws
        them: drawn over the base when only they changed. None when two axes' frames overlap
        (an inset, twin axes: the later one's face covers the earlier one's grid, so each
        axis must be drawn in its place in the full order)."""
        frames = [ax.bbox.extents for ax in self.figure.axes]
        if any(_overlap(a, b) for i, a in enumerate(frames) for b in frames[i + 1:]):
            return []
        static = {id(a) for a in self.static}
        out = []
        for ax in sorted(self.figure.axes, key=lambda a: a.get_zorder()):
            out += [axis for axis in sorted((ax.xaxis, ax.yaxis), key=lambda a: a.get_zorder())
                    if id(axis) in static]
        return out

    def _mark_moving(self) -> None:
        background = {id(a) for a in self._background_artists()}
        for ax in self.figure.axes:
            for child in ax.get_children():
                child.set_animated(id(child) not in background)
            for axis in (ax.xaxis, ax.yaxis):
                if not axis.label.get_text() and id(axis) not in self._labels_pinned:
                    # matplotlib places an axis' own label beside the tick labels at every
                    # draw, measuring each of them (a quarter of the axis' draw); the views
                    # label their axes with axis_label instead, so this one is empty: pinned
                    axis.set_label_coords(0.5, 0.5)
                    self._labels_pinned.add(id(axis))

    def _tick_reach(self, renderer) -> dict:
        """:func:`tick_label_reach` of the figure, kept in ``self._reach``: measured again
        only when it can have changed, i.e. the canvas' size or dpi, an axes' place or limits
        changed, or an axis (``XAxis``, ``YAxis``) is stale (matplotlib marks it so when its
        ticks, formatter, fonts or visibility change); a move that changes data only keeps
        it (measuring the tick labels is about a tenth of such a move's draw)."""
        fig = self.figure
        key = (renderer.width, renderer.height, fig.dpi,
               tuple((ax.bbox.bounds, ax.viewLim.bounds) for ax in fig.axes))
        if key != self._reach_key or any(axis.stale for ax in fig.axes
                                         for axis in (ax.xaxis, ax.yaxis)):
            self._reach = tick_label_reach(fig, renderer, self._metrics)
            self._reach_key = key
        return self._reach

    def _layout_artists(self):
        """Background artists whose size the layout makes room for (outside the axes)."""
        fig = self.figure
        out = [*fig.texts, *fig.legends, *self.labels]
        for ax in fig.axes:
            out.append(ax.title)
            if ax.get_legend() is not None:
                out.append(ax.get_legend())
        return out

    def _out_of_date(self, renderer):
        """``None`` (the background is up to date), ``"axes"`` (only axes of the background
        changed: draw them again over the base), ``"draw"`` (draw it again: another artist
        inside the axes changed) or ``"layout"`` (lay the figure out first)."""
        if self._background is None or self._key != (renderer.width, renderer.height,
                                                     self.figure.dpi):
            return "layout"
        if any(a.stale for a in self._layout_artists()):
            return "layout"
        digit = _text_size(renderer, "0", mpl.font_manager.FontProperties(
            size=mpl.rcParams["ytick.labelsize"]), self._metrics)[0]
        self._tick_reach(renderer)
        if _needs_new_layout(self._room, self._reach, digit):
            return "layout"
        # the tick labels fit the layout's room (checked above): an axis with new limits,
        # or a patch inside the axes, needs the pixels drawn again, not a new layout
        stale = {id(a) for a in self._background_artists() if a.stale}
        if not stale:
            return None
        return "axes" if stale <= {id(a) for a in self._tick_layers()} else "draw"

    def draw_background(self, layout: bool = True) -> None:
        """Solve the layout (unless ``layout=False``) and draw the background again (the
        next :meth:`draw` uses it)."""
        fig = self.figure
        renderer = self.get_renderer()
        self._mark_moving()
        if layout or self._room is None:
            self._room = fit_layout(fig, self.labels, renderer)
            self.layouts += 1
        self._reach_key = None  # measured again at the new layout
        self._tick_reach(renderer)
        renderer.clear()
        layers = self._tick_layers()
        for axis in layers:  # left out of the base, drawn over it
            axis.set_animated(True)
        try:
            fig.draw(renderer)  # the animated (moving) artists are left out
        finally:
            for axis in layers:
                axis.set_animated(False)
        self._base = np.array(self.buffer_rgba())
        self._draw_tick_layers(renderer, layers)
        for artist in self._background_artists():
            # drawn into the kept buffer (an empty text is skipped by its draw and would
            # otherwise stay stale): a change from now on marks it stale again
            artist.stale = False
        self._key = (renderer.width, renderer.height, fig.dpi)
        self.background_draws += 1

    def _layer_box(self, axis, reach):
        """``(x0, y0, x1, y1)``, display pixels: a box around all that ``axis`` draws (its
        axes' frame, which its grid lines cross, its tick marks, and its tick labels as far as
        ``reach``, :func:`tick_label_reach`, says); unbounded for an axis that draws more
        (an offset text, minor ticks)."""
        if axis.major.formatter.get_offset() or \
                not isinstance(axis.get_minor_locator(), NullLocator):
            return (-math.inf, -math.inf, math.inf, math.inf)
        box = axis.axes.bbox
        index = self.figure.axes.index(axis.axes)
        name = "x" if axis is axis.axes.xaxis else "y"
        left, right, bottom, top = (max(r, 0.0) for r in reach.get((index, name), (0.0,) * 4))
        tick = max(mpl.rcParams["xtick.major.size"], mpl.rcParams["ytick.major.size"],
                   axis.get_major_ticks(1)[0].get_tick_padding())  # points
        pad = tick * self.figure.dpi / 72.0 + 3.0  # tick marks out of the frame, antialiasing
        return (box.x0 - left - pad, box.y0 - bottom - pad, box.x1 + right + pad,
                box.y1 + top + pad)

    def _draw_tick_layers(self, renderer, layers) -> None:
        """Draw ``layers`` (axes of the background) over the buffer and keep the result as
        the background."""
        for axis in layers:
            axis.draw(renderer)
            axis.stale = False
            self._layer_boxes[id(axis)] = self._layer_box(axis, self._reach)
        self._background = self.copy_from_bbox(self.figure.bbox)

    def draw_tick_layers(self) -> None:
        """Draw the background's axes again over the kept base (after new limits).

        Only the axes (``Axes``) whose axis changed are drawn again, over the base restored
        in a box around what they drew before and draw now, when no other axes of the
        background drew into that box; otherwise all of them, over the whole base."""
        renderer = self.get_renderer()
        layers = self._tick_layers()
        changed = {id(a.axes) for a in layers if a.stale}
        again = [a for a in layers if id(a.axes) in changed]
        kept = [a for a in layers if id(a.axes) not in changed]
        boxes = []
        for axis in again:
            old = self._layer_boxes.get(id(axis))
            if old is None:
                boxes = None
                break
            new = self._layer_box(axis, self._reach)
            boxes.append((min(old[0], new[0]), min(old[1], new[1]),
                          max(old[2], new[2]), max(old[3], new[3])))
        pixels = np.asarray(self.buffer_rgba())
        if boxes is None or any(_overlap(b, self._layer_boxes.get(id(a)) or (-np.inf,) * 2
                                         + (np.inf,) * 2) for b in boxes for a in kept):
            pixels[...] = self._base
            again = layers
        else:
            self.restore_region(self._background)
            height = pixels.shape[0]
            for x0, y0, x1, y1 in boxes:  # display y up, buffer rows down
                rows = slice(max(0, height - math.ceil(y1)), max(0, height - math.floor(y0)))
                cols = slice(max(0, math.floor(x0)), max(0, math.ceil(x1)))
                pixels[rows, cols] = self._base[rows, cols]
        self._draw_tick_layers(renderer, again)
        self.axes_draws += 1
        self.axes_redrawn += len(again)

    def draw(self) -> None:
        """Render the figure: the kept background, then the moving artists over it."""
        fig = self.figure
        renderer = self.renderer = self.get_renderer()
        for ax in fig.axes:
            ax.get_xlim(), ax.get_ylim()  # apply pending autoscaling before measuring ticks
        stale = self._out_of_date(renderer)
        if stale == "axes":
            self._mark_moving()
            self.draw_tick_layers()
        elif stale:
            self.draw_background(layout=stale == "layout")
        else:
            self._mark_moving()  # children added since the last background are moving
        self.restore_region(self._background)
        for ax in fig.axes:
            if not ax.get_visible():
                continue
            moving = [a for a in ax.get_children() if a.get_animated()]
            for artist in sorted(moving, key=lambda a: a.get_zorder()):
                artist.draw(renderer)
            ax.stale = False
        fig.stale = False
        self.moving_draws += 1


# ------------------------------------------------------------------ animations


class BackdropAnimation(FuncAnimation):
    """A ``FuncAnimation`` (``blit=False``) of ``func`` that, when saved, renders every artist
    of ``fig`` but ``moving`` once (at the saving dpi) and shows that image behind the moving
    artists in every frame, with the layout solved once (for the first frame, moving artists
    included: a title that changes keeps its room). A frame then draws only the moving
    artists: text and tick layout, which cost most of a full redraw (0.1-0.3 s a frame),
    happen once. After the save the figure is as before. The moving artists lie over every
    static one (a grid or spine above them in z-order is then below them), and an axes title
    among them needs a fixed place (``set_title(..., y=...)``): matplotlib places an
    automatic one from the axis that the image replaces."""

    def __init__(self, fig, func, moving, frames: int, **kwargs):
        # a number of frames: the frame data are 0, 1, ..., so the first can be drawn early
        super().__init__(fig, func, frames=int(frames), blit=False, **kwargs)
        self.draw_frame, self.moving = func, tuple(moving)

    def save(self, filename, writer=None, fps=None, dpi=None, *args, **kwargs):
        # the dpi FuncAnimation.save itself would use
        dpi = rcParams["savefig.dpi"] if dpi is None else dpi
        dpi = self._fig.dpi if dpi == "figure" else float(dpi)
        self.draw_frame(0)  # the first frame: what the layout must make room for
        restore = _draw_backdrop(self._fig, self.moving, dpi)
        try:
            return super().save(filename, writer, fps, dpi, *args, **kwargs)
        finally:
            restore()


class _Pixels(Artist):
    """An RGBA image (``uint8``, rows top to bottom, the canvas' size) copied onto the canvas
    as it is: a figure image without the resampling (about 40 ms a frame at 600 x 340)."""
    zorder = -1

    def __init__(self, pixels: np.ndarray):
        super().__init__()
        # the renderer takes the rows bottom to top, and a writable array
        self.pixels = np.array(pixels[::-1], np.uint8)

    def draw(self, renderer):
        gc = renderer.new_gc()
        renderer.draw_image(gc, 0, 0, self.pixels)
        gc.restore()


def _draw_backdrop(fig, moving, dpi: float):
    """Fix the layout of ``fig`` as it is now, solved at ``dpi``; render it without the
    ``moving`` artists at ``dpi`` into an image placed behind them (:class:`_Pixels`, pixel
    for pixel at that dpi) and hide the artists it shows. Returns the function that undoes
    all of it."""
    import io

    engine = fig.get_layout_engine()
    if engine is not None:  # solved as savefig at dpi would, moving artists included
        shown_dpi = fig.dpi
        fig.set_dpi(dpi)
        fig.draw_without_rendering()
        fig.set_dpi(shown_dpi)
    fig.set_layout_engine("none")  # the axes stay where the layout put them
    shown = {id(a) for a in moving}
    was_visible = [(a, a.get_visible()) for a in moving]
    for a in moving:
        a.set_visible(False)
    buffer = io.BytesIO()
    fig.savefig(buffer, format="rgba", dpi=dpi)
    for a, visible in was_visible:
        a.set_visible(visible)
    height = int(fig.get_figheight() * dpi)  # as Agg sizes its canvas
    pixels = np.frombuffer(buffer.getvalue(), np.uint8).reshape(height, -1, 4)
    static = [a for ax in fig.axes for a in ax.get_children()
              if id(a) not in shown and a.get_visible()]
    for a in static:
        a.set_visible(False)
    image = fig.add_artist(_Pixels(pixels))

    def restore():
        image.remove()
        for a in static:
            a.set_visible(True)
        fig.set_layout_engine(engine)

    return restore
