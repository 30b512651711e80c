//! A stop request (SIGINT, SIGTERM): one process-wide flag that the signal handler sets
//! ([`crate::report::interrupt`] installs it) and that the long loops of every run poll
//! ([`check`], an atomic load per chunk of steps), so that an interrupted run unwinds through the
//! ordinary error path: the member being computed is dropped, staging folders are removed by their
//! owners' `Drop`, and what finished stays.
pub use crate::model::error::signal_name;
use crate::model::error::{AppError, AppResult};
use std::sync::atomic::{AtomicI32, Ordering};

/// SIGINT's number (Ctrl-C): exit code 130.
pub const SIGINT: i32 = 2;
/// SIGTERM's number (`kill`, Slurm before a time limit or a preemption): exit code 143.
pub const SIGTERM: i32 = 15;

static STOP: AtomicI32 = AtomicI32::new(0);

/// Records a stop request for signal `signal` (async-signal-safe: one atomic store).
pub fn request(signal: i32) {
    STOP.store(signal, Ordering::SeqCst);
}

/// The signal a stop was requested by, if any.
pub fn requested() -> Option<i32> {
    match STOP.load(Ordering::Relaxed) {
        0 => None,
        s => Some(s),
    }
}

/// `Err(AppError::Interrupted)` once a stop was requested; the loops of the runs call it between
/// chunks of steps.
pub fn check() -> AppResult<()> {
    match requested() {
        None => Ok(()),
        Some(signal) => Err(AppError::Interrupted {
            signal,
            kept: String::new(),
        }),
    }
}
