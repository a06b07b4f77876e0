"""Family 2: GN22 with the regularised Coulomb law (3') and a penalty normal force.

Friction on every pair with a tangent row: ``F_T = -k_f F_N (2/pi) arctan(alpha (tau @ v - w))``
(force on the structure along ``+tau``; ``w`` the belt speed). ``F_N`` is the prescribed normal
force of a pair without a normal row (the paper's UKP case). A pair *with* a normal row has no
constraint in this family, so its normal force is the penalty law of family 3,
``F_N = max(0, k_N p + c_N p')`` for penetration ``p = n @ u - gap > 0`` (keyword
``normal_stiffness`` required): the arctan family is a pure force method and unilateral
contact needs a penalty spring in it (the book's chapter on the alternatives says so).

Each step is solved by Newton's method in row space (see :mod:`vibrocontact.methods.penalty`, the
same compiled loop). Near zero slip (3') is a dashpot of coefficient ``2 k_f F_N alpha / pi``; the
trapezoidal rule keeps it stable but, once ``dt`` exceeds about ``pi m / (k_f F_N alpha)``, its
discrete velocity and hence ``F_T`` alternate sign from step to step, and plain Newton started
from the previous step's force stops converging for larger ``dt alpha``: the stable step shrinks
like ``1/alpha`` (tests/test_stability_regimes.py measures it).
"""
from __future__ import annotations

import math

import numpy as np

from ..driver import Family, Prepared
from ..problem import NORMAL, Problem, check_scalar
from .penalty import LAW_ARCTAN, RESET_SATURATED, forces_setup


def setup(problem: Problem, rest, *, alpha: float = 1e3, beta0: float = 0.5,
          beta1: float = 0.5, normal_stiffness=None, normal_damping=0.0,
          newton_tol: float = 1e-10, newton_max: int = 30,
          stick_velocity: float | None = None) -> Prepared:
    """Family 2: GN22 + regularised friction (3'), each step by Newton's method.

    Options
    -------
    alpha : sharpness of (3') in 1/velocity units (> 0): ``F_T`` reaches half of ``k_f F_N`` at
        ``|slip velocity| = 1/alpha``. Default ``1e3``.
    beta0, beta1 : GN22 parameters (default trapezoidal ``(1/2, 1/2)``; ``beta1 > 1/2`` damps the
        step-to-step oscillation of ``F_T``).
    normal_stiffness, normal_damping : the penalty normal law for pairs with a normal row.
    newton_tol, newton_max : relative residual of the contact forces and the iteration cap;
        ``stats["newton_iterations"]`` (total) and ``result.iterations`` (per step) report them.
    stick_velocity : the regularised law has no true stick; a pair is *reported* sticking
        (state 1) while its slip speed is below this (default ``1/alpha``, where (3') gives half
        the Coulomb force). It does not change the dynamics.
    energy_tolerance, stop_at_rest, rest_velocity : the driver's (:mod:`vibrocontact.driver`), as
        for ``"constraint"`` (a creeping pair counts as slipping while its speed exceeds
        ``stick_velocity``).

    Raises ContactSolverError (naming the step) when Newton does not converge.
    """
    alpha = check_scalar("alpha", alpha)
    if not alpha > 0:
        raise ValueError(f"alpha must be > 0 (1/velocity), got {alpha}")
    if normal_stiffness is None:
        if np.any(problem.per_pair.kind == NORMAL):
            raise ValueError("method='arctan' has no normal constraint: contacts with a normal row "
                             "need a penalty spring, normal_stiffness (k_N, force/length)")
        normal_stiffness = 0.0
    stick_velocity = 1.0 / alpha if stick_velocity is None else check_scalar("stick_velocity",
                                                                             stick_velocity)
    return forces_setup(problem, rest, method="arctan", law=LAW_ARCTAN, beta0=beta0,
                        beta1=beta1, alpha=alpha, normal_stiffness=normal_stiffness,
                        normal_damping=normal_damping, tangent_stiffness=0.0,
                        tangent_damping=0.0, reset=RESET_SATURATED, newton_tol=newton_tol,
                        newton_max=newton_max, stick_velocity=stick_velocity)


FAMILY = Family("arctan", setup)
run = FAMILY  # the family's runner: run(problem, **options) -> Result


def creep_speed(push: float, kf_fn: float, alpha: float) -> float:
    """Steady creep speed of a block under a sub-critical push ``|push| < k_f F_N`` with (3'):
    ``v = tan(pi push / (2 k_f F_N)) / alpha`` (velocity units), from ``push + F_T(v) = 0``."""
    if abs(push) >= kf_fn:
        return math.inf
    return math.tan(0.5 * math.pi * push / kf_fn) / alpha
