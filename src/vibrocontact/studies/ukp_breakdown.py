"""The UKP's breakdown threshold: the smallest gamma of law (20) at which the rod no longer
comes to rest (the paper's Fig. 4b), found by a scan and a bisection over cached runs of
:func:`vibrocontact.scenes.ukp.step_point`."""
from __future__ import annotations

import math

from tqdm.auto import tqdm

from ..scenes.ukp import step_point
from ..sweep import show_progress
from ..sweep import sweep as cached_sweep


def breakdown_gamma(gammas=tuple(range(0, 201, 10)), tolerance: float = 1.0,
                    progress: bool | None = None, **parameters):
    """Smallest ``gamma`` of (20) at which the rod no longer comes to rest after the burst.

    The paper's "breakdown" (Fig. 4b). The grid ``gammas`` (ascending, the first must come to
    rest) is scanned for the first value at which the rod is still moving at ``max_time``;
    bisection between it and the grid value before it then narrows the threshold to
    ``tolerance``. (Scanning first matters: at large gamma the rising branch of (20) can brake
    the feet so hard that they never reach the falling branch, so "at rest" is not monotonic
    in gamma.) Other parameters go to :func:`vibrocontact.scenes.ukp.ukp`; ``progress``: a bar
    over the grid scan (``None``: :func:`vibrocontact.sweep.show_progress`). Returns
    ``(gamma, tried)`` with ``tried`` the ``(gamma, at_rest)`` pairs run (``at_rest`` None
    where the integrator failed on every retry: that value is skipped, and bisection stops at
    it); ``gamma`` is nan if every grid value that ran comes to rest.
    """
    def rests(g):
        """True/False: at rest or not; None: the integrator failed (a gap, skipped)."""
        point = cached_sweep(step_point, [{**parameters, "gamma": float(g)}],
                             progress=False).values[0]
        return None if point["failed"] else bool(point["at_rest"])

    gammas = [float(g) for g in gammas]
    tried = []
    low = high = None
    with tqdm(total=len(gammas), desc="breakdown threshold",
              disable=not show_progress(progress), leave=False) as bar:
        for g in gammas:
            ok = rests(g)
            tried.append((g, ok))
            bar.update()
            if ok is None:
                continue
            if not ok:
                high = g
                break
            low = g
        if high is None:
            return math.nan, tried
        if low is None:
            raise ValueError(f"the rod does not come to rest even at gamma = {gammas[0]}")
        while high - low > tolerance:
            mid = 0.5 * (low + high)
            ok = rests(mid)
            tried.append((mid, ok))
            if ok is None:       # a failed run inside the bracket: stop narrowing there
                break
            if ok:
                low = mid
            else:
                high = mid
    return high, tried
