"""Speed against accuracy: work-precision points of every method family on six quantities.

A *quantity* is one number a user wants from a scene, with a reference value:

* ``"coulomb_stop"``: the Coulomb oscillator (``m = k = 1``, ``F/k = 0.1``, from rest at
  ``x0 = 1.05``) -- its position at ``t = 20`` (it stops at ``-0.05`` at ``5 pi``);
  reference exact (:func:`vibrocontact.exact.coulomb_oscillator`); error relative to ``x0``.
* ``"coulomb_plus_stop"``: the same oscillator with the continuous friction part (20)
  (:data:`COULOMB_PLUS`), family 4's quantity; reference event-driven.
* ``"bar_duration"``, ``"bar_rebound"``: a 20-element bar (21 DOFs, ``L = EA = rhoA = 1``) hits a
  rigid wall at ``v0 = -1`` with a plastic impact of its end node: contact duration and rebound
  velocity (momentum/mass at ``t = 4``), both from one run. Reference: the event-driven solution
  of the same FE model (:func:`vibrocontact.reference.event_driven`); the continuum values
  ``2 L/c``, ``v0`` differ by the mesh error, which no time integrator removes.
* ``"ukp_psi_max"``: the UKP step length ``psi_max`` of the 20-element rod in the paper's case
  (burst of five periods, coast to rest). Reference: event-driven.
* ``"vibromotor_link_step"``: the vibromotor's link step at its first stop (the scene's defaults,
  :data:`vibrocontact.scenes.vibromotor.DEFAULT_PHI_DEG` included). Reference: event-driven
  (Radau inside the pieces: the Rayleigh damping of the high modes is stiff).

Every *variant* of a family (:func:`family_variants`) runs at some values of its accuracy knob
(the time step ``dt`` for the time steppers, ``rtol`` for ``solve_ivp`` and the event-driven
solver); each run gives ``(value, cpu_time)`` and the error ``|value - reference| / scale``. The
CPU time is the integration's own (model set-up and JIT compilation excluded; the best of
``repeat`` runs), the same way for every family, Siconos included (its ``time_per_step_s *
steps``). Two sets of knob values:

* the *full sweep* (:func:`knob_values`): every variant over its whole range; minutes; run it
  with ``python -m vibrocontact.work_precision`` (prints the tables);
* the *build subset* (:data:`BUILD_KNOBS`): a few points per family and quantity, taken from the
  full sweep where each family crosses the target errors, so that the book measures them at every
  build in well under a minute.

Points are measured, never read from a cache: only the reference values (no timings) are cached
through :mod:`vibrocontact.sweep`, and a reference that fails raises (nothing is stored).
:func:`cost_at_error` takes, for a target error, the cheapest *measured* point among the runs
from whose knob on every tighter run stays within the target (no interpolation);
:func:`recommend` picks the cheapest variant per target and :func:`speedup` gives cost ratios
at matched error.

Families: ``"constraint"`` (1, the paper's method), ``"arctan"`` (2), ``"penalty"`` (3),
``"coulomb-plus"`` (4, on ``coulomb_plus_stop``), ``"moreau-jean"`` (5), ``"solve_ivp"`` (6: the
regularised law (3') with a penalty normal law, :func:`vibrocontact.reference.solve_ivp_regularised`
with its lean right-hand side and analytic Jacobian; LSODA, Radau and BDF), ``"event-driven"``
(7) and ``"siconos"`` (Siconos 4.4 Moreau-Jean through ``vibrocontact/siconos_peer.py`` on the
bar and the Coulomb oscillator, :data:`SICONOS_CONFIGURATION`). A run that raises is recorded
with its message (``Curve.failed``).
"""
from __future__ import annotations

import functools
import importlib
import json
import math
import os
import platform
import sys
import time
from dataclasses import dataclass, field

import numpy as np

from . import events, exact, test_problems
from .contact_states import OPEN
from ._paths import SICONOS_PEER as SICONOS_SCRIPT, siconos_python
from .siconos_peer import run as siconos_run  # the one launcher of the Siconos peer
from .integrate import integrate
from .methods import METHODS
from .reference import default_penalty, event_driven, solve_ivp_regularised

QUANTITIES = ("coulomb_stop", "coulomb_plus_stop", "bar_duration", "bar_rebound", "ukp_psi_max",
              "vibromotor_link_step")
#: The errors of the "cheapest method" table.
TARGETS = (1e-2, 1e-3)
#: The errors of the ratios against the peers (UKP and bar).
RATIO_TARGETS = (1e-2, 1e-3, 1e-4)
#: The scene a quantity is read from (the two bar quantities come from the same runs).
SCENE = {"coulomb_stop": "coulomb", "coulomb_plus_stop": "coulomb_plus", "bar_duration": "bar",
         "bar_rebound": "bar", "ukp_psi_max": "ukp", "vibromotor_link_step": "vibromotor"}


COULOMB = dict(x0=1.05, f_over_k=0.1, t_end=20.0)
#: The continuous part (20) of family 4's quantity: beta = 1 keeps the oscillator's slip speeds
#: (up to ~1) on the rising part of the curve; with the default beta = 10 they are far on the
#: falling branch, where the sliding coefficient turns negative and no solver gets through.
COULOMB_PLUS = dict(friction_gamma=0.3, friction_curve=(3 / 7, 4 / 7, 1.0))
BAR = dict(elements=20, speed=1.0, t_end=4.0)
UKP_ELEMENTS = 20
#: Vibromotor: ten periods of the scene at its default parameters (the angle phi included).
VIBROMOTOR_PERIODS = 10

#: How the peers are run (stated in the book and the benchmarks).
SOLVE_IVP_CONFIGURATION = (
    "scipy.integrate.solve_ivp on the first-order form [u, v] of the same FE model; "
    "friction by the regularised law (paper, eq. (3')) with slope alpha, normal rows by a "
    "critically damped penalty spring-dashpot 1000x stiffer than the stiffest mode; a lean "
    "right-hand side (one product with the constant matrix [[0, I], [-M^-1 K, -M^-1 C]] "
    "plus the contact terms, no loop over pairs) and the analytic Jacobian for LSODA, Radau "
    "and BDF (dense: the inverse of a consistent mass matrix is full); atol = rtol x 1e-3 "
    "of the state scale; rtol from 0.1 down, a decade apart; each solver at the tolerance "
    "and alpha that reach a target cheapest with every tighter tolerance")
SICONOS_CONFIGURATION = (
    "Siconos 4.4 (Debian python3-siconos) under the system Python, one BLAS thread: "
    "LagrangianLinearTIDS with dense M and K, MoreauJeanOSI(theta), TimeStepping; the bar's "
    "wall a LagrangianLinearTIR with NewtonImpactNSL(e = 0) and an LCP by Lemke, the "
    "oscillator's friction a velocity-level RelayNSL solved as a Relay; time = the timed "
    "step loop (model set-up and the first step excluded), median of the repeats")


# the scene modules, loaded when a scene quantity runs (``vibrocontact.scenes.ukp`` as an
# attribute is the scene function of the same name, hence import_module)
def _ukp_module():
    return importlib.import_module("vibrocontact.scenes.ukp")


def _vibromotor_module():
    return importlib.import_module("vibrocontact.scenes.vibromotor")


# ------------------------------------------------------------------ the scenes as models


