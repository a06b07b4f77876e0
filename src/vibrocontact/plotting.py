"""Small plotting helpers shared by the chapters (matplotlib; no state, return the axes)."""
from __future__ import annotations

import numpy as np


def convergence_axes(ax, steps, errors, *, label: str, order: float | None = None,
                     reference_order: int | None = 2, xlabel: str = r"time step $\Delta t$"):
    """Log-log error against step size, with the fitted order in the legend and a reference slope."""
    steps, errors = np.asarray(steps, float), np.asarray(errors, float)
    text = label if order is None else f"{label} (order {order:.2f})"
    ax.loglog(steps, errors, "o-", label=text)
    if reference_order is not None:
        ref = errors[-1] * (steps / steps[-1]) ** reference_order
        ax.loglog(steps, ref, "k:", lw=1, label=rf"slope {reference_order}")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("error")
    ax.legend()
    return ax


def history_axes(ax, t, computed, exact=None, *, ylabel: str, xlabel: str = "time $t$",
                 label: str = "integrate", exact_label: str = "exact"):
    """A time history with its exact solution dashed on top."""
    ax.plot(t, computed, lw=1.5, label=label)
    if exact is not None:
        ax.plot(t, exact, "k--", lw=1, label=exact_label)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.legend()
    return ax


# ---------------------------------------------------------------- method families

#: One colour and marker per method family, the same in every panel of the book (Siconos
#: always black plus). Variants of a family share them and differ by line style.
FAMILY_STYLE = {
    "constraint": dict(color="tab:blue", marker="o"),
    "coulomb-plus": dict(color="tab:cyan", marker="o"),
    "moreau-jean": dict(color="tab:orange", marker="s"),
    "penalty": dict(color="tab:purple", marker="X"),
    "arctan": dict(color="tab:green", marker="^"),
    "solve_ivp": dict(color="tab:red", marker="v"),
    "event-driven": dict(color="tab:brown", marker="D"),
    "siconos": dict(color="black", marker="P"),
}
#: Names of the families as the book writes them.
FAMILY_NAMES = {
    "constraint": "constraint (paper)", "coulomb-plus": "coulomb-plus (paper, law (20))",
    "moreau-jean": "Moreau–Jean", "penalty": "penalty", "arctan": "arctan",
    "solve_ivp": "solve_ivp", "event-driven": "event-driven", "siconos": "Siconos",
}
_VARIANT_LINES = ("-", "--", ":", "-.")
#: Smallest font of the book's figures [pt].
MIN_FONT = 9


def family_style(family: str, variant: int = 0) -> dict:
    """Matplotlib keywords of a family's ``variant``-th curve (colour, marker, line style).

    Unknown families get grey dots, so that a new family is visible but not mistaken for one
    of the known ones."""
    if not isinstance(variant, (int, np.integer)) or variant < 0:
        raise ValueError(f"variant must be an integer >= 0, got {variant!r}")
    base = FAMILY_STYLE.get(family, dict(color="0.5", marker="."))
    return dict(color=base["color"], marker=base["marker"],
                linestyle=_VARIANT_LINES[variant % len(_VARIANT_LINES)],
                markerfacecolor=base["color"] if variant % 2 == 0 else "white")


