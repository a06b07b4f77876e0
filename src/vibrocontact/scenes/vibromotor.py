"""Scene B: free motion of an impact vibromotor (Barauskas 1992, section 2, eqs. 21-22, Figs. 5-7).

A rod transducer, clamped at its left end, touches with its right end (the tip, the contact
point) a rigid output link of mass ``m0`` that can move only along the contact surface. At
``t < 0`` the tip is compressed by a longitudinal force ``F_x`` and pressed onto the link by a
transverse force ``F_y``; the contact is closed and sticking. At ``t = 0`` ``F_x`` is removed
(``F_y`` stays), the rod vibrates and, through the normal and friction forces of the pair, pushes
the link one step; when the rod's vibration has died out the link stops.

Units and scaling. Everything is dimensionless: rod length ``L = 1``, rod mass ``m = 1``,
longitudinal stiffness ``k_l = EA/L = 1``, ``F_x = 1``. Results are given in the paper's scaling:
displacements over ``u_p`` (the absolute initial longitudinal displacement of the tip), impulses
over ``k_l u_p``, time over ``T`` (the period of the transducer's first free longitudinal
vibration, of the model in use), forces over ``F_x`` (``F_y~ = F_y/F_x``).

Geometry and signs (our reading of (21)-(22); see :func:`contact_rows`). ``x`` runs along the
rod from the clamp to the tip, ``y`` is the transverse direction (the frame elements' ``v``,
positive to the left of the axis, "up"). The contact plane through the tip is inclined at the
angle ``phi`` (counter-clockwise from ``x``). The rows (22) on the DOFs ``(u, v, theta)`` of the
tip and the link DOF ``u0`` are

    P_N = [0 ... 0,  sin phi, -cos phi, 0,  0]       (22)
    P_T = [0 ... 0, -cos phi, -sin phi, 0, -1]

With the admissible set ``P_N U <= d0`` of (2a), ``n = (sin phi, -cos phi)`` is the outward
normal of the admissible region: the link lies on the ``-y`` side of the tip (below it at
``phi = 0``), and a closed pair pushes the tip with ``-n F_N``, i.e. away from the link. The
force that presses the tip onto the link must therefore have a component along ``+n``; at
``phi = 0`` it is ``-y``. The paper's (21) prints ``+F_y`` in the ``v`` row; with (2a) and (22)
that force would pull the tip off the link (the static preload has ``F_N < 0`` for every
``|phi| < 82 deg`` at ``k_s/k_l = 0.01``), so we apply ``F_y`` towards the link: the load vector
is ``[0 ... -F_x(t), -F_y, 0, 0]``.
The tangent row measures ``u_T = t . (u, v)`` with ``t = (-cos phi, -sin phi)`` and its slip
``P_T U' = u_T' - u0'``: a sticking pair moves the link with the tip's tangential motion, so
``u0`` is measured along ``t`` too, pointing back towards the clamp at ``phi = 0``. When the
tip springs out (``u' > 0``) it drags the link *forward*, which is ``u0 < 0`` in (22)'s sign. We
keep (22) as printed and report ``u0`` and ``u_T`` with its sign; the link step of the paper's
motor is therefore negative here.
The friction force on the structure is ``+P_T F_T`` (package convention): ``-F_T`` along ``t`` on
the tip and ``-F_T`` on the link, equal and opposite along the surface, as they must be.

Defaults that the paper does not give (stated in the book, all adjustable): the contact angle
:data:`DEFAULT_PHI_DEG` (the smallest angle of :data:`IMPACT_ANGLES_DEG` at which the pair
opens and the tip strikes the link again, :func:`default_phi_deg`; at ``phi = 0`` the pair
never opens), ``k_s/k_l = 0.01``, Rayleigh damping with ratio 0.2 on the first longitudinal
and the first bending mode, :data:`DEFAULT_STEPS` steps over ``span =`` :data:`DEFAULT_SPAN`
periods (the coarsest converged resolution, :func:`default_steps`), contact gap ``d0 = 0``.
"""
from __future__ import annotations

import functools
import math
import time
import warnings
from dataclasses import dataclass, field

import numpy as np

from .. import fe
from ..contact_states import OPEN
from ..geometry import plane_rows
from ..integrate import ContactSolverError, Result, integrate
from ..model import Contact, Model, SeparableLoad
from ..result import ContactWarning

#: Rod length, mass, longitudinal stiffness and released force: the scaling units.
LENGTH, MASS, K_LONGITUDINAL, FORCE_X = 1.0, 1.0, 1.0, 1.0

#: Default model size: the paper's six frame elements. The book's "Model no more than the
#: scene needs" measures its error (:func:`model_size_study`, :func:`default_elements`).
DEFAULT_ELEMENTS = 6
#: Default contact angle [deg]: :func:`default_phi_deg` (a test checks that it gives this).
DEFAULT_PHI_DEG = -15.0
#: Default span of the run in periods ``T``: long enough for the link and the tip to be at
#: rest at the end on the default plane.
DEFAULT_SPAN = 20.0
#: Default number of steps over the span: :func:`default_steps` (checked by a test).
DEFAULT_STEPS = 4000
#: Relative tolerance of a converged time resolution on the link step.
RESOLUTION_TOLERANCE = 0.002
#: Relative tolerance on the link step of the smallest model the scene needs.
ELEMENT_TOLERANCE = 0.01
#: Candidate contact angles [deg] for the default, in the order they are tried.
IMPACT_ANGLES_DEG = (0.0, 5.0, -5.0, 10.0, -10.0, 15.0, -15.0, 20.0, -20.0, 25.0, -25.0)


