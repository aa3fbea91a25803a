"""Hostile input for the element-wise functions: sizes that
would abort the interpreter are refused before any work, validation of a broadcast view of
2**40 elements is instant, and a call on 1e9 elements answers Ctrl-C. Whatever could abort or
hang runs in a subprocess with a timeout."""

from __future__ import annotations

import re
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import it2fpid

PRELUDE = (
    "import numpy as np, it2fpid\n"
    "from numpy.lib.stride_tricks import as_strided\n"
    "S = it2fpid.FuzzySystem(None, 0.5, 0.5)\n"
    "def const(n, v=0.0, dtype=float):\n"
    "    return as_strided(np.full(1, v, dtype=dtype), (n,), (0,))\n"
)


def _python(code: str, timeout: float = 60) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-c", PRELUDE + code], capture_output=True, text=True, timeout=timeout
    )


# --- 1. sizes: refused, in the right words, before anything is allocated ---------------------

# (call, exception, words the message must hold). An output that cannot be allocated is a
# MemoryError naming the function and the shape; one beyond isize::MAX / 8 elements (or whose
# count overflows) a ValueError naming the inputs and their shapes. 2**45 float64 are 256 TiB,
# more than any address space, so those fail whatever the kernel's overcommit policy.
ABORTS = {
    "fuzzy_map 1e6 x 1e6": (
        "it2fpid.fuzzy_map(np.zeros((10**6, 1)), np.zeros((1, 10**6)), 0.5, 0.5)",
        "MemoryError",
        ["fuzzy_map", "(1000000, 1000000)", "TiB"],
    ),
    "fuzzy_map of a 2**40 zero-stride view": (
        "it2fpid.fuzzy_map(const(2**40), 0.0, 0.5, 0.5)",
        "MemoryError",
        ["fuzzy_map", "(1099511627776,)"],
    ),
    "fuzzy_map 2**45": (
        "it2fpid.fuzzy_map(const(2**45), const(2**45), 0.5, 0.5)",
        "MemoryError",
        ["fuzzy_map", "(35184372088832,)"],
    ),
    "type_reduce 2**45": (
        "it2fpid.type_reduce(const(2**45), 0.1, 0.5, 0.5)",
        "MemoryError",
        ["type_reduce", "2 arrays"],
    ),
    "region 2**45 (int8 out)": (
        "it2fpid.region(0.1, const(2**45), 0.5, 0.5)",
        "MemoryError",
        ["region", "int8"],
    ),
    "gradient 2**45 alphas": (
        "it2fpid.gradient(0.1, 0.2, const(2**45, 0.5), 0.5)",
        "MemoryError",
        ["gradient"],
    ),
    "contours 2**45": ("it2fpid.contours(const(2**45), 0.5, 0.5)", "MemoryError", ["contours"]),
    "aggressiveness 2**45 int alphas": (
        "it2fpid.aggressiveness(const(2**45, 1, np.int32), 0.5)",
        "MemoryError",
        ["aggressiveness"],
    ),
    "alpha_product_for_aggressiveness 2**45": (
        "it2fpid.alpha_product_for_aggressiveness(const(2**45, 3.0))",
        "MemoryError",
        ["alpha_product_for_aggressiveness"],
    ),
    "FuzzySystem.evaluate 2**45": (
        "S.evaluate(const(2**45), 0.0)",
        "MemoryError",
        ["FuzzySystem.evaluate"],
    ),
    "FuzzySystem.type_reduce 2**45": (
        "S.type_reduce(0.0, const(2**45))",
        "MemoryError",
        ["FuzzySystem.type_reduce"],
    ),
    "FuzzySystem.firing 1e5 x 1e5 x rules": (
        "S.firing(np.zeros((10**5, 1)), np.zeros((1, 10**5)))",
        "MemoryError",
        ["FuzzySystem.firing", "(100000, 100000, 3, 3)"],
    ),
    "FuzzySystem.firing 2**42 x rules": (
        "S.firing(const(2**42), 0.0)",
        "MemoryError",
        ["FuzzySystem.firing", "(4398046511104, 3, 3)"],
    ),
    "karnik_mendel 2**45": (
        "it2fpid.karnik_mendel(const(2**45), const(2**45), const(2**45))",
        "MemoryError",
        ["karnik_mendel", "lower"],
    ),
    "broadcast beyond the bound": (
        "it2fpid.type_reduce(as_strided(np.zeros(1), (2**31, 1), (0, 0)),"
        " as_strided(np.zeros(1), (1, 2**31), (0, 0)), 0.5, 0.5)",
        "ValueError",
        ["type_reduce", "s1 (2147483648, 1)", "s2 (1, 2147483648)", "too big"],
    ),
    "count that overflows": (
        "a = as_strided(np.zeros(1), (2**40, 1, 1), (0, 0, 0))\n"
        "b = as_strided(np.zeros(1), (1, 2**40, 1), (0, 0, 0))\n"
        "c = as_strided(np.full(1, 0.5), (1, 1, 2**40), (0, 0, 0))\n"
        "it2fpid.fuzzy_map(a, b, c, 0.5)",
        "ValueError",
        ["fuzzy_map", "more than 2**64"],
    ),
    "firing count beyond the bound": (
        "S.firing(as_strided(np.zeros(1), (2**30, 1), (0, 0)),"
        " as_strided(np.zeros(1), (1, 2**30), (0, 0)))",
        "ValueError",
        ["FuzzySystem.firing", "s1 (1073741824, 1)", "too big"],
    ),
}


