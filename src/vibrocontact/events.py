"""Contact events located inside their steps from a run's samples.

A time stepper knows an event only to within its step: a pair is open at one saved time and
closed at the next, slipping at one and stuck at the next. The estimates here place the event
inside that step, to second order in the step where the motion is smooth on each side of it:

* an **impact** by free flight from the last open sample: the distance to the surface
  ``s = gap - n @ u`` (length, ``>= 0`` while open), its rate and its acceleration there give
  the first root of ``s + s' tau + s'' tau^2 / 2`` in the step (:func:`impact_instant`);
* a **release**, a **stick** (a slip that stops), a **reversal** (a slip that turns within a
  step) and a **breakaway** (a stick that starts to slip) where a quantity that vanishes at
  the event reaches zero on the line through its last two samples before it
  (:func:`line_zero`): the normal force, the slip speed, and the margin to the cone
  ``k_s F_N - |F_T|``. Only the samples before the event: after it the acceleration jumps
  (the friction force turns or vanishes), so a line across the event is first order. A
  plastic contact leaves its surface tangentially (the gap grows like the cube of the time
  since the release), so the gap after a release locates nothing to second order either.

Moreau-Jean reports the forces of a step as its impulses over ``dt`` (the step's means): those
samples stand at the step's midpoint, and the estimates use them there.

The estimates need the steps around the event saved (``save_every=1``, the default); with fewer
rows the "step" is the span between two saved rows, and the instant is only that close.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .contact_states import OPEN, SLIP, STICK

#: Families whose forces are the step's means (impulse / dt), not the forces at ``t_k``.
STEP_MEAN_FORCES = frozenset({"moreau-jean"})
#: The kinds of :class:`ContactEvent`.
KINDS = ("impact", "release", "stick", "breakaway", "reversal")


@dataclass(frozen=True)
class ContactEvent:
    """One located event of pair ``pair`` (its index in the contacts): ``kind`` one of
    :data:`KINDS`, at time ``t`` (time units), inside the step that ends at saved row ``row``.

    Examples
    --------
    >>> from vibrocontact.events import ContactEvent
    >>> ContactEvent("impact", 0, 1.5708, 158).kind
    'impact'
    """

    kind: str
    pair: int
    t: float
    row: int


def impact_instant(t_open: float, span: float, distance: float, rate: float,
                   acceleration: float = 0.0) -> float:
    """Instant of an impact in the step ``[t_open, t_open + span]`` from the last open sample:
    the first root of ``distance + rate tau + acceleration tau^2 / 2`` with ``0 <= tau <= span``
    (``distance >= 0`` the distance to the surface, ``rate`` its rate, negative when closing).
    Where free flight does not reach the surface in the step (the surface was reached by a
    force, or round-off), its closest approach or the end of the step: ``tau`` clipped to
    ``[0, span]``.
    """
    if span <= 0.0 or not math.isfinite(distance + rate + acceleration):
        raise ValueError("impact_instant needs a positive span and finite samples")
    distance, half = max(distance, 0.0), 0.5 * acceleration
    if abs(half) * span <= 1e-12 * abs(rate):  # a straight flight
        tau = distance / -rate if rate < 0.0 else span
    elif rate * rate < 4.0 * half * distance:  # it turns away first: its closest approach
        tau = -rate / acceleration
    else:
        # the roots of half tau^2 + rate tau + distance, computed without cancellation
        q = -0.5 * (rate + math.copysign(math.sqrt(rate * rate - 4.0 * half * distance), rate))
        ahead = [r for r in (q / half, distance / q if q else 0.0) if r >= 0.0]
        tau = min(ahead) if ahead else span
    return float(t_open + min(max(tau, 0.0), span))


def line_zero(t_before: float, t_last: float, y_before: float, y_last: float,
              span_after: float) -> float:
    """Where the line through ``(t_before, y_before)`` and ``(t_last, y_last)`` of a quantity
    ``y >= 0`` that vanishes at an event reaches zero, at most ``span_after`` past ``t_last``
    (the next sample, after the event). Where ``y`` does not fall toward zero (the event came
    with a jump, say of the load), ``t_last``."""
    if not (t_last > t_before and y_last >= 0.0 and span_after >= 0.0):
        raise ValueError("line_zero needs t_before < t_last, y_last >= 0 and span_after >= 0")
    fall = y_before - y_last
    if not fall > 0.0:
        return float(t_last)
    return float(t_last + min(y_last * (t_last - t_before) / fall, span_after))


def vanishing_at(t, y, k: int, fits: bool, lag: float = 0.0) -> float:
    """An event between saved rows ``k - 1`` and ``k`` located by :func:`line_zero` from the
    samples ``y`` of rows ``k - 2`` and ``k - 1``; ``fits``: both rows are in the state the
    event ends. ``lag``: the samples stand at ``t - lag`` (Moreau-Jean's step means: half a
    step). Where there is no such line (too few rows before the event), the row ``k``."""
    if k < 2 or not fits or not y[k - 1] >= 0.0:
        return float(t[k])
    return line_zero(t[k - 2] - lag, t[k - 1] - lag, float(y[k - 2]), float(y[k - 1]),
                     float(t[k] - t[k - 1]) + lag)


def force_lag(result) -> float:
    """How far before its row a run's force sample stands (time units): half a step for the
    families whose forces are step means (:data:`STEP_MEAN_FORCES`), else 0."""
    if result.stats.get("method") not in STEP_MEAN_FORCES:
        return 0.0
    steps = np.asarray(result.steps)
    return 0.5 * float(result.t[-1] / steps[-1]) if steps[-1] > 0 else 0.0


def contact_events(result, contacts) -> list[ContactEvent]:
    """The located impacts, releases, stops, breakaways and turns of a run's pairs (the kinds
    of :data:`KINDS`).

    ``result``: what :func:`vibrocontact.integrate` returned for ``contacts`` (the same list).
    Returns the events in time order. A pair that closes and releases within one step gives an
    impact and a release in the same row. A pair with a prescribed normal force has no impact
    or release; a pair without a tangent row no friction event.

    Examples
    --------
    >>> import numpy as np, vibrocontact as vc
    >>> from vibrocontact.events import contact_events
    >>> model = vc.Model([[1.0]], [[1.0]])  # x'' + x = 0, from x = 0.5 at rest
    >>> wall = vc.Contact(normal=[-1.0], gap=0.0)  # the wall x >= 0
    >>> res = vc.integrate(model, [wall], [0.5], [0.0], 2.0, 0.01)
    >>> [(e.kind, round(e.t, 4)) for e in contact_events(res, [wall])]  # exact: pi/2
    [('impact', 1.5708)]
    """
    contacts = list(contacts)
    if result.state.shape[1] != len(contacts):
        raise ValueError(f"the result has {result.state.shape[1]} pairs, "
                         f"contacts {len(contacts)}")
    lag = force_lag(result)
    found = []
    for j, pair in enumerate(contacts):
        if pair.normal is not None:
            found += _normal_events(result, j, pair, lag)
        if pair.tangent is not None and pair.friction > 0.0:
            found += _friction_events(result, j, pair, lag)
    return sorted(found, key=lambda e: (e.t, e.row, KINDS.index(e.kind), e.pair))


def _normal_events(result, j, pair, lag) -> list[ContactEvent]:
    t, u, v, a = result.t, result.u, result.v, result.a
    n = np.asarray(pair.normal, float)
    closed = result.state[:, j] != OPEN
    touched = closed | (result.normal_impulse[:, j] > 0.0)  # closed, or pushed in the step
    out = []
    for k in np.nonzero(touched[1:] & ~closed[:-1])[0] + 1:
        out.append(ContactEvent("impact", j, impact_instant(
            t[k - 1], t[k] - t[k - 1], float(pair.gap - n @ u[k - 1]),
            float(-(n @ v[k - 1])), float(-(n @ a[k - 1]))), int(k)))
    for k in np.nonzero((touched[1:] | closed[:-1]) & ~closed[1:])[0] + 1:
        out.append(ContactEvent("release", j, vanishing_at(
            t, result.normal_force[:, j], k, k >= 2 and closed[k - 2] and closed[k - 1],
            lag), int(k)))
    return out


def _friction_events(result, j, pair, lag) -> list[ContactEvent]:
    t, state, sign = result.t, result.state[:, j], result.slip_sign[:, j]
    slip = result.v @ np.asarray(pair.tangent, float) - pair.surface_velocity
    margin = pair.static_friction * result.normal_force[:, j] - np.abs(result.tangent_force[:, j])
    out = []
    changes = (state[1:] != state[:-1]) | (sign[1:] != sign[:-1])
    for k in np.nonzero(changes)[0] + 1:
        before, now = state[k - 1], state[k]
        fits = k >= 2 and state[k - 2] == before
        if before == SLIP and now != OPEN and (now == STICK or sign[k] != sign[k - 1]):
            # the slip speed falls to zero smoothly before the event; after it the
            # acceleration jumps (the friction force turns or vanishes), so only the
            # samples before it draw the line
            kind = "stick" if now == STICK else "reversal"
            out.append(ContactEvent(kind, j, vanishing_at(
                t, np.abs(slip), k, fits and sign[k - 2] == sign[k - 1]), int(k)))
        elif before == STICK and now == SLIP:
            out.append(ContactEvent("breakaway", j, vanishing_at(
                t, np.maximum(margin, 0.0), k, fits, lag), int(k)))
    return out
