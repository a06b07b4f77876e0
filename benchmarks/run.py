"""Cost per step of the constraint method on an impacting bar, beside Siconos 4.4 (Moreau–Jean).

    .venv/bin/python benchmarks/run.py [--quick] [--no-siconos] [--targets]

Prints one table: for 1, 10, 20, 100 and 1000 DOF (a free bar, one unilateral contact at its
left end, hitting a rigid wall at unit speed), our microseconds per step (median of repeats, all
in this run), the cost per DOF relative to the 20-DOF case (linear cost keeps it near or below
1), and Siconos' Moreau–Jean on the same bar (``vibrocontact/siconos_peer.py`` in a
``/usr/bin/python3`` subprocess, ``$VIBROCONTACT_SICONOS_PYTHON`` overrides; skipped with a
message if Siconos is absent). Then the share of a warm call spent outside the kernel's loop
(set-up, storage, energy check, Result) for the UKP scene and the 21-DOF bar (target <= 20 %).
Then the first-call costs of the compiled kernel: loading it from numba's on-disk cache and compiling it from scratch
(each in a fresh interpreter), and the time of one widget update of each scene. Last, the
work-precision ratios of the paper's method on the UKP step and the bar (contact duration and
rebound) against the best LSODA setting (analytic Jacobian, lean right-hand side), the best
``solve_ivp`` setting of LSODA/Radau/BDF and Siconos, at matched errors 1e-2, 1e-3 and 1e-4,
from measured points (the book's build subset of :mod:`vibrocontact.work_precision`; ``--full``:
the peers over their full sweeps). ``--targets`` also prints the speed-target table of
``benchmarks/targets.py``.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from vibrocontact.studies import big_models

HERE = Path(__file__).resolve().parent
SIZES = (1, 10, 20, 100, 1000)
TARGET_US_AT_20 = 2.0


def bar_problem(dofs: int):
    """Model, contact and initial state of the impacting bar with ``dofs`` axial DOFs."""
    from vibrocontact import Contact, Model
    from vibrocontact.fe import bar_model

    if dofs == 1:
        M, K = np.array([[1.0]]), np.array([[0.0]])
    else:
        M, K = bar_model(dofs - 1)
    wall = np.zeros(dofs)
    wall[0] = -1.0  # u_0 >= 0
    return Model(M, K), [Contact(normal=wall, gap=0.0)], np.zeros(dofs), np.full(dofs, -1.0)


def our_cost(dofs: int, dt: float, t_end: float, repeat: int) -> float:
    """Median microseconds per step of ``integrate`` (kernel loop only, warm)."""
    from vibrocontact import integrate

    model, contacts, u0, v0 = bar_problem(dofs)
    integrate(model, contacts, u0, v0, 10 * dt, dt)  # warm-up (compiled kernel loaded)
    samples = [integrate(model, contacts, u0, v0, t_end, dt).stats["us_per_step"]
               for _ in range(repeat)]
    return statistics.median(samples)


def siconos_cost(dofs: int, dt: float, t_end: float, repeat: int):
    """Siconos Moreau–Jean microseconds per step on the same bar, or (None, reason)."""
    from vibrocontact._paths import SICONOS_PEER, siconos_python  # $VIBROCONTACT_SICONOS_PYTHON
    python = siconos_python()
    if not os.path.exists(python):
        return None, f"no {python}"
    cmd = [python, str(SICONOS_PEER), "--case", "bar", "--dofs", str(dofs),
           "--dt", repr(dt), "--t-end", repr(t_end), "--repeat", str(repeat)]
    try:
        out = subprocess.run(cmd, capture_output=True, text=True, timeout=900, check=False)
    except subprocess.TimeoutExpired:
        return None, "timed out"
    try:
        data = json.loads(out.stdout.strip().splitlines()[-1])
    except (json.JSONDecodeError, IndexError):
        return None, f"no JSON from siconos_peer.py (exit {out.returncode}): {out.stderr[-200:]}"
    if not data.get("available", True):
        return None, data.get("reason", "siconos unavailable")
    return 1e6 * data["time_per_step_s"], data.get("siconos_package_version", "")


TARGET_OUTSIDE = 0.20  # of a call's time, outside the kernel's loop


def outside_share(repeat: int) -> list[tuple[str, float, float]]:
    """``(case, call ms, share outside the loop)``: medians over ``repeat`` warm calls of the
    UKP scene's ``integrate`` call at its defaults (17 DOF) and of the 21-DOF bar's, against the
    loop's own time (``stats["wall_time"]``). Outside: the set-up, the storage, the energy
    check and the Result."""
    import importlib

    from vibrocontact import integrate

    ukp = importlib.import_module("vibrocontact.scenes.ukp")
    calls = []

    def timed(*a, **k):
        t = time.perf_counter()
        res = integrate(*a, **k)
        calls.append((time.perf_counter() - t, res.stats["wall_time"]))
        return res

    ukp.integrate = timed
    try:
        ukp.ukp()  # warm
        calls.clear()
        for _ in range(repeat):
            ukp.ukp()
    finally:
        ukp.integrate = integrate
    out = [("UKP scene call, 17 DOF", calls)]
    model, contacts, u0, v0 = bar_problem(21)
    for steps in (2000, 20000):
        integrate(model, contacts, u0, v0, 0.01, 1e-3)
        calls = []
        for _ in range(repeat):
            t = time.perf_counter()
            res = integrate(model, contacts, u0, v0, steps * 1e-3, 1e-3)
            calls.append((time.perf_counter() - t, res.stats["wall_time"]))
        out.append((f"bar, 21 DOF, {steps} steps", calls))
    return [(label, 1e3 * statistics.median(c for c, _ in calls),
             statistics.median(1.0 - k / c for c, k in calls)) for label, calls in out]


def widget_update_ms(repeat: int) -> dict:
    """Median milliseconds of one slider move of each scene's live widget at its defaults: the
    very callback the chapter's sliders run (simulation, update of the kept figure, PNG of the
    redrawn canvas). ``benchmarks/widgets.py`` measures the same moves, splits them into their
    parts and compares them with earlier ways of drawing the figure."""
    import importlib.util

    import matplotlib

    matplotlib.use("Agg")
    spec = importlib.util.spec_from_file_location("widgets_benchmark", HERE / "widgets.py")
    widgets = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(widgets)
    return {name: widgets.measure_view(view_class, controls, slider, repeat)["total"]
            for name, view_class, controls, _, slider in widgets.SCENES}


def work_precision_ratios(full: bool, repeat: int) -> list[str]:
    """Lines of the ratio table: paper's method against LSODA, the best solve_ivp and Siconos."""
    from vibrocontact import work_precision as wp

    sic_ok, sic_reason = wp.siconos_available()
    lines = [f"work-precision at matched error (measured points; "
             f"{'peers over their full sweeps' if full else 'build subset'}; Siconos: "
             f"{sic_reason})",
             f"  solve_ivp: {wp.SOLVE_IVP_CONFIGURATION}",
             f"  Siconos: {wp.SICONOS_CONFIGURATION}"]
    head = (f"  {'quantity':14s} {'error':>7s} {'paper ms':>9s} {'LSODA+J / paper':>16s} "
            f"{'best solve_ivp / paper':>23s} {'Siconos / paper':>16s}")
    lines += [head, "  " + "-" * (len(head) - 2)]
    for q in ("ukp_psi_max", "bar_duration", "bar_rebound"):
        labels, knobs = wp.build_variants(q)
        if full:
            labels = [label for label, family, _ in wp.family_variants(q)
                      if label in labels or family in ("solve_ivp", "siconos")]
            knobs = {"constraint": knobs["constraint"]}
        labels = [x for x in labels if x == "constraint" or x.startswith("solve_ivp")
                  or (sic_ok and x.startswith("siconos"))]
        m = wp.measure(q, variants=labels, knobs=knobs, repeat=repeat, progress=False)
        for r in wp.peer_ratios(m):
            lsoda = [wp.cost_at_error(c.error, c.cpu, r["target"], c.knob) for c in m["curves"]
                     if c.label.startswith("solve_ivp LSODA")]
            lsoda = min((x for x in lsoda if np.isfinite(x)), default=np.nan)
            mine = r["default_cpu"]

            def ratio(x):
                return f"{x / mine:.1f}x" if np.isfinite(x) and np.isfinite(mine) else "—"
            sic = ratio(r["siconos_cpu"]) if sic_ok and q != "ukp_psi_max" else "—"
            lines.append(f"  {q:14s} {r['target']:7.0e} {mine * 1e3:9.3g} {ratio(lsoda):>16s} "
                         f"{ratio(r['solve_ivp_cpu']):>23s} {sic:>16s}")
    return lines