@pytest.mark.parametrize("case", sorted(ABORTS))
def test_sizes_that_used_to_abort_raise_in_a_clean_exit(case):
    call, exc, words = ABORTS[case]
    code = f"try:\n    {call.replace(chr(10), chr(10) + '    ')}\nexcept {exc} as e:\n"
    code += "    print(type(e).__name__ + ': ' + str(e))\nelse:\n    print('no exception')\n"
    t0 = time.perf_counter()
    out = _python(code, timeout=60)
    elapsed = time.perf_counter() - t0
    assert out.returncode == 0, out.stderr[-2000:]  # not SIGABRT (-6), not killed
    msg = out.stdout.strip()
    assert msg.startswith(exc + ": "), msg
    for w in words:
        assert w in msg, (w, msg)
    assert elapsed < 20, f"{elapsed:.1f} s: refused after some work?"


def test_bound_is_isize_max_over_8():
    a = np.lib.stride_tricks.as_strided(np.zeros(1), (2**60 - 1,), (0,))
    # within the bound: the count is fine, the allocation is not
    with pytest.raises(MemoryError, match="fuzzy_map"):
        it2fpid.fuzzy_map(a, 0.0, 0.5, 0.5)
    # the empty output of an absurd shape is refused as numpy refuses it
    e = np.lib.stride_tricks.as_strided(np.zeros(1), (0, 2**59), (0, 0))
    assert it2fpid.fuzzy_map(e, 0.0, 0.5, 0.5).shape == (0, 2**59)
    with pytest.raises(ValueError, match="too big"):
        it2fpid.fuzzy_map(e, np.zeros((2, 1, 1, 1)), np.full((1, 4, 1, 1), 0.5), 0.5)


# --- 2. hangs: validation reads the distinct memory only -------------------------------------

# each is then refused for its output (2**45 elements: more than any address space)
HANGS = {
    "alpha1 of a 2**40 zero-stride view": "it2fpid.fuzzy_map(0.1, 0.1, const(2**40, 0.5), 0.5)",
    "alpha1 of 2**45": "it2fpid.fuzzy_map(0.1, 0.1, const(2**45, 0.5), 0.5)",
    "alpha2 of another dtype": "it2fpid.type_reduce(0.1, 0.1, 0.5, const(2**45, 1, np.int8))",
    "a 2-D broadcast of alphas": (
        "it2fpid.region(0.1, 0.1, as_strided(np.full(3, 0.5), (2**45, 3), (0, 8)), 0.5)"
    ),
    "aggressiveness values": "it2fpid.alpha_product_for_aggressiveness(const(2**45, 2.0))",
}


