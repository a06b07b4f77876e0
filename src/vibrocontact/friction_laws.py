"""Friction laws of the paper (eqs. 3, 3', 6, 13, 20) as plain, vectorised functions.

Sign convention, everywhere in this module: ``v`` is the slip velocity of the pair,
``v = P_T U'`` (paper's notation), and every returned force is the tangential force
*on the body* along the same tangent, so friction opposes slip: ``F_T * v <= 0``.
This is the convention of the paper's eq. (17) (``-k_f F_N sign(u')`` on the
right-hand side). The paper's eq. (4) puts a further minus in front of
``P_T^T F_T``; read together with (3) that would push along the slip, so the book
takes it as a slip of sign and uses ``+P_T^T F_T`` with ``F_T`` from here.

``kf_fn`` is the product ``k_f F_N`` (friction coefficient times normal force, a
force, >= 0). Units are any consistent set: forces in N, velocities in m/s,
displacements in m, then ``alpha`` is in s/m and a damper coefficient in N s/m.

The arctan law (3') and law (20) are evaluated through their one definition in
:mod:`vibrocontact.contact_laws` (the one the integrators use, with its overflow policy);
the friction chapter's one-block steppers are in :mod:`vibrocontact.studies.friction_law_steps`.
"""
from __future__ import annotations

import math

import numpy as np

from .contact_laws import (arctan_shape_slopes, arctan_shapes, sliding_coefficient_slopes,
                           sliding_coefficients)


# ---------------------------------------------------------------- Coulomb (3), (3')


def coulomb_friction_set(v, kf_fn):
    """Coulomb's set-valued law (3) as the interval ``[lower, upper]`` of admissible forces.

    For ``v > 0`` the set is the single value ``-kf_fn``, for ``v < 0`` it is ``+kf_fn``,
    and at ``v = 0`` it is the whole interval ``[-kf_fn, kf_fn]`` (stick: the force is
    whatever the constraint ``P_T U' = 0`` needs, up to the limit). Returns two arrays.
    """
    v = np.asarray(v, dtype=float)
    lower = np.where(v > 0, -kf_fn, np.where(v < 0, kf_fn, -kf_fn)).astype(float)
    upper = np.where(v > 0, -kf_fn, np.where(v < 0, kf_fn, kf_fn)).astype(float)
    return lower, upper


def arctan_friction(v, kf_fn, alpha):
    """Regularised Coulomb law (3'): ``F_T = -kf_fn * (2/pi) * arctan(alpha v)``.

    ``alpha`` (units 1/velocity) sets how sharp the regularisation is: the force reaches
    half of ``kf_fn`` at ``|v| = 1/alpha``.
    """
    return -kf_fn * arctan_shapes(alpha, np.asarray(v, dtype=float))


def arctan_slope(kf_fn, alpha):
    """Magnitude of ``dF_T/dv`` of (3') at ``v = 0``: ``2 kf_fn alpha / pi``.

    Near zero slip the law acts as a linear damper of this coefficient (N s/m): the
    stiffness-like quantity that limits an explicit step to ``dt < 2 m / c``.
    """
    slope = kf_fn * arctan_shape_slopes(alpha, 0.0)  # a float, or an array for an array alpha
    return float(slope) if np.ndim(slope) == 0 else slope


def arctan_friction_derivative(v, kf_fn, alpha):
    """``dF_T/dv`` of (3'): ``-(2 kf_fn alpha / pi) / (1 + (alpha v)^2)`` (always <= 0)."""
    return -kf_fn * arctan_shape_slopes(alpha, np.asarray(v, dtype=float))


# ------------------------------------------------------------ spring-dashpot law (6)


def spring_dashpot_friction(slip_displacement, slip_velocity, anchor, kf_fn, k_contact,
                            c_contact, reset="zero"):
    """One evaluation of the phenomenological law (6); returns ``(F_T, new_anchor)``.

    While sticking, a spring ``k_contact`` (N/m) and a dashpot ``c_contact`` (N s/m) in
    parallel carry the tangential force, measured from the anchor ``anchor = P_T U0``
    (the slip displacement when sticking began)::

        trial = k_contact (x - x0) + c_contact v,   F_T = -trial        if |trial| < kf_fn
                                                    F_T = -kf_fn sign(trial)  otherwise

    (``x = slip_displacement = P_T U``, ``v = slip_velocity = P_T U'``; ``F_T`` on the
    body, opposing the deformation). On saturation the anchor is reset:

    - ``reset="zero"`` (the paper's text after (6)): the deformation is "taken equal to
      zero", ``x0 = x``. Under steady sliding the spring then reloads from zero, so the
      force is a sawtooth between 0 and ``kf_fn``.
    - ``reset="saturated"``: the anchor is dragged along so that the spring alone holds
      the limit, ``x0 = x - sign(trial) kf_fn / k_contact`` (elasto-plastic reading;
      a rectangular force-displacement loop).

    Scalars or arrays (elementwise, one entry per pair).
    """
    if reset not in ("zero", "saturated"):
        raise ValueError(f"reset must be 'zero' or 'saturated', got {reset!r}")
    x = np.asarray(slip_displacement, dtype=float)
    trial = k_contact * (x - anchor) + c_contact * np.asarray(slip_velocity, dtype=float)
    saturated = np.abs(trial) >= kf_fn
    direction = np.sign(trial)
    force = np.where(saturated, -kf_fn * direction, -trial)
    if reset == "zero":
        reset_anchor = x
    else:
        reset_anchor = x - direction * kf_fn / k_contact
    new_anchor = np.where(saturated, reset_anchor, anchor)
    if force.ndim == 0:
        return float(force), float(new_anchor)
    return force, new_anchor


