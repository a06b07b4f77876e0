"""The UKP chapter's and the verdicts page's small loops over scene runs (dimensionless
units of the one-element rod: ``m = k = 1``; wall times in seconds)."""
from __future__ import annotations

import importlib
import time

import numpy as np

U = importlib.import_module("vibrocontact.scenes.ukp")


def fig2_runs(elements=None) -> list:
    """The scene at its defaults for each model of the paper's Fig. 2 (1, 10, 20 elements
    unless ``elements`` is given): a list of :class:`vibrocontact.scenes.ukp.UKPRun`."""
    return [U.ukp(elements=e) for e in (U.FIG2_ELEMENTS if elements is None else elements)]


def wall_times(fn, repeats: int = 5) -> np.ndarray:
    """Wall seconds of ``repeats`` calls of ``fn()`` (call it once before if the first call
    may compile)."""
    out = []
    for _ in range(int(repeats)):
        start = time.perf_counter()
        fn()
        out.append(time.perf_counter() - start)
    return np.asarray(out)


def corner_resolution(elements: int = 20, damping: float = 0.02, refinement: int = 4) -> dict:
    """psi_max at the maps' steps per period and ``refinement`` times finer, for every
    damping shape, at one corner of the damping map: ``{form: (map value, finer value)}``."""
    out = {}
    for form in U.DAMPING_FORMS:
        a, b = (U.step_point(steps_per_period=s, damping_form=form, elements=elements,
                             damping=damping)["psi_max"]
                for s in (U.MAP_STEPS_PER_PERIOD, refinement * U.MAP_STEPS_PER_PERIOD))
        out[form] = (float(a), float(b))
    return out
