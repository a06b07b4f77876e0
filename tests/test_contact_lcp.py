"""Lemke's method and the step's contact LCP (vibrocontact.contact_lcp) on their own.

Against brute-force enumeration of every complementary basis of small LCPs, on random
contact problems (complementarity and feasibility to 1e-10, Coulomb's cone), and on degenerate
ones: dependent rows, a singular normal Delassus block, 64 and 128 pairs.
"""
import itertools

import numpy as np
import pytest

from vibrocontact import contact_lcp as L


def lemke(M, q, warm=None):
    m = q.size
    T = np.zeros((m, 2 * m + 1))
    z = np.zeros(m)
    warm = np.zeros(m, np.int64) if warm is None else np.asarray(warm, np.int64)
    status, piv = L.lemke(np.ascontiguousarray(M, float), np.asarray(q, float), m, warm, z, T,
                          np.zeros(m), np.zeros(m, np.int64), np.zeros(m, np.int64), 50 * m + 50)
    return status, piv, z


def brute_force(M, q):
    """Every solution of the LCP found by enumerating the complementary bases (m <= 10)."""
    m = q.size
    sols = []
    for basic in itertools.product([False, True], repeat=m):
        idx = np.nonzero(basic)[0]
        z = np.zeros(m)
        if idx.size:
            sub = M[np.ix_(idx, idx)]
            if abs(np.linalg.det(sub)) < 1e-12:
                continue
            z[idx] = np.linalg.solve(sub, -q[idx])
        w = M @ z + q
        if z.min() >= -1e-9 and w.min() >= -1e-9:
            sols.append(z)
    return sols


def check_lcp(M, q, z, tol=1e-10):
    w = M @ z + q
    scale = 1.0 + np.abs(q).max() + np.abs(M).max() * np.abs(z).max()
    assert z.min() >= -tol * scale
    assert w.min() >= -tol * scale
    assert np.abs(w * z).max() <= tol * scale * (1.0 + np.abs(z).max())


def random_contact(rng, c, n=None, friction=True, scale=1.0, rank_deficient=False):
    n = n or 2 * c
    rows = rng.normal(size=(2 * c, n))
    if rank_deficient:
        rows[2] = rows[0]  # two pairs with the same normal row
    A = rng.normal(size=(n, n))
    Minv = np.linalg.inv(A @ A.T + 0.1 * np.eye(n))
    W = scale * rows @ Minv @ rows.T
    y0 = rng.normal(size=2 * c)
    coef = rng.uniform(0.0, 1.0, c) if friction else np.zeros(c)
    return W, y0, coef


def contact(W, y0, nmode, tmode, coef, gn=None, sgn=None, guess=None):
    c = nmode.size
    g = np.zeros(2 * c)
    st, sg = np.zeros(c, np.int64), np.ones(c)
    gn = np.zeros(c) if gn is None else gn
    sgn = np.ones(c) if sgn is None else sgn
    st_g, sg_g = (np.zeros(c, np.int64), np.ones(c)) if guess is None else guess
    status, piv = L.solve_contact(np.ascontiguousarray(W), y0, nmode, tmode, coef, gn, sgn,
                                  st_g, sg_g, g, st, sg, *L.workspace(c), 100 * c + 100)
    return status, piv, g, st, sg


def check_contact(W, y0, nmode, tmode, coef, g, gn=None, tol=1e-10):
    y = y0 - W @ g
    scale = 1.0 + np.abs(y0).max() + np.abs(W).max() * np.abs(g).max()
    for j in range(nmode.size):
        gn_j, gt, yn, yt = g[2 * j], g[2 * j + 1], y[2 * j], y[2 * j + 1]
        if nmode[j] == L.N_UNILATERAL:
            assert gn_j >= -tol * scale and yn <= tol * scale
            assert abs(gn_j * yn) <= tol * scale * (1 + abs(gn_j))
        elif nmode[j] == L.N_KNOWN:
            assert gn_j == gn[j]
        else:
            assert gn_j == 0.0
        if tmode[j] == L.T_CONE:
            assert abs(gt) <= coef[j] * gn_j + tol * scale  # inside the cone
            if abs(yt) > 1e-8 * scale:  # slipping: on the cone, opposing the slip
                assert gt * np.sign(yt) == pytest.approx(coef[j] * gn_j, abs=tol * scale)
        elif tmode[j] == L.T_NONE:
            assert gt == 0.0


