"""Scene A: the controlled contact pair (UKP) making one step, paper eqs. (14)-(20), Figs. 1-4.

A magnetostrictive rod stands on its two end supports on a plate. The magnet pulls each end
down with ``F_N``; a steady pull ``F`` at the right end is below static friction
(``F < 2 k_f F_N``), so the rod stays put. A burst of ``P sin(omega t)`` (a pair of opposite
end forces, eq. 17) makes the rod vibrate; the ends slip in turn and the rod creeps in the
direction of ``F``: one step ``psi_max``. This module builds the FE model of eq. (17),
integrates it with the paper's constraint method and measures the step.

Units: the paper's dimensionless ones (text after eq. 19) with the one-element units
``m = k = 1`` (:func:`vibrocontact.transducer.dimensionless_rod`), so the damping coefficient
is ``mu = mu~``. The paper scales forces as ``F~ = F mu~/P``, displacements as
``U~ = U mu sqrt(k/m)/P`` and velocities as ``U'~ = U' mu/P``. Choosing the drive amplitude
``P = mu~`` makes all three factors 1: the simulated forces, displacements, velocities and
times *are* the paper's ``F~``, ``U~``, ``U'~``, ``t~`` (and the drive is the paper's
"P = mu sin(omega t)"). A consequence: the drive amplitude is tied to the damping, so
``damping`` must be > 0.

Sign conventions: DOFs are the axial node displacements, positive to the right (along the
pull ``F``); node 0 is the left end, node ``elements`` the right end. The drive is ``+P`` on
the left end and ``-P`` on the right (eq. 17). Friction on each end opposes that end's slip
(see :mod:`vibrocontact.model`).
"""
from __future__ import annotations

import functools
import itertools
import math
import time
import warnings
from dataclasses import dataclass, field

import numpy as np

from .. import (
    Contact,
    ContactSolverError,
    ContactWarning,
    EnergyGrowthWarning,
    Model,
    Result,
    SeparableLoad,
    integrate,
    transducer,
)
from ..contact_states import SLIP, STICK

#: Paper's case (Figs. 2, 4): friction capacity of each end ``(k_f F_N)~``.
PAPER_KF_FN = 0.019
#: Project default for the damping ``mu~`` (the paper does not give it).
DEFAULT_DAMPING = 0.1
#: Default number of elements: the smallest model from which the step stays within
#: :data:`ELEMENT_TOLERANCE` of a fine-mesh reference (:func:`default_elements`, which the
#: tests compare with this constant).
DEFAULT_ELEMENTS = 16
#: Default time steps per drive period: the coarsest rung of :data:`TIME_LADDER` from which
#: psi_max, T_max and the mean-velocity minimum stay within :data:`RESOLUTION_TOLERANCE` of
#: the finest rung (:func:`default_steps_per_period`, compared with this by the tests).
DEFAULT_STEPS_PER_PERIOD = 800
#: Steps per period of the psi_max maps: the coarsest rung at which psi_max alone is
#: converged (:func:`map_steps_per_period`; the maps show only psi_max).
MAP_STEPS_PER_PERIOD = 400
#: The time-step ladder of the convergence tables (ratio 2: the observed order is
#: ``log2`` of the ratio of successive differences).
TIME_LADDER = (100, 200, 400, 800, 1600, 3200)
#: Models whose numbers the verdicts use: the paper's Fig. 2 models (1, 10, 20 elements).
FIG2_ELEMENTS = (1, 10, 20)
#: Relative tolerance of a converged time resolution (psi_max, T_max; the mean-velocity
#: minimum relative to the peak mean velocity, since its converged value can be 0).
RESOLUTION_TOLERANCE = 0.002
#: Relative tolerance on psi_max of the default number of elements.
ELEMENT_TOLERANCE = 0.01
#: Default velocity scale of the friction law (20): ``beta`` acts on ``velocity_scale * U'~``.
#: The paper does not say in which unit its ``beta = 10`` is; this reads it as s/m for the
#: illustrative ferrite of :func:`vibrocontact.transducer.example_ferrite_ukp`, whose velocity
#: unit ``P/mu`` is about 6 mm/s. The book shows how much the choice matters.
DEFAULT_VELOCITY_SCALE = transducer.paper_units(transducer.example_ferrite_ukp()).velocity_m_per_s
#: Velocity below which (for all nodes) the rod counts as at rest: the run stops there.
DEFAULT_REST_VELOCITY = 1e-3



