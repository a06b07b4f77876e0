"""Speed against accuracy: work-precision curves of every method family on four quantities.

A *quantity* is one number a user wants from a scene, with a reference value:

* ``"coulomb_stop"``: the Coulomb oscillator (``m = k = 1``, ``F/k = 0.1``, from rest at
  ``x0 = 1.05``) -- its position at ``t = 20`` (it stops at ``-0.05`` at ``5 pi``);
  reference exact (:func:`vibrocontact.exact.coulomb_oscillator`); error relative to ``x0``.
* ``"bar_duration"``, ``"bar_rebound"``: a 20-element bar (21 DOFs, ``L = EA = rhoA = 1``) hits a
  rigid wall at ``v0 = -1`` with a plastic impact of its end node: contact duration and rebound
  velocity (momentum/mass at ``t = 4``). Reference: the event-driven solution of the same FE model
  (:func:`vibrocontact.reference.event_driven`); the continuum values ``2 L/c``, ``v0`` differ
  by the mesh error, which no time integrator removes.
* ``"ukp_psi_max"``: the UKP step length ``psi_max`` of the 20-element rod in the paper's case
  (burst of five periods, coast to rest). Reference: event-driven.
* ``"vibromotor_link_step"``: the vibromotor's link step at its first stop (6 frame elements,
  project defaults). Reference: event-driven (Radau inside the pieces: the Rayleigh damping of
  the high modes is stiff).

Every *family* is run over a sweep of its accuracy knob (time step ``dt`` for the time steppers,
``rtol`` for ``solve_ivp``), and each run gives ``(value, cpu_time)``; the error is
``|value - reference| / scale``. The CPU time is the integration's own time (model set-up and
JIT compilation excluded; the best of ``repeat`` runs), the same way for every family including
Siconos (its ``time_per_step_s * steps``). :func:`cost_at_error` interpolates a curve to the CPU
time that reaches a target error; :func:`recommend` picks the cheapest family per target.
:func:`measure_all` caches every curve on disk through :mod:`vibrocontact.sweep`.

Families: ``"constraint"`` (1, the paper's method), ``"arctan"`` (2), ``"penalty"`` (3),
``"coulomb-plus"`` (4, on ``coulomb_plus_stop``, the one quantity with a continuous friction
part), ``"moreau-jean"`` (5), ``"solve_ivp"`` (6, Radau/LSODA on (3') with a penalty normal law),
``"event-driven"`` (7), ``"siconos"`` (Siconos 4.4 Moreau-Jean via ``vibrocontact/siconos_peer.py``,
only the bar and the Coulomb oscillator). Families the package does not provide (not in
``METHODS``) are skipped; a run that raises is recorded with its message.
"""
from __future__ import annotations

import importlib
import json
import math
import os
import platform
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import exact
from .fe import bar_model
from .integrate import integrate
from .methods import METHODS
from .model import Contact, Model
from .reference import default_penalty, event_driven, solve_ivp_regularised

QUANTITIES = ("coulomb_stop", "coulomb_plus_stop", "bar_duration", "bar_rebound", "ukp_psi_max",
              "vibromotor_link_step")
TARGETS = (1e-2, 1e-3)

#: Siconos peer script (run with the system interpreter, see benchmarks/README.md).
SICONOS_SCRIPT = Path(__file__).resolve().with_name("siconos_peer.py")
SYSTEM_PYTHON = "/usr/bin/python3"

COULOMB = dict(x0=1.05, f_over_k=0.1, t_end=20.0)
#: The continuous part (20) of family 4's quantity: beta = 1 keeps the oscillator's slip speeds
#: (up to ~1) on the rising part of the curve; with the default beta = 10 they are far on the
#: falling branch, where the sliding coefficient turns negative and no solver gets through.
COULOMB_PLUS = dict(friction_gamma=0.3, friction_curve=(3 / 7, 4 / 7, 1.0))
BAR = dict(elements=20, speed=1.0, t_end=4.0)
UKP_ELEMENTS = 20


def _ukp_module():
    return importlib.import_module("vibrocontact.scenes.ukp")


def _vibromotor_module():
    return importlib.import_module("vibrocontact.scenes.vibromotor")


# ------------------------------------------------------------------ the scenes as models


def coulomb_problem(continuous: bool = False):
    """``(model, contacts, u0, v0, t_end)`` of the Coulomb oscillator quantity; with
    ``continuous``, the friction law has the continuous part :data:`COULOMB_PLUS` (family 4)."""
    model = Model([[1.0]], [[1.0]])
    pair = Contact(tangent=[1.0], friction=COULOMB["f_over_k"], normal_force=1.0,
                   **(COULOMB_PLUS if continuous else {}))
    return model, [pair], np.array([COULOMB["x0"]]), np.zeros(1), COULOMB["t_end"]


def bar_problem(elements: int = BAR["elements"]):
    """``(model, contacts, u0, v0, t_end)`` of the bar hitting the wall (``u_0 >= 0``)."""
    M, K = bar_model(elements)
    n = M.shape[0]
    wall = np.zeros(n)
    wall[0] = -1.0
    return (Model(M, K), [Contact(normal=wall, gap=0.0)], np.zeros(n),
            np.full(n, -BAR["speed"]), BAR["t_end"])


