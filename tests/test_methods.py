"""Method families 2, 3, 5 (arctan, penalty, Moreau-Jean) against the exact cases, and their API.

Tolerances are measured (see the comments) with a margin of about 2, and each one is tied to
what limits the method: the regularisation (arctan: error ~ 1/alpha), the contact spring
(penalty: compliance F/k), the time step (Moreau-Jean, second order for prescribed normal force).
"""
import math

import numpy as np
import pytest

from vibrocontact import Contact, ContactSolverError, Model, SeparableLoad, exact, integrate
from vibrocontact import test_problems as tp
from vibrocontact.methods import METHODS, constraint
from vibrocontact.verification import observed_order

T = 2 * math.pi
X0, F = 1.0, 0.13  # Coulomb oscillator: stops at x = -0.04 after 4 half cycles (not at 0)


def coulomb(method, dt, **options):
    res = integrate(*tp.coulomb_oscillator(x0=X0, f_over_k=F, periods=3), dt, method=method,
                    **options)
    _, _, x_stop = exact.coulomb_oscillator(X0, 1.0, F)
    x_ex = tp.coulomb_oscillator_exact(res.t, x0=X0, f_over_k=F)
    return res, float(np.abs(res.u[:, 0] - x_ex).max()), float(res.u[-1, 0] - x_stop)


def ramp(method, dt, **options):
    res = integrate(*tp.ramp_block(kf_fn=0.5, t_end=2.0), dt, method=method, **options)
    x_ex, tb = tp.ramp_block_exact(res.t, kf_fn=0.5, t_end=2.0)
    return res, abs(res.u[-1, 0] - x_ex[-1]) / x_ex[-1]


def test_registry():
    assert set(METHODS) == {"constraint", "coulomb-plus", "arctan", "penalty", "moreau-jean"}
    assert METHODS["coulomb-plus"] is constraint.PLUS_FAMILY
    assert METHODS["coulomb-plus"].options() == METHODS["constraint"].options()


# ---- Coulomb oscillator: stop position and convergence ---------------------------------------

def test_arctan_coulomb_oscillator_converges_like_one_over_alpha():
    """At a small step the error is the regularisation's: measured 9.6e-3 (alpha 1e3) and
    1.1e-3 (1e4), i.e. ~ 1/alpha."""
    errors = [coulomb("arctan", T / 1600, alpha=a)[1] for a in (1e3, 1e4)]
    assert errors[1] < 2e-3
    assert -1.2 < math.log(errors[1] / errors[0]) / math.log(10.0) < -0.8


def test_penalty_coulomb_oscillator_stop_and_order():
    """Spring-dashpot (6) with a stiff spring (omega_T = 100): with the trapezoidal rule the stop
    position converges in dt (measured 3.9e-4, 1.2e-4, 5.5e-5 for T/200 ... T/800); at T/100
    (omega_T dt = 6.3) Newton does not converge on the saturated law and says so."""
    dts = [T / 200, T / 400, T / 800]
    stops = [abs(coulomb("penalty", dt, tangent_stiffness=1e4)[2]) for dt in dts]
    assert stops[-1] < 2e-4
    assert observed_order(dts, stops) > 1.0
    with pytest.raises(ContactSolverError, match="Newton did not converge"):
        coulomb("penalty", T / 100, tangent_stiffness=1e4)


def test_moreau_jean_coulomb_oscillator_second_order():
    """theta = 1/2 with a prescribed normal force: measured max errors 1.9e-3, 4.8e-4, 1.2e-4."""
    dts = [T / 100, T / 200, T / 400]
    errors = [coulomb("moreau-jean", dt)[1] for dt in dts]
    assert errors[-1] < 3e-4
    assert observed_order(dts, errors) > 1.8
    # theta = 1 (implicit Euler) is first order
    errors1 = [coulomb("moreau-jean", dt, theta=1.0)[1] for dt in dts]
    assert 0.7 < observed_order(dts, errors1) < 1.3


# ---- ramp breakaway ---------------------------------------------------------------------------

def test_moreau_jean_ramp_breaks_away_at_the_limit():
    for dt in (1e-2, 5e-3):
        res, err = ramp("moreau-jean", dt)
        first = int(np.argmax(res.state[:, 0] == 2))
        assert res.t[first - 1] <= 0.5 + 1e-12 < res.t[first] + 1e-12
        assert np.all(res.u[:first, 0] == 0.0)  # no creep before breakaway
    errs = [ramp("moreau-jean", dt)[1] for dt in (1e-2, 5e-3, 2.5e-3)]  # 2.2e-5, 5.6e-6, 1.4e-6
    assert observed_order([1e-2, 5e-3, 2.5e-3], errs) > 1.8


