"""Run a function over a parameter grid, with a progress bar, an on-disk cache and joblib.

:func:`sweep` calls ``fn(**params)`` for every point of a grid and returns the results in grid
order. With the cache on (the default) each result is stored under
``cache_dir/<function name>/<key>.json`` (plus ``<key>.npz`` when it holds numpy arrays) and a
repeated call reads it back.

What the cache guarantees
-------------------------
* **It runs no code.** Entries are JSON and ``.npz`` files read with ``allow_pickle=False``;
  nothing is ever unpickled, so a file planted in the cache folder cannot execute anything.
* **It does not return stale or altered data.** The key is the SHA-256 of the function's own
  source (``inspect.getsource``; its code object when there is no source file; closure cells,
  defaults and ``functools.partial`` arguments included), of every ``*.py`` file of the
  installed ``vibrocontact`` package (so any edit of the package is a miss), of the package
  version, of the Python and numpy versions, of ``salt`` and of the parameters in a canonical, type-tagged form (``1``, ``1.0``
  and ``True`` are different keys; ``numpy.float64(1.0)`` and ``1.0`` are the same). Parameters
  it cannot put in that form raise :class:`TypeError` naming the parameter. Global variables
  that a function outside the package reads are not part of the key: pass them as parameters. Every entry carries
  the SHA-256 of its content; an entry that does not match, cannot be read, belongs to another
  user or was written for another key is recomputed (and rewritten). A folder of entries that
  belongs to another user or that others may write to is neither read nor written. Cache trouble never
  raises out of :func:`sweep`: at worst the point is computed again and not stored.
* **Writes are atomic and not duplicated.** A result is written to a temporary file in the same
  folder and moved into place with :func:`os.replace`; temporaries left by a killed process
  are removed once they are an hour old, and by :func:`clear_cache`. A per-key lock
  (``fcntl.flock`` on ``<key>.lock``) makes a second process that wants the same point wait for
  the first and read its result instead of computing it again.
* **Failures are not cached.** An exception from ``fn`` propagates and nothing is written. A
  function can also mark a result as not to be stored: return a dict with ``"cache": False``
  (e.g. ``{"failed": "Siconos not available", "cache": False}``); it is returned as it is and
  computed again next time.
* **Private.** The cache folder is created with mode 0700 and its files with mode 0600; by
  default it is the per-user cache folder of the platform
  (``platformdirs.user_cache_dir("vibrocontact")``, e.g. ``~/.cache/vibrocontact`` on Linux),
  or ``$VIBROCONTACT_CACHE``.

Values that can be stored: ``None``, ``bool``, ``int``, ``float`` (NaN and infinities too),
``str``, lists, tuples and dicts with ``str`` keys of those, numpy arrays (not of ``object``
dtype) and numpy scalars. They come back exactly, with their types and dtypes. Anything else
raises :class:`TypeError` naming the value's place (``value['curves'][2]``).

Timings do not belong in this cache: a CPU time read back from disk is a measurement of some
earlier build on some earlier machine. Functions whose results include timings should measure
them afresh at each build (call them with ``use_cache=False``, or cache only the slow,
deterministic part).

``n_jobs > 1`` runs the misses in parallel through joblib (processes); the function must then
be importable (a module-level function) or picklable by cloudpickle. joblib's pickling happens
in memory between this process and its own workers, never through the cache folder.

Studies too large for one machine: ``backend=`` names any joblib backend, e.g. ``"dask"``
(a ``dask.distributed`` cluster; a ``Client`` must be open in this process) or ``"ray"`` (after
``ray.util.joblib.register_ray()``). The workers then only compute ``fn(**point)``; this
process reads and writes the cache, so the workers need neither see the cache folder nor be
able to write to it, and the results are those of a serial run. Dask and Ray send the
function and its results between processes as pickles (over their own connections, never
through the cache folder): run them only on a cluster of your own, bound to addresses you
control (127.0.0.1 for a local one)::

    from dask.distributed import Client, LocalCluster
    with LocalCluster(n_workers=2, host="127.0.0.1", dashboard_address="127.0.0.1:0") as cluster, \
            Client(cluster):
        out = sweep(fn, grid, backend="dask")   # n_jobs defaults to every worker
"""
from __future__ import annotations

