"""The plain result object every method returns, and the solver's exceptions."""
from __future__ import annotations

import math
import os
import sys
from dataclasses import dataclass, field

import numpy as np

from .records import SavedRows


_PACKAGE_DIR = os.path.dirname(os.path.abspath(__file__)) + os.sep


def caller_stacklevel() -> int:
    """The ``stacklevel`` of a ``warnings.warn`` in the function that calls this one that names
    the first frame outside this package: the user's call of ``integrate``, or of the scene or
    study that called it, however many of the package's frames lie between."""
    frame, level = sys._getframe(1), 1
    while frame is not None and os.path.abspath(frame.f_code.co_filename).startswith(_PACKAGE_DIR):
        frame, level = frame.f_back, level + 1
    return level


class ContactSolverError(RuntimeError):
    """The contact problem of a step could not be solved (cycling, iteration cap, singular).

    Examples
    --------
    >>> import numpy as np, vibrocontact as vc
    >>> model = vc.Model(np.eye(2), np.zeros((2, 2)))
    >>> wall = vc.Contact(normal=[0.0, 1.0], tangent=[1.0, 0.0], gap=0.01, friction=0.2)
    >>> try:  # the paper's loop alone, capped at one iteration, cannot settle the impact
    ...     vc.integrate(model, [wall], [0.0, 0.0], [1.0, 1.0], 0.1, 0.005,
    ...                  max_iterations=1, contact_solve="paper")
    ... except vc.ContactSolverError as error:
    ...     print(type(error).__name__)
    ContactSolverError
    """


class ContactWarning(UserWarning):
    """At some steps no Coulomb-consistent state existed at the acceleration level (a
    Painleve-type case) and the forces of the impulse level were used (see the message and
    ``stats["impulse_level_resolutions"]``).

    Examples
    --------
    >>> import warnings, vibrocontact as vc
    >>> issubclass(vc.ContactWarning, UserWarning)  # filter it like any warning
    True
    >>> with warnings.catch_warnings():
    ...     warnings.simplefilter("error", vc.ContactWarning)  # turn it into an error
    """


class EnergyGrowthWarning(UserWarning):
    """The mechanical energy of a passive system grew over the run beyond the tolerance
    (numerical instability of the scheme or of the contact treatment).

    Examples
    --------
    >>> import warnings, vibrocontact as vc
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     res = vc.integrate(vc.Model([[1.0]], [[1.0]]), [], [1.0], [0.0], 1.0, 0.1)
    >>> [w.category.__name__ for w in caught]  # the trapezoidal rule conserves the energy
    []
    """


class StabilityWarning(UserWarning):
    """The chosen GN22 parameters are only conditionally stable for this model.

    Examples
    --------
    >>> import warnings, vibrocontact as vc
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     res = vc.integrate(vc.Model([[1.0]], [[1.0]]), [], [1.0], [0.0], 1.0, 0.5,
    ...                        beta0=0.0)
    >>> caught[0].category.__name__
    'StabilityWarning'
    """