@dataclass
class UKPRun:
    """One simulated step of the UKP and its characteristics (paper's dimensionless units).

    Attributes
    ----------
    result : the :class:`vibrocontact.Result` of the integration (DOF 0 left end, -1 right end;
        contact pair 0 the left end, 1 the right end).
    parameters : dict of the inputs (elements, kf_fn, force, omega, periods, ...).
    burst_duration : ``periods * 2 pi/omega``, length of the drive burst ``t~``.
    dt : time step used.
    t : grid times ``t~``.
    displacement : ``(u_1 + u_n)/2`` over time, the rod's displacement ``U~`` (its integral is the
        mean velocity; positive along ``F``).
    mean_velocity : ``(u_1' + u_n')/2`` over time, the paper's "mean velocity" (Fig. 2, curve 3).
    left_displacement, right_displacement, left_velocity, right_velocity : end histories.
    left_state, right_state : 0 open, 1 stick, 2 slip, per time (the stick/slip timeline).
    started : True if an end slipped at all.
    psi_max : the step length ``psi_max``: the rod's displacement at the first stop of its
        directed motion (both ends sticking for at least ``hold`` after the motion began);
        0 if the rod never slipped, nan if it did not stop before ``max_time`` (breakdown).
    t_max : ``T_max``, the time from the start of the burst to that first stop (nan if none).
    rest_time : time at which the final rest began (both ends sticking until the run stopped at
        rest); nan if the run did not come to rest.
    final_displacement : the rod's displacement at the end of the run.
    drift_after_stop : ``final_displacement - psi_max``: creep after the first stop.
    max_displacement : largest rod displacement over the run.
    at_rest : the run ended because the rod came to rest (not at ``max_time``).
    wall_time : seconds spent (model building and integration).
    stick_intervals : ``(t_start, t_end)`` of every interval in which both ends stick.
    forced_stick_steps : steps at which the integrator found no stick/slip state satisfying
        Coulomb's law and forced a stick (its ``ContactWarning``, counted here instead).
    """

    result: Result
    parameters: dict
    burst_duration: float
    dt: float
    t: np.ndarray
    displacement: np.ndarray
    mean_velocity: np.ndarray
    left_displacement: np.ndarray
    right_displacement: np.ndarray
    left_velocity: np.ndarray
    right_velocity: np.ndarray
    left_state: np.ndarray
    right_state: np.ndarray
    started: bool
    psi_max: float
    t_max: float
    rest_time: float
    final_displacement: float
    drift_after_stop: float
    max_displacement: float
    at_rest: bool
    wall_time: float
    stick_intervals: list = field(default_factory=list)
    forced_stick_steps: int = 0


def rod_matrices(elements: int, damping: float = DEFAULT_DAMPING, damping_form: str = "mass"):
    """``(M, K, C)`` of the rod of eq. (17) in the paper's units (``m = k = 1``).

    ``damping_form``: ``"mass"`` is the paper's shape ``C = (mu/m) M`` (it also brakes a rigid
    slide with the force ``3 mu~ V~``); ``"stiffness"`` is ``C = mu~ K`` (no braking of rigid
    motion). Both give the one-element elastic mode the modal damping ``mu~``.
    """
    if int(elements) != elements or elements < 1:
        raise ValueError(f"elements must be a positive integer, got {elements!r}")
    return transducer.dimensionless_rod(int(elements), damping, damping_form)


#: Rod matrices :func:`ukp_model` keeps (a slider move that leaves the model's size and
#: damping alone builds the same ones again): at most this many, least recently used out.
ROD_MATRICES_KEPT = 16


@functools.lru_cache(maxsize=ROD_MATRICES_KEPT)
def _kept_rod_matrices(elements: int, damping: float, damping_form: str):
    """:func:`rod_matrices`, read-only (shared by every model built with these arguments)."""
    matrices = rod_matrices(elements, damping, damping_form)
    for a in matrices:
        a.flags.writeable = False
    return matrices


def friction_velocity_factor(velocity_scale: float, beta: float = 10.0) -> float:
    """``beta`` of (20) in 1/velocity units of this scene: ``beta * velocity_scale``."""
    return beta * velocity_scale


