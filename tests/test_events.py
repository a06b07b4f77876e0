"""Impacts and releases located inside their steps (vibrocontact.events): exact on the motions
their estimates assume, second order on the constraint method's runs against exact and
event-driven instants, and first order where Moreau-Jean's release is."""
from __future__ import annotations

import math

import numpy as np
import pytest

import vibrocontact as vc
from vibrocontact import events, test_problems, work_precision as wp
from vibrocontact.reference import event_driven


def test_an_impact_on_a_parabola_is_found_exactly():
    # s(tau) = 0.3 - 2 tau + 5 tau^2 / 2: first root 0.2 (the second, 0.6, lies beyond)
    assert events.impact_instant(1.0, 0.5, 0.3, -2.0, 5.0) == pytest.approx(1.2, abs=1e-14)
    assert events.impact_instant(0.0, 1.0, 0.3, -0.5) == pytest.approx(0.6, abs=1e-15)
    # accelerating into the wall from rest: s = 0.02 - tau^2 / 2
    assert events.impact_instant(0.0, 1.0, 0.02, 0.0, -1.0) == pytest.approx(0.2, abs=1e-14)


def test_a_flight_that_misses_the_surface_is_clipped_to_its_step():
    assert events.impact_instant(0.0, 0.1, 1.0, -1.0) == 0.1  # the surface is 1 away
    assert events.impact_instant(0.0, 0.1, 0.01, 0.5) == 0.1  # moving away
    # turning back before the surface: its closest approach, at tau = 0.5
    assert events.impact_instant(0.0, 1.0, 0.3, -1.0, 2.0) == pytest.approx(0.5)
    with pytest.raises(ValueError, match="positive span"):
        events.impact_instant(0.0, 0.0, 0.1, -1.0)
    with pytest.raises(ValueError, match="finite"):
        events.impact_instant(0.0, 0.1, math.nan, -1.0)


def test_a_vanishing_quantity_is_zero_where_its_line_reaches_zero():
    assert events.line_zero(1.0, 1.1, 0.5, 0.2, 0.1) == pytest.approx(1.1 + 0.2 / 3)
    assert events.line_zero(1.0, 1.1, 0.5, 0.2, 0.02) == pytest.approx(1.12)  # clipped
    assert events.line_zero(1.0, 1.1, 0.2, 0.5, 0.1) == 1.1  # not falling: a jump
    with pytest.raises(ValueError):
        events.line_zero(1.1, 1.0, 0.5, 0.2, 0.1)


def test_step_means_are_read_at_their_midpoints():
    t = np.array([0.0, 0.1, 0.2, 0.3])
    force = np.array([0.0, 0.4, 0.2, 0.0])  # means of the steps ending at 0.1 and 0.2
    assert events.vanishing_at(t, force, 3, True) == pytest.approx(0.3)
    assert events.vanishing_at(t, force, 3, True, lag=0.05) == pytest.approx(0.25)
    assert events.vanishing_at(t, force, 3, False) == 0.3  # nothing to draw a line through


def _oscillator_impact(dt):
    """x'' + x = 0 from x = 0.5 at rest onto the wall x >= 0: impact at pi/2 at speed 0.5."""
    model, wall = vc.Model([[1.0]], [[1.0]]), vc.Contact(normal=[-1.0], gap=0.0)
    res = vc.integrate(model, [wall], [0.5], [0.0], 2.0, dt)
    impacts = [e for e in events.contact_events(res, [wall]) if e.kind == "impact"]
    assert len(impacts) == 1
    return impacts[0].t


def test_an_impact_after_accelerated_flight_converges_at_second_order():
    errors = [abs(_oscillator_impact(dt) - math.pi / 2) for dt in (0.1, 0.05, 0.025, 0.0125)]
    orders = np.log2(np.array(errors[:-1]) / errors[1:])
    assert np.all(orders > 1.8), (errors, orders)
    # the samples alone are off by up to a step
    assert errors[0] < 0.02 * 0.1


