//! The worker threads of the element-wise functions (issue "Speed near the machine's limit"):
//! `it2fpid.set_num_threads(n)` / `get_num_threads()`, read from `RAYON_NUM_THREADS` at import.
//!
//! A large element-wise call (at least [`PAR_MIN`] units of work) is cut into contiguous
//! spans of points, each computed by the same serial kernel on a thread of this module's rayon
//! pool, so the result is the serial one bit for bit: every point is computed by the same code
//! whichever thread runs it, and each span writes only its own part of the output. One thread
//! (or a smaller call) is the serial path itself.
//!
//! The pool is this module's own, not rayon's global one, so that its size can change after
//! import; `sweep` keeps rayon's global pool (sized by `RAYON_NUM_THREADS` alone). A pool made
//! before a `fork` has no threads in the child: the child makes its own on first use.
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, PoisonError};

use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyInt};
use rayon::{ThreadPool, ThreadPoolBuilder};

use crate::error::{Expected, ParamError};

/// From this much work on, a call is split over the threads: points times their cost, in
/// units of one point of `fuzzy_map`, the cheapest kernel (an exact-KM point counts 8, a point
/// of `FuzzySystem.firing` one per rule). 2^16 of them take about 100 us on one core of this
/// project's machine, several times the cost of waking the pool; below it the split would save
/// little, and on a shared machine a second thread that is not running at once only delays.
pub const PAR_MIN: usize = 1 << 16;

/// [`PAR_MIN`], or what `_core._set_par_min` set (hidden: to measure the threshold again).
static PAR_MIN_SET: AtomicUsize = AtomicUsize::new(PAR_MIN);

/// The most threads `set_num_threads` accepts.
pub const MAX_THREADS: usize = 1024;

/// Spans per thread: more than one, so that a thread slowed by another process on a shared
/// machine leaves its share to the others.
const SPANS_PER_THREAD: usize = 4;

/// The number of threads set (0: not read from the environment yet).
static THREADS: AtomicUsize = AtomicUsize::new(0);

/// The pool for the current count, made on first use, with the process that made it.
static POOL: Mutex<Option<Pool>> = Mutex::new(None);

struct Pool {
    threads: usize,
    pid: u32,
    pool: Arc<ThreadPool>,
}

/// What rayon itself would use: `RAYON_NUM_THREADS` if a positive integer, else the number of
/// CPUs this process may run on.
fn from_env() -> usize {
    std::env::var("RAYON_NUM_THREADS")
        .ok()
        .and_then(|v| v.trim().parse::<usize>().ok())
        .filter(|&n| n > 0)
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .min(MAX_THREADS)
}

/// The number of threads element-wise calls use.
pub fn num_threads() -> usize {
    match THREADS.load(Ordering::Relaxed) {
        0 => {
            let n = from_env();
            // a concurrent first call reads the same environment
            let _ = THREADS.compare_exchange(0, n, Ordering::Relaxed, Ordering::Relaxed);
            THREADS.load(Ordering::Relaxed)
        }
        n => n,
    }
}

/// Read `RAYON_NUM_THREADS` now (at import), so that a later change of the variable does not
/// matter, as for rayon.
pub fn init() {
    num_threads();
}

/// The pool to split a call over, `None` for one thread. A pool that cannot be made (the OS
/// refuses threads) is `None` too: the call runs serially, with the same result.
pub fn pool() -> Option<Arc<ThreadPool>> {
    let threads = num_threads();
    if threads <= 1 {
        return None;
    }
    let mut slot = POOL.lock().unwrap_or_else(PoisonError::into_inner);
    let pid = std::process::id();
    match slot.as_ref() {
        Some(p) if p.threads == threads && p.pid == pid => return Some(Arc::clone(&p.pool)),
        // made before a fork: its threads are not in this process, and dropping it would
        // signal them; it is left alone
        Some(p) if p.pid != pid => std::mem::forget(slot.take()),
        _ => {}
    }
    let pool = Arc::new(build(threads).ok()?);
    *slot = Some(Pool {
        threads,
        pid,
        pool: Arc::clone(&pool),
    });
    Some(pool)
}