def test_penalty_ramp_breaks_away_near_the_limit():
    """The spring (6) holds until its force reaches k_f F_N; the ramp excites the contact spring
    (omega = 100), so the saturation comes up to a few steps early (measured 0.4925 at dt 2.5e-3)."""
    res, err = ramp("penalty", 2.5e-3, tangent_stiffness=1e4)
    first = int(np.argmax(res.state[:, 0] == 2))
    assert 0.48 < res.t[first] <= 0.5 + 2.5e-3
    assert np.abs(res.u[:first, 0]).max() <= 0.5 / 1e4 * 1.1  # stick compliance F/k only
    assert err < 2e-3  # measured 3.2e-4 .. 6.5e-4


def test_arctan_ramp_creeps_then_follows_coulomb():
    """No true stick: the block creeps before breakaway; the final position error is the
    regularisation's (measured 3.4e-2 at alpha 1e3, 7.6e-3 at 1e4: slower than 1/alpha, the
    creep before breakaway grows like log(alpha)/alpha)."""
    errs = [ramp("arctan", 2.5e-3, alpha=a)[1] for a in (1e3, 1e4)]
    assert errs[1] < 1.2e-2
    assert errs[1] < 0.35 * errs[0]


# ---- oblique impact ---------------------------------------------------------------------------

@pytest.mark.parametrize("vt", [2.0, 0.3, -1.0])
def test_moreau_jean_oblique_plastic_impact_is_exact(vt):
    model = Model(np.eye(2), np.zeros((2, 2)))
    floor = Contact(tangent=[1.0, 0.0], normal=[0.0, -1.0], gap=0.0, friction=0.5)
    res = integrate(model, [floor], [0.0, 0.1], [vt, -1.0], 0.3, 1e-3, method="moreau-jean")
    assert res.v[-1, 0] == pytest.approx(exact.oblique_plastic_impact(vt, 1.0, 0.5), abs=1e-12)
    assert abs(res.v[-1, 1]) < 1e-12  # plastic: no rebound
    assert res.normal_impulse[:, 0].sum() == pytest.approx(1.0, rel=1e-12)
    assert res.u[:, 1].min() > -1e-3 - 1e-12  # penetration at most h |v_n|


@pytest.mark.parametrize("method", ["penalty", "arctan"])
def test_penalty_oblique_impact_restitution_and_friction_impulse(method):
    """The penalty normal law is a non-pulling spring-dashpot: undamped it bounces elastically;
    critically damped (c = 2 sqrt(k m)) its exact restitution is e^-2 = 0.135 (x = v t e^{-w t},
    the force k x + c x' vanishes at w t = 2 where x' = -v e^-2); measured 0.1367 at w dt = 0.01.
    Slipping throughout, friction takes k_f times the normal impulse: v_t' = v_t - k_f (1 + e) v_n."""
    k, kf, vt, vn = 1e6, 0.5, 2.0, 1.0
    model = Model(np.eye(2), np.zeros((2, 2)))
    floor = Contact(tangent=[1.0, 0.0], normal=[0.0, -1.0], gap=0.0, friction=kf)
    tang = dict(tangent_stiffness=1e6) if method == "penalty" else dict(alpha=1e4)
    for damping, e_exact in ((0.0, 1.0), (2 * math.sqrt(k), math.exp(-2.0))):
        res = integrate(model, [floor], [0.0, 0.1], [vt, -vn], 0.3, 1e-5, method=method,
                        normal_stiffness=k, normal_damping=damping, **tang)
        e = res.v[-1, 1] / vn
        assert e == pytest.approx(e_exact, rel=2e-2)
        # arctan: (3') falls short of k_f F_N by (2/pi)/(alpha v) ~ 6e-5 relative at v ~ 1.5
        assert res.v[-1, 0] == pytest.approx(vt - kf * (1 + e) * vn, abs=2e-4)
        assert res.normal_impulse[:, 0].sum() == pytest.approx((1 + e) * vn, rel=1e-6)


# ---- bar hitting a wall -----------------------------------------------------------------------

@pytest.mark.parametrize("method, options", [
    ("moreau-jean", {}),
    ("penalty", dict(normal_stiffness=1e3, beta0=0.9, beta1=0.8)),
    ("arctan", dict(normal_stiffness=1e3, beta0=0.9, beta1=0.8)),
])
def test_bar_hitting_a_wall(method, options):
    """Continuum: contact 2 L/c = 2, rebound at the impact speed. 40 elements, dt = 0.005:
    measured duration 1.98 (MJ) / 1.98 (penalty), rebound 0.977 (MJ) / 0.93 (dissipative
    penalty: its GN22 damping)."""
    setup = tp.bar_on_wall(elements=40, speed=1.0, t_end=4.0)
    M = setup.model.M
    res = integrate(*setup, 0.005, method=method, **options)
    closed = np.nonzero(res.state[:, 0] != 0)[0]
    duration = res.t[closed[-1] + 1] - res.t[closed[0]]
    assert duration == pytest.approx(2.0, rel=0.04)
    rebound = (M @ res.v[-1]).sum() / M.sum()
    assert 0.88 < rebound < 1.01


