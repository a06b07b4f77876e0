"""The derived one-step formulas (sympy, lambdified) against what `integrate` does in one step.

`vibrocontact.derived.constrained_step_function` is built from the KKT system of a GN22 step:
``lambda0 = (P_N A^-1 P_N^T)^-1 (P_N A^-1 G - d0)`` and ``lambda1 = (P M^-1 P^T)^-1 P U'-``.
On random small systems whose pairs are all driven into contact in the first step (so every row
is active and no active-set decision is involved), the compiled integrator must give the same
``U``, ``lambda0`` and ``lambda1`` to round-off.
"""
import numpy as np
import pytest

from vibrocontact import Contact, Model, SeparableLoad, integrate
from vibrocontact.derived import constrained_step_function, sliding_jump_function


@pytest.fixture(scope="module")
def step():
    return constrained_step_function()


def _spd(rng, n, scale=1.0):
    A = rng.normal(size=(n, n))
    return scale * (A @ A.T + n * np.eye(n))


def _closing_system(rng, step, beta0, beta1):
    """A random system whose pairs all close in the first step with compressive multipliers
    (drawn until the derived lambda0 and step impulse are positive, so the unilateral active
    set keeps every row and the comparison involves no active-set decision)."""
    while True:
        n, c = 4, int(rng.integers(1, 3))
        M, K = _spd(rng, n), _spd(rng, n, 3.0)
        C = 0.05 * K + 0.1 * M
        R = rng.normal(size=n)
        P_N = rng.normal(size=(c, n))
        u0 = 0.01 * rng.normal(size=n)
        d0 = P_N @ u0 + 1e-4  # gaps just ahead of u0 ...
        v0 = np.linalg.lstsq(P_N, np.ones(c), rcond=None)[0] * 5.0  # ... closed within the step
        dt = 0.01
        a0 = np.linalg.solve(M, R - C @ v0 - K @ u0)  # open at t = 0: no contact force
        U, lam0, lam1 = step(M, C, K, R, P_N, d0, u0, v0, a0, dt, beta0, beta1)
        if np.all(lam0 > 0) and np.all(dt * beta1 * lam0 + lam1 > 0):
            return M, C, K, R, P_N, d0, u0, v0, a0, dt, (U, lam0, lam1)


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("beta0, beta1", [(1.0, 0.5), (0.6, 0.55)])
def test_one_step_matches_the_derived_multipliers(step, seed, beta0, beta1):
    rng = np.random.default_rng(seed)
    M, C, K, R, P_N, d0, u0, v0, a0, dt, (U, lam0, lam1) = _closing_system(rng, step, beta0, beta1)
    model = Model(M, K, C, load=SeparableLoad(R, lambda t: np.ones_like(t)))
    contacts = [Contact(normal=P_N[j], gap=d0[j]) for j in range(len(d0))]
    res = integrate(model, contacts, u0, v0, dt, dt, beta0=beta0, beta1=beta1)
    assert np.allclose(P_N @ res.u[1], d0, rtol=0, atol=1e-12)  # every pair closed
    assert np.allclose(res.a[0], a0, rtol=1e-12, atol=1e-12)
    assert np.allclose(res.u[1], U, rtol=1e-10, atol=1e-13)
    assert np.allclose(res.lambda0[1, :, 0], lam0, rtol=1e-9, atol=1e-9 * np.abs(lam0).max())
    assert np.allclose(res.lambda1[1, :, 0], lam1, rtol=1e-9, atol=1e-9 * np.abs(lam1).max())


def test_sliding_impact_matches_the_row_replacement():
    """A point mass hitting a floor while sliding: the velocity jump is (10)-(11) with P_N + k s P_T."""
    jump = sliding_jump_function()
    kf, vt, vn = 0.4, 2.0, 1.0
    floor = Contact(tangent=[1.0, 0.0], normal=[0.0, -1.0], gap=0.0, friction=kf)
    res = integrate(Model(np.eye(2), np.zeros((2, 2))), [floor], [0.0, 1e-4], [vt, -vn], 1e-3, 1e-3)
    assert res.state[1, 0] == 2  # sliding
    # s: friction resists the positive slip, so mu > 0 (force on the body -P_T^T mu)
    lam, mu, U_plus = jump(np.eye(2), [[0.0, -1.0]], [[1.0, 0.0]], kf, 1.0, [vt, -vn])
    assert np.allclose(U_plus, [vt - kf * vn, 0.0], atol=1e-12)
    assert np.allclose(res.v[1], U_plus, atol=1e-12)
    # the step's impulses (position and velocity levels together) equal the derived jump's
    assert res.normal_impulse[1, 0] == pytest.approx(lam[0], rel=1e-12)
    assert -res.tangent_impulse[1, 0] == pytest.approx(mu[0], rel=1e-12)


# ---- the book's helpers for the GN22 chapter ---------------------------------------------------

def test_package_matches_scheme_at_other_numbers():
    from vibrocontact.derived import package_matches_scheme
    for args in ((0.02, 0.6, 0.55, 0.1, -2.0, 30.0), (1e-3, 0.5, 0.5, -1.0, 3.0, -7.0)):
        for name, (symbolic, package) in package_matches_scheme(*args).items():
            assert symbolic.shape == package.shape and np.allclose(symbolic, package,
                                                                   rtol=1e-12), name


@pytest.mark.parametrize("dt, gap", [(0.05, 0.01), (0.02, 0.005), (0.05, 0.02)])
def test_wall_impact_step_closes_the_momentum_balance(dt, gap):
    from vibrocontact.derived import wall_impact_step
    out = wall_impact_step(dt=dt, gap=gap)
    assert out["kkt_error"] < 1e-10 and out["wall_error"] < 1e-12
    assert out["momentum_error"] < 1e-12
    assert out["lambda0"] > 0 and out["impulse"] > 0
    # the impulse is the arrival momentum less what the springs took over the step
    assert abs(out["impulse"] - out["arrival_momentum"]) < 0.05 * out["arrival_momentum"]


def test_wall_impact_step_against_integrate():
    """The reference step and the solver agree on the first step of the same chain."""
    from vibrocontact.derived import wall_impact_step
    out = wall_impact_step(dt=0.05, gap=0.01)
    K = np.array([[2.0, -1.0, 0.0], [-1.0, 2.0, -1.0], [0.0, -1.0, 1.0]])
    model = Model(np.eye(3), K, 0.02 * K)
    wall = Contact(normal=[0.0, 0.0, 1.0], gap=0.01)
    res = integrate(model, [wall], np.zeros(3), [0.0, 0.0, 0.5], 0.05, 0.05)
    assert np.allclose(res.u[1], out["U"], rtol=1e-9, atol=1e-14)
    assert np.isclose(res.normal_impulse[1, 0], out["impulse"], rtol=1e-9)
