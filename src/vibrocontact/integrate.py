"""`integrate`: one entry point, methods chosen by a string, a plain result object."""
from __future__ import annotations

import numpy as np

from .driver import Family, keyword_parameters, takes_any_keyword
from .methods import METHODS
from .model import _integer, _is_number, _real, _real_array, _type_name
from .problem import prepare
from .result import ContactSolverError, Result, StabilityWarning  # noqa: F401  (re-exported)


def integrate(model, contacts, u0, v0, t_end, dt, *, method: str = "constraint",
              penetration_tolerance: float = 1e-9, save_every: int | None = None,
              t_eval=None, **options) -> Result:
    """Integrate ``M U'' + C U' + K U = R(t)`` with contact pairs from ``t = 0`` to ``t_end``.

    The default ``method="constraint"`` is the paper's: the generalised Newmark scheme GN22 with
    Lagrange multipliers for closed normal pairs (positions placed exactly, perfectly plastic
    impact) and sticking tangent pairs, the slip-row replacement ``P_N + k_f s P_T`` for sliding
    pairs (eqs. 10-11), and the paper's active-set loop: release pairs pulled by
    ``lambda0 < 0`` or ``S_N < 0``, slide pairs whose tangential impulse over the step leaves the
    cone ``k |S_N|`` (stick/slip decided on the whole impact impulse). Contact forces at each time
    are those consistent with the accelerations (the paper's ``lambda0 + lambda2``), so a contact
    that releases leaves no force in the next step's predictor. Turning points, breakaway and
    impacts inside a step get a first-order correction of the friction impulse, which keeps those
    events second order.

    Parameters
    ----------
    model : Model
    contacts : sequence of Contact (may be empty), or one Contact
    u0, v0 : (n,) initial displacement and velocity (length, length/time units). A single number
        is used for every DOF. The initial acceleration follows from the equation of motion with
        the contact forces the initial state needs.
    t_end : final time (>= 0). The grid is ``t_k = k dt``, ``k = 0..ceil(t_end/dt)``.
    dt : time step (> 0). By default every step is saved: a run whose arrays would take more
        than half of the machine's memory is refused before anything is allocated, with the
        size it needs (see :func:`vibrocontact.problem.check_run_size` and
        :func:`vibrocontact.problem.run_bytes`).
    method : ``"constraint"`` (default); see ``vibrocontact.methods.METHODS`` for the others; or
        a :class:`vibrocontact.driver.Family` (a family of one's own, run by the same driver).
    penetration_tolerance : allowed initial penetration ``n @ u0 - gap`` (length units, >= 0).
    save_every : integer k >= 1: save every k-th step and the last one (default: every step).
    t_eval : strictly increasing times in ``[0, t_end]``: save only the grid steps nearest to
        them (``round(t / dt)``; ``Result.t`` holds those grid times, within ``dt/2`` of the
        requested ones; two times that round to one step are refused). Not with
        ``save_every``. Either way the run computes every step, and the running reductions of
        the result (``u_min``, ``u_max`` and their steps, ``total_normal_impulse``,
        ``total_tangent_impulse``, ``impacts``, ``rest_time``) cover every step; a run stopped
        at rest also keeps its last step. The energy check sees the saved rows only (and
        judges nothing, ``stats["energy_growth"]`` NaN, for a loaded system saved in part:
        the work of the load needs every step).
    **options : the method's own keywords (an unknown one is refused with the list of the
        method's options). For ``"constraint"``:

        beta0, beta1 : GN22 parameters (``beta0 = 2 beta``, ``beta1 = gamma`` of classical
            Newmark). Default ``(1/2, 1/2)``, i.e. ``beta = 1/4, gamma = 1/2``: the trapezoidal
            rule (average acceleration), second order, unconditionally stable, conserving the
            energy of the free structure exactly, with no numerical damping of its modes (the
            plastic impacts and the acceleration-level contact forces need none).
            Unconditionally stable iff ``beta0 >= beta1 >= 1/2``; otherwise a
            :class:`StabilityWarning` gives the limit ``omega_max dt <= sqrt(2/(beta1 - beta0))``
            for the model. ``beta0 >= 0`` and ``beta1 >= 1/2`` are required. ``beta0 != beta1``
            also warns where it moves the model's most strongly damped mode more than twice as
            far in a step as its velocity does (``newmark.damper_travel``): that motion is
            spurious, and at contact pairs it can make the energy grow without bound (a known
            defect). ``beta0 = beta1`` keeps it within the velocity's reach.
        stop_at_rest : time (>= 0) after which the run stops once the structure is at rest (all
            velocities below ``rest_velocity`` for three steps, no pair slipping).
        rest_velocity : threshold for ``stop_at_rest`` (> 0; default ``1e-6`` of the peak speed).
        max_iterations : hard cap (integer >= 1) of active-set iterations per step (default 100),
            counting the exhaustive search over the pair states (at most 4**pairs candidates)
            that takes over when the iteration cycles; past it a :class:`ContactSolverError`
            names the step.
        contact_solve : ``"checked"`` (default), ``"paper"`` or ``"lcp"``: how each step's
            contact problem is solved (see :func:`vibrocontact.methods.constraint.setup`).
        event_corrections : ``True`` (default) locates impacts, stops, slip reversals and
            breakaways inside a step and corrects the step's impulses (second order at state
            changes); ``False`` runs the step without them (first order there), with
            ``contact_solve="paper"`` the paper's step as printed.
        energy_tolerance : an :class:`EnergyGrowthWarning` is raised when the energy of a passive
            system (minus the work of the loads) grows by more than this fraction of its scale
            (finite, >= 0; default 0.01), measured from the lowest value reached before: at
            every step for ``method="constraint"`` (and ``"coulomb-plus"``) with the trapezoidal
            rule (whose free step conserves it exactly), on its maximum over windows of a
            quarter of the run for the others (their measured energy oscillates; a rise within
            the first quarter is not seen). ``stats["energy_growth"]`` reports the growth.

    Returns
    -------
    Result

    Raises
    ------
    TypeError
        An argument or option of the wrong type (a string, a bool where a number is wanted,
        ``None`` where a value is required), or an unknown option; named (nothing is computed).
    ValueError
        An argument or option with a bad value (NaN, infinite, out of range, wrong shape, a run
        too large for the memory), named (nothing is computed).
    ContactSolverError
        The active-set loop cycled or hit its cap, naming the step and the pair.

    Examples
    --------
    A unit oscillator launched at speed 1 towards a wall at ``u = 0.5``: it arrives at speed
    ``sqrt(1 - 0.5**2) = 0.87``, the plastic impact takes that momentum, and the spring pulls
    it back off the wall:

    >>> import vibrocontact as vc
    >>> model = vc.Model(M=[[1.0]], K=[[1.0]])
    >>> wall = vc.Contact(normal=[1.0], gap=0.5)
    >>> res = vc.integrate(model, [wall], u0=[0.0], v0=[1.0], t_end=3.0, dt=0.01)
    >>> res.t.shape, res.u.shape
    ((301,), (301, 1))
    >>> bool(res.u.max() <= 0.5 + 1e-12), round(float(res.normal_impulse.sum()), 2)
    (True, 0.86)

    Bad input is refused at the door, with the argument's name:

    >>> vc.integrate(model, [wall], [0.0], [1.0], 3.0, dt="0.01")
    Traceback (most recent call last):
    ...
    TypeError: dt must be a real number, got '0.01' (str)
    >>> vc.integrate(model, [wall], [0.0], [1.0], 3.0, 0.01, beta=0.3)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    TypeError: method='constraint' has no option 'beta'; its options are beta0, beta1, ...
    """
    if isinstance(method, Family):
        runner, method = method, method.name
    elif not isinstance(method, str):
        raise TypeError(f"method must be a string, one of {', '.join(map(repr, METHODS))}, or "
                        f"a vibrocontact.driver.Family; got {method!r} ({_type_name(method)})")
    elif method not in METHODS:
        raise ValueError(f"unknown method {method!r}; available: {', '.join(map(repr, METHODS))}")
    else:
        runner = METHODS[method]
    options = check_options(method, runner, options)
    problem = prepare(model, contacts, u0, v0, t_end, dt, penetration_tolerance, save_every,
                      t_eval)
    return problem.restore_order(runner(problem, **options))