def contact_rows(phi: float, n_dofs: int, tip_u: int, tip_v: int, link: int):
    """The contact rows (22) ``(P_N, P_T)`` of the tip/link pair, each of length ``n_dofs``.

    ``phi`` [rad] is the angle of the contact plane, counter-clockwise from the rod axis;
    ``tip_u``, ``tip_v`` the tip's longitudinal and transverse DOFs, ``link`` the link's DOF.
    ``P_N U <= d0`` is the admissible side (the link lies along ``+P_N`` from the tip);
    ``P_T U'`` is the slip velocity of the tip over the link, both measured along
    ``t = (-cos phi, -sin phi)``.
    """
    return plane_rows(n_dofs, (tip_u, tip_v), phi, link=link)


def transducer_matrices(elements: int, ks_over_kl: float):
    """Mass and stiffness of the transducer (no link, no damping) and its tip DOFs.

    ``elements = 0``: the paper's simplest model, a point mass ``m`` on a longitudinal spring
    ``k_l`` and a transverse spring ``k_s`` (DOFs ``u, v``). ``elements >= 1``: a clamped-free
    planar frame (bar + Euler-Bernoulli beam, DOFs ``u, v, theta`` per node) of total mass ``m``,
    with ``EA = k_l L`` and ``EI = k_s L^3/3`` (``k_s`` = static tip stiffness of the cantilever).
    Returns ``(M, K, tip_u, tip_v)``.
    """
    if int(elements) != elements or elements < 0:
        raise ValueError(f"elements must be an integer >= 0, got {elements!r}")
    if not ks_over_kl > 0:
        raise ValueError(f"ks_over_kl must be > 0, got {ks_over_kl!r}")
    k_s = ks_over_kl * K_LONGITUDINAL
    if elements == 0:
        return np.diag([MASS, MASS]), np.diag([K_LONGITUDINAL, k_s]), 0, 1
    M, K, dofs = fe.frame_model(int(elements), LENGTH, EA=K_LONGITUDINAL * LENGTH,
                                EI=k_s * LENGTH**3 / 3.0, rhoA=MASS / LENGTH)
    return M, K, int(dofs[-1][0]), int(dofs[-1][1])


def _first_modes(M, K, elements):
    """Angular frequencies of the first longitudinal and first bending mode [rad per unit time].

    A mode is longitudinal when most of its kinetic energy (M-norm) sits in the ``u`` DOFs.
    """
    omega, shapes = fe.natural_modes(M, K)
    is_u = np.zeros(M.shape[0], bool)
    is_u[0::3 if elements else 2] = True  # u DOFs of every node (node by node: u, v, theta)
    Mu = M[np.ix_(is_u, is_u)]
    axial_share = np.einsum("ji,jk,ki->i", shapes[is_u], Mu, shapes[is_u])
    return float(omega[axial_share > 0.5][0]), float(omega[axial_share <= 0.5][0])


def _damping_matrix(M, K, zeta, omega_l, omega_b):
    """Rayleigh damping with ratio ``zeta`` on the first longitudinal and first bending mode."""
    if zeta == 0:
        return np.zeros_like(M)
    if math.isclose(omega_l, omega_b, rel_tol=1e-6):
        return fe.stiffness_damping(K, 2 * zeta / omega_l)
    return fe.rayleigh_damping(M, K, (omega_l, zeta), (omega_b, zeta))


@functools.lru_cache(maxsize=16)
def _transducer(elements: int, ks_over_kl: float, damping: float):
    """``(M, K, C, tip_u, tip_v, omega_l, omega_b)`` of the transducer alone, kept for the
    last few parameter sets (read-only arrays): a slider of the load, the friction or the link
    leaves them as they are, and their assembly and modes are a fifth of a 500-step run."""
    M, K, tip_u, tip_v = transducer_matrices(elements, ks_over_kl)
    omega_l, omega_b = _first_modes(M, K, elements)
    C = _damping_matrix(M, K, damping, omega_l, omega_b)
    for a in (M, K, C):
        a.flags.writeable = False
    return M, K, C, tip_u, tip_v, omega_l, omega_b


@dataclass
class VibromotorSetup:
    """The assembled scene (eq. 21) before the run.

    ``model``: :class:`~vibrocontact.Model` with DOFs ``[transducer..., u0]`` and load ``F_y``
    (towards the link) only; ``contact``: the pair (22); ``u_static``: the preloaded state
    (:func:`static_preload`); ``normal_force0``: its ``F_N``; ``period``: ``T``; ``u_p``;
    ``preload``: the load vector under ``F_x`` and ``F_y``; ``press``: the ``F_y`` vector.
    """

    model: Model
    contact: Contact
    u_static: np.ndarray
    normal_force0: float
    period: float
    u_p: float
    press: np.ndarray
    preload: np.ndarray
    tip_u: int
    tip_v: int
    link: int
    omega_longitudinal: float
    omega_bending: float
    params: dict


