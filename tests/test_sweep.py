"""vibrocontact.sweep: cache hits and misses, keys, parallel == serial."""
import functools

import numpy as np
import pytest

from vibrocontact import exact
from vibrocontact.sweep import (as_columns, cache_key, clear_cache, grid_points, sweep)

CALLS = []


def counted(x, y=1.0):
    CALLS.append((x, y))
    return {"sum": x + y, "product": x * y}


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


def test_key_changes_with_version_parameters_function_and_salt():
    base = cache_key(counted, {"x": 1.0}, version="0.1.0")
    assert base == cache_key(counted, {"x": 1.0}, version="0.1.0")
    assert base == cache_key(counted, {"x": np.float64(1.0)}, version="0.1.0")
    assert base != cache_key(counted, {"x": 1.0}, version="0.2.0")
    assert base != cache_key(counted, {"x": 1.5}, version="0.1.0")
    assert base != cache_key(counted, {"x": 1.0, "y": 1.0}, version="0.1.0")
    assert base != cache_key(counted, {"x": 1.0}, version="0.1.0", salt="code v2")
    assert base != cache_key(exact.bar_wall_impact, {"x": 1.0}, version="0.1.0")
    assert cache_key(functools.partial(counted, y=2.0), {"x": 1.0}, version="0.1.0") != \
        cache_key(functools.partial(counted, y=3.0), {"x": 1.0}, version="0.1.0")


def test_version_bump_is_a_miss(tmp_path):
    CALLS.clear()
    sweep(counted, {"x": [1.0]}, cache_dir=tmp_path, progress=False, version="a")
    out = sweep(counted, {"x": [1.0]}, cache_dir=tmp_path, progress=False, version="b")
    assert out.misses == 1 and len(CALLS) == 2


def test_parallel_equals_serial(tmp_path):
    grid = {"length": [1.0, 2.0, 3.0], "wave_speed": [1.0, 4.0], "speed": [0.5]}
    serial = sweep(exact.bar_wall_impact, grid, use_cache=False, progress=False)
    parallel = sweep(exact.bar_wall_impact, grid, cache_dir=tmp_path, n_jobs=2, progress=False)
    assert parallel.values == serial.values
    assert parallel.misses == 6 and all(p.exists() for p in parallel.paths)
    cached = sweep(exact.bar_wall_impact, grid, cache_dir=tmp_path, n_jobs=2, progress=False)
    assert cached.hits == 6 and cached.values == serial.values


def test_as_columns():
    out = sweep(counted, {"x": [1.0, 2.0]}, use_cache=False, progress=False)
    cols = as_columns(out)
    assert np.array_equal(cols["x"], [1.0, 2.0]) and np.array_equal(cols["sum"], [2.0, 3.0])


def test_errors_propagate(tmp_path):
    def broken(x):
        raise ValueError("bad point")
    with pytest.raises(ValueError, match="bad point"):
        sweep(broken, {"x": [1]}, cache_dir=tmp_path, progress=False)
    assert not list(tmp_path.rglob("*.pkl"))
