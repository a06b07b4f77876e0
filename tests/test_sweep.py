"""vibrocontact.sweep: hits and misses, keys, exact round trips, and a cache that can neither run
code nor return altered or stale data (byte flips, killed writes, concurrent writers, edited
functions, planted pickles, failures)."""
import functools
import importlib.util
import json
import math
import os
import pickle
import random
import signal
import stat
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

from vibrocontact import exact
from vibrocontact import sweep as sweep_module
from vibrocontact.sweep import (as_columns, cache_key, cached_value, clear_cache,
                                default_cache_dir, grid_points, is_cached, sweep)

ROOT = Path(__file__).resolve().parents[1]
CALLS = []


def counted(x, y=1.0):
    CALLS.append((x, y))
    return {"sum": x + y, "product": x * y}


def rich(x):
    """A value with every kind the cache stores."""
    CALLS.append(x)
    return {"array": np.arange(6, dtype=np.int16).reshape(2, 3) * int(x),
            "floats": np.linspace(0.0, x, 5),
            "f32": np.float32(x) / 3, "i64": np.int64(-7), "b": np.bool_(True),
            "nested": [1, 2.5, -0.0, math.nan, math.inf, None, "text", True, (1, "t")],
            "big": 10 ** 400, "empty": np.zeros((0, 2))}


