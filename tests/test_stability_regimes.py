"""Failure regimes of the method families, each next to its working regime.

The numbers in the comments were measured with vibrocontact.studies.stability_maps (the helpers the
book's speed/accuracy chapter uses to draw the stability maps).
"""
import math
import warnings

import numpy as np
import pytest

from vibrocontact import (Contact, ContactSolverError, Model, StabilityWarning, exact, integrate,
                          newmark)
from vibrocontact.methods import EnergyGrowthWarning
from vibrocontact.scenes import frame_landing as fl
from vibrocontact.studies import gn22_claims, stability_maps as S

F = 0.13  # k_f F_N of the Coulomb oscillator (m = k = 1)


# ---- arctan (3'): the stable step shrinks like 1/alpha -----------------------------------------

def test_arctan_stable_dt_shrinks_like_one_over_alpha():
    """Largest dt with Newton converging and no zig-zag of F_T: measured alpha dt k_f F_N = 5.5,
    7.7, 5.7, 5.3 for alpha = 1e3 ... 3e4 (theory of the linearised dashpot: the trapezoidal
    velocity ratio turns negative at alpha dt k_f F_N = pi m). Slope of log dt vs log alpha ~ -1."""
    alphas = [1e3, 3e3, 1e4, 3e4]
    limits = [S.bisect_stable_dt(S.arctan_oscillator_case, 0.5 / (a * F), 40 / (a * F),
                                 rel_tol=0.05, alpha=a) for a in alphas]
    slope = S.power_law_slope(alphas, limits)
    assert -1.15 < slope < -0.85
    groups = np.array(limits) * np.array(alphas) * F
    assert np.all((groups > 3.0) & (groups < 10.0))


def test_the_arctan_map_starts_where_every_alpha_works_and_smaller_steps_add_nothing():
    """The chapter's arctan map starts at its second step of geomspace(1e-4, 0.3, 10): there,
    and at the first, 1e-4, left out for its cost, every alpha of the map works, so the map
    loses no failure and still shows where each alpha stops working."""
    from vibrocontact.work_precision import STABILITY_MAPS

    spec = STABILITY_MAPS["arctan"]
    assert np.isclose(spec["dts"][0], np.geomspace(1e-4, 0.3, 10)[1])
    for dt in (1e-4, spec["dts"][0]):
        assert all(S.works(S.arctan_oscillator_case, dt, alpha=a) for a in spec["values"]), dt
    largest = S.works(S.arctan_oscillator_case, spec["dts"][-1], alpha=spec["values"][-1])
    assert not largest  # the map's other corner fails: the boundary lies inside the map


def test_arctan_newton_fails_beyond_its_region_and_says_where():
    """Plain Newton warm-started from the last force: converges up to alpha dt k_f F_N ~ 14-15
    (measured 13.8, 14.3, 14.8 for alpha 1e3, 3e3, 1e4), fails beyond, at a slip reversal."""
    alpha = 1e4
    ok = S.arctan_oscillator_case(5.0 / (alpha * F), alpha)
    assert not ok["newton_failed"] and ok["newton_max_per_step"] <= 8
    bad = S.arctan_oscillator_case(30.0 / (alpha * F), alpha)
    assert bad["newton_failed"]
    assert "Newton did not converge" in bad["message"] and "step" in bad["message"]
    with pytest.raises(ContactSolverError, match=r"step \d+ \(t = "):
        integrate(Model([[1.0]], [[1.0]]), [Contact(tangent=[1.0], friction=F, normal_force=1.0)],
                  [1.0], [0.0], 20.0, 30.0 / (alpha * F), method="arctan", alpha=alpha)


def test_arctan_oscillating_friction_force_between_the_two_limits():
    """Between the zig-zag limit and Newton's, the run finishes but F_T oscillates step to step."""
    alpha = 1e3
    smooth = S.arctan_oscillator_case(2.0 / (alpha * F), alpha)
    rough = S.arctan_oscillator_case(10.0 / (alpha * F), alpha)
    assert smooth["works"] and smooth["zigzags"] == 0
    assert not rough["newton_failed"] and rough["zigzags"] > 0 and not rough["works"]


