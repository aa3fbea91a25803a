"""Studies on many cores or machines: ``executor=``, ``chunk_size=`` and ``progress=`` for
:func:`montecarlo`, :func:`sweep` and :func:`calibrate`, ``executor=`` and ``progress=`` for
:func:`tune` (these are the package's ``it2fpid.montecarlo``, ``sweep``, ``calibrate`` and
``tune``).

``executor=None`` (default) runs on this machine's cores with rayon, as the core functions do.
Any object with ``submit(fn, *args)`` returning futures (a ``concurrent.futures`` process pool,
a ``dask.distributed.Client``) runs the study as chunks of flights on its workers: a chunk of
runs of every controller for a Monte Carlo, a chunk of gain sets for a sweep, one Nelder-Mead
chain for a tuning; a calibration sends chunks of its random points, then its chains, and
reports (its best setups and their robustness, a few hundred flights) here. The chunk is the
unit of work; every flight depends only on its inputs and seed, and the reduction (summaries,
bootstrap intervals, claim fractions) is the core's, run here on the gathered records, so the
result is the same bits as the local run whatever the chunking and the number of workers.

``progress(done, total)`` is called as chunks finish (runs for a Monte Carlo, gain sets for
a sweep); with a progress callable and no executor the chunks run here one after another.
Ctrl-C cancels the chunks not yet finished and raises ``KeyboardInterrupt``; nothing partial is
returned. The workers need ``it2fpid`` installed (the wheel: see the README).
"""

from __future__ import annotations

import inspect
import time
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

from . import _core

if TYPE_CHECKING:  # pragma: no cover
    from ._core import Calibration, MonteCarloResult, SweepResult, TuneResult

__all__ = ["calibrate", "montecarlo", "sweep", "tune"]

# chunks per study when no chunk_size is given: enough to balance a few workers, few enough
# that a chunk is long against a task's overhead (a few ms on a local Dask cluster)
DEFAULT_CHUNKS = 16
POLL = 0.02  # seconds between looks at the futures (and chances for Ctrl-C)

Progress = Callable[[int, int], Any]


def _montecarlo_chunk(args: tuple, kwargs: dict) -> bytes:
    return _core._montecarlo_runs(*args, **kwargs)[1]


def _sweep_chunk(args: tuple, kwargs: dict) -> bytes:
    return _core._sweep_rows(*args, **kwargs)[1]


def _tune_phase(args: tuple, kwargs: dict) -> Any:
    return _core._tune_phase(*args, **kwargs)


def _calibrate_phase(args: tuple, kwargs: dict) -> Any:
    return _core._calibrate_phase(*args, **kwargs)


def _check_executor(executor: Any) -> None:
    if executor is not None and not callable(getattr(executor, "submit", None)):
        raise TypeError(
            "executor must be None, a concurrent.futures.Executor or a "
            f"dask.distributed.Client (anything with submit), got {type(executor).__name__}"
        )


