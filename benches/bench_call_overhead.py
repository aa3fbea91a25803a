"""Per-call overhead of the binding on tiny inputs, against numpy's own ufunc call, same run.

    python benches/bench_call_overhead.py [--repeat 31] [--number 20000]

Prints the median (over --repeat timings of --number calls each) time per call of `np.add` and
of `it2fpid.fuzzy_map` / `it2fpid.type_reduce` on Python floats and on a 10-element float64
array, with each figure's ratio to the numpy call of the same size and its target
(scalar <= 1.0x `np.add(0.1, 0.2)`, 10 elements <= 1.5x `np.add(a, a)`).
It never fails on timings (machines are noisy): it prints, and marks each target met or missed.
"""

from __future__ import annotations

import argparse
import statistics
import timeit

import numpy as np

import it2fpid


def per_call(stmts, names, repeat, number):
    """Median seconds per call of each statement in `stmts` (run as is, no lambda in between,
    with `names` as globals) over `repeat` timings of `number` calls. The timings take the
    statements in turn, so that a change of machine load hits every figure alike."""
    timers = [timeit.Timer(s, globals=names) for s in stmts]
    for t in timers:
        t.timeit(max(1, number // 10))  # warm up
    times = [[] for _ in timers]
    for _ in range(repeat):
        for t, ts in zip(timers, times):
            ts.append(t.timeit(number) / number)
    return [statistics.median(ts) for ts in times]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=31, help="timings; the median is reported")
    ap.add_argument("--number", type=int, default=20_000, help="calls per timing")
    args = ap.parse_args()
    a = np.linspace(-1.0, 1.0, 10)
    names = {
        "a": a,
        "add": np.add,
        "fuzzy_map": it2fpid.fuzzy_map,
        "type_reduce": it2fpid.type_reduce,
    }
    # (statement, size class, target ratio to that class's baseline; None: it is the baseline)
    cases = [
        ("add(0.1, 0.2)", "scalar", None),
        ("fuzzy_map(0.1, 0.05, 0.5, 0.5)", "scalar", 1.0),
        ("type_reduce(0.1, 0.05, 0.5, 0.5)", "scalar", 1.0),
        ("add(a, a)", "array", None),
        ("fuzzy_map(a, a, 0.5, 0.5)", "array", 1.5),
        ("type_reduce(a, a, 0.5, 0.5)", "array", 1.5),
    ]
    print(f"median of {args.repeat} timings of {args.number} calls each; a = 10 x float64")
    per = per_call([c[0] for c in cases], names, args.repeat, args.number)
    base = {kind: t for (_, kind, target), t in zip(cases, per) if target is None}
    for (stmt, kind, target), t in zip(cases, per):
        label = stmt.replace("add(", "np.add(")
        if target is None:
            print(f"{label:34s} {t * 1e6:8.3f} us   (baseline)")
            continue
        ratio = t / base[kind]
        verdict = f"target <= {target}: " + ("met" if ratio <= target else "MISSED")
        print(f"{label:34s} {t * 1e6:8.3f} us   {ratio:5.2f}x numpy  ({verdict})")


if __name__ == "__main__":
    main()
