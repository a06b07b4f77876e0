"""Property-based tests of the constraint integrator on random systems (hypothesis).

Systems come from ``tests/strategies.py``:

* ``systems``: n = 1..6 DOFs, SPD mass, PSD stiffness and damping, 0..3 pairs (unilateral normal
  rows and prescribed-normal-force pairs), Coulomb friction with static >= kinetic, smooth
  separable loads, belts, an admissible initial state;
* ``awkward_systems``: passive systems with wedges, channels, fans of redundant walls, grazing
  starts, ``k_s > k_f``, prescribed-force pairs and up to 16 pairs (the tests marked ``slow``).

Every run is checked at every saved time: :func:`check_invariants` for the contact laws, the
energy balance at every step (state changes included; see the block "energy of passive
systems"). The number of examples, derandomisation and the example database come from the
hypothesis profile chosen by ``VIBROCONTACT_HYPOTHESIS_PROFILE`` (``tests/conftest.py``). The
issue's reproducers are explicit ``@example`` cases, so they run under every profile.

A :class:`vibrocontact.ContactSolverError` is not an invariant violation when the configuration is
genuinely ill-posed (random loads and belts, the tests on ``systems``); on passive awkward systems
every step has a physical solution, so there an error fails the test.
"""
from __future__ import annotations

import inspect
import json

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, example, given, reject, settings
from hypothesis import strategies as st

import vibrocontact as vc
from vibrocontact.methods import constraint
from vibrocontact import _kernel
# Properties that the current solver does not yet meet are marked xfail (not strict: a
# fix shows as XPASS); their counterexamples are printed by hypothesis when they run.
KNOWN_DEFECT = ("not an order test on every drawn system: with the envelope over the events' "
                "places in their steps, a rise can still appear only at the finer dt (0 at dt/2, "
                "2e-9 of the scale at dt/8: a state change the coarser step steps over); the "
                "order is shown where it is defined by test_the_energy_rise_at_a_friction_state"
                "_change_is_second_order and test_the_envelope_of_a_frictional_rise_is_second_"
                "order: see CHANGELOG, 'Known defects'")

from strategies import (REGRESSION_FILE, System, awkward_systems,
                        breakdown_between_walls_reproducer,
                        channel_reproducer, frictional_fan_reproducer,
                        redundant_walls_reproducer, regression_system, systems,
                        thin_wedge_apex_reproducer, wedge_reproducer)

HEALTH = [HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.filter_too_much]
# the number of examples, derandomisation and the example database come from the hypothesis
# profile (tests/conftest.py, VIBROCONTACT_HYPOTHESIS_PROFILE); only the deadline is set here
CI = settings(deadline=None, suppress_health_check=HEALTH)
# for xfail tests: no shrinking (a known failure must not spend the CI budget on minimising it)
CI_XFAIL = settings(CI, phases=[Phase.explicit, Phase.reuse, Phase.generate])

RTOL = 1e-9  # round-off tolerance, relative to the natural scale of each quantity
# contact_lcp.solve_contact's fall-back where Lemke ends on a ray: W + 1e-10 max(W_jj) I
LCP_COMPLIANCE = 1e-10


def energy(M, K, res):
    return (0.5 * np.einsum("ki,ij,kj->k", res.v, M, res.v)
            + 0.5 * np.einsum("ki,ij,kj->k", res.u, K, res.u))


def event_steps(res) -> np.ndarray:
    """Boolean per step k -> k+1: some pair changed its open/stick/slip state or slip sign."""
    if res.state.shape[1] == 0:
        return np.zeros(res.t.size - 1, bool)
    st_change = np.any(res.state[1:] != res.state[:-1], axis=1)
    sg_change = np.any((res.state[1:] == 2) & (res.slip_sign[1:] != res.slip_sign[:-1]), axis=1)
    return st_change | sg_change


DEFAULT_CAP = inspect.signature(constraint.setup).parameters["max_iterations"].default