import contextlib
import functools
import hashlib
import inspect
import io
import itertools
import json
import os
import platform
import re
import stat
import tempfile
import time
import types
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping

import numpy as np

try:  # POSIX; elsewhere the cache works without the per-key lock
    import fcntl
except ImportError:  # pragma: no cover
    fcntl = None

#: Layout of the entries; bump it when the file format changes (old entries become misses).
FORMAT = 1
#: Temporaries older than this (s) are left over by a killed writer and are removed.
STALE_TEMP_AGE = 3600.0
_TEMP_PREFIX = ".tmp-"
#: Names of the files of the cache (and of the pickles and temporaries of versions before 0.3).
_OWN_FILE = re.compile(r"[0-9a-f]{64}\.(json|npz|lock|pkl)|\.tmp-\w+\.tmp|tmp\w+\.tmp")


def default_cache_dir() -> Path:
    """``$VIBROCONTACT_CACHE`` if set, else the per-user cache folder of the platform,
    ``platformdirs.user_cache_dir("vibrocontact")`` (``~/.cache/vibrocontact`` on Linux).

    Examples
    --------
    >>> default_cache_dir()  # doctest: +SKIP
    PosixPath('/home/me/.cache/vibrocontact')
    """
    env = os.environ.get("VIBROCONTACT_CACHE")
    if env:
        return Path(env)
    import platformdirs
    return Path(platformdirs.user_cache_dir("vibrocontact"))


def grid_points(grid) -> list[dict]:
    """The points of a grid: a mapping ``{name: values}`` (Cartesian product, in order, the last
    name varying fastest) or an iterable of dicts (used as they are).

    Examples
    --------
    >>> grid_points({"a": [1, 2], "b": [10, 20]})
    [{'a': 1, 'b': 10}, {'a': 1, 'b': 20}, {'a': 2, 'b': 10}, {'a': 2, 'b': 20}]
    """
    if isinstance(grid, Mapping):
        names = list(grid)
        values = [list(np.atleast_1d(grid[k])) if not isinstance(grid[k], (list, tuple))
                  else list(grid[k]) for k in names]
        return [dict(zip(names, combo)) for combo in itertools.product(*values)]
    return [dict(p) for p in grid]


# ------------------------------------------------------------------ canonical form of the key


def _canonical(x, where: str):
    """Type-tagged, JSON-able form of a parameter value; TypeError (naming ``where``) if none."""
    if x is None or type(x) is str:
        return x
    if type(x) is bool:
        return {"bool": x}
    if type(x) is int:
        return {"int": hex(x)}
    if type(x) in (float, np.float64):  # float64 is a float: same arithmetic, same key
        return {"float": float(x).hex()}
    if isinstance(x, np.generic):
        if x.dtype.hasobject:
            raise TypeError(f"parameter {where}: numpy object scalar cannot be part of a key")
        return {"np": x.dtype.str, "hex": np.asarray(x).tobytes().hex()}
    if type(x) is np.ndarray:
        if x.dtype.hasobject:
            raise TypeError(f"parameter {where}: numpy array of dtype object cannot be part "
                            "of a key")
        return {"ndarray": x.dtype.str, "shape": list(x.shape),
                "sha256": hashlib.sha256(np.ascontiguousarray(x).tobytes()).hexdigest()}
    if type(x) in (list, tuple):
        return {type(x).__name__: [_canonical(v, f"{where}[{i}]") for i, v in enumerate(x)]}
    if type(x) is dict:
        for k in x:
            if type(k) is not str:
                raise TypeError(f"parameter {where}: dict key {k!r} is not a str")
        return {"dict": [[k, _canonical(x[k], f"{where}[{k!r}]")] for k in sorted(x)]}
    if callable(x):
        return {"callable": _function_identity(x, where)}
    raise TypeError(f"parameter {where}: cannot make a cache key of a {type(x).__name__} "
                    f"({x!r:.80}); use numbers, strings, bools, None, numpy arrays or "
                    "lists/tuples/dicts of them, or use_cache=False")


