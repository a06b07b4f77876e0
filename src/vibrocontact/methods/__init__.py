"""The method families behind ``integrate(..., method=...)``: name -> runner(problem, **options).

Each family is a :class:`vibrocontact.driver.Family` (its name and its set-up), run by the one
driver, :func:`vibrocontact.driver.drive`; adding a family is a module and a line below.

* ``"constraint"``: family 1, the paper's method (GN22 + Lagrange multipliers + active set).
* ``"coulomb-plus"``: family 4, the same set-up and loop for Coulomb friction plus the
  continuous part (13)/(20), set on each pair with ``Contact(friction_gamma=...)``; it refuses
  a problem in which no pair has one.
* ``"arctan"``: family 2, regularised Coulomb (3') by Newton (penalty normal force).
* ``"penalty"``: family 3, penalty normal law + spring-dashpot friction (6) by Newton.
* ``"moreau-jean"``: family 5, Moreau-Jean time stepping (impulses, friction cone per pair).
"""
from . import arctan, constraint, moreau_jean, penalty
from ..result import EnergyGrowthWarning  # noqa: F401  (re-exported: the runners' energy check)

METHODS = {
    "constraint": constraint.run,
    "coulomb-plus": constraint.PLUS_FAMILY,
    "arctan": arctan.run,
    "penalty": penalty.run,
    "moreau-jean": moreau_jean.run,
}
