"""Figures, animation and widget view of the vibromotor scene (paper Figs. 6-7).

All axes use the paper's scaling: ``t/T``, displacements over ``u_p``, impulses over
``k_l u_p``, forces over ``F_x`` (see :mod:`vibrocontact.scenes.vibromotor`). Displacements and
the link position keep the sign of (22): the link's forward step is negative.
"""
from __future__ import annotations

import inspect
import math
import time

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Polygon
from matplotlib.ticker import MaxNLocator

from ..display import Slider, figure_png
from ..integrate import ContactSolverError
from .live_canvas import (TICK_BINS, BackdropAnimation, LiveCanvas, axis_label,
                          fit_caller_figure, round_limits)
from .vibromotor import ENERGY_TOLERANCE, LENGTH, quiet_run, run_checks, vibromotor

STATE_NAMES = {0: "open", 1: "stick", 2: "slip"}
STATE_COLOURS = {0: "tab:red", 1: "tab:green", 2: "tab:orange"}


def _label(run):
    n = run.setup.params["elements"]
    return "mass on springs" if n == 0 else f"{n} elements"


def plot_time_histories(runs, t_max=None):
    """Fig. 6: per run (one column each), the tip's normal and tangential displacement and the
    link displacement (top), the normal and tangential impulses of each step (bottom)."""
    fig, axes = plt.subplots(2, len(runs), figsize=(5.2 * len(runs), 6.0), sharex=True,
                             squeeze=False)
    for col, run in enumerate(runs):
        top, bottom = axes[0, col], axes[1, col]
        top.plot(run.t, run.u_normal, label=r"$\bar u_N$ (tip, normal)")
        top.plot(run.t, run.u_tangent, label=r"$\bar u_T$ (tip, tangential)")
        top.plot(run.t, run.u_link, label=r"$\bar u_0$ (link)", color="k")
        if run.first_stop is not None:
            top.plot([run.first_stop_time], [run.link_step], "o", color="k", mfc="w",
                     label="first stop of the link")
        bottom.plot(run.t, run.s_normal, label=r"$\bar S_N$")
        bottom.plot(run.t, run.s_tangent, label=r"$\bar S_T$")
        top.set_title(f"({'ab'[col] if col < 2 else col}) {_label(run)}")
        top.set_ylabel(r"displacement $/u_p$")
        bottom.set_ylabel(r"impulse per step $/(k_l u_p)$")
        bottom.set_xlabel(r"$\bar t = t/T$")
        if t_max is not None:
            bottom.set_xlim(0, t_max)
    axes[0, 0].legend(loc="upper right", fontsize=8)
    axes[1, 0].legend(loc="upper right", fontsize=8)
    return fig


def plot_step_characteristics(curves):
    """Fig. 7: link step (position at the first stop) and drift ``psi_p`` against ``F_y~``.

    ``curves``: mapping label -> output of :func:`~vibrocontact.scenes.vibromotor.step_characteristics`.
    """
    fig, (ax_step, ax_psi) = plt.subplots(1, 2, figsize=(9.6, 3.8))
    for label, c in curves.items():
        ax_step.plot(c["fy_ratio"], c["link_step"], "o-", ms=3, label=label)
        ax_psi.plot(c["fy_ratio"], c["psi_p"], "o-", ms=3, label=label)
    ax_step.set_ylabel(r"link step $\bar u_0$ at the first stop")
    ax_psi.set_ylabel(r"drift $\psi_p/u_p$ after the first stop")
    for ax in (ax_step, ax_psi):
        ax.set_xlabel(r"$\bar F_y = F_y/F_x$")
        ax.axhline(0, color="0.6", lw=0.8)
    ax_step.legend()
    return fig


