"""Python-side throughput of the fuzzy map, against a vectorised numpy baseline, same run.

    python benches/bench_fuzzy_map.py [--n 1000000] [--repeat 15]

Prints median evaluations per second of `it2fpid.fuzzy_map` (Table I closed form),
`it2fpid.FuzzySystem.evaluate` (general rule grid, exact Karnik-Mendel) and a numpy
implementation of the same closed form, with the ratios. One thread (`set_num_threads(1)`; for
two threads and the memory floor see benches/bench_threads.py). The numpy baseline lives here
only as a yardstick; it also checks that both agree.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import it2fpid


def numpy_closed_form(s1, s2, a):
    """The Table I closed form (see rust/fuzzy/closed_form.rs), vectorised with numpy."""
    x, y = np.clip(s1, -1, 1), np.clip(s2, -1, 1)
    n1, p1 = np.maximum(-x, 0), np.maximum(x, 0)
    n2, p2 = np.maximum(-y, 0), np.maximum(y, 0)
    z1, z2 = 1 - n1 - p1, 1 - n2 - p2
    un = n1 * (n2 + z2) + z1 * n2
    uz = z1 * z2 + n1 * p2 + p1 * n2
    up = p1 * (p2 + z2) + z1 * p2
    nl = a * up - un
    dl = un + a * up + np.where(nl < 0, a, 1.0) * uz
    nr = up - a * un
    dr = a * un + up + np.where(nr < 0, 1.0, a) * uz
    return 0.5 * (nl / dl + nr / dr)


def median_rate(f, n, repeat):
    f()  # warm up
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    return n / statistics.median(times)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=1_000_000)
    ap.add_argument("--repeat", type=int, default=15)
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    s1 = rng.uniform(-1.2, 1.2, args.n)
    s2 = rng.uniform(-1.2, 1.2, args.n)
    alpha = 0.5
    threads = it2fpid.get_num_threads()
    it2fpid.set_num_threads(1)
    system = it2fpid.FuzzySystem(None, alpha, alpha)
    ours = it2fpid.fuzzy_map(s1, s2, alpha, alpha)
    assert np.max(np.abs(ours - numpy_closed_form(s1, s2, alpha * alpha))) <= 1e-12
    assert np.max(np.abs(ours - system.evaluate(s1, s2))) <= 1e-12
    rates = {
        "it2fpid.fuzzy_map (closed form)": median_rate(
            lambda: it2fpid.fuzzy_map(s1, s2, alpha, alpha), args.n, args.repeat
        ),
        "it2fpid.FuzzySystem.evaluate (exact KM)": median_rate(
            lambda: system.evaluate(s1, s2), args.n, args.repeat
        ),
        "numpy closed form (baseline)": median_rate(
            lambda: numpy_closed_form(s1, s2, alpha * alpha), args.n, args.repeat
        ),
    }
    it2fpid.set_num_threads(threads)
    base = rates["numpy closed form (baseline)"]
    print(f"n = {args.n} float64 points, median of {args.repeat} runs, one thread")
    for name, r in rates.items():
        print(f"{name:42s} {r / 1e6:9.1f} M evals/s   {r / base:6.2f}x numpy")


if __name__ == "__main__":
    main()
