"""The constraint integrator against exact solutions, and its contract (API, signs, bad input)."""
import math
import warnings

import numpy as np
import pytest
import scipy.sparse as sp

from vibrocontact import Contact, Model, SeparableLoad, StabilityWarning, integrate
from vibrocontact import exact, verification
from vibrocontact import test_problems as tp
from vibrocontact.fe import bar_model

T = 2 * math.pi  # period of the m = k = 1 oscillators


# ---- exact solutions -------------------------------------------------------------------------

def test_coulomb_oscillator_free_decay():
    case = verification.coulomb_oscillator_case(T / 400)
    assert case["error"] < 5e-3
    assert case["stop_position"] == pytest.approx(case["exact_stop_position"], abs=1e-3)
    assert case["stop_time"] == pytest.approx(case["exact_stop_time"], abs=2 * T / 400)
    # the amplitude falls by 2F/k per half cycle
    res = case["result"]
    x, v = res.u[:, 0], res.v[:, 0]
    turning = np.nonzero(np.sign(v[1:]) * np.sign(v[:-1]) < 0)[0]
    peaks = np.abs(x[turning[:4]])
    assert np.allclose(np.diff(peaks), -0.2, atol=2e-3)


def test_coulomb_oscillator_is_second_order():
    dts = [T / 100, T / 200, T / 400]
    errors = [verification.coulomb_oscillator_case(dt)["error"] for dt in dts]
    assert verification.observed_order(dts, errors) > 1.8


@pytest.mark.parametrize("ks_fn", [0.5, 0.7])
def test_ramp_breakaway_exactly_at_the_friction_limit(ks_fn):
    """Breaks away at the first step where the push exceeds k_s F_N, never before, no creep."""
    for dt in (1e-3, 7.3e-4):
        case = verification.ramp_block_case(dt, kf_fn=0.5, ks_fn=ks_fn, t_end=1.5)
        assert case["push_before"] <= ks_fn * (1 + 1e-12)
        assert case["push_at"] > ks_fn
        assert case["creep"] == 0.0
        assert case["error"] < 1e-3


def test_ramp_block_second_order_after_breakaway():
    for ks_fn in (0.5, 0.7):
        dts = [1.1e-2, 5.3e-3, 2.7e-3]
        errors = [verification.ramp_block_case(dt, ks_fn=ks_fn)["error"] for dt in dts]
        assert verification.observed_order(dts, errors) > 1.8


def test_sticking_point_does_not_creep():
    """A stuck block under a steady sub-critical push and a vibrating neighbour stays put."""
    M = np.diag([1.0, 1.0])
    K = np.array([[1.0, -1.0], [-1.0, 1.0]]) * 50.0
    load = SeparableLoad(np.array([[0.3, 0.0], [0.0, 1.0]]), [lambda t: np.ones_like(t), np.sin])
    pair = Contact(tangent=[1.0, 0.0], friction=1.0, normal_force=10.0)
    res = integrate(Model(M, K, load=load), [pair], [0.0, 0.0], [0.0, 0.0], 200.0, 0.02)
    assert res.t.size > 5000
    assert np.all(res.state[:, 0] == 1)
    assert np.abs(res.u[:, 0]).max() < 1e-9
    assert np.abs(res.v[:, 0]).max() < 1e-9


def test_den_hartog_steady_amplitude():
    case = verification.den_hartog_case(400)
    assert case["exact_amplitude"] == pytest.approx(0.4, abs=1e-12)  # the steady amplitude of this case in closed form
    assert case["orbit_amplitude"] == pytest.approx(case["exact_amplitude"], rel=1e-9)
    assert not case["stuck"]
    assert case["error"] < 5e-3


def test_den_hartog_second_order():
    steps = [100, 200, 400]
    errors = [verification.den_hartog_case(s)["error"] for s in steps]
    assert verification.observed_order([1 / s for s in steps], errors) > 1.8


@pytest.mark.parametrize("v_tangent, v_normal, kf", [(2.0, 1.0, 0.5), (0.3, 1.0, 0.5),
                                                     (-1.2, 0.7, 0.9), (0.5, 2.0, 0.25)])