# ---- the methods' options: names from each runner's signature, values checked here ------------

def _optional(check):
    return lambda name, x: None if x is None else check(name, x)


def _beta1(name, x):
    x = _real(name, x)
    if x < 0.5:
        raise ValueError(f"{name} = {x} < 1/2 amplifies every mode (GN22 needs {name} >= 1/2)")
    return x


def _per_pair_value(name, x):
    """A number or one number per contact pair, each finite and >= 0 (the count is the
    runner's check)."""
    if _is_number(x):
        return _real(name, x, low=0.0)
    arr = _real_array(name, x)
    if arr.ndim != 1:
        raise ValueError(f"{name} must be a number or one value per contact, got shape {arr.shape}")
    if not (arr.size and (arr >= 0).all() and (arr < float("inf")).all()):
        raise ValueError(f"{name} must be finite and >= 0 for every contact, got {arr.tolist()}")
    return arr


def _choice(*allowed):
    def check(name, x):
        if not isinstance(x, str):
            raise TypeError(f"{name} must be one of {', '.join(map(repr, allowed))}, got {x!r}")
        if x not in allowed:
            raise ValueError(f"{name} must be one of {', '.join(map(repr, allowed))}, got {x!r}")
        return x
    return check


def _flag(name, x):
    if not isinstance(x, (bool, np.bool_)):
        raise TypeError(f"{name} must be True or False, got {x!r} ({_type_name(x)})")
    return bool(x)


