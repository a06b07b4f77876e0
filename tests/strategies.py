"""Hypothesis strategies for random small contact systems (n = 1..6 DOFs, 0..4 pairs).

Every number is drawn on a coarse decimal grid (``k / 1000`` and the like), so a failing example
shrinks to short, readable numbers and :meth:`System.repro` prints code that rebuilds it exactly.

A :class:`System` holds plain arrays and small callable objects with readable ``repr``; ``model()``
and ``contacts()`` build the package's inputs, ``run()`` integrates.
"""
from __future__ import annotations

from dataclasses import dataclass, field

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

    def run(self, **options) -> vc.Result:
        return vc.integrate(self.model(), self.contacts(), self.u0, self.v0, self.t_end, self.dt,
                            **options)

    def repro(self) -> str:
        """Python code that rebuilds and runs this system (for bug reports)."""
        a = lambda x: "None" if x is None else f"np.array({np.asarray(x).tolist()!r})"  # noqa: E731
        lines = ["import numpy as np", "import vibrocontact as vc",
                 "from strategies import Harmonic, Ramp",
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
