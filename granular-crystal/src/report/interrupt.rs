//! Signal handling: SIGINT and SIGTERM request a stop ([`crate::model::interrupt`]) that the runs
//! see within a chunk of steps and unwind from through the ordinary error path (the staging
//! folders go with their owners' `Drop`, the caller prints one line of what was kept, exit
//! 128 + signal).
//!
//! Two backstops: a second signal ends the process at once (`_exit`, the code of the signal),
//! and a watchdog thread ends it [`GRACE`] after the first one if it is still running (some
//! step of a run took longer than expected), removing the staging folders still registered
//! ([`crate::report::output::live_staging`]) first. Either way the finished members and points
//! stay: they are renamed into place whole, one by one.
use crate::model::interrupt;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

/// How long after a stop request the process may take to unwind before the watchdog ends it.
pub const GRACE: Duration = Duration::from_millis(2500);

static SEEN: AtomicBool = AtomicBool::new(false);

extern "C" fn on_signal(signal: libc::c_int) {
    // Only async-signal-safe work here: atomics, and `_exit` on a second signal.
    if SEEN.swap(true, Ordering::SeqCst) {
        unsafe { libc::_exit(128 + signal) };
    }
    interrupt::request(signal);
}

/// Installs the handlers of SIGINT and SIGTERM and starts the watchdog. Called once by the
/// binary's `main` (a library user keeps the default dispositions).
///
/// SIGPIPE goes back to its default (end the process quietly), as for any Unix filter: Rust's
/// runtime ignores it, so `granular-crystal … | head -1` made every `println!` after the reader
/// left panic with a backtrace. Results are written to files through staging directories, never
/// to a pipe, so a run ended this way leaves no half-written result.
pub fn install() {
    // SAFETY: restoring a default disposition touches no handler of ours.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    for s in [libc::SIGINT, libc::SIGTERM] {
        // SAFETY: `on_signal` only touches atomics and calls `_exit`, both async-signal-safe;
        // the sigaction struct is fully initialised (zeroed, then the fields set).
        unsafe {
            let mut act: libc::sigaction = std::mem::zeroed();
            act.sa_sigaction = on_signal as *const () as libc::sighandler_t;
            libc::sigemptyset(&mut act.sa_mask);
            act.sa_flags = libc::SA_RESTART;
            libc::sigaction(s, &act, std::ptr::null_mut());
        }
    }
    std::thread::spawn(|| {
        let signal = loop {
            if let Some(s) = interrupt::requested() {
                break s;
            }
            std::thread::sleep(Duration::from_millis(50));
        };
        std::thread::sleep(GRACE);
        for dir in crate::report::output::live_staging() {
            let _ = std::fs::remove_dir_all(dir);
        }
        eprintln!(
            "error: interrupted by {}; a run did not stop within {:.1} s and was ended: the \
             finished members or points are kept, run the same command again to resume",
            interrupt::signal_name(signal),
            GRACE.as_secs_f64()
        );
        std::process::exit(128 + signal);
    });
}