def test_lemke_matches_brute_force_on_p_matrices():
    """A P-matrix LCP has exactly one solution: Lemke finds that one."""
    rng = np.random.default_rng(1)
    for trial in range(200):
        m = rng.integers(1, 8)
        A = rng.normal(size=(m, m))
        M = A @ A.T + 0.05 * np.eye(m) + 0.5 * (lambda S: S - S.T)(rng.normal(size=(m, m)))
        q = rng.normal(size=m)
        sols = brute_force(M, q)
        assert len(sols) == 1
        status, _, z = lemke(M, q)
        assert status == L.SOLVED
        assert np.allclose(z, sols[0], atol=1e-9)


def test_lemke_finds_a_solution_of_copositive_plus_lcps_when_one_exists():
    """PSD (singular) matrices: a solution exists iff the LCP is feasible; Lemke finds one or
    reports a ray exactly when brute force finds none."""
    rng = np.random.default_rng(2)
    solved = rays = 0
    for trial in range(300):
        m = rng.integers(1, 8)
        k = rng.integers(1, m + 1)
        A = rng.normal(size=(m, k))
        M = A @ A.T  # PSD, rank k
        q = rng.normal(size=m)
        sols = brute_force(M, q)
        status, _, z = lemke(M, q)
        if sols:
            assert status == L.SOLVED
            check_lcp(M, q, z)
            solved += 1
        else:
            assert status == L.RAY
            rays += 1
    assert solved > 50 and rays > 5


def test_lemke_warm_start_from_the_solution_is_one_direct_solve():
    rng = np.random.default_rng(3)
    m = 12
    A = rng.normal(size=(m, m))
    M = A @ A.T + np.eye(m)
    q = rng.normal(size=m)
    status, cold, z = lemke(M, q)
    assert status == L.SOLVED
    status, warm, z2 = lemke(M, q, warm=(z > 0).astype(int))
    assert status == L.SOLVED and np.allclose(z, z2, atol=1e-10)
    assert warm == 1 < cold  # the guessed basis solved directly, no tableau pivots
    # a wrong guess still ends at the solution
    status, _, z3 = lemke(M, q, warm=(z <= 0).astype(int))
    assert status == L.SOLVED and np.allclose(z, z3, atol=1e-9)


@pytest.mark.parametrize("c", [1, 2, 3, 5])
def test_random_frictional_contact_problems(c):
    rng = np.random.default_rng(10 + c)
    for trial in range(300):
        W, y0, coef = random_contact(rng, c)
        nmode = rng.choice([L.N_NONE, L.N_UNILATERAL, L.N_UNILATERAL, L.N_KNOWN], c)
        tmode = rng.choice([L.T_NONE, L.T_CONE, L.T_CONE], c)
        gn = rng.uniform(0.0, 2.0, c)
        guess = (rng.integers(0, 3, c), rng.choice([-1.0, 1.0], c))
        status, _, g, st, sg = contact(W, y0, nmode, tmode, coef, gn=gn, guess=guess)
        assert status == L.SOLVED
        check_contact(W, y0, nmode, tmode, coef, g, gn)
        for j in range(c):  # the reported states describe the solution
            if st[j] == L.OPEN:
                assert g[2 * j] == 0.0 or nmode[j] == L.N_NONE
            if st[j] == L.SLIP and tmode[j] == L.T_CONE:
                assert sg[j] * g[2 * j + 1] == pytest.approx(coef[j] * g[2 * j], abs=1e-9)


