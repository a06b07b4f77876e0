"""What a warm ``integrate`` call does outside its compiled loop: the per-model cache of
set-up values (never stale, never writeable), the compiled energy check (the same numbers as
its definition), the cached signatures of the methods' options."""
from __future__ import annotations

import dataclasses
import math
import warnings

import numpy as np
import pytest

import vibrocontact as vc
from vibrocontact import energy, problem as problem_module
from vibrocontact.driver import signature
from vibrocontact.fe import bar_model
from vibrocontact.methods import constraint
from vibrocontact.problem import DERIVED_ENTRIES, derived, prepare


def _bar(stiffness=1.0, dofs=6):
    M, K = bar_model(dofs - 1)
    return vc.Model(M, stiffness * K, C=0.01 * K)


def _wall(dofs=6, gap=0.0, friction=0.0):
    normal = np.zeros(dofs)
    normal[0] = -1.0
    tangent = np.zeros(dofs)
    tangent[1] = 1.0
    return vc.Contact(normal=normal, tangent=tangent, gap=gap, friction=friction)


def _run(model, contacts, method="constraint", dt=1e-3, **options):
    dofs = model.n
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return vc.integrate(model, contacts, np.zeros(dofs), np.full(dofs, -1.0), 0.2, dt,
                            method=method, **options)


def _same(a, b):
    for name in ("u", "v", "a", "normal_impulse", "tangent_impulse", "lambda0", "lambda1",
                 "state", "iterations"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)


def _uncached(*args, **kwargs):
    """The same run with the per-model cache emptied first (every value computed anew)."""
    problem_module._DERIVED.clear()
    return _run(*args, **kwargs)


@pytest.mark.parametrize("method, options", [
    ("constraint", {}), ("penalty", dict(normal_stiffness=1e4, tangent_stiffness=1e3)),
    ("moreau-jean", {})])
def test_the_cache_follows_the_model_the_pairs_and_the_step(method, options):
    """Runs on alternating models, pair sets and steps give what each gives computed afresh:
    no value of one is reused for another."""
    soft, stiff = _bar(1.0), _bar(4.0)
    near, far = [_wall(friction=0.3)], [_wall(gap=0.01, friction=0.1)]
    runs = [(soft, near, 1e-3), (stiff, near, 1e-3), (soft, far, 1e-3), (soft, near, 2e-3),
            (stiff, far, 2e-3)]
    fresh = [_uncached(m, c, method, dt, **options) for m, c, dt in runs]
    problem_module._DERIVED.clear()
    for _ in range(2):  # the second round from the cache
        for (m, c, dt), expected in zip(runs, fresh):
            _same(_run(m, c, method, dt, **options), expected)


def test_an_equal_contact_built_anew_is_not_taken_for_the_old_one():
    """Pairs are keys by identity: a new pair with other rows is never served the old rows'
    values, and one with the same rows gives the same run."""
    model = _bar()
    first = _run(model, [_wall(friction=0.3)])
    other = vc.Contact(normal=-np.eye(6)[2], tangent=np.eye(6)[1], friction=0.3)
    _same(_run(model, [other]), _uncached(model, [other]))
    _same(_run(model, [_wall(friction=0.3)]), first)


def test_a_changed_copy_of_a_model_gets_its_own_values():
    model = _bar()
    contacts = [_wall(friction=0.3)]
    _run(model, contacts)
    heavier = dataclasses.replace(model, M=2.0 * model.M)
    _same(_run(heavier, contacts), _uncached(heavier, contacts))


def test_a_reordered_model_is_cached_with_its_order():
    """A model numbered across the structure runs in its reverse Cuthill-McKee order; the
    reordered model and its values are kept, and give the fresh run's numbers."""
    rng = np.random.default_rng(1)
    perm = rng.permutation(12)
    M, K = bar_model(11)
    model = vc.Model(np.asarray(M)[np.ix_(perm, perm)], np.asarray(K)[np.ix_(perm, perm)])
    assert model.dof_order is not None
    wall = vc.Contact(normal=-np.eye(12)[perm[0]], tangent=np.eye(12)[perm[5]], friction=0.2)
    fresh = _uncached(model, [wall])
    _same(_run(model, [wall]), fresh)
    problem = prepare(model, [wall], np.zeros(12), np.zeros(12), 0.1, 1e-3)
    assert problem.model is prepare(model, [wall], np.zeros(12), np.zeros(12), 0.1, 1e-3).model
    for name in ("M", "K", "C"):
        assert not getattr(problem.model, name).flags.writeable


def test_the_model_and_the_cached_values_cannot_be_written():
    """The cache is safe because nothing it depends on can change: the model's arrays and its
    band forms are read-only, a pair's rows too, and so is every cached array."""
    model = _bar()
    wall = _wall(friction=0.3)
    for a in (model.M, model.K, model.C, *model._band, wall.normal, wall.tangent):
        assert not a.flags.writeable
        with pytest.raises(ValueError):
            a[0] = 1.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        model.K = model.M
    _run(model, [wall])
    cached = problem_module._DERIVED[model]
    assert cached
    for value in cached.values():
        for a in value if isinstance(value, tuple) else (value,):
            if isinstance(a, np.ndarray):
                assert not a.flags.writeable


