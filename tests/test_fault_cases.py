"""Degenerate and fault cases of the constraint integrator, each with a defined behaviour.

Each case either works (and the test says what "works" means) or raises a clear error naming the
cause; never NaN in a result. Minimised reproducers of solver bugs found by the property tests
(``test_properties.py``) are kept here as regression tests (they were ``xfail`` until fixed).
"""
from __future__ import annotations

import numpy as np
import pytest

import vibrocontact as vc


def _energy(M, K, res):
    M, K = np.atleast_2d(M), np.atleast_2d(K)
    return (0.5 * np.einsum("ki,ij,kj->k", res.v, M, res.v)
            + 0.5 * np.einsum("ki,ij,kj->k", res.u, K, res.u))


# ---- reproducers of solver bugs found here, now fixed (regression tests) ---------------------

@pytest.mark.parametrize("v0", [0.06, 0.075, 0.09])
def test_frictionless_pull_away_impact_does_not_cycle(v0):
    """Unit mass pulled away from a wall (u <= 0) by a constant force 1, touching it and moving
    into it at v0 with dt/2 < v0 < dt: closed, S_N = v0 - dt < 0 -> released; open, the free
    step penetrates by v0 dt - dt^2/2 > 0 -> closed; ... The scalar LCP is well posed; the answer
    is the plastic impact at t = 0 followed by free flight back (u(t) = -t^2/2 for u0 = 0)."""
    model = vc.Model([[1.0]], [[0.0]], load=[-1.0])
    res = vc.integrate(model, [vc.Contact(normal=[1.0], gap=0.0)], [0.0], [v0], 0.5, 0.1)
    assert res.u[:, 0].max() <= 1e-12
    assert np.all(np.isfinite(res.u))


def test_grazing_oscillator_never_cycles():
    """m = k = 1, amplitude 1, a wall at 1 - eps: about 7 % of the gaps eps in [1e-8, 1e-2] raise
    'active-set loop cycled' at dt = 0.1 and at dt = 0.001 (smaller dt does not cure it)."""
    model = vc.Model([[1.0]], [[1.0]])
    failures = []
    for dt in (0.1, 0.001):
        for gap in 1 - np.geomspace(1e-2, 1e-8, 60):
            try:
                vc.integrate(model, [vc.Contact(normal=[1.0], gap=gap)], [0.0], [1.0], 3.0, dt)
            except vc.ContactSolverError as err:
                failures.append((dt, gap, str(err)))
    assert failures == []


def test_touching_and_separating_start_is_open():
    """A unit mass on a floor (-u <= 0) under gravity 1, launched upward at v0 = 1: at t = 0 the
    pair is separating, so F_N(0) = 0, a(0) = -1 and the flight is exact (u = t - t^2/2; GN22 is
    exact for constant acceleration). The solver reports F_N(0) = 1, a(0) = 0, state closed at
    t = 0 (since a5a0ea3 the flight itself is right: only the reported initial data are wrong;
    before it the flight was off by dt/2 * t)."""
    model = vc.Model([[1.0]], [[0.0]], load=[-1.0])
    res = vc.integrate(model, [vc.Contact(normal=[-1.0], gap=0.0)], [0.0], [1.0], 1.0, 0.1)
    assert res.state[0, 0] == 0
    assert res.normal_force[0, 0] == 0.0
    assert res.a[0, 0] == pytest.approx(-1.0, abs=1e-14)
    t = res.t
    assert np.allclose(res.u[:, 0], t - t * t / 2, atol=1e-12)