def bar_outputs(t, state_closed, momentum_over_mass, gap=None, velocity=None):
    """Contact duration and rebound velocity (the last momentum/mass) from a bar run's histories.

    The duration runs from the impact to the release. The impact lies in the step before the
    first closed sample, the release in the step before the first open sample after the last
    closed one. With the end node's ``gap`` and ``velocity`` histories both are located inside
    their steps by free flight (to the wall from the open sample before the impact, back to it
    from the open sample after the release), else they are those samples. Every family's output
    goes through this same estimate (Siconos' too).
    """
    closed = np.nonzero(state_closed)[0]
    if closed.size == 0 or closed[-1] + 1 >= t.size:
        return math.inf, float(momentum_over_mass[-1])
    first, k = closed[0], closed[-1] + 1
    impact, release = t[first], t[k]
    if gap is not None:
        if first > 0 and velocity[first - 1] < 0:
            step = t[first] - t[first - 1]
            impact = t[first - 1] + min(max(gap[first - 1] / -velocity[first - 1], 0.0), step)
        if velocity[k] > 0:
            release -= min(max(gap[k] / velocity[k], 0.0), t[k] - t[k - 1])
    return float(release - impact), float(momentum_over_mass[-1])


# ------------------------------------------------------------------ references


def reference_value(quantity: str) -> dict:
    """Reference value of a quantity: ``{"value", "kind", "scale", ...}`` (error = |x - value|
    / scale). Event-driven references take a few seconds (cache them, :func:`measure_all`)."""
    if quantity == "coulomb_stop":
        _, t_stop, x_stop = exact.coulomb_oscillator(COULOMB["x0"], 1.0, COULOMB["f_over_k"])
        return dict(value=x_stop, kind="exact", scale=COULOMB["x0"], stop_time=t_stop)
    if quantity == "coulomb_plus_stop":
        model, contacts, u0, v0, t_end = coulomb_problem(continuous=True)
        res = event_driven(model, contacts, u0, v0, t_end, rtol=1e-12)
        return dict(value=float(res.u[-1, 0]), kind="event-driven", scale=COULOMB["x0"],
                    events=len(res.events))
    if quantity in ("bar_duration", "bar_rebound"):
        model, contacts, u0, v0, t_end = bar_problem()
        res = event_driven(model, contacts, u0, v0, t_end, rtol=1e-12)
        releases = [e["t"] for e in res.events if e["kind"] == "release"]
        M = model.M
        duration, rebound = releases[-1], float((M @ res.v[-1]).sum() / M.sum())
        T, v_ex = exact.bar_wall_impact(1.0, 1.0, BAR["speed"])
        value = duration if quantity == "bar_duration" else rebound
        continuum = T if quantity == "bar_duration" else v_ex
        return dict(value=value, kind="event-driven (same FE model)", scale=abs(value),
                    continuum=continuum, impacts=sum(e["kind"] == "impact" for e in res.events))
    if quantity == "ukp_psi_max":
        U = _ukp_module()
        model, contacts, burst = U.ukp_model(elements=UKP_ELEMENTS)
        res = event_driven(model, contacts, np.zeros(model.n), np.zeros(model.n), burst + 400.0,
                           rtol=1e-11, breakpoints=[burst])
        disp = 0.5 * (res.u[:, 0] + res.u[:, -1])
        _, psi, t_max, _, _ = U.step_characteristics(res.t, disp, res.state[:, 0],
                                                     res.state[:, 1], 2 * math.pi, True)
        return dict(value=psi, kind="event-driven", scale=abs(psi), t_max=t_max,
                    events=len(res.events))
    if quantity == "vibromotor_link_step":
        sc = _vibromotor_module().setup()
        link = sc.link
        res = event_driven(sc.model, [sc.contact], sc.u_static, np.zeros(sc.model.n),
                           10 * sc.period, method="Radau", rtol=1e-11,
                           watch={"link_velocity": lambda t, u, v: v[link]})
        first = next((t, u) for t, u, _ in res.watch["link_velocity"] if t > 1e-9 * sc.period)
        value = float(first[1][link] / sc.u_p)
        return dict(value=value, kind="event-driven (Radau)", scale=abs(value),
                    first_stop_time=first[0] / sc.period)
    raise ValueError(f"unknown quantity {quantity!r}; choose from {QUANTITIES}")


# ------------------------------------------------------------------ one run of one family


def _best_time(fn, repeat: int):
    """``(value, best cpu time)`` over ``repeat`` calls of ``fn() -> (value, cpu_time)``."""
    best, value = math.inf, None
    for _ in range(max(int(repeat), 1)):
        value, cpu = fn()
        best = min(best, cpu)
    return value, best


def _stiffness_options(method: str, options: dict, normal=None, tangent=None) -> dict:
    """Options of a run with the quantity's default penalty stiffnesses (normal: arctan and
    penalty; tangent, ``k_k`` of law (6): penalty), each times the variant's ``stiffness_scale``.
    ``normal`` may be a callable, evaluated only when needed."""
    opts = dict(options)
    scale = float(opts.pop("stiffness_scale", 1.0))
    if method in ("arctan", "penalty") and normal is not None:
        opts.setdefault("normal_stiffness", scale * float(normal() if callable(normal) else normal))
    if method == "penalty" and tangent is not None:
        opts.setdefault("tangent_stiffness", scale * float(tangent))
    return opts