# ---- consistency of what the runners return ---------------------------------------------------

@pytest.mark.parametrize("method, options", [
    ("arctan", dict(alpha=100.0, normal_stiffness=1e3, normal_damping=5.0)),
    ("penalty", dict(normal_stiffness=1e3, normal_damping=5.0, tangent_stiffness=1e3)),
])
def test_force_methods_satisfy_the_equation_of_motion(method, options):
    """M a + C v + K u = R + rows^T phi at every saved time, phi from the reported forces."""
    M = np.diag([1.0, 2.0])
    K = np.array([[2.0, -1.0], [-1.0, 1.0]])
    C = 0.05 * K
    load = SeparableLoad(np.array([[0.3, 0.0], [0.0, -1.0]]), [np.sin, lambda t: np.ones_like(t)])
    pair = Contact(tangent=[1.0, 0.0], normal=[0.0, -1.0], gap=0.0, friction=0.4)
    res = integrate(Model(M, K, C, load), [pair], [0.0, 0.0], [0.2, 0.0], 5.0, 0.01,
                    method=method, **options)
    R = np.stack([load(t) for t in res.t])
    contact = (-np.outer(res.normal_force[:, 0], pair.normal)
               + np.outer(res.tangent_force[:, 0], pair.tangent))
    resid = res.a @ M + res.v @ C + res.u @ K - R - contact
    assert np.abs(resid).max() < 1e-8
    assert np.all(res.normal_force >= 0.0)
    assert res.normal_force[:, 0].max() > 0.5  # it did touch
    assert np.all(np.abs(res.tangent_force[:, 0]) <= 0.4 * res.normal_force[:, 0] + 1e-9)


def test_moreau_jean_momentum_balance():
    """M (v_N - v_0) = sum of load impulses (theta rule) + rows^T (impulses)."""
    M = np.diag([1.0, 2.0])
    K = np.zeros((2, 2))
    load = SeparableLoad([0.0, -9.81], lambda t: np.ones_like(t))
    pair = Contact(tangent=[1.0, 0.0], normal=[0.0, -1.0], gap=0.0, friction=0.3)
    res = integrate(Model(M, K, load=load), [pair], [0.0, 0.05], [1.0, -0.5], 1.0, 1e-3,
                    method="moreau-jean")
    imp = (-res.normal_impulse[:, 0].sum() * pair.normal
           + res.tangent_impulse[:, 0].sum() * pair.tangent)
    load_imp = np.array([0.0, -9.81]) * res.t[-1]
    assert np.allclose(M @ (res.v[-1] - res.v[0]), load_imp + imp, atol=1e-10)
    assert res.state[-1, 0] == 1  # came to rest, sticking


def test_result_shapes_stats_and_costs():
    for method, options in [("arctan", {}), ("penalty", dict(tangent_stiffness=1e3)),
                            ("moreau-jean", {})]:
        res, _, _ = coulomb(method, T / 100, **options)
        N1 = res.t.size
        assert res.u.shape == (N1, 1) and res.state.shape == (N1, 1)
        # no multipliers in these families: NaN, not zeros that read as a force
        assert res.lambda0.shape == (N1, 1, 2) and np.isnan(res.lambda0).all()
        for key in ("method", "steps", "wall_time", "us_per_step", "iterations", "energy_growth"):
            assert key in res.stats
        assert res.stats["method"] == method and res.stats["steps"] == N1 - 1
        assert res.stats["iterations"] == res.iterations.sum() >= 0
        assert res.stats["us_per_step"] < 1e3  # measured 0.1 .. 1 us per step (compiled)


def test_bad_options_are_named():
    model = Model([[1.0]], [[1.0]])
    floor = Contact(normal=[-1.0], gap=0.0)
    with pytest.raises(ValueError, match="normal_stiffness"):
        integrate(model, [floor], [0.0], [0.0], 1.0, 0.1, method="arctan")
    with pytest.raises(ValueError, match="normal_stiffness"):
        integrate(model, [floor], [0.0], [0.0], 1.0, 0.1, method="penalty")
    fr = Contact(tangent=[1.0], friction=0.1, normal_force=1.0)
    with pytest.raises(ValueError, match="tangent_stiffness"):
        integrate(model, [fr], [0.0], [0.0], 1.0, 0.1, method="penalty")
    with pytest.raises(ValueError, match="alpha"):
        integrate(model, [fr], [0.0], [0.0], 1.0, 0.1, method="arctan", alpha=-1.0)
    with pytest.raises(ValueError, match="theta"):
        integrate(model, [fr], [0.0], [0.0], 1.0, 0.1, method="moreau-jean", theta=0.3)
    with pytest.raises(ValueError, match="reset"):
        integrate(model, [fr], [0.0], [0.0], 1.0, 0.1, method="penalty", tangent_stiffness=1.0,
                  reset="bogus")
    with pytest.raises(TypeError):
        integrate(model, [fr], [0.0], [0.0], 1.0, 0.1, method="moreau-jean", alpha=3.0)