def coulomb_problem(continuous: bool = False):
    """``(model, contacts, u0, v0, t_end)`` of the Coulomb oscillator quantity; with
    ``continuous``, the friction law has the continuous part :data:`COULOMB_PLUS` (family 4)."""
    setup = test_problems.coulomb_oscillator(x0=COULOMB["x0"], f_over_k=COULOMB["f_over_k"],
                                             continuous=COULOMB_PLUS if continuous else None)
    return setup._replace(t_end=COULOMB["t_end"])


def bar_problem(elements: int = BAR["elements"]):
    """``(model, contacts, u0, v0, t_end)`` of the bar hitting the wall (``u_0 >= 0``)."""
    return test_problems.bar_on_wall(elements=elements, speed=BAR["speed"], t_end=BAR["t_end"])


def bar_outputs(t, state_closed, momentum_over_mass, gap=None, velocity=None, force=None,
                lag=0.0):
    """Contact duration and rebound velocity (the last momentum/mass) from a bar run's histories.

    The duration runs from the impact to the release, each located inside its step
    (:mod:`vibrocontact.events`): the impact by free flight from the open sample before it
    (with the end node's ``gap`` and ``velocity``), the release where the line through the
    last two positive samples of the wall's ``force`` reaches zero (``lag``: they stand at
    ``t - lag``; half a step for step means). Without those histories they are the first closed
    and the first open sample after the last closed one. Every family's output goes through
    this same estimate (Siconos' too).
    """
    closed = np.nonzero(state_closed)[0]
    if closed.size == 0 or closed[-1] + 1 >= t.size:
        return math.inf, float(momentum_over_mass[-1])
    first, k = closed[0], closed[-1] + 1
    impact, release = t[first], t[k]
    if gap is not None and first > 0:
        impact = events.impact_instant(t[first - 1], t[first] - t[first - 1],
                                       float(gap[first - 1]), float(velocity[first - 1]))
    if force is not None:
        release = events.vanishing_at(t, force, k, k >= 2 and bool(state_closed[k - 2]), lag)
    return float(release - impact), float(momentum_over_mass[-1])


def vibromotor_setup():
    """The vibromotor scene of the quantity: its defaults, the angle ``phi`` included."""
    V = _vibromotor_module()
    return V.setup(phi=math.radians(V.DEFAULT_PHI_DEG))


# ------------------------------------------------------------------ references


@functools.lru_cache(maxsize=None)
def _bar_reference() -> tuple:
    """``(duration, rebound, impacts)`` of the event-driven bar (one run for both quantities)."""
    model, contacts, u0, v0, t_end = bar_problem()
    res = event_driven(model, contacts, u0, v0, t_end, rtol=1e-12)
    releases = [e["t"] for e in res.events if e["kind"] == "release"]
    M = model.M
    return (float(releases[-1]), float((M @ res.v[-1]).sum() / M.sum()),
            int(sum(e["kind"] == "impact" for e in res.events)))


def reference_value(quantity: str) -> dict:
    """Reference value of a quantity: ``{"value", "kind", "scale", ...}`` (error = |x - value|
    / scale), a plain dict of numbers and strings. Event-driven references take up to a few
    seconds (cached on disk by :func:`cached_reference`); a failure raises."""
    if quantity == "coulomb_stop":
        _, t_stop, x_stop = exact.coulomb_oscillator(COULOMB["x0"], 1.0, COULOMB["f_over_k"])
        return dict(value=float(x_stop), kind="exact", scale=COULOMB["x0"],
                    stop_time=float(t_stop))
    if quantity == "coulomb_plus_stop":
        model, contacts, u0, v0, t_end = coulomb_problem(continuous=True)
        res = event_driven(model, contacts, u0, v0, t_end, rtol=1e-12)
        return dict(value=float(res.u[-1, 0]), kind="event-driven", scale=COULOMB["x0"],
                    events=len(res.events))
    if quantity in ("bar_duration", "bar_rebound"):
        duration, rebound, impacts = _bar_reference()
        T, v_ex = exact.bar_wall_impact(1.0, 1.0, BAR["speed"])
        value = duration if quantity == "bar_duration" else rebound
        continuum = T if quantity == "bar_duration" else v_ex
        return dict(value=value, kind="event-driven (same FE model)", scale=abs(value),
                    continuum=float(continuum), impacts=impacts)
    if quantity == "ukp_psi_max":
        U = _ukp_module()
        model, contacts, burst = U.ukp_model(elements=UKP_ELEMENTS)
        # the first lasting stop comes about 30 time units after the burst: a horizon of 60
        # (twice that) is enough and checked; the full 400 of the scene only if it is not
        for horizon in (60.0, 400.0):
            res = event_driven(model, contacts, np.zeros(model.n), np.zeros(model.n),
                               burst + horizon, rtol=1e-10, breakpoints=[burst])
            disp = 0.5 * (res.u[:, 0] + res.u[:, -1])
            _, psi, t_max, _, _ = U.step_characteristics(res.t, disp, res.state[:, 0],
                                                         res.state[:, 1], 2 * math.pi, False)
            if np.isfinite(psi):
                break
        if not np.isfinite(psi):
            raise RuntimeError("the event-driven UKP reference found no stop")
        return dict(value=float(psi), kind="event-driven", scale=abs(float(psi)),
                    t_max=float(t_max), events=len(res.events))
    if quantity == "vibromotor_link_step":
        sc = vibromotor_setup()
        link = sc.link
        res = event_driven(sc.model, [sc.contact], sc.u_static, np.zeros(sc.model.n),
                           VIBROMOTOR_PERIODS * sc.period, method="Radau", rtol=1e-10,
                           watch={"link_velocity": lambda t, u, v: v[link]})
        first = next((t, u) for t, u, _ in res.watch["link_velocity"] if t > 1e-9 * sc.period)
        value = float(first[1][link] / sc.u_p)
        return dict(value=value, kind="event-driven (Radau)", scale=abs(value),
                    first_stop_time=float(first[0] / sc.period))
    raise ValueError(f"unknown quantity {quantity!r}; choose from {QUANTITIES}")


def cached_reference(quantity: str, cache_dir=None, use_cache: bool = True) -> dict:
    """:func:`reference_value`, cached on disk (a value, no timing)."""
    from .sweep import sweep
    return sweep(reference_value, [dict(quantity=quantity)], cache_dir=cache_dir,
                 use_cache=use_cache, progress=False).values[0]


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


def _bar_values(model, res, closed) -> dict:
    M = model.M
    d, r = bar_outputs(res.t, closed, (res.v @ M).sum(axis=1) / M.sum(), res.u[:, 0],
                       res.v[:, 0], res.normal_force[:, 0], events.force_lag(res))
    return {"bar_duration": d, "bar_rebound": r}


def _ukp_psi(res, ended_at_rest: bool) -> float:
    U = _ukp_module()
    disp = 0.5 * (res.u[:, 0] + res.u[:, -1])
    _, psi, *_ = U.step_characteristics(res.t, disp, res.state[:, 0], res.state[:, 1],
                                        2 * math.pi, ended_at_rest)
    return psi


def _vibromotor_step(sc, res) -> float:
    V = _vibromotor_module()
    _, _, x = V.link_first_stop(res.t / sc.period, res.u[:, sc.link] / sc.u_p,
                                res.v[:, sc.link] * sc.period / sc.u_p)
    return x