def _integrate_quantity(quantity: str, method: str, dt: float, options: dict):
    """``(value, cpu)`` of a time-stepping family (``integrate(..., method)``) on a quantity."""
    if quantity in ("coulomb_stop", "coulomb_plus_stop"):
        model, contacts, u0, v0, t_end = coulomb_problem(quantity == "coulomb_plus_stop")
        opts = _stiffness_options(method, options, tangent=1e3)  # k_k = 1000 k
        res = integrate(model, contacts, u0, v0, t_end, dt, method=method, **opts)
        return float(res.u[-1, 0]), res.stats["wall_time"]
    if quantity in ("bar_duration", "bar_rebound"):
        model, contacts, u0, v0, t_end = bar_problem()
        opts = _stiffness_options(method, options,
                                  normal=lambda: default_penalty(model, contacts)[0][0])
        res = integrate(model, contacts, u0, v0, t_end, dt, method=method, **opts)
        M = model.M
        d, r = bar_outputs(res.t, res.state[:, 0] != 0, (res.v @ M).sum(axis=1) / M.sum(),
                           res.u[:, 0], res.v[:, 0])
        return (d if quantity == "bar_duration" else r), res.stats["wall_time"]
    if quantity == "ukp_psi_max":
        U = _ukp_module()
        if method == "constraint" and not options:
            run = U.ukp(elements=UKP_ELEMENTS, dt=dt)
            return run.psi_max, run.result.stats["wall_time"]
        model, contacts, burst = U.ukp_model(elements=UKP_ELEMENTS)
        opts = _stiffness_options(method, options, tangent=100.0)
        res = integrate(model, contacts, np.zeros(model.n), np.zeros(model.n), burst + 400.0, dt,
                        method=method, stop_at_rest=burst,
                        rest_velocity=U.DEFAULT_REST_VELOCITY, **opts)
        disp = 0.5 * (res.u[:, 0] + res.u[:, -1])
        _, psi, *_ = U.step_characteristics(res.t, disp, res.state[:, 0], res.state[:, 1],
                                            2 * math.pi, res.status == 1)
        return psi, res.stats["wall_time"]
    if quantity == "vibromotor_link_step":
        V = _vibromotor_module()
        if method == "constraint" and not options:
            sc = V.setup()
            run = V.vibromotor(steps=max(int(round(10 * sc.period / dt)), 1))
            return run.link_step, run.result.stats["wall_time"]
        sc = V.setup()
        k_normal = float(default_penalty(sc.model, [sc.contact])[0][0])
        opts = _stiffness_options(method, options, normal=k_normal, tangent=k_normal)
        steps = max(int(round(10 * sc.period / dt)), 1)
        dt = 10 * sc.period / steps
        res = integrate(sc.model, [sc.contact], sc.u_static, np.zeros(sc.model.n),
                        10 * sc.period, dt, method=method, **opts)
        t = res.t / sc.period
        _, _, x = V.link_first_stop(t, res.u[:, sc.link] / sc.u_p,
                                    res.v[:, sc.link] * sc.period / sc.u_p)
        return x, res.stats["wall_time"]
    raise ValueError(f"unknown quantity {quantity!r}")


def _solve_ivp_quantity(quantity: str, rtol: float, alpha: float, method: str,
                        reference: dict | None = None):
    """``(value, cpu)`` of family 6 (:func:`solve_ivp_regularised`) on a quantity."""
    kw = dict(alpha=alpha, method=method, rtol=rtol, atol=rtol * 1e-3)
    if quantity in ("coulomb_stop", "coulomb_plus_stop"):
        model, contacts, u0, v0, t_end = coulomb_problem(quantity == "coulomb_plus_stop")
        res = solve_ivp_regularised(model, contacts, u0, v0, t_end, **kw)
        return float(res.u[-1, 0]), res.stats["wall_time"]
    if quantity in ("bar_duration", "bar_rebound"):
        model, contacts, u0, v0, t_end = bar_problem()
        res = solve_ivp_regularised(model, contacts, u0, v0, t_end, **kw)
        M = model.M
        d, r = bar_outputs(res.t, res.normal_force[:, 0] > 0, (res.v @ M).sum(axis=1) / M.sum(),
                           res.u[:, 0], res.v[:, 0])
        return (d if quantity == "bar_duration" else r), res.stats["wall_time"]
    if quantity == "ukp_psi_max":
        U = _ukp_module()
        model, contacts, burst = U.ukp_model(elements=UKP_ELEMENTS)
        # the regularised rod creeps for ever: give it the reference's horizon plus two holds
        t_end = (reference or {}).get("t_max", burst + 60.0) + 4 * math.pi
        res = solve_ivp_regularised(model, contacts, np.zeros(model.n), np.zeros(model.n),
                                    t_end, **kw)
        disp = 0.5 * (res.u[:, 0] + res.u[:, -1])
        _, psi, *_ = U.step_characteristics(res.t, disp, res.state[:, 0], res.state[:, 1],
                                            2 * math.pi, False)
        return psi, res.stats["wall_time"]
    if quantity == "vibromotor_link_step":
        V = _vibromotor_module()
        sc = V.setup()
        res = solve_ivp_regularised(sc.model, [sc.contact], sc.u_static, np.zeros(sc.model.n),
                                    10 * sc.period, **kw)
        _, _, x = V.link_first_stop(res.t / sc.period, res.u[:, sc.link] / sc.u_p,
                                    res.v[:, sc.link] * sc.period / sc.u_p)
        return x, res.stats["wall_time"]
    raise ValueError(f"unknown quantity {quantity!r}")


