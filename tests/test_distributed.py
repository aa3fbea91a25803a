"""Studies on executors: a process pool and a real two-worker Dask LocalCluster give the same
result as the local run, whatever the chunking; progress is reported; bad executors and chunk
sizes are refused; Ctrl-C cancels."""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing as mp
import signal
import subprocess
import sys
import time

import pytest

import it2fpid
from it2fpid import _core

MC = dict(n_waypoints=3, hover_time=3.0, wind="light", noise="consumer", seed=4)
SWEEP = dict(kp=[0.1, 0.2, 0.3], kd=[0.01, 0.02], n_waypoints=2, hover_time=3.0)


@pytest.fixture(scope="module")
def local():
    return (
        it2fpid.montecarlo(["PS-1", "PID"], 7, **MC),
        it2fpid.sweep(**SWEEP),
    )


@pytest.fixture(scope="module")
def pool():
    with cf.ProcessPoolExecutor(2, mp_context=mp.get_context("spawn")) as ex:
        yield ex


@pytest.fixture(scope="module")
def dask_client():
    distributed = pytest.importorskip("distributed")
    cluster = distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    )
    client = distributed.Client(cluster)
    yield client
    client.close()
    cluster.close()


def test_progress_chunks_give_the_local_result(local):
    seen = []
    mc = it2fpid.montecarlo(
        ["PS-1", "PID"], 7, chunk_size=3, progress=lambda d, t: seen.append((d, t)), **MC
    )
    assert mc == local[0]
    assert seen == [(0, 7), (3, 7), (6, 7), (7, 7)]
    rows = []
    sw = it2fpid.sweep(chunk_size=4, progress=lambda d, t: rows.append((d, t)), **SWEEP)
    assert sw == local[1] and rows[-1] == (6, 6)


@pytest.mark.slow
@pytest.mark.parametrize("chunk", [1, 3, 100])
def test_a_process_pool_gives_the_local_result(local, pool, chunk):
    assert it2fpid.montecarlo(["PS-1", "PID"], 7, executor=pool, chunk_size=chunk, **MC) == local[0]
    assert it2fpid.sweep(executor=pool, chunk_size=chunk, **SWEEP) == local[1]


@pytest.mark.slow
@pytest.mark.parametrize("chunk", [None, 2])
def test_a_dask_local_cluster_gives_the_local_result(local, dask_client, chunk):
    mc = it2fpid.montecarlo(["PS-1", "PID"], 7, executor=dask_client, chunk_size=chunk, **MC)
    assert mc == local[0]
    assert it2fpid.sweep(executor=dask_client, chunk_size=chunk, **SWEEP) == local[1]


@pytest.mark.slow
def test_tune_chains_on_an_executor_give_the_local_result(pool, dask_client):
    kw = dict(n_waypoints=2, hover_time=3.0, budget=30, chains=2, seed=2)
    local = it2fpid.tune("PS-1", **kw)
    seen = []
    assert it2fpid.tune("PS-1", progress=lambda d, t: seen.append((d, t)), **kw) == local
    assert seen == [(0, 2), (1, 2), (2, 2)]
    assert it2fpid.tune("PS-1", executor=pool, **kw) == local
    assert it2fpid.tune("PS-1", executor=dask_client, **kw) == local
    pid = dict(kw, chains=3)
    assert it2fpid.tune("PID", executor=dask_client, **pid) == it2fpid.tune("PID", **pid)


@pytest.mark.slow
def test_calibrate_on_an_executor_gives_the_local_result(pool, dask_client):
    kw = dict(budget=40, chains=2, robustness_samples=3, seed=1, n_waypoints=2, hover_time=3.0)
    local = it2fpid.calibrate(**kw)
    seen = []
    assert it2fpid.calibrate(chunk_size=3, progress=lambda d, t: seen.append((d, t)), **kw) == local
    assert seen[0] == (0, 12) and seen[-1] == (12, 12)
    assert it2fpid.calibrate(executor=pool, **kw) == local
    assert it2fpid.calibrate(executor=dask_client, chunk_size=4, **kw) == local


def test_bad_executors_and_chunks_are_refused_before_any_work():
    with pytest.raises(TypeError, match="executor"):
        it2fpid.montecarlo(None, 2, executor=object(), **MC)
    with pytest.raises(ValueError, match="chunk_size"):
        it2fpid.montecarlo(None, 2, chunk_size=0, progress=print, **MC)
    with pytest.raises(TypeError, match="chunk_size"):
        it2fpid.sweep(chunk_size=1.5, progress=print, **SWEEP)
    # the study's own arguments are checked here, not on the workers
    with pytest.raises(ValueError, match="n_runs"):
        it2fpid.montecarlo(None, 0, progress=print, **MC)
    with pytest.raises(ValueError, match="kp"):
        it2fpid.sweep(kp=[-1.0], progress=print)


