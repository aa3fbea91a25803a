"""Fuzzing target: random hostile inputs thrown at every public function of it2fpid.

    python tests/fuzz_public_api.py [--n 20000] [--seed 0] [--timeout 10] [--jobs 1]
                                    [--json FILE] [--show 3] [--targets NAME,...]
    python tests/fuzz_public_api.py --replay SEED:INDEX     # one input, in this process

(`--targets fuzzy_map,_abort,_hang,_panic` adds inputs that abort, hang or "panic" on purpose,
to check the harness itself.)

Each input is one call (or a short sequence: construct, then call methods) of a public function
or class, generated from (seed, index) alone, so that any input can be replayed. The values are
hostile (NaN, inf, subnormals, 1e308, -0.0, huge ints, bools), so are the shapes (0-d, empty,
broadcastable and not, strided, zero-stride, unaligned, big-endian, large but bounded), the
dtypes (every numpy real dtype, complex, object, str, bytes, datetime, structured), the
parameter dicts (wrong keys, values, types) and the Python objects (raising `__float__`,
`__array__`, callables returning garbage).

The inputs run in worker subprocesses; the parent counts, per input:

* panic: `pyo3_runtime.PanicException` (a Rust panic surfaced as an exception);
* abort: the worker died (SIGABRT, SIGSEGV, ...) during the input;
* hang: no answer within --timeout seconds (the worker is killed);
* unexpected: an exception other than TypeError, ValueError (FlightDivergedError is one),
  MemoryError, or one planted by the input itself (a raising `__float__` or callable);
* nonfinite: a NaN or inf in the output of a call whose numeric inputs were all finite
  (the documented NaN of `gradient` on its kink set excepted).

Findings in KNOWN (open findings, each with the reason it stays) are counted apart. The
exit status is 1 if anything else was found, else 0.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import pickle
import queue
import re
import subprocess
import sys
import threading
import time
import warnings
from collections import Counter, defaultdict

import numpy as np

import it2fpid

EXPECTED = (TypeError, ValueError, MemoryError)  # FlightDivergedError is a ValueError
OUTCOMES = ("ok", "expected", "panic", "abort", "hang", "unexpected", "nonfinite")
FINDINGS = ("panic", "abort", "hang", "unexpected", "nonfinite")

# (target, outcome, regex on the detail, why): findings outside the binding's conversion code,
# reported and left open (documented findings, and the
# other binding files); counted and shown as known, not as new findings. Remove an entry when
# its fix lands.
KNOWN: list[tuple[str, str, str, str]] = [
    (
        "simulate",
        "hang",
        r"simulate\(.*, 100000000\.0",
        "a 1e8 s flight logged every 1000 s: 5e10-1e11 physics steps, inside the documented "
        "1e12-step limit (hours of work; Ctrl-C stops it)",
    ),
]


class Planted(Exception):
    """Raised on purpose by an input object: must propagate unchanged."""


# --- values ------------------------------------------------------------------------------------

TINY = 5e-324
FLOAT_ATOMS = [
    0.0,
    -0.0,
    1.0,
    -1.0,
    0.5,
    -0.5,
    0.25,
    1.5,
    2.0,
    TINY,
    -TINY,
    1e-310,
    2.2250738585072014e-308,
    1e-300,
    1e-150,
    1e-100,
    1e-16,
    1 - 1e-16,
    1 + 2.220446049250313e-16,
    1e16,
    1e100,
    1e154,
    1e155,
    1e300,
    1e308,
    -1e308,
    1.7976931348623157e308,
    -1.7976931348623157e308,
    math.pi,
    math.sqrt(2),
]
NONFINITE = [math.nan, math.inf, -math.inf, -math.nan]
INT_ATOMS = [0, 1, -1, 2, 7, 1000, 2**31, -(2**31), 2**53 + 1, 2**63 - 1, -(2**63), 2**63, 2**64]
HUGE_INTS = [10**30, -(10**30), 10**400, 2**1024]
BOOLS = [True, False]
REAL_DTYPES = [
    "float64",
    "float32",
    "float16",
    "longdouble",
    "int8",
    "int16",
    "int32",
    "int64",
    "uint8",
    "uint16",
    "uint32",
    "uint64",
    "bool",
    ">f8",
    "<f4",
    ">i4",
]
OTHER_DTYPES = [
    "complex128",
    "complex64",
    "clongdouble",
    "object",
    "U3",
    "S3",
    "datetime64[s]",
    "timedelta64[ms]",
    "V8",
    [("a", "f8"), ("b", "i4")],
]


class RaisingFloat:
    """`float()` raises (a planted exception, or a TypeError/ValueError)."""

    def __init__(self, exc):
        self.exc = exc

    def __float__(self):
        raise self.exc

    __index__ = __int__ = __float__

    def __repr__(self):
        return f"RaisingFloat({self.exc!r})"


class RaisingArray:
    """`__array__` raises."""

    def __init__(self, exc):
        self.exc = exc

    def __array__(self, *a, **k):
        raise self.exc

    def __len__(self):
        raise self.exc

    def __repr__(self):
        return f"RaisingArray({self.exc!r})"


class FloatLike:
    """A non-float with a working `__float__`."""

    def __init__(self, v):
        self.v = v

    def __float__(self):
        return self.v

    def __repr__(self):
        return f"FloatLike({self.v!r})"


class FloatSub(float):
    pass


class IntSub(int):
    pass


class NdSub(np.ndarray):
    pass


class Gen:
    """Random hostile values from one numpy Generator."""

    def __init__(self, rng: np.random.Generator):
        self.r = rng

    def p(self, prob):
        return self.r.random() < prob

    def pick(self, seq):
        return seq[int(self.r.integers(len(seq)))]

    # scalars
    def finite(self, lo=-1.5, hi=1.5):
        k = self.r.random()
        if k < 0.5:
            return float(self.r.uniform(lo, hi))
        if k < 0.8:
            return self.pick(FLOAT_ATOMS)
        return float(self.r.choice([-1, 1]) * 10.0 ** self.r.uniform(-320, 308))

    def number(self):
        """Any real number as Python or numpy would give it (mostly finite)."""
        k = self.r.random()
        if k < 0.6:
            return self.finite()
        if k < 0.72:
            return self.pick(NONFINITE)
        if k < 0.82:
            return self.pick(INT_ATOMS)
        if k < 0.86:
            return self.pick(BOOLS)
        if k < 0.9:
            return self.pick(HUGE_INTS)
        dt = self.pick(["float64", "float32", "float16", "int8", "int64", "uint64", "bool"])
        with np.errstate(all="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore")
            v = (
                self.finite()
                if not dt.startswith(("int", "uint", "bool"))
                else self.finite(-100, 100)
            )
            try:
                return np.array(v).astype(dt)[()]
            except (OverflowError, ValueError):
                return np.float64(v)

    def junk(self):
        """Something that is not a real number or array of them."""
        return self.pick(
            [
                None,
                "0.5",
                "",
                b"1",
                1j,
                complex(math.nan, 0),
                object(),
                [],
                [[]],
                [[1.0, 2.0], [3.0]],
                {},
                {"a": 1},
                (1, "x"),
                set(),
                np.datetime64("2020-01-01"),
                np.timedelta64(5, "s"),
                np.complex128(1 + 2j),
                np.str_("1"),
                FloatLike(0.5),
                FloatLike(math.nan),
                FloatSub(0.25),
                IntSub(3),
                RaisingFloat(Planted("float")),
                RaisingFloat(ValueError("no")),
                RaisingArray(Planted("array")),
                RaisingArray(TypeError("no")),
                memoryview(b"abc"),
                bytearray(b"\x00" * 8),
                range(3),
                (x for x in [1.0]),
                int,
                print,
            ]
        )

    # arrays
    def shape(self, max_size=20000, ndim=None):
        nd = int(self.r.integers(0, 5)) if ndim is None else ndim
        dims = [self.pick([0, 1, 1, 2, 3, 4, 5, 7, 10, 16, 50, 100, 1000]) for _ in range(nd)]
        while math.prod(dims) > max_size:
            i = int(np.argmax(dims))
            dims[i] = max(1, dims[i] // 7)
        return tuple(dims)

    def fill(self, shape, lo=-1.5, hi=1.5, nonfinite=0.1):
        n = math.prod(shape)
        v = self.r.uniform(lo, hi, n)
        if n and self.p(0.5):
            m = max(1, n // 10)
            idx = self.r.integers(0, n, m)
            pool = FLOAT_ATOMS + (NONFINITE if self.p(nonfinite * 5) else [])
            v[idx] = self.r.choice(np.array(pool), m)
        return v.reshape(shape)

    def layout(self, a):
        """The same values in a hostile memory layout (or as a list/tuple)."""
        k = self.r.random()
        if a.ndim == 0:
            return a if k < 0.5 else a[()]
        if k < 0.35:
            return a
        if k < 0.45:
            return np.asfortranarray(a)
        if k < 0.55:  # strided: every other element along the first axis of a doubled array
            big = np.repeat(a, 2, axis=0)
            return big[::2]
        if k < 0.62:  # negative strides
            return a[tuple(slice(None, None, -1) for _ in range(a.ndim))][
                tuple(slice(None, None, -1) for _ in range(a.ndim))
            ]
        if k < 0.68 and a.dtype.kind in "biuf":  # unaligned copy
            raw = np.zeros(a.nbytes + 1, np.uint8)
            u = np.frombuffer(raw.data, a.dtype, a.size, 1).reshape(a.shape)
            u[...] = a
            return u
        if k < 0.74 and a.size:  # zero-stride broadcast of one row
            row = a.reshape(-1)[: a.shape[-1]] if a.shape[-1] else a.reshape(-1)
            return np.broadcast_to(row, a.shape)
        if k < 0.78:
            return a.view(NdSub)
        # (an empty array of shape (100, 1000, 1000, 0) is 1e8 nested lists: 45 s)
        if k < 0.84 and a.size <= 2000 and math.prod(a.shape[:-1]) <= 2000:
            try:
                return a.tolist()
            except Exception:
                return a
        if k < 0.87 and a.ndim == 1 and a.size <= 2000:
            return tuple(a.tolist())
        if k < 0.9:
            a = a.copy()
            a.setflags(write=False)
            return a
        return a

    def array(self, shape=None, lo=-1.5, hi=1.5, real=0.9, max_size=20000):
        shape = self.shape(max_size) if shape is None else shape
        v = self.fill(shape, lo, hi)
        with np.errstate(all="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore")
            if self.p(real):
                dt = "float64" if self.p(0.5) else self.pick(REAL_DTYPES)
                a = v.astype(dt)
            else:
                dt = self.pick(OTHER_DTYPES)
                try:
                    a = (
                        v.astype(dt)
                        if not isinstance(dt, str) or dt[0] not in "US"
                        else v.astype(dt)
                    )
                except (TypeError, ValueError):
                    a = np.zeros(shape, dtype=dt)
        return self.layout(a)

    def real(self, shape=None, lo=-1.5, hi=1.5):
        """A real argument of an element-wise function: scalar, array or (rarely) junk."""
        k = self.r.random()
        if k < 0.3:
            return self.number()
        if k < 0.93:
            return self.array(shape, lo, hi)
        if k < 0.96:  # zero-stride views: checks must be O(distinct memory)
            v = np.full(1, self.finite(lo, hi))
            if self.p(0.5):  # of 2**45 elements: refused at once (more than any memory)
                return np.lib.stride_tricks.as_strided(v, (2**45,), (0,))
            return np.broadcast_to(v[0], self.shape(20000) if shape is None else shape)
        return self.junk()

    def alpha(self, shape=None):
        k = self.r.random()
        if k < 0.55:
            return float(self.r.uniform(1e-3, 1.0))
        if k < 0.65:
            return self.pick([1.0, 0.5, 1e-70, 1e-75, 1e-76, 1 - 1e-16, 1e-8, True, 1])
        if k < 0.92:
            return self.layout(
                self.r.uniform(0.01, 1, self.shape(2000) if shape is None else shape)
            )
        if k < 0.96:
            return self.pick([0.0, -0.0, -0.5, 1.0 + 1e-15, 2.0, math.nan, math.inf, TINY, 0])
        return self.real(shape, 0, 1)

    def vec(self, n, scale=1.0, hostile=0.15):
        """An n-vector argument (as array or list), sometimes hostile."""
        if self.p(hostile):
            k = self.r.random()
            if k < 0.3:
                return self.array(lo=-scale, hi=scale)
            if k < 0.5:
                v = self.fill((n,), -scale, scale, nonfinite=1.0)
                v[int(self.r.integers(n))] = self.pick(NONFINITE + [1e308, -1e308, TINY])
                return v
            if k < 0.7:
                return self.number()
            return self.junk()
        v = self.r.uniform(-scale, scale, n)
        return v.tolist() if self.p(0.3) else self.layout(v)

    def positive(self, typical, hostile=0.15):
        if self.p(hostile):
            return self.pick([0.0, -typical, math.nan, math.inf, 1e-300, 1e300, TINY, -0.0, None])
        return float(typical * 10 ** self.r.uniform(-1, 1))


# --- finiteness --------------------------------------------------------------------------------


def finite_input(x, depth=0) -> bool:
    """All the numbers in x (as float64) are finite; junk counts as finite (it must raise)."""
    if depth > 6:
        return True
    if isinstance(x, bool):
        return True
    if isinstance(x, int):
        return abs(x) <= 1.7976931348623157e308
    if isinstance(x, float):
        return math.isfinite(x)
    if isinstance(x, FloatLike):
        return math.isfinite(x.v)
    if isinstance(x, np.ndarray) or isinstance(x, np.generic):
        a = np.asarray(x)
        if a.size > 10**6:  # a zero-stride view: its distinct memory only
            a = a[tuple(slice(0, 1) if st == 0 else slice(None) for st in a.strides)]
        if a.dtype.kind in "biuf":
            with np.errstate(all="ignore"), warnings.catch_warnings():
                warnings.simplefilter("ignore")
                return bool(np.all(np.isfinite(a.astype(np.float64))))
        if a.dtype.kind == "c":
            return bool(np.all(np.isfinite(a)))
        if a.dtype.kind == "O":
            return all(finite_input(v, depth + 1) for v in a.reshape(-1))
        return True
    if isinstance(x, (list, tuple)):
        return all(finite_input(v, depth + 1) for v in x)
    if isinstance(x, dict):
        return all(finite_input(v, depth + 1) for v in x.values())
    if callable(x):
        return getattr(x, "finite", True)
    return True


def nonfinite_in(x, depth=0) -> str | None:
    """Where the first NaN or inf of an output is, or None."""
    if depth > 8:
        return None
    if isinstance(x, (float, np.floating)):
        return None if math.isfinite(x) else repr(float(x))
    if isinstance(x, np.ndarray) and x.dtype.kind in "fc":
        bad = ~np.isfinite(x)
        if np.any(bad):
            i = np.argwhere(bad)[0]
            return f"[{', '.join(map(str, i))}] = {x[tuple(i)]!r} of shape {x.shape}"
        return None
    if isinstance(x, (list, tuple)):
        for k, v in enumerate(x):
            w = nonfinite_in(v, depth + 1)
            if w:
                return f"[{k}]{w}"
    if isinstance(x, dict):
        for k, v in x.items():
            w = nonfinite_in(v, depth + 1)
            if w:
                return f"[{k!r}]{w}"
    return None


def describe(x, depth=0) -> str:
    """A Python expression (or a faithful sketch, for big arrays) of an argument."""
    if isinstance(x, np.ndarray):
        flags = []
        if not x.flags.c_contiguous:
            flags.append(f"strides={x.strides}")
        if not x.flags.aligned:
            flags.append("unaligned")
        if type(x) is not np.ndarray:
            flags.append(type(x).__name__)
        extra = f"  # {', '.join(flags)}" if flags else ""
        if x.size == 0:  # (tolist of an empty (100, 1000, 1000, 0) array takes 30 s)
            return f"np.empty({x.shape}, dtype={str(x.dtype)!r}){extra}"
        if x.size <= 12 and x.dtype.kind != "V":
            return f"np.array({x.tolist()!r}, dtype={str(x.dtype)!r}){extra}".replace(
                "inf", "np.inf"
            ).replace("nan", "np.nan")
        sample = x.reshape(-1)[:4].tolist() if x.size else []
        return f"<ndarray shape={x.shape} dtype={x.dtype} first={sample}>{extra}"
    if isinstance(x, float):
        return repr(x) if math.isfinite(x) else f"float({str(x)!r})"
    if isinstance(x, int) and not isinstance(x, bool) and abs(x) > 2**64:
        for b in (10, 2):
            k = int(np.rint(math.log(abs(x), b)))
            if abs(x) == b**k:
                return f"{'-' if x < 0 else ''}{b}**{k}"
    if isinstance(x, (list, tuple)) and depth < 2:
        inner = ", ".join(describe(v, depth + 1) for v in x[:8])
        more = ", ..." if len(x) > 8 else ""
        return f"[{inner}{more}]" if isinstance(x, list) else f"({inner}{more})"
    if isinstance(x, dict) and depth < 3:
        return "{" + ", ".join(f"{k!r}: {describe(v, depth + 1)}" for k, v in x.items()) + "}"
    if callable(x) and hasattr(x, "desc"):
        return x.desc
    r = repr(x)
    return r if len(r) < 200 else r[:197] + "..."


# --- the cases ---------------------------------------------------------------------------------


class Case:
    """One input: a list of steps (description, thunk), the arguments, and flags."""

    def __init__(self, target):
        self.target = target
        self.steps = []
        self.args = []
        self.nan_ok = False  # documented NaN outputs (gradient's kink set)

    def call(self, label, f, *args, **kwargs):
        self.args.extend(args)
        self.args.extend(kwargs.values())
        parts = [describe(a) for a in args] + [f"{k}={describe(v)}" for k, v in kwargs.items()]
        self.steps.append((f"{label}({', '.join(parts)})", lambda: f(*args, **kwargs)))

    def describe(self):
        return "\n".join(d for d, _ in self.steps)


def bshapes(g: Gen, k: int):
    """k shapes that mostly broadcast together (sometimes not)."""
    base = g.shape(20000)
    out = []
    for _ in range(k):
        if g.p(0.3):
            out.append(())
            continue
        s = list(base[len(base) - int(g.r.integers(0, len(base) + 1)) :])
        s = [1 if g.p(0.3) else d for d in s]
        if g.p(0.05):
            s = list(g.shape(2000))
        out.append(tuple(s))
    return out


def plane_case(name):
    f = getattr(it2fpid, name)

    def build(g: Gen, c: Case):
        sh = bshapes(g, 4)
        c.call(name, f, g.real(sh[0]), g.real(sh[1]), g.alpha(sh[2]), g.alpha(sh[3]))
        c.nan_ok = name == "gradient"

    return build


def contours_case(g, c):
    sh = bshapes(g, 3)
    c.call("contours", it2fpid.contours, g.real(sh[0]), g.alpha(sh[1]), g.alpha(sh[2]))


def aggressiveness_case(g, c):
    sh = bshapes(g, 2)
    c.call("aggressiveness", it2fpid.aggressiveness, g.alpha(sh[0]), g.alpha(sh[1]))


def agg_value(g: Gen):
    k = g.r.random()
    if k < 0.4:
        return float(math.sqrt(2) * 10 ** g.r.uniform(0, 308))
    if k < 0.6:
        return g.pick(
            [
                math.sqrt(2),
                math.sqrt(2) * (1 + 2.2e-16),
                1.5,
                1e154,
                1e155,
                1e200,
                1e300,
                1e308,
                1.7976931348623157e308,
                2**1023,
            ]
        )
    if k < 0.85:
        return g.layout(math.sqrt(2) * 10 ** g.r.uniform(0, 308, g.shape(2000)))
    return g.real(None, 0, 3)


def alpha_product_case(g, c):
    c.call(
        "alpha_product_for_aggressiveness", it2fpid.alpha_product_for_aggressiveness, agg_value(g)
    )


def weights(g: Gen, n):
    k = g.r.random()
    if k < 0.4:
        lo = g.r.uniform(0, 1, n)
        up = lo + g.r.uniform(0, 1 - lo)
    elif k < 0.7:  # extreme magnitudes, all of one scale
        s = g.pick([TINY, 1e-320, 1e-310, 1e-300, 1e-200, 1e100, 1e300, 1e307, 1e308])
        lo = g.r.uniform(0, 1, n) * s
        up = lo + g.r.uniform(0, 1, n) * s
    else:  # mixed scales
        lo = g.r.uniform(0, 1, n) * 10.0 ** g.r.uniform(-320, 300, n)
        up = lo * g.pick([1.0, 2.0, 10.0])
    with np.errstate(all="ignore"):
        up = np.where(np.isfinite(up), up, lo)
    return lo, up


def karnik_mendel_case(g, c):
    n = g.pick([0, 1, 1, 2, 3, 4, 9, 100, 1000])
    lo, up = weights(g, n)
    cons = g.r.uniform(-1, 1, n)
    if g.p(0.3):
        cons = cons * g.pick([1e-300, TINY, 1e10, 1e300, 1e308])
    if g.p(0.15):
        cons = np.sort(cons)
    args = [lo, up, cons]
    for i in range(3):
        if g.p(0.03):
            args[i] = g.real()
        else:
            args[i] = g.layout(args[i])
    c.call("karnik_mendel", it2fpid.karnik_mendel, *args)


def rules_grid(g: Gen):
    if g.p(0.25):
        return None
    sizes = [2, 2, 3, 3, 3, 4, 5, 7, 16] + ([0, 1] if g.p(0.1) else [])
    n2, n1 = g.pick(sizes), g.pick(sizes)
    v = g.r.uniform(-1, 1, (n2, n1))
    if g.p(0.2):
        v = v * g.pick([1e-300, 1e300, 1e308, TINY])
    if g.p(0.05) and v.size:
        v.flat[0] = g.pick(NONFINITE)
    if g.p(0.05):
        return g.real()
    return g.layout(v)


def cores(g: Gen, n):
    if g.p(0.6):
        return None
    k = g.r.random()
    if k < 0.5:
        v = np.sort(g.r.uniform(-1, 1, n))
    elif k < 0.7:
        v = np.linspace(-1, 1, n) * g.pick([1e-300, 1e-10, 1e10, 1e300, 1e308])
    elif k < 0.8:
        v = np.cumsum(np.full(n, g.pick([TINY, 1e-320, 1e-16])))
    else:
        v = g.r.uniform(-1, 1, max(n + int(g.r.integers(-1, 2)), 0))
    return g.layout(v) if g.p(0.9) else g.real()


def size(x):
    try:
        return int(np.size(x))
    except Exception:  # a hostile object (its own exception, too)
        return 1


def alpha_scalar(g: Gen):
    """A scalar FOU parameter: mostly valid, sometimes hostile."""
    if g.p(0.85):
        return float(g.r.uniform(1e-3, 1.0)) if g.p(0.8) else g.pick([1.0, TINY, 1e-75, 1e-150])
    return g.pick([0.0, -0.5, 2.0, math.nan, math.inf, True, 1, "0.5", None, np.float32(0.5)])


def fuzzy_system_case(g, c):
    rules = rules_grid(g)
    n2, n1 = np.shape(rules) if isinstance(rules, np.ndarray) and np.ndim(rules) == 2 else (3, 3)
    a1, a2 = alpha_scalar(g), alpha_scalar(g)
    kw = {}
    for key, n in (("cores1", n1), ("cores2", n2)):
        v = cores(g, n)
        if v is not None:
            kw[key] = v
    holder = {}

    def make(*args, **kwargs):
        holder["s"] = it2fpid.FuzzySystem(*args, **kwargs)
        return holder["s"]

    c.call("S = FuzzySystem", make, rules, a1, a2, **kw)
    for _ in range(int(g.r.integers(1, 4))):
        m = g.pick(["evaluate", "type_reduce", "firing", "props", "pickle"])
        if m in ("evaluate", "type_reduce", "firing"):
            sh = bshapes(g, 2)
            x, y = g.real(sh[0]), g.real(sh[1])
            if m == "firing" and size(x) * size(y) > 20000:
                x = g.number()
            c.call(f"S.{m}", lambda m, *a: getattr(holder["s"], m)(*a), m, x, y)
        elif m == "props":
            c.call(
                "S.props",
                lambda: (
                    holder["s"].rules,
                    holder["s"].cores1,
                    holder["s"].cores2,
                    repr(holder["s"]),
                ),
            )
        else:
            c.call("pickle.loads(pickle.dumps(S))", lambda: pickle.loads(pickle.dumps(holder["s"])))


def gain(g: Gen, typical=1.0):
    k = g.r.random()
    if k < 0.85:
        return float(typical * 10 ** g.r.uniform(-2, 1))
    if k < 0.95:
        return g.pick([0.0, -0.0, 1.0, 1e-300, 1e300, 1e308, TINY, 2**63, True])
    return g.number()


def pid_case(kind):
    def build(g: Gen, c: Case):
        if kind == "FuzzyPID":
            args = [alpha_scalar(g), alpha_scalar(g), gain(g), gain(g, 0.2), gain(g, 8), gain(g)]
            cls = it2fpid.FuzzyPID
        else:
            args = [gain(g), gain(g, 0.1), gain(g, 0.2)]
            cls = it2fpid.PID
        kw = {}
        if g.p(0.4):
            kw["integral_limit"] = g.pick([None, 1.0, 2.0, 0.0, 1e308, 1e-300, -1.0, math.nan])
        if g.p(0.4):
            kw["derivative_filter"] = g.pick([None, 0.01, 0.05, 1e-300, 1e300, 0.0, math.inf])
        if g.p(0.05):
            kw[g.pick(["limit", "alpha", "kp"])] = 1.0
        holder = {}

        def make(*a, **k):
            holder["c"] = cls(*a, **k)

        c.call(f"C = {kind}", make, *args, **kw)
        for _ in range(int(g.r.integers(1, 6))):
            k = g.r.random()
            if k < 0.7:
                e = g.finite(-2, 2) if g.p(0.8) else g.number()
                de = g.finite(-2, 2) if g.p(0.8) else g.number()
                dt = g.pick([0.01, 0.01, 0.001, 1e-300, 1e300, 1.0, 100.0, 0.0, -0.01, math.nan])
                c.call("C.step", lambda *a: holder["c"].step(*a), e, de, dt)
            elif k < 0.8:
                v = g.number() if g.p(0.8) else g.junk()
                c.call("C.integral =", lambda v: setattr(holder["c"], "integral", v), v)
            elif k < 0.9:
                v = g.number() if g.p(0.7) else g.pick([None, "x"])
                c.call("C.rate =", lambda v: setattr(holder["c"], "rate", v), v)
            elif k < 0.95:
                c.call("C.reset", lambda: holder["c"].reset())
            else:
                c.call("pickle", lambda: pickle.loads(pickle.dumps(holder["c"])))

    return build


DEFAULT_PARAMS = it2fpid.Tricopter().params
STATE_KEYS = ["position", "velocity", "rotation", "angular_velocity", "rotor_speeds"]
SIM_KEYS = ["physics_dt", "control_dt", "attitude_dt", "log_dt"]


def vehicle_params(g: Gen, p_hostile=0.3):
    """A parameter dict: a few defaults perturbed, sometimes hostile."""
    d = {}
    for _ in range(int(g.r.integers(0, 4))):
        key = g.pick(list(DEFAULT_PARAMS) + ["motor_time_constant"])
        base = np.asarray(DEFAULT_PARAMS.get(key, 0.02), dtype=float)
        k = g.r.random()
        if k < 1 - p_hostile and key == "rotor_directions":
            v = base * np.where(g.r.random(6) < 0.2, -1, 1)
        elif k < 1 - p_hostile:
            v = base * g.r.uniform(0.5, 2.0, base.shape)
        elif k < 1 - p_hostile / 2:
            v = base * g.pick([0.0, -1.0, 1e-300, 1e-10, 1e10, 1e300, math.nan, math.inf])
        else:
            v = g.pick([g.real(), g.junk(), g.vec(int(base.size) + 1)])
        d[key] = v.tolist() if isinstance(v, np.ndarray) and v.ndim == 0 else v
    if g.p(0.05):
        d[g.pick(["mas", "Mass", "inertia_matrix", ""])] = 1.0
    if g.p(0.02):
        d = {1: 2.0}
    return d


def state_dict(g: Gen, hostile=0.2):
    d = {}
    for key in STATE_KEYS:
        if not g.p(0.4):
            continue
        if key == "rotation":
            if g.p(1 - hostile):
                q = np.linalg.qr(g.r.normal(size=(3, 3)))[0]
                v = q * np.sign(np.linalg.det(q))
            else:
                v = g.pick([np.zeros((3, 3)), np.eye(3) * 2, g.array((3, 3)), g.real()])
        elif key == "rotor_speeds":
            v = g.r.uniform(0, 838, 6) if g.p(1 - hostile) else g.vec(6, 1e3, 1.0)
        else:
            v = g.r.uniform(-5, 5, 3) if g.p(1 - hostile) else g.vec(3, 1e3, 1.0)
        d[key] = v
    if g.p(0.03):
        d["orientation"] = np.eye(3)
    return d


def thrust_to_weight(t):
    """`t.thrust_to_weight`; the documented +inf of a weightless vehicle (gravity 0) as None."""
    r = t.thrust_to_weight
    return None if r == math.inf and t.params["gravity"] == 0.0 else r


def tricopter_case(g, c):
    params = vehicle_params(g)
    holder = {}

    def make(p):
        holder["t"] = it2fpid.Tricopter(**p)

    c.call("T = Tricopter(**p), p =", make, params)
    for _ in range(int(g.r.integers(1, 6))):
        m = g.pick(["step", "step", "allocate", "allocate", "wrench", "reset", "props", "pickle"])
        if m == "step":
            cmd = g.r.uniform(0, 900, 6) if g.p(0.7) else g.vec(6, 1e4, 0.6)
            dt = g.pick([1e-3, 1e-3, 1e-4, 0.01, 0.1, 1.0, 1e-300, 1e3, 0.0, -1e-3, math.nan])
            c.call("T.step", lambda *a: holder["t"].step(*a), cmd, dt)
        elif m == "allocate":
            w = g.r.uniform(-30, 30, 4) * g.pick([1, 1, 10, 1e-300, 1e10, 1e300, 1e308])
            w = w if g.p(0.8) else g.vec(4, 1e3, 0.8)
            c.call("T.allocate", lambda w: holder["t"].allocate(w), w)
        elif m == "wrench":
            s = g.r.uniform(0, 900, 6) if g.p(0.7) else g.vec(6, 1e4, 0.8)
            c.call("T.wrench", lambda s: holder["t"].wrench(s), s)
        elif m == "reset":
            st = state_dict(g)
            c.call("T.reset(**s), s =", lambda s: holder["t"].reset(**s), st)
        elif m == "props":
            c.call(
                "T.props",
                lambda: (
                    holder["t"].state,
                    holder["t"].params,
                    holder["t"].time,
                    holder["t"].hover_rotor_speeds(),
                    holder["t"].allocation_matrix,
                    thrust_to_weight(holder["t"]),
                    it2fpid.Tricopter(**holder["t"].params).params,
                ),
            )
        else:
            c.call("pickle", lambda: pickle.loads(pickle.dumps(holder["t"])).state)


def gains_dict(g: Gen):
    d = {}
    for _ in range(int(g.r.integers(0, 3))):
        key = g.pick(["k_v", "k_r", "k_omega", "max_tilt", "min_vertical_acceleration"])
        k = g.r.random()
        if k < 0.6:
            v = (
                float(10 ** g.r.uniform(-1, 1))
                if key != "max_tilt"
                else float(g.r.uniform(0.1, 1.4))
            )
            if key in ("k_v", "k_r", "k_omega") and g.p(0.5):
                v = (g.r.uniform(0.5, 2, 3) * v).tolist()
        elif k < 0.85:
            v = g.pick([0.0, -1.0, math.nan, math.inf, 1e-300, 1e300, math.pi / 2, 1.6])
        else:
            v = g.pick([g.vec(2), g.junk(), g.array((3, 3))])
        d[key] = v
    if g.p(0.05):
        d["kv"] = 1.0
    return d


def vehicle_arg(g: Gen):
    k = g.r.random()
    if k < 0.5:
        return None
    if k < 0.7:
        try:
            return it2fpid.Tricopter(**vehicle_params(g, 0.0))
        except (TypeError, ValueError):
            return None
    if k < 0.95:
        return vehicle_params(g)
    return g.junk()


def velocity_controller_case(g, c):
    veh, gains = vehicle_arg(g), gains_dict(g)
    holder = {}

    def make(vehicle, kw):
        holder["v"] = it2fpid.VelocityController(vehicle, **kw)

    c.call("V = VelocityController(vehicle, **gains), vehicle, gains =", make, veh, gains)
    for _ in range(int(g.r.integers(1, 4))):
        if g.p(0.85):
            st = state_dict(g) if g.p(0.95) else g.junk()
            dv = g.r.uniform(-3, 3, 3) if g.p(0.8) else g.vec(3, 1e3, 1.0)
            yaw = None if g.p(0.5) else (g.finite(-4, 4) if g.p(0.8) else g.number())
            c.call("V.command", lambda *a: holder["v"].command(*a), st, dv, yaw)
        else:
            c.call("V.props", lambda: (holder["v"].gains, holder["v"].params))


def steps_args(g: Gen):
    n = g.pick([0, 1, 2, 3, 5])
    times = np.sort(g.r.uniform(0, 0.2, n))
    if g.p(0.1):
        times = times[::-1]
    vel = g.r.uniform(-2, 2, (n, 3))
    yaws = None if g.p(0.5) else g.r.uniform(-3, 3, n)
    args = [times, vel, yaws]
    for i in range(3):
        if g.p(0.07):
            args[i] = g.real() if g.p(0.6) else g.junk()
    return args


def waypoint_args(g: Gen):
    pos = g.r.uniform(-3, 3, 3) if g.p(0.85) else g.vec(3, 1e3, 1.0)
    gain_ = None if g.p(0.4) else g.positive(1.0)
    speed = None if g.p(0.4) else g.positive(2.0)
    yaw = None if g.p(0.5) else (g.finite(-4, 4) if g.p(0.8) else g.number())
    return [pos, gain_, speed, yaw]


def velocity_steps_case(g, c):
    c.call(
        "VelocitySteps",
        lambda *a: pickle.loads(pickle.dumps(it2fpid.VelocitySteps(*a))),
        *steps_args(g),
    )


def waypoint_case(g, c):
    c.call(
        "Waypoint", lambda *a: pickle.loads(pickle.dumps(it2fpid.Waypoint(*a))), *waypoint_args(g)
    )


def callable_controller(g: Gen):
    k = g.r.random()
    v = g.r.uniform(-2, 2, 3)
    if k < 0.4:

        def f(t, s):
            return v

        f.desc = f"lambda t, s: np.array({v.tolist()})"
    elif k < 0.55:

        def f(t, s):
            return (v, 0.3)

        f.desc = f"lambda t, s: (np.array({v.tolist()}), 0.3)"
    elif k < 0.7:
        bad = g.pick([[1.0, 2.0], "abc", None, [math.nan, 0, 0], [1e308, 0, 0], (v, "x"), (v,), 7])

        def f(t, s):
            return bad

        f.desc = f"lambda t, s: {describe(bad)}"
        f.finite = finite_input(bad)
    elif k < 0.8:

        def f(t, s):
            raise Planted("controller")

        f.desc = "lambda t, s: raise Planted"
    elif k < 0.9:

        def f(t, s):
            return -np.asarray(s["position"]) + v

        f.desc = f"lambda t, s: -s['position'] + {v.tolist()}"
    else:

        def f(t):
            return v

        f.desc = "lambda t: v  # wrong arity"
    return f


def simulate_case(g, c):
    k = g.r.random()
    if k < 0.35:
        ctl = callable_controller(g)
    elif k < 0.55:
        try:
            ctl = it2fpid.VelocitySteps(*steps_args(g))
        except Exception:
            ctl = [0.0, 0.0, 0.0]
    elif k < 0.75:
        try:
            ctl = it2fpid.Waypoint(*waypoint_args(g))
        except Exception:
            ctl = [0.0, 0.0, 0.0]
    else:
        ctl = g.vec(3, 3.0, 0.3)
    duration = g.pick([0.0, 1e-3, 0.01, 0.05, 0.1, 0.2, 0.2, 0.2, 0.3, 1e-300])
    if g.p(0.1):
        duration = g.pick([-1.0, math.nan, math.inf, 1e8, "1", None])
    kw = {}
    if g.p(0.3):  # consistent multiples of physics_dt
        dt = g.pick([1e-3, 5e-4, 2e-3, 1e-4])
        kw["physics_dt"] = dt
        kw["control_dt"] = dt * g.pick([1, 2, 5, 10, 20])
        kw["attitude_dt"] = dt * g.pick([1, 2])
        kw["log_dt"] = kw["control_dt"] * g.pick([1, 3])
    for key in SIM_KEYS:
        if g.p(0.1):
            kw[key] = g.pick([None, 1e-3, 2e-3, 5e-4, 0.01, 0.0, -1e-3, math.nan, 1e-300, 1e3])
    if g.p(0.3):
        kw["initial_state"] = state_dict(g) if g.p(0.9) else g.junk()
    if g.p(0.3):
        kw["vehicle"] = vehicle_arg(g)
    if g.p(0.2):
        kw["gains"] = (
            gains_dict(g) if g.p(0.8) else g.pick([it2fpid.VelocityController(), g.junk()])
        )
    if g.p(0.03):
        kw["dt"] = 0.01
    c.call("simulate", it2fpid.simulate, ctl, duration, **kw)


def study_kwargs(g: Gen):
    kw = {"n_waypoints": g.pick([1, 1, 1, 2]), "hover_time": g.pick([0.05, 0.05, 0.1])}
    for key in ("kp", "kd", "ka", "kb"):
        if g.p(0.3):
            kw[key] = gain(g, {"kp": 1, "kd": 0.2, "ka": 8, "kb": 1}[key])
    if g.p(0.15):
        kw["reference"] = g.pick(["step", "line", "circle", 3, None])
    if g.p(0.1):
        kw["speed"] = g.positive(1.0)
    if g.p(0.1):
        kw.pop("n_waypoints")
        kw["waypoints"] = g.r.uniform(-2, 2, (g.pick([0, 1, 2]), 3)) if g.p(0.8) else g.real()
    if g.p(0.1):
        kw["n_waypoints"] = g.pick([0, -1, 10**12, 1.5, True, "2", 3])
    if g.p(0.1):
        kw["hover_time"] = g.pick([0.0, -1.0, math.nan, math.inf, 1e6, 1e-300])
    if g.p(0.1):
        kw["integral_limit"] = g.pick([1.0, 0.0, -1.0, math.nan, 1e308])
    if g.p(0.1):
        kw["derivative_filter"] = g.pick([0.01, 0.0, -1.0, math.nan, 1e-300])
    if g.p(0.1):
        kw["physics_dt"] = g.pick([1e-3, 2e-3, 5e-4, 0.0, math.nan, 1e-300, 0.01])
    if g.p(0.1):
        kw["control_dt"] = g.pick([0.01, 0.02, 0.0, math.nan, 0.0015, 1e-300])
    if g.p(0.08):
        kw["controller"] = g.pick(["pid", "fpid", "lqr", None])
        if g.p(0.7):
            kw["pid_gains"] = g.pick(
                [(1.0, 0.1, 0.2), (1.0, 0.1), (math.nan, 0, 0), "x", (0, 0, 0)]
            )
    if g.p(0.1):
        kw["vehicle"] = vehicle_params(g)
    if g.p(0.1):
        kw["velocity_gains"] = gains_dict(g)
    if g.p(0.1):
        kw["preset"] = g.pick(["calibrated", "saturated", "paper", 1, None])
    if g.p(0.15):
        kw["metrics"] = metric_definitions(g)
    if g.p(0.1):
        kw["wind"] = wind_spec(g)
    if g.p(0.1):
        kw["noise"] = noise_spec(g)
    if g.p(0.05):
        kw["seed"] = g.pick([0, 1, 2**64 - 1, -1, 2**64, 1.5])
    if g.p(0.03):
        kw["unknown_option"] = 1
    return kw


def wind_spec(g: Gen):
    if g.p(0.4):
        return g.pick(["calm", "light", "moderate", "severe", "gale", 3, None])
    d: dict = {}
    if g.p(0.5):
        d["mean"] = g.pick([(2.0, 0.0, 0.0), (0.0, 0.0, 0.0), (1e300, 0, 0), (math.nan, 0, 0), 1])
    if g.p(0.5):
        d["turbulence"] = g.pick(
            [
                "light",
                "severe",
                "none",
                {"sigma": (1.0, 1.0, 1.0)},
                {"sigma": (-1.0, 1.0, 1.0)},
                {"length_scales": (1e-300, 1.0, 1.0)},
                {"intensity": "moderate", "sigma": (1e300, 0, 0)},
                {"unknown": 1},
            ]
        )
    if g.p(0.2):
        d["altitude"] = g.pick([1.0, 0.0, -1.0, 1e6, math.nan])
    if g.p(0.2):
        d["airspeed"] = g.pick([5.0, 1e-300, 0.0, math.inf])
    if g.p(0.3):
        d["gusts"] = g.pick(
            [
                [{"amplitude": (3.0, 0, 0), "length": 10.0, "start": 0.01}],
                [{"amplitude": (3.0, 0, 0), "length": 1e-300, "symmetric": True}],
                [{"amplitude": (3.0, 0, 0)}],
                [{"length": 1.0, "amplitude": (1e300, 0, 0)}],
                "gust",
                [1],
            ]
        )
    if g.p(0.05):
        d["strength"] = 1
    return d


def noise_spec(g: Gen):
    if g.p(0.3):
        return g.pick(["consumer", "off", "military", 0, None])
    keys = ["position", "position_bias", "bias_time", "velocity", "attitude", "rate"]
    d: dict = {k: g.pick([0.0, 0.1, 1.0, 1e300, -1.0, math.nan]) for k in keys if g.p(0.3)}
    if g.p(0.2):
        d["gnss_rate"] = g.pick([10.0, 100.0, 1000.0, 3000.0, 0.0, None])
    if g.p(0.2):
        d["delay"] = g.pick([0.0, 0.01, 0.0105, 11.0, -1.0])
    if g.p(0.05):
        d["jitter"] = 1
    return d


def metric_definitions(g):
    """A metrics= argument: a name of the stated list, a dict of definitions, or junk."""
    if g.p(0.3):
        return g.pick(it2fpid.METRIC_CHOICES + ["all/mse", "", 3, None])
    d = {}
    if g.p(0.3):
        d["axes"] = g.pick(["x", "xyz", "yz", "", "w", 1])
    if g.p(0.2):
        d["min_step"] = g.pick([0.0, 2.0, -1.0, math.nan, 1e308])
    if g.p(0.2):
        d["max_step"] = g.pick([5.0, None, math.inf, 0.5, math.nan, -1.0])
    if g.p(0.2):
        d["origin"] = g.pick(["step", "arrival", "start", None])
    if g.p(0.3):
        d["rise"] = g.pick(["10-90", "0-100", (0.2, 0.8), (0.9, 0.1), (0.0, 1.5), "5-95", 1])
    if g.p(0.2):
        d["band"] = g.pick([0.05, 0.02, 0.0, 1.0, 2.0, math.nan, TINY])
    if g.p(0.3):
        d["error"] = g.pick(["mse", "rms", "mae", "max", 0])
    if g.p(0.2):
        d["tail"] = g.pick([2.0, 0.5, 1e6, 0.0, -1.0, TINY])
    if g.p(0.1):
        d["divergence_factor"] = g.pick([2.0, 1.0, 0.5, math.inf])
    if g.p(0.1):
        d["growth_factor"] = g.pick([1.05, 1.0, 0.9, 1e308])
    if g.p(0.05):
        d["unknown_definition"] = 1
    return d


def calibrate_case(g, c):
    """Small budgets only (each flight triple is ~35 ms of work)."""

    def valid_or(good, bad):
        return g.pick(good) if g.p(0.85) else g.pick(bad)

    kw = {"chains": valid_or([1], [2, 0, 65, -1, 1.5, True])}
    kw["budget"] = valid_or([4, 5, 8], [3, 0, -5, 10**30, 2.5, "8"])
    kw["robustness_samples"] = valid_or([0, 1, 2], [-1, 10**30, 1.0])
    kw["seed"] = valid_or([0, 1, 2**64 - 1], [2**64, -1, 0.5])
    if g.p(0.3):
        kw["references"] = g.pick([["step"], ["line"], [], ["spline"], "step"])
    if g.p(0.3):
        kw["metrics"] = g.pick([it2fpid.METRIC_CHOICES[:2], [], ["nope"], "all/mse/10-90/step"])
    for key in ("kp", "kd", "ka", "kb", "speed"):
        if g.p(0.1):
            kw[key] = g.pick([(0.1, 1.0), (1.0, 0.1), (0.0, 1.0), (1e-300, 1e300), 1.0])
    if g.p(0.2):
        kw["settle_penalty"] = g.pick([0.0, -1.0, math.nan, 1e308])
    if g.p(0.3):
        kw["hover_time"] = g.pick([2.0, 3.0, 0.0, 1e6])
    if g.p(0.05):
        kw["controller"] = "pid"  # not a calibrate keyword: a TypeError
    kw["parallel"] = g.pick([False, True])
    c.call("calibrate", it2fpid.calibrate, **kw)


def dryden_case(g, c):
    def valid_or(good, bad):
        return g.pick(good) if g.p(0.85) else g.pick(bad)

    kw = {
        "airspeed": valid_or([1.0, 10.0, TINY, 1e300], [0.0, -1.0, math.nan, math.inf, "5"]),
        "altitude": valid_or([0.0, 1.0, 300.0], [-1.0, 400.0, math.nan, math.inf]),
    }
    if g.p(0.3):
        kw["intensity"] = g.pick(["light", "moderate", "severe", "none", 1, None])
    if g.p(0.3):
        kw["sigma"] = g.pick([(1.0, 1.0, 1.0), (0.0, 0.0, 0.0), (1e300, 1.0, 1.0), (1.0,), "x"])
    if g.p(0.3):
        kw["length_scales"] = g.pick([(1.0, 1.0, 1.0), (TINY, 1.0, 1.0), (1e300,) * 3, (0,) * 3])
    if g.p(0.3):
        kw["seed"] = g.pick([0, 2**64 - 1, -1, 2**64, 1.5, None])
    n = valid_or([0, 1, 100, 5000], [-1, 10**12, 1.5, "3"])
    dt = valid_or([0.01, 1.0, TINY, 1e300], [0.0, -0.01, math.nan])
    c.call("dryden_gusts", it2fpid.dryden_gusts, n, dt, **kw)


def montecarlo_case(g, c):
    kw = study_kwargs(g)
    kw.pop("seed", None)
    wind, noise = kw.pop("wind", None), kw.pop("noise", None)
    controllers = g.pick(
        [
            None,
            ["PS-1", "PID"],
            ["T1"],
            [{"controller": "pid", "pid_gains": (1.0, 0.1, 0.2)}],
            [{"alpha": 0.4, "kp": 0.2}],
            [{"alpha": 0.0}],
            ["PS-9"],
            [],
            "PS-1",
            [{"gain": 1}],
        ]
    )

    def valid_or(good, bad):
        return g.pick(good) if g.p(0.85) else g.pick(bad)

    if g.p(0.5):
        kw.pop("controller", None), kw.pop("pid_gains", None)
    c.call(
        "montecarlo",
        it2fpid.montecarlo,
        controllers if g.p(0.3) else valid_or([None, ["PS-1", "PID"], ["T1"]], [["PS-9"]]),
        valid_or([1, 2], [0, -1, 1.5, 10**20, None]),
        wind=wind,
        noise=noise,
        seed=valid_or([0, 3], [-1, 2**64]),
        parallel=g.pick([True, False]),
        **kw,
    )


def tune_case(g, c):
    def valid_or(good, bad):
        return g.pick(good) if g.p(0.9) else g.pick(bad)

    kw = study_kwargs(g)
    kw.pop("seed", None)
    if g.p(0.8):
        kw.pop("controller", None), kw.pop("pid_gains", None)
    c.call(
        "tune",
        it2fpid.tune,
        valid_or(["PS-1", "T1", "PID", None, {"alpha": 0.5}], ["X", 1, {"alpha": 0}]),
        free_alpha=g.pick([False, True]),
        budget=valid_or([20, 21, 30], [5, 0, -1, 10**9]),
        seed=valid_or([0, 1], [-1, 2**64]),
        overshoot_weight=valid_or([None, 0.0, 2.0], [-1.0, math.nan]),
        chains=valid_or([None, 1, 2], [0, 65]),
        **kw,
    )


def fly_case(g, c):
    c.call("fly", it2fpid.fly, alpha_scalar(g), alpha_scalar(g), **study_kwargs(g))


def reproduce_case(g, c):
    kw = study_kwargs(g)
    if g.p(0.3):
        kw["return_flights"] = g.pick([True, False, 1, "yes"])
    c.call("reproduce", it2fpid.reproduce, **kw)


def sweep_case(g, c):
    kw = study_kwargs(g)
    for key in ("kp", "kd", "ka", "kb"):
        if g.p(0.3):
            kw[key] = [gain(g) for _ in range(g.pick([0, 1, 2]))]
    kw["parallel"] = g.pick([False, False, True])
    c.call("sweep", it2fpid.sweep, **kw)


def threads_case(g, c):
    # a valid count, a call large enough to be split over the threads, then a hostile count
    c.call("set_num_threads", it2fpid.set_num_threads, g.pick([1, 2, 3, 8, np.int64(2)]))
    sh = bshapes(g, 2) if g.p(0.5) else [(g.pick([70_000, 300_001]),), ()]
    c.call("fuzzy_map", it2fpid.fuzzy_map, g.real(sh[0]), g.real(sh[1]), 0.5, g.alpha(()))
    c.call("get_num_threads", it2fpid.get_num_threads)
    bad = [0, -1, 1025, 10**100, 2.0, "2", None, True, np.float64(2), [2], 3, g.real(())]
    c.call("set_num_threads", it2fpid.set_num_threads, g.pick(bad))


# (weight, builder): the element-wise functions get most inputs, as they are the cheapest
TARGETS = {
    "fuzzy_map": (10, plane_case("fuzzy_map")),
    "type_reduce": (6, plane_case("type_reduce")),
    "region": (5, plane_case("region")),
    "gradient": (5, plane_case("gradient")),
    "contours": (5, contours_case),
    "aggressiveness": (4, aggressiveness_case),
    "alpha_product_for_aggressiveness": (4, alpha_product_case),
    "karnik_mendel": (8, karnik_mendel_case),
    "FuzzySystem": (8, fuzzy_system_case),
    "FuzzyPID": (5, pid_case("FuzzyPID")),
    "PID": (3, pid_case("PID")),
    "Tricopter": (7, tricopter_case),
    "VelocityController": (5, velocity_controller_case),
    "VelocitySteps": (2, velocity_steps_case),
    "Waypoint": (2, waypoint_case),
    "simulate": (5, simulate_case),
    "fly": (2, fly_case),
    "reproduce": (1, reproduce_case),
    "sweep": (1, sweep_case),
    "set_num_threads": (2, threads_case),
    "calibrate": (0.3, calibrate_case),
    "dryden_gusts": (2, dryden_case),
    "montecarlo": (0.5, montecarlo_case),
    "tune": (0.3, tune_case),
}


def _abort_case(g, c):  # the harness's own check: an input that kills the worker
    c.call("os.abort", os.abort)


def _hang_case(g, c):  # ... and one that never answers
    c.call("time.sleep", time.sleep, 3600)


class PanicException(BaseException):
    """Stands in for pyo3_runtime.PanicException (classified by name, as that one is)."""


def _panic_case(g, c):  # ... and one that "panics"
    def panic():
        raise PanicException("explicit panic")

    c.call("panic", panic)


SELFTEST = {"_abort": (1, _abort_case), "_hang": (1, _hang_case), "_panic": (1, _panic_case)}
TARGETS.update(SELFTEST)
PUBLIC = [t for t in TARGETS if not t.startswith("_")]


def build_case(seed: int, index: int, targets) -> Case:
    g = Gen(np.random.default_rng((seed, index)))
    names = list(targets)
    w = np.array([TARGETS[n][0] for n in names], dtype=float)
    name = names[int(g.r.choice(len(names), p=w / w.sum()))]
    c = Case(name)
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        TARGETS[name][1](g, c)
    return c


def run_case(c: Case) -> tuple[str, str]:
    """(outcome, detail) of one input."""
    outs = []
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for desc, thunk in c.steps:
            try:
                outs.append(thunk())
            except BaseException as e:  # noqa: BLE001 - classifying is the point
                kind = type(e).__name__
                if kind == "PanicException":
                    return "panic", f"{desc.split('(')[0]}: {e}"
                if isinstance(e, (KeyboardInterrupt, SystemExit)):
                    raise
                if isinstance(e, Planted) or isinstance(e, EXPECTED):
                    return "expected", f"{desc.split('(')[0]}: {kind}: {e}"
                return "unexpected", f"{desc.split('(')[0]}: {kind}: {e}"
    if finite_input(c.args):
        for (desc, _), out in zip(c.steps, outs):
            where = nonfinite_in(out)
            if where and not (c.nan_ok and "nan" in where):
                return "nonfinite", f"{desc.split('(')[0]}: output{where}"
    return "ok", ""


# --- worker and parent -------------------------------------------------------------------------


def worker(seed, start, stop, targets):
    # the answers go to our own copy of stdout; whatever else writes to fd 1 or sys.stdout
    # (an input calling print, say) goes to stderr
    out = os.fdopen(os.dup(1), "w")
    os.dup2(2, 1)
    sys.stdout = sys.stderr
    for i in range(start, stop):
        try:
            c = build_case(seed, i, targets)
        except Exception as e:  # a bug of the generator, not of it2fpid
            out.write(MARK + json.dumps([i, "?", "generator", f"{type(e).__name__}: {e}"]) + "\n")
            out.flush()
            continue
        try:
            outcome, detail = run_case(c)
        except Exception as e:  # the checks of the outputs failed: a bug of this script
            outcome, detail = "generator", f"{type(e).__name__}: {e}"
        out.write(MARK + json.dumps([i, c.target, outcome, detail[:500]]) + "\n")
        out.flush()


MARK = "@@fuzz "  # the worker's answer lines


def signature(target, outcome, detail):
    """Findings that differ only in numbers are one finding."""
    d = re.sub(r"0x[0-9a-f]+", "0x", detail)
    d = re.sub(r"[-+]?(\d+\.?\d*(e[-+]?\d+)?|inf|nan)", "#", d)
    return (target, outcome, d[:160])


def known_reason(target, outcome, detail):
    for t, o, pattern, why in KNOWN:
        if t in (target, "*") and o == outcome and re.search(pattern, detail):
            return why
    return None


def run_stream(seed, start, stop, timeout, targets, results, lock):
    """Run inputs start..stop in worker subprocesses, restarting after an abort or a hang."""
    i = start
    while i < stop:
        cmd = [sys.executable, os.path.abspath(__file__), "--worker", "--seed", str(seed)]
        cmd += ["--start", str(i), "--stop", str(stop), "--targets", ",".join(targets)]
        p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        lines: queue.Queue = queue.Queue()
        errs: list[str] = []

        def pump(stream, sink):
            for line in stream:
                sink(line)
            sink(None)

        threading.Thread(target=pump, args=(p.stdout, lines.put), daemon=True).start()
        threading.Thread(target=pump, args=(p.stderr, errs.append), daemon=True).start()
        while True:
            try:
                line = lines.get(timeout=timeout)
            except queue.Empty:  # input i hangs
                p.kill()
                p.wait()
                with lock:
                    results.append([i, "?", "hang", f"no answer in {timeout} s"])
                i += 1
                break
            if line is None:  # the worker ended: done, or died during input i
                rc = p.wait()
                if i < stop:
                    tail = "".join(e for e in errs if e)[-300:].strip().replace("\n", " | ")
                    with lock:
                        results.append([i, "?", "abort", f"exit status {rc}: {tail}"])
                    i += 1
                break
            if not line.startswith(MARK):
                continue
            rec = json.loads(line[len(MARK) :])
            with lock:
                results.append(rec)
            i = rec[0] + 1


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=20000, help="inputs to try")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--timeout", type=float, default=10.0, help="seconds for one input")
    ap.add_argument("--jobs", type=int, default=1, help="worker streams in parallel")
    ap.add_argument("--json", help="write the counts and findings here")
    ap.add_argument("--show", type=int, default=3, help="reproducers shown per finding")
    ap.add_argument("--targets", default=",".join(PUBLIC), help="comma-separated subset")
    ap.add_argument(
        "--verbose", action="store_true", help="also the commonest expected errors per target"
    )
    ap.add_argument("--replay", help="SEED:INDEX: print and run one input here")
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--start", type=int, default=0, help=argparse.SUPPRESS)
    ap.add_argument("--stop", type=int, default=0, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    targets = [t for t in args.targets.split(",") if t]
    unknown = set(targets) - set(TARGETS)
    if unknown:
        ap.error(f"unknown targets {sorted(unknown)}; known: {', '.join(TARGETS)}")
    if args.worker:
        worker(args.seed, args.start, args.stop, targets)
        return 0
    if args.replay:
        seed, index = (int(x) for x in args.replay.split(":"))
        c = build_case(seed, index, targets)
        print(f"# input {seed}:{index}, target {c.target}\n{c.describe()}")
        print("->", *run_case(c))
        return 0
    t0 = time.perf_counter()
    results: list = []
    lock = threading.Lock()
    bounds = np.linspace(0, args.n, max(1, args.jobs) + 1).astype(int)
    streams = [
        threading.Thread(
            target=run_stream,
            args=(args.seed, int(a), int(b), args.timeout, targets, results, lock),
        )
        for a, b in zip(bounds[:-1], bounds[1:])
    ]
    for s in streams:
        s.start()
    for s in streams:
        s.join()
    elapsed = time.perf_counter() - t0
    counts = Counter()
    per_target = defaultdict(Counter)
    groups: dict = defaultdict(list)
    known = Counter()
    for i, target, outcome, detail in sorted(results, key=lambda r: r[0]):
        if outcome in ("hang", "abort"):  # the worker could not say which input: rebuild it
            c = build_case(args.seed, i, targets)
            target, detail = c.target, f"{detail}: {c.describe()[:300]}"
        why = known_reason(target, outcome, detail) if outcome in FINDINGS else None
        if why:
            known[why] += 1
            outcome_key = "known"
        else:
            outcome_key = outcome
        counts[outcome_key] += 1
        per_target[target][outcome_key] += 1
        if outcome in FINDINGS:
            groups[signature(target, outcome, detail) + (why,)].append((i, detail))
    print(f"it2fpid fuzzing: {len(results)} inputs tried, seed {args.seed}, {elapsed:.1f} s")
    print("  " + ", ".join(f"{k}: {counts[k]}" for k in OUTCOMES + ("known", "generator")))
    for t in TARGETS:
        if t in per_target:
            row = ", ".join(f"{k} {v}" for k, v in sorted(per_target[t].items()))
            print(f"    {t:34s} {row}")
    if args.verbose:
        common = defaultdict(Counter)
        for _, target, outcome, detail in results:
            if outcome == "expected":
                common[target][signature(target, outcome, detail)[2][:110]] += 1
        for t, c in common.items():
            print(f"  expected errors of {t}:")
            for sig, k in c.most_common(6):
                print(f"    {k:6d}  {sig}")
    findings = []
    for (target, outcome, _sig, why), items in sorted(groups.items(), key=lambda kv: -len(kv[1])):
        f = {
            "target": target,
            "outcome": outcome,
            "count": len(items),
            "known": why,
            "detail": items[0][1],
            "replay": [f"{args.seed}:{i}" for i, _ in items[: args.show]],
        }
        findings.append(f)
        tag = f"KNOWN ({why})" if why else "FINDING"
        print(f"{tag}: {outcome} in {target} x{len(items)}: {items[0][1][:300]}")
        print(f"    replay: {' '.join('--replay ' + r for r in f['replay'])}")
    new = sum(counts[k] for k in FINDINGS) + counts["generator"]
    print(
        f"panics: {counts['panic']}, aborts: {counts['abort']}, hangs: {counts['hang']}, "
        f"unexpected exceptions: {counts['unexpected']}, "
        f"non-finite outputs from finite inputs: {counts['nonfinite']} "
        f"(known: {counts['known']})"
    )
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(
                {
                    "inputs": len(results),
                    "seed": args.seed,
                    "seconds": elapsed,
                    "counts": {k: counts[k] for k in OUTCOMES + ("known", "generator")},
                    "per_target": {t: dict(c) for t, c in per_target.items()},
                    "findings": findings,
                },
                fh,
                indent=1,
            )
    return 1 if new else 0


if __name__ == "__main__":
    sys.exit(main())