@pytest.mark.parametrize("contact_solve", ["checked", "paper", "lcp"])
def test_negative_continuous_friction_coefficient_is_mirror_symmetric(contact_solve):
    """Law (20) with gamma = 2 gives k_f(0.3) = -14.3 k_f < 0: friction falling with speed
    below zero, which drives the slip (the paper's breakdown branch). The law is defined there,
    so the run goes on (as it did before 0.3): finite, the block accelerating along its slip
    with F_T = -k_f(v) F_N sign(v), and a block sliding at -0.3 the mirror image of one at +0.3.
    Once the step's check took |F_T| > k_s F_N for a cone violation, and the LCP fall-back had no
    cone for a negative coefficient: the run ended non-finite at step 1."""
    out = []
    for v0 in (0.3, -0.3):
        p = vc.Contact(tangent=[1.0], friction=0.1, normal_force=1.0, friction_gamma=2.0)
        out.append(vc.integrate(vc.Model([[1.0]], [[0.0]]), [p], [0.0], [v0], 0.05, 0.01,
                                contact_solve=contact_solve))
    pos, neg = out
    assert np.all(np.isfinite(pos.u)) and np.all(np.isfinite(pos.v))
    assert np.allclose(neg.v, -pos.v, rtol=1e-12, atol=0)
    assert np.allclose(neg.tangent_force, -pos.tangent_force, rtol=1e-12, atol=0)
    assert np.all(neg.slip_sign[neg.state == 2] == -1)
    assert np.all(pos.state[:, 0] == 2) and np.all(np.diff(pos.v[:, 0]) > 0)  # driven along
    a, b, beta = p.friction_curve
    k = 0.1 * (1 + 2.0 * (1 - a * np.exp(beta * pos.v[:, 0]) - b * np.exp(-beta * pos.v[:, 0])))
    assert k[0] == pytest.approx(-1.4273074, rel=1e-6)
    # the force at each t_k is the law's at that slip speed, F_T = -k_f(v) F_N, and m a = F_T
    assert np.allclose(pos.tangent_force[:, 0], -k, rtol=1e-12, atol=0)
    assert np.allclose(pos.a[:, 0], pos.tangent_force[:, 0], rtol=1e-12, atol=0)


def test_default_scheme_is_the_trapezoidal_rule_as_documented():
    """integrate(): default (1/2, 1/2), the trapezoidal rule, conserves 1/2 v'Mv + 1/2 u'Ku of a
    free undamped oscillator to round-off (beta0 = 1, i.e. Newmark beta = 1/2, changes it by 6 %
    at omega dt = 0.5: the default was that before commit 4ac8445)."""
    res = vc.integrate(vc.Model([[1.0]], [[1.0]]), [], [1.0], [0.0], 10.0, 0.5)
    assert np.ptp(_energy([[1.0]], [[1.0]], res)) < 1e-14
    res = vc.integrate(vc.Model([[1.0]], [[1.0]]), [], [1.0], [0.0], 10.0, 0.5, beta0=1.0)
    assert np.ptp(_energy([[1.0]], [[1.0]], res)) > 1e-2


def test_release_does_not_feed_energy():
    """Frictionless wall on DOF 0 of a 2-DOF chain, closed and pushed at t = 0; the force decays
    through zero inside a step and the pair opens. With the trapezoidal rule the energy must not
    grow; before commit a5a0ea3 it ended 1e-6 E0 above E0 at dt = 0.01 (F_N(t_n) > 0 acted for
    the whole step after the pair opened)."""
    M = np.diag([0.1, 0.1])
    K = np.array([[1.8668259, 4.0116897], [4.0116897, 8.6208651]])
    res = vc.integrate(vc.Model(M, K), [vc.Contact(normal=[1.0, 0.0], gap=0.0)], [0.0, -0.077],
                       [0.0, 0.03], 0.4, 0.01, beta0=0.5)
    assert np.any(res.state[:, 0] == 2) and res.state[-1, 0] == 0  # closed, then released
    E = _energy(M, K, res)
    assert np.all(np.diff(E) <= 1e-12 * E[0])


# ---- defined behaviour of degenerate input ----------------------------------------------------

