"""A free planar frame dropped flat onto a rigid floor, with a frictional pair at every node.

The frame (:func:`vibrocontact.fe.frame_model`, not clamped) lies along ``x`` with its nodes'
DOFs ``(u, v, theta)``: ``u`` along the frame, ``v`` up (the element's left, ``+y``), ``theta``
counter-clockwise. The floor is the line ``y = -drop`` below the frame's undeformed axis; node
``i`` has the pair

    normal row  -e_{v_i}:  -v_i <= drop     (unilateral, perfectly plastic impact)
    tangent row  e_{u_i}:  slip velocity u_i'   (Coulomb, k_f and k_s)

At ``t = 0`` the frame is straight and rigidly rotated by the small angle ``tilt`` (rad, the right
end higher: ``v_i = x_i tilt``, ``theta_i = tilt``), at rest vertically and moving along the floor
at ``speed``; stiffness-proportional damping gives the first bending mode the ratio
``damping`` (5 %); gravity ``g`` pulls it down (load ``-g M r_y``, ``r_y`` the rigid vertical
translation). It falls, lands left end first, slaps down flat, its bending vibration rebounds
parts of it off the floor, and friction brings it to rest. Units: SI (m, kg, s, N).

Outputs (:func:`landing_outputs`), both used as the accuracy measures of the benchmark:

* ``rebound``: the largest height of the centre of mass above its height at rest on the floor
  after the landing (m): how much of the landing's energy the plastic impacts and the elastic
  vibration give back.
* ``final_position``: the centre of mass's ``x`` at ``t_end`` (m), where the frame has stopped.

The same scene is built independently in the Siconos peer (``siconos_peer.py --case frame``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import fe
from ..integrate import integrate
from ..model import Contact, Model, SeparableLoad

#: the default frame: 1 m, 1 kg/m, EI = 10 N m^2 (first free-free bending mode 11 Hz),
#: EA = 1e4 N; dropped 5 cm with a tilt of 0.02 rad, sliding at 0.5 m/s, k_f = 0.3
DEFAULTS = dict(length=1.0, EA=1.0e4, EI=10.0, rhoA=1.0, drop=0.05, tilt=0.02, speed=0.5,
                friction=0.3, g=9.81, t_end=0.6, damping=0.05)
PAIR_COUNTS = (8, 16, 32, 64, 128)


def _ones(t):
    return np.ones_like(t)


@dataclass
class FrameLanding:
    """The scene's inputs for :func:`vibrocontact.integrate` and what its outputs need."""

    model: Model
    contacts: list
    u0: np.ndarray
    v0: np.ndarray
    t_end: float
    dofs: np.ndarray  # (nodes, 3) DOF indices (u, v, theta) of each node
    mass_x: np.ndarray  # (n,) row: total mass times the centre of mass's x displacement
    mass_y: np.ndarray  # (n,) row: the same for y
    total_mass: float
    drop: float
    params: dict

    @property
    def pairs(self) -> int:
        return len(self.contacts)


def frame_landing(pairs: int = 16, *, friction: float | None = None,
                  static_friction: float | None = None, **overrides) -> FrameLanding:
    """Build the scene with ``pairs`` nodes (``pairs - 1`` frame elements), one pair per node.

    ``friction`` k_f (default 0.3), ``static_friction`` k_s (default k_f); other keywords
    override :data:`DEFAULTS` (``length`` m, ``EA`` N, ``EI`` N m^2, ``rhoA`` kg/m, ``drop`` m,
    ``tilt`` rad, ``speed`` m/s, ``g`` m/s^2, ``t_end`` s, ``damping``: the damping ratio of the
    first bending mode under stiffness-proportional damping ``C = c K``).
    """
    unknown = set(overrides) - set(DEFAULTS)
    if unknown:
        raise ValueError(f"frame_landing: unknown parameter(s) {sorted(unknown)}; "
                         f"known: {sorted(DEFAULTS)}")
    if int(pairs) != pairs or pairs < 2:
        raise ValueError(f"pairs must be an integer >= 2 (one per node), got {pairs!r}")
    p = dict(DEFAULTS, **overrides)
    if friction is not None:
        p["friction"] = float(friction)
    p["static_friction"] = p["friction"] if static_friction is None else float(static_friction)
    if not p["damping"] >= 0:
        raise ValueError(f"damping must be >= 0, got {p['damping']!r}")
    for name in ("length", "EA", "EI", "rhoA", "t_end"):
        if not p[name] > 0:
            raise ValueError(f"{name} must be > 0, got {p[name]!r}")
    if not p["drop"] >= 0:
        raise ValueError(f"drop must be >= 0, got {p['drop']!r}")
    pairs = int(pairs)
    M, K, dofs = fe.frame_model(pairs - 1, p["length"], p["EA"], p["EI"], p["rhoA"],
                                clamped_left=False)
    n = M.shape[0]
    # stiffness-proportional damping C = c K with ratio `damping` on the first bending mode
    # (free-free: omega_1 = 4.730^2 sqrt(EI / (rhoA L^4))); rigid motion is not damped, and the
    # higher modes more (zeta_i = c omega_i / 2), which makes the landing's outputs converge
    omega1 = 4.730040745 ** 2 * math.sqrt(p["EI"] / (p["rhoA"] * p["length"] ** 4))
    C = fe.stiffness_damping(K, 2.0 * p["damping"] / omega1)
    x = np.linspace(0.0, p["length"], pairs)
    ry, rx = np.zeros(n), np.zeros(n)
    ry[dofs[:, 1]] = 1.0
    rx[dofs[:, 0]] = 1.0
    mass_y, mass_x = M @ ry, M @ rx
    total = float(ry @ mass_y)
    load = SeparableLoad(-p["g"] * mass_y, _ones)
    contacts = []
    for i in range(pairs):
        normal, tangent = np.zeros(n), np.zeros(n)
        normal[dofs[i, 1]] = -1.0
        tangent[dofs[i, 0]] = 1.0
        contacts.append(Contact(normal=normal, tangent=tangent, gap=p["drop"],
                                friction=p["friction"], static_friction=p["static_friction"]))
    u0, v0 = np.zeros(n), np.zeros(n)
    # the rigid rotation of the linear model (v = x theta, not x tan theta): the frame starts
    # unstrained, so the landing, not the initial state, excites its bending modes
    u0[dofs[:, 1]] = x * p["tilt"]
    u0[dofs[:, 2]] = p["tilt"]
    v0[dofs[:, 0]] = p["speed"]
    return FrameLanding(Model(M, K, C, load=load), contacts, u0, v0, p["t_end"], dofs, mass_x,
                        mass_y, total, p["drop"], p)


