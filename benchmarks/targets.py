"""The issue's speed targets, measured in one run, printed as ONE table.

    .venv/bin/python benchmarks/targets.py            # full (a few minutes)
    .venv/bin/python benchmarks/targets.py --quick    # fewer points on the curves
    .venv/bin/python benchmarks/targets.py --json out.json

Targets (issue "Speed against accuracy"):

1. default UKP scene (20 elements, burst and coast to rest): simulate time <= 16 ms;
2. time per step at 20 DOF <= 2 us;
3. cost linear in the number of DOFs up to 1000 DOFs (log-log slope of time per step);
4. at equal accuracy the default method takes >= 100x less CPU time than family 6
   (solve_ivp on the regularised law, its cheapest variant);
5. ... and >= 6x less than Siconos 4.4 Moreau-Jean on the impacting bar (contact duration,
   rebound velocity) and the Coulomb oscillator (skipped with a message if Siconos is absent).

Equal accuracy: for a target error, each solver's work-precision curve (measured here, nothing
read from a cache) is interpolated to the CPU time that reaches it
(:func:`vibrocontact.work_precision.cost_at_error`); the ratio is of those times. Every time is
the integration's own (set-up and JIT excluded), best of ``--repeat`` runs, one thread.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # one thread for every solver

import numpy as np  # noqa: E402

import vibrocontact  # noqa: E402
from vibrocontact import scenes  # noqa: E402
from vibrocontact import work_precision as wp  # noqa: E402

ACCURACY = (1e-2, 1e-3)


def best_of(fn, repeat):
    out = [fn() for _ in range(repeat)]
    return min(out, key=lambda r: r[0])


def ukp_default(repeat):
    """``(simulate time s, integration us/step, steps, psi_max)`` of the default 20-element scene."""
    scenes.ukp(elements=20)  # JIT warm-up

    def one():
        run = scenes.ukp(elements=20)
        return run.wall_time, run.result.stats["us_per_step"], run.result.stats["steps"], \
            run.psi_max
    return best_of(one, repeat)


def dof_scaling(repeat, dofs=(21, 51, 101, 201, 501, 1001)):
    """us per step of the UKP rod (same dt, same burst) against the number of DOFs."""
    per_step = []
    for n in dofs:
        scenes.ukp(elements=n - 1, max_time=40.0)

        def one(n=n):
            r = scenes.ukp(elements=n - 1, max_time=40.0).result.stats
            return r["wall_time"] / r["steps"] * 1e6, r["steps"]
        per_step.append(best_of(one, repeat)[0])
    slope = float(np.polyfit(np.log(dofs), np.log(per_step), 1)[0])
    return np.array(dofs), np.array(per_step), slope


def quick_knobs(quantity):
    """Fewer points for --quick (the same families)."""
    k = {}
    for label, family, _ in wp.family_variants(quantity):
        full = wp.knob_values(quantity, family)
        k[label] = full[::2] if full.size > 5 else full
    return k


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--quick", action="store_true")
    p.add_argument("--repeat", type=int, default=5)
    p.add_argument("--json", default=None, help="also write the measurements here")
    a = p.parse_args(argv)
    t_start = time.perf_counter()
    mach = wp.machine()
    rows = []

    def row(target, measured, limit, ok, note=""):
        rows.append(dict(target=target, measured=measured, limit=limit,
                         status="PASS" if ok else ("n/a" if ok is None else "FAIL"), note=note))

    wall, us, steps, psi = ukp_default(a.repeat)
    row("UKP default scene (20 el., burst + coast), simulate time", f"{wall * 1e3:.2f} ms",
        "<= 16 ms", wall <= 16e-3, f"{steps} steps, psi_max = {psi:.4f}")
    row("time per step at 21 DOF (UKP, integration only)", f"{us:.2f} us", "<= 2 us", us <= 2.0)
    dofs, per_step, slope = dof_scaling(max(a.repeat // 2, 1))
    row("cost linear in DOF (21..1001): log-log slope of us/step", f"{slope:.2f}",
        "<= 1.15", slope <= 1.15,
        ", ".join(f"{n}: {t:.2f} us" for n, t in zip(dofs, per_step)))

    sic_ok, sic_reason = wp.siconos_available()
    variants = {
        "coulomb_stop": ["constraint", "solve_ivp LSODA alpha=1000", "solve_ivp LSODA alpha=100000",
                         "solve_ivp Radau alpha=1000", "siconos"],
        "bar_duration": ["constraint", "solve_ivp LSODA alpha=1000", "solve_ivp Radau alpha=1000",
                         "siconos"],
        "bar_rebound": ["constraint", "solve_ivp LSODA alpha=1000", "solve_ivp Radau alpha=1000",
                        "siconos"],
        "ukp_psi_max": ["constraint", "solve_ivp LSODA alpha=1000", "solve_ivp LSODA alpha=100000"],
    }
    measurements = {}
    for q, labels in variants.items():
        if not sic_ok:
            labels = [x for x in labels if x != "siconos"]
        m = wp.measure(q, variants=labels, repeat=a.repeat, use_cache=False, progress=False,
                       knobs=quick_knobs(q) if a.quick else None)
        measurements[q] = m
        for target in ACCURACY:
            fam6, cost6 = wp.cheapest_of_family(m, "solve_ivp", target)
            cost1 = wp.cost_at_error(*next((c.error, c.cpu) for c in m["curves"]
                                           if c.label == "constraint"), target)
            if not np.isfinite(cost1):
                row(f"{q} @ error {target:g}: family 6 / default", "default never reaches it",
                    ">= 100x", False)
            elif fam6 is None:
                best = min((np.nanmin(c.error) for c in m["curves"] if c.family == "solve_ivp"
                            and c.error.size), default=math.nan)
                row(f"{q} @ error {target:g}: family 6 / default",
                    f"family 6 never reaches it (best {best:.2g})", ">= 100x", True,
                    f"default: {cost1 * 1e3:.3g} ms")
            else:
                ratio = cost6 / cost1
                row(f"{q} @ error {target:g}: family 6 / default", f"{ratio:.0f}x",
                    ">= 100x", ratio >= 100,
                    f"default {cost1 * 1e3:.3g} ms, {fam6} {cost6 * 1e3:.3g} ms")
            if q == "ukp_psi_max":
                continue
            if not sic_ok:
                row(f"{q} @ error {target:g}: Siconos / default", "skipped", ">= 6x", None,
                    sic_reason)
                continue
            ratio = wp.speedup(m, "constraint", "siconos", target)
            cs = wp.cost_at_error(*next((c.error, c.cpu) for c in m["curves"]
                                        if c.label == "siconos"), target)
            row(f"{q} @ error {target:g}: Siconos MJ / default",
                f"{ratio:.1f}x" if np.isfinite(ratio) else "not reached", ">= 6x",
                bool(np.isfinite(ratio) and ratio >= 6),
                f"default {cost1 * 1e3:.3g} ms, Siconos {cs * 1e3:.3g} ms")

    print(f"vibrocontact {vibrocontact.__version__} | {mach['platform']} | CPU: {mach['cpu']} "
          f"({mach['cores']} cores) | Python {mach['python']} | "
          f"{'Siconos: ' + sic_reason if sic_ok else 'Siconos absent: ' + sic_reason}")
    w = [max(len(r[k]) for r in rows + [dict(target="target", measured="measured",
                                               limit="limit", status="status")])
         for k in ("target", "measured", "limit", "status")]
    head = f"{'target':<{w[0]}}  {'measured':<{w[1]}}  {'limit':<{w[2]}}  {'status':<{w[3]}}  note"
    print(head)
    print("-" * len(head))
    for r in rows:
        print(f"{r['target']:<{w[0]}}  {r['measured']:<{w[1]}}  {r['limit']:<{w[2]}}  "
              f"{r['status']:<{w[3]}}  {r['note']}")
    print(f"(measured in one run, {time.perf_counter() - t_start:.0f} s)")
    if a.json:
        with open(a.json, "w") as fh:
            json.dump(dict(machine=mach, rows=rows), fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