def _block(**kw):
    """Unit mass on a spring k = 1 over a floor pair (prescribed F_N = 1, k_f = 0.3)."""
    pair = dict(tangent=[1.0], friction=0.3, normal_force=1.0)
    pair.update(kw)
    return vc.Model([[1.0]], [[1.0]]), vc.Contact(**pair)


def test_zero_mass_on_a_contact_dof_is_refused_at_the_door():
    with pytest.raises(ValueError, match="positive definite"):
        vc.Model(np.diag([1.0, 0.0]), np.eye(2))


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_input_is_refused_with_its_name(bad):
    model, pair = _block()
    ok = dict(u0=[1.0], v0=[0.0], t_end=1.0, dt=0.1)
    with pytest.raises(ValueError, match="M"):
        vc.Model([[bad]], [[1.0]])
    with pytest.raises(ValueError, match="K"):
        vc.Model([[1.0]], [[bad]])
    with pytest.raises(ValueError, match="C"):
        vc.Model([[1.0]], [[1.0]], C=[[bad]])
    with pytest.raises(ValueError, match="load"):
        vc.Model([[1.0]], [[1.0]], load=[bad])
    with pytest.raises(ValueError, match="load"):
        vc.integrate(vc.Model([[1.0]], [[1.0]], load=vc.SeparableLoad([1.0], lambda t: t * bad)),
                     [pair], **ok)
    for name in ("gap", "friction", "surface_velocity", "friction_gamma"):
        with pytest.raises(ValueError, match=name):
            vc.Contact(normal=[1.0], tangent=None if name == "gap" else [1.0], **{name: bad})
    with pytest.raises(ValueError, match="normal"):
        vc.Contact(normal=[bad])
    with pytest.raises(ValueError, match="tangent"):
        vc.Contact(tangent=[bad], normal_force=1.0)
    with pytest.raises(ValueError, match="normal_force"):
        vc.Contact(tangent=[1.0], normal_force=bad)
    with pytest.raises(ValueError, match="normal_force"):
        vc.integrate(model, [vc.Contact(tangent=[1.0], normal_force=lambda t: bad)], **ok)
    with pytest.raises(ValueError, match="normal_force"):
        vc.integrate(model, [vc.Contact(tangent=[1.0], normal_force=np.r_[1.0, bad, np.ones(9)])],
                     **ok)
    for name in ok:
        args = dict(ok)
        args[name] = [bad] if name in ("u0", "v0") else bad
        with pytest.raises(ValueError, match=name):
            vc.integrate(model, [pair], **args)


def test_step_cap_gives_a_clear_error():
    """A frictional impact needs 3 active-set iterations at step 3 (open -> closed -> slip):
    with max_iterations=1 the run must raise a clear error, or at least respect the cap."""
    model = vc.Model(np.eye(2), np.zeros((2, 2)))
    wall = vc.Contact(normal=[0.0, 1.0], tangent=[1.0, 0.0], gap=0.01, friction=0.2)
    res = vc.integrate(model, [wall], [0.0, 0.0], [1.0, 1.0], 0.1, 0.005)
    assert res.iterations.max() > 1
    # the paper's loop alone has no fall-back: its failure is a clear error
    with pytest.raises(vc.ContactSolverError, match=r"max_iterations = 1"):
        vc.integrate(model, [wall], [0.0, 0.0], [1.0, 1.0], 0.1, 0.005, max_iterations=1,
                     contact_solve="paper")
    # by default the step's LCP takes over where the capped loop stops
    capped = vc.integrate(model, [wall], [0.0, 0.0], [1.0, 1.0], 0.1, 0.005, max_iterations=1)
    assert capped.status == 0 and capped.stats["loop_failures"] >= 1


