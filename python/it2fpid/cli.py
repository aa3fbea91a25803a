"""The ``it2fpid`` command line.

``it2fpid demo`` prints what the fuzzy core computes for the paper's three FOU settings: the
control surface on a coarse grid, the switching contours, the aggressiveness of eq. (18), and the
check of the closed form against exact Karnik-Mendel on a fine grid.
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from . import _core

# the paper's parameter settings, Section IV-C
SETTINGS = {"PS-1": 0.3, "PS-2": 0.5, "PS-3": 0.9}


def _surface_table(alpha: float, n: int = 9) -> str:
    s = np.linspace(-1.0, 1.0, n)
    s1, s2 = np.meshgrid(s, s)
    phi = _core.fuzzy_map(s1, s2, alpha, alpha)
    reg = _core.region(s1, s2, alpha, alpha)
    head = "s2 \\ s1 " + " ".join(f"{v:>7.2f}" for v in s)
    rows = [head]
    for i in range(n - 1, -1, -1):
        cells = " ".join(f"{phi[i, j]:>6.3f}{'abc'[reg[i, j] - 1]}" for j in range(n))
        rows.append(f"{s[i]:>7.2f} {cells}")
    return "\n".join(rows)


def demo(args: argparse.Namespace) -> int:
    for name, alpha in SETTINGS.items():
        a = alpha * alpha
        print(f"== {name}: alpha1 = alpha2 = {alpha} (alpha1*alpha2 = {a:.2f})")
        print(f"aggressiveness, eq. (18): {float(_core.aggressiveness(alpha, alpha)):.4f}")
        print("phi(s1, s2); letter = region a: Omega1, b: Omega2, c: Omega3 (eq. 13)")
        print(_surface_table(alpha))
        x = np.linspace(-1.0, 1.0, 9)
        w12, w23 = _core.contours(x, alpha, alpha)
        print("contours, eq. (17) corrected:")
        print("  s1      " + " ".join(f"{v:>7.2f}" for v in x))
        print("  omega12 " + " ".join(f"{v:>7.3f}" for v in w12))
        print("  omega23 " + " ".join(f"{v:>7.3f}" for v in w23))
        g = np.linspace(-1.0, 1.0, args.grid)
        s1, s2 = np.meshgrid(g, g)
        system = _core.FuzzySystem(None, alpha, alpha)
        t0 = time.perf_counter()
        km = system.evaluate(s1, s2)
        t1 = time.perf_counter()
        closed = _core.fuzzy_map(s1, s2, alpha, alpha)
        t2 = time.perf_counter()
        err = float(np.max(np.abs(km - closed)))
        print(
            f"closed form vs exact Karnik-Mendel on a {args.grid}x{args.grid} grid: "
            f"max |difference| = {err:.2e} (KM {km.size / (t1 - t0) / 1e6:.0f} M/s, "
            f"closed form {closed.size / (t2 - t1) / 1e6:.0f} M/s)"
        )
        print()
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="it2fpid", description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    p_demo = sub.add_parser("demo", help="tables of the fuzzy map, contours and checks")
    p_demo.add_argument("--grid", type=int, default=1001, help="side of the check grid")
    p_demo.set_defaults(func=demo)
    args = parser.parse_args(argv)
    return int(args.func(args))


if __name__ == "__main__":
    sys.exit(main())
