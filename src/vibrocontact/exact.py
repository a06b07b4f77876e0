"""Exact solutions of small friction and impact problems (public, well-known cases).

Each function returns closed-form values; :mod:`vibrocontact.verification` builds the matching
models and compares. Units are consistent and arbitrary (mass m, stiffness k, force F, ...).
"""
from __future__ import annotations

import math

import numpy as np
import scipy.optimize


def coulomb_oscillator(x0: float, omega: float, f_over_k: float):
    """Free decay of ``m x'' + k x = -F sign(x')`` from rest at ``x0`` (Code_Aster V5.01.100).

    Each half-cycle is a cosine about ``+-F/k`` lasting ``pi/omega``; the amplitude falls by
    ``2F/k`` per half-cycle and the mass stops at the first turning point inside ``|x| <= F/k``.
    Returns ``(turning_points, stop_time, stop_position)``; ``turning_points[0] = x0``.
    """
    d = f_over_k
    points = [x0]
    if abs(x0) <= d:
        return np.array(points), 0.0, x0
    x = x0
    while abs(x) > d:
        x = -(x - math.copysign(2 * d, x))
        points.append(x)
    return np.array(points), (len(points) - 1) * math.pi / omega, x


def coulomb_oscillator_x(t, x0: float, omega: float, f_over_k: float):
    """Exact ``x(t)`` of :func:`coulomb_oscillator` on an array of times."""
    t = np.asarray(t, dtype=float)
    points, t_stop, x_stop = coulomb_oscillator(x0, omega, f_over_k)
    half = math.pi / omega
    x = np.full(t.shape, x_stop)
    for i in range(len(points) - 1):
        sel = (t >= i * half) & (t < (i + 1) * half)
        centre = math.copysign(f_over_k, points[i])  # friction opposes the motion back to 0
        x[sel] = centre + (points[i] - centre) * np.cos(omega * (t[sel] - i * half))
    return x


def ramp_block(t, mass: float, rate: float, kf_fn: float, ks_fn: float | None = None):
    """Block pushed by ``F(t) = rate * t`` against friction (static ``ks_fn``, kinetic ``kf_fn``).

    It sticks until the push reaches ``ks_fn`` at ``t_b = ks_fn/rate``, then
    ``x = rate (t - t_b)^3/(6 m) + (ks_fn - kf_fn)(t - t_b)^2/(2 m)``.
    Returns ``(x(t), t_b)``.
    """
    ks_fn = kf_fn if ks_fn is None else ks_fn
    t = np.asarray(t, dtype=float)
    tb = ks_fn / rate
    s = np.clip(t - tb, 0.0, None)
    return rate * s**3 / (6 * mass) + (ks_fn - kf_fn) * s**2 / (2 * mass), tb


def den_hartog_amplitude(frequency_ratio: float, friction_ratio: float) -> float:
    """Den Hartog (1931): steady non-sticking amplitude of ``m x'' + k x + F sgn x' = P cos wt``.

    ``A/x_st = sqrt(V^2 - r^2 U^2)``, ``V = 1/(1 - b^2)``, ``U = tan(pi/(2b))/b``, with
    ``b = w/w_n`` (``frequency_ratio``), ``r = F/P`` (``friction_ratio``), ``x_st = P/k``.
    """
    b, r = frequency_ratio, friction_ratio
    V = 1.0 / (1.0 - b * b)
    U = math.tan(math.pi / (2 * b)) / b
    disc = V * V - r * r * U * U
    if disc <= 0:
        raise ValueError("no non-sticking steady motion for these ratios (V^2 <= r^2 U^2)")
    return math.sqrt(disc)


