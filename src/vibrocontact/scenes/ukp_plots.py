"""Figures, animation and widget callback of Scene A, the controlled contact pair (UKP).

All quantities are the paper's dimensionless ones (see :mod:`vibrocontact.scenes.ukp`):
time ``t~ = t sqrt(k/m)``, displacement ``U~ = U mu sqrt(k/m)/P``, velocity ``U'~ = U' mu/P``.
Every function returns the matplotlib figure (or animation) it made, so a notebook shows it
and a test can inspect it.
"""
from __future__ import annotations

import math

import numpy as np

from .. import ContactSolverError, friction_laws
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


def plot_timeline(run: UKPRun, ax=None):
    """Stick (blue) / slip (red) timeline of the two ends, with the rod's displacement."""
    plt = _plt()
    if ax is None:
        fig, ax = plt.subplots(figsize=(8.0, 2.4))
    else:
        fig = ax.figure
    dt = run.dt
    for y, states, name in ((1.0, run.left_state, "left end"), (0.0, run.right_state, "right end")):
        for code, colour in ((STICK, STICK_COLOUR), (SLIP, SLIP_COLOUR)):
            mask = np.concatenate([[False], states == code, [False]])
            edges = np.flatnonzero(np.diff(mask.astype(np.int8)))
            spans = [(run.t[a], max(run.t[b - 1] - run.t[a], dt))
                     for a, b in zip(edges[0::2], edges[1::2])]
            ax.broken_barh(spans, (y - 0.3, 0.6), color=colour)
    ax.set_yticks([0, 1], ["right end", "left end"])
    ax.set_xlabel(r"time $\tilde t$")
    ax.set_ylim(-0.5, 1.5)
    ax.grid(False)
    from matplotlib.patches import Patch
    ax.legend(handles=[Patch(color=STICK_COLOUR, label="stick"),
                       Patch(color=SLIP_COLOUR, label="slip")],
              loc="upper right", ncol=2, fontsize=8, bbox_to_anchor=(1.0, 1.35))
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


def animate_step(run: UKPRun, frames: int = 90, rod_length: float = 6.0, dpi: int = 60,
                 interval_ms: int = 60):
    """``FuncAnimation`` of the rod stepping along the plate; ends coloured stick/slip.

    The rod is drawn ``rod_length`` long (in displacement units ``U~``, so the nodal
    displacements, elastic and rigid, are to scale against each other but the rod's length is
    not); each node sits at ``x_i + u_i(t)``. Below it, the rod displacement so far. Embed with
    :func:`vibrocontact.display.animation_html` (which closes the figure).
    """
    plt = _plt()
    from matplotlib.animation import FuncAnimation

    u = run.result.u
    n = u.shape[1]
    x0 = np.linspace(0.0, rod_length, n)
    idx = np.linspace(0, len(run.t) - 1, frames).round().astype(int)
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
    ax2.plot(run.t, run.displacement, color="0.8")
    (trace,) = ax2.plot([], [], color="C0")
    ax2.set_xlim(run.t[0], run.t[-1])
    ax2.set_ylim(min(run.displacement.min(), 0) - 0.05, run.displacement.max() * 1.1 + 0.05)
    ax2.set_xlabel(r"time $\tilde t$")
    ax2.set_ylabel(r"$\tilde U$ (rod)")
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
        phase = "burst" if run.t[i] < run.burst_duration else "free"
        label.set_text(f"t = {run.t[i]:5.1f} ({phase})   U = {run.displacement[i]:.3f}")
        return rod, nodes, ends, trace, label

    return FuncAnimation(fig, draw, frames=frames, interval=interval_ms, blit=False)


# ------------------------------------------------------------------ widget


#: The sliders of the chapter's replay (ipywidgets abbreviations: (min, max, step) or a list).
#: The book and the corner test both use this dict, so the test covers the real slider range.
REPLAY_CONTROLS = dict(
    elements=(1, 40, 1), kf_fn=(0.005, 0.05, 0.001), force_ratio=(0.0, 2.5, 0.05),
    omega=(0.5, 1.5, 0.01), periods=(0, 20, 1), alpha=(0.0, 1.0, 0.05), gamma=(0.0, 100.0, 5.0),
    damping=(0.02, 0.3, 0.01), damping_form=["mass", "stiffness"],
    velocity_scale=(0.001, 0.1, 0.0005))


def replay(elements: int = DEFAULT_ELEMENTS, kf_fn: float = PAPER_KF_FN, force_ratio: float = 0.5,
           omega: float = 1.0, periods: int = 5, alpha: float = 0.0, gamma: float = 0.0,
           damping: float = DEFAULT_DAMPING, damping_form: str = "mass",
           velocity_scale: float = DEFAULT_VELOCITY_SCALE, draw: bool = True):
    """Widget callback: simulate one step and plot the ends and the stick/slip timeline.

    ``force_ratio`` is ``F~/(k_f F_N)~`` (the paper's 1/2); the other arguments are those of
    :func:`~vibrocontact.scenes.ukp.ukp`. Returns the text line with ``psi_max`` and ``T_max``
    (``draw=False``: the text only, for sweeping the sliders' corners in a test).
    """
    try:
        run = ukp(elements=int(elements), kf_fn=kf_fn, force=force_ratio * kf_fn, omega=omega,
                  periods=periods, alpha=alpha, gamma=gamma, damping=damping,
                  damping_form=damping_form, velocity_scale=velocity_scale)
    except (ValueError, ContactSolverError, FloatingPointError) as error:
        # a widget must not die on one bad combination of sliders
        return f"no result for these values: {error}"
    if not draw:
        return _replay_text(run)
    plt = _plt()
    _fig, (ax, ax2) = plt.subplots(2, 1, figsize=(8.0, 4.6), sharex=True,
                                  gridspec_kw={"height_ratios": [2.2, 1]})
    _shade_burst(ax, run)
    # a breakdown runs away to huge speeds: draw only the part before it
    shown = np.abs(run.right_velocity) < 1e3
    t = run.t[shown]
    ax.plot(t, run.right_displacement[shown], label=r"$\tilde U_N$")
    ax.plot(t, run.right_velocity[shown], lw=0.8, label=r"$\dot{\tilde U}_N$")
    ax.plot(t, 10 * run.mean_velocity[shown], lw=0.8, label="10 x mean velocity")
    if run.started and np.isfinite(run.t_max):
        ax.plot(run.t_max, run.psi_max, "ko", ms=4)
    ax.set_ylabel("right end")
    ax.legend(fontsize=8, ncol=3, loc="upper left")
    plot_timeline(run, ax2)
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
