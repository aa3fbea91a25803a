"""The exploratory robustness study (``it2fpid explore``; the decisive one is
:mod:`it2fpid.decisive`, ``it2fpid robustness``): the paper's future work, "compare the
performances of DI-IT2-FPID with other controllers in a variety of input noise and wind
conditions", with every controller tuned alike.

1. Tune PS-1, PS-2, PS-3 (the DI-IT2-FPID at alpha 0.3, 0.5, 0.9), the type-1 FPID (alpha 1)
   and the PID on the calm, noiseless course with :func:`it2fpid.tune` (the same cost, search,
   budget and seed for each).
2. Fly the five through paired Monte Carlo runs (:func:`it2fpid.montecarlo`) along three
   axes: the wind levels of ``WIND_LEVELS`` (mean wind and Dryden turbulence of MIL-F-8785C)
   with exact sensors; in calm air, the consumer sensor noise scaled by ``NOISE_SCALES``
   ("noise": GNSS white noise and its slowly drifting bias, velocity, attitude and gyro noise);
   and the same without the GNSS bias ("jitter"). The bias is a navigation error every
   controller follows alike (the truth ends about -bias from the waypoint), so "jitter" is what
   measures a controller's own sensitivity to noise.

Only composition lives here: the flights, the tuning, the statistics are the Rust core's.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Callable, Sequence
from typing import Any

from . import _core

__all__ = ["NOISE_SCALES", "WIND_LEVELS", "rows", "run", "table"]

WIND_LEVELS: tuple[str, ...] = tuple(_core.WIND_LEVELS)
# fractions of the consumer GNSS/IMU of NOISE_PRESETS ("consumer" = 1)
NOISE_SCALES: tuple[float, ...] = (0.0, 0.25, 0.5, 1.0, 2.0, 4.0)
AXES: tuple[str, ...] = ("wind", "noise", "jitter")
CONTROLLERS: tuple[str, ...] = tuple(_core.CONTROLLERS)


def _scaled_noise(k: float, bias: bool = True) -> dict:
    c = dict(_core.NOISE_PRESETS["consumer"])
    for key in ("position", "position_bias", "velocity", "attitude", "rate"):
        c[key] = c[key] * k
    if not bias:
        c["position_bias"] = 0.0
    return c


def conditions(
    wind_levels: Sequence[str] = WIND_LEVELS, noise_scales: Sequence[float] = NOISE_SCALES
) -> list[dict[str, Any]]:
    """The study's conditions: each wind level with exact sensors, then each noise scale > 0
    in calm air, with the GNSS bias ("noise") and without it ("jitter")."""
    out: list[dict[str, Any]] = [
        {"axis": "wind", "level": w, "wind": w, "noise": None} for w in wind_levels
    ]
    for axis, bias in (("noise", True), ("jitter", False)):
        out += [
            {"axis": axis, "level": k, "wind": None, "noise": _scaled_noise(k, bias)}
            for k in noise_scales
            if k > 0
        ]
    return out


def run(
    n_runs: int = 20,
    budget: int = 300,
    seed: int = 0,
    *,
    wind_levels: Sequence[str] = WIND_LEVELS,
    noise_scales: Sequence[float] = NOISE_SCALES,
    controllers: Sequence[str] = CONTROLLERS,
    parallel: bool = True,
    progress: Callable[[str], None] | None = None,
    executor: Any = None,
    **fly_options: Any,
) -> dict[str, Any]:
    """Tune ``controllers`` (names of ``it2fpid.CONTROLLERS``) and fly them through the
    conditions (the Monte Carlo flights on ``executor``, see :mod:`it2fpid.distributed`).
    Returns the tuned settings, and per condition the Monte Carlo summary and paired
    differences; JSON-ready."""
    from .distributed import montecarlo

    say = progress or (lambda _msg: None)
    tuned = []
    for name in controllers:
        t = _core.tune(name, budget=budget, seed=seed, parallel=parallel, **fly_options)
        say(f"tuned {name}: cost {t['initial_cost']:.3f} -> {t['cost']:.3f}")
        tuned.append(t)
    settings = [t["controller"] for t in tuned]
    results = []
    for c in conditions(wind_levels, noise_scales):
        mc = montecarlo(
            settings,
            n_runs,
            wind=c["wind"],
            noise=c["noise"],
            seed=seed,
            parallel=parallel,
            executor=executor,
            **fly_options,
        )
        say(f"flew {len(settings)} x {n_runs} runs, {c['axis']} {c['level']}")
        results.append(
            {
                "axis": c["axis"],
                "level": c["level"],
                "wind": mc["wind"],
                "noise": mc["noise"],
                "summary": mc["summary"],
                "differences": mc["differences"],
            }
        )
    return {
        "n_runs": n_runs,
        "budget": budget,
        "seed": seed,
        "error_kind": mc["error_kind"] if results else None,
        "units": mc["units"] if results else None,
        "tuned": [
            {
                "controller": t["controller"],
                "cost": t["cost"],
                "initial_cost": t["initial_cost"],
                "evaluations": t["evaluations"],
                "metrics": {k: v for k, v in t["metrics"].items() if k != "steps"},
            }
            for t in tuned
        ],
        "conditions": results,
    }


def _fmt(s: dict) -> str:
    if s["mean"] is None:
        return "-"
    lo, hi = s["ci"]
    return f"{s['mean']:.3f} [{lo:.3f}, {hi:.3f}]"


def table(result: dict[str, Any], quantity: str = "error") -> str:
    """One line per condition: the mean of ``quantity`` with its 95 % interval per controller,
    and the fraction of bounded flights."""
    names = [t["controller"]["name"] for t in result["tuned"]]
    width = 26
    head = f"{'condition':18s}" + "".join(f"{n:>{width}s}" for n in names)
    lines = [head]
    for c in result["conditions"]:
        label = f"{c['axis']} {c['level']}"
        cells = "".join(f"{_fmt(c['summary'][n][quantity]):>{width}s}" for n in names)
        lines.append(f"{label:18s}{cells}")
        bounded = "".join(f"{c['summary'][n]['bounded']['mean']:>{width}.0%}" for n in names)
        lines.append(f"{'  bounded':18s}{bounded}")
    return "\n".join(lines)


def rows(result: dict[str, Any]) -> list[dict[str, Any]]:
    """The summary as flat rows (condition, controller, quantity, n, mean, std, ci_low,
    ci_high), the CSV of ``it2fpid explore``."""
    out = []
    for c in result["conditions"]:
        for name, s in c["summary"].items():
            for q, st in s.items():
                if q in ("n_failed", "n_crashed"):
                    continue
                out.append(
                    {
                        "axis": c["axis"],
                        "level": c["level"],
                        "controller": name,
                        "quantity": q,
                        "unit": (result["units"] or {}).get(q, ""),
                        "n": st["n"],
                        "mean": st["mean"],
                        "std": st["std"],
                        "ci_low": st["ci"][0],
                        "ci_high": st["ci"][1],
                        "n_failed": s["n_failed"],
                        "n_crashed": s["n_crashed"],
                    }
                )
    return out


def to_csv(result: dict[str, Any]) -> str:
    """:func:`rows` as CSV text."""
    r = rows(result)
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(r[0]) if r else ["axis"])
    w.writeheader()
    w.writerows(r)
    return buf.getvalue()


def breakdown(result: dict[str, Any], threshold: float = 0.95) -> dict[str, dict[str, Any]]:
    """Per controller and axis, the first level at which fewer than ``threshold`` of the
    flights stay bounded (None: none up to the last level)."""
    out: dict[str, dict[str, Any]] = {}
    for c in result["conditions"]:
        for name, s in c["summary"].items():
            axes = out.setdefault(name, dict.fromkeys(AXES))
            if axes[c["axis"]] is None and s["bounded"]["mean"] < threshold:
                axes[c["axis"]] = c["level"]
    return out
