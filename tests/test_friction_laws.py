"""Friction laws (3), (3'), (6), (13), (20): against sympy, finite differences and closed forms."""
import math

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings, strategies as st

from vibrocontact import friction_laws as fl
from vibrocontact.studies import friction_law_steps as fls

A, B, BETA = 3 / 7, 4 / 7, 10.0


# ------------------------------------------------------------------ Coulomb and (3')


def test_coulomb_set_is_a_point_off_zero_and_the_interval_at_zero():
    lower, upper = fl.coulomb_friction_set(np.array([-1.0, 0.0, 2.0]), 0.3)
    np.testing.assert_allclose(lower, [0.3, -0.3, -0.3])
    np.testing.assert_allclose(upper, [0.3, 0.3, -0.3])


@given(v=st.floats(-1e3, 1e3), alpha=st.floats(1e-2, 1e4))
def test_arctan_law_opposes_slip_and_stays_below_the_coulomb_limit(v, alpha):
    force = fl.arctan_friction(v, 2.0, alpha)
    assert force * v <= 0.0
    assert abs(force) <= 2.0


def test_arctan_slope_matches_a_finite_difference_and_sympy():
    kf_fn, alpha, h = 1.7, 350.0, 1e-7
    fd = (fl.arctan_friction(h, kf_fn, alpha) - fl.arctan_friction(-h, kf_fn, alpha)) / (2 * h)
    assert fd == pytest.approx(-fl.arctan_slope(kf_fn, alpha), rel=1e-6)
    v, k, al = sp.symbols("v k alpha", positive=True)
    slope = sp.diff(-k * 2 / sp.pi * sp.atan(al * v), v)
    assert sp.simplify(slope.subs(v, 0) + 2 * k * al / sp.pi) == 0
    vs = np.linspace(-0.01, 0.01, 7)
    fd = (fl.arctan_friction(vs + h, kf_fn, alpha) - fl.arctan_friction(vs - h, kf_fn, alpha)) / (2 * h)
    np.testing.assert_allclose(fl.arctan_friction_derivative(vs, kf_fn, alpha), fd, rtol=1e-5)


def test_explicit_step_is_stable_below_2m_over_c_and_unstable_above():
    mass, kf_fn, alpha = 1.0, 1.0, 100.0
    dt_limit = 2 * mass / fl.arctan_slope(kf_fn, alpha)
    # Start near zero slip with no push: the linearised growth factor is |1 - c dt/m|.
    below = fls.arctan_block_explicit(1e-6, 0.0, mass, kf_fn, alpha, 0.9 * dt_limit, 200)
    above = fls.arctan_block_explicit(1e-6, 0.0, mass, kf_fn, alpha, 1.1 * dt_limit, 200)
    assert abs(below[-1]) < 1e-9
    assert abs(above[-1]) > 1e-4  # grew from 1e-6 and oscillates in sign (chatter)
    assert np.all(np.diff(np.sign(above[-20:])) != 0)


def test_newton_backward_euler_settles_at_any_step():
    mass, kf_fn, alpha = 1.0, 1.0, 1e4
    dt_limit = 2 * mass / fl.arctan_slope(kf_fn, alpha)
    # Push below the limit: the block must come to (nearly) rest, v = tan(pi push/2)/alpha.
    push = 0.5
    v_rest = math.tan(math.pi * push / 2) / alpha
    v, iterations = fls.arctan_block_implicit(0.1, push, mass, kf_fn, alpha, 1e3 * dt_limit, 50)
    assert v[-1] == pytest.approx(v_rest, rel=1e-8)
    assert iterations.max() < 60


# ------------------------------------------------------------- spring-dashpot law (6)


