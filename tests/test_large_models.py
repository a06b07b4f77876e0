"""Sparse and banded models end to end: a sparse Model stays sparse, its band form and checks
come from the sparse entries, the sparse path gives the dense path's answers, wide or badly
numbered bands are reordered or refused, and the compiled kernel sees one array layout."""
from __future__ import annotations

import tracemalloc
import warnings

import numpy as np
import pytest
import scipy.linalg as sla
import scipy.sparse as sp

import vibrocontact as vc
from vibrocontact import _kernel, fe
from vibrocontact.problem import prepare


def wall_bar(dofs: int, sparse: bool, damping: float = 0.0, load: bool = False):
    """Free bar of ``dofs`` DOF (L = EA = rhoA = 1) at speed -1 against a wall at its left end."""
    M, K = fe.bar_model(dofs - 1, sparse=sparse)
    C = fe.mass_damping(M, damping) if damping else None
    R = vc.SeparableLoad(np.linspace(0.0, 1.0, dofs), np.sin) if load else None
    wall = np.zeros(dofs)
    wall[0] = -1.0
    return vc.Model(M, K, C, load=R), [vc.Contact(normal=wall, gap=0.0)]


# ---- the model keeps sparse input sparse ---------------------------------------------------------

def test_sparse_model_stays_sparse_and_read_only():
    model, _ = wall_bar(50, sparse=True, damping=0.3)
    for a in (model.M, model.K, model.C):
        assert isinstance(a, sp.csr_array)
        with pytest.raises(ValueError):
            a.data[0] = 1.0
    assert model.bandwidth == 1 and model.dof_order is None
    dense, _ = wall_bar(50, sparse=False, damping=0.3)
    assert isinstance(dense.M, np.ndarray) and dense.bandwidth == 1
    for name in ("M", "K", "C"):
        assert np.array_equal(getattr(model, name).toarray(), getattr(dense, name))


def test_dense_beside_sparse_makes_the_model_sparse():
    M, K = fe.bar_model(4)
    model = vc.Model(sp.csr_array(M), K, C=0.1 * M)
    assert all(sp.issparse(a) for a in (model.M, model.K, model.C))


def test_building_a_sparse_model_allocates_no_n_by_n_array():
    n = 20_000
    M, K = fe.bar_model(n - 1, sparse=True)
    tracemalloc.start()
    model = vc.Model(M, K, C=fe.mass_damping(M, 0.1))
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert model.n == n
    assert peak < 2000 * n  # bytes (measured: 640 per DOF); a dense copy: 8 n^2 = 3.2 GB


@pytest.mark.parametrize("options", [dict(beta0=0.6, beta1=0.7), dict(method="moreau-jean")])
def test_integrating_a_sparse_model_allocates_no_n_by_n_array(options):
    # the conditionally stable GN22 also takes the path of the stability warning's omega_max
    n = 20_000
    model, contacts = wall_bar(n, sparse=True, damping=0.1, load=True)
    args = (model, contacts, np.zeros(n), np.full(n, -1.0), 2e-3, 1e-3)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", vc.StabilityWarning)
        vc.integrate(*args, **options)  # compiled kernels loaded outside the measurement
        tracemalloc.start()
        vc.integrate(*args, **options)
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
    assert peak < 2000 * n  # bytes (measured: 460 per DOF); one dense n x n matrix: 3.2 GB


def test_the_fe_helpers_assemble_sparse_without_densifying():
    for dense, sparse in ((fe.bar_model(7), fe.bar_model(7, sparse=True)),
                          (fe.bar_model(5, clamped_left=True),
                           fe.bar_model(5, clamped_left=True, sparse=True)),
                          (fe.frame_model(3, 1.0, 10.0, 2.0, 1.0)[:2],
                           fe.frame_model(3, 1.0, 10.0, 2.0, 1.0, sparse=True)[:2])):
        for a, b in zip(dense, sparse):
            assert isinstance(b, sp.csr_array)
            assert np.array_equal(a, b.toarray())
    M, K = fe.bar_model(6, clamped_left=True)
    Ms, Ks = fe.bar_model(6, clamped_left=True, sparse=True)
    C = fe.rayleigh_damping(Ms, Ks, (1.5, 0.02), (4.7, 0.02))
    assert sp.issparse(C)
    assert np.allclose(C.toarray(), fe.rayleigh_damping(M, K, (1.5, 0.02), (4.7, 0.02)),
                       rtol=1e-14, atol=0)
    assert sp.issparse(fe.stiffness_damping(Ks, 0.01)) and sp.issparse(fe.mass_damping(Ms, 0.1))