def check_invariants(system, res, max_iterations=DEFAULT_CAP) -> list[str]:
    """All the per-step contact laws; returns the list of violations (empty when all hold)."""
    out = []
    contacts = system.contacts()
    u, v = res.u, res.v
    for name in ("u", "v", "a", "normal_force", "tangent_force", "normal_impulse",
                 "tangent_impulse"):
        if not np.all(np.isfinite(getattr(res, name))):
            out.append(f"non-finite {name}")
    if out:
        return out
    scale_u = 1.0 + np.abs(u).max()
    # a velocity is v^- plus M^-1 times the step's impulses: its round-off is relative to the
    # largest of those terms (law (20)'s breakdown can make them far larger than v itself)
    impulses = (np.abs(res.normal_impulse).max(initial=0)
                + np.abs(res.tangent_impulse).max(initial=0))
    rows = [np.abs(r).sum() for p in contacts for r in (p.normal, p.tangent) if r is not None]
    minv = np.abs(np.linalg.inv(system.M)).max()
    scale_v = 1.0 + np.abs(v).max() + minv * impulses * max(rows, default=0.0)
    # a position is the free step's minus dt^2-sized responses to the forces that place the
    # pairs (lambda0): where those forces are far above the loads (a jammed frictional wedge
    # squeezes its walls by 2e10), its round-off is relative to those terms, step by step;
    # and where Lemke's method falls back on the compliant W + 1e-10 max(W_jj) I (nearly
    # dependent rows), the rows move by 1e-10 of those terms
    lam0 = getattr(res, "lambda0", None)
    placing = (np.zeros(u.shape[0]) if lam0 is None or lam0.size == 0
               else system.dt ** 2 * minv * np.abs(lam0).sum(axis=(1, 2))
               * max(rows, default=0.0))
    # the steps that leave pairs beyond their surfaces by design, each counted in stats (the
    # impulse level alone, where the position-level LCP had no answer or one that raised the
    # energy; the position level placed at mid-step, a self-locking wedge hit at speed) leave a
    # penetration of at most the step's motion, as in Moreau-Jean; the projection after them
    # removes it as far as the energy allows, so from there it may only shrink
    overshoots = set()
    budget = (res.stats.get("impulse_only_steps", 0)
              + res.stats.get("lcp_mid_step_placements", 0))
    speed = np.abs(v).max(axis=1)
    motion = system.dt * (speed + np.concatenate(([0.0], speed[:-1])))
    # forces relative to their own size, and to a millionth of the momentum over a step (the
    # LCPs leave forces of 1e-43 on pairs of a structure that coasts at 0.8: zero)
    fscale = (1e-300 + np.abs(res.normal_force).max(initial=0)
              + np.abs(res.tangent_force).max(initial=0)
              + 1e-6 * np.abs(system.M).max() * np.abs(v).max() / system.dt)
    tolf = RTOL * fscale
    unresolved = set()  # steps whose sliding friction is off the law but inside the cone
    for j, p in enumerate(contacts):
        fn, ft = res.normal_force[:, j], res.tangent_force[:, j]
        state, sign = res.state[:, j], res.slip_sign[:, j]
        closed, stick, slip = state != 0, state == 1, state == 2
        if p.normal is not None:
            pen = u @ p.normal - p.gap
            nsum = np.abs(p.normal).sum()
            size = abs(p.gap) + nsum * scale_u
            tol = RTOL * size + LCP_COMPLIANCE * nsum * placing
            # a step keeps a penetration it starts with (placing the pair back would add
            # energy): one within the round-off, or the bound of a counted step above, of an
            # earlier step may stay, not grow
            allowed = tol.copy()
            for k in range(1, pen.size):
                carried = min(pen[k - 1], allowed[k - 1])
                allowed[k] = max(tol[k], carried + 1e-12 * size)
                if budget and allowed[k] < pen[k] <= allowed[k] + nsum * motion[k]:
                    allowed[k] = pen[k]
                    overshoots.add(k)
            if np.any(pen > allowed):
                k = int(np.argmax(pen - allowed))
                out.append(f"pair {j}: penetration {pen[k]:.3g} at step {k}")
            clear = closed & (-pen > tol)
            if budget:
                # ... and a pair such a step closes may end clear of its surface by as much
                within = clear & (-pen <= tol + nsum * motion)
                overshoots.update(np.nonzero(within)[0].tolist())
                clear &= ~within
            off = (closed & (pen > allowed)) | clear
            if np.any(off):
                k = int(np.argmax(np.where(off, np.abs(pen), -np.inf)))
                out.append(f"pair {j}: closed but off the surface by {abs(pen[k]):.3g} (step {k})")
            # closed pairs do not move normally (row 0 is the given initial state: see
            # test_fault_cases.test_touching_and_separating_start_is_open)
            vn = v @ p.normal
            bad = closed[1:] & (np.abs(vn[1:]) > RTOL * nsum * scale_v)
            if np.any(bad):
                out.append(f"pair {j}: closed with normal velocity {np.abs(vn[1:][bad]).max():.3g}")
            if np.any(np.abs(fn[~closed]) > tolf):
                out.append(f"pair {j}: open with a normal force")
        else:
            assert np.allclose(fn[closed], p.normal_force_on(res.t)[closed], rtol=1e-12, atol=0)
        if fn.min() < -tolf:
            out.append(f"pair {j}: negative normal force {fn.min():.3g}")
        if np.any(np.abs(ft[~closed]) > tolf):
            out.append(f"pair {j}: open with a tangential force {np.abs(ft[~closed]).max():.3g}")
        if p.friction == 0.0 or p.tangent is None:
            if np.any(np.abs(ft) > tolf):
                out.append(f"pair {j}: frictionless with a tangential force")
            continue
        if np.any(np.abs(ft[stick]) > p.static_friction * fn[stick] + tolf):
            out.append(f"pair {j}: sticking outside the static cone")
        vs = v @ p.tangent - p.surface_velocity
        tolv = RTOL * (abs(p.surface_velocity) + np.abs(p.tangent).sum() * scale_v)
        if np.any(np.abs(vs[stick]) > tolv):
            k = np.nonzero(stick & (np.abs(vs) > tolv))[0]
            out.append(f"pair {j}: sticking but slipping at {np.abs(vs[k]).max():.3g} (steps {k[:5]})")
        # sliding: F_T = -s k_f(v) F_N, k_f(v) with the continuous part (20) when gamma > 0
        kfe = np.array([_kernel.sliding_coefficient(p.friction, p.friction_gamma,
                                                    *p.friction_curve, x) for x in vs])
        law = np.abs(ft + sign * kfe * fn)
        off_law = slip & (law > tolf)
        # where no state is Coulomb-consistent at the acceleration level (a Painleve-type
        # step, counted in stats), the forces are the position level's, inside the cone
        in_cone = np.abs(ft) <= max(p.static_friction, p.friction) * fn + tolf
        unresolved.update(np.nonzero(off_law & in_cone)[0].tolist())
        if np.any(off_law & ~in_cone):
            out.append(f"pair {j}: sliding off the friction law by {law[off_law].max():.3g}")
        moving = slip & (np.abs(vs) > tolv)
        if np.any(np.sign(vs[moving]) != sign[moving]):
            out.append(f"pair {j}: slip sign disagrees with the slip velocity")
        # friction opposes slip (where the coefficient is positive: the falling branch of (20)
        # can make it negative, which is the paper's "breakdown", not a solver fault); inside
        # the cone at a Painleve-type step it is the position level's force, off the law and
        # counted with it above
        opp = moving & (kfe > 0) & (fn > tolf) & (ft * vs > 0)
        unresolved.update(np.nonzero(opp & in_cone)[0].tolist())
        if np.any(opp & ~in_cone):
            out.append(f"pair {j}: friction does not oppose the slip")
    if len(overshoots) > budget:
        out.append(f"pairs placed inside their surfaces at {len(overshoots)} steps, {budget} "
                   "steps on the impulse level alone or placed at mid-step")
    if len(unresolved) > res.stats.get("impulse_level_resolutions", 0):
        out.append(f"sliding off the friction law (inside the cone) at {len(unresolved)} steps, "
                   f"{res.stats.get('impulse_level_resolutions', 0)} impulse-level resolutions")
    if res.iterations.max(initial=0) > max_iterations:
        out.append(f"active-set iterations {res.iterations.max()} > cap {max_iterations}")
    return out