@pytest.mark.parametrize("case", sorted(HANGS))
def test_validating_a_huge_broadcast_is_instant(case):
    code = f"import time\nt = time.perf_counter()\ntry:\n    {HANGS[case]}\n"
    code += "except MemoryError:\n    print(time.perf_counter() - t)\n"
    out = _python(code, timeout=30)
    assert out.returncode == 0, out.stderr[-2000:]
    assert float(out.stdout) < 1.0, out.stdout


@pytest.mark.parametrize(
    ("args", "name"),
    [
        ((0.1, 0.1, "const(2**45, 2.0)", 0.5), "alpha1"),
        ((0.1, 0.1, 0.5, "const(2**45, np.nan)"), "alpha2"),
        ((0.1, 0.1, "const(2**45, 1e-80)", "const(2**45, 1e-80)"), "alpha1 \\* alpha2"),
    ],
)
def test_a_bad_value_in_a_huge_broadcast_is_found_at_once(args, name):
    call = f"it2fpid.fuzzy_map({', '.join(map(str, args))})"
    code = f"import time\nt = time.perf_counter()\ntry:\n    {call}\n"
    code += "except ValueError as e:\n    print(time.perf_counter() - t)\n    print(e)\n"
    out = _python(code, timeout=30)
    assert out.returncode == 0, out.stderr[-2000:]
    elapsed, msg = out.stdout.split("\n", 1)
    assert float(elapsed) < 1.0 and re.search(name, msg), out.stdout


def _strided(values, n, dtype=float, offset=False):
    """A zero-stride view of n copies of each of `values` (shape (n, len(values)))."""
    base = np.asarray(values, dtype=dtype)
    if offset:  # an unaligned copy of the same values
        raw = np.zeros(base.nbytes + 1, dtype=np.uint8)
        base = np.frombuffer(raw.data, dtype=base.dtype, count=base.size, offset=1)
        base[...] = values
    return np.lib.stride_tricks.as_strided(base, (n, base.size), (0, base.strides[0]))


def _outs(out):
    return out if isinstance(out, tuple) else (out,)


@pytest.mark.parametrize(
    "kind", ["float64", "int16", "float32", "unaligned float64", "bool", "uint64", ">f8"]
)
def test_zero_stride_inputs_give_the_values_of_their_copies(kind):
    dtype = kind.split()[-1]
    vals = [0, 1, 1, 0] if dtype == "bool" else [0, 1, 2, 3]
    s = _strided(vals, 700, dtype, offset=kind.startswith("unaligned"))  # 2800 > copy limit
    assert s.flags.aligned != kind.startswith("unaligned")
    dense = np.array(s)
    for f in (it2fpid.fuzzy_map, it2fpid.type_reduce, it2fpid.region, it2fpid.gradient):
        for args, ref_args in [
            ((s, s[:, ::-1]), (dense, dense[:, ::-1])),
            ((s, 0.3), (dense, 0.3)),
            ((0.3, s.T), (0.3, dense.T)),
        ]:
            got, ref = _outs(f(*args, 0.5, 0.7)), _outs(f(*ref_args, 0.5, 0.7))
            for g, r in zip(got, ref):
                assert g.shape == r.shape and np.array_equal(g, r, equal_nan=True)
    alphas = _strided([0.5, 0.25, 1.0, 0.75], 700, dtype="float32")
    assert np.array_equal(
        it2fpid.fuzzy_map(0.3, -0.2, alphas, 0.5),
        it2fpid.fuzzy_map(0.3, -0.2, np.array(alphas), 0.5),
    )
    lower, upper = _strided([0.1], 3000)[:, 0], _strided([0.5], 3000)[:, 0]
    c = np.linspace(-1, 1, 3000)
    assert it2fpid.karnik_mendel(lower, upper, c) == it2fpid.karnik_mendel(
        np.array(lower), np.array(upper), c
    )