def _const_fingerprint(c):
    """A code constant in a form that is the same in every process (frozenset order is not)."""
    if isinstance(c, types.CodeType):
        return _code_fingerprint(c)
    if isinstance(c, tuple):
        return ["tuple", [_const_fingerprint(e) for e in c]]
    if isinstance(c, frozenset):
        return ["frozenset", sorted(json.dumps(_const_fingerprint(e)) for e in c)]
    return [type(c).__name__, repr(c)]


def _code_fingerprint(code: types.CodeType) -> list:
    """What a code object computes (bytecode, constants, names), without its line numbers."""
    consts = [_const_fingerprint(c) for c in code.co_consts]
    return [code.co_code.hex(), consts, list(code.co_names), list(code.co_varnames),
            list(code.co_freevars), code.co_argcount, code.co_kwonlyargcount]


def _function_identity(fn: Callable, where: str = "fn") -> dict:
    """Name, source hash, defaults and closure of ``fn`` (TypeError if it cannot be identified)."""
    if isinstance(fn, functools.partial):
        return {"partial": _function_identity(fn.func, where),
                "args": _canonical(list(fn.args), f"{where}.args"),
                "keywords": _canonical(dict(fn.keywords), f"{where}.keywords")}
    if isinstance(fn, types.MethodType):
        raise TypeError(f"{where}: bound method {fn!r:.80} cannot be identified for the cache; "
                        "use a plain function or use_cache=False")
    if isinstance(fn, types.BuiltinFunctionType):
        return {"builtin": f"{fn.__module__}.{fn.__qualname__}"}
    if not isinstance(fn, types.FunctionType):
        raise TypeError(f"{where}: cannot identify {type(fn).__name__} {fn!r:.80} for the cache; "
                        "use a plain function, a lambda or functools.partial, or use_cache=False")
    if id(fn) in _IDENTIFYING:  # a recursive closure refers to itself
        return {"recursive": f"{fn.__module__}.{fn.__qualname__}"}
    _IDENTIFYING.add(id(fn))
    try:
        code = fn.__code__
        try:
            source = inspect.getsource(fn)
        except (OSError, TypeError):
            source = None
        closure = [_canonical(cell.cell_contents, f"{where} closure variable {name!r}")
                   if _cell_filled(cell) else {"empty": name}
                   for name, cell in zip(code.co_freevars, fn.__closure__ or ())]
        return {"name": f"{fn.__module__}.{fn.__qualname__}",
                "source": hashlib.sha256(source.encode()).hexdigest() if source else None,
                "code": hashlib.sha256(json.dumps(_code_fingerprint(code)).encode()).hexdigest(),
                "defaults": _canonical(list(fn.__defaults__ or ()), f"{where} defaults"),
                "kwdefaults": _canonical(dict(fn.__kwdefaults__ or {}), f"{where} defaults"),
                "closure": closure}
    finally:
        _IDENTIFYING.discard(id(fn))


_IDENTIFYING: set = set()


def _cell_filled(cell) -> bool:
    try:
        cell.cell_contents
    except ValueError:  # an empty cell (the variable is not yet bound)
        return False
    return True


@functools.lru_cache(maxsize=1)
def package_source_hash() -> str:
    """SHA-256 of every ``*.py`` file of the installed ``vibrocontact`` (paths and bytes), once
    per process: any edit of the package makes every cached result a miss."""
    root = Path(__file__).resolve().parent
    h = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        h.update(path.relative_to(root).as_posix().encode() + b"\0")
        h.update(hashlib.sha256(path.read_bytes()).digest())
    return h.hexdigest()


def function_name(fn: Callable) -> str:
    """``module.qualname`` of ``fn`` (``functools.partial``: of its function)."""
    fn = getattr(fn, "func", fn)
    return f"{getattr(fn, '__module__', '?')}.{getattr(fn, '__qualname__', type(fn).__name__)}"


