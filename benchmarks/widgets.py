"""Cost of one slider move of the book's two live widgets, split into its parts.

For each scene (the UKP replay and the vibromotor view) a slider is dragged step by step from
its default to positions it has not had before (up, then on a fresh view down); each move
runs the widget's callback exactly as JupyterLab does (``vibrocontact.display.LiveControls``:
simulate, update the figure, render one PNG, replace the output). Printed per scene, as
medians over the moves, in ms:

* simulate: the scene's run (``view.simulate``);
* update: moving the data of the existing artists (``view.draw``);
* render: the PNG of the figure (``display.figure_png``: the view's ``LiveCanvas`` redraws
  the moving artists over its kept background, then ``display.encode_png`` encodes the pixels);
* total: the whole callback, measured separately through the widget (wall time), and its
  CPU time ("cpu", ``time.process_time``: on a machine shared with other work, the wall time
  grows with the load, the CPU time much less);
* back, b.cpu: the whole callback (wall and CPU time) when the slider then goes back over
  the same positions: a view that keeps its recent runs (the UKP replay) draws them without
  simulating again; "-" for a view that keeps none;
* bg/ax/lay: how many of the moves had to draw the figure's background again / draw only
  its axes again over the kept base (an axis with new limits) / solve the layout first.

Three reference columns show, in the same run, the render of earlier ways of drawing the
same figure: "full": the same view drawing into a plain Agg figure, every artist drawn and
the layout solved at every move; "new fig": the plain function draws a new pyplot figure
per move, rendered once; "+tight": that figure saved with ``bbox_inches="tight"`` (which
renders it twice; an earlier version of the widgets did this). Target: total <= 50 ms per move.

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


def _positions(controls, name, defaults, count, direction=1):
    """``count`` slider positions a drag reaches step by step from the default: 1, 2, ...
    steps up (``direction=1``) or down (``-1``)."""
    spec, start = controls[name], defaults[name]
    out = [float(f"{start + direction * k * spec.step:.12g}") for k in range(1, count + 1)]
    if not all(spec.low <= v <= spec.high for v in out):
        raise ValueError(f"{name}: no room for {count} steps from its default")
    return out


def _moves(view, controls, slider, moves):
    """Move ``slider`` to ``moves + 1`` new positions on ``view`` (the first a warm-up
    move); the medians (ms) of simulate, update and render of the moves."""
    defaults = vd.default_values(view, controls)
    positions = _positions(controls, slider, defaults, moves + 1)
    parts = {"simulate": [], "update": [], "render": []}
    for k in range(moves + 1):
        values = {**defaults, slider: positions[k]}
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
            parts["update"].append(t2 - t1)
            parts["render"].append(t3 - t2)
    return {name: _ms(v) for name, v in parts.items()}


def measure_view(view_class, controls, slider, moves):
    """Medians (ms) of simulate, update, render, total and back per move of the live widget,
    and the number of moves that laid the figure out again."""
    view = view_class()
    row = _moves(view, controls, slider, moves)
    # the whole callback, through the widget as the browser drives it, at positions that
    # neither view has had (a fresh view, the slider dragged the other way)
    view = view_class()
    defaults = vd.default_values(view, controls)
    positions = _positions(controls, slider, defaults, moves + 1, direction=-1)
    live = vd.LiveControls(view, controls, defaults, continuous_update=False)
    widget = live.controls[slider]
    widget.value = positions[0]  # warm-up move
    canvas = view.canvas
    layouts = canvas.background_draws, canvas.axes_draws, canvas.layouts
    totals, cpu = [], []
    for value in positions[1:]:
        t0, c0 = time.perf_counter(), time.process_time()
        widget.value = value  # runs the observer synchronously
        totals.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    assert live.calls == moves + 2, live.calls  # one draw on load, one per move
    assert live.output.outputs[0]["data"]["image/png"]
    layouts = (canvas.background_draws - layouts[0], canvas.axes_draws - layouts[1],
               canvas.layouts - layouts[2])
    back, back_cpu = [], []
    kept = getattr(view, "kept_runs_used", None)
    if kept is not None:  # and back over the same positions
        for value in positions[-2::-1]:
            t0, c0 = time.perf_counter(), time.process_time()
            widget.value = value
            back.append(time.perf_counter() - t0)
            back_cpu.append(time.process_time() - c0)
        assert view.kept_runs_used - kept == len(back), "the kept runs were not used"
    return row | {"total": _ms(totals), "cpu": _ms(cpu), "layouts": layouts,
                  "back": _ms(back) if back else None,
                  "back_cpu": _ms(back_cpu) if back else None}


def measure_full_draw(view_class, controls, slider, moves):
    """Median render (ms) when the same view draws into a plain Agg figure (all artists, the
    layout solved at every move)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    size = view_class().figure.get_size_inches()
    figure = Figure(figsize=size)
    FigureCanvasAgg(figure)
    return _moves(view_class(figure), controls, slider, moves)["render"]


