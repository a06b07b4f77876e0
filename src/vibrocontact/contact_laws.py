"""The contact laws, each defined once and compiled two ways.

* :func:`sliding_coefficient`: the friction coefficient of a slipping pair under law (20),
  ``k_f (1 + gamma (1 - a e^{beta |v|} - b e^{-beta |v|}))`` (dimensionless when ``k_f`` is;
  ``beta`` in 1/velocity, ``v`` the slip velocity).
* :func:`arctan_shape`: the regularised Coulomb law (3') as ``F_T / (-k_f F_N)``:
  ``(2/pi) arctan(alpha v)`` (``alpha`` in 1/velocity), and its slope in ``v``.
* :func:`penalty_normal_force`: the penalty spring-dashpot of a normal row,
  ``F_N = k g + c g'`` while the pair penetrates (``g > 0``) and pushes (``F_N > 0``), else 0;
  ``k`` in force/length, ``c`` in force time/length, ``g`` the penetration (length) and ``g'``
  its rate. A dashpot never pulls a separating pair.

One overflow policy for (20): when the exponent ``beta |v|`` exceeds :data:`EXP_LIMIT`, the
coefficient is ``-inf`` (the falling branch without bound), which the integrators report as a
breakdown instead of carrying a huge finite force on.

Each name is a scalar function compiled by numba (``inline="always"``: the kernels call it in
their inner loops at no cost) and callable from Python; the plural names
(:data:`arctan_shapes`, ...) apply the same source to numpy arrays: it is written with
numpy's element-wise functions, so one source serves both. Law (20) has a branch (its overflow
policy), which numba compiles only on scalars: :func:`sliding_coefficients` and
:func:`sliding_coefficient_slopes` are its numpy form next to it (``np.where`` for the
branch), held equal to the compiled form by a test.
"""
import math

import numpy as np
from numba import njit

#: Exponent ``beta |v|`` beyond which law (20)'s coefficient is ``-inf`` (``e^709`` overflows).
EXP_LIMIT = 700.0

def _sliding_coefficient(kf, gamma, ca, cb, cbeta, v):
    """Coefficient of law (20) at slip velocity ``v``; ``-inf`` beyond :data:`EXP_LIMIT`."""
    if gamma == 0.0:
        return kf
    x = cbeta * abs(v)
    if x > EXP_LIMIT:
        return -math.inf
    return kf * (1.0 + gamma * (1.0 - ca * math.exp(x) - cb * math.exp(-x)))


def _sliding_coefficient_slope(kf, gamma, ca, cb, cbeta, v):
    """``d k / d|v|`` of :func:`sliding_coefficient` (1/velocity); 0 beyond the limit."""
    if gamma == 0.0:
        return 0.0
    x = cbeta * abs(v)
    if x > EXP_LIMIT:
        return 0.0
    return kf * gamma * cbeta * (cb * math.exp(-x) - ca * math.exp(x))


def _arctan_shape(alpha, v):
    """``(2/pi) arctan(alpha v)``: law (3') divided by ``-k_f F_N``."""
    return (2.0 / math.pi) * np.arctan(alpha * v)


def _arctan_shape_slope(alpha, v):
    """``d/dv`` of :func:`arctan_shape`: ``(2/pi) alpha / (1 + (alpha v)^2)``."""
    return (2.0 / math.pi) * alpha / (1.0 + (alpha * v) ** 2)


def _penalty_normal_force(stiffness, damping, penetration, rate):
    """Penalty ``F_N`` of a normal row (>= 0); 0 while open or while the dashpot would pull."""
    return np.maximum(stiffness * penetration + damping * rate, 0.0) * (penetration > 0.0)


def _compiled(py_func):
    return njit(cache=True, error_model="numpy", _nrt=False, inline="always")(py_func)


def sliding_coefficients(kf, gamma, ca, cb, cbeta, v):
    """:func:`sliding_coefficient` on numpy arrays (broadcast); the same policy."""
    kf, gamma = np.asarray(kf, float), np.asarray(gamma, float)
    x = np.asarray(cbeta, float) * np.abs(v)
    with np.errstate(over="ignore", invalid="ignore"):
        k = kf * (1.0 + gamma * (1.0 - ca * np.exp(np.minimum(x, EXP_LIMIT)) - cb * np.exp(-x)))
    return np.where(gamma == 0.0, kf, np.where(x > EXP_LIMIT, -math.inf, k))


def sliding_coefficient_slopes(kf, gamma, ca, cb, cbeta, v):
    """:func:`sliding_coefficient_slope` on numpy arrays (broadcast); the same policy."""
    gamma = np.asarray(gamma, float)
    x = np.asarray(cbeta, float) * np.abs(v)
    slope = kf * gamma * cbeta * (cb * np.exp(-x) - ca * np.exp(np.minimum(x, EXP_LIMIT)))
    return np.where((gamma == 0.0) | (x > EXP_LIMIT), 0.0, slope)


sliding_coefficient = _compiled(_sliding_coefficient)
sliding_coefficient_slope = _compiled(_sliding_coefficient_slope)
arctan_shape = _compiled(_arctan_shape)
arctan_shape_slope = _compiled(_arctan_shape_slope)
penalty_normal_force = _compiled(_penalty_normal_force)

arctan_shapes = _arctan_shape               # numpy element-wise already
arctan_shape_slopes = _arctan_shape_slope
penalty_normal_forces = _penalty_normal_force
