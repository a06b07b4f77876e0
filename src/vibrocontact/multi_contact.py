"""The multi-contact verification cases and their plots (the verification chapter's section on
several interacting pairs).

Each ``*_case(dt, ...)`` builds its model, integrates it and returns a dict with the computed
value(s), the exact or reference value(s) and a scalar ``error``, like
:mod:`vibrocontact.verification`:

* :func:`wedge_case`: a body with a full mass matrix sliding under gravity down one wall of a
  steep frictionless wedge into its edge, where the plastic impact on both walls stops it
  (exact: :func:`vibrocontact.exact.wedge_particle`);
* :func:`slope_case`: a block launched up a slope, stopped by kinetic friction and held there
  by static friction (exact: :func:`vibrocontact.exact.slope_block`);
* :func:`frame_case`: the frame landing flat on a floor
  (:mod:`vibrocontact.scenes.frame_landing`), ours or Siconos', against a fine-dt reference.

:func:`convergence_plot` draws error against dt with the fitted orders.
"""
from __future__ import annotations

import math

import numpy as np

from . import exact
from .integrate import integrate
from .model import Contact, Model, SeparableLoad
from .plotting import convergence_axes
from .scenes import frame_landing as fl
from .verification import observed_order

#: the wedge: walls at 60 degrees from the horizontal (a steep valley), a mass matrix with
#: coupling, gravity 1, starting 1 above the edge and 0.3 to the right, moving left at 0.5
WEDGE = dict(angle=math.radians(60.0), M=((1.0, 0.3), (0.3, 0.8)), g=1.0, u0=(0.3, 1.0),
             v0=(-0.5, 0.0), t_end=3.0)
#: the slope: tan(phi) = 0.45 < k_s = 0.6, k_f = 0.3, launched up at 1 m/s, g = 9.81 m/s^2
SLOPE = dict(phi=math.atan(0.45), kf=0.3, ks=0.6, v_up=1.0, g=9.81, t_end=0.6)


def _ones(t):
    return np.ones_like(t)


def wedge_rows(angle: float) -> np.ndarray:
    """The two walls of a valley with its edge at the origin, each at ``angle`` (rad) from the
    horizontal: rows ``(sin a, -cos a)`` and ``(-sin a, -cos a)`` of ``N u <= 0``."""
    s, c = math.sin(angle), math.cos(angle)
    return np.array([[s, -c], [-s, -c]])


def wedge_case(dt: float, method: str = "constraint", **params) -> dict:
    """The wedge of :data:`WEDGE` (overridable by keyword). ``error``: the largest distance
    between the computed and the exact positions on the grid, over the run."""
    p = dict(WEDGE, **params)
    M = np.array(p["M"], float)
    N = wedge_rows(p["angle"])
    force = -p["g"] * M @ np.array([0.0, 1.0])
    model = Model(M, np.zeros((2, 2)), load=SeparableLoad(force, _ones))
    pairs = [Contact(normal=N[i], gap=0.0) for i in range(2)]
    res = integrate(model, pairs, p["u0"], p["v0"], p["t_end"], dt, method=method)
    ref = exact.wedge_particle(M, N, [0.0, 0.0], p["u0"], p["v0"], res.t, force=force)
    err = float(np.abs(res.u - ref["u"]).max())
    return dict(result=res, exact=ref, error=err, final=res.u[-1].copy(),
                exact_final=ref["u"][-1].copy(), edge_time=ref["events"][-1][0])


def slope_case(dt: float, method: str = "constraint", **params) -> dict:
    """The block of :data:`SLOPE` on a slope (a point mass (x, y), unit mass, a frictional
    unilateral pair on the plane through the origin at angle ``phi``). ``error``: the largest
    distance along the slope from the exact motion over the run, relative to the stop
    distance; also the final distance."""
    p = dict(SLOPE, **params)
    s, c = math.sin(p["phi"]), math.cos(p["phi"])
    up = np.array([c, s])  # along the slope, upwards
    normal = np.array([s, -c])  # into the slope: normal @ u <= 0
    model = Model(np.eye(2), np.zeros((2, 2)),
                  load=SeparableLoad(np.array([0.0, -p["g"]]), _ones))
    pair = Contact(normal=normal, tangent=up, friction=p["kf"], static_friction=p["ks"])
    res = integrate(model, [pair], [0.0, 0.0], p["v_up"] * up, p["t_end"], dt, method=method)
    x = res.u @ up
    x_ex, info = exact.slope_block(res.t, p["v_up"], p["phi"], p["kf"], p["ks"], p["g"])
    scale = info["stop_distance"]
    return dict(result=res, x=x, exact_x=x_ex, info=info, final=float(x[-1]),
                exact_final=float(x_ex[-1]), error=float(np.abs(x - x_ex).max() / scale))