def ukp_model(elements: int = DEFAULT_ELEMENTS, kf_fn: float = PAPER_KF_FN, force=None,
              omega: float = 1.0, periods: float = 5, damping: float = DEFAULT_DAMPING,
              damping_form: str = "mass", alpha: float = 0.0, gamma: float = 0.0,
              velocity_scale: float = DEFAULT_VELOCITY_SCALE, friction_curve=(3 / 7, 4 / 7, 10.0),
              friction_coefficient: float = 1.0, drive_sign: int = 1):
    """Build eq. (17): ``(Model, [left_contact, right_contact], burst_duration)``.

    Parameters (paper's dimensionless units):
    elements : number of equal bar elements (``elements + 1`` DOFs).
    kf_fn : ``(k_f F_N)~``, friction capacity of each end (paper: 0.019).
    force : steady pull ``F~`` on the right end, positive to the right (default ``kf_fn/2``).
    omega : drive frequency ``omega~``.
    periods : number of drive periods in the burst (0: no AC at all).
    damping : ``mu~`` (> 0); also the drive amplitude ``P~`` (module docstring).
    damping_form : ``"mass"`` (paper) or ``"stiffness"``, see :func:`rod_matrices`.
    alpha : normal-force modulation depth, ``F_N(t) = F_N (1 + alpha sin(omega t))`` while the
        burst lasts (``0 <= alpha <= 1``; Fig. 4a).
    gamma, friction_curve = (a, b, beta), velocity_scale : the continuous part of the friction
        law (20); ``beta`` acts on ``velocity_scale * v`` (the paper does not give beta's
        velocity unit). Needs the integrator's ``Contact(friction_gamma=...)``.
    friction_coefficient : ``k_f``; only the product ``k_f F_N = kf_fn`` enters the paper's
        model, so ``F_N = kf_fn / k_f``.
    drive_sign : +1 for the paper's pair ``[P, 0, ..., -P] sin(omega t)`` (compressing first),
        -1 for the opposite pair (the sign of ``e_M``; the same as starting half a period later).
    """
    if not damping > 0:
        raise ValueError(f"damping (mu~) must be > 0: it is also the drive amplitude P~ = mu~; "
                         f"got {damping!r}")
    if kf_fn < 0:
        raise ValueError(f"kf_fn must be >= 0, got {kf_fn!r}")
    if not omega > 0:
        raise ValueError(f"omega must be > 0, got {omega!r}")
    if periods < 0:
        raise ValueError(f"periods must be >= 0, got {periods!r}")
    if not 0 <= alpha <= 1:
        raise ValueError(f"alpha must lie in [0, 1] (F_N(t) >= 0), got {alpha!r}")
    if not friction_coefficient > 0:
        raise ValueError(f"friction_coefficient must be > 0, got {friction_coefficient!r}")
    force = kf_fn / 2 if force is None else float(force)
    M, K, C = _kept_rod_matrices(elements, damping, damping_form)
    n = M.shape[0]
    left, right = np.zeros(n), np.zeros(n)
    left[0], right[-1] = 1.0, 1.0
    burst = periods * 2 * math.pi / omega

    def burst_sine(t):
        t = np.asarray(t, dtype=float)
        # the sine only where the burst lasts: on a run's grid that is a few periods of the
        # hundreds of time units the grid covers (np.where would take the sine of all of it)
        out = np.zeros(t.shape)
        inside = t < burst
        out[inside] = np.sin(omega * t[inside])
        return out

    def steady(t):
        return np.ones_like(np.asarray(t, dtype=float))

    if drive_sign not in (1, -1):
        raise ValueError(f"drive_sign must be +1 or -1, got {drive_sign!r}")
    drive_amplitude = drive_sign * damping  # P~ = mu~ (module docstring)
    # eq. (17): [P, 0, ..., -P] sin(wt) and the pull F on the right end (P1 neglected, paper)
    load = SeparableLoad(np.column_stack([force * right, drive_amplitude * (left - right)]),
                         [steady, burst_sine])
    model = Model(M, K, C, load)
    normal = kf_fn / friction_coefficient
    if alpha:
        def normal_force(t):
            return normal * (1.0 + alpha * burst_sine(t))
    else:
        normal_force = normal
    extra = {}
    if gamma:
        a, b, beta = friction_curve
        extra = {"friction_gamma": float(gamma),
                 "friction_curve": (a, b, friction_velocity_factor(velocity_scale, beta))}
    contacts = [Contact(tangent=row, friction=friction_coefficient, normal_force=normal_force,
                        **extra) for row in (left, right)]
    return model, contacts, burst


def _runs(mask: np.ndarray):
    """``[(start, stop), ...]`` index ranges (stop exclusive) where ``mask`` is True."""
    m = np.concatenate([[False], np.asarray(mask, bool), [False]])
    edges = np.flatnonzero(np.diff(m.astype(np.int8)))
    return list(zip(edges[0::2], edges[1::2]))


def step_characteristics(t, displacement, left_state, right_state, hold: float,
                         ended_at_rest: bool):
    """``(started, psi_max, t_max, rest_time, stick_intervals)`` from a run's histories.

    The directed motion begins at the first slip of either end. Its first stop is the first
    time after that at which both ends stick and keep sticking for at least ``hold`` (a short
    simultaneous stick inside a vibration cycle is not a stop), or until the run ended at rest.
    ``psi_max`` is the displacement there and ``t_max`` its time (the paper's ``psi_max``,
    ``T_max``, Fig. 4). ``rest_time`` is the start of the final both-stick interval if the run
    ended at rest. ``stick_intervals`` lists the ``(t_start, t_end)`` of every both-stick interval.
    """
    t = np.asarray(t)
    slipping = (left_state == SLIP) | (right_state == SLIP)
    both_stick = (left_state == STICK) & (right_state == STICK)
    intervals = _runs(both_stick)
    stick_times = [(float(t[a]), float(t[b - 1])) for a, b in intervals]
    if not slipping.any():
        return False, 0.0, math.nan, (float(t[0]) if ended_at_rest else math.nan), stick_times
    first_slip = int(np.argmax(slipping))
    psi, t_stop = math.nan, math.nan
    last = len(t)
    for a, b in intervals:
        if a <= first_slip:
            continue
        lasting = (t[b - 1] - t[a] >= hold) or (b == last and ended_at_rest)
        if lasting:
            psi, t_stop = float(displacement[a]), float(t[a])
            break
    rest = math.nan
    if ended_at_rest and intervals and intervals[-1][1] == last:
        rest = float(t[intervals[-1][0]])
    return True, psi, t_stop, rest, stick_times


