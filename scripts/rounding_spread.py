"""How far each column of the default reproduction moves when ``ka`` moves by a few ulps.

Each setting is flown 64 times with ``ka * (1 + k eps)``, ``k = 0..63`` (``eps`` the machine
epsilon: at most 1.4e-14 relative, far below any tolerance of a gain), under a preset (default
the default, ``normalised``). Prints, per setting, the range of the error, the overshoot and
the rise time, and how many of the 64 draws keep each of the paper's seven claims when PS-1 is
the perturbed one and PS-2, PS-3 are the reproduction's (``docs/case_study.md``)::

    python scripts/rounding_spread.py [preset]
"""

from __future__ import annotations

import sys

import it2fpid

N = 64
EPS = sys.float_info.epsilon
INF = float("inf")


def draws(alpha: float, ka: float, preset: str) -> list[dict]:
    return [
        it2fpid.fly(alpha, alpha, preset=preset, ka=ka * (1 + k * EPS))["metrics"] for k in range(N)
    ]


def settle(m: dict) -> float:
    return INF if m["settling_time"] is None else m["settling_time"]


def claims(p1: dict, p2: dict, p3: dict) -> list[bool]:
    """The seven claims of ``it2fpid.CLAIMS``, in order."""
    return [
        p1["rise_time"] < min(p2["rise_time"], p3["rise_time"]),
        p1["overshoot"] > max(p2["overshoot"], p3["overshoot"]),
        settle(p1) >= max(settle(p2), settle(p3)),
        p3["rise_time"] > max(p1["rise_time"], p2["rise_time"]),
        p3["overshoot"] < min(p1["overshoot"], p2["overshoot"]),
        p2["error"] < min(p1["error"], p3["error"]),
        settle(p2) < min(settle(p1), settle(p3)),
    ]


def main() -> None:
    preset = sys.argv[1] if len(sys.argv) > 1 else next(iter(it2fpid.PRESETS))
    columns = it2fpid.reproduce(preset=preset)
    print(f"preset {preset}: {N} draws of ka * (1 + k eps), k = 0..{N - 1}")
    print("| setting | error [m] | overshoot [m] | rise time [s] |")
    print("|---|---|---|---|")
    flown = {}
    for name, (alpha, _) in it2fpid.PAPER_SETTINGS.items():
        flown[name] = ms = draws(alpha, columns[name]["ka"], preset)
        cells = []
        for q in ("error", "overshoot", "rise_time"):
            v = [m[q] for m in ms if m[q] is not None]
            cells.append(f"{min(v):.4g} .. {max(v):.4g}")
        print(f"| {name} | " + " | ".join(cells) + " |")
    p2, p3 = columns["PS-2"], columns["PS-3"]
    held = [0] * len(it2fpid.CLAIMS)
    for p1 in flown["PS-1"]:
        for i, ok in enumerate(claims(p1, p2, p3)):
            held[i] += ok
    print()
    for claim, n in zip(it2fpid.CLAIMS, held):
        print(f"{n}/{N}  {claim}")


if __name__ == "__main__":
    main()