def test_capped_loop_falls_back_to_the_same_plastic_impact():
    """After a capped loop the step's LCP gives the plastic impact of the loop. It once gave an
    elastic bounce: the position level places the pair with its normal velocity reflected (the
    trapezoidal rule), and the velocity-level LCP, on the jump alone (``g1 >= 0``), could not take
    that back; it is now posed on the step's whole impulse (``S_N >= 0``)."""
    model = vc.Model(np.eye(2), np.zeros((2, 2)))
    wall = vc.Contact(normal=[0.0, 1.0], gap=0.01)
    full = vc.integrate(model, [wall], [0.0, 0.0], [1.0, 1.0], 0.1, 0.005)
    capped = vc.integrate(model, [wall], [0.0, 0.0], [1.0, 1.0], 0.1, 0.005, max_iterations=1)
    assert full.v[-1] == pytest.approx([1.0, 0.0], abs=1e-12)
    assert np.allclose(capped.u, full.u, atol=1e-12)


def test_two_identical_rows_act_as_one():
    """Two identical frictionless walls: same motion as one wall, the same total force."""
    model = vc.Model([[1.0]], [[1.0]])
    one = vc.integrate(model, [vc.Contact(normal=[1.0], gap=0.5)], [0.0], [1.0], 6.0, 0.01)
    two = vc.integrate(model, [vc.Contact(normal=[1.0], gap=0.5)] * 2, [0.0], [1.0], 6.0, 0.01)
    assert one.normal_impulse[:, 0].sum() > 0.1  # it hits the wall
    assert np.allclose(two.u, one.u, rtol=0, atol=1e-12)
    assert np.allclose(two.v, one.v, rtol=0, atol=1e-12)
    assert np.allclose(two.normal_force.sum(axis=1), one.normal_force[:, 0], atol=1e-10)
    assert np.allclose(two.normal_impulse.sum(axis=1), one.normal_impulse[:, 0], atol=1e-12)
    assert np.all(two.normal_force >= -1e-12)


def test_two_frictional_pairs_on_one_dof():
    """Two prescribed-force floor pairs on the same DOF act as one with the summed friction
    capacity: a block pushed by 0.5 with 2 x (0.3 x 1) of friction sticks, with 0.7 it slides
    with friction 0.6 in total."""
    for push, sticks in ((0.5, True), (0.7, False)):
        model = vc.Model([[1.0]], [[0.0]], load=[push])
        pairs = [vc.Contact(tangent=[1.0], friction=0.3, normal_force=1.0)] * 2
        res = vc.integrate(model, pairs, [0.0], [0.0], 1.0, 0.01)
        ft = res.tangent_force.sum(axis=1)
        if sticks:  # the split of the holding force between the pairs is not unique
            assert np.abs(res.u).max() == 0.0 and np.abs(res.v).max() == 0.0
            assert np.allclose(ft, -push, atol=1e-12)
            assert np.all(np.abs(res.tangent_force) <= 0.3 + 1e-12)
        else:
            assert np.allclose(res.a[1:, 0], push - 0.6, atol=1e-12)
            assert np.allclose(ft[1:], -0.6, atol=1e-12)


def test_two_walls_on_one_dof_with_different_gaps():
    """Walls at 0.5 and 0.7 on the same DOF: the nearer one acts, the farther never closes."""
    model = vc.Model([[1.0]], [[1.0]])
    res = vc.integrate(model, [vc.Contact(normal=[1.0], gap=0.7), vc.Contact(normal=[1.0], gap=0.5)],
                       [0.0], [1.0], 6.0, 0.01)
    assert np.all(res.state[:, 0] == 0) and np.all(res.normal_impulse[:, 0] == 0)
    assert res.normal_impulse[:, 1].sum() > 0.1
    assert res.u.max() <= 0.5 + 1e-12