def test_contact_solution_against_brute_force_over_pair_states():
    """Frictional pairs: every solution found by enumerating open/stick/slip+-/slip- states
    is a valid one, and the Lemke solution is among the solutions (2 pairs, unique here)."""
    rng = np.random.default_rng(4)
    checked = 0
    for trial in range(300):
        W, y0, coef = random_contact(rng, 2)
        nmode = np.full(2, L.N_UNILATERAL)
        tmode = np.full(2, L.T_CONE)
        status, _, g, st, sg = contact(W, y0, nmode, tmode, coef)
        assert status == L.SOLVED
        sols = []
        for states in itertools.product(range(4), repeat=2):  # open, stick, slip+, slip-
            rows, cols, A, b = [], [], [], []
            G = np.zeros((4, 4))  # g = G x over the unknowns x (lambda_j, mu_j)
            eqs = []
            for j, s in enumerate(states):
                if s == 0:
                    eqs.append(("g", 2 * j))
                    eqs.append(("g", 2 * j + 1))
                elif s == 1:
                    eqs.append(("y", 2 * j))
                    eqs.append(("y", 2 * j + 1))
                else:
                    sgn = 1.0 if s == 2 else -1.0
                    eqs.append(("y", 2 * j))
                    eqs.append(("slip", j, sgn))
            Mx = np.zeros((4, 4))
            rx = np.zeros(4)
            for i, e in enumerate(eqs):
                if e[0] == "g":
                    Mx[i, e[1]] = 1.0
                elif e[0] == "y":  # y = y0 - W g = 0
                    Mx[i] = W[e[1]]
                    rx[i] = y0[e[1]]
                else:
                    j, sgn = e[1], e[2]
                    Mx[i, 2 * j + 1] = 1.0
                    Mx[i, 2 * j] = -sgn * coef[j]
            if abs(np.linalg.det(Mx)) < 1e-12:
                continue
            gg = np.linalg.solve(Mx, rx)
            try:
                check_contact(W, y0, nmode, tmode, coef, gg, tol=1e-9)
            except AssertionError:
                continue
            sols.append(gg)
        assert sols, "brute force found no solution where Lemke did"
        if len(sols) == 1:
            assert np.allclose(g, sols[0], atol=1e-8)
            checked += 1
    assert checked > 200


def test_degenerate_dependent_rows_and_singular_normal_block():
    rng = np.random.default_rng(5)
    for trial in range(200):
        W, y0, coef = random_contact(rng, 3, n=3, rank_deficient=True)  # W_nn singular
        nmode = np.full(3, L.N_UNILATERAL)
        tmode = rng.choice([L.T_NONE, L.T_CONE], 3)
        status, _, g, st, sg = contact(W, y0, nmode, tmode, coef)
        assert status == L.SOLVED
        check_contact(W, y0, nmode, tmode, coef, g)
    # two identical frictionless pairs on one DOF pushing against one wall
    W = np.zeros((4, 4))
    W[0, 0] = W[0, 2] = W[2, 0] = W[2, 2] = 1.0
    y0 = np.array([1.0, 0.0, 1.0, 0.0])
    status, _, g, st, sg = contact(W, y0, np.array([1, 1]), np.array([0, 0]), np.zeros(2))
    assert status == L.SOLVED and g[0] + g[2] == pytest.approx(1.0) and min(g[0], g[2]) >= 0


@pytest.mark.parametrize("c", [64, 128])
def test_many_pairs(c):
    """A chain of masses with a frictional pair at every mass (a frame landing flat)."""
    rng = np.random.default_rng(6)
    n = 2 * c
    M = np.diag(rng.uniform(0.5, 2.0, n))
    K = np.zeros((n, n))
    for i in range(n - 2):  # couple neighbours, normal to normal and tangent to tangent
        K[i, i] += 1.0
        K[i + 2, i + 2] += 1.0
        K[i, i + 2] -= 1.0
        K[i + 2, i] -= 1.0
    A = M + 0.25 * K
    rows = np.eye(n)
    W = rows @ np.linalg.solve(A, rows.T)
    y0 = np.zeros(n)
    y0[0::2] = rng.uniform(0.5, 1.5, c)  # all approaching the floor
    y0[1::2] = rng.normal(size=c)
    coef = np.full(c, 0.4)
    nmode, tmode = np.full(c, 1), np.full(c, 1)
    status, piv, g, st, sg = contact(W, y0, nmode, tmode, coef)
    assert status == L.SOLVED
    check_contact(W, y0, nmode, tmode, coef, g)
    # warm start from the solution's states: the guessed basis is solved directly (one solve,
    # counted as one pivot) and is the same solution (the default guess, every pair open and
    # slipping, may reach it by the block swaps as well: one pivot or more)
    status, piv2, g2, _, _ = contact(W, y0, nmode, tmode, coef, guess=(st, sg))
    assert status == L.SOLVED and np.allclose(g, g2, atol=1e-9) and piv2 == 1 <= piv


