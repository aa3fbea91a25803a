"""Cost of the case study from Python, with a serial baseline measured in the same run.

    python benches/bench_case_study.py [--repeat 5]

Prints the median compute time of a whole `it2fpid.reproduce(return_flights=True)` (three
flights of the calibrated preset, metrics and time series included) on both cores and on one
(the baseline, same run) with their real-time factors, of the table alone, and of the default
`it2fpid sweep` grid (400 gain sets x 3 flights) on both cores (rayon) and on one, the ratio,
and whether the parallel results equal the serial ones.
"""

from __future__ import annotations

import argparse
import statistics
import time

import it2fpid

SWEEP_GRID = it2fpid.DEFAULT_SWEEP


def median_time(f, repeat):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        out = f()
        times.append(time.perf_counter() - t)
    return statistics.median(times), out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--sweep-repeat", type=int, default=1)
    args = ap.parse_args()
    t_rep, (table, flights) = median_time(
        lambda: it2fpid.reproduce(return_flights=True), args.repeat
    )
    t_one, one = median_time(
        lambda: it2fpid.reproduce(return_flights=True, parallel=False), args.repeat
    )
    t_tab, _ = median_time(it2fpid.reproduce, args.repeat)
    simulated = sum(row["flight_time"] for row in table.values())
    print(
        f"reproduce, 3 flights of {simulated / 3:.1f} s with time series: "
        f"{t_rep * 1e3:8.1f} ms, {simulated / t_rep:7.0f}x real time (both cores)"
    )
    print(
        f"the same on one core (baseline):             {t_one * 1e3:8.1f} ms, "
        f"{simulated / t_one:7.0f}x real time; speed-up {t_one / t_rep:.2f}x, "
        f"identical: {one[0] == table}"
    )
    print(f"the table alone (no time series to numpy):   {t_tab * 1e3:8.1f} ms")
    n = 1
    for v in SWEEP_GRID.values():
        n *= len(v)
    t_par, par = median_time(lambda: it2fpid.sweep(**SWEEP_GRID), args.sweep_repeat)
    t_ser, ser = median_time(lambda: it2fpid.sweep(parallel=False, **SWEEP_GRID), args.sweep_repeat)
    print(f"sweep {n} gain sets, rayon:    {t_par:8.2f} s")
    print(f"sweep {n} gain sets, serial:   {t_ser:8.2f} s  (baseline)")
    print(f"parallel speed-up:            {t_ser / t_par:8.2f}x; rows identical: {par == ser}")


if __name__ == "__main__":
    main()