def run_or_reject(system, **options):
    """Integrate; a ContactSolverError must name its cause (step, time) and the example is set
    aside (error families are judged by the dedicated tests below)."""
    try:
        return system.run(**options)
    except vc.ContactSolverError as err:
        msg = str(err)
        assert "step" in msg and "t =" in msg, msg
        reject()
    except FloatingPointError as err:
        # only the falling branch of (20) may run away (the paper's breakdown), and it is named
        msg = str(err)
        assert any(p.friction_gamma > 0 for p in system.pairs), msg
        assert "step" in msg and "breakdown" in msg, msg
        reject()


# ---- the contact laws at every step ---------------------------------------------------------

@CI
@given(systems(sparse_rows=True))
def test_contact_laws_local_contacts(system):
    """Pairs on distinct DOFs (well-posed), loads, belts, prescribed F_N(t)."""
    res = run_or_reject(system)
    assert check_invariants(system, res) == [], system.repro()


@CI
@given(systems(sparse_rows=False, max_n=4))
def test_contact_laws_dense_rows(system):
    """Random dense (coupled, possibly oblique) rows."""
    res = run_or_reject(system)
    assert check_invariants(system, res) == [], system.repro()


@CI
@example(breakdown_between_walls_reproducer())
@given(systems(sparse_rows=True, gamma=True))
def test_contact_laws_with_the_continuous_friction_part(system):
    res = run_or_reject(system)
    assert check_invariants(system, res) == [], system.repro()


