"""Tests of vibrocontact/siconos_peer.py (the Siconos peer of the benchmarks).

The script runs under the system interpreter /usr/bin/python3 (Debian python3-siconos;
$VIBROCONTACT_SICONOS_PYTHON overrides);
these tests run in the venv and call it through subprocess.  They skip if the system
interpreter cannot import siconos.
"""
from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from vibrocontact._paths import SICONOS_PEER as SCRIPT, siconos_python

SYS_PY = siconos_python()  # $VIBROCONTACT_SICONOS_PYTHON overrides /usr/bin/python3


def _siconos_ok() -> tuple[bool, str]:
    if not Path(SYS_PY).exists():
        return False, f"{SYS_PY} not found"
    r = subprocess.run([SYS_PY, "-c", "import siconos.kernel, numpy"],
                       capture_output=True, text=True, timeout=60)
    err = r.stderr.strip().splitlines()
    return r.returncode == 0, err[-1] if err else ""


_OK, _WHY = _siconos_ok()
needs_siconos = pytest.mark.skipif(
    not _OK, reason=f"{SYS_PY} cannot import siconos (install Debian python3-siconos): {_WHY}")


def run_peer(*args, python=SYS_PY):
    r = subprocess.run([python, str(SCRIPT), *map(str, args)],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    lines = [ln for ln in r.stdout.splitlines() if ln.strip()]
    assert len(lines) == 1, f"expected one JSON line, got: {r.stdout!r}"
    return json.loads(lines[0])


def _check_timing_fields(d, steps):
    assert d["available"] is True
    assert isinstance(d["siconos_version"], str) and d["siconos_version"]
    assert d["steps"] == steps == d["outputs"]["steps"]
    assert len(d["time_per_step_all_s"]) == d["repeat"]
    assert all(t > 0 for t in d["time_per_step_all_s"])
    assert min(d["time_per_step_all_s"]) <= d["time_per_step_s"] <= max(d["time_per_step_all_s"])
    assert d["setup_time_s"] > 0 and d["first_step_time_s"] > 0
    # loop time / (steps - 1) is the per-step time of that run
    assert d["loop_time_s"] == pytest.approx(d["time_per_step_s"] * (steps - 1), rel=0.5)


def test_unavailable_is_reported_not_raised():
    """Under an interpreter without siconos (normally the venv) the script answers
    {"available": false, ...} with exit code 0."""
    r = subprocess.run([sys.executable, "-c", "import siconos"], capture_output=True)
    if r.returncode == 0:
        pytest.skip("this interpreter can import siconos")
    d = run_peer("--case", "bar", "--dofs", "3", "--dt", "0.1", "--t-end", "1",
                 python=sys.executable)
    assert d["available"] is False and d["reason"]


@needs_siconos
def test_bar_contact_duration_and_rebound():
    dt, t_end, n = 1e-3, 4.0, 50
    d = run_peer("--case", "bar", "--dofs", n, "--dt", dt, "--t-end", t_end, "--repeat", 2)
    _check_timing_fields(d, round(t_end / dt))
    o = d["outputs"]
    assert d["dofs"] == n and o["lifted_off"] is True and o["contact_episodes"] == 1
    assert o["first_contact_time"] == pytest.approx(0.0, abs=1e-12)
    # continuum: contact lasts 2L/c = 2 (L = 1, c = sqrt(EA/rhoA) = 1)
    assert o["contact_duration"] == pytest.approx(2.0, rel=0.10)
    # a plastic impact cannot return more than the incoming speed; at N = 50 most of it
    assert 0.9 < o["rebound_velocity"] <= 1.0 + 1e-9
    # free flight after lift-off conserves momentum
    assert o["rebound_velocity_at_t_end"] == pytest.approx(o["rebound_velocity"], abs=1e-9)
    # impulse-momentum balance: total wall impulse = m (v_rebound - v0), m = 1, v0 = -1
    assert o["total_impulse"] == pytest.approx(1.0 + o["rebound_velocity"], rel=1e-9)


@needs_siconos
def test_bar_single_mass_sticks():
    """N = 1: a rigid mass under a plastic impact stops on the wall and stays there."""
    d = run_peer("--case", "bar", "--dofs", 1, "--dt", 1e-2, "--t-end", 1, "--repeat", 1)
    o = d["outputs"]
    assert o["lifted_off"] is False and o["contact_duration"] is None
    assert o["rebound_velocity"] == pytest.approx(0.0, abs=1e-12)
    assert o["total_impulse"] == pytest.approx(1.0, rel=1e-12)


def _exact_stop(x0, f, k=1.0):
    # independent re-statement of the rule: from a turning point x (|x| > F/k) the mass
    # swings harmonically about +F/k sign(x) to the mirror point 2F/k sign(x) - x; it stops
    # at the first turning point with |x| <= F/k.  Half-cycle time pi sqrt(m/k) = pi.
    x, n = x0, 0
    while abs(x) > f / k:
        x = 2 * f / k * math.copysign(1.0, x) - x
        n += 1
    return x, n * math.pi


@needs_siconos
@pytest.mark.parametrize("x0", [1.0, 0.73])
def test_coulomb_stop(x0):
    dt, f, k, m = 1e-3, 0.1, 1.0, 1.0
    d = run_peer("--case", "coulomb", "--dt", dt, "--t-end", 20, "--x0", x0,
                 "--friction", f, "--repeat", 1)
    _check_timing_fields(d, round(20 / dt))
    o, e = d["outputs"], d["exact"]
    xs, ts = _exact_stop(x0, f)
    assert e["stop_position"] == pytest.approx(xs, abs=1e-12)
    assert e["stop_time"] == pytest.approx(ts, abs=1e-12)
    assert o["stopped"] is True
    # The discrete stop is detected at most two steps after the exact one (the
    # velocity-level relay holds v = 0 from the end of the step in which the free
    # velocity would reverse); trapezoidal phase error (w dt)^2/12 per radian is
    # negligible here.
    assert abs(o["stop_time"] - ts) <= 3 * dt
    # Near the stop the acceleration is |a| <= (k|x_s| + F)/m, so a stop that is late or
    # early by <= 2 dt moves the position by <= |a| (2 dt)^2 / 2; allow 4x that.
    tol_x = 4 * 0.5 * (k * abs(xs) + f) / m * (2 * dt) ** 2
    assert abs(o["stop_position"] - xs) <= tol_x
    # amplitude decrement 2F/k per half-cycle at every turning point
    tp = [x0] + o["turning_points"]
    for a, b in zip(tp, tp[1:]):
        assert abs(a) - abs(b) == pytest.approx(2 * f / k, abs=1e-4)
        assert a * b < 0


# ---- the frame landing --------------------------------------------------------------------------

def test_frame_matrices_are_the_package_frame():
    """The peer builds the frame again (it runs without scipy); it must be fe.frame_model's."""
    from vibrocontact import fe, siconos_peer
    M, K = siconos_peer.frame_matrices(9, 1.3, 2e3, 7.0, 0.8)
    M_fe, K_fe, dofs = fe.frame_model(8, 1.3, 2e3, 7.0, 0.8, clamped_left=False)
    assert np.array_equal(dofs.ravel(), np.arange(27))
    assert np.allclose(M, M_fe, rtol=1e-14, atol=0) and np.allclose(K, K_fe, rtol=1e-14, atol=0)


@needs_siconos
def test_frame_landing_matches_our_moreau_jean():
    """Siconos' Moreau-Jean (theta = 1/2, plastic impacts, NSGS at 1e-9) and ours integrate the
    same scheme on the same scene: the centre of mass's history agrees closely at equal dt,
    and the landing outputs read from it agree to 1e-5."""
    from vibrocontact import multi_contact as mc
    from vibrocontact.scenes import frame_landing as fl
    dt = 1e-3
    d = run_peer("--case", "frame", "--pairs", 8, "--dt", dt, "--repeat", 1)
    _check_timing_fields(d, round(fl.DEFAULTS["t_end"] / dt))
    assert d["fc_solver"] == "nsgs" and d["pairs"] == 8 and d["dofs"] == 24
    o = d["outputs"]
    assert len(o["com_x"]) == len(o["t"]) == d["steps"] + 1
    ours = fl.run(fl.frame_landing(8), dt, method="moreau-jean")
    assert np.allclose(o["com_y"], ours["com_y"], atol=1e-6 * fl.DEFAULTS["drop"])
    assert o["final_position"] == pytest.approx(ours["final_position"], rel=1e-5)
    assert o["rebound"] == pytest.approx(ours["rebound"], rel=1e-5)
    # the package's reader of the peer gives the same numbers
    sic = mc.siconos_frame(8, dt)
    assert sic["rebound"] == pytest.approx(o["rebound"], rel=1e-12)
    assert sic["final_position"] == pytest.approx(o["final_position"], rel=1e-12)


@needs_siconos
def test_frame_bad_arguments_exit_2():
    r = subprocess.run([SYS_PY, str(SCRIPT), "--case", "frame", "--pairs", "1"],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "pairs" in r.stderr


def test_the_package_calls_the_peer_through_one_function(monkeypatch):
    """vibrocontact.siconos_peer.run: the JSON of the peer under $VIBROCONTACT_SICONOS_PYTHON
    (here the venv's interpreter, which has no siconos), None when that cannot start."""
    from vibrocontact import siconos_peer, work_precision

    assert work_precision.siconos_run is siconos_peer.run
    if subprocess.run([sys.executable, "-c", "import siconos"], capture_output=True).returncode:
        monkeypatch.setenv("VIBROCONTACT_SICONOS_PYTHON", sys.executable)
        out = siconos_peer.run("coulomb", 0.5, t_end=1.0, repeat=1, x0=1.0)
        assert out["available"] is False and out["case"] == "coulomb" and out["reason"]
    monkeypatch.setenv("VIBROCONTACT_SICONOS_PYTHON", "/nonexistent/python3")
    assert siconos_peer.run("coulomb", 0.5, t_end=1.0) is None
