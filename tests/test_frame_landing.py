"""The frame-landing scene (vibrocontact.scenes.frame_landing): its initial state and the
energy measure the frame-landing benchmark uses to refuse unphysical runs."""
import warnings

import numpy as np
import pytest

from vibrocontact.scenes import frame_landing as fl


@pytest.mark.parametrize("pairs", [8, 64, 128])
def test_initial_state_is_unstrained(pairs):
    """Regression: the tilt was once applied as v = x tan(tilt), not the linear model's rigid
    rotation v = x tilt; the 3e-6 mismatch strained the frame at t = 0 and gave its stiffest
    modes accelerations of 2.6e6 m/s^2 before anything touched the floor. The initial strain
    energy is zero to round-off, so the initial acceleration is gravity's alone (to the
    round-off of K u0, amplified by the small rotary inertia of fine meshes: up to 1e-3 rad/s^2
    at 128 nodes, against the 2.6e6 of the strained start)."""
    sc = fl.frame_landing(pairs)
    K, M = sc.model.K, sc.model.M
    assert abs(sc.u0 @ K @ sc.u0) <= 1e-12 * np.abs(K).max() * (sc.u0 @ sc.u0)
    a0 = np.linalg.solve(M, sc.model.load(0.0) - K @ sc.u0)
    expected = np.zeros(sc.model.n)
    expected[sc.dofs[:, 1]] = -fl.DEFAULTS["g"]
    assert np.abs(a0 - expected).max() <= 1e-2


def test_energy_rise_measures_a_rise_over_the_running_minimum():
    sc = fl.frame_landing(4)
    n = sc.model.n
    u = np.zeros((5, n))
    v = np.zeros((5, n))
    v[:, sc.dofs[:, 0]] = np.array([1.0, 0.5, 0.2, 0.4, 0.1])[:, None]  # a kick at step 3
    e = 0.5 * np.array([vk @ sc.model.M @ vk for vk in v])
    assert fl.energy_rise(sc, u, v) == pytest.approx((e[3] - e[2]) / (e[0] - e[4]), rel=1e-12)
    v[3] = v[2]  # monotonic decay: no rise
    assert fl.energy_rise(sc, u, v) == 0.0


def test_the_landing_creates_no_energy_at_16_pairs():
    sc = fl.frame_landing(16)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        out = fl.run(sc, 1e-3)
    assert out["energy_rise"] <= 1e-6


def test_the_landing_creates_no_energy_at_64_pairs():
    """Regression: at 64 pairs (dt = 1e-3) a step once raised the energy from 0.22 J to about
    10 J after the landing, with no error and no warning. And the guessed basis reaches the
    position level's solution at most steps: with 8 block-pivoting passes most steps went to
    Lemke, 130 pivots a step (2.6 now)."""
    sc = fl.frame_landing(64)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        out = fl.run(sc, 1e-3)
    assert out["energy_rise"] <= 1e-6
    assert out["stats"]["lemke_pivots"] / out["stats"]["steps"] < 10