def ukp(elements: int = DEFAULT_ELEMENTS, kf_fn: float = PAPER_KF_FN, force=None,
        omega: float = 1.0, periods: float = 5, damping: float = DEFAULT_DAMPING,
        damping_form: str = "mass", alpha: float = 0.0, gamma: float = 0.0,
        velocity_scale: float = DEFAULT_VELOCITY_SCALE, friction_curve=(3 / 7, 4 / 7, 10.0),
        steps_per_period: int = DEFAULT_STEPS_PER_PERIOD, dt: float | None = None,
        max_time: float | None = None, hold: float | None = None,
        rest_velocity: float = DEFAULT_REST_VELOCITY, max_retries: int = 8,
        drive_sign: int = 1, rest_by: float | None = None) -> UKPRun:
    """Simulate one step of the UKP: the burst, then free motion until the rod is at rest.

    Model parameters as in :func:`ukp_model` (paper's dimensionless units; defaults: the
    paper's case ``(k_f F_N)~ = 0.019``, ``F~ = (k_f F_N)~/2``, ``omega~ = 1``, five periods).
    steps_per_period : time steps per drive period ``2 pi/omega`` (used if ``dt`` is None).
    dt : time step ``dt~`` (overrides ``steps_per_period``).
    max_time : cap of the run (default: the burst plus 400 time units, about 64 periods of the
        one-element mode; beyond it the rod is counted as not stopping: breakdown). A runaway
        slide that overflows before the cap is rerun with the cap halved (repeatedly) and
        reported as not at rest (``parameters["overflowed"]``).
    hold : how long both ends must stick to count as the stop of the directed motion
        (default one drive period).
    rest_velocity : after the burst the run stops once every nodal speed is below this for
        three steps and no end slips.
    max_retries : if the integrator's active-set loop cycles (a known limitation when both
        ends reverse their slip in the same step), repeat the run up to this many times with
        ``dt`` shortened by 0.1 %, 0.2 %, ...; the count is ``parameters["retries"]``.
    rest_by : a time ``t~`` by which the rod is expected to be at rest (e.g. the end of a run
        at nearby parameters), or None. The run is then integrated to ``rest_by`` first, and
        again to ``max_time`` only if the rod has not come to rest by then. The result is the
        same either way (a step depends only on the steps before it, not on where the grid
        ends); a good guess saves setting up the grid to the cap (allocating its storage,
        tabulating the load on it: a few ms of a 30 ms run), a bad one costs the discarded
        first run.

    Returns a :class:`UKPRun` with the step ``psi_max``, ``t_max`` and the histories.
    """
    t0 = time.perf_counter()
    model, contacts, burst = ukp_model(elements, kf_fn, force, omega, periods, damping,
                                       damping_form, alpha, gamma, velocity_scale, friction_curve,
                                       drive_sign=drive_sign)
    period = 2 * math.pi / omega
    if dt is None:
        if int(steps_per_period) < 4:
            raise ValueError(f"steps_per_period must be >= 4, got {steps_per_period!r}")
        dt = period / int(steps_per_period)
    if max_time is None:
        max_time = burst + 400.0
    hold = period if hold is None else float(hold)
    n = model.n
    retries = 0
    overflowed = False
    while True:
        try:
            with warnings.catch_warnings(record=True) as caught, np.errstate(over="ignore"):
                # counted in run.forced_stick_steps instead of one warning per run of a sweep
                warnings.simplefilter("ignore", ContactWarning)
                # with gamma > 0 the law (20) is active on its falling branch (it feeds energy
                # in), so the integrator's passivity check does not apply: recorded instead
                warnings.simplefilter("always" if gamma else "default", EnergyGrowthWarning)
                # a breakdown is a runaway slide (the literal (20) falls without bound): its
                # energy diagnostics overflow; the run is reported as not at rest instead
                result = None
                if rest_by is not None and burst < rest_by < max_time:
                    # its warnings kept apart: if it is not used, the longer run gives its own
                    with warnings.catch_warnings(record=True) as first_caught:
                        first = integrate(model, contacts, np.zeros(n), np.zeros(n), rest_by,
                                          dt, stop_at_rest=burst, rest_velocity=rest_velocity)
                    if first.status == 1:  # at rest: the run to max_time stops at that step
                        result = first
                        caught.extend(first_caught)
                if result is None:
                    result = integrate(model, contacts, np.zeros(n), np.zeros(n), max_time,
                                       dt, stop_at_rest=burst, rest_velocity=rest_velocity)
            energy_growth = any(issubclass(w.category, EnergyGrowthWarning) for w in caught)
            for w in caught:  # pass on everything that is not expected here
                if not (gamma and issubclass(w.category, EnergyGrowthWarning)):
                    warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
            break
        except FloatingPointError:
            # a runaway slide (breakdown on the falling branch of (20)) overflowed before the
            # cap: keep the part before the overflow, found by halving the run's length
            if max_time <= 20 * dt:
                raise
            max_time *= 0.5
            overflowed = True
        except ContactSolverError:
            # Work-around, reported to the integrator: with two slipping ends turning round in
            # the same step the active-set loop can cycle; a slightly shorter step avoids the
            # coincidence. Counted in parameters["retries"]; the used dt is run.dt.
            if retries >= max_retries:
                raise
            retries += 1
            dt *= 1.0 - 1e-3 * retries
    left_state, right_state = result.state[:, 0], result.state[:, 1]
    u, v = result.u, result.v
    displacement = 0.5 * (u[:, 0] + u[:, -1])
    at_rest = result.status == 1 and not overflowed
    started, psi, t_stop, rest, stick = step_characteristics(
        result.t, displacement, left_state, right_state, hold, at_rest)
    final = float(displacement[-1])
    params = {"elements": elements, "kf_fn": kf_fn,
              "force": kf_fn / 2 if force is None else force, "omega": omega,
              "periods": periods, "damping": damping, "damping_form": damping_form,
              "alpha": alpha, "gamma": gamma, "velocity_scale": velocity_scale,
              "friction_curve": tuple(friction_curve), "dt": dt, "max_time": max_time,
              "hold": hold, "retries": retries, "drive_sign": drive_sign,
              "overflowed": overflowed, "energy_growth_warning": energy_growth}
    return UKPRun(
        result=result, parameters=params, burst_duration=burst, dt=dt, t=result.t,
        displacement=displacement, mean_velocity=0.5 * (v[:, 0] + v[:, -1]),
        left_displacement=u[:, 0], right_displacement=u[:, -1],
        left_velocity=v[:, 0], right_velocity=v[:, -1],
        left_state=left_state, right_state=right_state, started=started,
        psi_max=psi, t_max=t_stop, rest_time=rest, final_displacement=final,
        drift_after_stop=final - psi if started else 0.0,
        max_displacement=float(displacement.max()), at_rest=at_rest,
        wall_time=time.perf_counter() - t0, stick_intervals=stick,
        forced_stick_steps=int(result.stats.get("forced_stick_steps", 0)))


