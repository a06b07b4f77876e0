"""The speed targets, measured in one run, printed as ONE table.

    .venv/bin/python benchmarks/targets.py            # the peers over their full sweeps (minutes)
    .venv/bin/python benchmarks/targets.py --quick    # the book's build subset (under a minute)
    .venv/bin/python benchmarks/targets.py --json out.json

Targets:

1. default UKP scene (20 elements, burst and coast to rest): simulate time <= 16 ms;
2. time per step at 21 DOF <= 2 us;
3. cost linear in the number of DOFs up to 1000 DOFs (log-log slope of time per step);
4. on the UKP step and the bar (contact duration, rebound velocity), at matched errors 1e-2,
   1e-3 and 1e-4, the paper's method takes >= 30x less CPU time than the best solve_ivp
   configuration (LSODA, Radau or BDF with the analytic Jacobian and a lean right-hand side,
   each alpha and rtol of the sweep: the cheapest that reaches the error);
5. ... and >= 6x less than Siconos Moreau-Jean (bar and Coulomb oscillator; skipped with a
   message if Siconos is absent).

Matched error: for a target error, each solver's cost is the CPU time of its cheapest *measured*
point among the runs from whose knob (dt, rtol) on every tighter run stays within the target
(:func:`vibrocontact.work_precision.cost_at_error`; nothing interpolated, nothing read from a
cache); the ratio is of those times. Every time is the integration's own (set-up and JIT
excluded), best of ``--repeat`` runs, one thread. The peers' configuration is printed with the
table.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # one thread for every solver

import numpy as np  # noqa: E402

import vibrocontact  # noqa: E402
from vibrocontact import scenes  # noqa: E402
from vibrocontact import work_precision as wp  # noqa: E402

#: quantity -> (accuracies, whether Siconos has the case)
CHECKED = {"ukp_psi_max": (wp.RATIO_TARGETS, False), "bar_duration": (wp.RATIO_TARGETS, True),
           "bar_rebound": (wp.RATIO_TARGETS, True), "coulomb_stop": (wp.TARGETS, True)}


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


def measure_peers(quantity: str, quick: bool, repeat: int, siconos: bool) -> dict:
    """The paper's method (build subset) and the peers (full sweep, or the build subset)."""
    labels = [label for label, family, _ in wp.family_variants(quantity)
              if family in ("constraint", "solve_ivp") or (siconos and family == "siconos")]
    if quick:
        build, _ = wp.build_variants(quantity)
        labels = [x for x in labels if x in build]
    _, knobs = wp.build_variants(quantity)
    own = {"constraint": knobs["constraint"]}
    return wp.measure(quantity, variants=labels, repeat=repeat, progress=False,
                      knobs=knobs if quick else own)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--quick", action="store_true", help="the book's build subset only")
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
    scaling = wp.per_step_costs(dofs=(21, 51, 101, 201, 501, 1001), repeat=max(a.repeat // 2, 1),
                                siconos=False)
    row("cost linear in DOF (21..1001): log-log slope of us/step", f"{scaling['slope']:.2f}",
        "<= 1.15", scaling["slope"] <= 1.15,
        ", ".join(f"{n}: {t:.2f} us" for n, t in zip(scaling["dofs"], scaling["ours"])))

    sic_ok, sic_reason = wp.siconos_available()
    for q, (accuracies, has_siconos) in CHECKED.items():
        m = measure_peers(q, a.quick, a.repeat, sic_ok and has_siconos)
        for r in wp.peer_ratios(m, accuracies):
            t = r["target"]
            if not np.isfinite(r["default_cpu"]):
                row(f"{q} @ {t:g}: best solve_ivp / paper", "paper's method never reaches it",
                    ">= 30x", False)
            elif r["solve_ivp"] is None:
                best = min((np.nanmin(c.error) for c in m["curves"] if c.family == "solve_ivp"
                            and c.error.size), default=np.nan)
                # not a pass: a larger alpha than the sweep's would get there, at a cost
                row(f"{q} @ {t:g}: best solve_ivp / paper",
                    f"solve_ivp never reaches it (best {best:.2g})", ">= 30x", None,
                    f"paper {r['default_cpu'] * 1e3:.3g} ms; alpha <= "
                    f"{max(wp.SOLVE_IVP_ALPHAS):g} in the sweep")
            else:
                ratio = r["solve_ivp_ratio"]
                row(f"{q} @ {t:g}: best solve_ivp / paper", f"{ratio:.1f}x", ">= 30x",
                    ratio >= 30, f"paper {r['default_cpu'] * 1e3:.3g} ms, {r['solve_ivp']} "
                    f"{r['solve_ivp_cpu'] * 1e3:.3g} ms")
            if not has_siconos:
                continue
            if not sic_ok:
                row(f"{q} @ {t:g}: Siconos / paper", "skipped", ">= 6x", None, sic_reason)
                continue
            ratio = r["siconos_ratio"]
            row(f"{q} @ {t:g}: Siconos MJ / paper",
                f"{ratio:.1f}x" if np.isfinite(ratio) else "not reached", ">= 6x",
                bool(np.isfinite(ratio) and ratio >= 6),
                f"paper {r['default_cpu'] * 1e3:.3g} ms, {r['siconos']} "
                f"{r['siconos_cpu'] * 1e3:.3g} ms" if np.isfinite(ratio) else "")

    print(f"vibrocontact {vibrocontact.__version__} | {mach['platform']} | CPU: {mach['cpu']} "
          f"({mach['cores']} cores) | Python {mach['python']} | "
          f"{'Siconos: ' + sic_reason if sic_ok else 'Siconos absent: ' + sic_reason} | "
          f"{'build subset' if a.quick else 'peers over their full sweeps'}")
    print(f"solve_ivp peers: {wp.SOLVE_IVP_CONFIGURATION}")
    print(f"Siconos peer: {wp.SICONOS_CONFIGURATION}")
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
