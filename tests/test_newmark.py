"""GN22 (vibrocontact.newmark) against the sympy derivation (vibrocontact.derived), and the
derived constrained step (12) and sliding jump (10)-(11) against direct numeric solves."""
import math

import numpy as np
import pytest
import sympy as sp
from hypothesis import HealthCheck, assume, given, settings, strategies as st

from vibrocontact import derived, newmark
from strategies import PairSpec, System, systems


@pytest.fixture(scope="module")
def scheme():
    return derived.gn22_scheme(2)


@pytest.fixture(scope="module")
def amplification():
    return derived.gn22_amplification_function()


def spectral_radius(matrix, omega_dt):
    """Spectral radius, computed for the balanced state (x, v/omega): same eigenvalues, but
    the entries stay O(1) at large omega dt, so round-off does not fake an amplification."""
    scale = np.diag([1.0, max(omega_dt, 1e-300)])
    return float(np.max(np.abs(np.linalg.eigvals(np.linalg.solve(scale, matrix @ scale)))))


# --------------------------------------------------------- predictors and coefficients


def test_symbolic_predictors_and_coefficients_match_the_code(scheme):
    values = {scheme["dt"]: 0.013, scheme["beta"][0]: 0.61, scheme["beta"][1]: 0.55,
              scheme["U"][0]: 0.3, scheme["U"][1]: -1.7, scheme["U"][2]: 42.0}
    num = lambda expr: float(sp.sympify(expr).subs(values))  # noqa: E731
    q = newmark.predictors(0.3, -1.7, 42.0, 0.013)
    b = newmark.coefficients(0.013, 0.61, 0.55)
    np.testing.assert_allclose([num(e) for e in scheme["q"]], q, rtol=1e-14)
    np.testing.assert_allclose([num(e) for e in scheme["b"]], b, rtol=1e-14)
    (b1s, b2s), (q1s, q2s) = newmark.normalised(0.013, 0.61, 0.55, 0.3, -1.7, 42.0)
    np.testing.assert_allclose([num(e) for e in scheme["b_star"]], [1.0, b1s, b2s], rtol=1e-13)
    np.testing.assert_allclose([num(e) for e in scheme["q_star"]], [0.0, q1s, q2s], rtol=1e-12)


def test_gn22_is_classical_newmark_with_beta0_2beta_and_beta1_gamma(scheme):
    dt, (beta0, beta1, _), (u, v, a) = scheme["dt"], scheme["beta"], scheme["U"]
    a_new, beta, gamma = sp.symbols("a_new beta gamma")
    delta = a_new - a
    u_new = scheme["q"][0] + scheme["b"][0] * delta
    v_new = scheme["q"][1] + scheme["b"][1] * delta
    newmark_u = u + dt * v + dt**2 * ((sp.Rational(1, 2) - beta) * a + beta * a_new)
    newmark_v = v + dt * ((1 - gamma) * a + gamma * a_new)
    sub = {beta0: 2 * beta, beta1: gamma}
    assert sp.expand(u_new.subs(sub) - newmark_u) == 0
    assert sp.expand(v_new.subs(sub) - newmark_v) == 0


def test_normalised_form_needs_positive_beta0():
    with pytest.raises(ValueError):
        newmark.normalised(0.1, 0.0, 0.5, 0.0, 0.0, 0.0)


# ---------------------------------------------------------------- amplification matrix


@settings(max_examples=40, deadline=None)
@given(omega_dt=st.floats(0.0, 50.0), beta0=st.floats(0.0, 2.0), beta1=st.floats(0.0, 2.0),
       zeta=st.floats(0.0, 1.0))
def test_sympy_amplification_matrix_equals_the_code(amplification, omega_dt, beta0, beta1, zeta):
    expected = newmark.amplification_matrix(omega_dt, beta0, beta1, zeta)
    np.testing.assert_allclose(amplification(omega_dt, beta0, beta1, zeta), expected,
                               rtol=1e-9, atol=1e-9)


