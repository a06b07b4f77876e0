"""Big models and saving less: what a run costs from 1 to 10^5 DOF, and a fresh interpreter's
first call.

The model is the impacting bar of the speed chapter: N axial DOFs (N - 1 linear elements,
``L = EA = rhoA = 1``, consistent mass) built as ``scipy.sparse`` matrices by
:func:`vibrocontact.fe.bar_model`, moving at unit speed against a rigid wall that its left node
touches at ``t = 0`` (one unilateral contact, closed from the first step); with ``gap = 1`` the
wall is out of reach (the cost of the free step).

:func:`measure` times one size: building the :class:`~vibrocontact.Model`, the part of an
``integrate`` call before its compiled loop and after it, and the loop itself, all in CPU
seconds of the calling thread (``time.thread_time``: on a shared machine other processes do
not inflate them, though they still share its caches), and the peak of the Python-visible
allocations in a separate pass (``tracemalloc``, numpy's arrays included).
:func:`first_call_seconds` starts a new interpreter and times its first ``integrate``.
"""
from __future__ import annotations

import contextlib
import os
import statistics
import subprocess
import sys
import tempfile
import time
import tracemalloc

import numpy as np

#: the sizes of the speed chapter and of ``benchmarks/large_models.py``
SIZES = (1, 10, 100, 1000, 10_000, 100_000)


def bar_inputs(dofs: int, gap: float = 0.0):
    """``(M, K, contacts, u0, v0)`` of the bar with ``dofs`` DOFs: sparse ``M`` and ``K`` (a
    unit mass without a spring for ``dofs = 1``), the wall ``gap`` from the left node
    (``u_0 >= -gap``), at rest in position, at speed -1."""
    import scipy.sparse as sp

    from .. import Contact, fe
    from ..test_problems import wall_row

    if int(dofs) < 1:
        raise ValueError(f"dofs must be at least 1, got {dofs!r}")
    dofs = int(dofs)
    if dofs == 1:
        M, K = sp.csr_array([[1.0]]), sp.csr_array((1, 1))
    else:
        M, K = fe.bar_model(dofs - 1, sparse=True)
    return M, K, [Contact(normal=wall_row(dofs), gap=gap)], np.zeros(dofs), np.full(dofs, -1.0)


@contextlib.contextmanager
def kernel_clock():
    """Record this thread's CPU time at the entry (``"enter"``) and exit (``"exit"``) of each
    compiled loop run inside the block: yields the dict of the last marks. It wraps
    :func:`vibrocontact.driver.ready`, the driver's hook that hands out the compiled loop, and
    restores it on leaving."""
    from .. import driver

    marks: dict = {}
    ready = driver.ready

    def timed_ready(loop, *args):
        compiled = ready(loop, *args)

        def timed(*a):
            marks["enter"] = time.thread_time()
            out = compiled(*a)
            marks["exit"] = time.thread_time()
            return out
        return timed

    driver.ready = timed_ready
    try:
        yield marks
    finally:
        driver.ready = ready


def measure(dofs: int, steps: int = 200, repeat: int = 3, dt: float = 1e-3, gap: float = 0.0,
            save_every: int | None = None) -> dict:
    """One size of the bar: ``{"dofs", "model_s", "setup_s", "after_s", "us_step",
    "ns_dof_step", "lcp_share", "peak_mb", "result_mb"}``.

    ``model_s``: building the Model from the sparse matrices (checks, band form, banded
    Cholesky of M); ``setup_s`` and ``after_s``: the call before its compiled loop (argument
    checks, band storage, the step matrix's factor, the contact rows' solves, the result's
    arrays) and after it (the result object, the energy check); ``us_step``: the loop per step;
    each the median of ``repeat`` warm calls of ``steps`` steps (seconds, microseconds; CPU
    time of this thread). ``lcp_share``: the share of steps whose contact problem went to
    Lemke's method. ``peak_mb``: the peak of the allocations while building the model and
    integrating (a pass of its own: tracemalloc slows allocations); ``result_mb``: the result's
    own arrays (``stats["result_bytes"]``). ``save_every`` as in :func:`~vibrocontact.integrate`.
    """
    from .. import Model, integrate

    if int(steps) < 1 or int(repeat) < 1:
        raise ValueError(f"steps and repeat must be at least 1, got {steps!r}, {repeat!r}")
    M, K, contacts, u0, v0 = bar_inputs(dofs, gap)
    t0 = time.thread_time()
    model = Model(M, K)
    model_s = time.thread_time() - t0
    t_end = int(steps) * dt
    kw = dict(save_every=save_every)
    integrate(model, contacts, u0, v0, 5 * dt, dt, **kw)  # the compiled loop is loaded
    setups, afters, per_step = [], [], []
    with kernel_clock() as marks:
        for _ in range(int(repeat)):
            t0 = time.thread_time()
            res = integrate(model, contacts, u0, v0, t_end, dt, **kw)
            t1 = time.thread_time()
            setups.append(marks["enter"] - t0)
            afters.append(t1 - marks["exit"])
            per_step.append(1e6 * (marks["exit"] - marks["enter"]) / max(res.stats["steps"], 1))
    lcp_share = res.stats["lcp_steps"] / max(res.stats["steps"], 1)
    del res
    tracemalloc.start()
    try:
        res = integrate(Model(M, K), contacts, u0, v0, t_end, dt, **kw)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    us_step = statistics.median(per_step)
    return dict(dofs=int(dofs), model_s=model_s, setup_s=statistics.median(setups),
                after_s=statistics.median(afters), us_step=us_step,
                ns_dof_step=1e3 * us_step / int(dofs), lcp_share=lcp_share,
                peak_mb=peak / 1e6, result_mb=res.stats["result_bytes"] / 1e6)


