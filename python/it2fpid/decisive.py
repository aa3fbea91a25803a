"""The decisive robustness study (``it2fpid robustness``): its protocol, fixed before it was
run, is in ``docs/robustness.md``; this module carries it out.

1. Tune each class (PS-1, PS-2, PS-3, IT2 with free alpha, the type-1 FPID, the PID) on the
   expected cost over K in-sample realisations of the disturbance distribution D (four
   strata: calm, breeze, light, gust; sensors with the navigation filter), by IPOP-CMA-ES,
   from each tuning seed.
2. Fly every tuned controller, its linear null, the pure-FOU family and the CVaR-tuned
   variants through N fresh realisations of D (paired: the same for all).
3. Decide the two primary contrasts (best IT2 vs T1, best IT2 vs PID) by Holm-adjusted
   cluster-bootstrap p-values and TOST; the secondaries by Benjamini-Hochberg.

Only composition lives here: the flights, the tuning, the bootstrap and the adjustments are
the Rust core's (``_core._robust_tune``, ``_robust_evaluate``, ``_ratio_contrast``, ...).
"""

from __future__ import annotations

import dataclasses
import itertools
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from . import _core

__all__ = ["FULL", "QUICK", "Design", "convergence", "markdown", "run", "summary"]

STRATA: tuple[str, ...] = ("calm", "breeze", "light", "gust")
CLASSES: tuple[str, ...] = ("PS-1", "PS-2", "PS-3", "IT2", "T1", "PID")
IT2_CLASSES: tuple[str, ...] = ("PS-1", "PS-2", "PS-3", "IT2")
FUZZY_CLASSES: tuple[str, ...] = ("PS-1", "PS-2", "PS-3", "IT2", "T1")


@dataclasses.dataclass(frozen=True)
class Design:
    """The sizes of the study (``FULL`` is the protocol's).

    Attributes
    ----------
    seeds : tuple of int
        Tuning seeds.
    per_stratum_in : int
        In-sample realisations per stratum (K = 4 x this).
    per_stratum_out : int
        Out-of-sample realisations per stratum (N = 4 x this).
    budget : int
        IPOP-CMA-ES evaluations of the expected cost per tuning.
    resamples : int
        Bootstrap resamples.
    margin : float
        Equivalence margin of the primaries (relative).
    alphas : tuple of float
        The alpha values of the pure-FOU experiment.
    n_waypoints : int or None
        The first n waypoints of eq. (22) (None: all six).
    convergence : bool
        Run the calm convergence check of ``tune`` (five seeds per class).
    cvar : bool
        Run the CVaR-90 variant.
    """

    seeds: tuple[int, ...] = (0, 1, 2, 3, 4)
    per_stratum_in: int = _core.ROBUSTNESS_DESIGN["per_stratum_in"]
    per_stratum_out: int = _core.ROBUSTNESS_DESIGN["per_stratum_out"]
    budget: int = _core.ROBUSTNESS_DESIGN["budget"]
    resamples: int = _core.ROBUSTNESS_DESIGN["resamples"]
    margin: float = 0.03
    alphas: tuple[float, ...] = (0.1, 0.2, 0.3, 0.4, 0.5, 0.7, 0.9, 1.0)
    n_waypoints: int | None = None
    convergence: bool = True
    cvar: bool = True


#: The protocol's design.
FULL = Design()
#: A small design that runs every step of the study in a minute or two (CI); its numbers
#: decide nothing.
QUICK = Design(
    seeds=(0, 1),
    per_stratum_in=1,
    per_stratum_out=2,
    budget=12,
    resamples=500,
    alphas=(0.3, 0.6, 1.0),
    n_waypoints=2,
    convergence=False,
    cvar=True,
)

ALPHA = 0.05


def _tune_task(args: tuple, kwargs: dict) -> dict:
    return _core._robust_tune(*args, **kwargs)


def _evaluate_task(args: tuple, kwargs: dict) -> dict:
    return _core._robust_evaluate(*args, **kwargs)


def _map(
    executor: Any, fn: Callable, calls: list[tuple[tuple, dict]], progress: Callable | None
) -> list:
    from .distributed import _check_executor, _run

    _check_executor(executor)
    return _run(executor, fn, calls, [1] * len(calls), progress)