def _integrate_scene(scene: str, method: str, dt: float, options: dict):
    """``({quantity: value}, cpu)`` of a time-stepping family (``integrate(..., method)``)."""
    if scene in ("coulomb", "coulomb_plus"):
        model, contacts, u0, v0, t_end = coulomb_problem(scene == "coulomb_plus")
        opts = _stiffness_options(method, options, tangent=1e3)  # k_k = 1000 k
        res = integrate(model, contacts, u0, v0, t_end, dt, method=method, **opts)
        return {f"{scene}_stop": float(res.u[-1, 0])}, res.stats["wall_time"]
    if scene == "bar":
        model, contacts, u0, v0, t_end = bar_problem()
        opts = _stiffness_options(method, options,
                                  normal=lambda: default_penalty(model, contacts)[0][0])
        res = integrate(model, contacts, u0, v0, t_end, dt, method=method, **opts)
        return _bar_values(model, res, res.state[:, 0] != OPEN), res.stats["wall_time"]
    if scene == "ukp":
        U = _ukp_module()
        if method == "constraint" and not options:  # the scene's own runner
            run = U.ukp(elements=UKP_ELEMENTS, dt=dt)
            return {"ukp_psi_max": run.psi_max}, run.result.stats["wall_time"]
        model, contacts, burst = U.ukp_model(elements=UKP_ELEMENTS)
        opts = _stiffness_options(method, options, tangent=100.0)
        res = integrate(model, contacts, np.zeros(model.n), np.zeros(model.n), burst + 400.0, dt,
                        method=method, stop_at_rest=burst,
                        rest_velocity=U.DEFAULT_REST_VELOCITY, **opts)
        return {"ukp_psi_max": _ukp_psi(res, res.status == 1)}, res.stats["wall_time"]
    if scene == "vibromotor":
        sc = vibromotor_setup()
        k_normal = float(default_penalty(sc.model, [sc.contact])[0][0])
        opts = _stiffness_options(method, options, normal=k_normal, tangent=k_normal)
        span = VIBROMOTOR_PERIODS * sc.period
        steps = max(int(round(span / dt)), 1)
        res = integrate(sc.model, [sc.contact], sc.u_static, np.zeros(sc.model.n), span,
                        span / steps, method=method, **opts)
        return {"vibromotor_link_step": _vibromotor_step(sc, res)}, res.stats["wall_time"]
    raise ValueError(f"unknown scene {scene!r}")


def _solve_ivp_scene(scene: str, rtol: float, options: dict, horizon: float | None = None):
    """``({quantity: value}, cpu)`` of family 6 (:func:`solve_ivp_regularised`).

    ``atol`` is ``rtol * 1e-3`` times the scale of each half of the state (displacements,
    velocities) of the scene; ``horizon``: the UKP's run length (the regularised rod creeps
    for ever, so it runs to the reference's stop plus two hold periods)."""
    kw = dict(alpha=float(options["alpha"]), method=options.get("method", "LSODA"), rtol=rtol,
              jacobian=bool(options.get("jacobian", True)))
    if scene in ("coulomb", "coulomb_plus"):
        model, contacts, u0, v0, t_end = coulomb_problem(scene == "coulomb_plus")
        res = solve_ivp_regularised(model, contacts, u0, v0, t_end, atol=rtol * 1e-3, **kw)
        return {f"{scene}_stop": float(res.u[-1, 0])}, res.stats["wall_time"]
    if scene == "bar":
        model, contacts, u0, v0, t_end = bar_problem()
        res = solve_ivp_regularised(model, contacts, u0, v0, t_end, atol=rtol * 1e-3, **kw)
        return _bar_values(model, res, res.normal_force[:, 0] > 0), res.stats["wall_time"]
    if scene == "ukp":
        U = _ukp_module()
        model, contacts, burst = U.ukp_model(elements=UKP_ELEMENTS)
        t_end = (horizon if horizon is not None else burst + 60.0) + 4 * math.pi
        res = solve_ivp_regularised(model, contacts, np.zeros(model.n), np.zeros(model.n),
                                    t_end, atol=rtol * 1e-3, **kw)
        return {"ukp_psi_max": _ukp_psi(res, False)}, res.stats["wall_time"]
    if scene == "vibromotor":
        sc = vibromotor_setup()
        n = sc.model.n
        atol = rtol * 1e-3 * np.r_[np.full(n, sc.u_p), np.full(n, sc.u_p / sc.period)]
        res = solve_ivp_regularised(sc.model, [sc.contact], sc.u_static, np.zeros(n),
                                    VIBROMOTOR_PERIODS * sc.period, atol=atol, **kw)
        return {"vibromotor_link_step": _vibromotor_step(sc, res)}, res.stats["wall_time"]
    raise ValueError(f"unknown scene {scene!r}")


def _event_driven_scene(scene: str, rtol: float):
    """``({quantity: value}, cpu)`` of family 7 at tolerance ``rtol``."""
    if scene in ("coulomb", "coulomb_plus"):
        model, contacts, u0, v0, t_end = coulomb_problem(scene == "coulomb_plus")
        res = event_driven(model, contacts, u0, v0, t_end, rtol=rtol)
        return {f"{scene}_stop": float(res.u[-1, 0])}, res.stats["wall_time"]
    if scene == "bar":
        model, contacts, u0, v0, t_end = bar_problem()
        res = event_driven(model, contacts, u0, v0, t_end, rtol=rtol)
        releases = [e["t"] for e in res.events if e["kind"] == "release"]
        M = model.M
        return ({"bar_duration": releases[-1] if releases else math.inf,
                 "bar_rebound": float((M @ res.v[-1]).sum() / M.sum())},
                res.stats["wall_time"])
    if scene == "ukp":
        U = _ukp_module()
        model, contacts, burst = U.ukp_model(elements=UKP_ELEMENTS)
        res = event_driven(model, contacts, np.zeros(model.n), np.zeros(model.n), burst + 60.0,
                           rtol=rtol, breakpoints=[burst])
        return {"ukp_psi_max": _ukp_psi(res, False)}, res.stats["wall_time"]
    if scene == "vibromotor":
        sc = vibromotor_setup()
        link = sc.link
        res = event_driven(sc.model, [sc.contact], sc.u_static, np.zeros(sc.model.n),
                           VIBROMOTOR_PERIODS * sc.period, method="Radau", rtol=rtol,
                           watch={"v": lambda t, u, v: v[link]})
        first = next(u for t, u, _ in res.watch["v"] if t > 1e-9 * sc.period)
        return {"vibromotor_link_step": float(first[link] / sc.u_p)}, res.stats["wall_time"]
    raise ValueError(f"unknown scene {scene!r}")


def siconos_available() -> tuple[bool, str]:
    """Can the Siconos interpreter run the peer? ``(available, reason)``; asked afresh at every
    call (an absent Siconos is never remembered)."""
    python = siconos_python()
    if not (os.path.exists(python) and SICONOS_SCRIPT.exists()):
        return False, f"{python} or {SICONOS_SCRIPT.name} missing"
    out = siconos_run("coulomb", 0.5, t_end=1.0, repeat=1)
    if out is None or not out.get("available"):
        return False, (out or {}).get("reason", "the peer script failed")
    return True, f"Siconos {out.get('siconos_package_version', out.get('siconos_version'))}"