def size_table(sizes=SIZES, steps: int = 200, repeat: int = 3, gap: float = 0.0,
               save_every: int | None = None) -> list[dict]:
    """:func:`measure` at each size, in one run; each row also gets ``"vs_100"``, its cost per
    DOF-step over that of the 100-DOF row (of the largest size if there is none)."""
    rows = [measure(n, steps, repeat, gap=gap, save_every=save_every) for n in sizes]
    ref = next((r for r in rows if r["dofs"] == 100), rows[-1])
    for r in rows:
        r["vs_100"] = r["ns_dof_step"] / ref["ns_dof_step"]
    return rows


FIRST_CALL = (
    "import time; t = time.perf_counter(); import numpy as np; "
    "from vibrocontact import Model, Contact, integrate; "
    "integrate(Model([[1.0]], [[1.0]]), [Contact(normal=[1.0], tangent=[1.0], friction=0.1)], "
    "[0.0], [1.0], 0.1, 0.01); print(time.perf_counter() - t)")


def first_call_seconds(fresh_cache: bool = False) -> float:
    """Wall seconds from a new interpreter's start of ``import vibrocontact`` to the end of its
    first ``integrate`` (a one-DOF frictional pair): with numba's cache as it is, or with an
    empty private cache (``fresh_cache``: numba compiles everything the call needs; about a
    minute)."""
    env = dict(os.environ)
    with tempfile.TemporaryDirectory() as tmp:
        if fresh_cache:
            env["NUMBA_CACHE_DIR"] = tmp
        out = subprocess.run([sys.executable, "-c", FIRST_CALL], capture_output=True,
                             text=True, env=env, check=False)
    if out.returncode != 0:
        raise RuntimeError(f"the first call in a new interpreter failed:\n{out.stderr[-2000:]}")
    return float(out.stdout.strip().splitlines()[-1])


def scaling_text(every_step: list[dict], saving_less: list[dict], save_every: int) -> str:
    """The conclusions of two :func:`size_table` runs of the same sizes, one saving every step
    and one every ``save_every``-th: the loop's cost per DOF and step from the 100-DOF row to
    the largest, the set-up and the peak memory at the largest size."""
    if [r["dofs"] for r in every_step] != [r["dofs"] for r in saving_less]:
        raise ValueError("the two tables must have the same sizes")
    big_all, big_less = every_step[-1], saving_less[-1]
    ref_all = next((r for r in every_step if r["dofs"] == 100), every_step[0])
    ref_less = next((r for r in saving_less if r["dofs"] == 100), saving_less[0])

    def change(ratio):
        return f"{100 * (ratio - 1):+.0f} %"
    n = f"{big_all['dofs']:,}".replace(",", "\u2009")
    return (
        f"From {ref_all['dofs']} to {n} DOFs the loop's cost per DOF and step goes from "
        f"{ref_less['ns_dof_step']:.0f} to {big_less['ns_dof_step']:.0f} ns saving every "
        f"{save_every}th step ({change(big_less['ns_dof_step'] / ref_less['ns_dof_step'])}), "
        f"and from {ref_all['ns_dof_step']:.0f} to {big_all['ns_dof_step']:.0f} ns saving every "
        f"step ({change(big_all['ns_dof_step'] / ref_all['ns_dof_step'])}): there each step also "
        f"writes its 3 N floats ({24e-6 * big_all['dofs']:.2g} MB a step at {n} DOFs) into the "
        f"result. At {n} DOFs building the model takes {big_all['model_s']:.3f} s and the call's "
        f"set-up {big_all['setup_s']:.3f} s (CPU); the call's peak memory is "
        f"{big_all['peak_mb']:.0f} MB saving every step (the result itself "
        f"{big_all['result_mb']:.0f} MB) against {big_less['peak_mb']:.0f} MB saving every "
        f"{save_every}th.")