def plot_model_size(study):
    """Link step against the number of elements, with the extrapolated limit and the cost."""
    fig, (ax, ax_cost) = plt.subplots(1, 2, figsize=(9.6, 3.8))
    n, x = study["elements"], study["link_step"]
    frames = n >= 1
    ax.plot(n[frames], x[frames], "o-", label="frame model")
    ax.axhline(study["converged"], color="k", lw=0.8, label="extrapolated limit")
    ax.axhspan(study["converged"] * 0.99, study["converged"] * 1.01, color="0.85",
               label=r"$\pm 1\,\%$")
    if study["smallest"] is not None:
        k = int(np.nonzero(n == study["smallest"])[0][0])
        ax.plot(n[k], x[k], "s", ms=9, mfc="none", color="tab:red",
                label=f"smallest within 1 %: {study['smallest']}")
    ax.set_xlabel("number of elements")
    ax.set_ylabel(r"link step $\bar u_0$ at the first stop")
    ax.legend(fontsize=8)
    ok = np.isfinite(study["cost"]) & frames
    ax_cost.plot(n[ok], 1e3 * study["cost"][ok], "o-")
    ax_cost.set_xlabel("number of elements")
    ax_cost.set_ylabel("wall time of one 500-step run [ms]")
    return fig


#: Step counts the widget tries in turn over :data:`WIDGET_SPAN`: the paper's 500 first.
WIDGET_STEPS = (500, 2000, 8000)
#: Span of the widget's runs in periods ``T`` (the paper's 500 steps over 10 T).
WIDGET_SPAN = 10.0

_SCENE_DEFAULTS = {name: p.default for name, p in inspect.signature(vibromotor).parameters.items()}
#: The scene's default contact angle in degrees (the slider's start; rounded so that it is the
#: decimal number of degrees the scene's radians were made from).
DEFAULT_PHI_DEG = round(math.degrees(_SCENE_DEFAULTS["phi"]), 9)

#: The sliders of the chapter's view: symbol, unit and range of each parameter of
#: :func:`scene_view`. The book and the corner test both use this dict, so the test covers the
#: real slider range; every default lies on its slider's grid (tests/test_scene_plots.py).
VIEW_CONTROLS = dict(
    fy_ratio=Slider(0.01, 0.3, 0.005, "F<sub>y</sub>/F<sub>x</sub>"),
    phi_deg=Slider(-20.0, 20.0, 0.5, "\u03c6 (deg)"),
    kf=Slider(0.1, 1.0, 0.05, "k<sub>f</sub> (friction)"),
    elements=Slider(0, 12, 1, "elements (0: 2 springs)"),
    mass_ratio=Slider(0.25, 4.0, 0.25, "m<sub>0</sub>/m (link)"),
    ks_over_kl=Slider(0.002, 0.1, 0.002, "k<sub>b</sub>/k<sub>l</sub>"))


def _simulate_view(fy_ratio, phi_deg, kf, elements, mass_ratio, ks_over_kl):
    """``(run, summary)`` of :func:`scene_view`; ``run`` is ``None`` when there is no result."""
    t0 = time.perf_counter()
    notes = []
    for steps in WIDGET_STEPS:
        try:
            run, _ = quiet_run(elements=int(elements), fy_ratio=fy_ratio, kf=kf,
                               phi=math.radians(phi_deg), mass_ratio=mass_ratio,
                               ks_over_kl=ks_over_kl, steps=steps, span=WIDGET_SPAN)
        except ValueError as err:
            return None, f"outside the model's range: {err}"
        except (ContactSolverError, FloatingPointError) as err:
            notes.append(f"{steps} steps: integrator failed ({err})")
            continue
        rise = run_checks(run)["energy_rise"]
        if rise > ENERGY_TOLERANCE:
            notes.append(f"{steps} steps: energy rose to {1 + rise:.3g} E(0), rejected")
            continue
        forced = run.stats.get("forced_stick_steps", 0)
        if forced and steps != WIDGET_STEPS[-1]:
            notes.append(f"{steps} steps: {forced} forced-stick step(s)")
            continue
        break
    else:
        return None, "no trustworthy result for these values: " + "; ".join(notes)
    shown = f"shown: {steps} steps"
    if forced:
        shown += f", still {forced} forced-stick step(s):\nno pair state satisfied Coulomb there"
    # one short line per fact: the text must fit the book's column (80 characters)
    refined = "".join(f"\n[{note}]" for note in notes + [shown]) if notes or forced else ""
    if run.first_stop is None:
        step = f"the link has not stopped by t = {run.t[-1]:.0f} T\n"
    else:
        step = (f"link step {run.link_step:+.4f} u_p at t = {run.first_stop_time:.3f} T\n"
                f"drift psi_p {run.psi_p:+.4f} u_p, ")
    return run, (step + f"final {run.final_position:+.4f} u_p, "
                 f"at rest: {run.at_rest}; run in {1e3 * (time.perf_counter() - t0):.0f} ms"
                 + refined)