def measure_function(func, controls, slider, moves, tight):
    """Median ms per move when ``func`` draws a new pyplot figure each time (the render only:
    the simulation is subtracted as measured in the same loop)."""
    defaults = vd.default_values(func, controls)
    positions = _positions(controls, slider, defaults, moves + 1)
    renders = []
    for k in range(moves + 1):
        plt.close("all")
        t0 = time.perf_counter()
        func(**{**defaults, slider: positions[k]}, draw=False)
        t1 = time.perf_counter()
        func(**{**defaults, slider: positions[k]})
        for number in plt.get_fignums():
            fig = plt.figure(number)
            if tight:
                fig.savefig(io.BytesIO(), format="png", bbox_inches="tight")
            else:
                vd.figure_png(fig)
            plt.close(fig)
        t2 = time.perf_counter()
        if k:
            renders.append((t2 - t1) - (t1 - t0))
    return _ms(renders)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--moves", type=int, default=9, help="slider moves per scene (9)")
    args = parser.parse_args(argv)
    if args.moves < 1:
        parser.error("--moves must be >= 1")
    vd.use_book_style()
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"Python {platform.python_version()}, matplotlib {matplotlib.__version__}")
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"median of {args.moves} slider moves per scene, ms; target total <= {TARGET_MS:g} ms; "
          f"load average {load:.1f}")
    print()
    header = (f"{'scene':16} {'slider':12} {'simulate':>9} {'update':>7} {'render':>7} "
              f"{'total':>7} {'cpu':>6} {'target':>7} {'back':>6} {'b.cpu':>6} {'bg/ax/lay':>11} | "
              f"{'full':>6} {'new fig':>8} {'+tight':>7}")
    print(header)
    print("-" * len(header))
    for name, view_class, controls, func, slider in SCENES:
        row = measure_view(view_class, controls, slider, args.moves)
        full = measure_full_draw(view_class, controls, slider, args.moves)
        plain = measure_function(func, controls, slider, args.moves, tight=False)
        tight = measure_function(func, controls, slider, args.moves, tight=True)
        verdict = "met" if row["total"] <= TARGET_MS else "MISSED"
        back = "-" if row["back"] is None else f"{row['back']:.1f}"
        back_cpu = "-" if row["back"] is None else f"{row['back_cpu']:.1f}"
        print(f"{name:16} {slider:12} {row['simulate']:9.1f} {row['update']:7.1f} "
              f"{row['render']:7.1f} {row['total']:7.1f} {row['cpu']:6.1f} {verdict:>7} "
              f"{back:>6} {back_cpu:>6} {'%d/%d/%d' % row['layouts']:>6} of {args.moves:<2} | "
              f"{full:6.1f} {plain:8.1f} {tight:7.1f}")
        print(f"{'':16} render: {full / row['render']:.1f}x cheaper than full, "
              f"{plain / row['render']:.1f}x than new fig, {tight / row['render']:.1f}x than "
              "+tight")
    print()
    print("full, new fig, +tight: the render of one move (ms) drawn those ways (see the "
          "module's docstring)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