def _siconos_scene(scene: str, dt: float, repeat: int, theta: float = 0.5):
    """``({quantity: value}, cpu)`` of the Siconos peer (coulomb and bar only)."""
    if scene == "coulomb":
        out = siconos_run("coulomb", dt, t_end=COULOMB["t_end"], repeat=repeat,
                          x0=COULOMB["x0"], friction=COULOMB["f_over_k"], theta=theta)
        if not out or not out.get("available"):
            raise RuntimeError("Siconos not available" + (f": {out['reason']}" if out else ""))
        o = out["outputs"]
        values = {"coulomb_stop": o.get("position_at_t_end", o.get("stop_position"))}
    elif scene == "bar":
        out = siconos_run("bar", dt, t_end=BAR["t_end"], repeat=repeat, dofs=BAR["elements"] + 1,
                          theta=theta)
        if not out or not out.get("available"):
            raise RuntimeError("Siconos not available" + (f": {out['reason']}" if out else ""))
        o = out["outputs"]
        if o.get("release_window") is None:
            duration = math.inf  # never released
        else:  # the release located in its step as for every family: bar_outputs
            w = o["release_window"]  # the impact is the start of the first step with an impulse
            duration = bar_outputs(np.array([o["first_contact_time"]] + w["t"]),
                                   np.array([True] + w["closed"]), np.zeros(4),
                                   force=np.array([0.0] + w["force"]), lag=0.5 * dt)[0]
        values = {"bar_duration": duration, "bar_rebound": o["rebound_velocity"]}
    else:
        raise ValueError(f"the Siconos peer has no case for {scene!r}")
    return {k: float(v) for k, v in values.items()}, float(out["time_per_step_s"] * out["steps"])


# ------------------------------------------------------------------ variants and knobs

#: The full sweep of the time step per scene (``dt`` in the scene's time unit).
_DT = {
    "coulomb": np.geomspace(0.2, 2e-4, 11),
    "coulomb_plus": np.geomspace(0.2, 2e-4, 11),
    "bar": np.geomspace(0.05, 5e-5, 10),
    "ukp": 2 * math.pi / np.array([25, 50, 100, 200, 400, 800, 1600, 3200, 6400]),
}
_RTOL = np.geomspace(1e-3, 1e-10, 8)
#: The alphas of the solve_ivp variants (the bar has no friction: one alpha).
SOLVE_IVP_ALPHAS = (1e3, 1e4, 1e5)
SOLVE_IVP_METHODS = ("LSODA", "Radau", "BDF")


_VM_STEPS = (50, 100, 200, 500, 1000, 2000, 4000, 8000, 16000)


def _vibromotor_dts(steps=_VM_STEPS) -> np.ndarray:
    period = _vibromotor_module().setup().period
    return VIBROMOTOR_PERIODS * period / np.asarray(steps, float)


def knob_values(quantity: str, family: str) -> np.ndarray:
    """The full sweep of the accuracy knob (``dt`` or ``rtol``) of ``family`` on ``quantity``."""
    scene = SCENE[quantity]
    if family == "event-driven":
        return _RTOL.copy()
    if family == "solve_ivp":
        # from rtol = 0.1: on the bar LSODA already reaches 1e-3 there, and its cheapest run
        # can be at a loose tolerance; the scenes' stiff ODEs get very slow below 1e-7
        return np.geomspace(1e-1, 1e-8, 8) if scene in ("coulomb", "coulomb_plus", "bar") \
            else np.geomspace(1e-1, 1e-7, 7)
    if scene == "vibromotor":
        return _vibromotor_dts()
    if family == "siconos" and scene == "bar":
        return np.geomspace(0.02, 1e-4, 7)  # Siconos is dense O(N^2) per step: not below 1e-4
    return _DT[scene].copy()


def _solve_ivp_label(method: str, alpha: float, jacobian: bool = True) -> str:
    return f"solve_ivp {method} alpha={alpha:g}" + ("" if jacobian else " no Jacobian")


def family_variants(quantity: str) -> list[tuple[str, str, dict]]:
    """``(label, family, options)`` of every variant of the full sweep on ``quantity``. On
    ``coulomb_plus_stop`` the constraint runner is family 4 ("coulomb-plus"); the families
    without a continuous friction part are run too and record that they refuse it."""
    scene = SCENE.get(quantity)
    if scene is None:
        raise ValueError(f"unknown quantity {quantity!r}; choose from {QUANTITIES}")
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
    alphas = SOLVE_IVP_ALPHAS[:1] if scene == "bar" else SOLVE_IVP_ALPHAS
    for method in SOLVE_IVP_METHODS:
        for alpha in alphas:
            variants.append((_solve_ivp_label(method, alpha), "solve_ivp",
                             dict(alpha=alpha, method=method)))
    variants.append(("event-driven", "event-driven", {}))
    if scene in ("coulomb", "bar"):
        variants.append(("siconos", "siconos", dict(theta=0.5)))
        variants.append(("siconos theta=1", "siconos", dict(theta=1.0)))
    return variants


#: The build subset: ``{quantity: {label: knob values}}``, a few points per family where the
#: full sweep (``python -m vibrocontact.work_precision``) shows it crossing the target errors.
#: Only variants listed here are measured at build time. The solve_ivp points are those of
#: :func:`suggest_build_knobs` on a full sweep (``--suggest``), for the variants within 1.3x of
#: the cheapest peer at a target (and a few more for the chart).
_P = 2 * math.pi  # the UKP's drive period
BUILD_KNOBS: dict = {
    "coulomb_stop": {
        "constraint": list(_DT["coulomb"][:8]), "moreau-jean": list(_DT["coulomb"][:8]),
        "penalty": list(_DT["coulomb"][2::3]), "arctan alpha=100000": list(_DT["coulomb"][4::2]),
        "solve_ivp LSODA alpha=1000": [1e-4, 1e-5],
        "solve_ivp LSODA alpha=10000": [1e-3, 1e-4, 1e-5, 1e-6],
        "solve_ivp LSODA alpha=100000": [1e-3, 1e-5], "solve_ivp Radau alpha=100000": [1e-2, 1e-4],
        "solve_ivp BDF alpha=100000": [1e-3, 1e-4, 1e-5], "event-driven": [1e-4, 1e-8],
        "siconos": list(_DT["coulomb"][:7:2])},
    "coulomb_plus_stop": {
        "coulomb-plus": list(_DT["coulomb_plus"][:8]), "moreau-jean": [0.01], "penalty": [0.01],
        "solve_ivp LSODA alpha=1000": [0.1], "solve_ivp LSODA alpha=10000": [1e-3, 1e-4, 1e-5],
        "solve_ivp LSODA alpha=100000": [1e-3, 1e-4, 1e-5, 1e-6],
        "solve_ivp Radau alpha=10000": [0.1, 1e-3], "event-driven": [1e-4, 1e-8]},
    "bar_duration": {
        "constraint": list(_DT["bar"][:8]), "moreau-jean": list(_DT["bar"][:9]),
        "penalty": list(_DT["bar"][3:8:2]),
        "solve_ivp LSODA alpha=1000": [0.1, 1e-2, 1e-3, 1e-4],
        "solve_ivp Radau alpha=1000": [1e-2, 1e-3],
        "solve_ivp BDF alpha=1000": [0.1, 1e-2, 1e-3, 1e-4],
        "event-driven": [1e-4, 1e-7],
        "siconos": [0.02 * (1e-4 / 0.02) ** (k / 6) for k in (1, 3, 5, 6)]},
    "ukp_psi_max": {
        "constraint": [_P / s for s in (25, 50, 100, 200, 400, 800, 1600, 3200)],
        "moreau-jean": [_P / s for s in (25, 50, 100, 200, 400, 800, 1600, 3200)],
        "penalty": [_P / s for s in (100, 400, 1600)],
        "arctan alpha=1000": [_P / s for s in (100, 400)],
        "solve_ivp LSODA alpha=1000": [1e-2, 1e-3],
        "solve_ivp LSODA alpha=10000": [1e-2, 1e-3, 1e-4],
        "solve_ivp LSODA alpha=100000": [1e-3, 1e-4]},
    # the vibromotor's time steppers: numbers of steps over the run (dt set from the period)
    "vibromotor_link_step": {
        "constraint": ("steps", _VM_STEPS[:-1]), "moreau-jean": ("steps", _VM_STEPS),
        "penalty": ("steps", (500, 2000, 4000)), "arctan alpha=1000": ("steps", (1000, 4000)),
        "solve_ivp LSODA alpha=1000": [1e-2, 1e-3],
        "solve_ivp LSODA alpha=10000": [0.1, 1e-2, 1e-4],
        "solve_ivp LSODA alpha=100000": [1e-3, 1e-4, 1e-5, 1e-6],
        "solve_ivp Radau alpha=1000": [1e-2], "event-driven": [1e-4, 1e-6]},
}
BUILD_KNOBS["bar_rebound"] = BUILD_KNOBS["bar_duration"]