def cache_key(fn: Callable, params: Mapping, version: str | None = None, salt: str = "") -> str:
    """SHA-256 hex key of the function (name, source, code, closure), the package's source, the
    package version, the Python and numpy versions, ``salt`` and the canonical parameters.

    Raises TypeError, naming the parameter, for a value that has no canonical form.

    Examples
    --------
    >>> def f(x):
    ...     return x
    >>> cache_key(f, {"x": 1.0}) == cache_key(f, {"x": 1.0})
    True
    >>> cache_key(f, {"x": 1.0}) == cache_key(f, {"x": 1})
    False
    """
    if version is None:
        from . import __version__ as version
    if not isinstance(params, Mapping):
        raise TypeError(f"params must be a mapping of names to values, not "
                        f"{type(params).__name__}")
    canonical = {}
    for name in sorted(params):
        if type(name) is not str:
            raise TypeError(f"parameter name {name!r} is not a str")
        canonical[name] = _canonical(params[name], repr(name))
    payload = json.dumps({"format": FORMAT, "fn": _function_identity(fn),
                          "package": package_source_hash(), "version": str(version),
                          "python": platform.python_version(), "numpy": np.__version__,
                          "salt": str(salt), "params": canonical}, sort_keys=True)
    return hashlib.sha256(payload.encode()).hexdigest()


def _folder(fn: Callable) -> str:
    name = getattr(getattr(fn, "func", fn), "__qualname__", "fn")
    return "".join(ch if ch.isalnum() or ch in "._-" else "_" for ch in name)[:100] or "fn"


# ------------------------------------------------------------------ encoding of the values


def _encode(x, where: str, arrays: list):
    """JSON form of a value; numpy arrays are appended to ``arrays`` and referenced by index.
    Every JSON object in the output is a one-key tag, so nothing can be mistaken for another."""
    if x is None or type(x) is str or type(x) is bool:
        return x
    if type(x) is int:
        return {"int": hex(x)}  # hex: no limit on the number of digits
    if type(x) is float:
        return {"float": x.hex()}
    if isinstance(x, np.generic):
        if x.dtype.hasobject:
            raise TypeError(f"{where}: numpy object scalar cannot be cached")
        return {"np": [x.dtype.str, np.asarray(x).tobytes().hex()]}
    if type(x) is np.ndarray:
        if x.dtype.hasobject:
            raise TypeError(f"{where}: numpy array of dtype object cannot be cached")
        arrays.append(x)
        return {"ndarray": len(arrays) - 1}
    if type(x) in (list, tuple):
        return {type(x).__name__: [_encode(v, f"{where}[{i}]", arrays) for i, v in enumerate(x)]}
    if type(x) is dict:
        for k in x:
            if type(k) is not str:
                raise TypeError(f"{where}: dict key {k!r} is not a str; cannot cache it")
        return {"dict": [[k, _encode(v, f"{where}[{k!r}]", arrays)] for k, v in x.items()]}
    raise TypeError(f"{where}: cannot cache a {type(x).__name__} ({x!r:.80}); results must be "
                    "numbers, strings, bools, None, numpy arrays/scalars or lists/tuples/dicts "
                    "of them (or use use_cache=False)")


class _Corrupt(Exception):
    """An entry that is not what this module wrote for this key."""


def _decode(x, arrays):
    if x is None or type(x) in (str, bool):
        return x
    if type(x) is not dict or len(x) != 1:
        raise _Corrupt(f"unexpected {type(x).__name__}")
    (tag, v), = x.items()
    if tag == "int":
        return int(v, 16)
    if tag == "float":
        return float.fromhex(v)
    if tag == "np":
        dtype = np.dtype(v[0])
        if dtype.hasobject:
            raise _Corrupt("object dtype")
        return np.frombuffer(bytes.fromhex(v[1]), dtype=dtype)[0]
    if tag == "ndarray":
        return arrays[f"a{int(v)}"]
    if tag == "list":
        return [_decode(e, arrays) for e in v]
    if tag == "tuple":
        return tuple(_decode(e, arrays) for e in v)
    if tag == "dict":
        return {str(k): _decode(e, arrays) for k, e in v}
    raise _Corrupt(f"unknown tag {tag!r}")


# ------------------------------------------------------------------ files


