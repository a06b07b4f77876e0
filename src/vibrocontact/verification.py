"""The integrator against exact solutions: each case builds its model, runs, and measures its error.

Every ``*_case`` function takes the time step (and case parameters), runs
:func:`vibrocontact.integrate` on a problem of :mod:`vibrocontact.test_problems` (or its own
model where the table has none) and returns a dict with the computed value(s), the exact value(s)
from :mod:`vibrocontact.exact`, and a scalar ``error`` (relative unless said otherwise), so the
chapter and the tests share one definition. :func:`observed_order` fits the convergence order.
"""
from __future__ import annotations

import math

import numpy as np

from . import events, exact, test_problems
from .contact_states import SLIP, STICK
from .integrate import integrate
from .model import Contact, Model, SeparableLoad


def _ones(t):
    return np.ones_like(t)


def observed_order(dts, errors) -> float:
    """Least-squares slope of ``log(error)`` against ``log(dt)``."""
    dts, errors = np.asarray(dts, float), np.asarray(errors, float)
    keep = errors > 0
    if keep.sum() < 2:
        return math.nan
    return float(np.polyfit(np.log(dts[keep]), np.log(errors[keep]), 1)[0])


def coulomb_oscillator_case(dt: float, x0: float = 1.0, f_over_k: float = 0.1, periods: float = 4.0,
                            **options):
    """``x'' + x = -F sign(x')``, ``m = k = 1``: free decay from rest at ``x0``.

    ``error``: max over the run of ``|x - x_exact| / x0``. Also the stop position and time (the
    stop located inside its step, :func:`vibrocontact.events.contact_events`).
    """
    params = dict(x0=x0, f_over_k=f_over_k, periods=periods)
    setup = test_problems.coulomb_oscillator(**params)
    res = integrate(*setup, dt, **options)
    x = res.u[:, 0]
    x_ex = test_problems.coulomb_oscillator_exact(res.t, **params)
    _, t_stop, x_stop = exact.coulomb_oscillator(x0, 1.0, f_over_k)
    stops = [e.t for e in events.contact_events(res, setup.contacts) if e.kind == "stick"]
    t_stop_num = stops[-1] if stops else 0.0  # the stop located inside its step
    return dict(result=res, error=float(np.abs(x - x_ex).max() / abs(x0)),
                stop_position=float(x[-1]), exact_stop_position=x_stop,
                stop_time=float(t_stop_num), exact_stop_time=t_stop)


def ramp_block_case(dt: float, rate: float = 1.0, kf_fn: float = 0.5, ks_fn: float | None = None,
                    mass: float = 1.0, t_end: float = 2.0, **options):
    """Block under ``F = rate t``; ``error``: ``|x(t_end) - exact| / exact``.

    Also the breakaway time (first time the pair is reported slipping), the push there, and the
    largest displacement while sticking (creep).
    """
    params = dict(rate=rate, kf_fn=kf_fn, ks_fn=ks_fn, mass=mass, t_end=t_end)
    res = integrate(*test_problems.ramp_block(**params), dt, **options)
    x_ex, tb = test_problems.ramp_block_exact(res.t, **params)
    first = int(np.argmax(res.state[:, 0] == SLIP))
    return dict(result=res, error=float(abs(res.u[-1, 0] - x_ex[-1]) / x_ex[-1]),
                breakaway_time=float(res.t[first]), exact_breakaway_time=tb,
                push_before=float(rate * res.t[first - 1]), push_at=float(rate * res.t[first]),
                creep=float(np.abs(res.u[:first, 0]).max()))


def den_hartog_case(steps_per_period: int, frequency_ratio: float = 1.5,
                    friction_ratio: float = 0.6, periods: int = 12, **options):
    """Forced Coulomb oscillator (``m = k = P = 1``) started on Den Hartog's periodic orbit.

    ``error``: relative error of the amplitude over the last two forcing periods.
    """
    b, r = frequency_ratio, friction_ratio
    X, phase = exact.den_hartog_orbit(b, r)
    model = Model([[1.0]], [[1.0]], load=SeparableLoad([1.0], lambda t: np.cos(b * t + phase)))
    pair = Contact(tangent=[1.0], friction=r, normal_force=1.0)
    T = 2 * math.pi / b
    dt = T / steps_per_period
    res = integrate(model, [pair], [X], [0.0], periods * T, dt, **options)
    tail = res.t >= (periods - 2) * T
    amp = float(np.abs(res.u[tail, 0]).max())
    A = exact.den_hartog_amplitude(b, r)
    return dict(result=res, error=abs(amp - A) / A, amplitude=amp, exact_amplitude=A,
                orbit_amplitude=X, stuck=bool(np.any(res.state[1:, 0] == STICK)))