@pytest.mark.parametrize("push_ratio", [0.3, 0.5, 0.8])
def test_arctan_creeps_in_stick_at_the_predicted_speed(push_ratio):
    """Sub-critical push: Coulomb holds the block; (3') lets it creep at tan(pi F/(2 k_f F_N))/alpha
    (measured to 1e-9 relative), for every alpha: regularisation never sticks."""
    for alpha in (1e2, 1e4):
        case = S.arctan_creep_case(alpha, push_ratio)
        assert case["speed"] == pytest.approx(case["predicted"], rel=1e-6)
    # the constraint method holds the same block exactly (working regime)
    from vibrocontact import SeparableLoad
    model = Model([[1.0]], [[0.0]], load=SeparableLoad([push_ratio * 0.5], lambda t: np.ones_like(t)))
    res = integrate(model, [Contact(tangent=[1.0], friction=0.5, normal_force=1.0)], [0.0], [0.0],
                    5.0, 0.01)
    assert np.all(res.u[:, 0] == 0.0)


# ---- plain sign() Coulomb as a force: chattering ----------------------------------------------

@pytest.mark.parametrize("dt", [1e-2, 1e-3])
def test_sign_law_force_chatters_after_the_stop(dt):
    """With F_T = -F sign(v) as a force, once the motion should have stopped (t > 4 pi, x = -0.04)
    the discrete velocity keeps flipping: F_T changes sign ~0.7/dt times per unit time (measured
    0.709/dt at dt = 1e-2, 0.694/dt at 1e-3) and its rms deviation from the holding force -k x is
    ~F (measured 0.124, 0.124 for F = 0.13), whatever dt: refining the step only makes it chatter
    faster. The constraint method holds the force at k x with no sign change."""
    _, t_stop, x_stop = exact.coulomb_oscillator(1.0, 1.0, F)
    t, x, v, fric = S.sign_law_oscillator(dt, 1.0, F, t_end=t_stop + 10.0)
    after = t > t_stop + 1.0
    rate = S.sign_changes_per_time(t, fric, after=t_stop + 1.0)
    assert rate > 0.6 / dt
    holding = x[after]  # the force that would hold the mass: it balances the spring, k x
    rms = float(np.sqrt(np.mean((fric[after] - holding) ** 2)))
    assert rms == pytest.approx(F, rel=0.05)
    # the mass stays near the right place: the chattering is in the force, not the position
    assert np.abs(x[after] - x_stop).max() < 0.5 * dt  # measured 0.39 dt
    res = integrate(Model([[1.0]], [[1.0]]), [Contact(tangent=[1.0], friction=F, normal_force=1.0)],
                    [1.0], [0.0], t_stop + 10.0, dt)
    sel = res.t > t_stop + 1.0
    assert S.sign_changes_per_time(res.t, res.tangent_force[:, 0], after=t_stop + 1.0) == 0.0
    assert np.allclose(res.tangent_force[sel, 0], res.u[sel, 0], atol=1e-9)


def test_arctan_with_huge_alpha_approaches_sign_and_fails():
    """alpha -> infinity is the sign law: at a fixed dt Newton fails (measured: alpha 1e6 at
    dt = T/400), while alpha 1e3 works at the same dt."""
    dt = 2 * math.pi / 400
    assert not S.arctan_oscillator_case(dt, 1e3)["newton_failed"]
    assert S.arctan_oscillator_case(dt, 1e6)["newton_failed"]


# ---- penalty contact: stable dt against the penalty stiffness ---------------------------------

def test_explicit_penalty_stable_dt_is_two_over_omega():
    """Explicit central difference (beta0 = 0) on a mass resting on a penalty spring: measured
    limit omega dt = 1.989 (bisection to 1 %) for k_N = 1e2, 1e4, 1e6: dt_max ~ k^-1/2."""
    ks = [1e2, 1e4, 1e6]
    limits = [S.bisect_stable_dt(S.penalty_resting_case, 0.5 / math.sqrt(k), 4 / math.sqrt(k),
                                 rel_tol=0.01, stiffness=k) for k in ks]
    assert S.power_law_slope(ks, limits) == pytest.approx(-0.5, abs=0.02)
    for k, dt in zip(ks, limits):
        assert 1.9 < dt * math.sqrt(k) <= 2.0