def build_variants(quantity: str) -> tuple[list, dict]:
    """``(labels, knobs)`` of the build subset of ``quantity`` (for :func:`measure`)."""
    knobs = {k: (_vibromotor_dts(v[1]) if isinstance(v, tuple) and v[0] == "steps" else v)
             for k, v in BUILD_KNOBS[quantity].items()}
    known = {label for label, _, _ in family_variants(quantity)}
    labels = [label for label in knobs if label in known]
    return labels, {k: np.asarray(v, float) for k, v in knobs.items() if k in known}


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


#: Runs of this process, so that the two bar quantities share their runs (timings measured in
#: this process only; never written to disk).
_RUNS: dict = {}
_WARM: set = set()


def run_scene(scene: str, family: str, knob: float, options: dict | None = None,
              repeat: int = 3, horizon: float | None = None, memo: bool = False) -> dict:
    """One run of a family on a scene: ``{"values": {quantity: value}, "cpu": s}`` or
    ``{"failed": message}``. ``memo``: reuse a run of this process with the same arguments."""
    options = dict(options or {})
    key = json.dumps([scene, family, float(knob), options, int(repeat), horizon],
                     sort_keys=True, default=str)
    if memo and key in _RUNS:
        return _RUNS[key]
    try:
        if family == "solve_ivp":
            values, cpu = _solve_ivp_scene(scene, knob, options, horizon)
        elif family == "event-driven":
            values, cpu = _event_driven_scene(scene, knob)
        elif family == "siconos":
            values, cpu = _siconos_scene(scene, knob, repeat, options.get("theta", 0.5))

        else:
            if family not in METHODS:
                return dict(failed=f"method {family!r} not available")
            warm = json.dumps([scene, family, options], sort_keys=True, default=str)
            if warm not in _WARM:  # warm-up: the JIT compile (or cache load) of the family
                _integrate_scene(scene, family, knob, options)
                _WARM.add(warm)
            values, cpu = _best_time(lambda: _integrate_scene(scene, family, knob, options),
                                     repeat)
    except Exception as err:  # a family that cannot run records why
        return dict(failed=f"{type(err).__name__}: {err}")
    out = dict(values={k: float(v) for k, v in values.items()}, cpu=float(cpu))
    if memo:
        _RUNS[key] = out
    return out


def run_point(quantity: str, family: str, knob: float, options: dict | None = None,
              repeat: int = 3, reference: dict | None = None, memo: bool = False) -> dict:
    """One run: ``{"value", "cpu", "error"}`` (``error`` with a ``reference``) or
    ``{"failed": message}``."""
    horizon = None
    if SCENE.get(quantity) == "ukp" and reference is not None and "t_max" in reference:
        horizon = reference["t_max"]
    if quantity not in SCENE:
        raise ValueError(f"unknown quantity {quantity!r}; choose from {QUANTITIES}")
    out = run_scene(SCENE[quantity], family, knob, options, repeat, horizon, memo)
    if "failed" in out:
        return dict(failed=out["failed"])
    value = out["values"][quantity]
    point = dict(value=value, cpu=out["cpu"])
    if reference is not None:
        point["error"] = float(abs(value - reference["value"]) / reference["scale"]) \
            if np.isfinite(value) else math.inf
    return point


def measure(quantity: str, variants=None, reference: dict | None = None, repeat: int = 3,
            knobs: dict | None = None, progress: bool = True, cache_dir=None,
            use_cache: bool = True, subset: str = "full") -> dict:
    """Work-precision curves of ``quantity``: ``{"quantity", "reference", "curves": [Curve]}``.

    ``subset``: ``"full"`` (every variant over :func:`knob_values`) or ``"build"``
    (:data:`BUILD_KNOBS`); ``variants``: a subset of the labels; ``knobs``: ``{label: knob
    values}`` overriding the sweeps. Every point is measured now (timings are never cached;
    only the reference is, through ``cache_dir`` / ``use_cache``), one after the other on one
    core, with a progress bar per variant.
    """
    from tqdm.auto import tqdm

    if subset not in ("full", "build"):
        raise ValueError(f"subset must be 'full' or 'build', got {subset!r}")
    if reference is None:
        reference = cached_reference(quantity, cache_dir=cache_dir, use_cache=use_cache)
    if subset == "build":
        labels, build_knobs = build_variants(quantity)
        variants = labels if variants is None else [v for v in variants if v in labels]
        knobs = {**build_knobs, **(knobs or {})}
    curves = []
    for label, family, options in family_variants(quantity):
        if variants is not None and label not in variants:
            continue
        values = np.asarray((knobs or {}).get(label, knob_values(quantity, family)), float)
        ok, failed = [], []
        for k in tqdm(values, desc=f"{quantity}: {label}", disable=not progress, leave=False):
            # Siconos: one timed run after its physics run in the build subset (its long step
            # loops are steady; each repeat is a full run in a subprocess)
            rep = 1 if (family == "siconos" and subset == "build") else repeat
            p = run_point(quantity, family, float(k), options, rep, reference, memo=True)
            (failed.append((float(k), p["failed"])) if "failed" in p else ok.append((k, p)))
        arr = lambda key: np.array([p[key] for _, p in ok], dtype=float)  # noqa: E731
        curves.append(Curve(quantity, label, family, options,
                            "rtol" if family in ("solve_ivp", "event-driven") else "dt",
                            np.array([k for k, _ in ok], float), arr("value"), arr("error"),
                            arr("cpu"), failed))
    return dict(quantity=quantity, reference=reference, curves=curves)


# ------------------------------------------------------------------ reading the curves


def _reliable_tail(error, knob, target: float) -> np.ndarray:
    """Indices of the runs at or below the loosest knob (dt or rtol) from which every tighter
    run of the curve reaches ``error <= target``; empty if the tightest run misses it. A run
    whose error is not finite counts as missing the target (runs that raised are not points of
    the curve: ``Curve.failed``)."""
    error, knob = np.asarray(error, float), np.asarray(knob, float)
    order = np.argsort(-knob, kind="stable")  # loosest first
    miss = np.nonzero(~(error[order] <= target))[0]
    return order[miss[-1] + 1:] if miss.size else order


