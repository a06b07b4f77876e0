"""The multi-contact section's convergence studies (loops over :mod:`vibrocontact.
multi_contact`'s cases): the wedge (dimensionless units) and the landing frame (SI: s, m)."""
from __future__ import annotations

from .. import multi_contact as mc

#: Time steps of the wedge study.
WEDGE_DTS = (0.02, 0.01, 0.005, 0.0025)
#: Time steps [s] of the frame study and of its references (4 times finer than the finest).
FRAME_DTS = (1e-3, 5e-4, 2.5e-4)
FRAME_REFERENCE_DT = 6.25e-5
#: Siconos' steps and reference [s]: the same rule (reference 4 times finer than the finest
#: step), one rung shorter, because its runs are much dearer than ours and the book builds in
#: a time budget (its reference alone at 1/16 ms takes longer than all of ours).
SICONOS_DTS = FRAME_DTS[:2]
SICONOS_REFERENCE_DT = 1.25e-4


def wedge_convergence(dts=WEDGE_DTS, history_dt: float = 0.005) -> dict:
    """The wedge with the constraint family and with Moreau-Jean at each step:
    ``{"dts", "constraint": [case], "moreau-jean": [case], "history": case at
    history_dt}`` (cases as :func:`vibrocontact.multi_contact.wedge_case` returns them)."""
    return {"dts": list(dts), "constraint": [mc.wedge_case(dt) for dt in dts],
            "moreau-jean": [mc.wedge_case(dt, method="moreau-jean") for dt in dts],
            "history": mc.wedge_case(history_dt)}


def frame_convergence(pairs: int = 8, dts=FRAME_DTS, reference_dt: float = FRAME_REFERENCE_DT,
                      siconos_dts=SICONOS_DTS,
                      siconos_reference_dt: float = SICONOS_REFERENCE_DT) -> dict:
    """The frame landing with ``pairs`` pairs, ours at ``dts`` against our reference at
    ``reference_dt`` and Siconos' Moreau-Jean at ``siconos_dts`` against its own reference
    at ``siconos_reference_dt``: ``{"dts", "reference", "runs", "errors", "siconos_dts",
    "siconos_reference", "siconos", "siconos_errors", "moreau_jean"}`` (the Siconos entries
    ``None`` when it is not installed). ``moreau_jean``: our ``method="moreau-jean"``, Siconos'
    scheme, at ``siconos_dts`` (the best of three timed runs each), with ``apart``, the
    relative distance of its outputs from Siconos' at the same step."""
    ref = mc.frame_case(pairs, reference_dt)
    runs = [mc.frame_case(pairs, dt, reference=ref) for dt in dts]
    sic_ref = mc.siconos_frame(pairs, siconos_reference_dt)
    sic = [mc.siconos_frame(pairs, dt) for dt in siconos_dts] if sic_ref is not None else None
    same = None
    if sic is not None:
        same = []
        for dt, s in zip(siconos_dts, sic):
            mj = min((mc.frame_case(pairs, dt, method="moreau-jean") for _ in range(3)),
                     key=lambda o: o["us_per_step"])
            same.append(dict(dt=dt, us_per_step=mj["us_per_step"],
                             apart=mc.frame_error(mj, s)))
    return dict(dts=list(dts), reference=ref, runs=runs, errors=[r["error"] for r in runs],
                siconos_dts=list(siconos_dts), siconos_reference=sic_ref, siconos=sic,
                siconos_errors=None if sic is None else
                [mc.frame_error(s, sic_ref) for s in sic], moreau_jean=same)


#: Time steps [s] of the slope study.
SLOPE_DTS = (4e-3, 2e-3, 1e-3, 5e-4)


def slope_convergence(dts=SLOPE_DTS) -> list[dict]:
    """The block launched up the slope at each step (:func:`vibrocontact.multi_contact.
    slope_case`)."""
    return [mc.slope_case(dt) for dt in dts]
