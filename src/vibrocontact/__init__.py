"""vibrocontact: dynamics of elastic structures with contact, friction and impact.

A small solver after R. Barauskas, "Direct numerical integration of the dynamics
equations of elastic mechanical systems with unilateral kinematic constraints. III",
Vibrotechnika 67 (Kaunas, 1992).
"""
from .integrate import integrate
from .result import (ContactSolverError, ContactWarning, EnergyGrowthWarning, Result,
                     StabilityWarning)
from .model import Contact, Model, SeparableLoad

__version__ = "0.2.0"
__all__ = ["Model", "Contact", "SeparableLoad", "integrate", "Result",
           "ContactSolverError", "ContactWarning", "EnergyGrowthWarning", "StabilityWarning"]
