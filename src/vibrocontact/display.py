"""Notebook display helpers that work both live and in the static HTML book.

In a live Jupyter kernel :func:`interact` builds sliders with ``ipywidgets``.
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
import io
import os
import re
from collections.abc import Callable, Mapping, Sequence
from numbers import Real
from typing import Any

import matplotlib

__all__ = [
    "BOOK_BUILD_ENV",
    "BOOK_STYLE",
    "animation_html",
    "building_book",
    "default_values",
    "interact",
    "use_book_style",
]

#: Environment variable that marks a static book build.
BOOK_BUILD_ENV = "VIBROCONTACT_BOOK_BUILD"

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


def building_book() -> bool:
    """True when rendering for the static HTML book (``VIBROCONTACT_BOOK_BUILD``).

    Any value other than empty, ``0``, ``false``, ``no`` or ``off`` counts as set.
    """
    value = os.environ.get(BOOK_BUILD_ENV, "").strip().lower()
    return value not in ("", "0", "false", "no", "off")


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
        f"control {name!r}: cannot build a control from {abbrev!r}; use "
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
            f"controls {sorted(unknown)} are not parameters of {func.__name__}"
            f"{signature}"
        )
    values = {}
    for name, abbrev in controls.items():
        parameter = signature.parameters.get(name)
        has_default = parameter is not None and parameter.default is not parameter.empty
        if has_default and not _is_widget_or_fixed(abbrev):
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


def _figure_png(fig) -> bytes:
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", bbox_inches="tight")  # as the inline backend does
    return buffer.getvalue()


def _render_static(func: Callable, values: Mapping[str, Any]) -> list[Any]:
    """Call ``func(**values)``; display its text and its new figures as PNG.

    Returns what was shown (strings and ``IPython.display.Image`` objects), in
    order, so tests can inspect it.
    """
    import matplotlib.pyplot as plt
    from IPython.display import Image

    before = set(plt.get_fignums())
    result = func(**values)
    shown: list[Any] = []
    if result is not None:
        shown.append(result)
        _show_result(result)
    for number in plt.get_fignums():
        if number in before:
            continue
        fig = plt.figure(number)
        image = Image(data=_figure_png(fig), format="png")
        display(image)
        shown.append(image)
        plt.close(fig)
    return shown


def _format_values(values: Mapping[str, Any]) -> str:
    def fmt(v):
        if isinstance(v, float):
            return f"{v:.4g}"
        return repr(v) if isinstance(v, str) else str(v)

    return ", ".join(f"`{k}` = {fmt(v)}" for k, v in values.items())


def interact(
    func: Callable,
    *,
    static: Mapping[str, Any] | Sequence[Mapping[str, Any]] | None = None,
    note: bool = True,
    **controls: Any,
):
    """Show ``func`` with controls: live sliders in Jupyter, a snapshot in the book.

    Parameters
    ----------
    func
        Called as ``func(**values)``. It may draw matplotlib figures and may
        return text (printed, so nbval can check it) or any displayable object.
    static
        What the static book shows. ``None``: one call at the default values
        (see :func:`default_values`). A mapping: those values override the
        defaults. A sequence of mappings: one snapshot per mapping, in order.
    note
        In the static book, precede the output with a one-line note saying
        that the controls are live in Jupyter and which values are shown.
    **controls
        ``ipywidgets.interact`` abbreviations: ``(min, max[, step])`` for a
        slider, a list or dict for a dropdown, a bool for a checkbox, a widget,
        or ``ipywidgets.fixed(value)``. Only these parameters get a control;
        the others keep their defaults (``ipywidgets.interact`` would make a
        control for every parameter with a default).

    Returns
    -------
    None. Everything is displayed, as by ``ipywidgets.interact``; returning the
    box as well would show it twice when the call ends a cell.

    Notes
    -----
    The mode is chosen by :func:`building_book`, i.e. the environment variable
    ``VIBROCONTACT_BOOK_BUILD``; without it a kernel shows live widgets. Each
    snapshot closes the figures it created, so nothing is shown twice.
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

    import ipywidgets

    def shown(**values):
        _show_result(func(**values))

    shown.__name__ = getattr(func, "__name__", "shown")
    # Only the named controls, with func's defaults, so ipywidgets starts where
    # the static book does and makes no control for the other parameters.
    parameters = inspect.signature(func).parameters
    shown.__signature__ = inspect.Signature(
        [parameters[name].replace(kind=inspect.Parameter.KEYWORD_ONLY)
         if name in parameters else
         inspect.Parameter(name, inspect.Parameter.KEYWORD_ONLY)
         for name in controls])
    display(ipywidgets.interactive(shown, **controls))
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