def test_the_loops_get_writeable_copies_of_cached_arrays():
    """A loop's arrays are writeable (one compiled specialisation), so they are copies of the
    cached ones: whatever a loop did to them, the cache would keep its values."""
    model = _bar()
    P = prepare(model, [_wall()], np.zeros(6), np.zeros(6), 0.1, 1e-3)
    head = constraint.setup(P, (math.inf, -1.0)).head
    cache = problem_module._DERIVED[model]
    [step] = [value for key, value in cache.items() if key[0] == "step response"]
    [mass] = [value for key, value in cache.items() if key[0] == "mass response"]
    given = (head[1].factor, head[1].Y, head[1].D, head[2].Z, head[2].CZ, head[2].DM,
             head[2].DCZ)
    for array, kept in zip(given, step + mass):
        assert array.flags.writeable and array is not kept
        np.testing.assert_array_equal(array, kept)


def test_derived_keeps_a_bounded_number_of_values():
    model = _bar()
    calls = []
    for k in range(DERIVED_ENTRIES + 5):
        derived(model, ("test", k), lambda: calls.append(k) or np.zeros(1))
    assert len(problem_module._DERIVED[model]) == DERIVED_ENTRIES
    derived(model, ("test", DERIVED_ENTRIES + 4), lambda: calls.append(-1))  # the newest: kept
    assert -1 not in calls
    derived(model, ("test", 0), lambda: calls.append(-2) or np.zeros(1))  # the oldest: gone
    assert -2 in calls


def test_the_cache_lets_a_model_go():
    import gc
    import weakref

    model = _bar()
    _run(model, [_wall()])
    alive = weakref.ref(model)
    del model
    gc.collect()
    assert alive() is None


# ---- the energy check in one compiled pass -------------------------------------------------

def _growth_as_defined(problem, u, v, stored=None):
    """:func:`energy.energy_growth` from its parts (the numpy form it had)."""
    E = energy.mechanical_energy(problem, u, v)
    if stored is not None:
        E = E + stored[: E.size]
    W = energy.load_work(problem, u)
    if not (np.isfinite(E).all() and np.isfinite(W).all()):
        return math.inf
    scale = max(abs(E[0]), np.abs(E).max(), np.abs(W).max(),
                1e-9 * energy.natural_energy(problem))
    return balance_by_definition(E - W, scale)


def balance_by_definition(balance, scale):
    k = balance.size
    if k < 2:
        return 0.0
    w = max(1, k // 4)
    env = np.array([balance[i:i + w].max() for i in range(k - w + 1)])
    rise = float((env - np.minimum.accumulate(env)).max())
    if rise > 0.0:
        return rise / scale
    return float(np.diff(env).max() / scale) if env.size > 1 else 0.0


@pytest.mark.parametrize("load", ["none", "separable", "callable"])
@pytest.mark.parametrize("with_stored", [False, True])
def test_energy_growth_is_its_definition_bit_for_bit(load, with_stored):
    M, K = bar_model(7)
    loads = dict(none=None, separable=vc.SeparableLoad(np.linspace(0, 1, 8), np.sin),
                 callable=lambda t: np.full(8, math.cos(3 * t)))
    model = vc.Model(M, K, load=loads[load])
    P = prepare(model, [], np.zeros(8), np.zeros(8), 0.3, 1e-3)
    rng = np.random.default_rng(2)
    u, v = rng.standard_normal((2, P.steps + 1, 8))
    stored = rng.random(P.steps + 1) if with_stored else None
    assert energy.energy_growth(P, u, v, stored) == _growth_as_defined(P, u, v, stored)


@pytest.mark.parametrize("size", [2, 3, 4, 5, 8, 9, 33, 500])
def test_the_envelope_of_plateaus_and_ties_is_the_definition(size):
    """Repeated values (ties in the window maxima) and plateaus, which the monotone queue of
    the envelope must handle as the definition does."""
    rng = np.random.default_rng(size)
    for balance in (rng.integers(0, 3, size).astype(float), np.ones(size),
                    np.repeat(rng.standard_normal(size // 2 + 1), 2)[:size],
                    -np.arange(size, dtype=float), np.arange(size, dtype=float)):
        assert energy.balance_growth(balance, 3.0) == balance_by_definition(balance, 3.0)


def test_a_non_finite_energy_is_infinite_growth():
    M, K = bar_model(3)
    P = prepare(vc.Model(M, K), [], np.zeros(4), np.zeros(4), 0.01, 1e-3)
    u = np.zeros((P.steps + 1, 4))
    v = np.zeros_like(u)
    v[3, 2] = np.inf
    assert energy.energy_growth(P, u, v) == math.inf


# ---- the methods' options ------------------------------------------------------------------

def test_signature_is_cached_and_takes_unhashable_callables():
    def runner(problem, *, alpha=1.0):
        return alpha

    assert signature(runner) is signature(runner)

    class Unhashable:
        __hash__ = None

        def __call__(self, problem, *, beta=2.0):
            return beta

    assert list(signature(Unhashable()).parameters) == ["problem", "beta"]


def test_solve_mass_is_cho_solve_banded_bit_for_bit():
    import scipy.linalg as sla

    P = prepare(_bar(), [_wall()], np.zeros(6), np.zeros(6), 0.1, 1e-3)
    rng = np.random.default_rng(4)
    for b in (rng.random(6), rng.random((6, 3)), np.asfortranarray(rng.random((6, 3))),
              P.rows.T, [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]):
        np.testing.assert_array_equal(P.solve_mass(b),
                                      sla.cho_solve_banded((P.bands.Lm, True), b))
    with pytest.raises(ValueError, match="infs or NaNs"):
        P.solve_mass(np.full(6, np.nan))
