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
* ``set-up s``: what one ``integrate`` call does before its compiled time loop (argument
  checks, band storage, the step matrix's factor, the contact rows' solves, allocation of the
  result); ``after s``: the rest of the call after the loop (the result, the energy check);
* ``us/step`` and ``ns/DOF-step``: the compiled loop alone (median of ``--repeat`` runs of
  ``--steps`` steps, warm), and the per-DOF cost relative to the 100-DOF row; ``LCP steps``:
  the share of steps whose contact problem went to Lemke's method (the active-set answer
  rejected by the step's checks), which costs more passes over the DOFs;
* ``peak MB``: the peak of the Python-visible allocations (``tracemalloc``, numpy's arrays
  included) while building the model and integrating, in a separate pass, beside the bytes
  of the saved result (every step saved: 3 N floats a step).

All times are CPU seconds of this thread (``time.thread_time``), so other processes on a
shared machine do not inflate them (they still share its caches).

The closed-contact case runs twice: saving every step, and saving only every ``--save-every``-th
step (``integrate(..., save_every=k)``): writing the 3 N floats of every step is a pass over
memory of its own, which the per-DOF cost of the largest models shows.
The measurement is :mod:`vibrocontact.studies.big_models`, which the speed chapter also runs.

Timings on a shared machine are noisy: compare the rows of one run, not runs.
"""
from __future__ import annotations

import argparse

from vibrocontact.studies import big_models


def print_table(title: str, rows: list[dict]) -> None:
    print(title)
    print(f"{'DOF':>7} {'model s':>8} {'set-up s':>9} {'after s':>8} {'us/step':>9} "
          f"{'ns/DOF-step':>12} {'vs 100':>7} {'LCP steps':>10} {'peak MB':>8} "
          f"{'result MB':>10}")
    for r in rows:
        print(f"{r['dofs']:>7} {r['model_s']:>8.4f} {r['setup_s']:>9.4f} {r['after_s']:>8.4f} "
              f"{r['us_step']:>9.2f} {r['ns_dof_step']:>12.1f} {r['vs_100']:>7.2f} "
              f"{r['lcp_share']:>10.0%} {r['peak_mb']:>8.1f} {r['result_mb']:>10.1f}")
    print()


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--max-dofs", type=int, default=100_000)
    parser.add_argument("--steps", type=int, default=200, help="steps per timed run")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--save-every", type=int, default=100,
                        help="k of the runs that save every k-th step")
    args = parser.parse_args(argv)
    sizes = [n for n in big_models.SIZES if n <= args.max_dofs]
    head = f"dt = 1e-3, {args.steps} steps a run, median of {args.repeat}"
    for gap, save, title in (
            (0.0, None, "the wall touched from t = 0 (contact closed), every step saved"),
            (0.0, args.save_every, f"the same, every {args.save_every}th step saved"),
            (1.0, None, "the wall 1 away (contact open: the free step's cost), every step saved")):
        rows = big_models.size_table(sizes, args.steps, args.repeat, gap=gap, save_every=save)
        print_table(f"bar, {title}; {head}", rows)


if __name__ == "__main__":
    main()
