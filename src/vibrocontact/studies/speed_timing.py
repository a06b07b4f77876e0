"""The speed chapter's measurements and the sentences it writes from them.

:func:`measure_build` times every quantity of :mod:`vibrocontact.work_precision` on its build
subset (CPU seconds, measured now, never cached); the ``*_text`` functions turn the measured
numbers into the chapter's conclusions, so that no number or comparison is typed by hand.
"""
from __future__ import annotations

import time
import warnings

import numpy as np

from .. import __version__
from .. import work_precision as wp
from ..plotting import FAMILY_NAMES

#: Shown where Siconos could not run on the machine that built the page.
ABSENT = "**not available on the machine that built this page**"


def build_header() -> tuple[str, bool, str]:
    """``(Markdown line naming the machine and the Siconos status, siconos_ok, why)``."""
    machine = wp.machine()
    ok, why = wp.siconos_available()
    text = (f"Built on: {machine['cpu']}, {machine['cores']} cores, {machine['platform']}, "
            f"Python {machine['python']}, vibrocontact {__version__}. Siconos: "
            + (why if ok else f"{ABSENT} ({why})."))
    return text, ok, why


def measure_build(quantities=wp.QUANTITIES, repeat: int = 3) -> dict:
    """Every quantity's build subset (:func:`vibrocontact.work_precision.measure`), timed
    now. The unstable corners (energy growth, ...) warn; those runs are recorded as failed
    (listed by :func:`vibrocontact.work_precision.failures`), so their warnings are muted.
    Returns ``{"measurements", "seconds" (wall time of the whole measurement), "runs"}``."""
    start = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        measurements = {q: wp.measure(q, subset="build", progress=False, repeat=repeat)
                        for q in quantities}
    runs = sum(c.error.size + len(c.failed) for m in measurements.values()
               for c in m["curves"])
    return dict(measurements=measurements, seconds=time.perf_counter() - start, runs=runs)


def _listing(counts) -> str:
    ordered = sorted(counts.items(), key=lambda kv: -kv[1])
    return ", ".join(f"{FAMILY_NAMES.get(f, f)} {k}" for f, k in ordered) or "none"


def cheapest_text(summary: dict) -> str:
    """Which family is cheapest how often (from :func:`~vibrocontact.work_precision.
    cheapest_summary`), and where the paper's method stands."""
    cases, ties, winners = summary["cases"], summary["ties"], summary["winners"]
    paper = winners.get("constraint", 0) + winners.get("coulomb-plus", 0)
    text = (f"Of the {cases} cases reached, the cheapest family is: {_listing(winners)}. "
            f"In {ties} of them another family is within a factor {wp.TIE} (a tie on a "
            f"shared machine); the clear wins are: {_listing(summary['clear'])}. The paper's "
            f"method is the cheapest in {paper} of the {cases}")
    if paper < cases / 2:
        text += (": on these scenes it is not the fastest way to a given accuracy; it earns "
                 "its place by what the other chapters show (positions placed exactly, the "
                 "paper's impact law, the stick/slip states)")
    return text + "."


def _ratios(measurement: dict, family: str) -> str:
    out = []
    for r in wp.peer_ratios(measurement, wp.RATIO_TARGETS):
        x = r[f"{family}_ratio"]
        out.append(f"{r['target']:g}: "
                   + (f"{x:.0f}x" if np.isfinite(x) else "no ratio (not reached)"))
    return ", ".join(out)


def peer_text(measurements: dict, siconos_ok: bool, siconos_why: str) -> str:
    """The cost ratios against ``solve_ivp`` and Siconos, in words."""
    text = ("Against the best `solve_ivp` setting, the paper's method is cheaper on the UKP "
            f"step by {_ratios(measurements['ukp_psi_max'], 'solve_ivp')}; on the bar's "
            f"contact duration by {_ratios(measurements['bar_duration'], 'solve_ivp')}. ")
    if not siconos_ok:
        return text + ("Siconos was not available on the machine that built this page, so "
                       f"its column is empty ({siconos_why}).")
    diff, common = wp.same_scheme_agreement(measurements["coulomb_stop"])
    if common:
        text += ("On the Coulomb oscillator our Moreau–Jean family and Siconos agree to "
                 f"{diff:.1e} at the {common} steps both ran: the same scheme, so the cost "
                 "difference is the implementation's. ")
    return text + ("Against Siconos on the bar's contact duration: "
                   f"{_ratios(measurements['bar_duration'], 'siconos')}.")