@CI
@given(systems(sparse_rows=True), st.sampled_from([(0.5, 0.5), (1.2, 0.6)]))
def test_contact_laws_other_newmark_parameters(system, betas):
    res = run_or_reject(system, beta0=betas[0], beta1=betas[1])
    assert check_invariants(system, res) == [], system.repro()


# ---- energy of passive systems ----------------------------------------------------------------
#
# The energy balance checked at EVERY step. For a passive system (no belt, no continuous friction
# part, at most a constant load f) the trapezoidal rule (beta0 = beta1 = 1/2) conserves
#     E = 1/2 v'Mv + 1/2 u'Ku - f.(u - u0)
# exactly in free flight; damping, plastic impacts and friction can only remove energy, and the
# closed normal rows do no work. So:
#   * frictionless: no step may raise E by more than ENERGY_RTOL of the run's energy scale;
#   * with friction: the same at every step where no pair changes state; at a state change the
#     discrete friction impulse may do a little positive work, which must be a discretisation
#     error: second order (test_frictional_energy_rise_is_second_order).
# The scale is S = max over the run of 1/2 |v|'|M||v| + 1/2 |u|'|K||u| + |f|.|u - u0| (the size of
# the terms E is summed from; S >= |E|). Round-off: the steps solve with matrices of condition
# number below ~1e2 here, so v and u carry relative errors ~1e-14 and E ~ 1e-13 of S: 1e-12 is
# one decade above it. The absolute floor: positions are only known to round-off at the run's
# length scale L = 1 + max|u0| + max|gap| (a body at rest against a wall moves by ~eps L per step
# in floating point), so the load's and the springs' potentials carry an absolute round-off of
# ~eps (|f| L + |K| L^2); S is taken at least |f| L + |K| L^2 (ENERGY_FLOOR guards the all-zero
# case). The contact forces do no work in exact arithmetic (a closed pair's row stays on its
# surface, a plastic impact leaves no normal velocity), but in floating point each closed pair's
# term is its force times a round-off of its row: S is taken at least the largest
# sum_j |F_N,j| (|n_j|.|u| + |gap_j|) + |S_N,j| |n_j|.|v| over the run. It matters in a thin
# wedge or channel, where nearly antiparallel walls hold the structure with forces ~1/angle times
# the load (a wedge's mechanical advantage): 2000 against a load of 2 in the regression example
# below, whose steps then change E by 4e-11 = 1e-11 of the energy scale and 4e-14 of this one.
# Such forces also carry the round-off of the motion they cancel: a step's new state is a sum of
# terms of size F dt^2 / m that cancel, so a force F moves E by up to ~eps (F dt |n|)^2 / m in a
# step (m the smallest mass on M's diagonal, |n| the largest row entry): S is taken at least
# (max F_N dt |n|)^2 / m, the floor the package's own energy check uses
# (vibrocontact.energy.contact_round_off). In a well-posed contact F dt^2 / m is about the
# step's motion and this term is no larger than the others; at a thin wedge's apex, forces 1e6
# times the load hold the structure at rest, E is zero, and this term is all that is left.
ENERGY_RTOL = 1e-12
ENERGY_FLOOR = 1e-300