def _event_driven_quantity(quantity: str, rtol: float):
    """``(value, cpu)`` of family 7 at tolerance ``rtol``."""
    if quantity in ("coulomb_stop", "coulomb_plus_stop"):
        model, contacts, u0, v0, t_end = coulomb_problem(quantity == "coulomb_plus_stop")
        res = event_driven(model, contacts, u0, v0, t_end, rtol=rtol)
        return float(res.u[-1, 0]), res.stats["wall_time"]
    if quantity in ("bar_duration", "bar_rebound"):
        model, contacts, u0, v0, t_end = bar_problem()
        res = event_driven(model, contacts, u0, v0, t_end, rtol=rtol)
        releases = [e["t"] for e in res.events if e["kind"] == "release"]
        M = model.M
        d = releases[-1] if releases else math.inf
        r = float((M @ res.v[-1]).sum() / M.sum())
        return (d if quantity == "bar_duration" else r), res.stats["wall_time"]
    if quantity == "ukp_psi_max":
        U = _ukp_module()
        model, contacts, burst = U.ukp_model(elements=UKP_ELEMENTS)
        res = event_driven(model, contacts, np.zeros(model.n), np.zeros(model.n), burst + 400.0,
                           rtol=rtol, breakpoints=[burst])
        disp = 0.5 * (res.u[:, 0] + res.u[:, -1])
        _, psi, *_ = U.step_characteristics(res.t, disp, res.state[:, 0], res.state[:, 1],
                                            2 * math.pi, True)
        return psi, res.stats["wall_time"]
    if quantity == "vibromotor_link_step":
        sc = _vibromotor_module().setup()
        link = sc.link
        res = event_driven(sc.model, [sc.contact], sc.u_static, np.zeros(sc.model.n),
                           10 * sc.period, method="Radau", rtol=rtol,
                           watch={"v": lambda t, u, v: v[link]})
        first = next(u for t, u, _ in res.watch["v"] if t > 1e-9 * sc.period)
        return float(first[link] / sc.u_p), res.stats["wall_time"]
    raise ValueError(f"unknown quantity {quantity!r}")


def siconos_available() -> tuple[bool, str]:
    """Can the system interpreter run the Siconos peer? ``(available, reason)``."""
    if not (os.path.exists(SYSTEM_PYTHON) and SICONOS_SCRIPT.exists()):
        return False, f"{SYSTEM_PYTHON} or {SICONOS_SCRIPT.name} missing"
    out = siconos_run("coulomb", 0.5, t_end=1.0, repeat=1)
    if out is None or not out.get("available"):
        return False, (out or {}).get("reason", "the peer script failed")
    return True, f"Siconos {out.get('siconos_package_version', out.get('siconos_version'))}"


def siconos_run(case: str, dt: float, t_end: float | None = None, repeat: int = 3,
                **extra) -> dict | None:
    """Run ``vibrocontact/siconos_peer.py`` (system Python, one BLAS thread); its JSON or None."""
    cmd = [SYSTEM_PYTHON, str(SICONOS_SCRIPT), "--case", case, "--dt", repr(float(dt)),
           "--repeat", str(int(repeat)), "--threads", "1"]
    if t_end is not None:
        cmd += ["--t-end", repr(float(t_end))]
    for k, v in extra.items():
        cmd += [f"--{k.replace('_', '-')}", str(v)]
    try:
        out = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    except (OSError, subprocess.TimeoutExpired):
        return None
    if out.returncode != 0:
        return None
    try:
        return json.loads(out.stdout.strip().splitlines()[-1])
    except (ValueError, IndexError):
        return None


def _siconos_quantity(quantity: str, dt: float, repeat: int):
    if quantity == "coulomb_stop":
        out = siconos_run("coulomb", dt, t_end=COULOMB["t_end"], repeat=repeat,
                          x0=COULOMB["x0"], friction=COULOMB["f_over_k"])
        if not out or not out.get("available"):
            raise RuntimeError("Siconos not available")
        o = out["outputs"]
        value = o.get("position_at_t_end", o.get("stop_position"))
    elif quantity in ("bar_duration", "bar_rebound"):
        out = siconos_run("bar", dt, t_end=BAR["t_end"], repeat=repeat, dofs=BAR["elements"] + 1)
        if not out or not out.get("available"):
            raise RuntimeError("Siconos not available")
        o = out["outputs"]
        if quantity == "bar_rebound":
            value = o["rebound_velocity"]
        elif o.get("release_window") is None:
            value = math.inf  # never released
        else:  # the release located in its step as for every family: bar_outputs
            w = o["release_window"]
            value = bar_outputs(np.array([o["first_contact_time"]] + w["t"]),
                                np.array([True, True, False]), np.zeros(3),
                                np.array([0.0] + w["gap"]), np.array([-1.0] + w["velocity"]))[0]
    else:
        raise ValueError(f"the Siconos peer has no case for {quantity!r}")
    return float(value), float(out["time_per_step_s"] * out["steps"])