# ------------------------------------------------------------------ linear response


def linear_amplitude(omegas, elements: int = DEFAULT_ELEMENTS, damping: float = DEFAULT_DAMPING,
                     damping_form: str = "mass"):
    """Amplitude of the end-to-end stretch ``|u_1 - u_n|`` under the drive, without friction.

    The steady harmonic response of eq. (17) to ``[P, 0, ..., -P] sin(omega t)`` with
    ``P = mu~`` (free rod, no contact: the linear amplitude-frequency characteristic). Peaks at
    the rod's first elastic mode: ``omega~ = 1`` for 1 (and 2) elements, toward
    ``pi/(2 sqrt 3)`` for finer meshes. The one-element peak value is 1 (resonant amplitude
    ``P/(mu omega)`` of the mode ``[1, -1]`` in units ``P/mu``... scaled: module docstring).
    Returns an array like ``omegas``.
    """
    M, K, C = rod_matrices(elements, damping, damping_form)
    n = M.shape[0]
    drive = np.zeros(n, complex)
    drive[0], drive[-1] = damping, -damping
    omegas = np.atleast_1d(np.asarray(omegas, dtype=float))
    out = np.empty(omegas.size)
    for i, w in enumerate(omegas):
        X = np.linalg.solve(K - w * w * M + 1j * w * C, drive)
        out[i] = abs(X[0] - X[-1])
    return out


def first_elastic_frequency(elements: int) -> float:
    """``omega~`` of the free rod's first elastic mode for ``elements`` elements."""
    from .. import fe
    M, K, _ = rod_matrices(elements)
    return float(fe.natural_frequencies(M, K, 2)[1])


def statically_held(kf_fn: float = PAPER_KF_FN, force=None) -> bool:
    """True if the pull cannot move the rod without vibration: ``|F| < 2 (k_f F_N)``."""
    force = kf_fn / 2 if force is None else force
    return abs(force) < 2 * kf_fn


# ------------------------------------------------------------------ sweeps


def try_ukp(**parameters):
    """:func:`ukp`, or None if the integrator's active-set loop fails on every retry."""
    try:
        return ukp(**parameters)
    except ContactSolverError:
        return None