@dataclass
class Result:
    """What :func:`integrate` returns. Arrays have one row per saved time; the fields mean the
    same for every method family.

    By default every step ``t_k = k dt`` is saved. ``integrate(..., save_every=k)`` keeps every
    k-th step and the last one, ``integrate(..., t_eval=times)`` the grid steps nearest to the
    given times (a run stopped at rest also keeps the step it stopped at); the running
    reductions below are computed over every step, saved or not.

    Attributes
    ----------
    t : (N,) the grid times of the saved steps (``k dt``, not the requested ``t_eval``);
        :attr:`steps` gives their step indices ``k``.
    u, v, a : (N, n) displacements, velocities, accelerations.
    state : (N, pairs) int: 0 open, 1 stick, 2 slip (state at each time, after the step).
    slip_sign : (N, pairs) +1/-1: slip direction along the tangent row (where state == 2).
    normal_force : (N, pairs) ``F_N >= 0`` at each time (compression positive).
    tangent_force : (N, pairs) friction on the structure along ``+tangent`` (opposes slip).
    normal_impulse, tangent_impulse : (N, pairs) impulses transmitted during the step that ends
        at each time (row of step 0 is zero); they include the velocity jumps of impacts. With
        saving less they are still the impulse of that one step (the totals over every step are
        ``total_normal_impulse``, ``total_tangent_impulse``).
    lambda0, lambda1 : (N, pairs, 2) the paper's multipliers of each step, ``[..., 0]`` normal,
        ``[..., 1]`` tangential (paper convention: force on the structure ``-P^T lambda``):
        ``lambda0`` the forces at ``t + dt`` that place closed pairs exactly (position level),
        ``lambda1`` the impulses of the velocity jump (plastic impact). Constraint family only
        (zeros at step 0); NaN for the families that have no multipliers (force laws,
        Moreau-Jean).
    iterations : (N,) iterations of each step (constraint: active-set passes; force laws:
        Newton iterations; Moreau-Jean: Lemke pivots).
    u_min, u_max : (n,) the smallest and largest displacement of each DOF over every step of
        the run (length units); ``u_min_step``, ``u_max_step`` (n,) int, the first step at
        which each occurs (time ``step * dt``).
    total_normal_impulse, total_tangent_impulse : (pairs,) the sums of the step impulses over
        every step (force x time units; the tangential one along ``+tangent``, as
        ``tangent_impulse``).
    impacts : (pairs,) int, the number of steps, over every step of the run, of a pair open
        (state 0) at the step's start that transmit a positive normal impulse or end closed
        (a plastic impact that releases within its step counts; for a prescribed-force pair:
        its force coming on).
    rest_time : the time at which the run stopped at rest (``status == 1``), NaN otherwise.
    stats : dict. Every family reports the keys of :data:`COMMON_STATS`: ``method``, ``steps``
        (steps taken), ``iterations`` (sum of ``iterations`` over every step),
        ``contact_solver_iterations`` (loop iterations, Newton iterations or Lemke pivots of the
        contact problem), ``lemke_pivots`` (0 where no LCP is solved),
        ``impulse_level_resolutions`` (constraint family; 0 elsewhere), ``wall_time`` (s, the
        time loop), ``setup_time`` (s, compiling or loading the compiled kernel included),
        ``us_per_step``, ``bandwidth``, ``energy_growth`` (see
        :func:`vibrocontact.energy.energy_growth`; NaN where not judged), ``saved_rows``,
        ``result_bytes`` (= :attr:`nbytes`). The families add their own counts (e.g.
        ``lcp_steps``, ``loop_failures``, ``loop_rejections``, ``rejected_by`` of the
        constraint family, see :func:`vibrocontact.methods.constraint.setup`; ``newton_iterations``
        of the force laws; ``contact_solves`` of Moreau-Jean).
    status : 0 reached ``t_end``, 1 stopped at rest (see ``stop_at_rest``).
    message : str

    Examples
    --------
    >>> import vibrocontact as vc
    >>> res = vc.integrate(vc.Model([[1.0]], [[1.0]]), [], [1.0], [0.0], 1.0, 0.5)
    >>> res.t
    array([0. , 0.5, 1. ])
    >>> res.u.shape, res.status
    ((3, 1), 0)
    >>> few = vc.integrate(vc.Model([[1.0]], [[1.0]]), [], [1.0], [0.0], 1.0, 0.1,
    ...                    save_every=4)
    >>> few.steps, float(few.u_min[0]) == float(vc.integrate(
    ...     vc.Model([[1.0]], [[1.0]]), [], [1.0], [0.0], 1.0, 0.1).u.min())
    (array([ 0,  4,  8, 10]), True)
    """

    t: np.ndarray
    u: np.ndarray
    v: np.ndarray
    a: np.ndarray
    state: np.ndarray
    slip_sign: np.ndarray
    normal_force: np.ndarray
    tangent_force: np.ndarray
    normal_impulse: np.ndarray
    tangent_impulse: np.ndarray
    lambda0: np.ndarray
    lambda1: np.ndarray
    iterations: np.ndarray
    stats: dict = field(default_factory=dict)
    status: int = 0
    message: str = ""
    dt: float = math.nan
    u_min: np.ndarray | None = None
    u_max: np.ndarray | None = None
    u_min_step: np.ndarray | None = None
    u_max_step: np.ndarray | None = None
    total_normal_impulse: np.ndarray | None = None
    total_tangent_impulse: np.ndarray | None = None
    impacts: np.ndarray | None = None
    rest_time: float = math.nan

    @property
    def steps(self) -> np.ndarray:
        """(N,) int, the step index ``k`` of each saved row (``t = k dt``)."""
        return np.rint(self.t / self.dt).astype(np.int64)

    @property
    def nbytes(self) -> int:
        """Bytes of the arrays with one row per saved time (:data:`SAVED_FIELDS`): for a run
        that reached ``t_end``, :func:`result_bytes` of its saved rows, as stated before the run
        (:func:`vibrocontact.problem.run_bytes` adds what the run needs besides)."""
        return sum(getattr(self, name).nbytes for name in SAVED_FIELDS)


