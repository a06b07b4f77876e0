"""Schematics of the contact pair, its geometry and the paper's two machines (matplotlib).

Every function draws into ``ax`` (a new figure if ``None``) and returns the axes. The drawings
are made from the same objects the simulations use: the contact rows come from
:mod:`vibrocontact.geometry`, the UKP's dimensions, coil and currents from
:func:`vibrocontact.transducer.example_ferrite_ukp`, and the vibromotor's rows from
:func:`vibrocontact.scenes.vibromotor.contact_rows`, so a change of convention there shows here.

Sign conventions drawn (see those modules): a contact normal ``n`` points from body i into
body j (the admissible side is ``P_N U <= d0``); the pair pushes i with ``-n F_N`` and j with
``+n F_N``; the tangent ``tau`` is ``n`` turned by +90 degrees.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from . import geometry, transducer

_ARROW = dict(arrowstyle="-|>", lw=1.6, mutation_scale=14)


def _axes(ax, size):
    if ax is None:
        import matplotlib.pyplot as plt
        _, ax = plt.subplots(figsize=size)
    ax.set_aspect("equal")
    ax.set_axis_off()
    return ax


def _arrow(ax, start, vector, colour, label=None, offset=(0.0, 0.0), **text):
    start = np.asarray(start, float)
    end = start + np.asarray(vector, float)
    ax.annotate("", xy=end, xytext=start, arrowprops=dict(_ARROW, color=colour))
    if label:
        ax.text(end[0] + offset[0], end[1] + offset[1], label, color=colour,
                ha=text.pop("ha", "center"), va=text.pop("va", "center"), **text)


def contact_pair(ax=None, gap=0.8, normal_deg=-90.0):
    """The contact pair of the paper's eq. (1): points i and j of two bodies, the unit normal
    ``n0``, the tangent ``tau0``, the gap ``d0`` and the forces a closed pair puts on each body.

    ``gap`` [drawing units, > 0] is the initial separation ``d0`` of the two points along
    ``n0``; ``normal_deg`` the direction of ``n0`` (degrees, counter-clockwise from ``x``).
    The rows printed in the figure are those :func:`vibrocontact.geometry.relative_rows`
    returns for the DOF order ``(u_i, v_i, u_j, v_j)``; the force arrows follow the package's
    signs: ``-P_N^T F_N`` (pushes i away from j for ``F_N > 0``) and ``+P_T^T F_T``.
    """
    if not gap > 0:
        raise ValueError(f"gap must be > 0 (drawing units), got {gap!r}")
    from matplotlib.patches import Ellipse

    ax = _axes(ax, (7.2, 4.2))
    theta = math.radians(normal_deg)
    n0 = np.array([math.cos(theta), math.sin(theta)])
    normal_row, tangent_row = geometry.relative_rows(4, (0, 1), (2, 3), n0)
    tau = -tangent_row[:2]                       # tangent_row @ U' = tau . (u_j' - u_i')
    point_i = np.zeros(2)
    point_j = point_i + gap * n0
    radius = 0.8
    bodies = ((point_i - radius * n0, "body i", "#cfe0f3"),
              (point_j + radius * n0, "body j", "#f3dccf"))
    for centre, name, colour in bodies:
        ax.add_patch(Ellipse(centre, 3.0 * radius, 2 * radius, angle=normal_deg + 90,
                             fc=colour, ec="k", lw=1.2))
        ax.text(*(centre - 0.7 * radius * tau), name, ha="center", va="center",
                fontsize=11)
    ax.plot(*np.c_[point_i, point_j], "o", color="k", ms=5)
    ax.text(*(point_i - 0.2 * n0 - 0.15 * tau), "$i$", fontsize=12, ha="center",
            va="center")
    ax.text(*(point_j + 0.2 * n0 - 0.15 * tau), "$j$", fontsize=12, ha="center",
            va="center")
    side = -0.45 * tau                           # the gap d0 along n0, beside the points
    ax.annotate("", xy=point_j + side, xytext=point_i + side,
                arrowprops=dict(arrowstyle="<->", lw=1, color="0.3"))
    ax.text(*(point_i + 0.5 * gap * n0 + 1.5 * side), r"$d_0$", ha="center", va="center",
            fontsize=12, color="0.3")
    _arrow(ax, point_i, 0.5 * n0, "tab:blue", r"$\mathbf{n}_0$", 0.2 * tau, fontsize=12)
    _arrow(ax, point_i, 0.7 * tau, "tab:blue", r"$\boldsymbol{\tau}_0$", 0.2 * tau,
           fontsize=12)
    # a closed pair pushes i along -n0 and j along +n0 with F_N; friction +P_T^T F_T is
    # -tau0 F_T on i and +tau0 F_T on j
    far_i, far_j = point_i - 2 * radius * n0, point_j + 2 * radius * n0
    _arrow(ax, far_i, -0.6 * n0, "tab:red", r"$F_N$", -0.2 * n0, fontsize=12)
    _arrow(ax, far_j, 0.6 * n0, "tab:red", r"$F_N$", 0.2 * n0, fontsize=12)
    for far, sign in ((far_i, -1.0), (far_j, 1.0)):
        tail = far - sign * 1.1 * tau
        _arrow(ax, tail, sign * 0.6 * tau, "tab:green")
        ax.text(*(tail - sign * 0.2 * tau), r"$F_T$", color="tab:green", fontsize=12,
                ha="center", va="center")
    rows = (r"$P_N U = \mathbf{n}_0\cdot(\mathbf{u}_i-\mathbf{u}_j) \leq d_0$" "\n"
            r"$P_T \dot U = \boldsymbol{\tau}_0\cdot"
            r"(\dot{\mathbf{u}}_j-\dot{\mathbf{u}}_i)$" "\n\n"
            r"DOFs $(u_i, v_i, u_j, v_j)$:" "\n"
            rf"$P_N = [{_row(normal_row)}]$" "\n" rf"$P_T = [{_row(tangent_row)}]$" "\n\n"
            r"forces on the bodies:" "\n" r"$-P_N^{\mathsf{T}} F_N + P_T^{\mathsf{T}} F_T$")
    ax.text(1.0, 0.5, rows, transform=ax.transAxes, ha="left", va="center", fontsize=10)
    corners = [far_i - 0.9 * n0, far_j + 0.9 * n0, point_i + 1.6 * radius * tau,
               point_i - 1.6 * radius * tau]
    _fit(ax, corners, pad=0.1)
    return ax


def _row(row):
    return ",\\ ".join(f"{round(value, 2) + 0.0:+.2f}" for value in row)  # no "-0.00"


def _fit(ax, points, pad):
    points = np.asarray(points, float).reshape(-1, 2)
    low, high = points.min(0) - pad, points.max(0) + pad
    ax.set_xlim(low[0], high[0])
    ax.set_ylim(low[1], high[1])


def contact_geometry(phi_deg=15.0, ax=None, link=True):
    """A point touching a contact plane inclined at ``phi_deg`` (the paper's eq. 22 geometry).

    Draws the plane, its outward normal ``n = (sin phi, -cos phi)`` and tangent
    ``t = (-cos phi, -sin phi)`` as :func:`vibrocontact.geometry.plane_rows` returns them, the
    angle ``phi`` and, with ``link=True``, the rigid link whose coordinate ``u0`` counts along
    ``t`` (the ``-1`` in the tangent row). ``phi_deg`` must lie in (-90, 90).
    """
    if not abs(phi_deg) < 90:
        raise ValueError(f"phi_deg must lie in (-90, 90) degrees, got {phi_deg!r}")
    from matplotlib.patches import Arc, Polygon

    ax = _axes(ax, (5.6, 3.6))
    phi = math.radians(phi_deg)
    normal_row, tangent_row = geometry.plane_rows(3, (0, 1), phi, link=2 if link else None)
    n_vec, t_vec = normal_row[:2], tangent_row[:2]
    point = np.zeros(2)
    along = -t_vec                               # (cos phi, sin phi): the plane's direction
    half = 1.6
    ax.plot(*np.c_[point - half * along, point + half * along], color="k", lw=1.5)
    body = np.array([point - half * along, point + half * along,
                     point + half * along + 0.7 * n_vec, point - half * along + 0.7 * n_vec])
    ax.add_patch(Polygon(body, closed=True, fc="0.85" if link else "none",
                         ec="k" if link else "none", hatch=None if link else "///"))
    ax.text(*(point + 1.0 * along + 0.35 * n_vec), "link $m_0$" if link else "fixed plane",
            ha="center", va="center", fontsize=10, rotation=phi_deg)
    ax.plot(*point, "o", color="k", ms=6)
    ax.text(*(point - 0.25 * n_vec - 0.15 * along), "tip $(u, v)$", ha="right", fontsize=10)
    ax.plot([0, 1.3], [0, 0], ":", color="0.4", lw=1)
    ax.add_patch(Arc(point, 2.0, 2.0, theta1=min(0, phi_deg), theta2=max(0, phi_deg),
                     color="0.3"))
    ax.text(1.1 * math.cos(phi / 2), 1.1 * math.sin(phi / 2), r"$\varphi$", fontsize=12)
    _arrow(ax, point, 0.9 * n_vec, "tab:blue", r"$\mathbf{n}$", 0.15 * n_vec, fontsize=12)
    _arrow(ax, point, 0.9 * t_vec, "tab:blue", r"$\mathbf{t}$", 0.18 * t_vec, fontsize=12)
    if link:
        start = point + 0.85 * n_vec - 0.2 * along
        _arrow(ax, start, 0.6 * t_vec, "tab:purple", r"$u_0$", 0.2 * t_vec, fontsize=11)
    link_n, link_t = (r",\ 0", r",\ -1") if link else ("", "")
    rows = (rf"$P_N = [\sin\varphi,\ -\cos\varphi{link_n}]$" "\n"
            rf"$P_T = [-\cos\varphi,\ -\sin\varphi{link_t}]$" "\n"
            rf"$\varphi = {phi_deg:g}^\circ$: $P_N = [{_row(normal_row)}]$")
    ax.text(0.0, -0.02, rows, transform=ax.transAxes, ha="left", va="top", fontsize=10)
    _fit(ax, [point - 1.7 * along, point + 1.7 * along, point + 1.1 * n_vec,
              point - 0.9 * n_vec], pad=0.3)
    return ax


def ukp(ax=None, case: transducer.UKPCase | None = None, gap_exaggeration=None, **params):
    """The controlled contact pair (UKP) of paper, Fig. 1: the rod on its two end supports, the coil, the
    magnetic circuit with its two air gaps, the DC pull ``F_N`` and the AC drive ``P``.

    ``case``: a :class:`vibrocontact.transducer.UKPCase` (default
    :func:`~vibrocontact.transducer.example_ferrite_ukp`); ``params`` replace its fields
    (e.g. ``gap_m=1e-4``). The rod is drawn to scale (length ``l``, height ``h``); the air gaps
    are magnified by ``gap_exaggeration`` (default: drawn as 5 % of ``l``), which the figure
    states. The printed values (``F_N``, ``P``, ``f``) are computed from the case with
    :func:`~vibrocontact.transducer.normal_force_of` and
    :func:`~vibrocontact.transducer.drive_amplitude`.
    """
    from matplotlib.patches import FancyArrowPatch, Rectangle

    case = transducer.example_ferrite_ukp() if case is None else case
    unknown = set(params) - {f.name for f in dataclasses.fields(case)}
    if unknown:
        raise ValueError(f"unknown UKPCase field(s) {sorted(unknown)}; "
                         f"see vibrocontact.transducer.UKPCase")
    case = dataclasses.replace(case, **params)
    for name in ("length_m", "height_m", "gap_m", "gap_area_m2"):
        if not getattr(case, name) > 0:
            raise ValueError(f"{name} must be > 0, got {getattr(case, name)!r}")
    ax = _axes(ax, (7.6, 3.6))
    mm = 1e3
    length, height = case.length_m * mm, case.height_m * mm
    support = math.sqrt(case.gap_area_m2) * mm            # square pole face of area S2
    leg = 0.8 * height
    gap_drawn = 0.05 * length if gap_exaggeration is None else gap_exaggeration * case.gap_m * mm
    exaggeration = gap_drawn / (case.gap_m * mm)
    plate_top, plate = 0.0, 0.5 * height
    leg_bottom = plate_top + gap_drawn
    rod_bottom = leg_bottom + leg
    ax.add_patch(Rectangle((-0.1 * length, plate_top - plate), 1.2 * length, plate,
                           fc="0.75", ec="k", hatch="//"))
    ax.text(0.5 * length, plate_top - 0.5 * plate, "ferromagnetic plate", ha="center",
            va="center", fontsize=9, bbox=dict(fc="0.75", ec="none"))
    for x0 in (0.0, length - support):
        ax.add_patch(Rectangle((x0, leg_bottom), support, leg, fc="#e6d3a3", ec="k"))
    ax.add_patch(Rectangle((0.0, rod_bottom), length, height, fc="#e6d3a3", ec="k"))
    ax.text(0.03 * length, rod_bottom + 0.78 * height, "ferrite rod", va="center", fontsize=8)
    # coil: n turns around the middle of the rod
    coil_x = np.linspace(0.35 * length, 0.65 * length, 9)
    for x in coil_x:
        ax.add_patch(Rectangle((x - 0.012 * length, rod_bottom - 0.15 * height),
                               0.024 * length, 1.3 * height, fc="#b87333", ec="k", lw=0.5))
    ax.text(0.5 * length, rod_bottom + 1.6 * height,
            f"coil, n = {case.turns}\n"
            rf"$I = I_c + I_a \sin\omega t$, $I_c$ = {case.bias_current_A:.2f} A, "
            f"$I_a$ = {1e3 * case.ac_current_A:.0f} mA", ha="center", va="bottom", fontsize=9)
    # flux path: along the rod, down a support, across a gap, through the plate, back up
    path = np.array([[0.5 * support, rod_bottom + 0.5 * height],
                     [length - 0.5 * support, rod_bottom + 0.5 * height],
                     [length - 0.5 * support, plate_top - 0.5 * plate],
                     [0.5 * support, plate_top - 0.5 * plate],
                     [0.5 * support, rod_bottom + 0.5 * height]])
    ax.plot(*path.T, "--", color="tab:blue", lw=1)
    ax.add_patch(FancyArrowPatch(path[0] + [0.2 * length, 0], path[0] + [0.27 * length, 0],
                                 color="tab:blue", **_ARROW))
    ax.text(0.5 * length, leg_bottom + 0.5 * leg, r"flux $\Phi$", color="tab:blue",
            ha="center", va="center", fontsize=9)
    x_gap = length + 0.03 * length
    ax.annotate("", xy=(x_gap, plate_top), xytext=(x_gap, leg_bottom),
                arrowprops=dict(arrowstyle="-", lw=0.8))
    ax.text(x_gap + 0.02 * length, 0.5 * gap_drawn,
            f"air gap $h_g$ = {1e6 * case.gap_m:.0f} µm at each end (drawn ×{exaggeration:.0f})",
            va="center", fontsize=8)
    f_normal = transducer.normal_force_of(case)
    drive = transducer.drive_amplitude(case)
    arrow = 0.12 * length
    top = rod_bottom + height
    for x in (0.5 * support, length - 0.5 * support):
        _arrow(ax, (x, top + arrow), (0, -arrow), "tab:red")
    ax.text(0.5 * support - 0.02 * length, top + 0.8 * arrow,
            f"$F_N$ = {f_normal:.2f} N\nper end", color="tab:red", ha="right", va="center",
            fontsize=9)
    # drive +P on the left end, -P on the right (positive to the right): eq. (17)
    y_drive = rod_bottom + 0.3 * height
    _arrow(ax, (-arrow, y_drive), (arrow, 0), "tab:purple", r"$P\sin\omega t$",
           (-0.8 * arrow, -0.45 * height), fontsize=9)
    _arrow(ax, (length + arrow, y_drive), (-arrow, 0), "tab:purple", r"$-P\sin\omega t$",
           (0.8 * arrow, -0.45 * height), fontsize=9)
    _arrow(ax, (length, rod_bottom + 0.75 * height), (arrow, 0), "tab:green", "pull $F$",
           (0.1 * length, 0), fontsize=9)
    frequency = case.omega_rad_per_s / (2 * math.pi)
    ax.text(0.5 * length, plate_top - 1.5 * plate,
            f"l = {length:.0f} mm, h = {height:.0f} mm, $S_2$ = {support:.0f}×{support:.0f} "
            f"mm²;  P = {1e3 * drive:.0f} mN, F = {1e3 * case.pull_force_N:.1f} mN, "
            f"$k_f$ = {case.friction_coefficient:g}, f = {frequency / 1e3:.1f} kHz",
            ha="center", va="top", fontsize=8.5)
    ax.set_xlim(-0.3 * length, 1.55 * length)
    ax.set_ylim(plate_top - 2.2 * plate, rod_bottom + 2.6 * height)
    return ax


def vibromotor(phi_deg, ax=None, fy_ratio=0.075, mass_ratio=1.0, elements=6):
    """The impact vibromotor of paper, Fig. 5: the rod clamped at its left end, its tip on the
    link of mass ``m0`` that slides along the contact plane at ``phi_deg``, the released force
    ``F_x`` and the press ``F_y``.

    Directions are those of :func:`vibrocontact.scenes.vibromotor.setup`: the rows come from
    its :func:`~vibrocontact.scenes.vibromotor.contact_rows`; the link lies on the ``+n`` side
    of the tip, ``F_y`` presses the tip towards it (``-y``), ``F_x`` compresses the rod
    (``-x``) until ``t = 0``, and ``u0`` counts along ``t``. ``fy_ratio`` ``F_y/F_x`` and
    ``mass_ratio`` ``m0/m`` set the arrow length and the label; ``elements`` the nodes drawn.
    """
    if not abs(phi_deg) < 90:
        raise ValueError(f"phi_deg must lie in (-90, 90) degrees, got {phi_deg!r}")
    if not fy_ratio > 0:
        raise ValueError(f"fy_ratio must be > 0, got {fy_ratio!r}")
    if int(elements) != elements or elements < 1:
        raise ValueError(f"elements must be an integer >= 1, got {elements!r}")
    from matplotlib.patches import Arc, Polygon, Rectangle

    from .scenes.vibromotor import LENGTH, contact_rows

    ax = _axes(ax, (7.0, 3.4))
    phi = math.radians(phi_deg)
    normal_row, tangent_row = contact_rows(phi, 3, 0, 1, 2)
    n_vec, t_vec = normal_row[:2], tangent_row[:2]
    along = -t_vec
    tip = np.array([LENGTH, 0.0])
    ax.add_patch(Rectangle((-0.08, -0.18), 0.08, 0.36, fc="0.7", ec="k", hatch="///"))
    nodes = np.linspace(0.0, LENGTH, int(elements) + 1)
    ax.plot(nodes, np.zeros_like(nodes), "-", color="tab:blue", lw=4, solid_capstyle="butt")
    ax.plot(nodes, np.zeros_like(nodes), "o", color="k", ms=3)
    ax.text(0.03 * LENGTH, 0.05, f"rod transducer, {int(elements)} frame elements, mass $m$",
            ha="left", fontsize=8)
    width, height = 0.5, 0.16
    block = np.array([tip - 0.5 * width * along, tip + 0.5 * width * along,
                      tip + 0.5 * width * along + height * n_vec,
                      tip - 0.5 * width * along + height * n_vec])
    ax.add_patch(Polygon(block, closed=True, fc="0.85", ec="k"))
    ax.text(*(tip + 0.5 * height * n_vec - 0.06 * along), rf"link $m_0 = {mass_ratio:g}\,m$",
            ha="center", va="center", fontsize=8, rotation=phi_deg)
    rail = 0.5 * width + 0.35                   # the link's guide, parallel to the plane
    ax.plot(*np.c_[tip - rail * along + 1.15 * height * n_vec,
                   tip + rail * along + 1.15 * height * n_vec], color="0.4", lw=1)
    plane_end = tip + (rail + 0.1) * along
    ax.plot(*np.c_[tip - (rail + 0.1) * along, plane_end], ":", color="0.3", lw=1)
    ax.plot(*tip, "o", color="k", ms=6)
    # the angle phi, drawn where the plane ends so it stays clear of the forces at the tip
    corner = tip + 0.5 * rail * along
    ax.plot([corner[0], corner[0] + 0.4], [corner[1], corner[1]], ":", color="0.3", lw=1)
    ax.add_patch(Arc(corner, 0.6, 0.6, theta1=min(0, phi_deg), theta2=max(0, phi_deg),
                     color="0.3"))
    ax.text(corner[0] + 0.42, corner[1] + (0.05 if phi_deg >= 0 else -0.05),
            rf"contact plane, $\varphi = {phi_deg:g}^\circ$", fontsize=9,
            va="bottom" if phi_deg >= 0 else "top")
    _arrow(ax, tip + [0.32, 0.0], [-0.28, 0.0], "tab:red")
    below = phi_deg >= 0                         # keep the label off the contact plane
    ax.text(tip[0] + 0.34, -0.04 if below else 0.04, r"$F_x$ (until $t=0$)",
            color="tab:red", fontsize=9, va="top" if below else "bottom")
    press = 0.12 + 1.2 * fy_ratio
    _arrow(ax, tip + [0.0, press + 0.02], [0.0, -press], "tab:red",
           rf"$F_y = {fy_ratio:g}\,F_x$", (0.0, press + 0.06), fontsize=9)
    foot = tip + 0.2 * along                     # n is the same all along the plane
    _arrow(ax, foot, 0.3 * n_vec, "tab:blue")
    ax.text(*(foot + 0.3 * n_vec + 0.05 * along), r"$\mathbf{n}$", color="tab:blue",
            fontsize=11)
    _arrow(ax, tip - 0.25 * width * along + 1.3 * height * n_vec, 0.25 * t_vec,
           "tab:purple", r"$u_0$", 0.08 * t_vec + 0.05 * n_vec, fontsize=10)
    ax.text(-0.1, -0.22, "clamp", ha="left", va="top", fontsize=9)
    _fit(ax, [[-0.12, 0.0], tip + (rail + 0.1) * along, tip - (rail + 0.1) * along,
              tip + 1.8 * height * n_vec, tip + [0.0, press + 0.1], tip + [0.9, 0.0]],
         pad=0.08)
    return ax