fn build(threads: usize) -> Result<ThreadPool, rayon::ThreadPoolBuildError> {
    ThreadPoolBuilder::new()
        .num_threads(threads)
        .thread_name(|i| format!("it2fpid-{i}"))
        .build()
}

/// How many spans to cut a call of `points` points into, for `threads` threads: 1 below
/// [`PAR_MIN`] units of `work` (or the hidden override) or with one thread, else at most
/// [`SPANS_PER_THREAD`] per thread, at most `units` (the pieces the points can be cut into)
/// and at most one per `step` points (a chunk between two looks at the cancel flag).
pub fn spans(work: usize, points: usize, units: usize, threads: usize, step: usize) -> usize {
    if threads <= 1 || work < PAR_MIN_SET.load(Ordering::Relaxed) || units < 2 {
        return 1;
    }
    let chunks = points.div_ceil(step.max(1));
    (threads * SPANS_PER_THREAD).min(units).min(chunks).max(1)
}

/// `set_num_threads(n)`: the number of threads the element-wise functions and the
/// `FuzzySystem` methods split large calls over; 1 is the serial code. An int in
/// `1..=MAX_THREADS` (`TypeError` for anything else, `ValueError` naming `n` out of range).
#[pyfunction]
pub fn set_num_threads(n: &Bound<'_, PyAny>) -> PyResult<()> {
    let out_of_range = || {
        let e = ParamError::formatted(
            "n",
            n.to_string(),
            Expected::IntegerIn(1, MAX_THREADS as u64),
        );
        PyValueError::new_err(format!("set_num_threads: {e}"))
    };
    // an int or anything with `__index__` (numpy integers), as Python reads an index; not a
    // bool
    let not_int = || -> PyResult<PyErr> {
        Ok(PyTypeError::new_err(format!(
            "set_num_threads: n must be an int, got {} of type {}",
            n.repr().map_or_else(|_| "?".into(), |r| r.to_string()),
            n.get_type().name()?
        )))
    };
    let index = if n.is_instance_of::<PyBool>() {
        None
    } else if n.is_instance_of::<PyInt>() {
        Some(n.clone())
    } else if n.hasattr("__index__")? {
        n.call_method0("__index__")
            .ok()
            .filter(|i| i.is_instance_of::<PyInt>())
    } else {
        None
    };
    let Some(index) = index else {
        return Err(not_int()?);
    };
    let threads = match index.extract::<i64>() {
        Ok(v) if (1..=MAX_THREADS as i64).contains(&v) => v as usize,
        _ => return Err(out_of_range()),
    };
    if threads > 1 {
        // made now, so that a refusal of the OS is this call's error, not a silent serial run
        let pool = build(threads).map_err(|e| {
            PyRuntimeError::new_err(format!(
                "set_num_threads: cannot start {threads} threads: {e}"
            ))
        })?;
        let mut slot = POOL.lock().unwrap_or_else(PoisonError::into_inner);
        if slot.as_ref().is_some_and(|p| p.pid != std::process::id()) {
            std::mem::forget(slot.take());
        }
        *slot = Some(Pool {
            threads,
            pid: std::process::id(),
            pool: Arc::new(pool),
        });
    }
    THREADS.store(threads, Ordering::Relaxed);
    Ok(())
}

/// `get_num_threads()`: the number of threads set (at import: `RAYON_NUM_THREADS` if a
/// positive integer, else the number of CPUs).
#[pyfunction]
pub fn get_num_threads() -> usize {
    num_threads()
}

/// `_set_par_min(n)` (hidden, for benchmarks): split calls from `n` units of work on
/// (`None`: [`PAR_MIN`] again); the results do not change, only the speed.
#[pyfunction]
#[pyo3(signature = (n))]
pub fn _set_par_min(n: Option<usize>) {
    PAR_MIN_SET.store(n.unwrap_or(PAR_MIN), Ordering::Relaxed);
}
