//! Ctrl-C (SIGINT) for every command: the temporary files a command registered are removed and
//! the process exits with status 130 (128 + SIGINT, what a shell reports for a job stopped by
//! Ctrl-C), so an interrupted write leaves neither a hidden temporary file nor half a result over
//! a good one.
//!
//! The API is small so that any long command can use it:
//! - [`install`] once at start-up (idempotent); the handler runs on its own thread (the `ctrlc`
//!   crate), so it works while the main thread is integrating or writing.
//! - [`TempGuard::register`] names a temporary file for removal on Ctrl-C; dropping the guard
//!   removes the file too (a failed write leaves nothing behind), and [`TempGuard::commit`] runs
//!   the final rename under the same lock the handler takes, so the handler sees either the
//!   temporary file (and removes it, the target untouched) or the finished target, never a state
//!   in between.
//! - [`Cooperative`]: while one is alive, the first Ctrl-C only sets the flag that [`requested`]
//!   reads, so a loop (an optimizer pass, say) can stop at its next iteration and print a summary;
//!   a second Ctrl-C exits as above.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Mutex, MutexGuard, OnceLock};

/// The exit status after Ctrl-C: 128 + SIGINT (2), as shells report it.
pub const EXIT_INTERRUPTED: i32 = 130;

/// Set by the handler on the first Ctrl-C.
static REQUESTED: AtomicBool = AtomicBool::new(false);
/// How many [`Cooperative`] guards are alive.
static COOPERATIVE: AtomicUsize = AtomicUsize::new(0);
/// The registered temporary files, by guard id.
static TEMPS: Mutex<Vec<(u64, PathBuf)>> = Mutex::new(Vec::new());
/// The next guard id.
static NEXT_ID: AtomicU64 = AtomicU64::new(0);
/// The outcome of the one call to `ctrlc::set_handler`.
static INSTALLED: OnceLock<Result<(), String>> = OnceLock::new();

/// The temporary-file list; a panic while it was held does not make it unusable (the list is
/// only ever pushed to or filtered, so it stays consistent).
fn temps() -> MutexGuard<'static, Vec<(u64, PathBuf)>> {
    TEMPS
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// Installs the Ctrl-C handler (once; later calls return the first call's outcome).
pub fn install() -> anyhow::Result<()> {
    INSTALLED
        .get_or_init(|| ctrlc::set_handler(on_interrupt).map_err(|e| e.to_string()))
        .clone()
        .map_err(|e| anyhow::anyhow!("cannot install the Ctrl-C handler: {e}"))
}

/// Whether Ctrl-C was pressed (only observable while a [`Cooperative`] guard is alive: without
/// one the process has already exited).
pub fn requested() -> bool {
    REQUESTED.load(Ordering::SeqCst)
}

/// The handler: a first Ctrl-C under a [`Cooperative`] guard only sets the flag; otherwise the
/// registered temporary files are removed and the process exits with [`EXIT_INTERRUPTED`].
fn on_interrupt() {
    let first = !REQUESTED.swap(true, Ordering::SeqCst);
    if first && COOPERATIVE.load(Ordering::SeqCst) > 0 {
        eprintln!("\ninterrupted: stopping after the current step (Ctrl-C again to quit now)");
        return;
    }
    // Held until exit, so no guard can commit (rename) after its temporary file is gone.
    let list = temps();
    for (_, path) in list.iter() {
        let _ = std::fs::remove_file(path);
    }
    eprintln!("\ninterrupted");
    std::process::exit(EXIT_INTERRUPTED);
}

/// A temporary file that Ctrl-C removes. Dropping the guard removes the file as well, unless
/// [`TempGuard::commit`] moved it into place.
#[derive(Debug)]
pub struct TempGuard {
    id: u64,
    path: PathBuf,
    done: bool,
}

impl TempGuard {
    /// Registers `path` (not yet necessarily created) for removal on Ctrl-C or drop.
    pub fn register(path: &Path) -> Self {
        let id = NEXT_ID.fetch_add(1, Ordering::SeqCst);
        temps().push((id, path.to_path_buf()));
        Self {
            id,
            path: path.to_path_buf(),
            done: false,
        }
    }

    /// Runs `finish` (the rename of the temporary file onto its target) while the Ctrl-C handler
    /// cannot run, then forgets the file. On error the file is removed, as on drop.
    pub fn commit<T>(
        mut self,
        finish: impl FnOnce(&Path) -> std::io::Result<T>,
    ) -> std::io::Result<T> {
        let mut list = temps();
        let out = finish(&self.path);
        list.retain(|(id, _)| *id != self.id);
        drop(list);
        if out.is_ok() {
            self.done = true;
        }
        out
    }
}

impl Drop for TempGuard {
    fn drop(&mut self) {
        temps().retain(|(id, _)| *id != self.id);
        if !self.done {
            let _ = std::fs::remove_file(&self.path);
        }
    }
}

/// While alive, the first Ctrl-C sets [`requested`] instead of exiting, so the command can stop
/// at a safe point and report what it has; a second Ctrl-C exits.
#[derive(Debug)]
pub struct Cooperative(());

impl Cooperative {
    /// Starts cooperative handling (nests: handling stays cooperative while any guard lives).
    pub fn begin() -> Self {
        COOPERATIVE.fetch_add(1, Ordering::SeqCst);
        Cooperative(())
    }
}

impl Drop for Cooperative {
    fn drop(&mut self) {
        COOPERATIVE.fetch_sub(1, Ordering::SeqCst);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_dropped_guard_removes_its_file_and_a_committed_one_does_not() {
        let dir = tempfile::tempdir().unwrap();
        let tmp = dir.path().join(".x.tmp");
        std::fs::write(&tmp, "half").unwrap();
        drop(TempGuard::register(&tmp));
        assert!(!tmp.exists());
        assert!(temps().iter().all(|(_, p)| p != &tmp));

        std::fs::write(&tmp, "whole").unwrap();
        let target = dir.path().join("x");
        let g = TempGuard::register(&tmp);
        g.commit(|p| std::fs::rename(p, &target)).unwrap();
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "whole");
        assert!(temps().iter().all(|(_, p)| p != &tmp));
    }

    #[test]
    fn cooperative_guards_nest() {
        let a = Cooperative::begin();
        let b = Cooperative::begin();
        drop(a);
        assert!(COOPERATIVE.load(Ordering::SeqCst) >= 1);
        drop(b);
    }
}
