"""The frame landing flat on a floor, 8 to 128 frictional pairs: cost per step, contact-solver
work and CPU at equal accuracy against Siconos' Moreau-Jean, measured in one run, ONE table.

    .venv/bin/python benchmarks/frame_landing.py                  # 8, 16, 32, 64, 128 pairs
    .venv/bin/python benchmarks/frame_landing.py --pairs 8 64     # a subset
    .venv/bin/python benchmarks/frame_landing.py --quick          # coarse sweeps (minutes)

The scene is :mod:`vibrocontact.scenes.frame_landing` (a free 1 m frame dropped 5 cm, tilted
0.02 rad, sliding at 0.5 m/s, k_f = 0.3, 0.6 s). Accuracy: the error of a run is the larger of
the relative errors of the landing's rebound (the centre of mass's highest point after the
landing) and of the final position of the centre of mass, each solver against its OWN fine-dt
reference (dt_min / 4), so neither is judged by the other's bias; the two references' distance is
printed too (both schemes converge to the same motion). Equal accuracy: for the target error
(``--target``, default 1e-2) each solver's cost is the CPU time (us per step x steps, the time
loop only, one BLAS thread) of its cheapest measured point among the runs from whose dt on every
finer one stays within the target (``vibrocontact.work_precision.cost_at_error``: nothing
interpolated). The
scene is passive: a sweep in which any run's mechanical energy rises over its running minimum by
more than ``ENERGY_RISE_LIMIT`` of the energy dissipated is shown as UNPHYSICAL and not costed.

Siconos: Debian's python3-siconos under /usr/bin/python3 (``vibrocontact/siconos_peer.py --case
frame``): MoreauJeanOSI(theta = 1/2), NewtonImpactFrictionNSL(e = 0, mu), FrictionContact(2) by
NSGS at tolerance 1e-9 (its Lemke for 2-D friction disagrees with NSGS from 16 pairs up on this
scene; a looser NSGS tolerance moves the final position by 1e-3). Without Siconos its columns are
skipped with a message. The goal: at 64 pairs, at least 3x less CPU than Siconos at equal accuracy.

Same scheme: our ``method="moreau-jean"`` (theta = 1/2, plastic impact, Coulomb) is Siconos'
scheme; at each dt the table gives the largest relative distance between the two runs' outputs
and the ratio of their CPU. Where the outputs agree at every dt (to 1e-6), every target error
costs both the same dt, so that ratio is the ratio at equal accuracy without any reference: it
holds even where neither sweep converges (the landing's outputs do not converge in dt for either
scheme on this scene; see the errors per dt).
"""
from __future__ import annotations

import argparse
import math
import os
import platform
import sys
import time
import warnings

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # one thread for every solver

import numpy as np  # noqa: E402

import vibrocontact  # noqa: E402
from vibrocontact import multi_contact as mc  # noqa: E402
from vibrocontact import work_precision as wp  # noqa: E402
from vibrocontact.scenes import frame_landing as fl  # noqa: E402

DTS = (4e-3, 2e-3, 1e-3, 5e-4, 2.5e-4)
#: relative energy rise (see frame_landing.energy_rise) beyond which a run counts as unphysical
ENERGY_RISE_LIMIT = 1e-6
#: largest relative distance of our Moreau-Jean outputs from Siconos' at the same dt for the
#: CPU ratio at equal dt to count as one at equal accuracy
SAME_SCHEME_AGREEMENT = 1e-6
QUICK_DTS = (4e-3, 2e-3, 1e-3)


def progress(msg: str) -> None:
    print(f"  [{time.strftime('%H:%M:%S')}] {msg}", file=sys.stderr, flush=True)


def sweep_ours(pairs: int, dts, repeat: int, method: str = "constraint"):
    """One of our methods over the dts and its reference; per dt (error, cpu s, us/step,
    counters per step, the outputs)."""
    scene = fl.frame_landing(pairs)
    fl.run(scene, dts[0], method=method)  # compile / warm the caches outside the timing
    ref = fl.run(scene, dts[-1] / 4, method=method)
    rows = []
    for dt in dts:
        best = None
        for _ in range(repeat):
            out = fl.run(scene, dt, method=method)
            if best is None or out["us_per_step"] < best["us_per_step"]:
                best = out
        counters = {k: v / best["steps"] for k, v in fl.solver_counters(best["stats"]).items()}
        rows.append(dict(dt=dt, error=mc.frame_error(best, ref), us=best["us_per_step"],
                         cpu=1e-6 * best["us_per_step"] * best["steps"], counters=counters,
                         rise=max(best["energy_rise"], ref["energy_rise"]), out=best))
        progress(f"ours ({method}) {pairs} pairs dt {dt:g}: error {rows[-1]['error']:.2e}, "
                 f"{best['us_per_step']:.1f} us/step")
    return rows, ref


