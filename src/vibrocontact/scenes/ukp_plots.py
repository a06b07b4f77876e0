"""Figures, animation and widget callback of Scene A, the controlled contact pair (UKP).

All quantities are the paper's dimensionless ones (see :mod:`vibrocontact.scenes.ukp`):
time ``t~ = t sqrt(k/m)``, displacement ``U~ = U mu sqrt(k/m)/P``, velocity ``U'~ = U' mu/P``.
Every function returns the matplotlib figure (or animation) it made, so a notebook shows it
and a test can inspect it.
"""
from __future__ import annotations

import inspect
import math
from collections import OrderedDict
from dataclasses import dataclass, replace

import numpy as np
from matplotlib.ticker import MaxNLocator

from .. import ContactSolverError, friction_laws
from ..display import Choice, Slider
from .live_canvas import (TICK_BINS, BackdropAnimation, LiveCanvas, axis_label,
                          fit_caller_figure, round_limits)
from .ukp import (
    DEFAULT_DAMPING,
    DEFAULT_ELEMENTS,
    DEFAULT_VELOCITY_SCALE,
    PAPER_KF_FN,
    SLIP,
    STICK,
    UKPRun,
    first_elastic_frequency,
    ukp,
)

STICK_COLOUR = "tab:blue"
SLIP_COLOUR = "tab:red"
OPEN_COLOUR = "0.8"


def _plt():
    import matplotlib.pyplot as plt
    return plt


def _shade_burst(ax, run: UKPRun):
    if run.burst_duration > 0:
        ax.axvspan(0, run.burst_duration, color="0.92", zorder=0, lw=0)


def plot_fig2(runs, labels=None):
    """Paper's Fig. 2: right-end displacement and velocity, and the mean velocity, per model.

    ``runs``: a list of :class:`UKPRun` (the paper: 1, 10 and 20 elements). One row per run;
    left: ``U~_N`` (curve 1) and ``U'~_N`` (curve 2); right: the mean velocity
    ``(U'~_1 + U'~_N)/2`` (curve 3) on its own scale (it is some twenty times smaller). The
    burst is shaded; the dot marks the first stop ``(T_max, psi_max)``.
    """
    plt = _plt()
    labels = labels or [f"{r.parameters['elements']} FE" for r in runs]
    fig, axes = plt.subplots(len(runs), 2, figsize=(9.0, 2.4 * len(runs)), sharex=True,
                             squeeze=False)
    for row, (run, label) in enumerate(zip(runs, labels)):
        left, right = axes[row]
        _shade_burst(left, run)
        _shade_burst(right, run)
        left.plot(run.t, run.right_displacement, label=r"1: $\tilde U_N$")
        left.plot(run.t, run.right_velocity, lw=0.9, label=r"2: $\dot{\tilde U}_N$")
        if run.started and np.isfinite(run.t_max):
            left.plot(run.t_max, run.psi_max, "ko", ms=4,
                      label=rf"stop: $\psi_{{max}}$ = {run.psi_max:.3f}")
        left.set_ylabel(f"{chr(97 + row)}) {label}")
        right.plot(run.t, run.mean_velocity, color="tab:green",
                   label=r"3: $(\dot{\tilde U}_1 + \dot{\tilde U}_N)/2$")
        right.axhline(0, color="k", lw=0.6)
        right.set_ylabel("mean velocity")
        if row == 0:
            left.legend(loc="upper left", fontsize=8, ncol=3)
            right.legend(loc="upper right", fontsize=8)
        elif run.started and np.isfinite(run.t_max):
            left.legend(loc="upper left", fontsize=8, handles=left.get_lines()[2:])
    for ax in axes[-1]:
        ax.set_xlabel(r"time $\tilde t = t\sqrt{k/m}$")
    fig.suptitle("Fig. 2 replay: one step of the UKP (shaded: the five-period burst)")
    return fig


def _state_bars(run: UKPRun, states, code, y: float) -> np.ndarray:
    """Rectangles of the time spans in which ``states == code``, at row ``y``: an array
    ``(spans, 4, 2)`` of their corners ``(t~, row)``, counter-clockwise from the lower left;
    a span is at least ``run.dt`` wide."""
    mask = np.concatenate([[False], states == code, [False]])
    edges = np.flatnonzero(np.diff(mask.astype(np.int8)))
    start, stop = edges[0::2], edges[1::2]
    t0 = run.t[start]
    t1 = t0 + np.maximum(run.t[stop - 1] - t0, run.dt)
    bars = np.empty((start.size, 4, 2))
    bars[:, (0, 3), 0] = t0[:, None]
    bars[:, (1, 2), 0] = t1[:, None]
    bars[:, :2, 1] = y - 0.3
    bars[:, 2:, 1] = y + 0.3
    return bars


