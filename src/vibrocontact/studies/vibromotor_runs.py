"""The vibromotor chapter's loops over runs: the integrator maps over the contact angle and
the model size, and the models compared. Angles in degrees, times in seconds."""
from __future__ import annotations

import importlib
import warnings

from ..result import ContactWarning

VM = importlib.import_module("vibrocontact.scenes.vibromotor")

#: Contact angles [deg] and model sizes (elements; 0: the mass on a spring) of the maps.
MAP_ANGLES = (-20, -15, -10, -5, 0, 5, 10, 20)
MAP_SIZES = (0, 1, 2, 4, 6, 8, 12)


def integrator_maps(angles=MAP_ANGLES, sizes=MAP_SIZES) -> dict:
    """:func:`vibrocontact.scenes.vibromotor.integrator_map` at the paper's 500 steps over
    10 periods and at the scene's default resolution: ``{label: map}``. A ContactWarning is
    raised as an error inside the map, which records it (no warning reaches the page)."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", ContactWarning)
        return {"500 steps over 10 T": VM.integrator_map(angles, sizes, steps=500, span=10.0),
                f"{VM.DEFAULT_STEPS} over {VM.DEFAULT_SPAN:g} T":
                    VM.integrator_map(angles, sizes, steps=VM.DEFAULT_STEPS)}


def model_comparison(phis_deg=(0.0, None), elements=(0, 6)) -> dict:
    """The link step of the mass-on-springs model and of the 6-element rod at each contact
    angle [deg] (``None``: the scene's default angle): ``{phi_deg: (step, step)}``."""
    import math

    out = {}
    for phi in phis_deg:
        phi = VM.DEFAULT_PHI_DEG if phi is None else phi
        out[float(phi)] = tuple(VM.vibromotor(elements=e, phi=math.radians(phi)).link_step
                                for e in elements)
    return out