def test_implicit_penalty_is_stable_but_its_bounce_creates_energy():
    """GN22 (1, 1/2) keeps the resting mass bounded at omega dt = 10 (explicit blows up), but each
    release inside a step adds energy: measured bounce energy gain 1.4e-5, 2.5e-3, 2.0e-2, 0.15 at
    omega dt = 0.01, 0.1, 0.3, 1 -- second order in omega dt; the warning fires at omega dt = 1."""
    k = 1e4
    w = math.sqrt(k)
    assert S.penalty_resting_case(10.0 / w, k, beta0=1.0)["works"]
    assert not S.penalty_resting_case(2.2 / w, k, beta0=0.0)["works"]
    gains = [S.penalty_bounce_case(x / w, k)["energy_ratio"] - 1.0 for x in (0.03, 0.1, 0.3)]
    assert all(g > 0 for g in gains)
    assert 1.6 < S.power_law_slope([0.03, 0.1, 0.3], gains) < 2.4
    assert S.penalty_bounce_case(0.03 / w, k)["works"]
    with pytest.warns(EnergyGrowthWarning, match="grew"):
        integrate(Model([[1.0]], [[0.0]]), [Contact(normal=[-1.0], gap=0.0)], [0.0], [-1.0],
                  3 * math.pi / w, 1.0 / w, method="penalty", normal_stiffness=k)


# ---- explicit central difference: omega_max dt <= 2, finer meshes need smaller steps ------------

def test_explicit_central_difference_limit_and_mesh_refinement():
    """UKP-like free bar, no contacts: measured limit 0.9935 * 2/omega_max for 5, 10, 20 elements
    (omega_max = 2 sqrt(3) n c/L with consistent mass), so dt_max halves as the mesh doubles."""
    limits, theory = [], []
    for ne in (5, 10, 20):
        lim = S.explicit_bar_case(0.01, ne)["limit_dt"]
        d = S.bisect_stable_dt(S.explicit_bar_case, 0.5 * lim, 1.5 * lim, rel_tol=0.01, n_elements=ne)
        limits.append(d)
        theory.append(lim)
        assert 0.97 * lim < d <= lim * 1.001
    assert S.power_law_slope([5, 10, 20], limits) == pytest.approx(-1.0, abs=0.02)
    assert theory[0] == pytest.approx(1.0 / (5 * math.sqrt(3)), rel=1e-6)


# ---- trapezoidal against dissipative GN22 after impacts --------------------------------------

def test_trapezoidal_penalty_bar_impact_rings_and_gains_energy_dissipative_does_not():
    """Bar (20 elements, dt = 0.01) hitting a wall through a penalty spring k_N = 1e4 (omega dt
    ~ 7.7 on the end node): the trapezoidal rule (beta0 = beta1 = 1/2) rings (measured 22
    zig-zags of F_N, rms deviation 3.0 EA v/c) and gains energy (x3.7, EnergyGrowthWarning);
    GN22 (0.9, 0.8) damps the ringing (7 zig-zags, rms 0.3) and loses 11 % of the energy."""
    with pytest.warns(EnergyGrowthWarning):
        trap = S.bar_wall_case(20, 0.01, method="penalty", normal_stiffness=1e4,
                               beta0=0.5, beta1=0.5)
    with warnings.catch_warnings():
        warnings.simplefilter("error", EnergyGrowthWarning)
        diss = S.bar_wall_case(20, 0.01, method="penalty", normal_stiffness=1e4,
                               beta0=0.9, beta1=0.8)
    assert trap["zigzags"] > 2 * diss["zigzags"]
    assert trap["force_rms_deviation"] > 5 * diss["force_rms_deviation"]
    assert trap["energy_ratio"] > 1.5
    assert 0.8 < diss["energy_ratio"] < 1.0


def test_constraint_bar_impact_trapezoidal_keeps_energy_dissipative_loses_it():
    """The constraint method's contact force (acceleration level) does not ring after the impact
    with either setting (measured 0 zig-zags); the trapezoidal rule returns 98.6 % of the energy
    (the plastic impact of the end node takes the rest), beta1 = 0.6 and 1.0 lose 6.6 %, 13 %."""
    ratios = {}
    for b0, b1 in ((0.5, 0.5), (0.605, 0.6), (1.0, 1.0)):
        case = S.bar_wall_case(20, 0.01, beta0=b0, beta1=b1)
        assert case["zigzags"] == 0
        assert case["duration"] == pytest.approx(2.0, rel=0.03)
        ratios[b1] = case["energy_ratio"]
    assert ratios[0.5] > 0.98
    assert ratios[0.5] > ratios[0.6] > ratios[1.0]


