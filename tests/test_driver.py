"""The one driver of a run: a family is a name and a set-up; the driver does the rest."""
from __future__ import annotations

import warnings

import numpy as np
import pytest

import vibrocontact as vc
from vibrocontact.driver import DRIVER_OPTIONS, Family
from vibrocontact.methods import METHODS, moreau_jean
from vibrocontact.result import EnergyGrowthWarning, StabilityWarning
from vibrocontact.warmup import family_problem


def test_a_family_of_ones_own_runs_through_integrate_with_the_same_result():
    model, pairs, options = family_problem("moreau-jean", 3)
    mine = Family("my-moreau-jean", moreau_jean.setup)
    args = (model, pairs, np.zeros(3), 0.5 * np.ones(3), 1.0, 0.01)
    ours, theirs = vc.integrate(*args, method="moreau-jean"), vc.integrate(*args, method=mine)
    assert np.array_equal(ours.u, theirs.u) and np.array_equal(ours.normal_impulse,
                                                                  theirs.normal_impulse)
    assert theirs.stats["method"] == "my-moreau-jean"
    with pytest.raises(TypeError, match="method='my-moreau-jean' has no option 'beta0'; its "
                                        "options are theta, restitution"):
        vc.integrate(*args, method=mine, beta0=0.5)


@pytest.mark.parametrize("name", sorted(METHODS))
def test_every_family_has_the_driver_options_and_the_common_stats(name):
    runner = METHODS[name]
    assert isinstance(runner, Family)
    model, pairs, options = family_problem(name, 3)
    res = vc.integrate(model, pairs, np.zeros(3), 0.5 * np.ones(3), 0.5, 0.01, method=name,
                       stop_at_rest=0.2, energy_tolerance=0.5, **options)
    for key in ("method", "steps", "iterations", "wall_time", "setup_time", "us_per_step",
                "bandwidth", "contact_solver_iterations", "lemke_pivots",
                "impulse_level_resolutions", "energy_growth"):
        assert key in res.stats, (name, key)
    if isinstance(runner, Family):
        assert set(DRIVER_OPTIONS) <= set(runner.options())


@pytest.mark.parametrize("method, options", [("penalty", dict(normal_stiffness=1e4)),
                                             ("arctan", {}), ("moreau-jean", {}),
                                             ("constraint", {}), ("coulomb-plus", {})])
def test_warnings_of_a_run_point_at_the_caller_of_integrate(method, options):
    """A StabilityWarning (explicit GN22 beyond its limit) and the EnergyGrowthWarning that
    follows name this file, not a frame inside the package (family 4's set-up adds a frame)."""
    model = vc.Model(M=[[1.0]], K=[[1.0]])
    pairs = [vc.Contact(normal=[1.0], gap=5.0)] if "normal_stiffness" in options else []
    if method == "coulomb-plus":  # no energy check: the falling branch of (20) can feed energy
        pairs = [vc.Contact(tangent=[1.0], friction=0.1, normal_force=1.0, friction_gamma=0.3)]
    scheme = dict(theta=0.5) if method == "moreau-jean" else dict(beta0=0.0)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        vc.integrate(model, pairs, [1.0], [0.0], 60.0, 2.05 if method != "moreau-jean" else 0.3,
                     method=method, energy_tolerance=0.0 if method == "moreau-jean" else 0.01,
                     **scheme, **options)
    ours = [w for w in caught if issubclass(w.category, (StabilityWarning, EnergyGrowthWarning))]
    if method == "moreau-jean":  # theta = 1/2 is stable: a round-off rise (7e-15) above 0
        assert [w.category for w in ours] == [EnergyGrowthWarning]
    elif method == "coulomb-plus":
        assert {w.category for w in ours} == {StabilityWarning}
    else:
        assert {w.category for w in ours} == {StabilityWarning, EnergyGrowthWarning}
    assert all(w.filename == __file__ for w in ours), [(w.category, w.filename) for w in ours]