def spring_dashpot_history(slip_displacement, dt, kf_fn, k_contact, c_contact, reset="zero"):
    """Force of law (6) along a prescribed slip history ``x(t_n)`` (uniform step ``dt``).

    The velocity is the backward difference ``(x_n - x_{n-1})/dt`` (zero at n = 0) and the
    anchor starts at ``x_0``. Returns the array of forces ``F_T`` on the body.
    """
    x = np.asarray(slip_displacement, dtype=float)
    force = np.empty_like(x)
    anchor = x[0]
    for n in range(x.size):
        velocity = 0.0 if n == 0 else (x[n] - x[n - 1]) / dt
        force[n], anchor = spring_dashpot_friction(x[n], velocity, anchor, kf_fn,
                                                   k_contact, c_contact, reset)
    return force


def dissipated_work(slip_displacement, force):
    """Work done by the body against friction, ``-sum F_T dx`` (trapezoidal), in J.

    Positive when friction dissipates. For Coulomb friction over one slip cycle of
    amplitude ``X`` it is ``4 kf_fn X``.
    """
    x = np.asarray(slip_displacement, dtype=float)
    f = np.asarray(force, dtype=float)
    return float(-np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(x)))


# ------------------------------------------------------ family (20) and its parts (13)


def _family20_factor(v, gamma, a, b, beta, velocity_scale):
    """``1 + gamma (1 - a e^{beta|s|} - b e^{-beta|s|})`` (``-inf`` where the exponent passes
    :data:`~vibrocontact.contact_laws.EXP_LIMIT`), through the one definition of (20)."""
    return sliding_coefficients(1.0, gamma, a, b, beta * velocity_scale,
                                np.asarray(v, dtype=float))


def family20(v, kf_fn, gamma, a=3 / 7, b=4 / 7, beta=10.0, velocity_scale=1.0):
    """The full friction law (20), read literally::

        F_T = -kf_fn sign(v) [1 + gamma (1 - a e^{beta|s|} - b e^{-beta|s|})],  s = velocity_scale v

    The paper's Fig. 3 uses ``a = 3/7, b = 4/7, beta = 10``, ``gamma in {0, 20, 40, 60, 80}``
    (``a + b = 1``). The paper does not give the velocity unit in which ``beta`` is
    measured, hence ``velocity_scale`` (``beta`` acts on ``velocity_scale * v``). At
    ``v = 0`` this returns 0: there the Coulomb part is set-valued and the integrator
    treats it as a stick constraint (2b).
    """
    return -kf_fn * np.sign(v) * _family20_factor(v, gamma, a, b, beta, velocity_scale)


def family20_continuous(v, kf_fn, gamma, a=3 / 7, b=4 / 7, beta=10.0, velocity_scale=1.0):
    """Only the continuous part of (20), the ``V(U')`` of (13)::

        V = -kf_fn gamma (1 - a e^{beta|s|} - b e^{-beta|s|}) sign(v),   s = velocity_scale v

    This is what an integrator adds as a force when the Coulomb part is kept as the
    constraints (2a), (2b). It is continuous at ``v = 0`` (the bracket vanishes there,
    since ``a + b = 1``). Force on the body, N.
    """
    return -kf_fn * np.sign(v) * (_family20_factor(v, gamma, a, b, beta, velocity_scale) - 1.0)


def family20_continuous_derivative(v, kf_fn, gamma, a=3 / 7, b=4 / 7, beta=10.0,
                                   velocity_scale=1.0):
    """``dV/dv`` of :func:`family20_continuous` (N s/m), for a Newton iteration::

        dV/dv = kf_fn gamma beta velocity_scale (a e^{beta|s|} - b e^{-beta|s|})

    Even in ``v`` and continuous at 0, where it is ``kf_fn gamma beta scale (a - b)``:
    negative for ``a < b``, i.e. a positive damper on the rising branch. It changes sign
    at the extremum ``v*`` and is positive (a negative damper) on the falling branch.
    """
    return -kf_fn * sliding_coefficient_slopes(1.0, gamma, a, b, beta * velocity_scale,
                                               np.asarray(v, dtype=float))


def family20_extremum(a=3 / 7, b=4 / 7, beta=10.0, velocity_scale=1.0):
    """Extremum of the bracket of (20): ``(v*, bracket(v*))``.

    ``v* = ln(b/a) / (2 beta velocity_scale)`` and the bracket there is
    ``1 - 2 sqrt(a b)`` (derived with sympy in the friction chapter), so the law's peak
    is ``kf_fn (1 + gamma (1 - 2 sqrt(ab)))``. Needs ``a, b > 0``.
    """
    v_star = math.log(b / a) / (2.0 * beta * velocity_scale)
    return v_star, 1.0 - 2.0 * math.sqrt(a * b)


def family20_bracket_zero(a=3 / 7, b=4 / 7, beta=10.0, velocity_scale=1.0):
    """Second zero of the bracket of (20) (the first is ``v = 0``): ``ln(b/a) / beta``.

    Valid for ``a + b = 1``; beyond it the continuous part changes sign and, read
    literally, falls without bound.
    """
    return math.log(b / a) / (beta * velocity_scale)
