"""The reference solvers (families 6 and 7) against the exact solutions of vibrocontact.exact."""
import math

import numpy as np
import pytest

from vibrocontact import Contact, Model, SeparableLoad, exact, integrate
from vibrocontact import test_problems as tp
from vibrocontact.fe import bar_model
from vibrocontact.reference import event_driven, richardson, solve_ivp_regularised

#: the Coulomb oscillator of these tests: from rest at 1.05, F/k = 0.1, to t = 20
OSCILLATOR = dict(x0=1.05, f_over_k=0.1)


def oscillator():
    """``(setup, its exact x(t))`` of the oscillator run to t = 20."""
    setup = tp.coulomb_oscillator(**OSCILLATOR)._replace(t_end=20.0)
    return setup, lambda t: tp.coulomb_oscillator_exact(t, **OSCILLATOR)


def test_event_driven_coulomb_oscillator_matches_exact_history():
    setup, x_of_t = oscillator()
    t = np.linspace(0.0, 20.0, 4001)
    res = event_driven(*setup, t_eval=t)
    x_exact = x_of_t(res.t)
    assert np.abs(res.u[:, 0] - x_exact).max() < 1e-8
    _, t_stop, x_stop = exact.coulomb_oscillator(1.05, 1.0, 0.1)
    stops = [e["t"] for e in res.events if e["kind"] == "stop"]
    assert len(stops) == 1 and abs(stops[0] - t_stop) < 1e-8
    assert abs(res.u[-1, 0] - x_stop) < 1e-9
    assert [e["kind"] for e in res.events].count("reversal") == 4
    assert np.all(res.state[res.t > t_stop + 1e-6, 0] == 1)


def test_event_driven_ramp_block_breaks_away_at_the_static_limit():
    ramp = dict(rate=1.0, kf_fn=0.5, ks_fn=0.7, t_end=2.0)
    res = event_driven(*tp.ramp_block(**ramp))
    x_exact, t_break = tp.ramp_block_exact(res.t, **ramp)
    (event,) = res.events
    assert event["kind"] == "breakaway" and abs(event["t"] - t_break) < 1e-10
    assert np.abs(res.u[:, 0] - x_exact).max() < 1e-9 * x_exact[-1]
    assert np.all(res.u[res.t < t_break, 0] == 0.0)  # no creep while sticking


@pytest.mark.parametrize("v_tangent", [2.0, 0.3])
def test_event_driven_oblique_impact_with_friction(v_tangent):
    model = Model(np.eye(2), np.zeros((2, 2)), load=SeparableLoad([0.0, -9.81], np.ones_like))
    floor = Contact(tangent=[1.0, 0.0], normal=[0.0, -1.0], gap=0.0, friction=0.5)
    res = event_driven(model, [floor], [0.0, 0.1], [v_tangent, -1.0], 1.0)
    ref = exact.drop_and_slide(0.1, v_tangent, 1.0, 0.5, 9.81)
    impact = [e for e in res.events if e["kind"] == "impact"]
    assert len(impact) == 1 and abs(impact[0]["t"] - ref["t_impact"]) < 1e-9
    k = np.nonzero(res.t == impact[0]["t"])[0][-1]  # the post-impact copy of the event time
    assert abs(res.v[k, 0] - ref["v_after"]) < 1e-9
    assert abs(res.v[k, 1]) < 1e-12  # plastic: no normal rebound
    assert abs(res.u[-1, 0] - ref["x_stop"]) < 1e-9 * abs(ref["x_stop"])
    assert abs(res.normal_impulse[k, 0] - ref["v_normal"]) < 1e-9


def test_event_driven_belt_stick_slip_durations():
    belt = dict(kf_fn=0.3, ks_fn=0.5, belt_speed=0.1, cycles=3)   # 3.5 periods
    ref = tp.belt_exact(**belt)
    res = event_driven(*tp.belt(**belt), watch={"turning": lambda t, u, v: v[0]})
    times = np.array([e["t"] for e in res.events])
    kinds = [e["kind"] for e in res.events]
    assert kinds[:4] == ["breakaway", "stop", "breakaway", "stop"]
    assert abs(times[0] - ref["t_stick"]) < 1e-8  # started at the beginning of a stick phase
    assert np.allclose(np.diff(times)[0::2], ref["t_slip"], atol=1e-8)
    assert np.allclose(np.diff(times)[1::2], ref["t_stick"], atol=1e-8)
    turning = np.array([u[0] for _, u, _ in res.watch["turning"]])
    assert np.abs(turning[0::2] - ref["x_high"]).max() < 1e-8
    assert np.abs(turning[1::2] - ref["x_low"]).max() < 1e-8