def sweep_siconos(pairs: int, dts, repeat: int):
    """Siconos over the dts, then its reference (the dearest run: where it times out the
    errors are NaN, the runs still count for the same-scheme comparison). ``(None, None)``
    when no run could be made."""
    rows = []
    for dt in dts:
        out = mc.siconos_frame(pairs, dt, repeat=repeat)
        if out is None:
            progress(f"Siconos {pairs} pairs dt {dt:g}: no run (unavailable or timed out)")
            break
        rows.append(dict(dt=dt, us=out["us_per_step"],
                         cpu=1e-6 * out["us_per_step"] * out["steps"], out=out))
        progress(f"Siconos {pairs} pairs dt {dt:g}: {out['us_per_step']:.1f} us/step")
    if not rows:
        return None, None
    ref = mc.siconos_frame(pairs, dts[-1] / 4, repeat=1) if len(rows) == len(dts) else None
    for r in rows:
        r["error"] = mc.frame_error(r["out"], ref) if ref is not None else math.nan
    return rows, ref


def same_scheme(ours_mj, sic):
    """Per dt both ran: the largest relative distance of the two Moreau-Jean runs' outputs and
    Siconos' CPU over ours; ``(distance, smallest ratio, dts compared)`` over those dts (NaN,
    NaN, 0 if none)."""
    by_dt = {r["dt"]: r for r in ours_mj}
    pairs = [(by_dt[r["dt"]], r) for r in (sic or []) if r["dt"] in by_dt]
    if not pairs:
        return math.nan, math.nan, 0
    apart = max(mc.frame_error(o["out"], s["out"]) for o, s in pairs)
    return apart, min(s["cpu"] / o["cpu"] for o, s in pairs), len(pairs)


def at_1ms(rows, default=None):
    """The row of a sweep at dt = 1e-3 (the table's per-step column), else ``default``."""
    return next((r for r in rows if math.isclose(r["dt"], 1e-3)), default)


def cost(rows, target):
    return wp.cost_at_error([r["error"] for r in rows], [r["cpu"] for r in rows], target,
                            [r["dt"] for r in rows])