def sweep(name: str, values, progress: bool | None = None, **parameters):
    """Run :func:`ukp` for each value of the parameter ``name``; the rest from ``parameters``.

    Cached through :func:`sweep_grid` (the package's :func:`vibrocontact.sweep.sweep`).
    Returns a dict of arrays: ``values``, ``psi_max``, ``t_max``, ``final_displacement``,
    ``rest_time``, ``at_rest`` (bool), ``wall_time`` (s), ``forced_stick_steps`` (see
    :class:`UKPRun`), ``failed`` (bool: the integrator gave up; nan entries). ``progress``:
    a progress bar (``None``: as :func:`vibrocontact.sweep.sweep` decides, a bar except in the
    static book build).
    """
    values = list(values)
    data = sweep_grid({name: values}, progress, desc=f"UKP sweep over {name}", **parameters)
    out = {"values": np.asarray(values)}
    for key in ("psi_max", "t_max", "final_displacement", "rest_time", "wall_time",
                "forced_stick_steps"):
        out[key] = data[key]
    out["at_rest"] = data["at_rest"].astype(bool)
    out["failed"] = data["failed"].astype(bool)
    return out


def smallest_within(sizes, relative_error, tolerance: float = 0.01):
    """First size from which the relative error stays within ``tolerance`` (None if never).

    ``sizes`` ascending; "stays": every larger size is within tolerance too.
    """
    err = np.asarray(relative_error, dtype=float)
    ok = err <= tolerance
    for i in range(len(sizes)):
        if ok[i:].all():
            return sizes[i]
    return None


# ------------------------------------------------------------------ converged resolutions


def step_point(elements: int = DEFAULT_ELEMENTS, steps_per_period: int = DEFAULT_STEPS_PER_PERIOD,
               **parameters) -> dict:
    """One :func:`ukp` run reduced to plain numbers (for :func:`vibrocontact.sweep.sweep`).

    Returns floats ``psi_max``, ``t_max``, ``mean_velocity_min``, ``mean_velocity_max``,
    ``final_displacement``, ``rest_time``, ``wall_time`` [s] and ints ``at_rest``, ``retries``,
    ``forced_stick_steps``, ``failed`` (1: the integrator gave up on every retry; then the
    floats are nan).
    """
    run = try_ukp(elements=int(elements), steps_per_period=int(steps_per_period), **parameters)
    if run is None:
        nan = math.nan
        return dict(psi_max=nan, t_max=nan, mean_velocity_min=nan, mean_velocity_max=nan,
                    final_displacement=nan, rest_time=nan, wall_time=nan, at_rest=0, retries=0,
                    forced_stick_steps=0, failed=1)
    return dict(psi_max=float(run.psi_max), t_max=float(run.t_max),
                mean_velocity_min=float(run.mean_velocity.min()),
                mean_velocity_max=float(run.mean_velocity.max()),
                final_displacement=float(run.final_displacement),
                rest_time=float(run.rest_time),
                wall_time=float(run.wall_time), at_rest=int(run.at_rest),
                retries=int(run.parameters["retries"]),
                forced_stick_steps=int(run.forced_stick_steps), failed=0)


def sweep_grid(grid: dict, progress: bool | None = None, desc: str = "UKP sweep",
               **fixed) -> dict:
    """:func:`step_point` over the Cartesian ``grid`` (``{name: values}``, the last name
    varying fastest) through the package's cached :func:`vibrocontact.sweep.sweep`.

    ``fixed`` are further :func:`ukp` parameters. Returns ``{name: values array}`` for each
    grid axis and ``{key: array of shape (len(axis0), len(axis1), ...)}`` for each key of
    :func:`step_point`.
    """
    from ..sweep import sweep as cached_sweep

    names = list(grid)
    axes = [list(grid[k]) for k in names]
    points = [dict(zip(names, combo), **fixed) for combo in itertools.product(*axes)]
    result = cached_sweep(step_point, points, progress=progress, desc=desc)
    shape = tuple(len(a) for a in axes)
    out = {name: np.asarray(a) for name, a in zip(names, axes)}
    for key in result.values[0]:
        out[key] = np.asarray([v[key] for v in result.values]).reshape(shape)
    return out


def observed_orders(ladder, values):
    """Observed order between successive rungs of a ratio-2 ladder, along the last axis.

    ``p_k = log2(|x_k - x_{k+1}| / |x_{k+1} - x_{k+2}|)``; ``nan`` where a difference is 0
    (converged to round-off) or the ladder is too short. Shape: ``values`` with the last
    axis two shorter.
    """
    x = np.asarray(values, float)
    d = np.abs(np.diff(x, axis=-1))
    with np.errstate(divide="ignore", invalid="ignore"):
        p = np.log2(d[..., :-1] / d[..., 1:])
    p[~np.isfinite(p)] = np.nan
    return p


def coarsest_converged(errors, tolerance: float):
    """Index of the first rung from which every error (this and all finer rungs) is within
    ``tolerance``; ``None`` if no rung is."""
    ok = np.asarray(errors, float) <= tolerance
    for i in range(len(ok)):
        if ok[i:].all():
            return i
    return None