def _evaluate(
    executor: Any, controllers: list[dict], design: Design, parallel: bool, say: Callable
) -> dict[str, Any]:
    """Every controller through the out-of-sample realisations: costs (n_controllers, N) and
    the effort, keyed by name."""
    kw = dict(
        per_stratum=design.per_stratum_out,
        n_waypoints=design.n_waypoints,
        parallel=parallel if executor is None else False,
    )
    calls = [((list(controllers[i : i + 4]),), kw) for i in range(0, len(controllers), 4)]
    parts = _map(executor, _evaluate_task, calls, None)
    out: dict[str, Any] = {}
    for part in parts:
        n = len(part["strata"])
        out["strata"] = np.asarray(part["strata"])
        for j, name in enumerate(part["names"]):
            cut = slice(j * n, (j + 1) * n)
            out[name] = {
                key: np.asarray(part[key][cut])
                for key in ("cost", "failed", "crashed", "command_rate", "saturated_time")
            }
    say(f"flew {len(controllers)} controllers through {n} realisations")
    return out


def _name(cls: str, seed: int, suffix: str = "") -> str:
    return f"{cls} seed {seed}{suffix}"


def _decide(p_adj: float, p_tost_adj: float, estimate: float) -> str:
    """The protocol's decision rule."""
    if p_tost_adj < ALPHA:
        return "equivalent"
    if p_adj < ALPHA and estimate < 0:
        return "better"
    if p_adj < ALPHA and estimate > 0:
        return "worse"
    return "undetermined"


