#!/usr/bin/python3
"""Siconos peer for the vibrocontact benchmarks.

Run with the *system* interpreter (Debian's ``python3-siconos`` is not in the venv)::

    /usr/bin/python3 src/vibrocontact/siconos_peer.py --case bar --dofs 21 --dt 1e-3 --t-end 4 --repeat 3
    /usr/bin/python3 src/vibrocontact/siconos_peer.py --case coulomb --dt 1e-3 --t-end 20
    /usr/bin/python3 src/vibrocontact/siconos_peer.py --case frame --pairs 64 --dt 2.5e-4

Prints ONE JSON object on stdout and exits 0.  If siconos cannot be imported it prints
``{"available": false, "reason": ...}`` (still exit 0).  Bad arguments: exit 2.

Cases (see benchmarks/README.md):

* ``bar``: linear FE bar (N nodes, N-1 two-node elements, consistent mass, L = EA = rhoA = 1)
  moving rigidly at v0 = -1 onto a rigid wall at x = 0 touching its left node at t = 0;
  unilateral constraint u_left >= 0, NewtonImpactNSL(e = 0), MoreauJeanOSI(theta = 0.5), LCP
  (Lemke), dense matrices in a LagrangianLinearTIDS.  N = 1 is a single rigid mass.
* ``coulomb``: 1-DOF oscillator m = k = 1 with Coulomb friction of prescribed magnitude
  F = mu*N (default 0.1), x(0) = x0 (default 1), v(0) = 0.  Friction is a velocity-level
  RelayNSL on y' = v with bounds +-F*dt (MoreauJeanOSI multipliers are impulses over a
  step) solved as a Relay one-step problem.  See ``_coulomb_model`` for the activation
  work-around (a constant offset in the relation).
* ``frame``: the frame landing of ``vibrocontact.scenes.frame_landing``, built here again from
  its parameters (``--pairs`` nodes; ``--length --EA --EI --rho-a --drop --tilt --speed
  --friction --g --damping``, defaults as the scene's): a free planar frame (rod + Euler-Bernoulli beam,
  consistent mass) dropped onto a rigid floor, one Interaction per node with a 2-row
  LagrangianLinearTIR (y_N = v_i + drop >= 0, y_T = u_i), NewtonImpactFrictionNSL(e = 0,
  e_t = 0, mu, 2), stiffness-proportional damping C, gravity as a constant FExt, MoreauJeanOSI(theta = 0.5), TimeStepping and a
  2-D FrictionContact problem. ``--fc-solver``: ``nsgs`` (default: Gauss-Seidel over the
  contacts with Siconos' exact 2-D local solver, ``--fc-tolerance`` default 1e-9, at most
  10000 sweeps) or ``lemke`` (the 2-D cone as an LCP by Siconos' pivoting; at 16 pairs and up
  on this scene it returns impulses that disagree with NSGS and with vibrocontact's own
  Moreau-Jean, which agree with each other to 1e-10, so it is not used). The tolerance
  1e-9 is the loosest whose landing outputs agree with 1e-12 to about 1e-7; at 1e-6 the final
  position moves by 1e-3 relative.
  Outputs: the centre of mass's history (``com_x``, ``com_y``, m) on the time grid, from which
  the caller reads the rebound and the final position, and the number of steps with at least
  one active contact.

Timing: one untimed warm-up/measurement run records the physical outputs; then ``--repeat``
fresh models are built (setup timed separately) and, for each, the first step (which does
Siconos' lazy initialisation, e.g. the factorisation of the iteration matrix W) is timed
separately and the remaining ``while hasNextEvent(): computeOneStep(); nextStep()`` loop is
timed with nothing else inside it (gc disabled).  ``time_per_step_s`` is the median over the
repeats of (loop time) / (steps - 1).
"""
from __future__ import annotations

import argparse
import gc
import json
import math
import os
import statistics
import subprocess
import sys
import time


def _emit(obj, code=0):
    sys.stdout.write(json.dumps(obj) + "\n")
    sys.stdout.flush()
    sys.exit(code)