@pytest.fixture(scope="module")
def bar_release_reference():
    model, contacts, u0, v0, t_end = wp.bar_problem()
    ref = event_driven(model, contacts, u0, v0, t_end, rtol=1e-12)
    return [e["t"] for e in ref.events if e["kind"] == "release"][-1]


def _bar_release(method, dt):
    model, contacts, u0, v0, t_end = wp.bar_problem()
    res = vc.integrate(model, contacts, u0, v0, t_end, dt, method=method)
    found = [e for e in events.contact_events(res, contacts) if e.kind == "release"]
    assert len(found) == 1, found
    return found[0].t


def test_the_bars_release_converges_at_second_order(bar_release_reference):
    dts = (1.25e-3, 6.25e-4, 3.125e-4)
    errors = np.array([abs(_bar_release("constraint", dt) - bar_release_reference)
                       for dt in dts])
    orders = np.log2(errors[:-1] / errors[1:])
    assert np.all(orders > 1.8), (errors, orders)
    assert errors[-1] < 0.05 * dts[-1]  # well inside the step


def test_moreau_jeans_release_stays_first_order(bar_release_reference):
    dts = (1.25e-3, 6.25e-4, 3.125e-4)
    errors = np.array([abs(_bar_release("moreau-jean", dt) - bar_release_reference)
                       for dt in dts])
    orders = np.log2(errors[:-1] / errors[1:])
    assert np.all((orders > 0.8) & (orders < 1.4)), (errors, orders)


def _coulomb_events(dt):
    """x'' + x = F_T, k_f F_N = 0.1, k_s F_N = 0.3, from x = 1 at rest: it turns at pi, 2 pi
    and 3 pi (at -0.8, 0.6, -0.4) and sticks at 4 pi (at 0.2, where k_s F_N holds it)."""
    model = vc.Model([[1.0]], [[1.0]])
    pair = vc.Contact(tangent=[1.0], friction=0.1, static_friction=0.3, normal_force=1.0)
    res = vc.integrate(model, [pair], [1.0], [0.0], 4.5 * math.pi, dt)
    found = events.contact_events(res, [pair])
    assert [e.kind for e in found] == ["reversal"] * 3 + ["stick"], found
    return np.array([e.t for e in found]) - math.pi * np.arange(1, 5)


def test_turning_points_and_a_stop_converge_at_second_order():
    # dt = pi / (N + 0.3): every turning point lies at the same place inside its step
    errors = np.array([np.abs(_coulomb_events(math.pi / (n + 0.3))) for n in (50, 100, 200)])
    orders = np.log2(errors[:-1] / errors[1:])
    assert np.all(orders > 1.8), (errors, orders)


@pytest.mark.parametrize("dt", [0.01, 0.003, 1e-3])
def test_a_breakaway_under_a_rising_push_is_found_exactly(dt):
    setup = test_problems.ramp_block(ks_fn=0.7, kf_fn=0.5)  # F = t reaches k_s F_N at 0.7
    res = vc.integrate(*setup, dt)
    found = events.contact_events(res, setup.contacts)
    assert [e.kind for e in found] == ["breakaway"]
    assert found[0].t == pytest.approx(0.7, abs=1e-12)


def test_contact_events_check_their_pairs_and_skip_prescribed_forces():
    model = vc.Model(np.eye(2), np.eye(2))
    wall = vc.Contact(normal=[-1.0, 0.0], gap=0.0)
    floor = vc.Contact(tangent=[0.0, 1.0], friction=0.3, normal_force=1.0)
    res = vc.integrate(model, [wall, floor], [0.5, 0.0], [0.0, 1.0], 2.0, 0.01)
    found = events.contact_events(res, [wall, floor])
    assert [e.kind for e in found if e.pair == 0] == ["impact"]
    # the floor's pair has a prescribed normal force: friction events only
    assert {e.kind for e in found if e.pair == 1} <= {"stick", "breakaway", "reversal"}
    assert any(e.pair == 1 for e in found)
    with pytest.raises(ValueError, match="pairs"):
        events.contact_events(res, [wall])
