"""Contact rows from geometry (eqs. 1 and 22), and an oblique contact plane in use."""
import math

import numpy as np
import pytest

from vibrocontact import Contact, Model, SeparableLoad, integrate
from vibrocontact.geometry import plane_rows, relative_rows


def test_plane_rows_are_the_papers_22():
    phi = 0.3
    normal, tangent = plane_rows(5, (2, 3), phi, link=4)
    assert np.allclose(normal, [0, 0, math.sin(phi), -math.cos(phi), 0])
    assert np.allclose(tangent, [0, 0, -math.cos(phi), -math.sin(phi), -1])
    assert normal[2:4] @ tangent[2:4] == pytest.approx(0.0)


def test_relative_rows_measure_approach_and_relative_tangential_velocity():
    rng = np.random.default_rng(1)
    normal, tangent = relative_rows(4, (0, 1), (2, 3), normal=[0.6, 0.8])
    u = rng.normal(size=4)
    n0, t0 = np.array([0.6, 0.8]), np.array([-0.8, 0.6])
    assert normal @ u == pytest.approx(n0 @ (u[:2] - u[2:]))
    assert tangent @ u == pytest.approx(t0 @ (u[2:] - u[:2]))


@pytest.mark.parametrize("bad", [dict(normal=[0, 0]), dict(normal=[1, 0], tangent=[1, 0]),
                                 dict(point_i=(0, 0))])
def test_relative_rows_reject_bad_geometry(bad):
    args = dict(point_i=(0, 1), point_j=None, normal=[1.0, 0.0]) | bad
    with pytest.raises(ValueError):
        relative_rows(2, **args)


@pytest.mark.parametrize("phi, kf", [(0.2, 0.5), (0.2, 0.1)])
def test_block_on_an_inclined_plane(phi, kf):
    """A point mass released on a plane inclined at phi: it stays if tan(phi) <= k_f, else it
    slides down with acceleration g (sin phi - k_f cos phi)."""
    g = 9.81
    normal, tangent = plane_rows(2, (0, 1), phi)  # plane through the origin, mass on it
    model = Model(np.eye(2), np.zeros((2, 2)), load=SeparableLoad([0.0, -g], lambda t: np.ones_like(t)))
    res = integrate(model, [Contact(normal=normal, tangent=tangent, friction=kf)],
                    [0.0, 0.0], [0.0, 0.0], 1.0, 1e-3)
    assert np.all(normal @ res.u.T <= 1e-12)
    down = np.array([-math.cos(phi), -math.sin(phi)])  # down the slope (tau of eq. 22 at this phi)
    travel = res.u[-1] @ down
    if math.tan(phi) <= kf:
        assert abs(travel) < 1e-12 and np.all(res.state[1:, 0] == 1)
    else:
        assert travel == pytest.approx(0.5 * g * (math.sin(phi) - kf * math.cos(phi)), rel=1e-9)
        assert res.normal_force[-1, 0] == pytest.approx(g * math.cos(phi), rel=1e-9)