def _chunks(total: int, chunk_size: int | None) -> list[tuple[int, int]]:
    if chunk_size is None:
        chunk_size = max(1, -(-total // DEFAULT_CHUNKS))
    elif isinstance(chunk_size, bool) or not isinstance(chunk_size, int):
        raise TypeError(f"chunk_size must be an int, got {type(chunk_size).__name__}")
    elif chunk_size < 1:
        raise ValueError(f"invalid chunk_size = {chunk_size}: must be an integer >= 1")
    return [(a, min(a + chunk_size, total)) for a in range(0, total, chunk_size)]


def _run(
    executor: Any,
    fn: Callable,
    calls: Sequence[tuple[tuple, dict]],
    weights: Sequence[int],
    progress: Progress | None,
) -> list:
    """``fn(*call)`` for each call, on ``executor`` (None: here, in order), results in order."""
    total = sum(weights)
    done = 0
    if progress is not None:
        progress(0, total)
    if executor is None:
        out = []
        for call, w in zip(calls, weights):
            out.append(fn(*call))
            done += w
            if progress is not None:
                progress(done, total)
        return out
    futures = [executor.submit(fn, *call) for call in calls]
    results: list = [None] * len(futures)
    pending = set(range(len(futures)))
    try:
        while pending:
            for i in sorted(pending):
                if futures[i].done():
                    results[i] = futures[i].result()
                    pending.discard(i)
                    done += weights[i]
                    if progress is not None:
                        progress(done, total)
            if pending:
                time.sleep(POLL)
    except BaseException:
        # Ctrl-C (or a failed chunk): cancel what has not run, report nothing partial
        for f in futures:
            f.cancel()
        raise
    return results


_EXECUTOR_DOC = """executor : concurrent.futures.Executor or dask.distributed.Client, optional
    Run the study as chunks of flights on its workers (anything with ``submit``); each chunk
    runs on one core of its worker. Default (None): on this machine's cores.
"""
_CHUNK_DOC = """chunk_size : int, optional
    {unit} per chunk, >= 1. Default (None): a sixteenth of the study.
"""
_PROGRESS_DOC = """progress : callable, optional
    ``progress(done, total)`` is called as chunks finish, counting
    {counts}. With a progress callable and no executor the chunks run here one after
    another. Default (None): none.
"""


def _like_core(core: Callable, counts: str, unit: str | None) -> Callable[[Callable], Callable]:
    """The wrapper's signature and documentation: the core function's (every keyword named,
    so that ``inspect.signature`` and ``help`` list them), with ``executor``, ``chunk_size``
    and ``progress`` added."""

    def wrap(f: Callable) -> Callable:
        names = ["executor", "progress"] if unit is None else ["executor", "chunk_size", "progress"]
        own = [inspect.Parameter(n, inspect.Parameter.KEYWORD_ONLY, default=None) for n in names]
        sig = inspect.signature(core)
        params = [p for p in sig.parameters.values() if p.kind is not p.VAR_KEYWORD]
        f.__signature__ = sig.replace(parameters=params + own)  # type: ignore[attr-defined]
        doc = core.__doc__ or ""
        extra = _EXECUTOR_DOC + ("" if unit is None else _CHUNK_DOC.format(unit=unit))
        extra += _PROGRESS_DOC.format(counts=counts)
        at = doc.find("\n\nReturns\n-------")
        extra = extra.rstrip()
        f.__doc__ = doc + "\n\n" + extra if at < 0 else doc[:at].rstrip() + "\n" + extra + doc[at:]
        return f

    return wrap


@_like_core(_core.montecarlo, "runs", "Runs of every controller")
def montecarlo(
    controllers: list | None = None,
    n_runs: int | None = None,
    *,
    wind: Any = None,
    noise: Any = None,
    seed: int | None = None,
    parallel: bool = True,
    executor: Any = None,
    chunk_size: int | None = None,
    progress: Progress | None = None,
    **kwargs: Any,
) -> MonteCarloResult:
    """:func:`it2fpid._core.montecarlo` (see its documentation), locally or on ``executor``
    in chunks of ``chunk_size`` runs (default: n_runs / 16) of every controller; the same
    result. On an executor each chunk runs on one core of its worker (the workers are the
    parallelism); ``progress(done, total)`` counts runs."""
    _check_executor(executor)
    options = dict(kwargs, wind=wind, noise=noise, seed=seed)
    if executor is None and progress is None:
        return _core.montecarlo(controllers, n_runs, parallel=parallel, **options)
    # the arguments are checked here, before any work is sent (and n_runs's default is the core's)
    n, _ = _core._montecarlo_runs(controllers, n_runs, 0, 0, **options)
    per_chunk = parallel if executor is None else False
    chunks = _chunks(n, chunk_size)
    calls = [((controllers, n_runs, a, b), dict(options, parallel=per_chunk)) for a, b in chunks]
    # each chunk's runs come back as the core's bytes, decoded once in the reduction
    records = _run(executor, _montecarlo_chunk, calls, [b - a for a, b in chunks], progress)
    return _core._montecarlo_result(controllers, n_runs, records, **options)


@_like_core(_core.sweep, "gain sets", "Gain sets")
def sweep(
    *,
    parallel: bool = True,
    executor: Any = None,
    chunk_size: int | None = None,
    progress: Progress | None = None,
    **kwargs: Any,
) -> SweepResult:
    """:func:`it2fpid._core.sweep` (see its documentation), locally or on ``executor`` in
    chunks of ``chunk_size`` gain sets (default: the grid / 16), each on one core of its
    worker; the same result. ``progress(done, total)`` counts gain sets."""
    _check_executor(executor)
    if executor is None and progress is None:
        return _core.sweep(parallel=parallel, **kwargs)
    total, _ = _core._sweep_rows(0, 0, **kwargs)
    per_chunk = parallel if executor is None else False
    chunks = _chunks(total, chunk_size)
    calls = [((a, b), dict(kwargs, parallel=per_chunk)) for a, b in chunks]
    records = _run(executor, _sweep_chunk, calls, [b - a for a, b in chunks], progress)
    return _core._sweep_result(records, **kwargs)


@_like_core(_core.tune, "chains", None)
def tune(
    controller: Any = None,
    *,
    executor: Any = None,
    progress: Progress | None = None,
    parallel: bool = True,
    **kwargs: Any,
) -> TuneResult:
    """:func:`it2fpid._core.tune` (see its documentation), locally or with each Nelder-Mead
    chain a task on ``executor``; the same result. ``progress(done, total)`` counts chains."""
    _check_executor(executor)
    if executor is None and progress is None:
        return _core.tune(controller, parallel=parallel, **kwargs)
    kwargs = dict(kwargs, controller=controller)
    n_chains = _core._tune_phase("chains", None, **kwargs)
    # locally the chains run one after another (each flight on one core) so that progress
    # can be told; on an executor, each on one core of its worker
    calls = [(("chain", j), dict(kwargs, parallel=False)) for j in range(n_chains)]
    found = _run(executor, _tune_phase, calls, [1] * n_chains, progress)
    return _core._tune_phase("result", found, parallel=parallel, **kwargs)


@_like_core(_core.calibrate, "random points and chains", "Random points")
def calibrate(
    *,
    parallel: bool = True,
    executor: Any = None,
    chunk_size: int | None = None,
    progress: Progress | None = None,
    **kwargs: Any,
) -> Calibration:
    """:func:`it2fpid._core.calibrate` (see its documentation), locally or on ``executor``:
    its random points in chunks of ``chunk_size`` (default: a sixteenth), then one task per
    Nelder-Mead chain; the report here. The same result. ``progress(done, total)`` counts
    the random points and the chains."""
    _check_executor(executor)
    if executor is None and progress is None:
        return _core.calibrate(parallel=parallel, **kwargs)
    n_random, n_chains = _core._calibrate_phase("size", None, **kwargs)
    per_chunk = parallel if executor is None else False
    task = dict(kwargs, parallel=per_chunk)
    chunks = _chunks(n_random, chunk_size)
    total = n_random + n_chains

    def report(offset: int) -> Progress | None:
        return None if progress is None else (lambda d, _t: progress(offset + d, total))

    calls = [(("random", (a, b)), task) for a, b in chunks]
    parts = _run(executor, _calibrate_phase, calls, [b - a for a, b in chunks], report(0))
    random = parts  # each chunk's finds, as the core's bytes
    starts = _core._calibrate_phase("starts", random, **kwargs)
    calls = [(("chain", (j, starts[j])), task) for j in range(n_chains)]
    chains = _run(executor, _calibrate_phase, calls, [1] * n_chains, report(n_random))
    return _core._calibrate_phase("finish", (random, chains), parallel=parallel, **kwargs)