def run(
    design: Design = FULL,
    *,
    executor: Any = None,
    parallel: bool = True,
    progress: Callable[[str], Any] | None = None,
) -> dict[str, Any]:
    """Run the study of ``design`` and return its report (a JSON-ready dict).

    Parameters
    ----------
    design : Design, default FULL
        The study's sizes (``QUICK``: a smoke test of every step).
    executor : concurrent.futures.Executor or dask.distributed.Client, optional
        Run the tunings and the evaluation chunks as tasks on its workers (anything with
        ``submit``). Default (None): here, each task on every core.
    parallel : bool, default True
        Fly on every core (the result is the same bits either way).
    progress : callable, optional
        ``progress(message)`` is told each step. Default (None): silent.

    Returns
    -------
    dict
        ``"primary"`` (each primary contrast: ``contrast``, ``estimate``, ``ci``,
        ``p_adjusted``, ``p_tost_adjusted``, ``decision``, ``mde``), ``"secondary"``,
        ``"classes"`` (per class: per-seed in-sample and out-of-sample costs, optima on a
        bound, failures, effort), ``"best_it2"``, ``"pure_fou"``, ``"cvar"``,
        ``"convergence"``, ``"n_runs"``, ``"tuning_seeds"``, ``"wall_time_s"``.

    Examples
    --------
    >>> from it2fpid import decisive
    >>> r = decisive.run(decisive.QUICK)  # doctest: +SKIP
    >>> [p["decision"] for p in r["primary"]]  # doctest: +SKIP
    """
    if not isinstance(design, Design):
        raise TypeError(f"design must be a Design, got {type(design).__name__}")
    t0 = time.perf_counter()

    def say(msg: str) -> None:
        if progress is not None:
            progress(f"[{time.perf_counter() - t0:7.1f} s] {msg}")

    seeds = list(design.seeds)
    tkw = dict(
        per_stratum=design.per_stratum_in,
        budget=design.budget,
        n_waypoints=design.n_waypoints,
        parallel=parallel if executor is None else False,
    )
    # 1. robust tuning: every class from every seed
    calls = [((c, s), tkw) for c in CLASSES for s in seeds]
    tuned_list = _map(
        executor,
        _tune_task,
        calls,
        None if progress is None else (lambda d, t: say(f"tuned {d} of {t}") if d else None),
    )
    tuned = {(t["class_"], t["seed"]): t for t in tuned_list}
    in_sample = {c: [tuned[c, s]["cost"] for s in seeds] for c in CLASSES}
    best = min(IT2_CLASSES, key=lambda c: float(np.mean(in_sample[c])))
    say(f"best IT2 by in-sample cost: {best}")

    # 2. evaluation: the tuned controllers, their linear nulls, the pure-FOU family
    controllers: list[dict] = []
    for c in CLASSES:
        for s in seeds:
            controllers.append(dict(tuned[c, s]["controller"], name=_name(c, s)))
    for c in FUZZY_CLASSES:
        for s in seeds:
            null = _core._linear_null(tuned[c, s]["controller"])
            controllers.append(dict(null, name=_name(c, s, " null")))
    t1_seed = min(seeds, key=lambda s: tuned["T1", s]["cost"])
    t1 = tuned["T1", t1_seed]["controller"]
    fou_names: dict[str, list[str]] = {"raw": [], "matched": []}
    for kind, matched in (("raw", False), ("matched", True)):
        for a in design.alphas:
            name = f"T1 alpha {a:g} {kind}"
            controllers.append(dict(_core._at_alpha(t1, a, slope_matched=matched), name=name))
            fou_names[kind].append(name)
    cvar_tuned: dict[str, dict] = {}
    if design.cvar:
        calls = [((c, seeds[0]), dict(tkw, risk="cvar90")) for c in (best, "T1", "PID")]
        for t in _map(executor, _tune_task, calls, None):
            cvar_tuned[t["class_"]] = t
            controllers.append(dict(t["controller"], name=f"{t['class_']} cvar90"))
        say("tuned the CVaR-90 variants")
    ev = _evaluate(executor, controllers, design, parallel, say)
    strata = ev["strata"].tolist()

    def table(cls: str, suffix: str = "") -> list[list[float]]:
        return [ev[_name(cls, s, suffix)]["cost"].tolist() for s in seeds]

    # one bootstrap stream per contrast, in the fixed order below
    stream = itertools.count()

    def contrast(a: list, b: list, margin: float | None, *, sub: list[int] | None = None):
        st = strata
        if sub is not None:
            a = [[row[i] for i in sub] for row in a]
            b = [[row[i] for i in sub] for row in b]
            st = [strata[i] for i in sub]
        c = _core._ratio_contrast(
            a, b, st, margin=margin, resamples=design.resamples, seed=next(stream)
        )
        if margin is None:  # no equivalence test: JSON has no NaN
            c["p_tost"] = None
        return c

    # 3. the primaries
    primary = []
    for ref in ("T1", "PID"):
        c = contrast(table(best), table(ref), design.margin)
        primary.append(dict(contrast=f"{best} vs {ref}", best=best, reference=ref, **c))
    p_adj = _core._holm([p["p"] for p in primary])
    t_adj = _core._holm([p["p_tost"] for p in primary])
    for p, pa, ta in zip(primary, p_adj, t_adj):
        p["p_adjusted"] = pa
        p["p_tost_adjusted"] = ta
        p["decision"] = _decide(pa, ta, p["estimate"])
        p["mde"] = 2.8 * p["se"]
    say("primaries: " + "; ".join(f"{p['contrast']} {p['decision']}" for p in primary))

    # 4. the secondaries (BH over all of them)
    secondary: list[dict] = []
    for a, b in itertools.combinations(CLASSES, 2):
        if {a, b} in ({best, "T1"}, {best, "PID"}):
            continue
        c = contrast(table(a), table(b), None)
        secondary.append(dict(family="pair", contrast=f"{a} vs {b}", **c))
    for ref in ("T1", "PID"):
        for h, name in enumerate(STRATA):
            sub = [i for i, s in enumerate(strata) if s == h]
            c = contrast(table(best), table(ref), None, sub=sub)
            secondary.append(dict(family="stratum", contrast=f"{best} vs {ref} ({name})", **c))
    for cls in FUZZY_CLASSES:
        c = contrast(table(cls), table(cls, " null"), None)
        secondary.append(dict(family="linear null", contrast=f"{cls} vs its linear null", **c))
    pure_fou: dict[str, Any] = {"gains_of": _name("T1", t1_seed), "alphas": list(design.alphas)}
    for kind in ("raw", "matched"):
        rows = [ev[n]["cost"].tolist() for n in fou_names[kind]]
        trend = _core._slope_trend(
            list(design.alphas),
            rows,
            strata,
            resamples=design.resamples,
            seed=next(stream),
        )
        trend["p_tost"] = None
        pure_fou[kind] = {"J": [float(np.mean(r)) for r in rows], "trend": trend}
        secondary.append(dict(family="pure FOU", contrast=f"J vs alpha ({kind})", **trend))
    q = _core._benjamini_hochberg([s["p"] for s in secondary])
    for s, qv in zip(secondary, q):
        s["q"] = qv
        s["significant"] = qv <= ALPHA
    say(f"{len(secondary)} secondaries, {sum(s['significant'] for s in secondary)} at q <= 0.05")

    # 5. per class: seeds' costs, out-of-sample check, failures, effort
    classes: dict[str, Any] = {}
    for c in CLASSES:
        per_seed = []
        for s in seeds:
            e = ev[_name(c, s)]
            oos = float(np.mean(e["cost"]))
            per_seed.append(
                {
                    "seed": s,
                    "in_sample": tuned[c, s]["cost"],
                    "initial_in_sample": tuned[c, s]["initial_cost"],
                    "out_of_sample": oos,
                    "oos_vs_in_sample": oos / tuned[c, s]["cost"] - 1.0,
                    "on_bound": tuned[c, s]["on_bound"],
                    "controller": tuned[c, s]["controller"],
                    "evaluations": tuned[c, s]["evaluations"],
                    "failures": int(np.sum(e["failed"])),
                    "command_rate": float(np.nanmean(e["command_rate"])),
                    "saturated_time": float(np.nanmean(e["saturated_time"])),
                }
            )
        ins = [p["in_sample"] for p in per_seed]
        classes[c] = {
            "J": float(np.mean([p["out_of_sample"] for p in per_seed])),
            "in_sample_mean": float(np.mean(ins)),
            "seeds_within_1pct": int(sum(v <= 1.01 * min(ins) for v in ins)),
            "per_seed": per_seed,
        }
        if c in FUZZY_CLASSES:
            classes[c]["J_linear_null"] = float(
                np.mean([np.mean(ev[_name(c, s, " null")]["cost"]) for s in seeds])
            )
    cvar: dict[str, Any] = {}
    for c, t in cvar_tuned.items():
        costs = ev[f"{c} cvar90"]["cost"]
        mean_tuned = ev[_name(c, seeds[0])]["cost"]
        k = max(1, int(np.ceil(0.1 * len(costs))))
        cvar[c] = {
            "in_sample_cvar90": t["cost"],
            "out_of_sample_cvar90": float(np.mean(np.sort(costs)[-k:])),
            "out_of_sample_mean": float(np.mean(costs)),
            "mean_tuned_out_of_sample_cvar90": float(np.mean(np.sort(mean_tuned)[-k:])),
            "controller": t["controller"],
        }
    conv = convergence(seeds, parallel=parallel, progress=say) if design.convergence else {}
    return {
        "design": dataclasses.asdict(design),
        "strata": list(STRATA),
        "n_runs": len(strata),
        "n_in_sample": 4 * design.per_stratum_in,
        "tuning_seeds": seeds,
        "best_it2": best,
        "primary": primary,
        "secondary": secondary,
        "classes": classes,
        "pure_fou": pure_fou,
        "cvar": cvar,
        "convergence": conv,
        "wall_time_s": time.perf_counter() - t0,
    }