def time_convergence(elements=FIG2_ELEMENTS + (DEFAULT_ELEMENTS,), ladder=TIME_LADDER,
                     tolerance: float = RESOLUTION_TOLERANCE, progress: bool | None = None,
                     **parameters) -> dict:
    """psi_max, T_max and the mean-velocity minimum against the time step, per model.

    Every model of ``elements`` runs at every rung of ``ladder`` (steps per drive period,
    ratio 2). The finest rung is the converged value; ``error[q]`` is the distance from it,
    relative to it for ``psi_max`` and ``t_max`` and relative to the peak mean velocity for
    ``mean_velocity_min`` (its converged value can be 0). ``converged[q]`` is, per model, the
    coarsest rung from which the error stays within ``tolerance`` (:func:`coarsest_converged`);
    ``order[q]`` the observed orders (:func:`observed_orders`).

    Returns a dict: ``elements``, ``ladder``, and for each quantity ``q`` in
    ``("psi_max", "t_max", "mean_velocity_min")``: ``values[q]`` (models x rungs),
    ``error[q]``, ``order[q]``, ``converged[q]`` (steps per period per model; 0 if none);
    ``mean_velocity_max``; ``tolerance``.
    """
    data = sweep_grid({"elements": [int(e) for e in elements],
                       "steps_per_period": [int(s) for s in ladder]}, progress,
                      desc="UKP time-step convergence", **parameters)
    peak = np.abs(data["mean_velocity_max"][:, -1:])
    out = dict(elements=np.asarray(elements), ladder=np.asarray(ladder), tolerance=tolerance,
               mean_velocity_max=data["mean_velocity_max"], values={}, error={}, order={},
               converged={})
    for q in ("psi_max", "t_max", "mean_velocity_min"):
        x = data[q]
        ref = x[:, -1:]
        err = np.abs(x - ref) / (peak if q == "mean_velocity_min" else np.abs(ref))
        out["values"][q] = x
        out["error"][q] = err
        out["order"][q] = observed_orders(ladder, x)
        idx = [coarsest_converged(row[:-1], tolerance) for row in err]
        out["converged"][q] = np.array([ladder[i] if i is not None else 0 for i in idx])
    return out


def default_steps_per_period(study: dict | None = None,
                             mean_velocity_elements=FIG2_ELEMENTS) -> int:
    """The default resolution: the coarsest rung at which psi_max and T_max of every model of
    ``study`` (:func:`time_convergence`) and the mean-velocity minimum of the models
    ``mean_velocity_elements`` (those of the paper's Fig. 2, whose mean velocity the paper
    discusses) are converged. Raises ``ValueError`` if some quantity never converges."""
    study = time_convergence() if study is None else study
    picks = list(study["converged"]["psi_max"]) + list(study["converged"]["t_max"])
    chosen = np.isin(study["elements"], mean_velocity_elements)
    picks += list(study["converged"]["mean_velocity_min"][chosen])
    if min(picks) == 0:
        raise ValueError("a quantity is not converged within the ladder; extend it")
    return int(max(picks))


def map_steps_per_period(study: dict | None = None) -> int:
    """Resolution of the psi_max maps: the coarsest rung at which psi_max of every model of
    ``study`` (:func:`time_convergence`) is converged."""
    study = time_convergence() if study is None else study
    picks = list(study["converged"]["psi_max"])
    if min(picks) == 0:
        raise ValueError("psi_max is not converged within the ladder; extend it")
    return int(max(picks))


def element_convergence(elements=(1, 2, 3, 4, 6, 8, 10, 12, 16, 20, 24, 32, 40),
                        reference_elements=(48, 64, 80),
                        steps_per_period=(DEFAULT_STEPS_PER_PERIOD,),
                        tolerance: float = ELEMENT_TOLERANCE, progress: bool | None = None,
                        **parameters) -> dict:
    """psi_max against the number of elements, and the smallest model the scene needs.

    The reference is the mean of the ``reference_elements`` models at the finest of
    ``steps_per_period`` (their spread is returned). The error curve is not monotone (2
    elements are further off than 1, 20 further than 16), so the choice uses its monotone
    envelope ``envelope[i] = max(error[i:])``, the worst error of this and every finer model:
    ``smallest`` is the first model whose envelope is within ``tolerance``.

    Returns a dict with ``elements``, ``steps_per_period``, ``psi_max``, ``t_max``,
    ``wall_time`` (models x time steps), ``relative_error`` (same shape), ``envelope`` (at the
    finest time step), ``reference_psi_max``, ``reference_runs``, ``reference_elements``,
    ``reference_spread``, ``smallest``, ``tolerance``, ``forced_stick_steps``.
    """
    sizes = [int(e) for e in elements]
    refs = [int(e) for e in reference_elements]
    spp = [int(s) for s in steps_per_period]
    data = sweep_grid({"elements": sizes + refs, "steps_per_period": spp}, progress,
                      desc="UKP model size", **parameters)
    n = len(sizes)
    ref_runs = data["psi_max"][n:, -1]
    ref = float(np.mean(ref_runs))
    err = np.abs(data["psi_max"][:n] - ref) / abs(ref)
    envelope = np.maximum.accumulate(err[::-1, -1])[::-1]
    within = np.nonzero(envelope <= tolerance)[0]
    return dict(elements=np.array(sizes), steps_per_period=np.array(spp),
                psi_max=data["psi_max"][:n], t_max=data["t_max"][:n],
                wall_time=data["wall_time"][:n],
                forced_stick_steps=data["forced_stick_steps"][:n],
                relative_error=err, envelope=envelope, reference_psi_max=ref,
                reference_runs=ref_runs, reference_elements=np.array(refs),
                reference_spread=float(np.ptp(ref_runs) / ref), tolerance=tolerance,
                smallest=int(sizes[within[0]]) if within.size else None)