_TIMELINE_ROWS = ((1.0, "left"), (0.0, "right"))
TIME_LABEL = r"time $\tilde t$"
#: The timeline's bars ``(end, state code)`` in the order they are drawn, and their colours.
_BAR_KEYS = tuple((end, code) for _, end in _TIMELINE_ROWS for code in (STICK, SLIP))
_BAR_COLOURS = {STICK: STICK_COLOUR, SLIP: SLIP_COLOUR}


def _timeline_axes(ax, xlabel: bool = True, merged: bool = False):
    """Empty stick/slip bars on ``ax`` with the timeline's ticks and legend; returns the bars:
    a dict of one ``PolyCollection`` per ``(end, state code)``, or with ``merged=True`` one
    collection for all of them (:func:`_set_merged_timeline`: the same pixels, one
    collection's drawing overhead instead of four).

    ``xlabel=False`` leaves the time label to the caller (a live view places its own)."""
    from matplotlib.collections import PolyCollection
    from matplotlib.patches import Patch

    if merged:
        bars = ax.add_collection(PolyCollection([], edgecolors="none"), autolim=False)
    else:
        bars = {key: ax.add_collection(PolyCollection([], facecolors=_BAR_COLOURS[key[1]],
                                                      edgecolors="none"), autolim=False)
                for key in _BAR_KEYS}
    ax.set_yticks([0, 1], ["right end", "left end"])
    if xlabel:
        ax.set_xlabel(TIME_LABEL)
    ax.set_ylim(-0.5, 1.5)
    ax.grid(False)
    ax.legend(handles=[Patch(color=STICK_COLOUR, label="stick"),
                       Patch(color=SLIP_COLOUR, label="slip")],
              loc="upper right", ncol=2, fontsize=8, bbox_to_anchor=(1.0, 1.35))
    return bars


def _timeline_verts(run: UKPRun) -> dict:
    """The stick/slip rectangles of both ends, per ``(end, state code)``."""
    verts = {}
    for y, end in _TIMELINE_ROWS:
        states = run.left_state if end == "left" else run.right_state
        for code in (STICK, SLIP):
            verts[end, code] = _state_bars(run, states, code, y)
    return verts


def _set_timeline(bars, run: UKPRun):
    for key, verts in _timeline_verts(run).items():
        bars[key].set_verts(verts)


def _set_merged_timeline(bars, verts: dict) -> None:
    """Show the rectangles ``verts`` (:func:`_timeline_verts`) in the one collection ``bars``
    of ``_timeline_axes(..., merged=True)``: drawn in the order of :data:`_BAR_KEYS`, as the
    four collections of the unmerged timeline are."""
    from matplotlib.colors import to_rgba_array

    bars.set_verts(np.concatenate([verts[key] for key in _BAR_KEYS]))
    bars.set_facecolor(np.repeat(to_rgba_array([_BAR_COLOURS[code] for _, code in _BAR_KEYS]),
                                 [len(verts[key]) for key in _BAR_KEYS], axis=0))


def plot_timeline(run: UKPRun, ax=None):
    """Stick (blue) / slip (red) timeline of the two ends of the rod."""
    plt = _plt()
    if ax is None:
        fig, ax = plt.subplots(figsize=(8.0, 2.4))
    else:
        fig = ax.figure
    bars = _timeline_axes(ax)
    _set_timeline(bars, run)
    ax.set_xlim(run.t[0], run.t[-1])
    return fig


def plot_frequency_response(omegas, linear, steps, elements_of_interest=None):
    """Amplitude-frequency characteristics: linear stretch amplitude and the step, vs ``omega~``.

    ``linear``: ``{elements: amplitudes}`` on ``omegas``
    (:func:`~vibrocontact.scenes.ukp.linear_amplitude`);
    ``steps``: ``{elements: (omega_values, psi_max)}`` from simulations. Vertical lines: the
    first elastic mode of each model and the paper's resonance ``omega~ = 1``.
    """
    plt = _plt()
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(9.5, 3.6))
    for i, (elements, amp) in enumerate(linear.items()):
        colour = f"C{i}"
        ax1.plot(omegas, amp, color=colour, label=f"{elements} FE")
        ax1.axvline(first_elastic_frequency(elements), color=colour, ls=":", lw=1)
    ax1.set_xlabel(r"$\tilde\omega = \omega\sqrt{m/k}$")
    ax1.set_ylabel(r"$|\tilde U_1 - \tilde U_N|$ (no friction)")
    ax1.set_title("linear response of the free rod")
    ax1.legend()
    for i, (elements, (w, psi)) in enumerate(steps.items()):
        ax2.plot(w, psi, "o-", ms=3, color=f"C{i}", label=f"{elements} FE")
        ax2.axvline(first_elastic_frequency(elements), color=f"C{i}", ls=":", lw=1)
    ax2.axvline(1.0, color="k", lw=0.8, label=r"paper: $\tilde\omega = 1$")
    ax2.set_xlabel(r"$\tilde\omega$")
    ax2.set_ylabel(r"step $\psi_{max}$")
    ax2.set_title("step of a five-period burst")
    ax2.legend(fontsize=8)
    return fig