def energy_balance(system, res):
    """``(E, S)``: the energy minus the work of the constant load at each saved time, and the
    run's energy scale (see above)."""
    f = system.constant_load
    M, K = system.M, system.K
    du = res.u - system.u0
    E = (0.5 * np.einsum("ki,ij,kj->k", res.v, M, res.v)
         + 0.5 * np.einsum("ki,ij,kj->k", res.u, K, res.u) - du @ f)
    av, au = np.abs(res.v), np.abs(res.u)
    S = (0.5 * np.einsum("ki,ij,kj->k", av, np.abs(M), av)
         + 0.5 * np.einsum("ki,ij,kj->k", au, np.abs(K), au) + np.abs(du) @ np.abs(f))
    gaps = [abs(p.gap) for p in system.pairs if p.normal is not None]
    L = 1.0 + np.abs(system.u0).max(initial=0.0) + max(gaps, default=0.0)
    floor = np.abs(f).sum() * L + np.abs(K).max(initial=0.0) * L * L
    contact = np.zeros(res.t.size)
    cancel = 0.0
    for j, p in enumerate(system.pairs):
        if p.normal is not None:
            n = np.abs(p.normal)
            contact += (np.abs(res.normal_force[:, j]) * (au @ n + abs(p.gap))
                        + np.abs(res.normal_impulse[:, j]) * (av @ n))
            impulse = np.abs(res.normal_force[:, j]).max(initial=0.0) * system.dt * n.max()
            cancel = max(cancel, impulse * impulse / np.diag(M).min())
    return E, max(float(S.max(initial=0.0)), float(contact.max(initial=0.0)), floor, cancel)


def energy_rises(system, res):
    """Per step: the rise of the energy balance (positive part) relative to the run's scale, and
    whether a pair changed state in that step."""
    E, S = energy_balance(system, res)
    return np.clip(np.diff(E), 0.0, None) / (S + ENERGY_FLOOR), event_steps(res)


def run_passive(system, **options):
    """Integrate a passive awkward system: a solver error is a failure here (every step of a
    passive system with an admissible start has a physical solution)."""
    return system.run(beta0=0.5, beta1=0.5, **options)


@pytest.mark.slow
@settings(deadline=None, suppress_health_check=HEALTH)
@example(wedge_reproducer(0.01))
@example(redundant_walls_reproducer())
@example(thin_wedge_apex_reproducer())
@example(regression_system("thin_channel_projected_to_apex"))
@example(regression_system("redundant_slab_lemke_ray"))
@example(regression_system("wedge_squeeze_round_off"))
@given(awkward_systems(friction=False, prescribed=False))
def test_passive_frictionless_energy_never_rises_at_any_step(system):
    """Wedges, channels, fans of redundant walls, grazing starts, up to 16 pairs, every step."""
    res = run_passive(system)
    rise, _ = energy_rises(system, res)
    k = int(np.argmax(rise)) if rise.size else 0
    assert rise.max(initial=0.0) <= ENERGY_RTOL, (k, rise.max(initial=0.0), system.repro())


@pytest.mark.slow
@settings(deadline=None, suppress_health_check=HEALTH)
@example(channel_reproducer(nsteps=200))
@example(frictional_fan_reproducer())
@given(awkward_systems(friction=True))
def test_passive_frictional_energy_never_rises_without_a_state_change(system):
    """With friction (k_s > k_f, prescribed-force pairs), every step: where no pair changes
    state the energy balance cannot rise beyond round-off; where one does, a rise is bounded by
    the order test below and, here, by 1 % of the scale at these coarse steps."""
    res = run_passive(system)
    rise, events = energy_rises(system, res)
    quiet = rise[~events].max(initial=0.0)
    assert quiet <= ENERGY_RTOL, (quiet, system.repro())
    assert rise.max(initial=0.0) <= 1e-2, (int(np.argmax(rise)), rise.max(), system.repro())


def rerun(system, dt):
    """The same system over the same time span with step ``dt``."""
    return System(system.M, system.K, system.C, system.load_vectors, system.load_functions,
                  system.pairs, system.u0, system.v0, dt, int(round(system.t_end / dt)))


def envelope_rise(system, dt, places=8):
    """The largest one-step rise of the energy balance over runs at ``dt (1 + j / places)``,
    ``j < places``: an event's place inside its step goes once round the step."""
    return max(energy_rises(system, run_passive(rerun(system, dt * (1 + j / places))))[0]
               .max(initial=0.0) for j in range(places))


