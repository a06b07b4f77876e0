"""Exact solutions of small friction and impact problems (public, well-known cases).

Each function returns closed-form values; :mod:`vibrocontact.test_problems` builds the matching
models (and names each problem with its exact solution), :mod:`vibrocontact.verification` runs
and compares. Units are consistent and arbitrary (mass m, stiffness k, force F, ...).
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


def _enumerate_lcp(W: np.ndarray, q: np.ndarray) -> np.ndarray:
    """The solution ``z`` of the small LCP ``w = W z + q >= 0, z >= 0, z.w = 0`` (``W`` symmetric
    positive semidefinite), found by trying every active set (exact; for a handful of rows).

    Among several solutions (a singular ``W``) the one with the smallest ``sum(z)`` is taken; the
    velocities or accelerations it gives are unique all the same (``W`` is a Gram matrix).
    """
    m = q.size
    scale = 1.0 + np.abs(q).max(initial=0.0) + np.abs(W).max(initial=0.0)
    tol = 1e-12 * scale
    best = None
    for mask in range(1 << m):
        act = [i for i in range(m) if mask >> i & 1]
        z = np.zeros(m)
        if act:
            sub = W[np.ix_(act, act)]
            sol, *_ = np.linalg.lstsq(sub, -q[act], rcond=None)
            z[act] = sol
        w = W @ z + q
        if z.min(initial=0.0) >= -tol and w.min(initial=0.0) >= -tol * (1 + np.abs(z).sum()):
            if best is None or z.sum() < best.sum() - tol:
                best = np.clip(z, 0.0, None)
    if best is None:  # pragma: no cover - a PSD LCP of this kind always has a solution
        raise RuntimeError("no solution of the contact LCP was found")
    return best


def wedge_particle(M, normals, gaps, u0, v0, t, force=None):
    """Exact motion of a rigid body (mass matrix ``M``, no stiffness) between frictionless walls.

    The admissible set is ``normals[j] @ u <= gaps[j]`` (a wedge for two walls, a channel when
    they face each other); every impact is perfectly plastic; ``force`` is a constant load
    (default zero). Between events the motion is ``u + v s + a s^2/2`` with constant ``a``; at an
    event:

    * impact (a wall reached, or several at once, e.g. the wedge's edge): the velocity after it
      is the ``M``-orthogonal projection of the velocity onto the cone of admissible velocities,
      ``v+ = v - M^-1 N^T P`` with ``0 <= P`` complementary to ``-N v+ >= 0`` on the touching
      walls (Moreau's impact law; the kinetic energy lost is ``P.(N v)/2``-type and never
      negative);
    * then the accelerations: ``a = M^-1 (force - N^T F)``, ``0 <= F`` complementary to
      ``-N a >= 0`` on the walls touched with zero normal velocity.

    Both complementarity problems are solved exactly by enumerating the active sets.

    Parameters
    ----------
    M : (n, n) symmetric positive definite mass matrix.
    normals : (m, n) wall rows; gaps : (m,) their right-hand sides (length units).
    u0, v0 : (n,) admissible initial state (``normals @ u0 <= gaps``).
    t : array of times (>= 0) at which to return the state.
    force : (n,) constant load (force units), optional.

    Returns
    -------
    dict with ``u``, ``v`` ((len(t), n) arrays), ``events`` (list of ``(time, walls touched,
    kinetic energy before, after)`` of each impact), ``energy`` (``v M v/2 - force.u`` on ``t``,
    the mechanical energy minus the work of the constant load, which can only fall).
    """
    M = np.atleast_2d(np.asarray(M, dtype=float))
    Nw = np.atleast_2d(np.asarray(normals, dtype=float))
    g = np.atleast_1d(np.asarray(gaps, dtype=float))
    n = M.shape[0]
    u = np.asarray(u0, dtype=float).copy()
    v = np.asarray(v0, dtype=float).copy()
    f = np.zeros(n) if force is None else np.asarray(force, dtype=float)
    t = np.atleast_1d(np.asarray(t, dtype=float))
    if Nw.shape[1] != n or g.size != Nw.shape[0] or u.size != n or v.size != n or f.size != n:
        raise ValueError("wedge_particle: M (n x n), normals (m x n), gaps (m,), u0, v0, force "
                         "(n,) must agree")
    if np.any(np.diff(t) < 0) or t.size and t[0] < 0:
        raise ValueError("t must be non-decreasing and >= 0")
    Minv = np.linalg.inv(M)
    Minv = 0.5 * (Minv + Minv.T)
    lscale = 1.0 + np.abs(u).max() + np.abs(g).max(initial=0.0)
    if np.any(Nw @ u - g > 1e-12 * lscale):
        raise ValueError("the initial position violates a wall (normals @ u0 > gaps)")
    tol_x = 1e-12 * lscale
    out_u, out_v = np.empty((t.size, n)), np.empty((t.size, n))
    events = []
    t_now, k = 0.0, 0
    t_final = float(t[-1]) if t.size else 0.0
    kinetic = lambda w: 0.5 * w @ M @ w  # noqa: E731
    vscale = 1.0 + np.abs(v).max()
    for _ in range(10000):
        touching = np.nonzero(g - Nw @ u <= tol_x)[0]
        # impact: the walls touched and approached
        if touching.size and np.any(Nw[touching] @ v > 1e-13 * vscale * np.abs(Nw[touching]).sum(1)):
            Nj = Nw[touching]
            P = _enumerate_lcp(Nj @ Minv @ Nj.T, -(Nj @ v))
            e_before = kinetic(v)
            v = v - Minv @ Nj.T @ P
            events.append((t_now, touching[P > 0].tolist(), e_before, kinetic(v)))
        # acceleration level on the walls touched and not separating
        held = touching[np.abs(Nw[touching] @ v) <= 1e-12 * vscale * np.abs(Nw[touching]).sum(1)]
        a = Minv @ f
        if held.size:
            Nh = Nw[held]
            F = _enumerate_lcp(Nh @ Minv @ Nh.T, -(Nh @ a))
            a = Minv @ (f - Nh.T @ F)
        # next event: a wall not held closes (the first root s > 0 of its gap function, reached
        # while approaching)
        s_next = math.inf
        for j in range(Nw.shape[0]):
            if j in held:
                continue
            h0, h1, h2 = g[j] - Nw[j] @ u, -(Nw[j] @ v), -0.5 * (Nw[j] @ a)
            roots = np.roots([h2, h1, h0]) if abs(h2) > 0 else (
                np.array([-h0 / h1]) if h1 != 0 else np.array([]))
            for r in np.atleast_1d(roots):
                if abs(r.imag) > 1e-14 * (1 + abs(r.real)):
                    continue
                s = float(r.real)
                if s > 1e-14 * (1 + t_now) and h1 + 2 * h2 * s < 0:
                    s_next = min(s_next, s)
        t_next = t_now + s_next
        while k < t.size and t[k] <= t_next:
            s = t[k] - t_now
            out_u[k], out_v[k] = u + v * s + 0.5 * a * s * s, v + a * s
            k += 1
        if k == t.size or not math.isfinite(s_next):
            break
        u, v = u + v * s_next + 0.5 * a * s_next ** 2, v + a * s_next
        t_now = t_next
        if t_now > t_final:
            break
    else:  # pragma: no cover
        raise RuntimeError("wedge_particle: more than 10000 events")
    energy = 0.5 * np.einsum("ki,ij,kj->k", out_v, M, out_v) - out_u @ f
    return dict(u=out_u, v=out_v, events=events, energy=energy)


def slope_block(t, v_up: float, phi: float, kf: float, ks: float, g: float = 9.81):
    """A block launched up a rigid slope at speed ``v_up`` (> 0) and decelerated by gravity and
    kinetic friction, then held by static friction or sliding back.

    Up the slope (angle ``phi``, rad) the deceleration is ``g (sin phi + k_f cos phi)``; it stops
    at ``s = v_up^2 / (2 g (sin phi + k_f cos phi))`` at ``t_s = v_up / (g (sin phi + k_f cos
    phi))``. There static friction holds it for good if ``tan phi <= k_s``; otherwise it slides
    back with acceleration ``g (sin phi - k_f cos phi)`` down the slope.

    Returns ``(x, info)``: the distance up the slope at the times ``t`` (m) and a dict with
    ``stop_time``, ``stop_distance``, ``held`` (bool).
    """
    if not v_up > 0:
        raise ValueError(f"v_up must be > 0, got {v_up!r}")
    t = np.asarray(t, dtype=float)
    s, c = math.sin(phi), math.cos(phi)
    dec = g * (s + kf * c)
    ts = v_up / dec
    xs = 0.5 * v_up * ts
    held = math.tan(phi) <= ks
    back = 0.0 if held else g * (s - kf * c)
    up = np.clip(t, 0.0, ts)
    x = v_up * up - 0.5 * dec * up * up
    after = np.clip(t - ts, 0.0, None)
    x = x - 0.5 * back * after * after
    return x, dict(stop_time=ts, stop_distance=xs, held=held)