def scene_view(fy_ratio=_SCENE_DEFAULTS["fy_ratio"], phi_deg=DEFAULT_PHI_DEG,
               kf=_SCENE_DEFAULTS["kf"], elements=_SCENE_DEFAULTS["elements"],
               mass_ratio=_SCENE_DEFAULTS["mass_ratio"],
               ks_over_kl=_SCENE_DEFAULTS["ks_over_kl"], draw=True):
    """Run the scene and draw its Fig. 6 panel (a new pyplot figure); returns a one-line summary.

    ``phi_deg`` is the contact angle in degrees. The run uses the paper's 500 steps. Where the
    integrator had to hold the pair stuck at some steps because no stick/slip state satisfied
    Coulomb's law for that step (``forced_stick_steps > 0``, a ContactWarning, caught here and
    reported in the summary instead), the run is repeated with the next count of
    :data:`WIDGET_STEPS`; the finest run is shown if it still has forced steps, and the summary
    says so. A run that fails or whose energy rises above ``E(0)`` (neither was seen in the
    book's checks) is also refined, and rejected if it is the last. Values outside the model's
    range (the preload would open the contact) return a message and draw nothing.
    ``draw=False`` returns the summary only (for sweeping the sliders' corners in a test).
    The live widget uses :class:`SceneView`, which draws the same panel once and updates it.
    """
    run, text = _simulate_view(fy_ratio, phi_deg, kf, elements, mass_ratio, ks_over_kl)
    if run is not None and draw:
        plot_time_histories([run])
    return text