def static_preload(K, normal, tangent, load, gap, link):
    """Static equilibrium under ``load`` with the pair closed and sticking (KKT system).

    Solves ``K U = load - normal F_N + tangent F_T``, ``normal @ U = gap`` and the datum
    ``U[link] = 0`` (the link is free: its equilibrium row ``0 = -F_T`` forces ``F_T = 0``, so no
    friction is needed to hold the preload). Returns ``(U, F_N, F_T)``. Raises ``ValueError`` if
    the preload does not press the tip onto the link (``F_N < 0``).
    """
    n = K.shape[0]
    A = np.zeros((n + 2, n + 2))
    A[:n, :n] = K
    A[:n, n] = normal           # contact force -normal F_N moved to the left
    A[:n, n + 1] = -tangent     # friction +tangent F_T moved to the left
    A[n, :n] = normal           # closed: normal @ U = gap
    A[n + 1, link] = 1.0        # datum of the free link
    sol = np.linalg.solve(A, np.concatenate([load, [gap, 0.0]]))
    U, F_N, F_T = sol[:n], float(sol[n]), float(sol[n + 1])
    if F_N < 0:
        raise ValueError(f"the preload does not press the tip onto the link (F_N = {F_N:.4g} < 0): "
                         "the contact would open; reduce |phi| or raise F_y")
    return U, F_N, F_T


def setup(elements: int = DEFAULT_ELEMENTS, fy_ratio: float = 0.075, kf: float = 0.5,
          phi: float = math.radians(DEFAULT_PHI_DEG), ks_over_kl: float = 0.01,
          mass_ratio: float = 1.0, damping: float = 0.2, gap: float = 0.0) -> VibromotorSetup:
    """Assemble eq. (21) with the pair (22) and the static preload; see :func:`vibromotor`."""
    for name, value in (("fy_ratio", fy_ratio), ("mass_ratio", mass_ratio)):
        if not value > 0:
            raise ValueError(f"{name} must be > 0, got {value!r}")
    if kf < 0 or damping < 0:
        raise ValueError(f"kf and damping must be >= 0, got kf={kf!r}, damping={damping!r}")
    if not abs(phi) < math.pi / 2:
        raise ValueError(f"phi must lie in (-pi/2, pi/2) rad, got {phi!r}")
    M_t, K_t, C_t, tip_u, tip_v, omega_l, omega_b = _transducer(elements, float(ks_over_kl),
                                                                 float(damping))
    n = M_t.shape[0] + 1
    link = n - 1

    def with_link(A, link_entry):  # eq. (21): diag(A, link_entry)
        out = np.zeros((n, n))
        out[:-1, :-1] = A
        out[-1, -1] = link_entry
        return out

    M, K, C = with_link(M_t, mass_ratio * MASS), with_link(K_t, 0.0), with_link(C_t, 0.0)
    normal, tangent = contact_rows(phi, n, tip_u, tip_v, link)
    press = np.zeros(n)
    press[tip_v] = -fy_ratio * FORCE_X     # towards the link (module docstring)
    preload = press.copy()
    preload[tip_u] = -FORCE_X              # compresses the rod, eq. (21)
    u_static, fn0, _ = static_preload(K, normal, tangent, preload, gap, link)
    model = Model(M, K, C, load=SeparableLoad(press, np.ones_like))
    contact = Contact(tangent=tangent, normal=normal, gap=gap, friction=kf)
    return VibromotorSetup(
        model=model, contact=contact, u_static=u_static, normal_force0=fn0,
        period=2 * math.pi / omega_l, u_p=abs(u_static[tip_u]), press=press, preload=preload,
        tip_u=tip_u, tip_v=tip_v, link=link, omega_longitudinal=omega_l, omega_bending=omega_b,
        params=dict(elements=int(elements), fy_ratio=fy_ratio, kf=kf, phi=phi,
                    ks_over_kl=ks_over_kl, mass_ratio=mass_ratio, damping=damping, gap=gap))


@dataclass
class VibromotorRun:
    """One free-motion run of the vibromotor, in the paper's scaling (see the module docstring).

    Attributes
    ----------
    setup : VibromotorSetup;  result : the integrator's :class:`~vibrocontact.Result`.
    t : ``t/T``.  u_normal, u_tangent : tip displacement along ``n`` and ``t`` over ``u_p``
        (``u_normal = (P_N U)/u_p <= d0/u_p``; ``u_tangent`` and ``u_link`` share the sign of (22)).
    u_link : link displacement ``u0/u_p``.  v_link : link velocity ``u0' T/u_p``.
    s_normal, s_tangent : impulses of the step ending at each time over ``k_l u_p``; ``s_tangent``
        is the friction impulse on the structure along ``+P_T`` (on the link it is ``-s_tangent``).
    first_stop : index of the link's first stop (its velocity returns to zero after it started
        moving), ``None`` if it never moved.  first_stop_time : ``t/T`` of it (interpolated).
    link_step : ``u0/u_p`` at the first stop (interpolated to zero link velocity).
    final_position : ``u0/u_p`` at the end.  psi_p : ``final_position - link_step`` (Fig. 7's
        drift after the first stop).  at_rest : the link and the tip are at rest at the end.
    wall_time : seconds for setup, preload and integration.
    """

    setup: VibromotorSetup
    result: Result
    t: np.ndarray
    u_normal: np.ndarray
    u_tangent: np.ndarray
    u_link: np.ndarray
    v_link: np.ndarray
    s_normal: np.ndarray
    s_tangent: np.ndarray
    first_stop: int | None
    first_stop_time: float
    link_step: float
    final_position: float
    psi_p: float
    at_rest: bool
    wall_time: float = 0.0
    stats: dict = field(default_factory=dict)