def test_amplification_reproduces_a_free_vibration_step():
    # One GN22 step of x'' + w^2 x = 0 done by hand with the module's own predictors.
    omega, dt, beta0, beta1 = 3.0, 0.2, 0.5, 0.5
    x, v = 1.0, 0.4
    a = -omega**2 * x
    q0, q1, q2 = newmark.predictors(x, v, a, dt)
    b0, b1, b2 = newmark.coefficients(dt, beta0, beta1)
    delta = -(q2 + omega**2 * q0) / (b2 + omega**2 * b0)
    new = newmark.amplification_matrix(omega * dt, beta0, beta1) @ np.array([x, dt * v])
    np.testing.assert_allclose(new, [q0 + b0 * delta, dt * (q1 + b1 * delta)], rtol=1e-13)


def test_bilinear_coefficients_give_the_stability_region():
    coefficients, _, (Omega, beta0, beta1, _) = derived.gn22_bilinear_coefficients()
    c2, c1, c0 = coefficients
    assert sp.expand(c2 - 4 * (2 + (beta0 - beta1) * Omega**2)) == 0
    assert sp.expand(c1 - 2 * (2 * beta1 - 1) * Omega**2) == 0
    assert sp.expand(c0 - 2 * Omega**2) == 0
    # c2 = 0 is the conditional limit of the code
    roots = [float(r.subs({beta0: 0.1, beta1: 0.6})) for r in sp.solve(c2, Omega)]
    (value,) = [r for r in roots if r > 0]
    assert value == pytest.approx(newmark.stability_limit(0.1, 0.6), rel=1e-12)


@pytest.mark.parametrize("beta0, beta1", [(0.5, 0.5), (1.0, 0.75), (0.605, 0.6), (2.0, 0.5)])
def test_unconditionally_stable_settings_never_amplify(beta0, beta1):
    assert newmark.is_unconditionally_stable(beta0, beta1)
    assert newmark.stability_limit(beta0, beta1) == math.inf
    for omega_dt in np.geomspace(1e-3, 1e3, 60):
        assert spectral_radius(newmark.amplification_matrix(omega_dt, beta0, beta1), omega_dt) <= 1 + 1e-9  # |lambda| = 1 for beta1 = 1/2: round-off only


@pytest.mark.parametrize("beta0, beta1", [(0.0, 0.5), (1 / 6, 0.5), (0.3, 0.7), (0.0, 0.9)])
def test_conditional_limit_separates_stable_from_unstable(beta0, beta1):
    assert not newmark.is_unconditionally_stable(beta0, beta1)
    limit = newmark.stability_limit(beta0, beta1)
    assert limit == pytest.approx(math.sqrt(2 / (beta1 - beta0)))
    for omega_dt in np.linspace(0.01, 0.999, 40) * limit:
        assert spectral_radius(newmark.amplification_matrix(omega_dt, beta0, beta1), omega_dt) <= 1 + 1e-9
    assert spectral_radius(newmark.amplification_matrix(1.001 * limit, beta0, beta1), 1.001 * limit) > 1 + 1e-3


@pytest.mark.parametrize("beta0, beta1", [(0.5, 0.45), (1.0, 0.3), (0.0, 0.4)])
def test_beta1_below_one_half_amplifies_every_mode(beta0, beta1):
    assert newmark.stability_limit(beta0, beta1) == 0.0
    for omega_dt in (1e-2, 0.3, 1.0, 5.0):
        assert spectral_radius(newmark.amplification_matrix(omega_dt, beta0, beta1), omega_dt) > 1


# ----------------------------------------------------------- constrained step (12), derived


@pytest.fixture(scope="module")
def step():
    return derived.constrained_step_function()


def three_dof_chain():
    M = np.diag([1.0, 2.0, 1.5])
    K = np.array([[3.0, -1.0, 0.0], [-1.0, 2.5, -1.5], [0.0, -1.5, 1.5]])
    C = 0.05 * M + 0.01 * K
    return M, C, K