def frame_case(pairs: int, dt: float, reference: dict | None = None, method: str = "constraint",
               **scene_params) -> dict:
    """The frame landing (``pairs`` nodes) with step ``dt``: its outputs and cost; with a
    ``reference`` (the outputs of a finer run) also ``error``: the larger of the relative
    errors of the rebound and of the final position."""
    scene = fl.frame_landing(pairs, **scene_params)
    out = fl.run(scene, dt, method=method)
    if reference is not None:
        out["error"] = frame_error(out, reference)
    return out


def frame_error(out: dict, reference: dict) -> float:
    """``max(|rebound - ref| / ref, |final - ref| / |ref|)`` of two frame-landing outputs."""
    e_r = abs(out["rebound"] - reference["rebound"]) / abs(reference["rebound"])
    e_x = abs(out["final_position"] - reference["final_position"]) / abs(
        reference["final_position"])
    return float(max(e_r, e_x))


def siconos_frame(pairs: int, dt: float, repeat: int = 1, **scene_params) -> dict | None:
    """Siconos' Moreau-Jean on the same frame landing (``siconos_peer.py --case frame``): the
    outputs read by :func:`frame_landing.landing_outputs`, ``us_per_step`` and the peer's JSON
    (``raw``); ``None`` when Siconos is not available."""
    from .work_precision import siconos_run
    extra = {"pairs": int(pairs)}
    names = {"rhoA": "rho_a"}
    for k, v in scene_params.items():
        if k not in fl.DEFAULTS and k != "friction":
            raise ValueError(f"siconos_frame: unknown scene parameter {k!r}")
        if k != "t_end":
            extra[names.get(k, k)] = v
    raw = siconos_run("frame", dt, t_end=scene_params.get("t_end", fl.DEFAULTS["t_end"]),
                      repeat=repeat, **extra)
    if not raw or not raw.get("available"):
        return None
    o = raw["outputs"]
    scene = fl.frame_landing(pairs, **scene_params)
    # the peer's centre-of-mass history, read with the scene's own rule
    com_y = np.asarray(o["com_y"])
    rising = np.nonzero(np.diff(com_y) > 0)[0]
    rebound = float(com_y[rising[0]:].max() + scene.drop) if rising.size else math.nan
    return dict(rebound=rebound, final_position=float(o["com_x"][-1]),
                us_per_step=1e6 * raw["time_per_step_s"], steps=raw["steps"], raw=raw,
                t=np.asarray(o["t"]), com_x=np.asarray(o["com_x"]), com_y=com_y)


def convergence_plot(ax, studies: dict, reference_order: int | None = 2):
    """Draw each study ``name -> (dts, errors)`` on ``ax`` (log-log) with its fitted order;
    returns ``{name: order}``. Zero errors (exact to round-off) are drawn at 1e-16."""
    from matplotlib.ticker import NullFormatter
    orders = {}
    for name, (dts, errs) in studies.items():
        dts, errs = np.asarray(dts, float), np.asarray(errs, float)
        order = observed_order(dts, errs) if np.all(errs > 1e-13) else math.nan
        orders[name] = order
        convergence_axes(ax, dts, np.maximum(errs, 1e-16), label=name,
                         order=None if math.isnan(order) else order, reference_order=None)
    if reference_order is not None and studies:
        # the reference slope through the largest error drawn, over the longest dt range
        dts = max((np.asarray(d, float) for d, _ in studies.values()), key=np.ptp)
        top = max(float(np.max(e)) for _, e in studies.values())
        ref = max(top, 1e-12) * (dts / dts.max()) ** reference_order
        ax.loglog(dts, ref, "k:", lw=1, label=f"slope {reference_order}")
        ax.legend()
    ax.xaxis.set_minor_formatter(NullFormatter())  # the major labels are enough
    return orders
