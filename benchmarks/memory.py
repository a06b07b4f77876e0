"""Peak memory and step cost of long runs, saving every step or saving less.

    .venv/bin/python benchmarks/memory.py [--steps 10000000] [--compare-steps 200000]
                                          [--repeat 3] [--baseline REV]

The scene: a bar of 20 linear elements (21 axial DOFs, ``vibrocontact.fe.bar_model``, L = EA =
rhoA = 1), its right node on a unit spring to the ground, launched at unit speed towards a rigid
wall 0.01 from its left node (one unilateral contact, impacting again and again), dt = 1e-3,
the constraint method with its defaults; no external load.

Each row is measured in a fresh Python process (the compiled loop loaded from numba's cache by
a short run first, so no compilation is measured):

* ``peak MB``: the peak of the Python-visible allocations during the ``integrate`` call
  (``tracemalloc``; numpy's arrays are included), beside ``RSS MB``, the growth of the
  process's peak resident size (``resource.getrusage``) over the call; ``stated MB``: what
  :func:`vibrocontact.problem.run_bytes` states before the run;
* ``us/step``: ``stats["us_per_step"]`` (the compiled loop alone), ``call us/step`` the whole
  call per step (set-up, result and energy check included).

Every step saved at ``--steps`` would need ``stated MB`` of memory: that row is stated, not run.
The per-step cost of saving every step is compared with the package as committed at
``--baseline`` (default ``HEAD``, exported with ``git archive`` to a directory under the
temporary directory and imported from there; its first run compiles its kernels once), in
alternating processes, ``--compare-steps`` steps each, ``--repeat`` times; the ratio is of the
medians. Timings on a shared machine are noisy: compare the rows of one run, not runs.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DT = 1e-3

CHILD = r"""
import json, resource, sys, time, tracemalloc
import numpy as np
import vibrocontact as vc
from vibrocontact import fe

steps, save = int(sys.argv[1]), json.loads(sys.argv[2])
M, K = fe.bar_model(20)
K[-1, -1] += 1.0  # the right node on a unit spring to the ground
wall = np.zeros(21)
wall[0] = -1.0  # u_0 >= -0.01
model = vc.Model(M, K)
args = (model, [vc.Contact(normal=wall, gap=0.01)], np.zeros(21), np.full(21, -1.0))
# loads the compiled loop from numba's cache (every step saved: a t_eval may lie beyond it)
vc.integrate(*args, 20 * DT, DT)
before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
tracemalloc.start()
t0 = time.perf_counter()
res = vc.integrate(*args, steps * DT, DT, **save)
call = time.perf_counter() - t0
peak = tracemalloc.get_traced_memory()[1]
tracemalloc.stop()
after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
print(json.dumps(dict(peak=peak, rss=(after - before) * 1024, us=res.stats["us_per_step"],
                      call_us=1e6 * call / steps, rows=int(res.t.size),
                      impacts=int(np.sum(getattr(res, "impacts", [0]))))))
""".replace("DT", repr(DT))


def baseline_tree(rev: str) -> Path:
    """The package as committed at ``rev``, exported once to a directory of its own."""
    sha = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", rev], check=True,
                         capture_output=True, text=True).stdout.strip()
    where = Path(tempfile.gettempdir()) / f"vibrocontact-baseline-{sha}"
    if not (where / "src" / "vibrocontact" / "__init__.py").exists():
        where.mkdir(parents=True, exist_ok=True)
        archive = subprocess.run(["git", "-C", str(ROOT), "archive", sha, "src/vibrocontact"],
                                 check=True, capture_output=True).stdout
        subprocess.run(["tar", "-x", "-C", str(where)], input=archive, check=True)
    return where / "src"


def child(steps: int, save: dict, source: Path | None = None) -> dict:
    env = dict(os.environ)
    if source is not None:
        env["PYTHONPATH"] = str(source)
        env["NUMBA_CACHE_DIR"] = str(source.parent / "numba-cache")
    out = subprocess.run([sys.executable, "-c", CHILD, str(steps), json.dumps(save)], env=env,
                         check=True, capture_output=True, text=True, cwd=tempfile.gettempdir())
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=10_000_000)
    parser.add_argument("--compare-steps", type=int, default=200_000)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--baseline", default="HEAD")
    args = parser.parse_args(argv)
    from vibrocontact.problem import run_bytes, save_plan

    def stated(steps, save):
        plan = save_plan(steps, DT, steps * DT, **save)
        return run_bytes(21, 1, steps, rows=plan.rows, grid_pairs=0) / 1e6

    n = args.steps
    long_runs = [("every 1000th step", dict(save_every=1000)),
                 ("every 100th step", dict(save_every=100)),
                 ("t_eval, 100 times", dict(t_eval=[k * n * DT / 100 for k in range(1, 101)]))]
    print(f"21-DOF bar, one contact, dt = {DT:g}; one fresh process per row")
    print(f"{'steps':>10} {'DOF':>4} {'saved':>22} {'rows':>8} {'stated MB':>10} "
          f"{'peak MB':>8} {'RSS MB':>7} {'us/step':>8} {'call us/step':>13}")
    print(f"{n:>10.0e} {21:>4} {'every step (not run)':>22} {n + 1:>8} "
          f"{stated(n, {}):>10.1f} {'':>8} {'':>7} {'':>8} {'':>13}")
    for label, save in long_runs:
        r = child(n, save)
        print(f"{n:>10.0e} {21:>4} {label:>22} {r['rows']:>8} {stated(n, save):>10.1f} "
              f"{r['peak'] / 1e6:>8.1f} {r['rss'] / 1e6:>7.1f} {r['us']:>8.3f} "
              f"{r['call_us']:>13.3f}")

    m = args.compare_steps
    source = baseline_tree(args.baseline)
    child(1000, {}, source)  # the baseline's first run compiles its kernels
    new, old, few = [], [], []
    for _ in range(args.repeat):  # alternating, so a change of the machine's load hits both
        old.append(child(m, {}, source))
        new.append(child(m, {}))
        few.append(child(m, dict(save_every=100)))
    print()
    print(f"per-step cost at {m:.0e} steps, median of {args.repeat} alternating processes")
    print(f"{'package':>22} {'saved':>18} {'peak MB':>8} {'us/step':>8} {'call us/step':>13}")
    for label, save, runs in ((f"{args.baseline} (committed)", "every step", old),
                              ("this tree", "every step", new),
                              ("this tree", "every 100th step", few)):
        print(f"{label:>22} {save:>18} {statistics.median(r['peak'] for r in runs) / 1e6:>8.1f} "
              f"{statistics.median(r['us'] for r in runs):>8.3f} "
              f"{statistics.median(r['call_us'] for r in runs):>13.3f}")
    ratio = statistics.median(r["us"] for r in new) / statistics.median(r["us"] for r in old)
    call_ratio = (statistics.median(r["call_us"] for r in new)
                  / statistics.median(r["call_us"] for r in old))
    print(f"every step saved, this tree / {args.baseline}: loop {ratio:.3f}, "
          f"whole call {call_ratio:.3f}")


if __name__ == "__main__":
    main()
