"""Family 1, the paper's constraint method: GN22 + Lagrange multipliers + active set."""
from __future__ import annotations

import math
import warnings

import numpy as np

from .. import _kernel
from ..driver import Family, Prepared
from ..newmark import damper_travel, is_unconditionally_stable, stability_limit
from ..problem import Problem, check_scalar, derived, kernel_array, step_response
from ..records import MassRows, StepMatrices
from ..result import (ContactSolverError, ContactWarning, StabilityWarning, allocate,
                      caller_stacklevel)


def check_newmark(problem: Problem, beta0, beta1) -> tuple[float, float]:
    """Validate GN22's parameters; warn with the model's step limit when only conditionally stable,
    and when ``beta0 != beta1`` moves the model's most strongly damped mode further than
    ``DAMPER_TRAVEL_LIMIT`` times its velocity's reach in a step (:func:`newmark.damper_travel`
    at ``dt`` times the largest eigenvalue of ``M^-1 C``). The warnings name the caller outside
    the package."""
    beta0, beta1 = check_scalar("beta0", beta0), check_scalar("beta1", beta1)
    if beta1 < 0.5:
        raise ValueError(f"beta1 = {beta1} < 1/2 amplifies every mode (GN22 needs beta1 >= 1/2)")
    if beta0 < 0:
        raise ValueError(f"beta0 must be >= 0, got {beta0}")
    if not is_unconditionally_stable(beta0, beta1):
        model, dt = problem.model, problem.dt
        limit = stability_limit(beta0, beta1)
        w_max = problem.largest_frequency()  # dense eigh when small, else Lanczos on the band
        where = "within" if w_max * dt <= limit else "BEYOND"
        warnings.warn(
            f"GN22 with beta0={beta0:g}, beta1={beta1:g} is only conditionally stable: "
            f"omega_max*dt <= {limit:.4g}, i.e. dt <= {limit / w_max if w_max > 0 else math.inf:.4g} "
            f"for this model (omega_max = {w_max:.4g}); dt = {dt:.4g} is {where} the limit",
            StabilityWarning, stacklevel=caller_stacklevel())
    if beta0 != beta1:
        rate_dt = problem.largest_damping_rate() * problem.dt
        travel = abs(damper_travel(rate_dt, beta0, beta1))
        if travel > DAMPER_TRAVEL_LIMIT:
            warnings.warn(
                f"GN22 with beta0={beta0:g} != beta1={beta1:g} moves this model's most strongly "
                f"damped mode (c/m dt = {rate_dt:.3g}) {travel:.3g} times as far in a step as "
                "its velocity does (newmark.damper_travel). That motion is spurious, and at "
                "contact pairs it can make the energy grow without bound (a known defect, "
                "measured on a damped frame landing on a floor and on the paper's vibromotor). "
                "beta0 = beta1 keeps it within the velocity's reach for every dt.",
                StabilityWarning, stacklevel=caller_stacklevel())
    return beta0, beta1


#: :func:`check_newmark` warns when a step moves the most strongly damped mode further than
#: this many times its velocity's reach (``dt v``); with ``beta0 = beta1`` it is at most 1
DAMPER_TRAVEL_LIMIT = 2.0


