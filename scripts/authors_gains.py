"""Fly the gain sets of the authors' ROS node under their law and under the paper's.

The sets: the node's constructor defaults, the defaults of its dynamic_reconfigure file
(``cfg/setDIT2FLC.cfg``) and the two sets of ``launch/di_it2_flc_fm.launch`` ("FAST",
"SLOW"), each flown with PS-1..3 through the eq. (22) waypoints with a step reference (the
node's own course: a waypoint published as the desired pose, zero desired velocity). A flight
*reaches* a waypoint when, over the last 2 s of its hover, the mean error is within the 5 %
band of the step and the half peak-to-peak within it too (a cell reads "reached / steps").
"max v*" is the largest commanded speed component [m/s]: above ``ka + kb |int phi|`` it
shows where phi left [-1, 1] (the pole of the node's ``phi2``). Prints a markdown table
(``docs/case_study.md``)::

    python scripts/authors_gains.py
"""

from __future__ import annotations

import numpy as np

import it2fpid

SETS = {
    "constructor": {"kp": 1.0, "kd": 0.004, "ka": 0.077, "kb": 7.336},
    "cfg defaults": {"kp": 0.5, "kd": 0.1, "ka": 3.0, "kb": 0.0},
    "launch FAST": {"kp": 1.2, "kd": 0.4, "ka": 1.5, "kb": 0.0},
    "launch SLOW": {"kp": 0.3, "kd": 0.001, "ka": 2.0, "kb": 1.0},
}
ALPHAS = (0.3, 0.5, 0.9)
BAND = 0.05


def reached(metrics: dict) -> int:
    """How many of the course's steps end inside the 5 % band (mean and residual)."""
    n = 0
    for s in metrics["steps"]:
        tol = BAND * abs(s["delta"])
        if abs(s["offset"]) <= tol and s["residual"] <= tol:
            n += 1
    return n


def flight(gains: dict, alpha: float, law: str) -> dict:
    f = it2fpid.fly(alpha, alpha, law=law, reference="step", metrics="all/rms/10-90/step", **gains)
    m = f["metrics"]
    return {
        "stable": m["stable"],
        "max_error": m["max_error"],
        "reached": reached(m),
        "steps": len(m["steps"]),
        "rise": m["rise_time"],
        "overshoot": m["overshoot"],
        "instability": m["instability"],
        "max_command": float(np.abs(np.asarray(f["desired_velocity"])).max()),
    }


def cell(r: dict) -> str:
    if not r["stable"]:
        return f"unstable (max err {r['max_error']:.3g} m)"
    rise = "never" if r["rise"] is None else f"{r['rise']:.2f} s"
    return (
        f"{r['reached']}/{r['steps']}, rise {rise}, os {r['overshoot']:.3f} m, "
        f"max v* {r['max_command']:.3g}"
    )


def main() -> None:
    print("rise: mean 10-90 % rise time of the five steps; os: mean overshoot [m]")
    print()
    print("| gains | law | PS-1 | PS-2 | PS-3 |")
    print("|---|---|---|---|---|")
    for name, g in SETS.items():
        for law in ("authors", "paper"):
            row = [cell(flight(g, a, law)) for a in ALPHAS]
            print(f"| {name} | {law} | " + " | ".join(row) + " |")


if __name__ == "__main__":
    main()
