"""The contact problem of a step with several pairs: regression tests of cases that once failed.

Each case is passive (plastic impacts, no belt): the mechanical energy minus the work of the
loads may only fall. The data of the random cases are kept exactly as they were found.
"""
import math
import warnings

import numpy as np
import pytest

from vibrocontact import Contact, ContactWarning, Model, integrate
from vibrocontact.fe import frame_model


def ledger(model, res):
    """Mechanical energy minus the load's work (trapezoidal) at each saved time."""
    M, K = model.M, model.K
    E = 0.5 * np.einsum("ij,jk,ik->i", res.v, M, res.v) + 0.5 * np.einsum("ij,jk,ik->i", res.u, K,
                                                                          res.u)
    if model.load is None:
        return E
    R = np.array([model.load(t) for t in res.t])
    W = np.concatenate(([0.0], np.cumsum((0.5 * (R[1:] + R[:-1]) * np.diff(res.u, axis=0)).sum(1))))
    return E - W


def moves_within_its_motion(res, dt, factor=2.0):
    """No DOF moves in a step further than twice what its velocities at both ends (and the
    accelerations) give: the largest ratio over the run. (A step on the impulse level moves
    with the free velocity before its jump, which the saved velocities do not show.)"""
    du = np.abs(np.diff(res.u, axis=0))
    bound = dt * (np.abs(res.v[1:]) + np.abs(res.v[:-1])) + dt * dt * (np.abs(res.a[1:])
                                                                      + np.abs(res.a[:-1]))
    return float((du / (factor * bound + 1e-12)).max())


# ---- a free particle between two frictionless walls (a wedge) -----------------------------------

WALLS_M = np.array([[5.142541383096103, -2.1791499619181085],
                    [-2.1791499619181085, 3.121383733206968]])
WALLS = [([-0.8992504617922937, -0.4374341172866453], 0.01999508976412341),
         ([0.24287965287464905, -0.9700564283687265], 0.18104274394069197)]
WALLS_V0 = [1.06752057553737, -3.1896364647425264]


@pytest.mark.parametrize("method", ["constraint", "moreau-jean"])
@pytest.mark.parametrize("dt", [0.01, 1e-3])
def test_particle_between_frictionless_walls_never_gains_energy(method, dt):
    """Once: the energy doubled at step 6 (dt = 0.01). Now no step raises it beyond round-off."""
    model = Model(WALLS_M, np.zeros((2, 2)))
    res = integrate(model, [Contact(normal=n, gap=g) for n, g in WALLS], [0.0, 0.0], WALLS_V0,
                    5.0, dt, method=method)
    E = ledger(model, res)
    assert np.all(np.diff(E) <= 1e-12 * E[0])
    assert E[-1] < 0.6 * E[0]  # plastic impacts into the wedge dissipate
    speed = float(np.linalg.norm(WALLS_V0))
    for n, g in WALLS:  # penetration at most O(dt v), as in Moreau-Jean
        assert (res.u @ np.array(n) - g).max() <= dt * speed


def test_particle_between_walls_converges():
    """The motion ends sliding along the wedge: the final energy agrees between dt = 1e-2 and
    1e-3 to 3e-3 (measured 0.4798 and 0.4776 E0)."""
    model = Model(WALLS_M, np.zeros((2, 2)))
    ends = []
    for dt in (1e-2, 1e-3):
        res = integrate(model, [Contact(normal=n, gap=g) for n, g in WALLS], [0.0, 0.0], WALLS_V0,
                        5.0, dt)
        E = ledger(model, res)
        ends.append(E[-1] / E[0])
    assert ends[0] == pytest.approx(ends[1], abs=3e-3)


# ---- a 2-DOF system in a narrow frictional channel, three pairs ---------------------------------

CH_M = np.array([[5.302683496695703, -0.4059194298395358], [-0.4059194298395358, 2.9988426032580544]])
CH_K = np.array([[2.5010901805794665, -0.24963784127847713],
                 [-0.24963784127847713, 1.8696356570018586]])
CH_PAIRS = [
    ([-0.8631110782055404, -0.5050141252270764], 0.04932762180985113,
     [0.505014125227077, -0.8631110782055403], 0.5260717475300207),
    ([0.8427334487431637, 0.5383310639090537], 0.11540185232312627,
     [0.5383310639090536, -0.8427334487431636], 0.4692080367125375),
    ([-0.7608936347280003, -0.6488766266636613], 0.020119331728429016,
     [-0.6488766266636613, 0.7608936347280003], 0.1235490110400379)]
CH_V0 = [-1.337498746451877, 2.180289499282338]
CH_DT = 0.039787487435651955


