"""Multi-contact verification: the exact frictionless wedge, the frame landing flat on a floor,
a block held by static friction on a slope, and the book's helpers for them.

The exact solutions are checked on their own first (admissibility, energy, the single-wall
impact formula), then the integrator against them.
"""
from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import vibrocontact as vc
from vibrocontact import exact
from vibrocontact import multi_contact as mc
from vibrocontact.scenes import frame_landing as fl

# the wedge reproducer: a free particle with a full mass matrix between two frictionless walls
WEDGE_M = np.array([[5.142541383096103, -2.1791499619181085],
                    [-2.1791499619181085, 3.121383733206968]])
WEDGE_N = np.array([[-0.8992504617922937, -0.4374341172866453],
                    [0.24287965287464905, -0.9700564283687265]])
WEDGE_G = np.array([0.01999508976412341, 0.18104274394069197])
WEDGE_V0 = np.array([1.06752057553737, -3.1896364647425264])


def kinetic(M, v):
    return 0.5 * np.einsum("ki,ij,kj->k", v, M, v)


# ---- the exact solution on its own -------------------------------------------------------------

def test_wedge_exact_single_wall_is_the_plastic_impact_formula():
    """One wall, M = m I: the normal velocity is removed, the tangential one kept."""
    m, vt, vn = 2.0, 0.7, 1.3
    t = np.linspace(0.0, 2.0, 201)
    ex = exact.wedge_particle(m * np.eye(2), [[0.0, -1.0]], [0.5], [0.0, 0.0], [vt, -vn], t)
    t_hit = 0.5 / vn
    assert len(ex["events"]) == 1 and ex["events"][0][0] == pytest.approx(t_hit, rel=1e-14)
    after = t > t_hit
    assert np.allclose(ex["v"][after], [vt, 0.0], atol=1e-14)
    assert np.allclose(ex["u"][after, 1], -0.5, atol=1e-14)
    assert ex["events"][0][3] == pytest.approx(0.5 * m * vt * vt, rel=1e-13)


def test_wedge_exact_is_admissible_and_never_gains_energy():
    t = np.linspace(0.0, 5.0, 2001)
    ex = exact.wedge_particle(WEDGE_M, WEDGE_N, WEDGE_G, np.zeros(2), WEDGE_V0, t)
    assert np.all(ex["u"] @ WEDGE_N.T - WEDGE_G <= 1e-12)
    assert np.all(np.diff(ex["energy"]) <= 1e-12 * ex["energy"][0])
    assert len(ex["events"]) >= 2
    for _, walls, before, after in ex["events"]:
        assert after <= before and walls


def test_wedge_exact_stops_in_a_steep_valley_edge():
    """Sliding down a valley wall steeper than 45 degrees into its edge (M = I): the cone of
    admissible velocities at the edge holds no component of the incoming velocity, so the
    plastic impact on both walls stops the particle for good."""
    s, c = math.sin(math.radians(60)), math.cos(math.radians(60))
    N = [[s, -c], [-s, -c]]
    t = np.linspace(0.0, 4.0, 401)
    ex = exact.wedge_particle(np.eye(2), N, [0.0, 0.0], [0.3, 1.0], [-0.5, 0.0], t,
                              force=[0.0, -1.0])
    walls = [e[1] for e in ex["events"]]
    assert walls[-1] == [0, 1]
    assert np.allclose(ex["u"][-1], 0.0, atol=1e-12) and np.allclose(ex["v"][-1], 0.0, atol=1e-12)


def test_wedge_exact_rejects_bad_input():
    with pytest.raises(ValueError, match="initial position"):
        exact.wedge_particle(np.eye(2), [[0.0, -1.0]], [-1.0], [0.0, 0.0], [0.0, 0.0], [0.0, 1.0])
    with pytest.raises(ValueError, match="agree"):
        exact.wedge_particle(np.eye(2), [[0.0, -1.0, 0.0]], [0.0], [0.0, 0.0], [0.0, 0.0], [1.0])


# ---- the integrator against it -------------------------------------------------------------------

def _wedge_run(dt, method="constraint"):
    model = vc.Model(WEDGE_M, np.zeros((2, 2)))
    pairs = [vc.Contact(normal=WEDGE_N[i], gap=WEDGE_G[i]) for i in range(2)]
    return vc.integrate(model, pairs, np.zeros(2), WEDGE_V0, 5.0, dt, method=method)