# ---- the sparse path against the dense one -------------------------------------------------------

@pytest.mark.parametrize("method", ["constraint", "moreau-jean"])
def test_sparse_and_dense_models_give_the_same_motion(method):
    n = 31
    args = (np.zeros(n), np.full(n, -1.0), 0.4, 1e-3)
    results = []
    for sparse in (False, True):
        model, contacts = wall_bar(n, sparse, damping=0.3, load=True)
        results.append(vc.integrate(model, contacts, *args, method=method))
    dense, sparse = results
    for name in ("u", "v", "a", "normal_force"):
        assert np.allclose(getattr(dense, name), getattr(sparse, name), rtol=0, atol=1e-13), name
    # the wall held (Moreau-Jean, at velocity level, lets the node sink |v0| dt / 2)
    assert np.all(dense.u[:, 0] >= -0.5e-3 * (1 + 1e-9)) and dense.normal_impulse.sum() > 0.1


def test_a_badly_numbered_sparse_model_is_reordered_and_answers_in_its_own_numbering():
    n = 41
    perm = np.random.default_rng(3).permutation(n)
    natural, contacts = wall_bar(n, sparse=True, damping=0.3, load=True)
    shuffle = lambda a: sp.csr_array(a[perm][:, perm])  # noqa: E731 (user DOF i = natural perm[i])
    shuffled = vc.Model(shuffle(natural.M), shuffle(natural.K), shuffle(natural.C),
                        load=vc.SeparableLoad(natural.load.vectors[perm], natural.load.functions))
    assert shuffled.dof_order is not None and shuffled.bandwidth == 1
    wall = [vc.Contact(normal=contacts[0].normal[perm], gap=0.0)]
    args = (np.zeros(n), np.full(n, -1.0), 0.3, 1e-3)
    ref = vc.integrate(natural, contacts, *args)
    res = vc.integrate(shuffled, wall, *args)
    for name in ("u", "v", "a", "normal_force"):
        expected = getattr(ref, name)[:, perm] if name in "uva" else getattr(ref, name)
        scale = np.abs(expected).max()
        assert np.allclose(getattr(res, name), expected, rtol=0, atol=1e-11 * scale), name


def test_the_natural_numbering_of_a_chain_is_kept():
    M, K = fe.frame_model(10, 1.0, 10.0, 2.0, 1.0, sparse=True)[:2]
    model = vc.Model(M, K)
    i, j = np.nonzero(M.toarray() + np.abs(K.toarray()))
    assert model.dof_order is None and model.bandwidth == np.abs(i - j).max() == 4


# ---- checks on the sparse form -------------------------------------------------------------------

def bad_sparse_cases():
    M, K = fe.bar_model(9, sparse=True)
    asym = sp.lil_array(M)
    asym[0, 1] += 0.5
    not_pd = sp.lil_array(M)
    not_pd[3, 3] = -1.0
    nan = sp.lil_array(K)
    nan[2, 2] = np.nan
    return [
        ("M", lambda: vc.Model(sp.csr_array(asym), K), ValueError, "symmetric"),
        ("M", lambda: vc.Model(sp.csr_array(not_pd), K), ValueError, "positive definite"),
        ("K", lambda: vc.Model(M, sp.csr_array(nan)), ValueError, "non-finite"),
        ("K", lambda: vc.Model(M, sp.eye_array(9)), ValueError, "10x10"),
        ("C", lambda: vc.Model(M, K, C=sp.csr_array(asym)), ValueError, "symmetric"),
        ("M", lambda: vc.Model(sp.eye_array(3, dtype=complex), sp.eye_array(3)), TypeError,
         "real"),
    ]