def test_sliding_form_reports_a_painleve_case():
    """One pair sliding with a fixed direction, W_nn - k |W_nt| < 0: no solution exists with a
    compressive force for the accelerating case (Painleve), and Lemke says so (a ray)."""
    W = np.array([[1.0, -1.0], [-1.0, 2.0]])
    y0 = np.array([-1.0, 0.0])  # separating without force
    coef = np.array([2.0])
    # sliding +: column W_n + s k W_t = 1 - 2 = -1 < 0: y_n = y0_n + lambda: a second solution
    status, _, g, st, sg = contact(W, y0, np.array([1]), np.array([2]), coef, sgn=np.array([1.0]))
    assert status == L.SOLVED  # lambda = 0 solves it
    y0 = np.array([1.0, 0.0])  # approaching: needs a force, but the force pulls it further in
    status, _, g, st, sg = contact(W, y0, np.array([1]), np.array([2]), coef, sgn=np.array([1.0]))
    assert status == L.RAY


def test_warm_guess_with_open_sliding_pairs_is_one_direct_solve():
    """Open pairs that slip tangentially (a frame sliding along a floor, some nodes lifted):
    their sliding-speed slack is basic (sigma = |y_t|), so a guess of the solution's states is
    accepted by the direct solve, not only by pivoting."""
    rng = np.random.default_rng(21)
    hits = 0
    for trial in range(100):
        c = int(rng.integers(2, 12))
        W, y0, coef = random_contact(rng, c)
        y0[0::2] = rng.normal(size=c)  # some pairs approach, some separate
        y0[1::2] = rng.normal(scale=3.0, size=c)  # all slip without friction
        nmode, tmode = np.full(c, L.N_UNILATERAL), np.full(c, L.T_CONE)
        status, piv, g, st, sg = contact(W, y0, nmode, tmode, coef)
        assert status == L.SOLVED
        status, piv2, g2, st2, sg2 = contact(W, y0, nmode, tmode, coef, guess=(st, sg))
        assert status == L.SOLVED
        check_contact(W, y0, nmode, tmode, coef, g2)
        if np.any(st == L.OPEN) and np.any(st != L.OPEN):
            assert piv2 == 1, (st, piv, piv2)
            assert np.allclose(g, g2, atol=1e-9)
            hits += 1
    assert hits > 30


def test_warm_guess_on_a_degenerate_resting_problem():
    """The velocity jump of resting, sticking pairs: the step's kernels zero the row data
    below round-off of their terms, so ``y0 = 0`` exactly, with a stick guess. The direct
    solve accepts it (every unknown and every w zero: fully degenerate) with the zero impulse;
    a guess of separation ends there too; and data at 1e-17 (not zeroed) are solved to their
    own scale, the LCP's answer being invariant under scaling of ``y0``."""
    rng = np.random.default_rng(22)
    c = 16
    W, y1, coef = random_contact(rng, c)
    nmode, tmode = np.full(c, L.N_UNILATERAL), np.full(c, L.T_CONE)
    guess = (np.full(c, L.STICK), np.ones(c))
    status, piv, g, st, sg = contact(W, np.zeros(2 * c), nmode, tmode, coef, guess=guess)
    assert status == L.SOLVED and piv == 1 and np.abs(g).max() == 0.0
    status, piv, g, st, sg = contact(W, np.zeros(2 * c), nmode, tmode, coef,
                                     guess=(np.zeros(c, np.int64), np.ones(c)))
    assert status == L.SOLVED and np.abs(g).max() == 0.0
    status, _, g_big, _, _ = contact(W, y1, nmode, tmode, coef, guess=guess)
    status2, _, g_small, _, _ = contact(W, 1e-17 * y1, nmode, tmode, coef, guess=guess)
    assert status == status2 == L.SOLVED
    assert np.allclose(1e17 * g_small, g_big, rtol=1e-8, atol=1e-8 * np.abs(g_big).max())


