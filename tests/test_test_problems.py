"""The named test problems (vibrocontact.test_problems): each builds what integrate needs,
rejects unknown parameters by name, and its exact solution is the one the integrator
approaches."""
import math

import numpy as np
import pytest

from vibrocontact import integrate
from vibrocontact import test_problems as tp


def test_every_problem_has_defaults_and_a_setup():
    assert set(tp.PROBLEMS) == set(tp.DEFAULTS)
    assert set(tp.EXACT) <= set(tp.PROBLEMS)
    for name, build in tp.PROBLEMS.items():
        setup = build()
        model, contacts, u0, v0, t_end = setup        # unpacks as integrate's arguments
        assert u0.shape == v0.shape == (model.n,), name
        assert contacts and t_end > 0, name


def test_unknown_parameters_are_named():
    with pytest.raises(ValueError, match="'speeed'.*'speed'"):
        tp.bar_on_wall(speeed=2.0)
    with pytest.raises(ValueError, match="unknown test problem 'bar'"):
        tp.parameters("bar", {})
    with pytest.raises(ValueError, match="continuous"):
        tp.coulomb_oscillator_exact([0.0], continuous=dict(friction_gamma=0.3))


@pytest.mark.parametrize("name, params, dt, tol", [
    ("coulomb_oscillator", dict(x0=1.0, f_over_k=0.1, periods=2.0), 1e-3, 5e-3),
    ("ramp_block", dict(rate=1.0, kf_fn=0.4, ks_fn=0.6), 1e-3, 5e-3),
    ("slope_block", {}, 1e-4, 5e-3),
])
def test_the_integrator_approaches_the_exact_motion(name, params, dt, tol):
    setup = tp.PROBLEMS[name](**params)
    res = integrate(*setup, dt)
    ref = tp.EXACT[name](res.t, **params)
    if name == "coulomb_oscillator":
        x, x_ex, scale = res.u[:, 0], ref, params["x0"]
    elif name == "ramp_block":
        x, x_ex, scale = res.u[:, 0], ref[0], ref[0][-1]
    else:
        x, x_ex, scale = res.u @ tp.slope_direction(tp.DEFAULTS[name]["phi"]), ref[0], \
            ref[1]["stop_distance"]
    assert np.abs(x - x_ex).max() / scale < tol


def test_wedge_and_bar_reach_their_exact_outcomes():
    res = integrate(*tp.wedge(), 2e-3)
    ref = tp.wedge_exact(res.t)
    assert np.abs(res.u[-1] - ref["u"][-1]).max() < 1e-2
    setup = tp.bar_on_wall(elements=20)
    res = integrate(*setup, 1.0 / 80)          # dt = h/4, as the verification chapter
    duration, rebound = tp.bar_on_wall_exact()
    M = setup.model.M
    assert (M @ res.v[-1]).sum() / M.sum() == pytest.approx(rebound, rel=0.05)
    closed = np.nonzero(res.state[:, 0] != 0)[0]
    assert res.t[closed[-1] + 1] == pytest.approx(duration, rel=0.05)


def test_belt_starts_where_sticking_begins_and_moves_with_the_belt():
    setup = tp.belt()
    ref = tp.belt_exact()
    assert setup.u0[0] == ref["x_stick"] and setup.v0[0] == tp.DEFAULTS["belt"]["belt_speed"]
    period = ref["t_stick"] + ref["t_slip"]
    assert setup.t_end == pytest.approx((tp.DEFAULTS["belt"]["cycles"] + 0.5) * period)
    res = integrate(*setup, period / 2000)
    last = res.t >= res.t[-1] - period
    assert res.u[last, 0].max() == pytest.approx(ref["x_high"], abs=2e-3)
    assert res.u[last, 0].min() == pytest.approx(ref["x_low"], abs=2e-3)


def test_frame_landing_is_the_scene():
    from vibrocontact.scenes.frame_landing import frame_landing

    setup, scene = tp.frame_landing(pairs=4), frame_landing(4)
    np.testing.assert_array_equal(setup.u0, scene.u0)
    assert len(setup.contacts) == 4 and setup.t_end == scene.t_end
    assert math.isclose(setup.model.M.sum(), scene.model.M.sum())