@pytest.mark.slow
def test_ctrl_c_cancels_a_distributed_study_promptly():
    code = (
        "import concurrent.futures as cf, multiprocessing as mp, sys, it2fpid\n"
        "if __name__ == '__main__':\n"
        "    with cf.ProcessPoolExecutor(2, mp_context=mp.get_context('spawn')) as ex:\n"
        # both workers started and warm; then short flights in small chunks, so that the
        # pool's shutdown after the interrupt (its in-flight chunks) is short too
        "        it2fpid.montecarlo(None, 4, executor=ex, chunk_size=1, n_waypoints=2)\n"
        "        print('ready', flush=True)\n"
        "        try:\n"
        "            it2fpid.montecarlo(None, 4000, executor=ex, chunk_size=20, n_waypoints=2)\n"
        "        except KeyboardInterrupt:\n"
        "            print('interrupted', flush=True)\n"
        "            raise\n"
    )
    p = subprocess.Popen(
        [sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    try:
        assert p.stdout.readline().strip() == "ready"
        time.sleep(1.0)
        assert p.poll() is None
        t0 = time.perf_counter()
        p.send_signal(signal.SIGINT)
        line = p.stdout.readline().strip()
        elapsed = time.perf_counter() - t0
        _, err = p.communicate(timeout=60)
    finally:
        p.kill()
    # the study raises KeyboardInterrupt at once (the pending chunks cancelled); the caller's
    # `with` then waits for its pool to shut down, which is the pool's business
    assert line == "interrupted", err
    assert elapsed < 0.5, f"{elapsed:.2f} s"
    assert "KeyboardInterrupt" in err and p.returncode != 0, err


@pytest.mark.slow
def test_the_command_line_runs_a_sweep_on_a_scheduler_and_on_jobs(dask_client, tmp_path):
    import json

    from it2fpid import cli

    grid = ["--kp", "0.1", "0.2", "--kd", "0.01", "--ka", "4", "--kb", "0.02", "0.04"]
    outs = {}
    for name, extra in {
        "local": [],
        "dask": ["--scheduler", dask_client.scheduler.address],
        "jobs": ["--jobs", "2"],
    }.items():
        path = tmp_path / f"{name}.json"
        assert cli.main(["sweep", *grid, *extra, "--json", str(path)]) == 0
        outs[name] = json.loads(path.read_text())
    assert outs["dask"] == outs["local"] == outs["jobs"]
    assert cli.main(["sweep", "--jobs", "2", "--scheduler", "tcp://nowhere:1"]) == 2


@pytest.mark.slow
def test_a_contender_with_a_system_on_a_dask_cluster_gives_the_local_result(dask_client):
    from it2fpid import fls

    npz = {k: fls.gauss(m, (0.3, 0.5)) for k, m in (("N", -1), ("Z", 0), ("P", 1))}
    rules = [
        f"if s1 is {a} and s2 is {b} then phi = {max(-1, min(1, i + j - 2))}"
        for j, b in enumerate("NZP")
        for i, a in enumerate("NZP")
    ]
    c = [{"name": "gauss", "system": fls.TSK({"s1": npz, "s2": npz}, rules)}, "PS-2"]
    local = it2fpid.montecarlo(c, 4, **MC)
    assert isinstance(local["controllers"][0]["system"], fls.TSK)
    assert it2fpid.montecarlo(c, 4, executor=dask_client, chunk_size=2, **MC) == local


def test_a_calibration_record_that_is_not_this_builds_is_a_value_error_naming_it():
    """The points workers send back are the core's bytes: a buffer cut short, of another
    version, or of the wrong count of points is refused naming the record."""
    kw = dict(budget=8, chains=1, n_waypoints=1, hover_time=0.5, seed=0)
    with pytest.raises(ValueError, match="random"):
        _core._calibrate_phase("starts", [b"\x02\x01"], **kw)
    with pytest.raises(ValueError, match="random"):
        _core._calibrate_phase("starts", [b"\x01" + bytes(8)], **kw)
    with pytest.raises(ValueError, match="start"):
        _core._calibrate_phase("chain", (0, b""), **kw)
    # a record of one absent point is no find (three points) and no start (one present point)
    one_absent = b"\x02" + (1).to_bytes(8, "little") + b"\x00"
    with pytest.raises(ValueError, match="three a find"):
        _core._calibrate_phase("starts", [one_absent], **kw)
    with pytest.raises(ValueError, match="not one point"):
        _core._calibrate_phase("chain", (0, one_absent), **kw)
    # each record holds whole finds: three points split over two records are not one find
    two_absent = b"\x02" + (2).to_bytes(8, "little") + b"\x00\x00"
    with pytest.raises(ValueError, match="three a find"):
        _core._calibrate_phase("starts", [two_absent, one_absent], **kw)