@pytest.mark.parametrize("beta0, beta1", [(0.5, 0.5), (0.6, 0.55)])
def test_derived_step_solves_the_kkt_system_and_the_equation_of_motion(step, beta0, beta1):
    M, C, K = three_dof_chain()
    P_N = np.array([[0.0, 0.3, 1.0], [1.0, 0.0, -0.5]])
    d0 = np.array([0.02, -0.01])
    u, v, a = np.array([0.01, 0.0, 0.01]), np.array([0.2, -0.1, 0.5]), np.array([1.0, 0.0, -2.0])
    R, dt = np.array([0.5, -0.2, 1.0]), 0.05
    U, lambda0, lambda1 = step(M, C, K, R, P_N, d0, u, v, a, dt, beta0, beta1)
    # independent: the lead's normalised form and a direct KKT solve
    (b1s, b2s), (q1s, q2s) = newmark.normalised(dt, beta0, beta1, u, v, a)
    A = b2s * M + b1s * C + K
    G = R - (M @ q2s + C @ q1s)
    kkt = np.block([[A, P_N.T], [P_N, np.zeros((2, 2))]])
    solution = np.linalg.solve(kkt, np.concatenate([G, d0]))
    np.testing.assert_allclose(U, solution[:3], rtol=1e-10, atol=1e-13)
    np.testing.assert_allclose(lambda0, solution[3:], rtol=1e-10, atol=1e-13)
    # (7) at t + dt with the Newmark velocity and acceleration
    v_new, a_new = q1s + b1s * U, q2s + b2s * U
    np.testing.assert_allclose(M @ a_new + C @ v_new + K @ U + P_N.T @ lambda0, R, atol=1e-10)
    # the jump impulse removes the normal velocity: P_N (v- - M^-1 P_N^T lambda1) = 0
    v_plus = v_new - np.linalg.solve(M, P_N.T @ lambda1)
    np.testing.assert_allclose(P_N @ v_plus, 0.0, atol=1e-12)
    assert np.all(np.abs(P_N @ v_new) > 1e-6)  # the test is not vacuous


def test_derived_step_on_a_mass_hitting_a_wall(step):
    # One mass moving at v towards a wall at gap d0: after the step it sits at the wall and
    # the impulse lambda1 takes the Newmark velocity m v- away (plastic impact).
    m, k, dt = 2.0, 0.0, 0.1
    M, C, K = np.array([[m]]), np.array([[0.0]]), np.array([[k]])
    U, lambda0, lambda1 = step(M, C, K, [0.0], [[1.0]], [0.05], [0.0], [1.0], [0.0], dt, 0.5, 0.5)
    assert U[0] == pytest.approx(0.05)
    # free flight would reach 0.1: lambda0 is the force that stops it over the step
    (b1s, b2s), (q1s, q2s) = newmark.normalised(dt, 0.5, 0.5, 0.0, 1.0, 0.0)
    assert lambda0[0] == pytest.approx(-m * (q2s + b2s * 0.05), rel=1e-12)
    assert lambda0[0] > 0
    assert lambda1[0] == pytest.approx(m * (q1s + b1s * 0.05), rel=1e-12)


# ------------------------------------------------------------- sliding jump (10)-(11)


def test_sliding_jump_keeps_the_normal_row_and_puts_friction_in_the_force():
    jump = derived.sliding_jump_function()
    M = np.diag([2.0, 3.0, 0.5])
    P_N, P_T = np.array([[0.3, -1.0, 0.4]]), np.array([[1.0, 0.2, 0.0]])
    U_minus = np.array([0.7, 0.9, 0.1])
    k_f, s = 0.3, 1.0
    lam, mu, U_plus = jump(M, P_N, P_T, k_f, s, U_minus)
    np.testing.assert_allclose(P_N @ U_plus, 0.0, atol=1e-13)
    assert abs(mu[0]) == pytest.approx(k_f * abs(lam[0]))
    # (10) directly: M dU + P_N^T lambda + P_T^T mu = 0
    np.testing.assert_allclose(M @ (U_plus - U_minus) + P_N.T @ lam + P_T.T @ mu, 0.0, atol=1e-13)
    # with k_f = 0 it is the frictionless projection
    lam0, _, _ = jump(M, P_N, P_T, 0.0, s, U_minus)
    expected = (P_N @ U_minus) / (P_N @ np.linalg.solve(M, P_N.T))
    np.testing.assert_allclose(lam0, expected.ravel(), rtol=1e-12)
    assert lam0[0] != pytest.approx(lam[0])