def test_paper_reset_zero_transmits_less_than_coulomb():
    """Law (6) read literally (anchor reset to the current slip, the spring reloads from zero):
    a block dragged at constant speed transmits a sawtooth whose mean is below k_f F_N; the
    elasto-plastic reset transmits k_f F_N. A block on a belt, stuck to a stiff support spring."""
    kf_fn, k_t, dt, belt = 1.0, 1e2, 1e-3, 1.0
    model = Model([[1.0]], [[1e6]])
    means = {}
    for reset in ("saturated", "zero"):
        pair = Contact(tangent=[1.0], friction=kf_fn, normal_force=1.0, surface_velocity=belt)
        res = integrate(model, [pair], [0.0], [0.0], 2.0, dt, method="penalty",
                        tangent_stiffness=k_t, reset=reset)
        means[reset] = float(res.tangent_force[res.t > 1.0, 0].mean())
    assert means["saturated"] == pytest.approx(kf_fn, rel=1e-3)
    # the zero reset reloads the spring by k_t * belt * dt = 0.1 per step: mean ~ 0.55
    assert 0.3 < means["zero"] < 0.8


@pytest.mark.parametrize("method, options", [("arctan", dict(alpha=1e3)),
                                             ("penalty", dict(tangent_stiffness=1e4,
                                                              tangent_damping=200.0)),
                                             ("moreau-jean", {})])
def test_stop_at_rest(method, options):
    """The Coulomb oscillator stops at t = 4 pi; each runner stops there like the constraint one
    (the penalty's contact spring needs its dashpot, here critical, to come to rest)."""
    res = integrate(*tp.coulomb_oscillator(x0=X0, f_over_k=F, periods=10), T / 400,
                    method=method, stop_at_rest=1.0, rest_velocity=1e-3, **options)
    assert res.status == 1 and "rest" in res.message
    assert 4 * math.pi < res.t[-1] < 4 * math.pi + 0.5
    assert res.u.shape[0] == res.t.size == res.stats["steps"] + 1


@pytest.mark.parametrize("method, options", [("arctan", {}), ("penalty", dict(tangent_stiffness=1e3)),
                                             ("moreau-jean", {})])
def test_methods_without_a_continuous_part_refuse_friction_gamma(method, options):
    """Families 2, 3 and 5 have no continuous friction part: they say so instead of running
    plain Coulomb friction in its place; family 4 runs it."""
    model = Model([[1.0]], [[1.0]])
    pair = Contact(tangent=[1.0], friction=0.1, normal_force=1.0, friction_gamma=0.3,
                      friction_curve=(3 / 7, 4 / 7, 1.0))
    with pytest.raises(ValueError, match="continuous friction part"):
        integrate(model, [pair], [1.05], [0.0], 1.0, 0.01, method=method, **options)
    plus = integrate(model, [pair], [1.05], [0.0], 1.0, 0.01, method="coulomb-plus")
    plain_pair = Contact(tangent=[1.0], friction=0.1, normal_force=1.0)
    plain = integrate(model, [plain_pair], [1.05], [0.0], 1.0, 0.01)
    assert abs(plus.u[-1, 0] - plain.u[-1, 0]) > 1e-4  # the continuous part changes the motion
    assert (plus.stats["method"], plain.stats["method"]) == ("coulomb-plus", "constraint")
    same = integrate(model, [pair], [1.05], [0.0], 1.0, 0.01)  # family 1 reads the pairs' part
    assert np.array_equal(same.u, plus.u)


def test_coulomb_plus_refuses_pairs_without_a_continuous_part():
    """Family 4 does not run plain Coulomb friction under its name (that is family 1)."""
    plain_pair = Contact(tangent=[1.0], friction=0.1, normal_force=1.0)
    for pairs in ([plain_pair], []):
        with pytest.raises(ValueError, match="no pair sets friction_gamma > 0.*'constraint'"):
            integrate(Model([[1.0]], [[1.0]]), pairs, [1.05], [0.0], 1.0, 0.01,
                      method="coulomb-plus")