@pytest.mark.parametrize("refine", [1, 2, 4, 8])
def test_frictional_channel_no_jump_no_energy(refine):
    """Once: at step 103 the structure jumped 4.2 length units (speed x dt = 0.08) to the tip of
    the channel and its energy rose from 10.9 to 20.1, at every dt. Now: it never gains energy
    and never moves further than its velocities allow; the channel walls (a self-locking
    frictional wedge) make the active-set loop fail at some steps, the step's LCP solves them."""
    dt = CH_DT / refine
    model = Model(CH_M, CH_K, C=0.02 * CH_K)
    pairs = [Contact(normal=n, gap=g, tangent=t, friction=f) for n, g, t, f in CH_PAIRS]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        res = integrate(model, pairs, [0.0, 0.0], CH_V0, 2000 * CH_DT, dt)
    E = ledger(model, res)
    # a rise only where friction changes state in persistent contact, second order in dt
    # (measured 1.6e-6, 4.2e-7, none, none for dt/1 .. dt/8)
    assert np.diff(E).max() <= 1e-6 * E[0] / refine ** 2
    assert moves_within_its_motion(res, dt) <= 1.0
    # the run's own energy check watches every step (the trapezoidal rule): it sees the same
    # second-order rises, relative to its scale (at least E[0])
    assert res.stats["lcp_steps"] > 0 and res.stats["energy_growth"] <= 1e-6 / refine ** 2
    for j, (n, g, t, f) in enumerate(CH_PAIRS):
        assert (res.u @ np.array(n) - g).max() <= dt * np.abs(CH_V0).sum()
        closed = res.state[:, j] != 0  # friction inside the cone at every step
        assert np.all(np.abs(res.tangent_impulse[closed, j])
                      <= f * res.normal_impulse[closed, j] * (1 + 1e-9) + 1e-15)


# ---- static friction takes over where a slip stops ----------------------------------------------

@pytest.mark.parametrize("method", ["constraint", "moreau-jean"])
def test_coulomb_oscillator_sticks_with_static_friction(method):
    """x'' + x = F_T, k_f F_N = 0.1, k_s F_N = 0.3, x0 = 1: turning points 1, -0.8, 0.6, -0.4,
    0.2, where |x| = 0.2 <= 0.3 and static friction holds it for good (with k_s = k_f it would
    slide on to 0.0)."""
    for dt in (0.01, 0.005):
        res = integrate(Model([[1.0]], [[1.0]]),
                        [Contact(tangent=[1.0], friction=0.1, static_friction=0.3,
                                 normal_force=1.0)], [1.0], [0.0], 40.0, dt, method=method)
        x = res.u[:, 0]
        assert x[-1] == pytest.approx(0.2, abs=2e-3 if method == "moreau-jean" else 1e-3)
        assert res.state[-1, 0] == 1
        stops = np.nonzero(np.diff(np.sign(np.diff(x))) != 0)[0] + 1
        peaks = [x[0]] + [x[k] for k in stops if abs(x[k] - x[k - 1]) + abs(x[k + 1] - x[k]) > 0]
        assert np.allclose(peaks[:5], [1.0, -0.8, 0.6, -0.4, 0.2], atol=5e-3)
        late = res.t > 5 * math.pi + 1.0
        assert np.ptp(x[late]) < 1e-9  # it stays


def turning_point_rises(dt):
    """The Coulomb oscillator of the test above with the trapezoidal rule: the largest one-step
    rise of the energy 1/2 v^2 + 1/2 x^2 near each turning point t = k pi, k = 1..5 (0: none)."""
    res = integrate(Model([[1.0]], [[1.0]]),
                    [Contact(tangent=[1.0], friction=0.1, static_friction=0.3, normal_force=1.0)],
                    [1.0], [0.0], 5 * math.pi + 1.0, dt, beta0=0.5, beta1=0.5)
    rise = np.diff(0.5 * res.v[:, 0] ** 2 + 0.5 * res.u[:, 0] ** 2)
    near = [int(k * math.pi / dt) for k in range(1, 6)]
    return np.array([max(rise[i - 2:i + 3].max(), 0.0) for i in near])


@pytest.mark.parametrize("theta", [0.3, 0.7])
def test_the_energy_rise_at_a_friction_state_change_is_second_order(theta):
    """With dt = pi / (N + theta) the k-th turning point falls at the same place inside its step
    (k theta mod 1) for every N, so the rise of the energy there is a function of dt alone: at
    the reversals it shrinks 4x per halving (measured 3.76-4.00 from N = 200 to 800; the final
    stop, where k_s takes over from k_f, shows no rise). Where the event moves inside its step as dt
    halves, only the envelope over its place is a function of dt (the next test)."""
    rises = np.array([turning_point_rises(math.pi / (n + theta)) for n in (200, 400, 800)])
    seen = rises[0] > 1e-12
    assert seen.any()
    ratios = rises[:-1, seen] / rises[1:, seen]
    assert np.all((3.3 <= ratios) & (ratios <= 4.7)), ratios
    assert np.all(rises[:, ~seen] <= 1e-12)