def test_delassus_matrix_with_a_sliding_pair_is_not_symmetric():
    M, P_N, P_T, (m, J, l) = derived.rigid_bar_on_two_supports()
    k_f = sp.Symbol("k_f", positive=True)
    stick = derived.sliding_delassus(M, P_N, P_T, k_f, [])
    assert sp.simplify(stick - stick.T) == sp.zeros(4, 4)
    slide = derived.sliding_delassus(M, P_N, P_T, k_f, [(0, 1)])
    asymmetry = sp.simplify(slide - slide.T)
    assert asymmetry != sp.zeros(3, 3)
    assert sp.simplify(asymmetry.subs(k_f, 0)) == sp.zeros(3, 3)


@pytest.mark.parametrize("beta0, beta1", [(0.5, 0.5), (0.7, 0.6)])
def test_step_impulse_closes_the_momentum_balance_at_an_impact(step, beta0, beta1):
    M, C, K = three_dof_chain()
    wall, gap = np.array([[0.0, 0.0, 1.0]]), np.array([0.01])
    u, v = np.zeros(3), np.array([0.0, 0.1, 0.5])
    normal_force_start = np.array([0.3])  # a pair already pressed at t
    a = np.linalg.solve(M, -(C @ v + K @ u + wall.T @ normal_force_start))
    dt = 0.05
    U, lambda0, lambda1 = step(M, C, K, np.zeros(3), wall, gap, u, v, a, dt, beta0, beta1)
    (b1s, _), (q1s, _) = newmark.normalised(dt, beta0, beta1, u, v, a)
    v_minus = q1s + b1s * U
    v_plus = v_minus - np.linalg.solve(M, wall.T @ lambda1)
    impulse = derived.normal_impulse_of_step(normal_force_start, lambda0, lambda1, dt, beta1)
    elastic_start, elastic_end = -(C @ v + K @ u), -(C @ v_minus + K @ U)
    balance = M @ (v_plus - v) - dt * ((1 - beta1) * elastic_start + beta1 * elastic_end)
    np.testing.assert_allclose(balance, -wall.T @ impulse, atol=1e-12)
    assert lambda1[0] < 0 < impulse[0]  # the jump alone has the wrong sign here


# ------------------------------------------- the discrete energy balance of GN22 with gamma = 1/2
#
# One step of GN22 with beta1 = gamma = 1/2 and beta0 = 2 beta, written with
#     du = u1 - u0,  vbar = (v0 + v1)/2,  ubar = (u0 + u1)/2,  abar = (a0 + a1)/2,  [a] = a1 - a0:
#     v1 = v0 + dt abar,     du = dt vbar + dt^2 (beta - 1/4) [a].
# The equation of motion at both ends of the step, averaged: M abar + C vbar + K ubar = Fbar, with
# F = R + f the load plus the contact forces on the structure (f = -n F_N + tau F_T per pair).
# With E = 1/2 v'Mv + 1/2 u'Ku:
#     dE = vbar' M dv + ubar' K du = dt vbar' M abar + ubar' K du,
#     dt vbar' M abar = du' M abar - dt^2 (beta - 1/4) [a]' M abar
#                     = du' (Fbar - C vbar) - du' K ubar - dt^2 (beta - 1/4) d(1/2 a'Ma),
# so, exactly (no approximation, any M, C, K, loads):
#     E*_1 - E*_0 = du' (Fbar - C vbar),   E* = E + (beta - 1/4) dt^2 1/2 a'Ma.            (*)
# For the trapezoidal rule (beta = 1/4) du = dt vbar and E* = E:
#     E_1 - E_0 = -dt vbar' C vbar + dt vbar' Fbar:
# damping removes energy at every step, the loads do their trapezoidal work. For beta != 1/4 the
# damping term -du' C vbar = -dt vbar' C vbar - dt^2 (beta - 1/4) [a]' C vbar has no sign: E* of
# a passive damped system can rise (the statement "E* never grows on quiet steps of a passive
# system" is wrong as soon as C != 0; see the damped oscillator below).
#
# (*) holds for the saved states on every step that is one plain GN22 step of the equation of
# motion with the reported forces: "quiet" steps below (no pair changes state or slip direction,
# no open pair transmits an impulse, the contact problem is solved at the first active-set
# iteration, and the same for the step before, whose end is this step's start).

