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
"""
from __future__ import annotations

import math

import numpy as np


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
    return -kf_fn * (2.0 / math.pi) * np.arctan(alpha * np.asarray(v, dtype=float))


def arctan_slope(kf_fn, alpha):
    """Magnitude of ``dF_T/dv`` of (3') at ``v = 0``: ``2 kf_fn alpha / pi``.

    Near zero slip the law acts as a linear damper of this coefficient (N s/m): the
    stiffness-like quantity that limits an explicit step to ``dt < 2 m / c``.
    """
    return 2.0 * kf_fn * alpha / math.pi


def arctan_friction_derivative(v, kf_fn, alpha):
    """``dF_T/dv`` of (3'): ``-(2 kf_fn alpha / pi) / (1 + (alpha v)^2)`` (always <= 0)."""
    v = np.asarray(v, dtype=float)
    return -arctan_slope(kf_fn, alpha) / (1.0 + (alpha * v) ** 2)


# ------------------------------------------------ one block on a (3') plane: the cost


def arctan_block_explicit(v0, push, mass, kf_fn, alpha, dt, n_steps):
    """Slip velocity of a block under a constant push and friction (3'), explicit Euler.

    ``mass v' = push + F_T(v)`` with ``F_T`` from :func:`arctan_friction`. The step is
    ``v_{n+1} = v_n + dt/mass * (push + F_T(v_n))``. Linearised at ``v = 0`` this is
    ``v_{n+1} = (1 - c dt/mass) v_n`` with ``c = arctan_slope``: stable only while
    ``dt < 2 mass / c``. Returns the array of ``n_steps + 1`` velocities.
    """
    v = np.empty(n_steps + 1)
    v[0] = v0
    for n in range(n_steps):
        v[n + 1] = v[n] + dt / mass * (push + arctan_friction(v[n], kf_fn, alpha))
    return v


def arctan_block_implicit(v0, push, mass, kf_fn, alpha, dt, n_steps, tol=1e-12, max_iter=100):
    """The same block, backward Euler, each step solved by Newton's method.

    Solves ``g(v) = mass (v - v_n)/dt - push - F_T(v) = 0`` for ``v = v_{n+1}``, starting
    every step from ``v = 0``. Because ``-F_T`` is concave for ``v > 0`` and convex for
    ``v < 0`` with its inflection at 0, Newton from 0 approaches the root monotonically
    from the side of the origin, for any ``dt``. Returns ``(v, iterations)``: the
    velocities and the number of Newton iterations per step. Raises ``RuntimeError``
    if a step does not converge.
    """
    v = np.empty(n_steps + 1)
    iterations = np.zeros(n_steps, dtype=int)
    v[0] = v0
    for n in range(n_steps):
        w = 0.0
        for k in range(1, max_iter + 1):
            g = mass * (w - v[n]) / dt - push - arctan_friction(w, kf_fn, alpha)
            dg = mass / dt - arctan_friction_derivative(w, kf_fn, alpha)
            step = g / dg
            w -= step
            if abs(step) <= tol * (1.0 + abs(w)):
                break
        else:
            raise RuntimeError(f"Newton did not converge in step {n} (dt={dt}, alpha={alpha})")
        v[n + 1] = w
        iterations[n] = k
    return v, iterations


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


def _family20_bracket(s, a, b, beta):
    """Bracket of (20): ``1 - a e^{beta s} - b e^{-beta s}``, with ``s = |v| * scale``."""
    return 1.0 - a * np.exp(beta * s) - b * np.exp(-beta * s)


def family20(v, kf_fn, gamma, a=3 / 7, b=4 / 7, beta=10.0, velocity_scale=1.0):
    """The full friction law (20), read literally::

        F_T = -kf_fn sign(v) [1 + gamma (1 - a e^{beta|s|} - b e^{-beta|s|})],  s = velocity_scale v

    The paper's Fig. 3 uses ``a = 3/7, b = 4/7, beta = 10``, ``gamma in {0, 20, 40, 60, 80}``
    (``a + b = 1``). The paper does not give the velocity unit in which ``beta`` is
    measured, hence ``velocity_scale`` (``beta`` acts on ``velocity_scale * v``). At
    ``v = 0`` this returns 0: there the Coulomb part is set-valued and the integrator
    treats it as a stick constraint (2b).
    """
    v = np.asarray(v, dtype=float)
    s = np.abs(v) * velocity_scale
    return -kf_fn * np.sign(v) * (1.0 + gamma * _family20_bracket(s, a, b, beta))


def family20_continuous(v, kf_fn, gamma, a=3 / 7, b=4 / 7, beta=10.0, velocity_scale=1.0):
    """Only the continuous part of (20), the ``V(U')`` of (13)::

        V = -kf_fn gamma (1 - a e^{beta|s|} - b e^{-beta|s|}) sign(v),   s = velocity_scale v

    This is what an integrator adds as a force when the Coulomb part is kept as the
    constraints (2a), (2b). It is continuous at ``v = 0`` (the bracket vanishes there,
    since ``a + b = 1``). Force on the body, N.
    """
    v = np.asarray(v, dtype=float)
    s = np.abs(v) * velocity_scale
    return -kf_fn * gamma * np.sign(v) * _family20_bracket(s, a, b, beta)


def family20_continuous_derivative(v, kf_fn, gamma, a=3 / 7, b=4 / 7, beta=10.0,
                                   velocity_scale=1.0):
    """``dV/dv`` of :func:`family20_continuous` (N s/m), for a Newton iteration::

        dV/dv = kf_fn gamma beta velocity_scale (a e^{beta|s|} - b e^{-beta|s|})

    Even in ``v`` and continuous at 0, where it is ``kf_fn gamma beta scale (a - b)``:
    negative for ``a < b``, i.e. a positive damper on the rising branch. It changes sign
    at the extremum ``v*`` and is positive (a negative damper) on the falling branch.
    """
    v = np.asarray(v, dtype=float)
    s = np.abs(v) * velocity_scale
    return kf_fn * gamma * beta * velocity_scale * (a * np.exp(beta * s) - b * np.exp(-beta * s))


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


# ------------------------------------------------------------ the chapter's two studies


def arctan_step_study(push=0.1, mass=1.0, kf_fn=1.0, alpha=200.0, n_steps=60,
                      factors=(0.8, 1.2), implicit_factor=20.0):
    """A block under ``push`` on the law (3'), stepped explicitly and implicitly.

    The steps are multiples of the explicit limit ``2 mass/c`` (``c`` from
    :func:`arctan_slope`): :func:`arctan_block_explicit` at each of ``factors`` and
    :func:`arctan_block_implicit` (Newton) at ``implicit_factor``. Returns a dict with
    ``dt_limit``, ``creep`` (the steady slip ``tan(pi push/(2 kf_fn))/alpha`` where the
    regularised force balances the push), ``explicit`` ``{factor: velocities}``,
    ``implicit`` (velocities) and ``newton_iterations`` (per step).
    """
    if not 0 <= push < kf_fn:
        raise ValueError(f"push must lie in [0, kf_fn) (below the friction limit), got {push!r}")
    dt_limit = 2 * mass / arctan_slope(kf_fn, alpha)
    creep = math.tan(math.pi * push / (2 * kf_fn)) / alpha
    explicit = {f: arctan_block_explicit(0.0, push, mass, kf_fn, alpha, f * dt_limit, n_steps)
                for f in factors}
    implicit, iterations = arctan_block_implicit(0.0, push, mass, kf_fn, alpha,
                                                 implicit_factor * dt_limit, n_steps)
    return dict(dt_limit=dt_limit, creep=creep, explicit=explicit, implicit=implicit,
                implicit_factor=implicit_factor, newton_iterations=iterations)


def spring_dashpot_cycles(kf_fn=1.0, k_contact=10.0, amplitude=0.5, c_contact=2.0,
                          cycles=2, samples=8001):
    """The law (6) along a prescribed slip ``x = amplitude sin t`` over ``cycles`` cycles.

    Returns a dict: ``slip`` and ``time`` of the last cycle, ``force`` ``{"zero",
    "saturated", "damped"}`` (the literal reset, the elasto-plastic reset, and the
    elasto-plastic one with the dashpot ``c_contact``; forces on the body), and ``work``
    per cycle of each (:func:`dissipated_work`), with ``coulomb`` ``4 kf_fn amplitude``.
    """
    time = np.linspace(0.0, cycles * 2 * math.pi, samples)
    slip = amplitude * np.sin(time)
    dt = time[1]
    force = {reset: spring_dashpot_history(slip, dt, kf_fn, k_contact, 0.0, reset=reset)
             for reset in ("zero", "saturated")}
    force["damped"] = spring_dashpot_history(slip, dt, kf_fn, k_contact, c_contact,
                                             reset="saturated")
    last = time >= (cycles - 1) * 2 * math.pi
    work = {name: dissipated_work(slip[last], f[last]) for name, f in force.items()}
    work["coulomb"] = 4 * kf_fn * amplitude
    return dict(time=time[last], slip=slip[last],
                force={name: f[last] for name, f in force.items()}, work=work)