def link_first_stop(t, u_link, v_link, moving=1e-6):
    """First stop of the link: ``(index, time, position)`` where its velocity first returns to zero.

    The link "moves" once ``|v| > moving * max|v|``; it stops at the first later step where the
    velocity changes sign or falls back below that threshold. Time and position are linearly
    interpolated to ``v = 0`` inside the step. ``(None, nan, u_link[-1])`` if it never moved.
    """
    v = np.asarray(v_link)
    tol = moving * max(np.abs(v).max(), 1e-300)
    started = np.nonzero(np.abs(v) > tol)[0]
    if started.size == 0 or np.abs(v).max() == 0:
        return None, math.nan, float(u_link[-1])
    k0 = started[0]
    s0 = np.sign(v[k0])
    after = np.nonzero(s0 * v[k0:] <= tol)[0]
    if after.size == 0:
        return None, math.nan, float(u_link[-1])
    k = k0 + after[0]
    frac = float(np.clip((s0 * v[k - 1] - tol) / (s0 * (v[k - 1] - v[k])), 0.0, 1.0))
    return (int(k), float(t[k - 1] + frac * (t[k] - t[k - 1])),
            float(u_link[k - 1] + frac * (u_link[k] - u_link[k - 1])))


def vibromotor(elements: int = DEFAULT_ELEMENTS, fy_ratio: float = 0.075, kf: float = 0.5,
               phi: float = math.radians(DEFAULT_PHI_DEG), ks_over_kl: float = 0.01,
               mass_ratio: float = 1.0, damping: float = 0.2, steps: int = DEFAULT_STEPS,
               span: float = DEFAULT_SPAN, gap: float = 0.0,
               beta0: float = 0.5, rest_tolerance: float = 1e-2) -> VibromotorRun:
    """Free motion of the vibromotor (paper section 2, eqs. 21-22, Figs. 6-7).

    Parameters
    ----------
    elements : 0 for the mass on springs, else the number of frame elements of the rod.
    fy_ratio : ``F_y~ = F_y/F_x``, the pressing force (paper: 0.075).
    kf : Coulomb friction coefficient of the tip/link pair (paper: 0.5).
    phi : contact-plane angle [rad] (paper: not given; default :data:`DEFAULT_PHI_DEG`).
    ks_over_kl : ``k_s/k_l``, transverse over longitudinal tip stiffness (paper: "<< 1").
    mass_ratio : ``m0/m`` (paper: 1).
    damping : Rayleigh damping ratio of the first longitudinal and first bending mode of the
        transducer (paper: not given; default 0.2, so that the tip and the link are at rest,
        all speeds below 1 % of ``u_p/T``, within the run). The link is undamped, eq. (21).
    steps, span : the run is ``steps`` equal steps over ``span`` periods ``T`` (paper: "500
        integration points"; span not given; defaults :data:`DEFAULT_STEPS` over
        :data:`DEFAULT_SPAN` T, see :func:`default_steps`).
    gap : ``d0`` of (22) [length].
    beta0 : GN22 ``beta0 = 2 beta`` (``beta1 = 1/2``); default 0.5, the trapezoidal rule
        (Newmark's average acceleration, also ``integrate``'s default), which keeps
        ``E(t) <= E(0)`` in every run of this scene we checked (see :func:`run_checks` and
        :func:`integrator_map`).
        Larger values are unconditionally stable too, but at the default angle (where the
        pair opens and the tip strikes the link again) ``beta0 = 0.55``, ``0.6`` and ``1``
        end with a non-finite state: the known defect of GN22 with ``beta0 != beta1`` at
        impacts on a stiffly damped structure, which ``integrate`` warns of
        (:func:`vibrocontact.newmark.damper_travel`; the GN22 chapter).
        At ``phi = 0`` the pair never opens and they run.
    rest_tolerance : ``at_rest`` needs all velocities below ``rest_tolerance u_p/T`` at the end.
    """
    t0 = time.perf_counter()
    if int(steps) != steps or steps < 1:
        raise ValueError(f"steps must be a positive integer, got {steps!r}")
    if not span > 0:
        raise ValueError(f"span must be > 0 periods, got {span!r}")
    sc = setup(elements, fy_ratio, kf, phi, ks_over_kl, mass_ratio, damping, gap)
    T, u_p = sc.period, sc.u_p
    dt = span * T / int(steps)
    res = integrate(sc.model, [sc.contact], sc.u_static, np.zeros(sc.model.n), span * T, dt,
                    beta0=beta0)
    normal, tangent = sc.contact.normal, sc.contact.tangent
    tip_t = tangent.copy()
    tip_t[sc.link] = 0.0
    t = res.t / T
    u_link = res.u[:, sc.link] / u_p
    v_link = res.v[:, sc.link] * T / u_p
    k, t_stop, x_stop = link_first_stop(t, u_link, v_link)
    v_scale = u_p / T
    at_rest = bool(np.abs(res.v[-1]).max() <= rest_tolerance * v_scale)
    run = VibromotorRun(
        setup=sc, result=res, t=t, u_normal=res.u @ normal / u_p, u_tangent=res.u @ tip_t / u_p,
        u_link=u_link, v_link=v_link,
        s_normal=res.normal_impulse[:, 0] / (K_LONGITUDINAL * u_p),
        s_tangent=res.tangent_impulse[:, 0] / (K_LONGITUDINAL * u_p),
        first_stop=k, first_stop_time=t_stop, link_step=x_stop, final_position=float(u_link[-1]),
        psi_p=float(u_link[-1] - x_stop), at_rest=at_rest, stats=dict(res.stats))
    run.wall_time = time.perf_counter() - t0
    return run


