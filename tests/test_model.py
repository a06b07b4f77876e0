"""Model, Contact and SeparableLoad are frozen: a checked input cannot be changed afterwards
(a block must not speed up because ``friction`` became -0.3, a wall must not vanish because
``gap`` became NaN); changed copies are built, and checked, with ``dataclasses.replace``."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import vibrocontact as vc


@pytest.mark.parametrize("field, value", [("friction", -0.3), ("gap", math.nan),
                                          ("static_friction", 0.0), ("normal", None),
                                          ("tangent", [2.0]), ("surface_velocity", 1.0),
                                          ("friction_gamma", 5.0), ("normal_force", 2.0)])
def test_contact_fields_cannot_be_reassigned(field, value):
    pair = vc.Contact(normal=[1.0], tangent=[1.0], gap=0.5, friction=0.3)
    with pytest.raises(dataclasses.FrozenInstanceError, match=field):
        setattr(pair, field, value)
    assert pair.friction == 0.3 and pair.gap == 0.5


@pytest.mark.parametrize("field", ["M", "K", "C", "load", "n"])
def test_model_fields_cannot_be_reassigned(field):
    model = vc.Model([[1.0]], [[1.0]])
    with pytest.raises(dataclasses.FrozenInstanceError, match=field):
        setattr(model, field, None)


def test_arrays_are_read_only_copies():
    M = np.array([[2.0]])
    row = np.array([1.0])
    vectors = np.array([1.0])
    model = vc.Model(M, [[1.0]], load=vc.SeparableLoad(vectors, np.sin))
    pair = vc.Contact(normal=row, gap=0.5)
    loaded = vc.Contact(tangent=[1.0], normal_force=np.ones(11))
    M[0, 0] = row[0] = vectors[0] = -1.0  # the caller's arrays: the copies do not follow
    assert model.M[0, 0] == 2.0 and pair.normal[0] == 1.0 and model.load.vectors[0, 0] == 1.0
    for arr in (model.M, model.K, model.C, model.load.vectors, pair.normal,
                loaded.normal_force):
        with pytest.raises(ValueError, match="read-only"):
            arr[0] = 0.0


def test_replace_builds_a_checked_copy():
    pair = vc.Contact(tangent=[1.0], friction=0.3, normal_force=1.0)
    faster = dataclasses.replace(pair, friction=0.5, static_friction=None)
    assert faster.friction == 0.5 and faster.static_friction == 0.5 and pair.friction == 0.3
    with pytest.raises(ValueError, match="friction"):
        dataclasses.replace(pair, friction=-0.3)
    with pytest.raises(ValueError, match="static_friction"):  # k_s = 0.3 kept, below 0.5
        dataclasses.replace(pair, friction=0.5)
    with pytest.raises(ValueError, match="gap"):
        dataclasses.replace(vc.Contact(normal=[1.0]), gap=math.nan)
    model = vc.Model([[1.0]], [[1.0]], load=[0.5])
    stiffer = dataclasses.replace(model, K=[[4.0]])
    assert stiffer.K[0, 0] == 4.0 and stiffer.n == 1
    assert np.array_equal(stiffer.load(0.0), [0.5])
    with pytest.raises(ValueError, match="K"):
        dataclasses.replace(model, K=[[math.nan]])


def test_frozen_pair_gives_the_same_run_as_before():
    """The reported block: k_f = 0.3 brakes a block at speed 1; the frozen pair keeps it."""
    model = vc.Model([[1.0]], [[0.0]])
    pair = vc.Contact(tangent=[1.0], friction=0.3, normal_force=1.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        pair.friction = -0.3
    res = vc.integrate(model, [pair], [0.0], [1.0], 1.0, 0.01)
    assert res.v[-1, 0] == pytest.approx(0.7, abs=1e-12)


def test_models_and_pairs_compare_and_hash_by_identity():
    """Fields are arrays, so value equality would be ambiguous: identity it is."""
    a, b = vc.Contact(normal=[1.0]), vc.Contact(normal=[1.0])
    assert a == a and a != b and len({a, b}) == 2
    m = vc.Model([[1.0]], [[1.0]])
    assert m == m and m != vc.Model([[1.0]], [[1.0]])


def test_a_bypassed_freeze_does_not_reach_the_writable_kernel_inputs():
    """prepare() gives the compiled kernels writeable copies of the load vectors (a read-only
    array would need another compiled specialisation)."""
    from vibrocontact.problem import prepare
    model = vc.Model([[1.0]], [[1.0]], load=[1.0])
    problem = prepare(model, [], [0.0], [0.0], 0.1, 0.01)
    assert problem.loads.vectors.flags.writeable and not model.load.vectors.flags.writeable