# ------------------------------------------------------------------ sweeps and curves

#: The accuracy knob of each family per quantity: list of ``(label, family options)`` and the
#: knob values. ``dt`` in the quantity's time unit; ``rtol`` for solve_ivp/event-driven.
_DT = {
    "coulomb_stop": np.geomspace(0.2, 2e-4, 11),
    "coulomb_plus_stop": np.geomspace(0.2, 2e-4, 11),
    "bar_duration": np.geomspace(0.05, 5e-5, 10),
    "bar_rebound": np.geomspace(0.05, 5e-5, 10),
    "ukp_psi_max": 2 * math.pi / np.array([25, 50, 100, 200, 400, 800, 1600, 3200]),
    "vibromotor_link_step": None,  # set from the scene's period (10 T over 50..16000 steps)
}
_RTOL = np.geomspace(1e-3, 1e-10, 8)


def knob_values(quantity: str, family: str) -> np.ndarray:
    """The sweep of the accuracy knob (``dt`` or ``rtol``) of ``family`` on ``quantity``."""
    if family == "event-driven":
        return _RTOL.copy()
    if family == "solve_ivp":
        # the scenes' stiff penalty/regularised ODEs get very slow below 1e-6
        return np.geomspace(1e-3, 1e-8, 6) if quantity in ("coulomb_stop", "coulomb_plus_stop",
                                                           "bar_duration", "bar_rebound") \
            else np.geomspace(1e-3, 1e-6, 4)
    if quantity == "vibromotor_link_step":
        period = _vibromotor_module().setup().period
        return 10 * period / np.array([50, 100, 200, 500, 1000, 2000, 4000, 8000, 16000])
    if family == "siconos" and quantity.startswith("bar"):
        return np.geomspace(0.02, 1e-4, 7)  # Siconos is dense O(N^2) per step: not below 1e-4
    return _DT[quantity].copy()


def family_variants(quantity: str) -> list[tuple[str, str, dict]]:
    """``(label, family, options)`` of every variant measured on ``quantity``. On
    ``coulomb_plus_stop`` the constraint runner is family 4 ("coulomb-plus"); the families
    without a continuous friction part are run too and record that they refuse it."""
    family1 = "coulomb-plus" if quantity == "coulomb_plus_stop" else "constraint"
    variants = [(family1, family1, {})]
    if "moreau-jean" in METHODS:
        variants.append(("moreau-jean", "moreau-jean", {}))
    if "penalty" in METHODS:
        variants.append(("penalty", "penalty", {}))
        variants.append(("penalty stiffness x100", "penalty", dict(stiffness_scale=100.0)))
    if "arctan" in METHODS:
        for alpha in (1e3, 1e5):
            variants.append((f"arctan alpha={alpha:g}", "arctan", dict(alpha=alpha)))
    for alpha, method in ((1e3, "LSODA"), (1e5, "LSODA"), (1e3, "Radau")):
        variants.append((f"solve_ivp {method} alpha={alpha:g}", "solve_ivp",
                         dict(alpha=alpha, method=method)))
    variants.append(("event-driven", "event-driven", {}))
    if quantity in ("coulomb_stop", "bar_duration", "bar_rebound"):
        variants.append(("siconos", "siconos", {}))
    return variants


@dataclass
class Curve:
    """One work-precision curve: ``knob`` values (dt or rtol), ``value``, ``error`` (relative,
    against the reference), ``cpu`` (s); ``failed`` lists ``(knob, message)`` of runs that raised."""

    quantity: str
    label: str
    family: str
    options: dict
    knob_name: str
    knob: np.ndarray
    value: np.ndarray
    error: np.ndarray
    cpu: np.ndarray
    failed: list = field(default_factory=list)


def run_point(quantity: str, family: str, knob: float, options: dict | None = None,
              repeat: int = 3, reference: dict | None = None) -> dict:
    """One run: ``{"value", "cpu", "error"}`` or ``{"failed": message}``; cacheable."""
    options = dict(options or {})
    try:
        if family == "solve_ivp":
            value, cpu = _best_time(lambda: _solve_ivp_quantity(
                quantity, knob, options["alpha"], options.get("method", "Radau"), reference),
                min(repeat, 1))
        elif family == "event-driven":
            value, cpu = _best_time(lambda: _event_driven_quantity(quantity, knob), 1)
        elif family == "siconos":
            value, cpu = _siconos_quantity(quantity, knob, repeat)
        else:
            if family not in METHODS:
                return dict(failed=f"method {family!r} not available")
            _integrate_quantity(quantity, family, knob, options)  # warm-up (JIT)
            value, cpu = _best_time(lambda: _integrate_quantity(quantity, family, knob, options),
                                    repeat)
    except Exception as err:  # a family that cannot run records why
        return dict(failed=f"{type(err).__name__}: {err}")
    out = dict(value=float(value), cpu=float(cpu))
    if reference is not None:
        out["error"] = float(abs(value - reference["value"]) / reference["scale"]) \
            if np.isfinite(value) else math.inf
    return out


