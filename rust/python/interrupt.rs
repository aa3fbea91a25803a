//! Ctrl-C for long core work: the one function every long call goes through.
//!
//! Python runs signal handlers only on the main thread and only while it holds the GIL, so a
//! flight running without the GIL would ignore Ctrl-C until it ends. [`interruptible`] runs the
//! work on a scoped worker thread, without the GIL, while the calling thread wakes every
//! [`POLL`] to run the signal handlers; when one raises (KeyboardInterrupt), it sets the
//! [`Cancel`] flag that the core's long loops poll (flights every
//! [`crate::sim::INTERRUPT_EVERY`] physics steps, sweeps between flights), waits for the work
//! to stop, and returns the handler's exception unchanged. Nothing half-done is returned.
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use pyo3::prelude::*;

use crate::sim::Cancel;

/// How often the calling thread runs Python's signal handlers during core work.
pub const POLL: Duration = Duration::from_millis(20);

/// Run `work` (given the flag to poll) without the GIL, interruptible by Ctrl-C. The work's
/// own result is returned unless a signal handler raised, in which case that exception is.
pub fn interruptible<T, F>(py: Python<'_>, work: F) -> PyResult<T>
where
    T: Send,
    F: FnOnce(&Cancel) -> T + Send,
{
    let cancel = Cancel::new();
    let done = AtomicBool::new(false);
    let caller = std::thread::current();
    let (result, raised) = py.detach(|| {
        std::thread::scope(|s| {
            let worker = s.spawn(|| {
                let out = work(&cancel);
                done.store(true, Ordering::Release);
                caller.unpark();
                out
            });
            let mut raised = None;
            while !done.load(Ordering::Acquire) {
                std::thread::park_timeout(POLL);
                if done.load(Ordering::Acquire) || raised.is_some() {
                    continue;
                }
                if let Err(e) = Python::attach(|py| py.check_signals()) {
                    cancel.cancel();
                    raised = Some(e);
                }
            }
            let result = worker
                .join()
                .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
            (result, raised)
        })
    });
    match raised {
        Some(e) => Err(e),
        None => Ok(result),
    }
}

/// Run `work` with the GIL held (it calls Python), given a poll that runs the signal handlers
/// and says whether one raised: `work`'s result and that handler's exception, if any.
pub fn with_signals<T>(
    py: Python<'_>,
    work: impl FnOnce(&dyn Fn() -> bool) -> T,
) -> (T, Option<PyErr>) {
    let signal = std::cell::RefCell::new(None);
    let interrupted = || match py.check_signals() {
        Ok(()) => false,
        Err(e) => {
            *signal.borrow_mut() = Some(e);
            true
        }
    };
    let out = work(&interrupted);
    (out, signal.into_inner())
}