def mechanical_energy(run: VibromotorRun) -> np.ndarray:
    """Total mechanical energy at each saved time [force x length, i.e. units of ``k_l u_p^2``].

    ``E = 1/2 U'^T M U' + 1/2 U^T K U - F_y . U``: kinetic energy of the rod and the link, the
    rod's elastic energy and the potential of the pressing force ``F_y``, which stays applied
    (the released ``F_x`` is no longer a load). The closed normal constraint does no work, and
    friction, plastic impacts and damping only take energy out, so ``E(t) <= E(0)`` exactly; at
    ``t = 0`` the system is at rest and ``E(0)`` is the preload's elastic energy minus ``F_y . U``.
    """
    res, sc = run.result, run.setup
    M, K = sc.model.M, sc.model.K
    kinetic = 0.5 * np.einsum("ij,jk,ik->i", res.v, M, res.v)
    elastic = 0.5 * np.einsum("ij,jk,ik->i", res.u, K, res.u)
    return kinetic + elastic - res.u @ sc.press


def run_checks(run: VibromotorRun) -> dict:
    """The physics checks of one run, each a number that should be (close to) zero.

    ``momentum_error``: ``max |m0 u0' - P_T[u0] sum S_T|`` (the link's momentum against the
    tangential impulse it received); ``penetration``: ``max(P_N U - d0)`` [length];
    ``energy_rise``: ``max(E - E(0))/E(0)`` with ``E`` of :func:`mechanical_energy` (must be
    ``<= 0``: nothing in the scene can add energy); ``open_fraction``: share of saved times with
    the pair open (not a check, a description).
    """
    res, sc = run.result, run.setup
    m0 = sc.model.M[sc.link, sc.link]
    received = sc.contact.tangent[sc.link] * np.cumsum(res.tangent_impulse[:, 0])
    energy = mechanical_energy(run)
    return dict(momentum_error=float(np.abs(m0 * res.v[:, sc.link] - received).max()),
                penetration=float((res.u @ sc.contact.normal - sc.contact.gap).max()),
                energy_rise=float((energy - energy[0]).max() / energy[0]),
                open_fraction=float(np.mean(res.state[:, 0] == OPEN)))


#: A run "holds" when its energy never rises above ``E(0)`` by more than this fraction.
ENERGY_TOLERANCE = 1e-9

#: ... and it never penetrates the link by more than this [length].
PENETRATION_TOLERANCE = 1e-9


def quiet_run(**kwargs):
    """:func:`vibromotor` with its :class:`~vibrocontact.ContactWarning` caught, not printed.

    Returns ``(run, messages)``: the run and the texts of the ContactWarnings it raised (the
    integrator warns once per run in which it had to hold the closed pairs stuck at some steps,
    ``run.stats["forced_stick_steps"]`` of them). For helpers that record those counts, so that
    a notebook shows them as numbers instead of stray warning text.
    """
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", ContactWarning)
        run = vibromotor(**kwargs)
    contact = [str(w.message) for w in caught if issubclass(w.category, ContactWarning)]
    for w in caught:       # anything else is not ours to hide
        if not issubclass(w.category, ContactWarning):
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    return run, contact