def measure(quantity: str, variants=None, reference: dict | None = None, repeat: int = 3,
            knobs: dict | None = None, progress: bool = True, cache_dir=None,
            use_cache: bool = True, n_jobs: int = 1) -> dict:
    """Work-precision curves of ``quantity``: ``{"reference": dict, "curves": [Curve, ...]}``.

    ``variants``: subset of :func:`family_variants` labels (default all); ``knobs``: optional
    ``{label: knob values}`` to override the sweeps (a small consistency subset). Every point is
    cached on disk (:func:`vibrocontact.sweep.sweep`), so a second call only reads. Timing runs
    in parallel (``n_jobs > 1``) are not comparable: keep ``n_jobs = 1`` for the CPU times.
    """
    from .sweep import sweep

    if reference is None:
        reference = cached_reference(quantity, cache_dir=cache_dir, use_cache=use_cache)
    curves = []
    for label, family, options in family_variants(quantity):
        if variants is not None and label not in variants:
            continue
        values = (knobs or {}).get(label, knob_values(quantity, family))
        grid = [dict(quantity=quantity, family=family, knob=float(k), options=options,
                     repeat=repeat, reference=reference) for k in values]
        out = sweep(run_point, grid, cache_dir=cache_dir, use_cache=use_cache, n_jobs=n_jobs,
                    progress=progress, desc=f"{quantity}: {label}")
        ok = [(g["knob"], v) for g, v in zip(grid, out.values) if "failed" not in v]
        failed = [(g["knob"], v["failed"]) for g, v in zip(grid, out.values) if "failed" in v]
        arr = lambda key: np.array([v[key] for _, v in ok], dtype=float)  # noqa: E731
        curves.append(Curve(quantity, label, family, options,
                            "rtol" if family in ("solve_ivp", "event-driven") else "dt",
                            np.array([k for k, _ in ok]), arr("value"), arr("error"),
                            arr("cpu"), failed))
    return dict(quantity=quantity, reference=reference, curves=curves)


def cached_reference(quantity: str, cache_dir=None, use_cache: bool = True) -> dict:
    """:func:`reference_value`, cached on disk."""
    from .sweep import sweep
    return sweep(reference_value, [dict(quantity=quantity)], cache_dir=cache_dir,
                 use_cache=use_cache, progress=False).values[0]


def measure_all(quantities=QUANTITIES, **kwargs) -> dict:
    """:func:`measure` for every quantity: ``{quantity: measurement}``."""
    return {q: measure(q, **kwargs) for q in quantities}


# ------------------------------------------------------------------ reading the curves


def cost_at_error(error, cpu, target: float) -> float:
    """CPU time from which a work-precision curve stays at ``error <= target``.

    The points are taken in order of increasing CPU time; between the last point above the
    target and the next one, ``log cpu`` is interpolated linearly in ``log error``. A cheap
    point that is below the target by luck (an error that changes sign on the way) does not
    count while a dearer one is above it, as in :func:`knob_at_error`. If every point reaches
    the target the cheapest one's CPU time is returned (an upper bound); NaN if the dearest
    point misses it.
    """
    error, cpu = np.asarray(error, float), np.asarray(cpu, float)
    keep = np.isfinite(error) & np.isfinite(cpu) & (cpu > 0)
    error, cpu = error[keep], cpu[keep]
    if error.size == 0:
        return math.nan
    order = np.argsort(cpu)
    error, cpu = error[order], cpu[order]
    above = np.nonzero(error > target)[0]
    k = above[-1] + 1 if above.size else 0
    if k == error.size:
        return math.nan
    if k == 0:
        return float(cpu[0])
    e0, e1 = max(error[k - 1], 1e-300), max(error[k], 1e-300)
    if e1 <= 0 or e0 == e1:
        return float(cpu[k])
    w = (math.log(target) - math.log(e0)) / (math.log(e1) - math.log(e0))
    w = min(max(w, 0.0), 1.0)
    return float(math.exp(math.log(cpu[k - 1]) + w * (math.log(cpu[k]) - math.log(cpu[k - 1]))))


def knob_at_error(error, knob, target: float) -> float:
    """Largest knob (dt or rtol) of the curve whose error is at or below ``target`` from there
    on (every smaller knob also reaches it); NaN if none."""
    error, knob = np.asarray(error, float), np.asarray(knob, float)
    order = np.argsort(knob)[::-1]
    error, knob = error[order], knob[order]
    for i in range(knob.size):
        if np.all(error[i:] <= target):
            return float(knob[i])
    return math.nan


