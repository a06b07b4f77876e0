"""Cost of one slider move of the book's two live widgets, split into its parts.

For each scene (the UKP replay and the vibromotor view) a slider is moved back and forth
between its default and the next position; each move runs the widget's callback exactly as
JupyterLab does (``vibrocontact.display.LiveControls``: simulate, update the figure, render
one PNG, replace the output). Printed per scene, as medians over the moves, in ms:

* simulate: the scene's run (``view.simulate``);
* draw: moving the data of the existing artists (``view.draw``);
* render: the one PNG of the figure (``display.figure_png``);
* total: the whole callback, measured separately through the widget.

Two reference rows show, in the same run, what a move costs when the callback draws a new
pyplot figure each time (the plain-function path of ``interact``) and when that figure is
also saved with ``bbox_inches="tight"`` (which renders it twice; the widgets did this
before). Target: total <= 50 ms per move at the defaults.

    .venv/bin/python benchmarks/widgets.py [--moves N]
"""

from __future__ import annotations

import argparse
import io
import os
import platform
import statistics
import time

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402

from vibrocontact import display as vd  # noqa: E402
from vibrocontact.scenes import ukp_plots, vibromotor_plots  # noqa: E402

TARGET_MS = 50.0

#: (scene, view class, controls, plain callback, the slider moved)
SCENES = (
    ("UKP replay", ukp_plots.ReplayView, ukp_plots.REPLAY_CONTROLS, ukp_plots.replay,
     "force_ratio"),
    ("vibromotor view", vibromotor_plots.SceneView, vibromotor_plots.VIEW_CONTROLS,
     vibromotor_plots.scene_view, "fy_ratio"),
)


def _ms(samples):
    return 1e3 * statistics.median(samples)


def _positions(controls, name, defaults):
    start = defaults[name]
    return [start, start + controls[name].step]


def measure_view(view_class, controls, slider, moves):
    """Medians (ms) of simulate, draw, render and total per move of the live widget."""
    view = view_class()
    defaults = vd.default_values(view, controls)
    positions = _positions(controls, slider, defaults)
    parts = {"simulate": [], "draw": [], "render": []}
    for k in range(moves + 1):
        values = {**defaults, slider: positions[k % 2]}
        t0 = time.perf_counter()
        result = view.simulate(**values)
        t1 = time.perf_counter()
        if isinstance(result, tuple):  # the vibromotor: (run, summary)
            view.draw(*result)
        else:
            view.draw(result)
        t2 = time.perf_counter()
        vd.figure_png(view.figure)
        t3 = time.perf_counter()
        if k:  # the first move warms caches
            parts["simulate"].append(t1 - t0)
            parts["draw"].append(t2 - t1)
            parts["render"].append(t3 - t2)
    # the whole callback, through the widget as the browser drives it
    live = vd.LiveControls(view_class(), controls, defaults, continuous_update=False)
    widget = live.controls[slider]
    totals = []
    for k in range(moves + 1):
        t0 = time.perf_counter()
        widget.value = positions[(k + 1) % 2]  # runs the observer synchronously
        if k:
            totals.append(time.perf_counter() - t0)
    assert live.calls == moves + 2, live.calls  # one draw on load, one per move
    assert live.output.outputs[0]["data"]["image/png"]
    return {name: _ms(v) for name, v in parts.items()} | {"total": _ms(totals)}


def measure_function(func, controls, slider, moves, tight):
    """Median ms per move when ``func`` draws a new pyplot figure each time."""
    defaults = vd.default_values(func, controls)
    positions = _positions(controls, slider, defaults)
    totals = []
    for k in range(moves + 1):
        t0 = time.perf_counter()
        func(**{**defaults, slider: positions[k % 2]})
        for number in plt.get_fignums():
            fig = plt.figure(number)
            if tight:
                fig.savefig(io.BytesIO(), format="png", bbox_inches="tight")
            else:
                vd.figure_png(fig)
            plt.close(fig)
        if k:
            totals.append(time.perf_counter() - t0)
    return _ms(totals)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--moves", type=int, default=9, help="slider moves per scene (9)")
    args = parser.parse_args(argv)
    if args.moves < 1:
        parser.error("--moves must be >= 1")
    vd.use_book_style()
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"Python {platform.python_version()}, matplotlib {matplotlib.__version__}")
    print(f"median of {args.moves} slider moves per scene, ms; target total <= {TARGET_MS:g} ms")
    print()
    header = (f"{'scene':16} {'slider':12} {'simulate':>9} {'draw':>7} {'render':>7} "
              f"{'total':>7} {'target':>7} {'new fig':>8} {'+tight':>8}")
    print(header)
    print("-" * len(header))
    for name, view_class, controls, func, slider in SCENES:
        row = measure_view(view_class, controls, slider, args.moves)
        plain = measure_function(func, controls, slider, args.moves, tight=False)
        tight = measure_function(func, controls, slider, args.moves, tight=True)
        verdict = "met" if row["total"] <= TARGET_MS else "MISSED"
        print(f"{name:16} {slider:12} {row['simulate']:9.1f} {row['draw']:7.1f} "
              f"{row['render']:7.1f} {row['total']:7.1f} {verdict:>7} {plain:8.1f} {tight:8.1f}")
    print()
    print("new fig: a new pyplot figure per move, rendered once; +tight: the same saved with "
          "bbox_inches='tight' (two renders)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
