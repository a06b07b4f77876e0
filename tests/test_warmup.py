"""vibrocontact.warmup: every case runs, and afterwards the scenes and every method family on
other problems (more DOF, no damping, time-dependent loads, other options) compile nothing new:
the warm-up produces the specialisations they use."""
import dataclasses
import math
import warnings

import numpy as np

import vibrocontact as vc
from vibrocontact import warmup
from vibrocontact.scenes.ukp import ukp
from vibrocontact.scenes.vibromotor import quiet_run


def signature_counts() -> dict:
    return {name: len(d.signatures) for name, d in warmup.dispatchers().items()}


def test_the_warm_up_runs_every_case_and_reports(capsys):
    assert warmup.main([]) == 0
    out = capsys.readouterr().out
    assert "FAILED" not in out and "== warm-up:" in out
    for method, _ in warmup.FAMILIES:
        assert f"{method}, 3 DOF, with pairs" in out
    assert "vibrocontact._kernel.run" in out


def test_after_the_warm_up_other_problems_compile_nothing():
    assert warmup.main([]) == 0
    before = signature_counts()
    assert before["vibrocontact._kernel.run"] >= 1
    ukp(elements=3, periods=1, steps_per_period=50, max_time=20.0)
    quiet_run(phi=math.radians(-15.0), steps=200, span=4.0)
    n = 7
    K = 2.0 * np.eye(n) - np.eye(n, k=1) - np.eye(n, k=-1)
    load = vc.SeparableLoad(np.eye(n)[:, :1], np.cos)  # cos(t) on DOF 0
    e = np.eye(n)
    pairs = [vc.Contact(normal=e[-1], gap=0.02),
             vc.Contact(tangent=e[2], friction=0.2, normal_force=lambda t: 1.0 + 0.0 * t,
                        surface_velocity=0.1)]
    model = vc.Model(M=np.eye(n), K=K, load=load)  # no damping
    for method, options in warmup.FAMILIES:
        with_part = [dataclasses.replace(p, friction_gamma=0.3) if p.friction > 0 else p
                     for p in pairs]  # family 4 needs a continuous part; the others refuse it
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            vc.integrate(model, with_part if method == "coulomb-plus" else pairs, np.zeros(n),
                         np.zeros(n), 1.0, 0.01, method=method, **options)
    after = signature_counts()
    compiled = {k: after[k] - before.get(k, 0) for k in after if after[k] != before.get(k, 0)}
    assert compiled == {}, f"compiled after the warm-up: {compiled}"
