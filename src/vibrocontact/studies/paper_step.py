"""The paper's step as printed against the book's: what the event corrections buy.

``integrate(..., method="constraint", contact_solve="paper", event_corrections=False)`` is the
paper's step literally: the active-set loop alone, no location of events (turning points,
breakaways, impacts) inside a step. With ``event_corrections=True`` it is the same loop with
the book's in-step corrections. The cases and their exact solutions are those of
:mod:`vibrocontact.verification` (unit oscillators: ``m = k = 1``, period ``2 pi`` in the
cases' time unit).
"""
from __future__ import annotations

import math

import numpy as np

from .. import verification as V

#: The cases whose pair changes its friction state inside a step (they show the order drop),
#: and the ramp with ``k_s = k_f`` (a breakaway without a force jump: second order either way).
EVENT_CASES = ("Coulomb oscillator", "Den Hartog", "belt stick-slip", "ramp, k_s > k_f",
               "ramp, k_s = k_f")

#: The paper's step as printed (``contact_solve="paper"`` with the corrections off) and the
#: same loop with the book's corrections.
PAPER = dict(contact_solve="paper", event_corrections=False)
CORRECTED = dict(contact_solve="paper", event_corrections=True)


def event_correction_orders(names=EVENT_CASES) -> dict:
    """Convergence of each case with and without the event corrections.

    Returns ``{"with": studies, "without": studies}``, each
    ``{name: (dts, errors, observed order)}`` as :func:`vibrocontact.verification.
    convergence_studies` returns it (time steps in the cases' time unit, errors relative).
    """
    return {"with": V.convergence_studies(names, **CORRECTED),
            "without": V.convergence_studies(names, **PAPER)}


def local_orders(dts, errors) -> np.ndarray:
    """Observed order between successive halvings, ``log(e_i/e_{i+1})/log(dt_i/dt_{i+1})``
    (one fewer than the steps; NaN where an error is zero)."""
    dts, errors = np.asarray(dts, float), np.asarray(errors, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.log(errors[:-1] / errors[1:]) / np.log(dts[:-1] / dts[1:])
    return np.where(np.isfinite(out), out, math.nan)


def single_pair_runs(dt_fraction: int = 400, **options) -> dict:
    """The verification chapter's single frictional pair cases, each run once with
    ``options`` (e.g. :data:`PAPER`). ``dt_fraction``: steps per period ``2 pi`` of the unit
    oscillators. Returns ``{name: Result}``."""
    dt = 2 * math.pi / dt_fraction
    return {
        "Coulomb oscillator": V.coulomb_oscillator_case(dt, **options)["result"],
        "ramp, k_s > k_f": V.ramp_block_case(2.7e-3, ks_fn=0.7, **options)["result"],
        "Den Hartog": V.den_hartog_case(int(dt_fraction), **options)["result"],
        "oblique impact": V.oblique_impact_case(2 * math.pi / 4000, 2.0,
                                                **options)["result"],
        "belt stick-slip": V.belt_case(dt, **options)["result"],
    }


def iteration_share(results: dict) -> dict:
    """How many steps of the single-pair ``results`` needed more than one pass of the loop.

    Returns ``{"per case": iteration_histogram(results), "steps": total steps,
    "iterating": steps with more than one pass, "share": iterating/steps,
    "at events": iterating steps at which the pair changed state}``.
    """
    counts = V.iteration_histogram(results)
    steps = sum(sum(c[k] for k in (1, 2, 3, 4)) for c in counts.values())
    extra = sum(c[2] + c[3] + c[4] for c in counts.values())
    at_events = sum(c["extra at a change"] for c in counts.values())
    return {"per case": counts, "steps": int(steps), "iterating": int(extra),
            "share": extra / steps if steps else math.nan, "at events": int(at_events)}