@pytest.mark.parametrize("name, build, error, words", bad_sparse_cases())
def test_bad_sparse_models_are_refused_naming_the_matrix(name, build, error, words):
    with pytest.raises(error, match=name) as info:
        build()
    assert words in str(info.value)


def test_a_band_too_wide_to_factor_is_refused(monkeypatch):
    # a star: DOF 0 coupled to every other DOF; no ordering gives it a narrow band
    n = 2000
    star = sp.lil_array((n, n))
    star[0, 1:] = -1.0
    star[1:, 0] = -1.0
    star.setdiag(np.r_[n - 1.0, np.ones(n - 1)])
    monkeypatch.setattr("vibrocontact.model.memory_limit", lambda: 10**8)
    with pytest.raises(ValueError, match="half-bandwidth") as info:
        vc.Model(sp.eye_array(n) * 10.0, sp.csr_array(star))
    assert "GB" in str(info.value)


def test_largest_frequency_of_a_big_model_by_lanczos_matches_eigh():
    n = 801  # above the dense limit
    model, contacts = wall_bar(n, sparse=True)
    problem = prepare(model, contacts, np.zeros(n), np.zeros(n), 0.01, 1e-3)
    w_dense = np.sqrt(sla.eigh(model.K.toarray(), model.M.toarray(), eigvals_only=True)[-1])
    assert np.isclose(problem.largest_frequency(), w_dense, rtol=1e-5, atol=0)
    with pytest.warns(vc.StabilityWarning, match=f"omega_max = {w_dense:.4g}"):
        vc.integrate(model, contacts, np.zeros(n), np.zeros(n), 0.005, 1e-3, beta0=0.6, beta1=0.7)



def test_largest_damping_rate_of_a_big_model_by_lanczos_matches_eigh():
    """Stiffness-proportional damping, the case whose rate grows with the mesh: c omega_max^2."""
    n = 801
    bar, _ = wall_bar(n, sparse=True)
    model = vc.Model(bar.M, bar.K, 0.01 * bar.K)
    problem = prepare(model, [], np.zeros(n), np.zeros(n), 0.01, 1e-3)
    rate = sla.eigh(0.01 * model.K.toarray(), model.M.toarray(), eigvals_only=True)[-1]
    assert np.isclose(problem.largest_damping_rate(), rate, rtol=1e-5, atol=0)
    assert prepare(bar, [], np.zeros(n), np.zeros(n), 0.01, 1e-3).largest_damping_rate() == 0.0

# ---- one kernel specialisation, arrays of one layout ---------------------------------------------

def test_problem_arrays_have_one_layout():
    for n, sparse in ((1, False), (5, False), (12, True)):
        if n == 1:
            model, contacts = vc.Model([[1.0]], [[1.0]], load=[0.1]), [
                vc.Contact(normal=[1.0], gap=0.5)]
        else:
            model, contacts = wall_bar(n, sparse, damping=0.1, load=True)
        P = prepare(model, contacts, np.zeros(n), np.zeros(n), 0.1, 0.01)
        arrays = dict(rows=P.rows, u0=P.u0, v0=P.v0)
        for record in (P.bands, P.loads, P.per_pair):
            arrays.update((f"{type(record).__name__}.{name}", a)
                          for name, a in record._asdict().items()
                          if isinstance(a, np.ndarray) and name not in ("kind", "has_t"))
        assert len(arrays) == 3 + 4 + 4 + 8
        for name, a in arrays.items():
            assert a.dtype == np.float64 and a.flags.c_contiguous and a.flags.writeable, name
        assert P.per_pair.kind.dtype == np.int64 and P.per_pair.has_t.dtype == np.bool_
        assert P.step_factor(0.25e-4, 0.5e-2).flags.c_contiguous


