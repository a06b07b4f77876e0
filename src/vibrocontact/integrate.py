"""`integrate`: one entry point, methods chosen by a string, a plain result object."""
from __future__ import annotations

from .methods import METHODS
from .problem import prepare
from .result import ContactSolverError, Result, StabilityWarning  # noqa: F401  (re-exported)


def integrate(model, contacts, u0, v0, t_end, dt, *, method: str = "constraint",
              penetration_tolerance: float = 1e-9, **options) -> Result:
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
    contacts : sequence of Contact (may be empty)
    u0, v0 : (n,) initial displacement and velocity. The initial acceleration follows from the
        equation of motion with the contact forces the initial state needs.
    t_end : final time (>= 0). The grid is ``t_k = k dt``, ``k = 0..ceil(t_end/dt)``.
    dt : time step (> 0).
    method : ``"constraint"`` (default); see ``vibrocontact.methods.METHODS`` for the others.
    penetration_tolerance : allowed initial penetration ``n @ u0 - gap`` (length units).
    **options : the method's own keywords. For ``"constraint"``:

        beta0, beta1 : GN22 parameters (``beta0 = 2 beta``, ``beta1 = gamma`` of classical
            Newmark). Default ``(1/2, 1/2)``, i.e. ``beta = 1/4, gamma = 1/2``: the trapezoidal
            rule (average acceleration), second order, unconditionally stable, conserving the
            energy of the free structure exactly, with no numerical damping of its modes (the
            plastic impacts and the acceleration-level contact forces need none). Unconditionally stable iff
            ``beta0 >= beta1 >= 1/2``; otherwise a :class:`StabilityWarning` gives the limit
            ``omega_max dt <= sqrt(2/(beta1 - beta0))`` for the model.
        stop_at_rest : time after which the run stops once the structure is at rest (all
            velocities below ``rest_velocity`` for three steps, no pair slipping).
        rest_velocity : threshold for ``stop_at_rest`` (default ``1e-6`` of the peak speed).
        max_iterations : hard cap of active-set iterations per step (default 100), counting the
            exhaustive search over the pair states (at most 4**pairs candidates) that takes over
            when the iteration cycles; past it a :class:`ContactSolverError` names the step.
        energy_tolerance : an :class:`EnergyGrowthWarning` is raised when the energy of a passive
            system (minus the work of the loads) grows by more than this fraction of its scale.

    Returns
    -------
    Result

    Raises
    ------
    ValueError
        Bad input, named (nothing is computed).
    ContactSolverError
        The active-set loop cycled or hit its cap, naming the step and the pair.
    """
    if method not in METHODS:
        raise ValueError(f"unknown method {method!r}; available: {', '.join(map(repr, METHODS))}")
    problem = prepare(model, contacts, u0, v0, t_end, dt, penetration_tolerance)
    return METHODS[method](problem, **options)
