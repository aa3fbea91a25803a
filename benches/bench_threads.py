"""The speed targets in one run: the fuzzy map and the exact-KM system on many points, beside
numpy's own memory-bound floor, on 1 and 2 threads and at each CPU dispatch path.

    python benches/bench_threads.py [--n 10000000] [--repeat 15] [--no-paths]

`np.add(s1, s2)` makes the same memory traffic as `fuzzy_map(s1, s2, a1, a2)` (two float64
reads and one fresh float64 output per point), so it is the floor a compute kernel can reach.
Each case runs once per pass, the passes interleaved, and the medians are compared: on a shared,
noisy machine a burst of load then hits every case alike. Targets: one thread at least 60 % of
np.add, two threads at least 1.6x one, the KM system at least 60 M evals/s on one thread. The exit
status is 0 whether or not they are met.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time

import numpy as np

import it2fpid
from it2fpid import _core


def cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def cpu_flags() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("flags"):
                    flags = set(line.split(":", 1)[1].split())
                    return " ".join(f for f in ("avx2", "fma", "avx512f") if f in flags)
    except OSError:
        pass
    return "?"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=10_000_000)
    ap.add_argument("--repeat", type=int, default=15)
    ap.add_argument("--no-paths", action="store_true", help="skip the per-path rows")
    args = ap.parse_args()
    n = args.n
    rng = np.random.default_rng(0)
    s1 = rng.uniform(-1.2, 1.2, n)
    s2 = rng.uniform(-1.2, 1.2, n)
    system = it2fpid.FuzzySystem(None, 0.5, 0.5)
    threads0, paths = it2fpid.get_num_threads(), _core._simd_paths()
    best = paths[-1]

    def at(threads, path, f):
        def run():
            it2fpid.set_num_threads(threads)
            _core._set_simd_path(path)
            return f()

        return run

    fmap = lambda: it2fpid.fuzzy_map(s1, s2, 0.5, 0.5)  # noqa: E731
    km = lambda: system.evaluate(s1, s2)  # noqa: E731
    cases = {
        "np.add(s1, s2) (memory floor)": lambda: np.add(s1, s2),
        "fuzzy_map, 1 thread": at(1, best, fmap),
        "fuzzy_map, 2 threads": at(2, best, fmap),
        "FuzzySystem.evaluate, 1 thread": at(1, best, km),
        "FuzzySystem.evaluate, 2 threads": at(2, best, km),
    }
    if not args.no_paths:
        for p in paths[:-1]:
            cases[f"fuzzy_map, 1 thread, {p} path"] = at(1, p, fmap)
            cases[f"FuzzySystem.evaluate, 1 thread, {p} path"] = at(1, p, km)
    # the same bits everywhere (checked on a prefix, to keep the check cheap)
    m = min(n, 100_000)
    ref = [at(1, "baseline", lambda: it2fpid.fuzzy_map(s1[:m], s2[:m], 0.5, 0.5))()]
    ref.append(at(1, "baseline", lambda: system.evaluate(s1[:m], s2[:m]))())
    for p in paths:
        got = at(2, p, lambda: it2fpid.fuzzy_map(s1[:m], s2[:m], 0.5, 0.5))()
        assert got.tobytes() == ref[0].tobytes(), p
        assert at(2, p, lambda: system.evaluate(s1[:m], s2[:m]))().tobytes() == ref[1].tobytes()

    times: dict[str, list[float]] = {k: [] for k in cases}
    for f in cases.values():
        f()  # warm up (page in, pools started)
    for _ in range(args.repeat):
        for k, f in cases.items():
            t = time.perf_counter()
            f()
            times[k].append(time.perf_counter() - t)
    it2fpid.set_num_threads(threads0)
    _core._set_simd_path(None)

    rate = {k: n / statistics.median(v) for k, v in times.items()}
    floor = rate["np.add(s1, s2) (memory floor)"]
    one = rate["fuzzy_map, 1 thread"]
    print(
        f"n = {n:.0e} float64 points, median of {args.repeat} interleaved passes; "
        f"{os.cpu_count()} CPUs ({cpu_model()}; {cpu_flags()}); paths {paths}, best {best}"
    )
    for k, r in rate.items():
        print(f"{k:48s} {statistics.median(times[k]) * 1e3:8.2f} ms  {r / 1e6:8.1f} M/s")
    checks = [
        ("fuzzy_map 1 thread / np.add", one / floor, 0.60),
        ("fuzzy_map 2 threads / 1 thread", rate["fuzzy_map, 2 threads"] / one, 1.6),
        ("FuzzySystem.evaluate 1 thread [M evals/s]", rate[
            "FuzzySystem.evaluate, 1 thread"] / 1e6, 60.0),
        ("FuzzySystem.evaluate 2 threads / 1 thread", rate["FuzzySystem.evaluate, 2 threads"]
         / rate["FuzzySystem.evaluate, 1 thread"], 1.6),
    ]  # fmt: skip
    for what, value, target in checks:
        verdict = "met" if value >= target else "NOT met"
        print(f"{what:48s} {value:8.2f}   target >= {target:g}: {verdict}")


if __name__ == "__main__":
    main()