def default_elements(study: dict | None = None) -> int:
    """The default number of elements: ``smallest`` of :func:`element_convergence`."""
    study = element_convergence() if study is None else study
    if study["smallest"] is None:
        raise ValueError("no model is within the tolerance; extend the element list")
    return study["smallest"]


# ------------------------------------------------------------------ parameter maps

#: Damping values of the maps (the paper does not give mu~).
MAP_DAMPINGS = (0.01, 0.02, 0.03, 0.055, 0.1, 0.2)
#: Model sizes of the maps.
MAP_ELEMENTS = (1, 4, 10, 20)
#: Damping shapes of :func:`vibrocontact.transducer.dimensionless_rod`.
DAMPING_FORMS = ("mass", "stiffness", "rayleigh")


def damping_map(dampings=MAP_DAMPINGS, elements=MAP_ELEMENTS, forms=DAMPING_FORMS,
                steps_per_period: int = MAP_STEPS_PER_PERIOD, progress: bool | None = None,
                **parameters) -> dict:
    """psi_max against (damping value mu~, elements) for each damping shape.

    Returns ``{"dampings", "elements", "forms", "steps_per_period", form: {key: array
    (dampings x elements)}}`` with the keys of :func:`step_point`.
    """
    out = dict(dampings=np.asarray(dampings, float), elements=np.asarray(elements),
               forms=list(forms), steps_per_period=int(steps_per_period))
    for form in forms:
        out[form] = sweep_grid({"damping": [float(d) for d in dampings],
                                "elements": [int(e) for e in elements]}, progress,
                               desc=f"UKP map, C {form}", damping_form=form,
                               steps_per_period=int(steps_per_period), **parameters)
    return out


#: A step shorter than this (in U~) counts as "no step": the rod barely moves.
STEP_FLOOR = 1e-2


def finer_steps_further(psi_by_elements, elements, finer=(10, 20)) -> np.ndarray:
    """The paper's "finer models give a larger step", wherever it can be decided.

    ``psi_by_elements`` has the models ``elements`` along its last axis (they must include 1
    and ``finer``). Returns a float array: 1 where every model of ``finer`` steps further than
    the one-element model, 0 where one does not, nan where the one-element step is below
    :data:`STEP_FLOOR` (no step to compare).
    """
    elements = [int(e) for e in elements]
    psi = np.asarray(psi_by_elements, float)
    one = psi[..., elements.index(1)]
    fine = np.stack([psi[..., elements.index(int(e))] for e in finer], axis=-1)
    out = np.all(fine > one[..., None], axis=-1).astype(float)
    out[~(one >= STEP_FLOOR)] = np.nan
    return out


#: Friction capacities and frequencies of the (k_f F_N, omega~) map.
MAP_KF_FN = (0.005, 0.01, 0.019, 0.03, 0.05, 0.07, 0.1)
MAP_OMEGAS = (0.8, 0.85, 0.9, 0.95, 1.0, 1.05, 1.1)
#: The (k_f F_N, omega~) map's friction capacities (the optimum sweep uses MAP_KF_FN).
MAP_KF_FN_OMEGA = (0.005, 0.01, 0.019, 0.03, 0.05)


def friction_frequency_map(kf_fns=MAP_KF_FN_OMEGA, omegas=MAP_OMEGAS,
                           elements=(1, DEFAULT_ELEMENTS),
                           steps_per_period: int = MAP_STEPS_PER_PERIOD,
                           progress: bool | None = None, **parameters) -> dict:
    """psi_max against (k_f F_N, omega~) for each model of ``elements`` (pull F = k_f F_N/2).

    Returns ``{"kf_fns", "omegas", "elements", "steps_per_period", elements_value: {key:
    array (kf_fns x omegas)}}``.
    """
    out = dict(kf_fns=np.asarray(kf_fns, float), omegas=np.asarray(omegas, float),
               elements=[int(e) for e in elements], steps_per_period=int(steps_per_period))
    for e in out["elements"]:
        out[e] = sweep_grid({"kf_fn": [float(k) for k in kf_fns],
                             "omega": [float(w) for w in omegas]}, progress,
                            desc=f"UKP map, {e} elements", elements=e,
                            steps_per_period=int(steps_per_period), **parameters)
    return out