def oblique_impact_case(dt: float, v_tangent: float, v_normal: float = 1.0, friction: float = 0.5,
                        height: float = 0.1, g: float = 9.81, t_end: float = 1.0, **options):
    """Point mass thrown at a floor (``y >= 0``): plastic impact with friction, slide to rest.

    With ``g = 0`` the impact is pure and ``error`` is that of the tangential speed after impact
    (it must vanish to round-off); otherwise ``error`` is the stop position's relative error.
    """
    load = SeparableLoad([0.0, -g], _ones) if g else None
    model = Model(np.eye(2), np.zeros((2, 2)), load=load)
    floor = Contact(tangent=[1.0, 0.0], normal=[0.0, -1.0], gap=0.0, friction=friction)
    res = integrate(model, [floor], [0.0, height], [v_tangent, -v_normal], t_end, dt,
                    **options)
    k = int(np.argmax(res.state[:, 0] > 0))
    if g == 0:
        v_after = exact.oblique_plastic_impact(v_tangent, v_normal, friction)
        return dict(result=res, v_after=float(res.v[k, 0]), exact_v_after=v_after,
                    error=abs(res.v[k, 0] - v_after) / abs(v_tangent))
    ref = exact.drop_and_slide(height, v_tangent, v_normal, friction, g)
    return dict(result=res, v_after=float(res.v[k, 0]), exact_v_after=ref["v_after"],
                stop_position=float(res.u[-1, 0]), exact_stop_position=ref["x_stop"],
                error=abs(res.u[-1, 0] - ref["x_stop"]) / abs(ref["x_stop"]))


def bar_impact_case(n_elements: int, dt: float, speed: float = 1.0, t_end: float = 4.0):
    """Free elastic bar (``L = EA = rhoA = 1``, ``c = 1``) hitting a rigid wall at its left end.

    Returns the contact duration (first impact to the last release, each located inside its step
    by :func:`vibrocontact.events.contact_events`) and the rebound speed (momentum over
    mass after release); continuum: ``2 L/c`` and the impact speed.
    """
    setup = test_problems.bar_on_wall(elements=n_elements, speed=speed, t_end=t_end)
    res = integrate(*setup, dt)
    found = events.contact_events(res, setup.contacts)  # located inside their steps
    impacts = [e.t for e in found if e.kind == "impact"]
    releases = [e.t for e in found if e.kind == "release"]
    duration = releases[-1] - impacts[0] if releases else math.inf
    M = setup.model.M
    rebound = float((M @ res.v[-1]).sum() / M.sum())
    T, v_ex = test_problems.bar_on_wall_exact(speed=speed)
    return dict(result=res, duration=duration, exact_duration=T, rebound=rebound,
                exact_rebound=v_ex, error=abs(duration - T) / T)


def belt_case(dt: float, kf_fn: float = 0.3, ks_fn: float = 0.5, belt_speed: float = 0.1,
              cycles: int = 3, **options):
    """Mass-spring on a belt (``m = k = 1``): stick and slip durations of the limit cycle.

    Starts at the beginning of a sticking phase. ``error``: the larger error of the last cycle's
    extreme positions, relative to the cycle's span. The stick and slip durations are returned
    too, from the stops and breakaways located inside their steps
    (:func:`vibrocontact.events.contact_events`).
    """
    params = dict(kf_fn=kf_fn, ks_fn=ks_fn, belt_speed=belt_speed, cycles=cycles)
    ref = test_problems.belt_exact(**params)
    period = ref["t_stick"] + ref["t_slip"]
    setup = test_problems.belt(**params)
    res = integrate(*setup, dt, **options)
    found = events.contact_events(res, setup.contacts)
    starts = np.array([e.t for e in found if e.kind == "stick"])  # slip -> stick
    ends = np.array([e.t for e in found if e.kind == "breakaway"])  # stick -> slip
    t_stick = float(ends[-1] - starts[starts < ends[-1]][-1])
    t_slip = float(starts[-1] - ends[ends < starts[-1]][-1])
    # extreme positions of the last cycle (the samples' extremes)
    last = res.t >= res.t[-1] - period
    x_high, x_low = float(res.u[last, 0].max()), float(res.u[last, 0].min())
    scale = ref["x_high"] - ref["x_low"]
    err = max(abs(x_high - ref["x_high"]), abs(x_low - ref["x_low"])) / scale
    return dict(result=res, t_stick=t_stick, exact_t_stick=ref["t_stick"], t_slip=t_slip,
                exact_t_slip=ref["t_slip"], x_high=x_high, x_low=x_low,
                exact_x_high=ref["x_high"], exact_x_low=ref["x_low"], error=err)