def test_firing_of_broadcast_inputs_matches_point_by_point():
    sys_ = it2fpid.FuzzySystem(np.arange(12.0).reshape(3, 4) / 11 - 0.5, 0.6, 0.8)
    x = np.linspace(-1.1, 1.1, 7)[:, None]
    y = np.linspace(-1, 1, 5)[None, ::-1]
    lo, up = sys_.firing(x, y)
    assert lo.shape == up.shape == (7, 5, 3, 4)
    for i in range(7):
        for j in range(5):
            li, ui = sys_.firing(x[i, 0], y[0, j])
            assert np.array_equal(lo[i, j], li) and np.array_equal(up[i, j], ui)


# --- 3. Ctrl-C in long element-wise calls ------------------------------------------------------

# each runs for seconds (1e9 elements for fuzzy_map); outputs of 0.8-8 GB
# are reserved, but only what is computed before the signal is ever touched
LONG = {
    "fuzzy_map, 1e9 elements": (
        "g = np.linspace(-1.2, 1.2, 31623)",
        "it2fpid.fuzzy_map(g[:, None], g[None, :], 0.5, 0.5)",
    ),
    "type_reduce, 2e8 elements": (
        "g = np.linspace(-1.2, 1.2, 14143)",
        "it2fpid.type_reduce(g[:, None], g[None, :], 0.5, 0.5)",
    ),
    "FuzzySystem.evaluate, 1e8 elements": (
        "g = np.linspace(-1.2, 1.2, 10000)",
        "S.evaluate(g[:, None], g[None, :])",
    ),
    "FuzzySystem.firing, 1e7 points x 9 rules": (
        "g = np.linspace(-1.2, 1.2, 3163)",
        "S.firing(g[:, None], g[None, :])",
    ),
    "gradient, alphas broadcast, 1e8 elements": (
        "g = np.linspace(-1.2, 1.2, 10000); a = np.linspace(0.2, 1, 10000)",
        "it2fpid.gradient(g[:, None], g[None, :], a, a[:, None])",
    ),
}


def interrupt_latency(setup: str, call: str, wait: float = 0.5) -> tuple[float, float, str]:
    """Run `call` in a subprocess, SIGINT it `wait` s into the call; return the seconds from the
    signal to the KeyboardInterrupt reaching Python (the child prints at once) and to the
    child's exit, and the child's last stderr line."""
    code = (
        f"{PRELUDE}{setup}\nprint('ready', flush=True)\n"
        f"try:\n    {call}\nexcept KeyboardInterrupt:\n    print('interrupted', flush=True)\n"
        "    raise\nprint('finished', flush=True)\n"
    )
    p = subprocess.Popen(
        [sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    try:
        assert p.stdout.readline().strip() == "ready"
        time.sleep(wait)
        assert p.poll() is None, "the call ended before the signal"
        t0 = time.perf_counter()
        p.send_signal(signal.SIGINT)
        line = p.stdout.readline().strip()
        t_raised = time.perf_counter() - t0
        assert line == "interrupted", line
        _, err = p.communicate(timeout=30)
        t_exit = time.perf_counter() - t0
    finally:
        p.kill()
        p.wait()
    return t_raised, t_exit, (err.strip().splitlines() or [""])[-1]


@pytest.mark.slow
@pytest.mark.parametrize("case", sorted(LONG))
def test_ctrl_c_stops_a_long_elementwise_call_within_a_fifth_of_a_second(case):
    t_raised, t_exit, last = interrupt_latency(*LONG[case])
    assert last == "KeyboardInterrupt"
    assert t_raised < 0.2, f"KeyboardInterrupt {t_raised:.3f} s after the signal"
    assert t_exit < 1.0, f"exit {t_exit:.3f} s after the signal"


def test_small_calls_are_not_slowed_by_the_chunked_path():
    # below the threshold the result is the same, bit for bit, as above it
    g = np.linspace(-1.2, 1.2, 1100)
    big = it2fpid.fuzzy_map(g[:, None], g[None, :], 0.5, 0.7)  # 1.21e6 elements: chunked
    for i in (0, 17, 1099):
        assert np.array_equal(big[i], it2fpid.fuzzy_map(g[i], g, 0.5, 0.7))
