"""The plain result object every method returns, and the solver's exceptions."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


class ContactSolverError(RuntimeError):
    """The contact problem of a step could not be solved (cycling, iteration cap, singular).

    Examples
    --------
    >>> import numpy as np, vibrocontact as vc
    >>> model = vc.Model(np.eye(2), np.zeros((2, 2)))
    >>> wall = vc.Contact(normal=[0.0, 1.0], tangent=[1.0, 0.0], gap=0.01, friction=0.2)
    >>> try:  # the paper's loop alone, capped at one iteration, cannot settle the impact
    ...     vc.integrate(model, [wall], [0.0, 0.0], [1.0, 1.0], 0.1, 0.005,
    ...                  max_iterations=1, contact_solve="paper")
    ... except vc.ContactSolverError as error:
    ...     print(type(error).__name__)
    ContactSolverError
    """


class ContactWarning(UserWarning):
    """At some steps no Coulomb-consistent state existed at the acceleration level (a
    Painleve-type case) and the forces of the impulse level were used (see the message and
    ``stats["impulse_level_resolutions"]``).

    Examples
    --------
    >>> import warnings, vibrocontact as vc
    >>> issubclass(vc.ContactWarning, UserWarning)  # filter it like any warning
    True
    >>> with warnings.catch_warnings():
    ...     warnings.simplefilter("error", vc.ContactWarning)  # turn it into an error
    """


class EnergyGrowthWarning(UserWarning):
    """The mechanical energy of a passive system grew over the run beyond the tolerance
    (numerical instability of the scheme or of the contact treatment).

    Examples
    --------
    >>> import warnings, vibrocontact as vc
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     res = vc.integrate(vc.Model([[1.0]], [[1.0]]), [], [1.0], [0.0], 1.0, 0.1)
    >>> [w.category.__name__ for w in caught]  # the trapezoidal rule conserves the energy
    []
    """


class StabilityWarning(UserWarning):
    """The chosen GN22 parameters are only conditionally stable for this model.

    Examples
    --------
    >>> import warnings, vibrocontact as vc
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     res = vc.integrate(vc.Model([[1.0]], [[1.0]]), [], [1.0], [0.0], 1.0, 0.5,
    ...                        beta0=0.0)
    >>> caught[0].category.__name__
    'StabilityWarning'
    """


@dataclass
class Result:
    """What :func:`integrate` returns. Arrays have one row per saved time.

    Attributes
    ----------
    t : (N+1,) grid times. u, v, a : (N+1, n) displacements, velocities, accelerations.
    state : (N+1, pairs) int: 0 open, 1 stick, 2 slip (state at each time, after the step).
    slip_sign : (N+1, pairs) +1/-1: slip direction along the tangent row (where state == 2).
    normal_force : (N+1, pairs) ``F_N >= 0`` at each time (compression positive).
    tangent_force : (N+1, pairs) friction on the structure along ``+tangent`` (opposes slip).
    normal_impulse, tangent_impulse : (N+1, pairs) impulses transmitted during the step that ends
        at each time (row 0 is zero); they include the velocity jumps of impacts.
    lambda0, lambda1 : (N+1, pairs, 2) the paper's multipliers of each step, ``[..., 0]`` normal,
        ``[..., 1]`` tangential (paper convention: force on the structure ``-P^T lambda``):
        ``lambda0`` the forces at ``t + dt`` that place closed pairs exactly (position level),
        ``lambda1`` the impulses of the velocity jump (plastic impact).
    iterations : (N+1,) active-set iterations of each step (Moreau-Jean: Lemke pivots).
    stats : dict with ``steps``, ``active_set_iterations``, ``wall_time`` (s), ``setup_time`` (s,
        compiling or loading the compiled kernel included), ``us_per_step`` (the time loop only),
        ``bandwidth``, ``energy_growth``, and the contact solver's counts:
        ``contact_solver_iterations``, ``lemke_pivots``, ``impulse_level_resolutions`` (both
        families), ``lcp_steps``, ``loop_failures``, ``loop_rejections``, ``rejected_by``, ...
        (constraint family, see :func:`vibrocontact.methods.constraint.run`).
    status : 0 reached ``t_end``, 1 stopped at rest (see ``stop_at_rest``).
    message : str

    Examples
    --------
    >>> import vibrocontact as vc
    >>> res = vc.integrate(vc.Model([[1.0]], [[1.0]]), [], [1.0], [0.0], 1.0, 0.5)
    >>> res.t
    array([0. , 0.5, 1. ])
    >>> res.u.shape, res.status
    ((3, 1), 0)
    """

    t: np.ndarray
    u: np.ndarray
    v: np.ndarray
    a: np.ndarray
    state: np.ndarray
    slip_sign: np.ndarray
    normal_force: np.ndarray
    tangent_force: np.ndarray
    normal_impulse: np.ndarray
    tangent_impulse: np.ndarray
    lambda0: np.ndarray
    lambda1: np.ndarray
    iterations: np.ndarray
    stats: dict = field(default_factory=dict)
    status: int = 0
    message: str = ""


STATUS_MESSAGES = {
    0: "reached t_end",
    1: "stopped: the structure came to rest",
}