ROUND_OFF = 1e-12  # relative to the energy scale of the run (round-off is ~1e-15 here)


def loads_on_grid(model, t):
    if model.load is None:
        return np.zeros((t.size, model.n))
    if hasattr(model.load, "signals"):
        return model.load.signals(t) @ model.load.vectors.T
    return np.array([model.load(tk) for tk in t])


def contact_forces(contacts, res):
    f = np.zeros_like(res.u)
    for j, pair in enumerate(contacts):
        if pair.normal is not None:
            f -= np.outer(res.normal_force[:, j], pair.normal)
        if pair.tangent is not None:
            f += np.outer(res.tangent_force[:, j], pair.tangent)
    return f


def energy_balance(model, contacts, res, beta0, dt):
    """Per step: the two sides of (*), the residuals of the GN22 relations and of the equation
    of motion, and the run's energy scale."""
    M, C, K = model.M, model.C, model.K
    u, v, a = res.u, res.v, res.a
    beta = beta0 / 2
    quad = lambda X, A: np.einsum("ki,ij,kj->k", X, A, X)  # noqa: E731
    E_star = 0.5 * quad(v, M) + 0.5 * quad(u, K) + (beta - 0.25) * dt**2 * 0.5 * quad(a, M)
    F = loads_on_grid(model, res.t) + contact_forces(contacts, res)
    du, vbar = np.diff(u, axis=0), 0.5 * (v[1:] + v[:-1])
    work = np.einsum("ki,ki->k", du, 0.5 * (F[1:] + F[:-1]) - vbar @ C)
    gn22_u = u[1:] - u[:-1] - dt * v[:-1] - dt**2 * ((0.5 - beta) * a[:-1] + beta * a[1:])
    gn22_v = v[1:] - v[:-1] - 0.5 * dt * (a[:-1] + a[1:])
    motion = a @ M + v @ C + u @ K - F
    av, au, aa = np.abs(v), np.abs(u), np.abs(a)
    scale = float((0.5 * quad(av, np.abs(M)) + 0.5 * quad(au, np.abs(K))
                   + abs(beta - 0.25) * dt**2 * 0.5 * quad(aa, np.abs(M))).max()
                  + np.abs(du).sum(axis=1).max(initial=0.0)
                  * (np.abs(F).max() + np.abs(C).max() * av.max())) + 1e-300
    return np.diff(E_star), work, (gn22_u, gn22_v, motion), scale


def quiet_steps(res) -> np.ndarray:
    """Per step k -> k+1: True when it is one plain GN22 step (see above)."""
    steps = res.t.size - 1
    if res.state.shape[1] == 0:
        return np.ones(steps, bool)
    st, sg = res.state, res.slip_sign
    event = np.any(st[1:] != st[:-1], axis=1)
    event |= np.any((st[1:] == 2) & (sg[1:] != sg[:-1]), axis=1)
    event |= np.any((st[1:] == 0) & ((res.normal_impulse[1:] != 0)
                                      | (res.tangent_impulse[1:] != 0)), axis=1)
    event |= res.iterations[1:] > 1
    event[1:] |= event[:-1]
    return ~event


def run_quietly(system, **options):
    """Integrate; None when the random configuration is ill-posed for the solver (its errors
    are judged in test_properties.py) or the run blows up (conditionally stable beta0)."""
    import warnings
    import vibrocontact as vc
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            res = system.run(**options)
    except (vc.ContactSolverError, FloatingPointError):
        return None
    finite = all(np.all(np.isfinite(x)) for x in (res.u, res.v, res.a))
    return res if finite and np.abs(res.u).max() < 1e100 else None