def _positive(name, x):
    return _real(name, x, low=0.0, low_open=True)


def _non_negative(name, x):
    return _real(name, x, low=0.0)


def _count(name, x):
    return _integer(name, x, low=1)


OPTION_CHECKS = {
    # GN22 and the common ones
    "beta0": _non_negative,
    "beta1": _beta1,
    "max_iterations": _count,
    "energy_tolerance": _non_negative,
    "stop_at_rest": _optional(_non_negative),
    "rest_velocity": _optional(_positive),
    "event_corrections": _flag,
    # families 2 and 3 (force laws solved by Newton)
    "alpha": _positive,
    "normal_stiffness": _optional(_per_pair_value),
    "normal_damping": _per_pair_value,
    "tangent_stiffness": _optional(_per_pair_value),
    "tangent_damping": _per_pair_value,
    "reset": _choice("saturated", "zero"),
    "newton_tol": _positive,
    "newton_max": _count,
    "stick_velocity": _optional(_non_negative),
    # family 5 (Moreau-Jean)
    "theta": lambda name, x: _real(name, x, low=0.5, high=1.0),
    "restitution": lambda name, x: _real(name, x, low=0.0, high=1.0),
    "tolerance": _positive,
    "max_sweeps": _count,
}
"""Type and range of each method option, by name; applied to the options a method's runner
accepts (its keyword parameters). An option without an entry here is passed on unchecked (the
runner checks it)."""


def method_options(runner) -> list[str]:
    """Names of a method's options: a :class:`~vibrocontact.driver.Family`'s, or a plain
    runner's keyword parameters after the problem."""
    if isinstance(runner, Family):
        return runner.options()
    return list(keyword_parameters(runner, skip=1))


def check_options(method: str, runner, options: dict) -> dict:
    """Refuse options the method does not have (TypeError listing its options); check the type
    and range of the known ones (:data:`OPTION_CHECKS`); return them converted (floats, ints)."""
    names = method_options(runner)
    takes_any = not isinstance(runner, Family) and takes_any_keyword(runner)
    unknown = [k for k in options if k not in names]
    if unknown and not takes_any:
        s = "s" if len(unknown) > 1 else ""
        raise TypeError(f"method={method!r} has no option{s} {', '.join(map(repr, unknown))}; "
                        f"its options are {', '.join(names)} (and penetration_tolerance)")
    return {k: OPTION_CHECKS[k](k, v) if k in OPTION_CHECKS else v for k, v in options.items()}
