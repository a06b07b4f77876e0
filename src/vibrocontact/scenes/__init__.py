"""The paper's two worked scenes, each a function returning a plain result with its characteristics.

* :func:`ukp` — the magnetostrictive controlled contact pair (UKP) stepping along a plate.
* :func:`vibromotor` — the free motion of an impact vibromotor.
"""
from .ukp import ukp
from .vibromotor import vibromotor

__all__ = ["ukp", "vibromotor"]