def test_prescribed_normal_force_dropping_to_zero_while_sliding():
    """F_N(t) = max(1 - t, 0) under a sliding block: friction k_f F_N(t) until t = 1, then none;
    the block then flies freely (v constant, no NaN, pair open where F_N = 0)."""
    model = vc.Model([[1.0]], [[0.0]])
    fn = lambda t: np.maximum(1.0 - np.asarray(t, float), 0.0)  # noqa: E731
    res = vc.integrate(model, [vc.Contact(tangent=[1.0], friction=0.1, normal_force=fn)],
                       [0.0], [1.0], 2.0, 0.01)
    assert np.all(np.isfinite(res.u)) and np.all(np.isfinite(res.tangent_force))
    t = res.t
    assert np.all(res.state[t < 1 - 1e-9, 0] == 2)
    assert np.allclose(res.tangent_force[:, 0], -0.1 * fn(t), atol=1e-12)
    after = t > 1 + 1e-9
    assert np.all(res.state[after, 0] == 0)
    assert np.ptp(res.v[after, 0]) < 1e-14
    # exact: v(t) = 1 - 0.1 (t - t^2/2) for t <= 1 (trapezoidal rule is exact for a linear force)
    assert res.v[after, 0][0] == pytest.approx(1 - 0.05, abs=1e-12)


def test_prescribed_normal_force_that_jumps():
    """F_N jumps 0.2 -> 2 at t = 0.5 (an array on the grid) under a block pushed by 1 with
    k_f = 0.3, pushed by 0.5: it slides (0.5 > 0.06) and after the jump brakes at 0.1; no NaN,
    the friction law holds on both sides of the jump."""
    model = vc.Model([[1.0]], [[0.0]], load=[0.5])
    t = np.arange(101) * 0.01
    fn = np.where(t < 0.5, 0.2, 2.0)
    res = vc.integrate(model, [vc.Contact(tangent=[1.0], friction=0.3, normal_force=fn)],
                       [0.0], [0.0], 1.0, 0.01)
    assert np.all(np.isfinite(res.u)) and np.all(np.isfinite(res.tangent_force))
    st_, ft = res.state[:, 0], res.tangent_force[:, 0]
    assert np.all(st_[(t > 0) & (t < 0.5)] == 2)  # 0.5 > 0.3 * 0.2: slides
    assert np.allclose(ft[st_ == 2], -0.3 * fn[st_ == 2] * res.slip_sign[st_ == 2, 0], atol=1e-12)
    after = t > 0.5 + 1e-9
    assert np.all(st_[after] == 2)
    assert np.allclose(np.diff(res.v[after, 0]), -0.1 * 0.01, atol=1e-12)  # braking at 0.6 - 0.5


def test_contact_closing_and_opening_in_one_step():
    """A mass touching a wall, pulled away by a spring, with a tiny approach speed: the impact
    and the release fall in the same step. Defined behaviour: no penetration at the grid times,
    the pair open at the end, the impulse at most the momentum of approach."""
    model = vc.Model([[1.0]], [[1.0]], load=[-2.0])  # spring equilibrium at u = -2, wall at 0
    res = vc.integrate(model, [vc.Contact(normal=[1.0], gap=0.0)], [-0.001], [0.2], 1.0, 0.1)
    assert res.u[:, 0].max() <= 1e-12
    assert res.state[-1, 0] == 0
    assert 0.0 <= res.normal_impulse[:, 0].sum() <= 0.2 + 1e-12


