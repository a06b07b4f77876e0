"""The one driver of a run: every method family goes through :func:`drive`.

A family is a name and a set-up (:class:`Family`). The set-up checks the family's own options,
builds what its compiled loop needs (factorisations, the row-space matrices, the storage of
the saved rows) and hands it over as a :class:`Prepared`. The driver owns the rest, the same
for every family:

* the options every family has: ``energy_tolerance``, ``stop_at_rest``, ``rest_velocity``;
* the compiled loop's call, laid out as ``loop(*head, saved, *tail)`` with the
  :class:`~vibrocontact.records.SavedRows` of the run in the middle, loaded from numba's cache
  before the timer starts;
* the error mapping: a loop returns ``(status, last_step, *more)``; status 0 ran to the end,
  1 stopped at rest, anything else is the family's failure, raised as the exception the
  family names for it;
* the common ``stats`` keys (``method``, ``steps``, ``iterations``, ``wall_time``,
  ``setup_time``, ``us_per_step``, ``bandwidth``) and the family's own;
* the energy ledger and its growth check (:func:`vibrocontact.energy.check_energy`) and the
  :class:`~vibrocontact.result.Result`.

Adding a family is one module that defines ``FAMILY = Family(name, setup)`` and one line in
``vibrocontact.methods.METHODS``; ``integrate(method=...)`` also takes a :class:`Family`.
"""
from __future__ import annotations

import functools
import inspect
import math
import time
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from .energy import check_energy
from .problem import Problem, check_scalar
from .result import Result, RunArrays, build_result

#: The options that the driver itself takes, for every family.
DRIVER_OPTIONS = ("energy_tolerance", "stop_at_rest", "rest_velocity")


@dataclass
class Prepared:
    """What a family's set-up hands to the driver.

    loop : the compiled time loop, called as ``loop(*head, saved, *tail)`` where ``saved`` is
        the :class:`~vibrocontact.records.SavedRows` of ``store`` (:meth:`RunArrays.saved_rows
        <vibrocontact.result.RunArrays.saved_rows>`); it returns ``(status, last_step, *more)``.
        ``head`` and ``tail`` hold the family's records (:mod:`vibrocontact.records`), options
        and scratch.
    store : the saved rows (:func:`vibrocontact.result.allocate`).
    failure : ``failure(status, where, more) -> Exception`` for a status >= 2 (``where`` names
        the step and its time).
    report : ``report(last_step, more) -> dict``: the family's own ``stats`` (it may also
        warn).
    stored_energy : ``stored_energy(result) -> (rows,) array`` of energy held by contact
        springs, for the energy ledger; None: none.
    energy_window : the window of the growth check's envelope
        (:func:`vibrocontact.energy.balance_growth`): 1 for a scheme whose free step conserves
        the balance exactly, so that a rise at any step counts; None (a quarter of the run) for
        one whose measured energy oscillates.
    """

    loop: Any
    head: tuple
    store: RunArrays
    tail: tuple
    failure: Callable[[int, str, tuple], Exception]
    report: Callable[[int, tuple], dict]
    stored_energy: Callable[[Result], Any] | None = None
    energy_window: int | None = None


@dataclass(frozen=True)
class Family:
    """A method family: ``setup(problem, rest, **options) -> Prepared``.

    ``rest`` is ``(rest_from, rest_tol)``: the time after which the loop may stop at rest
    (``inf``: never) and the speed below which the structure counts as resting (<= 0: 1e-6 of
    the peak speed). The set-up's keyword parameters are the family's options; with
    :data:`DRIVER_OPTIONS` they are the options of ``integrate(..., method=family)``. Calling the
    family runs it: ``family(problem, **options)``.
    """

    name: str
    setup: Callable[..., Prepared]

    def options(self) -> list[str]:
        """The option names, the family's own first."""
        own = keyword_parameters(self.setup, skip=2)
        return list(own) + [o for o in DRIVER_OPTIONS if o not in own]

    def __call__(self, problem: Problem, **options) -> Result:
        return drive(self, problem, **options)


def keyword_parameters(function: Callable, skip: int = 0) -> tuple[str, ...]:
    """Names of the parameters of ``function`` that can be passed by keyword, after its first
    ``skip`` ones."""
    params = list(signature(function).parameters.values())[skip:]
    return tuple(p.name for p in params if p.kind in (p.KEYWORD_ONLY, p.POSITIONAL_OR_KEYWORD))