def result_bytes(n: int, pairs: int, rows: int) -> int:
    """Bytes of a result with ``rows`` saved times, ``n`` DOF and ``pairs`` pairs: per row the
    time and the iteration count, ``u, v, a`` (``3 n``), and ten numbers per pair (state, slip
    sign, two forces, two impulses, four multipliers), 8 bytes each."""
    return 8 * rows * (3 * n + 2 + 10 * pairs)


SAVED_FIELDS = ("t", "u", "v", "a", "state", "slip_sign", "normal_force",
                "tangent_force", "normal_impulse", "tangent_impulse", "lambda0", "lambda1",
                "iterations")
"""The fields of :class:`Result` with one row per saved time."""

COMMON_STATS = ("method", "steps", "iterations", "contact_solver_iterations", "lemke_pivots",
                "impulse_level_resolutions", "wall_time", "setup_time", "us_per_step",
                "bandwidth", "energy_growth", "saved_rows", "result_bytes")
"""The ``Result.stats`` keys every method family reports (see :class:`Result`)."""


# ---- saving less: which steps are kept, the arrays of a run, the Result built from them ---------

@dataclass(frozen=True)
class SavePlan:
    """Which steps of a run of ``nsteps`` steps are saved: every ``stride``-th one and the last
    (``stride >= 1``), or, with ``stride == 0``, the sorted distinct steps ``keep``.

    The compiled loops write every step into the row the next kept step will occupy and move on
    to the next row only at a kept step (:func:`vibrocontact.loop_parts.keep_step`), so a step that
    is not kept is overwritten by the next one; one spare row takes the steps after the last
    kept one of a ``keep`` that ends before ``nsteps``."""

    nsteps: int
    dt: float
    stride: int = 1
    keep: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))

    @property
    def rows(self) -> int:
        """Rows the run's arrays get."""
        if self.stride:
            return self.nsteps // self.stride + 1 + int(self.nsteps % self.stride != 0)
        return self.keep.size + int(self.keep.size == 0 or self.keep[-1] != self.nsteps)

    @property
    def every_step(self) -> bool:
        return self.stride == 1

    def kernel_arrays(self) -> tuple[np.ndarray, np.ndarray]:
        """``(plan, keep)`` as the compiled loops take them: ``plan = [nsteps, stride]``."""
        return (np.array([self.nsteps, self.stride], np.int64),
                np.require(self.keep, np.int64, ("C", "W", "A")))

    def filled_steps(self, last: int) -> np.ndarray:
        """Steps of the rows filled by a run that ended at step ``last`` (``<= nsteps``): the
        kept steps up to it, and ``last`` itself when it is not one (a stop at rest)."""
        if self.stride:
            steps = np.arange(0, last + 1, self.stride, dtype=np.int64)
            if last == self.nsteps and self.nsteps % self.stride:
                steps = np.append(steps, np.int64(last))
        else:
            steps = self.keep[self.keep <= last]
        if last < self.nsteps and (steps.size == 0 or steps[-1] != last):
            steps = np.append(steps, np.int64(last))
        return steps


@dataclass
class RunArrays:
    """The arrays a compiled loop fills (see :func:`allocate`), in the order the loops take
    them: ``u, v, a`` (rows, n); ``state, slip_sign, normal_force, tangent_force,
    normal_impulse, tangent_impulse`` (rows, pairs); ``lambda0, lambda1`` (rows, 2 pairs);
    ``iterations`` (rows,); then the running reductions ``extremes`` (2, n) (min, max of u),
    ``extreme_steps`` (2, n), ``pair_totals`` (2, pairs) (normal, tangential impulse),
    ``pair_counts`` (2, pairs) (impacts, the state at the last step), ``iteration_counts``
    (``iteration_counts[m]``: steps with m iterations, after step 0); and ``anchor``
    (rows, pairs), the spring-dashpot law's anchors (force-law family)."""

    u: np.ndarray
    v: np.ndarray
    a: np.ndarray
    state: np.ndarray
    slip_sign: np.ndarray
    normal_force: np.ndarray
    tangent_force: np.ndarray
    normal_impulse: np.ndarray
    tangent_impulse: np.ndarray
    lambda0: np.ndarray
    lambda1: np.ndarray
    iterations: np.ndarray
    extremes: np.ndarray
    extreme_steps: np.ndarray
    pair_totals: np.ndarray
    pair_counts: np.ndarray
    iteration_counts: np.ndarray
    anchor: np.ndarray

    def saved_rows(self, plan: SavePlan) -> SavedRows:
        """The record the compiled loops store into: the per-row arrays (``u`` ..
        ``iterations``: :data:`SAVED_FIELDS` without the times, which the loops do not store),
        ``plan``'s kept steps and the running reductions."""
        return SavedRows(*(getattr(self, name) for name in SAVED_FIELDS if name != "t"),
                         *plan.kernel_arrays(), self.extremes, self.extreme_steps,
                         self.pair_totals, self.pair_counts, self.iteration_counts)

    def iteration_total(self) -> int:
        """Iterations summed over every step (from ``iteration_counts``)."""
        h = self.iteration_counts
        return int(np.arange(h.size) @ h)