def _private_dir(path: Path) -> None:
    """Create ``path`` (and parents) with mode 0700 for what this call creates."""
    missing = []
    p = path
    while not p.exists():
        missing.append(p)
        p = p.parent
    for p in reversed(missing):
        with contextlib.suppress(FileExistsError):
            p.mkdir(mode=0o700)
            os.chmod(p, 0o700)  # mkdir's mode is masked by the umask


def _write_atomic(path: Path, data: bytes) -> None:
    """Write ``data`` to a 0600 temporary in ``path``'s folder, then move it into place."""
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=_TEMP_PREFIX, suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def _read_own(path: Path) -> bytes:
    """Bytes of ``path`` if it is a regular file of the current user (else _Corrupt)."""
    # no symlinks; O_NONBLOCK: a FIFO planted in place of an entry must not hang the reader
    flags = os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_NONBLOCK", 0)
    fd = os.open(path, flags)
    with os.fdopen(fd, "rb") as fh:
        st = os.fstat(fh.fileno())
        if hasattr(os, "getuid") and st.st_uid != os.getuid():
            raise _Corrupt("owned by another user")
        if not stat.S_ISREG(st.st_mode):
            raise _Corrupt("not a regular file")
        return fh.read()


def _store(path: Path, key: str, value, where: str) -> None:
    """Write the entry of ``key`` (``path`` = ``<key>.json``; arrays in ``<key>.npz``)."""
    arrays: list = []
    encoded = _encode(value, where, arrays)  # TypeError before anything is written
    npz_sha = None
    if arrays:
        buf = io.BytesIO()
        np.savez(buf, **{f"a{i}": a for i, a in enumerate(arrays)})
        npz = buf.getvalue()
        npz_sha = hashlib.sha256(npz).hexdigest()
    body = json.dumps({"format": FORMAT, "key": key, "npz_sha256": npz_sha,
                       "value": encoded}, sort_keys=True).encode()
    _private_dir(path.parent)
    if arrays:
        _write_atomic(path.with_suffix(".npz"), npz)
    # the JSON file is the entry: it is written last and names the npz by its checksum
    _write_atomic(path, hashlib.sha256(body).hexdigest().encode() + b"\n" + body)


def _load(path: Path, key: str):
    """The value stored at ``path`` for ``key``; _Corrupt (or an OSError) if it is not there."""
    raw = _read_own(path)
    checksum, sep, body = raw.partition(b"\n")
    if not sep or checksum != hashlib.sha256(body).hexdigest().encode():
        raise _Corrupt("checksum mismatch")
    doc = json.loads(body)
    if type(doc) is not dict or doc.get("format") != FORMAT or doc.get("key") != key:
        raise _Corrupt("written for another key or format")
    arrays: dict = {}
    if doc.get("npz_sha256") is not None:
        npz = _read_own(path.with_suffix(".npz"))
        if hashlib.sha256(npz).hexdigest() != doc["npz_sha256"]:
            raise _Corrupt("npz checksum mismatch")
        with np.load(io.BytesIO(npz), allow_pickle=False) as data:
            arrays = {name: data[name] for name in data.files}
    return _decode(doc["value"], arrays)


_MISSING = object()


def _try_load(path: Path, key: str):
    """The cached value or _MISSING; never raises (any trouble is a miss)."""
    try:
        return _load(path, key)
    except Exception:  # corrupt, unreadable, missing, foreign: recompute  # noqa: BLE001
        return _MISSING


@contextlib.contextmanager
def _key_lock(path: Path):
    """Exclusive lock of one key (``<key>.lock``); a no-op if it cannot be had."""
    fd = None
    if fcntl is not None:
        try:
            _private_dir(path.parent)
            fd = os.open(path.with_suffix(".lock"),
                         os.O_RDWR | os.O_CREAT | getattr(os, "O_NOFOLLOW", 0), 0o600)
            fcntl.flock(fd, fcntl.LOCK_EX)
        except OSError:
            if fd is not None:
                os.close(fd)
            fd = None
    try:
        yield
    finally:
        if fd is not None:
            fcntl.flock(fd, fcntl.LOCK_UN)
            os.close(fd)