def convergence(
    seeds: Sequence[int] = (0, 1, 2, 3, 4),
    *,
    classes: Sequence[str] = CLASSES,
    parallel: bool = True,
    progress: Callable[[str], Any] | None = None,
    **tune_kwargs: Any,
) -> dict[str, Any]:
    """The calm convergence check: :func:`it2fpid.tune` of each class (IT2: PS-2's start
    with ``free_alpha``) from each seed at its defaults (``tune_kwargs`` override them).

    Returns
    -------
    dict
        Per class: ``costs`` (per seed), ``within_1pct`` (seeds within 1 % of the best),
        ``controllers`` (the tuned settings, per seed).
    """
    out: dict[str, Any] = {"tune_options": dict(tune_kwargs)}
    for c in classes:
        start = "PS-2" if c == "IT2" else c
        runs = [
            _core.tune(start, free_alpha=(c == "IT2"), seed=s, parallel=parallel, **tune_kwargs)
            for s in seeds
        ]
        costs = [r["cost"] for r in runs]
        out[c] = {
            "costs": costs,
            "within_1pct": int(sum(v <= 1.01 * min(costs) for v in costs)),
            "controllers": [r["controller"] for r in runs],
        }
        if progress is not None:
            progress(f"calm convergence {c}: {out[c]['within_1pct']} of {len(costs)} within 1 %")
    return out


