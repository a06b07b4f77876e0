"""The verification chapter's families of runs (each a loop over one case of
:mod:`vibrocontact.verification`); units are those of the cases (``m = 1``, ``L = c = 1``)."""
from __future__ import annotations

import numpy as np

from .. import verification as V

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