@pytest.mark.slow
@settings(deadline=None, suppress_health_check=HEALTH)
@example(channel_reproducer(nsteps=100))
@example(regression_system("prescribed_pair_stop_ks_3kf"))
@given(awkward_systems(friction=True, dts=(0.01, 0.02, 0.05), nsteps=(20, 60)))
@pytest.mark.xfail(reason=KNOWN_DEFECT, strict=False)
def test_frictional_energy_rise_is_second_order(system):
    """The largest one-step rise of the energy balance over the events' places inside their
    steps (:func:`envelope_rise`, four places), at dt/2 and dt/8 over the same span: one run
    per dt is no measure of order, as an event moves inside its step when dt halves (the
    counterexample of the next test). Bound: envelope(dt/8) <= envelope(dt/2)/8 + ENERGY_RTOL,
    an observed order of at least 1.5 over two halvings (second order shrinks it 16x). The
    drawn dt itself is left out: it is often not yet asymptotic (a block on a load that stops in
    the second step of dt = 0.01: envelopes of 2.3e-5, 1.4e-5, 3.4e-6, 8.9e-7 from dt to dt/8).
    Rises at round-off pass trivially."""
    envelope = [envelope_rise(system, dt, places=4) for dt in (system.dt / 2, system.dt / 8)]
    assert envelope[1] <= envelope[0] / 8 + ENERGY_RTOL, (envelope, system.repro())


def test_the_envelope_of_a_frictional_rise_is_second_order():
    """The slow profile's counterexample of the single-run bound above: a prescribed-force pair
    with k_s = 3 k_f stops and breaks away. The rise of one run at dt, dt/2, dt/4 went 5.3e-8,
    9.6e-8, 1.7e-8 of the scale (the events move inside their steps); the envelope over their
    place in the step shrinks at an observed order of 1.90 over four halvings (ratios 3.1, 3.1,
    5.6, 3.1)."""
    system = regression_system("prescribed_pair_stop_ks_3kf")
    levels = system.dt / 2.0 ** np.arange(5)
    envelope = np.array([envelope_rise(system, dt) for dt in levels])
    assert envelope.min() > 1e3 * ENERGY_RTOL  # a discretisation error, not round-off
    order = np.polyfit(np.log(levels), np.log(envelope), 1)[0]
    assert order >= 1.7, (order, envelope)


@CI
@given(systems(passive=True, sparse_rows=True, friction=False, prescribed=False))
def test_passive_energy_never_increases_frictionless(system):
    res = run_or_reject(system, beta0=0.5, beta1=0.5)
    E = energy(system.M, system.K, res)
    assert np.all(np.diff(E) <= RTOL * E.max() + 1e-300), system.repro()


# ---- the contact laws where solvers break -------------------------------------------------------

@pytest.mark.slow
@settings(deadline=None, suppress_health_check=HEALTH)
@example(wedge_reproducer(0.01))
@example(channel_reproducer(nsteps=200))
@example(redundant_walls_reproducer())
@example(frictional_fan_reproducer())
@example(regression_system("jammed_wedge_forces_1e11"))
@example(regression_system("static_cone_slip_at_acceleration_level"))
@example(regression_system("painleve_steps_inside_the_cone"))
@example(regression_system("projection_leaves_a_closed_pair"))
@example(regression_system("thin_wedge_apex_held_by_large_forces"))
@example(regression_system("thin_wedge_apex_hit_head_on"))
@example(regression_system("thin_wedge_apex_hit_head_on_redundant_walls"))
@example(regression_system("two_thin_wedges_impulse_step_left_inside"))
@example(regression_system("self_locking_channel_squeezed_2e10"))
@example(regression_system("compliant_fallback_left_walls_inside"))
@example(regression_system("fan_through_a_zero_width_channel"))
@example(regression_system("impulse_step_penetration_projected_in_steps"))
@example(regression_system("fan_of_walls_left_1e-5_inside_for_a_step"))
@example(regression_system("open_pair_keeps_a_force_of_2e6"))
@example(regression_system("open_pair_keeps_a_force_of_0.67"))
@given(awkward_systems())
def test_contact_laws_awkward_configurations(system):
    """Wedges, channels, fans, grazing, k_s > k_f, prescribed-force pairs, up to 16 pairs: every
    run ends without a solver error and obeys the contact laws at every step."""
    res = run_passive(system)
    assert check_invariants(system, res) == [], system.repro()