def _remove_stale_temporaries(folder: Path, max_age: float = STALE_TEMP_AGE) -> int:
    count = 0
    now = time.time()
    with contextlib.suppress(OSError):
        for tmp in folder.glob(f"{_TEMP_PREFIX}*.tmp"):
            with contextlib.suppress(OSError):
                if now - tmp.stat().st_mtime > max_age:
                    tmp.unlink()
                    count += 1
    return count


def _trusted(folder: Path) -> bool:
    """A folder of entries may be used if it is missing (it will be created 0700) or is a
    real folder of the current user that nobody else can write to."""
    try:
        st = os.lstat(folder)
    except FileNotFoundError:
        return True
    except OSError:
        return False
    if not stat.S_ISDIR(st.st_mode) or st.st_mode & 0o022:
        return False
    return not hasattr(os, "getuid") or st.st_uid == os.getuid()


def _cacheable(value) -> bool:
    return not (type(value) is dict and value.get("cache") is False)


def _store_value(fn, params, path: Path, key: str, value) -> None:
    """Store one computed value (unless it refuses the cache); the caller holds the key's lock."""
    if _cacheable(value):
        # an unsupported value raises TypeError (before anything is written)
        where = f"value of {function_name(fn)}({', '.join(map(str, params))})"
        with contextlib.suppress(OSError):  # a full or read-only disk: just not stored
            _store(path, key, value, where)


def _compute(fn, params, path, key, refresh=False):
    """``(value, read_from_cache)`` of one point; with a path, under the key's lock."""
    if path is None:
        return fn(**params), False
    path = Path(path)
    with _key_lock(path):
        if not refresh:  # another process may have written it while this one waited
            value = _try_load(path, key)
            if value is not _MISSING:
                return value, True
        value = fn(**params)  # an exception propagates: nothing is written
        _store_value(fn, params, path, key, value)
    return value, False


def _check_backend(backend):
    """``backend`` as joblib takes it: None, a registered backend name or a backend object."""
    if backend is None:
        return None
    from joblib import parallel
    if isinstance(backend, str):
        known = sorted(set(parallel.BACKENDS) | set(parallel.EXTERNAL_BACKENDS))
        if backend not in known:
            raise ValueError(f"backend must be a joblib backend, one of {', '.join(known)} "
                             f"(or one registered with joblib.register_parallel_backend), "
                             f"got {backend!r}")
        return backend
    if isinstance(backend, parallel.ParallelBackendBase):
        return backend
    raise TypeError(f"backend must be None, a joblib backend name or a joblib backend object, "
                    f"got {backend!r:.80} ({type(backend).__name__})")


def _stored_here(fn, params, path, key, value):
    """``(value, False)`` after storing a value computed by a backend's worker."""
    if path is not None:
        path = Path(path)
        with _key_lock(path):
            _store_value(fn, params, path, key, value)
    return value, False


@dataclass
class SweepResult:
    """The outcome of :func:`sweep`: ``params[i]`` gave ``values[i]``; ``hits`` / ``misses``
    count the cache reads and the computed points; ``paths`` are the cache entries (``.json``;
    None without cache)."""

    params: list
    values: list
    hits: int
    misses: int
    paths: list

    def __len__(self):
        return len(self.values)

    def __iter__(self):
        return iter(zip(self.params, self.values))


def show_progress(progress: bool | None) -> bool:
    """``progress`` itself, or for ``None`` a bar except in the static book build (a tqdm bar
    there is a widget with no kernel behind it: an empty box). The one place that reads the
    book-build switch for bars: the scenes take a plain flag and never look at it."""
    if progress is not None:
        return bool(progress)
    from ._paths import building_book
    return not building_book()


