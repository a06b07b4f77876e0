"""The friction chapter's two studies of the laws in :mod:`vibrocontact.friction_laws`.

* :func:`arctan_step_study`: one block on a plane with the regularised law (3'), stepped by
  explicit and by backward Euler (:func:`arctan_block_explicit`, :func:`arctan_block_implicit`),
  to show the explicit step limit ``2 m / c`` the regularisation imposes. These are hand-written
  one-DOF steppers on purpose: the method families of :func:`vibrocontact.integrate` are all
  implicit, so none of them shows the explicit limit.
* :func:`spring_dashpot_cycles`: the spring-dashpot law (6) along a prescribed slip history.

Same sign conventions and units as :mod:`vibrocontact.friction_laws`.
"""
from __future__ import annotations

import math

import numpy as np

from ..friction_laws import (arctan_friction, arctan_friction_derivative, arctan_slope,
                             dissipated_work, spring_dashpot_history)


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