def point_at_error(error, cpu, target: float, knob) -> int | None:
    """Index of the cheapest *measured* run among those that reach ``error <= target`` with
    every tighter knob (:func:`_reliable_tail`), so a loose run that reaches the target by luck
    (an error that changes sign on the way) does not count while a tighter one misses it.

    The runs are read in the order of the knob, not of their cost: a stiff ODE solver can cost
    *more* at a loose tolerance than at a tight one, and ordering by noisy CPU times would let a
    point near in cost but loose in tolerance veto the tighter ones. None if the tightest run
    misses the target."""
    cpu = np.asarray(cpu, float)
    tail = _reliable_tail(error, knob, target)
    tail = tail[np.isfinite(cpu[tail]) & (cpu[tail] > 0)]
    return int(tail[np.argmin(cpu[tail])]) if tail.size else None


def cost_at_error(error, cpu, target: float, knob) -> float:
    """CPU time of :func:`point_at_error` (a measured point, no interpolation); NaN if none."""
    i = point_at_error(error, cpu, target, knob)
    return math.nan if i is None else float(np.asarray(cpu, float)[i])


def knob_at_error(error, knob, target: float) -> float:
    """Largest knob (dt or rtol) of the curve whose error is at or below ``target`` from there
    on (every smaller knob also reaches it); NaN if none."""
    tail = _reliable_tail(error, knob, target)
    return float(np.asarray(knob, float)[tail[0]]) if tail.size else math.nan


def recommend(measurement: dict, targets=TARGETS) -> list[dict]:
    """Per target error: every curve's cost (:func:`cost_at_error`) and the cheapest.

    Returns a list of ``{"target", "label", "family", "cpu", "knob_name", "knob", "error",
    "costs": {label: cpu}}`` (``label`` None when no variant reaches the target); ``knob`` and
    ``error`` are those of the winning measured point."""
    out = []
    for target in targets:
        costs = {c.label: cost_at_error(c.error, c.cpu, target, c.knob)
                 for c in measurement["curves"]}
        finite = {k: v for k, v in costs.items() if np.isfinite(v)}
        best = min(finite, key=finite.get) if finite else None
        curve = next((c for c in measurement["curves"] if c.label == best), None)
        i = point_at_error(curve.error, curve.cpu, target, curve.knob) if curve else None
        out.append(dict(target=target, label=best, family=curve.family if curve else None,
                        cpu=finite.get(best, math.nan),
                        knob_name=curve.knob_name if curve else None,
                        knob=float(curve.knob[i]) if curve else math.nan,
                        error=float(curve.error[i]) if curve else math.nan, costs=costs))
    return out


def speedup(measurement: dict, fast: str, slow: str, target: float) -> float:
    """``cost(slow) / cost(fast)`` at matched error ``target`` (both at a measured point that
    reaches it, :func:`cost_at_error`); NaN if either never reaches it."""
    curves = {c.label: c for c in measurement["curves"]}
    if fast not in curves or slow not in curves:
        return math.nan
    a = cost_at_error(curves[fast].error, curves[fast].cpu, target,
                      curves[fast].knob)
    b = cost_at_error(curves[slow].error, curves[slow].cpu, target,
                      curves[slow].knob)
    return b / a if np.isfinite(a) and np.isfinite(b) and a > 0 else math.nan


def cheapest_of_family(measurement: dict, family: str, target: float) -> tuple[str, float]:
    """The variant of ``family`` (e.g. every solve_ivp setting) cheapest at ``target``:
    ``(label, cpu)``, ``(None, nan)`` if none reaches it."""
    best = (None, math.nan)
    for c in measurement["curves"]:
        if c.family != family:
            continue
        cost = cost_at_error(c.error, c.cpu, target, c.knob)
        if np.isfinite(cost) and not (np.isfinite(best[1]) and best[1] <= cost):
            best = (c.label, cost)
    return best


def default_label(measurement: dict) -> str:
    """The label of the paper's method on this quantity (family 1, or 4 on its quantity)."""
    return "coulomb-plus" if measurement["quantity"] == "coulomb_plus_stop" else "constraint"


def peer_ratios(measurement: dict, targets=RATIO_TARGETS) -> list[dict]:
    """Per target: the default method's cost and its ratios against the cheapest solve_ivp
    variant and against Siconos (cheapest variant), at matched error from measured points.

    Rows ``{"target", "default_cpu", "solve_ivp", "solve_ivp_cpu", "solve_ivp_ratio",
    "siconos", "siconos_cpu", "siconos_ratio"}`` (NaN / None where a solver does not reach
    the target or was not run)."""
    ours = default_label(measurement)
    curve = next((c for c in measurement["curves"] if c.label == ours), None)
    rows = []
    for target in targets:
        mine = cost_at_error(curve.error, curve.cpu, target, curve.knob) if curve else math.nan
        row = dict(target=target, default_cpu=mine)
        for family in ("solve_ivp", "siconos"):
            label, cost = cheapest_of_family(measurement, family, target)
            row[family], row[f"{family}_cpu"] = label, cost
            row[f"{family}_ratio"] = cost / mine if np.isfinite(cost) and mine > 0 else math.nan
        rows.append(row)
    return rows


#: Cost ratios below this are ties: runs of a millisecond vary by tens of percent between
#: builds on a shared machine.
TIE = 1.25


def cheapest_summary(measurements: dict, targets=TARGETS, tie: float = TIE) -> dict:
    """The "cheapest method per quantity and target" table of the book, computed.

    Returns ``{"rows": [[quantity, target, label, "knob = value", cpu ms, paper's ms], ...]
    (strings), "winners": {family: count}, "clear": {family: count of wins by more than
    ``tie`` over every other family}, "ties": count, "cases": count reached}``.
    """
    rows, winners, clear, ties = [], {}, {}, 0
    for q, m in measurements.items():
        own = default_label(m)
        family_of = {c.label: c.family for c in m["curves"]}
        for r in recommend(m, targets):
            if r["label"] is None:
                rows.append([f"`{q}`", f"{r['target']:.1%}", "none reached it", "", "", ""])
                continue
            mine = r["costs"].get(own, math.nan)
            winners[r["family"]] = winners.get(r["family"], 0) + 1
            others = [v for k, v in r["costs"].items()
                      if np.isfinite(v) and family_of[k] != r["family"]]
            if others and min(others) < tie * r["cpu"]:
                ties += 1
            else:
                clear[r["family"]] = clear.get(r["family"], 0) + 1
            rows.append([f"`{q}`", f"{r['target']:.1%}", r["label"],
                         f"{r['knob_name']} = {r['knob']:.3g}", f"{r['cpu'] * 1e3:.3g}",
                         f"{mine * 1e3:.3g}" if np.isfinite(mine) else "not reached"])
    return dict(rows=rows, winners=winners, clear=clear, ties=ties,
                cases=sum(winners.values()))


def family_comparison(measurements: dict, family: str = "moreau-jean", targets=TARGETS,
                      tie: float = TIE) -> list[str]:
    """One phrase per quantity and target: ``family`` against the paper's method at matched
    error ("2.1x cheaper", "about as cheap", "does not reach it", ...)."""
    out = []
    for q, m in measurements.items():
        own = default_label(m)
        mine = next((c for c in m["curves"] if c.family == family), None)
        for target in targets:
            ratio = speedup(m, mine.label, own, target) if mine is not None else math.nan
            head = f"`{q}` at {target:.1%}: "
            if np.isfinite(ratio):
                factor = max(ratio, 1 / ratio)
                word = "cheaper" if ratio > 1 else "dearer"
                out.append(head + (f"{factor:.1f}x {word}" if factor >= tie
                                   else f"about as cheap (within {tie - 1:.0%})"))
            elif mine is None or not mine.error.size:
                out.append(head + "cannot run it (see the failed runs)")
            elif np.isfinite(cost_at_error(mine.error, mine.cpu, target, mine.knob)):
                out.append(head + "the paper's method does not reach it")
            else:
                out.append(head + "does not reach it")
    return out