def cpu_name() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer steps and repeats")
    ap.add_argument("--no-siconos", action="store_true")
    ap.add_argument("--targets", action="store_true", help="also print benchmarks/targets.py")
    ap.add_argument("--full", action="store_true",
                    help="work-precision peers over their full sweeps (minutes)")
    ap.add_argument("--no-work-precision", action="store_true")
    args = ap.parse_args(argv)
    repeat = 3 if args.quick else 7
    dt = 1e-3
    print(f"machine: {cpu_name()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
          f"{platform.system()} {platform.release()}")
    print(f"case: free bar hitting a rigid wall (plastic, one contact), dt = {dt:g}")
    print()
    header = (f"{'DOF':>5} {'steps':>6} {'ours us/step':>13} {'per DOF vs 20':>14} "
              f"{'Siconos us/step':>16} {'Siconos/ours':>13}")
    print(header)
    print("-" * len(header))
    ours = {}
    for dofs in SIZES:
        t_end = (0.2 if args.quick else 1.0) if dofs >= 1000 else (1.0 if args.quick else 4.0)
        ours[dofs] = our_cost(dofs, dt, t_end, repeat)
    rows = []
    for dofs in SIZES:
        t_end = 0.2 if dofs >= 100 else (1.0 if args.quick else 4.0)
        sic, note = (None, "skipped (--no-siconos)") if args.no_siconos else \
            siconos_cost(dofs, dt, t_end, 3 if dofs < 1000 else 1)
        per_dof = (ours[dofs] / dofs) / (ours[20] / 20)
        steps = int(round((0.2 if args.quick else 1.0) / dt)) if dofs >= 1000 else \
            int(round((1.0 if args.quick else 4.0) / dt))
        sic_txt = f"{sic:16.2f}" if sic is not None else f"{'—':>16}"
        ratio = f"{sic / ours[dofs]:13.1f}" if sic is not None else f"{'—':>13}"
        print(f"{dofs:5d} {steps:6d} {ours[dofs]:13.2f} {per_dof:14.2f} {sic_txt} {ratio}")
        rows.append((dofs, sic, note))
    missing = {note for _, sic, note in rows if sic is None}
    for note in missing:
        print(f"  Siconos: {note}")
    verdict = "met" if ours[20] <= TARGET_US_AT_20 else "NOT met"
    print()
    print(f"target: <= {TARGET_US_AT_20:g} us/step at 20 DOF: {ours[20]:.2f} us ({verdict}); "
          f"cost per step 1000 DOF / 20 DOF = {ours[1000] / ours[20]:.1f} "
          f"(linear: {1000 / 20:.0f})")
    print()
    print(f"{'call':<28} {'ms':>8} {'outside the loop':>17}   target <= {TARGET_OUTSIDE:.0%}")
    for label, ms, share in outside_share(repeat):
        print(f"{label:<28} {ms:8.2f} {share:17.0%}   {'met' if share <= TARGET_OUTSIDE else 'NOT met'}")
    print()
    print(f"first call (fresh interpreter): {big_models.first_call_seconds(False):.2f} s with "
          f"numba's cache, {big_models.first_call_seconds(True):.2f} s compiling from scratch")
    updates = widget_update_ms(3 if args.quick else 7)
    print("widget slider move at the defaults (simulate + update + render; "
          "benchmarks/widgets.py splits it): "
          + ", ".join(f"{k} {v:.0f} ms" for k, v in updates.items()))
    if not args.no_work_precision:
        print()
        for line in work_precision_ratios(args.full, 3):
            print(line)
    if args.targets and (HERE / "targets.py").exists():
        print()
        subprocess.run([sys.executable, str(HERE / "targets.py")] + (["--quick"] if args.quick else []),
                       check=False)
    return 0


if __name__ == "__main__":
    t0 = time.perf_counter()
    code = main()
    print(f"(benchmark took {time.perf_counter() - t0:.0f} s)")
    sys.exit(code)