def ms(seconds: float) -> str:
    """CPU time in ms, or why there is none (the sweep never reached the target)."""
    return f"{1e3 * seconds:.3g}" if np.isfinite(seconds) else "not reached"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--pairs", type=int, nargs="+", default=list(fl.PAIR_COUNTS))
    ap.add_argument("--target", type=float, default=1e-2, help="relative error (default 1e-2)")
    ap.add_argument("--repeat", type=int, default=3, help="timed runs per point (best of)")
    ap.add_argument("--quick", action="store_true", help=f"dts {QUICK_DTS} only")
    ap.add_argument("--no-siconos", action="store_true")
    a = ap.parse_args(argv)
    if any(p < 2 for p in a.pairs) or a.repeat < 1 or not a.target > 0:
        ap.error("need --pairs >= 2, --repeat >= 1, --target > 0")
    dts = QUICK_DTS if a.quick else DTS
    have_siconos, why = (False, "--no-siconos") if a.no_siconos else wp.siconos_available()
    warnings.simplefilter("ignore")  # warnings are counted in the table, not printed
    results = []
    for pairs in a.pairs:
        try:
            ours, ref_ours = sweep_ours(pairs, dts, a.repeat)
            failure = ""
        except Exception as exc:  # a solver error is a result of this benchmark: shown
            ours, ref_ours, failure = None, None, f"{type(exc).__name__}: {exc}"[:120]
        try:
            ours_mj, _ = sweep_ours(pairs, dts, a.repeat, method="moreau-jean")
        except Exception as exc:
            ours_mj = None
            progress(f"ours (moreau-jean) {pairs} pairs failed: {type(exc).__name__}: {exc}")
        sic, ref_sic = sweep_siconos(pairs, dts, 1) if have_siconos else (None, None)
        results.append((pairs, ours, ref_ours, sic, ref_sic, failure, ours_mj))

    print(f"Frame landing flat on a floor: vibrocontact {vibrocontact.__version__} "
          f"(method='constraint') against Siconos Moreau-Jean; {platform.processor() or '?'}, "
          f"{os.cpu_count()} cores, one BLAS thread; dts {', '.join(f'{d:g}' for d in dts)} s; "
          f"target error {a.target:g}")
    if not have_siconos:
        print(f"Siconos columns skipped: {why}")
    head = ("| pairs | us/step (dt=1e-3) | solver work per step | energy rise "
            "| CPU at target (ms) | Siconos us/step | Siconos CPU at target (ms) | Siconos / ours "
            "| refs apart | ours MJ us/step | MJ vs Siconos: outputs apart | Siconos / ours MJ |")
    print(head)
    print("|---" * 12 + "|")
    for pairs, ours, ref_ours, sic, ref_sic, failure, ours_mj in results:
        apart_mj, ratio_mj, _ = same_scheme(ours_mj or [], sic)
        mj_at = at_1ms(ours_mj or [])
        mj_cols = (f"{mj_at['us']:.0f}" if mj_at else "-",
                   f"{apart_mj:.1e}" if np.isfinite(apart_mj) else "-",
                   f"{ratio_mj:.3g}" if np.isfinite(ratio_mj) else "-")
        if ours is None:
            print(f"| {pairs} | failed: {failure} | | | | | | | | " + " | ".join(mj_cols) + " |")
            continue
        at = at_1ms(ours, ours[-1])
        work = ", ".join(f"{k} {v:.2f}" for k, v in at["counters"].items()) or "-"
        # a passive scene: a run whose energy rose beyond round-off is not a result
        rise = max(r["rise"] for r in ours)
        unphysical = rise > ENERGY_RISE_LIMIT
        work += f" | {rise:.1e}" + (" UNPHYSICAL" if unphysical else "")
        c_ours = math.nan if unphysical else cost(ours, a.target)
        if sic:
            s_at = at_1ms(sic, sic[-1])
            c_sic = cost(sic, a.target)
            ratio = c_sic / c_ours if np.isfinite(c_sic) and np.isfinite(c_ours) else math.nan
            apart = mc.frame_error(ref_sic, ref_ours) if ref_sic is not None else math.nan
            print(f"| {pairs} | {at['us']:.1f} | {work} | {ms(c_ours)} | {s_at['us']:.0f} "
                  f"| {ms(c_sic)} | {ratio:.3g} | {apart:.1e} | " + " | ".join(mj_cols) + " |")
        else:
            print(f"| {pairs} | {at['us']:.1f} | {work} | {ms(c_ours)} | - | - | - | - | "
                  + " | ".join(mj_cols) + " |")
    print(f"energy rise: largest rise of the mechanical energy over its running minimum, over "
          f"the energy dissipated, at any dt or the reference; above {ENERGY_RISE_LIMIT:g} the "
          f"row's cost is not counted")
    print("errors per dt, each against its own reference (ours | ours MJ | Siconos):")
    for pairs, ours, _, sic, _, _, ours_mj in results:
        e_o = " ".join(f"{r['error']:.1e}" for r in ours) if ours else "-"
        e_m = " ".join(f"{r['error']:.1e}" for r in ours_mj) if ours_mj else "-"
        e_s = " ".join(f"{r['error']:.1e}" for r in sic) if sic else "-"
        print(f"  {pairs:4d} pairs: {e_o} | {e_m} | {e_s}")
    goal = next((r for r in results if r[0] == 64), None)
    if goal and goal[1] and goal[3]:
        unphysical = max(r["rise"] for r in goal[1]) > ENERGY_RISE_LIMIT
        ratio = math.nan if unphysical else cost(goal[3], a.target) / cost(goal[1], a.target)
        verdict = ("NOT met: our runs raise the energy (unphysical)" if unphysical else
                   "undecided (a sweep did not reach the target: use finer dts or a larger "
                   "--target)" if not np.isfinite(ratio) else "met" if ratio >= 3 else "NOT met")
        print(f"goal at 64 pairs, method='constraint' (>= 3x less CPU than Siconos at equal "
              f"accuracy, each against its own reference): {ratio:.3g}x -> {verdict}")
    if goal and goal[6] and goal[3]:
        apart, ratio, compared = same_scheme(goal[6], goal[3])
        verdict = ("undecided: the two Moreau-Jean runs do not agree to 1e-6 at every dt"
                   if not apart <= SAME_SCHEME_AGREEMENT else "met" if ratio >= 3 else "NOT met")
        print(f"goal at 64 pairs, method='moreau-jean' (the same scheme: outputs {apart:.1e} "
              f"apart at each of the {compared} dts both ran, so equal accuracy at equal dt): "
              f"{ratio:.3g}x less CPU (the smallest ratio) -> {verdict}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
