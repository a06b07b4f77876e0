"""The named test problems: small models that the tests, the verification chapter, the
work-precision study and the benchmarks all run, built here once.

``PROBLEMS[name](**params)`` returns a :class:`Setup` ``(model, contacts, u0, v0, t_end)``
(it unpacks as that 5-tuple) ready for :func:`vibrocontact.integrate`;
``EXACT[name](t, **params)``, where a closed form exists, returns the exact solution of the
same problem with the same parameters (and defaults). Unknown parameters are rejected, naming
the problem's parameters. Units are consistent and arbitrary unless said: mass, stiffness,
force, length, time (``m = k = 1`` gives an angular frequency of 1 rad per time unit).

=======================  =========================================================  =========
name                     problem                                                    exact
=======================  =========================================================  =========
``coulomb_oscillator``   ``x'' + x = -F sign(x')``, free decay from rest at ``x0``  ``x(t)``
``bar_on_wall``          free elastic bar (``L = EA = rhoA = 1``) hits a wall       duration,
                         end-on at ``speed`` (``u_0 >= 0``)                         rebound
``belt``                 mass-spring dragged by a belt: the stick-slip cycle        the cycle
``ramp_block``           block pushed by ``F = rate t`` against friction            ``x(t)``
``wedge``                point mass with coupled mass matrix falls into a           ``u(t)``
                         frictionless valley (plastic impacts, two walls)
``slope_block``          block launched up a frictional slope, held by static       ``x(t)``
                         friction
``frame_landing``        the multi-contact scene: a frame lands on ``pairs`` feet   none
=======================  =========================================================  =========
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from . import exact
from .fe import bar_model
from .model import Contact, Model, SeparableLoad


class Setup(NamedTuple):
    """What :func:`vibrocontact.integrate` needs besides the step: a model, its contact pairs,
    initial displacements and velocities (length ``n``), and the end time."""

    model: Model
    contacts: list
    u0: np.ndarray
    v0: np.ndarray
    t_end: float


#: Defaults of each problem (every parameter a problem takes is named here).
DEFAULTS = {
    # x0: start (at rest), f_over_k = F/k, periods of 2 pi; continuous: Contact keywords of
    # law (20)'s continuous part (friction_gamma, friction_curve) or None for plain Coulomb
    "coulomb_oscillator": dict(x0=1.0, f_over_k=0.1, periods=4.0, continuous=None),
    "bar_on_wall": dict(elements=20, speed=1.0, t_end=4.0),
    # kf_fn, ks_fn: kinetic and static friction forces; starts where a sticking phase begins
    "belt": dict(kf_fn=0.3, ks_fn=0.5, belt_speed=0.1, cycles=3),
    "ramp_block": dict(rate=1.0, kf_fn=0.5, ks_fn=None, mass=1.0, t_end=2.0),
    # walls at `angle` (rad) from the horizontal, edge at the origin; gravity g downwards
    "wedge": dict(angle=math.radians(60.0), M=((1.0, 0.3), (0.3, 0.8)), g=1.0, u0=(0.3, 1.0),
                  v0=(-0.5, 0.0), t_end=3.0),
    # tan(phi) = 0.45 < k_s = 0.6: held after it stops; launched up at v_up (m/s), g in m/s^2
    "slope_block": dict(phi=math.atan(0.45), kf=0.3, ks=0.6, v_up=1.0, g=9.81, t_end=0.6),
    "frame_landing": dict(pairs=16),
}


def parameters(name: str, params: dict) -> dict:
    """``DEFAULTS[name]`` updated by ``params``; a ``ValueError`` names an unknown one."""
    if name not in DEFAULTS:
        raise ValueError(f"unknown test problem {name!r}; the problems: {sorted(DEFAULTS)}")
    if name == "frame_landing":       # the scene's own keywords pass through
        return dict(DEFAULTS[name], **params)
    unknown = sorted(set(params) - set(DEFAULTS[name]))
    if unknown:
        raise ValueError(f"test problem {name!r} has no parameter {unknown[0]!r}; its "
                         f"parameters: {sorted(DEFAULTS[name])}")
    return dict(DEFAULTS[name], **params)


def _ones(t):
    return np.ones_like(t)


def coulomb_oscillator(**params) -> Setup:
    """One DOF, ``m = k = 1``, friction ``F_N k_f = f_over_k`` on a tangent row, no normal row;
    ``t_end = periods * 2 pi``."""
    p = parameters("coulomb_oscillator", params)
    pair = Contact(tangent=[1.0], friction=p["f_over_k"], normal_force=1.0,
                   **(p["continuous"] or {}))
    return Setup(Model([[1.0]], [[1.0]]), [pair], np.array([float(p["x0"])]), np.zeros(1),
                 p["periods"] * 2 * math.pi)


def coulomb_oscillator_exact(t, **params):
    """``x(t)`` of :func:`coulomb_oscillator` (plain Coulomb only)."""
    p = parameters("coulomb_oscillator", params)
    if p["continuous"]:
        raise ValueError("no closed form with a continuous part (20): continuous must be None")
    return exact.coulomb_oscillator_x(t, p["x0"], 1.0, p["f_over_k"])


def wall_row(n: int) -> np.ndarray:
    """The normal row of a wall at DOF 0: ``N u <= 0`` with ``N = -e_0`` (``u_0 >= 0``)."""
    row = np.zeros(n)
    row[0] = -1.0
    return row


def bar_on_wall(**params) -> Setup:
    """The bar of ``elements`` linear elements (``elements + 1`` DOFs), touching the wall at
    ``t = 0`` with every node moving at ``-speed``."""
    p = parameters("bar_on_wall", params)
    M, K = bar_model(int(p["elements"]))
    n = M.shape[0]
    return Setup(Model(M, K), [Contact(normal=wall_row(n), gap=0.0)], np.zeros(n),
                 np.full(n, -float(p["speed"])), p["t_end"])


def bar_on_wall_exact(t=None, **params):
    """The continuum's ``(contact_duration, rebound_speed)``: ``2 L/c`` and ``speed``."""
    p = parameters("bar_on_wall", params)
    return exact.bar_wall_impact(1.0, 1.0, p["speed"])