def sweep(fn: Callable[..., Any], grid, *, cache_dir: str | os.PathLike | None = None,
          use_cache: bool = True, refresh: bool = False, n_jobs: int | None = None,
          backend=None, progress: bool | None = True, desc: str | None = None,
          version: str | None = None, salt: str = "") -> SweepResult:
    """Evaluate ``fn(**point)`` for every point of ``grid`` (see :func:`grid_points`).

    Parameters
    ----------
    cache_dir : where results are stored (default :func:`default_cache_dir`); ``use_cache=False``
        neither reads nor writes (and accepts any parameters and values).
    refresh : recompute every point (and overwrite the cache).
    n_jobs : workers for the misses (joblib; ``-1`` all cores, or all of the backend's workers).
        Default: 1 (serial, in this process) without ``backend``, -1 with it. Results are the
        same as serial.
    backend : None (default: serial, or joblib's ``loky`` processes for ``n_jobs > 1``, whose
        workers use the cache themselves), or any joblib backend, by name (``"loky"``,
        ``"threading"``, ``"multiprocessing"``, ``"dask"``, ``"ray"``, or one registered with
        ``joblib.register_parallel_backend``) or as a backend object. With a backend the
        workers only compute and this process reads and stores the cache (so remote workers
        need no access to it). ``"dask"`` needs an open ``dask.distributed.Client``; ``"ray"``
        needs ``ray.util.joblib.register_ray()`` first.
    progress : tqdm bar (``tqdm.auto``: a widget in Jupyter, text elsewhere); ``None``: a bar
        except in the static book build (:func:`show_progress`).
    version, salt : extra parts of the cache key (default version ``vibrocontact.__version__``).
        The function's source and the package's source are part of the key already.

    Returns
    -------
    SweepResult (values in grid order).

    Raises
    ------
    TypeError : a parameter or a result the cache cannot store (with the cache on).
    Whatever ``fn`` raises (nothing is cached then).

    Examples
    --------
    >>> def square(x):
    ...     return {"x2": x * x}
    >>> out = sweep(square, {"x": [1.0, 2.0]}, use_cache=False, progress=False)
    >>> [v["x2"] for v in out.values]
    [1.0, 4.0]
    """
    from tqdm.auto import tqdm

    from .model import _integer
    backend = _check_backend(backend)
    if n_jobs is None:
        n_jobs = 1 if backend is None else -1
    n_jobs = _integer("n_jobs", n_jobs)
    if n_jobs == 0:  # joblib's own meaning of negative values: -1 all, -2 all but one, ...
        raise ValueError("n_jobs must be a number of workers (>= 1) or negative as in joblib "
                         "(-1: all), got 0")
    points = grid_points(grid)
    root = Path(cache_dir) if cache_dir is not None else default_cache_dir()
    paths: list = [None] * len(points)
    keys: list = [None] * len(points)
    values: list = [None] * len(points)
    todo = []
    hits = 0
    if use_cache and not _trusted(root / _folder(fn)):
        use_cache = False  # a folder others can write to: neither read nor write it
    if use_cache:
        _remove_stale_temporaries(root / _folder(fn))
    for i, p in enumerate(points):
        if use_cache:
            keys[i] = cache_key(fn, p, version, salt)
            paths[i] = root / _folder(fn) / f"{keys[i]}.json"
            if not refresh:
                value = _try_load(paths[i], keys[i])
                if value is not _MISSING:
                    values[i] = value
                    hits += 1
                    continue
        todo.append(i)
    label = desc or f"sweep {getattr(getattr(fn, 'func', fn), '__name__', 'fn')}"
    progress = show_progress(progress)
    bar = tqdm(total=len(points), initial=hits, desc=label, disable=not progress, leave=False)
    misses = 0
    context = contextlib.ExitStack()
    try:
        if not todo or backend is None and (n_jobs == 1 or len(todo) <= 1):
            results = (_compute(fn, points[i], paths[i], keys[i], refresh) for i in todo)
        elif backend is None:  # loky's workers share this machine's cache folder
            from joblib import Parallel, delayed
            results = Parallel(n_jobs=n_jobs, return_as="generator")(
                delayed(_compute)(fn, points[i], paths[i], keys[i], refresh) for i in todo)
        else:  # the workers may be other machines: they compute, this process stores
            from joblib import Parallel, delayed, parallel_config
            # through parallel_config: joblib builds "dask" and "ray" only that way
            context.enter_context(parallel_config(backend=backend, n_jobs=n_jobs))
            computed = Parallel(return_as="generator")(delayed(fn)(**points[i]) for i in todo)
            results = (_stored_here(fn, points[i], paths[i], keys[i], value)
                       for i, value in zip(todo, computed))
        for i, (value, was_read) in zip(todo, results):
            values[i] = value
            hits += was_read
            misses += not was_read
            bar.update(1)
    finally:
        context.close()
        bar.close()
    return SweepResult(params=points, values=values, hits=hits, misses=misses, paths=paths)


