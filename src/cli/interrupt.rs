//! Ctrl-C: a SIGINT handler (through the `ctrlc` crate) that only sets a flag. The long commands
//! poll [`requested`] and stop cleanly with what they have (a fit prints its best point so far);
//! a second Ctrl-C ends the process at once (exit 130, the shell's code for SIGINT).

use std::sync::atomic::{AtomicBool, Ordering};

static REQUESTED: AtomicBool = AtomicBool::new(false);

/// Installs the handler (once; later calls, or a handler installed by someone else, are
/// ignored: the commands then simply end at the first Ctrl-C, as without one).
pub fn install() {
    let _ = ctrlc::set_handler(|| {
        if REQUESTED.swap(true, Ordering::SeqCst) {
            std::process::exit(130);
        }
    });
}

/// Whether Ctrl-C was pressed since [`install`].
pub fn requested() -> bool {
    REQUESTED.load(Ordering::SeqCst)
}