def test_warm_guess_with_a_singular_block_is_solved():
    """Two pairs on the same DOFs (identical rows) guessed both closed: the guessed block is
    singular. Where its equations are consistent the direct solve gives the duplicate's
    dependent unknowns zero (one pivot); where the guess is wrong, Lemke's lexicographic
    pivoting solves it. Either way the answer is a solution."""
    rng = np.random.default_rng(23)
    pivots = []
    for trial in range(50):
        W, y0, coef = random_contact(rng, 3, n=4)
        rows = rng.normal(size=(6, 4))
        rows[2:4] = rows[0:2]  # pair 1 = pair 0
        A = rng.normal(size=(4, 4))
        W = rows @ np.linalg.inv(A @ A.T + 0.1 * np.eye(4)) @ rows.T
        y0[2:4] = y0[0:2]
        nmode, tmode = np.full(3, L.N_UNILATERAL), np.full(3, L.T_CONE)
        guess = (np.full(3, L.STICK), np.ones(3))
        status, piv, g, st, sg = contact(W, y0, nmode, tmode, coef, guess=guess)
        assert status == L.SOLVED
        check_contact(W, y0, nmode, tmode, coef, g)
        pivots.append(piv)
    assert min(pivots) == 1 and max(pivots) > 1  # both ways are taken


def test_ukp_gamma_60_at_velocity_scale_0_06_runs_without_a_solver_failure():
    """Regression: the verdict on gamma (paper, Fig. 4b) at velocity scale 0.06 once read
    'undecided from gamma = 60', the step's LCP ending on a ray there. The run with the
    verdict's own settings and no retry must finish (a ContactSolverError would raise here)
    with a finite history; whether it is the breakdown is the verdict's business."""
    import importlib
    import math

    ukp = importlib.import_module("vibrocontact.scenes.ukp")
    verdicts = importlib.import_module("vibrocontact.verdicts")
    run = ukp.ukp(gamma=60.0, velocity_scale=0.06, max_retries=0,
                  max_time=5 * 2 * math.pi + verdicts.GAMMA_COAST)
    assert run.parameters["retries"] == 0 and not run.parameters["overflowed"]
    assert np.isfinite(run.displacement).all()


@pytest.mark.parametrize("s", [1e-8, 1e-6, 3e-3, 1e-2, 1e2, 3e2, 1e6, 1e8])
def test_rows_far_from_the_units_give_the_same_contact_solution(s):
    """Rows times s (W times s^2, y0 times s, known forces over s) is the same problem: the
    solution is g / s with the same states. Unscaled, the cone rows (entries k and 1) fell
    below Lemke's tolerance, relative to the W entries of their columns, and with s = 1e7 the
    solve ended on a ray."""
    rng = np.random.default_rng(77)
    for trial in range(100):
        c = int(rng.integers(1, 5))
        W, y0, coef = random_contact(rng, c)
        nmode = rng.choice([L.N_UNILATERAL, L.N_UNILATERAL, L.N_KNOWN], c)
        tmode = rng.choice([L.T_NONE, L.T_CONE, L.T_CONE], c)
        gn = rng.uniform(0.1, 2.0, c)
        status, _, g, st, sg = contact(W, y0, nmode, tmode, coef, gn=gn)
        status_s, _, g_s, st_s, sg_s = contact(W * s * s, y0 * s, nmode, tmode, coef,
                                               gn=gn / s)
        assert status == status_s == L.SOLVED
        assert np.array_equal(st, st_s)
        assert np.allclose(g_s * s, g, rtol=1e-8, atol=1e-8 * np.abs(g).max())