def is_cached(fn: Callable, params: Mapping, cache_dir: str | os.PathLike | None = None,
              version: str | None = None, salt: str = "") -> bool:
    """True when a valid entry of ``fn(**params)`` is in the cache (never raises for a missing,
    corrupt or unreadable entry; TypeError for parameters that cannot be a key).

    Examples
    --------
    >>> import tempfile
    >>> def double(x):
    ...     return 2 * x
    >>> folder = tempfile.mkdtemp()
    >>> is_cached(double, {"x": 3}, folder)
    False
    >>> sweep(double, [{"x": 3}], cache_dir=folder, progress=False).values
    [6]
    >>> is_cached(double, {"x": 3}, folder)
    True
    """
    return cached_value(fn, params, cache_dir, version, salt, default=_MISSING) is not _MISSING


def cached_value(fn: Callable, params: Mapping, cache_dir: str | os.PathLike | None = None,
                 version: str | None = None, salt: str = "", default=None):
    """The cached value of ``fn(**params)``, or ``default`` if there is no valid entry (nothing
    is computed).

    Examples
    --------
    >>> import tempfile
    >>> def double(x):
    ...     return 2 * x
    >>> cached_value(double, {"x": 3}, tempfile.mkdtemp(), default="absent")
    'absent'
    """
    root = Path(cache_dir) if cache_dir is not None else default_cache_dir()
    key = cache_key(fn, params, version, salt)
    if not _trusted(root / _folder(fn)):
        return default
    value = _try_load(root / _folder(fn) / f"{key}.json", key)
    return default if value is _MISSING else value


def clear_cache(fn: Callable | None = None, cache_dir: str | os.PathLike | None = None) -> int:
    """Delete the cached results of ``fn`` (or all of them), with their arrays, lock files and
    temporaries (of any age; also the ``.pkl`` files of versions before 0.3, which are never
    read). Returns the number of files removed.

    Examples
    --------
    >>> import tempfile
    >>> def double(x):
    ...     return 2 * x
    >>> folder = tempfile.mkdtemp()
    >>> _ = sweep(double, {"x": [1, 2]}, cache_dir=folder, progress=False)
    >>> clear_cache(double, folder) >= 2
    True
    """
    root = Path(cache_dir) if cache_dir is not None else default_cache_dir()
    if fn is not None:
        folders = [root / _folder(fn)]
    else:
        folders = [p for p in root.iterdir() if p.is_dir()] if root.is_dir() else []
    count = 0
    for folder in folders:  # only names this module writes: the cache may sit beside other files
        with contextlib.suppress(OSError):
            for path in folder.iterdir():
                if _OWN_FILE.fullmatch(path.name) and path.is_file() and not path.is_symlink():
                    with contextlib.suppress(OSError):
                        path.unlink()
                        count += 1
    return count


def as_columns(result: SweepResult, keys: Iterable[str] | None = None) -> dict:
    """Columns of a sweep whose values are dicts: ``{name: array}`` for every parameter and
    every key of the values (``keys``: a subset).

    Examples
    --------
    >>> def square(x):
    ...     return {"x2": x * x}
    >>> cols = as_columns(sweep(square, {"x": [1.0, 2.0]}, use_cache=False, progress=False))
    >>> cols["x2"].tolist()
    [1.0, 4.0]
    """
    out = {}
    if not result.params:
        return out
    for name in result.params[0]:
        out[name] = np.array([p[name] for p in result.params])
    keys = list(keys) if keys is not None else list(result.values[0])
    for k in keys:
        out[k] = np.array([v[k] for v in result.values])
    return out