def takes_any_keyword(function: Callable) -> bool:
    """Whether ``function`` has a ``**kwargs`` parameter."""
    return any(p.kind == p.VAR_KEYWORD for p in signature(function).parameters.values())


def signature(function: Callable) -> inspect.Signature:
    """``inspect.signature(function)``, cached for the last 64 hashable callables: it costs
    tens of microseconds, which every ``integrate`` call paid for its method's options (a
    function's signature does not change once defined; a Signature is immutable)."""
    try:
        return _cached_signature(function)
    except TypeError:  # an unhashable callable: not cached
        return inspect.signature(function)


_cached_signature = functools.lru_cache(maxsize=64)(inspect.signature)


def drive(family: Family, problem: Problem, *, energy_tolerance: float = 1e-2,
          stop_at_rest: float | None = None, rest_velocity: float | None = None,
          **options) -> Result:
    """Run ``family`` on a prepared problem (see :func:`vibrocontact.integrate`)."""
    t_setup = time.perf_counter()
    energy_tolerance = check_scalar("energy_tolerance", energy_tolerance)
    rest = (math.inf if stop_at_rest is None else check_scalar("stop_at_rest", stop_at_rest),
            -1.0 if rest_velocity is None else check_scalar("rest_velocity", rest_velocity))
    run = family.setup(problem, rest, **options)
    plan, store = problem.plan, run.store
    args = (*run.head, store.saved_rows(plan), *run.tail)
    loop = ready(run.loop, *args)  # numba's cache loaded before the timer starts
    setup_time = time.perf_counter() - t_setup
    t_run = time.perf_counter()
    out = loop(*args)
    wall = time.perf_counter() - t_run
    status, last, more = int(out[0]), int(out[1]), tuple(out[2:])
    if status >= 2:
        raise run.failure(status, f"step {last} (t = {last * problem.dt:.6g})", more)
    iterations = store.iteration_total()
    stats = dict(method=family.name, steps=last, iterations=iterations, wall_time=wall,
                 setup_time=setup_time, us_per_step=1e6 * wall / max(last, 1),
                 bandwidth=problem.p)
    stats.update(run.report(last, more))

    def energy(res):
        if not problem.energy_judged:
            return math.nan
        stored = None if run.stored_energy is None else run.stored_energy(res)
        return check_energy(problem, res, energy_tolerance, stored=stored, method=family.name,
                            window=run.energy_window)

    return build_result(plan, store, last, status, stats, energy=energy)


def _type_key(a):
    """What numba's type of an argument depends on, cheaply: for an array its dtype, rank,
    layout and flags (``numba.typeof`` costs about 50 us an array); for a record (a tuple) its
    class and its entries' keys."""
    if type(a) is np.ndarray:
        return (a.dtype, a.ndim, a.flags.num & _LAYOUT_FLAGS)
    if isinstance(a, tuple):  # its arrays inline: a record holds dozens, and calls cost
        return (type(a), *[(x.dtype, x.ndim, x.flags.num & _LAYOUT_FLAGS)
                           if type(x) is np.ndarray else _type_key(x) for x in a])
    if isinstance(a, np.ndarray):  # a subclass
        return (type(a), a.dtype, a.ndim, a.flags.num & _LAYOUT_FLAGS)
    return type(a)


# the bits of ``ndarray.flags.num`` numba's array type depends on: C and F contiguous (1, 2),
# aligned (256), writeable (1024); one integer read instead of four flag attributes
_LAYOUT_FLAGS = 1 | 2 | 256 | 1024


_READY: set = set()


def ready(loop, *args):
    """Compile (or load from numba's cache) ``loop`` for these arguments' types now, so that a
    timer started after this call measures the run, not the loading of the cache. Each type
    combination is made ready once per process."""
    if not hasattr(loop, "compile"):  # with NUMBA_DISABLE_JIT=1 a plain function
        return loop
    key = (id(loop), tuple(_type_key(a) for a in args))
    if key not in _READY:
        import numba
        loop.compile(tuple(numba.typeof(a) for a in args))
        _READY.add(key)
    return loop