# the counterexamples the slow profile found, in the ordinary suite too (what each broke: its
# "found" text in regression_systems.json)
APEXES = ("thin_wedge_apex_held_by_large_forces", "thin_wedge_apex_hit_head_on",
          "thin_wedge_apex_hit_head_on_redundant_walls")
# counterexamples the solver does not yet meet are strict xfails, so that a fix shows (their
# "found" texts; CHANGELOG, "Known defects")
KNOWN_DEFECT_MARK = pytest.mark.xfail(strict=True,
                                      reason="known defects of many interacting pairs")
KNOWN_ENERGY_DEFECTS = ("frictionless_energy_rise_3e-12_at_an_impact",)
ENERGY_REGRESSIONS = ("thin_channel_projected_to_apex", "redundant_slab_lemke_ray",
                      "wedge_squeeze_round_off") + APEXES
LAW_REGRESSIONS = ("jammed_wedge_forces_1e11", "static_cone_slip_at_acceleration_level",
                   "painleve_steps_inside_the_cone", "projection_leaves_a_closed_pair",
                   "redundant_slab_lemke_ray", "wedge_squeeze_round_off",
                   "thin_channel_projected_to_apex", "prescribed_pair_stop_ks_3kf",
                   "two_thin_wedges_impulse_step_left_inside",
                   "self_locking_channel_squeezed_2e10", "compliant_fallback_left_walls_inside",
                   "fan_through_a_zero_width_channel",
                   "impulse_step_penetration_projected_in_steps",
                   "fan_of_walls_left_1e-5_inside_for_a_step", "open_pair_keeps_a_force_of_2e6",
                   "open_pair_keeps_a_force_of_0.67", "channel_squeeze_sticks_while_slipping",
                   "penetration_of_1e-3_late_in_a_run",
                   "stuck_pair_slips_at_4e-6_after_a_painleve_step",
                   "sixteen_pairs_walls_left_3e-5_inside",
                   "sixteen_pairs_stuck_pair_slips_at_0.056") + APEXES


@pytest.mark.parametrize("name", ENERGY_REGRESSIONS + tuple(
    pytest.param(name, marks=KNOWN_DEFECT_MARK) for name in KNOWN_ENERGY_DEFECTS))
def test_frictionless_regressions_create_no_energy(name):
    system = regression_system(name)
    rise, _ = energy_rises(system, run_passive(system))
    assert rise.max(initial=0.0) <= ENERGY_RTOL


def test_a_projection_does_not_carry_the_structure_to_a_wedges_apex():
    """Between walls 4e-7 apart that are nearly antiparallel, the structure penetrated by 1e-4
    and the projection onto the penetrating pairs' surfaces moved it by 0.43 (where those
    surfaces meet); no step may now move it further than its motion over the step allows."""
    system = regression_system("thin_channel_projected_to_apex")
    res = run_passive(system)
    dt = system.dt
    reach = (dt * (np.abs(res.v[1:]) + np.abs(res.v[:-1]))
             + dt * dt * (np.abs(res.a[1:]) + np.abs(res.a[:-1])))
    assert np.all(np.abs(np.diff(res.u, axis=0)) <= 1.5 * reach + 1e-12)


# counterexamples of the awkward contact-law property that the solver does not yet meet
KNOWN_LAW_DEFECTS = ("transient_squeeze_of_1e7_leaves_walls_inside",
                     "channel_squeeze_of_5e4_leaves_walls_1e-5_inside",
                     "channel_1e-9_wide_wall_left_7e-9_inside",
                     "channel_squeezed_3e4_a_step_lets_the_structure_through")


@pytest.mark.parametrize("name", LAW_REGRESSIONS + tuple(
    pytest.param(name, marks=KNOWN_DEFECT_MARK) for name in KNOWN_LAW_DEFECTS))
def test_regressions_obey_the_contact_laws(name):
    system = regression_system(name)
    assert check_invariants(system, run_passive(system)) == []