def test_oblique_plastic_impact_is_exact(v_tangent, v_normal, kf):
    """The stick/slip decision covers the whole impact impulse: |v_t'| = max(|v_t| - k|v_n|, 0)."""
    case = verification.oblique_impact_case(1e-3, v_tangent, v_normal, kf, height=0.05, g=0.0,
                                            t_end=0.2)
    assert case["v_after"] == pytest.approx(case["exact_v_after"], abs=1e-12)
    res = case["result"]
    assert np.all(res.u[:, 1] >= -1e-12)  # no penetration
    k = int(np.argmax(res.state[:, 0] > 0))
    assert res.normal_impulse[k, 0] == pytest.approx(v_normal, rel=1e-12)


@pytest.mark.parametrize("v_tangent", [0.3, 2.0])
def test_impact_then_slide_to_rest(v_tangent):
    case = verification.oblique_impact_case(T / 4000, v_tangent, t_end=1.0)
    assert case["error"] < 5e-3
    res = case["result"]
    # at rest on the floor: F_N = m g, no friction, no tangential acceleration left from the impact
    assert res.normal_force[-1, 0] == pytest.approx(9.81, rel=1e-9)
    assert abs(res.tangent_force[-1, 0]) < 1e-9
    assert np.abs(res.a[-1]).max() < 1e-9


def test_bar_hitting_a_wall_approaches_the_continuum():
    durations, rebounds = [], []
    for n_el in (10, 20, 40):
        case = verification.bar_impact_case(n_el, 1.0 / (4 * n_el))
        durations.append(case["duration"])
        rebounds.append(case["rebound"])
    errors = np.abs(np.array(durations) - 2.0)
    assert np.all(np.diff(errors) <= 1e-12) and errors[-1] < errors[0] and errors[-1] < 0.03
    assert np.all(np.diff(rebounds) > 0) and 0.95 < rebounds[-1] <= 1.0


def test_belt_stick_slip_cycle():
    case = verification.belt_case(T / 400)
    assert case["error"] < 5e-3
    assert case["t_stick"] == pytest.approx(case["exact_t_stick"], rel=5e-3)
    assert case["t_slip"] == pytest.approx(case["exact_t_slip"], rel=5e-3)


def test_free_flight_second_order():
    """Open contact: GN22 with beta1 = 1/2 is second order (a bar oscillating near a wall)."""
    M, K = bar_model(4)
    n = M.shape[0]
    wall = np.zeros(n)
    wall[-1] = 1.0
    x0 = np.linspace(0, 0.01, n)
    finals = []
    dts = [0.01, 0.005, 0.0025]
    for dt in dts + [0.0003125]:
        res = integrate(Model(M, K), [Contact(normal=wall, gap=10.0)], x0, np.zeros(n), 4.0, dt)
        assert np.all(res.state == 0)
        finals.append(res.u[-1])
    errs = [np.abs(u - finals[-1]).max() for u in finals[:-1]]
    assert verification.observed_order(dts, errs) > 1.9


# ---- consistency of forces, accelerations and impulses ----------------------------------------

def _residual(model, contacts, res):
    """max over steps of |M a + C v + K u - R - contact forces|, relative."""
    n = model.n
    worst = 0.0
    for k in range(res.t.size):
        R = model.load(res.t[k]) if model.load is not None else np.zeros(n)
        f = R.copy()
        for j, pair in enumerate(contacts):
            if pair.normal is not None:
                f -= pair.normal * res.normal_force[k, j]
            if pair.tangent is not None:
                f += pair.tangent * res.tangent_force[k, j]
        r = model.M @ res.a[k] + model.C @ res.v[k] + model.K @ res.u[k] - f
        worst = max(worst, np.abs(r).max() / (np.abs(f).max() + np.abs(model.K @ res.u[k]).max() + 1e-30))
    return worst