def peer_ratio_rows(measurements: dict, quantities=("ukp_psi_max", "bar_duration",
                                                    "bar_rebound"),
                    targets=RATIO_TARGETS, siconos_ok: bool = True) -> list[list[str]]:
    """Rows ``[quantity, error, paper's ms, solve_ivp / paper, Siconos / paper]`` (strings)
    of :func:`peer_ratios`, saying why a cell is empty."""
    rows = []
    for q in quantities:
        for r in peer_ratios(measurements[q], targets):
            def cell(family):
                if r[family] is None:
                    if family == "siconos" and not siconos_ok:
                        return "Siconos not available"
                    if family == "siconos" and SCENE[q] not in ("coulomb", "bar"):
                        return "no case for this scene"
                    return "not reached"
                if not np.isfinite(r[f"{family}_ratio"]):
                    return f"{r[family]}: paper's method not reached"
                return f"{r[f'{family}_ratio']:.1f}x ({r[family]})"
            mine = r["default_cpu"]
            rows.append([f"`{q}`", f"{r['target']:g}",
                         f"{mine * 1e3:.3g}" if np.isfinite(mine) else "not reached",
                         cell("solve_ivp"), cell("siconos")])
    return rows


def same_scheme_agreement(measurement: dict, a: str = "moreau-jean",
                          b: str = "siconos") -> tuple[float, int]:
    """``(max |value_a - value_b|, number of common knobs)`` of two variants run at the same
    steps (our Moreau-Jean and Siconos': the same scheme); ``(nan, 0)`` without common steps."""
    curves = {c.label: c for c in measurement["curves"]}
    if a not in curves or b not in curves:
        return math.nan, 0
    ca, cb = curves[a], curves[b]
    common = np.intersect1d(ca.knob, cb.knob)
    if not common.size:
        return math.nan, 0
    diff = max(abs(ca.value[ca.knob == k][0] - cb.value[cb.knob == k][0]) for k in common)
    return float(diff), int(common.size)


def summary_table(measurement: dict, targets=TARGETS) -> list[dict]:
    """Rows ``{"variant", "points", "best error", "failed runs", "cpu at <target> [s]" ...}``."""
    rows = []
    for c in measurement["curves"]:
        row = {"variant": c.label, "points": int(c.error.size),
               "best error": float(np.nanmin(c.error)) if c.error.size else math.nan,
               "failed runs": len(c.failed)}
        for t in targets:
            row[f"cpu at {t:g} [s]"] = cost_at_error(c.error, c.cpu, t, c.knob)
        rows.append(row)
    return rows


def markdown_table(header, rows) -> str:
    """A Markdown table from a header row and rows of cells (already formatted strings)."""
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def failures(measurements: dict) -> list[dict]:
    """Every variant with failed runs: ``{"quantity", "label", "failed", "runs", "knob_name",
    "first_knob", "message"}``."""
    out = []
    for q, m in measurements.items():
        for c in m["curves"]:
            if c.failed:
                knob, message = c.failed[0]
                out.append(dict(quantity=q, label=c.label, failed=len(c.failed),
                                runs=len(c.failed) + int(c.error.size), knob_name=c.knob_name,
                                first_knob=knob, message=message))
    return out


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


# ------------------------------------------------------------------ cost per step against DOF


def per_step_costs(dofs=(21, 51, 101, 201, 501, 1001), dt: float = 1e-3, steps: int = 1000,
                   repeat: int = 3, siconos: bool = True, siconos_steps: int = 200,
                   siconos_max_dofs: int = 501) -> dict:
    """Microseconds per step of the paper's method and of Siconos against the number of DOFs.

    The case: the free bar hitting the rigid wall (:func:`bar_problem` with ``dofs - 1``
    elements), ``steps`` steps of ``dt`` (kernel only: ``stats["us_per_step"]``, best of
    ``repeat`` after a warm-up) and ``siconos_steps`` steps for Siconos up to
    ``siconos_max_dofs`` (its dense matrices cost O(N^2) a step). Returns ``{"dofs", "ours",
    "siconos" (NaN where not run), "siconos_reason" (None if it ran), "slope"}``, ``slope`` the
    log-log slope of our cost per step against the DOFs.
    """
    dofs = np.asarray(dofs, int)
    ours = np.full(dofs.size, math.nan)
    sic = np.full(dofs.size, math.nan)
    reason = None if siconos else "not requested"
    for i, n in enumerate(dofs):
        model, contacts, u0, v0, _ = bar_problem(int(n) - 1)
        integrate(model, contacts, u0, v0, 10 * dt, dt)  # warm-up
        ours[i] = min(integrate(model, contacts, u0, v0, steps * dt, dt).stats["us_per_step"]
                      for _ in range(max(int(repeat), 1)))
        if reason is None and n <= siconos_max_dofs:
            out = siconos_run("bar", dt, t_end=siconos_steps * dt, repeat=1, dofs=int(n))
            if not out or not out.get("available"):
                reason = (out or {}).get("reason", "the Siconos peer failed")
            else:
                sic[i] = 1e6 * out["time_per_step_s"]
    slope = float(np.polyfit(np.log(dofs), np.log(ours), 1)[0]) if dofs.size > 1 else math.nan
    return dict(dofs=dofs, ours=ours, siconos=sic, siconos_reason=reason, slope=slope)


# ------------------------------------------------------------------ plots


def plot_work_precision(measurement: dict, ax=None, targets=TARGETS):
    """Log-log work-precision chart of one quantity (:func:`vibrocontact.plotting.
    work_precision_axes`: one colour and marker per family). Returns the axes."""
    from .plotting import work_precision_axes
    return work_precision_axes(measurement["curves"], ax=ax, targets=targets,
                               title=measurement["quantity"].replace("_", " "))


def plot_stability_map(x, y, works, ax=None, xlabel="dt", ylabel="", line=None,
                       line_label=None):
    """A works/fails map on a log-log grid (:func:`vibrocontact.plotting.stability_map_axes`)."""
    from .plotting import stability_map_axes
    return stability_map_axes(x, y, works, ax=ax, xlabel=xlabel, ylabel=ylabel, line=line,
                              line_label=line_label)


# ------------------------------------------------------------------ stability maps

#: The three maps of the chapter: (case in vibrocontact.studies.stability_maps, x = dt values,
#: y = the other parameter's values, its keyword, theory line).
STABILITY_MAPS = {
    # dt from 2.4e-4: at 1e-4, the grid's step below, every alpha works as it does at 2.4e-4
    # (tests/test_stability_regimes.py), and those runs cost as much as the other nine steps
    "arctan": dict(case="arctan_oscillator_case", key="alpha",
                   dts=np.geomspace(1e-4, 0.3, 10)[1:], values=np.geomspace(1e1, 1e5, 7),
                   ylabel=r"$\alpha$ [1/velocity]"),
    "penalty": dict(case="penalty_bounce_case", key="stiffness",
                    dts=np.geomspace(1e-4, 0.3, 10), values=np.geomspace(1e2, 1e6, 7),
                    ylabel=r"normal stiffness $k_N$ [force/length]"),
    "explicit": dict(case="explicit_bar_case", key="n_elements",
                     dts=np.geomspace(1e-4, 0.1, 10), values=np.array([5, 10, 20, 40, 80]),
                     ylabel="bar elements"),
}