class SceneView:
    """The view's Fig. 6 panel, drawn once and updated in place: the chapter's live widget.

    ``view(**values)`` takes the arguments of :func:`scene_view`, runs the scene, moves the
    data of the existing lines of ``view.figure`` and returns the summary. ``view.figure`` is a
    matplotlib ``Figure`` that pyplot does not manage (a notebook never shows it by itself);
    :func:`vibrocontact.display.interact` renders it once per slider move::

        interact(SceneView(), **VIEW_CONTROLS)

    Its canvas is a :class:`~vibrocontact.scenes.live_canvas.LiveCanvas`: the layout, the
    legends (above the panels; the top one is titled with the model), the axis labels and
    both axes' ticks and grid are drawn once, and a move redraws the curves only (and the
    background when an axis gets new limits: the run's span in time, and values between two
    ticks, :func:`~vibrocontact.scenes.live_canvas.round_limits`, which stay the same while a
    slider moves a little). Given a ``figure``, the
    view draws into it with the same layout and leaves its canvas alone. ``simulate`` and
    ``draw`` are the two halves of a call (for timing them apart).
    """

    def __init__(self, figure=None):
        live = figure is None
        if live:
            from matplotlib.figure import Figure

            figure = Figure(figsize=(5.2, 6.0))
        self.figure = figure
        top, bottom = figure.subplots(2, 1, sharex=True)
        self.axes = (top, bottom)
        self.lines = dict(
            u_normal=top.plot([], [], label=r"$\bar u_N$ (tip, normal)")[0],
            u_tangent=top.plot([], [], label=r"$\bar u_T$ (tip, tangential)")[0],
            u_link=top.plot([], [], label=r"$\bar u_0$ (link)", color="k")[0],
            s_normal=bottom.plot([], [], label=r"$\bar S_N$")[0],
            s_tangent=bottom.plot([], [], label=r"$\bar S_T$")[0])
        (self.stop,) = top.plot([], [], "o", color="k", mfc="w", label="first stop of the link")
        self.message = top.text(0.5, 0.5, "", transform=top.transAxes, ha="center",
                                va="center", wrap=True)
        # above the panels, where no curve runs under them
        above = dict(fontsize=8, loc="lower left", bbox_to_anchor=(0.0, 1.0), ncol=2,
                     borderaxespad=0.5, alignment="left", title_fontsize=9)
        self.legend = top.legend(title=" ", **above)
        bottom.legend(**above)
        self.labels = [axis_label(top, "y", r"displacement $/u_p$"),
                       axis_label(bottom, "y", r"impulse per step $/(k_l u_p)$"),
                       axis_label(bottom, "x", r"$\bar t = t/T$")]
        for ax in self.axes:
            ax.yaxis.set_major_locator(MaxNLocator(TICK_BINS))
            # the time axis spans the run, the value axes lie between two of their ticks
            # (round_limits): the same at most moves, set by draw only when they change, so
            # that the axes stay in the canvas' background
            ax.set_autoscalex_on(False)
            ax.set_autoscaley_on(False)
        self.canvas = LiveCanvas(figure, static=[top.xaxis, top.yaxis, bottom.xaxis,
                                                 bottom.yaxis], labels=self.labels) \
            if live else None

    def simulate(self, **values):
        """``(run, summary)`` at ``values`` (those of :func:`scene_view`)."""
        return _simulate_view(**{**_VIEW_DEFAULTS, **values})

    def draw(self, run, message: str = "") -> None:
        """Show ``run`` (or, for ``None``, empty axes with ``message``)."""
        if run is None:
            for line in (*self.lines.values(), self.stop):
                line.set_data([], [])
            self._set_title(" ")
            self.message.set_text(message)
        else:
            self.message.set_text("")
            for name, line in self.lines.items():
                line.set_data(run.t, getattr(run, name))
            if run.first_stop is not None:
                self.stop.set_data([run.first_stop_time], [run.link_step])
            else:
                self.stop.set_data([], [])
            self._set_title(_label(run))
            span = (float(run.t[0]), float(run.t[-1]))
            if self.axes[0].get_xlim() != span:
                self.axes[0].set_xlim(span)  # shared by both panels
            top = (run.u_normal, run.u_tangent, run.u_link)
            bottom = (run.s_normal, run.s_tangent)
            for ax, series in zip(self.axes, (top, bottom)):
                values = np.concatenate(series)
                values = values[np.isfinite(values)]
                limits = round_limits(values.min(), values.max()) if values.size else (-1.0, 1.0)
                if ax.get_ylim() != limits:
                    ax.set_ylim(limits)
        if self.canvas is None:  # a figure of the caller's: lay it out for its next draw
            fit_caller_figure(self.figure, self.labels)

    def _set_title(self, text: str) -> None:
        # the legend is part of the kept background: touch it only when the model changes
        if self.legend.get_title().get_text() != text:
            self.legend.set_title(text)

    def __call__(self, fy_ratio=_SCENE_DEFAULTS["fy_ratio"], phi_deg=DEFAULT_PHI_DEG,
                 kf=_SCENE_DEFAULTS["kf"], elements=_SCENE_DEFAULTS["elements"],
                 mass_ratio=_SCENE_DEFAULTS["mass_ratio"],
                 ks_over_kl=_SCENE_DEFAULTS["ks_over_kl"]) -> str:
        run, text = _simulate_view(fy_ratio, phi_deg, kf, elements, mass_ratio, ks_over_kl)
        self.draw(run, text)
        return text