def test_accelerations_and_forces_satisfy_the_equation_of_motion():
    M, K = bar_model(6)
    n = M.shape[0]
    C = 0.01 * K + 0.02 * M
    load = SeparableLoad(np.eye(n)[:, [n - 1]] * 0.5, [lambda t: np.sin(3 * t)])
    model = Model(M, K, C, load=load)
    wall = np.zeros(n)
    wall[0] = -1.0
    side = np.zeros(n)
    side[0] = 1.0
    floor = Contact(tangent=np.eye(n)[n // 2], friction=0.3, normal_force=0.2)
    contacts = [Contact(normal=wall, gap=0.0, tangent=None), floor]
    res = integrate(model, contacts, np.zeros(n), np.full(n, -0.3), 10.0, 0.01)
    assert np.any(res.state[:, 0] != 0) and np.any(res.state[:, 0] == 0)  # impacts and releases
    assert _residual(model, contacts, res) < 1e-9
    # friction inside the cone, on it while slipping
    ft, fn = np.abs(res.tangent_force[:, 1]), 0.2
    assert np.all(ft <= 0.3 * fn * (1 + 1e-9))
    assert np.allclose(ft[res.state[:, 1] == 2], 0.3 * fn)


def test_momentum_balance_over_impacts():
    """Sum of impulses equals the momentum change of a free body hitting a wall."""
    setup = tp.bar_on_wall(elements=5, speed=1.0, t_end=3.0)
    M = setup.model.M
    res = integrate(*setup, 0.005)
    p = (M @ res.v.T).sum(axis=0)
    assert p[-1] - p[0] == pytest.approx(res.normal_impulse[:, 0].sum(), rel=1e-10)


# ---- API, validation and messages -------------------------------------------------------------

def _simple():
    return Model([[1.0]], [[1.0]]), Contact(tangent=[1.0], friction=0.1, normal_force=1.0)


def test_result_shapes_and_stats():
    model, pair = _simple()
    res = integrate(model, [pair], [1.0], [0.0], 1.0, 0.1)
    assert res.t.shape == (11,) and res.u.shape == (11, 1) and res.state.shape == (11, 1)
    for name in ("normal_force", "tangent_force", "normal_impulse", "tangent_impulse"):
        assert getattr(res, name).shape == (11, 1)
    assert res.lambda0.shape == (11, 1, 2)
    assert res.stats["steps"] == 10 and res.stats["wall_time"] >= 0
    assert res.status == 0 and res.message


def test_sparse_matrices_give_the_same_answer():
    M, K = bar_model(5)
    n = M.shape[0]
    wall = np.zeros(n)
    wall[0] = -1.0
    args = (np.zeros(n), np.full(n, -1.0), 2.0, 0.01)
    dense = integrate(Model(M, K), [Contact(normal=wall)], *args)
    sparse = integrate(Model(sp.csr_matrix(M), sp.csr_matrix(K)), [Contact(normal=wall)], *args)
    assert np.array_equal(dense.u, sparse.u)


def test_callable_and_separable_loads_agree():
    M, K = bar_model(3)
    n = M.shape[0]
    shape = np.arange(n, dtype=float)
    r1 = integrate(Model(M, K, load=lambda t: shape * np.sin(t)), [], np.zeros(n), np.zeros(n), 2.0, 0.01)
    r2 = integrate(Model(M, K, load=SeparableLoad(shape, np.sin)), [], np.zeros(n), np.zeros(n), 2.0, 0.01)
    assert np.allclose(r1.u, r2.u, rtol=0, atol=1e-14)


def test_scalar_normal_force_callable_is_evaluated_per_step():
    model = Model([[1.0]], [[0.0]], load=SeparableLoad([1.0], lambda t: np.ones_like(t)))
    step = Contact(tangent=[1.0], friction=1.0, normal_force=lambda t: 2.0 if t < 0.5 else 0.5)
    res = integrate(model, [step], [0.0], [0.0], 1.0, 0.01)
    assert np.all(res.state[res.t < 0.49, 0] == 1) and np.all(res.state[res.t > 0.51, 0] == 2)


def test_stop_at_rest():
    model, pair = _simple()
    res = integrate(model, [pair], [1.0], [0.0], 100.0, 0.01, stop_at_rest=0.0)
    assert res.status == 1 and res.t[-1] < 20.0
    assert "rest" in res.message


def test_static_friction_default_and_belt_sign():
    pair = Contact(tangent=[1.0], friction=0.2, normal_force=1.0)
    assert pair.static_friction == 0.2
    # a belt drags a free block along +tangent: friction on the block is positive
    res = integrate(Model([[1.0]], [[0.0]]), [Contact(tangent=[1.0], friction=0.2, normal_force=1.0,
                                                      surface_velocity=1.0)], [0.0], [0.0], 6.0, 0.01)
    assert res.tangent_force[1, 0] == pytest.approx(0.2)
    assert res.v[-1, 0] == pytest.approx(1.0)  # caught up with the belt at t = 5, then sticks
    assert res.state[-1, 0] == 1


@pytest.mark.parametrize("kwargs, message", [
    (dict(M=[[1.0, 0.0], [0.0, -1.0]], K=np.eye(2)), "positive definite"),
    (dict(M=[[1.0, 0.5], [0.0, 1.0]], K=np.eye(2)), "symmetric"),
    (dict(M=np.eye(2), K=np.eye(3)), "K must be 2x2"),
    (dict(M=np.eye(2), K=[[1.0, 0.2], [0.0, 1.0]]), "K must be symmetric"),
    (dict(M=np.eye(2), K=np.eye(2), C=np.ones((3, 3))), "C must be 2x2"),
    (dict(M=np.eye(2), K=np.eye(2), C=[[0.0, 1.0], [0.0, 0.0]]), "C must be symmetric"),
    (dict(M=np.eye(2), K=[[np.nan, 0], [0, 1]]), "non-finite"),
    (dict(M=np.eye(2), K=np.eye(2), load=[1.0, 2.0, 3.0]), "constant load"),
])
def test_bad_models(kwargs, message):
    with pytest.raises(ValueError, match=message):
        Model(**kwargs)


@pytest.mark.parametrize("kwargs, message", [
    (dict(tangent=[1.0], friction=-0.1, normal_force=1.0), "friction must be >= 0"),
    (dict(tangent=[1.0], friction=0.3, static_friction=0.2, normal_force=1.0), "static_friction"),
    (dict(tangent=[1.0], friction=0.3), "exactly one of"),
    (dict(tangent=[1.0], normal=[1.0], friction=0.3, normal_force=1.0), "exactly one of"),
    (dict(tangent=[0.0, 0.0], friction=0.3, normal_force=1.0), "all zeros"),
    (dict(normal=[1.0], friction=0.3), "needs a `tangent`"),
    (dict(tangent=[1.0], friction=0.3, normal_force=-1.0), "normal_force must be"),
])
def test_bad_contacts(kwargs, message):
    with pytest.raises(ValueError, match=message):
        Contact(**kwargs)


def test_bad_integrate_arguments():
    model, pair = _simple()
    ok = dict(model=model, contacts=[pair], u0=[0.0], v0=[0.0], t_end=1.0, dt=0.1)
    cases = [
        (dict(dt=0.0), "dt must be > 0"),
        (dict(dt=-1.0), "dt must be > 0"),
        (dict(t_end=-1.0), "t_end must be >= 0"),
        (dict(u0=[np.nan]), "u0 has non-finite"),
        (dict(v0=[0.0, 1.0]), r"v0 must have shape \(1,\)"),
        (dict(beta1=0.4), "beta1"),
        (dict(beta0=-0.1), "beta0"),
        (dict(contacts=[Contact(tangent=[1.0, 0.0], friction=0.1, normal_force=1.0)]), "length 2"),
        (dict(contacts=[Contact(normal=[1.0], gap=-0.5)]), "penetrated"),
        (dict(contacts=[Contact(tangent=[1.0], friction=0.1, normal_force=lambda t: 1.0 - t)],
              t_end=2.0), "normal_force must be >= 0"),
        (dict(model=Model([[1.0]], [[1.0]], load=lambda t: [np.inf])), "non-finite"),
        (dict(method="penalty?"), "unknown method"),
    ]
    for change, message in cases:
        with pytest.raises(ValueError, match=message):
            integrate(**{**ok, **change})
    with pytest.raises(TypeError, match="vibrocontact.Model"):  # a wrong type (test_api_fuzz.py)
        integrate(**{**ok, "model": "M"})


def test_conditional_stability_warns_with_the_limit():
    M, K = bar_model(10)
    n = M.shape[0]
    w_max = math.sqrt(np.linalg.eigvalsh(np.linalg.solve(M, K)).max())
    with pytest.warns(StabilityWarning, match="omega_max\\*dt <= 2") as record:
        integrate(Model(M, K), [], np.zeros(n), np.zeros(n), 0.1, 1.0 / w_max, beta0=0.0)
    assert "within" in str(record[0].message)
    with pytest.warns(StabilityWarning, match="BEYOND"):
        integrate(Model(M, K), [], np.zeros(n), np.zeros(n), 0.1, 3.0 / w_max, beta0=0.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        integrate(Model(M, K), [], np.zeros(n), np.zeros(n), 0.1, 3.0 / w_max)  # default: no warning


def test_explicit_scheme_refuses_normal_constraints():
    with pytest.raises(ValueError, match="beta0 = 0"):
        integrate(Model([[1.0]], [[1.0]]), [Contact(normal=[1.0], gap=1.0)], [0.0], [0.0], 1.0, 0.1,
                  beta0=0.0)


def test_explicit_central_difference_blows_up_beyond_its_limit():
    M, K = bar_model(10)
    n = M.shape[0]
    w_max = math.sqrt(np.linalg.eigvalsh(np.linalg.solve(M, K)).max())
    x0 = np.random.default_rng(0).normal(size=n) * 1e-3
    with pytest.warns(StabilityWarning):
        res = integrate(Model(M, K), [], x0, np.zeros(n), 200 * 2.1 / w_max, 2.1 / w_max, beta0=0.0)
    assert np.abs(res.u[-1]).max() > 1e3 * np.abs(x0).max()
    with pytest.warns(StabilityWarning):
        res = integrate(Model(M, K), [], x0, np.zeros(n), 200 * 1.9 / w_max, 1.9 / w_max, beta0=0.0)
    assert np.abs(res.u[-1]).max() < 10 * np.abs(x0).max()


def test_exact_module_values():
    pts, t_stop, x_stop = exact.coulomb_oscillator(1.0, 1.0, 0.1)
    assert np.allclose(pts, [1.0, -0.8, 0.6, -0.4, 0.2, 0.0])
    assert t_stop == pytest.approx(5 * math.pi)
    belt = exact.belt_stick_slip(1.0, 1.0, 0.3, 0.5, 0.1)
    assert belt["t_stick"] == pytest.approx(4.0)


@pytest.mark.parametrize("gamma", [0.0, 20.0, 60.0])
def test_continuous_friction_part_of_family_20(gamma):
    """A block sliding to rest under (20): m v' = -k_f F_N [1 + gamma phi(|v|)] against solve_ivp."""
    from scipy.integrate import solve_ivp
    a, b, beta = 3 / 7, 4 / 7, 10.0
    kf_fn = 0.5

    def rhs(t, y):
        v = y[1]
        return [v, -kf_fn * (1 + gamma * (1 - a * np.exp(beta * abs(v)) - b * np.exp(-beta * abs(v))))]

    stop = lambda t, y: y[1]
    stop.terminal = True
    ref = solve_ivp(rhs, (0, 10), [0.0, 0.03], events=stop, rtol=1e-12, atol=1e-14)
    t_stop, x_stop = ref.t_events[0][0], ref.y_events[0][0][0]
    pair = Contact(tangent=[1.0], friction=kf_fn, normal_force=1.0, friction_gamma=gamma,
                   friction_curve=(a, b, beta))
    res = integrate(Model([[1.0]], [[0.0]]), [pair], [0.0], [0.03], 2 * t_stop, t_stop / 400)
    assert res.u[-1, 0] == pytest.approx(x_stop, rel=2e-4)
    slipping = res.state[:, 0] == 2
    v = res.v[slipping, 0]
    coeff = 1 + gamma * (1 - a * np.exp(beta * np.abs(v)) - b * np.exp(-beta * np.abs(v)))
    assert np.allclose(-res.tangent_force[slipping, 0], kf_fn * coeff, rtol=1e-9)