def same(a, b) -> bool:
    """Exact equality: types, dtypes, shapes, bits (NaN equals NaN)."""
    if type(a) is not type(b):
        return False
    if isinstance(a, np.ndarray):
        return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()
    if isinstance(a, np.generic):
        return a.dtype == b.dtype and a.tobytes() == b.tobytes()
    if isinstance(a, dict):
        return list(a) == list(b) and all(same(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    if isinstance(a, float):
        return a.hex() == b.hex()
    return a == b


def load_module(path: Path, name: str):
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def entry_files(folder: Path) -> list[Path]:
    return sorted(p for p in folder.rglob("*") if p.suffix in (".json", ".npz"))


# ------------------------------------------------------------------ behaviour


def test_grid_points_cartesian_in_order():
    pts = grid_points({"a": [1, 2], "b": [10, 20, 30]})
    assert len(pts) == 6 and pts[0] == {"a": 1, "b": 10} and pts[1] == {"a": 1, "b": 20}
    assert grid_points([{"a": 3}]) == [{"a": 3}]


def test_cache_miss_then_hit(tmp_path):
    CALLS.clear()
    first = sweep(counted, {"x": [1.0, 2.0], "y": [3.0]}, cache_dir=tmp_path, progress=False)
    assert (first.hits, first.misses) == (0, 2) and len(CALLS) == 2
    again = sweep(counted, {"x": [1.0, 2.0], "y": [3.0]}, cache_dir=tmp_path, progress=False)
    assert (again.hits, again.misses) == (2, 0) and len(CALLS) == 2  # nothing recomputed
    assert again.values == first.values == [{"sum": 4.0, "product": 3.0},
                                            {"sum": 5.0, "product": 6.0}]
    more = sweep(counted, {"x": [1.0, 5.0], "y": [3.0]}, cache_dir=tmp_path, progress=False)
    assert (more.hits, more.misses) == (1, 1) and CALLS[-1] == (5.0, 3.0)
    forced = sweep(counted, {"x": [1.0]}, cache_dir=tmp_path, progress=False, refresh=True)
    assert forced.misses == 1
    assert clear_cache(counted, tmp_path) >= 3
    assert sweep(counted, {"x": [1.0], "y": [3.0]}, cache_dir=tmp_path,
                 progress=False).misses == 1


def test_values_round_trip_exactly(tmp_path):
    CALLS.clear()
    computed = sweep(rich, {"x": [3.0]}, cache_dir=tmp_path, progress=False).values[0]
    read = sweep(rich, {"x": [3.0]}, cache_dir=tmp_path, progress=False)
    assert read.hits == 1 and len(CALLS) == 1
    assert same(read.values[0], computed) and same(computed, rich(3.0))
    assert read.values[0]["f32"].dtype == np.float32 and type(read.values[0]["nested"][8]) is tuple
    assert cached_value(rich, {"x": 3.0}, tmp_path)["big"] == 10 ** 400


def test_unsupported_values_and_parameters_raise_type_error_naming_them(tmp_path):
    with pytest.raises(TypeError, match=r"parameter 'p'\[1\].*set"):
        cache_key(counted, {"p": [1, {2, 3}]})
    with pytest.raises(TypeError, match=r"parameter 'o': cannot make a cache key of a object"):
        sweep(counted, [{"o": object()}], cache_dir=tmp_path, progress=False)
    with pytest.raises(TypeError, match="dtype object"):
        cache_key(counted, {"a": np.array([None])})

    def returns_a_set(x):
        return {"curves": [1, {x}]}
    with pytest.raises(TypeError, match=r"\['curves'\]\[1\]: cannot cache a set"):
        sweep(returns_a_set, {"x": [1]}, cache_dir=tmp_path, progress=False)
    assert not list(tmp_path.rglob("*.json"))
    # without the cache anything goes
    assert sweep(returns_a_set, {"x": [1]}, use_cache=False, progress=False).values == \
        [{"curves": [1, {1}]}]


def test_key_changes_with_version_parameters_function_salt_and_package(monkeypatch):
    base = cache_key(counted, {"x": 1.0}, version="0.1.0")
    assert base == cache_key(counted, {"x": 1.0}, version="0.1.0")
    assert base == cache_key(counted, {"x": np.float64(1.0)}, version="0.1.0")
    assert base != cache_key(counted, {"x": 1}, version="0.1.0")  # int is not float
    assert base != cache_key(counted, {"x": True}, version="0.1.0")
    assert base != cache_key(counted, {"x": np.float32(1.0)}, version="0.1.0")
    assert base != cache_key(counted, {"x": 1.0}, version="0.2.0")
    assert base != cache_key(counted, {"x": 1.5}, version="0.1.0")
    assert base != cache_key(counted, {"x": 1.0, "y": 1.0}, version="0.1.0")
    assert base != cache_key(counted, {"x": 1.0}, version="0.1.0", salt="code v2")
    assert base != cache_key(exact.bar_wall_impact, {"x": 1.0}, version="0.1.0")
    assert cache_key(functools.partial(counted, y=2.0), {"x": 1.0}, version="0.1.0") != \
        cache_key(functools.partial(counted, y=3.0), {"x": 1.0}, version="0.1.0")
    assert cache_key(counted, {"x": [1, 2]}) != cache_key(counted, {"x": (1, 2)})
    assert cache_key(counted, {"x": np.arange(3)}) != cache_key(counted, {"x": np.arange(3.0)})
    # a repr that looks the same is no longer a collision
    assert cache_key(counted, {"x": "1.0"}) != cache_key(counted, {"x": 1.0})
    # any edit of the package's source is a miss
    monkeypatch.setattr(sweep_module, "package_source_hash", lambda: "edited")
    assert base != cache_key(counted, {"x": 1.0}, version="0.1.0")


def test_package_hash_covers_every_module():
    sweep_module.package_source_hash.cache_clear()
    first = sweep_module.package_source_hash()
    assert first == sweep_module.package_source_hash() and len(first) == 64


def test_lambdas_closures_and_defaults_have_their_own_keys():
    plus_one = lambda x: x + 1  # noqa: E731
    plus_two = lambda x: x + 2  # noqa: E731
    assert cache_key(plus_one, {"x": 1}) != cache_key(plus_two, {"x": 1})
    one, two = (lambda x: x + 1), (lambda x: x + 2)  # one line: told apart by their code
    assert cache_key(one, {"x": 1}) != cache_key(two, {"x": 1})

    def scaled(a):
        return lambda x: a * x
    assert cache_key(scaled(2), {"x": 1}) != cache_key(scaled(3), {"x": 1})
    assert cache_key(scaled(2), {"x": 1}) == cache_key(scaled(2), {"x": 1})

    def with_default(x, k=1):
        return k * x
    other = functools.partial(with_default, k=2)
    assert cache_key(with_default, {"x": 1}) != cache_key(other, {"x": 1})
    with pytest.raises(TypeError, match="closure variable 'lock'"):
        lock = object()
        cache_key(lambda x: (lock, x), {"x": 1})

    def countdown(n):  # a recursive closure (refers to itself through its cell)
        return countdown(n - 1) if n else 0
    assert len(cache_key(countdown, {"n": 3})) == 64


def test_key_is_the_same_in_another_process(tmp_path):
    """Hash randomisation must not change a key (set constants in the code, dict orders)."""
    (tmp_path / "stable_mod.py").write_text(textwrap.dedent("""
        def f(x, kind="a"):
            return x if kind in {"a", "b", "c", "d"} else -x
    """))
    code = ("import sys; sys.path.insert(0, sys.argv[1]); import stable_mod; "
            "from vibrocontact.sweep import cache_key; "
            "print(cache_key(stable_mod.f, {'x': 1.0, 'opts': {'b': 1, 'a': [2, 3]}}))")
    keys = {subprocess.run([sys.executable, "-c", code, str(tmp_path)], capture_output=True,
                           text=True, check=True, timeout=300,
                           env={**os.environ, "PYTHONHASHSEED": seed}).stdout.strip()
            for seed in ("1", "2", "3")}
    assert len(keys) == 1 and len(keys.pop()) == 64


def test_edited_function_is_a_miss(tmp_path):
    source = tmp_path / "edited_mod.py"
    source.write_text("def f(x):\n    return x + 1\n")
    first = load_module(source, "edited_mod")
    out = sweep(first.f, {"x": [1]}, cache_dir=tmp_path / "c", progress=False)
    assert out.values == [2] and out.misses == 1
    assert sweep(first.f, {"x": [1]}, cache_dir=tmp_path / "c", progress=False).hits == 1
    source.write_text("def f(x):\n    return x + 2\n")
    second = load_module(source, "edited_mod")
    edited = sweep(second.f, {"x": [1]}, cache_dir=tmp_path / "c", progress=False)
    assert edited.misses == 1 and edited.values == [3]


def test_version_bump_is_a_miss(tmp_path):
    CALLS.clear()
    sweep(counted, {"x": [1.0]}, cache_dir=tmp_path, progress=False, version="a")
    out = sweep(counted, {"x": [1.0]}, cache_dir=tmp_path, progress=False, version="b")
    assert out.misses == 1 and len(CALLS) == 2


def test_parallel_equals_serial(tmp_path):
    grid = {"length": [1.0, 2.0, 3.0], "wave_speed": [1.0, 4.0], "speed": [0.5]}
    serial = sweep(exact.bar_wall_impact, grid, use_cache=False, progress=False)
    parallel = sweep(exact.bar_wall_impact, grid, cache_dir=tmp_path, n_jobs=2, progress=False)
    assert same(parallel.values, serial.values)
    assert parallel.misses == 6 and all(p.exists() for p in parallel.paths)
    cached = sweep(exact.bar_wall_impact, grid, cache_dir=tmp_path, n_jobs=2, progress=False)
    assert cached.hits == 6 and same(cached.values, serial.values)


def test_as_columns():
    out = sweep(counted, {"x": [1.0, 2.0]}, use_cache=False, progress=False)
    cols = as_columns(out)
    assert np.array_equal(cols["x"], [1.0, 2.0]) and np.array_equal(cols["sum"], [2.0, 3.0])


def test_default_cache_dir_is_per_user_and_overridable(monkeypatch, tmp_path):
    import platformdirs
    monkeypatch.delenv("VIBROCONTACT_CACHE", raising=False)
    assert default_cache_dir() == Path(platformdirs.user_cache_dir("vibrocontact"))
    monkeypatch.setenv("VIBROCONTACT_CACHE", str(tmp_path / "mine"))
    assert default_cache_dir() == tmp_path / "mine"
    monkeypatch.chdir(tmp_path)  # never the working directory or a project folder
    CALLS.clear()
    sweep(counted, {"x": [1.0]}, progress=False)
    assert list((tmp_path / "mine").rglob("*.json")) and not (tmp_path / ".cache").exists()


def test_folders_are_private_and_files_owner_only(tmp_path):
    root = tmp_path / "new" / "cache"
    sweep(rich, {"x": [1.0]}, cache_dir=root, progress=False)
    for folder in (tmp_path / "new", root, root / "rich"):
        assert stat.S_IMODE(folder.stat().st_mode) == 0o700, folder
    files = [p for p in root.rglob("*") if p.is_file()]
    assert {p.suffix for p in files} == {".json", ".npz", ".lock"}
    assert all(stat.S_IMODE(p.stat().st_mode) == 0o600 for p in files)


@pytest.mark.skipif(not hasattr(os, "getuid") or os.getuid() != 0, reason="needs root to chown")
def test_an_entry_of_another_user_is_not_read(tmp_path):
    CALLS.clear()
    sweep(counted, {"x": [1.0]}, cache_dir=tmp_path, progress=False)
    for path in entry_files(tmp_path):
        os.chown(path, 65534, 65534)
    assert not is_cached(counted, {"x": 1.0}, tmp_path)
    assert sweep(counted, {"x": [1.0]}, cache_dir=tmp_path, progress=False).misses == 1


def test_a_folder_others_can_write_to_is_not_used(tmp_path):
    CALLS.clear()
    sweep(counted, {"x": [1.0]}, cache_dir=tmp_path, progress=False)
    os.chmod(tmp_path / "counted", 0o777)
    assert not is_cached(counted, {"x": 1.0}, tmp_path)
    out = sweep(counted, {"x": [1.0, 2.0]}, cache_dir=tmp_path, progress=False)
    assert (out.hits, out.misses) == (0, 2) and len(CALLS) == 3
    assert len(list((tmp_path / "counted").glob("*.json"))) == 1  # nothing written there


def test_an_unwritable_cache_still_computes(tmp_path):
    (tmp_path / "file").write_text("not a folder")
    out = sweep(rich, {"x": [1.0]}, cache_dir=tmp_path / "file", progress=False)
    assert out.misses == 1 and same(out.values[0], rich(1.0))
    assert not is_cached(rich, {"x": 1.0}, tmp_path / "file")


def test_clear_cache_removes_only_its_own_files(tmp_path):
    sweep(rich, {"x": [1.0, 2.0]}, cache_dir=tmp_path, progress=False)
    (tmp_path / "rich" / "notes.txt").write_text("mine")
    (tmp_path / "README.json").write_text("{}")
    assert clear_cache(cache_dir=tmp_path) == 6  # 2 x (json, npz, lock)
    assert (tmp_path / "rich" / "notes.txt").exists() and (tmp_path / "README.json").exists()
    assert clear_cache(cache_dir=tmp_path / "absent") == 0


# ------------------------------------------------------------------ failures are not cached


def test_exceptions_are_not_cached(tmp_path):
    calls = []

    def broken(x):
        calls.append(x)
        raise ValueError("bad point")
    for _ in range(2):
        with pytest.raises(ValueError, match="bad point"):
            sweep(broken, {"x": [1]}, cache_dir=tmp_path, progress=False)
    assert calls == [1, 1] and not list(tmp_path.rglob("*.json"))


def test_a_value_can_refuse_the_cache(tmp_path):
    calls = []

    def peer(x):
        calls.append(x)
        return {"failed": "peer not available", "cache": False}
    for _ in range(2):
        out = sweep(peer, {"x": [1]}, cache_dir=tmp_path, progress=False)
        assert out.values == [{"failed": "peer not available", "cache": False}]
        assert out.misses == 1
    assert calls == [1, 1] and not is_cached(peer, {"x": 1}, tmp_path)


# ------------------------------------------------------------------ corruption


def test_random_byte_flips_are_detected_or_harmless(tmp_path):
    """600 seeded flips in the entry's files: sweep() never raises and never returns altered
    data; each flip is either detected (recomputed) or harmless (the same data is read)."""
    truth = rich(2.0)
    sweep(rich, {"x": [2.0]}, cache_dir=tmp_path, progress=False)
    originals = {p: p.read_bytes() for p in entry_files(tmp_path)}
    assert len(originals) == 2  # the JSON entry and its npz
    rng = random.Random(20261217)
    recomputed = harmless = 0
    for _ in range(600):
        for p, data in originals.items():
            p.write_bytes(data)
        target = rng.choice(sorted(originals))
        data = bytearray(originals[target])
        data[rng.randrange(len(data))] ^= rng.randrange(1, 256)
        target.write_bytes(bytes(data))
        cached_before = is_cached(rich, {"x": 2.0}, tmp_path)  # must not raise either
        out = sweep(rich, {"x": [2.0]}, cache_dir=tmp_path, progress=False)
        assert same(out.values[0], truth)
        assert cached_before == (out.hits == 1)
        recomputed += out.misses
        harmless += out.hits
        assert is_cached(rich, {"x": 2.0}, tmp_path)  # the recomputed entry was rewritten
    assert recomputed + harmless == 600
    assert recomputed == 600, (recomputed, harmless)  # every byte is under a checksum


def test_truncated_emptied_or_replaced_entries_are_recomputed(tmp_path):
    truth = rich(1.0)
    sweep(rich, {"x": [1.0]}, cache_dir=tmp_path, progress=False)
    json_path, npz_path = entry_files(tmp_path)
    original = json_path.read_bytes()
    for damage in (b"", original[:40], original + b"x", b"\xff" * 100):
        json_path.write_bytes(damage)
        assert not is_cached(rich, {"x": 1.0}, tmp_path)
        assert same(sweep(rich, {"x": [1.0]}, cache_dir=tmp_path, progress=False).values[0],
                    truth)
    npz_path.unlink()
    assert not is_cached(rich, {"x": 1.0}, tmp_path)
    assert same(sweep(rich, {"x": [1.0]}, cache_dir=tmp_path, progress=False).values[0], truth)
    json_path.unlink()
    os.symlink(tmp_path / "elsewhere.json", json_path)  # a link is never followed
    (tmp_path / "elsewhere.json").write_bytes(original)
    assert not is_cached(rich, {"x": 1.0}, tmp_path)
    json_path.unlink()
    os.mkfifo(json_path)  # a FIFO must not make the reader wait for a writer
    assert not is_cached(rich, {"x": 1.0}, tmp_path)
    assert same(sweep(rich, {"x": [1.0]}, cache_dir=tmp_path, progress=False).values[0], truth)
    json_path.unlink()
    json_path.mkdir()  # a folder where the entry should be: not cached, not stored, no error
    assert not is_cached(rich, {"x": 1.0}, tmp_path)
    assert same(sweep(rich, {"x": [1.0]}, cache_dir=tmp_path, progress=False).values[0], truth)


def test_an_entry_copied_to_another_key_is_not_believed(tmp_path):
    sweep(counted, {"x": [1.0, 2.0]}, cache_dir=tmp_path, progress=False)
    one, two = sweep(counted, {"x": [1.0, 2.0]}, cache_dir=tmp_path, progress=False).paths
    two.write_bytes(one.read_bytes())  # a valid checksum, but written for x = 1
    assert sweep(counted, {"x": [2.0]}, cache_dir=tmp_path, progress=False).values == \
        [{"sum": 3.0, "product": 2.0}]


class Planted:
    """Unpickling this creates the file ``path``: proof that a pickle was loaded."""

    def __init__(self, path):
        self.path = str(path)

    def __reduce__(self):
        return (open, (self.path, "w"))


def test_a_planted_pickle_is_never_loaded(tmp_path, monkeypatch):
    marker = tmp_path / "PWNED"
    payload = pickle.dumps(Planted(marker))
    pickle.loads(payload).close()  # the payload is live: loading it creates the marker
    assert marker.exists()
    marker.unlink()
    cache = tmp_path / "cache"
    sweep(rich, {"x": [1.0]}, cache_dir=cache, progress=False)
    json_path, npz_path = entry_files(cache)
    key = json_path.stem
    # 1. pickles under every name the cache has or had (.pkl was the old format)
    for path in (cache / "rich" / f"{key}.pkl", json_path, npz_path):
        path.write_bytes(payload)
    (cache / "counted").mkdir()
    (cache / "counted" / f"{cache_key(counted, {'x': 1.0})}.pkl").write_bytes(payload)
    assert same(sweep(rich, {"x": [1.0]}, cache_dir=cache, progress=False).values[0], rich(1.0))
    sweep(counted, {"x": [1.0]}, cache_dir=cache, progress=False)
    # 2. an attacker who can write can also forge checksums: a valid JSON entry whose npz is a
    #    pickle, and one whose npz holds an object array of the payload
    import hashlib
    import io
    object_npz = io.BytesIO()
    np.savez(object_npz, a0=np.array([Planted(marker)], dtype=object))
    for npz in (payload, object_npz.getvalue()):
        body = json.dumps({"format": sweep_module.FORMAT, "key": key,
                           "npz_sha256": hashlib.sha256(npz).hexdigest(),
                           "value": {"ndarray": 0}}).encode()
        json_path.write_bytes(hashlib.sha256(body).hexdigest().encode() + b"\n" + body)
        npz_path.write_bytes(npz)
        assert same(sweep(rich, {"x": [1.0]}, cache_dir=cache, progress=False).values[0],
                    rich(1.0))
    assert not marker.exists()
    # 3. and no pickle machinery is used on a hit at all
    sweep(rich, {"x": [1.0]}, cache_dir=cache, progress=False)

    def refuse(*args, **kwargs):
        raise AssertionError("pickle used by the cache")
    for name in ("load", "loads", "Unpickler"):
        monkeypatch.setattr(pickle, name, refuse)
    assert sweep(rich, {"x": [1.0]}, cache_dir=cache, progress=False).hits == 1
    assert "import pickle" not in Path(sweep_module.__file__).read_text()


# ------------------------------------------------------------------ processes


WORKER = textwrap.dedent("""
    import os, sys, time
    sys.path.insert(0, sys.argv[1])
    import slow_mod
    from vibrocontact.sweep import sweep
    open(sys.argv[3] + ".ready", "w").close()
    while not os.path.exists(sys.argv[4]):
        time.sleep(0.01)
    out = sweep(slow_mod.slow, {"x": [4.0]}, cache_dir=sys.argv[2], progress=False)
    print(out.hits, out.misses, out.values[0])
""")

SLOW_MODULE = textwrap.dedent("""
    import os, time
    LOG = os.path.join(os.path.dirname(__file__), "computed.log")

    def slow(x):
        with open(LOG, "a") as fh:
            fh.write(f"{os.getpid()}\\n")
        time.sleep(2.0)
        return {"x": x, "pid": os.getpid()}
""")


def test_concurrent_writers_compute_once(tmp_path):
    (tmp_path / "slow_mod.py").write_text(SLOW_MODULE)
    go = tmp_path / "go"
    procs = [subprocess.Popen([sys.executable, "-c", WORKER, str(tmp_path), str(tmp_path / "c"),
                               str(tmp_path / f"w{i}"), str(go)],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for i in range(2)]
    deadline = time.time() + 300
    while not all((tmp_path / f"w{i}.ready").exists() for i in range(2)):
        assert time.time() < deadline and all(p.poll() is None for p in procs)
        time.sleep(0.05)
    go.touch()  # both start within milliseconds; the computation takes 2 s
    outs = [p.communicate(timeout=300) for p in procs]
    assert all(p.returncode == 0 for p in procs), outs
    assert len((tmp_path / "computed.log").read_text().split()) == 1
    counts = sorted(tuple(map(int, out.split()[:2])) for out, _ in outs)
    assert counts == [(0, 1), (1, 0)]  # one computed, the other waited and read it
    assert outs[0][0].split(None, 2)[2] == outs[1][0].split(None, 2)[2]  # the same value


KILLED_WRITER = textwrap.dedent("""
    import os, sys, time
    from vibrocontact import sweep as s

    def hang(fd):  # the temporary is written; stop before it is moved into place
        open(sys.argv[2], "w").close()
        time.sleep(600)
    os.fsync = hang

    def value(x):
        return {"data": [x] * 1000}
    s.sweep(value, {"x": [1.0]}, cache_dir=sys.argv[1], progress=False)
""")


def value(x):
    return {"data": [x] * 1000}


def test_a_killed_write_leaves_no_entry_and_its_temporary_is_cleaned(tmp_path):
    cache, ready = tmp_path / "c", tmp_path / "ready"
    proc = subprocess.Popen([sys.executable, "-c", KILLED_WRITER, str(cache), str(ready)])
    deadline = time.time() + 300
    while not ready.exists():
        assert time.time() < deadline and proc.poll() is None
        time.sleep(0.05)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(timeout=60)
    temps = list(cache.rglob(".tmp-*.tmp"))
    assert len(temps) == 1 and not list(cache.rglob("*.json"))

    out = sweep(value, {"x": [1.0]}, cache_dir=cache, progress=False)  # works beside the temp
    assert out.misses == 1 and out.values == [{"data": [1.0] * 1000}]
    assert temps[0].exists()  # young: it could belong to a live writer
    # this process's entry and lock, the killed writer's lock and its temporary
    assert clear_cache(value, cache) == 4 and not temps[0].exists()
    # a temporary older than an hour is removed by the next sweep
    stale = cache / "value" / ".tmp-left.tmp"
    stale.write_bytes(b"half")
    os.utime(stale, (time.time() - 7200, time.time() - 7200))
    young = cache / "value" / ".tmp-young.tmp"
    young.write_bytes(b"half")
    sweep(value, {"x": [1.0]}, cache_dir=cache, progress=False)
    assert not stale.exists() and young.exists()


@pytest.mark.parametrize("building, shown", [("", True), ("1", False)])
def test_progress_none_shows_a_bar_except_in_the_book_build(monkeypatch, tmp_path, building,
                                                            shown):
    import tqdm.auto

    seen = []

    class Bar:
        def __init__(self, *args, disable=False, **kwargs):
            seen.append(not disable)

        def update(self, *args):
            pass

        def close(self):
            pass

    monkeypatch.setenv("VIBROCONTACT_BOOK_BUILD", building)
    monkeypatch.setattr(tqdm.auto, "tqdm", Bar)
    sweep_module.sweep(lambda x: x, {"x": [1.0]}, use_cache=False, progress=None)
    assert seen == [shown]
