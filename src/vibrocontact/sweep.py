"""Run a function over a parameter grid, with a progress bar, an on-disk cache and joblib.

:func:`sweep` calls ``fn(**params)`` for every point of a grid and returns the results in grid
order. Each result is pickled under ``cache_dir/<function name>/<key>.pkl``; the key is the
SHA-256 of the function's qualified name, the parameters and ``vibrocontact.__version__`` (plus
an optional ``salt``), so a change of any of them is a cache miss and a repeated call is read
back from disk. ``n_jobs > 1`` runs the misses in parallel through joblib (processes); the
function must then be importable (a module-level function) or picklable by cloudpickle.
"""
from __future__ import annotations

import hashlib
import itertools
import json
import os
import pickle
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping

import numpy as np

#: Default cache directory (relative to the working directory); ``VIBROCONTACT_CACHE`` overrides.
DEFAULT_CACHE_DIR = Path(".cache") / "vibrocontact"


def default_cache_dir() -> Path:
    """``$VIBROCONTACT_CACHE`` if set, else ``.cache/vibrocontact`` under the working directory."""
    return Path(os.environ.get("VIBROCONTACT_CACHE", DEFAULT_CACHE_DIR))


def grid_points(grid) -> list[dict]:
    """The points of a grid: a mapping ``{name: values}`` (Cartesian product, in order, the last
    name varying fastest) or an iterable of dicts (used as they are)."""
    if isinstance(grid, Mapping):
        names = list(grid)
        values = [list(np.atleast_1d(grid[k])) if not isinstance(grid[k], (list, tuple))
                  else list(grid[k]) for k in names]
        return [dict(zip(names, combo)) for combo in itertools.product(*values)]
    return [dict(p) for p in grid]


def _plain(x):
    """JSON-able, canonical form of a parameter value (numpy scalars and arrays included)."""
    if isinstance(x, np.generic):
        return x.item()
    if isinstance(x, np.ndarray):
        return {"__array__": x.tolist(), "dtype": str(x.dtype)}
    if isinstance(x, Mapping):
        return {str(k): _plain(v) for k, v in sorted(x.items(), key=lambda kv: str(kv[0]))}
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    if isinstance(x, float) and not np.isfinite(x):
        return repr(x)
    if x is None or isinstance(x, (bool, int, float, str)):
        return x
    return repr(x)


def function_name(fn: Callable) -> str:
    """``module.qualname`` of ``fn`` (``functools.partial``: its function's name and arguments)."""
    import functools
    if isinstance(fn, functools.partial):
        inner = function_name(fn.func)
        extra = json.dumps({"args": _plain(list(fn.args)), "kw": _plain(fn.keywords)},
                           sort_keys=True)
        return f"{inner}[{extra}]"
    return f"{getattr(fn, '__module__', '?')}.{getattr(fn, '__qualname__', repr(fn))}"


def cache_key(fn: Callable, params: Mapping, version: str | None = None, salt: str = "") -> str:
    """SHA-256 hex key of the function name, the parameters, the package version and ``salt``."""
    if version is None:
        from . import __version__ as version
    payload = json.dumps({"fn": function_name(fn), "params": _plain(dict(params)),
                          "version": str(version), "salt": str(salt)}, sort_keys=True)
    return hashlib.sha256(payload.encode()).hexdigest()


def _folder(fn: Callable) -> str:
    name = getattr(getattr(fn, "func", fn), "__qualname__", "fn")
    return "".join(ch if ch.isalnum() or ch in "._-" else "_" for ch in name)