def _map_point(kind: str, dt: float, value: float) -> dict:
    """``{"works": bool}`` of one cell of a stability map (a plain dict: cacheable)."""
    from .studies import stability_maps as stability
    spec = STABILITY_MAPS[kind]
    case = getattr(stability, spec["case"])
    value = int(value) if spec["key"] == "n_elements" else float(value)
    return dict(works=bool(stability.works(case, float(dt), **{spec["key"]: value})))


def stability_map_data(kind: str, cache_dir=None, use_cache: bool = True,
                       progress: bool = False) -> dict:
    """Works/fails map of ``kind`` (``"arctan"``, ``"penalty"``, ``"explicit"``), cached on disk
    (booleans, no timings).

    Returns ``{"dts", "values", "works" (values x dts), "largest_stable_dt" (per value),
    "slope"}``: ``slope`` is the log-log slope of the largest stable dt against the parameter
    (theory: -1 for alpha, -1/2 for k_N, -1 for the number of elements).
    """
    from .studies import stability_maps as stability
    from .sweep import sweep
    spec = STABILITY_MAPS[kind]
    grid = [dict(kind=kind, dt=float(dt), value=float(v)) for v in spec["values"]
            for dt in spec["dts"]]
    out = sweep(_map_point, grid, cache_dir=cache_dir, use_cache=use_cache, progress=progress,
                desc=f"stability map {kind}")
    works = np.array([v["works"] for v in out.values], bool).reshape(len(spec["values"]),
                                                                      len(spec["dts"]))
    largest = np.full(works.shape[0], math.nan)
    for i, row in enumerate(works):
        for dt, ok in zip(spec["dts"], row):  # ascending: the last dt before the first failure
            if not ok:
                break
            largest[i] = dt
    return dict(kind=kind, dts=spec["dts"], values=spec["values"], works=works,
                largest_stable_dt=largest, key=spec["key"], ylabel=spec["ylabel"],
                slope=stability.power_law_slope(spec["values"], largest))


# ------------------------------------------------------------------ the command


def _fmt(x, spec=".3g"):
    return "—" if x is None or (isinstance(x, float) and not np.isfinite(x)) else format(x, spec)


def suggest_build_knobs(measurement: dict, targets=RATIO_TARGETS, slack: float = 1.5) -> dict:
    """From a full sweep: per variant, a few measured knobs that make a build subset give the
    sweep's answer at every target, the material of :data:`BUILD_KNOBS`.

    The subset starts from the runs that :func:`point_at_error` picks and, as the build's
    timings are not the sweep's, every run of the reliable tail within ``slack`` times the
    picked one's cost. Where a looser run of the subset then reaches a target by luck (an
    error that changes sign on the way), a miss is added that shows it: the run just before
    the sweep's reliable tail (:func:`_reliable_tail`), or, for a target the sweep never
    reaches, the first run tighter than the subset's tightest that misses it; until the subset
    answers as the sweep at every target."""
    out = {}
    for c in measurement["curves"]:
        if not c.knob.size:
            continue
        order = [int(i) for i in np.argsort(-c.knob, kind="stable")]  # loosest first
        picks = {t: point_at_error(c.error, c.cpu, t, c.knob) for t in targets}
        chosen = set()
        for t, i in picks.items():
            if i is not None:
                chosen.update(int(j) for j in _reliable_tail(c.error, c.knob, t)
                              if c.cpu[j] <= slack * c.cpu[i])

        def subset_pick(t):
            sub = np.array(sorted(chosen), int)
            k = point_at_error(c.error[sub], c.cpu[sub], t, c.knob[sub]) if sub.size else None
            return None if k is None else int(sub[k])

        while chosen:
            wrong = next((t for t in targets if subset_pick(t) != picks[t]), None)
            if wrong is None:
                break
            if picks[wrong] is not None:
                start = order.index(int(_reliable_tail(c.error, c.knob, wrong)[0]))
                miss = order[start - 1]
            else:
                tightest = max(order.index(j) for j in chosen)
                miss = next((order[k] for k in range(tightest + 1, len(order))
                             if not c.error[order[k]] <= wrong), None)
            if miss is None or miss in chosen:
                break  # not expected: no run shows the miss (a run without a finite cost)
            chosen.add(miss)
        if chosen:
            out[c.label] = sorted({float(c.knob[j]) for j in chosen}, reverse=True)
    return out


def main(argv=None) -> int:
    """``python -m vibrocontact.work_precision [quantity ...] [--build]``: measure the full
    sweep (or the build subset) and print, per quantity, every point, the cheapest variant per
    target and the ratios of the paper's method against solve_ivp and Siconos."""
    import argparse

    p = argparse.ArgumentParser(description="measure the work-precision points and print tables")
    p.add_argument("quantities", nargs="*", default=list(QUANTITIES))
    p.add_argument("--build", action="store_true", help="only the book's build subset")
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--no-progress", action="store_true")
    p.add_argument("--suggest", action="store_true",
                   help="also print the knobs of a build subset taken from this sweep")
    a = p.parse_args(argv)
    for q in a.quantities:
        if q not in SCENE:
            p.error(f"unknown quantity {q!r}; choose from {', '.join(QUANTITIES)}")
    from . import __version__
    print(json.dumps(dict(machine(), vibrocontact=__version__)))
    ok, why = siconos_available()
    print(f"Siconos: {why}" if ok else f"Siconos not available: {why}")
    print(f"solve_ivp peers: {SOLVE_IVP_CONFIGURATION}")
    print(f"Siconos peer: {SICONOS_CONFIGURATION}")
    suggestions = {}
    for q in a.quantities:
        t0 = time.perf_counter()
        m = measure(q, repeat=a.repeat, progress=not a.no_progress,
                    subset="build" if a.build else "full")
        ref = m["reference"]
        print(f"\n== {q}: reference {ref['value']:.10g} ({ref['kind']}), measured in "
              f"{time.perf_counter() - t0:.1f} s")
        for c in m["curves"]:
            pts = "  ".join(f"{k:.3g}:{e:.2g}/{t * 1e3:.3g}ms"
                            for k, e, t in zip(c.knob, c.error, c.cpu))
            print(f"  {c.label:34s} {c.knob_name} : error / cpu  {pts}")
            if c.failed:
                print(f"  {'':34s} {len(c.failed)} failed, first at {c.knob_name} = "
                      f"{c.failed[0][0]:.3g}: {c.failed[0][1][:90]}")
        for r in recommend(m, RATIO_TARGETS):
            print(f"  cheapest to {r['target']:g}: {r['label']} ({r['knob_name']} = "
                  f"{_fmt(r['knob'])}, error {_fmt(r['error'], '.2g')}), "
                  f"{_fmt(r['cpu'] * 1e3)} ms")
        for r in peer_ratios(m):
            print(f"  at {r['target']:g}: default {_fmt(r['default_cpu'] * 1e3)} ms; "
                  f"{r['solve_ivp']} {_fmt(r['solve_ivp_cpu'] * 1e3)} ms = "
                  f"{_fmt(r['solve_ivp_ratio'], '.1f')}x; {r['siconos']} "
                  f"{_fmt(r['siconos_cpu'] * 1e3)} ms = {_fmt(r['siconos_ratio'], '.1f')}x")
        suggestions[q] = suggest_build_knobs(m)
    if a.suggest:
        print("\nbuild subset from this sweep:")
        print(json.dumps(suggestions, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
