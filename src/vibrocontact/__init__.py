"""vibrocontact: dynamics of elastic structures with contact, friction and impact.

A small solver after R. Barauskas, "Direct numerical integration of the dynamics
equations of elastic mechanical systems with unilateral kinematic constraints. III",
Vibrotechnika 67 (Kaunas, 1992).
"""
from ._numba_cache import keep_in_step as _keep_in_step

_keep_in_step()  # before any kernel loads: a cache filled from other sources is removed

from .integrate import integrate  # noqa: E402
from .result import (ContactSolverError, ContactWarning, EnergyGrowthWarning, Result,  # noqa: E402
                     StabilityWarning)
from .model import Contact, Model, SeparableLoad  # noqa: E402

from importlib.metadata import PackageNotFoundError, version as _version  # noqa: E402

try:  # the version is written only in pyproject.toml
    __version__ = _version("vibrocontact")
except PackageNotFoundError:  # a source tree that was never installed
    __version__ = "0+unknown"
__all__ = ["Model", "Contact", "SeparableLoad", "integrate", "Result",
           "ContactSolverError", "ContactWarning", "EnergyGrowthWarning", "StabilityWarning"]