def test_event_driven_den_hartog_orbit_amplitude():
    b, r = 1.5, 0.6
    X, phase = exact.den_hartog_orbit(b, r)
    model = Model([[1.0]], [[1.0]], load=SeparableLoad([1.0], lambda t: np.cos(b * t + phase)))
    pair = Contact(tangent=[1.0], friction=r, normal_force=1.0)
    res = event_driven(model, [pair], [X], [0.0], 6 * 2 * math.pi / b, rtol=1e-12)
    assert not np.any(res.state[1:, 0] == 1)  # the orbit never sticks
    amplitude = np.abs(res.u[res.t > 4 * 2 * math.pi / b, 0]).max()
    assert abs(amplitude - exact.den_hartog_amplitude(b, r)) < 1e-6  # sampled maximum


def test_event_driven_bar_impact_agrees_with_the_constraint_method():
    setup = tp.bar_on_wall(elements=10, speed=1.0, t_end=4.0)
    M = setup.model.M
    ref = event_driven(*setup)
    assert ref.events[0]["kind"] == "impact" and ref.events[0]["t"] == 0.0
    releases = [e["t"] for e in ref.events if e["kind"] == "release"]
    duration = releases[-1]
    rebound = (M @ ref.v[-1]).sum() / M.sum()
    dt = 1e-4
    res = integrate(*setup, dt)
    closed = np.nonzero(res.state[:, 0] != 0)[0]
    assert abs(res.t[closed[-1] + 1] - duration) <= 2 * dt
    assert abs((M @ res.v[-1]).sum() / M.sum() - rebound) < 1e-3
    # the penetration stays at round-off and the contact force is compressive while closed
    assert (ref.u[:, 0] >= -1e-10).all()
    assert (ref.normal_force[ref.state[:, 0] != 0, 0] >= -1e-9).all()


def test_regularised_approaches_coulomb_as_alpha_grows():
    setup, x_of_t = oscillator()
    x_stop = float(x_of_t([1e9])[0])   # at rest long after the stop
    errors = []
    for alpha in (1e2, 1e3, 1e4):
        res = solve_ivp_regularised(*setup, alpha=alpha, method="LSODA", rtol=1e-9, atol=1e-12)
        errors.append(abs(res.u[-1, 0] - x_stop))
        assert res.stats["nfev"] > 0 and res.stats["wall_time"] > 0
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] < 1e-3


def test_regularised_penalty_bar_rebounds_like_the_constraint_method():
    setup = tp.bar_on_wall(elements=6, speed=1.0, t_end=4.0)
    M = setup.model.M
    res = solve_ivp_regularised(*setup, alpha=1.0, method="LSODA", rtol=1e-6, atol=1e-9)
    ref = event_driven(*setup)
    v_pen = (M @ res.v[-1]).sum() / M.sum()
    v_ref = (M @ ref.v[-1]).sum() / M.sum()
    assert abs(v_pen - v_ref) < 0.05 * abs(v_ref)
    assert res.u[:, 0].min() > -1e-2  # the penalty lets the node sink only a little


def test_reference_solvers_reject_a_normal_force_on_a_grid():
    model = Model([[1.0]], [[1.0]])
    pair = Contact(tangent=[1.0], friction=0.1, normal_force=np.ones(11))
    with pytest.raises(ValueError, match="normal_force"):
        event_driven(model, [pair], [1.0], [0.0], 1.0)
    with pytest.raises(ValueError, match="alpha"):
        solve_ivp_regularised(model, [Contact(tangent=[1.0], friction=0.1, normal_force=1.0)],
                              [1.0], [0.0], 1.0, alpha=-1.0)


