"""Codes of a contact pair's state, shared by every method family, the reference solvers and
the scenes: ``OPEN`` (no contact force), ``STICK`` (no slip; the tangential force is whatever
holds it, inside the friction cone) and ``SLIP`` (the force on the cone, opposing the slip).

Plain module-level integers: numba reads them as compile-time constants, so the compiled
kernels import them from here too.
"""
OPEN, STICK, SLIP = 0, 1, 2
