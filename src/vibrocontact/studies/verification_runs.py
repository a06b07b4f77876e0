"""The verification chapter's families of runs (each a loop over one case of
:mod:`vibrocontact.verification`); units are those of the cases (``m = 1``, ``L = c = 1``)."""
from __future__ import annotations

import math

import numpy as np

from .. import events, reference, test_problems, verification as V, work_precision as wp
from ..integrate import integrate
from ..model import Contact, Model

#: (tangential speed, normal speed, k_f) of the frictional impacts without gravity.
IMPACTS = ((2.0, 1.0, 0.5), (0.3, 1.0, 0.5), (-1.2, 0.7, 0.9))
#: Elements of the bar-on-a-wall ladder (time step a quarter of an element's transit).
BAR_SIZES = (5, 10, 20, 40, 80)


def oblique_impacts(cases=IMPACTS, dt: float = 1e-3) -> list[dict]:
    """Point-mass impacts without gravity (height 0.05, run 0.2): for each
    ``(v_t, v_n, k_f)`` the computed and exact tangential speed after the impact."""
    out = []
    for vt, vn, kf in cases:
        c = V.oblique_impact_case(dt, vt, vn, kf, height=0.05, g=0.0, t_end=0.2)
        out.append(dict(v_t=vt, v_n=vn, k_f=kf, v_after=c["v_after"],
                        exact_v_after=c["exact_v_after"]))
    return out


def bar_impacts(sizes=BAR_SIZES) -> dict:
    """The free bar hitting a wall at speed 1 for each mesh (``dt = h/4``): contact durations
    (continuum ``2L/c = 2``), rebound speeds (continuum 1) and the observed order of the
    rebound deficit ``1 - v_r`` in the element length ``h = 1/elements``."""
    bars = [V.bar_impact_case(n, 1.0 / (4 * n)) for n in sizes]
    durations = np.array([c["duration"] for c in bars])
    rebounds = np.array([c["rebound"] for c in bars])
    order = V.observed_order([1 / s for s in sizes], 1 - rebounds)
    return dict(sizes=np.asarray(sizes), durations=durations, rebounds=rebounds,
                deficit_order=order)


def ramp_breakaways(static_limits=(0.5, 0.7), dt: float = 1e-3, kf_fn: float = 0.5) -> dict:
    """The block under a rising push (rate 1) for each static limit ``k_s F_N``:
    ``{k_s F_N: case}`` with the push at the last sticking and first slipping steps and the
    creep while stuck (:func:`vibrocontact.verification.ramp_block_case`)."""
    return {ks: V.ramp_block_case(dt, kf_fn=kf_fn, ks_fn=ks) for ks in static_limits}


#: Steps per unit of each event study: ``dt = span / (N + 0.3)`` puts every event of a case at
#: the same place inside its step for every N (on a commensurate grid it would sit on a grid
#: point and hide the error of its location).
EVENT_STEPS = (50, 100, 200, 400)
#: The bar's steps for its release (the asymptotic range starts near an element's transit / 20).
BAR_RELEASE_STEPS = (2.5e-3, 1.25e-3, 6.25e-4, 3.125e-4)


def event_instants(steps=EVENT_STEPS, bar_steps=BAR_RELEASE_STEPS) -> dict:
    """Instants located by :func:`vibrocontact.events.contact_events` against exact ones (an
    event-driven run for the bar), over a range of steps.

    Returns ``{"curves": {name: (dts, errors, order)}, "breakaway": largest error}``: absolute
    errors in time units and the observed order (:func:`vibrocontact.verification.
    observed_order`). The curves: the unit oscillator dropped from 0.5 onto the wall ``x >= 0``
    (impact at ``pi/2``); the Coulomb oscillator with ``k_f F_N = 0.1``, ``k_s F_N = 0.3``
    from 1 (its first turn at ``pi``, its stop at ``4 pi``); the 20-element bar's release, by
    the constraint method and by Moreau-Jean. The breakaway of the block under the push
    ``F = t`` with ``k_s F_N = 0.7`` (exact: ``t = 0.7``) over the same steps: its holding
    force is linear in time, so the line through it is exact on every grid (no curve)."""
    def located(model, pairs, u0, v0, t_end, dt, kind, method="constraint"):
        res = integrate(model, pairs, u0, v0, t_end, dt, method=method)
        return [e.t for e in events.contact_events(res, pairs) if e.kind == kind][0]

    unit = Model([[1.0]], [[1.0]])
    wall = Contact(normal=[-1.0], gap=0.0)
    rub = Contact(tangent=[1.0], friction=0.1, static_friction=0.3, normal_force=1.0)
    bar = wp.bar_problem()
    release = [e["t"] for e in reference.event_driven(*bar, rtol=1e-12).events
               if e["kind"] == "release"][-1]
    cases = {
        "impact after free flight": (
            [0.5 * math.pi / (n + 0.3) for n in steps], 0.5 * math.pi,
            lambda dt: located(unit, [wall], [0.5], [0.0], 2.0, dt, "impact")),
        "turn, $k_s = 3k_f$": (
            [math.pi / (n + 0.3) for n in steps], math.pi,
            lambda dt: located(unit, [rub], [1.0], [0.0], 1.5 * math.pi, dt, "reversal")),
        "stop held by $k_s$": (
            [math.pi / (n + 0.3) for n in steps], 4 * math.pi,
            lambda dt: located(unit, [rub], [1.0], [0.0], 4.5 * math.pi, dt, "stick")),
        "bar's release": (
            list(bar_steps), release,
            lambda dt: located(*bar, dt, "release")),
        "bar's release, Moreau-Jean": (
            list(bar_steps), release,
            lambda dt: located(*bar, dt, "release", method="moreau-jean")),
    }
    curves = {}
    for name, (dts, exact_t, run) in cases.items():
        errors = np.array([abs(run(dt) - exact_t) for dt in dts])
        curves[name] = (np.asarray(dts), errors, V.observed_order(dts, errors))
    ramp = test_problems.ramp_block(ks_fn=0.7, kf_fn=0.5)
    breakaway = max(abs(located(*ramp[:4], 1.0, 0.7 / (n + 0.3), "breakaway") - 0.7)
                    for n in steps)
    return {"curves": curves, "breakaway": float(breakaway)}