def test_spring_dashpot_sticks_elastically_then_saturates_and_resets():
    force, anchor = fl.spring_dashpot_friction(0.1, 0.0, 0.0, kf_fn=1.0, k_contact=5.0, c_contact=0.0)
    assert force == pytest.approx(-0.5) and anchor == 0.0
    force, anchor = fl.spring_dashpot_friction(0.3, 0.0, 0.0, kf_fn=1.0, k_contact=5.0, c_contact=0.0)
    assert force == pytest.approx(-1.0) and anchor == pytest.approx(0.3)
    force, anchor = fl.spring_dashpot_friction(0.3, 0.0, 0.0, 1.0, 5.0, 0.0, reset="saturated")
    assert force == pytest.approx(-1.0) and anchor == pytest.approx(0.3 - 1.0 / 5.0)
    # the dashpot adds to the trial force
    force, _ = fl.spring_dashpot_friction(0.0, -0.2, 0.0, kf_fn=1.0, k_contact=5.0, c_contact=2.0)
    assert force == pytest.approx(0.4)
    with pytest.raises(ValueError, match="reset"):
        fl.spring_dashpot_friction(0.0, 0.0, 0.0, 1.0, 1.0, 0.0, reset="sometimes")


def test_elastoplastic_loop_dissipates_4F_times_X_minus_F_over_k():
    kf_fn, k_contact, amplitude = 1.0, 20.0, 0.5
    t = np.linspace(0.0, 2 * np.pi, 20001)
    x = amplitude * np.sin(t)
    # one warm-up quarter is inside the cycle; take the closed cycle after it
    x = np.concatenate([x, x[1:]])
    force = fl.spring_dashpot_history(x, t[1], kf_fn, k_contact, 0.0, reset="saturated")
    cycle = slice(20000, 40001)
    work = fl.dissipated_work(x[cycle], force[cycle])
    assert work == pytest.approx(4 * kf_fn * (amplitude - kf_fn / k_contact), rel=2e-3)
    # the literal reset ("zero") gives a sawtooth and dissipates less
    force_zero = fl.spring_dashpot_history(x, t[1], kf_fn, k_contact, 0.0, reset="zero")
    assert fl.dissipated_work(x[cycle], force_zero[cycle]) < work


# ------------------------------------------------------------------------ family (20)


def _sympy_bracket():
    s, a, b, beta = sp.symbols("s a b beta", positive=True)
    return s, a, b, beta, 1 - a * sp.exp(beta * s) - b * sp.exp(-beta * s)


def test_family20_extremum_and_second_zero_agree_with_sympy():
    s, a, b, beta, bracket = _sympy_bracket()
    (s_star,) = sp.solve(sp.diff(bracket, s), s)
    assert sp.simplify(s_star - sp.log(b / a) / (2 * beta)) == 0
    peak = sp.simplify(bracket.subs(s, s_star))
    numbers = {a: sp.Rational(3, 7), b: sp.Rational(4, 7), beta: 10}
    v_star, peak_value = fl.family20_extremum(A, B, BETA)
    assert v_star == pytest.approx(float(s_star.subs(numbers)), rel=1e-14)
    assert peak_value == pytest.approx(float(peak.subs(numbers)), rel=1e-12)
    zeros = sp.solve(bracket.subs(numbers), s)
    nonzero = [float(z) for z in zeros if abs(float(z)) > 1e-12]
    assert len(nonzero) == 1
    assert fl.family20_bracket_zero(A, B, BETA) == pytest.approx(nonzero[0], rel=1e-12)


@pytest.mark.parametrize("scale", [1.0, 0.25])
def test_family20_is_coulomb_plus_continuous_part_and_peaks_where_derived(scale):
    v = np.linspace(-0.1, 0.1, 401) / scale
    v = v[v != 0]
    full = fl.family20(v, 2.0, 40.0, velocity_scale=scale)
    continuous = fl.family20_continuous(v, 2.0, 40.0, velocity_scale=scale)
    np.testing.assert_allclose(full, -2.0 * np.sign(v) + continuous, rtol=1e-13, atol=1e-13)
    v_star, peak = fl.family20_extremum(A, B, BETA, velocity_scale=scale)
    fine = np.linspace(1e-6, 0.02, 200001) / scale
    magnitude = -fl.family20(fine, 1.0, 40.0, velocity_scale=scale)
    assert fine[np.argmax(magnitude)] == pytest.approx(v_star, rel=1e-3)
    assert magnitude.max() == pytest.approx(1 + 40 * peak, rel=1e-9)


