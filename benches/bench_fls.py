"""Per-point cost of IT2 TSK systems in it2fpid.fls, against baselines measured in the same run.

    python benches/bench_fls.py [--n 200000] [--repeat 9] [--pyit2fls-points 2000] [--number 20000]

Two systems, each built in fls and (when it is installed: the ``peers``, ``bench`` or ``test``
extra; MIT licence) in PyIT2FLS 0.9:

* ``table1``: the seed paper's DI-IT2 system, two inputs, three triangular IT2 sets each (N, Z,
  P on [-1, 1], lower = 0.5 x upper), the nine rules of Table I (singleton consequents),
  product t-norm;
* ``gauss3x3``: a general 3x3 TSK, Gaussian sets of uncertain sigma (0.3 to 0.5) at -1, 0, 1,
  nine first-order consequents, product t-norm.

Timed in turns (each figure timed once, then the next, ``--repeat`` times over, so that a change
of load hits all alike), the median, one call over all the points (one thread; then the exact
reducer again over every thread of the machine, the points split into spans):

* ``it2fpid.fls.TSK.evaluate`` with the ``exact``, ``km`` and ``eiasc`` reducers;
* for ``table1``, ``it2fpid.FuzzySystem.evaluate`` (the fuzzy core's specialised system, same
  values) and a pure-numpy evaluation written here (memberships, firing, every switch point,
  vectorised over the points), the baseline of the "x numpy" column;
* PyIT2FLS's ``IT2TSK.evaluate`` (EIASC in pure Python, its C extension ``typereduction`` not
  used), one point per call as its API takes them, on ``--pyit2fls-points`` points: the
  "x PyIT2FLS" column, target >= 1000x per point.

Then the cost of one call on one point, ``tsk.evaluate(x)`` with ``x`` of shape (2,), against
``np.add(0.1, 0.2)`` in the same run (``timeit``, median of ``--repeat`` timings of
``--number`` calls; target under 2 us), with the binding's own call
(``tsk._inner.evaluate_one``) to show the share of the Python wrapper.

Every evaluation is checked against the exact one first, and PyIT2FLS's against ours (1e-5:
its EIASC stops at ``math.isclose``'s relative 1e-9 of a consequent, its sets are checked to
the same). It never fails on timings: it prints each target met or missed.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
import timeit

# numpy's OpenBLAS threads spin for a while after each matrix product (the numpy baseline
# makes some), taking a core from whatever is timed next on a small machine; PyIT2FLS and
# it2fpid alike run faster without them. Set before numpy loads; an explicit setting wins.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

import it2fpid  # noqa: E402
from it2fpid import fls  # noqa: E402

CORES = (-1.0, 0.0, 1.0)
ALPHA = 0.5
# Table I: row sigma2, column sigma1, consequent clamp(i1 + i2) of N/Z/P = -1/0/1
TABLE1 = [[-1.0, -1.0, 0.0], [-1.0, 0.0, 1.0], [0.0, 1.0, 1.0]]


def fls_system(reducer: str) -> fls.TSK:
    sets = {name: fls.tri(c - 1, c, c + 1, alpha=ALPHA) for name, c in zip("NZP", CORES)}
    rules = [
        f"if e is {a} and de is {b} then u = {TABLE1[j][i]}"
        for j, b in enumerate("NZP")
        for i, a in enumerate("NZP")
    ]
    return fls.TSK({"e": sets, "de": sets}, rules, reducer=reducer)


def numpy_tsk(e: np.ndarray, de: np.ndarray) -> np.ndarray:
    """The same system in numpy: every switch point of the exact interval, all points at once."""
    cores = np.array(CORES)
    mu1 = np.clip(1 - np.abs(e[:, None] - cores[None, :]), 0, None)  # (n, 3) upper
    mu2 = np.clip(1 - np.abs(de[:, None] - cores[None, :]), 0, None)
    upper = (mu2[:, :, None] * mu1[:, None, :]).reshape(len(e), 9)  # rows sigma2, cols sigma1
    lower = (ALPHA * mu2[:, :, None] * (ALPHA * mu1[:, None, :])).reshape(len(e), 9)
    c = np.array(TABLE1).ravel()
    order = np.argsort(c, kind="stable")
    c, f, F = c[order], lower[:, order], upper[:, order]
    # switch point k: the first k rules at F (y_l) or at f (y_r)
    tri = np.tril(np.ones((10, 9)), -1)  # row k: ones on the first k columns
    wl = tri[None] * F[:, None, :] + (1 - tri[None]) * f[:, None, :]
    wr = tri[None] * f[:, None, :] + (1 - tri[None]) * F[:, None, :]
    with np.errstate(invalid="ignore", divide="ignore"):
        yl = np.nanmin((wl @ c) / wl.sum(-1), axis=1)
        yr = np.nanmax((wr @ c) / wr.sum(-1), axis=1)
    return 0.5 * (yl + yr)


def pyit2fls_system():
    import pyit2fls as p

    domain = np.linspace(-1, 1, 3)  # pyit2fls's sets need a domain; evaluation uses the MFs
    sets = {
        name: p.IT2FS(domain, p.tri_mf, [c - 1, c, c + 1, 1.0], p.tri_mf, [c - 1, c, c + 1, ALPHA])
        for name, c in zip("NZP", CORES)
    }
    return _pyit2fls_tsk(p, sets, [(TABLE1[j][i], 0.0, 0.0) for j in range(3) for i in range(3)])


GAUSS_CORES = (-1.0, 0.0, 1.0)
GAUSS_SIGMA = (0.3, 0.5)
# consequent i (row de, column e): c0 + c1 e + c2 de
GAUSS_CONS = [(0.1 * (i - 4), 0.5 + 0.1 * (i % 3), -0.2 + 0.05 * (i // 3)) for i in range(9)]


def fls_gauss(reducer: str) -> fls.TSK:
    sets = {n: fls.gauss(c, GAUSS_SIGMA) for n, c in zip("NZP", GAUSS_CORES)}
    rules = []
    for j, b in enumerate("NZP"):
        for i, a in enumerate("NZP"):
            k0, k1, k2 = GAUSS_CONS[3 * j + i]
            s1, s2 = ("-" if k < 0 else "+" for k in (k1, k2))
            lin = f"{k0!r} {s1} {abs(k1)!r} e {s2} {abs(k2)!r} de"
            rules.append(f"if e is {a} and de is {b} then u = {lin}")
    return fls.TSK({"e": sets, "de": sets}, rules, reducer=reducer)


def pyit2fls_gauss():
    import pyit2fls as p

    domain = np.linspace(-1, 1, 3)
    mid, spread = sum(GAUSS_SIGMA) / 2, GAUSS_SIGMA[1] - GAUSS_SIGMA[0]
    sets = {
        n: p.IT2FS_Gaussian_UncertStd(domain, [c, mid, spread, 1.0])
        for n, c in zip("NZP", GAUSS_CORES)
    }
    return _pyit2fls_tsk(p, sets, GAUSS_CONS)


def _pyit2fls_tsk(p, sets: dict, consequents: list) -> object:
    """A PyIT2FLS TSK of e and de over the sets N, Z, P: rule 3 j + i (e the i-th set, de the
    j-th) gives u = c0 + c1 e + c2 de of ``consequents[3 j + i]``; EIASC, pure Python."""
    sys = p.IT2TSK(p.product_t_norm, p.max_s_norm)
    sys.algorithm = p.EIASC_algorithm  # the pure-Python one, never typereduction's
    sys.add_input_variable("e")
    sys.add_input_variable("de")
    sys.add_output_variable("u")
    for j, b in enumerate("NZP"):
        for i, a in enumerate("NZP"):
            k0, k1, k2 = consequents[3 * j + i]
            sys.add_rule(
                [("e", sets[a]), ("de", sets[b])], [("u", {"const": k0, "e": k1, "de": k2})]
            )
    return sys


def in_turns(fns, repeat: int) -> list[float]:
    """Median seconds of each call, the calls timed in turns ``repeat`` times over."""
    for f in fns:
        f()  # warm up
    times = [[] for _ in fns]
    for _ in range(repeat):
        for f, ts in zip(fns, times):
            t = time.perf_counter()
            f()
            ts.append(time.perf_counter() - t)
    return [statistics.median(ts) for ts in times]


def per_call(stmts, names, repeat, number):
    """Median seconds per call of each statement, the timings taking the statements in turn."""
    timers = [timeit.Timer(s, globals=names) for s in stmts]
    for t in timers:
        t.timeit(max(1, number // 10))
    times = [[] for _ in timers]
    for _ in range(repeat):
        for t, ts in zip(timers, times):
            ts.append(t.timeit(number) / number)
    return [statistics.median(ts) for ts in times]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=200_000)
    ap.add_argument("--repeat", type=int, default=9)
    ap.add_argument("--pyit2fls-points", type=int, default=2000)
    ap.add_argument("--number", type=int, default=20_000, help="calls per one-point timing")
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    e, de = rng.uniform(-1, 1, (2, args.n))
    X = np.stack([e, de], axis=1)
    threads = it2fpid.get_num_threads()
    it2fpid.set_num_threads(1)
    try:
        import pyit2fls  # noqa: F401

        have_peer = True
    except ImportError:
        have_peer = False
    m = min(args.pyit2fls_points, args.n)
    for label, build, peer in (
        ("table1", fls_system, pyit2fls_system),
        ("gauss3x3", fls_gauss, pyit2fls_gauss),
    ):
        systems = {r: build(r) for r in ("exact", "km", "eiasc")}
        exact = systems["exact"].evaluate(X)
        for r, s in systems.items():
            assert np.max(np.abs(s.evaluate(X) - exact)) <= 1e-12, r
        # (name, call, points per call): timed in turns, each once and then the next, so that
        # a change of machine load hits every figure alike
        timed = [
            (f"it2fpid.fls.TSK ({r})", lambda s=s: s.evaluate(X), args.n)
            for r, s in systems.items()
        ]
        if label == "table1":
            core = it2fpid.FuzzySystem(None, ALPHA, ALPHA)
            assert np.array_equal(exact, core.evaluate(e, de))
            assert np.max(np.abs(numpy_tsk(e, de) - exact)) <= 1e-12
            timed.append(
                ("it2fpid.FuzzySystem (Table I core)", lambda c=core: c.evaluate(e, de), args.n)
            )
            timed.append(("numpy, every switch point", lambda: numpy_tsk(e, de), args.n))
        peer_name = "PyIT2FLS IT2TSK.evaluate (EIASC, per point)"
        if have_peer:
            p_sys = peer()
            pts = [{"e": float(a), "de": float(b)} for a, b in zip(e[:m], de[:m])]
            ref = np.array([p_sys.evaluate(p)["u"] for p in pts])
            # its EIASC stops at math.isclose's relative 1e-9 of a consequent
            assert np.max(np.abs(ref - exact[:m])) <= 1e-5
            timed.append(
                (peer_name, lambda p_sys=p_sys, pts=pts: [p_sys.evaluate(p) for p in pts], m)
            )
        per_point = dict(zip((t[0] for t in timed), in_turns([t[1] for t in timed], args.repeat)))
        per_point = {name: per_point[name] / n for name, _, n in timed}
        base = per_point.get("numpy, every switch point")
        peer_t = per_point.get(peer_name)
        print(f"\n{label}: n = {args.n} points, median of {args.repeat} runs, one thread")
        for name, t in per_point.items():
            line = f"{name:46s} {t * 1e9:12.1f} ns/point"
            if base is not None:
                line += f"   {base / t:7.2f}x numpy"
            if peer_t is not None and name.startswith("it2fpid.fls"):
                ratio = peer_t / t
                verdict = "met" if ratio >= 1000 else "MISSED"
                line += f"   {ratio:8.0f}x PyIT2FLS (target >= 1000x: {verdict})"
            print(line)
        if threads > 1:
            # the same call over the threads of the machine (the points split into spans)
            it2fpid.set_num_threads(threads)
            s = systems["exact"]
            t = in_turns([lambda s=s: s.evaluate(X)], args.repeat)[0] / args.n
            it2fpid.set_num_threads(1)
            line = f"{f'it2fpid.fls.TSK (exact, {threads} threads)':46s} {t * 1e9:12.1f} ns/point"
            if peer_t is not None:
                ratio = peer_t / t
                verdict = "met" if ratio >= 1000 else "MISSED"
                line += f"   {ratio:8.0f}x PyIT2FLS (target >= 1000x: {verdict})"
            print(line)
    if not have_peer:
        print("PyIT2FLS not installed: pip install -e '.[peers]' to compare")
    tsk = fls_system("exact")
    x = np.array([0.3, -0.2])
    names = {"add": np.add, "tsk": tsk, "x": x, "inner": tsk._inner}
    stmts = ["add(0.1, 0.2)", "tsk.evaluate(x)", "inner.evaluate_one(x, None, 0.5, 0.5)"]
    t_add, t_eval, t_inner = per_call(stmts, names, args.repeat, args.number)
    it2fpid.set_num_threads(threads)
    print(f"\none point, median of {args.repeat} timings of {args.number} calls (table1, exact)")
    print(f"{'np.add(0.1, 0.2)':46s} {t_add * 1e6:8.3f} us   (baseline)")
    verdict = "met" if t_eval < 2e-6 else "MISSED"
    print(
        f"{'tsk.evaluate(x), x of shape (2,)':46s} {t_eval * 1e6:8.3f} us   "
        f"{t_eval / t_add:5.1f}x np.add  (target < 2 us: {verdict})"
    )
    print(
        f"{'the binding alone, tsk._inner.evaluate_one':46s} {t_inner * 1e6:8.3f} us   "
        f"{t_inner / t_add:5.1f}x np.add"
    )


if __name__ == "__main__":
    main()