def belt(**params) -> Setup:
    """``m = k = 1`` on a belt at ``belt_speed``; starts at the beginning of a sticking phase;
    ``t_end`` covers ``cycles + 0.5`` periods of the limit cycle."""
    p = parameters("belt", params)
    ref = belt_exact(**params)
    pair = Contact(tangent=[1.0], friction=p["kf_fn"], static_friction=p["ks_fn"],
                   normal_force=1.0, surface_velocity=p["belt_speed"])
    return Setup(Model([[1.0]], [[1.0]]), [pair], np.array([ref["x_stick"]]),
                 np.array([float(p["belt_speed"])]),
                 (p["cycles"] + 0.5) * (ref["t_stick"] + ref["t_slip"]))


def belt_exact(t=None, **params):
    """The limit cycle of :func:`vibrocontact.exact.belt_stick_slip` (a dict)."""
    p = parameters("belt", params)
    return exact.belt_stick_slip(1.0, 1.0, p["kf_fn"], p["ks_fn"], p["belt_speed"])


def ramp_block(**params) -> Setup:
    """A block of ``mass`` (no spring) under ``F = rate t``, friction forces ``kf_fn`` (kinetic)
    and ``ks_fn`` (static; ``None``: the kinetic one)."""
    p = parameters("ramp_block", params)
    ks_fn = p["kf_fn"] if p["ks_fn"] is None else p["ks_fn"]
    model = Model([[p["mass"]]], [[0.0]], load=SeparableLoad([p["rate"]], lambda t: t))
    pair = Contact(tangent=[1.0], friction=p["kf_fn"], static_friction=ks_fn, normal_force=1.0)
    return Setup(model, [pair], np.zeros(1), np.zeros(1), p["t_end"])