@pytest.mark.parametrize("s", [1e-9, 1e9])
def test_results_scale_exactly(s):
    """Lengths (u0, v0, gap, loads, belt speed, prescribed F_N) all scaled by s: the problem is
    homogeneous of degree 1 in them, so u, v, a and all forces scale by s (to round-off), and the
    state sequence is identical: no absolute tolerance in the solver."""
    M = np.array([[2.0, 0.3, 0.0], [0.3, 1.0, 0.1], [0.0, 0.1, 1.5]])
    K = np.array([[3.0, -1.0, 0.0], [-1.0, 2.0, -1.0], [0.0, -1.0, 1.0]])
    C = 0.02 * K

    def build(x):
        load = vc.SeparableLoad(x * np.array([[0.5], [0.0], [0.2]]), [lambda t: np.sin(2 * t)])
        pairs = [vc.Contact(normal=[0.0, 0.0, 1.0], tangent=[0.0, 1.0, 0.0], gap=x * 0.3,
                            friction=0.3, static_friction=0.4),
                 vc.Contact(tangent=[1.0, 0.0, 0.0], friction=0.2, normal_force=x * 0.5,
                            surface_velocity=x * 0.1)]
        return vc.integrate(vc.Model(M, K, C, load=load), pairs, x * np.array([0.1, 0.0, 0.2]),
                            x * np.array([0.0, 0.5, 1.0]), 8.0, 0.01)

    ref, sc = build(1.0), build(s)
    assert np.any(ref.state[:, 0] != 0) and np.any(ref.state[:, 1] == 1) \
        and np.any(ref.state[:, 1] == 2)
    assert np.array_equal(sc.state, ref.state)
    for name in ("u", "v", "a", "normal_force", "tangent_force", "normal_impulse",
                 "tangent_impulse"):
        a, b = getattr(sc, name) / s, getattr(ref, name)
        assert np.allclose(a, b, rtol=1e-9, atol=1e-9 * np.abs(b).max()), name


# ---- refused at the door: bad input found by the audit (see also test_api_fuzz.py) --------------

def test_a_run_too_large_for_the_memory_is_refused_before_it_starts():
    """3e8 steps of a one-DOF model with one pair ran 64 s and died in a MemoryError naming
    neither dt nor t_end; now the estimate is checked first (nothing is allocated)."""
    from vibrocontact import problem
    model, pair = _block()
    if problem.run_bytes(1, 1, 300_000_000) <= problem.memory_limit():
        pytest.skip("this machine has room for 3e8 steps")
    with pytest.raises(ValueError) as info:
        vc.integrate(model, [pair], [0.0], [0.0], 3e5, 1e-3)
    message = str(info.value)
    for word in ("dt = 0.001", "t_end = 300000", "3e+08 steps", "GB", "larger dt",
                 "shorter t_end"):
        assert word in message, message
    assert problem.run_bytes(1, 1, 10) == 8 * 11 * (3 + 2 + 12)


def test_the_memory_estimate_covers_what_a_run_allocates():
    """run_bytes() against the arrays of a real result (every step saved)."""
    from vibrocontact import problem
    M = np.diag([1.0, 2.0, 3.0])
    model = vc.Model(M, np.eye(3))
    pairs = [vc.Contact(normal=[1.0, 0, 0], tangent=[0, 1.0, 0], gap=0.1, friction=0.2),
             vc.Contact(tangent=[0, 0, 1.0], friction=0.1, normal_force=1.0)]
    res = vc.integrate(model, pairs, np.zeros(3), np.ones(3), 1.0, 0.01)
    stored = sum(getattr(res, f).nbytes for f in (
        "t", "u", "v", "a", "state", "slip_sign", "normal_force", "tangent_force",
        "normal_impulse", "tangent_impulse", "lambda0", "lambda1", "iterations"))
    assert stored <= problem.run_bytes(3, 2, res.t.size - 1) <= 1.2 * stored + 8 * 3 * res.t.size


@pytest.mark.parametrize("scale", [1e-300, 1e200])
def test_rows_scaled_beyond_float_range_are_refused(scale):
    """Rows scaled to 1e-300 or 1e200 were silently ignored (no wall)."""
    with pytest.raises(ValueError, match="contact row normal"):
        vc.Contact(normal=[scale], gap=0.5 * scale)
    with pytest.raises(ValueError, match="contact row tangent"):
        vc.Contact(tangent=[scale], friction=0.3, normal_force=1.0)


@pytest.mark.parametrize("scale", [1e-12, 1e12])
def test_rows_far_from_the_models_scale_are_refused_by_integrate(scale):
    model = vc.Model([[1.0]], [[1.0]])
    with pytest.raises(ValueError, match=r"contacts\[0\]\.normal has size"):
        vc.integrate(model, [vc.Contact(normal=[scale], gap=0.5 * scale)], [0.0], [1.0], 1.0, 0.1)


