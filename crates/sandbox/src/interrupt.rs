//! Ctrl-C and SIGTERM stop a run cleanly: the first one raises a flag that the runner checks
//! every control step, so the run stops at the next step, flushes its CSV, writes the plots and a
//! `summary.json` saying `"status": "failed"` with the time, and the process exits with status
//! 130. A second one ends the process at once (status 130), for a run that does not stop.

use std::sync::atomic::{AtomicBool, Ordering};

static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// The exit status of an interrupted run (128 + SIGINT, as shells report it).
pub const EXIT_STATUS: u8 = 130;

/// Installs the handlers (once; later calls only return the flag) and returns the flag they
/// raise. Without Unix signals (other platforms) the flag is never raised.
pub fn install() -> &'static AtomicBool {
    #[cfg(unix)]
    {
        static INSTALLED: std::sync::Once = std::sync::Once::new();
        INSTALLED.call_once(|| {
            extern "C" fn on_signal(_: libc::c_int) {
                // Only async-signal-safe operations: an atomic swap and _exit.
                if INTERRUPTED.swap(true, Ordering::SeqCst) {
                    unsafe { libc::_exit(i32::from(EXIT_STATUS)) };
                }
            }
            let handler = on_signal as extern "C" fn(libc::c_int) as libc::sighandler_t;
            // SAFETY: the handler only touches an atomic and calls _exit, both async-signal-safe.
            unsafe {
                libc::signal(libc::SIGINT, handler);
                libc::signal(libc::SIGTERM, handler);
            }
        });
    }
    &INTERRUPTED
}

/// Whether a signal asked the process to stop.
pub fn interrupted() -> bool {
    INTERRUPTED.load(Ordering::SeqCst)
}