def test_richardson_recovers_the_limit_and_the_order():
    out = richardson(lambda h: 2.0 + 3.0 * h**2 + 0.5 * h**3, [0.1, 0.05, 0.025])
    assert abs(out["value"] - 2.0) < 1e-4 * out["error_estimate"] + 1e-4
    assert abs(out["order"] - 2.0) < 0.1
    first = richardson(lambda h: 1.0 + h, [0.2, 0.1], order=1)
    assert abs(first["value"] - 1.0) < 1e-12
    with pytest.raises(ValueError):
        richardson(lambda h: h, [0.1])


def _fd_jacobian(f, t, y, h=1e-7):
    J = np.empty((y.size, y.size))
    for k in range(y.size):
        e = np.zeros_like(y)
        e[k] = h * max(1.0, abs(y[k]))
        J[:, k] = (f(t, y + e) - f(t, y - e)) / (2 * e[k])
    return J


@pytest.mark.parametrize("gamma", [0.0, 0.3])
def test_regularised_ode_jacobian_is_the_derivative_of_its_right_hand_side(gamma):
    """The analytic Jacobian of family 6 against central differences, with a penetrating
    penalty row, a slipping friction row (continuous part or not), damping and a load."""
    from vibrocontact.reference import _Pairs, _regularised_ode, default_penalty

    M, K = bar_model(3)
    n = M.shape[0]
    C = 0.01 * K + 0.02 * M
    load = SeparableLoad(np.linspace(0.1, 0.4, n), lambda t: np.sin(t))
    model = Model(M, K, C, load)
    normal, tangent = np.zeros(n), np.zeros(n)
    normal[0], tangent[1] = -1.0, 1.0
    pairs = [Contact(normal=normal, tangent=tangent, gap=0.0, friction=0.3,
                     friction_gamma=gamma, friction_curve=(3 / 7, 4 / 7, 1.0)),
             Contact(tangent=np.eye(n)[-1], friction=0.2, normal_force=lambda t: 1.0 + t)]
    P = _Pairs(model, pairs)
    kp, meff = default_penalty(model, pairs)
    cp = 2.0 * np.sqrt(kp * meff)
    rhs, jac, *_ = _regularised_ode(P, 50.0, kp, cp)
    rng = np.random.default_rng(3)
    y = rng.normal(size=2 * n) * 0.01
    y[0] = -2e-3          # -u_0 > 0: the penalty row penetrates
    y[n] = -0.05          # and keeps moving in: F_N > 0
    J = jac(0.7, y)
    J_fd = _fd_jacobian(rhs, 0.7, y)
    assert np.allclose(J, J_fd, rtol=1e-5, atol=1e-6 * np.abs(J_fd).max())
    # the right-hand side is M^-1 of the force balance written out directly
    u, v = y[:n], y[n:]
    g = -u[0]
    fn = max(kp[0] * g + cp[0] * (-v[0]), 0.0)
    vs = np.array([v[1], v[-1]])
    fnj = np.array([fn, 1.7])
    x = np.minimum(np.abs(vs) * 1.0, 700)
    kfe = np.array([0.3, 0.2]) * (1 + np.array([gamma, 0.0]) * (1 - 3 / 7 * np.exp(x)
                                                                 - 4 / 7 * np.exp(-x)))
    ft = -kfe * fnj * 2 / np.pi * np.arctan(50.0 * vs)
    force = load(0.7) - C @ v - K @ u - normal * fn + tangent * ft[0] + np.eye(n)[-1] * ft[1]
    assert np.allclose(rhs(0.7, y)[n:], np.linalg.solve(M, force), rtol=1e-10, atol=1e-12)


def test_regularised_with_and_without_the_jacobian_agree():
    setup, _ = oscillator()
    a = solve_ivp_regularised(*setup, alpha=1e3, method="BDF", rtol=1e-8, atol=1e-11)
    b = solve_ivp_regularised(*setup, alpha=1e3, method="BDF", rtol=1e-8, atol=1e-11,
                              jacobian=False)
    assert a.stats["jacobian"] and not b.stats["jacobian"]
    assert abs(a.u[-1, 0] - b.u[-1, 0]) < 1e-5