def allocate(plan: SavePlan, n: int, pairs: int, multipliers: bool, max_iterations: int,
             anchors: bool = False) -> RunArrays:
    """The arrays of a run saved by ``plan`` (zeros; ``slip_sign`` ones; the multipliers NaN
    when the family has none (``multipliers=False``); the extremes at +-inf; ``anchor`` with
    one row per saved time only for a family that has them (``anchors=True``), else one row;
    ``iteration_counts`` with bins ``0..max_iterations`` and one for more)."""
    rows = plan.rows

    def multiplier_rows():
        # zeros are pages never touched until written: a run stopped at rest long before its
        # cap writes only its own rows
        shape = (rows, 2 * pairs)
        return np.zeros(shape) if multipliers else np.full(shape, math.nan)

    extremes = np.empty((2, n))
    extremes[0], extremes[1] = math.inf, -math.inf
    return RunArrays(
        *(np.zeros((rows, n)) for _ in range(3)), np.zeros((rows, pairs), np.int64),
        np.ones((rows, pairs)), *(np.zeros((rows, pairs)) for _ in range(4)),
        multiplier_rows(), multiplier_rows(), np.zeros(rows, np.int64),
        extremes, np.zeros((2, n), np.int64), np.zeros((2, pairs)),
        np.zeros((2, pairs), np.int64), np.zeros(int(max_iterations) + 2, np.int64),
        np.zeros((rows if anchors else 1, pairs)))


def build_result(plan: SavePlan, arrays: RunArrays, last: int, status: int, stats: dict,
                 energy=None) -> Result:
    """The :class:`Result` of a run that ended at step ``last`` with ``status``: the filled rows
    of ``arrays`` (views, no copy), their times, the reductions, ``stats`` completed with
    ``energy_growth = energy(result)`` (NaN without ``energy``), the saved rows and bytes."""
    steps = plan.filled_steps(last)
    k = steps.size
    c = arrays.state.shape[1]
    rows = slice(0, k)
    t = steps.astype(np.float64)
    t *= plan.dt  # the grid's k dt, as the loops compute it
    res = Result(
        t=t, u=arrays.u[rows], v=arrays.v[rows], a=arrays.a[rows], state=arrays.state[rows],
        slip_sign=arrays.slip_sign[rows], normal_force=arrays.normal_force[rows],
        tangent_force=arrays.tangent_force[rows], normal_impulse=arrays.normal_impulse[rows],
        tangent_impulse=arrays.tangent_impulse[rows],
        lambda0=arrays.lambda0[rows].reshape(k, c, 2),
        lambda1=arrays.lambda1[rows].reshape(k, c, 2), iterations=arrays.iterations[rows],
        status=int(status), message=STATUS_MESSAGES[int(status)], dt=plan.dt,
        u_min=arrays.extremes[0].copy(), u_max=arrays.extremes[1].copy(),
        u_min_step=arrays.extreme_steps[0].copy(), u_max_step=arrays.extreme_steps[1].copy(),
        total_normal_impulse=arrays.pair_totals[0].copy(),
        total_tangent_impulse=arrays.pair_totals[1].copy(),
        impacts=arrays.pair_counts[0].copy(),
        rest_time=last * plan.dt if status == 1 else math.nan)
    res.stats = dict(stats)
    res.stats["energy_growth"] = math.nan if energy is None else energy(res)
    res.stats.update(saved_rows=int(k), result_bytes=res.nbytes)
    missing = [key for key in COMMON_STATS if key not in res.stats]
    if missing:  # a family that forgot one: a bug here, not the user's
        raise AssertionError(f"stats of method {stats.get('method')!r} lack {missing}")
    return res


STATUS_MESSAGES = {
    0: "reached t_end",
    1: "stopped: the structure came to rest",
}