def integrator_map(phis_deg, elements, steps=500, progress: bool | None = None,
                   **scene) -> dict:
    """Try the scene for every contact angle [deg] and model size; what does the integrator do?

    Returns ``(len(phis_deg), len(elements))`` arrays

    - ``status``: ``"ok"`` (ran, no penetration beyond :data:`PENETRATION_TOLERANCE`, energy
      never above ``E(0)`` by more than :data:`ENERGY_TOLERANCE`, no forced stick),
      ``"forced"`` (as ``"ok"``, but at ``forced`` steps no pair state satisfied Coulomb's law
      and the integrator held the closed pairs stuck, with a ContactWarning), ``"energy"``
      (energy rose above ``E(0)``), ``"penetrates"``, or ``"fails"``
      (:class:`~vibrocontact.ContactSolverError`);
    - ``forced``: ``run.stats["forced_stick_steps"]`` (``-1`` where it fails);
    - ``warned``: number of ContactWarnings the run raised (caught here, not printed);
    - ``link_step``, ``energy_rise``, ``penetration``, ``momentum_error`` (``nan`` where it fails);

    and ``messages`` (``(phi, elements)`` -> the integrator's error or warning text) and the
    inputs ``phis_deg``, ``elements``, ``steps``.
    """
    phis, sizes = np.asarray(phis_deg, float), np.asarray(elements, int)
    shape = (phis.size, sizes.size)
    status = np.full(shape, "fails", dtype=object)
    forced = np.full(shape, -1, dtype=int)
    warned = np.zeros(shape, dtype=int)
    values = {key: np.full(shape, np.nan) for key in
              ("link_step", "energy_rise", "penetration", "momentum_error")}
    messages = {}
    from ..sweep import sweep

    points = [dict(scene, elements=int(n), phi=math.radians(float(phi)), steps=int(steps))
              for phi in phis for n in sizes]
    results = sweep(link_point, points, progress=progress,
                    desc=f"vibromotor map, {int(steps)} steps").values
    for k, point in enumerate(results):
        i, j = divmod(k, sizes.size)
        key = (float(phis[i]), int(sizes[j]))
        if point["failed"]:
            messages[key] = point["message"]
            continue
        values["link_step"][i, j] = point["link_step"]
        for name in ("energy_rise", "penetration", "momentum_error"):
            values[name][i, j] = point[name]
        forced[i, j] = point["forced_stick_steps"]
        warned[i, j] = point["contact_warnings"]
        if point["message"]:
            messages[key] = point["message"]
        if point["energy_rise"] > ENERGY_TOLERANCE:
            status[i, j] = "energy"
        elif point["penetration"] > PENETRATION_TOLERANCE:
            status[i, j] = "penetrates"
        else:
            status[i, j] = "forced" if forced[i, j] > 0 else "ok"
    return dict(status=status, forced=forced, warned=warned, messages=messages,
                phis_deg=phis, elements=sizes, steps=int(steps), **values)


def map_cell(status, forced):
    """Short text of one :func:`integrator_map` entry: ``ok``, ``stick xN`` (N forced-stick
    steps), ``energy``, ``penetrates`` or ``fails``."""
    return f"stick x{forced}" if status == "forced" else status


def step_characteristics(fy_ratios, **scene) -> dict:
    """Fig. 7: link step and ``psi_p`` against ``F_y~`` (other scene parameters as keywords).

    Returns arrays ``fy_ratio``, ``link_step``, ``psi_p``, ``final_position``,
    ``first_stop_time``, ``at_rest``, ``forced_stick_steps`` (the integrator's count per run,
    its ContactWarning caught: see :func:`quiet_run`), and ``failures`` (``F_y~`` -> the
    integrator's message for runs that raised :class:`~vibrocontact.ContactSolverError`; their
    entries are ``nan``, their forced count ``-1``).
    """
    fy = np.asarray(fy_ratios, float)
    out = {key: np.full(fy.size, np.nan) for key in
           ("link_step", "psi_p", "final_position", "first_stop_time")}
    out["at_rest"] = np.zeros(fy.size, bool)
    out["forced_stick_steps"] = np.full(fy.size, -1, dtype=int)
    failures = {}
    for i, f in enumerate(fy):
        try:
            run, _ = quiet_run(fy_ratio=float(f), **scene)
        except ContactSolverError as err:
            failures[float(f)] = str(err)
            continue
        for key in ("link_step", "psi_p", "final_position", "first_stop_time", "at_rest"):
            out[key][i] = getattr(run, key)
        out["forced_stick_steps"][i] = run.stats.get("forced_stick_steps", 0)
    return dict(fy_ratio=fy, failures=failures, **out)


def extrapolate(sizes, values):
    """Limit and order of ``x(n) = x_inf + c n^-p`` through the last three ``(n, x)`` points.

    Solves ``(x1 - x2)/(x2 - x3) = (n1^-p - n2^-p)/(n2^-p - n3^-p)`` for ``p`` by bisection on
    ``p in [0.25, 8]`` and returns ``(x_inf, p)``.
    """
    (n1, n2, n3), (x1, x2, x3) = np.asarray(sizes[-3:], float), np.asarray(values[-3:], float)
    ratio = (x1 - x2) / (x2 - x3)

    def mismatch(p):
        return (n1**-p - n2**-p) / (n2**-p - n3**-p) - ratio

    lo, hi = 0.25, 8.0
    if mismatch(lo) * mismatch(hi) > 0:
        raise ValueError(f"the last three values {values[-3:]} do not converge like n^-p")
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if mismatch(lo) * mismatch(mid) > 0 else (lo, mid)
    p = 0.5 * (lo + hi)
    return float(x3 - (x2 - x3) * n3**-p / (n2**-p - n3**-p)), float(p)