@pytest.mark.parametrize("dt", [0.01, 0.005, 1e-3])
def test_wedge_reproducer_against_the_exact_solution(dt):
    """The reproducer's particle in its wedge (at dt = 0.01 the committed solver doubled the
    energy at step 6). The two impacts are 0.0087 apart: at dt = 0.01 they can fall into one
    step, which a time-stepping scheme must resolve as one impact on both walls, so there only
    the energy (it may only fall) and the walls are checked; where every impact has its own step, the history and the energy lost agree with the exact
    solution."""
    res = _wedge_run(dt)
    ex = exact.wedge_particle(WEDGE_M, WEDGE_N, WEDGE_G, np.zeros(2), WEDGE_V0, res.t)
    E = kinetic(WEDGE_M, res.v)
    assert np.all(np.diff(E) <= 1e-12 * E[0])
    assert np.all(res.u @ WEDGE_N.T - WEDGE_G <= 1e-9)
    gaps = np.diff(np.array([e[0] for e in ex["events"]]))
    if gaps.min() > 2 * dt:
        assert E[-1] == pytest.approx(ex["energy"][-1], rel=1e-6)
        assert np.abs(res.u - ex["u"]).max() <= 1e-6 * np.abs(ex["u"]).max()


@pytest.mark.parametrize("dt", [0.02, 0.01, 0.005])
def test_wedge_edge_impact_against_the_exact_solution(dt):
    """Sliding down one wall of a steep valley into its edge (full mass matrix, gravity): the
    constraint method places every impact and the slide exactly, so the history agrees with the
    exact solution to round-off; the body ends at rest in the edge."""
    case = mc.wedge_case(dt)
    assert case["error"] <= 1e-9
    assert np.allclose(case["result"].u[-1], 0.0, atol=1e-9)
    assert np.allclose(case["result"].v[-1], 0.0, atol=1e-9)


def test_wedge_moreau_jean_converges_to_the_exact_solution():
    dts = [0.02, 0.01, 0.005, 0.0025]
    errs = [mc.wedge_case(dt, method="moreau-jean")["error"] for dt in dts]
    assert errs[-1] < errs[0] / 4
    assert mc.observed_order(dts, errs) > 0.7


# ---- static friction on a slope ------------------------------------------------------------------

def test_slope_block_exact():
    x, info = exact.slope_block([0.0, 0.05, 1.0, 2.0], 1.0, math.atan(0.45), 0.3, 0.6, 9.81)
    dec = 9.81 * (math.sin(math.atan(0.45)) + 0.3 * math.cos(math.atan(0.45)))
    assert info["held"] and info["stop_time"] == pytest.approx(1.0 / dec)
    assert info["stop_distance"] == pytest.approx(0.5 / dec)
    assert x[0] == 0.0 and x[2] == x[3] == pytest.approx(info["stop_distance"])
    assert x[1] == pytest.approx(0.05 - 0.5 * dec * 0.05 ** 2)
    # too steep for static friction: it slides back down after the stop
    x, info = exact.slope_block([10.0], 1.0, math.atan(0.7), 0.3, 0.6, 9.81)
    assert not info["held"] and x[0] < 0
    with pytest.raises(ValueError, match="v_up"):
        exact.slope_block([0.0], 0.0, 0.3, 0.3, 0.6)


@pytest.mark.parametrize("method,dt,tol", [("constraint", 2e-3, 1e-3), ("constraint", 1e-3, 1e-3),
                                           ("constraint", 2.5e-4, 1e-3),
                                           ("moreau-jean", 1e-3, 2e-2)])
def test_slope_block_is_held_by_static_friction(method, dt, tol):
    """tan(phi) = 0.45 < k_s = 0.6: stopped by kinetic friction, the block must stay (today's
    solver lets it slide back down at every dt)."""
    case = mc.slope_case(dt, method=method)
    x = case["x"]
    stop = case["info"]["stop_distance"]
    assert case["final"] == pytest.approx(stop, rel=tol)
    after = case["result"].t > case["info"]["stop_time"] + 2 * dt
    assert np.ptp(x[after]) <= 1e-9 * stop  # held: it does not creep


# ---- the frame landing scene -----------------------------------------------------------------------

def test_frame_landing_scene_is_built_as_documented():
    sc = fl.frame_landing(8, friction=0.4, static_friction=0.5, tilt=0.0)
    assert sc.pairs == 8 and sc.model.n == 24
    assert sc.total_mass == pytest.approx(fl.DEFAULTS["rhoA"] * fl.DEFAULTS["length"], rel=1e-12)
    for i, pair in enumerate(sc.contacts):
        assert pair.normal[sc.dofs[i, 1]] == -1.0 and np.count_nonzero(pair.normal) == 1
        assert pair.tangent[sc.dofs[i, 0]] == 1.0 and np.count_nonzero(pair.tangent) == 1
        assert pair.gap == fl.DEFAULTS["drop"]
        assert (pair.friction, pair.static_friction) == (0.4, 0.5)
    # gravity: the load is -g times the mass in y
    load = sc.model.load(0.0)
    assert np.all(load[sc.dofs[:, 0]] == 0.0)
    assert load[sc.dofs[:, 1]].sum() == pytest.approx(-fl.DEFAULTS["g"] * sc.total_mass)
    assert np.all(sc.v0[sc.dofs[:, 0]] == fl.DEFAULTS["speed"])
    with pytest.raises(ValueError, match="pairs"):
        fl.frame_landing(1)
    with pytest.raises(ValueError, match="unknown parameter"):
        fl.frame_landing(8, heigth=1.0)
    with pytest.raises(ValueError, match="EI"):
        fl.frame_landing(8, EI=0.0)