def summary(report: dict[str, Any]) -> str:
    """The report's answer and tables as text."""
    lines = [f"best IT2 (in-sample): {report['best_it2']}", "", "primary contrasts:"]
    for p in report["primary"]:
        lines.append(
            f"  {p['contrast']:14s} R = {100 * p['estimate']:+6.2f} % "
            f"[{100 * p['ci'][0]:+6.2f}, {100 * p['ci'][1]:+6.2f}]  "
            f"p_holm {p['p_adjusted']:.4f}  p_tost_holm {p['p_tost_adjusted']:.4f}  "
            f"MDE {100 * p['mde']:.2f} %  -> {p['decision']}"
        )
    lines += ["", "classes (J: mean out-of-sample cost over seeds, m):"]
    for c, v in report["classes"].items():
        seeds = " ".join(f"{p['in_sample']:.4f}" for p in v["per_seed"])
        null = f"  null {v['J_linear_null']:.4f}" if "J_linear_null" in v else ""
        lines.append(f"  {c:5s} J {v['J']:.4f}  in-sample by seed {seeds}{null}")
    lines += ["", "secondaries (BH q):"]
    for s in report["secondary"]:
        mark = "*" if s["significant"] else " "
        lines.append(
            f" {mark} {s['contrast']:34s} {s['estimate']:+.4f} "
            f"[{s['ci'][0]:+.4f}, {s['ci'][1]:+.4f}] q {s['q']:.4f}"
        )
    return "\n".join(lines)


def _pct(x: float) -> str:
    return f"{100 * x:+.2f} %"


def markdown(report: dict[str, Any]) -> str:
    """The report's tables in Markdown (the results section of ``docs/robustness.md``)."""
    out = [
        "| contrast | R | 95 % interval | p (Holm) | p TOST (Holm) | MDE | decision |",
        "|---|---|---|---|---|---|---|",
    ]
    for p in report["primary"]:
        out.append(
            f"| {p['contrast']} | {_pct(p['estimate'])} | [{_pct(p['ci'][0])}, "
            f"{_pct(p['ci'][1])}] | {p['p_adjusted']:.4f} | {p['p_tost_adjusted']:.4f} | "
            f"{100 * p['mde']:.2f} % | **{p['decision']}** |"
        )
    seeds = report["tuning_seeds"]
    out += [
        "",
        "| class | J [m] | in-sample cost by seed [m] | out-of-sample / in-sample - 1 | on a bound "
        "| failures | command rate | saturated time [s] | J of its linear null [m] |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for c, v in report["classes"].items():
        ps = v["per_seed"]
        ins = " / ".join(f"{p['in_sample']:.4f}" for p in ps)
        oos = " / ".join(f"{100 * p['oos_vs_in_sample']:+.1f} %" for p in ps)
        bound = "; ".join(f"{p['seed']}: {', '.join(p['on_bound'])}" for p in ps if p["on_bound"])
        fails = sum(p["failures"] for p in ps)
        rate = np.mean([p["command_rate"] for p in ps])
        sat = np.mean([p["saturated_time"] for p in ps])
        null = f"{v['J_linear_null']:.4f}" if "J_linear_null" in v else "-"
        out.append(
            f"| {c} | {v['J']:.4f} | {ins} | {oos} | {bound or '-'} | {fails} | "
            f"{rate:.0f} | {sat:.2f} | {null} |"
        )
    out += ["", f"(seeds {', '.join(map(str, seeds))}; failures summed over the seeds' flights)"]
    out += [
        "",
        "| secondary | family | R or slope | 95 % interval | q (BH) |",
        "|---|---|---|---|---|",
    ]
    for s in report["secondary"]:
        trend = s["family"] == "pure FOU"
        est = f"{s['estimate']:+.4f} m" if trend else _pct(s["estimate"])
        ci = (
            f"[{s['ci'][0]:+.4f}, {s['ci'][1]:+.4f}]"
            if trend
            else f"[{_pct(s['ci'][0])}, {_pct(s['ci'][1])}]"
        )
        mark = " *" if s["significant"] else ""
        out.append(f"| {s['contrast']} | {s['family']} | {est} | {ci} | {s['q']:.4f}{mark} |")
    f = report["pure_fou"]
    out += ["", "| alpha | " + " | ".join(f"{a:g}" for a in f["alphas"]) + " |"]
    out.append("|---|" + "---|" * len(f["alphas"]))
    for kind in ("raw", "matched"):
        out.append(f"| J {kind} [m] | " + " | ".join(f"{j:.4f}" for j in f[kind]["J"]) + " |")
    if report["cvar"]:
        out += [
            "",
            "| class | in-sample CVaR-90 | out-of-sample CVaR-90 | out-of-sample mean "
            "| CVaR-90 of the mean-tuned |",
            "|---|---|---|---|---|",
        ]
        for c, v in report["cvar"].items():
            out.append(
                f"| {c} | {v['in_sample_cvar90']:.4f} | {v['out_of_sample_cvar90']:.4f} | "
                f"{v['out_of_sample_mean']:.4f} | {v['mean_tuned_out_of_sample_cvar90']:.4f} |"
            )
    return "\n".join(out) + "\n"