@settings(deadline=None, suppress_health_check=list(HealthCheck))
@given(system=systems(max_pairs=0), beta0=st.sampled_from([0.5, 0.6, 1.0, 2.0]))
def test_newmark_energy_identity_with_damping_and_loads(system, beta0):
    """(*) at every step of a structure without contacts: random M, damping C, stiffness K,
    separable loads; trapezoidal (beta0 = 1/2) and three other unconditionally stable beta0."""
    res = run_quietly(system, beta0=beta0)
    assume(res is not None)
    dE, work, (gu, gv, motion), scale = energy_balance(system.model(), [], res, beta0, system.dt)
    assert np.abs(dE - work).max(initial=0.0) <= ROUND_OFF * scale, system.repro()
    if beta0 == 0.5:  # E itself: damping can only remove energy beyond the loads' work
        vbar = 0.5 * (res.v[1:] + res.v[:-1])
        dissipated = system.dt * np.einsum("ki,ij,kj->k", vbar, system.C, vbar)
        assert np.all(dissipated >= -ROUND_OFF * scale)


@pytest.mark.slow
def test_newmark_energy_identity_with_the_slow_budget():
    """The identity above again, in CI's slow stage (the slow profile: 1000 examples)."""
    test_newmark_energy_identity_with_damping_and_loads()


@pytest.mark.slow
@settings(deadline=None, suppress_health_check=list(HealthCheck))
@given(system=systems(sparse_rows=None), beta0=st.sampled_from([0.5, 1.0]))
def test_newmark_half_conserves_its_algorithmic_energy(system, beta0):
    """With contacts, loads and damping, GN22 with beta1 = 1/2 (beta0 = 1: classical Newmark
    beta = 1/2, the default before 4ac8445; beta0 = 1/2: the trapezoidal rule): on every quiet
    step the saved states are one GN22 step of the equation of motion with the reported contact
    forces, and the algorithmic energy E* changes by exactly the work (*) of the loads, the
    contact forces and the damping, to round-off. (E* alone is not monotone when C != 0: that
    is what the former version of this test assumed.)"""
    res = run_quietly(system, beta0=beta0)
    assume(res is not None)
    model, contacts = system.model(), system.contacts()
    dE, work, (gu, gv, motion), scale = energy_balance(model, contacts, res, beta0, system.dt)
    quiet = quiet_steps(res)
    su = 1.0 + np.abs(res.u).max()
    sv = 1.0 + np.abs(res.v).max()
    sf = 1.0 + np.abs(res.a @ system.M).max() + np.abs(motion + res.a @ system.M).max()
    assert np.abs(gu[quiet]).max(initial=0.0) <= ROUND_OFF * su, system.repro()
    assert np.abs(gv[quiet]).max(initial=0.0) <= ROUND_OFF * sv, system.repro()
    assert np.abs(motion).max() <= 1e-10 * sf, system.repro()  # at every saved time
    assert np.abs(dE - work)[quiet].max(initial=0.0) <= ROUND_OFF * scale, system.repro()


def test_algorithmic_energy_of_a_damped_oscillator_can_rise():
    """m = k = 1, critically damped (c = 2), classical Newmark beta = 1/2 (beta0 = 1), dt = 2,
    from u = 1 at rest: in the first step E* rises by 32 % of its initial value (the damping
    term of (*) has no sign for beta != 1/4), while (*) holds to round-off. The trapezoidal rule
    on the same oscillator loses exactly dt c vbar^2 per step."""
    import warnings
    import vibrocontact as vc
    model = vc.Model([[1.0]], [[1.0]], C=[[2.0]])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the run's energy check also flags the rise
        res = vc.integrate(model, [], [1.0], [0.0], 20.0, 2.0, beta0=1.0)
    dE, work, _, scale = energy_balance(model, [], res, 1.0, 2.0)
    E0 = 0.5 + 0.25 * 4 * 0.5 * res.a[0, 0] ** 2
    assert dE[0] == pytest.approx(0.32 * E0, rel=1e-12)
    assert np.abs(dE - work).max() <= ROUND_OFF * scale
    res = vc.integrate(model, [], [1.0], [0.0], 20.0, 2.0)
    E = 0.5 * res.v[:, 0] ** 2 + 0.5 * res.u[:, 0] ** 2
    vbar = 0.5 * (res.v[1:, 0] + res.v[:-1, 0])
    np.testing.assert_allclose(np.diff(E), -2.0 * 2.0 * vbar**2, rtol=0, atol=1e-15)
    assert np.all(np.diff(E) <= 0)