def test_family20_gamma_zero_is_coulomb_and_continuous_part_vanishes_at_zero():
    v = np.array([-0.3, -1e-3, 1e-3, 0.3])
    np.testing.assert_allclose(fl.family20(v, 1.5, 0.0), -1.5 * np.sign(v))
    assert fl.family20_continuous(0.0, 1.5, 80.0) == 0.0
    assert abs(fl.family20_continuous(1e-9, 1.5, 80.0)) < 1e-5


def test_family20_derivative_matches_finite_differences_and_sympy():
    h = 1e-7
    v = np.array([-0.05, -0.01, 0.003, 0.02, 0.04])
    for scale in (1.0, 3.0):
        fd = (fl.family20_continuous(v + h, 1.3, 60.0, velocity_scale=scale)
              - fl.family20_continuous(v - h, 1.3, 60.0, velocity_scale=scale)) / (2 * h)
        np.testing.assert_allclose(
            fl.family20_continuous_derivative(v, 1.3, 60.0, velocity_scale=scale), fd, rtol=1e-5)
    s, a, b, beta, bracket = _sympy_bracket()
    k, g = sp.symbols("k gamma", positive=True)
    derivative = sp.diff(-k * g * bracket, s)  # v > 0 branch
    numbers = {a: sp.Rational(3, 7), b: sp.Rational(4, 7), beta: 10, k: 1.3, g: 60}
    for value in (0.003, 0.02):
        assert fl.family20_continuous_derivative(value, 1.3, 60.0) == pytest.approx(
            float(derivative.subs(numbers).subs(s, value)), rel=1e-12)
    # a positive damper below v*, a negative one above it
    v_star, _ = fl.family20_extremum()
    assert fl.family20_continuous_derivative(0.5 * v_star, 1.0, 40.0) < 0
    assert fl.family20_continuous_derivative(1.5 * v_star, 1.0, 40.0) > 0


@settings(max_examples=50)
@given(v=st.floats(-0.2, 0.2).filter(lambda x: abs(x) > 1e-9), gamma=st.floats(0, 80))
def test_family20_is_odd(v, gamma):
    assert fl.family20(-v, 1.0, gamma) == pytest.approx(-fl.family20(v, 1.0, gamma), rel=1e-12)


# ------------------------------------------------------------ the chapter's studies

def test_arctan_step_study_stable_unstable_and_implicit():
    study = fls.arctan_step_study(push=0.1, alpha=200.0, factors=(0.8, 1.2))
    creep = study["creep"]
    assert np.isclose(study["explicit"][0.8][-1], creep, rtol=1e-6)
    assert abs(study["explicit"][1.2][-1] - creep) > 0.1 * creep
    assert np.isclose(study["implicit"][-1], creep, rtol=1e-9)
    # the creep velocity balances the push: -F_T(v_creep) = push
    assert np.isclose(-fl.arctan_friction(creep, 1.0, 200.0), 0.1, rtol=1e-12)
    with pytest.raises(ValueError, match="push"):
        fls.arctan_step_study(push=1.5)


def test_spring_dashpot_cycles_work_ordering_and_parallelogram():
    out = fls.spring_dashpot_cycles(kf_fn=1.0, k_contact=10.0, amplitude=0.5)
    work = out["work"]
    assert np.isclose(work["saturated"], 2 * 1.0 * (2 * 0.5 - 2 * 1.0 / 10.0), rtol=2e-3)
    assert work["zero"] < work["saturated"] < work["coulomb"] == 2.0
    assert work["damped"] > work["saturated"]      # the dashpot adds dissipation
    stiff = fls.spring_dashpot_cycles(kf_fn=1.0, k_contact=1000.0, amplitude=0.5)
    assert abs(stiff["work"]["saturated"] - 2.0) < 0.01


def test_arctan_slope_takes_a_float_or_an_array_of_alphas():
    alphas = np.array([1.0, 10.0, 1e5])
    slopes = fl.arctan_slope(2.0, alphas)
    assert slopes.shape == (3,) and np.allclose(slopes, 2 * 2.0 * alphas / np.pi, rtol=1e-15)
    assert isinstance(fl.arctan_slope(2.0, 10.0), float)