def recommend(measurement: dict, targets=TARGETS) -> list[dict]:
    """Per target error: every curve's cost (``cost_at_error``) and the cheapest.

    Returns a list of ``{"target", "label", "cpu", "knob_name", "knob", "costs": {label: cpu}}``
    (``label`` None when no family reaches the target)."""
    out = []
    for target in targets:
        costs = {c.label: cost_at_error(c.error, c.cpu, target) for c in measurement["curves"]}
        finite = {k: v for k, v in costs.items() if np.isfinite(v)}
        best = min(finite, key=finite.get) if finite else None
        curve = next((c for c in measurement["curves"] if c.label == best), None)
        out.append(dict(target=target, label=best, cpu=finite.get(best, math.nan),
                        knob_name=curve.knob_name if curve else None,
                        knob=knob_at_error(curve.error, curve.knob, target) if curve else math.nan,
                        costs=costs))
    return out


def speedup(measurement: dict, fast: str, slow: str, target: float) -> float:
    """``cost(slow) / cost(fast)`` at equal error ``target`` (NaN if either never reaches it)."""
    curves = {c.label: c for c in measurement["curves"]}
    if fast not in curves or slow not in curves:
        return math.nan
    a = cost_at_error(curves[fast].error, curves[fast].cpu, target)
    b = cost_at_error(curves[slow].error, curves[slow].cpu, target)
    return b / a if np.isfinite(a) and np.isfinite(b) and a > 0 else math.nan


def cheapest_of_family(measurement: dict, family: str, target: float) -> tuple[str, float]:
    """The variant of ``family`` (e.g. all solve_ivp settings) cheapest at ``target``."""
    best = (None, math.nan)
    for c in measurement["curves"]:
        if c.family != family:
            continue
        cost = cost_at_error(c.error, c.cpu, target)
        if np.isfinite(cost) and not (np.isfinite(best[1]) and best[1] <= cost):
            best = (c.label, cost)
    return best


# ------------------------------------------------------------------ the machine


def machine() -> dict:
    """``{"platform", "python", "cpu", "cores"}`` of this machine (CPU model from /proc/cpuinfo)."""
    cpu = platform.processor() or "unknown"
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.lower().startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return dict(platform=platform.platform(), python=sys.version.split()[0], cpu=cpu,
                cores=os.cpu_count())


# ------------------------------------------------------------------ plots


def plot_work_precision(measurement: dict, ax=None, targets=TARGETS):
    """Log-log work-precision chart of one quantity (CPU time against relative error).

    One line per variant; dashed horizontal lines at the target errors. Returns the axes."""
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(6.4, 4.4))
    markers = {"constraint": "o", "coulomb-plus": "o", "moreau-jean": "s", "arctan": "^", "solve_ivp": "v",
               "event-driven": "D", "siconos": "P", "penalty": "x"}
    for c in measurement["curves"]:
        keep = np.isfinite(c.error) & (c.cpu > 0)
        if not keep.any():
            continue
        err = np.maximum(c.error[keep], 1e-16)  # an exact hit is drawn at round-off
        ax.loglog(c.cpu[keep], err, marker=markers.get(c.family, "."), ms=4, label=c.label,
                  lw=2.4 if c.family in ("constraint", "coulomb-plus") else 1.2,
                  color="k" if c.family == "siconos" else None)  # the 11th curve: not C0 again
    for t in targets:
        ax.axhline(t, color="0.6", lw=0.8, ls="--")
    ax.set_xlabel("CPU time of the integration [s]")
    ax.set_ylabel("relative error")
    ax.set_title(measurement["quantity"].replace("_", " "))
    ax.legend(fontsize=7, loc="best")
    return ax


def plot_stability_map(x, y, works, ax=None, xlabel="dt", ylabel="", line=None,
                       line_label=None):
    """A works/fails map on a log-log grid (``works[i, k]`` for ``y[i]``, ``x[k]``), with an
    optional reference line ``line(x)`` (e.g. the ``dt ~ 1/alpha`` limit). Returns the axes."""
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(5.4, 4.0))
    works = np.asarray(works, bool)
    X, Y = np.meshgrid(x, y)
    ax.scatter(X[works], Y[works], marker="o", color="tab:green", s=18, label="works")
    ax.scatter(X[~works], Y[~works], marker="x", color="tab:red", s=18, label="fails")
    if line is not None:
        xs = np.geomspace(min(x), max(x), 50)
        ax.loglog(xs, line(xs), "k--", lw=1, label=line_label)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=7, loc="best")
    return ax


def summary_table(measurement: dict, targets=TARGETS) -> list[dict]:
    """Rows ``{"variant", "points", "best error", "cpu at <target>" ...}`` for display."""
    rows = []
    for c in measurement["curves"]:
        row = {"variant": c.label, "points": int(c.error.size),
               "best error": float(np.nanmin(c.error)) if c.error.size else math.nan,
               "failed runs": len(c.failed)}
        for t in targets:
            row[f"cpu at {t:g} [s]"] = cost_at_error(c.error, c.cpu, t)
        rows.append(row)
    return rows


