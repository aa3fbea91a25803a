"""Tables: the results of the case study as pandas DataFrames (the ``table`` extra).

:func:`to_frame` recognises a result by its shape and returns one row per setting, gain set or
step event, with named columns and the unit in the name (``"rise_time [s]"``; no unit: a
ratio, a count, a flag or text). ``df.attrs`` holds the rest of the result: ``kind`` (which
shape was recognised), ``units`` (column -> unit), the metric ``definitions`` and the
result's summary entries. A number the result gives as ``None`` (never reached, not
applicable) is NaN.

=====================================  =============================================  ==========
result                                 rows                                           kind
=====================================  =============================================  ==========
``reproduce()`` (or its pair with      PS-1..3: alphas, gains, reference, Table II,   reproduce
``return_flights=True``)               stability, ``<entry> / paper - 1``
``sweep()``                            each gain set: gains, PS-1..3 summaries, one   sweep
                                       bool column per claim, ``failure``
``calibrate()``                        its Table II, PS-1..3 under the chosen         calibrate
                                       definitions, and ``<entry> / paper - 1``
``fly()["metrics"]["steps"]`` (or      each step event of the flight: axis, t0,       steps
``fly()["metrics"]``)                  delta, overshoot, rise and settling times,
                                       oscillation measures
``montecarlo()``                       each flight: controller, run, error,           montecarlo
                                       overshoot, max_error, rise and settling
                                       times, stable, bounded, failure
=====================================  =============================================  ==========

A new kind of result is one function decorated with ``@_kind(name, matches)``: ``matches``
tells the shape apart from the others, the function builds the frame with :func:`_frame`.
pandas is imported only when a table is made.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Callable, Union

from . import _core

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd

__all__ = ["to_frame", "write_table"]

# the unit of every number of the results that has one, by its key (gains: rust/control/fpid.rs)
UNITS: dict[str, str] = {
    "kp": "1/m",
    "kd": "s/m",
    "ka": "m/s",
    "kb": "m/s^2",
    "speed": "m/s",
    "mse": "m^2",
    "overshoot": "m",
    "rise_time": "s",
    "settling_time": "s",
    "flight_time": "s",
    "max_error": "m",
    "t0": "s",
    "delta": "m",
    "residual": "m",
    "offset": "m",
}
# the first row of Table II ("error") in the unit of its kind
ERROR_UNITS = {"mse": "m^2", "rms": "m", "mae": "m"}
GAINS = ("kp", "kd", "ka", "kb")
SUMMARY = ("error", "mse", "overshoot", "rise_time", "settling_time", "stable")
STEP = (
    "axis", "t0", "delta", "overshoot", "rise_time", "settling_time", "crossings", "residual",
    "offset", "growth",
)  # fmt: skip
TABLE2 = ("error", "overshoot", "rise_time", "settling_time")
# the keys whose values are numbers or None (a float64 column, None as NaN)
NUMBERS = {*UNITS, "error", "alpha1", "alpha2", "growth", "relative_error"}


def _pandas() -> Any:
    try:
        import pandas
    except ImportError as e:
        raise ImportError("it2fpid.to_frame needs pandas: pip install 'it2fpid[table]'") from e
    return pandas


@dataclass(frozen=True)
class _Kind:
    name: str
    matches: Callable[[Any], bool]
    build: Callable[[Any], pd.DataFrame]


_KINDS: list[_Kind] = []


def _kind(name: str, matches: Callable[[Any], bool]) -> Callable[[Callable], Callable]:
    """Register ``build(result) -> DataFrame`` for the results that ``matches``."""

    def register(build: Callable[[Any], pd.DataFrame]) -> Callable[[Any], pd.DataFrame]:
        _KINDS.append(_Kind(name, matches, build))
        return build

    return register


def _number(v: Any) -> float:
    return math.nan if v is None else float(v)


def _unit(key: str, error_kind: str | None) -> str | None:
    return ERROR_UNITS.get(error_kind or "") if key == "error" else UNITS.get(key)


Column = tuple[str, str, Union[str, None], list[Any]]


def _frame(
    columns: list[Column], index: list[Any], index_name: str, attrs: dict[str, Any]
) -> pd.DataFrame:
    """A frame from ``(name, key, unit, values)`` columns, labelled ``"name [unit]"``, the
    values of a number ``key`` as float64 (None as NaN), the units in ``attrs``."""
    pd = _pandas()
    data, units = {}, {}
    for name, key, unit, values in columns:
        label = f"{name} [{unit}]" if unit else name
        if key in NUMBERS:
            values = [_number(v) for v in values]
        data[label] = values
        if unit:
            units[label] = unit
    df = pd.DataFrame(data, index=pd.Index(index, name=index_name))
    df.attrs.update(copy.deepcopy(attrs))  # the frame shares nothing with the result
    df.attrs["units"] = units
    return df


def _error_kind(definitions: dict[str, Any] | None) -> str | None:
    return None if definitions is None else definitions.get("error")


# --- reproduce ---------------------------------------------------------------------------
def _is_table2(r: Any) -> bool:
    return (
        isinstance(r, dict)
        and len(r) > 0
        and all(
            isinstance(v, dict) and {"alpha1", "relative_error"} <= v.keys() for v in r.values()
        )
    )


@_kind(
    "reproduce",
    lambda r: _is_table2(r) or (isinstance(r, tuple) and len(r) == 2 and _is_table2(r[0])),
)
def _reproduce(result: Any) -> pd.DataFrame:
    table = result[0] if isinstance(result, tuple) else result
    rows = list(table.values())
    kinds = {row["error_kind"] for row in rows}
    kind = kinds.pop() if len(kinds) == 1 else None
    keys = (
        "alpha1", "alpha2", *GAINS, "reference", "speed", "mse", "error", "error_kind",
        "overshoot", "rise_time", "settling_time", "flight_time", "stable", "instability",
        "metric",
    )  # fmt: skip
    columns = [(k, k, _unit(k, kind), [row[k] for row in rows]) for k in keys]
    columns += [
        (f"{k} / paper - 1", "relative_error", None, [row["relative_error"][k] for row in rows])
        for k in TABLE2
    ]
    return _frame(
        columns,
        list(table),
        "setting",
        {"definitions": rows[0]["definitions"], "paper": _core.PAPER_TABLE_II},
    )


# --- sweep -------------------------------------------------------------------------------
@_kind("sweep", lambda r: isinstance(r, dict) and {"rows", "fractions", "n_gain_sets"} <= r.keys())
def _sweep(result: dict[str, Any]) -> pd.DataFrame:
    rows = result["rows"]
    kind = _error_kind(result.get("definitions"))
    settings = list(_core.PAPER_SETTINGS)
    columns: list[Column] = [(k, k, UNITS[k], [row[k] for row in rows]) for k in GAINS]
    for s in settings:
        columns += [
            (f"{s} {k}", k, _unit(k, kind), [(row.get(s) or {}).get(k) for row in rows])
            for k in SUMMARY
        ]
    columns += [
        (claim, "claim", None, [bool(row["claims"][i]) for row in rows])
        for i, claim in enumerate(result["claims"])
    ]
    columns.append(("failure", "failure", None, [row.get("error") for row in rows]))
    summary = {k: v for k, v in result.items() if k != "rows"}
    return _frame(columns, list(range(len(rows))), "gain_set", summary)


# --- calibrate ---------------------------------------------------------------------------
@_kind(
    "calibrate",
    lambda r: isinstance(r, dict) and {"setup", "table", "relative_error", "objective"} <= r.keys(),
)
def _calibrate(result: dict[str, Any]) -> pd.DataFrame:
    table = result["table"]
    kind = _error_kind(result["setup"].get("definitions"))
    rel = result["relative_error"]
    columns: list[Column] = [(k, k, _unit(k, kind), [table[s][k] for s in table]) for k in SUMMARY]
    columns += [
        (f"{k} / paper - 1", "relative_error", None, [rel.get(f"{s} {k}") for s in table])
        for k in TABLE2
    ]
    summary = {k: v for k, v in result.items() if k not in ("table", "relative_error")}
    summary["definitions"] = result["setup"].get("definitions")
    summary["paper"] = _core.PAPER_TABLE_II
    return _frame(columns, list(table), "setting", summary)


# --- the step events of a flight ---------------------------------------------------------
def _is_steps(r: Any) -> bool:
    return isinstance(r, list) and all(
        isinstance(e, dict) and {"axis", "t0"} <= e.keys() for e in r
    )


@_kind("steps", lambda r: _is_steps(r) or (isinstance(r, dict) and _is_steps(r.get("steps"))))
def _steps(result: Any) -> pd.DataFrame:
    events = result["steps"] if isinstance(result, dict) else result
    columns = [(k, k, UNITS.get(k), [e[k] for e in events]) for k in STEP]
    summary = {k: v for k, v in result.items() if k != "steps"} if isinstance(result, dict) else {}
    return _frame(columns, list(range(len(events))), "event", summary)


# --- montecarlo: one row per flight --------------------------------------------------------
MC_RUN = ("error", "overshoot", "max_error", "rise_time", "settling_time", "stable", "bounded")


@_kind(
    "montecarlo",
    lambda r: isinstance(r, dict) and {"runs", "summary", "differences", "n_runs"} <= r.keys(),
)
def _montecarlo(result: dict[str, Any]) -> pd.DataFrame:
    runs = result["runs"]
    units = result.get("units") or {}
    columns: list[Column] = [
        ("controller", "controller", None, [r["controller"] for r in runs]),
        ("run", "run", None, [r["run"] for r in runs]),
    ]
    columns += [
        (k, k if k not in ("stable", "bounded") else "flag", units.get(k) if k not in
         ("stable", "bounded") else None, [r[k] for r in runs])
        for k in MC_RUN
    ]  # fmt: skip
    columns += [
        ("instability", "instability", None, [r["instability"] for r in runs]),
        ("failure", "failure", None, [r["failed"] for r in runs]),
    ]
    summary = {k: v for k, v in result.items() if k != "runs"}
    return _frame(columns, list(range(len(runs))), "flight", summary)


def to_frame(result: Any) -> pd.DataFrame:
    """``result`` as a pandas DataFrame with units in the column names (see the module).

    ``result`` is what ``reproduce()``, ``sweep()``, ``calibrate()`` or ``montecarlo()``
    (one row per flight; the summaries and paired differences in ``attrs``) returned, or the
    per-event metrics of a flight (``fly(...)["metrics"]["steps"]``, or its ``["metrics"]``
    whose summary goes to ``attrs``). ``result`` is not modified. Anything else is a
    ``TypeError``; without pandas an ``ImportError`` naming the ``table`` extra."""
    _pandas()
    for kind in _KINDS:
        if kind.matches(result):
            df = kind.build(result)
            df.attrs["kind"] = kind.name
            return df
    shape = f"a dict with keys {sorted(result)[:8]}" if isinstance(result, dict) else type(result)
    raise TypeError(
        "result must be what reproduce(), sweep() or calibrate() returned, or a flight's "
        f'["metrics"] or ["metrics"]["steps"]; got {shape}'
    )


def write_table(df: pd.DataFrame, path: str, fmt: str) -> None:
    """Write ``df`` to ``path`` as ``"csv"`` (index included) or ``"parquet"`` (needs
    pyarrow; ``attrs`` go along in the file's metadata from pandas 2.1 on), atomically
    (``it2fpid.io``)."""
    from .io import atomic_write

    if fmt == "csv":
        atomic_write(path, lambda tmp: df.to_csv(tmp))
    elif fmt == "parquet":
        atomic_write(path, lambda tmp: df.to_parquet(tmp, engine="pyarrow"))
    else:
        raise ValueError(f"invalid fmt = {fmt!r}: expected 'csv' or 'parquet'")