@pytest.mark.parametrize("method", ["constraint", "moreau-jean"])
@pytest.mark.parametrize("dt", [0.01, 0.004])
def test_block_stopping_on_a_slope_stays(method, dt):
    """A block slides up a slope tan(phi) = 0.45 (k_f = 0.3, k_s = 0.6) and stops: static
    friction (0.6 > 0.45) holds it there; it once slid back down at every dt."""
    phi, g, v0 = math.atan(0.45), 9.81, 2.0
    model = Model(np.eye(2), np.zeros((2, 2)), load=[-g * math.sin(phi), -g * math.cos(phi)])
    floor = Contact(normal=[0.0, -1.0], tangent=[1.0, 0.0], gap=0.0, friction=0.3,
                    static_friction=0.6)
    res = integrate(model, [floor], [0.0, 0.0], [v0, 0.0], 2.0, dt, method=method)
    decel = g * (math.sin(phi) + 0.3 * math.cos(phi))
    x_stop = v0 ** 2 / (2 * decel)
    assert res.u[-1, 0] == pytest.approx(x_stop, abs=3 * v0 * dt)
    assert res.u[-1, 0] == pytest.approx(res.u[:, 0].max(), abs=1e-12)  # it never slides back
    assert abs(res.v[-1, 0]) < 1e-12 and res.state[-1, 0] == 1


# ---- many pairs --------------------------------------------------------------------------------

def frame_on_floor(n_elements, dt=1e-3, t_end=0.3, kf=0.5, height=0.01, speed=1.0):
    """A free planar frame (steel-like scaling: L = 1, EA = 100, EI = 1, rhoA = 1) falling flat
    under gravity onto a rigid floor, a frictional pair at every node, with a tangential drift."""
    M, K, dofs = frame_model(n_elements, 1.0, 100.0, 1.0, 1.0, clamped_left=False)
    n = M.shape[0]
    iu, iv = dofs[:, 0], dofs[:, 1]
    g = np.zeros(n)
    g[iv] = -9.81
    model = Model(M, K, load=M @ g)
    pairs = []
    for a, b in zip(iu, iv):
        normal, tangent = np.zeros(n), np.zeros(n)
        normal[b], tangent[a] = -1.0, 1.0
        pairs.append(Contact(normal=normal, tangent=tangent, gap=height, friction=kf))
    v0 = np.zeros(n)
    v0[iv] = -speed
    v0[iu] = 0.3 * speed
    res = integrate(model, pairs, np.zeros(n), v0, t_end, dt)
    return model, res


@pytest.mark.parametrize("n_elements", [5, 7, 10, 15])
def test_frame_dropped_flat_on_a_floor(n_elements):
    """6 pairs and more once raised ContactSolverError at the landing step."""
    model, res = frame_on_floor(n_elements)
    assert res.status == 0 and res.t[-1] == pytest.approx(0.3)
    assert np.mean(res.u[-1, 1::3]) == pytest.approx(-0.01, abs=2e-3)  # it lies on the floor
    E = ledger(model, res)
    assert E[-1] < E[0]
    # friction at stick/slip changes of pairs in contact may raise the balance by a second-order
    # amount (measured up to 3e-5 E0 at dt = 1e-3); frictionless, it never rises (see below)
    assert np.diff(E).max() <= 1e-4 * E[0]
    assert (-res.u[:, 1::3] - 0.01).max() <= 1e-3 * 1.0 + 1e-12  # penetration <= dt v


@pytest.mark.parametrize("n_elements", [7, 10])
def test_frictionless_frame_dropped_flat_never_gains_energy(n_elements):
    """The 10-element frame once gained 2.7e-6 E0 in a step: the energy check bounded the step
    by the balance of its free step, which includes the work of the contact forces still in
    a_n; and a pair opening after a first redo kept its old force. (The 7-element frame gained
    3e-6 E0 through the same hole once the fall-back's plastic impacts changed its path.)"""
    model, res = frame_on_floor(n_elements, kf=0.0)
    E = ledger(model, res)
    assert np.diff(E).max() <= 1e-12 * E[0]


