"""Hypothesis strategies for random contact systems.

* :func:`systems`: small systems (n = 1..6 DOFs, 0..4 pairs) of every kind (loads, belts, the
  continuous friction part).
* :func:`awkward_systems`: passive systems drawn where contact solvers break: wedges and channels
  (pairs of nearly parallel or nearly antiparallel normals), grazing approaches (the velocity
  nearly tangent to a wall that is nearly touched), ``k_s > k_f``, prescribed-force pairs, and up
  to 16 pairs on a few DOFs (redundant, degenerate constraint sets); plastic impacts, SPD mass,
  PSD stiffness and damping, at most a constant load (gravity-like, conservative).

Every number is drawn on a coarse decimal grid (``k / 1000`` and the like), so a failing example
shrinks to short, readable numbers and :meth:`System.repro` prints code that rebuilds it exactly.

A :class:`System` holds plain arrays and small callable objects with readable ``repr``; ``model()``
and ``contacts()`` build the package's inputs, ``run()`` integrates.
:func:`regression_system` rebuilds a counterexample the slow profile found (stored as data in
``regression_systems.json``, with what went wrong).
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from hypothesis import strategies as st

import vibrocontact as vc


# ---- readable, vectorised time functions -----------------------------------------------------

@dataclass(frozen=True)
class Harmonic:
    """``offset + amp * sin(w t + phase)``, vectorised."""

    offset: float
    amp: float
    w: float
    phase: float

    def __call__(self, t):
        t = np.asarray(t, dtype=float)
        return self.offset + self.amp * np.sin(self.w * t + self.phase)

    def __repr__(self):
        return f"Harmonic({self.offset!r}, {self.amp!r}, {self.w!r}, {self.phase!r})"


@dataclass(frozen=True)
class Ramp:
    """``offset + slope * t``, clipped below at ``floor`` (vectorised)."""

    offset: float
    slope: float
    floor: float = -np.inf

    def __call__(self, t):
        t = np.asarray(t, dtype=float)
        return np.maximum(self.offset + self.slope * t, self.floor)

    def __repr__(self):
        return f"Ramp({self.offset!r}, {self.slope!r}, {self.floor!r})"


@dataclass(frozen=True)
class Constant:
    """``value`` at every time (vectorised): a conservative load such as gravity."""

    value: float

    def __call__(self, t):
        return np.full(np.shape(t), self.value, dtype=float)

    def __repr__(self):
        return f"Constant({self.value!r})"


# ---- the system --------------------------------------------------------------------------------

@dataclass
class PairSpec:
    normal: np.ndarray | None
    tangent: np.ndarray | None
    gap: float
    friction: float
    static_friction: float
    normal_force: object  # None, float or Harmonic (>= 0)
    surface_velocity: float = 0.0
    friction_gamma: float = 0.0

    def contact(self) -> vc.Contact:
        return vc.Contact(tangent=self.tangent, normal=self.normal, gap=self.gap,
                          friction=self.friction, static_friction=self.static_friction,
                          normal_force=self.normal_force, surface_velocity=self.surface_velocity,
                          friction_gamma=self.friction_gamma)


@dataclass
class System:
    M: np.ndarray
    K: np.ndarray
    C: np.ndarray
    load_vectors: np.ndarray | None  # (n, k) or None
    load_functions: tuple
    pairs: list = field(default_factory=list)
    u0: np.ndarray = None
    v0: np.ndarray = None
    dt: float = 0.01
    nsteps: int = 100

    @property
    def n(self) -> int:
        return self.M.shape[0]

    @property
    def t_end(self) -> float:
        return self.nsteps * self.dt

    @property
    def passive(self) -> bool:
        """No external energy source: no load, no belt, no prescribed-force modulation matters
        (a prescribed F_N only feeds dissipative friction), no continuous friction part."""
        return (self.load_vectors is None
                and all(p.surface_velocity == 0.0 and p.friction_gamma == 0.0 for p in self.pairs))

    def model(self) -> vc.Model:
        load = None
        if self.load_vectors is not None:
            load = vc.SeparableLoad(self.load_vectors, self.load_functions)
        return vc.Model(self.M, self.K, self.C, load=load)

    def contacts(self) -> list:
        return [p.contact() for p in self.pairs]

    @property
    def constant_load(self) -> np.ndarray:
        """The load vector when the load is constant in time (zeros when there is none)."""
        if self.load_vectors is None:
            return np.zeros(self.n)
        if not all(isinstance(f, Constant) for f in self.load_functions):
            raise ValueError("the load is not constant")
        return self.load_vectors @ np.array([f.value for f in self.load_functions])

    @property
    def frictionless(self) -> bool:
        return all(p.friction == 0.0 for p in self.pairs)

    def run(self, **options) -> vc.Result:
        return vc.integrate(self.model(), self.contacts(), self.u0, self.v0, self.t_end, self.dt,
                            **options)

    def repro(self) -> str:
        """Python code that rebuilds and runs this system (for bug reports)."""
        a = lambda x: "None" if x is None else f"np.array({np.asarray(x).tolist()!r})"  # noqa: E731
        lines = ["import numpy as np", "import vibrocontact as vc",
                 "from strategies import Constant, Harmonic, Ramp",
                 f"M = {a(self.M)}", f"K = {a(self.K)}", f"C = {a(self.C)}"]
        if self.load_vectors is not None:
            lines.append(f"load = vc.SeparableLoad({a(self.load_vectors)}, "
                         f"{list(self.load_functions)!r})")
        else:
            lines.append("load = None")
        lines.append("pairs = [")
        for p in self.pairs:
            lines.append(f"    vc.Contact(tangent={a(p.tangent)}, normal={a(p.normal)}, "
                         f"gap={p.gap!r}, friction={p.friction!r}, "
                         f"static_friction={p.static_friction!r}, normal_force={p.normal_force!r}, "
                         f"surface_velocity={p.surface_velocity!r}, "
                         f"friction_gamma={p.friction_gamma!r}),")
        lines.append("]")
        lines.append(f"res = vc.integrate(vc.Model(M, K, C, load=load), pairs, {a(self.u0)}, "
                     f"{a(self.v0)}, {self.t_end!r}, {self.dt!r})")
        return "\n".join(lines)


# ---- building blocks ---------------------------------------------------------------------------

def grid(lo: float, hi: float, step: float):
    """Floats ``lo, lo + step, ..., hi`` (exact decimal grid points, shrink towards 0 / lo)."""
    k_lo, k_hi = round(lo / step), round(hi / step)
    return st.integers(k_lo, k_hi).map(lambda k: round(k * step, 12))


def matrix(draw, rows: int, cols: int, lo=-1.0, hi=1.0, step=1e-3) -> np.ndarray:
    vals = draw(st.lists(grid(lo, hi, step), min_size=rows * cols, max_size=rows * cols))
    return np.array(vals, dtype=float).reshape(rows, cols)


@st.composite
def spd_mass(draw, n: int) -> np.ndarray:
    """Symmetric positive definite mass: ``B B^T / n + diag(d)``, d in [0.1, 2]."""
    B = matrix(draw, n, n)
    d = np.array(draw(st.lists(grid(0.1, 2.0, 0.01), min_size=n, max_size=n)))
    M = B @ B.T / n + np.diag(d)
    return 0.5 * (M + M.T)


@st.composite
def psd_matrix(draw, n: int, scale_max: float) -> np.ndarray:
    """Symmetric positive semidefinite ``s B B^T`` of random rank 0..n (rank < n: rigid modes)."""
    r = draw(st.integers(0, n))
    if r == 0:
        return np.zeros((n, n))
    B = matrix(draw, n, r)
    s = draw(grid(0.0, scale_max, scale_max / 1000))
    A = s * (B @ B.T)
    return 0.5 * (A + A.T)


@st.composite
def row(draw, n: int, sparse: bool, exclude: tuple = ()) -> np.ndarray:
    """A contact row: a signed unit vector on one DOF (``sparse``) or a random dense row."""
    if sparse or n == 1:
        choices = [i for i in range(n) if i not in exclude] or list(range(n))
        i = draw(st.sampled_from(choices))
        r = np.zeros(n)
        r[i] = draw(st.sampled_from([1.0, -1.0]))
        return r
    r = matrix(draw, 1, n).ravel()
    if not np.any(r):
        r[draw(st.integers(0, n - 1))] = 1.0
    return r


@st.composite
def time_function(draw, positive: bool = False):
    """A smooth vectorised factor; ``positive`` keeps it >= 0 on all t."""
    w = draw(grid(0.0, 5.0, 0.01))
    phase = draw(grid(0.0, 6.28, 0.01))
    if positive:
        offset = draw(grid(0.0, 2.0, 0.01))
        amp = draw(grid(0.0, 1.0, 0.01)) * offset  # |amp| <= offset: F_N >= 0
        return Harmonic(offset, amp, w, phase)
    return Harmonic(draw(grid(-1.0, 1.0, 0.01)), draw(grid(-1.0, 1.0, 0.01)), w, phase)


@st.composite
def friction_pair(draw, gamma: bool):
    kf = draw(st.one_of(st.just(0.0), grid(0.0, 1.0, 0.01)))
    ks = round(kf + draw(st.one_of(st.just(0.0), grid(0.0, 0.5, 0.01))), 12)
    g = draw(st.one_of(st.just(0.0), grid(0.0, 40.0, 1.0))) if gamma else 0.0
    return kf, ks, g


@st.composite
def systems(draw, *, max_n: int = 6, max_pairs: int = 3, passive: bool = False,
            sparse_rows: bool | None = None, prescribed: bool = True, normal: bool = True,
            gamma: bool = False, friction: bool = True, nsteps=(20, 150)) -> System:
    """A random small system with contact pairs and an admissible initial state.

    passive: no load, no belt, no continuous friction part (energy can only go down).
    sparse_rows: True -> unit rows on distinct DOFs where possible (well-posed local contacts),
        False -> random dense rows, None -> either.
    """
    n = draw(st.integers(1, max_n))
    M = draw(spd_mass(n))
    K = draw(psd_matrix(n, 100.0))
    C = draw(st.one_of(st.just(np.zeros((n, n))), psd_matrix(n, 1.0)))
    load_vectors, load_functions = None, ()
    if not passive and draw(st.booleans()):
        k = draw(st.integers(1, 2))
        load_vectors = matrix(draw, n, k, -2.0, 2.0, 0.01)
        load_functions = tuple(draw(time_function()) for _ in range(k))
    u0 = matrix(draw, 1, n).ravel()
    v0 = matrix(draw, 1, n, -2.0, 2.0).ravel()
    kinds = []
    if normal:
        kinds.append("normal")
    if prescribed:
        kinds.append("prescribed")
    npairs = draw(st.integers(0 if kinds else 0, max_pairs)) if kinds else 0
    sparse = draw(st.booleans()) if sparse_rows is None else sparse_rows
    used: list[int] = []
    pairs = []
    for _ in range(npairs):
        kind = draw(st.sampled_from(kinds))
        kf, ks, g = draw(friction_pair(gamma)) if friction else (0.0, 0.0, 0.0)
        wsurf = 0.0 if passive else draw(st.one_of(st.just(0.0), grid(-1.0, 1.0, 0.01)))
        if kind == "normal":
            nrow = draw(row(n, sparse, tuple(used)))
            used += list(np.nonzero(nrow)[0]) if sparse else []
            trow = None
            if draw(st.booleans()) or kf > 0:
                if sparse and n > 1:
                    trow = draw(row(n, True, tuple(used)))
                    if np.array_equal(np.abs(trow), np.abs(nrow)):  # no DOF left: use friction 0
                        trow, kf, ks, g = None, 0.0, 0.0, 0.0
                    else:
                        used += list(np.nonzero(trow)[0])
                elif n > 1:
                    trow = draw(row(n, False))
                    if np.linalg.matrix_rank(np.vstack([nrow, trow])) < 2:
                        trow, kf, ks, g = None, 0.0, 0.0, 0.0
                else:
                    kf, ks, g = 0.0, 0.0, 0.0
            if trow is None:
                wsurf, g = 0.0, 0.0
            # admissible start: touching (gap = n u0) or apart
            clearance = draw(st.one_of(st.just(0.0), grid(0.0, 1.0, 0.001)))
            gap = float(nrow @ u0) + clearance
            pairs.append(PairSpec(nrow, trow, gap, kf, ks, None, wsurf, g))
        else:
            trow = draw(row(n, sparse, tuple(used)))
            used += list(np.nonzero(trow)[0]) if sparse else []
            fn = draw(st.one_of(grid(0.0, 2.0, 0.01), time_function(positive=True)))
            pairs.append(PairSpec(None, trow, 0.0, kf, ks, fn, wsurf, g))
    dt = draw(st.sampled_from([0.002, 0.005, 0.01, 0.02, 0.05]))
    steps = draw(st.integers(*nsteps))
    return System(M, K, C, load_vectors, load_functions, pairs, u0, v0, dt, steps)


# ---- the awkward corners -----------------------------------------------------------------------

def _unit(x: np.ndarray) -> np.ndarray:
    return x / np.linalg.norm(x)


@st.composite
def unit_row(draw, n: int) -> np.ndarray:
    """A random unit row on the decimal grid (renormalised)."""
    r = matrix(draw, 1, n).ravel()
    if np.linalg.norm(r) < 1e-3:
        r = np.zeros(n)
        r[draw(st.integers(0, n - 1))] = 1.0
    return _unit(r)


@st.composite
def near_row(draw, base: np.ndarray, antiparallel: bool) -> np.ndarray:
    """A unit row at a small angle (0 .. 0.2 rad, often exactly 0 or 1e-6) to ``base`` (or to
    ``-base``): one wall of a wedge or of a channel."""
    n = base.size
    angle = draw(st.one_of(st.just(0.0), st.just(1e-6), st.just(1e-3), grid(0.0, 0.2, 0.001)))
    other = draw(unit_row(n)) if n > 1 else base
    perp = other - (other @ base) * base
    if np.linalg.norm(perp) < 1e-6:  # n = 1, or other || base: no room to tilt
        perp, angle = np.zeros(n), 0.0
    else:
        perp = _unit(perp)
    r = np.cos(angle) * base + np.sin(angle) * perp
    return -r if antiparallel else r


@st.composite
def tangent_for(draw, normal: np.ndarray) -> np.ndarray | None:
    """A tangent row independent of ``normal`` (None when n = 1): mostly orthogonal to it,
    sometimes oblique."""
    n = normal.size
    if n == 1:
        return None
    for _ in range(3):
        r = draw(unit_row(n))
        if draw(st.booleans()):
            r = r - (r @ normal) * normal
        if np.linalg.norm(r) > 1e-2:
            r = _unit(r)
            if np.linalg.matrix_rank(np.vstack([normal, r]), tol=1e-6) == 2:
                return r
    return None


@st.composite
def coulomb(draw, friction: bool):
    """``(k_f, k_s)``: often ``k_s > k_f`` (up to 3 k_f + 0.5), sometimes ``k_f = 0``."""
    if not friction:
        return 0.0, 0.0
    kf = draw(st.one_of(st.just(0.0), grid(0.0, 1.0, 0.01)))
    extra = draw(st.one_of(st.just(0.0), grid(0.0, 0.5, 0.01), st.just(2.0 * kf)))
    return kf, round(kf + extra, 12)


@st.composite
def awkward_systems(draw, *, max_n: int = 4, max_pairs: int = 16, friction: bool = True,
                    prescribed: bool = True, gravity: bool = True, nsteps=(20, 120),
                    dts=(0.005, 0.01, 0.02, 0.05)) -> System:
    """A passive system with the contact configurations where solvers fail.

    Pairs come in groups: a single wall, a wedge (two walls at 0 .. 0.2 rad), a channel (two
    facing walls at 0 .. 0.2 rad from antiparallel), a fan (3 .. 6 walls all within 0.2 rad of
    one normal: redundant constraints) and, with ``prescribed``, a prescribed-force friction pair.
    The initial position is admissible (gaps = ``n @ u0`` + a clearance that is often 0 or tiny);
    with probability 1/2 the initial velocity grazes the first wall (its normal component is
    0 .. 1e-3 of the speed, either sign). The only load is a constant one (``gravity``), whose
    work is ``f @ (u - u0)``: the mechanical energy minus it can only fall.
    """
    n = draw(st.integers(1, max_n))
    M = draw(spd_mass(n))
    K = draw(st.one_of(st.just(np.zeros((n, n))), psd_matrix(n, 100.0)))
    C = draw(st.one_of(st.just(np.zeros((n, n))), psd_matrix(n, 1.0)))
    load_vectors, load_functions = None, ()
    if gravity and draw(st.booleans()):
        load_vectors = matrix(draw, n, 1, -2.0, 2.0, 0.01)
        load_functions = (Constant(1.0),)
    u0 = matrix(draw, 1, n, -0.5, 0.5).ravel()
    v0 = matrix(draw, 1, n, -2.0, 2.0).ravel()
    pairs: list[PairSpec] = []
    first_normal = None
    target = draw(st.one_of(st.integers(1, min(4, max_pairs)), st.integers(1, max_pairs)))
    while len(pairs) < target:
        room = target - len(pairs)
        kinds = ["wall"] + (["wedge", "channel"] if room >= 2 else []) + (
            ["fan"] if room >= 3 else []) + (["prescribed"] if prescribed and friction else [])
        kind = draw(st.sampled_from(kinds))
        base = draw(unit_row(n))
        if kind == "prescribed":
            trow = draw(unit_row(n))
            kf, ks = draw(coulomb(True))
            fn = draw(st.one_of(grid(0.0, 2.0, 0.01), time_function(positive=True)))
            pairs.append(PairSpec(None, trow, 0.0, kf, ks, fn))
        else:
            if kind == "wall":
                normals = [base]
            elif kind in ("wedge", "channel"):
                normals = [base, draw(near_row(base, antiparallel=kind == "channel"))]
            else:
                normals = [base] + [draw(near_row(base, antiparallel=draw(st.booleans())))
                                    for _ in range(draw(st.integers(2, min(5, room - 1))))]
            for nrow in normals:
                kf, ks = draw(coulomb(friction))
                trow = draw(tangent_for(nrow)) if kf > 0 or draw(st.booleans()) else None
                if trow is None:
                    kf = ks = 0.0
                clearance = draw(st.one_of(st.just(0.0), st.just(1e-9), st.just(1e-4),
                                           grid(0.0, 0.5, 0.001)))
                pairs.append(PairSpec(nrow, trow, float(nrow @ u0) + clearance, kf, ks, None))
                first_normal = nrow if first_normal is None else first_normal
    if first_normal is not None and n > 1 and draw(st.booleans()):
        # grazing: the velocity nearly tangent to the first wall
        speed = max(np.linalg.norm(v0), 0.1)
        tangential = v0 - (v0 @ first_normal) * first_normal
        if np.linalg.norm(tangential) < 1e-3:
            tangential = draw(tangent_for(first_normal))
            tangential = np.zeros(n) if tangential is None else tangential
        if np.linalg.norm(tangential) > 0:
            ratio = draw(st.sampled_from([0.0, 1e-9, 1e-6, 1e-3, -1e-6, -1e-3]))
            v0 = speed * (_unit(tangential) + ratio * first_normal)
    dt = draw(st.sampled_from(dts))
    steps = draw(st.integers(*nsteps))
    return System(M, K, C, load_vectors, load_functions, pairs, u0, v0, dt, steps)


# ---- reproducers of reported failures, as systems (kept as explicit examples of the properties) -------

def wedge_reproducer(dt: float = 0.01) -> System:
    """A free particle with a full mass matrix between two frictionless walls (a wedge): at
    dt = 0.01 the energy went to 2.04 E0 at step 6."""
    M = np.array([[5.142541383096103, -2.1791499619181085],
                  [-2.1791499619181085, 3.121383733206968]])
    pairs = [PairSpec(np.array([-0.8992504617922937, -0.4374341172866453]), None,
                      0.01999508976412341, 0.0, 0.0, None),
             PairSpec(np.array([0.24287965287464905, -0.9700564283687265]), None,
                      0.18104274394069197, 0.0, 0.0, None)]
    return System(M, np.zeros((2, 2)), np.zeros((2, 2)), None, (), pairs, np.zeros(2),
                  np.array([1.06752057553737, -3.1896364647425264]), dt, round(5.0 / dt))


def channel_reproducer(dt: float = 0.039787487435651955, nsteps: int = 2000) -> System:
    """A 2-DOF structure with three frictional pairs, two of them the walls of a narrow channel:
    at step 103 the energy rose from 10.9 to 20.1."""
    M = np.array([[5.302683496695703, -0.4059194298395358],
                  [-0.4059194298395358, 2.9988426032580544]])
    K = np.array([[2.5010901805794665, -0.24963784127847713],
                  [-0.24963784127847713, 1.8696356570018586]])
    spec = [([-0.8631110782055404, -0.5050141252270764], 0.04932762180985113,
             [0.505014125227077, -0.8631110782055403], 0.5260717475300207),
            ([0.8427334487431637, 0.5383310639090537], 0.11540185232312627,
             [0.5383310639090536, -0.8427334487431636], 0.4692080367125375),
            ([-0.7608936347280003, -0.6488766266636613], 0.020119331728429016,
             [-0.6488766266636613, 0.7608936347280003], 0.1235490110400379)]
    pairs = [PairSpec(np.array(nr), np.array(tr), g, kf, kf, None) for nr, g, tr, kf in spec]
    return System(M, K, 0.02 * K, None, (), pairs, np.zeros(2),
                  np.array([-1.337498746451877, 2.180289499282338]), dt, nsteps)


# ---- failures the awkward strategies found (shrunk by hypothesis; kept as explicit examples) ---

def redundant_walls_reproducer() -> System:
    """Eight copies of one frictionless wall and a wall across it, a body touching both and
    moving into the second: 'active-set loop hit max_iterations' at step 1 (a redundant but
    solvable impact problem)."""
    floor = np.array([0.0, 1.0])
    pairs = [PairSpec(floor, None, 0.0, 0.0, 0.0, None) for _ in range(7)]
    pairs += [PairSpec(np.array([1.0, 0.0]), None, 0.0, 0.0, 0.0, None),
              PairSpec(floor, None, 1e-09, 0.0, 0.0, None)]
    return System(0.1 * np.eye(2), np.zeros((2, 2)), np.zeros((2, 2)), None, (), pairs,
                  np.zeros(2), np.array([0.001, 0.0]), 0.005, 20)


def thin_wedge_apex_reproducer() -> System:
    """A body at rest in the apex of a wedge of two frictionless walls 1e-6 rad apart, pushed
    into the apex by a constant load: it must stay at rest, but its energy balance rose by
    3e-11 of its scale on the committed solver of 2026-12-17 (6e-10 on a version in between)."""
    pairs = [PairSpec(np.array([0.0, 1.0, 0.0]), None, 0.0, 0.0, 0.0, None),
             PairSpec(np.array([-9.999999999998333e-07, -0.9999999999995, -0.0]), None, 0.0,
                      0.0, 0.0, None)]
    return System(np.diag([0.15122133333333335, 1.8, 0.1]), np.zeros((3, 3)), np.zeros((3, 3)),
                  np.array([[-1.99], [0.0], [0.0]]), (Constant(1.0),), pairs, np.zeros(3),
                  np.zeros(3), 0.005, 20)


def frictional_fan_reproducer() -> System:
    """Three frictional walls within 1e-3 rad of each other (k_s up to 3 k_f) on a 4-DOF
    structure with springs, dampers and a constant load: the energy balance rose by 0.14 % of
    its scale at step 1, where no pair changes state (1.7 % on a version in between)."""
    M = np.array([[2.093564, -0.0857445, 0.0398065, 0.018771999999999997], [-0.0857445,
        0.42253425, 0.05374749999999999, -0.05324725], [0.0398065, 0.05374749999999999, 1.15485425,
        0.07318025], [0.018771999999999997, -0.05324725, 0.07318025, 2.116107]])
    K = np.array([[17.8957088, -4.126396800000001, 12.553413600000003, -16.4599704],
        [-4.126396800000001, 30.135025999999996, -2.8050668000000005, 6.804872400000004],
        [12.553413600000003, -2.8050668000000005, 9.9384168, 1.4887747999999996], [-16.4599704,
        6.804872400000004, 1.4887747999999996, 165.3074056]])
    C = np.array([[0.37187748000000004, 0.04892659200000001, 0.009754992000000002,
        -0.357421896], [0.04892659200000001, 0.28637200800000007, -0.15917428800000002,
        0.04899117600000001], [0.009754992000000002, -0.15917428800000002, 0.092229696,
        -0.064411776], [-0.357421896, 0.04899117600000001, -0.064411776, 0.376461072]])
    load_vectors = np.array([[0.62], [-0.88], [1.99], [0.65]])
    load_functions = (Constant(1.0),)
    pairs = [
        PairSpec(np.array([-0.23541571372834957, -0.1471348210802185, -0.014713482108021848,
            0.9605801890522835]), np.array([0.4831396608427692, -0.7943186676433518,
            -0.3681775233428149, -0.00890132906793023]), -0.3033298357356883, 0.41, 1.23, None),
        PairSpec(np.array([-0.23541571372834957, -0.1471348210802185, -0.014713482108021848,
            0.9605801890522835]), np.array([-0.7679711642493855, 0.5148949632185171,
            -0.36318026721211194, -0.11490675019938662]), -0.3033298357356883, 0.33, 0.45, None),
        PairSpec(np.array([-0.234515757711149, -0.14685693756318682, -0.014507965973510981,
            0.9608459388466183]), np.array([-0.7519871559671663, 0.6371998592284128,
            0.1464450551424622, -0.08393749152806912]), -0.3034426453347203, 0.09, 0.27, None),
    ]
    return System(M, K, C, load_vectors, load_functions, pairs,
                  np.array([0.184, -0.242, -0.14, -0.31]), np.array([1.7064496881956766,
                      -0.12543808803593265, -0.04968666187730855, 0.39823608997459903]), 0.02, 38)



def breakdown_between_walls_reproducer() -> System:
    """A point between two frictionless walls of one position (a channel of zero width) on a
    belt with law (20) at gamma = 16: at the first step's slip speed the falling branch gives
    a friction impulse of about 8e5 and the wall an equal normal impulse, so the velocity after
    the step is a difference of terms of size 8e6 (its round-off about 4e-9). Found by the
    continuous-friction property when its tolerance on the normal velocity of a closed pair
    ignored the size of the impulses."""
    wall = [PairSpec(np.array([s]), None, 0.0, 0.0, 0.0, None) for s in (1.0, -1.0)]
    belt = PairSpec(None, np.array([1.0]), 0.0, 0.89, 0.89, 0.04, surface_velocity=0.09,
                    friction_gamma=16.0)
    return System(np.array([[0.11]]), np.zeros((1, 1)), np.zeros((1, 1)), None, (),
                  wall + [belt], np.zeros(1), np.array([-1.784]), 0.05, 20)


# ---- counterexamples of the slow profile, stored as data (tests/regression_systems.json) -------

REGRESSION_FILE = Path(__file__).with_name("regression_systems.json")
LOAD_FUNCTIONS = {"Constant": Constant, "Harmonic": Harmonic, "Ramp": Ramp}


def _stored_function(spec):
    if spec is None or isinstance(spec, (int, float)):
        return spec
    return LOAD_FUNCTIONS[spec["kind"]](*spec["args"])


def regression_system(name: str) -> System:
    """A counterexample the slow profile found, rebuilt exactly (its ``found`` text in the file
    says what went wrong)."""
    data = json.loads(REGRESSION_FILE.read_text())[name]
    vector = lambda x: None if x is None else np.array(x, dtype=float)  # noqa: E731
    pairs = [PairSpec(vector(p["normal"]), vector(p["tangent"]), p["gap"], p["friction"],
                      p["static_friction"], _stored_function(p["normal_force"]),
                      p["surface_velocity"], p["friction_gamma"]) for p in data["pairs"]]
    return System(np.array(data["M"]), np.array(data["K"]), np.array(data["C"]),
                  vector(data["load_vectors"]),
                  tuple(_stored_function(f) for f in data["load_functions"]), pairs,
                  vector(data["u0"]), vector(data["v0"]), data["dt"], data["nsteps"])