def vibromotor_target_text(measurements: dict, target: float = 1e-3,
                           wanted: float = 100.0) -> str:
    """Whether the paper's method is ``wanted`` times cheaper than ``solve_ivp`` on the
    vibromotor at ``target`` error in this build, and why not if it is not."""
    vm = measurements["vibromotor_link_step"]
    ratio = wp.peer_ratios(vm, (target,))[0]["solve_ivp_ratio"]
    if not np.isfinite(ratio):
        return (f"On the vibromotor at {100 * target:g} % one of the two solvers did not "
                "reach the target in this build's subset: no ratio.")
    text = (f"The project's target, the paper's method at least {wanted:g}x cheaper than "
            f"`solve_ivp` at {100 * target:g} % on every quantity, "
            f"{'meets' if ratio >= wanted else 'misses'} it on the vibromotor: "
            f"{ratio:.0f}x in this build.")
    if ratio < wanted:
        own = next(c for c in vm["curves"] if c.label == "constraint")
        i = wp.point_at_error(own.error, own.cpu, target, own.knob)
        per_period = wp.vibromotor_setup().period / own.knob[i]
        text += (" It is missed: the vibromotor run is short and has few events, and "
                 "between them LSODA with the analytic Jacobian takes long steps; the "
                 f"paper's method, first order at its events, needs {per_period:.0f} steps "
                 f"per period for {100 * target:g} %.")
    return text


def per_step_text(scaling: dict) -> str:
    """The cost per step against the DOFs (from :func:`~vibrocontact.work_precision.
    per_step_costs`), and against Siconos where it ran."""
    ours, dofs, sic = scaling["ours"], scaling["dofs"], scaling["siconos"]
    per_dof = ours / dofs * 1e3
    text = (f"Our cost per step grows with slope {scaling['slope']:.2f} in the DOFs "
            f"({ours[0]:.2f} µs at {dofs[0]} DOFs, {ours[-1]:.1f} µs at {dofs[-1]}: "
            f"{per_dof.min():.0f}–{per_dof.max():.0f} ns per DOF and step).")
    both = np.isfinite(sic)
    if not both.any():
        return text + (" Siconos was not available on the machine that built this page "
                       f"({scaling['siconos_reason']}).")
    ratio = sic[both] / ours[both]
    return text + (f" Siconos costs {ratio.min():.0f}–{ratio.max():.0f}x more per step from "
                   f"{dofs[both][0]} to {dofs[both][-1]} DOFs.")


def stability_slopes_text(maps: dict) -> str:
    """The measured slopes of the stability maps against their theory, and where the arctan
    map starts (``maps["arctan"]``: ``dts`` and ``works``, values x dts, as
    :func:`vibrocontact.work_precision.stability_map_data` returns them)."""
    s = {k: d["slope"] for k, d in maps.items()}
    arctan = maps["arctan"]
    dts, first = arctan["dts"], arctan["works"][:, 0]
    below = dts[0] ** 2 / dts[1]  # the step before the first of its geometric grid
    start = (f"The arctan map starts at $\\Delta t$ = {dts[0]:.1e}, where "
             + (f"every $\\alpha$ of the map works, as it does at the grid's step below, "
                f"{below:.0e} (left out for its cost; the package's tests check it): the map "
                "shows where each $\\alpha$ stops working. " if first.all() else
                f"{np.count_nonzero(~first)} of its $\\alpha$ already fail. "))
    return (start + "Measured log–log slopes of the largest stable step: arctan "
            f"{s['arctan']:.2f} against $\\alpha$ (theory −1), penalty {s['penalty']:.2f} "
            f"against $k_N$ (theory −1/2), explicit {s['explicit']:.2f} against the number "
            "of elements (theory −1). The explicit scheme and the stiff regularisations pay "
            "for accuracy twice; the constraint method and Moreau–Jean, unconditionally "
            "stable and without a stiff contact law, do not.")