def test_the_check_counts_the_steps_that_may_leave_a_pair_inside():
    """The check's allowance for steps that leave pairs inside by design is a count: with the
    run's own stats (none such steps) a pair pushed 1e-6 inside fails; counted once it passes
    within the step's motion, not beyond it; and a second step inside fails again."""
    system = wedge_reproducer(0.01)
    res = run_passive(system)
    assert check_invariants(system, res) == []
    closed = np.nonzero(res.state[:, 0] != 0)[0]
    k = int(closed[len(closed) // 2])
    inward = system.pairs[0].normal / (system.pairs[0].normal @ system.pairs[0].normal)
    motion = system.dt * 2 * np.abs(res.v[k - 1:k + 1]).max()
    res.u[k] += 1e-6 * inward
    assert any("penetration" in m for m in check_invariants(system, res))
    res.stats["impulse_only_steps"] = 1
    assert check_invariants(system, res) == []
    res.u[k + 2] += 1e-6 * inward
    assert any("at 2 steps" in m for m in check_invariants(system, res))
    res.u[k + 2] -= 1e-6 * inward
    res.u[k] += 2 * motion * np.abs(system.pairs[0].normal).sum() * inward
    assert any("penetration" in m for m in check_invariants(system, res))


def test_every_stored_counterexample_is_run():
    """Each system of regression_systems.json is a regression or a known defect of a test."""
    used = set(ENERGY_REGRESSIONS + LAW_REGRESSIONS + KNOWN_ENERGY_DEFECTS + KNOWN_LAW_DEFECTS)
    assert set(json.loads(REGRESSION_FILE.read_text())) <= used


def test_a_thin_wedges_apex_holds_the_structure_without_penetration():
    """Walls 1e-6 rad apart hold a load of 0.007 at their apex with forces of 7000. The energy
    balance of the LCP's answer carries the round-off of those forces (2e-13, where the energies
    are 1e-16); an energy check that refused it let the step fall back to the impulse level,
    which left both walls penetrated by 4.4e-7. The structure stays at the apex."""
    system = regression_system("thin_wedge_apex_held_by_large_forces")
    res = run_passive(system)
    assert check_invariants(system, res) == []
    assert res.stats["impulse_only_steps"] == 0
    assert np.abs(res.u).max() < 1e-8  # held: the round-off of the forces' balance moves it
    rise, _ = energy_rises(system, res)
    assert rise.max(initial=0.0) <= ENERGY_RTOL


@pytest.mark.parametrize("name", ["thin_wedge_apex_hit_head_on",
                                  "thin_wedge_apex_hit_head_on_redundant_walls"])
def test_a_structure_moving_into_a_thin_wedges_apex_is_stopped_there(name):
    """Walls 1e-6 rad apart, the structure at their apex moving into it at 0.021: a plastic
    impact must stop it, with forces of 1.7e7. The position level's block (pivot 1e-12 of W's
    10) was taken as singular and Lemke's regularised retry (W + 1e-9 I) gave forces of 8400,
    and the velocity level zeroed the row velocity left of the impulses' terms (2e-8 of 4e5) as
    round-off: the structure passed through the apex. Stopped now, to the round-off of those
    forces through walls 1e-6 rad apart (measured: 1.3e-3 of its speed is left). With one wall
    three times over the block of the walls is singular: a dependent column of a consistent
    block now gets a zero unknown, where the direct solve gave the block to Lemke."""
    system = regression_system(name)
    res = run_passive(system)
    assert check_invariants(system, res) == []
    assert np.abs(res.v[1:]).max() < 1e-2 * np.abs(system.v0).max()
    rise, _ = energy_rises(system, res)
    assert rise.max(initial=0.0) <= ENERGY_RTOL


# ---- the active-set loop ------------------------------------------------------------------------

@CI
@given(systems(sparse_rows=True), st.integers(1, 50))
def test_iterations_within_the_cap(system, cap):
    """With any cap the loop either converges within it or raises a clear error naming the cap."""
    try:
        res = system.run(max_iterations=cap)
    except vc.ContactSolverError as err:
        msg = str(err)
        assert "step" in msg and ("cycled" in msg or f"max_iterations = {cap}" in msg
                                  or "singular" in msg), msg
        return
    assert res.iterations.max(initial=0) <= cap
    assert res.iterations[1:].min(initial=1) >= 1 if len(system.pairs) else True
    assert res.stats["active_set_iterations"] == res.iterations.sum()


@CI
@given(systems(sparse_rows=True, friction=False, prescribed=False, max_pairs=1))
def test_one_frictionless_pair_never_fails(system):
    """One frictionless unilateral pair is always a well-posed LCP (scalar Delassus > 0): the
    solver must never raise. (The 150 CI examples miss the narrow band of approach speeds where
    it does: test_fault_cases.test_frictionless_pull_away_impact_does_not_cycle.)"""
    system.run()
