"""Execute the book's notebooks in parallel, into an empty jupyter-cache folder that the
Sphinx build then reads (myst-nb's "cache" execution mode).

    usage: .venv/bin/python tools/execute_book.py CACHE_DIR [--jobs N]

Every notebook of ``_toc.yml`` runs afresh, each in its own kernel in its own folder (as
myst-nb runs it), on ``--jobs`` processes (default: the machine's cores, or
``$VIBROCONTACT_BOOK_JOBS``); CACHE_DIR is emptied first, so no output of an earlier build is
ever reused. The longest notebooks start first, so that the last one to finish is a short
one: the order comes from the durations of the previous build on this machine (kept in
``CACHE_DIR/../execution-times.json``) or, on a fresh clone, from :data:`TYPICAL_SECONDS`,
and the notebooks of :data:`READ_BACK` come last; durations only order the queue, nothing
else is read back. Prints the wall and CPU time of each notebook (the CPU time of its kernel
and what the kernel started) and its slowest cells (by cell id);
exits 1, with the error, if any notebook fails.
"""
from __future__ import annotations

import argparse
import concurrent.futures
import json
import os
import resource
import shutil
import sys
import time
from pathlib import Path

import nbformat
import yaml

ROOT = Path(__file__).resolve().parents[1]

#: Seconds of the notebooks that take longest (one at a time, warm numba cache, empty sweep
#: cache, a busy 2-core machine), to order the queue on a fresh clone. A notebook not listed
#: counts as short.
TYPICAL_SECONDS = {"speed_accuracy.ipynb": 49.0, "vibromotor.ipynb": 34.0, "ukp.ipynb": 33.0,
                   "multi_contact.ipynb": 20.0, "gn22_derived.ipynb": 17.0,
                   "eddy_current_losses.ipynb": 12.0}
#: Notebooks that read the scene chapters' sweeps back from the sweep cache: queued last, so
#: that they find them computed instead of computing them while the chapters wait on them.
READ_BACK = ("verdicts.ipynb",)


def toc_notebooks(root: Path = ROOT) -> list[Path]:
    """The ``.ipynb`` files of ``_toc.yml``, in reading order."""
    toc = yaml.safe_load((root / "_toc.yml").read_text())
    files = [toc["root"]]

    def walk(entry):
        if isinstance(entry, dict):
            if "file" in entry and entry is not toc:
                files.append(entry["file"])
            for value in entry.values():
                walk(value)
        elif isinstance(entry, list):
            for item in entry:
                walk(item)

    walk(toc)
    return [root / f"{f}.ipynb" for f in files if (root / f"{f}.ipynb").exists()]


def cell_seconds(nb) -> dict[str, float]:
    """Seconds of each executed code cell, by cell id, from the timing nbclient records
    (``record_timing``: ``execution`` in the cell's metadata), which it then removes, so that
    the notebook is cached as without it."""
    from datetime import datetime

    seconds = {}
    for cell in nb.cells:
        timing = cell.get("metadata", {}).pop("execution", None) or {}
        start, end = timing.get("iopub.execute_input"), timing.get("shell.execute_reply")
        if cell.get("cell_type") == "code" and start and end:
            seconds[cell.get("id", "?")] = (datetime.fromisoformat(end.replace("Z", "+00:00"))
                                            - datetime.fromisoformat(start.replace("Z", "+00:00"))
                                            ).total_seconds()
    return seconds


def slowest_text(seconds: dict[str, float], count: int = 3, at_least: float = 1.0) -> str:
    """The ``count`` slowest cells of at least ``at_least`` s, e.g. ``"a02e6617 18.6 s, ..."``."""
    slow = sorted(((s, c) for c, s in seconds.items() if s >= at_least), reverse=True)[:count]
    return ", ".join(f"{c} {s:.1f} s" for s, c in slow)


def children_cpu_seconds() -> float:
    """User + system CPU seconds of this process' ended (and waited for) child processes and
    their descendants: a notebook's kernel, and what it ran, once it has been shut down."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def execute(path: str, timeout: int):
    """Run one notebook in its folder: ``(path, executed notebook or None, seconds, error,
    seconds of each code cell, CPU seconds of its kernel and the processes it started)``.
    The CPU time depends much less than the wall time on what else the machine runs."""
    from jupyter_cache.executors.utils import single_nb_execution
    nb = nbformat.read(path, as_version=4)
    cpu_before = children_cpu_seconds()
    result = single_nb_execution(nb, cwd=str(Path(path).parent), timeout=timeout,
                                 allow_errors=False, meta_override=True, record_timing=True)
    cpu = children_cpu_seconds() - cpu_before
    cells = cell_seconds(nb)
    if result.err is not None:
        return path, None, result.time, result.exc_string or repr(result.err), cells, cpu
    return path, nb, result.time, None, cells, cpu


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("cache_dir", type=Path)
    parser.add_argument("--jobs", type=int,
                        default=int(os.environ.get("VIBROCONTACT_BOOK_JOBS", os.cpu_count() or 1)))
    args = parser.parse_args(argv)
    if args.jobs < 1:
        parser.error(f"--jobs must be >= 1, got {args.jobs}")
    config = yaml.safe_load((ROOT / "_config.yml").read_text())
    timeout = int(config.get("execute", {}).get("timeout", 600))

    from jupyter_cache import get_cache
    from jupyter_cache.cache.main import CacheBundleIn

    shutil.rmtree(args.cache_dir, ignore_errors=True)  # never reuse an earlier build's outputs
    cache = get_cache(args.cache_dir)
    notebooks = toc_notebooks()
    times_file = args.cache_dir.parent / "execution-times.json"
    try:
        previous = json.loads(times_file.read_text())
    except (OSError, ValueError):
        previous = {}
    expected = {**TYPICAL_SECONDS, **previous}
    queue = sorted(notebooks, key=lambda p: (p.name in READ_BACK,
                                             -float(expected.get(p.name, 0.0))))
    print(f"== executing {len(queue)} notebooks on {args.jobs} process(es)", flush=True)
    start = time.perf_counter()
    times, failures, cpu_total = {}, [], 0.0
    with concurrent.futures.ProcessPoolExecutor(max_workers=args.jobs) as pool:
        futures = [pool.submit(execute, str(p), timeout) for p in queue]
        for future in concurrent.futures.as_completed(futures):
            path, nb, seconds, error, cells, cpu = future.result()
            cpu_total += cpu
            rel = Path(path).relative_to(ROOT)
            times[Path(path).name] = round(seconds, 1)
            if error is not None:
                failures.append(rel)
                print(f"   FAILED {rel} after {seconds:.1f} s:\n{error[-3000:]}", flush=True)
                continue
            cache.cache_notebook_bundle(
                CacheBundleIn(nb, str(Path(path).resolve()),
                              data={"execution_seconds": seconds}),
                check_validity=False, overwrite=True)
            slowest = slowest_text(cells)
            print(f"   {seconds:7.1f} s  {rel}  (CPU {cpu:.1f} s"
                  + (f"; slowest cells: {slowest})" if slowest else ")"), flush=True)
    wall = time.perf_counter() - start
    print(f"== notebooks executed in {wall:.1f} s wall "
          f"({sum(times.values()):.1f} s summed over notebooks, CPU {cpu_total:.1f} s)",
          flush=True)
    if not failures:
        times_file.write_text(json.dumps(times, indent=1, sort_keys=True) + "\n")
    if failures:
        print(f"error: {len(failures)} notebook(s) failed: {', '.join(map(str, failures))}",
              file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
