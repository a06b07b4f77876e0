"""The contact laws are defined once (vibrocontact.contact_laws): the compiled scalar form that
the kernels inline and the array form of the reference solvers and plots agree, and law (20)
has one overflow policy."""
import math

import numpy as np
import pytest
from numba import njit

from vibrocontact import contact_laws as laws
from vibrocontact import friction_laws as fl
from vibrocontact.contact_states import OPEN, SLIP, STICK

CURVE = (20.0, 3 / 7, 4 / 7, 10.0)   # gamma, a, b, beta of the paper's Fig. 3


@njit(cache=True)
def _compiled_values(kf, gamma, ca, cb, cbeta, alpha, kp, cp, v, g, gdot):
    """Every law through the compiled scalar functions (as a kernel calls them)."""
    out = np.empty((5, v.size))
    for i in range(v.size):
        out[0, i] = laws.sliding_coefficient(kf, gamma, ca, cb, cbeta, v[i])
        out[1, i] = laws.sliding_coefficient_slope(kf, gamma, ca, cb, cbeta, v[i])
        out[2, i] = laws.arctan_shape(alpha, v[i])
        out[3, i] = laws.arctan_shape_slope(alpha, v[i])
        out[4, i] = laws.penalty_normal_force(kp, cp, g[i], gdot[i])
    return out


def test_state_codes_are_distinct_small_integers():
    assert sorted({OPEN, STICK, SLIP}) == [0, 1, 2]


def test_compiled_and_array_forms_agree():
    rng = np.random.default_rng(3)
    v = np.concatenate([rng.normal(0, 2, 200), [0.0, 70.0, -70.1, 1e3]])
    g, gdot = rng.normal(0, 1e-3, v.size), rng.normal(0, 1.0, v.size)
    gamma, a, b, beta = CURVE
    got = _compiled_values(0.3, gamma, a, b, beta, 200.0, 1e4, 50.0, v, g, gdot)
    want = [laws.sliding_coefficients(0.3, gamma, a, b, beta, v),
            laws.sliding_coefficient_slopes(0.3, gamma, a, b, beta, v),
            laws.arctan_shapes(200.0, v), laws.arctan_shape_slopes(200.0, v),
            laws.penalty_normal_forces(1e4, 50.0, g, gdot)]
    for row, expected in zip(got, want):
        np.testing.assert_allclose(row, expected, rtol=1e-14, atol=0.0)


def test_law_20_overflow_policy_is_minus_infinity_both_ways():
    gamma, a, b, beta = CURVE
    fast = laws.EXP_LIMIT / beta * 1.01
    assert laws.sliding_coefficient(0.3, gamma, a, b, beta, fast) == -math.inf
    assert laws.sliding_coefficients(0.3, gamma, a, b, beta, -fast) == -math.inf
    assert laws.sliding_coefficient_slope(0.3, gamma, a, b, beta, fast) == 0.0
    # just below the limit the coefficient is finite (and hugely negative)
    below = laws.sliding_coefficient(0.3, gamma, a, b, beta, 0.99 * laws.EXP_LIMIT / beta)
    assert math.isfinite(below) and below < -1e290
    # gamma = 0 is Coulomb at every speed, overflow or not
    assert laws.sliding_coefficient(0.3, 0.0, a, b, beta, 10 * fast) == 0.3
    # the book's family (20) follows the same policy: +inf magnitude, no nan, no warning
    with np.errstate(all="raise"):
        force = fl.family20(np.array([fast, -fast]), 1.0, gamma, a, b, beta)
    np.testing.assert_array_equal(force, [math.inf, -math.inf])


def test_law_20_slope_is_the_derivative_in_speed():
    gamma, a, b, beta = CURVE
    v = np.linspace(0.01, 0.3, 7)
    h = 1e-7
    numeric = (laws.sliding_coefficients(0.3, gamma, a, b, beta, v + h)
               - laws.sliding_coefficients(0.3, gamma, a, b, beta, v - h)) / (2 * h)
    np.testing.assert_allclose(laws.sliding_coefficient_slopes(0.3, gamma, a, b, beta, v),
                               numeric, rtol=1e-6)
    # even in v: the slope is with respect to |v|
    np.testing.assert_allclose(laws.sliding_coefficient_slopes(0.3, gamma, a, b, beta, -v),
                               laws.sliding_coefficient_slopes(0.3, gamma, a, b, beta, v))


@pytest.mark.parametrize("penetration, rate, expected", [
    (-1e-3, -5.0, 0.0),          # open: no force whatever the rate
    (0.0, -5.0, 0.0),            # touching: no force yet
    (1e-3, 0.0, 10.0),           # spring only
    (1e-3, 0.1, 15.0),           # spring plus dashpot
    (1e-3, -1.0, 0.0),           # separating fast: the dashpot would pull, so no force
])
def test_penalty_law_never_pulls(penetration, rate, expected):
    assert laws.penalty_normal_force(1e4, 50.0, penetration, rate) == pytest.approx(expected)
    assert float(laws.penalty_normal_forces(1e4, 50.0, penetration, rate)) == \
        pytest.approx(expected)


def test_arctan_shape_is_odd_bounded_and_half_at_one_over_alpha():
    alpha = 200.0
    assert laws.arctan_shape(alpha, 1 / alpha) == pytest.approx(0.5)
    v = np.linspace(-5, 5, 101)
    np.testing.assert_allclose(laws.arctan_shapes(alpha, -v), -laws.arctan_shapes(alpha, v))
    assert np.all(np.abs(laws.arctan_shapes(alpha, v)) < 1.0)
    assert laws.arctan_shape_slope(alpha, 0.0) == pytest.approx(2 * alpha / math.pi)
