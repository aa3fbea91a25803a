//! The worker threads of the element-wise functions: how many, the pool they run on, and how
//! many spans a call is cut into.
//!
//! The pool is this module's own, not rayon's global one, so that its size can change while
//! the process runs; the studies keep rayon's global pool (sized by `RAYON_NUM_THREADS`
//! alone). A pool made before a `fork` has no threads in the child: the child makes its own
//! on first use.
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, PoisonError};

use rayon::{ThreadPool, ThreadPoolBuilder};

/// From this much work on, a call is split over the threads: points times their cost, in
/// units of one point of the closed-form fuzzy map, the cheapest kernel (an exact-KM point
/// counts 8, a point of the firing degrees one per rule). 2^16 of them take about 100 us on
/// one core of a current x86-64 machine, several times the cost of waking the pool; below it
/// the split would save little, and on a shared machine a second thread that is not running
/// at once only delays.
pub const PAR_MIN: usize = 1 << 16;

/// [`PAR_MIN`], or what [`set_par_min`] set.
static PAR_MIN_SET: AtomicUsize = AtomicUsize::new(PAR_MIN);

/// The most threads [`set_num_threads`] accepts.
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

/// Why [`set_num_threads`] refused a count.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ThreadsError {
    /// Not in `1..=MAX_THREADS`.
    #[error("{0} threads: must be in 1..={MAX_THREADS}")]
    OutOfRange(usize),
    /// The operating system would not start them.
    #[error("cannot start {threads} threads: {reason}")]
    Refused {
        /// The count asked for.
        threads: usize,
        /// rayon's account of the failure.
        reason: String,
    },
}

/// What rayon itself would use: `RAYON_NUM_THREADS` if a positive integer, else the number of
/// CPUs this process may run on; at most [`MAX_THREADS`].
fn from_env() -> usize {
    std::env::var("RAYON_NUM_THREADS")
        .ok()
        .and_then(|v| v.trim().parse::<usize>().ok())
        .filter(|&n| n > 0)
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .min(MAX_THREADS)
}

/// The number of threads element-wise calls use: the count set last, else (read on first
/// use, once) the environment's, as rayon reads it.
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

/// A pool of `threads` workers named `it2fpid-<i>`.
pub fn build(threads: usize) -> Result<ThreadPool, rayon::ThreadPoolBuildError> {
    ThreadPoolBuilder::new()
        .num_threads(threads)
        .thread_name(|i| format!("it2fpid-{i}"))
        .build()
}

/// Use `threads` threads from now on (1: the serial code). The pool is made here, so that a
/// refusal of the OS is this call's error, not a silent serial run later.
pub fn set_num_threads(threads: usize) -> Result<(), ThreadsError> {
    if !(1..=MAX_THREADS).contains(&threads) {
        return Err(ThreadsError::OutOfRange(threads));
    }
    if threads > 1 {
        let pool = build(threads).map_err(|e| ThreadsError::Refused {
            threads,
            reason: e.to_string(),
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

/// Split calls from `work` units of work on (`None`: [`PAR_MIN`] again); the results do not
/// change, only the speed (to measure the threshold again).
pub fn set_par_min(work: Option<usize>) {
    PAR_MIN_SET.store(work.unwrap_or(PAR_MIN), Ordering::Relaxed);
}

/// How many spans to cut a call of `points` points into, for `threads` threads: 1 below
/// [`PAR_MIN`] units of `work` (or [`set_par_min`]'s threshold) or with one thread, else at
/// most `SPANS_PER_THREAD` (4) per thread, at most `units` (the pieces the points can be cut
/// into) and at most one per `step` points (a chunk between two looks at the cancel flag).
pub fn spans(work: usize, points: usize, units: usize, threads: usize, step: usize) -> usize {
    if threads <= 1 || work < PAR_MIN_SET.load(Ordering::Relaxed) || units < 2 {
        return 1;
    }
    let chunks = points.div_ceil(step.max(1));
    (threads * SPANS_PER_THREAD).min(units).min(chunks).max(1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spans_follow_the_threads_the_work_and_the_units() {
        let step = 1 << 14;
        assert_eq!(spans(PAR_MIN - 1, 1 << 20, 1 << 20, 8, step), 1);
        assert_eq!(spans(PAR_MIN, 1 << 20, 1 << 20, 1, step), 1);
        assert_eq!(
            spans(PAR_MIN, 1 << 20, 1 << 20, 2, step),
            2 * SPANS_PER_THREAD
        );
        // at most one span per unit, and per chunk
        assert_eq!(spans(1 << 30, 1 << 20, 3, 8, step), 3);
        assert_eq!(spans(1 << 30, 1, 1, 8, step), 1);
        assert_eq!(spans(1 << 30, 3 * step, 1 << 20, 8, step), 3);
    }

    #[test]
    fn a_count_out_of_range_is_refused() {
        assert_eq!(set_num_threads(0), Err(ThreadsError::OutOfRange(0)));
        assert_eq!(
            set_num_threads(MAX_THREADS + 1),
            Err(ThreadsError::OutOfRange(MAX_THREADS + 1))
        );
        assert!(num_threads() >= 1);
    }

    #[test]
    fn a_pool_has_the_threads_asked_for() {
        assert_eq!(build(3).map(|p| p.current_num_threads()).ok(), Some(3));
    }
}
