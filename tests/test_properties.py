"""Property-based tests of the constraint integrator on random small systems (hypothesis).

Systems come from ``tests/strategies.py``: n = 1..6 DOFs, SPD mass, PSD stiffness and damping,
0..3 pairs (unilateral normal rows and prescribed-normal-force pairs), Coulomb friction with
static >= kinetic, smooth separable loads, belts, an admissible initial state.

Every run is checked at every saved time by :func:`check_invariants`. The runs are reproducible in
CI: ``derandomize=True`` (the examples are a fixed function of the test) and no example database.
Budget (2 cores, numba cache warm): the whole file takes about 20-30 s; the number of examples of
each test is ``max_examples`` below (``EXAMPLES``).

A :class:`vibrocontact.ContactSolverError` is not an invariant violation when the configuration is
genuinely ill-posed; the tests below say which errors they accept and why, and the one family of
errors found to be a solver bug (a single frictionless unilateral pair cycling) was an xfail test
with a deterministic reproducer in ``test_fault_cases.py`` until the kernel was fixed.
"""
from __future__ import annotations

import inspect

import numpy as np
from hypothesis import HealthCheck, Phase, given, reject, settings
from hypothesis import strategies as st

import vibrocontact as vc
from vibrocontact.methods import constraint
from vibrocontact import _kernel
from strategies import systems

EXAMPLES = 150
CI = settings(max_examples=EXAMPLES, deadline=None, derandomize=True, database=None,
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                     HealthCheck.filter_too_much])
# for xfail tests: no shrinking (a known failure must not spend the CI budget on minimising it)
CI_XFAIL = settings(CI, phases=[Phase.explicit, Phase.reuse, Phase.generate])

RTOL = 1e-9  # round-off tolerance, relative to the natural scale of each quantity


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


DEFAULT_CAP = inspect.signature(constraint.run).parameters["max_iterations"].default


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
    scale_v = 1.0 + np.abs(v).max()
    fscale = 1e-300 + np.abs(res.normal_force).max(initial=0) + np.abs(res.tangent_force).max(
        initial=0)
    tolf = RTOL * fscale
    for j, p in enumerate(contacts):
        fn, ft = res.normal_force[:, j], res.tangent_force[:, j]
        state, sign = res.state[:, j], res.slip_sign[:, j]
        closed, stick, slip = state != 0, state == 1, state == 2
        if p.normal is not None:
            pen = u @ p.normal - p.gap
            tol = RTOL * (abs(p.gap) + np.abs(p.normal).sum() * scale_u)
            if pen.max() > tol:
                out.append(f"pair {j}: penetration {pen.max():.3g} at step {np.argmax(pen)}")
            if np.any(np.abs(pen[closed]) > tol):
                out.append(f"pair {j}: closed but off the surface by {np.abs(pen[closed]).max():.3g}")
            # closed pairs do not move normally (row 0 is the given initial state: see
            # test_fault_cases.test_touching_and_separating_start_is_open)
            vn = v @ p.normal
            bad = closed[1:] & (np.abs(vn[1:]) > RTOL * np.abs(p.normal).sum() * scale_v)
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
        if np.any(law[slip] > tolf):
            out.append(f"pair {j}: sliding off the friction law by {law[slip].max():.3g}")
        moving = slip & (np.abs(vs) > tolv)
        if np.any(np.sign(vs[moving]) != sign[moving]):
            out.append(f"pair {j}: slip sign disagrees with the slip velocity")
        # friction opposes slip (where the coefficient is positive: the falling branch of (20)
        # can make it negative, which is the paper's "breakdown", not a solver fault)
        opp = moving & (kfe > 0) & (fn > tolf)
        if np.any(ft[opp] * vs[opp] > 0):
            out.append(f"pair {j}: friction does not oppose the slip")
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

@CI
@given(systems(passive=True, sparse_rows=None))
def test_passive_energy_never_increases_on_steps_without_events(system):
    """No load, no belt, gamma = 0, trapezoidal rule (beta0 = beta1 = 1/2, which conserves
    1/2 v'Mv + 1/2 u'Ku exactly in free flight): on every step where no pair changes state, the
    closed normal rows do no work, sticking rows do not move and sliding friction opposes the
    slip, so the energy cannot grow beyond round-off."""
    res = run_or_reject(system, beta0=0.5, beta1=0.5)
    E = energy(system.M, system.K, res)
    dE = np.diff(E)
    quiet = ~event_steps(res)
    tol = RTOL * E.max() + 1e-300
    assert np.all(dE[quiet] <= tol), (dE[quiet].max(), system.repro())


@CI
@given(systems(passive=True, sparse_rows=None))
def test_newmark_half_conserves_its_algorithmic_energy(system):
    """GN22 with beta0 = 1 (the default before 4ac8445; beta1 = 1/2, i.e. classical Newmark beta = 1/2, gamma = 1/2)
    conserves E + (beta0/2 - 1/4) dt^2 1/2 a'Ma in free flight, not E itself; on quiet steps of a
    passive system that quantity cannot grow beyond round-off."""
    res = run_or_reject(system, beta0=1.0)
    E = energy(system.M, system.K, res) + 0.5 * 0.25 * system.dt ** 2 * np.einsum(
        "ki,ij,kj->k", res.a, system.M, res.a)
    dE = np.diff(E)
    quiet = ~event_steps(res)
    # a step is quiet only if the acceleration-level forces did not jump either: steps next to an
    # event carry the jump of a (stick -> slip etc.) in the a'Ma term
    quiet[1:] &= quiet[:-1]
    tol = RTOL * E.max() + 1e-300
    assert np.all(dE[quiet] <= tol), (dE[quiet].max(), system.repro())


@CI
@given(systems(passive=True, sparse_rows=True, friction=False, prescribed=False))
def test_passive_energy_never_increases_frictionless(system):
    res = run_or_reject(system, beta0=0.5, beta1=0.5)
    E = energy(system.M, system.K, res)
    assert np.all(np.diff(E) <= RTOL * E.max() + 1e-300), system.repro()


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