def den_hartog_orbit(frequency_ratio: float, friction_ratio: float):
    """Initial state on the exact periodic orbit (``m = k = P = 1``).

    Returns ``(X, phase)``: at ``t = 0`` the mass is at the turning point ``x = X``, ``x' = 0``,
    and the force is ``cos(b t + phase)``. Found from the half-cycle conditions of the piecewise
    linear solution (the mass moves from ``+X`` to ``-X`` in ``pi/b``), independently of the
    amplitude formula.
    """
    b, r = frequency_ratio, friction_ratio
    P = 1.0 / (1.0 - b * b)
    T = math.pi / b

    def residual(z):
        A, B, X, ph = z
        # moving in -x: friction +r; x = A cos t + B sin t + r + P cos(b t + ph)
        x0 = A + r + P * math.cos(ph) - X
        v0 = B - P * b * math.sin(ph)
        x1 = A * math.cos(T) + B * math.sin(T) + r + P * math.cos(b * T + ph) + X
        v1 = -A * math.sin(T) + B * math.cos(T) - P * b * math.sin(b * T + ph)
        return [x0, v0, x1, v1]

    guess_X = den_hartog_amplitude(b, r)
    best = None
    for ph0 in np.linspace(-math.pi, math.pi, 13):
        sol, info, ier, _ = scipy.optimize.fsolve(residual, [0.0, 0.0, guess_X, ph0],
                                                  full_output=True, xtol=1e-14)
        if ier == 1 and sol[2] > 0 and (best is None or abs(sol[2] - guess_X) < abs(best[2] - guess_X)):
            best = sol
    if best is None:
        raise RuntimeError("the periodic orbit was not found")
    return float(best[2]), float(math.remainder(best[3], 2 * math.pi))


def oblique_plastic_impact(v_tangent: float, v_normal: float, friction: float) -> float:
    """Tangential speed after a perfectly plastic impact of a point mass on a rigid plane.

    The normal impulse is ``m |v_n|``; friction can remove at most ``k_f m |v_n|`` of tangential
    momentum: ``|v_t'| = max(|v_t| - k_f |v_n|, 0)`` (same sign as ``v_t``).
    """
    return math.copysign(max(abs(v_tangent) - friction * abs(v_normal), 0.0), v_tangent)


def drop_and_slide(height: float, v_tangent: float, v_down: float, friction: float, g: float):
    """Point mass thrown at a horizontal floor from ``height`` with velocity ``(v_t, -v_down)``.

    Free flight until impact, plastic impact with friction, then sliding decelerated by
    ``k_f g`` until rest. Returns dict with impact time, impact normal speed, speed after impact,
    stop time and stop position ``x`` (from ``x = 0`` at ``t = 0``).
    """
    vn = math.sqrt(v_down**2 + 2 * g * height)
    t_impact = (vn - v_down) / g
    v_after = oblique_plastic_impact(v_tangent, vn, friction)
    x_impact = v_tangent * t_impact
    if friction > 0:
        t_stop = t_impact + abs(v_after) / (friction * g)
        x_stop = x_impact + math.copysign(v_after**2 / (2 * friction * g), v_after)
    else:
        t_stop, x_stop = math.inf, math.inf
    return dict(t_impact=t_impact, v_normal=vn, v_after=v_after, t_stop=t_stop, x_stop=x_stop)


def bar_wall_impact(length: float, wave_speed: float, speed: float):
    """Elastic continuum rod hitting a rigid wall end-on: contact lasts ``2L/c``; it rebounds with
    the impact speed (all the energy returns). Returns ``(contact_duration, rebound_speed)``."""
    return 2 * length / wave_speed, speed


def belt_stick_slip(mass: float, stiffness: float, kf_fn: float, ks_fn: float, belt_speed: float):
    """Mass on a spring dragged by a belt: the stick-slip limit cycle.

    ``x_s = k_s F_N/k``, ``x_k = k_f F_N/k``, ``w = sqrt(k/m)``: sticking lasts
    ``2 (x_s - x_k)/v_b`` (from ``2 x_k - x_s`` to ``x_s`` at belt speed), slipping lasts
    ``(pi + 2 atan(v_b/(w (x_s - x_k))))/w``: a cosine about ``x_k`` of amplitude
    ``R = sqrt((x_s - x_k)^2 + (v_b/w)^2)``. Returns dict with ``t_stick``, ``t_slip``,
    ``x_stick = 2 x_k - x_s`` (where sticking starts), ``x_break = x_s``, and the extremes of the
    cycle ``x_high = x_k + R``, ``x_low = x_k - R``.
    """
    w = math.sqrt(stiffness / mass)
    xs, xk = ks_fn / stiffness, kf_fn / stiffness
    R = math.hypot(xs - xk, belt_speed / w)
    return dict(t_stick=2 * (xs - xk) / belt_speed,
                t_slip=(math.pi + 2 * math.atan(belt_speed / (w * (xs - xk)))) / w,
                x_stick=2 * xk - xs, x_break=xs, x_high=xk + R, x_low=xk - R)