def test_one_and_many_dofs_share_one_compiled_kernel():
    def signatures():
        return set(getattr(_kernel.run, "signatures", ()))
    vc.integrate(vc.Model([[1.0]], [[1.0]]), [vc.Contact(normal=[1.0], gap=0.5)],
                 [0.0], [1.0], 0.5, 0.01)
    after_one = signatures()
    for n, sparse in ((6, False), (40, True)):
        model, contacts = wall_bar(n, sparse, damping=0.2, load=True)
        vc.integrate(model, contacts, np.zeros(n), np.full(n, -1.0), 0.05, 0.01)
    model = vc.Model(np.eye(3), np.diag([1.0, 2.0, 3.0]))
    vc.integrate(model, [vc.Contact(tangent=[1.0, 0, 0], friction=0.2, normal_force=1.0)],
                 np.zeros(3), np.ones(3), 0.05, 0.01)
    assert signatures() == after_one


def test_a_100000_dof_bar_sets_up_and_steps():
    n = 100_000
    model, contacts = wall_bar(n, sparse=True)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        res = vc.integrate(model, contacts, np.zeros(n), np.full(n, -1.0), 3e-3, 1e-3)
    assert res.u.shape == (4, n)
    assert np.all(res.u[:, 0] >= -1e-12)  # the wall holds the left node
    assert np.allclose(res.u[-1, n // 2:], -3e-3, rtol=1e-9)  # the far half still flies at -1


# ---- the energy check of a step on big models that travel far -----------------------------------

def test_energy_change_keeps_its_digits_where_the_energies_cancel():
    """A bar's strain energy does not see a rigid translation (K 1 = 0), so E(u1 + s) - E(u0 + s)
    is E(u1) - E(u0). For a 3000-DOF bar translated by s = 0.2 the difference of the two
    energies loses most of its digits to the cancellation in u K u; the change computed as such
    (``_kernel.energy_change``) keeps them."""
    n = 3000
    M, K = fe.bar_model(n - 1, sparse=True)
    Ms, Ks = (vc.problem.band(a, 1) for a in (M, K))
    rng = np.random.default_rng(3)
    u0, v0 = 1e-4 * rng.standard_normal(n), rng.standard_normal(n)
    u1, v1 = u0 + 1e-3 * v0, v0 + 1e-3 * rng.standard_normal(n)
    exact = _kernel.band_energy(Ms, Ks, u1, v1) - _kernel.band_energy(Ms, Ks, u0, v0)
    shift = np.full(n, 0.2)
    moved = _kernel.energy_change(Ms, Ks, u0 + shift, v0, u1 + shift, v1)
    naive = (_kernel.band_energy(Ms, Ks, u1 + shift, v1)
             - _kernel.band_energy(Ms, Ks, u0 + shift, v0))
    scale = _kernel.band_energy(Ms, Ks, u1, v1)
    assert abs(moved - exact) <= 1e-13 * scale
    assert abs(naive - exact) > 1e3 * abs(moved - exact)  # what the check used to compare
    assert _kernel.energy_change(Ms, Ks, u0, v0, u1, v1) == pytest.approx(exact, rel=1e-9)


@pytest.mark.parametrize("dofs, dt", [(1000, 1e-4), (3000, 1e-3), (3000, 1e-4), (10_000, 1e-3),
                                      (100_000, 1e-3)])
def test_a_big_bar_on_a_wall_keeps_the_paper_step_and_does_not_penetrate(dofs, dt):
    """The bar of ``dofs`` DOFs moving at unit speed onto a wall: every step is the loop's own,
    accepted by its checks, and the wall is never penetrated. Before the energy check used the
    change of the energy over the step, its round-off on the translating bar rejected up to 99 %
    of the steps, and the projections limited by the same energies left penetrations of up to
    0.075 (1e5 DOF); with the change summed entry by entry of the bands, not row by row, they
    still did from 1e4 DOF on."""
    model, contacts = wall_bar(dofs, sparse=True)
    res = vc.integrate(model, contacts, np.zeros(dofs), np.full(dofs, -1.0), 0.05, dt)
    assert res.stats["lcp_steps"] == 0 and res.stats["loop_rejections"] == 0
    assert res.stats["impulse_only_steps"] == 0
    gaps = np.array([p.normal @ res.u.T - p.gap for p in contacts])
    assert gaps.max() <= 1e-12
    # the run's ledger sums each saved energy over the DOFs: its round-off grows with them
    # (4e-12 at 1e5 DOF), and the check now watches every step
    assert res.stats["energy_growth"] <= 1e-16 * dofs + 1e-12