_VIEW_DEFAULTS = {name: p.default
                  for name, p in inspect.signature(SceneView.__call__).parameters.items()
                  if name != "self"}


def animate(run, t_max=3.0, frames=60, scale=0.15, dpi=60):
    """Animation of the tip striking and dragging the link over ``0 <= t/T <= t_max``.

    The rod is drawn along ``x`` with its displacements magnified to ``scale * L`` per ``u_p``;
    the link is a block whose top face is the contact plane (angle ``phi``) and which moves along
    it by ``u0``. The tip's colour gives the pair's state (open / stick / slip). Saving draws
    the static parts once, behind the moving ones (:class:`.live_canvas.BackdropAnimation`).
    """
    sc, res = run.setup, run.result
    phi = sc.params["phi"]
    tan_dir = np.array([-math.cos(phi), -math.sin(phi)])     # direction of u_T and u0, (22)
    nrm_dir = np.array([math.sin(phi), -math.cos(phi)])      # from the tip into the link
    mag = scale * LENGTH / sc.u_p
    n_tip = res.u.shape[1] - 1
    elements = sc.params["elements"]
    if elements == 0:
        x0 = np.array([0.0, LENGTH])

        def shape(k):
            return np.array([0.0, LENGTH + mag * res.u[k, 0]]), np.array([0.0, mag * res.u[k, 1]])
    else:
        x0 = np.linspace(0.0, LENGTH, elements + 1)

        def shape(k):
            u = np.r_[0.0, res.u[k, 0:n_tip:3]]
            v = np.r_[0.0, res.u[k, 1:n_tip:3]]
            return x0 + mag * u, mag * v
    picks = np.unique(np.linspace(0, np.searchsorted(run.t, t_max), frames).astype(int))
    fig, ax = plt.subplots(figsize=(6.0, 3.0), dpi=dpi)
    ax.set_aspect("equal")
    ax.set_xlim(-0.05, LENGTH + 0.45)
    ax.set_ylim(-0.35, 0.2)
    ax.set_xlabel(r"$x/L$ (displacements $\times$" f"{scale:g} L/u_p)")
    ax.set_yticks([])
    ax.plot([0, 0], [-0.1, 0.1], color="k", lw=4)          # the clamp
    rod, = ax.plot([], [], "-", color="tab:blue", lw=3)
    tip, = ax.plot([], [], "o", ms=8)
    width, height = 0.5, 0.12
    corners = np.array([[-width / 2, 0], [width / 2, 0], [width / 2, height], [-width / 2, height]])
    block = Polygon(np.zeros((4, 2)), closed=True, fc="0.8", ec="k")
    ax.add_patch(block)
    title = ax.set_title("", y=1.0)  # a fixed place: the backdrop replaces the axis it follows
    tip0 = np.array([LENGTH, 0.0])

    def draw(i):
        k = picks[i]
        x, y = shape(k)
        rod.set_data(x, y)
        tip.set_data([x[-1]], [y[-1]])
        state = int(res.state[k, 0])
        tip.set_color(STATE_COLOURS[state])
        centre = tip0 + mag * res.u[k, -1] * tan_dir
        along = corners[:, 0:1] * (-tan_dir) + corners[:, 1:2] * nrm_dir
        block.set_xy(centre + along)
        title.set_text(f"t/T = {run.t[k]:.2f}   pair: {STATE_NAMES[state]}")
        return rod, tip, block, title

    return BackdropAnimation(fig, draw, (rod, tip, block, title), frames=len(picks), interval=80)


def update_times(view, repeats: int = 5) -> np.ndarray:
    """Wall seconds of ``repeats`` widget updates of ``view`` (a scene view: run the scene,
    move the lines' data) each with one PNG render as the widget sends it; the first draw
    (the widget's load) is made before and not counted."""
    view()
    out = []
    for _ in range(int(repeats)):
        t0 = time.perf_counter()
        view()
        figure_png(view.figure)
        out.append(time.perf_counter() - t0)
    return np.asarray(out)
