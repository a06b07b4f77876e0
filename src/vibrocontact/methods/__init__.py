"""The method families behind ``integrate(..., method=...)``: name -> runner(problem, **options)."""
from . import constraint

METHODS = {
    "constraint": constraint.run,
}