def _landing_on_one_pair(beta0, beta1):
    """A free frame (7 elements) landing tilted on one frictionless pair at its left end, dt =
    2e-3: the largest rise of its mechanical energy over the energy it lost (inf when the
    state became non-finite)."""
    (row,) = gn22_claims.damped_landing(((beta0, beta1),))
    return row["rise"]


@pytest.mark.parametrize("beta0, beta1", [(0.5, 0.5), (0.55, 0.55)])
def test_gn22_keeps_a_landing_frame_passive(beta0, beta1):
    """Measured 2.5e-13 for both."""
    assert _landing_on_one_pair(beta0, beta1) < 1e-9


@pytest.mark.parametrize("beta0, beta1", [(0.605, 0.6), (1.0, 1.0)])
def test_gn22_energy_rise_at_a_landing_stays_bounded(beta0, beta1):
    """Away from the trapezoidal rule a closed pair's force does work (its DOF alternates by
    dt^2 a / 2 at the surface), and the step has no exact energy bound to check: measured rises
    of 0.084 and 0.031 of the energy lost, not growing."""
    assert _landing_on_one_pair(beta0, beta1) < 0.2


@pytest.mark.xfail(strict=True, reason="KNOWN DEFECT: GN22 with beta0 > beta1 (by 0.01 to 0.02 "
                   "and more) creates energy at a landing, then grows without bound")
@pytest.mark.parametrize("beta0, beta1", [(0.62, 0.6), (0.52, 0.5), (0.51, 0.5)])
def test_dissipative_gn22_keeps_a_landing_frame_passive(beta0, beta1):
    """GN22 with beta0 > beta1 >= 1/2, unconditionally stable without contact, on the landing
    above. Measured (0.62, 0.6): the closed pair's second step raises the energy x2.6 (0.122 to
    0.321 J); after the next impact, at every step the pair is pushed at the position level,
    pulled at the velocity level and released at the acceleration level, and its position
    multiplier grows x3.1 a step: 1e164 times the energy lost at the end; (0.52, 0.5) 1e270,
    (0.51, 0.5) 1e42. The cause is the frame's damping (stiffness-proportional, 5 % on the first
    mode): its stiffest mode decays at c/m dt = 246 per step, and GN22 with beta0 != beta1 moves
    such a mode 4.25, 4.9 and 2.45 times as far as its velocity in a step
    (newmark.damper_travel), a motion the placement of the pair then has to undo. Undamped,
    (0.62, 0.6) stays passive (4e-13) and (0.52, 0.5) rises by 0.03 without growing."""
    assert _landing_on_one_pair(beta0, beta1) < 1.0


def _landing_on_sixteen_pairs(beta0, beta1, damping, friction=0.3):
    """The default frame landing (16 pairs, k_f = 0.3), dt = 1e-3: as :func:`_landing_on_one_pair`."""
    (row,) = gn22_claims.damped_landing(((beta0, beta1),), dt=1e-3, pairs=16, nodes=16,
                                        friction=friction, damping=damping)
    return row["rise"]


@pytest.mark.parametrize("beta0, beta1", [(0.605, 0.6), (0.62, 0.6)])
@pytest.mark.parametrize("friction", [0.0, 0.3])
def test_dissipative_gn22_lands_an_undamped_frame_on_sixteen_pairs(beta0, beta1, friction):
    """Without the frame's damping beta0 > beta1 lands on every node: measured rises of 4.8e-12
    and 8.3e-6 (frictionless), 1.6e-5 and 3.1e-5 (k_f = 0.3) of the energy lost."""
    assert _landing_on_sixteen_pairs(beta0, beta1, 0.0, friction) < 1e-3


@pytest.mark.xfail(strict=True, raises=AssertionError,
                   reason="KNOWN DEFECT: GN22 with beta0 > beta1 on a damped frame landing")
@pytest.mark.parametrize("friction", [0.0, 0.3])
def test_dissipative_gn22_lands_a_damped_frame_on_sixteen_pairs(friction):
    """(0.605, 0.6), the setting of largest high-frequency damping for beta1 = 0.6, with the
    frame's damping (5 % on its first mode; c/m dt = 2566 at dt = 1e-3 on 15 elements, a
    damped mode moved 10.9 times its velocity's reach): the state becomes non-finite at step
    407 (with and without friction); (0.62, 0.6) at step 289. (1, 1) lands with rises of 0.52
    and 0.43."""
    assert _landing_on_sixteen_pairs(0.605, 0.6, 0.05, friction) < 1.0


