"""Cold and warm start of ``integrate``, per method family, each in a fresh interpreter.

    .venv/bin/python benchmarks/cold_start.py [--steps N] [--families constraint,arctan,...]

For each family a new Python process imports vibrocontact and calls ``integrate`` on a 3-DOF
chain with a wall and two frictional pairs (the warm-up's problem, ``vibrocontact.warmup``):

* **cold**: with ``NUMBA_CACHE_DIR`` an empty private folder, so numba compiles everything the
  call needs; the time of the first call, and numba's compile time per function (inclusive
  of the functions it compiles on the way, and its own), from numba's compile events;
* **warm**: a second fresh process with the cache the cold one filled: the first call only
  loads the compiled code;
* **per step**: the kernel's cost per step of a longer run in the warm process
  (``stats["us_per_step"]``, which excludes the loading of the cache).

Targets: cold first call <= 10 s, warm first call <= 1 s. Prints one table, then the functions
that take the most compile time. Times are wall-clock on this machine (its load is stated in
the output) and grow with the load; the CPU time of the first call (``time.process_time``)
hardly does.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
from pathlib import Path

FAMILIES = ("constraint", "coulomb-plus", "arctan", "penalty", "moreau-jean")

CHILD = r"""
import json, sys, time, warnings
t0 = time.perf_counter()
import numpy as np
from numba.core import event
import vibrocontact as vc
from vibrocontact.warmup import family_problem
t_import = time.perf_counter() - t0
method, steps = sys.argv[1], int(sys.argv[2])
compiles, own, stack = {}, {}, []
class Compiles(event.Listener):   # wall time of each numba compilation: with its callees, and own
    def on_start(self, ev):
        stack.append([time.perf_counter(), 0.0])
    def on_end(self, ev):
        start, callees = stack.pop()
        d = ev.data["dispatcher"]
        name = f"{d.py_func.__module__}.{d.py_func.__qualname__}"
        took = time.perf_counter() - start
        compiles[name] = compiles.get(name, 0.0) + took
        own[name] = own.get(name, 0.0) + took - callees
        if stack:
            stack[-1][1] += took
model, pairs, options = family_problem(method, 3)
u0, v0 = np.zeros(3), 0.5 * np.ones(3)
with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    with event.install_listener("numba:compile", Compiles()):
        t1, c1 = time.perf_counter(), time.process_time()
        vc.integrate(model, pairs, u0, v0, 0.2, 0.01, method=method, **options)
        first, first_cpu = time.perf_counter() - t1, time.process_time() - c1
    t2 = time.perf_counter()
    vc.integrate(model, pairs, u0, v0, 0.2, 0.01, method=method, **options)
    second = time.perf_counter() - t2
    long = vc.integrate(model, pairs, u0, v0, steps * 1e-3, 1e-3, method=method, **options)
print(json.dumps(dict(import_s=t_import, first_s=first, first_cpu_s=first_cpu, second_s=second,
                      us_per_step=long.stats["us_per_step"], compiles=compiles, own=own)))
"""


def child(method: str, steps: int, cache_dir: str) -> dict:
    env = dict(os.environ, NUMBA_CACHE_DIR=cache_dir)
    out = subprocess.run([sys.executable, "-c", CHILD, method, str(steps)], env=env,
                         capture_output=True, text=True, check=False)
    if out.returncode != 0:
        raise RuntimeError(f"{method}: the child process failed:\n{out.stderr[-3000:]}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, default=20000,
                        help="steps of the run that measures the per-step cost")
    parser.add_argument("--families", default=",".join(FAMILIES))
    args = parser.parse_args(argv)
    families = [f for f in args.families.split(",") if f]
    unknown = set(families) - set(FAMILIES)
    if unknown:
        parser.error(f"unknown families {sorted(unknown)}; known: {', '.join(FAMILIES)}")
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"# cold and warm start of integrate(), 3-DOF chain with 3 pairs; "
          f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"load {load:.1f}, Python {platform.python_version()}")
    rows, compile_times, own_times = [], {}, {}
    for method in families:
        with tempfile.TemporaryDirectory(prefix="numba-cold-") as cache:
            cold = child(method, args.steps, cache)
            warm = child(method, args.steps, cache)
        rows.append((method, cold, warm))
        for name, seconds in cold["compiles"].items():
            if seconds > compile_times.get(name, -1.0):
                compile_times[name] = seconds
                own_times[name] = cold["own"][name]
        print(f"  {method}: cold {cold['first_s']:.1f} s, warm {warm['first_s']:.2f} s",
              file=sys.stderr, flush=True)
    print()
    print("| family | import [s] | cold first call [s] | its CPU [s] | warm first call [s] | "
          "its CPU [s] | second call [s] | warm per step [us] | cold <= 10 s | warm <= 1 s |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for method, cold, warm in rows:
        print(f"| {method} | {warm['import_s']:.2f} | {cold['first_s']:.1f} | "
              f"{cold['first_cpu_s']:.1f} | {warm['first_s']:.2f} | {warm['first_cpu_s']:.2f} | "
              f"{warm['second_s']:.4f} | {warm['us_per_step']:.2f} | "
              f"{'yes' if cold['first_s'] <= 10 else 'no'} | "
              f"{'yes' if warm['first_s'] <= 1 else 'no'} |")
    print()
    print("numba compile time per function (the family where it is largest): with the functions "
          "it compiles on the way, and its own (without them; a callee's code linked into the "
          "caller is optimised again by LLVM there, which counts as the caller's own):")
    print()
    print("| function | compile [s] | own [s] |")
    print("|---|---|---|")
    for name, seconds in sorted(compile_times.items(), key=lambda kv: -kv[1])[:12]:
        print(f"| {name} | {seconds:.1f} | {own_times[name]:.1f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