def model_size_study(elements=(0, 1, 2, 3, 4, 5, 6, 7, 8, 10, 12, 16), steps=2 * DEFAULT_STEPS,
                     tolerance=ELEMENT_TOLERANCE, cost_steps=DEFAULT_STEPS,
                     reference_elements=(24, 32), **scene) -> dict:
    """Link step against the number of elements ("model no more than the scene needs").

    Each model runs with ``steps`` steps (fine enough that the time error is far below
    ``tolerance``). The converged link step is that of the finest model of
    ``reference_elements`` (a fine-mesh reference; ``reference_spread`` is the relative
    distance of the other reference models from it); ``order`` is the order of
    ``x(n) = x_inf + c n^-p`` through the three largest models (:func:`extrapolate`; nan
    where they do not converge like that). ``cost`` is the wall time [s] of one run with
    ``cost_steps`` steps, the median of three; ``nan`` where that run fails, with the
    integrator's message in ``failures[elements]``. Returns a dict with arrays ``elements``,
    ``link_step``, ``relative_error``, ``cost``, ``forced_stick_steps`` (of the ``steps`` run)
    and ``cost_forced_stick_steps`` (of the ``cost_steps`` run; ContactWarnings caught, see
    :func:`quiet_run`), and ``converged``, ``order``, ``reference_spread``, ``tolerance`` and
    ``smallest`` (the fewest elements, >= 1, from which every larger model is within
    ``tolerance`` of ``converged``: the monotone envelope of the error curve).
    """
    sizes = np.array(elements, int)
    refs = np.array(reference_elements, int)
    fine = [quiet_run(elements=int(n), steps=steps, **scene)[0] for n in sizes]
    steps_ = np.array([run.link_step for run in fine])
    ref_steps = np.array([quiet_run(elements=int(n), steps=steps, **scene)[0].link_step
                          for n in refs])
    frames = sizes >= 1
    converged = float(ref_steps[-1])
    spread = float(np.max(np.abs(ref_steps / converged - 1)))
    all_sizes = np.concatenate([sizes[frames], refs])
    all_steps = np.concatenate([steps_[frames], ref_steps])
    try:
        order = extrapolate(all_sizes, all_steps)[1]
        if not 0.26 < order < 7.9:     # at a bound of the search: no power law fits
            order = math.nan
    except ValueError:
        order = math.nan
    cost, cost_forced, failures = [], [], {}
    for n in sizes:
        times, forced = [], -1
        for _ in range(3):
            t0 = time.perf_counter()
            try:
                run, _ = quiet_run(elements=int(n), steps=cost_steps, **scene)
            except ContactSolverError as err:  # reported, not hidden: see `failures`
                failures[int(n)] = str(err)
                times = [math.nan]
                break
            times.append(time.perf_counter() - t0)
            forced = run.stats.get("forced_stick_steps", 0)
        cost.append(float(np.median(times)))
        cost_forced.append(forced)
    rel = np.abs(steps_ - converged) / abs(converged)
    envelope = np.maximum.accumulate(np.where(frames, rel, 0.0)[::-1])[::-1]
    within = np.nonzero(frames & (envelope < tolerance))[0]
    return dict(elements=sizes, link_step=steps_, relative_error=rel, cost=np.array(cost),
                forced_stick_steps=np.array([r.stats.get("forced_stick_steps", 0) for r in fine]),
                cost_forced_stick_steps=np.array(cost_forced),
                converged=converged, order=order, failures=failures, tolerance=tolerance,
                reference_elements=refs, reference_link_step=ref_steps,
                reference_spread=spread,
                smallest=int(sizes[within[0]]) if within.size else None)


# ------------------------------------------------------------------ the default angle and step


def _first_impact(run: VibromotorRun):
    """``(opened, t_close, impulse)``: whether the pair is open at some saved time, the time
    ``t/T`` of its first re-closing and the normal impulse ``S_N/(k_l u_p)`` of that step."""
    state = run.result.state[:, 0]
    closing = np.nonzero((state[:-1] == OPEN) & (state[1:] != OPEN))[0] + 1
    if closing.size == 0:
        return bool(np.any(state == 0)), math.nan, math.nan
    k = int(closing[0])
    return True, float(run.t[k]), float(run.s_normal[k])


def impact_check(phi_deg: float, elements: int = DEFAULT_ELEMENTS, steps: int = 4000,
                 span: float = DEFAULT_SPAN, **scene) -> dict:
    """Does the pair open, and does the tip strike the link when it closes again?

    Runs the scene at ``steps``, ``2 steps`` and ``4 steps`` over ``span`` periods. An impact
    is a finite normal impulse in the step of the first re-closing: it does not shrink with
    the step (``impulse_ratio``, finest over middle, within ``[0.8, 1.25]``) and it is at least
    three times the impulse a smooth normal force gives in one step (``smooth_impulse``, the
    median ``S_N`` of the closed steps of the finest run); a pair that only grazes open and
    closes again passes neither. Returns floats ``phi_deg``, ``t_close`` (``t/T`` of the first
    re-closing, finest run), ``impulse`` (list, per resolution), ``impulse_ratio``,
    ``smooth_impulse``, ``open_time`` (``t/T`` spent open, finest run) and ints ``opens``
    (1 if the pair opened in every run) and ``impacts``.
    """
    found = []
    for n in (int(steps), 2 * int(steps), 4 * int(steps)):
        run, _ = quiet_run(elements=elements, phi=math.radians(phi_deg), steps=n, span=span,
                           **scene)
        found.append((_first_impact(run), run))
    opens = all(f[0][0] for f in found)
    impulses = [f[0][2] for f in found]
    finest = found[-1][1]
    state = finest.result.state[:, 0]
    smooth = float(np.median(finest.s_normal[state != OPEN]))
    ratio = impulses[2] / impulses[1] if opens and impulses[1] > 0 else math.nan
    impacts = bool(opens and 0.8 <= ratio <= 1.25 and impulses[2] >= 3 * smooth)
    return dict(phi_deg=float(phi_deg), t_close=found[-1][0][1], impulse=impulses,
                impulse_ratio=float(ratio), smooth_impulse=smooth,
                open_time=float(np.mean(state == 0) * finest.t[-1]), opens=int(opens),
                impacts=int(impacts))