@pytest.mark.parametrize("beta0, beta1, dt, pairs", [(0.51, 0.5, 1e-3, 1), (0.605, 0.6, 2e-3, 8),
                                                      (0.605, 0.6, 1e-3, 8)])
def test_dissipative_gn22_landings_below_the_warning_stay_bounded(beta0, beta1, dt, pairs):
    """The warning's line (a damped mode moved twice its velocity's reach) separates the
    landings measured: every one that grew without bound moved it 2.2 to 103 times, every one
    that stayed bounded 0.68 to 1.23 times (these three: 1.23, 1.19, 0.68; rises of 0.98, 1.6
    and 0.095 of the energy lost)."""
    (row,) = gn22_claims.damped_landing(((beta0, beta1),), dt=dt, pairs=pairs)
    assert row["travel"] < 2.0
    assert row["rise"] < 2.0


def test_damped_landing_study_rows():
    """The GN22 chapter's table: the damped mode's rate from M^-1 C, its travel, the rises."""
    import scipy.linalg as sla
    rows = gn22_claims.damped_landing(((0.5, 0.5), (0.62, 0.6)))
    scene = fl.frame_landing(8, friction=0.0)
    rate = sla.eigh(scene.model.C, scene.model.M, eigvals_only=True)[-1]
    for row in rows:
        assert row["rate_dt"] == pytest.approx(rate * 2e-3, rel=1e-10)
        assert row["travel"] == newmark.damper_travel(row["rate_dt"], row["beta0"], row["beta1"])
    assert rows[0]["rise"] < 1e-9 and rows[1]["rise"] > 1e3
    table_rows, table = gn22_claims.damped_landing_table(((8, 1, 2e-3, ((0.5, 0.5),)),))
    assert table_rows == [dict(rows[0], elements=7, pairs=1, dt=2e-3)]
    assert table.splitlines()[2].startswith("| 7 | 1 | 0.002 | 0.5 | 0.5 | 246 | 0.00805 |")


def test_gn22_warns_where_a_step_moves_a_damped_mode_beyond_its_velocity_reach():
    """The known defect above is announced where its cause is: beta0 != beta1 moving the
    model's most strongly damped mode (c/m dt = 246 for the frame at dt = 2e-3) further than
    twice its velocity's reach in a step (newmark.damper_travel: 4.25 at (0.62, 0.6)). Not
    with beta0 = beta1, nor undamped, nor at a dt small enough (1e-4: 0.45)."""
    def run(damping, beta0, beta1, dt=2e-3):
        scene = fl.frame_landing(8, friction=0.0, damping=damping)
        integrate(scene.model, scene.contacts[:1], scene.u0, scene.v0, 5 * dt, dt,
                  beta0=beta0, beta1=beta1)

    with pytest.warns(StabilityWarning, match=r"damped mode \(c/m dt = 246\) 4.25 times"):
        run(0.05, 0.62, 0.6)
    with warnings.catch_warnings():
        warnings.simplefilter("error", StabilityWarning)
        run(0.05, 0.6, 0.6)
        run(0.0, 0.62, 0.6)
        run(0.05, 0.62, 0.6, dt=1e-4)


# ---- the energy check itself -------------------------------------------------------------------

def test_energy_check_is_silent_for_a_passive_working_run():
    with warnings.catch_warnings():
        warnings.simplefilter("error", EnergyGrowthWarning)
        for method, options in (("arctan", {}), ("penalty", dict(tangent_stiffness=1e3)),
                                ("moreau-jean", {})):
            res = integrate(Model([[1.0]], [[1.0]]),
                            [Contact(tangent=[1.0], friction=F, normal_force=1.0)], [1.0], [0.0],
                            20.0, 0.01, method=method, **options)
            assert res.stats["energy_growth"] < 1e-3


def test_largest_stable_dt_scans_in_order():
    calls = []

    def case(dt):
        calls.append(dt)
        if dt > 0.35:
            raise ContactSolverError("too big")
        return True

    assert S.largest_stable_dt(case, [0.4, 0.1, 0.3, 0.2]) == 0.3
    assert calls == [0.1, 0.2, 0.3, 0.4]
    assert math.isnan(S.largest_stable_dt(lambda dt: False, [0.1, 0.2]))
    grid = S.stability_map(lambda dt, alpha: dt * alpha < 1.0, [0.1, 1.0], [1.0, 5.0], "alpha")
    assert grid.tolist() == [[True, False], [True, False]]
