"""The energy growth measure: its envelope is the maximum over every trailing window."""

import numpy as np
import pytest

from vibrocontact.energy import balance_growth


def _growth_by_definition(balance, scale, window=None):
    """``max_k (B_k - min_{i<=k} B_i)`` of the envelope ``B_k = max(balance[k:k + w])``,
    ``w = k/4`` (or ``window``), each window's maximum taken one by one."""
    k = balance.size
    w = max(1, k // 4) if window is None else min(window, k)
    env = np.array([balance[i:i + w].max() for i in range(k - w + 1)])
    rise = float((env - np.minimum.accumulate(env)).max())
    if rise > 0.0:
        return rise / scale
    return float(np.diff(env).max() / scale) if env.size > 1 else 0.0


@pytest.mark.parametrize("size", [2, 3, 7, 8, 9, 40, 41, 1001])
@pytest.mark.parametrize("shape", ["walk", "falling", "jump"])
def test_balance_growth_equals_its_definition(size, shape):
    rng = np.random.default_rng(size)
    if shape == "walk":
        balance = np.cumsum(rng.standard_normal(size))
    elif shape == "falling":  # no rise at all: the largest fall per step of the envelope
        balance = -np.cumsum(rng.random(size))
    else:  # flat, then energy created late in the run
        balance = np.where(np.arange(size) > 0.8 * size, 1.0, 0.0)
    assert balance_growth(balance, 2.0) == _growth_by_definition(balance, 2.0)
    for window in (1, 3):
        assert (balance_growth(balance, 2.0, window)
                == _growth_by_definition(balance, 2.0, window))


def test_a_rise_early_in_a_run_counts_with_the_window_of_one_step():
    """Energy created at step 5 of 100 and kept: the quarter-run envelope already holds it in
    its first window and reports no growth; the balance itself (window 1, the trapezoidal
    rule's check) reports all of it."""
    balance = np.r_[np.ones(5), 2.0 * np.ones(95)]
    assert balance_growth(balance, 2.0) == 0.0
    assert balance_growth(balance, 2.0, window=1) == 0.5


@pytest.mark.parametrize("beta0, window", [(0.5, 1), (0.6, None)])
def test_the_constraint_family_watches_every_step_with_the_trapezoidal_rule(beta0, window):
    import vibrocontact as vc
    from vibrocontact.methods import constraint
    from vibrocontact.problem import prepare

    problem = prepare(vc.Model(np.eye(1), np.eye(1)), [vc.Contact(normal=[1.0], gap=0.5)],
                      np.zeros(1), np.ones(1), 1.0, 0.01)
    assert constraint.setup(problem, (np.inf, -1.0), beta0=beta0).energy_window == window


def test_natural_energy_of_a_separable_load_takes_the_largest_signal_of_each_column():
    """The energy scale of a load ``sum_j vec_j sig_j(t)``: ``max_j (max|sig_j| max|vec_j|)``
    squared over the stiffness, plus the free-mass term (computed here row-wise)."""
    import vibrocontact as vc
    from vibrocontact.energy import natural_energy
    from vibrocontact.problem import prepare

    model = vc.Model(M=np.eye(2), K=[[2.0, -1.0], [-1.0, 2.0]],
                     load=vc.SeparableLoad([[1.0, 0.0], [0.0, -3.0]],
                                           [np.sin, lambda t: np.where(t < 1.0, 2.0, 0.0)]))
    problem = prepare(model, [], np.zeros(2), np.zeros(2), 3.0, 0.01)
    force = (np.abs(problem.loads.signals).max(axis=0) * np.abs(problem.loads.vectors).max(axis=0)).max()
    assert force == 6.0
    expected = force**2 / problem.bands.Ks[0].max() + (force * problem.t_end) ** 2 / problem.bands.Ms[0].min()
    assert natural_energy(problem) == expected


def test_the_round_off_of_large_contact_forces_sets_a_floor_and_nothing_more():
    """``contact_round_off``: ``1e-12 (F dt |n|)^2 / m``; zero without pairs or forces. A
    structure held at a thin wedge's apex by forces of 7000 (energies ~1e-16, the load's work
    ~1e-12) raises no EnergyGrowthWarning; a bar that bounces on a wall with forces of order 1
    keeps the floor far below its energy, so growth there is still judged on its energy."""
    import warnings

    import vibrocontact as vc
    from vibrocontact.energy import contact_round_off
    from vibrocontact.problem import prepare

    problem = prepare(vc.Model(np.diag([2.0, 0.5]), np.eye(2)),
                      [vc.Contact(normal=[0.0, -3.0], gap=0.1)], np.zeros(2), np.zeros(2), 1.0,
                      0.01)
    assert contact_round_off(problem, 10.0) == pytest.approx(1e-12 * (10.0 * 0.01 * 3.0) ** 2 / 0.5)
    assert contact_round_off(problem, 0.0) == 0.0 and contact_round_off(problem, np.nan) == 0.0
    free = prepare(vc.Model(np.eye(1), np.eye(1)), [], np.zeros(1), np.ones(1), 1.0, 0.01)
    assert contact_round_off(free, 10.0) == 0.0

    from strategies import regression_system
    apex = regression_system("thin_wedge_apex_held_by_large_forces")
    with warnings.catch_warnings():
        warnings.simplefilter("error", vc.EnergyGrowthWarning)
        res = apex.run(beta0=0.5, beta1=0.5)
    assert np.nanmax(res.normal_force) > 5e3 and res.stats["energy_growth"] < 1e-3

    from vibrocontact.test_problems import bar_on_wall
    model, contacts, u0, v0, t_end = bar_on_wall(elements=10, speed=1.0, t_end=4.0)
    res = vc.integrate(model, contacts, u0, v0, t_end, 1e-3)
    bar = prepare(model, contacts, u0, v0, t_end, 1e-3)
    assert contact_round_off(bar, np.nanmax(np.abs(res.normal_force))) < 1e-12
