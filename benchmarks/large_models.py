"""Set-up time, step cost and peak memory of big sparse models, from 1 to 10^5 DOF.

    .venv/bin/python benchmarks/large_models.py [--max-dofs 100000] [--steps 200] [--repeat 3]

The model is the impacting bar of ``benchmarks/run.py``: N axial DOFs (N - 1 linear elements,
L = EA = rhoA = 1, consistent mass), built as ``scipy.sparse`` matrices by
``vibrocontact.fe.bar_model(..., sparse=True)``, moving at unit speed against a rigid wall
that its left node touches at t = 0 (one unilateral contact, closed from the first step),
and the same bar with the wall 1 away (the contact stays open: the cost of the free step).
For each N, in this one run:

* ``model s``: building :class:`vibrocontact.Model` from the sparse matrices (checks, band
  form, banded Cholesky of M);

all times are CPU seconds of this thread (``time.thread_time``), so other processes on a shared
machine do not inflate them (they still share its caches);
* ``set-up s``: what one ``integrate`` call does before its compiled time loop (argument
  checks, band storage, the step matrix's factor, the contact rows' solves, allocation of the
  result); ``after s``: the rest of the call after the loop (the result, the energy check);
* ``us/step`` and ``ns/DOF-step``: the compiled loop alone (median of ``--repeat`` runs of
  ``--steps`` steps, warm), and the per-DOF cost relative to the 100-DOF row; ``LCP steps``:
  the share of steps whose contact problem went to Lemke's method (the active-set answer
  rejected by the step's checks), which costs more passes over the DOFs;
* ``peak MB``: the peak of the Python-visible allocations (``tracemalloc``, numpy's arrays
  included) while building the model and integrating, in a separate pass, beside the bytes
  of the saved result (every step is saved: 3 N floats a step).

Timings on a shared machine are noisy: compare the rows of one run, not runs.
"""
from __future__ import annotations

import argparse
import statistics
import time
import tracemalloc

import numpy as np

SIZES = (1, 10, 100, 1000, 10_000, 100_000)


def bar_inputs(dofs: int, gap: float = 0.0):
    """Sparse (M, K), the wall contact (``gap`` from the left node) and the initial state of
    the bar with ``dofs`` DOFs."""
    import scipy.sparse as sp

    from vibrocontact import Contact
    from vibrocontact import fe

    if dofs == 1:
        M, K = sp.csr_array([[1.0]]), sp.csr_array((1, 1))
    else:
        M, K = fe.bar_model(dofs - 1, sparse=True)
    wall = np.zeros(dofs)
    wall[0] = -1.0  # u_0 >= 0
    return M, K, [Contact(normal=wall, gap=gap)], np.zeros(dofs), np.full(dofs, -1.0)


def _cpu_clock_on_kernel():
    """Record this thread's CPU time at the entry and exit of the compiled loop: the machine is
    shared, so wall time would count the time slices of other processes. Wraps
    ``vibrocontact.driver.ready`` (the driver's hook that hands out the compiled loop)."""
    from vibrocontact import driver

    marks = {}
    ready = driver.ready

    def timed_ready(dispatcher, *args):
        compiled = ready(dispatcher, *args)

        def timed(*a):
            marks["enter"] = time.thread_time()
            out = compiled(*a)
            marks["exit"] = time.thread_time()
            return out
        return timed

    driver.ready = timed_ready
    return marks


def measure(dofs: int, steps: int, repeat: int, dt: float = 1e-3, gap: float = 0.0) -> dict:
    from vibrocontact import Model, integrate

    M, K, contacts, u0, v0 = bar_inputs(dofs, gap)
    t0 = time.thread_time()
    model = Model(M, K)
    model_s = time.thread_time() - t0
    t_end = steps * dt
    integrate(model, contacts, u0, v0, 5 * dt, dt)  # warm: the compiled loop is loaded
    marks = _cpu_clock_on_kernel()
    setups, posts, per_step = [], [], []
    for _ in range(repeat):
        t0 = time.thread_time()
        res = integrate(model, contacts, u0, v0, t_end, dt)
        t1 = time.thread_time()
        setups.append(marks["enter"] - t0)  # checks, band forms, factors, result arrays
        posts.append(t1 - marks["exit"])  # the result object, the energy check
        per_step.append(1e6 * (marks["exit"] - marks["enter"]) / max(res.stats["steps"], 1))
    lcp_share = res.stats["lcp_steps"] / max(res.stats["steps"], 1)
    # peak memory in a pass of its own (tracemalloc slows allocations down)
    del res
    tracemalloc.start()
    model = Model(M, K)
    res = integrate(model, contacts, u0, v0, t_end, dt)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    saved = 3 * res.u.size * 8
    return dict(dofs=dofs, model_s=model_s, setup_s=statistics.median(setups),
                post_s=statistics.median(posts), us_step=statistics.median(per_step),
                lcp=lcp_share, peak_mb=peak / 1e6, saved_mb=saved / 1e6)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--max-dofs", type=int, default=100_000)
    parser.add_argument("--steps", type=int, default=200, help="steps per timed run")
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args(argv)
    for gap, title in ((0.0, "the wall touched from t = 0 (contact closed)"),
                       (1.0, "the wall 1 away (contact open: the free step's cost)")):
        rows = [measure(n, args.steps, args.repeat, gap=gap) for n in SIZES
                if n <= args.max_dofs]
        ref = next((r for r in rows if r["dofs"] == 100), rows[-1])
        ref_ns = 1e3 * ref["us_step"] / ref["dofs"]
        print(f"bar, {title}; dt = 1e-3, {args.steps} steps a run, median of {args.repeat}")
        print(f"{'DOF':>7} {'model s':>8} {'set-up s':>9} {'after s':>8} {'us/step':>9} "
              f"{'ns/DOF-step':>12} {'vs 100':>7} {'LCP steps':>10} {'peak MB':>8} "
              f"{'result MB':>10}")
        for r in rows:
            ns = 1e3 * r["us_step"] / r["dofs"]
            print(f"{r['dofs']:>7} {r['model_s']:>8.4f} {r['setup_s']:>9.4f} {r['post_s']:>8.4f} "
                  f"{r['us_step']:>9.2f} {ns:>12.1f} {ns / ref_ns:>7.2f} {r['lcp']:>10.0%} "
                  f"{r['peak_mb']:>8.1f} {r['saved_mb']:>10.1f}")
        print()


if __name__ == "__main__":
    main()