@pytest.mark.parametrize("method, s", [
    ("constraint", 1e-7), ("constraint", 1e7), ("moreau-jean", 1e-7), ("moreau-jean", 1e7)])
def test_rows_inside_the_accepted_scale_give_the_same_motion(method, s):
    """Rows times s with the gap times s, the belt speed times s and the prescribed F_N over s
    is the same mechanical problem: inside the accepted 1e-8..1e8 the motion is the same to
    round-off and the states are identical (the refusal outside is not needed for these
    methods down to 1e-150 / up to 1e150, but moreau-jean's reported states change below 1e-12)."""
    M = np.array([[2.0, 0.3, 0.0], [0.3, 1.0, 0.1], [0.0, 0.1, 1.5]])
    K = np.array([[3.0, -1.0, 0.0], [-1.0, 2.0, -1.0], [0.0, -1.0, 1.0]])
    load = vc.SeparableLoad(np.array([[0.5], [0.0], [0.2]]), [lambda t: np.sin(2 * t)])
    model = vc.Model(M, K, 0.02 * K, load=load)

    def build(x):
        wall = vc.Contact(normal=x * np.r_[0.0, 0.0, 1.0], tangent=x * np.r_[0.0, 1.0, 0.0],
                          gap=x * 0.3, friction=0.3, static_friction=0.3)
        belt = vc.Contact(tangent=x * np.r_[1.0, 0.0, 0.0], friction=0.2, normal_force=0.5 / x,
                          surface_velocity=x * 0.1)
        pairs = [wall, belt] if method == "constraint" else [wall]
        return vc.integrate(model, pairs, np.array([0.1, 0.0, 0.2]), np.array([0.0, 0.5, 1.0]),
                            8.0, 0.01, method=method)

    ref, scaled = build(1.0), build(s)
    assert np.any(ref.state != 0)
    assert np.array_equal(scaled.state, ref.state)
    assert np.allclose(scaled.u, ref.u, rtol=0, atol=1e-12 * np.abs(ref.u).max())
    assert np.allclose(scaled.normal_force * s, ref.normal_force, rtol=0,
                       atol=1e-12 * np.abs(ref.normal_force).max())


def test_energy_tolerance_nan_no_longer_switches_the_check_off():
    model, pair = _block()
    for bad in (np.nan, -1.0):
        with pytest.raises(ValueError, match="energy_tolerance"):
            vc.integrate(model, [pair], [1.0], [0.0], 1.0, 0.1, energy_tolerance=bad)
    with pytest.raises(TypeError, match="energy_tolerance"):
        vc.integrate(model, [pair], [1.0], [0.0], 1.0, 0.1, energy_tolerance="0.01")


def test_unknown_options_name_the_methods_options():
    """It ended in 'run() got an unexpected keyword argument'."""
    model, pair = _block()
    with pytest.raises(TypeError, match=r"method='constraint' has no option 'beta'; its options "
                                        r"are beta0, beta1, .*max_iterations"):
        vc.integrate(model, [pair], [1.0], [0.0], 1.0, 0.1, beta=0.25)
    with pytest.raises(TypeError, match=r"'max_iterations'.*theta, restitution"):
        vc.integrate(model, [pair], [1.0], [0.0], 1.0, 0.1, method="moreau-jean",
                     max_iterations=3)


@pytest.mark.parametrize("value", ["0.1", True, None, [0.1]])
def test_numeric_strings_bools_none_and_lists_are_type_errors(value):
    """'0.1' and True were accepted as dt; None and lists gave numpy's errors."""
    model, pair = _block()
    with pytest.raises(TypeError, match="dt"):
        vc.integrate(model, [pair], [1.0], [0.0], 1.0, value)
    with pytest.raises(TypeError, match="friction"):
        vc.Contact(tangent=[1.0], normal_force=1.0, friction=value)
