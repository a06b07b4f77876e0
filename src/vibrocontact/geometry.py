"""Contact rows from geometry: the relative motion of two points (eq. 1) and a contact plane at an
angle (eq. 22).

A planar point is a pair of DOF indices ``(ix, iy)`` into the structure's displacement vector.
The rows returned are plain ``(n,)`` arrays for :class:`vibrocontact.Contact` (``normal @ U <= gap``
admissible; slip velocity ``tangent @ U'``).
"""
from __future__ import annotations

import math

import numpy as np

from .model import _integer, _real, _real_array

__all__ = ["relative_rows", "plane_rows"]


def _point(n: int, point, name: str) -> tuple[int, int]:
    if isinstance(point, (str, bytes)) or not hasattr(point, "__len__"):
        raise TypeError(f"{name} must be a pair of DOF indices (ix, iy), got {point!r}")
    if len(point) != 2:
        raise ValueError(f"{name} must be a pair of DOF indices (ix, iy), got {len(point)} entries")
    ix, iy = (_integer(f"{name} DOF", i) for i in point)
    for i in (ix, iy):
        if not 0 <= i < n:
            raise ValueError(f"{name} DOF {i} outside 0..{n - 1}")
    if ix == iy:
        raise ValueError(f"{name} needs two different DOFs (x, y), got {point}")
    return ix, iy


def relative_rows(n: int, point_i, point_j, normal, tangent=None):
    """Rows of eq. (1) for two planar points ``i`` and ``j`` in contact.

    ``normal`` ``n0`` (unit, pointing from body i into body j) and ``tangent`` ``tau0`` (unit,
    default ``n0`` turned by +90 degrees). Returns ``(normal_row, tangent_row)``:

    * ``normal_row @ U = n0 . (u_i - u_j)``: the approach of i towards j along ``n0``, so
      ``normal_row @ U <= gap`` keeps the initial separation ``gap`` from closing beyond zero;
    * ``tangent_row @ U' = tau0 . (u_j' - u_i')``: the relative tangential velocity (eq. 1, 2-D).

    Either point may be ``None`` (a rigid, fixed body).

    Parameters
    ----------
    n : int
        Number of DOFs of the structure (>= 2).
    point_i, point_j : (int, int) or None
        DOF indices ``(ix, iy)`` of each point's displacement components.
    normal : 2-vector
        Direction ``n0`` (normalised here; any non-zero length).
    tangent : 2-vector, optional
        Unit tangent ``tau0``, perpendicular to ``normal``.

    Examples
    --------
    Point 0 (DOFs 0, 1) above point 1 (DOFs 2, 3), the normal pointing down from 0 into 1:

    >>> from vibrocontact.geometry import relative_rows
    >>> normal_row, tangent_row = relative_rows(4, (0, 1), (2, 3), normal=[0.0, -1.0])
    >>> (normal_row + 0.0).tolist()  # + 0.0 prints -0.0 as 0.0
    [0.0, -1.0, 0.0, 1.0]
    >>> (tangent_row + 0.0).tolist()
    [-1.0, 0.0, 1.0, 0.0]
    """
    n = _integer("n", n, low=1)
    n0 = _real_array("normal", normal)
    if n0.shape != (2,) or not np.isfinite(n0).all() or np.linalg.norm(n0) == 0:
        raise ValueError(f"normal must be a finite non-zero 2-vector, got {n0.tolist()}")
    n0 = n0 / np.linalg.norm(n0)
    t0 = np.array([-n0[1], n0[0]]) if tangent is None else _real_array("tangent", tangent)
    if t0.shape != (2,) or not np.isfinite(t0).all() or abs(np.linalg.norm(t0) - 1) > 1e-12 \
            or abs(t0 @ n0) > 1e-12:
        raise ValueError("tangent must be a unit 2-vector perpendicular to normal, "
                         f"got {t0.tolist()}")
    normal_row, tangent_row = np.zeros(n), np.zeros(n)
    for point, sign, name in ((point_i, 1.0, "point_i"), (point_j, -1.0, "point_j")):
        if point is None:
            continue
        ix, iy = _point(n, point, name)
        normal_row[[ix, iy]] += sign * n0
        tangent_row[[ix, iy]] -= sign * t0
    if not normal_row.any():
        raise ValueError("at least one of point_i, point_j must be a structure point")
    return normal_row, tangent_row


def plane_rows(n: int, point, phi: float, link: int | None = None):
    """Rows (22) of a point ``(u, v)`` touching a contact plane at angle ``phi`` (rad).

    ``P_N = [.. sin phi, -cos phi ..]``, ``P_T = [.. -cos phi, -sin phi .., -1]``: the plane's
    normal is ``(sin phi, -cos phi)`` and its tangent ``(-cos phi, -sin phi)``, as printed in the
    paper. ``link``: the DOF of a rigid output link that slides along the plane (its coordinate
    counts along ``-tau``, the paper's ``-1``); ``None`` for a fixed plane. At ``phi = 0`` the plane
    is horizontal below the point: ``P_N U = -v <= gap``.

    Parameters
    ----------
    n : int
        Number of DOFs of the structure.
    point : (int, int)
        DOF indices ``(ix, iy)`` of the point's displacement ``(u, v)``.
    phi : float
        Angle of the plane (rad, finite).
    link : int, optional
        DOF of the rigid link that slides along the plane.

    Examples
    --------
    A horizontal plane under the point with DOFs (0, 1), and a link on DOF 2:

    >>> from vibrocontact.geometry import plane_rows
    >>> normal_row, tangent_row = plane_rows(3, (0, 1), 0.0, link=2)
    >>> (normal_row + 0.0).tolist()  # + 0.0 prints -0.0 as 0.0
    [0.0, -1.0, 0.0]
    >>> (tangent_row + 0.0).tolist()
    [-1.0, 0.0, -1.0]
    """
    n = _integer("n", n, low=1)
    phi = _real("phi", phi)
    ix, iy = _point(n, point, "point")
    normal_row, tangent_row = np.zeros(n), np.zeros(n)
    normal_row[ix], normal_row[iy] = math.sin(phi), -math.cos(phi)
    tangent_row[ix], tangent_row[iy] = -math.cos(phi), -math.sin(phi)
    if link is not None:
        link = _integer("link", link)
        if not 0 <= link < n or link in (ix, iy):
            raise ValueError(f"link DOF {link} must be another DOF in 0..{n - 1}")
        tangent_row[int(link)] = -1.0
    return normal_row, tangent_row
