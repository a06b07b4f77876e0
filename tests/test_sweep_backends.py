"""vibrocontact.sweep on joblib backends: a two-worker local Dask cluster (bound to 127.0.0.1)
gives the serial results, and the cache works from its workers (this process stores what they
compute); other backends; bad ``backend`` / ``n_jobs`` arguments."""
import math
import os

import psutil
import pytest
from dask.distributed import Client, LocalCluster

from vibrocontact import exact
from vibrocontact.scenes.vibromotor import link_point
from vibrocontact.sweep import sweep

GRID = {"length": [1.0, 2.0, 3.0], "wave_speed": [1.0, 4.0], "speed": [0.5, -1.5]}


def square_where(x):
    """A point and the process that computed it."""
    return {"x2": x * x, "pid": os.getpid()}


def fails_at_two(x):
    if x == 2:
        raise RuntimeError("point x = 2 fails")
    return {"x": x}


def local_cluster(processes: bool):
    """A local Dask cluster of two workers and its client; the scheduler, the workers and
    their HTTP servers (dashboard, health) listen on 127.0.0.1 only. Closed in a finally."""
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=processes,
                           host="127.0.0.1", protocol="tcp://", dashboard_address="127.0.0.1:0")
    try:
        client = Client(cluster)
        try:
            yield client
        finally:
            client.close()
    finally:
        cluster.close()


def listening_addresses(pids) -> set:
    """The IP addresses that these processes listen on (TCP)."""
    found = set()
    for pid in pids:
        for conn in psutil.Process(pid).net_connections(kind="inet"):
            if conn.status == psutil.CONN_LISTEN:
                found.add(conn.laddr.ip)
    return found


@pytest.fixture(scope="module")
def dask_client():
    """Two worker processes, shared by the tests of this module (starting them takes seconds)."""
    yield from local_cluster(processes=True)


@pytest.fixture
def dask_threads():
    """Two worker threads in this process (a simulation then loads numba's cache once)."""
    yield from local_cluster(processes=False)


def test_dask_cluster_gives_the_serial_results_and_fills_the_cache(dask_client, tmp_path):
    serial = sweep(exact.bar_wall_impact, GRID, use_cache=False, progress=False)
    on_dask = sweep(exact.bar_wall_impact, GRID, cache_dir=tmp_path, backend="dask",
                    progress=False)
    assert on_dask.values == serial.values and on_dask.params == serial.params
    assert on_dask.misses == 12 and on_dask.hits == 0
    assert all(p.exists() for p in on_dask.paths)
    # read back, serially and through the cluster: every point is a hit with the same value
    again = sweep(exact.bar_wall_impact, GRID, cache_dir=tmp_path, progress=False)
    assert again.hits == 12 and again.values == serial.values
    again = sweep(exact.bar_wall_impact, GRID, cache_dir=tmp_path, backend="dask",
                  progress=False)
    assert again.hits == 12 and again.misses == 0 and again.values == serial.values


def test_dask_points_run_in_the_worker_processes(dask_client, tmp_path):
    workers = set(dask_client.run(os.getpid).values())
    assert len(workers) == 2 and os.getpid() not in workers
    assert listening_addresses(workers | {os.getpid()}) == {"127.0.0.1"}
    out = sweep(square_where, {"x": [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]}, cache_dir=tmp_path,
                backend="dask", progress=False)
    assert [v["x2"] for v in out.values] == [1.0, 4.0, 9.0, 16.0, 25.0, 36.0]
    assert {v["pid"] for v in out.values} <= workers


def test_a_failing_point_on_dask_raises_and_caches_nothing_of_it(dask_client, tmp_path):
    with pytest.raises(RuntimeError, match="x = 2 fails"):
        sweep(fails_at_two, {"x": [2]}, cache_dir=tmp_path, backend="dask", progress=False)
    assert not list(tmp_path.rglob("*.json"))
    out = sweep(fails_at_two, {"x": [1, 3]}, cache_dir=tmp_path, backend="dask", progress=False)
    assert out.values == [{"x": 1}, {"x": 3}] and out.misses == 2


def test_a_simulation_sweep_on_dask_equals_serial(dask_threads, tmp_path):
    assert listening_addresses([os.getpid()]) == {"127.0.0.1"}
    points = [dict(phi=math.radians(p), steps=200, span=4.0) for p in (-15.0, -30.0)]
    serial = sweep(link_point, points, use_cache=False, progress=False)
    on_dask = sweep(link_point, points, cache_dir=tmp_path, backend="dask",
                    progress=False)
    assert on_dask.misses == 2
    for a, b in zip(on_dask.values, serial.values):
        assert a.keys() == b.keys()
        for k in a.keys() - {"wall_time"}:  # a CPU time differs from run to run
            assert repr(a[k]) == repr(b[k]), k  # bit for bit (repr keeps NaN and -0.0)


@pytest.mark.parametrize("backend", ["threading", "loky"])
def test_local_backends_equal_serial(backend, tmp_path):
    serial = sweep(exact.bar_wall_impact, GRID, use_cache=False, progress=False)
    out = sweep(exact.bar_wall_impact, GRID, cache_dir=tmp_path, backend=backend, n_jobs=2,
                progress=False)
    assert out.values == serial.values and out.misses == 12
    assert all(p.exists() for p in out.paths)


def test_bad_backend_and_n_jobs_name_the_argument():
    with pytest.raises(ValueError, match="backend must be a joblib backend.*'dusk'"):
        sweep(exact.bar_wall_impact, GRID, backend="dusk", use_cache=False, progress=False)
    with pytest.raises(TypeError, match="backend must be"):
        sweep(exact.bar_wall_impact, GRID, backend=3, use_cache=False, progress=False)
    with pytest.raises(ValueError, match="n_jobs"):
        sweep(exact.bar_wall_impact, GRID, n_jobs=0, use_cache=False, progress=False)
    with pytest.raises(TypeError, match="n_jobs"):
        sweep(exact.bar_wall_impact, GRID, n_jobs="2", use_cache=False, progress=False)
    with pytest.raises(TypeError, match="n_jobs"):
        sweep(exact.bar_wall_impact, GRID, n_jobs=2.0, use_cache=False, progress=False)
