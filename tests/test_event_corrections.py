"""The constraint family with and without its event corrections, against exact solutions.

``event_corrections=True`` locates the state changes inside a step (stops, slip reversals,
breakaways, impacts) and corrects the step's impulses; ``False`` is the step without them, and
with ``contact_solve="paper"`` the paper's step as printed. The corrections are what makes
state changes second order: measured here on the Coulomb oscillator's stop time. And the
paper's remark that one pair needs no iteration of its active-set loop, measured from
``stats["loop_passes"]`` on single-pair runs of the paper's step.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

import vibrocontact as vc
from vibrocontact import exact, verification
from vibrocontact.verification import observed_order

# steps incommensurate with the oscillator's half period pi, so that the turning points fall
# anywhere inside a step (on a grid 2 pi / n they fall on grid points and hide the error)
STEPS = [0.1 / 2 ** (k / 2) for k in range(13)]


def coulomb_stop_time(dt, **options):
    """Stop time of ``x'' + x = -0.1 sign(x')`` from rest at x = 1 (exact: 5 pi), located inside
    the last sliding step from its velocity and acceleration (``t_n - v_n / a_n``), so that the
    grid does not round it to dt."""
    model = vc.Model([[1.0]], [[1.0]])
    pair = vc.Contact(tangent=[1.0], friction=0.1, normal_force=1.0)
    res = vc.integrate(model, [pair], [1.0], [0.0], 8 * math.pi, dt, **options)
    n = np.nonzero(res.state[:, 0] == 2)[0][-1]
    return res.t[n] - res.v[n, 0] / res.a[n, 0]


@pytest.mark.parametrize("contact_solve", ["checked", "paper"])
def test_event_corrections_make_the_stop_time_second_order(contact_solve):
    _, t_stop, _ = exact.coulomb_oscillator(1.0, 1.0, 0.1)
    assert t_stop == pytest.approx(5 * math.pi)
    err = {ev: np.array([abs(coulomb_stop_time(dt, contact_solve=contact_solve,
                                               event_corrections=ev) - t_stop)
                         for dt in STEPS]) for ev in (True, False)}
    order_with, order_without = observed_order(STEPS, err[True]), observed_order(STEPS, err[False])
    assert 1.8 <= order_with <= 2.2, (order_with, err[True])
    assert 0.6 <= order_without <= 1.5, (order_without, err[False])
    # and the first-order error dominates at small steps: more than 20x at the finest
    assert err[False][-1] > 20 * err[True][-1], (err[False][-1], err[True][-1])


def test_without_corrections_the_step_changes_no_state_inside_a_step():
    """Without the corrections no step is redone with a release at t_n; with them, the bar on
    a wall (a loaded pair that opens) is."""
    from vibrocontact import test_problems as tp
    setup = tp.bar_on_wall(elements=10, speed=1.0, t_end=3.0)
    runs = {ev: vc.integrate(*setup, 1 / 80, event_corrections=ev)
            for ev in (True, False)}
    assert runs[False].stats["event_redos"] == 0
    assert runs[True].stats["event_redos"] >= 1
    assert runs[True].stats["event_corrections"] and not runs[False].stats["event_corrections"]


@pytest.mark.parametrize("value", [1, 0, "yes", None, 1.0])
def test_event_corrections_must_be_a_bool(value):
    model = vc.Model([[1.0]], [[1.0]])
    with pytest.raises(TypeError, match="event_corrections"):
        vc.integrate(model, [], [1.0], [0.0], 1.0, 0.1, event_corrections=value)


def single_pair_runs(event_corrections):
    """The verification chapter's single-pair cases, run with the paper's step."""
    dt = 2 * math.pi / 400
    opts = dict(contact_solve="paper", event_corrections=event_corrections)
    return {
        "Coulomb oscillator": verification.coulomb_oscillator_case(dt, **opts),
        "ramp, k_s > k_f": verification.ramp_block_case(2.7e-3, ks_fn=0.7, **opts),
        "Den Hartog": verification.den_hartog_case(400, **opts),
        "oblique impact": verification.oblique_impact_case(2 * math.pi / 4000, 2.0, **opts),
        "belt stick-slip": verification.belt_case(dt, **opts),
    }


def state_changed(res):
    """Steps (1..) at which the pair changed state (open, stick, slip, or its slip direction)."""
    state, sign = np.asarray(res.state), np.asarray(res.slip_sign)
    reversed_slip = (state[1:] == 2) & (state[:-1] == 2) & (sign[1:] != sign[:-1])
    return np.any((state[1:] != state[:-1]) | reversed_slip, axis=1)


@pytest.mark.parametrize("event_corrections", [True, False])
def test_one_pair_and_the_papers_no_iteration_remark(event_corrections):
    """The paper says that with one pair no iteration of the active-set loop is needed. With
    the loop warm-started from the state at t_n, a step where the pair keeps its state takes
    one pass and a state change at least two (the guess, then the corrected set); the remark
    holds if one correction always suffices, i.e. no step takes more than two passes.

    Measured (the remark FAILS, at a few events): at 400 steps per period, 0-8 steps per run
    take three passes (the oscillator's last turning point and stop, the oblique impact, the
    belt's stick-slip transitions, Den Hartog's stops without the corrections), 6 in all with
    the event corrections and 16 without; every step with more than one pass is one where the state changes, and those
    are under 1.5 % of the steps.
    """
    three_or_more = 0
    for name, case in single_pair_runs(event_corrections).items():
        res = case["result"]
        passes = np.asarray(res.stats["loop_passes"])
        steps = res.stats["steps"]
        assert passes.sum() == steps, name  # the paper's step: the loop at every step
        assert passes[0] == 0, name
        it = np.asarray(res.iterations[1:], int)
        assert np.array_equal(np.bincount(it, minlength=passes.size), passes), name
        multi = it > 1
        changed = state_changed(res)
        # a second pass only where the state changes (the warm start is kept otherwise) ...
        assert not np.any(multi & ~changed), (name, np.nonzero(multi & ~changed)[0])
        # ... and those are few
        assert multi.sum() <= 0.015 * steps, (name, multi.sum(), steps)
        three_or_more += int(passes[3:].sum())
    # the remark, as measured: some single-pair steps need more than one correction
    assert 1 <= three_or_more <= 20, three_or_more


@pytest.mark.parametrize("theta", [0.3, 0.7, 0.9])
def test_a_turn_that_static_friction_cannot_hold_stays_second_order(theta):
    """``x'' + x = F_T`` with ``k_f F_N = 0.1``, ``k_s F_N = 0.3`` from x = 1: it turns at
    -0.8, 0.6 and -0.4, where the spring (above 0.3) breaks the static hold at once, and sticks
    at 0.2 at 4 pi. At ``dt = pi / (N + theta)`` each turn lies at the same place in its step
    for every N. The try of a static stick at a turn once bounded the whole step's friction
    impulse by ``theta k_f + (1 - theta) k_s``; the kinetic part before the turn opposes the
    hold after it, so a hold of 0.6 against a static limit of 0.3 passed, the turn was taken as
    a stop at the step's end, and the error after it was first order (2.0 per halving)."""
    model = vc.Model([[1.0]], [[1.0]])
    pair = vc.Contact(tangent=[1.0], friction=0.1, static_friction=0.3, normal_force=1.0)
    errors = []
    for n in (50, 100, 200):
        res = vc.integrate(model, [pair], [1.0], [0.0], 5 * math.pi, math.pi / (n + theta))
        x = exact.coulomb_oscillator_x(np.minimum(res.t, 4 * math.pi), 1.0, 1.0, 0.1)
        errors.append(np.abs(res.u[:, 0] - x).max())
        assert res.u[-1, 0] == pytest.approx(0.2, abs=2e-3)  # held by static friction
    ratios = np.array(errors[:-1]) / errors[1:]
    assert np.all(ratios > 3.5), (errors, ratios)