def setup(problem: Problem, rest, *, beta0: float = 0.5, beta1: float = 0.5,
          max_iterations: int = 100, contact_solve: str = "checked",
          event_corrections: bool = True) -> Prepared:
    """Set up the constraint method on a prepared problem for the driver (see
    :func:`vibrocontact.integrate` and :mod:`vibrocontact.driver`, which takes
    ``energy_tolerance``, ``stop_at_rest`` and ``rest_velocity``).

    The contact problem of each step
    --------------------------------
    ``contact_solve="checked"`` (default): the paper's active-set loop (position level
    ``lambda0``, velocity jump ``lambda1``, stick/slip judged on the step's impulses, with the
    event corrections of turning points, breakaways and impacts inside a step) runs first, as a
    warm start: on single pairs and the scenes it is exact where it applies and second order.
    Its answer is then checked against the step's conditions: a pair it closes is one the free
    motion would make penetrate; the friction impulse lies inside the cone; no DOF moves further
    than its velocities and accelerations over the step allow; a passive system gains no energy
    (1e-10 relative). When the loop cycles, stalls (``max_iterations``), meets contradictory
    constraints, or fails a check, the step is solved as two linear complementarity problems
    (position level with Coulomb at t+dt, then the plastic velocity jump; planar friction as two
    facets per pair, the Stewart-Trinkle / Anitescu-Potra form) by Lemke's method
    (:mod:`vibrocontact.contact_lcp`), which has a solution for every step and finds it. The
    forces at t+dt come from the acceleration level (the loop, then an LCP if it cycles); where no
    Coulomb-consistent state exists there (a Painleve-type case) the forces of the position level
    are used and the step is counted (``stats["impulse_level_resolutions"]``). Static friction:
    a pair stuck at t_n holds with ``k_s``; a slip that stops inside a step sticks while the
    friction impulse stays within ``k_f`` before the stop and ``k_s`` after it.

    ``contact_solve="paper"``: the paper's loop alone: no checks, no LCP, no static stick at a
    stop; where the loop fails the run stops with ContactSolverError. ``contact_solve="lcp"``: the
    LCPs alone at every step (they locate no event inside a step: first order at state changes).

    Event corrections
    -----------------
    ``event_corrections=True`` (default): state changes inside a step are located (at theta*dt,
    the free-flight gap, the slip speed or the holding force linear in time) and the step's
    impulses are corrected to first order in theta: an impact keeps the tangential travel of the
    flight before it; a slip that reverses gets the friction impulse of the old direction up to
    the stop and of the new one after it (with ``k_s > k_f`` static friction is tried first); a
    breakaway gets the holding force's impulse up to theta*dt and the kinetic one after; a pair
    loaded at t_n that opens is redone with its release at t_n. These keep impacts, stops and
    breakaways second order. ``event_corrections=False``: none of them; every state change takes
    effect at the end of its step and the end-point impulses are used as they are (first order
    at state changes). With ``contact_solve="paper"`` this is the paper's step as printed: its
    active-set loop (release pulled pairs, slide pairs that leave the cone, repeat), warm-started
    from the state at t_n, with a grazing pair (placed, yet pulled over the step) let go with a
    zero impulse so the loop can end.

    ``stats``: ``loop_passes`` (list: ``loop_passes[m]`` steps whose last loop took m passes; a
    pass solves both levels for one active set, so m = 1 is a step whose warm start was kept and
    m - 1 is the number of active-set changes; 0 for steps the LCP alone solved),
    ``event_redos`` (steps redone with a release at t_n), ``placement_projections`` (steps
    whose positions were projected onto the surfaces of penetrating pairs after an LCP step),
    ``contact_solver_iterations`` (loop iterations + Lemke pivots), ``lemke_pivots``,
    ``lcp_steps`` (steps solved by the LCP), ``loop_failures``, ``loop_rejections`` (loop answers
    that failed a check), ``impulse_level_resolutions``, ``acceleration_lcps``.
    """
    beta0, beta1 = check_newmark(problem, beta0, beta1)
    if int(max_iterations) < 1:
        raise ValueError("max_iterations must be >= 1")
    modes = {"checked": 0, "paper": 1, "lcp": 2}
    if contact_solve not in modes:
        raise ValueError(f"contact_solve must be one of {sorted(modes)}, got {contact_solve!r}")
    if not isinstance(event_corrections, (bool, np.bool_)):
        raise TypeError(f"event_corrections must be True or False, got {event_corrections!r}")
    if beta0 == 0 and np.any(problem.per_pair.kind == _kernel.NORMAL):
        raise ValueError("beta0 = 0 (explicit) cannot place closed normal pairs at t + dt; "
                         "use beta0 > 0")
    P = problem
    n, c, dt, rows = P.n, P.pairs, P.dt, P.rows
    C = P.model.C
    b0, b1 = 0.5 * beta0 * dt * dt, beta1 * dt
    # the step matrix and the constraint-space (Delassus) matrices: the model's, the pairs'
    # and the step's alone, so computed once for them (the model and the pairs are immutable)
    Lfac, Y, DA = (kernel_array(x) for x in step_response(
        P, b0, b1, "the step matrix M + b1 C + b0 K is not positive definite (K strongly "
        "indefinite for this dt?)"))
    Z, CZ, DM, DCZ = (kernel_array(x) for x in derived(
        P.model, ("mass response", *P.contacts), lambda: mass_response(P)))

    # initial state: the free accelerations and the closed pairs; the kernel finds the contact
    # forces this state needs (acceleration level) and the consistent accelerations
    u0, v0 = P.u0, P.v0
    a_free = P.solve_mass(P.load_at(0) - C @ v0 - P.model.K @ u0)
    closed = P.initially_closed()
    st_v = np.where(closed, _kernel.STICK, _kernel.OPEN).astype(np.int64)
    pairs = P.per_pair
    vslip = rows[1::2] @ v0 - pairs.wsurf
    tol_v = (1e-10 * (np.abs(pairs.wsurf) + np.abs(rows[1::2] @ v0))
             + 1e-12 * P.dt * np.abs(rows @ a_free).max(initial=0.0) + 1e-300)
    kfe0 = np.array([_kernel.sliding_coefficient(pairs.kf[j], pairs.cgamma[j], pairs.ca[j],
                                                 pairs.cb[j], pairs.cbeta[j], vslip[j])
                     for j in range(c)], float)

    store = allocate(P.plan, n, c, multipliers=True, max_iterations=int(max_iterations))
    scratch = _kernel.workspace(n, c, int(max_iterations))
    a_free, vslip, kfe0, tol_v = (np.ascontiguousarray(x) for x in (a_free, vslip, kfe0, tol_v))
    head = (P.bands, StepMatrices(Lfac, rows, Y, DA), MassRows(Z, CZ, DM, DCZ), P.per_pair,
            P.loads, dt, beta0, beta1, u0, v0, a_free, st_v, vslip, kfe0, tol_v, *rest,
            int(max_iterations), modes[contact_solve], bool(event_corrections))
    counts = scratch[12]

    def failure(status, where, more):
        culprit = more[0]
        if status == 6:
            return ContactSolverError("the initial contact forces could not be found "
                                      "(redundant or inconsistent constraints at t = 0)")
        who = f", pair {culprit}" if culprit >= 0 else ""
        if status == 2:
            return ContactSolverError(f"the step's contact problem was not solved at {where}: "
                                      "Lemke's method ended on a ray (contradictory constraints?)"
                                      if contact_solve != "paper" else
                                      f"no consistent acceleration-level state at {where}{who} "
                                      "(contact_solve='paper')")
        if status == 3:
            return ContactSolverError(f"the paper's active-set loop failed at {where}{who} "
                                      f"(it cycled, met contradictory constraints or hit "
                                      f"max_iterations = {max_iterations}; "
                                      "contact_solve='paper' has no fall-back)")
        if status == 4:
            return ContactSolverError(f"singular, inconsistent constraint system at {where}: "
                                      "contradictory constraints")
        return FloatingPointError(f"the solution became non-finite at {where}: an unstable step, "
                                  "or the falling branch of a continuous friction part (20) "
                                  "driving the slip without bound (the paper's breakdown)")

    def report(last, more):
        painleve = int(more[1])
        if painleve:
            warnings.warn(f"at {painleve} step(s) no stick/slip state of the pairs satisfied "
                          "Coulomb's law at the acceleration level (a Painleve-type "
                          "inconsistency of frictional contact): the forces of the impulse level "
                          "were used there; a smaller dt usually removes it", ContactWarning,
                          stacklevel=caller_stacklevel())
        iterations = store.iteration_total()
        passes = store.iteration_counts  # without its trailing zeros below
        return dict(active_set_iterations=iterations, contact_solve=contact_solve,
                    event_corrections=bool(event_corrections),
                    # passes[m]: steps whose last loop took m passes
                    loop_passes=passes[: passes.nonzero()[0][-1] + 1 if passes.any() else 0]
                    .tolist(),
                    event_redos=int(counts[12]), placement_projections=int(counts[13]),
                    contact_solver_iterations=int(iterations + counts[1]),
                    lemke_pivots=int(counts[1]), lcp_solves=int(counts[0] + counts[5]),
                    lcp_steps=int(counts[3] + counts[4]) if contact_solve != "lcp" else last,
                    loop_failures=int(counts[4]), loop_rejections=int(counts[3]),
                    acceleration_lcps=int(counts[5]),
                    rejected_by=dict(selection=int(counts[6]), cone=int(counts[7]),
                                     displacement=int(counts[8]), energy=int(counts[9])),
                    lcp_mid_step_placements=int(counts[10]),
                    impulse_only_steps=int(counts[11]), impulse_level_resolutions=painleve,
                    # the name of earlier versions (closed pairs were held stuck there)
                    forced_stick_steps=painleve)

    # the trapezoidal rule conserves the balance of a free step exactly: a rise at any step,
    # the first quarter's too, is the contact solve's, and counts
    window = 1 if beta0 == 0.5 and beta1 == 0.5 else None
    return Prepared(_kernel.run, head, store, (scratch,), failure, report, energy_window=window)


