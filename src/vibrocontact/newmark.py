"""The generalised Newmark scheme GNpj with p = m = 2 (Zienkiewicz, Wood, Hine, Taylor 1984).

With step ``dt`` and parameters ``beta0 = 2*beta``, ``beta1 = gamma`` (classical Newmark),
the new state is written through the acceleration increment ``delta = a_{n+1} - a_n``::

    u_{n+1} = q0 + b0 * delta,   v_{n+1} = q1 + b1 * delta,   a_{n+1} = q2 + b2 * delta

with the predictors ``q_l = sum_{j=l..2} U^(j) dt^(j-l)/(j-l)!`` and the coefficients
``b_l = beta_l dt^(2-l)/(2-l)!`` (``beta2 = 1``), as in the paper's table.
"""
from __future__ import annotations

import math

import numpy as np


def coefficients(dt: float, beta0: float, beta1: float) -> tuple[float, float, float]:
    """Return ``(b0, b1, b2) = (beta0 dt^2/2, beta1 dt, 1)``."""
    return 0.5 * beta0 * dt * dt, beta1 * dt, 1.0


def predictors(u, v, a, dt: float):
    """Return the predictors ``(q0, q1, q2) = (u + dt v + dt^2/2 a, v + dt a, a)``."""
    return u + dt * v + 0.5 * dt * dt * a, v + dt * a, a


def normalised(dt: float, beta0: float, beta1: float, u, v, a):
    """Return the paper's normalised ``(b1*, b2*)`` and ``(q1*, q2*)`` (``b0* = 1``, ``q0* = 0``).

    In this form the unknown is ``U = u_{n+1}``: ``v_{n+1} = q1* + b1* U``,
    ``a_{n+1} = q2* + b2* U``. Requires ``beta0 > 0``.
    """
    b0, b1, b2 = coefficients(dt, beta0, beta1)
    if b0 <= 0.0:
        raise ValueError("the normalised form needs beta0 > 0")
    q0, q1, q2 = predictors(u, v, a, dt)
    b1s, b2s = b1 / b0, b2 / b0
    return (b1s, b2s), (q1 - b1s * q0, q2 - b2s * q0)


def is_unconditionally_stable(beta0: float, beta1: float) -> bool:
    """GN22 is unconditionally stable for undamped linear systems iff ``beta0 >= beta1 >= 1/2``."""
    return beta1 >= 0.5 and beta0 >= beta1


def stability_limit(beta0: float, beta1: float) -> float:
    """Largest stable ``omega*dt`` for an undamped mode: ``sqrt(2/(beta1 - beta0))``.

    Returns ``inf`` when the scheme is unconditionally stable and ``0`` when ``beta1 < 1/2``
    (the scheme then amplifies every mode).
    """
    if beta1 < 0.5:
        return 0.0
    if beta0 >= beta1:
        return math.inf
    return math.sqrt(2.0 / (beta1 - beta0))


def amplification_matrix(omega_dt: float, beta0: float, beta1: float, zeta: float = 0.0):
    """Amplification matrix of GN22 on ``x'' + 2 zeta w x' + w^2 x = 0`` for the state ``(x, dt v)``.

    One step maps ``(x_n, dt v_n)`` to ``(x_{n+1}, dt v_{n+1})``; the scheme is stable when the
    spectral radius is at most one (with simple eigenvalues on the unit circle).
    """
    W = float(omega_dt)
    b0, b1 = 0.5 * beta0, beta1  # coefficients in units of dt
    # a_n from the equation of motion; delta from the equation at n+1.
    # state s = (x, y = dt*v, z = dt^2*a); z_n = -W^2 x - 2 zeta W y.
    denom = 1.0 + 2.0 * zeta * W * b1 + W * W * b0
    m = np.zeros((2, 2))
    for col, (x, y) in enumerate(((1.0, 0.0), (0.0, 1.0))):
        z = -W * W * x - 2.0 * zeta * W * y
        q0 = x + y + 0.5 * z
        q1 = y + z
        # z_{n+1} = z + d ; equation: z_{n+1} + 2 zeta W y_{n+1} + W^2 x_{n+1} = 0
        d = -(z + 2.0 * zeta * W * q1 + W * W * q0) / denom
        m[0, col] = q0 + b0 * d
        m[1, col] = q1 + b1 * d
    return m


def damper_travel(rate_dt: float, beta0: float, beta1: float) -> float:
    """One GN22 step of a DOF held by its damping alone (``x'' + r x' = 0``, ``rate_dt = r dt``,
    from a consistent start ``a = -r v``): the displacement of the step over ``dt v``.

    The exact travel is ``(1 - exp(-r dt)) / (r dt)`` of ``dt v`` (at most 1). With
    ``beta0 = beta1`` the step's stays within ``[0, 1]`` for every ``r dt``; otherwise it grows
    like ``r dt (beta0 - beta1) / (2 beta1)``: a stiffly damped DOF (``r dt >> 1``, the high
    modes of stiffness-proportional damping) moves far beyond its velocity's reach, because
    the displacement weighs the step's accelerations by ``beta0`` and the velocity by ``beta1``.
    """
    R = float(rate_dt)
    # 1 - R ((1 - beta0) + beta0 v_{n+1}/v_n) / 2 over one denominator: no cancellation for
    # beta0 >= beta1 >= 1/2 (the travel of the trapezoidal rule at R = 1e6 is 2e-6)
    return (R * R * (beta0 - beta1) + R * (2.0 * beta1 - 1.0) + 2.0) / (2.0 * (1.0 + R * beta1))