def _parse(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--case", required=True, choices=["bar", "coulomb", "frame"])
    p.add_argument("--dofs", type=int, default=None,
                   help="bar: number of nodes N >= 1 (default 21); coulomb: must be 1")
    p.add_argument("--dt", type=float, default=1e-3)
    p.add_argument("--t-end", type=float, default=None,
                   help="default 4 (= 4L/c) for bar, 20 for coulomb")
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--theta", type=float, default=0.5)
    p.add_argument("--threads", type=int, default=None,
                   help="set OPENBLAS_NUM_THREADS/OMP_NUM_THREADS before loading "
                        "siconos (default: inherit the environment)")
    # coulomb parameters (defaults = the benchmark case)
    p.add_argument("--friction", type=float, default=None,
                   help="coulomb: F = mu*N (default 0.1); frame: mu (default 0.3)")
    p.add_argument("--x0", type=float, default=1.0, help="coulomb: initial position")
    # frame parameters (defaults = vibrocontact.scenes.frame_landing.DEFAULTS)
    p.add_argument("--pairs", type=int, default=16, help="frame: nodes, one pair each (>= 2)")
    p.add_argument("--length", type=float, default=1.0)
    p.add_argument("--EA", type=float, default=1.0e4)
    p.add_argument("--EI", type=float, default=10.0)
    p.add_argument("--rho-a", type=float, default=1.0)
    p.add_argument("--drop", type=float, default=0.05)
    p.add_argument("--tilt", type=float, default=0.02)
    p.add_argument("--speed", type=float, default=0.5)
    p.add_argument("--g", type=float, default=9.81)
    p.add_argument("--damping", type=float, default=0.05,
                   help="frame: damping ratio of the first bending mode, C = c K")
    p.add_argument("--fc-solver", choices=["nsgs", "lemke"], default="nsgs")
    p.add_argument("--fc-tolerance", type=float, default=1e-9)
    a = p.parse_args(argv)
    if a.dt <= 0 or a.repeat < 1:
        p.error("need dt > 0 and repeat >= 1")
    if a.case == "frame":
        a.t_end = 0.6 if a.t_end is None else a.t_end
        a.dofs = 3 * a.pairs
        a.friction = 0.3 if a.friction is None else a.friction
        if a.pairs < 2:
            p.error("frame needs --pairs >= 2")
        for name in ("length", "EA", "EI", "rho_a"):
            if getattr(a, name) <= 0:
                p.error(f"--{name.replace('_', '-')} must be > 0")
        if a.drop < 0 or a.friction < 0 or a.damping < 0:
            p.error("need --drop >= 0, --friction >= 0 and --damping >= 0")
    elif a.case == "bar":
        a.dofs = 21 if a.dofs is None else a.dofs
        a.t_end = 4.0 if a.t_end is None else a.t_end
        if a.dofs < 1:
            p.error("bar needs --dofs >= 1")
    else:
        a.friction = 0.1 if a.friction is None else a.friction
        a.dofs = 1 if a.dofs is None else a.dofs
        a.t_end = 20.0 if a.t_end is None else a.t_end
        if a.dofs != 1:
            p.error("coulomb is a 1-DOF case: --dofs must be 1")
        if a.friction < 0:
            p.error("--friction must be >= 0")
    if a.t_end <= a.dt:
        p.error("need t_end > dt")
    return a


# ----------------------------------------------------------------------------- versions
def _versions(siconos):
    out = {"siconos_version": getattr(siconos, "version", None)}
    try:
        r = subprocess.run(["dpkg-query", "-W", "-f=${Version}", "python3-siconos"],
                           capture_output=True, text=True, timeout=10)
        if r.returncode == 0 and r.stdout.strip():
            out["siconos_package_version"] = r.stdout.strip()
    except Exception:  # pragma: no cover - dpkg missing is fine
        pass
    return out


# ----------------------------------------------------------------------------- bar
def bar_matrices(n, length=1.0, ea=1.0, rhoa=1.0):
    """Consistent mass and stiffness of an n-node linear bar (n = 1: a rigid mass)."""
    import numpy as np
    if n == 1:
        return np.array([[rhoa * length]]), np.zeros((1, 1))
    h = length / (n - 1)
    ke = ea / h * np.array([[1.0, -1.0], [-1.0, 1.0]])
    me = rhoa * h / 6.0 * np.array([[2.0, 1.0], [1.0, 2.0]])
    M = np.zeros((n, n))
    K = np.zeros((n, n))
    for e in range(n - 1):
        M[e:e + 2, e:e + 2] += me
        K[e:e + 2, e:e + 2] += ke
    return M, K


def _bar_model(sk, a, M, K, v0):
    import numpy as np
    n = a.dofs
    ds = sk.LagrangianLinearTIDS(np.zeros(n), np.full(n, v0), M)
    if n > 1:
        ds.setKPtr(K)
    H = np.zeros((1, n))
    H[0, 0] = 1.0  # y = u_left >= 0 (wall at x = 0, gap 0 at t = 0)
    inter = sk.Interaction(sk.NewtonImpactNSL(0.0), sk.LagrangianLinearTIR(H))
    nsds = sk.NonSmoothDynamicalSystem(0.0, a.t_end)
    nsds.insertDynamicalSystem(ds)
    nsds.link(inter, ds)
    osi = sk.MoreauJeanOSI(a.theta)
    td = sk.TimeDiscretisation(0.0, a.dt)
    osnspb = sk.LCP()  # default solver: Lemke (pivoting, exact zeros when inactive)
    sim = sk.TimeStepping(nsds, td, osi, osnspb)
    sim.initialize()
    return sim, ds, inter, osnspb


def _bar_physics(sk, a):
    """Warm-up run that records the physical outputs."""
    import numpy as np
    v0 = -1.0
    M, K = bar_matrices(a.dofs)
    mrow = M.sum(axis=0)          # total momentum = mrow @ v
    mtot = float(M.sum())
    sim, ds, inter, _ = _bar_model(sk, a, M, K, v0)
    times, lam, mom, yl, vl = [], [], [], [], []
    while sim.hasNextEvent():
        sim.computeOneStep()
        times.append(sim.nextTime())
        lam.append(float(inter.lambda_(1)[0]))       # contact impulse over the step
        mom.append(float(mrow @ np.asarray(ds.velocity())))
        yl.append(float(inter.y(0)[0]))               # u_left (gap)
        vl.append(float(inter.y(1)[0]))               # left-node velocity
        sim.nextStep()
    times = np.array(times)
    lam = np.array(lam)
    mom = np.array(mom)
    yl = np.array(yl)
    vl = np.array(vl)
    steps = len(times)
    # an impulse is "nonzero" above 1e-12 of the impact momentum |m v0| (Lemke returns
    # exact zeros for an inactive contact; active impulses are ~ rhoA c |v0| dt >> this)
    tol = 1e-12 * mtot * abs(v0)
    active = lam > tol
    idx = np.nonzero(active)[0]
    out = {"steps": steps, "total_impulse": float(lam.sum()),
           "max_penetration": float(max(0.0, -yl.min())) if steps else 0.0}
    if idx.size == 0:
        out.update(first_contact_time=None, lift_off_time=None, lifted_off=False,
                   contact_duration=None, rebound_velocity=float(mom[-1] / mtot),
                   contact_episodes=0)
        return out, steps
    # step k covers [times[k]-dt, times[k]]; its impulse acts over that step
    t_first = float(times[idx[0]] - a.dt)
    last = int(idx[-1])
    # lift-off = the impulses stop AND the node then moves away from the wall (a rigid
    # mass, N = 1, is stopped by one impulse and then rests on the wall for good)
    lifted = last < steps - 1 and bool(np.any(vl[last + 1:] > 1e-9 * abs(v0)))
    episodes = int(1 + np.count_nonzero(np.diff(idx) > 1))
    out.update(first_contact_time=t_first,
               lift_off_time=float(times[last]) if lifted else None,
               lifted_off=bool(lifted),
               contact_duration=float(times[last] - t_first) if lifted else None,
               contact_episodes=episodes,
               contact_steps=int(idx.size))
    if lifted:
        # the samples around the release, for the same in-step release estimate as every other
        # family (vibrocontact.work_precision.bar_outputs): the mean forces (impulse / dt) of
        # the last two steps with an impulse, and the open sample after them
        before = max(last - 1, 0)
        out["release_window"] = dict(
            t=[float(times[before]), float(times[last]), float(times[last + 1])],
            closed=[bool(active[before]) and before < last, True, False],
            force=[float(lam[before] / a.dt), float(lam[last] / a.dt), 0.0])
        # free flight after lift-off: momentum is conserved, read it right after
        out["rebound_velocity"] = float(mom[last + 1] / mtot)
        out["rebound_velocity_at_t_end"] = float(mom[-1] / mtot)
    else:
        # never lifted off (e.g. N = 1: a rigid mass sticks to the wall for good)
        out["rebound_velocity"] = float(mom[-1] / mtot)
        out["contact_until_t_end"] = True
    return out, steps


def _bar_exact(n):
    if n == 1:
        return {"contact_duration": None, "rebound_velocity": 0.0,
                "note": "single rigid mass, plastic impact: sticks for good, v = 0"}
    return {"contact_duration": 2.0, "rebound_velocity": 1.0,
            "note": "continuum bar: 2L/c and +|v0|; the FE model with a plastic "
                    "impact of the contact node approaches them as the mesh refines"}


# ----------------------------------------------------------------------------- coulomb
def coulomb_exact(x0, F, m=1.0, k=1.0):
    """Exact stop of a Coulomb-damped oscillator released from rest at x0.

    Each half-cycle (duration pi*sqrt(m/k)) is a harmonic swing about the
    equilibrium +-F/k on the side the mass moves away from, so the turning-point
    magnitude drops by 2F/k; the mass stops at the first turning point with
    |x| <= F/k (static friction holds the spring force k|x| <= F).
    """
    half = math.pi * math.sqrt(m / k)
    x = x0
    n = 0
    while abs(x) > F / k:
        s = math.copysign(1.0, x)
        x = -s * (abs(x) - 2.0 * F / k)
        n += 1
        if n > 10 ** 7:  # F = 0 never stops
            return {"stop_time": None, "stop_position": None, "half_cycles": None}
    return {"stop_time": n * half, "stop_position": x, "half_cycles": n}


def _coulomb_model(sk, a):
    import numpy as np
    m, k = 1.0, 1.0
    ds = sk.LagrangianLinearTIDS(np.array([a.x0]), np.array([0.0]), np.array([[m]]))
    ds.setKPtr(np.array([[k]]))
    # Relay at velocity level: y' = v, lambda (an impulse in MoreauJeanOSI) in
    # [-F dt, F dt], -y' in N_[lb,ub](lambda)  => lambda = -F dt sign(v) when sliding.
    # MoreauJeanOSI::addInteractionInIndexSet activates an interaction only when the
    # predicted *position-level* output y + h/2 y' <= 0, whatever the nonsmooth law, so
    # with y = x the friction would switch off whenever x > 0.  A constant offset
    # e << 0 in y = H q + e keeps the relay always active; the velocity-level output
    # y' = H v does not see it.
    offset = -1.0e3 * (abs(a.x0) + 1.0)
    rel = sk.LagrangianLinearTIR(np.array([[1.0]]), np.array([offset]))
    nsl = sk.RelayNSL(1, -a.friction * a.dt, a.friction * a.dt)
    inter = sk.Interaction(nsl, rel)
    nsds = sk.NonSmoothDynamicalSystem(0.0, a.t_end)
    nsds.insertDynamicalSystem(ds)
    nsds.link(inter, ds)
    osi = sk.MoreauJeanOSI(a.theta)
    td = sk.TimeDiscretisation(0.0, a.dt)
    osnspb = sk.Relay()
    sim = sk.TimeStepping(nsds, td, osi, osnspb)
    sim.initialize()
    return sim, ds, inter, osnspb


def _coulomb_physics(sk, a):
    import numpy as np
    sim, ds, inter, _ = _coulomb_model(sk, a)
    times, xs, vs, lam = [0.0], [a.x0], [0.0], [0.0]
    while sim.hasNextEvent():
        sim.computeOneStep()
        times.append(sim.nextTime())
        xs.append(float(ds.q()[0]))
        vs.append(float(ds.velocity()[0]))
        lam.append(float(inter.lambda_(1)[0]))
        sim.nextStep()
    times = np.array(times)
    xs = np.array(xs)
    vs = np.array(vs)
    lam = np.array(lam)
    steps = len(times) - 1
    # "at rest": |v| below 1e-10 of the velocity scale w*|x0| (at rest the relay gives
    # v ~ 1e-19; a moving mass near its stop has |v| ~ F dt / m >= 1e-6 here)
    tol = 1e-10 * max(abs(a.x0), 1e-300)
    moving = np.nonzero(np.abs(vs) > tol)[0]
    out = {"steps": steps,
           "friction_impulse_bound": a.friction * a.dt,
           "max_abs_relay_impulse": float(np.abs(lam).max())}
    if moving.size == 0:
        out.update(stopped=True, stop_time=0.0, stop_position=float(xs[0]))
    elif moving[-1] == len(times) - 1:
        out.update(stopped=False, stop_time=None, stop_position=None,
                   position_at_t_end=float(xs[-1]))
    else:
        i = int(moving[-1]) + 1        # first sample of the final rest
        out.update(stopped=True, stop_time=float(times[i]), stop_position=float(xs[i]),
                   position_at_t_end=float(xs[-1]))
    # turning points (velocity sign changes), for the amplitude-decay check
    sgn = np.sign(np.where(np.abs(vs) > tol, vs, 0.0))
    nz = np.nonzero(sgn)[0]
    tp = [float(xs[nz[j]]) for j in range(1, nz.size) if sgn[nz[j]] != sgn[nz[j - 1]]]
    out["turning_points"] = tp
    return out, steps


# ----------------------------------------------------------------------------- frame
def frame_matrices(nodes, length, ea, ei, rhoa):
    """Consistent M, K of a free straight planar frame (rod + Euler-Bernoulli beam) of
    ``nodes - 1`` equal elements; DOFs (u, v, theta) node by node."""
    import numpy as np
    h = length / (nodes - 1)
    k = np.zeros((6, 6))
    m = np.zeros((6, 6))
    ax, be = [0, 3], [1, 2, 4, 5]
    k[np.ix_(ax, ax)] = ea / h * np.array([[1.0, -1.0], [-1.0, 1.0]])
    m[np.ix_(ax, ax)] = rhoa * h / 6.0 * np.array([[2.0, 1.0], [1.0, 2.0]])
    k[np.ix_(be, be)] = ei / h ** 3 * np.array([
        [12.0, 6 * h, -12.0, 6 * h], [6 * h, 4 * h * h, -6 * h, 2 * h * h],
        [-12.0, -6 * h, 12.0, -6 * h], [6 * h, 2 * h * h, -6 * h, 4 * h * h]])
    m[np.ix_(be, be)] = rhoa * h / 420.0 * np.array([
        [156.0, 22 * h, 54.0, -13 * h], [22 * h, 4 * h * h, 13 * h, -3 * h * h],
        [54.0, 13 * h, 156.0, -22 * h], [-13 * h, -3 * h * h, -22 * h, 4 * h * h]])
    n = 3 * nodes
    M = np.zeros((n, n))
    K = np.zeros((n, n))
    for e in range(nodes - 1):
        M[3 * e:3 * e + 6, 3 * e:3 * e + 6] += m
        K[3 * e:3 * e + 6, 3 * e:3 * e + 6] += k
    return M, K


def _frame_setup(a):
    """Matrices, initial state, gravity and the centre-of-mass rows of the frame scene."""
    import numpy as np
    nodes = a.pairs
    M, K = frame_matrices(nodes, a.length, a.EA, a.EI, a.rho_a)
    n = 3 * nodes
    x = np.linspace(0.0, a.length, nodes)
    ry, rx = np.zeros(n), np.zeros(n)
    ry[1::3] = 1.0
    rx[0::3] = 1.0
    q0, v0 = np.zeros(n), np.zeros(n)
    q0[1::3] = x * a.tilt  # the linear model's rigid rotation: unstrained at t = 0
    q0[2::3] = a.tilt
    v0[0::3] = a.speed
    # stiffness-proportional damping, ratio a.damping on the first free-free bending mode
    omega1 = 4.730040745 ** 2 * math.sqrt(a.EI / (a.rho_a * a.length ** 4))
    C = (2.0 * a.damping / omega1) * K
    return M, K, C, q0, v0, -a.g * (M @ ry), M @ rx, M @ ry, float(ry @ M @ ry)


def _frame_model(sk, a, setup):
    import numpy as np
    import siconos.numerics as sn
    M, K, C, q0, v0, fext, *_ = setup
    n = M.shape[0]
    ds = sk.LagrangianLinearTIDS(q0.copy(), v0.copy(), M)
    ds.setKPtr(K)
    ds.setCPtr(C)
    ds.setFExtPtr(fext)
    nsds = sk.NonSmoothDynamicalSystem(0.0, a.t_end)
    nsds.insertDynamicalSystem(ds)
    inters = []
    for i in range(a.pairs):
        H = np.zeros((2, n))
        H[0, 3 * i + 1] = 1.0  # y_N = v_i + drop >= 0: the node above the floor
        H[1, 3 * i] = 1.0      # y_T = u_i: slip along the floor
        rel = sk.LagrangianLinearTIR(H, np.array([a.drop, 0.0]))
        inter = sk.Interaction(sk.NewtonImpactFrictionNSL(0.0, 0.0, a.friction, 2), rel)
        nsds.link(inter, ds)
        inters.append(inter)
    osi = sk.MoreauJeanOSI(a.theta)
    td = sk.TimeDiscretisation(0.0, a.dt)
    solver = {"lemke": sn.SICONOS_FRICTION_2D_LEMKE, "nsgs": sn.SICONOS_FRICTION_2D_NSGS,
              }[a.fc_solver]
    osnspb = sk.FrictionContact(2, solver)
    opts = osnspb.numericsSolverOptions()
    opts.dparam[sn.SICONOS_DPARAM_TOL] = a.fc_tolerance
    if a.fc_solver == "nsgs":
        opts.iparam[sn.SICONOS_IPARAM_MAX_ITER] = 10000
    sim = sk.TimeStepping(nsds, td, osi, osnspb)
    sim.initialize()
    return sim, ds, inters, osnspb


def _frame_physics(sk, a, setup):
    import numpy as np
    M, K, C, q0, v0, fext, mass_x, mass_y, total = setup
    sim, ds, inters, _ = _frame_model(sk, a, setup)
    times, cx, cy = [0.0], [float(mass_x @ q0) / total], [float(mass_y @ q0) / total]
    contact_steps, pen = 0, 0.0
    while sim.hasNextEvent():
        sim.computeOneStep()
        times.append(sim.nextTime())
        q = np.asarray(ds.q())
        cx.append(float(mass_x @ q) / total)
        cy.append(float(mass_y @ q) / total)
        pen = max(pen, float(-(q[1::3] + a.drop).min()))
        # an interaction took an impulse this step (Lemke returns exact zeros otherwise)
        if any(float(it.lambda_(1)[0]) > 0.0 for it in inters if it.lambda_(1) is not None):
            contact_steps += 1
        sim.nextStep()
    steps = len(times) - 1
    cy_arr = np.array(cy)
    rising = np.nonzero(np.diff(cy_arr) > 0)[0]
    out = {"steps": steps, "t": times, "com_x": cx, "com_y": cy,
           "contact_steps": contact_steps, "max_penetration": max(pen, 0.0),
           "final_position": cx[-1]}
    # the same reading as vibrocontact.scenes.frame_landing.landing_outputs
    out["rebound"] = (float(cy_arr[rising[0]:].max() + a.drop) if rising.size else None)
    return out, steps


# ----------------------------------------------------------------------------- timing
def _timed_runs(build, repeat):
    setups, firsts, per_step, loops, nsteps = [], [], [], [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        sim = build()[0]
        t1 = time.perf_counter()
        setups.append(t1 - t0)
        # first step outside the timed loop (lazy init in Siconos, e.g. W factorisation)
        t0 = time.perf_counter()
        sim.computeOneStep()
        sim.nextStep()
        firsts.append(time.perf_counter() - t0)
        n = 1
        gc_was = gc.isenabled()
        gc.disable()
        has, step, nxt = sim.hasNextEvent, sim.computeOneStep, sim.nextStep
        t0 = time.perf_counter()
        while has():
            step()
            nxt()
            n += 1
        t1 = time.perf_counter()
        if gc_was:
            gc.enable()
        loops.append(t1 - t0)
        per_step.append((t1 - t0) / max(n - 1, 1))
        nsteps = n
        del sim
    return {
        "steps": nsteps,
        "time_per_step_s": statistics.median(per_step),
        "time_per_step_all_s": per_step,
        "time_per_step_min_s": min(per_step),
        "setup_time_s": statistics.median(setups),
        "first_step_time_s": statistics.median(firsts),
        "loop_time_s": statistics.median(loops),
    }


def main(argv=None):
    a = _parse(sys.argv[1:] if argv is None else argv)
    if a.threads is not None:  # must happen before numpy/siconos load OpenBLAS
        for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
            os.environ[var] = str(a.threads)
    try:
        import numpy as np  # noqa: F401
        import siconos
        import siconos.kernel as sk
    except Exception as exc:  # ImportError, or a broken install
        _emit({"available": False, "reason": f"{type(exc).__name__}: {exc}",
               "python": sys.executable, "case": a.case})

    res = {"available": True, "case": a.case, "dofs": a.dofs, "dt": a.dt,
           "t_end": a.t_end, "repeat": a.repeat, "theta": a.theta,
           "python": sys.executable,
           "blas_threads_env": {v: os.environ.get(v) for v in
                                ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS")}}
    res.update(_versions(siconos))
    if a.case == "bar":
        res["formulation"] = ("LagrangianLinearTIDS (dense consistent M, K), "
                              "LagrangianLinearTIR y = u_left, NewtonImpactNSL(0.0), "
                              f"MoreauJeanOSI({a.theta}), TimeStepping, LCP (Lemke)")
        phys, steps = _bar_physics(sk, a)
        res["exact"] = _bar_exact(a.dofs)
        M, K = bar_matrices(a.dofs)
        timing = _timed_runs(lambda: _bar_model(sk, a, M, K, -1.0), a.repeat)
    elif a.case == "frame":
        res["formulation"] = ("LagrangianLinearTIDS (dense consistent frame M, K, constant "
                              "gravity FExt), one Interaction per node: LagrangianLinearTIR "
                              "y = (v_i + drop, u_i), NewtonImpactFrictionNSL(0, 0, mu, 2), "
                              f"MoreauJeanOSI({a.theta}), TimeStepping, FrictionContact(2) "
                              f"with {a.fc_solver}")
        res.update(pairs=a.pairs, friction=a.friction, fc_solver=a.fc_solver,
                   fc_tolerance=a.fc_tolerance)
        setup = _frame_setup(a)
        phys, steps = _frame_physics(sk, a, setup)
        timing = _timed_runs(lambda: _frame_model(sk, a, setup), a.repeat)
    else:
        res["formulation"] = ("LagrangianLinearTIDS m=k=1, LagrangianLinearTIR y = x + e "
                              "(constant offset e << 0 keeps the interaction active), "
                              "RelayNSL bounds +-F*dt on the velocity-level impulse, "
                              f"MoreauJeanOSI({a.theta}), TimeStepping, Relay")
        res["friction"] = a.friction
        res["x0"] = a.x0
        phys, steps = _coulomb_physics(sk, a)
        res["exact"] = coulomb_exact(a.x0, a.friction)
        timing = _timed_runs(lambda: _coulomb_model(sk, a), a.repeat)
    if timing["steps"] != steps:
        res["warning"] = f"timed runs took {timing['steps']} steps, physics run {steps}"
    res.update(timing)
    res["outputs"] = phys
    _emit(res)


def run(case: str, dt: float, t_end: float | None = None, repeat: int = 3,
        threads: int | None = 1, timeout: float = 600.0, **params) -> dict | None:
    """Run this peer on ``case`` under the Siconos interpreter; its JSON object, or None.

    The one way the package calls Siconos. The interpreter is ``$VIBROCONTACT_SICONOS_PYTHON``
    (default ``/usr/bin/python3``: Debian's ``python3-siconos`` is not in the virtual
    environment), run with ``threads`` BLAS threads (None: the BLAS default). ``dt``, ``t_end``
    in s; ``params`` are the command-line options of the case (``dofs=21`` gives
    ``--dofs 21``). The JSON has
    ``available: False`` and a ``reason`` when Siconos cannot be imported there; None means
    the interpreter could not be started, timed out (``timeout`` s), failed or printed no JSON.
    """
    from ._paths import siconos_python  # only when imported as part of the package

    cmd = [siconos_python(), os.path.abspath(__file__), "--case", case, "--dt", repr(float(dt)),
           "--repeat", str(int(repeat))]
    if threads is not None:
        cmd += ["--threads", str(int(threads))]
    if t_end is not None:
        cmd += ["--t-end", repr(float(t_end))]
    for k, v in params.items():
        cmd += [f"--{k.replace('_', '-')}", str(v)]
    try:
        out = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    except (OSError, subprocess.TimeoutExpired):
        return None
    if out.returncode != 0:
        return None
    try:
        return json.loads(out.stdout.strip().splitlines()[-1])
    except (ValueError, IndexError):
        return None


if __name__ == "__main__":
    main()