def _write(path: Path, value) -> None:
    """Atomic pickle write (a parallel worker or an interrupt never leaves half a file)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            pickle.dump(value, fh, protocol=pickle.HIGHEST_PROTOCOL)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def _compute(fn, params, path):
    value = fn(**params)
    if path is not None:
        _write(Path(path), value)
    return value


@dataclass
class SweepResult:
    """The outcome of :func:`sweep`: ``params[i]`` gave ``values[i]``; ``hits`` / ``misses``
    count the cache reads and the computed points; ``paths`` are the cache files (None without
    cache)."""

    params: list
    values: list
    hits: int
    misses: int
    paths: list

    def __len__(self):
        return len(self.values)

    def __iter__(self):
        return iter(zip(self.params, self.values))


def sweep(fn: Callable[..., Any], grid, *, cache_dir: str | os.PathLike | None = None,
          use_cache: bool = True, refresh: bool = False, n_jobs: int = 1,
          progress: bool = True, desc: str | None = None, version: str | None = None,
          salt: str = "") -> SweepResult:
    """Evaluate ``fn(**point)`` for every point of ``grid`` (see :func:`grid_points`).

    Parameters
    ----------
    cache_dir : where results are stored (default :func:`default_cache_dir`); ``use_cache=False``
        neither reads nor writes.
    refresh : recompute every point (and overwrite the cache).
    n_jobs : processes for the misses (joblib; ``-1`` all cores). Results are the same as serial.
    progress : tqdm bar (``tqdm.auto``: a widget in Jupyter, text elsewhere).
    version, salt : parts of the cache key (default version ``vibrocontact.__version__``);
        change ``salt`` when the function's code changes without a version bump.

    Returns
    -------
    SweepResult (values in grid order).
    """
    from tqdm.auto import tqdm

    points = grid_points(grid)
    root = Path(cache_dir) if cache_dir is not None else default_cache_dir()
    paths: list = [None] * len(points)
    values: list = [None] * len(points)
    todo = []
    hits = 0
    for i, p in enumerate(points):
        if use_cache:
            paths[i] = root / _folder(fn) / f"{cache_key(fn, p, version, salt)}.pkl"
            if not refresh and paths[i].exists():
                try:
                    with open(paths[i], "rb") as fh:
                        values[i] = pickle.load(fh)
                    hits += 1
                    continue
                except (EOFError, pickle.UnpicklingError, AttributeError, ImportError):
                    pass  # unreadable entry: recompute it
        todo.append(i)
    label = desc or f"sweep {getattr(getattr(fn, 'func', fn), '__name__', 'fn')}"
    bar = tqdm(total=len(points), initial=hits, desc=label, disable=not progress, leave=False)
    try:
        if n_jobs == 1 or len(todo) <= 1:
            for i in todo:
                values[i] = _compute(fn, points[i], paths[i])
                bar.update(1)
        else:
            from joblib import Parallel, delayed
            jobs = Parallel(n_jobs=n_jobs, return_as="generator")(
                delayed(_compute)(fn, points[i], paths[i]) for i in todo)
            for i, value in zip(todo, jobs):
                values[i] = value
                bar.update(1)
    finally:
        bar.close()
    return SweepResult(params=points, values=values, hits=hits, misses=len(todo), paths=paths)


def clear_cache(fn: Callable | None = None, cache_dir: str | os.PathLike | None = None) -> int:
    """Delete the cached results of ``fn`` (or all of them); returns the number of files removed."""
    root = Path(cache_dir) if cache_dir is not None else default_cache_dir()
    base = root / _folder(fn) if fn is not None else root
    count = 0
    if base.exists():
        for path in base.rglob("*.pkl"):
            path.unlink()
            count += 1
    return count


def as_columns(result: SweepResult, keys: Iterable[str] | None = None) -> dict:
    """Columns of a sweep whose values are dicts: ``{name: array}`` for every parameter and
    every key of the values (``keys``: a subset)."""
    out = {}
    if not result.params:
        return out
    for name in result.params[0]:
        out[name] = np.array([p[name] for p in result.params])
    keys = list(keys) if keys is not None else list(result.values[0])
    for k in keys:
        out[k] = np.array([v[k] for v in result.values])
    return out