def test_landing_outputs_reading_rule():
    """Falls, is stopped, rebounds to a peak, settles: the rebound is the peak above rest."""
    sc = fl.frame_landing(4)
    t = np.linspace(0.0, 1.0, 11)
    com_y = np.array([0.0, -0.02, -0.05, -0.049, -0.045, -0.047, -0.05, -0.05, -0.05, -0.05,
                      -0.05])
    u = np.outer(com_y, np.zeros(sc.model.n))
    u[:, sc.dofs[:, 1]] = com_y[:, None]  # a rigid vertical translation
    u[:, sc.dofs[:, 0]] = np.linspace(0.0, 0.1, 11)[:, None]
    out = fl.landing_outputs(sc, t, u)
    assert out["landing_time"] == pytest.approx(0.2)
    assert out["rebound"] == pytest.approx(0.005, rel=1e-9)
    assert out["final_position"] == pytest.approx(0.1, rel=1e-9)


@pytest.mark.parametrize("pairs, method", [(8, "constraint"), (16, "constraint"),
                                           (8, "moreau-jean"), (16, "moreau-jean")])
def test_frame_landing_runs_and_lands(pairs, method):
    """The frame lands, rebounds a little, slides to a stop: no solver error, no warning, no
    penetration, the rebound is below the drop height and the final position is short of the
    frictionless slide."""
    sc = fl.frame_landing(pairs)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        out = fl.run(sc, 1e-3, method=method)
    res = out["result"]
    gaps = np.array([p.normal @ res.u.T - p.gap for p in sc.contacts])
    # Moreau-Jean does not correct positions: it penetrates by up to about dt times the local
    # impact speed, which the slap-down raises to a few times the fall's sqrt(2 g drop)
    v_impact = math.sqrt(2 * fl.DEFAULTS["g"] * sc.drop)
    tol = 1e-9 if method == "constraint" else 4 * 1e-3 * v_impact
    assert gaps.max() <= tol
    assert 0.0 < out["rebound"] < sc.drop
    assert 0.0 < out["final_position"] < fl.DEFAULTS["speed"] * sc.t_end
    # friction has stopped the slide: over the last 0.1 s the centre of mass moves by less than
    # 2 % of its travel (the undamped bending vibration goes on and can rock it a little)
    late = res.t >= sc.t_end - 0.1
    assert np.ptp(out["com_x"][late]) < 0.02 * out["final_position"]
    counters = fl.solver_counters(out["stats"])
    assert all(v >= 0 for v in counters.values())


def test_constraint_and_moreau_jean_agree_on_the_landing_at_fine_steps():
    """Two different schemes, one scene: at small dt their rebound and final position agree
    (Moreau-Jean is first order: the tolerance is its error at this dt)."""
    ours = fl.run(fl.frame_landing(8), 2.5e-4)
    mj = fl.run(fl.frame_landing(8), 2.5e-4, method="moreau-jean")
    assert mj["final_position"] == pytest.approx(ours["final_position"], rel=0.05)
    assert mj["rebound"] == pytest.approx(ours["rebound"], rel=0.3)


# ---- the plot helper --------------------------------------------------------------------------------

def test_convergence_plot_fits_orders_and_draws():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots()
    dts = np.array([0.1, 0.05, 0.025])
    orders = mc.convergence_plot(ax, {"second": (dts, 3 * dts ** 2), "first": (dts, dts),
                                      "exact": (dts, np.zeros(3))})
    plt.close(fig)
    assert orders["second"] == pytest.approx(2.0) and orders["first"] == pytest.approx(1.0)
    assert math.isnan(orders["exact"])
    assert len(ax.lines) == 4  # three studies and the reference slope


def test_frame_error_is_the_worse_of_the_two_outputs():
    ref = dict(rebound=0.01, final_position=0.1)
    assert mc.frame_error(dict(rebound=0.011, final_position=0.1001), ref) == pytest.approx(0.1)
    assert mc.frame_error(dict(rebound=0.01, final_position=0.08), ref) == pytest.approx(0.2)