def default_phi_deg(angles=IMPACT_ANGLES_DEG, **check) -> tuple[float, list]:
    """The default contact angle: the first of ``angles`` (smallest ``|phi|`` first) at which
    :func:`impact_check` finds an opening and an impact. Returns ``(phi_deg, checks)`` with
    the checks of every angle tried. Raises ``ValueError`` if none of them impacts."""
    checks = []
    for phi in angles:
        checks.append(impact_check(float(phi), **check))
        if checks[-1]["impacts"]:
            return float(phi), checks
    raise ValueError(f"the pair does not open and impact at any of {list(angles)} deg")


#: Step counts (over :data:`DEFAULT_SPAN`) of the time-step convergence table.
STEPS_LADDER = (500, 1000, 2000, 4000, 8000, 16000, 32000)


def link_point(**scene) -> dict:
    """One :func:`quiet_run` reduced to plain numbers (for :func:`vibrocontact.sweep.sweep`):
    floats ``link_step``, ``psi_p``, ``final_position``, ``first_stop_time``, the
    :func:`run_checks` numbers, ``wall_time`` [s]; ints ``at_rest``, ``forced_stick_steps``,
    ``contact_warnings``, ``failed`` (1: :class:`~vibrocontact.ContactSolverError`, the floats
    nan); ``message``: the integrator's error or first warning text ("" if none)."""
    try:
        run, texts = quiet_run(**scene)
    except ContactSolverError as err:    # a gap in a map, with the integrator's message
        nan = math.nan
        return dict(link_step=nan, psi_p=nan, final_position=nan, first_stop_time=nan,
                    wall_time=nan, at_rest=0, forced_stick_steps=-1, contact_warnings=0,
                    momentum_error=nan, penetration=nan, energy_rise=nan, open_fraction=nan,
                    failed=1, message=str(err))
    checks = run_checks(run)
    return dict(link_step=float(run.link_step), psi_p=float(run.psi_p),
                final_position=float(run.final_position),
                first_stop_time=float(run.first_stop_time), wall_time=float(run.wall_time),
                at_rest=int(run.at_rest),
                forced_stick_steps=int(run.stats.get("forced_stick_steps", 0)),
                contact_warnings=len(texts), failed=0, message=texts[0] if texts else "",
                **{k: float(v) for k, v in checks.items()})


def steps_convergence(ladder=STEPS_LADDER, span: float = DEFAULT_SPAN,
                      tolerance: float = RESOLUTION_TOLERANCE, progress: bool | None = None,
                      **scene) -> dict:
    """Link step (and ``psi_p``) against the number of steps over ``span`` periods.

    Cached through :func:`vibrocontact.sweep.sweep` (:func:`link_point`). The finest rung is
    the converged value; ``error`` the relative distance from it,
    ``order`` the observed orders of the ratio-2 ladder, ``converged`` the coarsest rung
    from which the error stays within ``tolerance``. Returns a dict with ``steps``,
    ``link_step``, ``psi_p``, ``error``, ``order``, ``converged`` (0 if none), ``forced``
    (forced-stick steps per run), ``energy_rise`` (per run), ``tolerance``, ``span``.
    """
    from ..sweep import sweep
    from .ukp import coarsest_converged, observed_orders

    points = [dict(scene, steps=int(n), span=float(span)) for n in ladder]
    runs = sweep(link_point, points, progress=progress,
                 desc="vibromotor time-step convergence").values
    x = np.array([r["link_step"] for r in runs])
    err = np.abs(x - x[-1]) / abs(x[-1])
    i = coarsest_converged(err[:-1], tolerance)
    return dict(steps=np.asarray(ladder), link_step=x, psi_p=np.array([r["psi_p"] for r in runs]),
                error=err, order=observed_orders(ladder, x),
                converged=int(ladder[i]) if i is not None else 0,
                forced=np.array([r["forced_stick_steps"] for r in runs]),
                energy_rise=np.array([r["energy_rise"] for r in runs]),
                tolerance=tolerance, span=span)


def default_steps(study: dict | None = None) -> int:
    """The default step count: ``converged`` of :func:`steps_convergence` at the defaults."""
    study = steps_convergence() if study is None else study
    if not study["converged"]:
        raise ValueError("the link step is not converged within the ladder; extend it")
    return study["converged"]
