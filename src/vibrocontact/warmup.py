"""Compile every numba kernel of the package once, so that the book and the tests start warm.

    python -m vibrocontact.warmup

runs a few tiny problems through each method family (the constraint method, arctan, penalty,
Moreau-Jean), on one DOF and on a 3-DOF chain, with and without contact pairs. The compiled
code of a kernel depends only on the types of its arguments (dtype, number of dimensions,
memory layout), never on their values or sizes, so these problems produce every
specialisation that the scenes, the chapters and the tests use; numba stores them in its
on-disk cache (the package's ``__pycache__``, or ``$NUMBA_CACHE_DIR``), and every later
process loads them instead of compiling.

It prints, per compiled function, how many specialisations were compiled now and how many
were loaded from the cache, and the time of each case. ``tools/setup-venv.sh`` runs it after
installing the package. Any failure exits with status 1 (the set-up stops with it): a warm-up
is never skipped without saying so.

How to check that a run compiles nothing: with ``NUMBA_CACHE_DIR`` set to a folder that only
this warm-up filled, no new ``*.nbi``/``*.nbc`` file appears there during the run (numba
writes every compilation of a cached function to it). ``--check`` exits with status 1 when
this run had to compile anything (i.e. the cache was not warm).
"""
from __future__ import annotations

import argparse
import sys
import time
import warnings

import numpy as np


def chain_model(n: int, damping: float = 0.05):
    """An n-DOF spring chain fixed at one end (unit masses and springs), lightly damped."""
    from .model import Model
    K = 2.0 * np.eye(n) - np.eye(n, k=1) - np.eye(n, k=-1)
    K[-1, -1] = 1.0
    return Model(M=np.eye(n), K=K, C=damping * K, load=np.r_[np.zeros(n - 1), 0.1])


def chain_pairs(n: int):
    """A wall on the last DOF and a frictional pair with a prescribed normal force on the first
    (the two kinds of pair), and for n > 1 a frictional pair with a normal row too."""
    from .model import Contact
    e = np.eye(n)
    pairs = [Contact(normal=e[-1], gap=0.05),
             Contact(tangent=e[0], friction=0.3, static_friction=0.4, normal_force=1.0)]
    if n > 1:
        pairs.append(Contact(normal=-e[1], tangent=e[0], gap=0.05, friction=0.2))
    return pairs


# (method, options): every family, with the options that reach a different kernel
FAMILIES = (
    ("constraint", {}),
    ("coulomb-plus", {}),
    ("arctan", {"normal_stiffness": 1e3}),
    ("penalty", {"normal_stiffness": 1e3, "tangent_stiffness": 1e2}),
    ("moreau-jean", {}),
)


def family_problem(method: str, n: int, contacts: bool = True):
    """``(model, pairs, options)`` of a small problem for ``method`` on an n-DOF chain."""
    from dataclasses import replace
    model = chain_model(n)
    pairs = chain_pairs(n) if contacts else []
    if method == "coulomb-plus":  # the continuous friction part (on its rising branch here)
        pairs = [replace(p, friction_gamma=0.5, friction_curve=(3 / 7, 4 / 7, 0.1))
                 if p.friction > 0 else p for p in pairs]
    options = dict(dict(FAMILIES)[method])
    if not any(p.normal is not None for p in pairs):
        options.pop("normal_stiffness", None)
    if not any(p.friction > 0 for p in pairs):
        options.pop("tangent_stiffness", None)
    return model, pairs, options


def cases():
    """``(label, thunk)`` of every warm-up run."""
    from .integrate import integrate

    def run(method, n, contacts):
        def thunk():
            model, pairs, options = family_problem(method, n, contacts)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # tiny, coarse problems: only types matter
                integrate(model, pairs, np.zeros(n), 0.5 * np.ones(n), 0.2, 0.01,
                          method=method, **options)
        return thunk

    # family 4 refuses a problem without a continuous part: its run without pairs is family 1's
    return [(f"{method}, {n} DOF, {'with' if contacts else 'no'} pairs", run(method, n, contacts))
            for method, _ in FAMILIES for n in (1, 3) for contacts in (True, False)
            if contacts or method != "coulomb-plus"]


def dispatchers() -> dict:
    """Every numba dispatcher of the package, by qualified name."""
    import importlib
    import pkgutil

    from numba.core.registry import CPUDispatcher

    import vibrocontact
    found = {}
    names = [m.name for m in pkgutil.walk_packages(vibrocontact.__path__, "vibrocontact.")]
    for name in names:
        if name in (__name__, "vibrocontact.siconos_peer"):  # this file; a script run by path
            continue
        try:
            module = importlib.import_module(name)
        except ImportError:  # an optional dependency the package does not need
            continue
        for attr, obj in vars(module).items():
            if isinstance(obj, CPUDispatcher) and obj.py_func.__module__ == name:
                found[f"{name}.{attr}"] = obj
    return found


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m vibrocontact.warmup",
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--check", action="store_true",
                        help="exit 1 if anything had to be compiled (the cache was not warm)")
    args = parser.parse_args(argv)

    import numba
    start = time.perf_counter()
    print(f"== warming numba's cache (numba {numba.__version__}, "
          f"cache: {numba.config.CACHE_DIR or 'the package __pycache__'})", flush=True)
    failed = []
    for label, thunk in cases():
        t0 = time.perf_counter()
        try:
            thunk()
        except Exception as exc:  # noqa: BLE001  (reported, and the exit status says so)
            failed.append(label)
            print(f"   FAILED  {label}: {type(exc).__name__}: {exc}", flush=True)
            continue
        print(f"   {time.perf_counter() - t0:7.2f} s  {label}", flush=True)
    compiled = loaded = 0
    print(f"   {'function':<52} {'compiled':>8} {'loaded':>7}")
    for name, d in sorted(dispatchers().items()):
        stats = d.stats
        n_loaded = sum(stats.cache_hits.values())
        n_compiled = max(len(d.signatures) - n_loaded, 0)
        if n_compiled or n_loaded:
            print(f"   {name:<52} {n_compiled:>8} {n_loaded:>7}")
        compiled += n_compiled
        loaded += n_loaded
    total = time.perf_counter() - start
    print(f"== warm-up: {compiled} specialisation(s) compiled, {loaded} loaded from the cache, "
          f"{total:.1f} s", flush=True)
    if failed:
        print(f"error: the warm-up failed for {len(failed)} case(s): {'; '.join(failed)}",
              file=sys.stderr)
        return 1
    if args.check and compiled:
        print(f"error: {compiled} specialisation(s) had to be compiled: the cache was not warm",
              file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