def plot_damping_forms(runs_by_form):
    """Rod displacement histories for each damping form (``{label: [runs]}``)."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7.5, 3.6))
    styles = ["-", "--", ":", "-."]
    for i, (form, runs) in enumerate(runs_by_form.items()):
        for k, run in enumerate(runs):
            ax.plot(run.t, run.displacement, color=f"C{i}", ls=styles[k % 4],
                    label=f"{form}, {run.parameters['elements']} FE: "
                          rf"$\psi_{{max}}$ = {run.psi_max:.2f}")
    ax.set_xlabel(r"time $\tilde t$")
    ax.set_ylabel(r"rod displacement $(\tilde U_1 + \tilde U_N)/2$")
    ax.legend(fontsize=8)
    return fig


def plot_model_size(study, tolerance=0.01):
    """``psi_max``, its error against the converged value, and the wall time, per model size.

    ``study``: the dict of :func:`~vibrocontact.scenes.ukp.model_size_study`.
    """
    plt = _plt()
    fig, axes = plt.subplots(1, 3, figsize=(11.0, 3.5))
    elements = study["elements"]
    for j, spp in enumerate(study["steps_per_period"]):
        label = f"{spp} steps/period"
        axes[0].plot(elements, study["psi_max"][:, j], "o-", ms=3, label=label)
        axes[1].semilogy(elements, np.maximum(study["relative_error"][:, j], 1e-5), "o-", ms=3,
                         label=label)
        axes[2].semilogy(elements, 1e3 * study["wall_time"][:, j], "o-", ms=3, label=label)
    axes[0].axhline(study["reference_psi_max"], color="k", lw=0.8, label="converged")
    axes[0].set_ylabel(r"$\psi_{max}$")
    axes[1].axhline(tolerance, color="k", lw=0.8, ls="--", label=f"{100 * tolerance:g} %")
    axes[1].set_ylabel(r"$|\psi_{max} - \psi_{ref}|/\psi_{ref}$")
    axes[2].set_ylabel("wall time per run [ms]")
    for ax in axes:
        ax.set_xscale("log")
        ax.set_xlabel("number of elements")
    axes[0].legend(fontsize=7)
    axes[1].legend(fontsize=7)
    return fig


def plot_friction_family(gammas=(0, 20, 40, 60, 80), velocity_scale=1.0, v_max=None,
                         a=3 / 7, b=4 / 7, beta=10.0):
    """Paper's Fig. 3: the family (20), ``|F_T|/(k_f F_N)`` against the slip velocity.

    Calls :func:`vibrocontact.friction_laws.family20` (no re-implementation). The velocity axis
    is in the scene's ``U'~`` units; ``beta`` acts on ``velocity_scale * v``. Marked: the
    extremum ``v*`` and the second zero of the bracket.
    """
    plt = _plt()
    v_star, _ = friction_laws.family20_extremum(a, b, beta, velocity_scale)
    v_zero = friction_laws.family20_bracket_zero(a, b, beta, velocity_scale)
    v_max = 2.5 * v_zero if v_max is None else v_max
    v = np.linspace(1e-9, v_max, 600)
    fig, ax = plt.subplots(figsize=(6.4, 3.8))
    for i, g in enumerate(gammas):
        force = -friction_laws.family20(v, 1.0, g, a, b, beta, velocity_scale)
        ax.plot(v, force, label=rf"{i + 1}: $\gamma$ = {g:g}")
    ax.set_ylim(-1.0, 1.15 * (1 + max(gammas) * (1 - 2 * math.sqrt(a * b))))
    ax.axvline(v_star, color="k", ls=":", lw=0.8)
    ax.axvline(v_zero, color="k", ls="--", lw=0.8)
    ax.text(v_star, -0.9, r" $v^*$", va="bottom")
    ax.text(v_zero, -0.9, " bracket = 0", va="bottom")
    ax.axhline(0, color="k", lw=0.6)
    ax.set_xlabel(r"slip velocity $\dot{\tilde x}$ (scene units)")
    ax.set_ylabel(r"$|F_T|/(k_f F_N)$")
    ax.set_title(f"Fig. 3: family (20), a = {a:.3g}, b = {b:.3g}, beta = {beta:g}, "
                 f"scale {velocity_scale:g}", fontsize=9)
    ax.legend(fontsize=8)
    return fig


def plot_fig4(alpha_sweep, gamma_sweeps, breakdown=None, alpha_gamma=40):
    """Paper's Fig. 4: ``psi_max`` and ``T_max`` against alpha (a) and against gamma (b).

    ``alpha_sweep``: a :func:`~vibrocontact.scenes.ukp.sweep` over alpha (at ``gamma =
    alpha_gamma``); ``gamma_sweeps``: ``{label: sweep over gamma}`` (e.g. one per velocity
    scale); ``breakdown``: ``{label: gamma threshold}`` marked by vertical lines. Runs that did
    not come to rest (breakdown) have no ``psi_max`` and are marked at the axis bottom.
    """
    plt = _plt()
    fig, axes = plt.subplots(2, 2, figsize=(10.0, 6.0), sharex="col")
    (a_psi, b_psi), (a_t, b_t) = axes
    a_psi.plot(alpha_sweep["values"], alpha_sweep["psi_max"], "o-", ms=4)
    a_t.plot(alpha_sweep["values"], alpha_sweep["t_max"], "s-", ms=4, color="C1")
    a_psi.set_title(rf"a) against $\alpha$ ($\gamma$ = {alpha_gamma:g})")
    a_t.set_xlabel(r"modulation depth $\alpha$")
    for i, (label, s) in enumerate(gamma_sweeps.items()):
        colour = f"C{i}"
        b_psi.plot(s["values"], s["psi_max"], "o-", ms=4, color=colour, label=label)
        b_t.plot(s["values"], s["t_max"], "s-", ms=4, color=colour, label=label)
        broke = ~s["at_rest"] & ~s["failed"]
        if broke.any():
            b_psi.plot(s["values"][broke], np.zeros(broke.sum()), "x", color=colour, ms=7,
                       clip_on=False)
        if breakdown and label in breakdown and np.isfinite(breakdown[label]):
            for ax in (b_psi, b_t):
                ax.axvline(breakdown[label], color=colour, ls="--", lw=1)
    b_psi.set_title(r"b) against $\gamma$ ($\alpha$ = 0); x: no rest (breakdown)")
    b_t.set_xlabel(r"$\gamma$ of (20)")
    b_psi.legend(fontsize=8)
    for ax in (a_psi, b_psi):
        ax.set_ylabel(r"step $\psi_{max}$")
        ax.set_ylim(bottom=0)
    for ax in (a_t, b_t):
        ax.set_ylabel(r"$T_{max}$")
    return fig


# ------------------------------------------------------------------ animation


def animate_step(run: UKPRun, frames: int | None = None, rod_length: float = 6.0,
                 dpi: int = 60, interval_ms: int = 80, frames_per_period: int = 8):
    """``FuncAnimation`` of the rod stepping along the plate; ends coloured stick/slip.

    The frames are ``frames_per_period`` per drive period ``2 pi/omega~`` (8: the vibration
    of the ends is resolved, not aliased as it is with a few frames per period). ``frames``
    (``None``: until one period after the rod comes to rest, at most 200) is the number of
    frames, so the animation shows the first ``frames/frames_per_period`` periods: the
    burst, then the slide after it. The rod is drawn ``rod_length`` long (in
    displacement units ``U~``, so the nodal displacements, elastic and rigid, are to scale
    against each other but the rod's length is not); each node sits at ``x_i + u_i(t)``.
    Below it, the envelope: the right end ``U~_N`` and the rod displacement over the whole
    run (grey), the animated stretch shaded, and the part shown so far in colour. Embed with
    :func:`vibrocontact.display.animation_html` (which closes the figure). Saving draws
    the figure's static parts (axes, ticks, labels, the envelope) once, as one image
    behind the moving artists, and keeps its layout fixed while the frames are drawn.
    """
    plt = _plt()

    period = 2 * math.pi / run.parameters["omega"]
    if frames is None:
        end = run.rest_time + period if np.isfinite(run.rest_time) else run.t[-1]
        frames = min(200, int(math.ceil(end / period * frames_per_period)) + 1)
    if int(frames) < 1 or int(frames_per_period) < 2:
        raise ValueError(f"frames must be >= 1 and frames_per_period >= 2, got {frames!r}, "
                         f"{frames_per_period!r}")
    frames = int(frames)
    u = run.result.u
    n = u.shape[1]
    x0 = np.linspace(0.0, rod_length, n)
    t_shown = min(run.t[-1], frames * period / frames_per_period)
    times = run.t[0] + np.arange(frames) * (period / frames_per_period)
    idx = np.unique(np.searchsorted(run.t, times[times <= t_shown + 1e-12]).clip(0, len(run.t) - 1))
    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(6.0, 3.4), dpi=dpi,
                                  gridspec_kw={"height_ratios": [1.2, 1]})
    lo = min(u.min(), 0.0) - 0.3
    hi = rod_length + max(u.max(), 0.0) + 0.3
    ax.set_xlim(lo, hi)
    ax.set_ylim(-0.6, 0.8)
    ax.axhspan(-0.6, -0.12, color="0.75")  # the plate
    ax.set_yticks([])
    ax.grid(False)
    ax.set_xlabel(r"position $x + \tilde U$")
    (rod,) = ax.plot([], [], "-", color="0.3", lw=6, solid_capstyle="butt")
    (nodes,) = ax.plot([], [], "|", color="k", ms=8)
    ends = ax.scatter([0, 0], [-0.05, -0.05], s=90, marker="s", zorder=3)
    ax.annotate("", xy=(hi - 0.05, 0.5), xytext=(hi - 1.0, 0.5),
                arrowprops={"arrowstyle": "->", "lw": 1.5})
    ax.text(hi - 1.0, 0.58, "F", fontsize=9)
    label = ax.text(lo + 0.1, 0.55, "", fontsize=9)
    ax2.axvspan(run.t[0], run.t[idx[-1]], color="0.93", lw=0, zorder=0)
    ax2.plot(run.t, run.right_displacement, color="0.8", lw=0.8)
    ax2.plot(run.t, run.displacement, color="0.55", lw=1.0)
    (trace_end,) = ax2.plot([], [], color="C1", lw=0.9, label=r"$\tilde U_N$")
    (trace,) = ax2.plot([], [], color="C0", label="rod")
    ax2.set_xlim(run.t[0], run.t[-1])
    both = np.concatenate([run.displacement, run.right_displacement])
    ax2.set_ylim(min(both.min(), 0) - 0.05, both.max() * 1.1 + 0.05)
    ax2.set_xlabel(r"time $\tilde t$")
    ax2.set_ylabel(r"$\tilde U$")
    ax2.legend(fontsize=7, loc="lower right", ncol=2)
    colour = {STICK: STICK_COLOUR, SLIP: SLIP_COLOUR}

    def draw(k):
        i = idx[k]
        x = x0 + u[i]
        rod.set_data(x, np.full(n, 0.1))
        nodes.set_data(x, np.full(n, 0.1))
        ends.set_offsets([[x[0], -0.05], [x[-1], -0.05]])
        ends.set_color([colour.get(int(run.left_state[i]), OPEN_COLOUR),
                        colour.get(int(run.right_state[i]), OPEN_COLOUR)])
        trace.set_data(run.t[: i + 1], run.displacement[: i + 1])
        trace_end.set_data(run.t[: i + 1], run.right_displacement[: i + 1])
        phase = "burst" if run.t[i] < run.burst_duration else "free"
        label.set_text(f"t = {run.t[i]:5.1f} ({phase})   U = {run.displacement[i]:.3f}")
        return rod, nodes, ends, trace, trace_end, label

    return BackdropAnimation(fig, draw, (rod, nodes, ends, trace, trace_end, label),
                              frames=len(idx), interval=interval_ms)


# ------------------------------------------------------------------ widget

#: The sliders of the chapter's replay: symbol, unit and range of each parameter of
#: :func:`replay`. The book and the corner test both use this dict, so the test covers the
#: real slider range; every default lies on its slider's grid (tests/test_scene_plots.py).
REPLAY_CONTROLS = dict(
    elements=Slider(1, 40, 1, "N (elements)"),
    kf_fn=Slider(0.005, 0.05, 0.001, "k<sub>f</sub>F<sub>N</sub> per foot"),
    force_ratio=Slider(0.0, 2.5, 0.05, "F\u0303 / k<sub>f</sub>F<sub>N</sub>"),
    omega=Slider(0.5, 1.5, 0.01, "\u03c9\u0303 (drive)"),
    periods=Slider(0, 20, 1, "burst (periods)"),
    alpha=Slider(0.0, 1.0, 0.05, "\u03b1<sub>N</sub> (F<sub>N</sub> modulation)"),
    gamma=Slider(0.0, 100.0, 5.0, "\u03b3<sub>V</sub> (friction law)", ".0f"),
    damping=Slider(0.02, 0.3, 0.01, "\u03bc\u0303 (damping)"),
    damping_form=Choice(["mass", "stiffness"], "C \u221d"),
    velocity_scale=Slider(0.001, 0.1, 0.01, "velocity unit (m/s)", ".2g", log=True))


def _simulate_replay(elements, kf_fn, force_ratio, omega, periods, alpha, gamma, damping,
                     damping_form, velocity_scale, rest_by=None):
    """The run of :func:`replay`, or the message that says why there is none. ``rest_by``:
    a guess of when the rod is at rest (:func:`~vibrocontact.scenes.ukp.ukp`; the run is the
    same with any guess)."""
    try:
        return ukp(elements=int(elements), kf_fn=kf_fn, force=force_ratio * kf_fn, omega=omega,
                   periods=periods, alpha=alpha, gamma=gamma, damping=damping,
                   damping_form=damping_form, velocity_scale=velocity_scale, rest_by=rest_by)
    except (ValueError, ContactSolverError, FloatingPointError) as error:
        # a widget must not die on one bad combination of sliders
        return f"no result for these values: {error}"


def time_range(t_end: float) -> tuple[float, float]:
    """``(0, T)``: the replay's time axis, ``T >= t_end`` the next multiple of a round step
    (1, 2 or 5 times a power of ten, at most a tenth of ``t_end``); e.g. 105 -> 120."""
    if not (math.isfinite(t_end) and t_end > 0):
        raise ValueError(f"t_end must be a positive finite time, got {t_end!r}")
    step = 10.0 ** math.floor(math.log10(t_end / 10))
    for factor in (1, 2, 5, 10):
        if t_end / (factor * step) <= 10:
            break
    step *= factor
    return 0.0, float(f"{math.ceil(t_end / step - 1e-9) * step:.12g}")


#: Runs a :class:`ReplayView` keeps, most recent first (only what it shows: about 0.4 MB a
#: run at the defaults): a slider moved back to a value it had costs the render only.
REPLAY_KEPT_RUNS = 32
#: A :class:`ReplayView` guesses that a run is at rest by this many times the end of the
#: last run, if that one came to rest (``rest_by`` of :func:`~vibrocontact.scenes.ukp.ukp`: a slider
#: moved a step changes that end by a few per cent; a wrong guess costs a discarded run).
REPLAY_REST_GUESS = 1.5


@dataclass(frozen=True)
class ShownRun:
    """What the replay shows of one :class:`UKPRun` (the rest of the run is not kept).

    ``t``: the times shown (a breakdown's runaway part is left out); ``end_displacement``,
    ``end_velocity``: ``U~_N``, ``U'~_N``; ``mean_velocity``: ten times the mean velocity (as
    plotted); ``stop``: ``(T_max, psi_max)`` or ``None``; ``bars``: the stick/slip rectangles
    per ``(end, state)``; ``burst_duration``; ``t_end``: the run's last time; ``text``: the
    text line of the run.
    """

    t: np.ndarray
    end_displacement: np.ndarray
    end_velocity: np.ndarray
    mean_velocity: np.ndarray
    stop: tuple | None
    bars: dict
    burst_duration: float
    t_end: float
    text: str

    @classmethod
    def of(cls, run: UKPRun) -> ShownRun:
        # a breakdown runs away to huge speeds: only the part before it is shown
        shown = np.abs(run.right_velocity) < 1e3
        bars = _timeline_verts(run)
        stop = (run.t_max, run.psi_max) if run.started and np.isfinite(run.t_max) else None
        return cls(t=run.t[shown], end_displacement=run.right_displacement[shown],
                   end_velocity=run.right_velocity[shown],
                   mean_velocity=10 * run.mean_velocity[shown], stop=stop, bars=bars,
                   burst_duration=float(run.burst_duration), t_end=float(run.t[-1]),
                   text=_replay_text(run))


class ReplayView:
    """The replay's figure, drawn once and updated in place: the chapter's live widget.

    ``view(**values)`` takes the arguments of :func:`replay`, runs the scene and moves the
    data of the existing lines, burst shading and stick/slip bars of ``view.figure``, then
    returns the text line. ``view.figure`` is a matplotlib ``Figure`` that pyplot does not
    manage (a notebook never shows it by itself); :func:`vibrocontact.display.interact`
    renders it once per slider move::

        interact(ReplayView(), **REPLAY_CONTROLS)

    Its canvas is a :class:`~vibrocontact.scenes.live_canvas.LiveCanvas`: the layout, the
    legends, the axis labels, the timeline's row labels and both axes' ticks and grid are
    drawn once, and a move redraws the curves and bars only (and the background when the
    round limits of an axis change, see :func:`time_range` and
    :func:`~vibrocontact.scenes.live_canvas.round_limits`). Given a ``figure`` (e.g. a pyplot
    one, as :func:`replay` does), the view draws into it with the same layout and leaves its
    canvas alone. ``simulate`` and ``draw`` are the two halves of a call (for timing them apart).
    The view keeps what it showed of the last :data:`REPLAY_KEPT_RUNS` runs, so a slider
    moved back to an earlier value is drawn without simulating again (``kept_runs_used``
    counts those moves; the text line then says that the run was kept). After a run that came
    to rest, a new run is first integrated to :data:`REPLAY_REST_GUESS` times its end
    (``rest_by`` of :func:`~vibrocontact.scenes.ukp.ukp`: the same run, on a shorter grid).
    """

    def __init__(self, figure=None):
        live = figure is None
        if live:
            from matplotlib.figure import Figure

            figure = Figure(figsize=(8.0, 4.6))
        self.figure = figure
        ax, ax2 = figure.subplots(2, 1, sharex=True, gridspec_kw={"height_ratios": [2.2, 1]})
        self.axes = (ax, ax2)
        self.burst = ax.axvspan(0.0, 1.0, color="0.92", zorder=0, lw=0)
        (self.end_displacement,) = ax.plot([], [], label=r"$\tilde U_N$")
        (self.end_velocity,) = ax.plot([], [], lw=0.8, label=r"$\dot{\tilde U}_N$")
        (self.mean_velocity,) = ax.plot([], [], lw=0.8, label="10 x mean velocity")
        (self.stop,) = ax.plot([], [], "ko", ms=4)
        self.message = ax.text(0.5, 0.5, "", transform=ax.transAxes, ha="center", va="center",
                               wrap=True)
        # above the axes, where no curve runs under it
        ax.legend(fontsize=8, ncol=3, loc="lower left", bbox_to_anchor=(0.0, 1.0),
                  borderaxespad=0.5)
        self.bars = _timeline_axes(ax2, xlabel=False, merged=True)
        self.labels = [axis_label(ax, "y", "right end"), axis_label(ax2, "x", TIME_LABEL)]
        ax.yaxis.set_major_locator(MaxNLocator(TICK_BINS))
        # the time axis runs from 0 to a round time after the run's end (time_range), and
        # the value axis between two of its ticks (round_limits): the same for most moves,
        # set by draw only when they change, so that these axes stay in the canvas'
        # background
        for axes in self.axes:
            axes.set_autoscalex_on(False)
        ax.set_autoscaley_on(False)
        # the timeline's rows ("right end", "left end") never move: part of the background
        self.canvas = LiveCanvas(figure, static=[self.burst, ax.xaxis, ax.yaxis, ax2.xaxis,
                                                 ax2.yaxis], labels=self.labels) if live \
            else None
        self._kept = OrderedDict()
        self.kept_runs_used = 0
        self._rest_end = None  # t~ at which the last run stopped, if it came to rest

    def simulate(self, **values):
        """What the view shows of the scene's run at ``values`` (those of :func:`replay`): a
        :class:`ShownRun`, or a message string; a run kept from an earlier call is reused."""
        values = {**_REPLAY_DEFAULTS, **values}
        key = tuple(sorted(values.items()))
        if key in self._kept:
            self._kept.move_to_end(key)
            self.kept_runs_used += 1
            shown = self._kept[key]
            if isinstance(shown, ShownRun):
                return replace(shown, text=f"{shown.text}, kept from an earlier move")
            return shown
        guess = None if self._rest_end is None else REPLAY_REST_GUESS * self._rest_end
        run = _simulate_replay(**values, rest_by=guess)
        if isinstance(run, UKPRun):
            # a run that did not come to rest (a slide, a breakdown) says nothing of when the
            # next one will: no guess until a run comes to rest again
            self._rest_end = float(run.t[-1]) if run.at_rest else None
        shown = run if isinstance(run, str) else ShownRun.of(run)
        self._kept[key] = shown
        if len(self._kept) > REPLAY_KEPT_RUNS:
            self._kept.popitem(last=False)
        return shown

    def draw(self, run) -> None:
        """Show ``run`` (a :class:`UKPRun` or :class:`ShownRun`, or a message string: empty
        axes with the text)."""
        if isinstance(run, UKPRun):
            run = ShownRun.of(run)
        lines = (self.end_displacement, self.end_velocity, self.mean_velocity, self.stop)
        ax = self.axes[0]
        if isinstance(run, str):
            for line in lines:
                line.set_data([], [])
            if self.burst.get_visible():
                self.burst.set_visible(False)
            self.bars.set_verts([])
            self.message.set_text(run)
        else:
            self.message.set_text("")
            # the shading lies under the grid: part of the background, touched only when
            # the burst changes
            if not self.burst.get_visible() or self.burst.get_width() != run.burst_duration:
                self.burst.set_visible(run.burst_duration > 0)
                self.burst.set_width(run.burst_duration)
            self.end_displacement.set_data(run.t, run.end_displacement)
            self.end_velocity.set_data(run.t, run.end_velocity)
            self.mean_velocity.set_data(run.t, run.mean_velocity)
            if run.stop is not None:
                self.stop.set_data([run.stop[0]], [run.stop[1]])
            else:
                self.stop.set_data([], [])
            _set_merged_timeline(self.bars, run.bars)
            span = time_range(run.t_end)
            if ax.get_xlim() != span:
                ax.set_xlim(span)  # shared by the timeline
            lows, highs = zip(*[(y.min(), y.max()) for y in (
                run.end_displacement, run.end_velocity, run.mean_velocity)])
            values = round_limits(min(lows), max(highs))
            if ax.get_ylim() != values:
                ax.set_ylim(values)
        if self.canvas is None:  # a figure of the caller's: lay it out for its next draw
            fit_caller_figure(self.figure, self.labels)

    def __call__(self, elements: int = DEFAULT_ELEMENTS, kf_fn: float = PAPER_KF_FN,
                 force_ratio: float = 0.5, omega: float = 1.0, periods: int = 5,
                 alpha: float = 0.0, gamma: float = 0.0, damping: float = DEFAULT_DAMPING,
                 damping_form: str = "mass",
                 velocity_scale: float = DEFAULT_VELOCITY_SCALE) -> str:
        shown = self.simulate(elements=elements, kf_fn=kf_fn, force_ratio=force_ratio,
                              omega=omega, periods=periods, alpha=alpha, gamma=gamma,
                              damping=damping, damping_form=damping_form,
                              velocity_scale=velocity_scale)
        self.draw(shown)
        return shown if isinstance(shown, str) else shown.text


_REPLAY_DEFAULTS = {name: p.default
                    for name, p in inspect.signature(ReplayView.__call__).parameters.items()
                    if name != "self"}


def replay(elements: int = DEFAULT_ELEMENTS, kf_fn: float = PAPER_KF_FN, force_ratio: float = 0.5,
           omega: float = 1.0, periods: int = 5, alpha: float = 0.0, gamma: float = 0.0,
           damping: float = DEFAULT_DAMPING, damping_form: str = "mass",
           velocity_scale: float = DEFAULT_VELOCITY_SCALE, draw: bool = True):
    """Simulate one step and plot the ends and the stick/slip timeline (a new pyplot figure).

    ``force_ratio`` is ``F~/(k_f F_N)~`` (the paper's 1/2); the other arguments are those of
    :func:`~vibrocontact.scenes.ukp.ukp`. Returns the text line with ``psi_max`` and ``T_max``
    (``draw=False``: the text only, for sweeping the sliders' corners in a test). The live
    widget uses :class:`ReplayView`, which draws the same figure once and updates it.
    """
    run = _simulate_replay(elements, kf_fn, force_ratio, omega, periods, alpha, gamma, damping,
                           damping_form, velocity_scale)
    if isinstance(run, str):
        return run
    if draw:
        ReplayView(_plt().figure(figsize=(8.0, 4.6))).draw(run)
    return _replay_text(run)


def _replay_text(run) -> str:
    if not run.started:
        state = "the rod did not move"
    elif not run.at_rest:
        state = "the rod did not come to rest (breakdown)"
    else:
        state = (f"psi_max = {run.psi_max:.4f}, T_max = {run.t_max:.2f}, "
                 f"final rest at t = {run.rest_time:.2f}")
    return f"{state}; simulation {1e3 * run.wall_time:.1f} ms"