def test_a_stuck_prescribed_force_pair_step_is_one_gn22_step():
    """The slow profile's counterexample of the property above, kept as a regression test: with
    beta0 = 1 the energy check rejected the LCP's (correct) answer of the last step, whose
    stuck pair's force does work as its DOF alternates by dt^2 a / 2, and the step went to the
    impulse level, which moved the stuck DOF by 1.7e-11."""
    n = 5
    K = np.zeros((n, n))
    K[:2, :2] = [[8.7e-06, 8.352e-04], [8.352e-04, 8.01792e-02]]
    pair = PairSpec(normal=None, tangent=np.eye(n)[0], gap=0.0, friction=0.01,
                    static_friction=0.01, normal_force=0.01)
    system = System(M=0.1 * np.eye(n), K=K, C=np.zeros((n, n)), load_vectors=None,
                    load_functions=(), pairs=[pair], u0=np.eye(n)[1] * 1e-3, v0=np.zeros(n),
                    dt=0.002, nsteps=20)
    test_newmark_half_conserves_its_algorithmic_energy.hypothesis.inner_test(system, 1.0)


# ---- a stiffly damped DOF: GN22's travel in a step ----------------------------------------------

@pytest.mark.parametrize("beta0, beta1", [(0.5, 0.5), (0.6, 0.6), (0.605, 0.6), (0.62, 0.6),
                                          (1.0, 0.5), (0.6, 0.7)])
@pytest.mark.parametrize("rate_dt", [0.3, 7.0, 400.0])
def test_damper_travel_is_the_first_step_of_integrate(beta0, beta1, rate_dt):
    """x'' + r x' = 0 from v = 1: integrate's first displacement over dt v is damper_travel."""
    import warnings

    import vibrocontact as vc
    dt = 0.5
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", vc.StabilityWarning)
        res = vc.integrate(vc.Model([[1.0]], [[0.0]], C=[[rate_dt / dt]]), [], [0.0], [1.0],
                           dt, dt, beta0=beta0, beta1=beta1)
    assert res.u[1, 0] / dt == pytest.approx(newmark.damper_travel(rate_dt, beta0, beta1),
                                             rel=1e-9, abs=1e-15)


def test_damper_travel_stays_within_the_velocity_reach_only_for_beta0_equal_beta1():
    """beta0 = beta1: in [0, 1] for every r dt; the trapezoidal rule's is the exact travel
    (1 - exp(-r dt))/(r dt) to second order (r dt)^2 / 12; beta0 != beta1: it grows like
    r dt (beta0 - beta1) / (2 beta1)."""
    rates = np.geomspace(1e-3, 1e6, 60)
    for beta in (0.5, 0.55, 0.6, 1.0):
        travel = np.array([newmark.damper_travel(r, beta, beta) for r in rates])
        assert np.all((travel >= 0.0) & (travel <= 1.0))
    small = rates[rates <= 0.1]
    exact = -np.expm1(-small) / small
    trapezoidal = np.array([newmark.damper_travel(r, 0.5, 0.5) for r in small])
    assert np.all(np.abs(trapezoidal - exact) <= small**2 / 10)
    for beta0, beta1 in ((0.605, 0.6), (0.62, 0.6), (1.0, 0.5), (0.6, 0.7)):
        big = 1e6
        slope = (newmark.damper_travel(2 * big, beta0, beta1)
                 - newmark.damper_travel(big, beta0, beta1)) / big
        assert slope == pytest.approx((beta0 - beta1) / (2.0 * beta1), rel=1e-4)


def test_sympy_damper_travel_is_newmark_damper_travel():
    import sympy as sp
    travel, (R, b0, b1) = derived.gn22_damper_travel()
    f = sp.lambdify((R, b0, b1), travel)
    for setting in ((0.5, 0.5), (0.605, 0.6), (1.0, 0.5), (0.6, 0.7)):
        for rate in (0.01, 2.0, 300.0, 1e6):
            assert f(rate, *setting) == pytest.approx(newmark.damper_travel(rate, *setting),
                                                      rel=1e-12)
    assert sp.simplify(sp.limit(travel / R, R, sp.oo) - (b0 - b1) / (2 * b1)) == 0
