"""Distributed studies on a real Dask LocalCluster, against the local (rayon) run measured in
the same invocation, with the projection of larger studies.

    python benches/bench_distributed.py [--repeat 3] [--flights 400]

1. The default `it2fpid sweep` grid (400 gain sets x 3 flights): on this machine's cores with
   rayon, and on a LocalCluster of two single-threaded worker processes (default chunks);
   the distributed overhead = cluster time / rayon time - 1 (target: <= 15 %), and
   whether the results are identical.
2. A Monte Carlo of `--flights` 60 s flights under light wind and consumer noise: locally, on
   one worker and on two; flights per second, the per-worker rate and the projection of 1e5
   and 1e6 flights on N workers (time = flights / (N x per-worker rate), the rate measured
   here; the per-chunk overhead measured here is included in that rate).
Needs the `distributed` extra. Medians of `--repeat` runs; the cluster is started before the
clock.
"""

from __future__ import annotations

import argparse
import statistics
import time

import it2fpid


def median_time(f, repeat):
    times, out = [], None
    for _ in range(repeat):
        t = time.perf_counter()
        out = f()
        times.append(time.perf_counter() - t)
    return statistics.median(times), out


def main():
    from distributed import Client, LocalCluster

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--flights", type=int, default=400)
    ap.add_argument("--sweep", action=argparse.BooleanOptionalAction, default=True)
    args = ap.parse_args()
    mc = dict(wind="light", noise="consumer", reference="step")  # 60 s flights
    n = args.flights
    clusters = {}
    for workers in (1, 2):
        cluster = LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=":0"
        )
        clusters[workers] = (cluster, Client(cluster))
    try:
        if args.sweep:
            t_local, local = median_time(
                lambda: it2fpid.sweep(**it2fpid.DEFAULT_SWEEP), args.repeat
            )
            client = clusters[2][1]
            t_dask, dist = median_time(
                lambda: it2fpid.sweep(executor=client, **it2fpid.DEFAULT_SWEEP), args.repeat
            )
            print(
                f"default sweep (400 gain sets x 3 flights): rayon {t_local:.2f} s, "
                f"LocalCluster 2 workers {t_dask:.2f} s: overhead {t_dask / t_local - 1:+.1%} "
                f"(target <= +15 %); identical: {dist == local}"
            )
        t_local, local = median_time(lambda: it2fpid.montecarlo(["PS-2"], n, **mc), args.repeat)
        print(f"Monte Carlo, {n} flights of 60 s: rayon {t_local:.2f} s ({n / t_local:.1f}/s)")
        rates = {}
        for workers, (_, client) in clusters.items():
            t, out = median_time(
                lambda c=client: it2fpid.montecarlo(["PS-2"], n, executor=c, **mc), args.repeat
            )
            rates[workers] = n / t
            print(
                f"  LocalCluster {workers} worker(s): {t:.2f} s ({n / t:.1f} flights/s, "
                f"{n / t / workers:.1f} per worker); identical: {out == local}"
            )
        per_worker = rates[2] / 2
        print(f"scaling 1 -> 2 workers: {rates[2] / rates[1]:.2f}x")
        for total in (1e5, 1e6):
            est = ", ".join(
                f"{w} workers {total / (w * per_worker) / 60:.1f} min" for w in (2, 16, 64, 256)
            )
            print(f"projected {total:.0e} flights at {per_worker:.1f} flights/s/worker: {est}")
    finally:
        for cluster, client in clusters.values():
            client.close()
            cluster.close()


if __name__ == "__main__":
    main()