def ramp_block_exact(t, **params):
    """``(x(t), breakaway time)`` of :func:`ramp_block`."""
    p = parameters("ramp_block", params)
    return exact.ramp_block(t, p["mass"], p["rate"], p["kf_fn"], p["ks_fn"])


def wedge_rows(angle: float) -> np.ndarray:
    """The two walls of a valley with its edge at the origin, each at ``angle`` (rad) from the
    horizontal: rows ``(sin a, -cos a)`` and ``(-sin a, -cos a)`` of ``N u <= 0``."""
    s, c = math.sin(angle), math.cos(angle)
    return np.array([[s, -c], [-s, -c]])


def _wedge_parts(p):
    M = np.array(p["M"], float)
    return M, wedge_rows(p["angle"]), -p["g"] * M @ np.array([0.0, 1.0])


def wedge(**params) -> Setup:
    """Point mass (DOFs ``x, y``, mass matrix ``M``, no stiffness) under gravity between the
    two frictionless walls of :func:`wedge_rows`."""
    p = parameters("wedge", params)
    M, N, force = _wedge_parts(p)
    model = Model(M, np.zeros((2, 2)), load=SeparableLoad(force, _ones))
    return Setup(model, [Contact(normal=N[i], gap=0.0) for i in range(2)],
                 np.array(p["u0"], float), np.array(p["v0"], float), p["t_end"])


def wedge_exact(t, **params):
    """:func:`vibrocontact.exact.wedge_particle` of :func:`wedge` on the times ``t``: a dict
    with ``u``, ``v``, ``events``, ``energy``."""
    p = parameters("wedge", params)
    M, N, force = _wedge_parts(p)
    return exact.wedge_particle(M, N, [0.0, 0.0], p["u0"], p["v0"], t, force=force)


def slope_direction(phi: float) -> np.ndarray:
    """Unit vector up a slope at angle ``phi`` (rad) from the horizontal."""
    return np.array([math.cos(phi), math.sin(phi)])


def slope_block(**params) -> Setup:
    """Unit point mass ``(x, y)`` on the plane through the origin at angle ``phi``: one
    frictional unilateral pair (normal into the slope, tangent up it), gravity ``g``."""
    p = parameters("slope_block", params)
    up = slope_direction(p["phi"])
    normal = np.array([up[1], -up[0]])  # into the slope: normal @ u <= 0
    model = Model(np.eye(2), np.zeros((2, 2)),
                  load=SeparableLoad(np.array([0.0, -p["g"]]), _ones))
    pair = Contact(normal=normal, tangent=up, friction=p["kf"], static_friction=p["ks"])
    return Setup(model, [pair], np.zeros(2), p["v_up"] * up, p["t_end"])


def slope_block_exact(t, **params):
    """``(x(t), info)`` of :func:`slope_block`: the distance up the slope and a dict with
    ``stop_time``, ``stop_distance``, ``held``."""
    p = parameters("slope_block", params)
    return exact.slope_block(t, p["v_up"], p["phi"], p["kf"], p["ks"], p["g"])


def frame_landing(**params) -> Setup:
    """The frame landing scene on ``pairs`` feet (other keywords go to
    :func:`vibrocontact.scenes.frame_landing.frame_landing`)."""
    from .scenes.frame_landing import frame_landing as scene

    p = parameters("frame_landing", params)
    s = scene(p.pop("pairs"), **p)
    return Setup(s.model, list(s.contacts), s.u0, s.v0, s.t_end)


PROBLEMS = {"coulomb_oscillator": coulomb_oscillator, "bar_on_wall": bar_on_wall, "belt": belt,
            "ramp_block": ramp_block, "wedge": wedge, "slope_block": slope_block,
            "frame_landing": frame_landing}
EXACT = {"coulomb_oscillator": coulomb_oscillator_exact, "bar_on_wall": bar_on_wall_exact,
         "belt": belt_exact, "ramp_block": ramp_block_exact, "wedge": wedge_exact,
         "slope_block": slope_block_exact}