def main(argv=None) -> int:
    """``python -m vibrocontact.work_precision [quantity ...]``: measure and cache the curves."""
    import argparse

    p = argparse.ArgumentParser(description="measure and cache the work-precision curves")
    p.add_argument("quantities", nargs="*", default=list(QUANTITIES))
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--refresh", action="store_true", help="ignore the cache (recompute)")
    a = p.parse_args(argv)
    print(json.dumps(machine()))
    for q in a.quantities:
        if a.refresh:
            from .sweep import clear_cache
            clear_cache(run_point)
            clear_cache(reference_value)
        t0 = time.perf_counter()
        m = measure(q, repeat=a.repeat)
        print(f"\n{q}: reference {m['reference']['value']:.10g} ({m['reference']['kind']}), "
              f"{time.perf_counter() - t0:.1f} s")
        for row in summary_table(m):
            print("  " + ", ".join(f"{k}={v:.3g}" if isinstance(v, float) else f"{k}={v}"
                                   for k, v in row.items()))
        for r in recommend(m):
            print(f"  cheapest to {r['target']:g}: {r['label']} ({r['knob_name']} = "
                  f"{r['knob']:.3g}), {r['cpu']:.3g} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())


# ------------------------------------------------------------------ stability maps

#: The three maps of the chapter: (case in vibrocontact.methods.stability, x = dt values,
#: y = the other parameter's values, its keyword, theory line).
STABILITY_MAPS = {
    "arctan": dict(case="arctan_oscillator_case", key="alpha",
                   dts=np.geomspace(1e-4, 0.3, 12), values=np.geomspace(1e1, 1e5, 9),
                   ylabel="alpha [1/velocity]"),
    "penalty": dict(case="penalty_bounce_case", key="stiffness",
                    dts=np.geomspace(1e-4, 0.3, 12), values=np.geomspace(1e2, 1e6, 9),
                    ylabel="normal stiffness k_N [force/length]"),
    "explicit": dict(case="explicit_bar_case", key="n_elements",
                     dts=np.geomspace(1e-4, 0.1, 12), values=np.array([5, 10, 20, 40, 80, 160]),
                     ylabel="bar elements"),
}


def _map_point(kind: str, dt: float, value: float) -> bool:
    from .methods import stability
    spec = STABILITY_MAPS[kind]
    case = getattr(stability, spec["case"])
    value = int(value) if spec["key"] == "n_elements" else float(value)
    return bool(stability.works(case, float(dt), **{spec["key"]: value}))


def stability_map_data(kind: str, cache_dir=None, use_cache: bool = True,
                       progress: bool = False) -> dict:
    """Works/fails map of ``kind`` (``"arctan"``, ``"penalty"``, ``"explicit"``), cached on disk.

    Returns ``{"dts", "values", "works" (values x dts), "largest_stable_dt" (per value),
    "slope"}``: ``slope`` is the log-log slope of the largest stable dt against the parameter
    (theory: -1 for alpha, -1/2 for k_N, -1 for the number of elements).
    """
    from .methods import stability
    from .sweep import sweep
    spec = STABILITY_MAPS[kind]
    grid = [dict(kind=kind, dt=float(dt), value=float(v)) for v in spec["values"]
            for dt in spec["dts"]]
    out = sweep(_map_point, grid, cache_dir=cache_dir, use_cache=use_cache, progress=progress,
                desc=f"stability map {kind}")
    works = np.array(out.values, bool).reshape(len(spec["values"]), len(spec["dts"]))
    largest = np.full(works.shape[0], math.nan)
    for i, row in enumerate(works):
        for dt, ok in zip(spec["dts"], row):  # ascending: the last dt before the first failure
            if not ok:
                break
            largest[i] = dt
    return dict(kind=kind, dts=spec["dts"], values=spec["values"], works=works,
                largest_stable_dt=largest, key=spec["key"], ylabel=spec["ylabel"],
                slope=stability.power_law_slope(spec["values"], largest))


def project_cache_dir(start=None) -> Path:
    """``.cache/vibrocontact`` at the project root (the first parent of ``start`` (default the
    working directory) holding ``pyproject.toml``), so the book (run from ``book/``), the tests
    and the command share one cache; ``$VIBROCONTACT_CACHE`` overrides."""
    if os.environ.get("VIBROCONTACT_CACHE"):
        return Path(os.environ["VIBROCONTACT_CACHE"])
    here = Path(start or os.getcwd()).resolve()
    for p in (here, *here.parents):
        if (p / "pyproject.toml").exists():
            return p / ".cache" / "vibrocontact"
    return here / ".cache" / "vibrocontact"


def is_cached(quantity: str, cache_dir=None) -> bool:
    """True when the full sweep of ``quantity`` (and its reference) is on disk."""
    from .sweep import cache_key
    root = Path(cache_dir) if cache_dir is not None else project_cache_dir()
    ref_path = root / "reference_value" / f"{cache_key(reference_value, dict(quantity=quantity))}.pkl"
    if not ref_path.exists():
        return False
    import pickle
    with open(ref_path, "rb") as fh:
        reference = pickle.load(fh)
    for label, family, options in family_variants(quantity):
        for k in knob_values(quantity, family):
            p = dict(quantity=quantity, family=family, knob=float(k), options=options, repeat=3,
                     reference=reference)
            if not (root / "run_point" / f"{cache_key(run_point, p)}.pkl").exists():
                return False
    return True