def convergence_study(case, steps, **params):
    """Run ``case(step, **params)`` for each step size; return (steps, errors, observed order)."""
    errors = [case(s, **params)["error"] for s in steps]
    return np.asarray(steps, float), np.asarray(errors), observed_order(steps, errors)


#: The convergence studies of the book's verification chapter: name -> (case, steps, params).
#: Steps are time steps, except for Den Hartog's case (steps per forcing period). The unit
#: oscillators' steps ``2 pi / (n + 0.3)`` put their turning points and stops inside a step,
#: at the same place for every n (on ``2 pi / n`` they fall on grid points and hide the error
#: of an event inside a step).
_UNIT_STEPS = [2 * math.pi / (n + 0.3) for n in (100, 200, 400, 800)]
CONVERGENCE_STUDIES = {
    "Coulomb oscillator": (coulomb_oscillator_case, _UNIT_STEPS, {}),
    "ramp, k_s = k_f": (ramp_block_case, [1.1e-2, 5.3e-3, 2.7e-3, 1.3e-3], {}),
    "ramp, k_s > k_f": (ramp_block_case, [1.1e-2, 5.3e-3, 2.7e-3, 1.3e-3], {"ks_fn": 0.7}),
    "impact, slide to rest": (lambda dt, **options: oblique_impact_case(dt, 2.0, **options),
                              [1e-2, 5e-3, 2.5e-3, 1.25e-3], {}),
    "belt stick-slip": (belt_case, _UNIT_STEPS, {}),
    "Den Hartog": (den_hartog_case, [100, 200, 400, 800], {}),
}


def convergence_studies(names=None, progress=False, **options):
    """Run the book's convergence studies (:data:`CONVERGENCE_STUDIES`).

    ``options`` go to :func:`vibrocontact.integrate` (e.g. ``contact_solve="lcp"``).
    Returns ``{name: (dts, errors, order)}`` with ``dts`` the time steps (for Den Hartog's
    case converted from steps per forcing period to the step, ``T_forcing/steps``).
    ``progress=True`` prints one line per finished study.
    """
    names = list(CONVERGENCE_STUDIES) if names is None else list(names)
    out = {}
    for name in names:
        case, steps, params = CONVERGENCE_STUDIES[name]
        steps_out, errors, order = convergence_study(case, steps, **params, **options)
        if name == "Den Hartog":
            steps_out = 2 * math.pi / 1.5 / np.asarray(steps, float)
            order = observed_order(steps_out, errors)
        out[name] = (steps_out, errors, order)
        if progress:
            print(f"{name}: order {order:.2f}")
    return out


def iteration_histogram(results: dict, largest: int = 4):
    """Active-set iterations per step of each result, counted.

    Returns ``{name: counts}`` with ``counts[k]`` the number of steps that took ``k``
    iterations for ``k = 1 .. largest - 1`` and ``counts[largest]`` those that took
    ``largest`` or more (row 0, the initial state, is left out); ``counts["state
    changes"]`` the steps at which a pair changed state (open, stick, slip, or the slip's
    direction) and
    ``counts["extra at a change"]`` how many of those took more than one iteration.
    """
    out = {}
    for name, res in results.items():
        it = np.asarray(res.iterations[1:], dtype=int)
        counts = {k: int(np.sum(it == k)) for k in range(1, largest)}
        counts[largest] = int(np.sum(it >= largest))
        state = np.asarray(res.state)
        sign = np.asarray(res.slip_sign)
        reversed_slip = (state[1:] == SLIP) & (state[:-1] == SLIP) & (sign[1:] != sign[:-1])
        changed = np.any((state[1:] != state[:-1]) | reversed_slip, axis=1)
        counts["state changes"] = int(changed.sum())
        counts["extra at a change"] = int(np.sum(it[changed] > 1))
        out[name] = counts
    return out