def mass_response(P: Problem) -> tuple[np.ndarray, ...]:
    """``(Z, CZ, DM, DCZ)``: the responses ``Z = M^-1 P^T``, ``CZ = M^-1 C Z`` of the mass to
    the contact rows ``P`` and their constraint-space matrices ``DM = P Z``, ``DCZ = P CZ``
    (C order)."""
    rows, C = P.rows, P.model.C
    if P.pairs:
        Z = P.solve_mass(rows.T)
        CZ = P.solve_mass(C @ Z)
    else:
        Z = CZ = np.zeros((P.n, 0))
    Z, CZ = (np.ascontiguousarray(x) for x in (Z, CZ))
    return tuple(np.ascontiguousarray(x) for x in (Z, CZ, rows @ Z, rows @ CZ))


def setup_plus(problem: Problem, rest, **options) -> Prepared:
    """Family 4: Coulomb friction plus the continuous part (13)/(20), on the constraint method
    (the options of :func:`setup`). The pairs set the part (``Contact(friction_gamma=...,
    friction_curve=...)``); a problem in which no pair has one is refused, rather than run as
    plain Coulomb friction (that is family 1, ``"constraint"``) under this family's name."""
    if not np.any(problem.per_pair.cgamma > 0.0):
        raise ValueError("method='coulomb-plus' is Coulomb friction plus the continuous part "
                         "(13)/(20), but no pair sets friction_gamma > 0: set friction_gamma "
                         "(and friction_curve) on the pairs, or use method='constraint' for "
                         "plain Coulomb friction")
    return setup(problem, rest, **options)


setup_plus.__wrapped__ = setup  # its options are setup's (Family.options reads the signature)

FAMILY = Family("constraint", setup)
PLUS_FAMILY = Family("coulomb-plus", setup_plus)
run = FAMILY  # the family's runner: run(problem, **options) -> Result