def landing_outputs(scene: FrameLanding, t, u) -> dict:
    """``rebound`` and ``final_position`` (see the module) from a history.

    ``t`` (N,) times (s), ``u`` (N, n) displacements (m). The landing is the first time the
    centre of mass stops falling (its height falls monotonically in the free fall before, and
    the first sample after which it rises is where the floor has stopped it); ``rebound`` is the
    highest it gets from there on, above its height at rest on the floor. Read from the
    displacements alone, so every solver's history is measured the same way. Also
    ``landing_time`` (s; ``nan`` if it never lands) and the centre of mass's history ``com_x``,
    ``com_y`` (m).
    """
    t, u = np.asarray(t, float), np.asarray(u, float)
    com_x = u @ scene.mass_x / scene.total_mass
    com_y = u @ scene.mass_y / scene.total_mass
    rising = np.nonzero(np.diff(com_y) > 0)[0]
    rest = -scene.drop  # the centre of mass of the straight frame lying on the floor
    if rising.size:
        k = int(rising[0])
        rebound, landing_time = float(com_y[k:].max() - rest), float(t[k])
    else:
        rebound, landing_time = math.nan, math.nan
    return dict(rebound=rebound, final_position=float(com_x[-1]), landing_time=landing_time,
                com_x=com_x, com_y=com_y)


def energy_rise(scene: FrameLanding, u, v) -> float:
    """The largest rise of the mechanical energy (kinetic + strain + gravity's potential, J)
    over its running minimum, relative to the energy the run dissipates (initial minus
    smallest). The scene is passive (plastic impacts, friction, damping): a physical run has
    round-off here; a larger value means a step created energy.
    ``u``, ``v`` (N, n): displacements (m) and velocities (m/s)."""
    u, v = np.asarray(u, float), np.asarray(v, float)
    M, K = scene.model.M, scene.model.K
    e = (0.5 * np.einsum("ki,ij,kj->k", v, M, v) + 0.5 * np.einsum("ki,ij,kj->k", u, K, u)
         + scene.params["g"] * (u @ scene.mass_y))
    rise = e - np.minimum.accumulate(e)
    lost = e[0] - e.min()
    return float(rise.max() / lost) if lost > 0 else float(rise.max())


def run(scene: FrameLanding, dt: float, method: str = "constraint", **options) -> dict:
    """Integrate the scene with step ``dt`` (s); :func:`landing_outputs` plus the cost.

    Returns the outputs with ``us_per_step`` (the compiled loop only), ``wall_time`` (s),
    ``stats`` (the result's, whatever keys the method reports), ``energy_rise``
    (:func:`energy_rise`) and ``result``.
    """
    res = integrate(scene.model, scene.contacts, scene.u0, scene.v0, scene.t_end, dt,
                    method=method, **options)
    out = landing_outputs(scene, res.t, res.u)
    steps = max(int(res.stats.get("steps", res.t.size - 1)), 1)
    wall = float(res.stats.get("wall_time", math.nan))
    out.update(us_per_step=float(res.stats.get("us_per_step", 1e6 * wall / steps)),
               wall_time=wall, steps=steps, stats=dict(res.stats), result=res,
               energy_rise=energy_rise(scene, res.u, res.v))
    return out


def solver_counters(stats: dict) -> dict:
    """The contact-solver counters a method reports in ``stats`` (iterations, pivots, ...):
    every integer entry whose name says so, whatever the method calls them."""
    words = ("iteration", "pivot", "painleve", "impulse_level", "forced", "fallback")
    return {k: v for k, v in stats.items()
            if isinstance(v, (int, np.integer)) and any(w in k.lower() for w in words)}