def work_precision_axes(curves, ax=None, targets=(), title: str | None = None,
                        legend: bool = True, fontsize: float = 10):
    """Log-log CPU time against relative error of work-precision curves.

    ``curves``: objects with ``label``, ``family``, ``error``, ``cpu`` and ``knob`` (e.g.
    :class:`vibrocontact.work_precision.Curve`); each curve in its family's
    :func:`family_style` (the variants of a family in turn). An exact hit is drawn at 1e-16.
    Dotted horizontal lines at ``targets``. Returns the axes.
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(7.0, 5.0))
    fontsize = max(float(fontsize), MIN_FONT)
    seen: dict = {}
    for c in curves:
        err, cpu = np.asarray(c.error, float), np.asarray(c.cpu, float)
        keep = np.isfinite(err) & np.isfinite(cpu) & (cpu > 0)
        k = seen.get(c.family, 0)
        seen[c.family] = k + 1
        if not keep.any():
            continue
        # joined in the order of the knob (coarse to fine), so that timing noise shows as
        # scatter, not as a line doubling back; without a knob, in order of CPU time
        knob = np.asarray(getattr(c, "knob", cpu), float)
        order = np.argsort(-knob[keep] if knob.shape == cpu.shape else cpu[keep],
                           kind="stable")
        ax.loglog(cpu[keep][order], np.maximum(err[keep][order], 1e-16), ms=6, label=c.label,
                  lw=2.2 if c.family in ("constraint", "coulomb-plus") else 1.3,
                  **family_style(c.family, k))
    for t in targets:
        ax.axhline(t, color="0.5", lw=0.9, ls=":")
    ax.set_xlabel("CPU time of the integration [s]", fontsize=fontsize)
    ax.set_ylabel("relative error", fontsize=fontsize)
    ax.tick_params(labelsize=fontsize)
    if title:
        ax.set_title(title, fontsize=fontsize + 1)
    if legend and ax.get_lines():
        ax.legend(fontsize=fontsize - 1 if fontsize - 1 >= MIN_FONT else MIN_FONT, loc="best")
    return ax


def family_legend(fig, families, fontsize: float = 10, **kwargs):
    """One legend for a whole figure: a line per family in its style (figure-level, so that
    every panel reads the same key). Returns the legend."""
    from matplotlib.lines import Line2D

    handles = [Line2D([], [], lw=1.6, ms=7, **family_style(f)) for f in families]
    labels = [FAMILY_NAMES.get(f, f) for f in families]
    kwargs.setdefault("loc", "outside lower center")
    kwargs.setdefault("ncols", min(len(handles), 4))
    return fig.legend(handles, labels, fontsize=max(float(fontsize), MIN_FONT), **kwargs)


def stability_map_axes(x, y, works, ax=None, xlabel: str = "dt", ylabel: str = "", line=None,
                       line_label: str | None = None, fontsize: float = 10):
    """A works/fails map on a log-log grid (``works[i, k]`` for ``y[i]``, ``x[k]``): green dots
    work, red crosses fail, with an optional theory line ``line(x)``. Returns the axes."""
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(6.0, 4.6))
    works = np.asarray(works, bool)
    x, y = np.asarray(x, float), np.asarray(y, float)
    if works.shape != (y.size, x.size):
        raise ValueError(f"works must have shape (len(y), len(x)) = {(y.size, x.size)}, "
                         f"got {works.shape}")
    fontsize = max(float(fontsize), MIN_FONT)
    X, Y = np.meshgrid(x, y)
    ax.scatter(X[works], Y[works], marker="o", color="tab:green", s=40, label="works")
    ax.scatter(X[~works], Y[~works], marker="x", color="tab:red", s=40, label="fails")
    if line is not None:
        xs = np.geomspace(x.min(), x.max(), 50)
        ax.plot(xs, line(xs), "k--", lw=1.3, label=line_label)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlim(x.min() / 1.5, x.max() * 1.5)
    ax.set_ylim(y.min() / 1.5, y.max() * 1.5)
    ax.set_xlabel(xlabel, fontsize=fontsize)
    ax.set_ylabel(ylabel, fontsize=fontsize)
    ax.tick_params(labelsize=fontsize)
    # outside, to the right: a map has no empty corner
    ax.legend(fontsize=fontsize, loc="upper left", bbox_to_anchor=(1.01, 1.0),
              borderaxespad=0.0)
    return ax


def per_step_axes(dofs, series: dict, ax=None, fontsize: float = 10, slope_line: bool = True):
    """Cost per step [us] against DOFs, log-log: ``series`` maps a family to its costs (NaN
    where not measured), each in its family's style; a dotted line of slope 1 through the
    first point of the first series (linear cost). Returns the axes."""
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(6.4, 4.6))
    dofs = np.asarray(dofs, float)
    fontsize = max(float(fontsize), MIN_FONT)
    for family, cost in series.items():
        cost = np.asarray(cost, float)
        keep = np.isfinite(cost)
        if keep.any():
            ax.loglog(dofs[keep], cost[keep], ms=7, lw=1.6, label=FAMILY_NAMES.get(family, family),
                      **family_style(family))
    if slope_line and series:
        first = np.asarray(next(iter(series.values())), float)
        if np.isfinite(first[0]):
            ax.loglog(dofs, first[0] * dofs / dofs[0], "k:", lw=1.2, label="slope 1 (linear)")
    ax.set_xlabel("degrees of freedom", fontsize=fontsize)
    ax.set_ylabel(r"cost per step [$\mu$s]", fontsize=fontsize)
    ax.tick_params(labelsize=fontsize)
    ax.legend(fontsize=fontsize, loc="best")
    return ax


def big_model_axes(tables: dict, axes=None, fontsize: float = 10):
    """Two log-log panels of :func:`vibrocontact.studies.big_models.size_table` rows against
    the DOFs: the loop's cost per DOF and step [ns] (left) and the peak memory of a call [MB]
    (right), one line per table (``tables`` maps a label to its rows, in the order drawn),
    with the set-up time of the first table's calls [ms, model and call] on the right one's
    twin axis. Returns the two axes."""
    import matplotlib.pyplot as plt
    from matplotlib.ticker import FuncFormatter

    if axes is None:
        _, axes = plt.subplots(1, 2, figsize=(11, 4.4), layout="constrained")
    cost_ax, memory_ax = axes
    fontsize = max(float(fontsize), MIN_FONT)
    for k, (label, rows) in enumerate(tables.items()):
        dofs = [r["dofs"] for r in rows]
        style = dict(marker="os^v"[k % 4], lw=1.6, ms=6, label=label)
        cost_ax.loglog(dofs, [r["ns_dof_step"] for r in rows], **style)
        memory_ax.loglog(dofs, [r["peak_mb"] for r in rows], **style)
    first = next(iter(tables.values()))
    setup_ax = memory_ax.twinx()
    setup_ax.loglog([r["dofs"] for r in first],
                    [1e3 * (r["model_s"] + r["setup_s"]) for r in first], "k:", marker="x",
                    lw=1.2, label=f"set-up [ms], {next(iter(tables))}")
    cost_ax.set_ylabel("loop cost per DOF and step [ns]", fontsize=fontsize)
    memory_ax.set_ylabel("peak memory of a call [MB]", fontsize=fontsize)
    setup_ax.set_ylabel("model + call set-up [ms]", fontsize=fontsize)
    # plain numbers on the twin axis, its 2s and 5s labelled too (a span of one or two decades)
    setup_ax.yaxis.set_major_formatter(FuncFormatter(lambda y, _: f"{y:g}"))
    setup_ax.yaxis.set_minor_formatter(FuncFormatter(
        lambda y, _: f"{y:g}" if f"{y:.0e}"[0] in "25" else ""))
    for ax in (cost_ax, memory_ax, setup_ax):
        ax.tick_params(labelsize=fontsize)
    for ax in (cost_ax, memory_ax):
        ax.set_xlabel("degrees of freedom", fontsize=fontsize)
    cost_ax.legend(fontsize=fontsize, loc="best")
    lines = memory_ax.get_lines() + setup_ax.get_lines()
    memory_ax.legend(lines, [line.get_label() for line in lines], fontsize=fontsize,
                     loc="upper left")
    return cost_ax, memory_ax