@pytest.mark.parametrize("pairs", [8, 16, 24, 32])
def test_chain_of_64_dofs_lands(pairs):
    """32 masses (x, y) on springs in a row falling onto a floor with pairs at `pairs` of them:
    8, 16 and 24 pairs once failed, 32 were held stuck at 574 of 600 steps."""
    nodes = 32
    n = 2 * nodes
    M = np.eye(n)
    K = np.zeros((n, n))
    for i in range(nodes - 1):
        for d in (0, 1):
            a, b = 2 * i + d, 2 * i + 2 + d
            K[a, a] += 100.0
            K[b, b] += 100.0
            K[a, b] -= 100.0
            K[b, a] -= 100.0
    load = np.zeros(n)
    load[1::2] = -9.81
    model = Model(M, K, load=load)
    at = np.unique(np.linspace(0, nodes - 1, pairs).round().astype(int))
    assert at.size == pairs
    contacts = []
    for i in at:
        normal, tangent = np.zeros(n), np.zeros(n)
        normal[2 * i + 1], tangent[2 * i] = -1.0, 1.0
        contacts.append(Contact(normal=normal, tangent=tangent, gap=0.005, friction=0.4))
    v0 = np.zeros(n)
    v0[1::2] = -1.0
    v0[0::2] = 0.5
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ContactWarning)
        res = integrate(model, contacts, np.zeros(n), v0, 0.6, 1e-3)
    assert res.status == 0 and res.stats["steps"] == 600
    E = ledger(model, res)
    assert E[-1] < E[0] and np.diff(E).max() <= 1e-6 * E[0]
    closed = res.state != 0
    assert np.all(np.abs(res.tangent_impulse[closed]) <= 0.4 * res.normal_impulse[closed]
                  * (1 + 1e-9) + 1e-15)


# ---- one well-posed frictional pair that the active-set loop could not solve -------------------

#: found by a random search over 2-DOF systems with one frictional pair and a well-posed Delassus
#: matrix (W_nn - k_f |W_nt| > 0.05 W_nn): the loop hit its iteration cap whatever the cap
LOOP_FAILURES = [
    {'M': [[1.025952484471194, -0.7781362867005704], [-0.7781362867005704, 1.6571994867166426]], 'K': [[1.2398642777548525, 0.5650944075821132], [0.5650944075821132, 4.249196672810969]], 'normal': [0.9649614840687147, -0.2623915666783202], 'tangent': [-0.2623915666783202, -0.9649614840687147], 'kf': 0.8404540822155337, 'gap': 0.1990043021298955, 'v0': [1.8912653903940435, -0.5280583537798044], 'load': [3.9704652110923693, 0.9945377008421032], 'dt': 0.04579002295401899},
    {'M': [[0.8098604493964534, -0.9983258585584995], [-0.9983258585584995, 3.7174654523802553]], 'K': [[5.934807332542811, -2.095657823675511], [-2.095657823675511, 3.1703080423854537]], 'normal': [0.3905559542468276, -0.9205791908371326], 'tangent': [-0.9205791908371326, -0.3905559542468276], 'kf': 0.4174848140031304, 'gap': 0.18808324326324952, 'v0': [-3.155133460004268, -1.2185947967243522], 'load': [1.0064843344392358, -0.6418516604625907], 'dt': 0.04460718770064732},
    {'M': [[4.414777405023244, -0.7258171930562727], [-0.7258171930562727, 0.749401646808155]], 'K': [[2.6186037482223457, 0.4371263263735244], [0.4371263263735244, 0.07815665648431722]], 'normal': [-0.7821683480354327, -0.6230671515426905], 'tangent': [-0.6230671515426905, 0.7821683480354327], 'kf': 0.9710002461861836, 'gap': 0.1965528679480022, 'v0': [-0.043455792948984946, 0.14240957721069838], 'load': [-4.720618362299576, -3.033855729389763], 'dt': 0.028307412290075634},
]


@pytest.mark.parametrize("case", LOOP_FAILURES)
def test_well_posed_frictional_pair_that_failed_the_loop(case):
    M, K = np.array(case["M"]), np.array(case["K"])
    model = Model(M, K, C=0.02 * K, load=case["load"])
    pair = Contact(normal=case["normal"], tangent=case["tangent"], gap=case["gap"],
                   friction=case["kf"])
    dt = case["dt"]
    res = integrate(model, [pair], [0.0, 0.0], case["v0"], 200 * dt, dt)
    assert res.status == 0 and res.stats["steps"] == 200
    E = ledger(model, res)
    assert np.diff(E).max() <= 1e-9 * np.abs(E).max()
    closed = res.state[:, 0] != 0
    assert np.all(np.abs(res.tangent_impulse[closed, 0])
                  <= case["kf"] * res.normal_impulse[closed, 0] * (1 + 1e-9) + 1e-15)
    assert (res.u @ np.array(case["normal"]) - case["gap"]).max() <= dt * np.abs(res.v).max()
