"""Reproducibility: bit-identical results across runs and processes; independence of pair order."""
from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import vibrocontact as vc

FIELDS = ("u", "v", "a", "state", "slip_sign", "normal_force", "tangent_force", "normal_impulse",
          "tangent_impulse", "lambda0", "lambda1", "iterations")


def case(order=(0, 1, 2, 3)):
    """4 DOFs, a frictional wall with impacts, a prescribed-force floor with a modulated F_N, a
    belt, a frictionless stop; damping and a harmonic load."""
    M = np.array([[2.0, 0.2, 0, 0], [0.2, 1.0, 0.1, 0], [0, 0.1, 1.5, 0], [0, 0, 0, 1.0]])
    K = np.array([[3.0, -1, 0, 0], [-1, 2, -1, 0], [0, -1, 2, -1], [0, 0, -1, 1.0]])
    load = vc.SeparableLoad(np.array([[0.8], [0.0], [0.3], [0.0]]), [lambda t: np.sin(1.7 * t)])
    pairs = [vc.Contact(normal=[0, 0, 1.0, 0], tangent=[0, 1.0, 0, 0], gap=0.25, friction=0.3,
                        static_friction=0.4),
             vc.Contact(tangent=[1.0, 0, 0, 0], friction=0.2,
                        normal_force=lambda t: 0.5 * (1 + 0.5 * np.sin(3 * np.asarray(t)))),
             vc.Contact(tangent=[0, 0, 0, 1.0], friction=0.25, normal_force=0.4,
                        surface_velocity=0.3),
             vc.Contact(normal=[-1.0, 0, 0, 0], gap=0.15)]
    model = vc.Model(M, K, 0.02 * K + 0.01 * M, load=load)
    u0, v0 = np.array([0.1, 0.0, 0.2, 0.0]), np.array([0.0, 0.5, 1.0, 0.0])
    return vc.integrate(model, [pairs[i] for i in order], u0, v0, 20.0, 0.01)


def test_the_case_exercises_every_state():
    res = case()
    assert res.normal_impulse[:, 0].sum() > 0 and res.normal_impulse[:, 3].sum() > 0
    for j, states in enumerate(({2}, {2}, {1, 2}, {0})):
        assert set(np.unique(res.state[:, j])) >= states, j


def test_two_runs_are_bit_identical():
    a, b = case(), case()
    for name in FIELDS:
        assert np.array_equal(getattr(a, name), getattr(b, name)), name


def test_a_fresh_process_gives_bit_identical_results(tmp_path):
    here = os.path.dirname(__file__)
    script = textwrap.dedent(f"""
        import sys, json
        sys.path.insert(0, {here!r})
        import numpy as np
        from test_reproducibility import case, FIELDS
        res = case()
        print(json.dumps({{k: np.asarray(getattr(res, k), float).ravel().tobytes().hex()
                           for k in FIELDS}}))
    """)
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         check=True, env={**os.environ, "PYTHONHASHSEED": "123"})
    theirs = json.loads(out.stdout.strip().splitlines()[-1])
    res = case()
    for name in FIELDS:
        mine = np.asarray(getattr(res, name), float).ravel().tobytes().hex()
        assert theirs[name] == mine, name


@pytest.mark.parametrize("order", [(1, 0, 2, 3), (3, 2, 1, 0), (0, 1, 3, 2), (2, 3, 0, 1)])
def test_pair_order_does_not_matter(order):
    ref, perm = case(), case(order)
    for name in ("u", "v", "a"):
        x, y = getattr(perm, name), getattr(ref, name)
        assert np.allclose(x, y, rtol=0, atol=1e-10 * np.abs(y).max()), name
    for name in ("state", "normal_force", "tangent_force", "normal_impulse", "tangent_impulse"):
        x, y = getattr(perm, name), getattr(ref, name)[:, list(order)]
        if name == "state":
            assert np.array_equal(x, y)
        else:
            assert np.allclose(x, y, rtol=0, atol=1e-10 * (np.abs(y).max() + 1e-300)), name
    assert np.allclose(perm.lambda0, ref.lambda0[:, list(order)], rtol=0,
                       atol=1e-10 * np.abs(ref.lambda0).max())
