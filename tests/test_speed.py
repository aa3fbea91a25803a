"""Speed without a change of result: every CPU dispatch
path and every thread count give the bits of the serial baseline, for every element-wise
function, on edge cases, strided and broadcast inputs; `set_num_threads` checks its argument;
RAYON_NUM_THREADS is read at import; a forked child still computes."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

import it2fpid
from it2fpid import _core

EDGES = np.array(
    [
        0.0, -0.0, 1.0, -1.0, np.nextafter(1, 2), np.nextafter(1, 0), np.nextafter(-1, -2),
        np.nextafter(-1, 0), 0.5, -0.5, 1.2, -1.2, 5e-324, -5e-324, 1e-310, 2.2250738585072014e-308,
        1.8e-132, -1.8e-132, 1e-300, 1e300, -1e300, np.finfo(float).max, -np.finfo(float).max,
        np.inf, -np.inf, np.nan, 0.3, -0.7,
    ]
)  # fmt: skip


def _inputs(n_random=3001, seed=0):
    """Every pair of edge values and random points of [-1.5, 1.5]^2 (an odd count)."""
    rng = np.random.default_rng(seed)
    x, y = np.meshgrid(EDGES, EDGES)
    s1 = np.concatenate([x.ravel(), rng.uniform(-1.5, 1.5, n_random)])
    s2 = np.concatenate([y.ravel(), rng.uniform(-1.5, 1.5, n_random)])
    return s1, s2


SYSTEMS = {
    "table1": lambda: it2fpid.FuzzySystem(None, 0.5, 0.5),
    "thin": lambda: it2fpid.FuzzySystem(None, 1e-150, 1.0),
    "5x4": lambda: it2fpid.FuzzySystem(
        np.arange(20.0).reshape(4, 5) % 3 - 1, 0.3, 0.8, cores1=[-1, -0.5, 0, 0.2, 1]
    ),
    "12x3": lambda: it2fpid.FuzzySystem(np.linspace(-1, 1, 36).reshape(3, 12), 0.7, 0.7),
}


def _all_outputs(s1, s2, alpha):
    """Every element-wise function of the package at these inputs, as a dict of arrays."""
    out = {
        "fuzzy_map": it2fpid.fuzzy_map(s1, s2, alpha, 0.5),
        "region": it2fpid.region(s1, s2, alpha, 0.5),
        "contours": it2fpid.contours(s1, alpha, 0.5),
        "aggressiveness": it2fpid.aggressiveness(np.clip(np.nan_to_num(np.abs(s1)), 1e-70, 1), 0.5),
        "alpha_product": it2fpid.alpha_product_for_aggressiveness(
            np.clip(np.nan_to_num(np.abs(s1)), 0, 1e6) + 1.5
        ),
    }
    out["type_reduce"] = it2fpid.type_reduce(s1, s2, alpha, 0.5)
    out["gradient"] = it2fpid.gradient(s1, s2, alpha, 0.5)
    for name, make in SYSTEMS.items():
        system = make()
        out[f"{name}.evaluate"] = system.evaluate(s1, s2)
        out[f"{name}.type_reduce"] = system.type_reduce(s1, s2)
    out["firing"] = SYSTEMS["5x4"]().firing(s1[:500], s2[:500])
    return out


def _same_bits(a, b, what):
    for x, y in zip(a, b) if isinstance(a, tuple) else [(a, b)]:
        x, y = np.asarray(x), np.asarray(y)
        assert x.shape == y.shape and x.dtype == y.dtype, what
        assert x.tobytes() == y.tobytes(), f"{what}: {np.flatnonzero(x != y)[:10]}"


@pytest.fixture
def serial_baseline():
    """Run on one thread at the baseline path, then restore what was set."""
    threads, path = it2fpid.get_num_threads(), _core._simd_path()
    it2fpid.set_num_threads(1)
    _core._set_simd_path("baseline")
    yield
    it2fpid.set_num_threads(threads)
    _core._set_simd_path(None if path == _core._simd_paths()[-1] else path)


def test_paths_are_listed_and_the_best_is_selected():
    paths = _core._simd_paths()
    assert paths[0] == "baseline" and set(paths) <= {"baseline", "v2", "v3", "v4"}
    assert _core._simd_path() == paths[-1]
    with pytest.raises(ValueError, match="avx9"):
        _core._set_simd_path("avx9")


@pytest.mark.parametrize("layout", ["contiguous", "strided", "grid", "alpha array"])
def test_every_path_and_thread_count_gives_the_serial_baseline_bits(serial_baseline, layout):
    s1, s2 = _inputs()
    alpha = 0.5
    if layout == "strided":
        s1, s2 = np.repeat(s1, 2)[::2], np.repeat(s2, 3)[::3]
    elif layout == "grid":
        s1, s2 = s1[:150, None], s2[None, :140]
    elif layout == "alpha array":
        alpha = np.linspace(0.05, 1.0, s1.size)
    want = _all_outputs(s1, s2, alpha)
    for threads in (1, 2, 3):
        it2fpid.set_num_threads(threads)
        for path in _core._simd_paths():
            _core._set_simd_path(path)
            got = _all_outputs(s1, s2, alpha)
            for k in want:
                _same_bits(got[k], want[k], f"{k} at {path} on {threads} threads ({layout})")


@pytest.mark.parametrize("shape", [(300_001,), (700, 701), (2, 200_000)])
def test_large_calls_split_over_threads_give_the_serial_bits(serial_baseline, shape):
    rng = np.random.default_rng(1)
    s1 = rng.uniform(-1.3, 1.3, shape)
    s2 = rng.uniform(-1.3, 1.3, shape[-1])  # broadcast along the last axis
    g = s1.ravel()[:800]
    system = it2fpid.FuzzySystem(None, 0.4, 0.6)
    _core._set_simd_path(None)
    calls = {
        "fuzzy_map": lambda: it2fpid.fuzzy_map(s1, s2, 0.4, 0.6),
        "fuzzy_map grid": lambda: it2fpid.fuzzy_map(g[:, None], g[None, :700], 0.4, 0.6),
        "type_reduce": lambda: it2fpid.type_reduce(s1, 0.1, 0.4, 0.6),
        "region": lambda: it2fpid.region(s1, s2, 0.4, 0.6),
        "evaluate": lambda: system.evaluate(s1, s2),
        "evaluate strided": lambda: system.evaluate(s1[..., ::2], 0.2),
    }
    it2fpid.set_num_threads(1)
    want = {k: f() for k, f in calls.items()}
    for threads in (2, 4):
        it2fpid.set_num_threads(threads)
        for k, f in calls.items():
            _same_bits(f(), want[k], f"{k} on {threads} threads")


@pytest.mark.parametrize("bad", [0, -1, 1025, 10**100, -(10**100)])
def test_set_num_threads_refuses_a_count_out_of_range_naming_it(bad):
    before = it2fpid.get_num_threads()
    with pytest.raises(ValueError, match=rf"invalid n = {bad}: must be an integer in 1\.\.=1024"):
        it2fpid.set_num_threads(bad)
    assert it2fpid.get_num_threads() == before


@pytest.mark.parametrize("bad", [2.0, "2", None, True, np.True_, np.float64(2), [2]])
def test_set_num_threads_refuses_a_non_int_naming_it(bad):
    before = it2fpid.get_num_threads()
    with pytest.raises(TypeError, match="n must be an int"):
        it2fpid.set_num_threads(bad)
    assert it2fpid.get_num_threads() == before


def test_set_and_get_num_threads(serial_baseline):
    for n in (3, np.int64(2), 1):
        it2fpid.set_num_threads(n)
        assert it2fpid.get_num_threads() == int(n)


def _run(code, env=None, timeout=120):
    full = dict(os.environ, **(env or {}))
    return subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=timeout, env=full
    )


@pytest.mark.parametrize(("value", "expect"), [("3", 3), ("1", 1), ("0", None), ("many", None)])
def test_rayon_num_threads_is_read_at_import(value, expect):
    code = (
        "import os, it2fpid\n"
        "n = it2fpid.get_num_threads()\n"
        "os.environ['RAYON_NUM_THREADS'] = '7'\n"  # too late: read at import
        "assert it2fpid.get_num_threads() == n\n"
        "print(n)\n"
    )
    out = _run(code, env={"RAYON_NUM_THREADS": value})
    assert out.returncode == 0, out.stderr
    n = int(out.stdout)
    assert n == expect if expect is not None else n >= 1


@pytest.mark.skipif(not hasattr(os, "fork"), reason="needs fork")
def test_a_forked_child_computes_on_threads_of_its_own():
    code = (
        "import os, numpy as np, it2fpid\n"
        "it2fpid.set_num_threads(2)\n"
        "x = np.linspace(-1.2, 1.2, 400_000)\n"
        "want = it2fpid.fuzzy_map(x, x[::-1], 0.5, 0.5)\n"  # the parent's pool exists now
        "pid = os.fork()\n"
        "if pid == 0:\n"
        "    ok = it2fpid.fuzzy_map(x, x[::-1], 0.5, 0.5).tobytes() == want.tobytes()\n"
        "    os._exit(0 if ok else 3)\n"
        "_, status = os.waitpid(pid, 0)\n"
        "print(os.waitstatus_to_exitcode(status))\n"
    )
    out = _run(code, timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "0"


def _flight_bits(flights):
    keys = ("t", "position", "velocity", "rotation", "angular_velocity", "rotor_speeds")
    return {
        name: b"".join(np.ascontiguousarray(f[k]).tobytes() for k in keys)
        for name, f in flights.items()
    }


def test_lockstep_lanes_give_the_bits_of_every_flight_alone():
    """`reproduce` flies a lockstep pair by default; every lane setting, on both cores and
    one, gives the flights of each flown alone (`_set_lanes(1)`), bit for bit."""
    default = _core._lanes()
    try:
        _core._set_lanes(1)
        table, flights = it2fpid.reproduce(return_flights=True)
        alone = _flight_bits(flights)
        for lanes in (2, 3, 4):
            _core._set_lanes(lanes)
            assert _core._lanes() == lanes
            for parallel in (True, False):
                t, f = it2fpid.reproduce(return_flights=True, parallel=parallel)
                assert t == table
                assert _flight_bits(f) == alone, (lanes, parallel)
        _core._set_lanes(99)
        assert _core._lanes() == 4  # clamped to the widest pack
    finally:
        _core._set_lanes(None)
    assert _core._lanes() == default == 2
